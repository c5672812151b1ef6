"""The measurements of spreading runs side by side, for the cross-engine benches
(bench/spread_cross_engine.sh, bench/spread_vs_liggghts.sh): each run's `tribospread measure
--json` is read from OUT/RUN.measure.json and printed as one Markdown row per observable,
one column per run."""
import json

# (label with unit, key path in the measure JSON)
ROWS = [
    ("packing density [%]", "packing_density_pct"),
    ("packing density sd over sub-windows [%]", "packing_density_sd_pct"),
    ("Sa [um]", "sa_um"),
    ("pore area fraction [-]", "pore_area_fraction"),
    ("bed mass, passed under the blade [mg]", "mass_balance.bed_mg"),
    ("pile mass [mg]", "mass_balance.pile_mg"),
    ("lost mass [mg]", "mass_balance.lost_mg"),
    ("mass flow per bin mean [ug]", "mass_flow_mean_ug"),
    ("mass flow per bin sd [ug]", "mass_flow_sd_ug"),
    ("contact force mean RoI-f [uN]", "contact_force_mean_uN"),
    ("F_c-90 RoI-f [uN]", "fc90_uN"),
    ("r(F_c-90, mass flow) [-]", "fc90_mass_flow_correlation"),
    ("avalanche angle [deg]", "avalanche_angle_deg"),
    ("settled pile angle [deg]", "settled_pile_angle_deg"),
    ("agglomerates [-]", "agglomerates"),
]
# the bodies' shape and the flow regimes (the clump set-ups)
SHAPE_ROWS = [
    ("multi-sphere bodies in the bed [-]", "bed_orientation.multi_sphere_bodies"),
    ("bed order parameter of the long axes along x [-]", "bed_orientation.order_x"),
    ("regime fraction alignment [-]", "regime_fractions.alignment"),
    ("regime fraction rotation [-]", "regime_fractions.rotation"),
    ("regime fraction deposition [-]", "regime_fractions.deposition"),
]


def load(out, runs):
    """Each run's measurements."""
    return {r: json.load(open(f"{out}/{r}.measure.json")) for r in runs}


def get(v, path):
    """The value at a dotted key path (None where absent)."""
    for k in path.split("."):
        v = v.get(k) if isinstance(v, dict) else None
    return v


def fmt(v):
    return "n/a" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v))


def table(m, runs, names, rows):
    """The header and one row per observable."""
    print("| observable | " + " | ".join(names[r] for r in runs) + " |")
    print("|---|" + "---:|" * len(runs))
    for label, key in rows:
        print(f"| {label} | " + " | ".join(fmt(get(m[r], key)) for r in runs) + " |")


def unavailable(m, runs):
    """The measurements each run's dumps could not give, if any."""
    un = {r: m[r].get("unavailable") for r in runs if m[r].get("unavailable")}
    if un:
        print()
        print(f"Unavailable from the dumps: {un}")
