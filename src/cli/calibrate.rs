//! `tribospread calibrate`: fit a powder's contact parameters to its Hall flow and avalanche
//! angles, through DEM runs of the bench tests, an emulator and a χ² fit (src/calibrate/).

use std::path::PathBuf;

use serde_json::{json, Value};
use tribospread::calibrate::drum::DrumOptions;
use tribospread::calibrate::fit::{self, ParamRange, Target};
use tribospread::calibrate::hall::{HallOptions, BEVERLOO_K, HALL_ORIFICE_M, THROAT_RATIO};
use tribospread::calibrate::output::{self, PowderSource};
use tribospread::calibrate::{carrier_model, runs, BenchSimulator, Param};
use tribospread::closure::emulator::Kernel;
use tribospread::closure::measured::Kind;
use tribospread::closure::{
    Executor, MeasuredSet, ModelConfig, Observable, PowderModel, RayonExecutor, RunRequest,
};
use tribospread::spread::SpreadSpec;
use tribospread::sweep::store::write_atomic;

use super::{CliError, CliResult};

/// Fit sliding friction, rolling friction and surface energy to the Hall flow and avalanche angles.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  \
tribospread calibrate --powder ga --out cal-ga\n  \
tribospread calibrate --powder prep --params sliding_friction,rolling_friction --runs 16 --seeds 2 --out cal-prep\n  \
tribospread calibrate --powder ga --drum-angle 38:2 --heap-angle 36:2 --out cal-ga   # drum and Hall heap angles measured\n  \
tribospread calibrate --powder my_scenario.toml --measured my_bench.toml --range surface_energy=0:0.02 --out cal-mine\n  \
mpirun -np 4 tribospread calibrate --powder ga --out cal-ga                          # built with --features mpi\n\n\
Every design point (--runs of them, a maximin Latin hypercube over the --params ranges) runs \
--seeds seeds of the Hall flowmeter at a reduced orifice (the discharge rate scaled to the \
standard's 2.54 mm orifice by Beverloo's law) and, when a drum angle is measured, the rotating \
drum. A Gaussian-process emulator of each measured quantity gives chi2 over the parameters; the \
fit reports each parameter's best value, its 68 % profile interval, and whether the data \
constrain it at all. Runs are stored under --out (runs/) as they finish: the same command \
resumes. --out receives calibration.json (units in the keys), calibration.md, powder.toml \
(a scenario file for `tribospread spread --scenario`) and powder_model.toml (for \
`tribospread loop --powder`). The paper measured the Hall flow (3.32 g/s GA, 3.81 g/s PREP) \
but gives its Hall-heap and drum angles only as pictures: give them with --heap-angle and \
--drum-angle, or in a --measured file (observable avalanche_angle, definition hall_pile or \
rotating_drum).")]
pub struct Args {
    /// Powder: a preset of data/spread/ (ga, prep, p-size, p-shape, p-friction, p-cohesion) or a
    /// scenario TOML file (the format of `spread --scenario`), whose [powder] table is used.
    #[arg(long, default_value = "ga")]
    pub powder: String,
    /// Measured values (TOML, the format of data/measured/paper.toml); default the paper's.
    #[arg(long)]
    pub measured: Option<PathBuf>,
    /// Name of the powder in the measured file (default: the preset's name).
    #[arg(long)]
    pub measured_powder: Option<String>,
    /// Measured Hall flow VALUE:SD in g/s (replaces the measured file's).
    #[arg(long)]
    pub hall_flow: Option<String>,
    /// Measured angle of the Hall flowmeter's heap VALUE:SD in degrees.
    #[arg(long)]
    pub heap_angle: Option<String>,
    /// Measured dynamic angle of the rotating drum VALUE:SD in degrees (switches the drum on).
    #[arg(long)]
    pub drum_angle: Option<String>,
    /// Parameters to fit, comma-separated: sliding_friction, rolling_friction, surface_energy.
    #[arg(long, value_delimiter = ',')]
    pub params: Option<Vec<String>>,
    /// Design range PARAM=LO:HI (SI), comma-separated; replaces the default range.
    #[arg(long, value_delimiter = ',')]
    pub range: Option<Vec<String>>,
    /// Design points.
    #[arg(long, default_value_t = 12)]
    pub runs: usize,
    /// Seeds per design point.
    #[arg(long, default_value_t = 2)]
    pub seeds: usize,
    /// Base seed (of the design and of the runs).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder (run files, results, powder files); the same folder resumes.
    #[arg(long, default_value = "calibrate-out")]
    pub out: PathBuf,
    /// Reduced Hall orifice, m (at least 4 d50 of the drawn sizes).
    #[arg(long, default_value_t = 0.8e-3)]
    pub orifice: f64,
    /// Bodies in the Hall funnel.
    #[arg(long, default_value_t = 3000)]
    pub bodies: usize,
    /// Shape: spheres, or preset (the powder's multi-sphere shape distribution).
    #[arg(long, default_value = "spheres")]
    pub shape: String,
    /// Softened Young's modulus of the runs, Pa.
    #[arg(long, default_value_t = 5e6)]
    pub e_sim: f64,
    /// Smallest diameter drawn, m.
    #[arg(long, default_value_t = 30e-6)]
    pub min_diameter: f64,
    /// Cohesion scaling of the softened contacts: washino or off.
    #[arg(long, default_value = "washino")]
    pub cohesion_scaling: String,
    /// Smallest fraction of the fill that must pass the orifice for a Hall flow to count.
    #[arg(long, default_value_t = 0.5)]
    pub min_passed: f64,
    /// Drum diameter, m.
    #[arg(long, default_value_t = 1.2e-3)]
    pub drum_diameter: f64,
    /// Drum depth (periodic along the axis), m.
    #[arg(long, default_value_t = 0.3e-3)]
    pub drum_depth: f64,
    /// Drum fill, fraction of the cross-section.
    #[arg(long, default_value_t = 0.3)]
    pub fill: f64,
    /// Drum rotation, rpm.
    #[arg(long, default_value_t = 10.0)]
    pub rpm: f64,
    /// Drum revolutions after settling.
    #[arg(long, default_value_t = 0.5)]
    pub revolutions: f64,
    /// Drum revolutions before the first sample.
    #[arg(long, default_value_t = 0.25)]
    pub warm_up: f64,
    /// Interval between drum surface samples, s.
    #[arg(long, default_value_t = 0.01)]
    pub sample: f64,
    /// Kernel of the emulators: matern52 or squared_exponential.
    #[arg(long, default_value = "matern52")]
    pub emulator_kernel: String,
    /// Print the result as JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
}

fn positive(name: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::input(format!(
            "{name}: must be a positive number, got {v}"
        )))
    }
}

/// `VALUE:SD` with SD > 0.
fn value_sd(name: &str, s: &str) -> Result<(f64, f64), CliError> {
    let bad = || CliError::input(format!("{name}: \"{s}\" is not VALUE:SD with SD > 0"));
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let v: f64 = a.trim().parse().map_err(|_| bad())?;
    let sd: f64 = b.trim().parse().map_err(|_| bad())?;
    if !(v.is_finite() && sd.is_finite() && sd > 0.0) {
        return Err(bad());
    }
    Ok((v, sd))
}

fn params(args: &Args) -> Result<Vec<ParamRange>, CliError> {
    let list: Vec<Param> = match &args.params {
        None => Param::ALL.to_vec(),
        Some(names) => {
            let mut v = Vec::new();
            for n in names {
                let p = Param::from_key(n.trim()).ok_or_else(|| {
                    CliError::input(format!(
                        "--params: unknown parameter \"{n}\" (sliding_friction, rolling_friction, surface_energy)"
                    ))
                })?;
                if v.contains(&p) {
                    return Err(CliError::input(format!("--params: \"{n}\" given twice")));
                }
                v.push(p);
            }
            v
        }
    };
    if list.is_empty() {
        return Err(CliError::input("--params: no parameter"));
    }
    let mut out: Vec<ParamRange> = list
        .iter()
        .map(|&p| {
            let (lo, hi, src) = p.default_range();
            ParamRange {
                param: p,
                lo,
                hi,
                source: src.into(),
            }
        })
        .collect();
    for r in args.range.iter().flatten() {
        let bad = || CliError::input(format!("--range: \"{r}\" is not PARAM=LO:HI with LO < HI"));
        let (k, v) = r.split_once('=').ok_or_else(bad)?;
        let p = Param::from_key(k.trim())
            .ok_or_else(|| CliError::input(format!("--range: unknown parameter \"{k}\"")))?;
        let (lo, hi) = v.split_once(':').ok_or_else(bad)?;
        let lo: f64 = lo.trim().parse().map_err(|_| bad())?;
        let hi: f64 = hi.trim().parse().map_err(|_| bad())?;
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo < hi) {
            return Err(bad());
        }
        let slot = out.iter_mut().find(|x| x.param == p).ok_or_else(|| {
            CliError::input(format!("--range: {k} is not among the fitted --params"))
        })?;
        slot.lo = lo;
        slot.hi = hi;
        slot.source = "given with --range".into();
    }
    Ok(out)
}

pub fn run(args: Args) -> CliResult {
    #[cfg(feature = "mpi")]
    {
        if let Some(ctx) = tribospread::sweep::mpi::MpiContext::init() {
            if ctx.size() > 1 {
                let root = ctx.rank() == 0;
                let ranks = ctx.size() as usize;
                return run_with(&args, &ctx, root, ranks);
            }
        }
    }
    run_with(&args, &RayonExecutor, true, 1)
}

/// `ranks`: the MPI ranks sharing each batch of runs (1 without MPI).
fn run_with(args: &Args, exec: &dyn Executor, root: bool, ranks: usize) -> CliResult {
    // ---- input -------------------------------------------------------------------------
    if args.runs < 3 || args.runs > 10_000 {
        return Err(CliError::input("--runs: must be between 3 and 10000"));
    }
    if args.seeds == 0 || args.seeds > 1000 {
        return Err(CliError::input("--seeds: must be between 1 and 1000"));
    }
    if args.bodies < 10 {
        return Err(CliError::input("--bodies: must be at least 10"));
    }
    for (n, v) in [
        ("--orifice", args.orifice),
        ("--e-sim", args.e_sim),
        ("--min-diameter", args.min_diameter),
        ("--drum-diameter", args.drum_diameter),
        ("--drum-depth", args.drum_depth),
        ("--rpm", args.rpm),
        ("--revolutions", args.revolutions),
        ("--warm-up", args.warm_up),
        ("--sample", args.sample),
    ] {
        positive(n, v)?;
    }
    if !(args.fill > 0.0 && args.fill < 0.6) {
        return Err(CliError::input(
            "--fill: must be a fraction above 0 and below 0.6",
        ));
    }
    if args.warm_up >= args.revolutions {
        return Err(CliError::input(
            "--warm-up: must be shorter than --revolutions",
        ));
    }
    if !(0.0..=1.0).contains(&args.min_passed) {
        return Err(CliError::input(
            "--min-passed: must be a fraction in [0, 1]",
        ));
    }
    if args.shape != "spheres" && args.shape != "preset" {
        return Err(CliError::input(format!(
            "--shape: unknown shape \"{}\" (spheres, preset)",
            args.shape
        )));
    }
    let scaling = dem::contact::dmt::CohesionScaling::parse(&args.cohesion_scaling)
        .map_err(|e| CliError::input(format!("--cohesion-scaling: {e}")))?;
    let kernel = Kernel::from_key(&args.emulator_kernel).ok_or_else(|| {
        CliError::input(format!(
            "--emulator-kernel: unknown kernel \"{}\" (matern52, squared_exponential)",
            args.emulator_kernel
        ))
    })?;
    let ranges = params(args)?;
    let (spec, source, label) = if tribospread::spread::config::PRESETS
        .iter()
        .any(|(n, _)| *n == args.powder)
    {
        let s = SpreadSpec::preset(&args.powder).map_err(|e| CliError::input(e.to_string()))?;
        (
            s,
            PowderSource::Preset(args.powder.clone()),
            args.powder.clone(),
        )
    } else {
        let path = PathBuf::from(&args.powder);
        if !path.is_file() {
            return Err(CliError::input(format!(
                "--powder: \"{}\" is neither a preset (ga, prep, p-size, p-shape, p-friction, p-cohesion) nor a file",
                args.powder
            )));
        }
        let text = std::fs::read_to_string(&path)
            .map_err(|e| CliError::input(format!("{}: cannot read: {e}", path.display())))?;
        let s = SpreadSpec::from_file(&path).map_err(|e| CliError::input(e.to_string()))?;
        let label = s.preset.clone().unwrap_or_else(|| {
            path.file_stem()
                .map(|x| x.to_string_lossy().into_owned())
                .unwrap_or_default()
        });
        (s, PowderSource::File(path, text), label)
    };
    if spec.powder.particles.is_some() {
        return Err(CliError::input(format!(
            "--powder {}: key 'powder.particles': the bench tests draw their own bodies; give a size distribution instead",
            args.powder
        )));
    }
    let measured_name = args
        .measured_powder
        .clone()
        .unwrap_or_else(|| label.clone());
    let measured = match &args.measured {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::input(format!("{}: cannot read: {e}", p.display())))?;
            MeasuredSet::parse(&text, &p.display().to_string()).map_err(CliError::input)?
        }
        None => MeasuredSet::paper(),
    };
    let measured_src = args
        .measured
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "data/measured/paper.toml (built in)".into());
    let mut targets: Vec<Target> = measured
        .select(&measured_name, &[Kind::Experiment])
        .into_iter()
        .filter(|v| {
            matches!(
                v.observable,
                Observable::HallFlow | Observable::HallHeapAngle | Observable::DrumAngle
            )
        })
        .map(|v| Target {
            observable: v.observable,
            value: v.value,
            sd: v.uncertainty,
            source: format!("{measured_src}: {}", v.source),
        })
        .collect();
    for (opt, val, o, factor) in [
        ("--hall-flow", &args.hall_flow, Observable::HallFlow, 1e-3),
        (
            "--heap-angle",
            &args.heap_angle,
            Observable::HallHeapAngle,
            std::f64::consts::PI / 180.0,
        ),
        (
            "--drum-angle",
            &args.drum_angle,
            Observable::DrumAngle,
            std::f64::consts::PI / 180.0,
        ),
    ] {
        if let Some(s) = val {
            let (v, sd) = value_sd(opt, s)?;
            targets.retain(|t| t.observable != o);
            targets.push(Target {
                observable: o,
                value: v * factor,
                sd: sd * factor,
                source: format!("given with {opt}"),
            });
        }
    }
    targets.sort_by_key(|t| t.observable);
    if targets.is_empty() {
        return Err(CliError::input(format!(
            "{measured_src}: no Hall flow or avalanche angle measured for powder \"{measured_name}\" (give --hall-flow, --heap-angle or --drum-angle, or --measured-powder)"
        )));
    }
    let use_drum = targets
        .iter()
        .any(|t| t.observable == Observable::DrumAngle);
    if args.out.exists() && !args.out.is_dir() {
        return Err(CliError::input(format!(
            "--out: {} is not a folder",
            args.out.display()
        )));
    }

    // ---- set-ups and design --------------------------------------------------------------
    let hall = HallOptions {
        orifice_m: args.orifice,
        bodies: args.bodies,
        shape: args.shape.clone(),
        e_sim_pa: args.e_sim,
        min_diameter_m: args.min_diameter,
        cohesion_scaling: scaling,
    };
    let drum = use_drum.then(|| DrumOptions {
        diameter_m: args.drum_diameter,
        depth_m: args.drum_depth,
        fill: args.fill,
        rpm: args.rpm,
        revolutions: args.revolutions,
        warm_up: args.warm_up,
        shape: args.shape.clone(),
        e_sim_pa: args.e_sim,
        min_diameter_m: args.min_diameter,
        sample_s: args.sample,
    });
    let sim = BenchSimulator {
        powder: spec.powder.clone(),
        hall: hall.clone(),
        drum: drum.clone(),
        min_passed_fraction: args.min_passed,
    };
    let manifest = json!({
        "format": "tribospread calibration runs 1",
        "powder": spec.powder,
        "hall": hall,
        "drum": drum,
        "min_passed_fraction": args.min_passed,
    });
    let manifest_path = args.out.join("setup.json");
    if root {
        std::fs::create_dir_all(&args.out).map_err(|e| {
            CliError::input(format!("{}: cannot create folder: {e}", args.out.display()))
        })?;
        if let Ok(text) = std::fs::read_to_string(&manifest_path) {
            let old: Value = serde_json::from_str(&text).unwrap_or(Value::Null);
            if old != manifest {
                return Err(CliError::input(format!(
                    "{}: the runs in this folder are of another powder or set-up (use another --out)",
                    manifest_path.display()
                )));
            }
        }
        let text = serde_json::to_string_pretty(&manifest).map_err(|e| e.to_string())?;
        write_atomic(&manifest_path, text.as_bytes())?;
    }
    let d = ranges.len();
    let x = fit::design(args.runs, d, args.seed);
    let mut requests = Vec::new();
    for xi in &x {
        let mut p = spec.powder.clone();
        for (r, &u) in ranges.iter().zip(xi) {
            r.param.set(&mut p, r.value(u));
        }
        let model = carrier_model(&label, &p);
        for k in 0..args.seeds as u64 {
            requests.push(RunRequest {
                config: ModelConfig::declared(model.clone()),
                seed: args.seed.wrapping_add(k),
            });
        }
    }
    let quiet = args.json || !root;
    let mut progress = |done: usize, total: usize| {
        if !quiet {
            eprintln!("calibrate: {done}/{total} runs");
        }
    };
    // two runs per thread of every rank: a killed calibration loses at most one batch
    let batch = ranks * rayon::current_num_threads().max(1) * 2;
    let outcome = runs::run_all(
        &requests,
        &sim,
        exec,
        Some(&args.out),
        root,
        batch,
        &mut progress,
    )?;
    if !root {
        return Ok(0);
    }
    let failed: Vec<(usize, String)> = outcome
        .results
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.as_ref().err().map(|e| (i, e.clone())))
        .collect();

    // ---- emulators and fit -----------------------------------------------------------------
    let observables: Vec<Observable> = targets.iter().map(|t| t.observable).collect();
    let emulators = fit::train(
        &x,
        args.seeds,
        &outcome.results,
        &observables,
        kernel,
        args.seed,
    );
    let result = fit::fit(&ranges, &targets, &emulators).map_err(|e| {
        let why = failed
            .first()
            .map(|(i, m)| format!("; run {i} failed: {m}"))
            .unwrap_or_default();
        CliError::input(format!("calibrate: cannot fit: {e}{why}"))
    })?;
    let current: Vec<f64> = ranges.iter().map(|r| r.param.get(&spec.powder)).collect();

    // ---- output ----------------------------------------------------------------------------
    let assumptions = vec![
        format!("Hall flowmeter at a reduced orifice of {} m (the standard's is {HALL_ORIFICE_M} m), throat {:.4} orifices long, 60 deg cone, {} bodies, stainless steel walls (particle-steel friction of the powder)", args.orifice, THROAT_RATIO, args.bodies),
        format!("discharge rate scaled to the standard orifice by Beverloo's law, exponent 5/2, k = {BEVERLOO_K} (the literature has 1.3-2.9), d50 the number median of the drawn sizes"),
        format!("a Hall run counts only if at least {} of the fill passed (else the funnel arched)", args.min_passed),
        format!("softened Young's modulus {} Pa with cohesion scaling {}", args.e_sim, scaling.name()),
        format!("sizes drawn from the powder's distribution truncated below {} m; shape {}", args.min_diameter, args.shape),
        match &drum {
            Some(dr) => format!("rotating drum {} m across, {} m deep (periodic along the axis), optical glass, fill {}, {} rpm, {} revolutions after {} of warm-up: the paper does not give its scaled drum's size", dr.diameter_m, dr.depth_m, dr.fill, dr.rpm, dr.revolutions, dr.warm_up),
            None => "no rotating drum: no drum angle measured".into(),
        },
        "the simulated bench tests are compared with the measured values at their own (reduced) scale, as the paper assumed the scale effect negligible (its Appendix A)".into(),
        "chi2 uses the emulator's predictive variance of the mean response plus the measured variance; intervals: profile chi2 within 1 of its minimum".into(),
    ];
    let fit_json: Vec<Value> = result
        .params
        .iter()
        .zip(&ranges)
        .zip(&current)
        .enumerate()
        .map(|(i, ((f, r), &c))| {
            let k = f.param.unit_key();
            json!({
                "parameter": f.param.key(),
                format!("best_{k}"): f.best,
                format!("interval_68_{k}"): [f.lo, f.hi],
                format!("range_{k}"): [r.lo, r.hi],
                "range_source": r.source,
                "identified": f.identified,
                format!("input_{k}"): c,
                format!("written_{k}"): output::written_value(&result, i, c),
            })
        })
        .collect();
    let res_json: Vec<Value> = result
        .residuals
        .iter()
        .map(|r| {
            let u = tribospread::sweep::store::unit_suffix(r.observable.display_unit());
            let k = r.observable.key();
            let src = targets
                .iter()
                .find(|t| t.observable == r.observable)
                .map(|t| t.source.clone())
                .unwrap_or_default();
            json!({
                "observable": k,
                format!("measured_{u}"): r.measured,
                format!("measured_sd_{u}"): r.measured_sd,
                format!("emulated_{u}"): r.predicted,
                format!("emulated_sd_{u}"): r.predicted_sd,
                "z": r.z,
                "source": src,
            })
        })
        .collect();
    let emu_json: Vec<Value> = emulators
        .iter()
        .map(|e| {
            let u = tribospread::sweep::store::unit_suffix(e.observable.display_unit());
            json!({
                "observable": e.observable.key(),
                "design_points_used": e.points_used,
                format!("seed_sd_{u}"): e.seed_sd,
                format!("noise_sd_{u}"): e.gp.as_ref().ok().map(|g| g.noise_sd()),
                "error": e.gp.as_ref().err(),
            })
        })
        .collect();
    let design_json: Vec<Value> = x
        .iter()
        .enumerate()
        .map(|(i, xi)| {
            let mut m = serde_json::Map::new();
            for (r, &u) in ranges.iter().zip(xi) {
                m.insert(r.param.unit_key(), json!(r.value(u)));
            }
            let runs: Vec<Value> = (0..args.seeds)
                .map(|k| match &outcome.results[i * args.seeds + k] {
                    Ok(o) => {
                        let mm: serde_json::Map<String, Value> =
                            o.0.iter()
                                .map(|(ob, v)| {
                                    (
                                        tribospread::sweep::store::display_key(*ob),
                                        json!(ob.to_display(*v)),
                                    )
                                })
                                .collect();
                        Value::Object(mm)
                    }
                    Err(e) => json!({ "error": e }),
                })
                .collect();
            m.insert("runs".into(), Value::Array(runs));
            Value::Object(m)
        })
        .collect();
    let doc = json!({
        "powder": args.powder,
        "measured_powder": measured_name,
        "design_points": args.runs,
        "seeds_per_point": args.seeds,
        "runs_reused": outcome.reused,
        "runs_computed": outcome.computed,
        "runs_failed": failed.len(),
        "parameters": fit_json,
        "measured": res_json,
        "chi2_min": result.chi2_min,
        "consistent": result.consistent,
        "max_abs_z_consistent": fit::MAX_Z,
        "grid_points_per_parameter": result.grid,
        "emulators": emu_json,
        "assumptions": assumptions,
        "design": design_json,
    });
    let header: Vec<String> = {
        let mut h = vec![format!(
            "Calibrated by `tribospread calibrate --powder {}` ({} design points x {} seeds; calibration.json beside this file).",
            args.powder, args.runs, args.seeds
        )];
        for f in &result.params {
            h.push(format!(
                "{}: best {:.4e} {}, 68 % interval {:.4e}-{:.4e}, identified: {}{}",
                f.param.key(),
                f.best,
                f.param.unit(),
                f.lo,
                f.hi,
                f.identified.key(),
                if f.identified == fit::Identified::No || !result.consistent {
                    " (the powder's own value is kept)"
                } else {
                    ""
                }
            ));
        }
        if !result.consistent {
            h.push(format!(
                "inconsistent fit: a measured value lies more than {} sd from the emulated one; the powder's own values are kept",
                fit::MAX_Z
            ));
        }
        h
    };
    let scen = output::scenario_toml(&source, &result, &current, &header)?;
    write_atomic(&args.out.join("powder.toml"), scen.as_bytes())?;
    let base_model: PowderModel = carrier_model(&label, &spec.powder);
    let model = output::model_toml(&base_model, &result, &current, &header)?;
    write_atomic(&args.out.join("powder_model.toml"), model.as_bytes())?;
    let text = serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?;
    write_atomic(&args.out.join("calibration.json"), text.as_bytes())?;
    let mut md = format!(
        "# Calibration of {} ({} design points x {} seeds)\n\n",
        args.powder, args.runs, args.seeds
    );
    md.push_str(&output::table(&result, &current));
    md.push_str("\nAssumptions:\n\n");
    for a in &assumptions {
        md.push_str(&format!("- {a}\n"));
    }
    if !failed.is_empty() {
        md.push_str(&format!(
            "\n{} run(s) failed; the first: run {}: {}\n",
            failed.len(),
            failed[0].0,
            failed[0].1
        ));
    }
    write_atomic(&args.out.join("calibration.md"), md.as_bytes())?;
    if args.json {
        println!("{text}");
    } else {
        print!("{md}");
        println!(
            "\nwritten: {}/powder.toml (spread --scenario), {}/powder_model.toml (loop --powder), calibration.json, calibration.md",
            args.out.display(),
            args.out.display()
        );
    }
    Ok(0)
}
