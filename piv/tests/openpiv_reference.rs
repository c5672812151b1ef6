//! The three real image pairs against the OpenPIV 0.26.1 reference fields (../shared/data/piv),
//! with the same window, overlap, search area and normalisation; and OpenPIV's own test values.

use std::path::PathBuf;

use piv::correlate::{piv_pair, PivSettings};
use piv::field::VectorField;
use piv::peak::S2nMethod;
use piv::validate::{validate, ValidationSettings};
use piv::{read_image, Image};

/// A file of ../shared/data/piv/: panics naming the path when it is missing, so the test fails
/// instead of passing without the data.
fn data(name: &str) -> PathBuf {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/data/piv/"
    ))
    .join(name);
    assert!(
        p.exists(),
        "{} is missing: the tests read the brief's data beside the repository",
        p.display()
    );
    p
}

/// One row of a reference CSV.
#[allow(dead_code)]
struct RefVec {
    row: usize,
    col: usize,
    x: f64,
    y: f64,
    u: f64,
    v: f64,
    s2n: f64,
    s2n_p2m: f64,
    flag_normmedian: bool,
    valid: bool,
}

fn read_reference(name: &str) -> Vec<RefVec> {
    let text = std::fs::read_to_string(data("reference").join(name)).expect("reference CSV");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (ir, ic, ix, iy, iu, iv, is, ip, inm, ivd) = (
        col("row"),
        col("col"),
        col("x"),
        col("y"),
        col("u"),
        col("v"),
        col("sig2noise"),
        col("sig2noise_peak2mean"),
        col("flag_normmedian"),
        col("valid"),
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let num = |i: usize| f[i].parse::<f64>().unwrap_or(f64::NAN);
            RefVec {
                row: num(ir) as usize,
                col: num(ic) as usize,
                x: num(ix),
                y: num(iy),
                u: num(iu),
                v: num(iv),
                s2n: num(is),
                s2n_p2m: num(ip),
                flag_normmedian: f[inm] == "1",
                valid: f[ivd] == "1",
            }
        })
        .collect()
}

fn pair(stem: &str) -> (Image, Image) {
    let (a, b) = match stem {
        "exp1_001" => ("openpiv__exp1_001_a.bmp", "openpiv__exp1_001_b.bmp"),
        "2image_00_01" => (
            "openpiv__2image_00.decoded.png",
            "openpiv__2image_01.decoded.png",
        ),
        "Jet_0001" => (
            "pivlab__Jet_0001A.decoded.png",
            "pivlab__Jet_0001B.decoded.png",
        ),
        _ => unreachable!(),
    };
    (read_image(&data(a)).unwrap(), read_image(&data(b)).unwrap())
}

struct Agreement {
    rms: f64,
    n_valid: usize,
    worst: f64,
    s2n_max_rel: f64,
    median_flag_agree: f64,
}

fn compare(stem: &str, config: &str) -> Agreement {
    let (a, b) = pair(stem);
    let (sa, norm) = match config {
        "ws32_ov16_sa32" => (32, false),
        "ws32_ov16_sa32_norm" => (32, true),
        "ws32_ov16_sa64" => (64, false),
        _ => unreachable!(),
    };
    let s = PivSettings::openpiv(32, 16, sa, norm);
    let mut field: VectorField = piv_pair(&a, &b, &s, None).unwrap();
    let raw = field.clone();
    let centred = piv::WindowGrid::new(a.width, a.height, s.search, s.step);
    let vs = ValidationSettings {
        s2n_threshold: None,
        median: Some((0.1, 2.0)),
        median_includes_centre: true,
        ..Default::default()
    };
    validate(&mut field, &vs);
    let reference = read_reference(&format!("{stem}__{config}.csv"));
    assert_eq!(reference.len(), raw.len(), "{stem} {config}: grid size");
    let (mut se, mut n, mut worst, mut s2n_rel, mut agree, mut n_flag) =
        (0.0, 0usize, 0.0f64, 0.0f64, 0usize, 0usize);
    for r in &reference {
        let k = r.row * raw.cols + r.col;
        // OpenPIV reports the centred grid's coordinates for the windows of the uncentred one.
        assert_eq!(
            (
                raw.x[r.col] + centred.col0 as f64,
                raw.y[r.row] + centred.row0 as f64
            ),
            (r.x, r.y),
            "{stem} {config}: coordinates"
        );
        if r.u.is_finite() && raw.u[k].is_finite() {
            n_flag += 1;
            let ours = field.flags[k] & piv::field::FLAG_MEDIAN != 0;
            if ours == r.flag_normmedian {
                agree += 1;
            }
        }
        if !r.valid {
            continue;
        }
        let d2 = (raw.u[k] - r.u).powi(2) + (raw.v[k] - r.v).powi(2);
        let d2 = if d2.is_finite() { d2 } else { 1e6 };
        worst = worst.max(d2.sqrt());
        se += d2;
        n += 1;
        if r.s2n > 0.0 && r.s2n.is_finite() {
            s2n_rel = s2n_rel.max((raw.s2n[k] - r.s2n).abs() / r.s2n);
        }
    }
    let ag = Agreement {
        rms: (se / n as f64).sqrt(),
        n_valid: n,
        worst,
        s2n_max_rel: s2n_rel,
        median_flag_agree: agree as f64 / n_flag as f64,
    };
    eprintln!(
        "{stem} {config}: rms {:.2e} px over {} valid, worst {:.2e} px, s2n max rel diff {:.2e}, norm-median flags agree {:.4}",
        ag.rms, ag.n_valid, ag.worst, ag.s2n_max_rel, ag.median_flag_agree
    );
    ag
}

#[test]
fn real_pairs_agree_with_openpiv_reference_fields() {
    for stem in ["exp1_001", "2image_00_01", "Jet_0001"] {
        for config in ["ws32_ov16_sa32", "ws32_ov16_sa32_norm", "ws32_ov16_sa64"] {
            let ag = compare(stem, config);
            // The issue asks for 0.2 px RMS; the same method on the same windows agrees to
            // rounding (the CSVs carry 12 significant digits).
            assert!(
                ag.rms < 1e-6 && ag.worst < 1e-6,
                "{stem} {config}: rms {} px, worst {} px",
                ag.rms,
                ag.worst
            );
            assert!(
                ag.s2n_max_rel < 1e-4,
                "{stem} {config}: s2n differs by {}",
                ag.s2n_max_rel
            );
            assert!(
                ag.median_flag_agree > 0.85,
                "{stem} {config}: median flags agree {}",
                ag.median_flag_agree
            );
        }
    }
}

/// OpenPIV's test_process::test_sig2noise_ratio: exp1_001, window 32, search 64, overlap 0,
/// peak-to-peak: mean 2.564, max 4.119 (rtol 1e-3).
#[test]
fn openpiv_sig2noise_oracle() {
    let (a, b) = pair("exp1_001");
    let s = PivSettings::openpiv(32, 0, 64, false);
    let f = piv_pair(&a, &b, &s, None).unwrap();
    assert_eq!((f.rows, f.cols), (5, 7));
    let mean = f.s2n.iter().sum::<f64>() / f.len() as f64;
    let max = f.s2n.iter().copied().fold(0.0, f64::max);
    assert!((mean - 2.564).abs() < 2.564e-3, "mean {mean}");
    assert!((max - 4.119).abs() < 4.119e-3, "max {max}");
}

/// OpenPIV's test_validation: the uint8 crop [:32, :32] of exp1_001, window 32:
/// min s2n 1.443882 (peak-to-mean) and 1.24009 (peak-to-peak).
#[test]
fn openpiv_crop_s2n_oracle() {
    let (a, b) = pair("exp1_001");
    let crop = |img: &Image| {
        let mut c = Image::new(32, 32);
        for r in 0..32 {
            for col in 0..32 {
                c.data[r * 32 + col] = img.get(col, r);
            }
        }
        c
    };
    let (ca, cb) = (crop(&a), crop(&b));
    for (method, want) in [
        (S2nMethod::PeakToMean, 1.443882),
        (S2nMethod::PeakToPeak, 1.24009),
    ] {
        let s = PivSettings {
            s2n: method,
            ..PivSettings::openpiv(32, 0, 32, false)
        };
        let f = piv_pair(&ca, &cb, &s, None).unwrap();
        assert_eq!(f.len(), 1);
        assert!(
            (f.s2n[0] - want).abs() < 1e-5 + 1e-8 * want,
            "{method:?}: {}",
            f.s2n[0]
        );
    }
}
