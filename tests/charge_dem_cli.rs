//! End to end: `tribospread fit --json` on a spectrum reconstructed from the paper's GA circuit
//! → `tribospread charge FIT.json --json` → a short `tribospread dem run` whose `[charge]`
//! reads that JSON: charged particles touching the grounded plate lose their charge, isolated
//! ones keep it.

use std::f64::consts::PI;
use std::path::PathBuf;

mod common;
use common::{bin, stdout_ok};

fn tmp(name: &str) -> PathBuf {
    common::scratch("charge-dem").join(name)
}

const R: f64 = 50e-6;

fn scenario(charge_json: &PathBuf, data: &PathBuf, extra: &str) -> String {
    let lib = concat!(env!("CARGO_MANIFEST_DIR"), "/data/materials.toml");
    format!(
        r#"kind = "lammps_data"
steps = 200
gravity = [0.0, 0.0, -9.81]
materials_file = "{lib}"
[materials.GA_SUS304]
sim_youngs_modulus = 193e6
[materials.stainless_steel]
sim_youngs_modulus = 203e6
[domain]
lo = [0.0, 0.0, -1e-4]
hi = [2e-3, 2e-3, 2e-3]
periodic = [true, true, false]
[bed]
file = "{}"
material = "GA_SUS304"
[[wall]]
kind = "plane"
name = "plate"
material = "stainless_steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[charge]
from_json = "{}"
initial_q_per_m = 1e-5
{extra}
[output]
csv_every = 50
"#,
        data.display(),
        charge_json.display()
    )
}

/// `tag` keeps the files of tests that run at the same time apart.
fn spectrum_fit_charge(tag: &str) -> PathBuf {
    // the paper's GA powder: R_m + R_o || C, 1 Hz - 2 MHz, 10 points per decade
    let (rm, ro, tau) = (483.2f64, 90152.7f64, 3.28e-6f64);
    let c = tau / ro;
    let mut csv = String::new();
    for k in 0..=63 {
        let f = 10f64.powf(k as f64 / 10.0);
        if f > 2e6 {
            break;
        }
        let w = 2.0 * PI * f;
        let d = 1.0 + (w * ro * c).powi(2);
        csv.push_str(&format!(
            "{f:.10e},{:.10e},{:.10e}\n",
            rm + ro / d,
            -ro * w * ro * c / d
        ));
    }
    let spec = tmp(&format!("{tag}_ga_spectrum.csv"));
    std::fs::write(&spec, csv).unwrap();
    let fit = tmp(&format!("{tag}_ga_fit.json"));
    std::fs::write(&fit, stdout_ok(&["fit", spec.to_str().unwrap(), "--json"])).unwrap();
    let charge = tmp(&format!("{tag}_ga_charge.json"));
    std::fs::write(
        &charge,
        stdout_ok(&["charge", fit.to_str().unwrap(), "--powder", "ga", "--json"]),
    )
    .unwrap();
    charge
}

fn bed(tag: &str) -> PathBuf {
    // ids 1, 2 rest on the plate (1 nm overlap); ids 3, 4 float 5 radii up, far apart
    let d = tmp(&format!("{tag}_bed.data"));
    let rows = [
        (1, 5e-4, 5e-4, R - 1e-9),
        (2, 1.5e-3, 5e-4, R - 1e-9),
        (3, 5e-4, 1.5e-3, 6.0 * R),
        (4, 1.5e-3, 1.5e-3, 6.0 * R),
    ];
    let mut s = String::from("four spheres\n\n4 atoms\n1 atom types\n\n0 2e-3 xlo xhi\n0 2e-3 ylo yhi\n-1e-4 2e-3 zlo zhi\n\nAtoms # sphere\n\n");
    for (id, x, y, z) in rows {
        s.push_str(&format!("{id} 1 {:e} 7970 {x:e} {y:e} {z:e}\n", 2.0 * R));
    }
    std::fs::write(&d, s).unwrap();
    d
}

#[test]
fn particles_touching_the_grounded_plate_lose_their_charge_and_isolated_ones_keep_it() {
    let charge = spectrum_fit_charge("plate");
    let v: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(&charge)
            .unwrap()
            .lines()
            .next()
            .unwrap(),
    )
    .unwrap();
    let g = v["dem"]["contact_conductance_per_reff_S_per_m"]
        .as_f64()
        .unwrap();
    assert!(
        (g - 4.0 / 5710.5).abs() < 1e-9 * g,
        "the GA DC resistivity reaches the DEM: {g}"
    );
    let data = bed("plate");
    let scn = tmp("charge.toml");
    std::fs::write(&scn, scenario(&charge, &data, "")).unwrap();
    let out = tmp("run");
    stdout_ok(&[
        "dem",
        "run",
        scn.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    let w = dem::checkpoint::load(&out.join("checkpoint.bin")).unwrap();
    let q0 = 1e-5 * 7970.0 * 4.0 / 3.0 * PI * R * R * R;
    for i in 0..w.spheres.len() {
        let q = w.spheres.charge[i];
        match w.spheres.id[i] {
            1 | 2 => assert!(
                q.abs() < 1e-6 * q0,
                "id {} on the plate kept {q:e} C",
                w.spheres.id[i]
            ),
            _ => assert_eq!(q, q0, "id {} is isolated", w.spheres.id[i]),
        }
    }
    let st = w.charge.as_ref().unwrap();
    assert!(
        (st.to_ground_c - 2.0 * q0).abs() < 1e-3 * q0,
        "to ground {:e}",
        st.to_ground_c
    );
    // the frame carries the charge history
    let frames = std::fs::read_dir(out.join("frames")).unwrap();
    let vtp = frames
        .filter_map(|e| e.ok())
        .find(|e| e.path().extension().is_some_and(|x| x == "vtp"))
        .unwrap();
    let text = std::fs::read_to_string(vtp.path()).unwrap();
    assert!(
        text.contains("charge_C")
            && text.contains("charge_transferred_C")
            && text.contains("charge_contacts")
    );
}

#[test]
fn bad_charge_keys_are_one_line_errors() {
    let charge = spectrum_fit_charge("bad-keys");
    let data = bed("bad-keys");
    let scn = tmp("bad.toml");
    std::fs::write(&scn, scenario(&charge, &data, "grounded = [\"blade\"]")).unwrap();
    let out = bin()
        .args([
            "dem",
            "run",
            scn.to_str().unwrap(),
            "--out",
            tmp("bad").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("charge.grounded") && err.contains("blade"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    let missing = tmp("missing.toml");
    std::fs::write(&missing, scenario(&tmp("nope.json"), &data, "")).unwrap();
    let out = bin()
        .args([
            "dem",
            "run",
            missing.to_str().unwrap(),
            "--out",
            tmp("bad2").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("charge.from_json"));
}
