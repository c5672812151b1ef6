#!/usr/bin/env bash
# Does the supply in front of the blade set the packing of the layer it lays on the bare plate:
# PREP (with its clumps) at one scale, the travel lengthened to TRAVEL_MM, the packing window
# moved beyond the initial pile's footprint (it starts 0.3 mm past the far end of the insertion
# box: the blade's rear starts at 0.5 mm and its 0.5 mm thick front at 1.0 mm, where the box
# begins), with the scale's pile and with piles of 2x, 3x and 4x as many bodies (the insertion box
# taller, the settling longer); each `tribospread spread --scenario V.toml --seed S --json`, one
# thread per run. Prints a Markdown table per run (packing, its sub-windows along the travel,
# the mass left in the pile, Sa, mass flow) and, per variant, mean ± sd and the change from the
# scale's pile.
#
# usage: bench/spread_supply.sh   (SCALE=quick TRAVEL_MM=5 SEEDS="1 2"
#                                  BIN=target/release/tribospread OUT=folder for the summaries;
#                                  a valid summary already in OUT is reused, so a stopped study
#                                  goes on)
# Cost, one core, quick scale: 5–10 min per run, the larger piles the longer.
set -uo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2 || exit 2
  BIN=target/release/tribospread
fi
SCALE=${SCALE:-quick}
SEEDS=${SEEDS:-"1 2"}
OUT=${OUT:-$(mktemp -d)}
mkdir -p "$OUT"
source bench/_variants.bash
# the scale's insertion box and pile, from a summary of the scale's own run
case $SCALE in
  quick) n0=1500 l0=1.6e-3 h0=2.2e-3 t0=0.02 ;;
  standard) n0=6000 l0=2.0e-3 h0=2.0e-3 t0=0.04 ;;
  *) echo "bench/spread_supply.sh: SCALE must be quick or standard, got $SCALE" >&2; exit 2 ;;
esac
TRAVEL_MM=${TRAVEL_MM:-5}
x2() { awk -v a="$1" -v k="$2" 'BEGIN {printf "%.6g", a * k}'; }
travel=$(x2 "$TRAVEL_MM" 1e-3)
# the window: from 0.3 mm past the insertion box (x = 1.0 mm + its length) to 10 % of the
# travel before the blade's final rear face, as fractions of the travel from its start at 0.5 mm
start=$(awk -v l="$l0" -v t="$travel" 'BEGIN {printf "%.6g", (0.5e-3 + l + 0.3e-3) / t}')
# variant: name, then its [domain] keys besides the travel
variants=("pile1|"
  "pile2|pile_particles = $((2 * n0))
pile_height_m = $(x2 "$h0" 2)
settle_time_s = $(x2 "$t0" 1.5)"
  "pile3|pile_particles = $((3 * n0))
pile_height_m = $(x2 "$h0" 3)
settle_time_s = $(x2 "$t0" 2)"
  "pile4|pile_particles = $((4 * n0))
pile_height_m = $(x2 "$h0" 4)
settle_time_s = $(x2 "$t0" 2.5)")
failed=0
reused=()
run_variants "preset = \"prep\"
scale = \"$SCALE\"
[domain]
travel_m = $travel" "[measure]
window_start_frac = $start
window_end_frac = 0.1"
echo "| pile | bodies | insertion box (mm) | seed | packing (%) | packing per sub-window along the travel (%) | pile left (mg of inserted) | Sa (µm) | mass flow (µg per bin) | wall time (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
variant_rows " | |" " | | | | | |" \
  '"| \($v) | \(.mass_balance.inserted) | \(.setup.pile_box_mm | map(tostring) | join(" × ")) | \($s) | \(.packing_density_pct | f(1)) | \(.definitions.packing_subwindow_pct | map(f(1)) | join(", ")) | \(.mass_balance.pile_mg | f(2)) of \(.mass_balance.inserted_mg | f(2)) | \(.sa_um | f(1)) | \(.mass_flow_mean_ug | f(1)) | \(.wall_time_s | f(0)) |"'
reused_note
echo
echo "| pile | seeds | packing (%) mean ± sd | change from the scale's pile (points) ± standard error | last sub-window − first (points) |"
echo "|---|---|---|---|---|"
python3 - "$OUT" "$PWD/bench" $SEEDS <<'PY'
import sys
out, seeds = sys.argv[1], sys.argv[3:]
sys.path.insert(0, sys.argv[2])
from variant_runs import change, ms, runs as runs_of
runs = lambda name: runs_of(out, name, seeds)
base = [j["packing_density_pct"] for j in runs("pile1")]
for name in ["pile1", "pile2", "pile3", "pile4"]:
    r = runs(name)
    m, sd, n = ms([j["packing_density_pct"] for j in r])
    if n == 0:
        print(f"| {name} | 0 | failed | | |")
        continue
    trend = ms([j["definitions"]["packing_subwindow_pct"][-1] - j["definitions"]["packing_subwindow_pct"][0] for j in r])[0]
    d = "–" if name == "pile1" or not base else change([j["packing_density_pct"] for j in r], base)
    sdt = f" ± {sd:.1f}" if n > 1 else ""
    print(f"| {name} | {n} | {m:.1f}{sdt} | {d} | {trend:+.1f} |")
PY
exit $failed
