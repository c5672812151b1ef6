#!/usr/bin/env bash
# Every spreading preset at the quick scale, seeds 1–5 (30 runs, about an hour of one CPU in
# release; the finished runs' summaries are kept in bench/results/runs/spread_presets/ and read
# back from there); SCALES and SEEDS widen or narrow it (bench/spread_presets.sh gives the cost
# of the full matrix).
source "$(dirname "$0")/_lib.bash"
SCALES=${SCALES:-quick}
SEEDS=${SEEDS:-"1 2 3 4 5"}
echo "## Every spreading preset runs"
echo
echo "\`SCALES=\"$SCALES\" SEEDS=\"$SEEDS\" BIN=target/release/tribospread bash bench/spread_presets.sh\`"
echo "(each row is \`tribospread spread --scenario P-S.toml --seed N --json\` with only \`preset\` and"
echo "\`scale\` in the file, the run of \`--preset P --scale S\`, one thread; outcome"
echo "\"ok\" or the run's one-line error; γ_sim/γ the particle–particle cohesion scaling at the"
echo "softened modulus; the wall time is the run's own; the last table the seeds of each preset"
echo "and scale together; KEEP is the record of finished runs):"
echo
SCALES="$SCALES" SEEDS="$SEEDS" BIN="$BIN" OUT="${PRESETS_OUT:-$WORK/presets}" \
  KEEP="$ROOT/bench/results/runs/spread_presets" bash "$ROOT/bench/spread_presets.sh"
