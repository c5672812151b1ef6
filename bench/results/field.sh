#!/usr/bin/env bash
# Cost of the charge and field stages relative to the contact-only step (peer bed, one thread,
# user CPU s of 300 steps, median of 9; bench/dem_field.sh in its CPU mode), and the cost of one
# field evaluation (bench/dem_field_cost.sh).
source "$(dirname "$0")/_lib.bash"
echo "## Cost of the charge and field stages"
echo
echo "\`MODE=cpu REPEAT=9 BIN=target/release/tribospread bash bench/dem_field.sh\`:"
echo
echo '```'
MODE=cpu REPEAT=9 bash "$ROOT/bench/dem_field.sh"
echo '```'
echo
echo "One field evaluation, one thread (\`bash bench/dem_field_cost.sh\`):"
echo
bash "$ROOT/bench/dem_field_cost.sh"
