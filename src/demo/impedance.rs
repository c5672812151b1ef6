//! Demo stage 1 — impedance spectra of the paper's GA and PREP powders.
//!
//! The paper reports only the fitted R_m, R_o and τ (its Table/section on impedance; values
//! in BRIEF.md), not the spectra. This stage therefore RECONSTRUCTS spectra from those values
//! with the model R_m + R_o‖C (C = τ/R_o), 1 Hz–2 MHz, 10 points per decade, with seeded
//! Gaussian noise of 0.5 % of |Z| on each part, and then treats them as a user's data:
//! fit with no initial guess, Lin-KK validation, plots. It says so in the report.

use serde_json::json;

use impedance::derived::derive;
use impedance::kk::{lin_kk, KkOptions};
use impedance::synth;
use impedance::{fit, Circuit, FitOptions, Spectrum};

use super::Demo;

/// Relative noise on each part of Z for the reconstruction.
pub const NOISE: f64 = 0.005;

/// A value with its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Value {
    /// Value (SI).
    pub value: f64,
    /// Standard error.
    pub stderr: f64,
}

/// The fitted oxide film of one powder.
#[derive(Debug, Clone)]
pub struct PowderFit {
    /// "GA" or "PREP".
    pub powder: String,
    /// Metal (series) resistance R_m (Ω).
    pub r_m: Value,
    /// Oxide resistance R_o (Ω).
    pub r_o: Value,
    /// Oxide capacitance C (F).
    pub c: Value,
    /// Relaxation time τ = R_o·C (s).
    pub tau: Value,
    /// The reconstructed spectrum.
    pub spectrum: Spectrum,
}

/// What this stage hands on.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// GA first, then PREP.
    pub powders: Vec<PowderFit>,
}

/// The paper's values: (powder, R_m Ω, R_o Ω, τ s, seed).
pub const PAPER: [(&str, f64, f64, f64, u64); 2] = [
    ("GA", 483.2, 90152.7, 3.28e-6, 1),
    ("PREP", 472.7, 569.2, 0.12e-6, 2),
];

fn write_csv(path: &std::path::Path, s: &Spectrum) -> Result<(), String> {
    let mut t = String::from("f_Hz,Zre_ohm,Zim_ohm\n");
    for (f, z) in s.freq.iter().zip(&s.z) {
        t.push_str(&format!("{f:.6e},{:.9e},{:.9e}\n", z.re, z.im));
    }
    std::fs::write(path, t).map_err(|e| format!("{}: {e}", path.display()))
}

/// An ASSUMED lead inductance (H) for the demonstration of the diagnosis: the paper gives
/// none; 5 µH is the upper end of the 1–5 µH typical of unshielded leads and fixtures.
pub const LEAD_L: f64 = 5e-6;

/// The closed loop on spectra: diagnose the two reconstructed spectra (nothing should be
/// found) and a PREP spectrum reconstructed with an assumed lead inductance.
fn diagnose_section(
    d: &Demo,
    c: &Circuit,
    freq: &[f64],
    spectra: &[Spectrum],
    rec: &mut serde_json::Map<String, serde_json::Value>,
) -> Result<String, String> {
    use impedance::diagnose::{diagnose, DiagnoseOptions};
    let (_, rm, ro, tau, _) = PAPER[1];
    let cl = Circuit::parse("L0-R0-p(R1,C1)").map_err(|e| e.to_string())?;
    let with_l = synth::spectrum(
        &cl,
        &[LEAD_L, rm, ro, tau / ro],
        freq,
        NOISE,
        3,
        "PREP + assumed 5 uH lead inductance (reconstructed)",
    );
    let mut cases: Vec<Spectrum> = spectra.to_vec();
    cases.push(with_l);
    let mut md = format!(
        "### Closed loop: is the declared model missing an effect?\n\n`tribospread diagnose` fits the declared \
         R0-p(R1,C1), checks the data with Lin-KK, tries each candidate effect as a local edit of the circuit and \
         accepts one only if BIC drops by more than 10 with identifiable parameters. The third spectrum is PREP \
         reconstructed with an **assumed** lead inductance of {:.0} µH (the paper gives none), to show the loop \
         finding an effect.\n\n| spectrum | Lin-KK | effects found | final circuit | rel. RMS error before → after | R_o before → after (Ω) | τ before → after (s) |\n|---|---|---|---|---|---|---|\n",
        LEAD_L * 1e6
    );
    let mut out = Vec::new();
    for (k, s) in cases.iter().enumerate() {
        d.progress(&format!("impedance: diagnosing {}", s.label));
        let dg =
            diagnose(s, c, &DiagnoseOptions::default()).map_err(|e| format!("{}: {e}", s.label))?;
        let effects: Vec<&str> = dg.steps.iter().map(|st| st.effect.name()).collect();
        let ox = |r: &impedance::FitResult| {
            impedance::diagnose::oxide(r).map_or((f64::NAN, f64::NAN), |x| (x.r_ohm, x.tau_s))
        };
        let (r0, t0) = ox(&dg.base);
        let (r1, t1) = ox(&dg.final_fit);
        md.push_str(&format!(
            "| {} | {} | {} | {} | {:.3} % → {:.3} % | {:.1} → {:.1} | {:.4e} → {:.4e} |\n",
            s.label,
            if dg.kk.valid { "valid" } else { "not valid" },
            if effects.is_empty() {
                "none".to_string()
            } else {
                effects.join(", ")
            },
            dg.final_fit.circuit,
            100.0 * dg.base.rel_rmse,
            100.0 * dg.final_fit.rel_rmse,
            r0,
            r1,
            t0,
            t1
        ));
        if k == cases.len() - 1 {
            let png = d.path("diagnose_prep_lead.png");
            let l1 = format!("declared {}", dg.base.circuit);
            let l2 = format!("final {}", dg.final_fit.circuit);
            impedance::plot::spectrum_figure(
                &png,
                "PREP + assumed lead inductance (reconstructed): declared vs diagnosed model",
                &dg.base.freq,
                &dg.base.z,
                &[
                    impedance::plot::Model {
                        label: &l1,
                        z: &dg.base.z_fit,
                    },
                    impedance::plot::Model {
                        label: &l2,
                        z: &dg.final_fit.z_fit,
                    },
                ],
            )?;
        }
        out.push(json!({"spectrum": s.label, "kk_valid": dg.kk.valid, "effects": effects, "final_circuit": dg.final_fit.circuit.to_string(),
            "rel_rmse_before": dg.base.rel_rmse, "rel_rmse_after": dg.final_fit.rel_rmse}));
    }
    md.push_str(&format!(
        "\nTruth for the third spectrum: R_o = {ro} Ω, τ = {tau:e} s. An undeclared lead inductance biases the declared \
         fit of PREP (its apex is near the top of the range); the diagnosed model removes that bias.\n\n![diagnosis](diagnose_prep_lead.png)\n"
    ));
    rec.insert("diagnose".into(), serde_json::Value::Array(out));
    Ok(md)
}

/// Runs the stage.
pub fn run(d: &mut Demo) -> Result<(), String> {
    let c = Circuit::parse("R0-p(R1,C1)").map_err(|e| e.to_string())?;
    let freq = synth::log_frequencies(1.0, 2e6, 10);
    let mut md = format!(
        "**Reconstructed, not measured.** The paper reports R_m, R_o and τ but not the spectra, so the spectra \
         here are reconstructed from those values with R_m + R_o‖C (C = τ/R_o), {} points from 1 Hz to 2 MHz \
         (10 per decade), plus seeded Gaussian noise of {:.1} % of |Z| on each part. They are then fitted \
         like a user's data: circuit R0-p(R1,C1), modulus weights, no initial guess.\n\n\
         | powder | quantity | paper | fitted ± stderr | error |\n|---|---|---|---|---|\n",
        freq.len(),
        100.0 * NOISE
    );
    let mut powders = Vec::new();
    let mut rec = serde_json::Map::new();
    for (name, rm, ro, tau, seed) in PAPER {
        d.progress(&format!(
            "impedance: reconstructing and fitting the {name} spectrum"
        ));
        let truth = [rm, ro, tau / ro];
        let s = synth::spectrum(
            &c,
            &truth,
            &freq,
            NOISE,
            seed,
            &format!("{name} (reconstructed)"),
        );
        let csv = d.path(&format!("spectrum_{}.csv", name.to_lowercase()));
        write_csv(&csv, &s)?;
        let r = fit(&s, &c, &FitOptions::default()).map_err(|e| format!("{name}: {e}"))?;
        let der = derive(&r, None);
        let get = |k: &str| {
            der.iter()
                .find(|x| x.key == k)
                .map(|x| Value {
                    value: x.value,
                    stderr: x.stderr,
                })
                .ok_or_else(|| format!("{name}: no derived {k}"))
        };
        let (v_rm, v_ro, v_c, v_tau) =
            (get("R_m_ohm")?, get("R_o_ohm")?, get("C_F")?, get("tau_s")?);
        let kk = lin_kk(&s, &KkOptions::default());
        let png = d.path(&format!("fit_{}.png", name.to_lowercase()));
        let title = format!("{name} powder (reconstructed spectrum): R0-p(R1,C1) fit");
        impedance::plot::spectrum_figure(
            &png,
            &title,
            &r.freq,
            &r.z,
            &[impedance::plot::Model {
                label: "fit",
                z: &r.z_fit,
            }],
        )?;
        for (q, unit, paper, got) in [
            ("R_m", "Ohm", rm, v_rm),
            ("R_o", "Ohm", ro, v_ro),
            ("C", "F", tau / ro, v_c),
            ("tau", "s", tau, v_tau),
        ] {
            md.push_str(&format!(
                "| {name} | {q} ({unit}) | {paper:.4e} | {:.4e} ± {:.2e} | {:+.2} % |\n",
                got.value,
                got.stderr,
                100.0 * (got.value / paper - 1.0)
            ));
        }
        rec.insert(
            name.to_string(),
            json!({
                "reconstructed": true,
                "noise_rel": NOISE,
                "n_points": s.len(),
                "spectrum_csv": csv.file_name().and_then(|n| n.to_str()),
                "R_m_ohm": {"paper": rm, "value": v_rm.value, "stderr": v_rm.stderr},
                "R_o_ohm": {"paper": ro, "value": v_ro.value, "stderr": v_ro.stderr},
                "C_F": {"paper": tau / ro, "value": v_c.value, "stderr": v_c.stderr},
                "tau_s": {"paper": tau, "value": v_tau.value, "stderr": v_tau.stderr},
                "rel_rmse": r.rel_rmse,
                "converged": r.converged,
                "kk": {"M": kk.m, "mu": kk.mu, "valid": kk.valid, "rms_residual": kk.rms_residual},
            }),
        );
        md.push_str(""); // table continues
        powders.push((
            PowderFit {
                powder: name.into(),
                r_m: v_rm,
                r_o: v_ro,
                c: v_c,
                tau: v_tau,
                spectrum: s,
            },
            r.rel_rmse,
            kk,
        ));
    }
    md.push_str("\n| powder | rel. RMS error of the fit | Lin-KK M | μ | KK verdict | figure |\n|---|---|---|---|---|---|\n");
    for (p, rel, kk) in &powders {
        md.push_str(&format!(
            "| {} | {:.3} % | {} | {:.3} | {} | ![{}](fit_{}.png) |\n",
            p.powder,
            100.0 * rel,
            kk.m,
            kk.mu,
            if kk.valid { "valid" } else { "NOT valid" },
            p.powder,
            p.powder.to_lowercase()
        ));
    }
    md.push_str(
        "\nThe fitted spectra are in `spectrum_ga.csv` and `spectrum_prep.csv`; refit them with \
         `tribospread fit spectrum_ga.csv`.\n",
    );
    md.push_str(&diagnose_section(
        d,
        &c,
        &freq,
        &powders
            .iter()
            .map(|p| p.0.spectrum.clone())
            .collect::<Vec<_>>(),
        &mut rec,
    )?);
    d.section(
        "Impedance: oxide film R, C and τ of the GA and PREP powders",
        md,
    );
    d.record("impedance", serde_json::Value::Object(rec));
    d.impedance = Some(Outcome {
        powders: powders.into_iter().map(|p| p.0).collect(),
    });
    Ok(())
}
