#!/usr/bin/env bash
# The closed loop validated on DEM data without the inverse crime (bench/loop_validation.sh): one
# small spreading set-up, one hidden effect at a time, one shared DEM-trained emulator.
source "$(dirname "$0")/_lib.bash"
CASES=${CASES:-"none surface_energy=0.008 capillary_bridges=0.4 friction=0.6 electrostatic_charge=1e-5"}
echo "## Closed loop validated on DEM data (no inverse crime)"
echo
echo "\`CASES=\"$CASES\" bash bench/loop_validation.sh\`, one thread per DEM run. The set-up"
echo "(written by the script): 600 PREP spheres, 0.4 mm wide, 1.2 mm of travel behind a 200 µm gap, the"
echo "quick-scale modulus (5 MPa) with the cohesion scaling, 20 ms of settling, 4 side-view frames;"
echo "10 observables (packing density, Sa, avalanche angle of the moving pile and of the pile at rest,"
echo "mass flow per bin and as a rate, mean and sd, contact force mean and F_c-90). The \"measured\" data"
echo "of each case are the mean of 3 DEM runs with the hidden effect at the measurement seeds (base"
echo "seed + 1 000 003 + k) plus noise at the stated uncertainties; the emulator (4 candidates × 8"
echo "strengths × 2 seeds, training seeds from base seed + 2 000 003) is trained once, in the first case,"
echo "and read back from its folder by the others; the fitted effect is confirmed by 3 fresh DEM runs"
echo "(base seed + 1 000 000 007 + k). No case sees a DEM run it was trained on. \`shape\` is not a"
echo "candidate: the set-up's particles are spheres. \"at the fitted point\": χ² of the data against"
echo "the emulator's prediction and against the confirming DEM runs, and the largest |z| between the"
echo "two over the observables. Runs: DEM runs this case computed (synthetic measurement, the"
echo "emulator's training where not stored yet, confirmation) and read from the emulator folder."
echo
echo "| hidden effect | named (right?) | fitted ± 1σ | 95 % interval | truth inside | χ² before → after | at the fitted point: χ² emulator / DEM | DEM runs | wall s | command |"
echo "|---|---|---|---|---|---|---|---|---|---|"
status=0
CASES="$CASES" BIN="$BIN" OUT="${VALIDATION_OUT:-$WORK/validation}" bash "$ROOT/bench/loop_validation.sh" || status=$?
echo
if [ "$status" -ne 0 ]; then
  echo "At least one case failed to run; its row says why."
fi
echo "The surrogate simulator (\`--emulator-base surrogate\`, section \"Closed loop on an emulator"
echo "(trained on the surrogate)\") is a fast demo of the machinery; this table is the basis of the"
echo "loop's verdicts on DEM data."
