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
//! The scenario is part of the checkpoint (its JSON): resuming with a different scenario, or a
//! checkpoint of another format version, is refused with a message naming the file.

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

/// The scenario as the checkpoint records it.
pub(crate) fn fingerprint(spec: &SpreadSpec) -> Result<String, String> {
    serde_json::to_string(spec).map_err(|e| format!("scenario: {e}"))
}

/// Reads a checkpoint and checks that it belongs to `spec`.
pub(crate) fn load(path: &Path, spec: &SpreadSpec) -> Result<Saved, String> {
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
    if saved.scenario_json != fingerprint(spec)? {
        return Err(format!(
            "{}: the checkpoint belongs to another scenario (preset, scale, seed or keys differ); resume with the flags and file that started the run",
            path.display()
        ));
    }
    Ok(saved)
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
