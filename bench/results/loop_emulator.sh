#!/usr/bin/env bash
# The closed loop searched on a Gaussian-process emulator trained on the surrogate simulator
# (`--simulator emulator --emulator-base surrogate`, default design): the synthetic cases of the
# direct loop's acceptance test and the controls, with the check of the emulator against fresh
# base runs at the fitted point. A check of the machinery, not a DEM result.
source "$(dirname "$0")/_lib.bash"
echo "## Closed loop on an emulator (trained on the surrogate)"
echo
echo "| data | named | truth in 95 % | fitted ± 1σ | χ² before → after | χ² at the fitted point: emulator / base | largest \|z\| emulator vs base | base runs | command |"
echo "|---|---|---|---|---|---|---|---|---|"
for c in "ga none" "ga electrostatic_charge=1e-4" "ga capillary_bridges=0.5" "ga surface_energy=0.003" "ga friction=0.6" "ga shape=0.5" "prep none" "prep friction=0.4" "prep surface_energy=0.003"; do
  set -- $c
  cmd="tribospread loop --simulator emulator --emulator-base surrogate --powder $1 --synthetic $2 --json"
  "$BIN" loop --simulator emulator --emulator-base surrogate --powder "$1" --synthetic "$2" --json >"$WORK/e.json"
  python3 - "$1" "$2" "$cmd" "$WORK/e.json" <<'PY'
import json, sys
p, syn, cmd, f = sys.argv[1:5]
r = json.load(open(f))
e = r["emulator"]
chosen = r["chosen"] or "nothing"
t = r["synthetic"]
inside = {True: "yes", False: "NO", None: "–"}[t["within_ci95"]]
fit = "–"
if r["chosen"]:
    c = next(c for c in r["candidates"] if c["effect"] == r["chosen"])
    fit = f'{c["fitted"]:.4g} ± {c["sigma"]:.2g} {c["strength_unit"]}'
chk = e["check"]
if chk:
    at = f'{chk["chi2_emulator"]:.2f} / {chk["chi2_base"]:.2f}'
    z = f'{max(abs(o["z"]) for o in chk["observables"]):.2f}'
else:
    at, z = "–", "–"
runs = f'{r["runs"]} ({e["declared_runs"]} + {e["training_runs"]} + {e["confirmation_runs"]})'
print(f'| synthetic {syn}, {p} | {chosen} | {inside} | {fit} | {r["chi2_before"]:.2f} → {r["chi2_after"]:.2f} | {at} | {z} | {runs} | `{cmd}` |')
PY
done
echo
echo "Base runs: declared + training design (5 candidates × 10 strengths × 2 seeds) + confirmation."
