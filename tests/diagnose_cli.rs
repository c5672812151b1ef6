//! End-to-end tests of `tribospread diagnose`: the JSON contract, the real files' effects,
//! a generated spectrum with an undeclared lead inductance, and bad input.

use std::process::{Command, Output};

mod common;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tribospread"))
        .args(args)
        .output()
        .expect("run tribospread")
}

fn shared(name: &str) -> String {
    common::shared_or_panic(&format!("data/eis/{name}"))
        .to_string_lossy()
        .into_owned()
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

#[test]
fn json_contract_and_inductive_cell() {
    let v = json(&[
        "diagnose",
        &shared("hybriddrt__EISGALV_EISTest3.DTA"),
        "--json",
    ]);
    for k in ["file", "base", "kk", "steps", "final"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    for k in ["circuit", "rel_rmse", "bic", "aic"] {
        assert!(v["base"].get(k).is_some(), "base.{k}");
    }
    for k in ["valid", "mu", "M"] {
        assert!(v["kk"].get(k).is_some(), "kk.{k}");
    }
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps[0]["effect"], "series_inductance");
    for k in [
        "effect",
        "meaning",
        "circuit",
        "rel_rmse_before",
        "rel_rmse_after",
        "delta_criterion",
        "parameters",
    ] {
        assert!(steps[0].get(k).is_some(), "steps[0].{k}");
    }
    assert!(
        steps[0]["rel_rmse_after"].as_f64().unwrap()
            < steps[0]["rel_rmse_before"].as_f64().unwrap()
    );
    // R_o and τ of the oxide arc after every step, with standard errors (σ > 0, σ < value)
    for s in steps {
        let ox = &s["oxide"];
        for (k, e) in [("R_o_ohm", "R_o_stderr_ohm"), ("tau_s", "tau_stderr_s")] {
            let (x, sx) = (ox[k].as_f64().unwrap(), ox[e].as_f64().unwrap());
            assert!(x > 0.0 && sx > 0.0 && sx < x, "{k} {x} ± {sx}");
        }
    }
    // the README's ladder: L ≈ 28 nH
    let l = steps[0]["parameters"]["L2"]["value"].as_f64().unwrap();
    assert!((2.0e-8..4.0e-8).contains(&l), "L = {l}");
    let fin = &v["final"];
    assert!(fin["parameters"]["R0"]["unit"] == "Ohm");
    assert!(fin.get("derived").is_some());
}

#[test]
fn dummy_cell_gets_at_most_an_inductance_and_drifting_data_one_step() {
    let v = json(&[
        "diagnose",
        &shared("impedancepy__Circuit3_EIS_1.z"),
        "--json",
        "--criterion",
        "aic",
    ]);
    for s in v["steps"].as_array().unwrap() {
        assert_eq!(s["effect"], "series_inductance");
    }
    // README: Gamry example data show drift in Lin-KK
    let v = json(&[
        "diagnose",
        &shared("impedancepy__exampleDataGamry.DTA"),
        "--json",
    ]);
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 1);
    assert_eq!(steps[0]["effect"], "non_stationary");
    assert_eq!(steps[0]["circuit"], v["base"]["circuit"]);
    assert_eq!(v["kk"]["valid"], false);
}

#[test]
fn clean_generated_spectrum_has_no_steps_and_text_report_plots() {
    // R0-p(R1,C1) at the paper's GA values, exact: nothing is missing
    let dir = std::env::temp_dir().join(format!("tribospread-diag-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut t = String::from("f,Z',Z''\n");
    for i in 0..=63 {
        let f = 2e6 * 10f64.powf(-(i as f64) / 10.0);
        let w = 2.0 * std::f64::consts::PI * f;
        let (r0, r1, tau) = (483.2, 90152.7, 3.28e-6);
        let d = 1.0 + (w * tau) * (w * tau);
        t.push_str(&format!("{f},{},{}\n", r0 + r1 / d, -r1 * w * tau / d));
    }
    let p = dir.join("ga.csv");
    std::fs::write(&p, t).unwrap();
    let v = json(&["diagnose", p.to_str().unwrap(), "--json"]);
    assert_eq!(v["steps"].as_array().unwrap().len(), 0);
    let png = dir.join("d.png");
    let o = run(&[
        "diagnose",
        p.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("nothing is missing"));
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
}

#[test]
fn bad_input() {
    for (args, frag) in [
        (vec!["diagnose", "/nonexistent/x.csv"], "cannot read"),
        (
            vec!["diagnose", "FILE", "--criterion", "r2"],
            "--criterion 'r2'",
        ),
        (
            vec!["diagnose", "FILE", "--circuit", "R0-p(R1,"],
            "character 9",
        ),
    ] {
        let f = shared("impedancepy__Circuit3_EIS_1.z");
        let args: Vec<&str> = args
            .iter()
            .map(|a| if *a == "FILE" { f.as_str() } else { a })
            .collect();
        let o = run(&args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains(frag) && e.trim_end().lines().count() == 1, "{e}");
    }
}

/// A stray capacitance of twice the oxide's across a PREP cell, on the paper's 1 Hz–2 MHz
/// sweep: named, but R_o and τ are not identifiable there (σ(R_o) ≈ 6 %, docs/impedance.md),
/// and the text report says so; the dummy cell Circuit3 (a well-determined lead L) gets no note.
#[test]
fn weakly_determined_oxide_is_flagged() {
    use impedance::synth::{log_frequencies, spectrum};
    let (rm, ro, tau) = (472.7, 569.2, 0.12e-6);
    let c = impedance::Circuit::parse("p(R0-p(R1,C1),C2)").unwrap();
    let f = log_frequencies(1.0, 2e6, 10);
    let s = spectrum(
        &c,
        &[rm, ro, tau / ro, 2.0 * tau / ro],
        &f,
        0.003,
        28,
        "prep",
    );
    let mut t = String::from("f_Hz,Zre_ohm,Zim_ohm\n");
    for (f, z) in s.freq.iter().zip(&s.z) {
        t.push_str(&format!("{f:.9e},{:.12e},{:.12e}\n", z.re, z.im));
    }
    let dir = std::env::temp_dir().join(format!("tribospread-diag-weak-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("prep_stray.csv");
    std::fs::write(&p, t).unwrap();
    let o = run(&["diagnose", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("parallel_capacitance"), "{out}");
    assert!(out.contains("weakly determined"), "{out}");
    let o = run(&["diagnose", &shared("impedancepy__Circuit3_EIS_1.z")]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("weakly determined"));
}
