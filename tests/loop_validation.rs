//! The closed loop on DEM data without the inverse crime, one case at reduced size (the full
//! five cases are `bench/loop_validation.sh`): on a small spreading set-up the "measured" data
//! are DEM runs with an undeclared surface energy, the loop searches a Gaussian-process
//! emulator trained on other DEM runs of the set-up (candidates surface energy and friction)
//! and confirms with fresh DEM runs. It must name surface energy with the true γ inside its
//! 95 % interval, and no DEM run of the emulator's folder may share a seed with the
//! measurement or the confirmation.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;

/// The reduced set-up: 400 PREP spheres (the declared powder fills the size distribution,
/// density, friction and cohesion), 0.4 mm wide, 1 mm of travel behind a 200 µm gap.
fn set_up(dir: &Path) -> PathBuf {
    let p = dir.join("setup.toml");
    std::fs::write(
        &p,
        "name = \"loop-validation-reduced\"\npreset = \"prep\"\nscale = \"quick\"\n\
         [powder]\nshape = \"spheres\"\n[process]\ngap_m = 200e-6\n\
         [domain]\nwidth_m = 0.4e-3\ntravel_m = 1.0e-3\npile_length_m = 0.7e-3\n\
         pile_height_m = 1.0e-3\npile_particles = 400\nsettle_time_s = 0.015\nframes = 2\n\
         [measure]\nmass_flow_bin_s = 1e-3\n",
    )
    .unwrap();
    p
}

#[test]
fn a_hidden_surface_energy_in_dem_data_is_named_and_recovered_by_the_dem_emulator() {
    let d = common::fresh_scratch("loop-validation");
    let s = set_up(&d);
    let emu = d.join("emulator");
    let (s, e) = (s.to_str().unwrap(), emu.to_str().unwrap());
    let truth = 0.008;
    let synthetic = format!("surface_energy={truth}");
    let (seed, seeds) = (1u64, 2u64);
    let r: Value = common::json(&[
        "loop",
        "--simulator",
        "emulator",
        "--emulator-base",
        "spread",
        "--scenario",
        s,
        "--powder",
        "prep",
        "--synthetic",
        &synthetic,
        "--candidates",
        "surface_energy,friction",
        "--search",
        "surface_energy=0:0.02,friction=0.05:0.8",
        "--seed",
        "1",
        "--seeds",
        "2",
        "--emulator-points",
        "4",
        "--emulator-seeds",
        "1",
        "--emulator",
        e,
        "--json",
    ]);
    let t = &r["synthetic"];
    assert_eq!(t["hidden"], "surface_energy", "{t}");
    assert_eq!(r["chosen"], "surface_energy", "{}", r["verdict"]);
    let c = common::loop_candidate(&r, "surface_energy");
    let ci = c["ci95"].as_array().unwrap();
    let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    assert!(
        lo <= truth && truth <= hi,
        "true γ {truth} outside the 95 % interval {lo}–{hi} (fitted {})",
        c["fitted"]
    );
    assert_eq!(t["within_ci95"], true);
    // the confirming DEM runs lower χ²
    let (before, after) = (
        common::num(&r, "chi2_before"),
        common::num(&r, "chi2_after"),
    );
    assert!(after < before, "χ² {before} → {after}");
    // no seed of the measurement or of the confirmation is a seed of the emulator's runs
    let check = &r["emulator"]["check"];
    let confirmation: BTreeSet<u64> = check["seeds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert_eq!(confirmation.len() as u64, seeds);
    let measurement: BTreeSet<u64> = (0..seeds)
        .map(|k| seed + tribospread::closure::synthetic::MEASUREMENT_SEED_OFFSET + k)
        .collect();
    let stored: Value =
        serde_json::from_str(&std::fs::read_to_string(emu.join("training.json")).unwrap()).unwrap();
    let runs = stored["runs"].as_array().unwrap();
    // the declared model's runs and 2 candidates × 4 strengths × 1 seed
    assert_eq!(runs.len() as u64, seeds + 8, "{}", runs.len());
    for run in runs {
        let s = run["seed"].as_u64().unwrap();
        assert!(
            !confirmation.contains(&s) && !measurement.contains(&s),
            "seed {s} of a training run is also a measurement or confirmation seed"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}
