//! The closed loop on spreading observables.
//!
//! 1. Simulate the declared model (n seeds); the residual of each observable j in units of its
//!    uncertainty, z_j = (m_j − y_j)/σ_j, with σ_j² = σ_meas² + s_sim²/n (s_sim the
//!    seed-to-seed scatter of one run of the simulator). s_sim is the pooled within-configuration
//!    standard deviation over every configuration the loop runs (declared model and every
//!    candidate strength, n seeds each): s_sim² = Σ_k Σ_i (y_ki − ȳ_k)² / Σ_k (n − 1), with
//!    K(n − 1) degrees of freedom instead of the declared model's n − 1 (one at n = 2, where a
//!    single pair of runs can put s_sim far below its true value). It assumes the scatter does
//!    not depend on the strength much (a pooled mean of it otherwise). The refinement brackets
//!    are chosen with the pool of the runs so far; the fit, χ² and AICc use the final pool.
//! 2. For every candidate effect, the response of all observables to its strength from runs on
//!    a grid over the effect's search domain, then a finer grid around the best point; all runs
//!    of a stage go to the executor at once (threads, resumable files or MPI ranks).
//! 3. The strength that minimises χ² over all observables, with its profile-likelihood interval.
//! 4. Candidates whose fitted strength is inadmissible are rejected with the physical reason
//!    (a fit pinned at a search limit that is itself beyond the admissible range, or at
//!    saturation, is inadmissible too).
//! 5. The admissible candidate with the lowest information criterion is chosen if it beats the
//!    declared model by at least `threshold` (default 4: "considerably less support" for the
//!    declared model, Burnham & Anderson 2002, *Model Selection and Multimodel Inference*,
//!    §2.6); otherwise nothing is added. Candidates within 2 of the chosen one are reported as
//!    ambiguous. The criterion is the AICc where it is defined (three observables or more), the
//!    BIC with fewer ([`Criterion`]); the report names it.
//! 6. Rerun with the effect added at its fitted strength. The effect is added only if that
//!    rerun lowers χ² below the declared model's by more than the seed scatter can
//!    (twice the standard deviation of the difference that the seed scatter of the two means
//!    gives, [`chi2_noise`]); otherwise the loop says the residual is unexplained. Error before
//!    and after per observable.
//!
//! Everything is deterministic for a given seed: seeds are the base seed + k, runs are
//! collected in request order, and every candidate uses the same seeds (common random numbers).

use super::effect::{AdmissibleRange, AngleBound, Effect};
use super::fit::{chi2, chi2_survival, fit_strength, Criterion, Response, StrengthFit};
use super::measured::MeasuredValue;
use super::model::ModelConfig;
use super::observable::{Observable, Observables};
use super::simulator::{Executor, RunRequest, Simulator};
use serde::{Deserialize, Serialize};

/// Options of the loop.
#[derive(Clone, Debug)]
pub struct LoopOptions {
    /// Seeds per configuration.
    pub seeds: usize,
    /// Base seed.
    pub seed: u64,
    /// Coarse grid points per candidate.
    pub points: usize,
    /// Refinement points per candidate around the current minimum, per round.
    pub refine: usize,
    /// Refinement rounds (each narrows the bracket around the minimum).
    pub refine_rounds: usize,
    /// ΔAICc by which a candidate must beat the declared model.
    pub threshold: f64,
    /// Candidates to try.
    pub candidates: Vec<Effect>,
    /// Search domains (lo, hi) replacing [`Effect::search_domain`] for these effects (e.g. to
    /// keep an expensive simulator inside the range it can run).
    pub search: Vec<(Effect, (f64, f64))>,
}

impl Default for LoopOptions {
    fn default() -> Self {
        LoopOptions {
            seeds: 3,
            seed: 1,
            points: 9,
            refine: 6,
            refine_rounds: 2,
            threshold: 4.0,
            candidates: Effect::ALL.to_vec(),
            search: Vec::new(),
        }
    }
}

/// One observable's row of the report (display units).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ObservableRow {
    pub observable: Observable,
    pub unit: String,
    pub measured: f64,
    /// total 1σ used (measurement and simulator scatter).
    pub uncertainty: f64,
    pub measurement_uncertainty: f64,
    /// pooled seed-to-seed sd of one simulator run (σ² = σ_meas² + s_sim²/seeds).
    #[serde(default)]
    pub simulator_scatter: f64,
    pub uncertainty_assumed: bool,
    pub source: String,
    pub before: f64,
    pub after: f64,
    /// residual (measured − simulated)/σ before and after.
    pub z_before: f64,
    pub z_after: f64,
}

/// Outcome of one candidate.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Chosen,
    /// admissible but not enough better than the declared model (or than the chosen one).
    NotChosen,
    Rejected,
    /// the simulator cannot run this effect.
    Unavailable,
}

/// One candidate's row (strengths in the effect's SI unit).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CandidateRow {
    pub effect: Effect,
    pub meaning: String,
    pub strength_name: String,
    pub strength_unit: String,
    pub declared_strength: f64,
    pub admissible: AdmissibleRange,
    pub search_domain: (f64, f64),
    pub fitted: f64,
    pub sigma: f64,
    pub ci68: (f64, f64),
    pub ci95: (f64, f64),
    pub chi2: f64,
    /// The information criterion of the loop ([`LoopReport::criterion`]) with this effect.
    pub ic: f64,
    /// The criterion of the declared model minus this candidate's (positive: better).
    pub delta_ic: f64,
    pub status: Status,
    pub reason: String,
}

/// The whole report.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LoopReport {
    pub simulator: String,
    pub powder: String,
    pub seed: u64,
    pub seeds: usize,
    pub runs: usize,
    /// The information criterion that ranks the candidates, and why.
    pub criterion: Criterion,
    pub criterion_note: String,
    pub threshold_delta_ic: f64,
    pub observables: Vec<ObservableRow>,
    pub not_simulated: Vec<Observable>,
    /// Why each observable of `not_simulated` is not, as the simulator gives it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub not_simulated_reasons: Vec<NotSimulated>,
    pub candidates: Vec<CandidateRow>,
    pub chosen: Option<Effect>,
    pub ambiguous_with: Vec<Effect>,
    pub chi2_before: f64,
    pub chi2_after: f64,
    pub ic_before: f64,
    pub ic_after: f64,
    /// χ² of the confirming rerun of the best candidate, and the margin it had to beat the
    /// declared χ² by (none when no candidate was chosen for a rerun).
    pub rerun_chi2: Option<f64>,
    pub rerun_margin: Option<f64>,
    pub n_observables: usize,
    /// P(χ² > χ²_before) for the declared model (n degrees of freedom).
    pub p_before: f64,
    /// P(χ² > χ²_after) after the loop (n − 1 degrees of freedom with an effect added).
    pub p_after: f64,
    pub verdict: String,
    pub assumptions: Vec<String>,
    /// the hidden effect of synthetic data, when the data are synthetic.
    pub synthetic: Option<SyntheticTruth>,
    /// degrees of freedom of the pooled seed scatter s_sim in σ (0 with one seed).
    #[serde(default)]
    pub seed_scatter_dof: usize,
    /// The emulator the loop searched on, and its check against the base simulator at the
    /// fitted point (loops on the emulator only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emulator: Option<super::emulated::EmulatorReport>,
    /// The response of the observables to each candidate's strength: the simulated means, and
    /// the emulator's band where the loop searched an emulator.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub responses: Vec<ResponseCurve>,
}

/// A measured observable the simulator does not produce, and why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NotSimulated {
    pub observable: Observable,
    pub reason: String,
}

/// The simulated mean of the observables at one strength (display units, in the curve's
/// observable order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResponsePoint {
    pub strength: f64,
    pub values: Vec<f64>,
}

/// The emulator's predictive mean and sd of the mean at one strength (display units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BandPoint {
    pub strength: f64,
    pub mean: Vec<f64>,
    pub sd: Vec<f64>,
}

/// One candidate's response: observables against its strength.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResponseCurve {
    pub effect: Effect,
    pub strength_unit: String,
    pub observables: Vec<Observable>,
    pub units: Vec<String>,
    /// the simulator's means (seed means; the declared model's at the declared strength).
    pub points: Vec<ResponsePoint>,
    /// the emulator's band (loops on an emulator only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub band: Vec<BandPoint>,
}

impl ResponseCurve {
    /// The curve of `effect` from SI samples (strength, means in `obs` order), sorted by strength.
    pub(crate) fn from_samples(
        effect: Effect,
        obs: &[Observable],
        samples: &[(f64, Vec<f64>)],
    ) -> Self {
        let mut points: Vec<ResponsePoint> = samples
            .iter()
            .map(|(x, y)| ResponsePoint {
                strength: *x,
                values: obs.iter().zip(y).map(|(o, v)| o.to_display(*v)).collect(),
            })
            .collect();
        points.sort_by(|a, b| a.strength.total_cmp(&b.strength));
        ResponseCurve {
            effect,
            strength_unit: effect.strength_unit().into(),
            observables: obs.to_vec(),
            units: obs.iter().map(|o| o.display_unit().to_string()).collect(),
            points,
            band: Vec::new(),
        }
    }
}

/// The simulator's reasons for the observables of `rep.not_simulated`.
pub fn explain_not_simulated(rep: &mut LoopReport, sim: &dyn Simulator) {
    rep.not_simulated_reasons = rep
        .not_simulated
        .iter()
        .map(|&o| NotSimulated {
            observable: o,
            reason: sim
                .unavailable_reason(o)
                .unwrap_or_else(|| "the simulator does not produce it".into()),
        })
        .collect();
}

/// Truth behind synthetic data, and whether the loop found it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SyntheticTruth {
    pub hidden: Option<Effect>,
    pub strength: Option<f64>,
    pub named_correctly: bool,
    pub within_ci95: Option<bool>,
}

type Mean = (Vec<f64>, Vec<f64>);

/// Pooled within-configuration variance of each observable over the seeds.
#[derive(Clone, Debug)]
pub(crate) struct Scatter {
    /// Σ (n − 1) sd² per observable.
    pub ss: Vec<f64>,
    /// Σ (n − 1).
    pub dof: usize,
}

impl Scatter {
    pub(crate) fn new(n_obs: usize) -> Self {
        Scatter {
            ss: vec![0.0; n_obs],
            dof: 0,
        }
    }

    /// Adds the seed sd of one configuration run on `n` seeds.
    pub(crate) fn add(&mut self, sd: &[f64], n: usize) {
        if n < 2 {
            return;
        }
        for (a, s) in self.ss.iter_mut().zip(sd) {
            *a += (n - 1) as f64 * s * s;
        }
        self.dof += n - 1;
    }

    /// Pooled sd of one run per observable (0 without degrees of freedom).
    pub(crate) fn sd(&self) -> Vec<f64> {
        self.ss
            .iter()
            .map(|&a| {
                if self.dof > 0 {
                    (a / self.dof as f64).sqrt()
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// σ_j = √(σ_meas,j² + s_sim,j²/n) for targets `t` and `n` seeds per configuration.
    pub(crate) fn sigma(&self, t: &[&MeasuredValue], n: usize) -> Vec<f64> {
        t.iter()
            .zip(self.sd())
            .map(|(t, s)| (t.uncertainty * t.uncertainty + s * s / n as f64).sqrt())
            .collect()
    }
}

/// Puts `first` before an existing reason.
fn prepend(reason: &mut String, first: String) {
    *reason = if reason.is_empty() {
        first
    } else {
        format!("{first}; {reason}")
    };
}

/// Mean and sd over the seeds of each configuration (or why a configuration could not run), one
/// entry per observable of `obs` in its internal unit; the runs of every configuration go to
/// `exec` at once.
pub(crate) fn run_means(
    sim: &dyn Simulator,
    exec: &dyn Executor,
    configs: &[ModelConfig],
    seeds: &[u64],
    obs: &[Observable],
) -> Vec<Result<Mean, String>> {
    let runs: Vec<RunRequest> = configs
        .iter()
        .flat_map(|c| {
            seeds.iter().map(move |&s| RunRequest {
                config: c.clone(),
                seed: s,
            })
        })
        .collect();
    let results = exec.run(sim, &runs);
    results
        .chunks(seeds.len().max(1))
        .map(|chunk| {
            let sets = chunk
                .iter()
                .cloned()
                .collect::<Result<Vec<Observables>, String>>()?;
            let mean = Observables::mean(&sets);
            let sd = Observables::sd(&sets);
            let mut m = Vec::with_capacity(obs.len());
            let mut s = Vec::with_capacity(obs.len());
            for &o in obs {
                m.push(
                    mean.get(o)
                        .ok_or_else(|| format!("the simulator gave no {o}"))?,
                );
                s.push(sd.get(o).unwrap_or(0.0));
            }
            Ok((m, s))
        })
        .collect()
}

/// Variance of χ² = Σ ((m − y)/σ)² that the seed scatter `s` (sd of one run per observable)
/// of a mean `y` over `seeds` runs gives: Σ [4 (m − y)² s²/(n σ⁴) + 2 s⁴/(n² σ⁴)] (first and
/// second order in the noise of the mean, Gaussian).
pub fn chi2_noise(m: &[f64], sigma: &[f64], y: &[f64], s: &[f64], seeds: usize) -> f64 {
    let nf = seeds.max(1) as f64;
    m.iter()
        .zip(sigma)
        .zip(y)
        .zip(s)
        .map(|(((&m, &sg), &y), &s)| {
            let v = s * s / nf;
            let s4 = sg.powi(4);
            4.0 * (m - y).powi(2) * v / s4 + 2.0 * v * v / s4
        })
        .sum()
}

/// The measured values a loop holds its simulator against.
pub(crate) struct Targets<'a> {
    /// measured values of observables the simulator produces.
    pub used: Vec<&'a MeasuredValue>,
    /// measured values the simulator does not produce (not used).
    pub not_simulated: Vec<Observable>,
    pub obs: Vec<Observable>,
    /// measured values, SI.
    pub m: Vec<f64>,
}

/// Checks the options and selects the measured values the simulator produces.
pub(crate) fn select_targets<'a>(
    simulated: &[Observable],
    sim_name: &str,
    declared: &ModelConfig,
    targets: &'a [MeasuredValue],
    opts: &LoopOptions,
) -> Result<Targets<'a>, String> {
    if opts.seeds == 0 || opts.points < 3 {
        return Err("the loop needs at least 1 seed and 3 grid points per candidate".into());
    }
    for (e, (lo, hi)) in &opts.search {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(format!(
                "the search domain of {e} must be two finite strengths lo < hi, got {lo} .. {hi}"
            ));
        }
    }
    let used: Vec<&MeasuredValue> = targets
        .iter()
        .filter(|t| simulated.contains(&t.observable))
        .collect();
    let not_simulated: Vec<Observable> = targets
        .iter()
        .filter(|t| !simulated.contains(&t.observable))
        .map(|t| t.observable)
        .collect();
    if used.is_empty() {
        return Err(format!(
            "no measured observable of powder {} is produced by the simulator ({sim_name})",
            declared.powder.name,
        ));
    }
    let obs: Vec<Observable> = used.iter().map(|t| t.observable).collect();
    let m: Vec<f64> = used.iter().map(|t| t.value).collect();
    Ok(Targets {
        used,
        not_simulated,
        obs,
        m,
    })
}

/// The candidates of `opts` with their admissible ranges and search domains.
pub(crate) fn candidate_domains(
    opts: &LoopOptions,
    powder: &super::model::PowderModel,
    max_avalanche_angle: Option<&AngleBound>,
) -> Vec<(Effect, AdmissibleRange, (f64, f64))> {
    opts.candidates
        .iter()
        .map(|&e| {
            let adm = e.admissible(powder, max_avalanche_angle);
            let dom = opts
                .search
                .iter()
                .find(|(x, _)| *x == e)
                .map(|(_, d)| *d)
                .unwrap_or_else(|| e.search_domain(&adm));
            (e, adm, dom)
        })
        .collect()
}

/// Runs the loop from `declared` against `targets`.
pub fn close_loop(
    sim: &dyn Simulator,
    exec: &dyn Executor,
    declared: &ModelConfig,
    targets: &[MeasuredValue],
    max_avalanche_angle: Option<&AngleBound>,
    opts: &LoopOptions,
) -> Result<LoopReport, String> {
    let tg = select_targets(&sim.observables(), sim.name(), declared, targets, opts)?;
    let (used, obs, m) = (&tg.used, &tg.obs, &tg.m);
    let seeds: Vec<u64> = (0..opts.seeds as u64)
        .map(|k| opts.seed.wrapping_add(k))
        .collect();
    let mut runs = 0usize;

    // 1. declared model
    let (y0, sd0) = run_means(sim, exec, std::slice::from_ref(declared), &seeds, obs)
        .into_iter()
        .next()
        .unwrap_or_else(|| Err("no result".into()))
        .map_err(|e| format!("the declared model could not be run: {e}"))?;
    runs += seeds.len();
    let mut scatter = Scatter::new(obs.len());
    scatter.add(&sd0, seeds.len());
    let n = obs.len();

    // 2. coarse response of every candidate, all runs in one batch
    let powder = &declared.powder;
    let cands = candidate_domains(opts, powder, max_avalanche_angle);
    let grid = |lo: f64, hi: f64, k: usize, p: i32| -> Vec<f64> {
        (0..k)
            .map(|i| lo + (hi - lo) * (i as f64 / (k - 1) as f64).powi(p))
            .collect()
    };
    let coarse: Vec<Vec<f64>> = cands
        .iter()
        .map(|(e, _, d)| grid(d.0, d.1, opts.points, e.grid_exponent()))
        .collect();
    let configs: Vec<ModelConfig> = cands
        .iter()
        .zip(&coarse)
        .flat_map(|((e, _, _), g)| g.iter().map(|&s| declared.with(*e, s)))
        .collect();
    let coarse_y = run_means(sim, exec, &configs, &seeds, obs);
    runs += configs.len() * seeds.len();

    // strengths the simulator could not run are recorded; a candidate with fewer than two
    // runnable strengths is unavailable (with the simulator's reason). The declared model's own
    // runs are the response at the declared strength.
    let mut unavailable: Vec<Option<String>> = vec![None; cands.len()];
    let mut failures: Vec<Vec<(f64, String)>> = vec![Vec::new(); cands.len()];
    let mut samples: Vec<Vec<(f64, Vec<f64>)>> = Vec::new();
    let mut k = 0;
    for (ci, g) in coarse.iter().enumerate() {
        let mut s = vec![(cands[ci].0.declared_strength(powder), y0.clone())];
        for &x in g {
            match &coarse_y[k] {
                Ok(y) => {
                    scatter.add(&y.1, seeds.len());
                    s.push((x, y.0.clone()))
                }
                Err(e) => failures[ci].push((x, e.clone())),
            }
            k += 1;
        }
        if s.len() < 3 {
            unavailable[ci] = failures[ci].first().map(|f| f.1.clone());
            s.clear();
        }
        samples.push(s);
    }
    for _ in 0..opts.refine_rounds {
        if opts.refine == 0 {
            break;
        }
        let sigma = scatter.sigma(used, seeds.len());
        let mut fine: Vec<Vec<f64>> = Vec::new();
        for s in samples.iter_mut() {
            if s.is_empty() {
                fine.push(Vec::new());
                continue;
            }
            s.sort_by(|a, b| a.0.total_cmp(&b.0));
            let best = (0..s.len())
                .min_by(|&a, &b| chi2(m, &sigma, &s[a].1).total_cmp(&chi2(m, &sigma, &s[b].1)))
                .unwrap_or(0);
            let lo = s[best.saturating_sub(1)].0;
            let hi = s[(best + 1).min(s.len() - 1)].0;
            fine.push(if hi > lo {
                (1..=opts.refine)
                    .map(|i| lo + (hi - lo) * i as f64 / (opts.refine + 1) as f64)
                    .collect()
            } else {
                Vec::new()
            });
        }
        let configs: Vec<ModelConfig> = cands
            .iter()
            .zip(&fine)
            .flat_map(|((e, _, _), g)| g.iter().map(|&s| declared.with(*e, s)))
            .collect();
        let fine_y = run_means(sim, exec, &configs, &seeds, obs);
        runs += configs.len() * seeds.len();
        let mut k = 0;
        for (ci, f) in fine.iter().enumerate() {
            for &x in f {
                match &fine_y[k] {
                    Ok(y) => {
                        scatter.add(&y.1, seeds.len());
                        samples[ci].push((x, y.0.clone()))
                    }
                    Err(e) => failures[ci].push((x, e.clone())),
                }
                k += 1;
            }
        }
    }

    // the final σ, with the seed scatter pooled over every configuration run
    let sigma = scatter.sigma(used, seeds.len());
    let s_sim = scatter.sd();
    let chi2_0 = chi2(m, &sigma, &y0);
    let crit = Criterion::for_sample(n, 1);
    let ic_0 = crit.value(chi2_0, 0, n);

    let responses: Vec<ResponseCurve> = cands
        .iter()
        .zip(&samples)
        .filter(|(_, s)| !s.is_empty())
        .map(|((e, _, _), s)| ResponseCurve::from_samples(*e, obs, s))
        .collect();

    // 3–4. fit, admissibility
    let mut rows: Vec<CandidateRow> = Vec::new();
    for ((((e, adm, dom), s), unav), failed) in
        cands.iter().zip(samples).zip(unavailable).zip(failures)
    {
        let fit = match unav {
            Some(why) => Err(why),
            None => Ok(fit_strength(&Response::new(s), m, &sigma)),
        };
        rows.push(candidate_row(
            *e, adm, *dom, powder, fit, &failed, crit, ic_0, n,
        ));
    }

    let c = Concluding {
        sim_name: sim.name().into(),
        declared,
        targets: &tg,
        sigma,
        s_sim,
        y0,
        chi2_0,
        crit,
        ic_0,
        rows,
        runs,
        seeds: seeds.len(),
        seed_scatter_dof: scatter.dof,
        opts,
    };
    let mut rep = conclude(c, &mut |cfg: &ModelConfig| {
        run_means(sim, exec, std::slice::from_ref(cfg), &seeds, obs)
            .into_iter()
            .next()
            .unwrap_or_else(|| Err("no result".into()))
            .map(|y| y.0)
    })?;
    rep.responses = responses;
    explain_not_simulated(&mut rep, sim);
    Ok(rep)
}

/// One candidate's row from its strength fit (or why the simulator could not run it): the
/// admissibility check, pinning at a search limit, failed strengths.
#[allow(clippy::too_many_arguments)]
pub(crate) fn candidate_row(
    e: Effect,
    adm: &AdmissibleRange,
    dom: (f64, f64),
    powder: &super::model::PowderModel,
    fit: Result<StrengthFit, String>,
    failed: &[(f64, String)],
    crit: Criterion,
    ic_0: f64,
    n: usize,
) -> CandidateRow {
    let fit = match fit {
        Ok(f) => f,
        Err(why) => {
            return CandidateRow {
                effect: e,
                meaning: e.meaning().into(),
                strength_name: e.strength_name().into(),
                strength_unit: e.strength_unit().into(),
                declared_strength: e.declared_strength(powder),
                admissible: adm.clone(),
                search_domain: dom,
                fitted: f64::NAN,
                sigma: f64::NAN,
                ci68: (f64::NAN, f64::NAN),
                ci95: (f64::NAN, f64::NAN),
                chi2: f64::NAN,
                ic: f64::NAN,
                delta_ic: f64::NAN,
                status: Status::Unavailable,
                reason: format!("the simulator cannot run it: {why}"),
            }
        }
    };
    let a = crit.value(fit.chi2, 1, n);
    let mut reason = String::new();
    let mut status = Status::NotChosen;
    if let Err(why) = adm.check(fit.strength) {
        status = Status::Rejected;
        reason = if fit.pinned_high || fit.pinned_low {
            format!(
                "{why} (the fit is pinned at the search limit {:.4e}: the data ask for even more)",
                fit.strength
            )
        } else {
            why
        };
    } else if fit.pinned_high && dom.1 < adm.hi {
        status = Status::Rejected;
        reason = format!(
            "the fit is pinned at the search limit {:.4e} with chi2 still falling: the data ask for more than the physics can give below the admissible maximum ({})",
            fit.strength, adm.hi_reason
        );
    } else if fit.pinned_low && dom.0 > adm.lo {
        status = Status::Rejected;
        reason = format!(
            "the fit is pinned at the lower search limit {:.4e} with chi2 still falling",
            fit.strength
        );
    }
    if !failed.is_empty() {
        let list: Vec<String> = failed.iter().map(|(x, _)| format!("{x:.4e}")).collect();
        let note = format!(
            "the simulator failed at {} ({}): fitted on the other runs",
            list.join(", "),
            failed[0].1
        );
        reason = if reason.is_empty() {
            note
        } else {
            format!("{reason}; {note}")
        };
    }
    CandidateRow {
        effect: e,
        meaning: e.meaning().into(),
        strength_name: e.strength_name().into(),
        strength_unit: e.strength_unit().into(),
        declared_strength: e.declared_strength(powder),
        admissible: adm.clone(),
        search_domain: dom,
        fitted: fit.strength,
        sigma: fit.sigma(),
        ci68: fit.ci68,
        ci95: fit.ci95,
        chi2: fit.chi2,
        ic: a,
        delta_ic: ic_0 - a,
        status,
        reason,
    }
}

/// What the loop has found before the choice: everything [`conclude`] needs.
pub(crate) struct Concluding<'a> {
    pub sim_name: String,
    pub declared: &'a ModelConfig,
    pub targets: &'a Targets<'a>,
    pub sigma: Vec<f64>,
    pub s_sim: Vec<f64>,
    pub y0: Vec<f64>,
    pub chi2_0: f64,
    pub crit: Criterion,
    pub ic_0: f64,
    pub rows: Vec<CandidateRow>,
    pub runs: usize,
    /// seeds of the declared model and of the confirming rerun.
    pub seeds: usize,
    pub seed_scatter_dof: usize,
    pub opts: &'a LoopOptions,
}

/// Steps 5–6: the choice by the criterion, the confirming rerun (`rerun` gives the mean of
/// the observables over `seeds` runs of a configuration) and the report.
pub(crate) fn conclude(
    c: Concluding<'_>,
    rerun: &mut dyn FnMut(&ModelConfig) -> Result<Vec<f64>, String>,
) -> Result<LoopReport, String> {
    let Concluding {
        sim_name,
        declared,
        targets: tg,
        sigma,
        s_sim,
        y0,
        chi2_0,
        crit,
        ic_0,
        mut rows,
        mut runs,
        seeds,
        seed_scatter_dof,
        opts,
    } = c;
    let (used, m) = (&tg.used, &tg.m);
    let n = m.len();
    let powder = &declared.powder;
    // 5. choice by AICc
    let best = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.status == Status::NotChosen)
        .min_by(|a, b| a.1.ic.total_cmp(&b.1.ic))
        .map(|(i, _)| i);
    let mut chosen = None;
    let mut ambiguous_with = Vec::new();
    if let Some(i) = best {
        if rows[i].delta_ic >= opts.threshold {
            chosen = Some(i);
            let best_ic = rows[i].ic;
            for (j, r) in rows.iter_mut().enumerate() {
                if j == i {
                    continue;
                }
                if r.status == Status::NotChosen {
                    if r.ic - best_ic < 2.0 {
                        ambiguous_with.push(r.effect);
                        let why = format!(
                            "explains the residual almost as well ({} {:.2} above the chosen)",
                            crit.name(),
                            r.ic - best_ic
                        );
                        prepend(&mut r.reason, why);
                    } else {
                        prepend(
                            &mut r.reason,
                            format!(
                                "{} {:.2} above the chosen effect",
                                crit.name(),
                                r.ic - best_ic
                            ),
                        );
                    }
                }
            }
            rows[i].status = Status::Chosen;
            let why = format!(
                "lowest {}; beats the declared model by {:.2}",
                crit.name(),
                rows[i].delta_ic
            );
            prepend(&mut rows[i].reason, why);
        } else {
            for r in rows.iter_mut().filter(|r| r.status == Status::NotChosen) {
                let why = format!(
                    "beats the declared model by only {:.2} in {} (threshold {:.1})",
                    r.delta_ic,
                    crit.name(),
                    opts.threshold
                );
                prepend(&mut r.reason, why);
            }
        }
    }

    // 6. rerun with the effect added; kept only if it lowers χ² beyond the seed scatter
    let mut rerun_chi2 = None;
    let mut rerun_margin = None;
    let mut unconfirmed = None;
    let (y1, chi2_1, ic_1) = match chosen {
        Some(i) => {
            let cfg = declared.with(rows[i].effect, rows[i].fitted);
            let y1 = rerun(&cfg)
                .map_err(|e| format!("the rerun with {} could not be run: {e}", rows[i].effect))?;
            runs += seeds;
            let c = chi2(m, &sigma, &y1);
            let margin = 2.0
                * (chi2_noise(m, &sigma, &y0, &s_sim, seeds)
                    + chi2_noise(m, &sigma, &y1, &s_sim, seeds))
                .sqrt();
            rerun_chi2 = Some(c);
            rerun_margin = Some(margin);
            if chi2_0 - c > margin {
                (y1, c, crit.value(c, 1, n))
            } else {
                let why = format!(
                    "not confirmed: the rerun at the fitted strength gives chi2 {c:.2} against the declared model's {chi2_0:.2}, a drop of {:.2}, not more than the {margin:.2} the seed scatter can give",
                    chi2_0 - c
                );
                rows[i].status = Status::Rejected;
                prepend(&mut rows[i].reason, why);
                unconfirmed = Some(i);
                chosen = None;
                ambiguous_with.clear();
                (y0.clone(), chi2_0, ic_0)
            }
        }
        None => (y0.clone(), chi2_0, ic_0),
    };

    let observables: Vec<ObservableRow> = used
        .iter()
        .enumerate()
        .map(|(j, t)| {
            let o = t.observable;
            ObservableRow {
                observable: o,
                unit: o.display_unit().into(),
                measured: o.to_display(m[j]),
                uncertainty: o.to_display(sigma[j]),
                measurement_uncertainty: o.to_display(t.uncertainty),
                simulator_scatter: o.to_display(s_sim[j]),
                uncertainty_assumed: t.uncertainty_assumed,
                source: t.source.clone(),
                before: o.to_display(y0[j]),
                after: o.to_display(y1[j]),
                z_before: (m[j] - y0[j]) / sigma[j],
                z_after: (m[j] - y1[j]) / sigma[j],
            }
        })
        .collect();

    let p_before = chi2_survival(chi2_0, n);
    let p_after = if chosen.is_some() {
        chi2_survival(chi2_1, n.saturating_sub(1))
    } else {
        p_before
    };
    let fit_note = if p_after < 0.01 {
        if chosen.is_some() {
            format!(
                "; the remaining residual is still significant (p = {p_after:.1e}): the added effect does not explain all of it"
            )
        } else {
            format!("; but the residual is significant (p = {p_after:.1e}): the model lacks something none of the candidates supplies")
        }
    } else {
        String::new()
    };
    // candidates the simulator could not run were not compared: say so in the verdict
    let unavailable_names: Vec<&str> = rows
        .iter()
        .filter(|r| r.status == Status::Unavailable)
        .map(|r| r.effect.key())
        .collect();
    let not_compared = if unavailable_names.is_empty() {
        String::new()
    } else {
        format!(
            "; NOT compared: {} (the simulator could not run it), so the choice is among the other candidates only",
            unavailable_names.join(", ")
        )
    };
    let verdict = match chosen {
        Some(i) => {
            let r = &rows[i];
            let amb = if ambiguous_with.is_empty() {
                String::new()
            } else {
                let names: Vec<&str> = ambiguous_with.iter().map(|e| e.key()).collect();
                format!("; {} explain(s) the residual almost as well", names.join(", "))
            };
            let below = if r.ci95.1 < r.declared_strength {
                format!(
                    " (below the declared {:.4e}: the data ask for less of it than the declared model has)",
                    r.declared_strength
                )
            } else {
                String::new()
            };
            format!(
                "added {} at {} = {:.4e} {}{below} (1 sigma {:.2e}, 95 % [{:.4e}, {:.4e}]): chi2 {:.2} -> {:.2} over {} observables{}{}",
                r.effect,
                r.strength_name,
                r.fitted,
                r.strength_unit,
                r.sigma,
                r.ci95.0,
                r.ci95.1,
                chi2_0,
                chi2_1,
                n,
                amb,
                fit_note
            ) + &not_compared
        }
        None => (match unconfirmed {
            Some(i) => format!(
                "nothing added: the best candidate, {}, fitted at {} = {:.4e} {}, was not confirmed by its rerun (chi2 {:.2} -> {:.2}, within the seed scatter's {:.2}); the residual (chi2 {:.2} over {} observables) is unexplained{}",
                rows[i].effect,
                rows[i].strength_name,
                rows[i].fitted,
                rows[i].strength_unit,
                chi2_0,
                rerun_chi2.unwrap_or(f64::NAN),
                rerun_margin.unwrap_or(f64::NAN),
                chi2_0,
                n,
                fit_note
            ),
            None => format!(
                "nothing added: no admissible candidate beats the declared model by {:.1} in {} (chi2 {:.2} over {} observables){}",
                opts.threshold,
                crit.name(),
                chi2_0,
                n,
                fit_note
            ),
        }) + &not_compared,
    };

    let chosen_effect = chosen.map(|i| rows[i].effect);
    Ok(LoopReport {
        simulator: sim_name,
        powder: powder.name.clone(),
        seed: opts.seed,
        seeds: opts.seeds,
        runs,
        criterion: crit,
        criterion_note: crit.why(n),
        threshold_delta_ic: opts.threshold,
        observables,
        not_simulated: tg.not_simulated.clone(),
        not_simulated_reasons: Vec::new(),
        candidates: rows,
        chosen: chosen_effect,
        ambiguous_with,
        chi2_before: chi2_0,
        chi2_after: chi2_1,
        ic_before: ic_0,
        ic_after: ic_1,
        rerun_chi2,
        rerun_margin,
        n_observables: n,
        p_before,
        p_after,
        verdict,
        assumptions: powder.assumptions.clone(),
        synthetic: None,
        seed_scatter_dof,
        emulator: None,
        responses: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::measured::Kind;
    use crate::closure::model::PowderModel;
    use crate::closure::simulator::SerialExecutor;

    /// Packing density = 0.45 + 0.1 × friction strength ± a: seed k adds +a (even) or −a (odd)
    /// for the declared model, and ±2a at every friction strength above 0.5, so the seed sd of
    /// one run is a√2 (declared, low strengths) or 2a√2 (high strengths) exactly, for 2 seeds.
    struct Scattered {
        a: f64,
    }

    impl Simulator for Scattered {
        fn name(&self) -> &str {
            "scattered"
        }
        fn observables(&self) -> Vec<Observable> {
            vec![Observable::PackingDensity]
        }
        fn observe(&self, c: &ModelConfig, seed: u64) -> Result<Observables, String> {
            let s = c.strength(Effect::Friction).unwrap_or(0.0);
            let amp = if s > 0.5 { 2.0 * self.a } else { self.a };
            let sign = if seed % 2 == 0 { 1.0 } else { -1.0 };
            let mut o = Observables::new();
            o.set(Observable::PackingDensity, 0.45 + 0.1 * s + sign * amp);
            Ok(o)
        }
    }

    #[test]
    fn sigma_pools_the_seed_scatter_of_every_configuration() {
        let a = 0.004;
        let u = 0.01;
        let opts = LoopOptions {
            seeds: 2,
            seed: 1,
            points: 4,
            refine: 0,
            refine_rounds: 0,
            threshold: 4.0,
            candidates: vec![Effect::Friction],
            search: Vec::new(),
        };
        let declared = ModelConfig::declared(PowderModel::prep());
        let r = close_loop(
            &Scattered { a },
            &SerialExecutor,
            &declared,
            &r_target(u),
            None,
            &opts,
        )
        .unwrap();
        // friction grid (0.02, 1.5), 4 points: 0.02, 0.513, 1.007, 1.5 -> three above 0.5
        let high = 3.0;
        let low = 2.0; // the declared model and 0.02
                       // pooled over 5 configurations, 1 degree of freedom each: sd² = (low·2a² + high·8a²)/5
        let s2 = (low * 2.0 * a * a + high * 8.0 * a * a) / 5.0;
        assert_eq!(r.seed_scatter_dof, 5);
        let o = &r.observables[0];
        assert!(
            (o.simulator_scatter / 100.0 - s2.sqrt()).abs() < 1e-12,
            "{}",
            o.simulator_scatter
        );
        let sigma = (u * u + s2 / 2.0).sqrt();
        assert!(
            (o.uncertainty / 100.0 - sigma).abs() < 1e-12,
            "{}",
            o.uncertainty
        );
        // the declared model's own sd alone would have been a√2
        assert!(sigma > (u * u + a * a).sqrt() * 1.05);
        // one seed: no scatter in σ
        let r1 = close_loop(
            &Scattered { a },
            &SerialExecutor,
            &declared,
            &r_target(u),
            None,
            &LoopOptions {
                seeds: 1,
                ..opts.clone()
            },
        )
        .unwrap();
        assert_eq!(r1.seed_scatter_dof, 0);
        assert!((r1.observables[0].uncertainty / 100.0 - u).abs() < 1e-12);
    }

    /// A simulator that cannot run friction at all: the candidate is unavailable and the
    /// verdict says it was not compared.
    struct NoFriction;

    impl Simulator for NoFriction {
        fn name(&self) -> &str {
            "no friction"
        }
        fn observables(&self) -> Vec<Observable> {
            vec![Observable::PackingDensity]
        }
        fn observe(&self, c: &ModelConfig, _seed: u64) -> Result<Observables, String> {
            if c.strength(Effect::Friction).is_some() {
                return Err("overlap guard".into());
            }
            let mut o = Observables::new();
            o.set(
                Observable::PackingDensity,
                0.45 + c.strength(Effect::Shape).unwrap_or(0.0) * 0.05,
            );
            Ok(o)
        }
    }

    #[test]
    fn an_unavailable_candidate_is_named_in_the_verdict() {
        let opts = LoopOptions {
            seeds: 1,
            points: 3,
            refine: 0,
            refine_rounds: 0,
            candidates: vec![Effect::Friction, Effect::Shape],
            ..LoopOptions::default()
        };
        let r = close_loop(
            &NoFriction,
            &SerialExecutor,
            &ModelConfig::declared(PowderModel::prep()),
            &r_target(0.01),
            None,
            &opts,
        )
        .unwrap();
        let f = r
            .candidates
            .iter()
            .find(|c| c.effect == Effect::Friction)
            .unwrap();
        assert_eq!(f.status, Status::Unavailable);
        assert!(f.reason.contains("overlap guard"), "{}", f.reason);
        assert!(
            r.verdict.contains("NOT compared: friction"),
            "{}",
            r.verdict
        );
    }

    /// Packing density 0.45 + 0.1 × friction strength for the first `real_calls` runs, then
    /// 0.45 whatever the strength: an apparent effect that the confirming rerun does not show.
    struct Vanishing {
        real_calls: usize,
        calls: std::sync::atomic::AtomicUsize,
    }

    impl Simulator for Vanishing {
        fn name(&self) -> &str {
            "vanishing"
        }
        fn observables(&self) -> Vec<Observable> {
            vec![Observable::PackingDensity]
        }
        fn observe(&self, c: &ModelConfig, _seed: u64) -> Result<Observables, String> {
            let k = self.calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            let s = c.strength(Effect::Friction).unwrap_or(0.0);
            let mut o = Observables::new();
            let y = if k < self.real_calls {
                0.45 + 0.1 * s
            } else {
                0.45
            };
            o.set(Observable::PackingDensity, y);
            Ok(o)
        }
    }

    /// One observable: the AICc of one added effect is undefined (n − k − 1 = −1), so the loop
    /// ranks by BIC and says so; an effect whose rerun does not lower χ² is not added, and the
    /// verdict calls the residual unexplained; the same effect that the rerun confirms is added.
    #[test]
    fn few_observables_use_bic_and_an_unconfirmed_rerun_adds_nothing() {
        let opts = LoopOptions {
            seeds: 1,
            points: 4,
            refine: 0,
            refine_rounds: 0,
            candidates: vec![Effect::Friction],
            ..LoopOptions::default()
        };
        let declared = ModelConfig::declared(PowderModel::prep());
        // declared (1 run) + 4 grid points (4 runs) behave; the rerun (call 6) does not
        let sim = Vanishing {
            real_calls: 5,
            calls: Default::default(),
        };
        let r = close_loop(
            &sim,
            &SerialExecutor,
            &declared,
            &r_target(0.005),
            None,
            &opts,
        )
        .unwrap();
        assert_eq!(r.criterion, Criterion::Bic);
        assert!(
            r.criterion_note.contains("undefined"),
            "{}",
            r.criterion_note
        );
        // BIC of the declared model is its χ²; one effect costs ln 1 = 0 at n = 1
        assert!((r.ic_before - r.chi2_before).abs() < 1e-12);
        assert_eq!(r.chosen, None, "{}", r.verdict);
        let f = &r.candidates[0];
        assert_eq!(f.status, Status::Rejected);
        assert!(f.reason.contains("not confirmed"), "{}", f.reason);
        assert!(r.verdict.contains("unexplained"), "{}", r.verdict);
        assert_eq!(r.chi2_after, r.chi2_before);
        assert!(r.rerun_chi2.is_some());
        // the same loop with a rerun that shows the effect adds it
        let sim = Vanishing {
            real_calls: usize::MAX,
            calls: Default::default(),
        };
        let r = close_loop(
            &sim,
            &SerialExecutor,
            &declared,
            &r_target(0.005),
            None,
            &opts,
        )
        .unwrap();
        assert_eq!(r.chosen, Some(Effect::Friction), "{}", r.verdict);
        assert!(r.chi2_after < r.chi2_before);
        // three observables or more: AICc
        assert_eq!(Criterion::for_sample(3, 1), Criterion::Aicc);
    }

    /// A declared model without any van der Waals cohesion (A = 0) is valid.
    #[test]
    fn no_cohesion_is_a_valid_declared_model() {
        let mut p = PowderModel::prep();
        p.hamaker_j = 0.0;
        assert!(p.validate().is_ok());
        p.hamaker_j = -1e-20;
        assert!(p.validate().unwrap_err().contains("hamaker_j"));
    }

    fn r_target(u: f64) -> Vec<MeasuredValue> {
        vec![MeasuredValue {
            powder: "prep".into(),
            observable: Observable::PackingDensity,
            kind: Kind::Simulation,
            value: 0.48,
            uncertainty: u,
            uncertainty_assumed: true,
            uncertainty_reason: "test".into(),
            source: "test".into(),
        }]
    }
}
