#!/usr/bin/env bash
# The closed loop with the DEM spreading simulator (quick scale, PREP, hidden effects; about 30
# DEM runs and 30-40 min each): the control, a held charge and capillary bridges.
source "$(dirname "$0")/_lib.bash"
common="--simulator spread --scale quick --powder prep --seeds 2 --points 4 --refine 2 --refine-rounds 1 --json"
echo "## Closed loop with the DEM simulator"
echo
echo "7 observables, the quick spreading run per point; σ pools the seed scatter."
echo
echo "| hidden effect (DEM, PREP) | named | fitted ± 1σ | χ² before → after | z before → after | runs | wall s | command |"
echo "|---|---|---|---|---|---|---|---|"
while IFS='|' read -r effect extra; do
  # shellcheck disable=SC2086
  timed "$BIN" loop $common --synthetic "$effect" $extra
  python3 "$ROOT/bench/results/loop_fmt.py" "$effect" "tribospread loop $common --synthetic $effect $extra" "$WORK/out" "$WALL_S"
done <<'LIST'
none|--candidates electrostatic_charge,surface_energy --search electrostatic_charge=0:2.4e-4
electrostatic_charge=1.5e-4|--candidates electrostatic_charge,surface_energy --search electrostatic_charge=0:2.4e-4
capillary_bridges=0.4|--candidates capillary_bridges,surface_energy --points 5
LIST
