#!/usr/bin/env bash
# Two tables of the charge and field stages: the error of holding the field, and the
# backward-Euler relaxation window and solver tolerance on the 10,000-sphere peer bed
# (bench/dem_charge_tables.sh; a few minutes).
source "$(dirname "$0")/_lib.bash"
echo "## Charge relaxation and field holding"
echo
echo "\`bash bench/dem_charge_tables.sh\` (dem/examples/charge_tables.rs). Holding the field k − 1 steps"
echo "(300 charged spheres falling onto a grounded plate):"
echo
bash "$ROOT/bench/dem_charge_tables.sh" hold
echo
echo "The backward-Euler relaxation window on the 10,000-sphere peer bed (GA resistivity, 300 steps):"
echo
bash "$ROOT/bench/dem_charge_tables.sh" window
