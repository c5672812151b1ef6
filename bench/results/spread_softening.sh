#!/usr/bin/env bash
# A small cohesive spread at several softened moduli under each cohesion scaling, and one seed at
# the physical modulus (≈ 30 CPU-min).
source "$(dirname "$0")/_lib.bash"
echo "## Cohesion that survives softening: a small cohesive spread at E_sim from 5 to 200 MPa"
echo
echo "\`MODULI=${MODULI:-5e6,2e7,5e7,2e8} SCALINGS=${SCALINGS:-washino,washino_limits,off} SEEDS=${SEEDS:-1,2,3,4} PHYSICAL=${PHYSICAL:-1} bash bench/spread_softening.sh\`:"
echo "GA's Table 2 powder as 400 spheres (0.5 mm wide, 1.5 mm travel, glass sides), the same"
echo "scenario at each modulus, \`tribospread spread --scenario S --seed N --json\`; mean ± sd over"
echo "the seeds. A scaling that keeps the spread's cohesion gives the same numbers at every modulus"
echo "within the seed scatter; the physical-modulus row is the reference they stand for."
echo
MODULI=${MODULI:-5e6,2e7,5e7,2e8} SCALINGS=${SCALINGS:-washino,washino_limits,off} SEEDS=${SEEDS:-1,2,3,4} PHYSICAL=${PHYSICAL:-1} \
  bash "$ROOT/bench/spread_softening.sh"
