# Sourced by the spreading studies that run variants of one set-up over seeds
# (bench/spread_supply.sh): run-or-reuse of one run's summary.
#   valid_summary FILE       true when FILE is a spread summary with a packing density
#   run_variant TOML BASE S  `$BIN spread --scenario TOML --seed S --json` into BASE.json (its
#                            errors in BASE.err), one thread; a valid BASE.json is kept and
#                            "BASE-name#S" is added to the array `reused`; a failure sets
#                            failed=1 and prints the run's last error line
valid_summary() { [ -s "$1" ] && jq -e '.packing_density_pct' "$1" >/dev/null 2>&1; }
run_variant() {
  local toml=$1 base=$2 s=$3
  if valid_summary "$base.json"; then
    reused+=("$(basename "$base")")
    return 0
  fi
  RAYON_NUM_THREADS=1 "$BIN" spread --scenario "$toml" --seed "$s" --json \
    >"$base.json" 2>"$base.err" || {
    failed=1
    echo "$(basename "$base"): $(tail -n 1 "$base.err")" >&2
  }
}
