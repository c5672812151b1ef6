#!/usr/bin/env bash
# Does a small cohesive spread pack the same at every softened modulus? GA's powder (Table 2,
# γ = 0.013 J/m²) as 400 spheres, 0.5 mm wide, 1.5 mm travel, spread at E_sim = MODULI under each
# cohesion scaling (washino: γ_sim in the normal force and the limits; washino_limits: γ_sim in
# the normal force, the physical pull-off in the friction and rolling limits; off: the physical
# γ), seeds SEEDS; PHYSICAL=N adds the first N seeds at the physical modulus (193 GPa, where
# every scaling is 1): the reference. Prints a Markdown table, mean ± sd over the seeds. Cost
# grows as √E_sim (the time step): about 5 s, 15 s and 30 s of CPU per run at 5, 50 and 200 MPa,
# about 15 min at 193 GPa.
#
# usage: bench/spread_softening.sh   (MODULI=5e6,2e7,5e7,2e8 SCALINGS=washino,washino_limits,off
#                                     SEEDS=1,2,3,4 PHYSICAL=1 BIN=target/release/tribospread)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2
  BIN="$ROOT/target/release/tribospread"
fi
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
MODULI=${MODULI:-5e6,2e7,5e7,2e8}
SCALINGS=${SCALINGS:-washino,washino_limits,off}
SEEDS=${SEEDS:-1,2,3,4}
PHYSICAL=${PHYSICAL:-0}
IFS=, read -ra moduli <<<"$MODULI"
IFS=, read -ra scalings <<<"$SCALINGS"
IFS=, read -ra seeds <<<"$SEEDS"
scenario() { # scaling modulus
  local v=$1 e=$2
  cat >"$WORK/${v}_$e.toml" <<TOML
preset = "ga"
scale = "quick"
[powder]
shape = "spheres"
[domain]
width_m = 0.5e-3
travel_m = 1.5e-3
pile_length_m = 0.8e-3
pile_height_m = 1.0e-3
pile_particles = 400
settle_time_s = 0.005
frames = 2
sim_youngs_modulus_pa = $e
cohesion_scaling = "$v"
[measure]
mass_flow_bin_s = 1e-3
TOML
}
for e in "${moduli[@]}"; do
  for v in "${scalings[@]}"; do
    scenario "$v" "$e"
    for s in "${seeds[@]}"; do
      "$BIN" spread --scenario "$WORK/${v}_$e.toml" --seed "$s" --json >"$WORK/${v}_${e}_$s.json"
    done
  done
done
physical_seeds=("${seeds[@]:0:$PHYSICAL}")
if [ "$PHYSICAL" -gt 0 ]; then
  scenario washino 193e9
  for s in "${physical_seeds[@]}"; do
    "$BIN" spread --scenario "$WORK/washino_193e9.toml" --seed "$s" --json >"$WORK/washino_193e9_$s.json"
  done
fi
python3 - "$WORK" "$MODULI" "$SCALINGS" "$SEEDS" "$PHYSICAL" <<'PY'
import json, statistics, sys
work, moduli, scalings, seeds = sys.argv[1], sys.argv[2].split(","), sys.argv[3].split(","), sys.argv[4].split(",")
physical = int(sys.argv[5])
keys = [("packing_density_pct", "packing %"), ("sa_um", "Sa µm"), ("avalanche_angle_deg", "avalanche °"),
        ("mass_flow_mean_ug", "mass flow µg per bin"), ("agglomerates", "agglomerates"), ("wall_time_s", "wall s per run")]
print("| E_sim (Pa) | scaling | " + " | ".join(k[1] for k in keys) + " |")
print("|---|---|" + "---|" * len(keys))
rows = [(e, v, seeds) for e in moduli for v in scalings]
if physical > 0:
    rows.append(("193e9", "washino", seeds[:physical]))
for e, v, ss in rows:
        runs = [json.load(open(f"{work}/{v}_{e}_{s}.json")) for s in ss]
        cells = []
        for k, _ in keys:
            x = [r[k] for r in runs if isinstance(r.get(k), (int, float))]
            if not x:
                cells.append("n/a")
            elif len(x) > 1:
                cells.append(f"{statistics.mean(x):.2f} ± {statistics.stdev(x):.2f}")
            else:
                cells.append(f"{x[0]:.2f}")
        label = v if e != "193e9" else f"physical modulus (seed{'s' if len(ss) > 1 else ''} {', '.join(ss)})"
        print(f"| {float(e):.0e} | {label} | " + " | ".join(cells) + " |")
PY
