#!/usr/bin/env bash
# The conductor model's network tolerance: cost against accuracy (bench/dem_charge_tolerance.sh,
# about 2 minutes).
source "$(dirname "$0")/_lib.bash"
echo "## Conductor network: tolerance against accuracy"
echo
echo "\`BIN=target/release/tribospread bash bench/dem_charge_tolerance.sh\` (the peer bed with the"
echo "conductor model and field of the step-cost section's case \`conductor_field\`, 300 steps, one"
echo "thread; charges and forces at the last step against the run at tolerance 1e-10; the"
echo "default tolerance is 1e-6):"
echo
bash "$ROOT/bench/dem_charge_tolerance.sh"
