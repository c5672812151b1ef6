//! The sweep specification (TOML) and its expansion into an ordered list of runs.
//!
//! ```toml
//! simulator = "surrogate"   # "surrogate" (closed form) or "spread" (DEM, minutes per run)
//! scale = "quick"           # scale of the spread simulator
//! powder = "prep"           # a preset (ga, prep); or a [powder_model] table (see PowderModel)
//! seeds = 3                 # seeds per configuration: seed, seed+1, ...
//! seed = 1                  # base seed
//!
//! [grid]                    # Cartesian product of effect strengths (SI units of each effect)
//! friction = [0.23, 0.35, 0.5]
//! electrostatic_charge = [0.0, 1e-4]
//!
//! [candidates]              # the loop's candidate-response runs: `points` strengths evenly
//! effects = ["all"]         # over each effect's search domain
//! points = 9
//! ```
//!
//! Without `[grid]` and `[candidates]` a sweep runs the declared model over its seeds. The
//! run list is fixed by the spec alone, so a run's identity (index + hash of its request)
//! does not depend on what has already been computed.

use crate::closure::effect::Effect;
use crate::closure::model::{ModelConfig, PowderModel};
use crate::closure::rng::fnv1a64;
use crate::closure::simulator::RunRequest;
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    #[serde(default = "default_simulator")]
    simulator: String,
    #[serde(default = "default_scale")]
    scale: String,
    powder: Option<String>,
    powder_model: Option<PowderModel>,
    #[serde(default = "one")]
    seeds: usize,
    #[serde(default = "one_u64")]
    seed: u64,
    #[serde(default)]
    grid: BTreeMap<String, Vec<f64>>,
    candidates: Option<RawCandidates>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCandidates {
    effects: Vec<String>,
    #[serde(default = "nine")]
    points: usize,
}

fn default_simulator() -> String {
    "surrogate".into()
}
fn default_scale() -> String {
    "quick".into()
}
fn one() -> usize {
    1
}
fn one_u64() -> u64 {
    1
}
fn nine() -> usize {
    9
}

/// A parsed sweep.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    /// `surrogate` or `spread`.
    pub simulator: String,
    /// Scale of the `spread` simulator.
    pub scale: String,
    pub declared: ModelConfig,
    pub seeds: Vec<u64>,
    /// effect → strengths, in effect order.
    pub grid: Vec<(Effect, Vec<f64>)>,
    /// candidate effects and points per effect.
    pub candidates: Vec<Effect>,
    pub points: usize,
}

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedRun {
    pub index: usize,
    /// `{index:05}-{hash:016x}`: stable for the same spec.
    pub id: String,
    pub request: RunRequest,
    /// canonical JSON of the request (what the hash is of).
    pub request_json: String,
}

impl SweepSpec {
    /// Parses a spec; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<SweepSpec, String> {
        let raw: RawSpec = toml::from_str(text).map_err(|e| {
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
            format!("{file}: {line}{}", e.message())
        })?;
        if raw.simulator != "surrogate" && raw.simulator != "spread" {
            return Err(format!(
                "{file}: key simulator: unknown simulator \"{}\" (surrogate, spread)",
                raw.simulator
            ));
        }
        crate::spread::Scale::parse(&raw.scale).map_err(|e| format!("{file}: key scale: {e}"))?;
        let powder = match (raw.powder, raw.powder_model) {
            (Some(_), Some(_)) => {
                return Err(format!("{file}: give either powder = \"NAME\" or a [powder_model] table, not both"))
            }
            (Some(name), None) => PowderModel::preset(&name).ok_or_else(|| {
                format!("{file}: key powder: unknown preset \"{name}\" (ga, prep), or give a [powder_model] table")
            })?,
            (None, Some(p)) => p,
            (None, None) => return Err(format!("{file}: missing key powder (ga, prep) or a [powder_model] table")),
        };
        powder.validate().map_err(|e| format!("{file}: {e}"))?;
        if raw.seeds == 0 || raw.seeds > 10_000 {
            return Err(format!(
                "{file}: key seeds: must be between 1 and 10000, got {}",
                raw.seeds
            ));
        }
        let mut grid = Vec::new();
        for (key, values) in raw.grid {
            let e = Effect::from_key(&key).ok_or_else(|| {
                format!(
                    "{file}: [grid] key {key}: unknown effect (known: {})",
                    effect_list()
                )
            })?;
            if values.is_empty() {
                return Err(format!("{file}: [grid] key {key}: empty list of strengths"));
            }
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return Err(format!(
                    "{file}: [grid] key {key}: strength {v} is not finite"
                ));
            }
            grid.push((e, values));
        }
        grid.sort_by_key(|g| g.0);
        let (candidates, points) = match raw.candidates {
            None => (Vec::new(), 0),
            Some(c) => {
                let mut list = Vec::new();
                for name in &c.effects {
                    if name == "all" {
                        list.extend(Effect::ALL);
                    } else {
                        list.push(Effect::from_key(name).ok_or_else(|| {
                            format!("{file}: [candidates] key effects: unknown effect \"{name}\" (known: all, {})", effect_list())
                        })?);
                    }
                }
                if !(2..=1000).contains(&c.points) {
                    return Err(format!(
                        "{file}: [candidates] key points: must be between 2 and 1000, got {}",
                        c.points
                    ));
                }
                (list, c.points)
            }
        };
        let seeds = (0..raw.seeds as u64)
            .map(|k| raw.seed.wrapping_add(k))
            .collect();
        Ok(SweepSpec {
            simulator: raw.simulator,
            scale: raw.scale,
            declared: ModelConfig::declared(powder),
            seeds,
            grid,
            candidates,
            points,
        })
    }

    /// The ordered list of configurations (before seeds).
    pub fn configs(&self) -> Vec<ModelConfig> {
        let mut out = Vec::new();
        if self.grid.is_empty() && self.candidates.is_empty() {
            out.push(self.declared.clone());
        }
        if !self.grid.is_empty() {
            let mut combos: Vec<ModelConfig> = vec![self.declared.clone()];
            for (e, values) in &self.grid {
                combos = combos
                    .iter()
                    .flat_map(|c| values.iter().map(move |&v| c.with(*e, v)))
                    .collect();
            }
            out.extend(combos);
        }
        for &e in &self.candidates {
            let adm = e.admissible(&self.declared.powder, None);
            let (lo, hi) = e.search_domain(&adm);
            for i in 0..self.points {
                out.push(
                    self.declared
                        .with(e, lo + (hi - lo) * i as f64 / (self.points - 1) as f64),
                );
            }
        }
        out
    }

    /// Every run, in a fixed order: configurations × seeds.
    pub fn plan(&self) -> Vec<PlannedRun> {
        let mut runs = Vec::new();
        for c in self.configs() {
            for &seed in &self.seeds {
                let request = RunRequest {
                    config: c.clone(),
                    seed,
                };
                let request_json = serde_json::to_string(&request).unwrap_or_default();
                let index = runs.len();
                let id = format!("{index:05}-{:016x}", fnv1a64(request_json.as_bytes()));
                runs.push(PlannedRun {
                    index,
                    id,
                    request,
                    request_json,
                });
            }
        }
        runs
    }
}

fn effect_list() -> String {
    Effect::ALL
        .iter()
        .map(|e| e.key())
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_times_seeds_in_a_fixed_order() {
        let s = SweepSpec::parse(
            "powder = \"prep\"\nseeds = 2\nseed = 5\n[grid]\nshape = [0.0, 0.1]\nfriction = [0.2, 0.3, 0.4]\n",
            "s.toml",
        )
        .unwrap();
        let plan = s.plan();
        assert_eq!(plan.len(), 2 * 3 * 2);
        // effects are ordered friction before shape; seeds innermost
        assert_eq!(plan[0].request.config.strength(Effect::Friction), Some(0.2));
        assert_eq!(plan[0].request.config.strength(Effect::Shape), Some(0.0));
        assert_eq!(plan[1].request.seed, 6);
        assert_eq!(plan[2].request.config.strength(Effect::Shape), Some(0.1));
        // ids are stable
        assert_eq!(plan, s.plan());
        let ids: std::collections::BTreeSet<_> = plan.iter().map(|p| p.id.clone()).collect();
        assert_eq!(ids.len(), plan.len());
    }

    #[test]
    fn candidates_span_the_search_domain() {
        let s = SweepSpec::parse(
            "powder = \"ga\"\n[candidates]\neffects = [\"shape\"]\npoints = 5\n",
            "s.toml",
        )
        .unwrap();
        let c = s.configs();
        assert_eq!(c.len(), 5);
        assert_eq!(c[4].strength(Effect::Shape), Some(1.0));
    }

    #[test]
    fn bad_specs_name_the_key() {
        let e = SweepSpec::parse("powder = \"x\"", "s.toml").unwrap_err();
        assert!(e.contains("key powder") && e.contains("\"x\""), "{e}");
        let e =
            SweepSpec::parse("powder = \"ga\"\n[grid]\nwetness = [1.0]\n", "s.toml").unwrap_err();
        assert!(e.contains("[grid] key wetness"), "{e}");
        let e = SweepSpec::parse("powder = \"ga\"\nseedz = 3\n", "s.toml").unwrap_err();
        assert!(e.starts_with("s.toml: line 2"), "{e}");
        let e =
            SweepSpec::parse("powder = \"ga\"\nsimulator = \"lammps\"\n", "s.toml").unwrap_err();
        assert!(e.contains("key simulator"), "{e}");
    }
}
