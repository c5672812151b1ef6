//! Checkpoints of a spreading run, so that a killed run resumes and loses nothing.
//!
//! A checkpoint holds the engine's state (`dem::checkpoint`, bit-identical resume), every
//! recorder of the run (`recorders::Recorders`: mass flow, contact force with the time series,
//! parcels, camera frames, avalanche angles, side frames, the VTK series, the end of the
//! travel), when the blade started and stopped with the settled pile's angle, the phase
//! (settle, spread, relax) and the step within it. It
//! is written atomically (a temporary file renamed over the old one) every `every_wall_s`
//! seconds of wall time, after a complete step and its measurements, so that whichever
//! checkpoint a run resumes from, the result equals the uninterrupted run's (tested by killing
//! a run: `tests/spread_resume.rs`). The wall time of the run adds the time before the kill.
//!
//! The resolved scenario is part of the checkpoint (its JSON). Resuming with a scenario whose
//! keys differ applies the keys that may change ([`CHANGEABLE`] at any point,
//! [`CHANGEABLE_BEFORE_SPREAD`] while the checkpoint is still in the settle phase) and names
//! them on stderr; any other changed key is refused with one line naming the file and the first
//! such key (never silently ignored). A checkpoint of another format version is refused too.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::electrostatics::Setup;
use super::recorders::Recorders;
use super::run::{BladeLog, Phase};
use super::SpreadSpec;

/// Format version of the checkpoint file; a file of another version is refused.
const FORMAT: u32 = 2;

/// Magic bytes at the start of a spreading checkpoint.
const MAGIC: &[u8; 8] = b"TSSPREAD";

/// Where and how often a run checkpoints, and whether it resumes.
#[derive(Debug, Clone)]
pub struct CheckpointPlan {
    /// The checkpoint file (written and, with `resume`, read).
    pub path: PathBuf,
    /// Wall-clock seconds between checkpoints.
    pub every_wall_s: f64,
    /// Resume from `path` (which must exist and match the scenario).
    pub resume: bool,
}

/// Everything a run needs to go on from where it was.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Saved {
    pub scenario_json: String,
    pub phase: Phase,
    /// Steps completed in `phase`.
    pub k: u64,
    pub wall_s: f64,
    pub world: Vec<u8>,
    pub setup: Option<Setup>,
    pub blade_log: BladeLog,
    pub rec: Option<Recorders>,
}

/// Keys a resumed run may change at any point: names and the settings of the measure phase,
/// which reads the final state and the recorders after the last step.
pub const CHANGEABLE: &[&str] = &[
    "name",
    "description",
    "measure.window_start_frac",
    "measure.window_end_frac",
    "measure.subwindows",
    "measure.height_cell_m",
    "measure.pore_depth_m",
    "measure.pore_min_cells",
    "measure.bond_threshold_n",
    "measure.regime_align_half_angle_deg",
    "measure.regime_deposition_half_angle_deg",
    "measure.regime_min_coherence",
    "measure.regime_still_fraction",
];

/// Keys a resumed run may change while its checkpoint is in the settle phase: the settle time
/// (the blade's start; not before the checkpoint's step), the frames and the samples of the
/// recorders, which are attached when the blade starts.
pub const CHANGEABLE_BEFORE_SPREAD: &[&str] = &[
    "domain.settle_time_s",
    "process.blade_start_s",
    "domain.frames",
    "domain.sample_interval_s",
    "measure.mass_flow_bin_s",
    "measure.profile_dz_m",
    "measure.roi_f_length_m",
    "measure.roi_f_height_m",
    "measure.piv_slab_m",
    "measure.piv_cell_m",
    "measure.piv_min_samples",
    "measure.avalanche_column_m",
];

/// The keys whose values differ between two scenarios' JSON, in key order, each with both
/// values (`null`: absent).
pub(crate) fn changed_keys(a: &str, b: &str) -> Result<Vec<(String, String, String)>, String> {
    use serde_json::Value;
    fn walk(path: &str, a: &Value, b: &Value, out: &mut Vec<(String, String, String)>) {
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    walk(
                        &p,
                        x.get(k).unwrap_or(&Value::Null),
                        y.get(k).unwrap_or(&Value::Null),
                        out,
                    );
                }
            }
            (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
                for (i, (u, v)) in x.iter().zip(y).enumerate() {
                    walk(&format!("{path}[{}]", i + 1), u, v, out);
                }
            }
            _ if a != b => out.push((path.to_string(), a.to_string(), b.to_string())),
            _ => {}
        }
    }
    let parse = |t: &str| serde_json::from_str::<Value>(t).map_err(|e| format!("scenario: {e}"));
    let mut out = Vec::new();
    walk("", &parse(a)?, &parse(b)?, &mut out);
    Ok(out)
}

/// The scenario as the checkpoint records it.
pub(crate) fn fingerprint(spec: &SpreadSpec) -> Result<String, String> {
    serde_json::to_string(spec).map_err(|e| format!("scenario: {e}"))
}

/// Reads a checkpoint and checks that it belongs to `spec`: the same scenario, or one whose
/// changed keys may change at the checkpoint's phase (returned as "key: old -> new").
pub(crate) fn load(path: &Path, spec: &SpreadSpec) -> Result<(Saved, Vec<String>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let head = MAGIC.len() + 4;
    if bytes.len() < head || &bytes[..MAGIC.len()] != MAGIC {
        return Err(format!(
            "{}: not a spreading checkpoint (written by `tribospread spread --checkpoint-every`)",
            path.display()
        ));
    }
    let mut v = [0u8; 4];
    v.copy_from_slice(&bytes[MAGIC.len()..head]);
    let v = u32::from_le_bytes(v);
    if v != FORMAT {
        return Err(format!(
            "{}: spreading checkpoint format {v}, this binary reads format {FORMAT}; rerun from the start",
            path.display()
        ));
    }
    let saved: Saved = postcard::from_bytes(&bytes[head..])
        .map_err(|e| format!("{}: damaged spreading checkpoint: {e}", path.display()))?;
    let now = fingerprint(spec)?;
    let mut applied = Vec::new();
    if saved.scenario_json != now {
        for (key, old, new) in changed_keys(&saved.scenario_json, &now)? {
            let before_spread = saved.phase <= Phase::Settle;
            let ok = CHANGEABLE.contains(&key.as_str())
                || (before_spread && CHANGEABLE_BEFORE_SPREAD.contains(&key.as_str()));
            if !ok {
                let when = if CHANGEABLE_BEFORE_SPREAD.contains(&key.as_str()) {
                    format!(
                        "can change only while the checkpoint is in the settle phase (it is in {})",
                        saved.phase.name()
                    )
                } else {
                    "cannot change on resume".to_string()
                };
                return Err(format!(
                    "{}: the checkpoint belongs to another scenario: key '{key}' is {old} there and {new} now, and {when}; resume with the scenario and flags that started the run, or start over",
                    path.display()
                ));
            }
            applied.push(format!("{key}: {old} -> {new}"));
        }
    }
    Ok((saved, applied))
}

/// Writes checkpoints at most every `every_wall_s` seconds.
pub(crate) struct Saver {
    plan: Option<CheckpointPlan>,
    scenario_json: String,
    last: Instant,
}

impl Saver {
    pub fn new(plan: Option<CheckpointPlan>, scenario_json: String) -> Saver {
        Saver {
            plan,
            scenario_json,
            last: Instant::now(),
        }
    }

    /// Checkpoints the run after step `k` of `phase` (`rec`: the recorders, once the blade has
    /// started).
    #[allow(clippy::too_many_arguments)]
    pub fn save_run(
        &mut self,
        phase: Phase,
        k: u64,
        wall_s: f64,
        world: &dem::prelude::World,
        setup: &Option<Setup>,
        blade_log: BladeLog,
        rec: Option<&Recorders>,
    ) -> Result<(), String> {
        let saved = Saved {
            scenario_json: self.scenario_json.clone(),
            phase,
            k,
            wall_s,
            world: dem::checkpoint::to_bytes(world)?,
            setup: setup.clone(),
            blade_log,
            rec: rec.cloned(),
        };
        self.save(&saved)
    }

    /// Whether a checkpoint is due (cheap: one clock read).
    pub fn due(&self) -> bool {
        self.plan
            .as_ref()
            .is_some_and(|p| self.last.elapsed().as_secs_f64() >= p.every_wall_s)
    }

    /// Writes `saved` atomically (temporary file, then rename).
    fn save(&mut self, saved: &Saved) -> Result<(), String> {
        let Some(plan) = &self.plan else {
            return Ok(());
        };
        let body = postcard::to_stdvec(saved).map_err(|e| format!("checkpoint: {e}"))?;
        let mut bytes = Vec::with_capacity(body.len() + 12);
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&FORMAT.to_le_bytes());
        bytes.extend_from_slice(&body);
        let tmp = plan.path.with_extension("tmp");
        std::fs::write(&tmp, &bytes).map_err(|e| format!("{}: {e}", tmp.display()))?;
        std::fs::rename(&tmp, &plan.path).map_err(|e| format!("{}: {e}", plan.path.display()))?;
        self.last = Instant::now();
        Ok(())
    }
}
