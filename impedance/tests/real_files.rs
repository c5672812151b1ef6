//! Every reader on its real file in ../shared/data/eis/, and the fits and Lin-KK values that
//! impedance.py's own test suite and notebooks expect on them (values quoted in
//! ../shared/data/eis/README.md).

use impedance::kk::{lin_kk, KkOptions};
use impedance::read::{detect, read_path, Format};
use impedance::{fit, Circuit, FitOptions, Weight};
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/data/eis/"
    ))
    .join(name)
}

fn text(name: &str) -> String {
    let b = std::fs::read(data(name)).expect("shared data file");
    b.iter().map(|&c| c as char).collect()
}

#[test]
fn every_reader_on_its_real_file() {
    // (file, format, spectra, points in the first, |f| of the first point, Z' and Z'' of the first)
    let cases: &[(&str, Format, usize, usize, f64, f64, f64)] = &[
        (
            "impedancepy__exampleData.csv",
            Format::Delimited,
            1,
            66,
            3.1623e-3,
            4.94999e-2,
            -2.04387e-2,
        ),
        (
            "impedancepy__Circuit3_EIS_1.z",
            Format::ZPlot,
            1,
            53,
            1.5e5,
            1493.7,
            10.377,
        ),
        (
            "impedancepy__Circuit1_EIS_1.z",
            Format::ZPlot,
            1,
            48,
            5.0e4,
            f64::NAN,
            f64::NAN,
        ),
        (
            "impedancepy__exampleDataPowersuite.txt",
            Format::PowerSuite,
            1,
            30,
            0.1,
            423929.46,
            -49014.063,
        ),
        (
            "impedancepy__exampleDataCHInstruments.txt",
            Format::Chi,
            1,
            73,
            9.961e4,
            98.91,
            -2.748,
        ),
        (
            "impedancepy__exampleDataGamry.DTA",
            Format::Gamry,
            1,
            72,
            200015.6,
            825.8584,
            -1367.239,
        ),
        (
            "hybriddrt__EISGALV_EISTest3.DTA",
            Format::Gamry,
            1,
            71,
            1000078.0,
            0.04711733,
            0.1695821,
        ),
        (
            "hybriddrt__PEIS_LPSCl_IonBlocking_-25C.mpt.txt",
            Format::BioLogic,
            1,
            79,
            7.0000185e6,
            359.24146,
            -290.92038,
        ),
        (
            "pyeis__ex1.mpt",
            Format::BioLogic,
            2,
            59,
            2.0001948e5,
            428.90558,
            -372.31183,
        ),
        (
            "drttools__LIB_data.txt",
            Format::Delimited,
            1,
            107,
            999.040405,
            0.112362966,
            0.00318273902,
        ),
    ];
    for &(name, format, n_spec, n_pts, f0, re0, im0) in cases {
        assert_eq!(detect(&text(name)), format, "{name}");
        let s = read_path(&data(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.len(), n_spec, "{name}");
        assert_eq!(s[0].len(), n_pts, "{name}");
        assert!(
            (s[0].freq[0] / f0 - 1.0).abs() < 1e-4,
            "{name}: {}",
            s[0].freq[0]
        );
        if re0.is_finite() {
            assert!(
                (s[0].z[0].re / re0 - 1.0).abs() < 1e-4,
                "{name}: {}",
                s[0].z[0]
            );
            assert!(
                (s[0].z[0].im / im0 - 1.0).abs() < 1e-4,
                "{name}: {}",
                s[0].z[0]
            );
        }
    }
    let ex1 = read_path(&data("pyeis__ex1.mpt")).unwrap();
    assert!(ex1[1].label.contains("cycle 2") && ex1[1].len() == 59);
}

#[test]
fn lin_kk_reproduces_impedance_py_test_value() {
    let s = read_path(&data("impedancepy__Circuit3_EIS_1.z"))
        .unwrap()
        .remove(0);
    let r = lin_kk(
        &s,
        &KkOptions {
            c: 0.69,
            ..Default::default()
        },
    );
    assert_eq!(r.m, 10);
    assert!((r.mu - 0.6843821117885378).abs() < 1e-4, "mu = {}", r.mu);
    assert!(r.valid, "{}", r.criterion);
}

#[test]
fn lin_kk_verdicts_on_real_files() {
    for (name, valid) in [
        ("impedancepy__Circuit1_EIS_1.z", true),
        ("hybriddrt__EISGALV_EISTest3.DTA", true),
        ("hybriddrt__PEIS_LPSCl_IonBlocking_-25C.mpt.txt", true),
        ("drttools__LIB_data.txt", true),
        // README: "Lin-KK residuals up to ~10 % at LF (drift)"
        ("impedancepy__exampleDataGamry.DTA", false),
        // README: negative Z' at the top two frequencies (instrument artefact)
        ("impedancepy__exampleDataPowersuite.txt", false),
    ] {
        let s = read_path(&data(name)).unwrap().remove(0);
        let r = lin_kk(&s, &KkOptions::default());
        assert_eq!(r.valid, valid, "{name}: {}", r.criterion);
    }
}

fn example_data() -> impedance::Spectrum {
    read_path(&data("impedancepy__exampleData.csv"))
        .unwrap()
        .remove(0)
        .filter(|_, z| z.im < 0.0)
}

/// Fits from impedance.py's start and checks its expected values: within 2 %, or — where
/// our solver went further down a flat valley — within half a standard error, provided our
/// χ² is not above the one at impedance.py's (rounded) values.
fn check_oracle(circuit: &str, start: &[f64], want: &[f64]) {
    let c = Circuit::parse(circuit).unwrap();
    let s = example_data();
    let initial = c
        .param_names()
        .iter()
        .zip(start)
        .map(|(n, v)| (n.to_string(), *v))
        .collect();
    let o = FitOptions {
        weight: Weight::Unit,
        initial,
        ..Default::default()
    };
    let r = fit(&s, &c, &o).unwrap();
    assert!(r.converged, "{}", r.message);
    let chi = |p: &[f64]| -> f64 {
        c.spectrum(&s.freq, p)
            .iter()
            .zip(&s.z)
            .map(|(a, b)| (a - b).norm_sqr())
            .sum()
    };
    assert!(
        chi(&r.values) <= chi(want) * (1.0 + 1e-9),
        "{} vs {}",
        chi(&r.values),
        chi(want)
    );
    for (i, &w) in want.iter().enumerate() {
        let g = r.values[i];
        let ok = (g / w - 1.0).abs() < 0.02 || (g - w).abs() < 0.5 * r.stderr[i];
        assert!(
            ok,
            "{}: got {g}, want {w} (stderr {})",
            c.param_names()[i],
            r.stderr[i]
        );
    }
}

#[test]
fn impedance_py_oracle_two_arcs_with_warburg() {
    check_oracle(
        "R0-p(R1,C1)-p(R2-Wo1,C2)",
        &[0.01, 0.01, 100.0, 0.01, 0.05, 100.0, 1.0],
        &[1.65e-2, 8.68e-3, 3.32, 5.39e-3, 6.31e-2, 2.33e2, 2.20e-1],
    );
}

#[test]
fn impedance_py_oracle_randles() {
    check_oracle(
        "R0-p(R1-Wo1,C1)",
        &[0.01, 0.005, 0.01, 200.0, 0.1],
        &[0.0186, 0.0117, 0.0627, 221.2, 1.172],
    );
}

#[test]
fn dummy_cell_without_initial_guess() {
    let s = read_path(&data("impedancepy__Circuit3_EIS_1.z"))
        .unwrap()
        .remove(0);
    let c = Circuit::parse("R0-p(R1,C1)").unwrap();
    let r = fit(&s, &c, &FitOptions::default()).unwrap();
    for (name, want) in [("R0", 1510.0), ("R1", 4630.0), ("C1", 2.02e-8)] {
        let v = r.value(name).unwrap();
        assert!((v / want - 1.0).abs() < 0.01, "{name} = {v}");
    }
}
