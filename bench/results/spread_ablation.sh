#!/usr/bin/env bash
# Which of the paper's settings moves PREP's packing: GA's sliding and rolling friction apart and
# together, and the paper's solver damping (≈ 10 runs at the quick scale, 30–60 CPU-min).
source "$(dirname "$0")/_lib.bash"
SCALE=${SCALE:-quick}
SEEDS=${SEEDS:-"1 2"}
echo "## Spreading: GA's friction pair split, and the paper's solver damping"
echo
echo "\`SCALE=$SCALE SEEDS=\"$SEEDS\" bash bench/spread_ablation.sh\`: PREP at the $SCALE scale (its"
echo "shape mix as clumps, E_sim 5 MPa with the cohesion scaling), then PREP with GA's sliding"
echo "friction only (μ_s 0.43), with GA's rolling friction only (μ_r 0.36, EPSD rolling), with both"
echo "(P-friction), and with the local (Cundall) damping of the paper's solver (\`[domain]"
echo "local_damping = 0.03\`, Table 2's \"numerical damping coefficient\" for PREP, YADE's"
echo "\`NewtonIntegrator.damping\`); then PREP, its sliding variant and P-friction at a ten times"
echo "stiffer softened modulus (\`[domain] sim_youngs_modulus_pa = 5e7\`, \"@50MPa\", compared with"
echo "PREP@50MPa); each \`tribospread spread --scenario V.toml --seed S --json\`, one thread. The"
echo "paper's own simulation, at the physical modulus (193 GPa), moves PREP's packing by −2.8 points"
echo "with both frictions (46.6 → 43.8 %)."
echo
SCALE="$SCALE" SEEDS="$SEEDS" BIN="$BIN" OUT="${ABLATION_OUT:-$WORK/ablation}" bash "$ROOT/bench/spread_ablation.sh"
