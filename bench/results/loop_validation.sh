#!/usr/bin/env bash
# The closed loop validated on DEM data without the inverse crime (bench/loop_validation.sh): one
# small spreading set-up, one hidden effect at a time, one shared DEM-trained emulator.
source "$(dirname "$0")/_lib.bash"
CASES=${CASES:-"none surface_energy=0.008 capillary_bridges=0.4 friction=0.6 electrostatic_charge=1e-5 electrostatic_charge=1.8e-5"}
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
echo "(base seed + 1 000 000 007 + k), and the sequential design (\`--emulator-refine\`, default 2 rounds)"
echo "adds those runs to the emulator's training, refits and confirms again on new seeds (round k: base"
echo "seed + 1 000 000 007 + 1000 k + j) until two rounds agree within half a sigma; the table gives the"
echo "confirmed round closest to the data on its DEM runs, and the strength of each round (the reported one in bold, another effect by name). No confirming run is a training run of"
echo "its round's emulator, and the last round's seeds are none of the loop's emulators'. \`shape\` is not a"
echo "candidate: the set-up's particles are spheres. \"at the fitted point\": χ² of the data against"
echo "the emulator's prediction and against the confirming DEM runs, and the largest |z| between the"
echo "two over the observables. An effect is added only when its confirming DEM runs lower χ² below"
echo "the declared model's by more than the seed scatter can; a candidate fitted on the emulator and"
echo "rejected by that rule is shown in parentheses. Runs: DEM runs this case computed (synthetic"
echo "measurement, the emulator's training where not stored yet, confirmation) and read from the"
echo "emulator folder; wall s is the case's own (one thread, on a machine shared with other jobs)."
echo
echo "| hidden effect | named (right?) | fitted ± 1σ | 95 % interval | truth inside | χ² before → after | at the fitted point: χ² emulator / DEM | strength per round | DEM runs | wall s | command |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
status=0
VOUT="${VALIDATION_OUT:-$WORK/validation}"
CASES="$CASES" BIN="$BIN" OUT="$VOUT" bash "$ROOT/bench/loop_validation.sh" || status=$?
echo
if [ -s "$VOUT/read_back" ]; then
  echo "Read back from the reports of an earlier run of the same commands in the same folder (the"
  echo "script resumes; wall times are those of that run): $(paste -sd ';' "$VOUT/read_back" | sed 's/;/; /g')."
  echo
fi
if [ "$status" -ne 0 ]; then
  echo "At least one case failed to run; its row says why."
fi
echo "### Why not the 200-sphere bed of tests/loop_scenario.rs"
echo
cat >"$WORK/tiny.toml" <<'TOML'
name = "tiny"
seed = 3
[powder]
shape = "spheres"
surface_energy_j_m2 = 0.0005
[process]
[domain]
width_m = 0.4e-3
travel_m = 0.4e-3
pile_particles = 200
pile_length_m = 0.5e-3
pile_height_m = 0.6e-3
min_diameter_m = 50e-6
sample_interval_s = 2e-4
settle_time_s = 0.01
frames = 2
[measure]
mass_flow_bin_s = 1e-3
TOML
tiny="--simulator spread --scenario TINY --powder prep --synthetic friction=0.6 --candidates friction,surface_energy --search friction=0.05:0.8,surface_energy=0:0.02 --points 4 --refine 0 --json"
echo "The test's set-up (200 spheres, 0.4 mm of travel; written by this script as tiny.toml) with a"
echo "hidden friction of 0.6, on the direct DEM loop (\`--simulator spread\`), with one seed and with three:"
echo
echo "| data | named | fitted ± 1σ (95 %; admissible) | χ² before → after | z before → after | runs | wall s | command |"
echo "|---|---|---|---|---|---|---|---|"
for n in 1 3; do
  # shellcheck disable=SC2086
  RAYON_NUM_THREADS=1 timed "$BIN" loop ${tiny/TINY/$WORK/tiny.toml} --seeds "$n"
  cp "$WORK/out" "$WORK/tiny$n.json"
  python3 "$ROOT/bench/results/loop_fmt.py" "friction = 0.6, $n seed(s)" "tribospread loop ${tiny/TINY/tiny.toml} --seeds $n" "$WORK/tiny$n.json" "$WALL_S"
done
python3 - "$WORK/tiny3.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
b = {o["observable"]: o for o in r["observables"]}
p, sa = b["packing_density"], b["sa"]
print()
print(f'On that bed the declared model\'s packing density is {p["before"]:.2f} % and its Sa {sa["before"]:.2f} µm '
      f'(σ {sa["uncertainty"]:.2f} µm; the synthetic Sa with its noise is {sa["measured"]:.2f} µm): the pile is too '
      'small to lay a layer, so the packing and Sa carry no response and the loop rests on the pile\'s '
      'angles and the mass flow, with σ from the seed scatter. The 600-sphere bed above lays a layer.')
PY
echo
echo "The surrogate simulator (\`--emulator-base surrogate\`, section \"Closed loop on an emulator"
echo "(trained on the surrogate)\") is a fast demo of the machinery; this table is the basis of the"
echo "loop's verdicts on DEM data."
