#!/usr/bin/env bash
# Spreading at the standard scale (about 1.5 CPU-hours): PREP and the P-* presets of the paper's
# Table 2 (P-shape, with its clumps the longest, is its own section: spread_standard_shape), each
# with its shape mix as multi-sphere clumps, one thread, at the scale's softened
# modulus with the cohesion scaling on (the default). GA at the standard scale is its own section
# (spread_ga). SCALE=quick runs the same table at the quick scale (minutes) to check the script;
# SPREAD_OUT keeps the summaries (a stopped table goes on from them; default: the record of
# finished runs of the standard table over seeds, bench/results/runs/spread_standard_seeds/, at
# the standard scale); PRESETS picks the runs (`NAME#S`: seed S; `NAME+on`: electrostatics on;
# `NAME@E`: E_sim = E Pa).
source "$(dirname "$0")/_lib.bash"
SCALE=${SCALE:-standard}
PRESETS=${PRESETS:-"prep p-size p-friction p-cohesion"}
TITLE=${TITLE:-"Spreading at the $SCALE scale"}
cargo build --release --example spread_table >&2
echo "## $TITLE"
echo
echo "\`RAYON_NUM_THREADS=1 cargo run --release --example spread_table -- $SCALE OUT $PRESETS\`"
echo "(\`NAME#S\`: seed S; \`NAME+on\`: electrostatics on; \`NAME@E\`: E_sim = E Pa; each run is"
echo "\`tribospread spread --preset NAME --scale $SCALE --json\`, its summary in \`OUT/NAME.json\`;"
echo "the scale's softened modulus with the cohesion scaling on, as every run by default; paper"
echo "values in brackets: packing from the paper's simulation (sim) or experiment (exp))."
echo
# shellcheck disable=SC2086
if [ "$SCALE" = standard ]; then
  SPREAD_OUT=${SPREAD_OUT:-$ROOT/bench/results/runs/spread_standard_seeds}
  mkdir -p "$SPREAD_OUT"
fi
RAYON_NUM_THREADS=1 "$ROOT/target/release/examples/spread_table" "$SCALE" "${SPREAD_OUT:-$WORK/spread}" $PRESETS
