#!/usr/bin/env bash
# A cohesive heap (GA surface energy, spheres) poured at E_sim = 5, 20, 50, 200 MPa with the
# surface-energy scaling on (washino; washino_limits with SCALINGS) and off, and at the physical modulus (dem/examples/cohesion_heap.rs):
# do the softened heaps stand at the angle of the physical one? Prints a Markdown table.
# Cost at the defaults, one core: ≈ 10 min for the softened heaps, ≈ 30 min for the physical one.
#
# usage: bench/cohesion_heap.sh   (BODIES=300 SEEDS=11,12,13 MODULI=5e6,2e7,5e7,2e8 PHYSICAL=1
#                                  SCALINGS=washino,off; washino_limits: the physical pull-off
#                                  in the Coulomb and rolling limits)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p dem --example cohesion_heap >&2
exec target/release/examples/cohesion_heap --bodies "${BODIES:-300}" --seeds "${SEEDS:-11,12,13}" \
  --e-sim "${MODULI:-5e6,2e7,5e7,2e8}" --scalings "${SCALINGS:-washino,off}" --physical "${PHYSICAL:-1}"
