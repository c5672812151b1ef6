//! `tribospread fit`: weighted CNLS fits of equivalent circuits to impedance spectra, with
//! no initial guess needed. Also holds the loading and JSON helpers that `validate` and
//! `diagnose` share.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde_json::{json, Map, Value};

use impedance::derived::{derive, Derived, Film};
use impedance::fit::{fit, FitOptions, FitResult, Weight};
use impedance::{Circuit, Spectrum};

use super::{batch, CliError, CliResult};

/// Fit an equivalent circuit to impedance spectra (no initial guess needed).
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  tribospread fit powder_ga.csv\n  \
tribospread fit spectra/ --json > fits.jsonl\n  \
tribospread fit spectra/ --summary summary.csv      # folder in parallel; also summary.md\n  \
tribospread fit cell.DTA --circuit 'R0-p(R1,CPE1)' --weight proportional --plot fit.png\n  \
tribospread fit ex1.mpt --cycle 2 --fmin 0.1 --fmax 1e4 --fix R0=2200 --initial R1=1e4")]
pub struct Args {
    /// Spectrum files or folders (every file in a folder is read; formats are detected).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Circuit string in impedance.py syntax: `-` series, `p(a,b)` parallel.
    #[arg(long, default_value = "R0-p(R1,C1)")]
    pub circuit: String,
    /// Residual weighting: modulus, proportional, unit or boukamp.
    #[arg(long, default_value = "modulus")]
    pub weight: String,
    #[command(flatten)]
    pub select: Selection,
    /// Initial guesses, NAME=VALUE,... (a guess for every free parameter gives a single start).
    #[arg(long)]
    pub initial: Option<String>,
    /// Fixed parameters, NAME=VALUE,...
    #[arg(long)]
    pub fix: Option<String>,
    /// Relative permittivity of the film, for its thickness d = e0*er*A/C (needs --area).
    #[arg(long)]
    pub epsilon_r: Option<f64>,
    /// Electrode area in m^2, for the film thickness (needs --epsilon-r).
    #[arg(long)]
    pub area: Option<f64>,
    /// One JSON object per spectrum on stdout.
    #[arg(long)]
    pub json: bool,
    /// Figure of data and fit (.svg or .png); several spectra get -1, -2, ... suffixes.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub summary: batch::SummaryArgs,
}

/// Which part of a file is used: the cycle and the frequency band (`fit`, `validate` and
/// `diagnose` share these flags).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct Selection {
    /// Lowest frequency to use (Hz).
    #[arg(long)]
    pub fmin: Option<f64>,
    /// Highest frequency to use (Hz).
    #[arg(long)]
    pub fmax: Option<f64>,
    /// Cycle of a multi-cycle file (BioLogic), 1-based as in the file.
    #[arg(long)]
    pub cycle: Option<usize>,
}

impl Selection {
    /// Checks the band (before any file is read).
    pub(crate) fn check(&self) -> Result<(), CliError> {
        check_band(self.fmin, self.fmax)
    }

    /// Reads one file: its spectra (the chosen cycle only, when given), cut to the band.
    pub(crate) fn load(&self, path: &Path) -> Result<Vec<Spectrum>, CliError> {
        load(path, self.cycle, self.fmin, self.fmax)
    }
}

/// Checks that a --plot path names a known figure format (before any work is done).
pub(crate) fn check_plot(plot: Option<&Path>) -> Result<(), CliError> {
    match plot {
        Some(p) => figure::Format::from_path(p)
            .map(|_| ())
            .map_err(CliError::input),
        None => Ok(()),
    }
}

/// Writes a command's report to stdout.
pub(crate) fn write_stdout(out: &str) -> Result<(), CliError> {
    use std::io::Write;
    std::io::stdout()
        .write_all(out.as_bytes())
        .map_err(|e| CliError::io("stdout", e))
}

/// Extensions a folder scan skips (documents, figures, results), never spectra.
const NOT_SPECTRA: &[&str] = &["md", "json", "jsonl", "png", "svg", "pdf", "toml", "html"];

/// Files named on the command line, folders expanded (sorted; hidden files, sub-folders and
/// documents/figures by extension skipped).
pub(crate) fn expand(paths: &[PathBuf]) -> Result<Vec<PathBuf>, CliError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let rd = std::fs::read_dir(p).map_err(|e| {
                CliError::input(format!("{}: cannot read folder: {e}", p.display()))
            })?;
            let mut v: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|q| {
                    q.is_file()
                        && !q
                            .file_name()
                            .and_then(|n| n.to_str())
                            .is_some_and(|n| n.starts_with('.'))
                })
                .filter(|q| {
                    !q.extension()
                        .and_then(|e| e.to_str())
                        .is_some_and(|e| NOT_SPECTRA.contains(&e.to_ascii_lowercase().as_str()))
                })
                .collect();
            v.sort();
            if v.is_empty() {
                return Err(CliError::input(format!(
                    "{}: the folder holds no files",
                    p.display()
                )));
            }
            out.extend(v);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Checks --fmin/--fmax.
fn check_band(fmin: Option<f64>, fmax: Option<f64>) -> Result<(), CliError> {
    for (name, v) in [("--fmin", fmin), ("--fmax", fmax)] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return Err(CliError::input(format!(
                    "{name} {v}: must be a positive frequency in Hz"
                )));
            }
        }
    }
    if let (Some(a), Some(b)) = (fmin, fmax) {
        if a >= b {
            return Err(CliError::input(format!(
                "--fmin {a} must be below --fmax {b}"
            )));
        }
    }
    Ok(())
}

/// Reads one file: its spectra (the chosen cycle only, when given), cut to the band.
fn load(
    path: &Path,
    cycle: Option<usize>,
    fmin: Option<f64>,
    fmax: Option<f64>,
) -> Result<Vec<Spectrum>, CliError> {
    let all = impedance::read::read_path(path).map_err(|e| CliError::input(e.to_string()))?;
    let chosen: Vec<Spectrum> = match cycle {
        None => all,
        Some(c) => {
            let tag = format!("(cycle {c})");
            let one: Vec<Spectrum> = if all.len() == 1 && c == 1 {
                all
            } else {
                all.into_iter()
                    .filter(|s| s.label.ends_with(&tag))
                    .collect()
            };
            if one.is_empty() {
                return Err(CliError::input(format!(
                    "{}: --cycle {c}: no such cycle in the file",
                    path.display()
                )));
            }
            one
        }
    };
    chosen
        .into_iter()
        .map(|s| {
            let b = s.band(fmin, fmax);
            if b.is_empty() {
                Err(CliError::input(format!(
                    "{}: no points between --fmin and --fmax",
                    path.display()
                )))
            } else {
                b.check_physical()
                    .map_err(|e| CliError::input(format!("{}: {e}", b.label)))?;
                Ok(b)
            }
        })
        .collect()
}

/// Parses `NAME=VALUE,NAME=VALUE`.
pub(crate) fn name_values(flag: &str, s: Option<&str>) -> Result<Vec<(String, f64)>, CliError> {
    let Some(s) = s else { return Ok(vec![]) };
    s.split(',')
        .filter(|t| !t.trim().is_empty())
        .map(|t| {
            let (n, v) = t
                .split_once('=')
                .ok_or_else(|| CliError::input(format!("{flag}: '{t}' is not NAME=VALUE")))?;
            let v: f64 = v.trim().parse().map_err(|_| {
                CliError::input(format!(
                    "{flag} {}: '{}' is not a number",
                    n.trim(),
                    v.trim()
                ))
            })?;
            Ok((n.trim().to_string(), v))
        })
        .collect()
}

/// Parses the circuit option.
pub(crate) fn circuit(s: &str) -> Result<Circuit, CliError> {
    Circuit::parse(s).map_err(|e| CliError::input(format!("--circuit: {e}")))
}

/// A JSON number; NaN and ±∞ (JSON has none) become null.
pub(crate) fn num(v: f64) -> Value {
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

/// `{NAME: {"value", "stderr", "ci95", "unit"}}` of a fit.
pub(crate) fn parameters_json(r: &FitResult, with_ci: bool) -> Value {
    let mut m = Map::new();
    for (i, p) in r.circuit.params().iter().enumerate() {
        let mut o = Map::new();
        o.insert("value".into(), num(r.values[i]));
        o.insert("stderr".into(), num(r.stderr[i]));
        if with_ci {
            let h = r.ci95_half(i);
            o.insert(
                "ci95".into(),
                json!([num(r.values[i] - h), num(r.values[i] + h)]),
            );
            o.insert("unit".into(), json!(p.unit));
        }
        m.insert(p.name.clone(), Value::Object(o));
    }
    Value::Object(m)
}

/// `{KEY: {"value", "stderr"}}` of derived quantities.
pub(crate) fn derived_json(d: &[Derived]) -> Value {
    Value::Object(
        d.iter()
            .map(|x| {
                (
                    x.key.clone(),
                    json!({"value": num(x.value), "stderr": num(x.stderr)}),
                )
            })
            .collect(),
    )
}

/// The fit object of the JSON contract.
pub(crate) fn fit_json(file: &str, r: &FitResult, d: &[Derived]) -> Value {
    let names = r.circuit.param_names();
    let n = names.len();
    let corr: Map<String, Value> = (0..n)
        .map(|i| {
            (
                names[i].to_string(),
                Value::Object(
                    (0..n)
                        .map(|j| (names[j].to_string(), num(r.correlation[i * n + j])))
                        .collect(),
                ),
            )
        })
        .collect();
    json!({
        "file": file,
        "circuit": r.circuit.to_string(),
        "weight": r.weight.name(),
        "n_points": r.n_points(),
        "parameters": parameters_json(r, true),
        "correlation": corr,
        "chi2": num(r.chi2),
        "chi2_reduced": num(r.chi2_reduced),
        "rel_rmse": num(r.rel_rmse),
        "aic": num(r.aic),
        "bic": num(r.bic),
        "derived": derived_json(d),
        "converged": r.converged,
    })
}

/// Film geometry from the two options.
pub(crate) fn film(epsilon_r: Option<f64>, area: Option<f64>) -> Result<Option<Film>, CliError> {
    match (epsilon_r, area) {
        (None, None) => Ok(None),
        (Some(e), Some(a)) if e.is_finite() && e > 0.0 && a.is_finite() && a > 0.0 => {
            Ok(Some(Film {
                epsilon_r: e,
                area_m2: a,
            }))
        }
        (Some(_), Some(_)) => Err(CliError::input("--epsilon-r and --area must be positive")),
        _ => Err(CliError::input(
            "--epsilon-r and --area go together (the film thickness needs both)",
        )),
    }
}

/// Plot path for spectrum k of n.
pub(crate) fn nth_plot(path: &Path, k: usize, n: usize) -> PathBuf {
    if n <= 1 {
        return path.to_path_buf();
    }
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("fit");
    let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("svg");
    path.with_file_name(format!("{stem}-{}.{ext}", k + 1))
}

/// Runs `fit`.
pub fn run(a: Args) -> CliResult {
    let c = circuit(&a.circuit)?;
    let weight = Weight::parse(&a.weight).ok_or_else(|| {
        CliError::input(format!(
            "--weight '{}': use modulus, proportional, unit or boukamp",
            a.weight
        ))
    })?;
    a.select.check()?;
    let fm = film(a.epsilon_r, a.area)?;
    check_plot(a.plot.as_deref())?;
    let opts = FitOptions {
        weight,
        initial: name_values("--initial", a.initial.as_deref())?,
        fixed: name_values("--fix", a.fix.as_deref())?,
        ..Default::default()
    };
    // check names before reading any file
    for (flag, list) in [("--initial", &opts.initial), ("--fix", &opts.fixed)] {
        for (n, _) in list {
            if c.index_of(n).is_none() {
                return Err(CliError::input(format!(
                    "{flag} {n}: not a parameter of {c} (its parameters: {})",
                    c.param_names().join(", ")
                )));
            }
        }
    }
    a.summary.check()?;
    let files = expand(&a.files)?;
    let mut jsonl = String::new();
    let want_kk = a.summary.wanted();
    let results = batch::each(&files, batch::show_progress(a.json), |p| {
        let spectra = a.select.load(p)?;
        spectra
            .par_iter()
            .map(|s| {
                let r =
                    fit(s, &c, &opts).map_err(|e| CliError::input(format!("{}: {e}", s.label)))?;
                let kk = want_kk.then(|| impedance::kk::lin_kk(s, &Default::default()).valid);
                Ok((s.label.clone(), r, kk))
            })
            .collect::<Result<Vec<_>, CliError>>()
    });
    if files.len() == 1 {
        if let Some(Err(e)) = results.first() {
            return Err(e.clone());
        }
    }
    let failed = batch::report_errors(&results);
    let mut out = String::new();
    let mut rows = Vec::new();
    let mut all_converged = true;
    let n: usize = results.iter().flatten().map(|v| v.len()).sum();
    let mut k = 0;
    for (file, res) in files.iter().zip(&results) {
        let list = match res {
            Ok(l) => l,
            Err(e) => {
                rows.push(batch::Row::failed(file, e));
                continue;
            }
        };
        for (label, r, kk) in list {
            let d = derive(r, fm);
            if !r.converged {
                all_converged = false;
                eprintln!("tribospread: {label}: the fit did not converge ({}); best result shown with converged=false", r.message);
            }
            rows.push(
                batch::Row {
                    spectrum: label.clone(),
                    kk_valid: *kk,
                    ..Default::default()
                }
                .with_oxide(r),
            );
            if a.json || a.summary.out.is_some() {
                let line = fit_json(label, r, &d).to_string();
                if a.json {
                    out.push_str(&line);
                    out.push('\n');
                } else {
                    jsonl.push_str(&line);
                    jsonl.push('\n');
                }
            }
            if !a.json {
                out.push_str(&format!("== {label}\n{r}\n"));
                for x in &d {
                    out.push_str(&format!(
                        "  {:<24} {:>14.6e} ± {:.3e} {}\n",
                        x.key, x.value, x.stderr, x.unit
                    ));
                }
                out.push('\n');
            }
            if let Some(p) = &a.plot {
                let path = nth_plot(p, k, n);
                let title = format!("{label}: {} ({} weights)", r.circuit, r.weight.name());
                let model = impedance::plot::Model {
                    label: "fit",
                    z: &r.z_fit,
                };
                impedance::plot::spectrum_figure(&path, &title, &r.freq, &r.z, &[model])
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
    Ok(if all_converged { 0 } else { 1 })
}
