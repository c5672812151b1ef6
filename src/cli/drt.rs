//! `tribospread drt`: the distribution of relaxation times of a spectrum (Tikhonov, non-negative,
//! λ by generalised cross-validation), its peaks and their bootstrap intervals.

use std::path::PathBuf;

use serde_json::{json, Value};

use impedance::drt::{drt, DrtOptions, DrtResult};

use super::fit::{check_plot, num, write_stdout, Selection};
use super::{CliError, CliResult};

/// Distribution of relaxation times: peaks with tau, resistance and 95 % bootstrap intervals.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  tribospread drt LIB_data.txt\n  \
tribospread drt cell.DTA --lambda 1e-4 --json\n  \
tribospread drt powder.csv --plot drt.png --bootstrap 200 --seed 7")]
pub struct Args {
    /// Spectrum file.
    pub file: PathBuf,
    /// Regularisation parameter: auto (generalised cross-validation) or a positive number
    /// (in units scaled by max |Z|).
    #[arg(long, default_value = "auto")]
    pub lambda: String,
    /// Grid points per decade of tau.
    #[arg(long, default_value_t = 10)]
    pub points_per_decade: usize,
    /// Bootstrap replicates for the 95 % intervals of the peaks (0: none).
    #[arg(long, default_value_t = 100)]
    pub bootstrap: usize,
    /// Seed of the bootstrap (the intervals are reproducible).
    #[arg(long, default_value_t = 20_261_223)]
    pub seed: u64,
    #[command(flatten)]
    pub select: Selection,
    /// JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Figure of gamma(tau) with the peaks (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Parses `--lambda auto|X`.
pub(crate) fn lambda(s: &str) -> Result<Option<f64>, CliError> {
    if s.eq_ignore_ascii_case("auto") {
        return Ok(None);
    }
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(Some(v)),
        _ => Err(CliError::input(format!(
            "--lambda '{s}': use auto or a positive number"
        ))),
    }
}

/// The peaks as JSON.
pub(crate) fn peaks_json(r: &DrtResult) -> Value {
    Value::Array(
        r.peaks
            .iter()
            .map(|p| {
                json!({
                    "tau_s": num(p.tau_s),
                    "f_apex_Hz": num(1.0 / (2.0 * std::f64::consts::PI * p.tau_s)),
                    "resistance_ohm": num(p.resistance_ohm),
                    "tau_ci95_s": [num(p.tau_ci95_s.0), num(p.tau_ci95_s.1)],
                    "resistance_ci95_ohm": [num(p.resistance_ci95_ohm.0), num(p.resistance_ci95_ohm.1)],
                    "found_in_replicates": p.found_in,
                })
            })
            .collect(),
    )
}

/// The JSON object of a DRT.
pub(crate) fn drt_json(file: &str, r: &DrtResult) -> Value {
    json!({
        "file": file,
        "lambda": num(r.lambda),
        "lambda_method": r.lambda_method,
        "R_inf_ohm": num(r.r_inf_ohm),
        "L_H": num(r.l_h),
        "polarisation_ohm": num(r.polarisation_ohm),
        "rel_rmse": num(r.rel_rmse),
        "bootstrap_replicates": r.bootstrap,
        "peaks": peaks_json(r),
        "distribution": r.tau_s.iter().zip(&r.gamma_ohm)
            .map(|(t, g)| json!({"tau_s": num(*t), "gamma_ohm": num(*g)})).collect::<Vec<_>>(),
    })
}

fn text(file: &str, r: &DrtResult) -> String {
    let mut t = format!(
        "== {file}\nDRT: lambda = {:.3e} ({}), R_inf = {:.6e} Ohm, L = {:.4e} H, polarisation {:.6e} Ohm, rel_rmse {:.3} %\n",
        r.lambda,
        if r.lambda_method == "gcv" { "generalised cross-validation" } else { "given" },
        r.r_inf_ohm,
        r.l_h,
        r.polarisation_ohm,
        100.0 * r.rel_rmse
    );
    t.push_str(&format!(
        "{:<4} {:>12} {:>12} {:>27} {:>14} {:>27} {:>9}\n",
        "peak",
        "tau_s",
        "f_apex_Hz",
        "tau 95% interval (s)",
        "R_ohm",
        "R 95% interval (Ohm)",
        "found"
    ));
    for (i, p) in r.peaks.iter().enumerate() {
        t.push_str(&format!(
            "{:<4} {:>12.4e} {:>12.4e} [{:>11.4e}, {:>11.4e}] {:>14.6e} [{:>11.4e}, {:>11.4e}] {:>4}/{}\n",
            i + 1,
            p.tau_s,
            1.0 / (2.0 * std::f64::consts::PI * p.tau_s),
            p.tau_ci95_s.0,
            p.tau_ci95_s.1,
            p.resistance_ohm,
            p.resistance_ci95_ohm.0,
            p.resistance_ci95_ohm.1,
            p.found_in,
            r.bootstrap
        ));
    }
    t
}

/// Runs `drt`.
pub fn run(a: Args) -> CliResult {
    let lam = lambda(&a.lambda)?;
    if a.points_per_decade < 2 || a.points_per_decade > 100 {
        return Err(CliError::input(format!(
            "--points-per-decade {}: use 2 to 100",
            a.points_per_decade
        )));
    }
    a.select.check()?;
    check_plot(a.plot.as_deref())?;
    let spectra = a.select.load(&a.file)?;
    let opts = DrtOptions {
        lambda: lam,
        points_per_decade: a.points_per_decade,
        bootstrap: a.bootstrap,
        seed: a.seed,
    };
    let n = spectra.len();
    let mut out = String::new();
    for (k, s) in spectra.iter().enumerate() {
        let r = drt(s, &opts).map_err(|e| CliError::input(format!("{}: {e}", s.label)))?;
        if a.json {
            out.push_str(&drt_json(&s.label, &r).to_string());
            out.push('\n');
        } else {
            out.push_str(&text(&s.label, &r));
            out.push('\n');
        }
        if let Some(p) = &a.plot {
            let path = super::fit::nth_plot(p, k, n);
            let peaks: Vec<f64> = r.peaks.iter().map(|p| p.tau_s).collect();
            impedance::plot::drt_figure(
                &path,
                &format!("{}: DRT, lambda = {:.2e}", s.label, r.lambda),
                &r.tau_s,
                &r.gamma_ohm,
                &peaks,
            )
            .map_err(CliError::input)?;
        }
    }
    write_stdout(&out)?;
    Ok(0)
}
