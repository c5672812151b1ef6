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
#    without running anything)
# Cost, one core: PREP ≈ 25 min off and ≈ 1 h on (the conductor model's step) per seed, GA with
# its clumps several hours per run; the whole study is a day of CPU.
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
mkdir -p "$OUT"
valid() { [ -s "$1" ] && jq -e '.packing_density_pct' "$1" >/dev/null 2>&1; }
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
echo
echo "| powder | measurement | off: mean ± sd | on: mean ± sd | on − off ± standard error | (on − off) / pooled seed sd |"
echo "|---|---|---|---|---|---|"
python3 - "$OUT" "$PRESETS" "$SEEDS" <<'PY'
import json, math, os, sys
out, presets, seeds = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
keys = [("packing_density_pct", "packing %"), ("sa_um", "Sa µm"), ("avalanche_angle_deg", "avalanche °"),
        ("mass_flow_mean_ug", "mass flow µg per bin"), ("fc90_uN", "F_c-90 µN"), ("agglomerates", "agglomerates")]
def load(p, mode):
    r = []
    for s in seeds:
        try:
            j = json.load(open(os.path.join(out, f"{p}-{mode}-{s}.json")))
            if j.get("packing_density_pct") is not None:
                r.append(j)
        except (OSError, ValueError):
            pass
    return r
for p in presets:
    off, on = load(p, "off"), load(p, "on")
    if not off or not on:
        print(f"| {p} | – | {len(off)} off and {len(on)} on runs finished: no comparison yet | | |")
        continue
    for k, name in keys:
        a = [j[k] for j in off if j.get(k) is not None]
        b = [j[k] for j in on if j.get(k) is not None]
        if not a or not b:
            continue
        def msd(v):
            m = sum(v) / len(v)
            return m, (math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan"))
        (m, sd), (mb, sdb) = msd(a), msd(b)
        # the seed scatter pooled over both modes (two seeds alone can agree by chance)
        dof = (len(a) - 1) + (len(b) - 1)
        pooled = math.sqrt(((len(a) - 1) * (sd if len(a) > 1 else 0) ** 2 + (len(b) - 1) * (sdb if len(b) > 1 else 0) ** 2) / dof) if dof > 0 else float("nan")
        se = pooled * math.sqrt(1 / len(a) + 1 / len(b)) if dof > 0 else float("nan")
        z = (mb - m) / pooled if pooled > 0 else float("nan")
        f = lambda x, s: f"{x:.3g} ± {s:.2g}" if s == s else f"{x:.3g} (one seed)"
        print(f"| {p} | {name} | {f(m, sd)} | {f(mb, sdb)} | {mb - m:+.3g} ± {se:.2g} | {z:+.2f} |")
PY
exit $failed
