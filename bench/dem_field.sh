#!/usr/bin/env bash
# Cost of the charge and field stages relative to the contact-only step, on the peer bed of
# ../shared/bench/dem-peer/ (10,000 polydisperse SS304 spheres, bench/dem/peer_10k.toml), one
# thread. Every particle starts at a random-sign 1e-5 C/kg; GA resistivity, grounded floor.
# Cases (5 D_max cutoff):
#   contact_only        no charge, no field
#   charge              + charge stage
#   charge_field        + charge + field at their defaults (the goal: under 1.5x contact_only)
#   conductor_field     + charge (model = "conductor", GA's film) + field with [field.conductors]
#   conductor_field_d2  the same, the induced dipoles recomputed at every 2nd field evaluation
#                       ([field.conductors] dipole_every = 2; their error: bench/dem_conductor_hold.sh)
#   conductor_field_lean  conductor_field with the network solve at [charge] tolerance = 1e-4
#                       and the induced dipoles within 1 largest diameter
#                       ([field.conductors] dipole_range_diameters = 1): errors below the field
#                       holding's (bench/dem_charge_tolerance.sh, bench/dem_conductor_hold.sh)
#   charge_field_r10    + charge + field, relaxation every 10 steps ([charge] relax_every = 10)
#   charge_field_k1     + charge + field (multipole) recomputed every step
#   charge_direct_k1    + charge + field, direct sum, every step (the reference method)
#   charge_direct_k50   + charge + field, direct sum, held 50 steps (the previous default)
# Printed per case (best of REPEAT=3 runs; the first three cases interleaved): particle-steps/s,
# the step cost relative to contact_only (cost_x, the figure of the goal), the same without the
# charge stage's timer (cost_x_nc: contact + field alone, but the charge stage's per-contact pass
# inside the pair loop stays in), in_run_x = the case's stage timers summed over its own
# contact + neighbour + integration timers (in_run_f: the same with the field stage only; immune
# to load changes between runs, but the fused charge pass counts as contact time there), and the
# stage timers (s) of `dem run --json`. Last lines: default_cost_ratio=X (charge_field / contact_only)
# and default_field_cost_ratio=Y (charge_field without its charge timer / contact_only).
#
# usage: bench/dem_field.sh          (STEPS=300 to change; BIN=... to skip the build;
#        CASES="contact_only conductor_field" to run only those cases, contact_only always runs)
#        MODE=cpu BIN=... [BEFORE=other-binary] bench/dem_field.sh
#   the CPU-seconds measure instead: user CPU of a STEPS-step run minus that of a 1-step run
#   (setup removed), median of REPEAT=3, cases (and the two binaries) interleaved; prints per
#   binary and case the CPU s and its ratio to contact_only. Cases: contact_only, charge,
#   charge_field (defaults: the pairwise relaxation at this dt/tau = 0.55), charge_field_net
#   (solver = "network": backward Euler by warm-started CG at tolerance 1e-6, the former
#   default), charge_field_r10 (relax_every = 10: a window of 5.5 tau, network), held and held_field (initial charges held: no contact charging, an
#   insulating film; their difference is the field stage's own cost); a binary that refuses a
#   case's keys prints "-".
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
OUT="$ROOT/bench/out/dem_field"
STEPS=${STEPS:-300}
mkdir -p "$OUT"
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2
  BIN="$ROOT/target/release/tribospread"
fi

base() {
  sed -e "s|file = \"../../../shared|file = \"$ROOT/../shared|" -e "s|^steps = .*|steps = $STEPS|" \
    "$ROOT/bench/dem/peer_10k.toml"
}
charge='
[charge]
dc_resistivity_ohm_m = 5710.5
initial_q_per_m = 1e-5
initial_bipolar = true
'
field() { printf '\n[field]\ncutoff_diameters = 5.0\n%s\n' "$1"; }
base > "$OUT/contact_only.toml"
{ base; echo "$charge"; } > "$OUT/charge.toml"
{ base; echo "$charge"; field ""; } > "$OUT/charge_field.toml"
{ base; echo "$charge"; field "update_every = 1"; } > "$OUT/charge_field_k1.toml"
{ base; echo "$charge"; echo "relax_every = 10"; field ""; } > "$OUT/charge_field_r10.toml"
# metal cores: the conductor charge model and the near field of conductors (GA's film)
conductor=$'model = "conductor"\nfilm_thickness_m = 18.9e-9\nfilm_permittivity = 12.0'
conductor_field=$'\n[field.conductors]\nfilm_thickness_m = 18.9e-9\nfilm_permittivity = 12.0'
{ base; echo "$charge"; echo "$conductor"; field ""; echo "$conductor_field"; } > "$OUT/conductor_field.toml"
{ base; echo "$charge"; echo "$conductor"; field ""; echo "$conductor_field"; echo "dipole_every = 2"; } > "$OUT/conductor_field_d2.toml"
{ base; echo "$charge"; echo "$conductor"; echo "tolerance = 1e-4"; field ""; echo "$conductor_field"; echo "dipole_range_diameters = 1"; } > "$OUT/conductor_field_lean.toml"
{ base | sed -e "s|^steps = .*|steps = 60|"; echo "$charge"; field $'update_every = 1\nmethod = "direct"'; } > "$OUT/charge_direct_k1.toml"
{ base; echo "$charge"; field $'update_every = 50\nmethod = "direct"'; } > "$OUT/charge_direct_k50.toml"

if [ "${MODE:-}" = cpu ]; then
  { base; echo "$charge"; field ""; } > "$OUT/charge_field.toml"
  { base; echo "$charge"; echo 'solver = "network"'; field ""; } > "$OUT/charge_field_net.toml"
  { base; echo "$charge"; echo "relax_every = 10"; field ""; } > "$OUT/charge_field_r10.toml"
  # held charges: the charge stage with nothing to do (no contact charging, an insulating film),
  # so that held_field - held is the field stage's own cost
  held=$'\n[charge]\ndc_resistivity_ohm_m = 1e30\ncharging = false\ninitial_q_per_m = 1e-5\ninitial_bipolar = true\n'
  { base; echo "$held"; } > "$OUT/held.toml"
  { base; echo "$held"; field ""; } > "$OUT/held_field.toml"
  cases="contact_only charge charge_field charge_field_net charge_field_r10 conductor_field held held_field"
  for c in $cases; do sed -e "s|^steps = .*|steps = 1|" "$OUT/$c.toml" > "$OUT/${c}_s1.toml"; done
  bins="$BIN ${BEFORE:-}"
  : > "$OUT/cpu.txt"
  for _ in $(seq "${REPEAT:-3}"); do
    for b in $bins; do
      for c in $cases; do
        for t in "$c" "${c}_s1"; do
          if /usr/bin/time -f %U -o "$OUT/time.txt" "$b" dem run "$OUT/$t.toml" --threads 1 --json --out "$OUT/run" > /dev/null 2>&1; then
            echo "$b $t $(tail -n 1 "$OUT/time.txt")" >> "$OUT/cpu.txt"
          fi
        done
      done
    done
  done
  python3 - "$OUT/cpu.txt" $cases <<'PY'
import sys, statistics
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
cases = sys.argv[2:]
bins = list(dict.fromkeys(r[0] for r in rows))
for b in bins:
    def cpu(c):
        full = [float(r[2]) for r in rows if r[0] == b and r[1] == c]
        one = [float(r[2]) for r in rows if r[0] == b and r[1] == c + "_s1"]
        if not full or not one:
            return None
        return statistics.median(full) - statistics.median(one)
    ref = cpu("contact_only")
    print(f"binary {b}")
    print(f"{'case':<18} {'cpu_s':>8} {'x_contact':>10}")
    for c in cases:
        v = cpu(c)
        if v is None:
            print(f"{c:<18} {'-':>8} {'-':>10}")
        else:
            print(f"{c:<18} {v:8.3f} {v / ref:10.3f}")
PY
  exit 0
fi

# best of REPEAT runs (the fastest: on a shared machine the others were slowed by neighbours).
# contact_only, charge and charge_field are run interleaved (one of each per round), so that a
# change of the machine's load between runs biases their ratios less.
REPEAT=${REPEAT:-3}
CASES=${CASES:-all}
want() { [ "$CASES" = all ] || [ "$1" = contact_only ] || [[ " $CASES " == *" $1 "* ]]; }
summ='import json,sys
best=None
for line in sys.stdin:
    if not line.strip(): continue
    d=json.loads(line); t=d["stage_time_s"]
    row=(d["particle_steps_per_s"], d["wall_time_s"], t["contact"], t["neighbor"], t["integrate"], t["field"], t["charge"])
    if best is None or row[0] > best[0]: best=row
print(*best)'
run() {
  for _ in $(seq "$2"); do "$BIN" dem run "$1" --threads 1 --json --out "$OUT/run" | python3 -c 'import json,sys; print(json.dumps(json.load(sys.stdin)))'; done
}
: > "$OUT/contact_only.jsonl"; : > "$OUT/charge.jsonl"; : > "$OUT/charge_field.jsonl"
for _ in $(seq "$REPEAT"); do
  for c in contact_only charge charge_field; do
    if want "$c"; then run "$OUT/$c.toml" 1 >> "$OUT/$c.jsonl"; fi
  done
done
read -r ref w0 c0 n0 i0 f0 q0 < <(python3 -c "$summ" < "$OUT/contact_only.jsonl")
fmt='%-20s %14s %7s %8s %7s %7s %9s %9s %9s %9s %9s\n'
row='%-20s %14.4g %7.3f %8.3f %7.3f %7.3f %9.3f %9.3f %9.3f %9.3f %9.3f\n'
printf "$fmt" case particle_steps_s cost_x cost_x_nc in_run_x in_run_f contact_s neigh_s integr_s field_s charge_s
printf "$row" contact_only "$ref" 1 1 1 1 "$c0" "$n0" "$i0" "$f0" "$q0"
dflt=-; dflt_nc=-; dflt_ir=-; dflt_irf=-; cond_x=-; lean_x=-
for c in charge charge_field conductor_field conductor_field_d2 conductor_field_lean charge_field_r10 charge_field_k1 charge_direct_k1 charge_direct_k50; do
  want "$c" || continue
  if [ -s "$OUT/$c.jsonl" ] && [ "$c" = charge -o "$c" = charge_field ]; then
    read -r r w cc nn ii ff qq < <(python3 -c "$summ" < "$OUT/$c.jsonl")
  else
    rep=$REPEAT; [ "$c" = charge_direct_k1 ] && rep=1   # ~100x slower: one run
    read -r r w cc nn ii ff qq < <(run "$OUT/$c.toml" "$rep" | python3 -c "$summ")
  fi
  x=$(python3 -c "print($ref/$r)")
  # the same run without its charge-stage time, per particle-step, against contact_only
  y=$(python3 -c "print(($w-$qq)/$w * $ref/$r)")
  # within the same run: all stages over contact + neighbour + integration, and the same with
  # the field stage only. Since the charge stage's per-contact pass runs inside the pair loop,
  # its share of the work is in the contact timer: in_run_x understates the charge stage's cost
  # (cost_x does not).
  ir=$(python3 -c "print(($cc+$nn+$ii+$ff+$qq)/($cc+$nn+$ii))")
  irf=$(python3 -c "print(($cc+$nn+$ii+$ff)/($cc+$nn+$ii))")
  printf "$row" "$c" "$r" "$x" "$y" "$ir" "$irf" "$cc" "$nn" "$ii" "$ff" "$qq"
  if [ "$c" = charge_field ]; then dflt=$x; dflt_nc=$y; dflt_ir=$ir; dflt_irf=$irf; fi
  if [ "$c" = conductor_field ]; then cond_x=$x; fi
  if [ "$c" = conductor_field_lean ]; then lean_x=$x; fi
done
echo "default_cost_ratio=$dflt"
echo "default_field_cost_ratio=$dflt_nc"
echo "default_in_run_ratio=$dflt_ir"
echo "default_in_run_field_ratio=$dflt_irf"
echo "conductor_cost_ratio=$cond_x"
echo "conductor_lean_cost_ratio=$lean_x"
