#!/usr/bin/env bash
# The supply in front of the blade against the packing it lays on the bare plate: PREP at the
# quick scale with a longer travel and a window beyond the initial pile, three pile sizes.
source "$(dirname "$0")/_lib.bash"
SEEDS=${SEEDS:-"1 2"}
echo "## Spreading: the pile's supply and the layer on the bare plate"
echo
echo "\`SEEDS=\"$SEEDS\" bash bench/spread_supply.sh\`: PREP with its clumps at the quick scale (0.5 mm"
echo "between glass walls, E_sim 5 MPa with the cohesion scaling), the travel 5 mm instead of 3,"
echo "and the packing window moved beyond the initial pile's footprint (from 0.3 mm past the far end"
echo "of the insertion box to 10 % of the travel before the blade's final rear face: 2.9–5.0 mm,"
echo "\`[measure] window_start_frac = 0.48\`, \`window_end_frac = 0.1\`), so that it measures powder"
echo "the blade laid on the bare plate; the scale's default window (1.1–2.75 mm) lies 91 % over the"
echo "pile as inserted (1.0–2.6 mm), where the blade skims the settled pile's foot. Piles: the"
echo "scale's 1500 bodies (1.6 × 0.5 × 2.2 mm box), 3000 (box 4.4 mm high, 30 ms settling), 4500"
echo "(6.6 mm, 40 ms) and 6000 (8.8 mm, 50 ms). The sub-windows are four equal parts of the window"
echo "along the travel."
echo
SEEDS="$SEEDS" BIN="$BIN" OUT="${SUPPLY_OUT:-$WORK/supply}" \
  KEEP="$ROOT/bench/results/runs/spread_supply" bash "$ROOT/bench/spread_supply.sh"
