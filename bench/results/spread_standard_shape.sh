#!/usr/bin/env bash
# P-shape (PREP with GA's shape mix) at the standard scale, the preset the standard-scale table
# leaves out (about 35–45 min of one core per seed with its clumps), seeds 1–5. The summary of a finished run is kept in
# bench/results/runs/spread_standard_shape/ and read back instead of re-run.
source "$(dirname "$0")/_lib.bash"
RECORD="$ROOT/bench/results/runs/spread_standard_shape"
mkdir -p "$RECORD"
cargo build --release --example spread_table >&2
echo "## Spreading at the standard scale: P-shape"
echo
echo "\`RAYON_NUM_THREADS=1 cargo run --release --example spread_table -- standard OUT p-shape p-shape#2 p-shape#3 p-shape#4 p-shape#5\`"
echo "(the runs \`tribospread spread --preset p-shape --scale standard --seed S --json\`, S = 1–5: PREP's size"
echo "distribution, friction and γ with GA's shape mix as multi-sphere clumps, 6000 bodies, 1 mm"
echo "between glass walls, E_sim 5 MPa with the cohesion scaling; OUT is the record of the finished"
echo "runs; paper values in brackets). The same set-up's PREP and the other powders over seeds:"
echo "section \"Spreading at the standard scale over seeds\" (the paper's simulation: PREP 46.6,"
echo "P-shape 44.8 %)."
echo
RAYON_NUM_THREADS=1 "$ROOT/target/release/examples/spread_table" standard "$RECORD" p-shape "p-shape#2" "p-shape#3" "p-shape#4" "p-shape#5"
