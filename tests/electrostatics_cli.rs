//! `tribospread electrostatics pair`: the JSON contract, the sign convention, the far-field
//! limit and the refusal of bad input.

mod common;

use common::{fails_with, json};

fn pair(extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["electrostatics", "pair", "--json"];
    args.extend_from_slice(extra);
    json(&args)
}

#[test]
fn json_has_force_capacitance_matrix_potentials_and_energy() {
    let v = pair(&[
        "--radius-a",
        "50e-6",
        "--radius-b",
        "50e-6",
        "--gap",
        "20e-9",
        "--charge-a",
        "1e-14",
        "--charge-b",
        "0",
    ]);
    let f = v["force_N"].as_f64().unwrap();
    // a charged conductor attracts a neutral one
    assert!(f < 0.0, "force {f}");
    let c = &v["capacitance_matrix_F"];
    let c00 = c[0][0].as_f64().unwrap();
    let c01 = c[0][1].as_f64().unwrap();
    let c10 = c[1][0].as_f64().unwrap();
    assert!(c00 > 0.0 && c01 < 0.0);
    assert_eq!(c01, c10);
    let pot = v["potential_V"].as_array().unwrap();
    assert_eq!(pot.len(), 2);
    // the energy is ½ q·V
    let e = v["energy_J"].as_f64().unwrap();
    let half_qv = 0.5 * 1e-14 * pot[0].as_f64().unwrap();
    assert!((e - half_qv).abs() <= 1e-12 * e.abs());
}

#[test]
fn far_apart_the_force_is_coulomb() {
    let v = pair(&[
        "--radius-a",
        "10e-6",
        "--radius-b",
        "10e-6",
        "--gap",
        "1e-2",
        "--charge-a",
        "1e-14",
        "--charge-b",
        "-2e-14",
    ]);
    let f = v["force_N"].as_f64().unwrap();
    let point = v["point_charge_force_N"].as_f64().unwrap();
    assert!(f < 0.0);
    assert!((f / point - 1.0).abs() < 1e-3, "{f} vs {point}");
}

#[test]
fn a_film_keeps_touching_spheres_finite() {
    let v = pair(&[
        "--radius-a",
        "50e-6",
        "--radius-b",
        "50e-6",
        "--gap",
        "0",
        "--charge-a",
        "1e-14",
        "--charge-b",
        "1e-15",
        "--film-thickness",
        "18.9e-9",
        "--film-permittivity",
        "10",
    ]);
    assert!(v["force_N"].as_f64().unwrap().is_finite());
    let g = v["core_gap_equivalent_m"].as_f64().unwrap();
    assert!((g - 2.0 * 18.9e-9 / 10.0).abs() < 1e-18);
}

#[test]
fn bad_input_names_the_option() {
    let base = [
        "electrostatics",
        "pair",
        "--radius-b",
        "5e-5",
        "--gap",
        "1e-8",
        "--charge-a",
        "1e-14",
        "--charge-b",
        "0",
    ];
    let mut a: Vec<&str> = base.to_vec();
    a.extend_from_slice(&["--radius-a", "-5e-5"]);
    fails_with(&a, &["--radius-a"]);
    let mut a: Vec<&str> = base.to_vec();
    a.extend_from_slice(&["--radius-a", "NaN"]);
    fails_with(&a, &["--radius-a"]);
    fails_with(
        &[
            "electrostatics",
            "pair",
            "--radius-a",
            "5e-5",
            "--radius-b",
            "5e-5",
            "--gap",
            "-1e-9",
            "--charge-a",
            "0",
            "--charge-b",
            "0",
        ],
        &["--gap"],
    );
    fails_with(
        &[
            "electrostatics",
            "pair",
            "--radius-a",
            "5e-5",
            "--radius-b",
            "5e-5",
            "--gap",
            "1e-8",
            "--charge-a",
            "inf",
            "--charge-b",
            "0",
        ],
        &["--charge-a"],
    );
    fails_with(
        &[
            "electrostatics",
            "pair",
            "--radius-a",
            "5e-5",
            "--radius-b",
            "5e-5",
            "--gap",
            "0",
            "--charge-a",
            "0",
            "--charge-b",
            "0",
        ],
        &["--gap"],
    );
}
