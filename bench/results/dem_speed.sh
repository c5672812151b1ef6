#!/usr/bin/env bash
# DEM speed against LAMMPS on the peer bed (10,000 cohesive SS304 spheres, same physics, one
# thread): bench/dem_vs_lammps.sh (installs the Debian package lammps when `lmp` is missing).
source "$(dirname "$0")/_lib.bash"
echo "## DEM speed against LAMMPS"
echo
echo "\`bash bench/dem_vs_lammps.sh\` (3000 steps of the peer bed of ../shared/bench/dem-peer/; its output):"
echo
echo '```'
bash "$ROOT/bench/dem_vs_lammps.sh"
echo '```'
