#!/usr/bin/env bash
# The paper's simulated table at the standard scale over seeds: PREP, P-size, P-friction and
# P-cohesion at seeds 1–5 (7–35 min of one core each here), their means and sds beside P-shape's
# seeds (section spread_standard_shape) and GA's electrostatics-off seeds (section
# spread_electrostatics_standard_ga), against the paper's simulated packing. The summary of a
# finished run is kept in bench/results/runs/spread_standard_seeds/ and read back instead of
# re-run.
source "$(dirname "$0")/_lib.bash"
RECORD="$ROOT/bench/results/runs/spread_standard_seeds"
SHAPE="$ROOT/bench/results/runs/spread_standard_shape"
GA="$ROOT/bench/results/runs/spread_electrostatics_standard"
RUNS=${RUNS:-"prep prep#2 prep#3 prep#4 prep#5 p-size p-size#2 p-size#3 p-size#4 p-size#5 p-friction p-friction#2 p-friction#3 p-friction#4 p-friction#5 p-cohesion p-cohesion#2 p-cohesion#3 p-cohesion#4 p-cohesion#5"}
mkdir -p "$RECORD"
cargo build --release --example spread_table >&2
echo "## Spreading at the standard scale over seeds"
echo
echo "\`RAYON_NUM_THREADS=1 cargo run --release --example spread_table -- standard OUT $RUNS\`"
echo "(\`NAME#S\`: insertion seed S, seed 1 without it; each run is \`tribospread spread --preset NAME"
echo "--scale standard --seed S --json\`: 6000 bodies with their clumps, 1 mm between glass walls,"
echo "E_sim 5 MPa with the cohesion scaling, one thread; OUT is the record of the finished runs;"
echo "paper values in brackets). The second table adds P-shape's seeds (section \"Spreading at the"
echo "standard scale: P-shape\") and GA's electrostatics-off seeds (seeds 1 and 2 of section"
echo "\"Spreading: GA's electrostatics off against on at the standard scale\", and seeds 3–5, run"
echo "alone as \`tribospread spread --preset ga --scale standard --seed S --json\` into that"
echo "section's record), each read from its section's record."
echo
# shellcheck disable=SC2086
RAYON_NUM_THREADS=1 "$ROOT/target/release/examples/spread_table" standard "$RECORD" $RUNS
echo
echo "| powder | seeds | packing (%) mean ± sd (the paper's simulation) | this − paper (points) | − PREP here (points ± se) | − PREP in the paper (points) | Sa (µm) | avalanche (°) | mass flow (µg per bin) |"
echo "|---|---|---|---|---|---|---|---|---|"
python3 - "$PWD/bench" "$RECORD" "$SHAPE" "$GA" <<'PY'
import glob, json, os, sys
sys.path.insert(0, sys.argv[1])
from variant_runs import change, mean_sd, ms, order_line
record, shape, ga = sys.argv[2:5]
def load(pattern):
    out = []
    for f in sorted(glob.glob(pattern)):
        j = json.load(open(f))
        if j.get("packing_density_pct") is not None:
            out.append(j)
    return out
groups = [
    ("PREP", load(f"{record}/prep.json") + load(f"{record}/prep_seed*.json")),
    ("P-size", load(f"{record}/p-size.json") + load(f"{record}/p-size_seed*.json")),
    ("P-shape", load(f"{shape}/p-shape.json") + load(f"{shape}/p-shape_seed*.json")),
    ("P-friction", load(f"{record}/p-friction.json") + load(f"{record}/p-friction_seed*.json")),
    ("P-cohesion", load(f"{record}/p-cohesion.json") + load(f"{record}/p-cohesion_seed*.json")),
    ("GA", load(f"{ga}/ga-off-*.json")),
]
pk = {name: [j["packing_density_pct"] for j in r] for name, r in groups if r}
sim, exp = {}, {}
for name, r in groups:
    if not r:
        print(f"| {name} | 0 | not run | | | | | | |")
        continue
    paper = r[0].get("paper") or {}
    sim[name], exp[name] = paper.get("packing_density_pct_sim"), paper.get("packing_density_pct_exp")
    m, _, n = ms(pk[name])
    ref = "measured" if sim[name] is None else "sim"
    value = exp[name] if sim[name] is None else sim[name]
    d = "–" if value is None else f"{m - value:+.1f} ({ref})"
    vs = "–" if name == "PREP" or "PREP" not in pk else change(pk[name], pk["PREP"])
    if name == "GA":
        vp = "–" if None in (exp.get("GA"), exp.get("PREP")) else f"{exp['GA'] - exp['PREP']:+.1f} (measured)"
    elif name == "PREP" or None in (sim.get(name), sim.get("PREP")):
        vp = "–"
    else:
        vp = f"{sim[name] - sim['PREP']:+.1f}"
    shown = "–" if value is None else f"{value} {ref}"
    print(f"| {name} | {n} | {mean_sd(r, 'packing_density_pct')} ({shown}) | {d} | {vs} | {vp} | "
          f"{mean_sd(r, 'sa_um')} | {mean_sd(r, 'avalanche_angle_deg')} | {mean_sd(r, 'mass_flow_mean_ug')} |")
rows = [(name, ms(pk[name])[0], sim[name]) for name, _ in groups if name in pk and sim.get(name) is not None]
if len(rows) > 1:
    print()
    within = [n for n, m, p in rows if abs(m - p) <= 2.0]
    print(f"{order_line(rows)} Within 2 points of the paper: {', '.join(within) if within else 'none'}.")
PY
