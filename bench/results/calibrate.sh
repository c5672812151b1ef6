#!/usr/bin/env bash
# A calibration of GA and PREP against the measured Hall flow (`tribospread calibrate`):
# RUNS design points × SEEDS seeds of the Hall flowmeter at a reduced orifice per powder.
# Run files go to target/calibrate/POWDER (CAL_DIR to change), so the same command resumes.
# Cost, one core: ≈ RUNS × SEEDS × (2–5 CPU-min at 3000 bodies) per powder (hours at the defaults).
source "$(dirname "$0")/_lib.bash"
RUNS=${RUNS:-12}
SEEDS=${SEEDS:-2}
BODIES=${BODIES:-3000}
ORIFICE=${ORIFICE:-0.8e-3}
PARAMS=${PARAMS:-sliding_friction,rolling_friction,surface_energy}
echo "## Calibration against the measured Hall flow"
echo
echo "The parameters \`$PARAMS\` of each powder (the others at Table 2) fitted to its measured"
echo "Hall flow (paper: GA 3.32, PREP 3.81 g/s) through a Gaussian-process emulator of the Hall"
echo "flowmeter at a reduced orifice (docs/calibration.md): $RUNS design points × $SEEDS seeds,"
echo "$BODIES bodies, orifice $ORIFICE m, Beverloo k = 1.5. One measured quantity cannot fix more than"
echo "one parameter: the table says which ones the Hall flow constrains."
echo
for p in ${PRESETS:-ga prep}; do
  out="${CAL_DIR:-$ROOT/target/calibrate}/$p"   # run files: a killed run resumes
  cmd="tribospread calibrate --powder $p --params $PARAMS --runs $RUNS --seeds $SEEDS --bodies $BODIES --orifice $ORIFICE --out ${out#"$ROOT"/}"
  echo "### $p"
  echo
  "$BIN" calibrate --powder "$p" --params "$PARAMS" --runs "$RUNS" --seeds "$SEEDS" --bodies "$BODIES" \
    --orifice "$ORIFICE" --out "$out" >"$WORK/out" 2>/dev/null
  sed -n '/^| parameter/,/^chi2/p' "$WORK/out"
  echo
  echo "\`$cmd\`"
  echo
done
