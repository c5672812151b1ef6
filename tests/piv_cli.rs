//! End-to-end tests of `tribospread piv`.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_tribospread");

fn data(name: &str) -> String {
    format!("{}/../shared/data/piv/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(BIN)
        .arg("piv")
        .args(args)
        .output()
        .expect("run tribospread");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tribospread-piv-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn json_lines(s: &str) -> Vec<Value> {
    s.lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect()
}

#[test]
fn json_shape_of_a_real_pair() {
    let (a, b) = (
        data("openpiv__exp1_001_a.bmp"),
        data("openpiv__exp1_001_b.bmp"),
    );
    let (code, out, err) = run(&[&a, &b, "--json"]);
    assert_eq!(code, 0, "{err}");
    let objs = json_lines(&out);
    assert_eq!(objs.len(), 1);
    let o = &objs[0];
    for key in [
        "frame_a", "frame_b", "window", "overlap", "search", "units", "vectors",
    ] {
        assert!(o.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(o["frame_a"], a.as_str());
    assert_eq!(
        (
            o["window"].as_u64(),
            o["overlap"].as_u64(),
            o["search"].as_u64()
        ),
        (Some(32), Some(16), Some(32))
    );
    assert_eq!(o["units"]["u"], "px/frame");
    let v = o["vectors"].as_array().unwrap();
    // 511 × 369 px, 32 px windows, step 16: 30 × 22 (the data README's grid).
    assert_eq!(v.len(), 660);
    for key in ["x", "y", "u", "v", "s2n", "valid"] {
        assert!(v[0].get(key).is_some(), "vector lacks {key}");
    }
    // Window centres: the grid is centred (7 px leftover in x → first centre 16 + 7).
    assert_eq!(v[0]["x"].as_f64(), Some(23.0));
    assert_eq!(v[0]["y"].as_f64(), Some(16.0));
    // Nearly uniform flow of about +5.2 px/frame downward (data README: OpenPIV medians
    // 5.147–5.217 px/frame for v, −0.09 to −0.12 for u).
    let mv = o["median_v"].as_f64().unwrap();
    let mu = o["median_u"].as_f64().unwrap();
    assert!(
        (mv - 5.18).abs() < 0.1 && (mu + 0.1).abs() < 0.1,
        "median u {mu}, v {mv}"
    );
    let valid = v.iter().filter(|x| x["valid"] == true).count();
    assert!(valid > 550, "{valid} valid");
}

#[test]
fn openpiv_mode_reproduces_the_reference_field() {
    let (a, b) = (
        data("openpiv__exp1_001_a.bmp"),
        data("openpiv__exp1_001_b.bmp"),
    );
    let (code, out, err) = run(&[
        &a,
        &b,
        "--json",
        "--openpiv",
        "--search",
        "64",
        "--no-replace",
    ]);
    assert_eq!(code, 0, "{err}");
    let o = &json_lines(&out)[0];
    let v = o["vectors"].as_array().unwrap();
    assert_eq!(v.len(), 70);
    // First rows of reference/exp1_001__ws32_ov16_sa64.csv (u, v by row-major order).
    let text = std::fs::read_to_string(data("reference/exp1_001__ws32_ov16_sa64.csv")).unwrap();
    for (k, line) in text.lines().skip(1).enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let (u, vv): (f64, f64) = (f[4].parse().unwrap(), f[5].parse().unwrap());
        let (gu, gv) = (v[k]["u"].as_f64().unwrap(), v[k]["v"].as_f64().unwrap());
        assert!(
            (gu - u).abs() < 1e-9 && (gv - vv).abs() < 1e-9,
            "vector {k}: ({gu}, {gv}) vs ({u}, {vv})"
        );
    }
}

#[test]
fn calibration_scales_velocities_and_names_units() {
    let (a, b) = (
        data("openpiv__exp1_001_a.bmp"),
        data("openpiv__exp1_001_b.bmp"),
    );
    let (_, px, _) = run(&[&a, &b, "--json"]);
    let dir = tmpdir("cal");
    let cal = dir.join("cal.toml");
    std::fs::write(&cal, "um_per_px = 10.0\ndt_s = 0.001\n").unwrap();
    let (code, si, err) = run(&[&a, &b, "--json", "--calibration", cal.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (p, s) = (&json_lines(&px)[0], &json_lines(&si)[0]);
    assert_eq!(s["units"]["u"], "m/s");
    assert_eq!(s["units"]["x"], "px");
    // 10 µm/px over 1 ms: 1 px/frame = 0.01 m/s.
    let (vp, vs) = (
        p["median_v"].as_f64().unwrap(),
        s["median_v"].as_f64().unwrap(),
    );
    assert!((vs - 0.01 * vp).abs() < 1e-12, "{vs} vs {vp}");
    // Flags override the file's dt.
    let (_, f, _) = run(&[
        &a,
        &b,
        "--json",
        "--calibration",
        cal.to_str().unwrap(),
        "--dt",
        "0.002",
    ]);
    let vf = json_lines(&f)[0]["median_v"].as_f64().unwrap();
    assert!((vf - 0.005 * vp).abs() < 1e-12);
}

#[test]
fn bad_input_gives_one_line_and_exit_2() {
    let a = data("openpiv__exp1_001_a.bmp");
    let dir = tmpdir("bad");
    let not_image = dir.join("notes.png");
    std::fs::write(&not_image, "not an image").unwrap();
    let mask = dir.join("mask.toml");
    std::fs::write(&mask, "[[rect]]\nx0 = 1\ny0 = 2\nx1 = 3\n").unwrap();
    let cal = dir.join("cal.toml");
    std::fs::write(&cal, "um_per_px = \"five\"\n").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["missing.png".into(), a.clone()], "missing.png"),
        (
            vec![not_image.display().to_string(), a.clone()],
            "notes.png",
        ),
        (
            vec![a.clone(), data("openpiv__2image_00.decoded.png")],
            "px",
        ),
        (
            vec![
                a.clone(),
                a.clone(),
                "--window".into(),
                "30".into(),
                "--overlap".into(),
                "40".into(),
            ],
            "--overlap",
        ),
        (
            vec![a.clone(), a.clone(), "--window".into(), "33".into()],
            "window",
        ),
        (
            vec![a.clone(), a.clone(), "--range-u".into(), "5".into()],
            "--range-u",
        ),
        (
            vec![
                a.clone(),
                a.clone(),
                "--mask".into(),
                mask.display().to_string(),
            ],
            "rect[0]: missing key `y1`",
        ),
        (
            vec![
                a.clone(),
                a.clone(),
                "--calibration".into(),
                cal.display().to_string(),
            ],
            "um_per_px",
        ),
        (
            vec!["--sequence".into(), dir.join("*.tif").display().to_string()],
            "no file matches",
        ),
        (vec![a.clone()], "FRAME_A FRAME_B"),
        (
            vec![
                a.clone(),
                a.clone(),
                "--normalisation".into(),
                "fancy".into(),
            ],
            "fancy",
        ),
    ];
    for (args, needle) in cases {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out, err) = run(&refs);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: stdout {out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: `{needle}` not in {err}");
    }
}

/// Frames rendered by `piv::render` from particles with a known velocity (a sheared layer
/// moving along +x, like the top of a pile pushed by the blade), processed through the CLI:
/// the measured velocity in m/s matches the particles' velocity.
#[test]
fn rendered_sequence_gives_the_particle_velocity() {
    use piv::render::{render_frame, Camera, ParticleSlice};
    let dir = tmpdir("seq");
    let cam = Camera::new(10e-6, 256, 192); // 10 µm/px, 2.56 × 1.92 mm
    let dt = 1e-3; // 1000 frames/s
                   // Particles of 30–60 µm diameter in a loose monolayer; velocity v_x(z) = 1 mm/s + 2 s⁻¹ · z.
    let mut state = 99u64;
    let mut rnd = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 2500;
    let x0: Vec<f64> = (0..n).map(|_| -0.2e-3 + rnd() * 3.0e-3).collect();
    let z: Vec<f64> = (0..n).map(|_| rnd() * 1.92e-3).collect();
    let r: Vec<f64> = (0..n).map(|_| 15e-6 + rnd() * 15e-6).collect();
    let depth: Vec<f64> = (0..n).map(|_| rnd() * 1e-4).collect();
    let vx = |z: f64| 1e-3 + 2.0 * z;
    for f in 0..3 {
        let x: Vec<f64> = (0..n).map(|k| x0[k] + vx(z[k]) * dt * f as f64).collect();
        let img = render_frame(
            &ParticleSlice {
                x: &x,
                z: &z,
                radius: &r,
                brightness: None,
                depth: Some(&depth),
            },
            &Camera { seed: f, ..cam },
        )
        .unwrap();
        img.save(&dir.join(format!("frame{}.png", f + 1)), false)
            .unwrap();
    }
    let pattern = dir.join("frame*.png").display().to_string();
    let (code, out, err) = run(&[
        "--sequence",
        &pattern,
        "--um-per-px",
        "10",
        "--dt",
        "1e-3",
        "--json",
        "--average",
        "--regimes",
    ]);
    assert_eq!(code, 0, "{err}");
    let objs = json_lines(&out);
    assert_eq!(objs.len(), 3, "two pairs and the average");
    assert_eq!(objs[2]["average_of_pairs"].as_u64(), Some(2));
    let (mut se, mut nv) = (0.0, 0);
    for vtr in objs[2]["vectors"].as_array().unwrap() {
        if vtr["valid"] != true {
            continue;
        }
        let (y, u, v) = (
            vtr["y"].as_f64().unwrap(),
            vtr["u"].as_f64().unwrap(),
            vtr["v"].as_f64().unwrap(),
        );
        let zc = (192.0 - y) * 10e-6; // image row → height
        se += (u - vx(zc)).powi(2) + v.powi(2);
        nv += 1;
    }
    let rms = (se / nv as f64).sqrt();
    // Speeds 1–4.8 mm/s = 0.1–0.48 px/frame; 0.07 px/frame = 0.7 mm/s. Seen: 0.49 mm/s, almost
    // all of it a bias toward zero (−0.047 px/frame: peak locking of the 3-point Gaussian fit
    // on the broad peaks of 3–6 px lit-sphere images).
    assert!(nv > 100 && rms < 0.7e-3, "rms {rms} m/s over {nv} vectors");
    // The regime classification ran on it and saw the top moving ahead: alignment on top.
    assert!(
        objs[2]["regimes"]["fractions"]["alignment"]
            .as_f64()
            .unwrap()
            > 0.2,
        "{}",
        objs[2]["regimes"]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn out_dir_gets_fields_and_pictures() {
    let (a, b) = (
        data("openpiv__exp1_001_a.bmp"),
        data("openpiv__exp1_001_b.bmp"),
    );
    let dir = tmpdir("out");
    let (code, _, err) = run(&[
        &a,
        &b,
        "--out",
        dir.to_str().unwrap(),
        "--regimes",
        "--passes",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    for f in [
        "pair0001.csv",
        "pair0001.json",
        "pair0001_quiver.png",
        "pair0001_speed.png",
        "pair0001_modified.png",
        "pair0001_regimes.png",
    ] {
        let p = Path::new(&dir).join(f);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{f} missing or empty"
        );
    }
    let csv = std::fs::read_to_string(dir.join("pair0001.csv")).unwrap();
    assert!(csv.starts_with("x_px,y_px,u_px_per_frame,v_px_per_frame,s2n,valid"));
    let _ = std::fs::remove_dir_all(&dir);
}
