//! Shape classes and the shape distribution of a powder.

use super::*;
use crate::powder::clump::Sphere;
use crate::powder::numeric::read_two_columns;

/// Width of the ψ_S classes (the paper's Fig. 9c builds its multi-sphere particles per 0.1 of ψ_S).
pub const CLASS_WIDTH: f64 = 0.1;
/// ψ_S below which a particle counts as elongated (the paper's §2.1).
pub const ELONGATED_BELOW: f64 = 0.9;

/// The ψ_S class index (0…9) of a sphericity: class k holds [0.1k, 0.1(k+1)); ψ_S = 1 belongs
/// to the top class.
pub fn class_index(psi: f64) -> usize {
    ((psi / CLASS_WIDTH + 1e-9).floor().max(0.0) as usize).min(9)
}

/// One ψ_S class of a shape distribution.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShapeClass {
    /// Lower and upper ψ_S bound of the class.
    pub psi_min: f64,
    pub psi_max: f64,
    /// Number fraction of particles in the class (normalised over the classes).
    pub weight: f64,
    /// Target ψ_S and φ_R of the class's clump.
    pub target: ShapeTarget,
    /// Build the clump from ψ_S alone, as a smooth chain of equal spheres ([`generate_smooth`]);
    /// `target.roundness` is then ignored (the paper builds its clumps by ψ_S and leaves surface
    /// irregularity to rolling friction).
    #[serde(default)]
    pub smooth: bool,
    /// A clump given as member spheres (a template file) instead of generated; `target` then
    /// holds the template's own resting-silhouette ψ_S and φ_R.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub template: Option<GivenTemplate>,
}

/// A clump template given by its member spheres (relative sizes: it is scaled to each
/// particle's volume-equivalent diameter).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GivenTemplate {
    pub name: String,
    /// Member spheres in the file's frame (m).
    pub spheres: Vec<Sphere>,
}

impl ShapeClass {
    /// The clump of this class.
    pub fn generate(&self, opts: &GeneratorOptions) -> GeneratedClump {
        if let Some(t) = &self.template {
            // the resting view of the template in its principal frame (as for generated clumps)
            let achieved = crate::powder::clump::ClumpTemplate::new(&t.spheres, 1.0)
                .map(|c| c.shape(opts.major_axis))
                .unwrap_or_else(|_| metrics_along(&t.spheres, [0.0, 0.0, 1.0], opts.major_axis));
            return GeneratedClump {
                family: ClumpFamily::Template(t.spheres.len()),
                parameters: Vec::new(),
                spheres: t.spheres.clone(),
                target: self.target,
                achieved,
            };
        }
        if self.smooth {
            generate_smooth(self.target.sphericity, opts)
        } else {
            generate(self.target, opts)
        }
    }
}

/// A shape distribution: number fractions of ψ_S classes, each with a target shape.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShapeDistribution {
    pub classes: Vec<ShapeClass>,
}

impl ShapeDistribution {
    /// All particles spherical.
    pub fn spheres() -> ShapeDistribution {
        ShapeDistribution {
            classes: vec![ShapeClass {
                psi_min: 0.9,
                psi_max: 1.0,
                weight: 1.0,
                target: ShapeTarget {
                    sphericity: 1.0,
                    roundness: 1.0,
                },
                smooth: false,
                template: None,
            }],
        }
    }

    /// Checks and normalises the class weights. Errors name the class (1-based).
    pub fn new(mut classes: Vec<ShapeClass>) -> Result<ShapeDistribution, String> {
        if classes.is_empty() {
            return Err("a shape distribution needs at least one class".into());
        }
        let mut total = 0.0;
        for (i, c) in classes.iter().enumerate() {
            let k = i + 1;
            if !(c.weight.is_finite() && c.weight >= 0.0) {
                return Err(format!(
                    "class {k}: weight {} is not a non-negative number",
                    c.weight
                ));
            }
            if !(c.psi_min >= 0.0 && c.psi_max <= 1.0 + 1e-12 && c.psi_min < c.psi_max) {
                return Err(format!(
                    "class {k}: ψ_S range [{}, {}] is not inside [0, 1]",
                    c.psi_min, c.psi_max
                ));
            }
            for (name, v) in [
                ("sphericity", c.target.sphericity),
                ("roundness", c.target.roundness),
            ] {
                if !(v > 0.0 && v <= 1.0) {
                    return Err(format!("class {k}: target {name} {v} is not in (0, 1]"));
                }
            }
            total += c.weight;
        }
        if !(total > 0.0) {
            return Err("the class weights sum to zero".into());
        }
        for c in classes.iter_mut() {
            c.weight /= total;
        }
        Ok(ShapeDistribution { classes })
    }

    /// Classes of width 0.1 from measured (ψ_S, φ_R) pairs: weight = share of the pairs, target
    /// = the class's mean ψ_S and mean φ_R.
    pub fn from_pairs(pairs: &[(f64, f64)]) -> Result<ShapeDistribution, String> {
        let mut acc = [(0usize, 0.0f64, 0.0f64); 10];
        for (i, &(psi, phi)) in pairs.iter().enumerate() {
            if !(psi > 0.0 && psi <= 1.0 && phi > 0.0 && phi <= 1.0) {
                return Err(format!(
                    "pair {}: (ψ_S, φ_R) = ({psi}, {phi}) is not in (0, 1]²",
                    i + 1
                ));
            }
            let k = class_index(psi);
            acc[k].0 += 1;
            acc[k].1 += psi;
            acc[k].2 += phi;
        }
        let classes = acc
            .iter()
            .enumerate()
            .filter(|(_, a)| a.0 > 0)
            .map(|(k, a)| ShapeClass {
                psi_min: k as f64 * CLASS_WIDTH,
                psi_max: (k + 1) as f64 * CLASS_WIDTH,
                weight: a.0 as f64,
                target: ShapeTarget {
                    sphericity: a.1 / a.0 as f64,
                    roundness: a.2 / a.0 as f64,
                },
                smooth: false,
                template: None,
            })
            .collect();
        ShapeDistribution::new(classes)
    }

    /// Reads measured (ψ_S, φ_R) pairs from a CSV file: two numeric columns, an optional header
    /// line, `#` comments. Errors name the file and line.
    pub fn read_pairs_csv(path: &std::path::Path) -> Result<Vec<(f64, f64)>, String> {
        let (_, pairs) = read_two_columns(path, "sphericity, roundness")?;
        for (i, &(a, b)) in pairs.iter().enumerate() {
            if !(a > 0.0 && a <= 1.0 && b > 0.0 && b <= 1.0) {
                return Err(format!(
                    "{}: pair {}: ({a}, {b}) is not in (0, 1]",
                    path.display(),
                    i + 1
                ));
            }
        }
        Ok(pairs)
    }

    /// Number fraction of elongated particles (class target ψ_S < 0.9).
    pub fn elongated_fraction(&self) -> f64 {
        self.classes
            .iter()
            .filter(|c| c.target.sphericity < ELONGATED_BELOW)
            .map(|c| c.weight)
            .sum()
    }

    /// The same classes with the elongated ones (target ψ_S < 0.9) re-weighted to a number
    /// fraction `f` ∈ [0, 1] and the others to 1 − f, each group keeping its internal
    /// proportions (a strength knob: "the GA shape mix with more or fewer elongated
    /// particles"). A distribution without round classes gains a sphere class when f < 1; one
    /// without elongated classes cannot be given any (error).
    pub fn with_elongated_fraction(&self, f: f64) -> Result<ShapeDistribution, String> {
        if !(0.0..=1.0).contains(&f) {
            return Err(format!("elongated fraction {f} is not in [0, 1]"));
        }
        let f0 = self.elongated_fraction();
        let mut classes = self.classes.clone();
        if f > 0.0 && f0 <= 0.0 {
            return Err(
                "the powder has no elongated class (ψ_S < 0.9) to give weight to; add one".into(),
            );
        }
        if f < 1.0 && f0 >= 1.0 {
            let mut round = ShapeDistribution::spheres().classes;
            round[0].weight = 0.0;
            classes.extend(round);
        }
        let round_total: f64 = classes
            .iter()
            .filter(|c| c.target.sphericity >= ELONGATED_BELOW)
            .map(|c| c.weight)
            .sum();
        let n_round = classes
            .iter()
            .filter(|c| c.target.sphericity >= ELONGATED_BELOW)
            .count();
        for c in classes.iter_mut() {
            if c.target.sphericity < ELONGATED_BELOW {
                c.weight *= f / f0;
            } else if round_total > 0.0 {
                c.weight *= (1.0 - f) / round_total;
            } else {
                c.weight = (1.0 - f) / n_round as f64;
            }
        }
        ShapeDistribution::new(classes)
    }

    /// Picks a class with probability equal to its weight, from a uniform number u ∈ [0, 1).
    pub fn class_for(&self, u: f64) -> usize {
        let mut acc = 0.0;
        for (i, c) in self.classes.iter().enumerate() {
            acc += c.weight;
            if u < acc {
                return i;
            }
        }
        self.classes.len() - 1
    }
}
