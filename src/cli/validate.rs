//! `tribospread validate`: the Lin-KK test of a spectrum.

use std::path::PathBuf;

use serde_json::json;

use impedance::kk::{lin_kk, KkOptions};

use super::fit::{check_plot, write_stdout, Selection};
use super::{CliError, CliResult};

/// Check a spectrum with the Lin-KK test (Kramers-Kronig compliance).
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  tribospread validate Circuit3_EIS_1.z --c 0.69\n  \
tribospread validate cell.DTA --json --plot kk.png\n  tribospread validate ex1.mpt --cycle 2 --check"
)]
pub struct Args {
    /// Spectrum file.
    pub file: PathBuf,
    /// mu cut-off of the element-number search (Schoenleber et al. 2014).
    #[arg(long, default_value_t = 0.85)]
    pub c: f64,
    #[command(flatten)]
    pub select: Selection,
    /// JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Figure of data, KK model and residuals (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Exit with code 1 when the data fail the test.
    #[arg(long)]
    pub check: bool,
}

/// Runs `validate`.
pub fn run(a: Args) -> CliResult {
    if !(a.c.is_finite() && a.c > 0.0 && a.c <= 1.0) {
        return Err(CliError::input(format!("--c {}: must be in (0, 1]", a.c)));
    }
    a.select.check()?;
    check_plot(a.plot.as_deref())?;
    let spectra = a.select.load(&a.file)?;
    let mut out = String::new();
    let mut all_valid = true;
    let n = spectra.len();
    for (k, s) in spectra.iter().enumerate() {
        let r = lin_kk(
            s,
            &KkOptions {
                c: a.c,
                ..Default::default()
            },
        );
        all_valid &= r.valid;
        if a.json {
            let res: Vec<_> = (0..s.len())
                .map(|i| json!({"f_Hz": s.freq[i], "re": r.res_re[i], "im": r.res_im[i]}))
                .collect();
            let o = json!({
                "file": s.label, "M": r.m, "mu": r.mu, "max_abs_residual": r.max_abs_residual,
                "valid": r.valid, "residuals": res,
                "M_verdict": r.m_verdict, "rms_residual": r.rms_residual, "criterion": r.criterion,
            });
            out.push_str(&o.to_string());
            out.push('\n');
        } else {
            out.push_str(&format!(
                "== {}\nLin-KK: M = {}, mu = {:.5} (c = {}), verdict fit with {} elements\n\
                 residuals (Z - Z_KK)/|Z|: RMS {:.3} %, max {:.3} %\n{}: {}\n",
                s.label,
                r.m,
                r.mu,
                a.c,
                r.m_verdict,
                100.0 * r.rms_residual,
                100.0 * r.max_abs_residual,
                if r.valid { "VALID" } else { "NOT VALID" },
                r.criterion
            ));
        }
        if let Some(p) = &a.plot {
            let path = super::fit::nth_plot(p, k, n);
            let title = format!("{}: Lin-KK, M = {}, mu = {:.3}", s.label, r.m, r.mu);
            let m = impedance::plot::Model {
                label: "Lin-KK model",
                z: &r.z_fit,
            };
            impedance::plot::spectrum_figure(&path, &title, &s.freq, &s.z, &[m])
                .map_err(CliError::input)?;
        }
    }
    write_stdout(&out)?;
    Ok(if a.check && !all_valid { 1 } else { 0 })
}
