#!/usr/bin/env bash
# The error of holding the field stage's slow parts on the peer bed of ../shared/bench/dem-peer/
# (10,000 SS304 spheres, bench/dem/peer_10k.toml) with the charge and field of bench/dem_field.sh's
# case conductor_field (GA's film, bipolar 1e-5 C/kg, one thread, STEPS=290: the last step 40
# steps after the last field evaluation, inside a hold, not at a refresh): the field of the
# other charges held for `[field] update_every` = 50 steps (the default), and the induced dipoles
# held over `[field.conductors] dipole_every` = m of those evaluations, against the run that
# recomputes both every step (update_every = 1). Per case: the field stage's timer, its
# evaluations, and the charges and forces at the last step against the reference (RMS and
# largest difference over the RMS value).
#
# usage: bench/dem_conductor_hold.sh      (BIN=... to skip the build; DIPOLE_EVERY="1 2 3")
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
OUT="$ROOT/bench/out/dem_conductor_hold"
STEPS=${STEPS:-290}
DIPOLE_EVERY=${DIPOLE_EVERY:-"1 2 3"}
mkdir -p "$OUT"
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2
  BIN="$ROOT/target/release/tribospread"
fi
case_toml() { # update_every dipole_every
  sed -e "s|file = \"../../../shared|file = \"$ROOT/../shared|" -e "s|^steps = .*|steps = $STEPS|" \
    "$ROOT/bench/dem/peer_10k.toml"
  printf '\n[charge]\ndc_resistivity_ohm_m = 5710.5\ninitial_q_per_m = 1e-5\ninitial_bipolar = true\n'
  printf 'model = "conductor"\nfilm_thickness_m = 18.9e-9\nfilm_permittivity = 12.0\n'
  printf '\n[field]\ncutoff_diameters = 5.0\nupdate_every = %s\n' "$1"
  printf '\n[field.conductors]\nfilm_thickness_m = 18.9e-9\nfilm_permittivity = 12.0\ndipole_every = %s\n' "$2"
}
cases="ref"
case_toml 1 1 > "$OUT/ref.toml"
for m in $DIPOLE_EVERY; do
  case_toml 50 "$m" > "$OUT/d$m.toml"
  cases="$cases d$m"
done
for c in $cases; do
  rm -rf "$OUT/out_$c"
  RAYON_NUM_THREADS=1 "$BIN" dem run "$OUT/$c.toml" --threads 1 --out "$OUT/out_$c" --json > "$OUT/$c.json"
done
python3 - "$OUT" "$STEPS" $cases <<'PY'
import base64, json, math, re, struct, sys
d, steps, cases = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
def array(c, name):
    with open(f"{d}/out_{c}/frames/particles_{steps:07d}.vtp") as f:
        text = f.read()
    raw = base64.b64decode(re.search(r'Name="%s"[^>]*>([^<]*)<' % name, text).group(1).strip())
    n = struct.unpack("<Q", raw[:8])[0]
    return struct.unpack("<%dd" % (n // 8), raw[8 : 8 + n])
def diff(a, b):
    rms = math.sqrt(sum(x * x for x in b) / len(b))
    return (math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)) / len(b)) / rms,
            max(abs(x - y) for x, y in zip(a, b)) / rms)
q0, f0, id0 = (array("ref", k) for k in ("charge_C", "force_N", "id"))
print("| case | field stage (s) | field evaluations | charge: RMS diff / RMS, max diff / RMS | force: RMS diff / RMS, max diff / RMS |")
print("|---|---|---|---|---|")
for c in cases:
    s = json.load(open(f"{d}/{c}.json"))
    name = "update_every = 1 (reference)" if c == "ref" else f"update_every = 50, dipole_every = {c[1:]}"
    row = f"| {name} | {s['stage_time_s']['field']:.3f} | {s['field']['evaluations']} |"
    if c == "ref":
        print(row + " (reference) | (reference) |")
        continue
    assert array(c, "id") == id0, "particle order differs from the reference run"
    qr, qm = diff(array(c, "charge_C"), q0)
    fr, fm = diff(array(c, "force_N"), f0)
    print(row + f" {qr:.2e}, {qm:.2e} | {fr:.2e}, {fm:.2e} |")
PY
