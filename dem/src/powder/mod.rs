//! Real powders: size distributions, multi-sphere shapes from sphericity, clump geometry and
//! insertion.
//!
//! - [`psd`]: particle size distributions (truncated log-normal, tabulated), sampling.
//! - [`shape`]: silhouette sphericity ψ_S and roundness φ_R, the clump generator, shape
//!   distributions in ψ_S classes.
//! - [`clump`]: rigid multi-sphere templates with exact mass and inertia of overlapping spheres.
//! - [`insert`]: seeded rain insertion of bodies into a region without overlaps.
//! - [`preset`]: powder files (TOML) with the provenance of every value.
//! - [`templates`]: clump templates read from a file (member spheres, fractions).
//!
//! A [`Powder`] ties them together: a size distribution of volume-equivalent diameters and a
//! shape distribution, drawn independently for each particle (the paper gives no correlation
//! between size and shape), with one clump template per ψ_S class (the paper's Fig. 9c):
//!
//! ```
//! use dem::powder::{insert, Powder};
//! let powder = Powder::preset("prep").unwrap();
//! let library = powder.shape_library().unwrap();
//! let mut rng = dem::rng::seeded(1);
//! let draws = powder.draw_count(200, &mut rng);
//! let region = insert::Region { min: [0.0; 3], max: [2e-3, 1e-3, 1e-3] };
//! let bodies = insert::rain(&library.templates(), &draws, &insert::RainOptions::new(region), &mut rng).unwrap();
//! assert_eq!(bodies.bodies.len(), 200);
//! ```

pub mod clump;
pub mod insert;
mod numeric;
pub mod preset;
pub mod psd;
pub mod shape;
pub mod templates;

use clump::{ClumpError, ClumpTemplate};
use insert::BodyDraw;
use psd::{Basis, SizeDistribution};
use rand::{Rng, RngExt};
use shape::{
    GeneratedClump, GeneratorOptions, MajorAxis, ShapeClass, ShapeDistribution, ShapeMetrics,
};

/// A value taken as an assumption, with its reason (for reports).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Assumption {
    /// Where the value sits, e.g. `size.d50_um`.
    pub key: String,
    /// The value as written.
    pub value: String,
    pub reason: String,
}

/// A powder: density, size and shape distributions.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Powder {
    pub name: String,
    /// Particle density ρ (kg/m³).
    pub density: f64,
    /// Distribution of volume-equivalent diameters.
    pub size: SizeDistribution,
    /// The basis the size distribution was given on.
    pub size_basis: Basis,
    pub shape: ShapeDistribution,
    /// Options for generating the class clumps.
    #[serde(skip)]
    pub generator: GeneratorOptions,
    /// Measured elongated fraction stated in the file, if any.
    pub stated_elongated_fraction: Option<f64>,
    /// Every value marked `assumed = true`, with its reason.
    pub assumptions: Vec<Assumption>,
}

/// The clump of one ψ_S class.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ClassClump {
    pub class: ShapeClass,
    pub generated: GeneratedClump,
    /// The template at a volume-equivalent diameter of 1 m (scale it to each particle).
    pub template: ClumpTemplate,
    /// ψ_S and φ_R of the template's resting silhouette.
    pub achieved: ShapeMetrics,
}

/// One clump template per ψ_S class of a powder.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ShapeLibrary {
    pub classes: Vec<ClassClump>,
}

impl ShapeLibrary {
    /// The templates, indexed like the shape classes (what [`insert::rain`] takes).
    pub fn templates(&self) -> Vec<ClumpTemplate> {
        self.classes.iter().map(|c| c.template.clone()).collect()
    }
}

impl Powder {
    /// A bundled preset: `"ga"` or `"prep"` (data/powders/*.toml, compiled in).
    pub fn preset(name: &str) -> Result<Powder, String> {
        preset::bundled(name)
    }

    /// Generates the clump of every shape class (the same classes always give the same clumps).
    pub fn shape_library(&self) -> Result<ShapeLibrary, ClumpError> {
        let mut classes = Vec::with_capacity(self.shape.classes.len());
        for c in &self.shape.classes {
            let g = c.generate(&self.generator);
            let t = ClumpTemplate::new(&g.spheres, self.density)?.scaled_to_diameter(1.0);
            let achieved = t.shape(self.generator.major_axis);
            classes.push(ClassClump {
                class: c.clone(),
                generated: g,
                template: t,
                achieved,
            });
        }
        Ok(ShapeLibrary { classes })
    }

    /// The same powder with its shape distribution replaced by the templates of a file (see
    /// [`templates`]); the size distribution and density are kept.
    pub fn with_templates(&self, set: &templates::TemplateSet) -> Result<Powder, String> {
        let mut p = self.clone();
        p.shape = set.shape_distribution(self.generator.major_axis)?;
        p.stated_elongated_fraction = None;
        // the replaced shape classes' assumptions no longer apply
        p.assumptions.retain(|a| !a.key.starts_with("shape."));
        Ok(p)
    }

    /// The major-axis convention used for ψ_S.
    pub fn major_axis(&self) -> MajorAxis {
        self.generator.major_axis
    }

    /// One particle: a shape class (template index) and a diameter drawn by number.
    pub fn draw<R: Rng + ?Sized>(&self, rng: &mut R) -> BodyDraw {
        let u: f64 = rng.random();
        let template = self.shape.class_for(u);
        let diameter = self.size.sample(rng, Basis::Number);
        BodyDraw { template, diameter }
    }

    /// `n` particles.
    pub fn draw_count<R: Rng + ?Sized>(&self, n: usize, rng: &mut R) -> Vec<BodyDraw> {
        (0..n).map(|_| self.draw(rng)).collect()
    }

    /// Particles until their mass reaches `mass` (kg); the last one is kept if that brings the
    /// total closer to the target.
    pub fn draw_mass<R: Rng + ?Sized>(&self, mass: f64, rng: &mut R) -> Vec<BodyDraw> {
        let mut out = Vec::new();
        let mut total = 0.0;
        while total < mass {
            let d = self.draw(rng);
            let m = self.particle_mass(d.diameter);
            if total + m > mass && (total + m - mass) > (mass - total) {
                break;
            }
            total += m;
            out.push(d);
        }
        out
    }

    /// Mass of a particle of volume-equivalent diameter `d` (m): ρπd³/6 (kg).
    pub fn particle_mass(&self, d: f64) -> f64 {
        self.density * std::f64::consts::PI / 6.0 * d * d * d
    }

    /// Expected number of particles in a mass `m` (kg).
    pub fn expected_count(&self, mass: f64) -> f64 {
        mass / (self.density * self.size.mean_particle_volume())
    }
}

/// Statistics of a set of drawn particles, for reports.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SampleSummary {
    /// Number of particles.
    pub count: usize,
    /// D10, D50, D90 of the sample by number and weighted by volume (m).
    pub d_number_m: [f64; 3],
    pub d_volume_m: [f64; 3],
    /// The model's D-values on each basis (m).
    pub model_d_number_m: [f64; 3],
    pub model_d_volume_m: [f64; 3],
    /// Total mass of the sample (kg).
    pub mass_kg: f64,
    /// Share of particles whose clump's achieved ψ_S is below 0.9.
    pub elongated_fraction: f64,
    /// Particles per ψ_S class of width 0.1 (class k: [0.1k, 0.1(k+1))), by achieved ψ_S.
    pub psi_class_counts: [usize; 10],
    /// The same for the target ψ_S of the drawn class (what the shape distribution asks).
    pub psi_class_counts_target: [usize; 10],
    /// Mean number of member spheres per particle.
    pub spheres_per_particle: f64,
    /// Particles per library class (indexed like [`ShapeLibrary::classes`]).
    pub class_counts: Vec<usize>,
}

impl Powder {
    /// Summarises `draws` made from this powder with `library`'s clumps.
    pub fn summarise(&self, library: &ShapeLibrary, draws: &[BodyDraw]) -> SampleSummary {
        let ds: Vec<f64> = draws.iter().map(|d| d.diameter).collect();
        let mut counts = [0usize; 10];
        let mut counts_target = [0usize; 10];
        let mut elongated = 0usize;
        let mut members = 0usize;
        let mut class_counts = vec![0usize; library.classes.len()];
        for d in draws {
            class_counts[d.template] += 1;
            let c = &library.classes[d.template];
            counts[shape::class_index(c.achieved.sphericity)] += 1;
            counts_target[shape::class_index(c.class.target.sphericity)] += 1;
            if c.achieved.sphericity < shape::ELONGATED_BELOW {
                elongated += 1;
            }
            members += c.template.len();
        }
        let n = draws.len().max(1) as f64;
        SampleSummary {
            count: draws.len(),
            d_number_m: psd::sample_d_values(&ds, Basis::Number),
            d_volume_m: psd::sample_d_values(&ds, Basis::Volume),
            model_d_number_m: self.size.d_values(Basis::Number),
            model_d_volume_m: self.size.d_values(Basis::Volume),
            mass_kg: ds.iter().map(|&d| self.particle_mass(d)).sum(),
            elongated_fraction: elongated as f64 / n,
            psi_class_counts: counts,
            psi_class_counts_target: counts_target,
            spheres_per_particle: members as f64 / n,
            class_counts,
        }
    }
}
