#!/usr/bin/env bash
# The error of holding the field stage's slow parts on the peer bed of ../shared/bench/dem-peer/
# (10,000 SS304 spheres, bench/dem/peer_10k.toml) with the charge and field of bench/dem_field.sh's
# case conductor_field (GA's film, bipolar 1e-5 C/kg, one thread, STEPS=290: the last step 40
# steps after the last field evaluation, inside a hold, not at a refresh): the field of the
# other charges held for `[field] update_every` = 50 steps (the default), and the induced dipoles
# held over `[field.conductors] dipole_every` = m of those evaluations, and the lean set (held,
# the network solve at `[charge] tolerance` = 1e-4, the dipoles within 1 largest diameter; and
# each of the two alone; and a dipole range of 1.9 instead of 2 diameters, which shows how far
# any change of the dipole force carries over the 290 steps), against the run that recomputes
# both every step (update_every = 1). Per case: the field stage's timer, its
# evaluations, and the charges and forces at the last step against the reference (RMS and
# largest difference over the RMS value).
# Then the truncation of the induced-dipole sum: the forces of the first step (RANGE_STEPS = 1:
# every case from the same configuration, so that the differences are the truncation alone) with
# `[field.conductors] dipole_range_diameters` = R (× the largest diameter) against R = RANGE_REF
# (default 5, the field's own cutoff: the dipoles feel every charge whose field they are induced
# by), with R = 0 (no induced dipoles) giving the size of the whole dipole force and a run
# without the field stage that of every electrostatic force; per case also the dipole–charge
# pairs summed.
#
# usage: bench/dem_conductor_hold.sh      (BIN=... to skip the build; DIPOLE_EVERY="1 2 3";
#                                          DIPOLE_RANGE="0 1 1.5 2 3 4", RANGE_REF=5,
#                                          RANGE_STEPS=1; RANGE_ONLY=1 runs the truncation
#                                          table alone)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
OUT="$ROOT/bench/out/dem_conductor_hold"
STEPS=${STEPS:-290}
DIPOLE_EVERY=${DIPOLE_EVERY:-"1 2 3"}
DIPOLE_RANGE=${DIPOLE_RANGE:-"0 1 1.5 2 3 4"}
RANGE_REF=${RANGE_REF:-5}
RANGE_STEPS=${RANGE_STEPS:-1}
mkdir -p "$OUT"
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2
  BIN="$ROOT/target/release/tribospread"
fi
case_toml() { # update_every (or none: no field stage) dipole_every [dipole_range_diameters [tolerance]]
  sed -e "s|file = \"../../../shared|file = \"$ROOT/../shared|" -e "s|^steps = .*|steps = $STEPS|" \
    "$ROOT/bench/dem/peer_10k.toml"
  printf '\n[charge]\ndc_resistivity_ohm_m = 5710.5\ninitial_q_per_m = 1e-5\ninitial_bipolar = true\n'
  printf 'model = "conductor"\nfilm_thickness_m = 18.9e-9\nfilm_permittivity = 12.0\n'
  [ -n "${4:-}" ] && printf 'tolerance = %s\n' "$4"
  [ "$1" = none ] && return 0
  printf '\n[field]\ncutoff_diameters = 5.0\nupdate_every = %s\n' "$1"
  printf '\n[field.conductors]\nfilm_thickness_m = 18.9e-9\nfilm_permittivity = 12.0\ndipole_every = %s\n' "$2"
  [ -n "${3:-}" ] && printf 'dipole_range_diameters = %s\n' "$3"
  true
}
run_case() {
  rm -rf "$OUT/out_$1"
  RAYON_NUM_THREADS=1 "$BIN" dem run "$OUT/$1.toml" --threads 1 --out "$OUT/out_$1" --json > "$OUT/$1.json"
}
if [ -z "${RANGE_ONLY:-}" ]; then
cases=""
case_toml 1 1 > "$OUT/ref.toml"
run_case ref
for m in $DIPOLE_EVERY; do
  case_toml 50 "$m" > "$OUT/d$m.toml"
  run_case "d$m"
  cases="$cases d$m"
done
# the lean set of bench/dem_field.sh (the network solve at tolerance 1e-4, the dipoles within
# 1 D_max), and each of its two changes alone
case_toml 50 1 "" 1e-4 > "$OUT/tol.toml"
case_toml 50 1 1 > "$OUT/rng.toml"
case_toml 50 1 1 1e-4 > "$OUT/lean.toml"
# and a 5 % shorter dipole range: how far any change of the dipole force carries over 290 steps
case_toml 50 1 1.9 > "$OUT/rng19.toml"
for c in tol rng lean rng19; do
  run_case "$c"
  cases="$cases $c"
done
python3 "$ROOT/bench/conductor_hold.py" hold "$OUT" "$STEPS" ref $cases
fi
echo
echo "Truncation of the induced-dipole sum (the forces of step $RANGE_STEPS from one configuration; against the range $RANGE_REF × D_max):"
echo
STEPS=$RANGE_STEPS
case_toml 50 1 "$RANGE_REF" > "$OUT/rref.toml"
run_case rref
case_toml none 1 > "$OUT/nofield.toml"
run_case nofield
cases=""
for r in $DIPOLE_RANGE; do
  case_toml 50 1 "$r" > "$OUT/r$r.toml"
  run_case "r$r"
  cases="$cases r$r"
done
python3 "$ROOT/bench/conductor_hold.py" range "$OUT" "$STEPS" rref $cases
