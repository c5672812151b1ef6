#!/usr/bin/env bash
# How far the choice of the multipole near-field kernels moves a spreading run with electrostatics:
# the 200-sphere set-up data/spread/scenarios/tiny_spheres.toml with `[electrostatics] mode =
# "on"` and each `field_kernel` (the same field to round-off), the same seed, one thread per
# run; a Markdown table of packing, Sa and the particles' mean q/m per kernel, beside the default
# kernels at two more seeds (the seed scatter) and at the same seed again (the run is
# deterministic: identical bits).
#
# usage: bench/spread_field_kernels.sh   (BIN=target/release/tribospread OUT=folder)
# Cost, one core: about 10 s per run, eight runs.
set -uo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2 || exit 2
  BIN=target/release/tribospread
fi
OUT=${OUT:-$(mktemp -d)}
mkdir -p "$OUT"
KERNELS="auto portable one-sided portable-one-sided four-wide"
failed=0
scenario() {
  sed -n '/^preset/,$p' data/spread/scenarios/tiny_spheres.toml
  printf '\n[electrostatics]\nmode = "on"\nfield_kernel = "%s"\n' "$1"
}
# NAME KERNEL SEED: one run into OUT/NAME.json
run() {
  scenario "$2" >"$OUT/$1.toml"
  RAYON_NUM_THREADS=1 "$BIN" spread --scenario "$OUT/$1.toml" --seed "$3" --json \
    >"$OUT/$1.json" 2>"$OUT/$1.err" || {
    failed=1
    echo "$1: $(tail -n 1 "$OUT/$1.err")" >&2
  }
}
for k in $KERNELS; do
  run "$k" "$k" 7
done
run auto-seed8 auto 8
run auto-seed9 auto 9
run auto-again auto 7
echo "| run | kernels in the run's summary | seed | packing (%) | Sa (µm) | mean q/m (µC/kg) | mass flow (µg per bin) |"
echo "|---|---|---|---|---|---|---|"
for k in $KERNELS auto-seed8 auto-seed9 auto-again; do
  f="$OUT/$k.json"
  if [ -s "$f" ]; then
    jq -r --arg k "$k" '"| \($k) | \(.electrostatics_detail.field_kernel) | \(.seed) | \(.packing_density_pct * 100 | round / 100) | \(.sa_um * 10 | round / 10) | \(.charge_q_per_m.mean_C_per_kg * 1e9 | round / 1000) | \(.mass_flow_mean_ug * 100 | round / 100) |"' "$f"
  else
    echo "| $k | failed | | | | | |"
  fi
done
echo
if cmp -s <(jq -S 'del(.wall_time_s, .electrostatics_detail.charge_stage_s, .electrostatics_detail.field_stage_s)' "$OUT/auto.json") \
  <(jq -S 'del(.wall_time_s, .electrostatics_detail.charge_stage_s, .electrostatics_detail.field_stage_s)' "$OUT/auto-again.json"); then
  echo "auto run twice: the same summary to the last digit (timings aside)."
else
  echo "auto run twice: the summaries DIFFER (timings aside)."
  failed=1
fi
exit $failed
