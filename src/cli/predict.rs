//! `tribospread predict oxide`: how oxide thickness would change charge, cohesion and spreading.

use std::io::Write;
use std::path::PathBuf;

use tribospread::closure::RayonExecutor;
use tribospread::oxide;
use tribospread::predict::{self, Laws, Options};

use super::loop_cmd::{resolve_powder as resolve_model, simulator};
use super::{CliError, CliResult};

/// Predict from the model what a different oxide thickness would do.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  tribospread predict oxide --powder prep --thickness 5,10,15,20,25,30\n  \
tribospread predict oxide --powder ga --thickness 10,20 --json --plot oxide.png"
)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(clap::Subcommand, Debug)]
pub enum What {
    /// Film time constant, contact resistance, retained charge, electrostatic/vdW force ratio,
    /// packing density and Sa against oxide thickness, with 68 % bands; the critical thickness.
    #[command(
        after_help = "Examples:\n  tribospread predict oxide --powder prep --thickness 5,10,15,20,25,30\n  \
tribospread predict oxide --powder ga --thickness 10,20,40 --json\n  \
tribospread predict oxide --powder prep --thickness 5,10,15,20,25,30 --plot oxide.png\n  \
tribospread predict oxide --powder prep --thickness 10,20 --simulator spread --scale quick --seeds 1\n\n\
The thickness laws tau(d) and rho_DC(d) are fitted over the GA and PREP impedance data \
(data/oxide.toml) or over --law-powders; the band is their 68 % interval. Packing density and Sa \
come from the simulator named by --simulator (default the closed-form surrogate) with the \
declared model plus electrostatic charge at the predicted q/m."
    )]
    Oxide(OxideArgs),
}

#[derive(clap::Args, Debug)]
pub struct OxideArgs {
    /// Powder: `ga`, `prep`, or a TOML file in the format of data/oxide.toml (one table).
    #[arg(long, default_value = "prep")]
    pub powder: String,
    /// Oxide thicknesses in nm, comma-separated (each > 0 and at most 1000).
    #[arg(long, default_value = "5,10,15,20,25,30", allow_hyphen_values = true)]
    pub thickness: String,
    /// Particle diameter in µm (default: the declared model's d50).
    #[arg(long, allow_negative_numbers = true)]
    pub diameter: Option<f64>,
    /// Declared powder model for packing and Sa: `ga`, `prep` or a powder-model TOML file
    /// (default: the preset of the powder's key).
    #[arg(long)]
    pub model: Option<String>,
    /// Fit the thickness laws over the powders of this TOML file (two or more tables in the
    /// format of data/oxide.toml) instead of the GA and PREP presets.
    #[arg(long = "law-powders")]
    pub law_powders: Option<PathBuf>,
    /// Simulator for packing density and Sa: `surrogate` (closed form) or `spread` (DEM, minutes per run).
    #[arg(long, default_value = "surrogate")]
    pub simulator: String,
    /// Scale of the `spread` simulator (quick, standard, full).
    #[arg(long, default_value = "quick")]
    pub scale: String,
    /// Seeds per simulator configuration.
    #[arg(long, default_value_t = 3)]
    pub seeds: usize,
    /// Base seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the figure (PNG or SVG by extension).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Parses a comma-separated thickness list in nm into metres; one-line errors naming the item.
pub fn parse_thicknesses(s: &str) -> Result<Vec<f64>, String> {
    let items: Vec<&str> = s.split(',').map(str::trim).collect();
    if items.iter().all(|i| i.is_empty()) {
        return Err("--thickness: empty list (give nm values, e.g. 5,10,15)".into());
    }
    let mut out = Vec::with_capacity(items.len());
    for (k, item) in items.iter().enumerate() {
        if item.is_empty() {
            return Err(format!(
                "--thickness: item {} of \"{s}\" is empty (give nm values separated by commas)",
                k + 1
            ));
        }
        let v: f64 = item.parse().map_err(|_| {
            format!(
                "--thickness: item {} \"{item}\" is not a number (nm, e.g. 5,10,15)",
                k + 1
            )
        })?;
        if !(v.is_finite() && v > 0.0 && v <= 1000.0) {
            return Err(format!(
                "--thickness: item {} = {item} nm is outside (0, 1000] nm",
                k + 1
            ));
        }
        out.push(v * 1e-9);
    }
    Ok(out)
}

pub fn run(args: Args) -> CliResult {
    match args.what {
        What::Oxide(a) => run_oxide(a),
    }
}

fn run_oxide(a: OxideArgs) -> CliResult {
    let thicknesses = parse_thicknesses(&a.thickness).map_err(CliError::input)?;
    if a.seeds == 0 || a.seeds > 1000 {
        return Err(CliError::input("--seeds: must be between 1 and 1000"));
    }
    let diameter = match a.diameter {
        Some(d) if d.is_finite() && d > 0.0 && d <= 10_000.0 => Some(d * 1e-6),
        Some(d) => {
            return Err(CliError::input(format!(
                "--diameter: must be in (0, 10000] um, got {d}"
            )))
        }
        None => None,
    };
    let (powder, plate) = oxide::resolve_powder(&a.powder).map_err(CliError::input)?;
    let model_arg = a.model.clone().unwrap_or_else(|| powder.key.clone());
    let model = resolve_model(&model_arg).map_err(|e| {
        if a.model.is_none() {
            CliError::input(format!(
                "--powder {}: no declared powder model of that name for packing and Sa; give --model ga|prep|FILE ({e})",
                a.powder
            ))
        } else {
            e
        }
    })?;
    let law_set = match &a.law_powders {
        Some(path) => law_powders(path)?,
        None => oxide::presets().0,
    };
    let laws = Laws::fit(&law_set).map_err(CliError::input)?;
    let sim = simulator(&a.simulator, &a.scale)?;
    let opts = Options {
        thicknesses_m: thicknesses,
        diameter_m: diameter,
        seeds: a.seeds,
        seed: a.seed,
    };
    let pred = predict::predict_oxide(
        &powder,
        &plate,
        &laws,
        &model,
        sim.as_ref(),
        &RayonExecutor,
        &opts,
    )
    .map_err(CliError::input)?;
    if let Some(path) = &a.plot {
        predict::plot(&pred, &powder, &plate, &laws, path).map_err(CliError::input)?;
    }
    let mut out = std::io::stdout().lock();
    if a.json {
        let text = serde_json::to_string_pretty(&predict::to_json(&pred))
            .map_err(|e| CliError::input(format!("JSON: {e}")))?;
        writeln!(out, "{text}").map_err(|e| CliError::io("stdout", e))?;
    } else {
        write!(out, "{}", predict::render_text(&pred)).map_err(|e| CliError::io("stdout", e))?;
    }
    Ok(0)
}

/// The powders of a `--law-powders` file (at least two, to fit the thickness laws to).
pub(super) fn law_powders(path: &std::path::Path) -> Result<Vec<oxide::Powder>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        CliError::input(format!("{}: cannot read powder file: {e}", path.display()))
    })?;
    let (ps, _) =
        oxide::parse_powders(&text, &path.display().to_string()).map_err(CliError::input)?;
    if ps.len() < 2 {
        return Err(CliError::input(format!(
            "{}: --law-powders needs at least 2 powder tables, found {}",
            path.display(),
            ps.len()
        )));
    }
    Ok(ps)
}
