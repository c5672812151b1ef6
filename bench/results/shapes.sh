#!/usr/bin/env bash
# Cost of multi-sphere clumps (the GA shape mix) against spheres per body-step.
source "$(dirname "$0")/_lib.bash"
echo "## Cost of clumps against spheres"
echo
echo "\`BODIES=3000 STEPS=1000 bash bench/dem_shapes.sh\`:"
echo
echo '```'
BODIES=3000 STEPS=1000 bash "$ROOT/bench/dem_shapes.sh"
echo '```'
