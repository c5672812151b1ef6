//! `tribospread loop`: the closed loop on spreading observables — residual of the declared
//! model against measured values, the missing effect, error before and after.

use std::io::Write;
use std::path::PathBuf;

use tribospread::closure::close::SyntheticTruth;
use tribospread::closure::emulated::{close_loop_emulated, EmulatorOptions};
use tribospread::closure::emulator::Kernel;
use tribospread::closure::measured::Kind;
use tribospread::closure::spread_sim::SpreadSimulator;
use tribospread::closure::synthetic::synthetic_measurements;
use tribospread::closure::{
    close_loop, report, Effect, EffectStrength, Executor, LoopOptions, MeasuredSet, ModelConfig,
    Observable, Observables, PowderModel, RayonExecutor, Simulator, Surrogate,
};

use indicatif::{ProgressBar, ProgressStyle};

use super::{CliError, CliResult};

/// Close the loop: find the effect the declared model lacks, add it, report error before/after.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  tribospread loop --powder ga\n  \
tribospread loop --powder prep --synthetic friction=0.4 --seeds 3\n  \
tribospread loop --powder ga --synthetic none --json\n  \
tribospread loop --powder ga --observables packing_density,sa\n  \
tribospread loop --simulator spread --powder prep --synthetic electrostatic_charge=1.5e-4 --search electrostatic_charge=0:2.4e-4\n  \
tribospread loop --simulator emulator --emulator-base spread --powder prep --emulator emu-prep\n  \
tribospread loop --measured my_bed.toml --powder my_powder.toml --out loop-out\n  \
tribospread loop --simulator spread --scenario my_setup.toml --measured my_bed.toml --powder my_powder.toml --seeds 1 --points 3 --refine 0 --out loop-out\n  \
tribospread loop --simulator emulator --emulator-base spread --scenario my_setup.toml --measured my_bed.toml --emulator emu-setup\n\n\
With `--scenario`, every DEM run simulates that spreading set-up (the scenario TOML of \
`tribospread spread --scenario`, docs/spreading.md); the declared powder fills every [powder] \
key the file does not write (size distribution, shape, density, friction, cohesion; a declared \
powder without cohesion runs without), and the candidates act on the set-up's laws (SJKR k_c \
where it uses powder.cohesion = \"sjkr\"). Measured observables the set-up cannot produce \
are listed as not simulated, with the reason. \
The default simulator is the closed-form surrogate (src/closure/surrogate.rs, seconds): a fast \
demo mode, tuned to the paper's experiment, not the basis of a verdict; `--simulator spread` \
runs the DEM spreading simulation (minutes per run); `--simulator emulator --emulator-base \
spread` searches on a Gaussian-process emulator trained on DEM runs and confirms the chosen \
effect with fresh DEM runs (the mode validated on DEM data in docs/closed-loop.md). Strengths are in SI: electrostatic_charge q/m in C/kg, \
capillary_bridges RH as a fraction, surface_energy gamma in J/m^2, friction the sliding \
coefficient, shape the elongated number fraction.")]
pub struct Args {
    /// Measured data (TOML, the format of data/measured/paper.toml; an observation's optional
    /// `definition` names which measurement it is, e.g. avalanche_angle heap_at_rest or
    /// moving_pile, mass_flow_mean per_bin or rate: docs/closed-loop.md); default: the paper's
    /// values (built in).
    #[arg(long)]
    pub measured: Option<PathBuf>,
    /// Declared powder: `ga`, `prep`, or a TOML file of a powder model.
    #[arg(long, default_value = "ga")]
    pub powder: String,
    /// Make synthetic measured data with a hidden effect, EFFECT=STRENGTH (SI), or `none` (control).
    #[arg(long)]
    pub synthetic: Option<String>,
    /// Simulator: `surrogate` (closed-form, seconds; a fast demo mode), `spread` (the DEM
    /// spreading run, minutes per run) or `emulator` (a Gaussian-process emulator of
    /// `--emulator-base`).
    #[arg(long, default_value = "surrogate")]
    pub simulator: String,
    /// Base simulator that trains the emulator (`--simulator emulator`): `spread` or `surrogate`.
    #[arg(long, default_value = "spread")]
    pub emulator_base: String,
    /// Spreading set-up (scenario TOML, docs/spreading.md) that every DEM run simulates, with
    /// `--simulator spread` or `--simulator emulator --emulator-base spread`; instead of the
    /// powder's preset.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Folder of the emulator's training runs (training.json) and fitted hyperparameters
    /// (emulator.json): written, and reused by a later loop with the same folder.
    #[arg(long)]
    pub emulator: Option<PathBuf>,
    /// Design strengths per candidate of the emulator's training.
    #[arg(long, default_value_t = 10)]
    pub emulator_points: usize,
    /// Base-simulator seeds per design strength.
    #[arg(long, default_value_t = 2)]
    pub emulator_seeds: usize,
    /// Kernel of the emulator: matern52 or squared_exponential.
    #[arg(long, default_value = "matern52")]
    pub emulator_kernel: String,
    /// Rounds of the sequential design (`--simulator emulator`): the confirming runs at the
    /// fitted point join the emulator's training, which is refitted, and the fit is confirmed
    /// again on fresh seeds, until two rounds agree within half a sigma (0: confirm once;
    /// each round costs `--seeds` base runs).
    #[arg(long, default_value_t = tribospread::closure::emulated::DEFAULT_REFINE_ROUNDS)]
    pub emulator_refine: usize,
    /// Scale of the `spread` simulator (quick, standard, full; default quick, or the
    /// `--scenario` file's own scale, which this flag replaces).
    #[arg(long)]
    pub scale: Option<String>,
    /// Seeds per configuration (also the seeds of a synthetic measurement).
    #[arg(long, default_value_t = 3)]
    pub seeds: usize,
    /// Base seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Coarse grid points per candidate (not used with `--simulator emulator`, which searches
    /// its emulator over `--emulator-points` training strengths).
    #[arg(long, default_value_t = 9)]
    pub points: usize,
    /// Refinement points per candidate around the current minimum, per round (not used with
    /// `--simulator emulator`).
    #[arg(long, default_value_t = 6)]
    pub refine: usize,
    /// Refinement rounds (not used with `--simulator emulator`).
    #[arg(long, default_value_t = 2)]
    pub refine_rounds: usize,
    /// AICc by which the chosen effect must beat the declared model.
    #[arg(long, default_value_t = 4.0)]
    pub threshold: f64,
    /// Candidates to try, comma-separated (default: all five).
    #[arg(long, value_delimiter = ',')]
    pub candidates: Option<Vec<String>>,
    /// Search domain of a candidate's strength, EFFECT=LO:HI (SI), comma-separated; replaces the
    /// default domain (e.g. electrostatic_charge=0:2.4e-4 keeps the DEM below the breakdown
    /// cap, where every seed runs).
    #[arg(long, value_delimiter = ',')]
    pub search: Option<Vec<String>>,
    /// Hold the model against these observables only, comma-separated (e.g.
    /// packing_density,sa; a definition other than the default by its report key, e.g.
    /// avalanche_angle_at_rest, mass_flow_rate_mean; default every measured one the simulator
    /// produces).
    #[arg(long, value_delimiter = ',')]
    pub observables: Option<Vec<String>>,
    /// Also hold the model against the paper's simulated values (kind = "simulation").
    #[arg(long)]
    pub include_simulated: bool,
    /// Print the report as JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
    /// Write report.md (with figures z.png and response.png), report.json (units in the keys)
    /// and loop-report.json (the report as printed by --json) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `ga`, `prep` or a powder-model TOML file.
pub fn resolve_powder(arg: &str) -> Result<PowderModel, CliError> {
    if let Some(p) = PowderModel::preset(arg) {
        return Ok(p);
    }
    let path = std::path::Path::new(arg);
    if !path.exists() {
        return Err(CliError::input(format!(
            "--powder: \"{arg}\" is neither a preset (ga, prep) nor an existing file"
        )));
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::input(format!("{arg}: cannot read: {e}")))?;
    let p: PowderModel = toml::from_str(&text).map_err(|e| {
        let line = e
            .span()
            .map(|s| {
                format!(
                    "line {}: ",
                    text[..s.start.min(text.len())]
                        .bytes()
                        .filter(|&b| b == b'\n')
                        .count()
                        + 1
                )
            })
            .unwrap_or_default();
        CliError::input(format!("{arg}: {line}{}", e.message()))
    })?;
    p.validate()
        .map_err(|e| CliError::input(format!("{arg}: {e}")))?;
    Ok(p)
}

/// Parses `EFFECT=STRENGTH` or `none`.
pub fn parse_synthetic(s: &str) -> Result<Option<EffectStrength>, CliError> {
    if s == "none" {
        return Ok(None);
    }
    let known = || {
        Effect::ALL
            .iter()
            .map(|e| e.key())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (name, value) = s.split_once('=').ok_or_else(|| {
        CliError::input(format!(
            "--synthetic: expected EFFECT=STRENGTH or none, got \"{s}\" (effects: {})",
            known()
        ))
    })?;
    let effect = Effect::from_key(name.trim()).ok_or_else(|| {
        CliError::input(format!(
            "--synthetic: unknown effect \"{name}\" (effects: {})",
            known()
        ))
    })?;
    let strength: f64 = value.trim().parse().map_err(|_| {
        CliError::input(format!(
            "--synthetic: strength \"{value}\" of {effect} is not a number"
        ))
    })?;
    if !strength.is_finite() {
        return Err(CliError::input(format!(
            "--synthetic: strength of {effect} must be finite"
        )));
    }
    Ok(Some(EffectStrength { effect, strength }))
}

/// The simulator named on the command line (the powder presets).
pub fn simulator(name: &str, scale: &str) -> Result<Box<dyn Simulator>, CliError> {
    let (sim, _) = simulator_on(name, Some(scale), None, &PowderModel::ga())?;
    Ok(sim)
}

/// The simulator named on the command line, on a `--scenario` set-up where given, and the
/// declared powder as it runs (the set-up writes what it fixes into it).
pub fn simulator_on(
    name: &str,
    scale: Option<&str>,
    scenario: Option<&std::path::Path>,
    powder: &PowderModel,
) -> Result<(Box<dyn Simulator>, PowderModel), CliError> {
    let scale = scale
        .map(|s| {
            tribospread::spread::Scale::parse(s)
                .map_err(|e| CliError::input(format!("--scale: {e}")))
        })
        .transpose()?;
    match name {
        "surrogate" => {
            if scenario.is_some() {
                return Err(CliError::input(
                    "--scenario: a spreading set-up needs the DEM simulator (--simulator spread, or --simulator emulator --emulator-base spread)",
                ));
            }
            Ok((Box::new(Surrogate::default()), powder.clone()))
        }
        "spread" => {
            let sim = match scenario {
                Some(path) => {
                    SpreadSimulator::from_scenario(path, powder, scale).map_err(CliError::input)?
                }
                None => SpreadSimulator::new(scale.unwrap_or(tribospread::spread::Scale::Quick)),
            };
            let declared = sim.declared_model(powder);
            Ok((Box::new(sim), declared))
        }
        other => Err(CliError::input(format!(
            "--simulator: unknown simulator \"{other}\" (surrogate, spread, emulator)"
        ))),
    }
}

/// A simulator that counts its runs on a progress bar (stderr).
struct Counted<'a> {
    inner: &'a dyn Simulator,
    bar: &'a ProgressBar,
}

impl Simulator for Counted<'_> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn observables(&self) -> Vec<Observable> {
        self.inner.observables()
    }
    fn observe(&self, config: &ModelConfig, seed: u64) -> Result<Observables, String> {
        let r = self.inner.observe(config, seed);
        if self.bar.position() + 1 >= self.bar.length().unwrap_or(0) {
            self.bar.inc_length(1);
        }
        self.bar.inc(1);
        r
    }
    fn unavailable_reason(&self, o: Observable) -> Option<String> {
        self.inner.unavailable_reason(o)
    }
}

/// Parses `EFFECT=LO:HI` search domains.
pub fn parse_search(list: &Option<Vec<String>>) -> Result<Vec<(Effect, (f64, f64))>, CliError> {
    let Some(items) = list else {
        return Ok(Vec::new());
    };
    items
        .iter()
        .map(|item| {
            let bad = |why: &str| {
                CliError::input(format!(
                    "--search: \"{item}\": {why} (expected EFFECT=LO:HI, e.g. electrostatic_charge=0:2.4e-4)"
                ))
            };
            let (name, range) = item.split_once('=').ok_or_else(|| bad("no '='"))?;
            let effect = Effect::from_key(name.trim()).ok_or_else(|| bad("unknown effect"))?;
            let (lo, hi) = range.split_once(':').ok_or_else(|| bad("no ':' between LO and HI"))?;
            let lo: f64 = lo.trim().parse().map_err(|_| bad("LO is not a number"))?;
            let hi: f64 = hi.trim().parse().map_err(|_| bad("HI is not a number"))?;
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(bad("LO and HI must be finite with LO < HI"));
            }
            Ok((effect, (lo, hi)))
        })
        .collect()
}

fn candidates(list: &Option<Vec<String>>) -> Result<Vec<Effect>, CliError> {
    match list {
        None => Ok(Effect::ALL.to_vec()),
        Some(names) => names
            .iter()
            .map(|n| {
                Effect::from_key(n.trim())
                    .ok_or_else(|| CliError::input(format!("--candidates: unknown effect \"{n}\"")))
            })
            .collect(),
    }
}

pub fn run(args: Args) -> CliResult {
    #[cfg(feature = "mpi")]
    {
        if let Some(ctx) = tribospread::sweep::mpi::MpiContext::init() {
            if ctx.size() > 1 {
                let root = ctx.rank() == 0;
                return run_with(&args, &ctx, root);
            }
        }
    }
    run_with(&args, &RayonExecutor, true)
}

fn run_with(args: &Args, exec: &dyn Executor, print: bool) -> CliResult {
    if args.seeds == 0 || args.seeds > 1000 {
        return Err(CliError::input("--seeds: must be between 1 and 1000"));
    }
    if args.points < 3 || args.points > 1000 {
        return Err(CliError::input("--points: must be between 3 and 1000"));
    }
    if !args.threshold.is_finite() || args.threshold < 0.0 {
        return Err(CliError::input("--threshold: must be a number >= 0"));
    }
    let powder = resolve_powder(&args.powder)?;
    let measured = match &args.measured {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::input(format!("{}: cannot read: {e}", p.display())))?;
            MeasuredSet::parse(&text, &p.display().to_string()).map_err(CliError::input)?
        }
        None => MeasuredSet::paper(),
    };
    let mut powder = powder;
    if let Some(m) = measured.morphology_of(&powder.name) {
        powder.measured_elongated_fraction = m.elongated_fraction;
        powder.measured_elongated_fraction_uncertainty = m.uncertainty;
    }
    let emulated = args.simulator == "emulator";
    let eo = if emulated {
        if !matches!(args.emulator_base.as_str(), "spread" | "surrogate") {
            return Err(CliError::input(format!(
                "--emulator-base: unknown base simulator \"{}\" (spread, surrogate)",
                args.emulator_base
            )));
        }
        if args.emulator_points < 3 || args.emulator_points > 1000 {
            return Err(CliError::input(
                "--emulator-points: must be between 3 and 1000",
            ));
        }
        if args.emulator_seeds == 0 || args.emulator_seeds > 1000 {
            return Err(CliError::input(
                "--emulator-seeds: must be between 1 and 1000",
            ));
        }
        if args.emulator_refine > tribospread::closure::emulated::MAX_REFINE_ROUNDS {
            return Err(CliError::input(format!(
                "--emulator-refine: must be between 0 and {}",
                tribospread::closure::emulated::MAX_REFINE_ROUNDS
            )));
        }
        let kernel = Kernel::from_key(&args.emulator_kernel).ok_or_else(|| {
            CliError::input(format!(
                "--emulator-kernel: unknown kernel \"{}\" (matern52, squared_exponential)",
                args.emulator_kernel
            ))
        })?;
        if let Some(d) = &args.emulator {
            if d.exists() && !d.is_dir() {
                return Err(CliError::input(format!(
                    "--emulator: {} is not a folder",
                    d.display()
                )));
            }
        }
        Some(EmulatorOptions {
            points: args.emulator_points,
            seeds_per_point: args.emulator_seeds,
            kernel,
            dir: args.emulator.clone(),
            write: print,
            refine_rounds: args.emulator_refine,
            ..EmulatorOptions::default()
        })
    } else {
        if args.emulator.is_some() {
            return Err(CliError::input(
                "--emulator: a folder of emulator runs needs --simulator emulator",
            ));
        }
        None
    };
    let (sim, powder) = simulator_on(
        if emulated {
            &args.emulator_base
        } else {
            &args.simulator
        },
        args.scale.as_deref(),
        args.scenario.as_deref(),
        &powder,
    )?;
    let declared = ModelConfig::declared(powder);
    let quiet = args.json || !print;
    let n_cand = candidates(&args.candidates)?.len();
    // the runs the loop plans (the refinement may add a few, the bar grows with them)
    // (declared, rerun and the synthetic measurement's runs: `seeds` each)
    let synthetic_runs = if args.synthetic.is_some() {
        args.seeds
    } else {
        0
    };
    let planned = synthetic_runs
        + match &eo {
            // the declared runs, the design and, at most, a confirmation per round
            Some(eo) => {
                args.seeds * (2 + eo.refine_rounds) + n_cand * eo.points * eo.seeds_per_point
            }
            None => args.seeds * (2 + n_cand * (args.points + args.refine * args.refine_rounds)),
        };
    let bar = if quiet || !sim.name().starts_with("spread") {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(planned as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} DEM runs  elapsed {elapsed}  eta {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    };
    let counted = Counted {
        inner: sim.as_ref(),
        bar: &bar,
    };
    let sim: &dyn Simulator = &counted;
    let opts = LoopOptions {
        seeds: args.seeds,
        seed: args.seed,
        points: args.points,
        refine: args.refine,
        refine_rounds: args.refine_rounds,
        threshold: args.threshold,
        candidates: candidates(&args.candidates)?,
        search: parse_search(&args.search)?,
    };
    let hidden = match &args.synthetic {
        Some(s) => Some(parse_synthetic(s)?),
        None => None,
    };
    let targets = match hidden {
        Some(h) => synthetic_measurements(
            sim,
            exec,
            &declared,
            h,
            Some(&measured),
            args.seeds,
            args.seed,
        )
        .map_err(CliError::input)?,
        None => {
            let kinds: &[Kind] = if args.include_simulated {
                &[Kind::Experiment, Kind::Simulation]
            } else {
                &[Kind::Experiment]
            };
            let t = measured.select(&declared.powder.name, kinds);
            if t.is_empty() {
                return Err(CliError::input(format!(
                    "no measured values for powder \"{}\" (powders in the data: {})",
                    declared.powder.name,
                    measured.powders().join(", ")
                )));
            }
            t
        }
    };
    let targets = match &args.observables {
        None => targets,
        Some(names) => {
            let wanted = names
                .iter()
                .map(|n| {
                    Observable::from_key(n.trim()).ok_or_else(|| {
                        CliError::input(format!(
                            "--observables: unknown observable \"{n}\" (observables: {})",
                            Observable::ALL
                                .iter()
                                .map(|o| o.key())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            let kept: Vec<_> = targets
                .into_iter()
                .filter(|t| wanted.contains(&t.observable))
                .collect();
            if kept.is_empty() {
                return Err(CliError::input(format!(
                    "--observables: none of {} is measured for powder \"{}\"",
                    names.join(","),
                    declared.powder.name
                )));
            }
            kept
        }
    };
    let angle = measured.max_avalanche_angle();
    let mut rep = match &eo {
        Some(eo) => {
            let progress = |line: &str| {
                if !quiet {
                    bar.suspend(|| eprintln!("{line}"));
                }
            };
            close_loop_emulated(
                sim,
                exec,
                &declared,
                &targets,
                angle.as_ref(),
                &opts,
                eo,
                &progress,
            )
            .map_err(CliError::input)?
            .0
        }
        None => close_loop(sim, exec, &declared, &targets, angle.as_ref(), &opts)
            .map_err(CliError::input)?,
    };
    bar.finish_and_clear();
    if let Some(h) = hidden {
        let named = rep.chosen == h.map(|h| h.effect);
        let within = match (h, rep.chosen) {
            (Some(h), Some(c)) if c == h.effect => rep
                .candidates
                .iter()
                .find(|r| r.effect == c)
                .map(|r| h.strength >= r.ci95.0 && h.strength <= r.ci95.1),
            _ => None,
        };
        rep.synthetic = Some(SyntheticTruth {
            hidden: h.map(|h| h.effect),
            strength: h.map(|h| h.strength),
            named_correctly: named,
            within_ci95: within,
        });
    }
    if !print {
        return Ok(0);
    }
    let md = report::markdown(&rep);
    let js = report::json(&rep);
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).map_err(|e| CliError::io(dir.display(), e))?;
        let write = |name: &str, text: &str| {
            std::fs::write(dir.join(name), text)
                .map_err(|e| CliError::io(dir.join(name).display(), e))
        };
        let figures = report::figures(&rep, dir).map_err(CliError::input)?;
        write("report.md", &report::markdown_with_figures(&rep, &figures))?;
        write("report.json", &report::json_with_units(&rep))?;
        write("loop-report.json", &js)?;
    }
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", if args.json { &js } else { &md })
        .map_err(|e| CliError::io("stdout", e))?;
    Ok(0)
}
