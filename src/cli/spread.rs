//! `tribospread spread`: the paper's powder-spreading experiment on the DEM engine, with the
//! paper's measurements (packing density, Sa, pores, mass flow, contact force, avalanche angle,
//! regimes, agglomerates).

use std::io::IsTerminal;
use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};

use tribospread::spread::{self, config, Electrostatics, Scale, SpreadSpec};

use super::{CliError, CliResult};

/// Run the powder-spreading scenario and measure it as the paper did.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  tribospread spread --preset ga --scale quick --out spread-ga\n  \
tribospread spread --preset p-cohesion --json > p-cohesion.json\n  \
tribospread spread --scenario my_spread.toml --electrostatics on --out run1\n  \
tribospread spread --preset prep --render-frames frames && tribospread piv --sequence 'frames/*.png' --um-per-px 5\n  \
tribospread spread --preset ga --scale standard --out std-ga          # checkpoints to std-ga/spread.checkpoint\n  \
tribospread spread --preset ga --scale standard --out std-ga --resume # after a kill: goes on, loses nothing\n  \
tribospread spread --scenario data/spread/scenarios/tiny_spheres.toml --export lammps deck\n  \
bash deck/run.sh 2 && tribospread measure deck --scenario data/spread/scenarios/tiny_spheres.toml\n  \
tribospread spread --scenario data/spread/scenarios/tiny_sjkr.toml --export liggghts lig && bash lig/run.sh 2\n  \
tribospread spread --scenario data/spread/scenarios/tiny_spheres.toml --out ours --dumps && tribospread measure ours --scenario data/spread/scenarios/tiny_spheres.toml\n\n\
--export lammps DIR writes in.tribospread, particles.data and run.sh (mpirun -np N) for the same pile,\n\
walls, blade, gates, phases and contact laws, and runs nothing; what LAMMPS granular cannot express\n\
(clumps, electrostatics, capillary bridges, SJKR, the EPSD rolling law) is refused naming the key.\n\
--export liggghts DIR writes the same for LIGGGHTS (pair gran hertz, tangential history, cohesion\n\
sjkr, rolling_friction epsd3; the blade as moving meshes blade_*.stl); it refuses clumps,\n\
electrostatics, capillary bridges and DMT cohesion (use powder.cohesion = \"sjkr\" or \"off\")."
)]
pub struct Args {
    /// Built-in preset: ga, prep, p-size, p-shape, p-friction or p-cohesion.
    #[arg(long, conflicts_with = "scenario")]
    pub preset: Option<String>,
    /// Scenario TOML file (keys of data/spread/*.toml; `preset = "..."` inherits a preset).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Electrostatics: off or on.
    #[arg(long)]
    pub electrostatics: Option<String>,
    /// Scale: quick (minutes: PREP 2–4, GA with its clumps 4–25, one thread), standard (to compare with the paper; 10–40 min off) or full (120 000 bodies over a 20 mm travel at 50 MPa: more than a day of one core).
    #[arg(long)]
    pub scale: Option<String>,
    /// Random seed of the insertion.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Folder for summary.json, CSV series, PNG pictures, VTK frames and the particles at the end of each phase (settled.data, spread.data, final.data: LAMMPS/LIGGGHTS read_data).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
    /// Folder for camera frames of the slab next to the glass (PNG, 5 um/px, one per sample)
    /// with camera.toml, for `tribospread piv`.
    #[arg(long)]
    pub render_frames: Option<PathBuf>,
    /// Number of consecutive frames rendered around the middle of the travel.
    #[arg(long, default_value_t = 10)]
    pub render_count: usize,
    /// With electrostatics on: run the same scenario with electrostatics off first and add
    /// the change of every measurement ("effect_vs_off") to the summary.
    #[arg(long)]
    pub compare_off: bool,
    /// With --out: write OUT/spread.checkpoint every this many seconds of wall time (0: never).
    /// The file is removed when the run has finished and its outputs are written.
    #[arg(long, default_value_t = 300.0, value_name = "SECONDS")]
    pub checkpoint_every: f64,
    /// Go on from OUT/spread.checkpoint (same scenario and flags as the killed run); the result
    /// equals the uninterrupted run's.
    #[arg(long, requires = "out")]
    pub resume: bool,
    /// Write a LAMMPS or LIGGGHTS deck of the scenario instead of running it: `--export lammps
    /// DIR` or `--export liggghts DIR`.
    #[arg(long, num_args = 2, value_names = ["ENGINE", "DIR"])]
    pub export: Option<Vec<String>>,
    /// With --out: write the particle and pair-force dumps (dump.settled, dump.spread,
    /// dump.pairs, dump.final; LAMMPS text format) that `tribospread measure` reads.
    #[arg(long, requires = "out")]
    pub dumps: bool,
}

/// The checkpoint file of a run writing to `out`.
fn checkpoint_path(out: &std::path::Path) -> PathBuf {
    out.join("spread.checkpoint")
}

/// The spreading scenario of a `--scenario FILE` (which wins) or `--preset NAME` flag, `default`
/// when neither is given (None: an error naming `command`), with `--scale` and `--seed` applied.
pub(crate) fn spec_from_flags(
    command: &str,
    scenario: Option<&PathBuf>,
    preset: Option<&String>,
    scale: Option<&String>,
    seed: Option<u64>,
    default: Option<&str>,
) -> Result<SpreadSpec, CliError> {
    let mut spec = match (scenario, preset, default) {
        (Some(path), _, _) => SpreadSpec::from_file(path).map_err(|e| CliError::input(e.0))?,
        (None, Some(p), _) => {
            SpreadSpec::preset(&p.to_ascii_lowercase()).map_err(|e| CliError::input(e.0))?
        }
        (None, None, Some(d)) => SpreadSpec::preset(d).map_err(|e| CliError::input(e.0))?,
        (None, None, None) => {
            return Err(CliError::input(format!(
                "{command}: needs the run's --scenario FILE (or --preset NAME)"
            )))
        }
    };
    if let Some(s) = scale {
        spec.scale = Scale::parse(s).map_err(|e| CliError::input(format!("--scale: {e}")))?;
    }
    if let Some(s) = seed {
        spec.seed = s;
    }
    Ok(spec)
}

/// Resolves the scenario from the flags.
fn resolve(a: &Args) -> Result<SpreadSpec, CliError> {
    let mut spec = spec_from_flags(
        "spread",
        a.scenario.as_ref(),
        a.preset.as_ref(),
        a.scale.as_ref(),
        a.seed,
        Some("prep"),
    )?;
    if let Some(e) = &a.electrostatics {
        spec.electrostatics = Electrostatics::parse(e)
            .map_err(|e| CliError::input(format!("--electrostatics: {e}")))?;
    }
    let source = a
        .scenario
        .as_ref()
        .map_or("flags".to_string(), |p| p.display().to_string());
    spec.validate()
        .map_err(|e| CliError::input(format!("{source}: {e}")))?;
    Ok(spec)
}

/// `--export lammps|liggghts DIR`: the deck, or the refusal naming the key.
fn export(spec: &SpreadSpec, v: &[String], source: &str) -> CliResult {
    let [engine, dir] = v else {
        return Err(CliError::input(
            "--export: needs ENGINE DIR, e.g. --export lammps deck",
        ));
    };
    let deck = match engine.as_str() {
        "lammps" => spread::export::lammps_deck(spec),
        "liggghts" => spread::export_liggghts::liggghts_deck(spec),
        _ => {
            return Err(CliError::input(format!(
                "--export {engine}: only `lammps` and `liggghts` can be written"
            )))
        }
    }
    .map_err(|e| CliError::input(format!("{source}: {e}")))?;
    let dir = std::path::Path::new(dir);
    spread::export::write(&deck, dir).map_err(CliError::input)?;
    let mut files = vec!["in.tribospread", "particles.data", "run.sh"];
    files.extend(deck.extra.iter().map(|(n, _)| n.as_str()));
    println!(
        "wrote {} ({}): {} spheres, {} steps of {:.4e} s, sides {}; run it with `bash {}/run.sh [ranks]`, measure it with `tribospread measure {} --scenario ...`",
        dir.display(),
        files.join(", "),
        deck.particles,
        deck.steps,
        deck.dt_s,
        spread::export::sides_name(spec.process.sides),
        dir.display(),
        dir.display()
    );
    Ok(0)
}

pub fn run(a: Args) -> CliResult {
    let spec = resolve(&a)?;
    if let Some(v) = &a.export {
        let source = a
            .scenario
            .as_ref()
            .map_or_else(|| "preset".to_string(), |p| p.display().to_string());
        return export(&spec, v, &source);
    }
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(|e| CliError::io(dir.display(), e))?;
    }
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(1000);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} {msg} [{bar:30}] {percent:>3}% elapsed {elapsed} eta {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let mut on_progress = |p: spread::Progress| {
        if let Some(b) = &bar {
            b.set_position(
                (1000.0 * p.sim_time_s / p.sim_total_s.max(1e-30))
                    .round()
                    .min(1000.0) as u64,
            );
            b.set_message(format!(
                "{} t = {:.1}/{:.1} ms",
                p.phase,
                p.sim_time_s * 1e3,
                p.sim_total_s * 1e3
            ));
        }
    };
    let off_summary = if a.compare_off {
        if spec.electrostatics != Electrostatics::On {
            return Err(CliError::input(
                "--compare-off: needs electrostatics on (--electrostatics on or the scenario's [electrostatics] mode)",
            ));
        }
        let mut off = spec.clone();
        off.electrostatics = Electrostatics::Off;
        let (r, _) = spread::run(&off, None, &mut on_progress).map_err(|e| {
            CliError::input(format!("spread {} (electrostatics off): {e}", off.name))
        })?;
        Some(spread::report::summary(&r))
    } else {
        None
    };
    if !(a.checkpoint_every.is_finite() && a.checkpoint_every >= 0.0) {
        return Err(CliError::input(format!(
            "--checkpoint-every: {} is not a number of seconds >= 0",
            a.checkpoint_every
        )));
    }
    let checkpoint = a.out.as_deref().and_then(|dir| {
        (a.checkpoint_every > 0.0 || a.resume).then(|| spread::CheckpointPlan {
            path: checkpoint_path(dir),
            every_wall_s: if a.checkpoint_every > 0.0 {
                a.checkpoint_every
            } else {
                f64::INFINITY
            },
            resume: a.resume,
        })
    });
    if let Some(dir) = a.out.as_deref() {
        let ck = checkpoint_path(dir);
        if !a.resume && ck.exists() {
            eprintln!(
                "note: {} exists (a run that did not finish); starting over: add --resume to go on from it",
                ck.display()
            );
        }
    }
    let dump_dir = if a.dumps { a.out.clone() } else { None };
    if let (Some(dir), false) = (&dump_dir, a.resume) {
        spread::dumps::clear(dir).map_err(CliError::input)?;
    }
    if let (Some(dir), false) = (&a.out, a.resume) {
        spread::data_files::clear(dir).map_err(CliError::input)?;
    }
    let opts = spread::RunOptions {
        vtk_dir: a.out.clone(),
        render_dir: a.render_frames.clone(),
        render_count: a.render_count,
        checkpoint,
        dump_dir,
        data_dir: a.out.clone(),
    };
    let outcome = spread::run_with(&spec, &opts, &mut on_progress);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let (result, frames) =
        outcome.map_err(|e| CliError::input(format!("spread {}: {e}", spec.name)))?;
    let mut written = Vec::new();
    if let Some(dir) = &a.out {
        written = spread::report::write_all(dir, &result, &frames).map_err(CliError::input)?;
        let ck = checkpoint_path(dir);
        if ck.exists() {
            std::fs::remove_file(&ck).map_err(|e| CliError::io(ck.display(), e))?;
        }
    }
    let mut summary = spread::report::summary(&result);
    if let Some(off) = &off_summary {
        summary["effect_vs_off"] = spread::report::effect_vs_off(&summary, off);
        if let Some(dir) = &a.out {
            let p = dir.join("summary.json");
            let text = serde_json::to_string_pretty(&summary)
                .map_err(|e| CliError::input(e.to_string()))?;
            std::fs::write(&p, text + "\n").map_err(|e| CliError::io(p.display(), e))?;
        }
    }
    if a.json {
        let text =
            serde_json::to_string_pretty(&summary).map_err(|e| CliError::input(e.to_string()))?;
        println!("{text}");
    } else {
        print_table(&result, &summary);
        for w in &written {
            println!("wrote {w}");
        }
    }
    Ok(0)
}

fn print_table(r: &spread::SpreadResult, s: &serde_json::Value) {
    let f = |k: &str| {
        s.get(k)
            .and_then(|v| v.as_f64())
            .map_or("n/a".to_string(), |v| format!("{v:.3}"))
    };
    println!(
        "spread {} ({}, electrostatics {}), {} particles, {:.1} s wall",
        r.spec.name,
        r.spec.scale.name(),
        s["electrostatics"].as_str().unwrap_or("off"),
        r.n_particles,
        r.wall_time_s
    );
    println!("{:<34} {:>12}", "measurement", "value");
    for (label, key) in [
        ("packing density [%]", "packing_density_pct"),
        (
            "packing density sd over sub-windows [%]",
            "packing_density_sd_pct",
        ),
        ("Sa [um]", "sa_um"),
        ("pore area fraction [-]", "pore_area_fraction"),
        ("pore count [-]", "pore_count"),
        ("mass flow per bin mean [ug]", "mass_flow_mean_ug"),
        ("mass flow per bin sd [ug]", "mass_flow_sd_ug"),
        ("contact force mean RoI-f [uN]", "contact_force_mean_uN"),
        ("F_c-90 RoI-f [uN]", "fc90_uN"),
        ("r(F_c-90, mass flow) [-]", "fc90_mass_flow_correlation"),
        ("avalanche angle [deg]", "avalanche_angle_deg"),
        ("agglomerates [-]", "agglomerates"),
    ] {
        println!("{label:<40} {:>10}", f(key));
    }
    let rf = &r.regimes.fractions;
    println!(
        "{:<40} {:>10}",
        "regimes align/rotation/deposition",
        format!(
            "{:.2}/{:.2}/{:.2}",
            rf.alignment, rf.rotation, rf.deposition
        )
    );
    if let Some(e) = &r.electrostatics {
        println!(
            "{:<40} {:>10.3e} (sd {:.3e}, p10 {:.3e}, p90 {:.3e})",
            "q/m at the end [C/kg] mean",
            e.q_per_m.mean,
            e.q_per_m.sd,
            e.q_per_m.p10,
            e.q_per_m.p90
        );
        println!(
            "{:<40} {:>10.3}",
            "charge lost to ground [pC]",
            e.to_ground_c * 1e12
        );
        println!(
            "{:<40} {:>10.3e} (p90 {:.3e})",
            "pile F_es/F_DMT median", e.pile_force_ratio.ratio.p50, e.pile_force_ratio.ratio.p90
        );
    }
    if let Some(eff) = s.get("effect_vs_off").and_then(|v| v.as_object()) {
        println!("effect of electrostatics (off -> on):");
        for (k, v) in eff {
            if let (Some(a), Some(b)) = (v["off"].as_f64(), v["on"].as_f64()) {
                println!("  {k:<38} {a:>10.3} -> {b:>10.3}");
            }
        }
    }
    let mb = &r.mass_balance;
    println!(
        "mass balance: inserted {} = bed {} + pile {} + lost {}",
        mb.inserted, mb.bed, mb.pile, mb.lost
    );
    let under = spread::window_under_pile_fraction(r.window_x_m, r.initial_pile_x_m);
    if under > 0.0 {
        println!(
            "note: {:.0} % of the packing window ({:.2}-{:.2} mm) lies over the pile as inserted ({:.2}-{:.2} mm): there the blade skims the settled pile's foot instead of laying powder on the bare plate ([measure] window_start_frac moves the window)",
            100.0 * under,
            r.window_x_m[0] * 1e3,
            r.window_x_m[1] * 1e3,
            r.initial_pile_x_m[0] * 1e3,
            r.initial_pile_x_m[1] * 1e3
        );
    }
    for m in &r.softening {
        println!("note: {m}");
    }
    let _ = config::PRESETS;
}
