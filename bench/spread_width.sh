#!/usr/bin/env bash
# Convergence of the spread layer with the bed width: PREP at the standard scale with periodic
# sides at several widths (the pile's particle count in proportion to the width, 6000 per mm),
# one thread per run, and a Markdown table of packing, Sa, coverage, mass flow per mm of width
# and F_c-90 per width: mean ± sample sd over the seeds.
#
# usage: bench/spread_width.sh   (WIDTHS_MM="0.5 1 2 4" SEEDS="1 2" PRESET=prep SIDES=periodic
#                                 BIN=target/release/tribospread OUT=folder for the summaries;
#                                 a valid summary already in OUT is reused; TABLE_ONLY=1 runs
#                                 nothing and tabulates what OUT holds, naming what is missing)
# Cost, one core: ≈ 6, 11, 23 and 45 min per seed at 0.5, 1, 2 and 4 mm.
set -uo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2 || exit 2
  BIN=target/release/tribospread
fi
WIDTHS_MM=${WIDTHS_MM:-"0.5 1 2 4"}
SEEDS=${SEEDS:-"1 2"}
PRESET=${PRESET:-prep}
SIDES=${SIDES:-periodic}
OUT=${OUT:-$(mktemp -d)}
mkdir -p "$OUT"
source bench/_variants.bash
failed=0
reused=()
missing=()
for w in $WIDTHS_MM; do
  n=$(awk -v w="$w" 'BEGIN {printf "%d", 6000 * w + 0.5}')
  cat >"$OUT/w$w.toml" <<TOML
preset = "$PRESET"
scale = "standard"
[domain]
width_m = $(awk -v w="$w" 'BEGIN {printf "%.6e", w * 1e-3}')
pile_particles = $n
[process]
sides = "$SIDES"
TOML
  for s in $SEEDS; do
    run_variant "$OUT/w$w.toml" "$OUT/w$w-s$s" "$s" "$w mm seed $s"
  done
done
echo "| width (mm) | sides | bodies | seeds | packing (%) | Sa (µm) | pore area (%) | mass flow per mm of width (µg per bin / mm) | F_c-90 (µN) | wall time per run (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for w in $WIDTHS_MM; do
  files=()
  for s in $SEEDS; do
    f="$OUT/w$w-s$s.json"
    valid_summary "$f" && files+=("$f")
  done
  none=failed
  [ -n "${TABLE_ONLY:-}" ] && none="not run"
  [ ${#files[@]} -eq 0 ] && { echo "| $w | $SIDES | – | 0 | $none | | | | | |"; continue; }
  jq -s -r --arg w "$w" --arg sides "$SIDES" '
    def ms(f): (map(f) | map(select(. != null))) as $v | ($v | length) as $n
      | if $n == 0 then "–" else ($v | add / $n) as $m
        | if $n > 1 then ($v | map((. - $m) * (. - $m)) | add / ($n - 1) | sqrt) as $sd
            | "\($m * 10 | round / 10) ± \($sd * 10 | round / 10)"
          else "\($m * 10 | round / 10)" end end;
    "| \($w) | \($sides) | \(.[0].n_particles) | \(length) | \(ms(.packing_density_pct)) | \(ms(.sa_um)) | \(ms(.pore_area_fraction * 100)) | \(ms(.mass_flow_mean_ug / ($w | tonumber))) | \(ms(.fc90_uN)) | \(ms(.wall_time_s)) |"' "${files[@]}"
done
if [ ${#reused[@]} -gt 0 ]; then
  echo
  echo "Read back from the summaries an earlier run of this script left in OUT (not re-run): $(printf '%s; ' "${reused[@]}" | sed 's/; $//')."
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo
  echo "Not run (TABLE_ONLY): $(printf '%s; ' "${missing[@]}" | sed 's/; $//')."
fi
exit $failed
