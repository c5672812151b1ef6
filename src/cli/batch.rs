//! Many spectra at once for `fit`, `validate` and `diagnose`: files (folders expanded) are
//! processed in parallel on rayon's pool, results come back in the order of the file list, a
//! progress bar runs on a terminal (never under `--json` or when stdout is not a terminal), a
//! bad file costs its own one-line error and nothing else, and a summary table (CSV and
//! Markdown) lists R_o, C, τ, the Lin-KK verdict and the effects found per spectrum.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::CliError;

/// Where the summary table goes: `--summary PATH` and/or `--out DIR`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct SummaryArgs {
    /// Summary table of every spectrum (R_o, C, tau, Lin-KK verdict, effects): PATH.csv or
    /// PATH.md; both formats are written (the other one beside it, same stem).
    #[arg(long)]
    pub summary: Option<PathBuf>,
    /// Folder for summary.csv, summary.md and results.jsonl (one JSON object per spectrum).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl SummaryArgs {
    /// Checks the paths before any work is done.
    pub(crate) fn check(&self) -> Result<(), CliError> {
        if let Some(p) = &self.summary {
            match p.extension().and_then(|e| e.to_str()) {
                Some("csv") | Some("md") => {}
                _ => {
                    return Err(CliError::input(format!(
                        "--summary {}: use a .csv or .md file name",
                        p.display()
                    )))
                }
            }
        }
        if let Some(d) = &self.out {
            std::fs::create_dir_all(d).map_err(|e| {
                CliError::input(format!("--out {}: cannot create folder: {e}", d.display()))
            })?;
        }
        Ok(())
    }

    /// Whether a table is wanted.
    pub(crate) fn wanted(&self) -> bool {
        self.summary.is_some() || self.out.is_some()
    }

    /// Writes the table (and, with `--out`, the JSON lines).
    pub(crate) fn write(&self, rows: &[Row], jsonl: &str) -> Result<(), CliError> {
        let mut targets: Vec<PathBuf> = Vec::new();
        if let Some(p) = &self.summary {
            targets.push(p.with_extension("csv"));
            targets.push(p.with_extension("md"));
        }
        if let Some(d) = &self.out {
            targets.push(d.join("summary.csv"));
            targets.push(d.join("summary.md"));
            write_file(&d.join("results.jsonl"), jsonl)?;
        }
        for t in targets {
            let text = if t.extension().is_some_and(|e| e == "csv") {
                csv(rows)
            } else {
                markdown(rows)
            };
            write_file(&t, &text)?;
        }
        Ok(())
    }
}

fn write_file(p: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(p, text).map_err(|e| CliError::io(p.display(), e))
}

/// One line of the summary table.
#[derive(Debug, Clone, Default)]
pub struct Row {
    /// The spectrum (file, with the cycle for multi-cycle files).
    pub spectrum: String,
    /// Circuit of the (final) fit.
    pub circuit: String,
    /// R_o (Ω): R1 of the oxide arc.
    pub r_o_ohm: Option<f64>,
    /// C (F): τ/R_o.
    pub c_f: Option<f64>,
    /// τ (s) of the oxide arc.
    pub tau_s: Option<f64>,
    /// rel. RMS error of the (final) fit.
    pub rel_rmse: Option<f64>,
    /// Lin-KK verdict.
    pub kk_valid: Option<bool>,
    /// Effects found (diagnose).
    pub effects: Vec<String>,
    /// The one-line error of a file that failed.
    pub error: Option<String>,
}

impl Row {
    /// A failed file.
    pub fn failed(file: &Path, e: &CliError) -> Row {
        Row {
            spectrum: file.display().to_string(),
            error: Some(e.to_string()),
            ..Default::default()
        }
    }

    /// R_o, C and τ from a fit's oxide arc (R1 with C1 or CPE1), where it has one.
    pub fn with_oxide(mut self, r: &impedance::FitResult) -> Row {
        if let Some(x) = impedance::diagnose::oxide(r) {
            self.r_o_ohm = Some(x.r_ohm);
            self.tau_s = Some(x.tau_s);
            self.c_f = Some(x.tau_s / x.r_ohm);
        }
        self.circuit = r.circuit.to_string();
        self.rel_rmse = Some(r.rel_rmse);
        self
    }
}

const HEADER: [&str; 9] = [
    "spectrum", "circuit", "R_o_ohm", "C_F", "tau_s", "rel_rmse", "kk_valid", "effects", "error",
];

fn cells(r: &Row) -> [String; 9] {
    let f = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.6e}"));
    [
        r.spectrum.clone(),
        r.circuit.clone(),
        f(r.r_o_ohm),
        f(r.c_f),
        f(r.tau_s),
        f(r.rel_rmse),
        r.kk_valid.map_or(String::new(), |v| v.to_string()),
        r.effects.join(" "),
        r.error.clone().unwrap_or_default(),
    ]
}

fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The table as CSV.
pub fn csv(rows: &[Row]) -> String {
    let mut t = HEADER.join(",");
    t.push('\n');
    for r in rows {
        let c: Vec<String> = cells(r).iter().map(|s| csv_cell(s)).collect();
        t.push_str(&c.join(","));
        t.push('\n');
    }
    t
}

/// The table as Markdown.
pub fn markdown(rows: &[Row]) -> String {
    let mut t = format!(
        "| {} |\n|{}\n",
        HEADER.join(" | "),
        "---|".repeat(HEADER.len())
    );
    for r in rows {
        let c: Vec<String> = cells(r).iter().map(|s| s.replace('|', "\\|")).collect();
        t.push_str(&format!("| {} |\n", c.join(" | ")));
    }
    t
}

/// Runs `work` on every file in parallel; results in the order of `files`. A progress bar
/// runs on stderr when `show` is true.
pub(crate) fn each<T: Send>(
    files: &[PathBuf],
    show: bool,
    work: impl Fn(&Path) -> Result<T, CliError> + Sync,
) -> Vec<Result<T, CliError>> {
    let pb = if show && files.len() > 1 {
        let b = ProgressBar::new(files.len() as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} spectra  eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let out: Vec<Result<T, CliError>> = files
        .par_iter()
        .map(|p| {
            let r = work(p);
            if let Some(b) = &pb {
                b.inc(1);
            }
            r
        })
        .collect();
    if let Some(b) = pb {
        b.finish_and_clear();
    }
    out
}

/// Whether a progress bar may be drawn: stdout is a terminal and no JSON is asked.
pub(crate) fn show_progress(json: bool) -> bool {
    !json && std::io::stdout().is_terminal()
}

/// Prints the one-line error of each failed file on stderr; returns how many failed.
pub(crate) fn report_errors<T>(results: &[Result<T, CliError>]) -> usize {
    let mut n = 0;
    for e in results.iter().filter_map(|r| r.as_ref().err()) {
        eprintln!("tribospread: {e}");
        n += 1;
    }
    n
}
