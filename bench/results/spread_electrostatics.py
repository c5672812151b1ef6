"""The tables of spread_electrostatics.sh from its JSON summaries in DIR.

usage: python3 spread_electrostatics.py DIR VARIANT
DIR holds VARIANT_P_off_1.json .. VARIANT_P_off_4.json and VARIANT_P_on_1.json,
VARIANT_P_on_2.json for P in prep, ga. Each on run is compared with the off run of its seed.
"""
import json
import statistics
import sys

d = sys.argv[1]
v = sys.argv[2]
KEYS = [
    ("packing density %", "packing_density_pct"),
    ("Sa µm", "sa_um"),
    ("pore area fraction", "pore_area_fraction"),
    ("mass flow µg per bin", "mass_flow_mean_ug"),
    ("F_c-90 µN", "fc90_uN"),
    ("avalanche angle °", "avalanche_angle_deg"),
    ("settled pile angle °", "settled_pile_angle_deg"),
    ("agglomerates", "agglomerates"),
]


def load(name):
    with open(f"{d}/{name}.json") as f:
        return json.load(f)


rows = {}
head = {}
for p in ["prep", "ga"]:
    off = [load(f"{v}_{p}_off_{s}") for s in (1, 2, 3, 4)]
    ons = [load(f"{v}_{p}_on_{s}") for s in (1, 2)]
    on = ons[0]
    e = on.get("electrostatics_detail") or {}
    q = e.get("abs_q_per_m_C_per_kg") or {}
    fr = e.get("pile_force_ratio_es_over_dmt") or {}
    head[p] = (
        e.get("contact_leak_time_s"),
        (q.get("p50"), q.get("p90"), q.get("max")),
        (fr.get("p90"), fr.get("max")),
    )
    zs = []
    for label, k in KEYS:
        vals = [o[k] for o in off if isinstance(o.get(k), (int, float))]
        ok = all(isinstance(o.get(k), (int, float)) for o in ons + off[:2])
        if len(vals) < 2 or not ok:
            rows.setdefault(label, {})[p] = "–", "–"
            continue
        m, sd = statistics.mean(vals), statistics.stdev(vals)
        z = [(o[k] - off[i][k]) / sd if sd > 0 else 0.0 for i, o in enumerate(ons)]
        zs.extend(abs(x) for x in z)
        rows.setdefault(label, {})[p] = f"{m:.2f} ± {sd:.2f}", ", ".join(f"{x:+.2f}" for x in z)
    head[p] += (statistics.mean(zs) if zs else float("nan"),)


def g(x):
    return "–" if x is None else f"{x:.2g}"


print("| | PREP | GA |")
print("|---|---|---|")
print(f"| contact leak time π ε0 ρ_DC (s) | {g(head['prep'][0])} | {g(head['ga'][0])} |")
print(
    "| \\|q/m\\| at the end, seed 1: median, 90th pct, max (C/kg) | "
    + " | ".join(", ".join(g(x) for x in head[p][1]) for p in ("prep", "ga"))
    + " |"
)
print(
    "| F_es/F_DMT in the pile, seed 1 (physical forces): 90th pct, max | "
    + " | ".join(", ".join(g(x) for x in head[p][2]) for p in ("prep", "ga"))
    + " |"
)
print(
    f"| mean \\|on − off\\| over the measurements and seeds 1–2, in seed-to-seed sd (4 off seeds) | {head['prep'][3]:.1f} | {head['ga'][3]:.1f} |"
)
print()
print("| measurement | PREP off mean ± sd | PREP on − off, seeds 1, 2 (sd) | GA off mean ± sd | GA on − off, seeds 1, 2 (sd) |")
print("|---|---|---|---|---|")
for label, _ in KEYS:
    r = rows[label]
    print(f"| {label} | {r['prep'][0]} | {r['prep'][1]} | {r['ga'][0]} | {r['ga'][1]} |")
