//! End-to-end tests of `tribospread fit` and `tribospread validate`: real files, the JSON
//! contract, and every bad-input case (one line, file + place + problem, exit code 2).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tribospread"))
}

mod common;

fn shared(name: &str) -> PathBuf {
    common::shared_or_panic(&format!("data/eis/{name}"))
}

fn tmp(name: &str, content: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tribospread-imp-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&p, content).unwrap();
    p
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run tribospread")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// A bad input: exit 2, one line on stderr containing every fragment, no panic.
fn bad(args: &[&str], fragments: &[&str]) {
    let o = run(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    assert_eq!(
        e.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {e}"
    );
    assert!(!e.contains("panicked"), "{e}");
    for f in fragments {
        assert!(e.contains(f), "{args:?}: '{f}' not in: {e}");
    }
}

fn rc_csv() -> String {
    // R0-p(R1,C1) with R0 = 100, R1 = 1000, C1 = 1e-6, exact
    let mut s = String::from("f,Z',Z''\n");
    for i in 0..30 {
        let f = 10f64.powf(i as f64 / 5.0);
        let w = 2.0 * std::f64::consts::PI * f;
        let (r, c) = (1000.0, 1e-6);
        let d = 1.0 + (w * r * c).powi(2);
        s.push_str(&format!("{f},{},{}\n", 100.0 + r / d, -w * r * r * c / d));
    }
    s
}

#[test]
fn fit_json_contract_on_the_dummy_cell() {
    let p = shared("impedancepy__Circuit3_EIS_1.z");
    let o = run(&["fit", p.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    for k in [
        "file",
        "circuit",
        "weight",
        "n_points",
        "parameters",
        "correlation",
        "chi2",
        "chi2_reduced",
        "rel_rmse",
        "aic",
        "bic",
        "derived",
        "converged",
    ] {
        assert!(keys.contains(&k), "missing {k}");
    }
    assert_eq!(keys.len(), 13, "{keys:?}");
    assert_eq!(v["circuit"], "R0-p(R1,C1)");
    assert_eq!(v["n_points"], 53);
    let r1 = &v["parameters"]["R1"];
    assert!((r1["value"].as_f64().unwrap() / 4630.0 - 1.0).abs() < 0.01);
    assert_eq!(r1["unit"], "Ohm");
    let ci = r1["ci95"].as_array().unwrap();
    assert!(ci[0].as_f64().unwrap() < 4632.0 && ci[1].as_f64().unwrap() > 4632.0);
    for k in ["R_m_ohm", "R_o_ohm", "C_F", "tau_s", "f_apex_Hz"] {
        assert!(v["derived"][k]["value"].as_f64().unwrap() > 0.0, "{k}");
        assert!(v["derived"][k]["stderr"].as_f64().unwrap() > 0.0, "{k}");
    }
    // τ = R1·C1 and f_apex = 1/(2πτ), independently of the crate's own derivation
    let tau = v["parameters"]["R1"]["value"].as_f64().unwrap()
        * v["parameters"]["C1"]["value"].as_f64().unwrap();
    assert!((v["derived"]["tau_s"]["value"].as_f64().unwrap() / tau - 1.0).abs() < 1e-9);
    assert_eq!(v["correlation"]["R1"]["R1"], 1.0);
}

#[test]
fn folder_is_fitted_in_parallel_one_object_each() {
    let a = tmp("batch/a.csv", &rc_csv());
    tmp("batch/b.csv", &rc_csv());
    let dir = a.parent().unwrap();
    let o = run(&["fit", dir.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2);
    for l in lines {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        assert!((v["derived"]["tau_s"]["value"].as_f64().unwrap() / 1e-3 - 1.0).abs() < 1e-6);
    }
}

#[test]
fn fit_options_table_plot_and_validate() {
    let p = tmp("rc.csv", &rc_csv());
    let png = p.with_extension("png");
    let o = run(&[
        "fit",
        p.to_str().unwrap(),
        "--fix",
        "R0=100",
        "--initial",
        "R1=900",
        "--weight",
        "unit",
        "--plot",
        png.to_str().unwrap(),
        "--fmin",
        "1",
        "--fmax",
        "1e5",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let t = String::from_utf8(o.stdout).unwrap();
    assert!(t.contains("fixed") && t.contains("tau_s"), "{t}");
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    let o = run(&[
        "validate",
        shared("impedancepy__Circuit3_EIS_1.z").to_str().unwrap(),
        "--c",
        "0.69",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["M"], 10);
    assert!((v["mu"].as_f64().unwrap() - 0.68438).abs() < 1e-4);
    assert_eq!(v["valid"], true);
    assert_eq!(v["residuals"].as_array().unwrap().len(), 53);
    let o = run(&[
        "validate",
        shared("impedancepy__exampleDataGamry.DTA")
            .to_str()
            .unwrap(),
        "--check",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let o = run(&[
        "fit",
        shared("pyeis__ex1.mpt").to_str().unwrap(),
        "--cycle",
        "2",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8(o.stdout).unwrap().contains("cycle 2"));
}

#[test]
fn bad_input_is_one_line_with_exit_code_2() {
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let missing = std::env::temp_dir().join("tribospread-no-such-file.csv");
    bad(&["fit", &s(&missing)], &["no-such-file.csv", "cannot read"]);
    bad(&["fit", &s(&tmp("empty.csv", ""))], &["empty.csv", "empty"]);
    bad(
        &[
            "fit",
            &s(&tmp("prose.txt", "dear reader,\nthis is a letter\n")),
        ],
        &["prose.txt", "line 1", "unknown format"],
    );
    bad(
        &[
            "fit",
            &s(&tmp("cell.csv", "1,2,3\n2,abc,3\n3,2,1\n4,2,1\n")),
        ],
        &["cell.csv", "line 2", "('abc') is not a number"],
    );
    bad(
        &[
            "fit",
            &s(&tmp("nan.csv", "1,2,-3\n2,NaN,-3\n3,2,-1\n4,2,-1\n")),
        ],
        &["nan.csv", "line 2", "NaN or infinite"],
    );
    bad(
        &[
            "fit",
            &s(&tmp("inf.csv", "1,2,-3\n2,2,inf\n3,2,-1\n4,2,-1\n")),
        ],
        &["inf.csv", "line 2", "NaN or infinite"],
    );
    bad(
        &[
            "fit",
            &s(&tmp("zero.csv", "1,2,-3\n0,2,-3\n3,2,-1\n4,2,-1\n")),
        ],
        &["zero.csv", "line 2", "not positive"],
    );
    bad(
        &[
            "fit",
            &s(&tmp("neg.csv", "1,2,-3\n-5,2,-3\n3,2,-1\n4,2,-1\n")),
        ],
        &["neg.csv", "line 2", "not positive"],
    );
    bad(
        &[
            "fit",
            &s(&tmp("dup.csv", "1,2,-3\n2,2,-3\n2,2,-1\n4,2,-1\n")),
        ],
        &["dup.csv", "line 3", "duplicates line 2"],
    );
    bad(
        &["fit", &s(&tmp("few.csv", "1,2,-3\n2,2,-3\n"))],
        &["few.csv", "2 points are fewer than the 3 free parameters"],
    );
    let good = tmp("good.csv", &rc_csv());
    bad(
        &["fit", &s(&good), "--circuit", "R0-p(R1,C1"],
        &["--circuit", "character 11", "missing ')'"],
    );
    bad(
        &["fit", &s(&good), "--circuit", "R0-Q1"],
        &["--circuit", "character 4", "unknown element 'Q1'"],
    );
    bad(
        &["fit", &s(&good), "--initial", "R7=3"],
        &["--initial R7", "not a parameter of R0-p(R1,C1)"],
    );
    bad(
        &["fit", &s(&good), "--fix", "CPE1_1=0.9"],
        &["--fix CPE1_1", "not a parameter"],
    );
    bad(
        &["fit", &s(&good), "--fix", "R0"],
        &["--fix", "not NAME=VALUE"],
    );
    bad(
        &["fit", &s(&good), "--weight", "heavy"],
        &["--weight 'heavy'"],
    );
    bad(
        &["fit", &s(&good), "--plot", "out.pdf"],
        &["out.pdf", "unknown figure format"],
    );
    bad(
        &["fit", &s(&good), "--fmin", "10", "--fmax", "1"],
        &["--fmin 10 must be below --fmax 1"],
    );
    bad(
        &["validate", &s(&tmp("v.csv", "1,2,-3\n1,2,-3\n"))],
        &["v.csv", "line 2", "duplicates"],
    );
    bad(
        &["fit", &s(&shared("pyeis__ex1.mpt")), "--cycle", "7"],
        &["ex1.mpt", "--cycle 7"],
    );
}

#[test]
fn every_subcommand_help_has_an_example() {
    for sub in ["fit", "validate", "diagnose", "demo"] {
        let o = run(&[sub, "--help"]);
        let t = String::from_utf8(o.stdout).unwrap();
        assert!(
            t.contains("Examples:") && t.contains(&format!("tribospread {sub} ")),
            "{sub}: {t}"
        );
    }
}
