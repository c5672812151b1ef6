//! End-to-end tests of `tribospread loop --simulator emulator`, trained on the surrogate (the
//! DEM is minutes per run): synthetic data with a hidden effect must be traced to that effect on
//! the emulator and confirmed by fresh base runs, reported in JSON and Markdown; the emulator
//! folder is reused exactly; bad folder contents stop the loop with one line and exit code 2.

use std::path::PathBuf;

mod common;
use common::{bin, fails_with, json, loop_candidate as candidate, num, stdout_ok};

fn tmp(name: &str) -> PathBuf {
    common::fresh_scratch(&format!("loopemu-{name}"))
}

const EMU: [&str; 4] = ["--simulator", "emulator", "--emulator-base", "surrogate"];

fn emulated(extra: &[&str]) -> serde_json::Value {
    let mut a: Vec<&str> = vec!["loop"];
    a.extend(EMU);
    a.extend(extra);
    a.push("--json");
    json(&a)
}

/// The hidden effect is named, its strength lies in the 95 % interval, and the confirming
/// base runs at the fitted strength are reported next to the emulator's prediction there.
fn recovers(powder: &str, effect: &str, strength: f64) {
    let spec = format!("{effect}={strength}");
    let r = emulated(&["--powder", powder, "--synthetic", &spec]);
    assert_eq!(r["chosen"], effect, "{powder} {spec}: {}", r["verdict"]);
    assert_eq!(r["synthetic"]["within_ci95"], true, "{powder} {spec}");
    let c = candidate(&r, effect);
    let e = &r["emulator"];
    assert!(
        e["base_simulator"]
            .as_str()
            .unwrap()
            .starts_with("surrogate"),
        "{e}"
    );
    let check = &e["check"];
    assert_eq!(check["effect"], effect);
    assert_eq!(num(check, "strength"), num(c, "fitted"));
    // the confirmation is the loop's rerun: same χ² on the base runs
    assert_eq!(num(check, "chi2_base"), num(&r, "rerun_chi2"));
    assert_eq!(num(&r, "chi2_after"), num(&r, "rerun_chi2"));
    assert!(num(&r, "chi2_after") < num(&r, "chi2_before"));
    let seeds = check["seeds"].as_array().unwrap();
    assert_eq!(seeds.len() as f64, num(&r, "seeds"));
    // the base runs agree with the emulator within its stated uncertainty (3σ per observable)
    let rows = check["observables"].as_array().unwrap();
    assert_eq!(rows.len() as f64, num(&r, "n_observables"));
    for o in rows {
        assert!(num(o, "emulator_sd") > 0.0, "{o}");
        assert!(num(o, "z").abs() < 3.0, "{powder} {spec}: {o}");
    }
    // base runs: declared + training design + confirmation
    let design = num(e, "points_per_candidate") * num(e, "seeds_per_point") * 5.0;
    assert_eq!(num(e, "training_runs"), design);
    assert_eq!(
        num(&r, "runs"),
        num(e, "declared_runs") + design + num(e, "confirmation_runs")
    );
}

#[test]
fn the_hidden_effect_is_named_on_the_emulator_and_confirmed_by_base_runs() {
    recovers("prep", "friction", 0.4);
    recovers("ga", "electrostatic_charge", 1e-4);
    recovers("ga", "surface_energy", 0.003);
}

#[test]
fn clean_data_come_back_with_nothing_added_and_no_confirmation() {
    let r = emulated(&["--powder", "ga", "--synthetic", "none"]);
    assert!(r["chosen"].is_null(), "{}", r["verdict"]);
    assert!(r["emulator"]["check"].is_null());
    assert_eq!(num(&r["emulator"], "confirmation_runs"), 0.0);
}

#[test]
fn the_text_report_compares_emulator_and_base() {
    let mut a: Vec<&str> = vec!["loop"];
    a.extend(EMU);
    a.extend(["--powder", "prep", "--synthetic", "friction=0.4"]);
    let out = bin().args(&a).output().unwrap();
    assert!(out.status.success());
    let md = String::from_utf8(out.stdout).unwrap();
    assert!(md.contains("## Emulator"), "{md}");
    assert!(
        md.contains("Emulator against base at the fitted point, friction"),
        "{md}"
    );
    assert!(md.contains("Simulator: emulator of surrogate"), "{md}");
    // progress on stderr without --json, none with it
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("emulator: ") && err.contains("base runs"),
        "{err}"
    );
    a.push("--json");
    let out = bin().args(&a).output().unwrap();
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_emulator_folder_is_reused_exactly() {
    let dir = tmp("reuse");
    let d = dir.join("emu");
    let ds = d.to_str().unwrap();
    let args = [
        "--powder",
        "prep",
        "--synthetic",
        "friction=0.4",
        "--emulator",
        ds,
        "--emulator-points",
        "6",
    ];
    let first = emulated(&args);
    assert!(d.join("training.json").exists() && d.join("emulator.json").exists());
    let e1 = &first["emulator"];
    assert_eq!(num(e1, "runs_reused"), 0.0);
    assert_eq!(e1["hyperparameters_reused"], false);
    // units in the keys of the stored files
    let hyper = std::fs::read_to_string(d.join("emulator.json")).unwrap();
    for key in [
        "noise_sd_pct",
        "signal_sd_um",
        "search_hi_C_per_kg",
        "length_scales_1",
    ] {
        assert!(
            hyper.contains(&format!("\"{key}\"")),
            "{key} not in emulator.json"
        );
    }
    let training = std::fs::read_to_string(d.join("training.json")).unwrap();
    assert!(
        training.contains("\"packing_density_pct\"") && training.contains("\"strength_J_per_m2\"")
    );

    let second = emulated(&args);
    let e2 = &second["emulator"];
    assert_eq!(
        num(e2, "runs_reused"),
        num(e1, "declared_runs") + num(e1, "training_runs")
    );
    assert_eq!(num(e2, "runs_computed"), num(e2, "confirmation_runs"));
    assert_eq!(e2["hyperparameters_reused"], true);
    // everything else is identical, to the last digit
    for key in [
        "candidates",
        "observables",
        "verdict",
        "chi2_before",
        "chi2_after",
    ] {
        assert_eq!(first[key], second[key], "{key}");
    }
    assert_eq!(e1["candidates"], e2["candidates"]);
    assert_eq!(e1["check"], e2["check"]);

    // more design points: the stored runs are reused where the plan has them, the
    // hyperparameters are refitted for the new training data
    let mut more = args.to_vec();
    more[7] = "7";
    let third = emulated(&more);
    assert_eq!(third["emulator"]["hyperparameters_reused"], false);
    assert!(num(&third["emulator"], "runs_reused") >= num(e1, "declared_runs"));
}

#[test]
fn the_loop_on_the_emulator_is_independent_of_threads() {
    let mut a: Vec<&str> = vec!["loop"];
    a.extend(EMU);
    a.extend([
        "--powder",
        "ga",
        "--synthetic",
        "shape=0.5",
        "--emulator-points",
        "6",
        "--json",
    ]);
    let one = bin()
        .args(&a)
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap();
    let three = bin()
        .args(&a)
        .env("RAYON_NUM_THREADS", "3")
        .output()
        .unwrap();
    assert!(one.status.success());
    assert_eq!(one.stdout, three.stdout);
}

#[test]
fn bad_emulator_folder_contents_are_one_line_errors() {
    let dir = tmp("bad");
    let run_with = |d: &PathBuf| -> Vec<String> {
        let mut a: Vec<String> = vec!["loop".into()];
        a.extend(EMU.iter().map(|s| s.to_string()));
        a.extend(
            [
                "--powder",
                "prep",
                "--synthetic",
                "friction=0.4",
                "--emulator-points",
                "4",
                "--emulator",
            ]
            .iter()
            .map(|s| s.to_string()),
        );
        a.push(d.to_str().unwrap().into());
        a
    };

    // not JSON
    let d = dir.join("garbage");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("training.json"), "{ not json").unwrap();
    let a = run_with(&d);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    fails_with(&a, &["training.json", "line 1", "not JSON"]);

    // a good folder, then damaged
    let d = dir.join("good");
    let a = run_with(&d);
    let args: Vec<&str> = a.iter().map(String::as_str).collect();
    stdout_ok(&args);
    let training = std::fs::read_to_string(d.join("training.json")).unwrap();
    let hyper = std::fs::read_to_string(d.join("emulator.json")).unwrap();

    // a bit pattern that is not hex
    let mut v: serde_json::Value = serde_json::from_str(&training).unwrap();
    v["runs"][3]["si_bits"]["sa"] = serde_json::json!("zz");
    std::fs::write(d.join("training.json"), v.to_string()).unwrap();
    fails_with(
        &args,
        &[
            "training.json",
            "runs[3].si_bits.sa",
            "not a hex bit pattern",
        ],
    );

    // runs of another base simulator
    let mut v: serde_json::Value = serde_json::from_str(&training).unwrap();
    v["base_simulator"] = serde_json::json!("spread (quick)");
    std::fs::write(d.join("training.json"), v.to_string()).unwrap();
    fails_with(
        &args,
        &[
            "training.json",
            "base simulator",
            "another --emulator folder",
        ],
    );

    // runs of another declared model
    let mut v: serde_json::Value = serde_json::from_str(&training).unwrap();
    v["declared_model"]["sliding_friction"] = serde_json::json!(0.5);
    std::fs::write(d.join("training.json"), v.to_string()).unwrap();
    fails_with(&args, &["training.json", "another declared model"]);

    // hyperparameters: a missing key, a non-positive value, a foreign file
    std::fs::write(d.join("training.json"), &training).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&hyper).unwrap();
    v["candidates"][1]["gps"][0]
        .as_object_mut()
        .unwrap()
        .remove("hyperparameter_bits");
    std::fs::write(d.join("emulator.json"), v.to_string()).unwrap();
    fails_with(
        &args,
        &[
            "emulator.json",
            "candidates[1].gps[0]",
            "hyperparameter_bits",
        ],
    );
    let mut v: serde_json::Value = serde_json::from_str(&hyper).unwrap();
    v["candidates"][0]["gps"][0]["hyperparameter_bits"]["signal_var_standardised"] =
        serde_json::json!(format!("{:016x}", (-1.0f64).to_bits()));
    std::fs::write(d.join("emulator.json"), v.to_string()).unwrap();
    fails_with(&args, &["emulator.json", "finite and > 0"]);
    std::fs::write(d.join("emulator.json"), "{\"format\": 3}").unwrap();
    fails_with(&args, &["emulator.json", "format"]);

    // a file where the folder should be, and bad options
    let f = dir.join("a-file");
    std::fs::write(&f, "x").unwrap();
    let a = run_with(&f);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    fails_with(&a, &["--emulator", "not a folder"]);
    fails_with(
        &["loop", "--emulator", "some-folder"],
        &["--emulator", "--simulator emulator"],
    );
    fails_with(
        &["loop", "--simulator", "emulator", "--emulator-base", "dem"],
        &["--emulator-base", "dem"],
    );
    fails_with(
        &["loop", "--simulator", "emulator", "--emulator-points", "2"],
        &["--emulator-points"],
    );
    fails_with(
        &[
            "loop",
            "--simulator",
            "emulator",
            "--emulator-kernel",
            "rbf",
        ],
        &["--emulator-kernel", "rbf"],
    );
}
