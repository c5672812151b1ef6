#!/usr/bin/env bash
# GA against PREP laid on the bare plate from an ample pile (quick scale, a window beyond the
# initial pile): the sign and size of the measured difference, with the supply fixed.
source "$(dirname "$0")/_lib.bash"
SEEDS=${SEEDS:-"1 2"}
echo "## Spreading: GA against PREP from an ample pile, on the bare plate"
echo
echo "\`PRESETS=\"prep ga\" SEEDS=\"$SEEDS\" bash bench/spread_presets_supply.sh\`: GA and PREP, each"
echo "with its shape mix as clumps and its own Table 2 parameters (sliding friction 0.43, rolling"
echo "friction 0.36, γ 0.013 J/m² for GA; 0.23, 0.12, 0.0005 J/m² for PREP), at the quick scale (0.5 mm"
echo "between glass walls, E_sim 5 MPa with the cohesion scaling), the travel 5 mm, a pile of 4500"
echo "bodies (insertion box 1.6 × 0.5 × 6.6 mm, 40 ms settling) and the packing window beyond the"
echo "initial pile's footprint (2.9–5.0 mm): the set-up of \"Spreading: the paper's presets from an"
echo "ample pile, on the bare plate\". Electrostatics off. The measured column is the paper's"
echo "powder beds (GA 43.8 %, PREP 48.5 %); the paper gives no simulated packing for GA."
echo
PRESETS="prep ga" SEEDS="$SEEDS" BIN="$BIN" OUT="${GSUPPLY_OUT:-$WORK/ga_supply}" \
  KEEP="$ROOT/bench/results/runs/spread_ga_supply" bash "$ROOT/bench/spread_presets_supply.sh"
