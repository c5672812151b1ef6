#!/usr/bin/env bash
# The closed loop validated on DEM data without the inverse crime: on one small spreading set-up
# (PREP spheres, written below), "measured" observables are made by DEM runs with one undeclared
# effect at a time (none, surface energy, capillary bridges, friction, held charge), at seeds
# disjoint from the emulator's training design and from the confirming runs; the loop then
# searches on a Gaussian-process emulator trained on other DEM runs of the same set-up, names the
# effect, fits its strength and confirms it with fresh DEM runs, refining the emulator with each
# confirmation (the sequential design, `--emulator-refine`, default 2 rounds). One emulator folder serves every
# case, so the training runs are paid by the first case only. Prints one Markdown table row per
# case (hidden effect, named effect, fit, interval, χ², emulator against DEM at the fitted point,
# strength per round of the sequential design, runs, wall time, command).
#
# usage: bench/loop_validation.sh   (CASES="none surface_energy=0.008 ..." BIN=target/release/tribospread
#                                    OUT=folder for set-up, emulator and reports; a case whose
#                                    report OUT already holds is read back, not rerun)
# Cost, one core: ≈ 70 DEM runs of under a minute for the first case, 6 to 12 per further case.
set -uo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2 || exit 2
  BIN=target/release/tribospread
fi
CASES=${CASES:-"none surface_energy=0.008 capillary_bridges=0.4 friction=0.6 electrostatic_charge=1e-5 electrostatic_charge=1.8e-5"}
OUT=${OUT:-$(mktemp -d)}
mkdir -p "$OUT"
cat >"$OUT/setup.toml" <<'TOML'
# Small spreading set-up of the loop's validation: 600 PREP spheres (the declared powder fills the
# size distribution, density, friction and cohesion), 0.4 mm wide, 1.2 mm of travel behind a
# 200 um gap, the quick-scale modulus (5 MPa) with the cohesion scaling.
name = "loop-validation"
preset = "prep"
scale = "quick"
[powder]
shape = "spheres"
[process]
gap_m = 200e-6
[domain]
width_m = 0.4e-3
travel_m = 1.2e-3
pile_length_m = 0.8e-3
pile_height_m = 1.2e-3
pile_particles = 600
settle_time_s = 0.02
frames = 4
[measure]
mass_flow_bin_s = 1e-3
TOML
# one candidate set and design for every case: the emulator folder is shared
LOOP_ARGS=(--simulator emulator --emulator-base spread --scenario "$OUT/setup.toml" --powder prep
  --candidates surface_energy,capillary_bridges,friction,electrostatic_charge
  --search surface_energy=0:0.02,capillary_bridges=0:0.8,friction=0.05:0.8,electrostatic_charge=0:2e-5
  --seeds 3 --seed 1 --emulator-points 8 --emulator-seeds 2 --emulator "$OUT/emulator" --json)
failed=0
rm -f "$OUT/read_back"
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
if [ -n "$(git status --porcelain -- . ':!bench/results/out' ':!docs/results.md' 2>/dev/null)" ]; then
  commit="$commit-dirty"
fi
for c in $CASES; do
  tag=${c//=/-}
  # a case whose report is already in OUT is read back, not rerun (resumable)
  if [ -s "$OUT/$tag.json" ] && [ -s "$OUT/$tag.time" ] && python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$OUT/$tag.json" 2>/dev/null; then
    echo "$c (computed at commit $(cat "$OUT/$tag.commit" 2>/dev/null || echo unknown))" >>"$OUT/read_back"
  elif ! echo "$commit" >"$OUT/$tag.commit" || ! RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-1} /usr/bin/time -f "%e" -o "$OUT/$tag.time" \
    "$BIN" loop "${LOOP_ARGS[@]}" --synthetic "$c" >"$OUT/$tag.json" 2>"$OUT/$tag.err"; then
    failed=1
    echo "case $c: $(tail -n 1 "$OUT/$tag.err")" >&2
    echo "| $c | FAILED: $(tail -n 1 "$OUT/$tag.err") | | | | | | | | | |"
    continue
  fi
  cmd="tribospread loop ${LOOP_ARGS[*]} --synthetic $c"
  cmd=${cmd//$OUT\//}
  python3 - "$c" "$cmd" "$OUT/$tag.json" "$(cat "$OUT/$tag.time")" <<'PY'
import json, sys
case, cmd, path, wall = sys.argv[1:5]
r = json.load(open(path))
t = r["synthetic"]
e = r["emulator"]
g = lambda x, p=3: "–" if x is None else f"{x:.{p}g}"
unit = lambda c: "" if c["strength_unit"] == "1" else " " + c["strength_unit"]
chosen = r["chosen"]
hidden = t["hidden"]
right = "yes" if t["named_correctly"] else "NO"
named = (f"**{chosen}**" if chosen else "nothing added") + f" ({right})"
fit, ci, inside = "–", "–", "–"
if chosen:
    c = next(c for c in r["candidates"] if c["effect"] == chosen)
    fit = f'{g(c["fitted"])} ± {g(c["sigma"], 2)}{unit(c)}'
    ci = f'{g(c["ci95"][0])} – {g(c["ci95"][1])}'
    if t["within_ci95"] is not None:
        inside = "yes" if t["within_ci95"] else "NO"
else:
    # the best candidate on the emulator, where its confirming DEM runs rejected it
    best = min((c for c in r["candidates"] if c["status"] == "rejected" and c["reason"].startswith("not confirmed")),
               key=lambda c: c["chi2"], default=None)
    if best:
        named += f'; {best["effect"]} fitted on the emulator, not confirmed by the DEM rerun'
        fit = f'({best["effect"]}: {g(best["fitted"])} ± {g(best["sigma"], 2)}{unit(best)})'
        ci = f'({g(best["ci95"][0])} – {g(best["ci95"][1])})'
        if hidden == best["effect"]:
            inside = "(yes)" if best["ci95"][0] <= t["strength"] <= best["ci95"][1] else "(NO)"
truth = "none (control)" if hidden is None else f'{hidden} = {g(t["strength"])}'
chk = e.get("check")
if chk:
    at = f'{chk["chi2_emulator"]:.2f} / {chk["chi2_base"]:.2f}; max \\|z\\| {max(abs(o["z"]) for o in chk["observables"]):.2f}'
else:
    at = "– (nothing chosen, no confirmation)"
runs = f'{e["runs_computed"] + r["seeds"]} computed, {e["runs_reused"]} reused'
# the sequential design: the strength confirmed in each round (round 0 first), and whether it held
rounds = e.get("refinement") or []
shown = e.get("reported_round")
def rnd(x):
    v = f'{x["effect"] if x["effect"] != (rounds[0]["effect"] if rounds else None) else ""} {g(x["strength"])}'.strip()
    v += "" if x["confirmed"] else " (not confirmed)"
    return f"**{v}**" if x["round"] == shown else v
seq = " → ".join(rnd(x) for x in rounds) or "–"
print(f'| {truth} | {named} | {fit} | {ci} | {inside} | {r["chi2_before"]:.2f} → {r["chi2_after"]:.2f} | {at} | {seq} | {runs} | {float(wall):.0f} | `{cmd}` |')
PY
done
exit $failed
