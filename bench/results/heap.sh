#!/usr/bin/env bash
# The angle-of-repose heap of the GA shape mix against spheres (six seeds of 800 bodies; several
# minutes in release); redraws docs/img/heap_profiles.svg.
source "$(dirname "$0")/_lib.bash"
echo "## Angle-of-repose heap: GA shape mix against spheres"
echo
echo "\`bash bench/dem_heap.sh\` (dem/examples/heap.rs; figure docs/img/heap_profiles.svg):"
echo
bash "$ROOT/bench/dem_heap.sh"
