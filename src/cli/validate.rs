//! `tribospread validate`: the Lin-KK test of a spectrum.

use std::path::PathBuf;

use serde_json::json;

use impedance::kk::{lin_kk, KkOptions, KkResult, MIN_POINTS};
use impedance::Spectrum;

use super::fit::{check_plot, expand, num, write_stdout, Selection};
use super::{batch, CliError, CliResult};

/// Check a spectrum with the Lin-KK test (Kramers-Kronig compliance).
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  tribospread validate Circuit3_EIS_1.z --c 0.69\n  \
tribospread validate cell.DTA --json --plot kk.png\n  tribospread validate ex1.mpt --cycle 2 --check\n  \
tribospread validate exampleData.csv --add-cap on --add-inductance auto\n  \
tribospread validate spectra/ --out kk-out          # folder in parallel: summary.csv, summary.md, results.jsonl"
)]
pub struct Args {
    /// Spectrum files or folders (a folder: every spectrum in it, in parallel).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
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
    /// Series capacitance in the KK model: auto (chosen by the data), on or off.
    #[arg(long, default_value = "auto")]
    pub add_cap: String,
    /// Series inductance in the KK model: auto (chosen by the data), on or off.
    #[arg(long, default_value = "auto")]
    pub add_inductance: String,
    #[command(flatten)]
    pub summary: batch::SummaryArgs,
}

/// Parses `auto|on|off` (None = auto).
pub(crate) fn auto_on_off(flag: &str, v: &str) -> Result<Option<bool>, CliError> {
    match v.to_ascii_lowercase().as_str() {
        "auto" => Ok(None),
        "on" => Ok(Some(true)),
        "off" => Ok(Some(false)),
        _ => Err(CliError::input(format!(
            "{flag} '{v}': use auto, on or off"
        ))),
    }
}

/// The `representation` object of the JSON report.
pub(crate) fn representation_json(r: &impedance::kk::KkResult) -> serde_json::Value {
    let tried: Vec<_> = r
        .representations
        .iter()
        .map(|p| {
            json!({"series_capacitance": p.series_capacitance, "series_inductance": p.series_inductance,
                   "rms_residual": num(p.rms_residual), "max_abs_residual": num(p.max_abs_residual),
                   "pseudo_bic": num(p.bic)})
        })
        .collect();
    json!({
        "series_capacitance": r.series_capacitance,
        "series_inductance": r.series_inductance,
        "C_F": r.cap.map_or(serde_json::Value::Null, num),
        "L_H": if r.series_inductance { num(r.l) } else { serde_json::Value::Null },
        "R0_ohm": num(r.r0),
        "reason": r.representation_reason,
        "tried": tried,
    })
}

/// One spectrum's report (text or JSON line) and its summary row.
fn one(s: &Spectrum, opts: &KkOptions, want_json: bool) -> (KkResult, String, String) {
    let r = lin_kk(s, opts);
    let js = if want_json {
        let res: Vec<_> = (0..s.len())
            .map(|i| json!({"f_Hz": s.freq[i], "re": r.res_re[i], "im": r.res_im[i]}))
            .collect();
        let o = json!({
            "file": s.label, "M": r.m, "mu": r.mu, "max_abs_residual": r.max_abs_residual,
            "valid": r.valid, "residuals": res,
            "M_verdict": r.m_verdict, "rms_residual": r.rms_residual, "criterion": r.criterion,
            "representation": representation_json(&r),
        });
        format!("{o}\n")
    } else {
        String::new()
    };
    let text = format!(
        "== {}\nLin-KK: M = {}, mu = {:.5} (c = {}), verdict fit with {} elements\n\
             representation: {}\n\
             residuals (Z - Z_KK)/|Z|: RMS {:.3} %, max {:.3} %\n{}: {}\n",
        s.label,
        r.m,
        r.mu,
        opts.c,
        r.m_verdict,
        r.representation_reason,
        100.0 * r.rms_residual,
        100.0 * r.max_abs_residual,
        if r.valid { "VALID" } else { "NOT VALID" },
        r.criterion
    );
    (r, text, js)
}

/// Reads one file and checks that each spectrum has enough points for the test.
pub(crate) fn load_for_kk(
    select: &Selection,
    p: &std::path::Path,
) -> Result<Vec<Spectrum>, CliError> {
    let spectra = select.load(p)?;
    for s in &spectra {
        if s.len() < MIN_POINTS {
            return Err(CliError::input(format!(
                "{}: {} points are too few for the Lin-KK test (at least {MIN_POINTS})",
                s.label,
                s.len()
            )));
        }
    }
    Ok(spectra)
}

/// Runs `validate`.
pub fn run(a: Args) -> CliResult {
    if !(a.c.is_finite() && a.c > 0.0 && a.c <= 1.0) {
        return Err(CliError::input(format!("--c {}: must be in (0, 1]", a.c)));
    }
    let add_cap = auto_on_off("--add-cap", &a.add_cap)?;
    let add_ind = auto_on_off("--add-inductance", &a.add_inductance)?;
    a.select.check()?;
    check_plot(a.plot.as_deref())?;
    a.summary.check()?;
    let opts = KkOptions {
        c: a.c,
        add_cap,
        add_ind,
        ..Default::default()
    };
    let files = expand(&a.files)?;
    let json_lines = a.json || a.summary.out.is_some();
    let results = batch::each(&files, batch::show_progress(a.json), |p| {
        let spectra = load_for_kk(&a.select, p)?;
        Ok(spectra
            .into_iter()
            .map(|s| {
                let (r, t, j) = one(&s, &opts, json_lines);
                (s, r, t, j)
            })
            .collect::<Vec<_>>())
    });
    if files.len() == 1 {
        if let Some(Err(e)) = results.first() {
            return Err(e.clone());
        }
    }
    let failed = batch::report_errors(&results);
    let n: usize = results.iter().flatten().map(|v| v.len()).sum();
    let mut out = String::new();
    let mut jsonl = String::new();
    let mut rows = Vec::new();
    let mut all_valid = true;
    let mut k = 0;
    for (file, res) in files.iter().zip(&results) {
        let list = match res {
            Ok(l) => l,
            Err(e) => {
                rows.push(batch::Row::failed(file, e));
                continue;
            }
        };
        for (s, r, t, j) in list {
            all_valid &= r.valid;
            rows.push(batch::Row {
                spectrum: s.label.clone(),
                kk_valid: Some(r.valid),
                rel_rmse: Some(r.rms_residual),
                circuit: "Lin-KK".into(),
                ..Default::default()
            });
            if a.json {
                out.push_str(j);
            } else {
                out.push_str(t);
                jsonl.push_str(j);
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
            k += 1;
        }
    }
    if a.summary.wanted() {
        a.summary.write(&rows, if a.json { &out } else { &jsonl })?;
    }
    write_stdout(&out)?;
    if failed > 0 {
        return Ok(2);
    }
    Ok(if a.check && !all_valid { 1 } else { 0 })
}
