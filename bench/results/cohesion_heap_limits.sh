#!/usr/bin/env bash
# The cohesive heap with the limits' scaling (Washino's γ_sim in the normal force, the physical
# pull-off in the Coulomb and rolling limits) at the softened moduli (≈ 5 min).
source "$(dirname "$0")/_lib.bash"
echo "## Cohesion that survives softening: the physical pull-off in the friction and rolling limits"
echo
echo "\`BODIES=${BODIES:-300} SEEDS=${SEEDS:-11,12,13} MODULI=${MODULI:-5e6,2e7,5e7,2e8} SCALINGS=washino_limits PHYSICAL=0 bash bench/cohesion_heap.sh\`:"
echo "the heap of the previous section with \`cohesion_scaling = \"washino_limits\"\`: the normal DMT"
echo "attraction at Washino's γ_sim (the printed γ_sim), the Coulomb limit of the sliding, twisting"
echo "and rolling springs with the physical pull-off 4πγR*. Compare with that section's \`washino\`,"
echo "\`off\` and physical-modulus rows (the same bodies, seeds and table)."
echo
BODIES=${BODIES:-300} SEEDS=${SEEDS:-11,12,13} MODULI=${MODULI:-5e6,2e7,5e7,2e8} SCALINGS=washino_limits PHYSICAL=0 \
  bash "$ROOT/bench/cohesion_heap.sh"
