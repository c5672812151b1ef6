#!/usr/bin/env bash
# Electrostatics off against on at the standard scale: `tribospread spread --preset P --scale
# standard --seed S [--electrostatics on] --out OUT/P-MODE-S --json` for each powder, mode and seed,
# one thread per run, each run checkpointing to its folder every CHECKPOINT_S seconds of wall
# time; a run whose folder holds a checkpoint and no summary is resumed (`--resume`), so the study
# goes on across killed sessions and loses nothing. Prints a Markdown table per run and, per
# powder and measurement, the change on − off with its standard error and in units of the seed
# sd pooled over both modes.
#
# usage: bench/spread_electrostatics_standard.sh
#   (PRESETS="prep ga" SEEDS="1 2" BIN=target/release/tribospread OUT=folder, kept: the runs'
#    folders and summaries; CHECKPOINT_S=300; TABLE_ONLY=1 prints the table of what OUT holds
#    without running anything; KEEP=folder: the record of finished runs, each summary copied
#    there as it finishes and read back from there when OUT lacks it, so that a study spread
#    over machines whose OUT is lost loses no finished run)
# Cost, one core: PREP ≈ 10 min off and ≈ 40 min on (the conductor model's step) per seed, GA
# with its clumps ≈ 35 min off; the whole study is most of a day of CPU.
set -uo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2 || exit 2
  BIN=target/release/tribospread
fi
PRESETS=${PRESETS:-"prep ga"}
SEEDS=${SEEDS:-"1 2"}
OUT=${OUT:-$(mktemp -d)}
CHECKPOINT_S=${CHECKPOINT_S:-300}
KEEP=${KEEP:-}
mkdir -p "$OUT"
# valid_summary, and keep_summary (a finished run goes into the record KEEP)
source bench/_variants.bash
valid() { valid_summary "$1"; }
kept_runs=()
if [ -n "$KEEP" ]; then
  for p in $PRESETS; do
    for s in $SEEDS; do
      for mode in off on; do
        f="$p-$mode-$s.json"
        if ! valid "$OUT/$f" && valid "$KEEP/$f"; then
          cp "$KEEP/$f" "$OUT/$f"
          kept_runs+=("$p-$mode-$s")
        fi
      done
    done
  done
fi
failed=0
if [ -z "${TABLE_ONLY:-}" ]; then
  for p in $PRESETS; do
    for s in $SEEDS; do
      for mode in off on; do
        run="$OUT/$p-$mode-$s"
        valid "$run.json" && continue
        args=(spread --preset "$p" --scale standard --seed "$s" --json --out "$run"
          --checkpoint-every "$CHECKPOINT_S")
        [ "$mode" = on ] && args+=(--electrostatics on)
        [ -s "$run/spread.checkpoint" ] && args+=(--resume)
        RAYON_NUM_THREADS=1 "$BIN" "${args[@]}" >"$run.json" 2>"$run.err" ||
          { failed=1; echo "$p $mode seed $s: $(tail -n 1 "$run.err")" >&2; }
        keep_summary "$run.json"
      done
    done
  done
fi
echo "| powder | electrostatics | seed | packing (%) | Sa (µm) | avalanche (°) | mass flow (µg per bin) | F_c-90 (µN) | agglomerates | q/m mean ± sd (C/kg) | wall time (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for p in $PRESETS; do
  for mode in off on; do
    for s in $SEEDS; do
      f="$OUT/$p-$mode-$s.json"
      if valid "$f"; then
        jq -r --arg p "$p" --arg m "$mode" --arg s "$s" '
          def f(d): if . == null then "–" else (. * pow(10; d) | round / pow(10; d) | tostring) end;
          def g: if . == null then "–" else (. | tostring) end;
          "| \($p) | \($m) | \($s) | \(.packing_density_pct | f(1)) | \(.sa_um | f(1)) | \(.avalanche_angle_deg | f(1)) | \(.mass_flow_mean_ug | f(1)) | \(.fc90_uN | f(2)) | \(.agglomerates | g) | \(if .charge_q_per_m == null then "–" else "\(.charge_q_per_m.mean_C_per_kg * 1e9 | round / 1e9) ± \(.charge_q_per_m.sd_C_per_kg * 1e9 | round / 1e9)" end) | \(.wall_time_s | f(0)) |"' "$f"
      elif [ -s "$OUT/$p-$mode-$s/spread.checkpoint" ]; then
        echo "| $p | $mode | $s | not finished (checkpoint kept: resumes) | | | | | | | |"
      else
        echo "| $p | $mode | $s | not run | | | | | | | |"
      fi
    done
  done
done
for p in $PRESETS; do
  for s in $SEEDS; do
    for mode in off on; do keep_summary "$OUT/$p-$mode-$s.json"; done
  done
done
if [ ${#kept_runs[@]} -gt 0 ]; then
  echo
  echo "Read from the record of finished runs (\`${KEEP#"$PWD/"}\`; not re-run here): ${kept_runs[*]}."
fi
echo
echo "| powder | measurement | off: mean ± sd | on: mean ± sd | on − off ± standard error | (on − off) / pooled seed sd |"
echo "|---|---|---|---|---|---|"
python3 - "$OUT" "$PWD/bench" "$PRESETS" "$SEEDS" <<'PY'
import sys
out, presets, seeds = sys.argv[1], sys.argv[3].split(), sys.argv[4].split()
sys.path.insert(0, sys.argv[2])
from variant_runs import ms, pooled_change, runs
keys = [("packing_density_pct", "packing %"), ("sa_um", "Sa µm"), ("avalanche_angle_deg", "avalanche °"),
        ("mass_flow_mean_ug", "mass flow µg per bin"), ("fc90_uN", "F_c-90 µN"), ("agglomerates", "agglomerates")]
for p in presets:
    off, on = (runs(out, f"{p}-{mode}", seeds, "{name}-{seed}.json") for mode in ("off", "on"))
    if not off or not on:
        print(f"| {p} | – | {len(off)} off and {len(on)} on runs finished: no comparison yet | | |")
        continue
    for k, name in keys:
        a = [j[k] for j in off if j.get(k) is not None]
        b = [j[k] for j in on if j.get(k) is not None]
        if not a or not b:
            continue
        (m, sd, _), (mb, sdb, _) = ms(a), ms(b)
        d, se, z = pooled_change(a, b)
        f = lambda x, s: f"{x:.3g} ± {s:.2g}" if s == s else f"{x:.3g} (one seed)"
        print(f"| {p} | {name} | {f(m, sd)} | {f(mb, sdb)} | {d:+.3g} ± {se:.2g} | {z:+.2f} |")
PY
exit $failed
