#!/usr/bin/env bash
# Spreading at the standard scale (hours): every preset with its shape mix as multi-sphere
# clumps, one thread, PREP and P-shape at two seeds, PREP with electrostatics on, GA at
# E_sim = 20 MPa (examples/spread_table.rs prints the table beside the paper's values).
# SCALE=quick runs the same table at the quick scale (minutes) to check the script.
source "$(dirname "$0")/_lib.bash"
SCALE=${SCALE:-standard}
PRESETS=${PRESETS:-"prep prep#2 prep+on p-size p-shape p-shape#2 p-friction p-cohesion ga@2e7"}
cargo build --release --example spread_table >&2
echo "## Spreading at the $SCALE scale"
echo
echo "\`RAYON_NUM_THREADS=1 cargo run --release --example spread_table -- $SCALE OUT $PRESETS\`"
echo "(\`NAME#S\`: seed S; \`NAME+on\`: electrostatics on; \`ga@2e7\`: GA at E_sim = 20 MPa; each run is"
echo "\`tribospread spread --preset NAME --scale $SCALE --json\`, its summary in \`OUT/NAME.json\`)."
echo
# shellcheck disable=SC2086
RAYON_NUM_THREADS=1 "$ROOT/target/release/examples/spread_table" "$SCALE" "$WORK/spread" $PRESETS
