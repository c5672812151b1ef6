//! The closed loop searched on a Gaussian-process emulator of a base simulator (the DEM
//! spreading run, or the surrogate), and confirmed by fresh base runs.
//!
//! 1. The declared model runs on the base simulator (n seeds: the loop's seeds).
//! 2. Training: per candidate, a Latin-hypercube maximin design of K strengths over its search
//!    domain ([`super::emulator::latin_hypercube_maximin`]), r seeds per strength, every
//!    strength its own seeds; all runs of all candidates go to the [`Executor`] in one batch
//!    (threads or MPI ranks). The declared runs are the training point at the declared strength
//!    (where it lies in the domain).
//! 3. The seed scatter s_j of one run is pooled over the declared model and every design point
//!    (as in [`super::close`]); σ_j² = σ_meas,j² + s_j²/n.
//! 4. Per candidate and observable one [`Gp`] of the strength normalised to [0, 1] over the
//!    search domain, trained on the means of the design points, noise ≥ s_j².
//! 5. Strength fit on the emulator: the predictive variance v_j(s) of the mean response is added
//!    to the observable's variance, D(s) = Σ_j (m_j − μ_j(s))²/(σ_j² + v_j(s)) + ln(1 + v_j(s)/σ_j²)
//!    (−2 ln L of a Gaussian relative to the declared model's σ: the log term keeps the fit
//!    from preferring strengths where the emulator is unsure; D = χ² where v = 0). D is the
//!    candidate's χ² in the report; its profile gives the intervals.
//! 6. Admissibility, choice by the information criterion and the confirming rerun are those of
//!    the direct loop; the rerun runs the base simulator at the fitted strength on n fresh seeds,
//!    and the report compares emulator and base there, observable by observable.
//! 7. Sequential design (`refine_rounds` = R, default [`DEFAULT_REFINE_ROUNDS`]): the
//!    confirming runs are one more design point of their candidate, where the emulator was
//!    asked to be right; the candidate's GPs are refitted with it, every strength is fitted
//!    again and the best candidate is confirmed again on new fresh seeds
//!    ([`confirmation_seed`]). This stops when two successive rounds confirm the same effect
//!    within half a sigma of each other, when nothing is chosen, or after R rounds. The
//!    emulator proposes and the base runs judge: the report is that of the confirmed round
//!    whose base runs come closest to the data (lowest χ² on them; without a confirmed round,
//!    the first), with every round in [`EmulatorReport::refinement`] and the one reported in
//!    [`EmulatorReport::reported_round`]. A round's confirming runs are on seeds that round's
//!    emulator was not trained on.
//!
//! `--emulator DIR` keeps the training runs (`training.json`) and the fitted hyperparameters
//! (`emulator.json`); a later loop reuses every stored run of its plan and the hyperparameters
//! when the training data are the same to the last bit. Values carry their unit in their key
//! and their exact bit pattern.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{json, Map, Value};

use super::close::{
    candidate_domains, candidate_row, conclude, select_targets, CandidateRow, Concluding,
    LoopOptions, LoopReport, Scatter,
};
use super::effect::{AdmissibleRange, AngleBound, Effect};
use super::emulator::{latin_hypercube_maximin, FitOptions, Gp, Hyper, Kernel, TrainingData};
use super::fit::{chi2, fit_profile, Criterion};
use super::measured::MeasuredValue;
use super::model::{ModelConfig, PowderModel};
use super::observable::{Observable, Observables};
use super::rng::fnv1a64;
use super::simulator::{Executor, RunRequest, Simulator};
use crate::sweep::store::{display_key, unit_suffix, write_atomic};

/// Offset of the training seeds from the loop's base seed.
pub const TRAINING_SEED_OFFSET: u64 = 2_000_003;
/// Stride of the training seeds between candidates (in design-point units, times the seeds per
/// point): a candidate's design of at most this many points never reaches the next candidate's.
const TRAINING_CANDIDATE_STRIDE: u64 = 100_000;
/// Offset of the confirming rerun's seeds from the loop's base seed: above every training seed
/// (five candidates × 100 000 point slots × up to 1000 seeds per point after
/// [`TRAINING_SEED_OFFSET`]), so that no confirmation seed is a training seed.
pub const CONFIRMATION_SEED_OFFSET: u64 = 1_000_000_007;

/// Seed of the `k`-th of `r` training runs at design point `i` of the candidate with index
/// `ei` in [`Effect::ALL`].
///
/// The seeds of one loop lie in disjoint ranges after the base seed: declared model
/// [0, n), synthetic measurement [1 000 003, 1 000 003 + n)
/// ([`super::synthetic::MEASUREMENT_SEED_OFFSET`]), training from 2 000 003 below
/// [`CONFIRMATION_SEED_OFFSET`], confirmation [1 000 000 007, 1 000 000 007 + n), for n ≤ 1000
/// seeds, r ≤ 1000 seeds per point and fewer than 100 000 points per candidate.
pub fn training_seed(base: u64, ei: u64, i: u64, r: u64, k: u64) -> u64 {
    base.wrapping_add(TRAINING_SEED_OFFSET)
        .wrapping_add((ei * TRAINING_CANDIDATE_STRIDE + i) * r + k)
}

/// Rounds of the sequential design after the first confirmation, by default.
pub const DEFAULT_REFINE_ROUNDS: usize = 2;

/// The most rounds of the sequential design: the confirmation seeds of round k lie in
/// [1 000 000 007 + 1000 k, 1 000 000 007 + 1000 k + n) for n ≤ 1000 seeds.
pub const MAX_REFINE_ROUNDS: usize = 20;

/// Seed of the `k`-th confirming run of round `round` of the sequential design (round 0: the
/// first confirmation), above every training seed ([`CONFIRMATION_SEED_OFFSET`]).
pub fn confirmation_seed(base: u64, round: u64, k: u64) -> u64 {
    base.wrapping_add(CONFIRMATION_SEED_OFFSET)
        .wrapping_add(round * 1000 + k)
}

/// Latin hypercubes drawn per design (the most space-filling one is kept).
const DESIGN_TRIES: usize = 200;

/// Options of the emulator.
#[derive(Clone, Debug)]
pub struct EmulatorOptions {
    /// design strengths per candidate.
    pub points: usize,
    /// seeds per design strength.
    pub seeds_per_point: usize,
    pub kernel: Kernel,
    /// random starts of the hyperparameter fit (besides the fixed start).
    pub starts: usize,
    /// folder of the stored training runs and hyperparameters.
    pub dir: Option<PathBuf>,
    /// write the folder's files (false on every MPI rank but the first, which all read the
    /// same folder and compute the same emulator).
    pub write: bool,
    /// rounds of the sequential design after the first confirmation (step 7 of the module
    /// documentation; 0: confirm once).
    pub refine_rounds: usize,
}

impl Default for EmulatorOptions {
    fn default() -> Self {
        EmulatorOptions {
            points: 10,
            seeds_per_point: 2,
            kernel: Kernel::Matern52,
            starts: 8,
            dir: None,
            write: true,
            refine_rounds: DEFAULT_REFINE_ROUNDS,
        }
    }
}

/// One Gaussian process of the report (display units of the observable).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GpSummary {
    pub observable: Observable,
    pub unit: String,
    /// length scale in units of the search domain's width.
    pub length_scale_normalised: f64,
    pub signal_sd: f64,
    /// fitted noise sd of one run (≥ the seed scatter).
    pub noise_sd: f64,
    pub seed_scatter_sd: f64,
    pub log_marginal_likelihood: f64,
}

/// The emulator of one candidate.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EmulatorCandidate {
    pub effect: Effect,
    pub strength_unit: String,
    /// design strengths the base simulator ran (SI), the declared strength included.
    pub training_strengths: Vec<f64>,
    pub gps: Vec<GpSummary>,
}

/// Emulator against base at one observable of the confirmation point (display units).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CheckRow {
    pub observable: Observable,
    pub unit: String,
    pub emulator_mean: f64,
    /// predictive sd of the emulator's mean.
    pub emulator_sd: f64,
    /// mean of the fresh base runs.
    pub base_mean: f64,
    /// sd of that mean over its seeds (sd of one run / √n).
    pub base_sd_of_mean: f64,
    /// (base − emulator)/√(emulator sd² + base sd of mean²).
    pub z: f64,
}

/// The confirmation point: the chosen effect at its fitted strength.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EmulatorCheck {
    pub effect: Effect,
    pub strength: f64,
    pub strength_unit: String,
    pub seeds: Vec<u64>,
    pub observables: Vec<CheckRow>,
    /// χ² against the measured values on the emulator (with its variance) and on the base runs.
    pub chi2_emulator: f64,
    pub chi2_base: f64,
}

/// What the loop on the emulator reports besides the loop's own report.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EmulatorReport {
    pub base_simulator: String,
    pub kernel: Kernel,
    pub design: String,
    pub points_per_candidate: usize,
    pub seeds_per_point: usize,
    /// base runs of the plan: declared model, training design, confirmation.
    pub declared_runs: usize,
    pub training_runs: usize,
    pub confirmation_runs: usize,
    /// of the declared and training runs, those read from the emulator folder.
    pub runs_reused: usize,
    pub runs_computed: usize,
    /// whether the design's emulator (the first round) read its hyperparameters from the
    /// folder; the rounds of the sequential design refit theirs.
    pub hyperparameters_reused: bool,
    pub dir: Option<String>,
    pub candidates: Vec<EmulatorCandidate>,
    /// emulator against base at the fitted point of the chosen effect (none chosen: none);
    /// with refinement, that of the last round.
    pub check: Option<EmulatorCheck>,
    /// the rounds of the sequential design, one per confirmation (empty: nothing confirmed).
    #[serde(default)]
    pub refinement: Vec<RefineRound>,
    /// the round whose fit, confirmation and emulator the report gives (module documentation,
    /// step 7); none without a confirmation.
    #[serde(default)]
    pub reported_round: Option<usize>,
}

/// One round of the sequential design: the candidate confirmed, its strength fitted on that
/// round's emulator, and the emulator against the fresh base runs there.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RefineRound {
    pub round: usize,
    pub effect: Effect,
    pub strength: f64,
    pub strength_unit: String,
    /// 1σ of the fitted strength on that round's emulator.
    pub sigma: f64,
    pub ci95: (f64, f64),
    /// design points of the candidate's emulator in that round (earlier confirmations included).
    pub design_points: usize,
    pub chi2_emulator: f64,
    pub chi2_base: f64,
    /// whether the confirming runs lowered χ² beyond the seed scatter (the effect added).
    pub confirmed: bool,
}

/// A planned base run: the declared model (`effect` none) or a candidate at a strength.
#[derive(Clone, Debug, PartialEq)]
struct Planned {
    effect: Option<Effect>,
    strength: f64,
    seed: u64,
}

impl Planned {
    fn key(&self) -> (String, u64, u64) {
        (
            self.effect.map(|e| e.key()).unwrap_or("none").to_string(),
            self.strength.to_bits(),
            self.seed,
        )
    }

    fn config(&self, declared: &ModelConfig) -> ModelConfig {
        match self.effect {
            Some(e) => declared.with(e, self.strength),
            None => declared.clone(),
        }
    }
}

fn hex(v: f64) -> String {
    format!("{:016x}", v.to_bits())
}

/// Exact value from a hex bit pattern at `place`.
fn unhex(v: &Value, place: &str) -> Result<f64, String> {
    let s = v
        .as_str()
        .ok_or_else(|| format!("{place}: expected a hex bit pattern"))?;
    u64::from_str_radix(s, 16)
        .map(f64::from_bits)
        .map_err(|_| format!("{place}: \"{s}\" is not a hex bit pattern"))
}

fn field<'a>(o: &'a Value, key: &str, place: &str) -> Result<&'a Value, String> {
    o.get(key)
        .ok_or_else(|| format!("{place}: missing key \"{key}\""))
}

fn strength_key(e: Effect) -> String {
    format!("strength_{}", unit_suffix(e.strength_unit()))
}

/// The stored training runs: (effect key, strength bits, seed) → observables.
type Stored = BTreeMap<(String, u64, u64), Observables>;

const TRAINING_FORMAT: &str = "tribospread emulator training runs 1";
const EMULATOR_FORMAT: &str = "tribospread emulator hyperparameters 1";

/// Reads a stored file of the emulator folder, `None` when it is absent: its name for messages
/// and its JSON, whose `format` must be `format`.
fn read_stored(path: &Path, format: &str) -> Result<Option<(String, Value)>, String> {
    if !path.exists() {
        return Ok(None);
    }
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: cannot read: {e}"))?;
    let v: Value = serde_json::from_str(&text)
        .map_err(|e| format!("{name}: line {}: not JSON: {e}", e.line()))?;
    let fmt = field(&v, "format", &name)?;
    if fmt.as_str() != Some(format) {
        return Err(format!(
            "{name}: format is {fmt}, not \"{format}\" (not a file of tribospread's emulator)"
        ));
    }
    Ok(Some((name, v)))
}

/// Reads `dir/training.json` (absent: nothing stored). The base simulator and the declared
/// model must be those of this loop.
fn load_training(dir: &Path, base: &str, powder: &PowderModel) -> Result<Stored, String> {
    let mut out = Stored::new();
    let Some((name, v)) = read_stored(&dir.join("training.json"), TRAINING_FORMAT)? else {
        return Ok(out);
    };
    let b = field(&v, "base_simulator", &name)?.as_str().unwrap_or("");
    if b != base {
        return Err(format!(
            "{name}: the runs are of the base simulator \"{b}\", not \"{base}\" (use another --emulator folder)"
        ));
    }
    let stored_powder: PowderModel =
        serde_json::from_value(field(&v, "declared_model", &name)?.clone())
            .map_err(|e| format!("{name}: declared_model: {e}"))?;
    if &stored_powder != powder {
        return Err(format!(
            "{name}: the runs are of another declared model (powder \"{}\"; use another --emulator folder)",
            stored_powder.name
        ));
    }
    let runs = field(&v, "runs", &name)?
        .as_array()
        .ok_or_else(|| format!("{name}: runs: expected a list"))?;
    for (i, r) in runs.iter().enumerate() {
        let place = format!("{name}: runs[{i}]");
        let ek = field(r, "effect", &place)?
            .as_str()
            .ok_or_else(|| format!("{place}.effect: expected a string"))?;
        let strength = if ek == "none" {
            0.0
        } else {
            let e = Effect::from_key(ek)
                .ok_or_else(|| format!("{place}.effect: unknown effect \"{ek}\""))?;
            let _ = field(r, &strength_key(e), &place)?;
            unhex(
                field(r, "strength_bits", &place)?,
                &format!("{place}.strength_bits"),
            )?
        };
        let seed = field(r, "seed", &place)?
            .as_u64()
            .ok_or_else(|| format!("{place}.seed: expected an unsigned integer"))?;
        let bits = field(r, "si_bits", &place)?
            .as_object()
            .ok_or_else(|| format!("{place}.si_bits: expected an object"))?;
        let mut obs = Observables::new();
        for (k, hv) in bits {
            let o = Observable::from_key(k)
                .ok_or_else(|| format!("{place}.si_bits: unknown observable \"{k}\""))?;
            let x = unhex(hv, &format!("{place}.si_bits.{k}"))?;
            if !x.is_finite() {
                return Err(format!("{place}.si_bits.{k}: not a finite value"));
            }
            obs.set(o, x);
        }
        out.insert((ek.to_string(), strength.to_bits(), seed), obs);
    }
    Ok(out)
}

fn save_training(
    dir: &Path,
    base: &str,
    powder: &PowderModel,
    runs: &[(Planned, Observables)],
    extra: &Stored,
) -> Result<(), String> {
    let mut list = Vec::new();
    let rec = |effect: &str, strength: Option<(Effect, f64)>, seed: u64, o: &Observables| {
        let mut m = Map::new();
        m.insert("effect".into(), json!(effect));
        if let Some((e, s)) = strength {
            m.insert(strength_key(e), json!(s));
            m.insert("strength_bits".into(), json!(hex(s)));
        }
        m.insert("seed".into(), json!(seed));
        let disp: Map<String, Value> =
            o.0.iter()
                .map(|(k, v)| (display_key(*k), json!(k.to_display(*v))))
                .collect();
        m.insert("observables".into(), Value::Object(disp));
        let bits: Map<String, Value> =
            o.0.iter()
                .map(|(k, v)| (k.key().to_string(), json!(hex(*v))))
                .collect();
        m.insert("si_bits".into(), Value::Object(bits));
        Value::Object(m)
    };
    let mut seen = std::collections::BTreeSet::new();
    for (p, o) in runs {
        seen.insert(p.key());
        let ek = p.effect.map(|e| e.key()).unwrap_or("none");
        list.push(rec(ek, p.effect.map(|e| (e, p.strength)), p.seed, o));
    }
    for ((ek, sb, seed), o) in extra {
        if seen.contains(&(ek.clone(), *sb, *seed)) {
            continue;
        }
        let s = f64::from_bits(*sb);
        list.push(rec(ek, Effect::from_key(ek).map(|e| (e, s)), *seed, o));
    }
    let v = json!({
        "format": TRAINING_FORMAT,
        "base_simulator": base,
        "declared_model": powder,
        "runs": list,
    });
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("{}: cannot create folder: {e}", dir.display()))?;
    let text = serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?;
    write_atomic(&dir.join("training.json"), text.as_bytes())
}

/// Training data of one candidate: strengths (SI) and per observable the GP's data.
struct CandidateTraining {
    strengths: Vec<f64>,
    data: Vec<TrainingData>,
}

/// Fingerprint of every GP's training data and the kernel (exact bits).
fn fingerprint(kernel: Kernel, sets: &[(Effect, &[TrainingData])]) -> String {
    let mut bytes: Vec<u8> = kernel.key().as_bytes().to_vec();
    for (e, ds) in sets {
        bytes.extend(e.key().as_bytes());
        for d in ds.iter() {
            for x in &d.x {
                for v in x {
                    bytes.extend(v.to_bits().to_le_bytes());
                }
            }
            for v in d.y.iter().chain(&d.weights).chain([&d.noise_floor]) {
                bytes.extend(v.to_bits().to_le_bytes());
            }
        }
    }
    format!("{:016x}", fnv1a64(&bytes))
}

/// One candidate's emulator: effect, search domain, one GP per observable.
pub type CandidateGps = (Effect, (f64, f64), Vec<(Observable, Gp)>);

/// Stored hyperparameters: effect key → observable key → hyperparameters.
type StoredHyper = BTreeMap<(String, String), Hyper>;

/// Reads `dir/emulator.json` (absent: none). Returns the fingerprint and the hyperparameters.
fn load_hyper(dir: &Path) -> Result<Option<(String, String, StoredHyper)>, String> {
    let Some((name, v)) = read_stored(&dir.join("emulator.json"), EMULATOR_FORMAT)? else {
        return Ok(None);
    };
    let fp = field(&v, "training_fingerprint", &name)?
        .as_str()
        .ok_or_else(|| format!("{name}: training_fingerprint: expected a string"))?
        .to_string();
    let kernel = field(&v, "kernel", &name)?.as_str().unwrap_or("");
    if Kernel::from_key(kernel).is_none() {
        return Err(format!(
            "{name}: kernel: unknown kernel \"{kernel}\" (matern52, squared_exponential)"
        ));
    }
    let mut out = StoredHyper::new();
    let cands = field(&v, "candidates", &name)?
        .as_array()
        .ok_or_else(|| format!("{name}: candidates: expected a list"))?;
    for (i, c) in cands.iter().enumerate() {
        let place = format!("{name}: candidates[{i}]");
        let ek = field(c, "effect", &place)?.as_str().unwrap_or("");
        if Effect::from_key(ek).is_none() {
            return Err(format!("{place}.effect: unknown effect \"{ek}\""));
        }
        let gps = field(c, "gps", &place)?
            .as_array()
            .ok_or_else(|| format!("{place}.gps: expected a list"))?;
        for (j, g) in gps.iter().enumerate() {
            let place = format!("{place}.gps[{j}]");
            let ok = field(g, "observable", &place)?.as_str().unwrap_or("");
            if Observable::from_key(ok).is_none() {
                return Err(format!("{place}.observable: unknown observable \"{ok}\""));
            }
            let hb = field(g, "hyperparameter_bits", &place)?;
            let hp = format!("{place}.hyperparameter_bits");
            let ls = field(hb, "length_scales_normalised", &hp)?
                .as_array()
                .ok_or_else(|| format!("{hp}.length_scales_normalised: expected a list"))?
                .iter()
                .map(|x| unhex(x, &format!("{hp}.length_scales_normalised")))
                .collect::<Result<Vec<f64>, String>>()?;
            let h = Hyper {
                length_scales: ls,
                signal_var: unhex(field(hb, "signal_var_standardised", &hp)?, &hp)?,
                noise_var: unhex(field(hb, "noise_var_standardised", &hp)?, &hp)?,
            };
            let good = |x: f64| x.is_finite() && x > 0.0;
            if !(h.length_scales.iter().all(|&l| good(l))
                && good(h.signal_var)
                && good(h.noise_var))
            {
                return Err(format!("{hp}: hyperparameters must be finite and > 0"));
            }
            out.insert((ek.to_string(), ok.to_string()), h);
        }
    }
    Ok(Some((fp, kernel.to_string(), out)))
}

#[allow(clippy::too_many_arguments)]
fn save_hyper(
    dir: &Path,
    base: &str,
    kernel: Kernel,
    fp: &str,
    fit_seed: u64,
    gps: &[CandidateGps],
) -> Result<(), String> {
    let cands: Vec<Value> = gps
        .iter()
        .map(|(e, dom, list)| {
            let u = unit_suffix(e.strength_unit());
            let g: Vec<Value> = list
                .iter()
                .map(|(o, gp)| {
                    let su = unit_suffix(o.display_unit());
                    let mut m = Map::new();
                    m.insert("observable".into(), json!(o.key()));
                    m.insert(
                        "length_scales_normalised".into(),
                        json!(gp.hyper.length_scales),
                    );
                    // in strength units where the input is linear in the strength
                    if input_exponent(*e) == 1.0 {
                        m.insert(
                            format!("length_scales_{u}"),
                            json!(gp
                                .hyper
                                .length_scales
                                .iter()
                                .map(|l| l * (dom.1 - dom.0))
                                .collect::<Vec<f64>>()),
                        );
                    }
                    m.insert(format!("signal_sd_{su}"), json!(o.to_display(gp.signal_sd())));
                    m.insert(format!("noise_sd_{su}"), json!(o.to_display(gp.noise_sd())));
                    m.insert(
                        format!("seed_scatter_sd_{su}"),
                        json!(o.to_display(gp.data.noise_floor.sqrt())),
                    );
                    m.insert(format!("training_mean_{su}"), json!(o.to_display(gp.mean)));
                    m.insert(
                        "log_marginal_likelihood".into(),
                        json!(gp.log_marginal_likelihood),
                    );
                    m.insert(
                        "hyperparameter_bits".into(),
                        json!({
                            "length_scales_normalised": gp.hyper.length_scales.iter().map(|l| hex(*l)).collect::<Vec<_>>(),
                            "signal_var_standardised": hex(gp.hyper.signal_var),
                            "noise_var_standardised": hex(gp.hyper.noise_var),
                        }),
                    );
                    Value::Object(m)
                })
                .collect();
            let mut m = Map::new();
            m.insert("effect".into(), json!(e.key()));
            m.insert(format!("search_lo_{u}"), json!(dom.0));
            m.insert(format!("search_hi_{u}"), json!(dom.1));
            m.insert("input_exponent".into(), json!(input_exponent(*e)));
            m.insert("gps".into(), Value::Array(g));
            Value::Object(m)
        })
        .collect();
    let v = json!({
        "format": EMULATOR_FORMAT,
        "base_simulator": base,
        "kernel": kernel.key(),
        "fit_seed": fit_seed,
        "training_fingerprint": fp,
        "candidates": cands,
    });
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("{}: cannot create folder: {e}", dir.display()))?;
    let text = serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?;
    write_atomic(&dir.join("emulator.json"), text.as_bytes())
}

/// Exponent p of the emulator's input u ∈ [0, 1] over a search domain: strength
/// s = lo + (hi − lo) u^p. Charge acts through forces ∝ q² and a lumped surface energy changes
/// the bed most at its low end, so both are emulated in u = ((s − lo)/(hi − lo))^(1/2), which
/// spreads the design where the response is steep; the other strengths linearly.
pub fn input_exponent(e: Effect) -> f64 {
    match e {
        Effect::ElectrostaticCharge | Effect::SurfaceEnergy => 2.0,
        _ => 1.0,
    }
}

/// Normalised emulator input of a strength.
pub fn to_input(e: Effect, dom: (f64, f64), s: f64) -> f64 {
    ((s - dom.0) / (dom.1 - dom.0))
        .clamp(0.0, 1.0)
        .powf(1.0 / input_exponent(e))
}

/// Strength of a normalised emulator input.
pub fn from_input(e: Effect, dom: (f64, f64), u: f64) -> f64 {
    dom.0 + (dom.1 - dom.0) * u.clamp(0.0, 1.0).powf(input_exponent(e))
}

/// The fitted emulator of every candidate, for predictions outside the loop (tests, tools).
pub struct Emulators {
    /// per candidate: its search domain and one GP per observable (in `obs` order).
    pub candidates: Vec<CandidateGps>,
}

impl Emulators {
    /// Predictive mean and variance (SI) of every observable of `effect` at `strength`.
    pub fn predict(&self, effect: Effect, strength: f64) -> Option<Vec<(f64, f64)>> {
        let (_, dom, gps) = self.candidates.iter().find(|c| c.0 == effect)?;
        let x = [to_input(effect, *dom, strength)];
        Some(gps.iter().map(|(_, g)| g.predict(&x)).collect())
    }
}

/// Runs the loop on an emulator of `base` (see the module documentation). `progress` receives
/// one line per stage.
#[allow(clippy::too_many_arguments)]
pub fn close_loop_emulated(
    base: &dyn Simulator,
    exec: &dyn Executor,
    declared: &ModelConfig,
    targets: &[MeasuredValue],
    max_avalanche_angle: Option<&AngleBound>,
    opts: &LoopOptions,
    eo: &EmulatorOptions,
    progress: &dyn Fn(&str),
) -> Result<(LoopReport, Emulators), String> {
    if eo.points < 3 {
        return Err("the emulator needs at least 3 design points per candidate".into());
    }
    if eo.seeds_per_point == 0 {
        return Err("the emulator needs at least 1 seed per design point".into());
    }
    let tg = select_targets(&base.observables(), base.name(), declared, targets, opts)?;
    let (obs, m) = (&tg.obs, &tg.m);
    let n = obs.len();
    let powder = &declared.powder;
    let cands = candidate_domains(opts, powder, max_avalanche_angle);
    let n_seeds = opts.seeds;
    let r = eo.seeds_per_point;

    // the plan: declared runs, then every candidate's design, strength by strength
    let mut plan: Vec<Planned> = (0..n_seeds as u64)
        .map(|k| Planned {
            effect: None,
            strength: 0.0,
            seed: opts.seed.wrapping_add(k),
        })
        .collect();
    let mut designs: Vec<Vec<f64>> = Vec::new();
    for (e, _, dom) in &cands {
        let ei = Effect::ALL.iter().position(|x| x == e).unwrap_or(0) as u64;
        let u = latin_hypercube_maximin(eo.points, 1, DESIGN_TRIES, opts.seed ^ (ei + 1));
        let mut s: Vec<f64> = u.iter().map(|p| from_input(*e, *dom, p[0])).collect();
        s.sort_by(f64::total_cmp);
        for (i, &x) in s.iter().enumerate() {
            for k in 0..r as u64 {
                plan.push(Planned {
                    effect: Some(*e),
                    strength: x,
                    seed: training_seed(opts.seed, ei, i as u64, r as u64, k),
                });
            }
        }
        designs.push(s);
    }

    // reuse stored runs, compute the rest in one batch
    // both stored files are read before anything runs: bad contents stop the loop at once
    let stored = match &eo.dir {
        Some(d) => load_training(d, base.name(), powder)?,
        None => Stored::new(),
    };
    let stored_hyper = match &eo.dir {
        Some(d) => load_hyper(d)?,
        None => None,
    };
    let mut results: Vec<Option<Result<Observables, String>>> = plan
        .iter()
        .map(|p| stored.get(&p.key()).cloned().map(Ok))
        .collect();
    let pending: Vec<usize> = (0..plan.len()).filter(|&i| results[i].is_none()).collect();
    let reused = plan.len() - pending.len();
    progress(&format!(
        "emulator: {} base runs ({} declared, {} candidates x {} strengths x {} seeds), {} reused, {} to compute on {}",
        plan.len(),
        n_seeds,
        cands.len(),
        eo.points,
        r,
        reused,
        pending.len(),
        base.name()
    ));
    let requests: Vec<RunRequest> = pending
        .iter()
        .map(|&i| RunRequest {
            config: plan[i].config(declared),
            seed: plan[i].seed,
        })
        .collect();
    for (&i, res) in pending.iter().zip(exec.run(base, &requests)) {
        results[i] = Some(res);
    }
    let results: Vec<Result<Observables, String>> = results
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err("not run".into())))
        .collect();
    if let Some(d) = eo.dir.as_ref().filter(|_| eo.write) {
        let ok: Vec<(Planned, Observables)> = plan
            .iter()
            .zip(&results)
            .filter_map(|(p, r)| r.as_ref().ok().map(|o| (p.clone(), o.clone())))
            .collect();
        save_training(d, base.name(), powder, &ok, &stored)?;
    }

    // means and sds per configuration; the declared model must run
    let mean_sd = |chunk: &[Result<Observables, String>]| -> Result<(Vec<f64>, Vec<f64>), String> {
        let sets = chunk.iter().cloned().collect::<Result<Vec<_>, String>>()?;
        let mean = Observables::mean(&sets);
        let sd = Observables::sd(&sets);
        let mut a = Vec::with_capacity(n);
        let mut b = Vec::with_capacity(n);
        for &o in obs {
            a.push(
                mean.get(o)
                    .ok_or_else(|| format!("the simulator gave no {o}"))?,
            );
            b.push(sd.get(o).unwrap_or(0.0));
        }
        Ok((a, b))
    };
    let (y0, sd0) = mean_sd(&results[..n_seeds])
        .map_err(|e| format!("the declared model could not be run: {e}"))?;
    let mut scatter = Scatter::new(n);
    scatter.add(&sd0, n_seeds);
    let mut points: Vec<Vec<DesignPoint>> = Vec::new();
    let mut failures: Vec<Vec<(f64, String)>> = Vec::new();
    let mut k = n_seeds;
    for ((e, _, dom), s) in cands.iter().zip(&designs) {
        let mut pts = Vec::new();
        let mut fails = Vec::new();
        let d0 = e.declared_strength(powder);
        if d0 >= dom.0 && d0 <= dom.1 {
            pts.push((d0, y0.clone(), n_seeds as f64));
        }
        for &x in s {
            match mean_sd(&results[k..k + r]) {
                Ok((y, sd)) => {
                    scatter.add(&sd, r);
                    pts.push((x, y, r as f64));
                }
                Err(err) => fails.push((x, err)),
            }
            k += r;
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        points.push(pts);
        failures.push(fails);
    }
    let sigma = scatter.sigma(&tg.used, n_seeds);
    let s_sim = scatter.sd();

    // the rounds of the sequential design: fit the emulator, fit the strengths on it, choose
    // and confirm on fresh base runs; the confirming runs become one more design point of
    // their candidate and the next round refits (module documentation, step 7)
    let chi2_0 = chi2(m, &sigma, &y0);
    let crit = Criterion::for_sample(n, 1);
    let ic_0 = crit.value(chi2_0, 0, n);
    let mut history: Vec<RefineRound> = Vec::new();
    let mut confirmation_runs = 0usize;
    let mut round = 0usize;
    // whether the design's emulator (round 0) read its hyperparameters; later rounds refit
    let mut design_hyper_reused = false;
    // the round reported: the confirmed round whose base runs are closest to the data (lowest
    // χ² on the base runs); without one, the first round
    let mut best: Option<Round> = None;
    loop {
        let (training, emulators, hyper_reused) = train_emulators(
            &cands,
            &points,
            obs,
            &s_sim,
            eo,
            stored_hyper.as_ref(),
            opts.seed,
            base.name(),
            round == 0,
            progress,
        )?;
        if round == 0 {
            design_hyper_reused = hyper_reused;
        }
        let rows = fit_rows(
            &cands, &training, &failures, &emulators, m, &sigma, powder, crit, ic_0,
        );
        let fits: Vec<String> = rows
            .iter()
            .map(|r| {
                format!(
                    "{} {:.4e} {} (chi2 {:.2}, {} {:+.2})",
                    r.effect,
                    r.fitted,
                    r.strength_unit,
                    r.chi2,
                    crit.name(),
                    r.delta_ic
                )
            })
            .collect();
        progress(&format!(
            "emulator: round {round}, strengths fitted on the emulator: {}; declared chi2 {chi2_0:.2}; confirming the best candidate on the base simulator",
            fits.join(", ")
        ));
        // the confirming rerun runs the base simulator on fresh seeds, new ones every round
        let confirm_seeds: Vec<u64> = (0..n_seeds as u64)
            .map(|k| confirmation_seed(opts.seed, round as u64, k))
            .collect();
        let mut rerun_result: Option<(ModelConfig, Vec<f64>, Vec<f64>)> = None;
        let mut rerun = |cfg: &ModelConfig| -> Result<Vec<f64>, String> {
            let reqs: Vec<RunRequest> = confirm_seeds
                .iter()
                .map(|&s| RunRequest {
                    config: cfg.clone(),
                    seed: s,
                })
                .collect();
            let res = exec.run(base, &reqs);
            let (y, sd) = mean_sd(&res)?;
            rerun_result = Some((cfg.clone(), y.clone(), sd));
            Ok(y)
        };
        let c = Concluding {
            sim_name: format!("emulator of {}", base.name()),
            declared,
            targets: &tg,
            sigma: sigma.clone(),
            s_sim: s_sim.clone(),
            y0: y0.clone(),
            chi2_0,
            crit,
            ic_0,
            rows,
            runs: plan.len() + confirmation_runs,
            seeds: n_seeds,
            seed_scatter_dof: scatter.dof,
            opts,
        };
        let rep = conclude(c, &mut rerun)?;
        let check = rerun_result.as_ref().and_then(|(cfg, yb, sdb)| {
            check_point(&emulators, cfg, yb, sdb, obs, m, &sigma, &confirm_seeds)
        });
        let Some(ch) = &check else {
            // nothing chosen, so nothing confirmed: the rounds end
            if best.is_none() {
                best = Some(Round {
                    rep,
                    emulators,
                    training,
                    check,
                    points: points.clone(),
                    round,
                });
            }
            break;
        };
        confirmation_runs += n_seeds;
        let row = rep.candidates.iter().find(|r| r.effect == ch.effect);
        history.push(RefineRound {
            round,
            effect: ch.effect,
            strength: ch.strength,
            strength_unit: ch.strength_unit.clone(),
            sigma: row.map_or(f64::NAN, |r| r.sigma),
            ci95: row.map_or((f64::NAN, f64::NAN), |r| r.ci95),
            design_points: training
                .iter()
                .zip(&cands)
                .find(|(_, c)| c.0 == ch.effect)
                .and_then(|(t, _)| t.as_ref().map(|t| t.strengths.len()))
                .unwrap_or(0),
            chi2_emulator: ch.chi2_emulator,
            chi2_base: ch.chi2_base,
            confirmed: rep.chosen == Some(ch.effect),
        });
        // settled: the same effect again, within half a sigma of the previous round's strength
        let settled = match history.as_slice() {
            [.., a, b] => a.effect == b.effect && (b.strength - a.strength).abs() <= 0.5 * b.sigma,
            _ => false,
        };
        let confirmed = rep.chosen == Some(ch.effect);
        let chi2_base = ch.chi2_base;
        let better = match &best {
            None => true,
            Some(b) => {
                let b_confirmed = b.rep.chosen.is_some();
                let b_chi2 = b.check.as_ref().map_or(f64::INFINITY, |c| c.chi2_base);
                confirmed && (!b_confirmed || chi2_base < b_chi2)
            }
        };
        let stop = round >= eo.refine_rounds || settled;
        let next_point = rerun_result
            .as_ref()
            .zip(cands.iter().position(|c| c.0 == ch.effect))
            .and_then(|((cfg, yb, _), ci)| {
                cfg.effects
                    .first()
                    .map(|es| (ci, (es.strength, yb.clone(), n_seeds as f64)))
            });
        if better {
            best = Some(Round {
                rep,
                emulators,
                training,
                check,
                points: points.clone(),
                round,
            });
        }
        if stop {
            break;
        }
        // the confirming runs: one more design point of their candidate
        if let Some((ci, pt)) = next_point {
            points[ci].push(pt);
            points[ci].sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        round += 1;
    }
    let Round {
        mut rep,
        emulators,
        training,
        check,
        points,
        round: reported_round,
    } = best.ok_or("the loop on the emulator ran no round")?;
    // every round's confirming runs count, whichever round is reported
    rep.runs = plan.len() + confirmation_runs;
    super::close::explain_not_simulated(&mut rep, base);
    // each candidate's response: the training means and the emulator's band over the domain
    rep.responses = cands
        .iter()
        .zip(&points)
        .filter(|(_, pts)| !pts.is_empty())
        .map(|((e, _, dom), pts)| {
            let samples: Vec<(f64, Vec<f64>)> = pts.iter().map(|p| (p.0, p.1.clone())).collect();
            let mut curve = super::close::ResponseCurve::from_samples(*e, obs, &samples);
            const BAND_POINTS: usize = 61;
            curve.band = (0..BAND_POINTS)
                .filter_map(|i| {
                    let s = dom.0 + (dom.1 - dom.0) * i as f64 / (BAND_POINTS - 1) as f64;
                    let pred = emulators.predict(*e, s)?;
                    Some(super::close::BandPoint {
                        strength: s,
                        mean: obs
                            .iter()
                            .zip(&pred)
                            .map(|(o, p)| o.to_display(p.0))
                            .collect(),
                        sd: obs
                            .iter()
                            .zip(&pred)
                            .map(|(o, p)| o.to_display(p.1.max(0.0).sqrt()))
                            .collect(),
                    })
                })
                .collect();
            curve
        })
        .collect();

    rep.emulator = Some(EmulatorReport {
        base_simulator: base.name().into(),
        kernel: eo.kernel,
        design: format!(
            "Latin hypercube of {} strengths per candidate over its search domain, the most space-filling (maximin) of {DESIGN_TRIES}",
            eo.points
        ),
        points_per_candidate: eo.points,
        seeds_per_point: r,
        declared_runs: n_seeds,
        training_runs: plan.len() - n_seeds,
        confirmation_runs,
        runs_reused: reused,
        runs_computed: pending.len() + confirmation_runs,
        hyperparameters_reused: design_hyper_reused,
        dir: eo.dir.as_ref().map(|d| d.display().to_string()),
        candidates: emulators
            .candidates
            .iter()
            .zip(training.iter().flatten())
            .map(|((e, _, gps), t)| EmulatorCandidate {
                effect: *e,
                strength_unit: e.strength_unit().into(),
                training_strengths: t.strengths.clone(),
                gps: gps
                    .iter()
                    .map(|(o, g)| GpSummary {
                        observable: *o,
                        unit: o.display_unit().into(),
                        length_scale_normalised: g.hyper.length_scales[0],
                        signal_sd: o.to_display(g.signal_sd()),
                        noise_sd: o.to_display(g.noise_sd()),
                        seed_scatter_sd: o.to_display(g.data.noise_floor.sqrt()),
                        log_marginal_likelihood: g.log_marginal_likelihood,
                    })
                    .collect(),
            })
            .collect(),
        check,
        reported_round: (!history.is_empty()).then_some(reported_round),
        refinement: history,
    });
    Ok((rep, emulators))
}

/// One round of the sequential design as the report would give it.
struct Round {
    rep: LoopReport,
    emulators: Emulators,
    training: Vec<Option<CandidateTraining>>,
    check: Option<EmulatorCheck>,
    points: Vec<Vec<DesignPoint>>,
    round: usize,
}

/// A candidate with its admissible range and search domain ([`candidate_domains`]).
type Candidate = (Effect, AdmissibleRange, (f64, f64));

/// A design point of one candidate: strength (SI), mean observables, seeds averaged.
type DesignPoint = (f64, Vec<f64>, f64);

/// One GP per candidate (with at least 3 design points) and observable: the training data of
/// `points`, the noise floor the seed scatter `s_sim`, and the hyperparameters read from the
/// folder when its fingerprint is that of these data, else fitted by maximum marginal
/// likelihood (and, with `save`, written to the folder). Also returns whether they were read.
#[allow(clippy::too_many_arguments)]
fn train_emulators(
    cands: &[Candidate],
    points: &[Vec<DesignPoint>],
    obs: &[Observable],
    s_sim: &[f64],
    eo: &EmulatorOptions,
    stored_hyper: Option<&(String, String, StoredHyper)>,
    seed: u64,
    base_name: &str,
    save: bool,
    progress: &dyn Fn(&str),
) -> Result<(Vec<Option<CandidateTraining>>, Emulators, bool), String> {
    let n = obs.len();
    let training: Vec<Option<CandidateTraining>> = cands
        .iter()
        .zip(points)
        .map(|((e, _, dom), pts)| {
            if pts.len() < 3 {
                return None;
            }
            let x: Vec<Vec<f64>> = pts.iter().map(|p| vec![to_input(*e, *dom, p.0)]).collect();
            let data = (0..n)
                .map(|j| TrainingData {
                    x: x.clone(),
                    y: pts.iter().map(|p| p.1[j]).collect(),
                    weights: pts.iter().map(|p| p.2).collect(),
                    noise_floor: s_sim[j] * s_sim[j],
                })
                .collect();
            Some(CandidateTraining {
                strengths: pts.iter().map(|p| p.0).collect(),
                data,
            })
        })
        .collect();
    let fp_sets: Vec<(Effect, &[TrainingData])> = cands
        .iter()
        .zip(&training)
        .filter_map(|((e, _, _), t)| t.as_ref().map(|t| (*e, t.data.as_slice())))
        .collect();
    let fp = fingerprint(eo.kernel, &fp_sets);
    let reuse_hyper = stored_hyper
        .filter(|(f, kern, _)| *f == fp && kern == eo.kernel.key())
        .map(|s| &s.2);
    let jobs: Vec<(usize, usize)> = training
        .iter()
        .enumerate()
        .filter(|(_, t)| t.is_some())
        .flat_map(|(c, _)| (0..n).map(move |j| (c, j)))
        .collect();
    progress(&format!(
        "emulator: {} Gaussian processes ({} kernel), hyperparameters {}",
        jobs.len(),
        eo.kernel.key(),
        if reuse_hyper.is_some() {
            "read from the emulator folder"
        } else {
            "by maximum marginal likelihood"
        }
    ));
    let fit_opts = FitOptions {
        kernel: eo.kernel,
        starts: eo.starts,
        iterations: 300,
        seed,
    };
    let fitted: Vec<Result<Gp, String>> = jobs
        .par_iter()
        .map(|&(c, j)| {
            let e = cands[c].0;
            let data = training[c]
                .as_ref()
                .map(|t| t.data[j].clone())
                .ok_or("no data")?;
            let place = format!("the emulator of {} for {}", obs[j], e);
            match reuse_hyper {
                Some(h) => {
                    let hy = h
                        .get(&(e.key().to_string(), obs[j].key().to_string()))
                        .ok_or_else(|| format!("{place}: no stored hyperparameters"))?;
                    Gp::with_hyper(eo.kernel, data, hy.clone())
                }
                None => Gp::fit(
                    data,
                    &FitOptions {
                        seed: fit_opts.seed ^ ((c as u64) << 32 | j as u64),
                        ..fit_opts
                    },
                ),
            }
            .map_err(|err| format!("{place}: {err}"))
        })
        .collect();
    let mut emus: Vec<CandidateGps> = Vec::new();
    let mut fit_iter = fitted.into_iter();
    for ((e, _, dom), t) in cands.iter().zip(&training) {
        if t.is_none() {
            continue;
        }
        let mut list = Vec::new();
        for &o in obs.iter() {
            let gp = fit_iter.next().ok_or("missing fit")??;
            list.push((o, gp));
        }
        emus.push((*e, *dom, list));
    }
    if let Some(d) = eo.dir.as_ref().filter(|_| eo.write && save) {
        if reuse_hyper.is_none() {
            save_hyper(d, base_name, eo.kernel, &fp, seed, &emus)?;
        }
    }
    Ok((
        training,
        Emulators { candidates: emus },
        reuse_hyper.is_some(),
    ))
}

/// Each candidate's strength fitted on its emulator (step 5 of the module documentation):
/// the profile of D(s) over the search domain, as a row of the loop's table.
#[allow(clippy::too_many_arguments)]
fn fit_rows(
    cands: &[Candidate],
    training: &[Option<CandidateTraining>],
    failures: &[Vec<(f64, String)>],
    emulators: &Emulators,
    m: &[f64],
    sigma: &[f64],
    powder: &PowderModel,
    crit: Criterion,
    ic_0: f64,
) -> Vec<CandidateRow> {
    let n = m.len();
    let deviance = |pred: &[(f64, f64)]| -> f64 {
        pred.iter()
            .zip(m)
            .zip(sigma)
            .map(|(((mu, v), m), s)| {
                let s2 = s * s;
                (m - mu) * (m - mu) / (s2 + v) + (1.0 + v / s2).ln()
            })
            .sum()
    };
    let mut rows = Vec::new();
    for (((e, adm, dom), t), failed) in cands.iter().zip(training).zip(failures) {
        let fit = match t {
            None => Err(failed
                .first()
                .map(|f| f.1.clone())
                .unwrap_or_else(|| "fewer than 3 design strengths ran".into())),
            Some(_) => {
                let f = |s: f64| deviance(&emulators.predict(*e, s).unwrap_or_default());
                Ok(fit_profile(dom.0, dom.1, &f))
            }
        };
        rows.push(candidate_row(
            *e, adm, *dom, powder, fit, failed, crit, ic_0, n,
        ));
    }
    rows
}

/// Emulator against the base runs `yb` (mean, sd of one run `sdb`) of the configuration
/// `cfg` at the fitted point, observable by observable, with both χ² against the measured
/// values `m`. None when `cfg` adds no effect or its effect has no emulator.
#[allow(clippy::too_many_arguments)]
fn check_point(
    emulators: &Emulators,
    cfg: &ModelConfig,
    yb: &[f64],
    sdb: &[f64],
    obs: &[Observable],
    m: &[f64],
    sigma: &[f64],
    seeds: &[u64],
) -> Option<EmulatorCheck> {
    let es = cfg.effects.first().copied()?;
    let pred = emulators.predict(es.effect, es.strength)?;
    let n_seeds = seeds.len().max(1) as f64;
    let rows: Vec<CheckRow> = obs
        .iter()
        .enumerate()
        .map(|(j, &o)| {
            let (mu, v) = pred[j];
            let sm = sdb[j] / n_seeds.sqrt();
            let den = (v + sm * sm).sqrt();
            CheckRow {
                observable: o,
                unit: o.display_unit().into(),
                emulator_mean: o.to_display(mu),
                emulator_sd: o.to_display(v.sqrt()),
                base_mean: o.to_display(yb[j]),
                base_sd_of_mean: o.to_display(sm),
                z: if den > 0.0 { (yb[j] - mu) / den } else { 0.0 },
            }
        })
        .collect();
    Some(EmulatorCheck {
        effect: es.effect,
        strength: es.strength,
        strength_unit: es.effect.strength_unit().into(),
        seeds: seeds.to_vec(),
        observables: rows,
        chi2_emulator: pred
            .iter()
            .zip(m)
            .zip(sigma)
            .map(|(((mu, v), m), s)| (m - mu) * (m - mu) / (s * s + v))
            .sum(),
        chi2_base: chi2(m, sigma, yb),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::simulator::SerialExecutor;
    use crate::closure::synthetic::synthetic_measurements;
    use crate::closure::{EffectStrength, Surrogate};

    /// PREP declared, and `seeds` synthetic measurements from base seed `seed` of `sim` with
    /// a hidden friction of 0.4.
    fn hidden_friction(
        sim: &dyn Simulator,
        seeds: usize,
        seed: u64,
    ) -> (ModelConfig, Vec<MeasuredValue>) {
        let declared = ModelConfig::declared(PowderModel::prep());
        let hidden = EffectStrength {
            effect: Effect::Friction,
            strength: 0.4,
        };
        let targets = synthetic_measurements(
            sim,
            &SerialExecutor,
            &declared,
            Some(hidden),
            None,
            seeds,
            seed,
        )
        .unwrap();
        (declared, targets)
    }

    /// [`close_loop_emulated`] run serially with no uncertainty file, unwrapped.
    fn serial(
        sim: &dyn Simulator,
        declared: &ModelConfig,
        targets: &[MeasuredValue],
        opts: &LoopOptions,
        eo: &EmulatorOptions,
        progress: &dyn Fn(&str),
    ) -> (LoopReport, Emulators) {
        close_loop_emulated(
            sim,
            &SerialExecutor,
            declared,
            targets,
            None,
            opts,
            eo,
            progress,
        )
        .unwrap()
    }

    fn scratch(tag: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("tribospread-emulated-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    /// The declared, synthetic-measurement, training and confirmation seeds of a loop never
    /// meet, at the largest plans the command line admits (1000 seeds, 1000 design points,
    /// 1000 seeds per point, every candidate).
    #[test]
    fn the_seed_ranges_of_a_loop_are_disjoint() {
        use crate::closure::synthetic::MEASUREMENT_SEED_OFFSET;
        let base = 7u64;
        let n = 1000u64;
        let (points, r) = (1000u64, 1000u64);
        let declared = (base, base + n);
        let measured = (
            base + MEASUREMENT_SEED_OFFSET,
            base + MEASUREMENT_SEED_OFFSET + n,
        );
        let first = training_seed(base, 0, 0, r, 0);
        let last = training_seed(base, Effect::ALL.len() as u64 - 1, points - 1, r, r - 1);
        let training = (first, last + 1);
        let confirmation = (
            base + CONFIRMATION_SEED_OFFSET,
            base + CONFIRMATION_SEED_OFFSET + n,
        );
        let ranges = [declared, measured, training, confirmation];
        for w in ranges.windows(2) {
            assert!(w[0].1 <= w[1].0, "{:?} overlaps {:?}", w[0], w[1]);
        }
        // round 0 of the sequential design is the first confirmation; the rounds' seeds are
        // disjoint up to the most rounds the command line admits
        assert_eq!(confirmation_seed(base, 0, 0), confirmation.0);
        let mut rounds = std::collections::BTreeSet::new();
        for round in 0..=MAX_REFINE_ROUNDS as u64 {
            for k in [0, n - 1] {
                let s = confirmation_seed(base, round, k);
                assert!(
                    s >= confirmation.0,
                    "round {round} seed {s} below the confirmation range"
                );
                assert!(rounds.insert(s), "round {round} seed {s} repeats");
            }
            assert!(confirmation_seed(base, round, n - 1) < confirmation_seed(base, round + 1, 0));
        }
        // one seed per run inside the training range
        let mut seen = std::collections::BTreeSet::new();
        for ei in 0..Effect::ALL.len() as u64 {
            for i in [0, 1, points - 1] {
                for k in [0, 1, r - 1] {
                    assert!(seen.insert(training_seed(base, ei, i, r, k)));
                }
            }
        }
    }

    /// Saved and loaded, the emulator predicts the same numbers to the last bit; the input
    /// warping maps the search domain onto [0, 1] and back.
    #[test]
    fn save_and_load_give_identical_predictions() {
        let sim = Surrogate::default();
        let (declared, targets) = hidden_friction(&sim, 2, 5);
        let opts = LoopOptions {
            seeds: 2,
            seed: 5,
            candidates: vec![Effect::Friction, Effect::SurfaceEnergy],
            ..LoopOptions::default()
        };
        let dir = scratch("roundtrip");
        let eo = EmulatorOptions {
            points: 6,
            dir: Some(dir.clone()),
            ..EmulatorOptions::default()
        };
        let lines = std::sync::Mutex::new(Vec::new());
        let progress = |l: &str| lines.lock().unwrap().push(l.to_string());
        let (r1, e1) = serial(&sim, &declared, &targets, &opts, &eo, &progress);
        let (r2, e2) = serial(&sim, &declared, &targets, &opts, &eo, &progress);
        let (a, b) = (r1.emulator.unwrap(), r2.emulator.unwrap());
        assert!(!a.hyperparameters_reused && b.hyperparameters_reused);
        assert_eq!(b.runs_reused, 2 + 2 * 6 * 2);
        assert!(lines
            .lock()
            .unwrap()
            .iter()
            .any(|l| l.contains("read from the emulator folder")));
        for e in [Effect::Friction, Effect::SurfaceEnergy] {
            let (_, dom, gps) = e1.candidates.iter().find(|c| c.0 == e).unwrap();
            assert_eq!(gps.len(), r1.n_observables);
            for k in 0..=20 {
                let s = from_input(e, *dom, k as f64 / 20.0);
                assert!((to_input(e, *dom, s) - k as f64 / 20.0).abs() < 1e-12);
                let p1 = e1.predict(e, s).unwrap();
                let p2 = e2.predict(e, s).unwrap();
                for ((m1, v1), (m2, v2)) in p1.iter().zip(&p2) {
                    assert_eq!(m1.to_bits(), m2.to_bits());
                    assert_eq!(v1.to_bits(), v2.to_bits());
                }
            }
        }
        assert_eq!(r1.verdict, r2.verdict);
        for (c1, c2) in r1.candidates.iter().zip(&r2.candidates) {
            assert_eq!(c1.fitted.to_bits(), c2.fitted.to_bits());
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The sequential design: each round's confirming runs are one more design point of the
    /// confirmed candidate, every round confirms on seeds of its own, the report is that of the
    /// confirmed round with the lowest χ² on its base runs, the run count adds one
    /// confirmation per round, and with no refinement the loop is its own first round to the
    /// last bit.
    #[test]
    fn the_sequential_design_adds_each_confirmation_to_the_training() {
        let sim = Surrogate::default();
        let (declared, targets) = hidden_friction(&sim, 3, 1);
        let opts = LoopOptions {
            seeds: 3,
            seed: 1,
            candidates: vec![Effect::Friction, Effect::SurfaceEnergy],
            ..LoopOptions::default()
        };
        let run = |rounds: usize| {
            let eo = EmulatorOptions {
                points: 4,
                refine_rounds: rounds,
                ..EmulatorOptions::default()
            };
            serial(&sim, &declared, &targets, &opts, &eo, &|_: &str| {}).0
        };
        let (once, refined) = (run(0), run(4));
        let (e0, e1) = (once.emulator.unwrap(), refined.emulator.unwrap());
        assert_eq!(e0.refinement.len(), 1, "{}", once.verdict);
        assert!(e1.refinement.len() >= 2, "{:?}", e1.refinement);
        assert!(e1.refinement.len() <= 5);
        // with no refinement the loop is the refined loop's first round
        let (a, b) = (&e0.refinement[0], &e1.refinement[0]);
        assert_eq!(a.strength.to_bits(), b.strength.to_bits());
        assert_eq!(a.chi2_base.to_bits(), b.chi2_base.to_bits());
        // a round's confirmation is one more design point of its candidate in the next round
        let mut seeds = std::collections::BTreeSet::new();
        for w in e1.refinement.windows(2) {
            if w[0].effect == w[1].effect {
                assert_eq!(w[1].design_points, w[0].design_points + 1, "{w:?}");
            }
        }
        let last = e1.refinement.last().unwrap();
        let shown = &e1.refinement[e1.reported_round.unwrap()];
        assert!(shown.confirmed);
        for r in e1.refinement.iter().filter(|r| r.confirmed) {
            assert!(shown.chi2_base <= r.chi2_base, "{:?}", e1.refinement);
        }
        let check = e1.check.as_ref().unwrap();
        assert_eq!(check.strength.to_bits(), shown.strength.to_bits());
        assert_eq!(check.chi2_base.to_bits(), shown.chi2_base.to_bits());
        let fitted = refined
            .candidates
            .iter()
            .find(|c| c.effect == shown.effect)
            .unwrap();
        assert_eq!(fitted.fitted.to_bits(), shown.strength.to_bits());
        let want: Vec<u64> = (0..3)
            .map(|k| confirmation_seed(1, shown.round as u64, k))
            .collect();
        assert_eq!(check.seeds, want);
        for r in &e1.refinement {
            for k in 0..3 {
                assert!(seeds.insert(confirmation_seed(1, r.round as u64, k)));
            }
        }
        // it stopped for a reason: the last round, or two rounds within half a sigma
        let n = e1.refinement.len();
        let settled = n >= 2 && {
            let (p, q) = (&e1.refinement[n - 2], &e1.refinement[n - 1]);
            p.effect == q.effect && (q.strength - p.strength).abs() <= 0.5 * q.sigma
        };
        assert!(settled || last.round == 4, "{:?}", e1.refinement);
        assert_eq!(e1.confirmation_runs, 3 * n);
        assert_eq!(refined.runs, e1.declared_runs + e1.training_runs + 3 * n);
        assert_eq!(once.runs, e0.declared_runs + e0.training_runs + 3);
        // the reported round's emulator of its candidate holds that round's design points
        let cand = e1
            .candidates
            .iter()
            .find(|c| c.effect == shown.effect)
            .unwrap();
        assert_eq!(cand.training_strengths.len(), shown.design_points);
    }

    /// The predictive variance enters χ²: the candidate's χ² at its fitted strength is
    /// Σ (m − μ)²/(σ² + v) + ln(1 + v/σ²) of the emulator's prediction there, which differs
    /// from the plain χ² Σ (m − μ)²/σ².
    #[test]
    fn the_predictive_variance_enters_chi2() {
        let sim = Surrogate::default();
        let (declared, targets) = hidden_friction(&sim, 3, 1);
        let opts = LoopOptions {
            candidates: vec![Effect::Friction],
            ..LoopOptions::default()
        };
        let eo = EmulatorOptions {
            points: 4,
            ..EmulatorOptions::default()
        };
        let (r, e) = serial(&sim, &declared, &targets, &opts, &eo, &|_| {});
        let c = &r.candidates[0];
        let pred = e.predict(Effect::Friction, c.fitted).unwrap();
        let (mut d, mut plain) = (0.0, 0.0);
        for (row, (mu, v)) in r.observables.iter().zip(&pred) {
            let o = row.observable;
            let (m, s, mu, v) = (
                row.measured,
                row.uncertainty,
                o.to_display(*mu),
                o.to_display(o.to_display(*v)),
            );
            d += (m - mu).powi(2) / (s * s + v) + (1.0 + v / (s * s)).ln();
            plain += (m - mu).powi(2) / (s * s);
        }
        assert!((c.chi2 - d).abs() < 1e-9 * d, "{} vs {d}", c.chi2);
        assert!((c.chi2 - plain).abs() > 1e-6, "{} vs {plain}", c.chi2);
    }

    /// The surrogate, failing at every friction above 1 and at every shape strength: the
    /// failed design strengths are dropped and named, a candidate that cannot run at all is
    /// unavailable, and the loop still names the hidden effect.
    struct Failing(Surrogate);

    impl Simulator for Failing {
        fn name(&self) -> &str {
            "failing surrogate"
        }
        fn observables(&self) -> Vec<Observable> {
            self.0.observables()
        }
        fn observe(&self, c: &ModelConfig, seed: u64) -> Result<Observables, String> {
            if c.strength(Effect::Friction).is_some_and(|s| s > 1.0) {
                return Err("overlap guard".into());
            }
            if c.strength(Effect::Shape).is_some() {
                return Err("no clumps".into());
            }
            self.0.observe(c, seed)
        }
    }

    #[test]
    fn failed_training_runs_are_dropped_and_named() {
        let sim = Failing(Surrogate::default());
        let (declared, targets) = hidden_friction(&sim, 3, 1);
        let opts = LoopOptions {
            candidates: vec![Effect::Friction, Effect::Shape],
            ..LoopOptions::default()
        };
        let (r, e) = serial(
            &sim,
            &declared,
            &targets,
            &opts,
            &EmulatorOptions::default(),
            &|_| {},
        );
        let f = &r.candidates[0];
        assert_eq!(r.chosen, Some(Effect::Friction), "{}", r.verdict);
        assert!(f.reason.contains("the simulator failed at"), "{}", f.reason);
        assert!(f.reason.contains("overlap guard"), "{}", f.reason);
        let shape = &r.candidates[1];
        assert_eq!(shape.status, super::super::close::Status::Unavailable);
        assert!(shape.reason.contains("no clumps"), "{}", shape.reason);
        assert!(r.verdict.contains("NOT compared: shape"), "{}", r.verdict);
        // the friction emulator is trained on the strengths that ran only
        let rep = r.emulator.unwrap();
        assert_eq!(rep.candidates.len(), 1);
        assert!(rep.candidates[0]
            .training_strengths
            .iter()
            .all(|&s| s <= 1.0));
        assert!(e.predict(Effect::Shape, 0.5).is_none());
    }
}
