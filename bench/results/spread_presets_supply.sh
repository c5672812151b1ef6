#!/usr/bin/env bash
# The paper's presets laid on the bare plate from an ample pile (quick scale, a window beyond
# the initial pile): the paper's simulated table against this engine's, with the supply fixed.
source "$(dirname "$0")/_lib.bash"
PRESETS=${PRESETS:-"prep p-size p-shape p-friction p-cohesion"}
SEEDS=${SEEDS:-"1 2"}
echo "## Spreading: the paper's presets from an ample pile, on the bare plate"
echo
echo "\`PRESETS=\"$PRESETS\" SEEDS=\"$SEEDS\" bash bench/spread_presets_supply.sh\`: each preset"
echo "with its clumps at the quick scale (0.5 mm between glass walls, E_sim 5 MPa with the cohesion"
echo "scaling), the travel 5 mm, a pile of 4500 bodies (3× the scale's, insertion box 1.6 × 0.5 ×"
echo "6.6 mm, 40 ms settling) and the packing window beyond the initial pile's footprint (2.9–5.0"
echo "mm): the set-up of the 3× pile of \"Spreading: the pile's supply and the layer on the bare"
echo "plate\", whose PREP runs it shares. The paper's column is its simulated packing (Table 2"
echo "parameters at 193 GPa); the presets here run at the softened modulus with the scaled γ, so the"
echo "cohesive rows measure this engine's softened contacts."
echo
PRESETS="$PRESETS" SEEDS="$SEEDS" BIN="$BIN" OUT="${PSUPPLY_OUT:-$WORK/presets_supply}" \
  KEEP="$ROOT/bench/results/runs/spread_presets_supply" bash "$ROOT/bench/spread_presets_supply.sh"
