//! Synthetic "measurements" with an effect the declared model does not know: the test of the
//! loop. The simulator runs the declared model with a hidden effect at a known strength over
//! several seeds (seeds disjoint from the loop's own), and Gaussian noise at each observable's
//! stated uncertainty is added to the mean. The uncertainty attached to each synthetic value
//! is the stated one combined with the scatter of that mean over the measurement seeds. The
//! loop then starts from the declared model and must name the hidden effect and recover its
//! strength within its stated interval — or, for the control without a hidden effect, add
//! nothing.

use super::measured::{Kind, MeasuredSet, MeasuredValue};
use super::model::{EffectStrength, ModelConfig};
use super::observable::{Observable, Observables};
use super::rng::SplitMix64;
use super::simulator::{Executor, RunRequest, Simulator};

/// Offset between the loop's seeds and the seeds of the synthetic measurement.
pub const MEASUREMENT_SEED_OFFSET: u64 = 1_000_003;

/// The uncertainty of `o` for `powder`: the measured set's (any kind) or the default.
pub fn uncertainty_for(
    set: Option<&MeasuredSet>,
    powder: &str,
    o: Observable,
) -> (f64, bool, String) {
    if let Some(v) = set.and_then(|s| {
        s.values
            .iter()
            .find(|v| v.powder == powder && v.observable == o)
    }) {
        return (
            v.uncertainty,
            v.uncertainty_assumed,
            format!(
                "uncertainty of {} ({})",
                v.source,
                if v.kind == Kind::Experiment {
                    "experiment"
                } else {
                    "simulation"
                }
            ),
        );
    }
    (
        o.default_uncertainty(),
        true,
        "default uncertainty of the observable (the data hold none for this powder)".into(),
    )
}

/// Makes synthetic measured values of every observable the simulator produces.
pub fn synthetic_measurements(
    sim: &dyn Simulator,
    exec: &dyn Executor,
    declared: &ModelConfig,
    hidden: Option<EffectStrength>,
    uncertainties: Option<&MeasuredSet>,
    seeds: usize,
    seed: u64,
) -> Result<Vec<MeasuredValue>, String> {
    let cfg = match hidden {
        Some(h) => declared.with(h.effect, h.strength),
        None => declared.clone(),
    };
    let runs: Vec<RunRequest> = (0..seeds.max(1) as u64)
        .map(|k| RunRequest {
            config: cfg.clone(),
            seed: seed.wrapping_add(MEASUREMENT_SEED_OFFSET + k),
        })
        .collect();
    let mut sets = Vec::new();
    for r in exec.run(sim, &runs) {
        sets.push(r.map_err(|e| format!("synthetic measurement: {e}"))?);
    }
    let mean = Observables::mean(&sets);
    // the synthetic measurement carries the simulator's own seed scatter too
    let scatter = Observables::sd(&sets);
    let n_meas = sets.len() as f64;
    let label = match hidden {
        Some(h) => format!(
            "synthetic: declared model + hidden {} = {:e} {}",
            h.effect,
            h.strength,
            h.effect.strength_unit()
        ),
        None => "synthetic: declared model, no hidden effect (control)".into(),
    };
    let mut out = Vec::new();
    for o in sim.observables() {
        let Some(v) = mean.get(o) else { continue };
        let (u, assumed, why) = uncertainty_for(uncertainties, &declared.powder.name, o);
        let sd = scatter.get(o).unwrap_or(0.0);
        let mut rng = SplitMix64::derived(seed ^ 0x005E_ED0F_DA7A, o as u64 + 101);
        out.push(MeasuredValue {
            powder: declared.powder.name.clone(),
            observable: o,
            kind: Kind::Simulation,
            value: v + u * rng.normal(),
            // stated noise plus the scatter of the mean over the measurement seeds
            uncertainty: (u * u + sd * sd / n_meas).sqrt(),
            uncertainty_assumed: assumed,
            uncertainty_reason: why,
            source: label.clone(),
        });
    }
    Ok(out)
}
