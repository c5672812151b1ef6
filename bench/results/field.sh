#!/usr/bin/env bash
# Cost of the charge and field stages relative to the contact-only step (peer bed, one thread,
# user CPU s of 300 steps, median of 9; bench/dem_field.sh in its CPU mode; about 30 minutes).
source "$(dirname "$0")/_lib.bash"
echo "## Cost of the charge and field stages"
echo
echo "\`MODE=cpu REPEAT=9 BIN=target/release/tribospread bash bench/dem_field.sh\`:"
echo
echo '```'
MODE=cpu REPEAT=9 bash "$ROOT/bench/dem_field.sh"
echo '```'
echo
echo "Accuracy of the multipole field on the peer bed (\`cargo test -p dem --release --test field_multipole -- --nocapture\`):"
echo
echo '```'
cargo test -q -p dem --release --test field_multipole -- --nocapture --test-threads 1 2>&1 | grep -v "^running\|^test result\|^$" || true
echo '```'
