#!/usr/bin/env bash
# The paper's simulated table (PREP and its four virtual powders, and GA) laid on the bare plate
# from an ample pile: each preset with its clumps at the quick scale, the travel 5 mm, a pile of
# 3x the scale's bodies (insertion box 1.6 × 0.5 × 6.6 mm, 40 ms settling) and the packing window
# beyond the initial pile's footprint (`[measure] window_start_frac = 0.48`, `window_end_frac =
# 0.1`: 2.9–5.0 mm), the set-up of the largest-but-one pile of bench/spread_supply.sh; each
# `tribospread spread --scenario P.toml --seed S --json`, one thread per run. Prints a Markdown
# table per run and, per preset, mean ± sd against the paper's simulated packing (the summary's
# `paper.packing_density_pct_sim`) and the order of the presets by packing.
#
# usage: bench/spread_presets_supply.sh   (PRESETS="prep p-size p-shape p-friction p-cohesion"
#                                          SEEDS="1 2" BIN=target/release/tribospread OUT=folder;
#                                          a valid summary already in OUT is reused; TABLE_ONLY=1
#                                          runs nothing and tabulates what OUT holds; KEEP=folder
#                                          the record of finished runs, bench/_variants.bash;
#                                          COHESION_SCALING=washino_limits (or off) sets
#                                          `[domain] cohesion_scaling` in every scenario,
#                                          default: the presets' own, washino;
#                                          SIM_E=Pa sets `[domain] sim_youngs_modulus_pa`,
#                                          default: the scale's, 5 MPa)
# Cost, one core: 4–8 min per run, 20–25 min for P-shape and GA with their clumps.
# With GA and PREP both run, a line gives GA − PREP against the measured difference.
set -uo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2 || exit 2
  BIN=target/release/tribospread
fi
PRESETS=${PRESETS:-"prep p-size p-shape p-friction p-cohesion"}
SEEDS=${SEEDS:-"1 2"}
OUT=${OUT:-$(mktemp -d)}
COHESION_SCALING=${COHESION_SCALING:-}
SIM_E=${SIM_E:-}
mkdir -p "$OUT"
scaling_key=""
[ -n "$COHESION_SCALING" ] && scaling_key="cohesion_scaling = \"$COHESION_SCALING\""
modulus_key=""
[ -n "$SIM_E" ] && modulus_key="sim_youngs_modulus_pa = $SIM_E"
source bench/_variants.bash
failed=0
reused=()
missing=()
for p in $PRESETS; do
  cat >"$OUT/$p.toml" <<TOML
preset = "$p"
scale = "quick"
[domain]
travel_m = 0.005
pile_particles = 4500
pile_height_m = 0.0066
settle_time_s = 0.04
$scaling_key
$modulus_key
[measure]
window_start_frac = 0.48
window_end_frac = 0.1
TOML
  for s in $SEEDS; do
    run_variant "$OUT/$p.toml" "$OUT/$p-s$s" "$s"
  done
done
echo "| preset | seed | packing (%) | packing per sub-window along the travel (%) | pile left (mg of inserted) | Sa (µm) | avalanche (°) | mass flow (µg per bin) | F_c-90 (µN) | wall time (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for p in $PRESETS; do
  for s in $SEEDS; do
    summary_row "$OUT/$p-s$s" "| $p | $s |" " | | | | | | | |" \
      '"| \($v) | \($s) | \(.packing_density_pct | f(1)) | \(.definitions.packing_subwindow_pct | map(f(1)) | join(", ")) | \(.mass_balance.pile_mg | f(2)) of \(.mass_balance.inserted_mg | f(2)) | \(.sa_um | f(1)) | \(.avalanche_angle_deg | f(1)) | \(.mass_flow_mean_ug | f(1)) | \(.fc90_uN | f(2)) | \(.wall_time_s | f(0)) |"' \
      --arg v "$p" --arg s "$s"
  done
done
reused_note
# `asked KEY VALUE JQ UNIT`: the value asked for beside the values the finished runs' summaries hold
asked() {
  [ -n "$2" ] || return 0
  local got
  got=$(for p in $PRESETS; do for s in $SEEDS; do
    valid_summary "$OUT/$p-s$s.json" && jq -r "$3" "$OUT/$p-s$s.json"
  done; done | sort | uniq -c | awk -v u="$4" '{printf "%s%s%s (%d runs)", (NR > 1 ? ", " : ""), $2, u, $1}')
  echo
  echo "$1 asked for: $2$4; in the runs' summaries: ${got:-none finished}."
}
asked "Cohesion scaling" "$COHESION_SCALING" '.cohesion_scaling.law' ""
asked "Softened modulus" "$SIM_E" '.setup.youngs_modulus_simulated_Pa' " Pa"
if [ ${#missing[@]} -gt 0 ]; then
  echo
  echo "Not run (TABLE_ONLY): ${missing[*]}."
fi
echo
echo "| preset | seeds | packing (%) mean ± sd | the paper's simulation (%) | this − paper (points) | measured (%) |"
echo "|---|---|---|---|---|---|"
python3 - "$OUT" "$PWD/bench" "$PRESETS" $SEEDS <<'PY'
import os, sys
out, presets, seeds = sys.argv[1], sys.argv[3].split(), sys.argv[4:]
sys.path.insert(0, sys.argv[2])
from variant_runs import change, ms, order_line, runs
rows = []
packing, exp = {}, {}
for p in presets:
    r = runs(out, p, seeds)
    if not r:
        err = [f"{out}/{p}-s{s}.err" for s in seeds]
        err = any(os.path.exists(f) and os.path.getsize(f) > 0 for f in err)
        print(f"| {p} | 0 | {'failed' if err or not os.environ.get('TABLE_ONLY') else 'not run'} | | | |")
        continue
    packing[p] = [j["packing_density_pct"] for j in r]
    m, sd, n = ms(packing[p])
    values = r[0].get("paper") or {}
    paper = values.get("packing_density_pct_sim")
    measured = exp[p] = values.get("packing_density_pct_exp")
    d = "–" if paper is None else f"{m - paper:+.1f}"
    sdt = f" ± {sd:.1f}" if n > 1 else ""
    print(f"| {p} | {n} | {m:.1f}{sdt} | {'–' if paper is None else paper} | {d} | {'–' if measured is None else measured} |")
    if paper is not None:
        rows.append((p, m, paper))
print()
# each powder against PREP, beside the same difference in the paper's powder beds (GA) or in its
# simulation (the virtual powders)
sim = {p: m for p, _, m in rows}
for p in presets:
    if p == "prep" or p not in packing or "prep" not in packing:
        continue
    if p == "ga":
        name, e = "GA", "" if None in (exp["ga"], exp["prep"]) else (
            f"; measured {exp['ga']} − {exp['prep']} = {exp['ga'] - exp['prep']:+.1f} points (the paper's powder beds)")
    else:
        name, e = p, "" if p not in sim or "prep" not in sim else (
            f"; the paper's simulation {sim[p]} − {sim['prep']} = {sim[p] - sim['prep']:+.1f} points")
    print(f"{name} − PREP: {change(packing[p], packing['prep'])} points here (± its standard error){e}.")
    print()
if len(rows) > 1:
    print(order_line(rows))
PY
exit $failed
