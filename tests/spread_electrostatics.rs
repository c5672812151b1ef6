//! End-to-end tests of `tribospread spread` with electrostatics and capillarity on a small
//! scenario (a few hundred particles, 1 mm of travel): a non-zero charge distribution whose
//! budget closes, the breakdown cap, every measurement finite, a retained charge that changes
//! the pile against the electrostatics-off run, and liquid bridges that change the bed.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use serde_json::Value;

mod common;
use common::{bin, fails_with, num};

// Spheres only (`powder.shape`): these tests are about charge and bridges; in a channel only
// 0.4 mm wide a clump can jam under the blade edge and trip the engine's overlap guard.
const SMALL: &str = "preset = \"prep\"\nscale = \"quick\"\n[powder]\nshape = \"spheres\"\n[domain]\nwidth_m = 0.4e-3\ntravel_m = 1.0e-3\n\
pile_length_m = 0.8e-3\npile_height_m = 0.8e-3\npile_particles = 300\nsettle_time_s = 0.005\nframes = 2\n\
[measure]\nmass_flow_bin_s = 1e-3\n";

fn dir(tag: &str) -> PathBuf {
    common::scratch(&format!("spread-es-{tag}"))
}

fn run(scenario: &Path, extra: &[&str]) -> Value {
    let out = bin()
        .args(["spread", "--json", "--scenario"])
        .arg(scenario)
        .args(extra)
        .output()
        .expect("run tribospread");
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

/// Contact charging from the oxide data, with the off run beside it: (summary, folder).
fn charged() -> &'static (Value, PathBuf) {
    static RUN: OnceLock<(Value, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let d = dir("contact");
        let f = d.join("s.toml");
        std::fs::write(&f, SMALL).unwrap();
        let out = d.join("out");
        let v = run(
            &f,
            &[
                "--electrostatics",
                "on",
                "--compare-off",
                "--out",
                out.to_str().unwrap(),
            ],
        );
        (v, out)
    })
}

#[test]
fn contact_charging_gives_a_charge_distribution_whose_budget_closes() {
    let (v, out) = charged();
    assert_eq!(v["electrostatics"], "on");
    let c = &v["charge_q_per_m"];
    assert_eq!(c["histogram_counts"].as_array().unwrap().len(), 40);
    let e = &v["electrostatics_detail"];
    // the engine's field stage ran: its far field was recomputed during the run
    assert!(
        num(e, "field_updates") > 0.0,
        "field stage never updated: {e}"
    );
    // the kernels the field ran, recorded (the default unless `field_kernel` says otherwise)
    assert_eq!(e["field_kernel"], "auto");
    let q = &e["q_per_m_C_per_kg"];
    assert_eq!(num(q, "n") as u64, num(v, "n_particles") as u64);
    assert!(num(q, "sd") > 0.0, "charge distribution is zero: {q}");
    assert!(num(&e["abs_q_per_m_C_per_kg"], "max") > 0.0);
    // contact charging through V_c > 0 puts charge on the particles from the plate and blade:
    // with the conductor model (the default) through the film conductance, counted to ground
    assert_eq!(e["charge_model"], "conductor");
    assert!(num(e, "to_walls_by_contact_pC") + num(e, "to_ground_pC") < 0.0);
    assert!(num(e, "particles_charge_pC") > 0.0);
    // charge budget: on the particles = initial - handed to walls - to ground - to the gas
    let lhs = num(e, "particles_charge_pC");
    let rhs = num(e, "initial_charge_pC")
        - num(e, "to_walls_by_contact_pC")
        - num(e, "to_ground_pC")
        - num(e, "to_gas_at_breakdown_pC");
    let scale = num(e, "to_walls_by_contact_pC").abs() + num(e, "to_ground_pC").abs();
    assert!(
        (lhs - rhs).abs() <= 1e-6 * scale + 1e-12,
        "budget {lhs} vs {rhs} pC"
    );
    // the leak time is pi eps0 rho_DC of the PREP oxide data (23.21 ohm m): 0.65 ns
    let tau = num(e, "contact_leak_time_s");
    assert!((tau - std::f64::consts::PI * 8.854_187_8128e-12 * 23.21).abs() < 1e-3 * tau);
    let r = &e["pile_force_ratio_es_over_dmt"];
    assert!(num(r, "n") > 0.0 && num(r, "p90").is_finite());
    // every measurement is finite, and the comparison with the off run is reported
    for key in [
        "packing_density_pct",
        "sa_um",
        "mass_flow_mean_ug",
        "fc90_uN",
        "avalanche_angle_deg",
    ] {
        assert!(num(v, key).is_finite(), "{key}");
        let row = &v["effect_vs_off"][key];
        assert!(
            num(row, "off").is_finite() && num(row, "on").is_finite(),
            "{key}: {row}"
        );
    }
    let mb = &v["mass_balance"];
    let n = |k: &str| mb[k].as_u64().unwrap();
    assert_eq!(n("bed") + n("pile") + n("lost"), n("inserted"));
    assert_eq!(n("lost"), 0);
    let len = std::fs::metadata(out.join("charge_view.png"))
        .map(|m| m.len())
        .unwrap_or(0);
    assert!(len > 0, "charge_view.png missing");
}

#[test]
fn retained_charge_below_the_breakdown_cap_repels_the_pile() {
    // A unipolar retained charge of 2e-4 C/kg on an insulating bed: like charges push the
    // settled pile apart (Coulomb repulsion against the PREP DMT pull-off 2 pi gamma R ~ 0.1 uN).
    // Peek's breakdown cap 3 eps0 E_c(R)/(rho R) is above that charge for every particle of
    // the bed (6.7e-4 C/kg at the largest, R = 90 um), so none is capped and nothing is lost
    // to the gas; a charge at the cap would be several times stronger than this soft
    // quick-scale bed holds. The condenser model (point charges): with the conductor model
    // such a charge on a core touching the plate puts tens of volts across its film, beyond an
    // oxide's dielectric strength, and the model has no film breakdown (docs/spreading.md).
    let d = dir("retained");
    let f = d.join("q.toml");
    std::fs::write(
        &f,
        format!(
            "{SMALL}[electrostatics]\nmode = \"on\"\ncharge_model = \"condenser\"\ndc_resistivity_ohm_m = 1e12\ninitial_q_per_m_c_kg = 2e-4\n"
        ),
    )
    .unwrap();
    let on = run(&f, &["--compare-off"]);
    let e = &on["electrostatics_detail"];
    let cap = |r: f64| {
        3.0 * 8.854_187_812_8e-12 * 27.2e5 * (1.0 + 0.54 / (100.0 * r).sqrt()) / (7970.0 * r)
    };
    assert!(cap(90e-6) > 2e-4);
    let qmax = num(&e["abs_q_per_m_C_per_kg"], "max");
    // contact charging moves some charge between bodies, but none comes near the cap
    assert!(qmax > 1e-4 && qmax < cap(90e-6), "{qmax}");
    assert_eq!(num(e, "to_gas_at_breakdown_pC"), 0.0);
    assert_eq!(num(e, "particles_at_breakdown"), 0.0);
    let eff = &on["effect_vs_off"]["settled_pile_angle_deg"];
    let (a_off, a_on) = (num(eff, "off"), num(eff, "on"));
    assert!(
        a_on < a_off - 10.0,
        "charged pile {a_on} deg, uncharged {a_off} deg"
    );
}

#[test]
fn humidity_bridges_change_the_bed() {
    let d = dir("capillary");
    let f0 = d.join("dry.toml");
    std::fs::write(&f0, SMALL).unwrap();
    let f1 = d.join("wet.toml");
    std::fs::write(
        &f1,
        format!("{SMALL}[capillary]\nrelative_humidity = 0.4\n"),
    )
    .unwrap();
    let dry = run(&f0, &[]);
    let wet = run(&f1, &[]);
    assert!(dry["capillary"].is_null());
    assert_eq!(num(&wet["capillary"], "relative_humidity"), 0.4);
    // a water bridge pulls 2 pi (2R*) gamma_w ~ 20 uN at contact, 100x the PREP DMT pull-off:
    // the wet powder passes the gap in lumps and leaves a looser bed
    let (p0, p1) = (
        num(&dry, "packing_density_pct"),
        num(&wet, "packing_density_pct"),
    );
    assert!(p1 < p0, "wet {p1} % vs dry {p0} %");
}

#[test]
fn bad_strength_keys_are_refused() {
    let d = dir("bad");
    let f = d.join("bad.toml");
    let fs = f.to_str().unwrap();
    std::fs::write(
        &f,
        "[electrostatics]\nmode = \"on\"\ncharging_efficiency = 2.0\n",
    )
    .unwrap();
    fails_with(
        &["spread", "--scenario", fs],
        &["bad.toml", "electrostatics.charging_efficiency"],
    );
    std::fs::write(&f, "[capillary]\nhumidity = 0.4\n").unwrap();
    fails_with(&["spread", "--scenario", fs], &["line 2", "humidity"]);
    fails_with(
        &["spread", "--preset", "prep", "--compare-off"],
        &["--compare-off"],
    );
}
