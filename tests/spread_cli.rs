//! End-to-end tests of `tribospread spread` at quick scale: every measurement computed and
//! finite, mass conserved, outputs written, bad input refused with a one-line error.

use std::path::PathBuf;
use std::sync::OnceLock;

use serde_json::Value;

mod common;
use common::{bin, fails_with, num};

/// One quick PREP run shared by the tests of this file: (summary, output folder).
fn quick_run() -> &'static (Value, PathBuf) {
    static RUN: OnceLock<(Value, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = common::scratch("spread-cli");
        let out = bin()
            .args([
                "spread", "--preset", "prep", "--scale", "quick", "--json", "--out",
            ])
            .arg(&dir)
            .output()
            .expect("run tribospread");
        assert!(
            out.status.success(),
            "stderr: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
        (v, dir)
    })
}

#[test]
fn every_measurement_is_computed_and_finite() {
    let (v, _) = quick_run();
    assert_eq!(v["preset"], "prep");
    assert_eq!(v["scale"], "quick");
    for key in [
        "n_particles",
        "packing_density_pct",
        "packing_density_sd_pct",
        "sa_um",
        "pore_area_fraction",
        "pore_count",
        "mass_flow_mean_ug",
        "mass_flow_sd_ug",
        "contact_force_mean_uN",
        "fc90_uN",
        "fc90_mass_flow_correlation",
        "avalanche_angle_deg",
        "agglomerates",
        "wall_time_s",
    ] {
        let x = num(v, key);
        assert!(x.is_finite() && x >= -1.0, "{key} = {x}");
    }
    // Ranges a spread layer must satisfy.
    let rho = num(v, "packing_density_pct");
    assert!(rho > 5.0 && rho < 74.05, "packing {rho} %");
    let alpha = num(v, "avalanche_angle_deg");
    assert!((0.0..=90.0).contains(&alpha));
    assert!(
        num(v, "mass_flow_mean_ug") > 0.0,
        "powder must pass under the blade"
    );
    assert!(num(v, "fc90_uN") >= num(v, "contact_force_mean_uN") * 0.5);
    let rf = &v["regime_fractions"];
    let sum: f64 = ["alignment", "rotation", "deposition"]
        .iter()
        .map(|k| num(rf, k))
        .sum();
    assert!((sum - 1.0).abs() < 1e-9, "regime fractions sum to {sum}");
    let r = num(v, "fc90_mass_flow_correlation");
    assert!((-1.0..=1.0).contains(&r));
    // The softened modulus is stated with its consequences; the shapes are the powder's clumps.
    assert!(v["softening"][0].as_str().unwrap().contains("softened"));
    let shapes = v["setup"]["shape_distribution"].as_str().unwrap();
    assert!(shapes.contains("multi-sphere clumps"), "{shapes}");
    // PREP's shape distribution (data/powders/prep.toml) holds elongated clumps: more spheres
    // than bodies, and an elongated share near its 8 %
    assert!(num(v, "n_spheres") > num(v, "n_particles"));
    let fe = num(v, "elongated_fraction");
    assert!(fe > 0.03 && fe < 0.15, "elongated fraction {fe}");
    // the bed's elongated clumps: order parameters within [-1/2, 1], summing to zero
    let o = &v["bed_orientation"];
    assert!(
        num(o, "elongated_bodies") > 0.0
            && num(o, "multi_sphere_bodies") >= num(o, "elongated_bodies")
    );
    let s: Vec<f64> = ["order_x", "order_y", "order_z"]
        .iter()
        .map(|k| num(o, k))
        .collect();
    for x in &s {
        assert!((-0.5 - 1e-12..=1.0 + 1e-12).contains(x), "{o}");
    }
    assert!(s.iter().sum::<f64>().abs() < 1e-9, "{o}");
    assert!(num(o, "isotropic_sd") > 0.0);
}

#[test]
fn mass_is_conserved() {
    let (v, _) = quick_run();
    let mb = &v["mass_balance"];
    let n = |k: &str| mb[k].as_u64().unwrap_or_else(|| panic!("{k}"));
    assert_eq!(n("inserted"), v["n_particles"].as_u64().unwrap());
    assert_eq!(n("bed") + n("pile") + n("lost"), n("inserted"));
    assert_eq!(n("lost"), 0, "no particle may leave the domain");
    assert!(n("bed") > 0 && n("pile") > 0);
    let m = |k: &str| num(mb, k);
    assert!(
        (m("bed_mg") + m("pile_mg") + m("lost_mg") - m("inserted_mg")).abs()
            < 1e-9 * m("inserted_mg")
    );
}

#[test]
fn outputs_are_written() {
    let (_, dir) = quick_run();
    for f in [
        "summary.json",
        "timeseries.csv",
        "mass_flow.csv",
        "velocity_profile.csv",
        "theta_roi_v.csv",
        "velocity_field.csv",
        "side_view.png",
        "contact_forces.png",
        "height_map.png",
        "velocity_field.png",
        "spread.pvd",
    ] {
        let p = dir.join(f);
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{} missing or empty", p.display());
    }
    let header = std::fs::read_to_string(dir.join("mass_flow.csv")).unwrap();
    assert!(header.starts_with("bin_start_s,mass_ug,complete"));
}

#[test]
fn bad_scenario_is_one_line_exit_2() {
    let dir = common::scratch("spread-bad");
    let f = dir.join("bad.toml");
    let fs = f.to_str().unwrap();
    std::fs::write(&f, "preset = \"ga\"\n[process]\nblade_speed = 0.05\n").unwrap();
    fails_with(
        &["spread", "--scenario", fs],
        &["bad.toml", "line 3", "blade_speed"],
    );
    std::fs::write(&f, "[process]\ngap_m = -3e-4\n").unwrap();
    fails_with(&["spread", "--scenario", fs], &["process.gap_m"]);
    fails_with(&["spread", "--preset", "nope"], &["unknown preset 'nope'"]);
    fails_with(
        &["spread", "--preset", "ga", "--scale", "huge"],
        &["--scale"],
    );
}

#[test]
fn same_seed_same_numbers_with_one_or_two_threads() {
    // A tiny scenario run twice: every number of the summary but the wall time is identical.
    let dir = common::scratch("spread-det");
    let f = dir.join("tiny.toml");
    std::fs::write(
        &f,
        "preset = \"prep\"\nseed = 4\n[domain]\npile_particles = 250\ntravel_m = 0.8e-3\npile_length_m = 0.8e-3\n\
         pile_height_m = 0.8e-3\nsettle_time_s = 0.004\n[measure]\nmass_flow_bin_s = 1e-3\n",
    )
    .unwrap();
    let run = |threads: &str| {
        let out = bin()
            .env("RAYON_NUM_THREADS", threads)
            .args(["spread", "--json", "--scenario"])
            .arg(&f)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut v: Value = serde_json::from_slice(&out.stdout).unwrap();
        v.as_object_mut().unwrap().remove("wall_time_s");
        v
    };
    let a = run("1");
    let b = run("2");
    assert_eq!(a, b);
    assert!(num(&a, "packing_density_pct") > 0.0);
}
