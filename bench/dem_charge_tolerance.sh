#!/usr/bin/env bash
# The conductor model's network solve against its tolerance, on the peer bed of
# ../shared/bench/dem-peer/ (10,000 SS304 spheres, bench/dem/peer_10k.toml) with the charge and
# field of bench/dem_field.sh's case conductor_field (GA's film, bipolar 1e-5 C/kg, one thread,
# STEPS=300): per tolerance of `[charge] tolerance`, the charge stage's timer, the CG iterations
# per step, and the charges and forces at the last step against a run at 1e-10 (RMS and largest
# difference over the RMS value).
#
# usage: bench/dem_charge_tolerance.sh      (BIN=... to skip the build; TOLERANCES="1e-4 1e-5 1e-6")
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
OUT="$ROOT/bench/out/dem_charge_tolerance"
STEPS=${STEPS:-300}
TOLERANCES=${TOLERANCES:-"1e-4 1e-5 1e-6"}
mkdir -p "$OUT"
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2
  BIN="$ROOT/target/release/tribospread"
fi
for t in 1e-10 $TOLERANCES; do
  {
    sed -e "s|file = \"../../../shared|file = \"$ROOT/../shared|" -e "s|^steps = .*|steps = $STEPS|" \
      "$ROOT/bench/dem/peer_10k.toml"
    printf '\n[charge]\ndc_resistivity_ohm_m = 5710.5\ninitial_q_per_m = 1e-5\ninitial_bipolar = true\n'
    printf 'model = "conductor"\nfilm_thickness_m = 18.9e-9\nfilm_permittivity = 12.0\ntolerance = %s\n' "$t"
    printf '\n[field]\ncutoff_diameters = 5.0\n\n[field.conductors]\nfilm_thickness_m = 18.9e-9\nfilm_permittivity = 12.0\n'
  } > "$OUT/tol_$t.toml"
  rm -rf "$OUT/out_$t"
  RAYON_NUM_THREADS=1 "$BIN" dem run "$OUT/tol_$t.toml" --out "$OUT/out_$t" --json > "$OUT/tol_$t.json"
done
python3 "$ROOT/bench/dem_charge_tolerance.py" "$OUT" "$STEPS" $TOLERANCES
