# Sourced by the spreading studies that run variants of one set-up over seeds
# (bench/spread_supply.sh, bench/spread_presets_supply.sh, bench/spread_ablation.sh,
# bench/spread_width.sh): run-or-reuse of one run's summary.
#   valid_summary FILE            true when FILE is a spread summary with a packing density
#   run_variant TOML BASE S [L]   `$BIN spread --scenario TOML --seed S --json` into BASE.json
#                                 (its errors in BASE.err), one thread. A valid BASE.json is
#                                 kept and its label L (default: BASE's name) is added to the
#                                 array `reused`; with TABLE_ONLY set nothing runs and a missing
#                                 summary's label goes to the array `missing`; a failure sets
#                                 failed=1 and prints "L: " and the run's last error line.
#                                 With KEEP set (a folder: the study's record of finished runs)
#                                 a summary missing from BASE's folder is taken from KEEP, and
#                                 a finished one is copied there.
valid_summary() { [ -s "$1" ] && jq -e '.packing_density_pct' "$1" >/dev/null 2>&1; }
keep_summary() {
  [ -n "${KEEP:-}" ] && valid_summary "$1" || return 0
  mkdir -p "$KEEP" && cp "$1" "$KEEP/"
}
run_variant() {
  local toml=$1 base=$2 s=$3 label=${4:-$(basename "$2")}
  local kept="${KEEP:-/nonexistent}/$(basename "$base").json"
  if ! valid_summary "$base.json" && valid_summary "$kept"; then
    cp "$kept" "$base.json"
  fi
  if valid_summary "$base.json"; then
    reused+=("$label")
    keep_summary "$base.json"
    return 0
  fi
  if [ -n "${TABLE_ONLY:-}" ]; then
    missing+=("$label")
    return 0
  fi
  RAYON_NUM_THREADS=1 "$BIN" spread --scenario "$toml" --seed "$s" --json \
    >"$base.json" 2>"$base.err" || {
    failed=1
    echo "$label: $(tail -n 1 "$base.err")" >&2
  }
  keep_summary "$base.json"
}
