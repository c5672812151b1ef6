#!/usr/bin/env bash
# The standard-scale table's powders at a second seed (P-cohesion, P-friction, P-size: 15–35 min
# of one core each). The summary of a finished run is kept in
# bench/results/runs/spread_standard_seeds/ and read back instead of re-run.
source "$(dirname "$0")/_lib.bash"
RECORD="$ROOT/bench/results/runs/spread_standard_seeds"
mkdir -p "$RECORD"
cargo build --release --example spread_table >&2
echo "## Spreading at the standard scale: a second seed"
echo
echo "\`RAYON_NUM_THREADS=1 cargo run --release --example spread_table -- standard OUT p-cohesion#2 p-friction#2 p-size#2\`"
echo "(the runs \`tribospread spread --preset P --scale standard --seed 2 --json\`: the set-up of"
echo "\"Spreading at the standard scale\", whose rows are seed 1, at the insertion seed 2; OUT is the"
echo "record of the finished runs; paper values in brackets). PREP's second seed is in \"Spreading:"
echo "electrostatics off against on at the standard scale\" (its off runs), P-shape's in \"Spreading"
echo "at the standard scale: P-shape\"."
echo
RAYON_NUM_THREADS=1 "$ROOT/target/release/examples/spread_table" standard "$RECORD" "p-cohesion#2" "p-friction#2" "p-size#2"
