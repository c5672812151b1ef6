#!/usr/bin/env bash
# PIV of frames rendered from a quick PREP spreading run against the simulator's own particle
# velocities in the same windows (`tribospread spread --render-frames`, `tribospread piv
# --compare-sim`).
source "$(dirname "$0")/_lib.bash"
echo "## PIV of simulated frames against the simulation"
echo
"$BIN" spread --preset prep --scale quick --render-frames "$WORK/frames" --out "$WORK/spread" >/dev/null
timed "$BIN" piv --sequence "$WORK/frames/*.png" --calibration "$WORK/frames/camera.toml" \
  --compare-sim "$WORK/frames" --passes 3 --deform --min-contrast 5 --average
echo "\`tribospread spread --preset prep --scale quick --render-frames frames\`, then"
echo "\`tribospread piv --sequence 'frames/*.png' --calibration frames/camera.toml --compare-sim frames --passes 3 --deform --min-contrast 5 --average\` (${WALL_S} s wall):"
echo
echo '```text'
sed "s|$WORK/||g" "$WORK/out"
echo '```'
echo
echo "The three real pairs against the OpenPIV 0.26.1 reference fields of ../shared/data/piv/reference"
echo "(\`cargo test --release -p piv --test openpiv_reference -- --nocapture\`):"
echo
echo '```text'
cargo test -q --release -p piv --test openpiv_reference -- --nocapture --test-threads 1 2>&1 | grep -v "^running\|^test result\|^$" || true
echo '```'
