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
#                                 a finished one is copied there; a failed run's BASE.err is
#                                 kept there too, and read back under TABLE_ONLY (a run that is
#                                 run again replaces it).
#   summary_row BASE LEAD PAD JQ [JQ_ARGS...]
#                                 one table row from BASE.json: the jq filter JQ (the rounding
#                                 f(d), d decimals or "–" for null, is defined for it; JQ_ARGS
#                                 such as --arg v NAME go to jq), or, without a valid summary,
#                                 "LEAD failed: " and the last line of BASE.err (a run that
#                                 failed) or "LEAD not run" (TABLE_ONLY, no error kept), then PAD
#                                 (the row's empty cells)
#   reused_note                   the note naming the runs read back rather than run (`reused`)
#   run_variants HEAD TAIL [SEP]  each variant "NAME|TOML" of the array `variants`: writes
#                                 OUT/NAME.toml (the lines HEAD, the variant's TOML, the lines
#                                 TAIL) and runs it for each seed S of SEEDS into OUT/NAME-sS
#                                 (run_variant; label NAMESEPS with SEP given, else NAME-sS)
#   variant_rows CELLS PAD JQ     summary_row of each variant and seed in that order, its LEAD
#                                 "| NAME |CELLS S |" (CELLS: the empty cells between the two)
#                                 and the jq variables $v = NAME, $s = S
valid_summary() { [ -s "$1" ] && jq -e '.packing_density_pct' "$1" >/dev/null 2>&1; }
keep_summary() {
  [ -n "${KEEP:-}" ] && valid_summary "$1" || return 0
  mkdir -p "$KEEP" && cp "$1" "$KEEP/" && rm -f "$KEEP/$(basename "$1" .json).err"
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
    local kept_err="${KEEP:-/nonexistent}/$(basename "$base").err"
    if [ ! -s "$base.err" ] && [ -s "$kept_err" ]; then
      cp "$kept_err" "$base.err"
    fi
    [ -s "$base.err" ] || missing+=("$label")
    return 0
  fi
  RAYON_NUM_THREADS=1 "$BIN" spread --scenario "$toml" --seed "$s" --json \
    >"$base.json" 2>"$base.err" || {
    failed=1
    echo "$label: $(tail -n 1 "$base.err")" >&2
    [ -n "${KEEP:-}" ] && mkdir -p "$KEEP" && cp "$base.err" "$KEEP/"
  }
  keep_summary "$base.json"
}
summary_row() {
  local base=$1 lead=$2 pad=$3 filter=$4
  shift 4
  if valid_summary "$base.json"; then
    jq -r "$@" 'def f(d): if . == null then "–" else (. * pow(10; d) | round / pow(10; d) | tostring) end; '"$filter" "$base.json"
  elif [ -n "${TABLE_ONLY:-}" ] && [ ! -s "$base.err" ]; then
    echo "$lead not run$pad"
  else
    local msg cause
    msg=$(tail -n 1 "$base.err" 2>/dev/null | tr '|' '/')
    # a long error keeps its head and the engine's diagnosis of the cause
    cause=$(sed -n 's/.*likely cause: \([^(;]*\).*/\1/p' <<<"$msg" | sed 's/ *$//')
    if [ ${#msg} -gt 200 ] && [ -n "$cause" ]; then
      local at
      at=$(grep -o 't = [0-9.e+-]* [a-z]*s)$' <<<"$msg" | tr -d ')')
      msg="$(cut -c1-120 <<<"$msg") … likely cause: $cause${at:+ ($at)}"
    else
      msg=$(cut -c1-200 <<<"$msg")
    fi
    echo "$lead failed: $msg$pad"
  fi
}

reused_note() {
  [ ${#reused[@]} -gt 0 ] || return 0
  echo
  echo "Read back from the summaries an earlier run of this script left in OUT${KEEP:+ or in its record of finished runs}, not re-run: ${reused[*]}."
}

run_variants() {
  local head=$1 tail=$2 sep=${3:-} v name s
  for v in "${variants[@]}"; do
    name=${v%%|*}
    {
      [ -n "$head" ] && echo "$head"
      echo "${v#*|}"
      [ -n "$tail" ] && echo "$tail"
    } >"$OUT/$name.toml"
    for s in $SEEDS; do
      if [ -n "$sep" ]; then
        run_variant "$OUT/$name.toml" "$OUT/$name-s$s" "$s" "$name$sep$s"
      else
        run_variant "$OUT/$name.toml" "$OUT/$name-s$s" "$s"
      fi
    done
  done
}

variant_rows() {
  local cells=$1 pad=$2 filter=$3 v name s
  for v in "${variants[@]}"; do
    name=${v%%|*}
    for s in $SEEDS; do
      summary_row "$OUT/$name-s$s" "| $name |$cells $s |" "$pad" "$filter" --arg v "$name" --arg s "$s"
    done
  done
}
