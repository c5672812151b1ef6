//! The consistency report: two powders' measured ratios beside those of a homogeneous film.

use super::*;
use serde::Serialize;
use std::f64::consts::PI;

/// One line of the consistency report: the ratio of a quantity between two powders, measured
/// and as a homogeneous film would give it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConsistencyRow {
    pub quantity: String,
    pub measured_ratio: f64,
    /// 1-sigma uncertainty of ln(measured ratio).
    pub ln_ratio_stderr: f64,
    pub homogeneous_ratio: f64,
    /// measured / homogeneous.
    pub factor: f64,
    /// |ln factor| ≤ 2 sigma.
    pub consistent: bool,
    pub note: String,
}

/// The consistency report of two powders' inputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Consistency {
    pub thick: String,
    pub thin: String,
    pub thickness_ratio: f64,
    pub rows: Vec<ConsistencyRow>,
    /// decay length λ = Δd/ln(ratio) implied by each ratio for an exponential law, m.
    pub implied_decay_length_m: Vec<(String, f64)>,
    /// plain statements of where the inputs disagree with a homogeneous film.
    pub findings: Vec<String>,
}

/// Compares two powders' electrical data with a homogeneous-film picture (module doc).
pub fn consistency(a: &Powder, b: &Powder) -> Consistency {
    let (thick, thin) = if a.oxide_thickness_m.value >= b.oxide_thickness_m.value {
        (a, b)
    } else {
        (b, a)
    };
    let dr = thick.oxide_thickness_m.value / thin.oxide_thickness_m.value;
    let dd = thick.oxide_thickness_m.value - thin.oxide_thickness_m.value;
    let ln_err = |x: &Measured, y: &Measured| (x.rel().powi(2) + y.rel().powi(2)).sqrt();
    let sd = ln_err(&thick.oxide_thickness_m, &thin.oxide_thickness_m);
    let mut rows = Vec::new();
    let mut row = |name: &str, x: &Measured, y: &Measured, hom: f64, hom_err: f64, note: &str| {
        let m = x.value / y.value;
        let s = (ln_err(x, y).powi(2) + hom_err.powi(2)).sqrt();
        let f = m / hom;
        rows.push(ConsistencyRow {
            quantity: name.to_string(),
            measured_ratio: m,
            ln_ratio_stderr: ln_err(x, y),
            homogeneous_ratio: hom,
            factor: f,
            consistent: f.ln().abs() <= 2.0 * s.max(1e-12),
            note: note.to_string(),
        });
        m
    };
    let r_ro = row(
        "R_o (oxide resistance)",
        &thick.r_o_ohm,
        &thin.r_o_ohm,
        dr,
        sd,
        "homogeneous film: R_o = rho_f d / A grows like d",
    );
    let r_c = row(
        "C (film capacitance)",
        &thick.capacitance_f,
        &thin.capacitance_f,
        1.0 / dr,
        sd,
        "homogeneous film: C = eps A / d falls like 1/d",
    );
    let r_tau = row(
        "tau = R_o C",
        &thick.tau_s,
        &thin.tau_s,
        1.0,
        0.0,
        "homogeneous film: tau = eps rho_f does not depend on d",
    );
    let r_rho = row(
        "DC resistivity",
        &thick.dc_resistivity_ohm_m,
        &thin.dc_resistivity_ohm_m,
        dr,
        sd,
        "film-dominated bed: rho_DC grows like d",
    );
    let dc_thick = Measured::given(thick.r_m_ohm.value + thick.r_o_ohm.value, "R_m + R_o");
    let dc_thin = Measured::given(thin.r_m_ohm.value + thin.r_o_ohm.value, "R_m + R_o");
    let r_dc_cell = dc_thick.value / dc_thin.value;
    row(
        "DC resistivity vs impedance DC resistance R_m + R_o",
        &thick.dc_resistivity_ohm_m,
        &thin.dc_resistivity_ohm_m,
        r_dc_cell,
        0.0,
        "two DC measurements of the same powders: the ratios should agree",
    );
    let implied = vec![
        ("R_o".to_string(), dd / r_ro.ln()),
        ("tau".to_string(), dd / r_tau.ln()),
        ("DC resistivity".to_string(), dd / r_rho.ln()),
    ];
    let fmt_rows = |r: &ConsistencyRow| {
        format!(
            "{} (homogeneous film: {}, off by {}x)",
            sig(r.measured_ratio),
            sig(r.homogeneous_ratio),
            sig(r.factor)
        )
    };
    let mut findings = vec![
        format!(
            "{}/{} thickness ratio {:.3}; R_o ratio {}; C ratio {}; tau ratio {}; DC resistivity ratio {}.",
            thick.key, thin.key, dr, fmt_rows(&rows[0]), fmt_rows(&rows[1]), fmt_rows(&rows[2]), fmt_rows(&rows[3])
        ),
        format!(
            "A homogeneous film that differs only in thickness cannot explain these: its tau = eps*rho_f is independent of thickness, yet tau differs {}x, so the films must differ in resistivity (composition, defects, crystallinity) or in contact area, not only in thickness.",
            sig(r_tau)),
        format!(
            "C is {}x larger for the thinner film where 1/d predicts {}x: the capacitive area (or permittivity) of the {} bed is {}x that of the {} bed.",
            sig(1.0 / r_c),
            sig(dr),
            thin.key,
            sig(1.0 / (r_c * dr)),
            thick.key
        ),
        format!(
            "An exponential law (tunnelling or hopping through the film) y = y0 exp(d/lambda) needs lambda = {:.2} nm (R_o), {:.2} nm (tau), {:.2} nm (DC resistivity): the three disagree by {:.2}x, and with C ~ 1/d an exponential R_o would give a tau ratio of {}, not {}.",
            implied[0].1 * 1e9,
            implied[1].1 * 1e9,
            implied[2].1 * 1e9,
            implied.iter().map(|x| x.1).fold(0.0, f64::max) / implied.iter().map(|x| x.1).fold(f64::INFINITY, f64::min),
            sig(r_ro / dr),
            sig(r_tau)),
        format!(
            "The two DC measurements disagree: the DC resistivity ratio is {}, the impedance DC resistance (R_m + R_o) ratio {} ({:.2}x apart).",
            sig(r_rho),
            sig(r_dc_cell),
            r_rho / r_dc_cell
        ),
        format!(
            "The per-contact leak time pi*eps0*rho_DC ({} s {}, {} s {}) is {}x and {}x shorter than the impedance tau: the impedance tau is the film's R_o*C in the pressed cell, not the time a particle's charge takes to leak through one contact.",
            sig(thick.contact_leak_time()),
            thick.key,
            sig(thin.contact_leak_time()),
            thin.key,
            sig(thick.tau_s.value / thick.contact_leak_time()),
            sig(thin.tau_s.value / thin.contact_leak_time())),
    ];
    let apex = 1.0 / (2.0 * PI * thin.tau_s.value);
    if apex > 1e6 {
        findings.push(format!(
            "The {} apex frequency 1/(2 pi tau) = {} MHz lies at the top of the 2 MHz measuring range, where lead inductance distorts spectra: its tau is poorly constrained.",
            thin.key,
            sig(apex / 1e6)));
    }
    Consistency {
        thick: thick.key.clone(),
        thin: thin.key.clone(),
        thickness_ratio: dr,
        rows,
        implied_decay_length_m: implied,
        findings,
    }
}
