#!/usr/bin/env bash
# Which of the paper's settings moves PREP's packing in this engine: PREP, PREP with GA's sliding
# friction only (μ_s 0.43), with GA's rolling friction only (μ_r 0.36), with both (P-friction),
# with the local (Cundall) damping of the paper's solver (Table 2's "numerical damping
# coefficient", 0.03 for PREP; `[domain] local_damping`), and PREP, its sliding variant and
# P-friction at a ten times stiffer softened modulus (50 MPa; "@50MPa", compared with
# PREP@50MPa), each
# `tribospread spread --scenario V.toml --seed S --json` at one scale, one thread per run, and a
# Markdown table per run plus the mean ± sample sd per variant and its difference from PREP.
#
# usage: bench/spread_ablation.sh   (SCALE=quick SEEDS="1 2" BIN=target/release/tribospread
#                                   OUT=folder for the summaries; a valid summary already in OUT
#                                   is reused, so a stopped study goes on)
# Cost, one core: 5 variants × seeds runs of 2–6 min each at the quick scale, the three at 50 MPa
# about 2× that.
set -uo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2 || exit 2
  BIN=target/release/tribospread
fi
SCALE=${SCALE:-quick}
SEEDS=${SEEDS:-"1 2"}
OUT=${OUT:-$(mktemp -d)}
mkdir -p "$OUT"
source bench/_variants.bash
# variant: name, then the TOML it sets over the PREP preset
variants=("prep|" "sliding|[powder]
sliding_friction = 0.43" "rolling|[powder]
rolling_friction = 0.36" "both|[powder]
sliding_friction = 0.43
rolling_friction = 0.36" "damping|[domain]
local_damping = 0.03" "prep@50MPa|[domain]
sim_youngs_modulus_pa = 5e7" "sliding@50MPa|[powder]
sliding_friction = 0.43
[domain]
sim_youngs_modulus_pa = 5e7" "both@50MPa|[powder]
sliding_friction = 0.43
rolling_friction = 0.36
[domain]
sim_youngs_modulus_pa = 5e7")
failed=0
reused=()
run_variants "preset = \"prep\"
scale = \"$SCALE\"" "" "#"
echo "| variant | μ_s | μ_r | local damping | E_sim (Pa) | seed | packing (%) | Sa (µm) | avalanche (°) | mass flow (µg per bin) | F_c-90 (µN) | wall time (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
variant_rows " | | | |" " | | | | | |" \
  '"| \($v) | \(.setup.friction_particle_particle) | \(.setup.rolling_friction) | \(.setup.local_damping // 0) | \(.setup.youngs_modulus_simulated_Pa) | \($s) | \(.packing_density_pct | f(1)) | \(.sa_um | f(1)) | \(.avalanche_angle_deg | f(1)) | \(.mass_flow_mean_ug | f(1)) | \(.fc90_uN | f(2)) | \(.wall_time_s | f(0)) |"'
reused_note
echo
echo "| variant | seeds | packing (%) mean ± sd | change from PREP (points) ± standard error | Sa (µm) | avalanche (°) |"
echo "|---|---|---|---|---|---|"
python3 - "$OUT" "$PWD/bench" $SEEDS <<'PY'
import sys
out, seeds = sys.argv[1], sys.argv[3:]
sys.path.insert(0, sys.argv[2])
from variant_runs import change, ms, runs as runs_of
runs = lambda name: runs_of(out, name, seeds)
names = ["prep", "sliding", "rolling", "both", "damping", "prep@50MPa", "sliding@50MPa", "both@50MPa"]
ref = {n: runs("prep" + (n[n.index("@"):] if "@" in n else "")) for n in names}
for name in names:
    r = runs(name)
    pk = [j["packing_density_pct"] for j in r]
    m, sd, n = ms(pk)
    if n == 0:
        print(f"| {name} | 0 | failed | | | |")
        continue
    sa = ms([j["sa_um"] for j in r if j.get("sa_um") is not None])[0]
    av = ms([j["avalanche_angle_deg"] for j in r if j.get("avalanche_angle_deg") is not None])[0]
    base = [j["packing_density_pct"] for j in ref[name]]
    d = "–" if name.startswith("prep") or not base else change(pk, base)
    sdt = f" ± {sd:.1f}" if n > 1 else ""
    fmt = lambda x: "–" if x is None else f"{x:.1f}"
    print(f"| {name} | {n} | {m:.1f}{sdt} | {d} | {fmt(sa)} | {fmt(av)} |")
PY
exit $failed
