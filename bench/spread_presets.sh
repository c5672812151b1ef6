#!/usr/bin/env bash
# Every spreading preset runs: `tribospread spread --scenario P-S.toml --seed N --json` (the
# scenario holds only `preset = "P"` and `scale = "S"`, the same run as `--preset P --scale S`)
# for each preset × scale × seed, one after the other, one thread each, and a Markdown table of
# the outcome (ok, or the guard's or the set-up's one-line error), the particles, the time step,
# the packing, Sa, the pile's avalanche angle, the cohesion scaling factor and the wall time of
# each run; then per preset and scale the runs that finished and their packing, Sa and
# avalanche angle, mean ± sd over the seeds.
#
# usage: bench/spread_presets.sh
#   PRESETS="ga prep p-size p-shape p-friction p-cohesion"  SCALES="quick standard full"
#   SEEDS="1 2 3 4 5"  BIN=target/release/tribospread  OUT=folder for the summaries and errors
#   (a valid summary already in OUT is reused, so a stopped matrix goes on where it stopped;
#   KEEP=folder the record of finished runs and TABLE_ONLY=1 as in bench/_variants.bash)
# Cost, one run at a time: a quick run takes 1–4 CPU-minutes (GA, with the smallest clump
# members and so the smallest time step, the longest; 1–27 min of wall time on a 2-core machine
# shared at load 7–14), a standard run (4× the bodies, 2× the time) roughly 10× that, a full run
# (120,000 bodies) many hours; the whole matrix (6 presets × 3 scales × 5 seeds = 90 runs) is
# several days, its quick part (30 runs) 1–2 h unshared. Exit status: 1 when a run failed.
set -uo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2 || exit 2
  BIN=target/release/tribospread
fi
PRESETS=${PRESETS:-"ga prep p-size p-shape p-friction p-cohesion"}
SCALES=${SCALES:-"quick standard full"}
SEEDS=${SEEDS:-"1 2 3 4 5"}
OUT=${OUT:-$(mktemp -d)}
mkdir -p "$OUT"
source bench/_variants.bash
failed=0
reused=()
missing=()
for p in $PRESETS; do
  for s in $SCALES; do
    printf 'preset = "%s"\nscale = "%s"\n' "$p" "$s" >"$OUT/$p-$s.toml"
    for n in $SEEDS; do
      run_variant "$OUT/$p-$s.toml" "$OUT/$p-$s-s$n" "$n"
    done
  done
done
echo "| preset | scale | seed | outcome | bodies | dt (s) | packing (%) | Sa (µm) | avalanche (°) | γ_sim/γ | wall time (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for p in $PRESETS; do
  for s in $SCALES; do
    for n in $SEEDS; do
      summary_row "$OUT/$p-$s-s$n" "| $p | $s | $n |" " | | | | | | | |" \
        '(.setup.dt_s | (log10 | floor) as $e | "\(. / pow(10; $e) | f(2))e\($e)") as $dt |
         "| \($p) | \($s) | \($n) | ok | \(.n_particles) | \($dt) | \(.packing_density_pct | f(1)) | \(.sa_um | f(1)) | \(.avalanche_angle_deg | f(1)) | \(.cohesion_scaling.pairs[0].gamma_factor | f(4)) | \(.wall_time_s | f(0)) |"' \
        --arg p "$p" --arg s "$s" --arg n "$n"
    done
  done
done
reused_note
if [ ${#missing[@]} -gt 0 ]; then
  echo
  echo "Not run (TABLE_ONLY): ${missing[*]}."
fi
echo
echo "| preset | scale | runs finished | packing (%) mean ± sd | Sa (µm) mean ± sd | avalanche (°) mean ± sd |"
echo "|---|---|---|---|---|---|"
python3 - "$OUT" "$PWD/bench" "$PRESETS" "$SCALES" $SEEDS <<'PY'
import sys
out, presets, scales, seeds = sys.argv[1], sys.argv[3].split(), sys.argv[4].split(), sys.argv[5:]
sys.path.insert(0, sys.argv[2])
from variant_runs import mean_sd, runs
for p in presets:
    for s in scales:
        r = runs(out, f"{p}-{s}", seeds)
        cols = [mean_sd(r, k) for k in ("packing_density_pct", "sa_um", "avalanche_angle_deg")]
        print(f"| {p} | {s} | {len(r)} of {len(seeds)} | " + " | ".join(cols) + " |")
PY
exit $failed
