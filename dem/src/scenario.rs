//! TOML scenarios and the materials library file.
//!
//! A scenario file describes one run: the particles (a bed read from a LAMMPS data file, or
//! spheres on a jittered lattice), the box, materials and their pair properties, the contact
//! model, walls, and the run length and outputs. The format is documented key by key in
//! docs/dem.md; every number is SI. Unknown keys are errors, and every error names the file and
//! the line/key.
//!
//! A materials library (data/materials.toml) holds materials and pair properties whose values
//! may carry their source: `density = { value = 7970.0, unit = "kg/m3", source = "paper Table 2" }`,
//! and `assumed = true` where the value is an assumption.

use crate::contact::{CohesionLimit, ContactModel, DampingLaw, RollingLaw, RollingStiffness};
use crate::material::{Material, PairProps};
use crate::neighbor::Domain;
use crate::vec3::Vec3;
use crate::walls::Wall;
use crate::world::{World, WorldBuilder};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A number, optionally with its unit, source and an `assumed` flag.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum Quantity {
    /// A bare number.
    Plain(f64),
    /// A number with provenance.
    Sourced {
        /// The value (SI).
        value: f64,
        /// Unit, for the reader.
        #[serde(default)]
        unit: Option<String>,
        /// Where the value comes from (e.g. "paper Table 2").
        #[serde(default)]
        source: Option<String>,
        /// True when the value is an assumption.
        #[serde(default)]
        assumed: bool,
    },
}

impl Quantity {
    /// The value.
    pub fn value(&self) -> f64 {
        match self {
            Quantity::Plain(v) => *v,
            Quantity::Sourced { value, .. } => *value,
        }
    }
    /// True when flagged as assumed.
    pub fn assumed(&self) -> bool {
        matches!(self, Quantity::Sourced { assumed: true, .. })
    }
}

/// A material entry of a library or scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialEntry {
    /// Density, kg/m³.
    pub density: Option<Quantity>,
    /// Physical Young's modulus, Pa.
    pub youngs_modulus: Option<Quantity>,
    /// Poisson's ratio.
    pub poisson: Option<Quantity>,
    /// Simulated (softened) Young's modulus, Pa.
    pub sim_youngs_modulus: Option<Quantity>,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
}

/// A pair entry of a library or scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairEntry {
    /// First material.
    pub a: String,
    /// Second material.
    pub b: String,
    /// Coefficient of restitution.
    pub restitution: Quantity,
    /// Sliding friction coefficient.
    pub sliding_friction: Quantity,
    /// Rolling friction coefficient.
    #[serde(default)]
    pub rolling_friction: Option<Quantity>,
    /// Surface energy, J/m² (DMT).
    #[serde(default)]
    pub surface_energy: Option<Quantity>,
    /// Cohesion law of the pair: "dmt", "sjkr" or "off" (default: `[contact] cohesion`).
    #[serde(default)]
    pub cohesion: Option<String>,
    /// SJKR cohesion energy density k_c, J/m³ (default: `[contact] cohesion_energy_density`).
    #[serde(default)]
    pub cohesion_energy_density: Option<Quantity>,
    /// How cohesion enters the Coulomb limit: "raise", "ignore" or "reduce" (default:
    /// `[contact] cohesion_limit`).
    #[serde(default)]
    pub cohesion_limit: Option<String>,
    /// Free text.
    #[serde(default)]
    pub note: Option<String>,
}

/// A pair's cohesion law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum CohesionLaw {
    Dmt,
    Sjkr,
    Off,
}

/// A `cohesion_limit` value.
fn cohesion_limit(name: &str) -> Result<CohesionLimit, String> {
    match name {
        "raise" => Ok(CohesionLimit::Raise),
        "ignore" => Ok(CohesionLimit::Ignore),
        "reduce" => Ok(CohesionLimit::Reduce),
        other => Err(format!(
            "cohesion_limit = \"{other}\" is not one of \"raise\", \"ignore\", \"reduce\""
        )),
    }
}

impl CohesionLaw {
    fn parse(name: &str) -> Result<Self, String> {
        match name {
            "dmt" => Ok(CohesionLaw::Dmt),
            "sjkr" => Ok(CohesionLaw::Sjkr),
            "off" | "none" => Ok(CohesionLaw::Off),
            other => Err(format!(
                "\"{other}\" is not one of \"dmt\", \"sjkr\", \"off\""
            )),
        }
    }
}

/// `[contact] cohesion`: a switch (true = "dmt", false = "off") or a law's name.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum CohesionKey {
    /// true: DMT, false: off.
    Switch(bool),
    /// "dmt", "sjkr" or "off".
    Law(String),
}

/// `[contact] rolling_stiffness`: a convention's name or a torque stiffness.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum RollingStiffnessKey {
    /// A torque stiffness K_r, N·m/rad.
    Torque(f64),
    /// "epsd" or "epsd2".
    Convention(String),
}

/// A materials library: named materials and pair properties.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialLibrary {
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Materials by name.
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialEntry>,
    /// Pair properties.
    #[serde(default)]
    pub pairs: Vec<PairEntry>,
}

fn toml_error(path: &Path, e: toml::de::Error, text: &str) -> String {
    let place = match e.span() {
        Some(sp) => {
            let line = text[..sp.start.min(text.len())].matches('\n').count() + 1;
            let col = sp.start
                - text[..sp.start.min(text.len())]
                    .rfind('\n')
                    .map(|p| p + 1)
                    .unwrap_or(0)
                + 1;
            format!("line {line}, column {col}: ")
        }
        None => String::new(),
    };
    format!("{}: {place}{}", path.display(), e.message())
}

impl MaterialLibrary {
    /// Reads a library file.
    pub fn load(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let lib: MaterialLibrary = toml::from_str(&text).map_err(|e| toml_error(path, e, &text))?;
        for (name, m) in &lib.materials {
            lib.material(name)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            let _ = m;
        }
        Ok(lib)
    }

    /// The material `name`, checked.
    pub fn material(&self, name: &str) -> Result<Material, String> {
        let m = self
            .materials
            .get(name)
            .ok_or_else(|| format!("unknown material `{name}`"))?;
        let need = |q: &Option<Quantity>, key: &str| -> Result<f64, String> {
            q.as_ref()
                .map(|q| q.value())
                .ok_or_else(|| format!("material `{name}`: missing key `{key}`"))
        };
        let mut mat = Material::new(
            name,
            need(&m.density, "density")?,
            need(&m.youngs_modulus, "youngs_modulus")?,
            need(&m.poisson, "poisson")?,
        );
        if let Some(q) = &m.sim_youngs_modulus {
            mat.sim_youngs_modulus = q.value();
        }
        mat.validate()?;
        Ok(mat)
    }

    /// Pair properties of materials `a` and `b` (either order), if listed.
    pub fn pair(&self, a: &str, b: &str) -> Option<PairProps> {
        self.pair_entry(a, b).map(|p| PairProps {
            restitution: p.restitution.value(),
            sliding_friction: p.sliding_friction.value(),
            rolling_friction: p
                .rolling_friction
                .as_ref()
                .map(|q| q.value())
                .unwrap_or(0.0),
            surface_energy: p.surface_energy.as_ref().map(|q| q.value()).unwrap_or(0.0),
        })
    }

    /// The entry of materials `a` and `b` (either order; the last one listed), if any.
    pub fn pair_entry(&self, a: &str, b: &str) -> Option<&PairEntry> {
        self.pairs
            .iter()
            .rev()
            .find(|p| (p.a == a && p.b == b) || (p.a == b && p.b == a))
    }
}

/// `[contact]` of a scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// "paper" (default), "exact" or "tsuji".
    #[serde(default)]
    pub damping: DampingLaw,
    /// Mindlin tangential spring (default true).
    #[serde(default = "yes")]
    pub tangential: bool,
    /// Tangential damping / normal damping (default 1).
    #[serde(default = "one")]
    pub tangential_damping_ratio: f64,
    /// "epsd" (default), "sds" or "off".
    #[serde(default = "epsd")]
    pub rolling: String,
    /// sds rolling spring, N/m.
    #[serde(default)]
    pub k_roll: Option<f64>,
    /// sds rolling dashpot, N·s/m.
    #[serde(default)]
    pub gamma_roll: Option<f64>,
    /// epsd rolling damping ratio (default 0.3).
    #[serde(default)]
    pub rolling_damping_ratio: Option<f64>,
    /// Marshall twisting (default false).
    #[serde(default)]
    pub twisting: bool,
    /// Cohesion law of every pair without its own `cohesion` key: true or "dmt" (default),
    /// "sjkr", false or "off".
    #[serde(default = "dmt")]
    pub cohesion: CohesionKey,
    /// SJKR cohesion energy density k_c of every "sjkr" pair without its own, J/m³.
    #[serde(default)]
    pub cohesion_energy_density: Option<f64>,
    /// How cohesion enters the Coulomb limit of every pair without its own key: "raise"
    /// (default), "ignore" or "reduce".
    #[serde(default)]
    pub cohesion_limit: Option<String>,
    /// EPSD rolling stiffness: "epsd" (default), "epsd2" or a torque stiffness in N·m/rad.
    #[serde(default)]
    pub rolling_stiffness: Option<RollingStiffnessKey>,
    /// How γ follows the softened modulus: "washino" (default, γ_sim = γ (E*_sim/E*)^(2/5),
    /// which keeps a bond's separation work) or "off" (the physical γ).
    #[serde(default)]
    pub cohesion_scaling: crate::contact::dmt::CohesionScaling,
    /// The mass a clump member shows the contact laws: "exact" (default, the contact point's
    /// effective mass 1/(1/M + (r×n)ᵀI⁻¹(r×n))) or "body" (the clump's mass, as LIGGGHTS).
    #[serde(default)]
    pub clump_mass: crate::rigid::contact_mass::ClumpMass,
    /// van der Waals term `[contact.vdw]` (off when absent).
    #[serde(default)]
    pub vdw: Option<VdwSpec>,
    /// Liquid-bridge term `[contact.capillary]` (off when absent).
    #[serde(default)]
    pub capillary: Option<crate::contact::capillary::Capillary>,
    /// Contact-potential attraction `[contact.contact_potential]` (off when absent).
    #[serde(default)]
    pub contact_potential: Option<crate::contact::contact_potential::ContactPotential>,
}

/// `[contact.vdw]`: the van der Waals term.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VdwSpec {
    /// Hamaker constant of every pair without an entry in `pairs`, J (default 1e-19).
    #[serde(default)]
    pub hamaker_j: Option<f64>,
    /// Minimum separation s0, m (default 0.4e-9).
    #[serde(default)]
    pub s0_m: Option<f64>,
    /// Cutoff gap, m (default 100e-9).
    #[serde(default)]
    pub s_max_m: Option<f64>,
    /// Rabinovich roughness `{ rms_m, wavelength_m }` (default smooth).
    #[serde(default)]
    pub roughness: Option<crate::laws::vdw::Roughness>,
    /// State that DMT γ and vdW both act on purpose (default false: refused).
    #[serde(default)]
    pub allow_double_count: bool,
    /// Per material pair: `{ a, b, hamaker_j }`.
    #[serde(default)]
    pub pairs: Vec<HamakerPair>,
}

/// One material pair's Hamaker constant.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HamakerPair {
    /// First material.
    pub a: String,
    /// Second material.
    pub b: String,
    /// Hamaker constant, J.
    pub hamaker_j: f64,
}

impl VdwSpec {
    /// The term for materials `names` (index = material id), checked.
    pub fn term(&self, names: &[String]) -> Result<crate::contact::vdw::Vdw, String> {
        let d = crate::laws::vdw::VanDerWaals::default();
        let law = crate::laws::vdw::VanDerWaals {
            hamaker_j: self.hamaker_j.unwrap_or(d.hamaker_j),
            s0_m: self.s0_m.unwrap_or(d.s0_m),
            s_max_m: self.s_max_m.unwrap_or(d.s_max_m),
            roughness: self.roughness,
        };
        law.validate().map_err(|e| format!("contact.vdw: {e}"))?;
        let mut t = crate::contact::vdw::Vdw::new(law);
        t.allow_double_count = self.allow_double_count;
        for (k, p) in self.pairs.iter().enumerate() {
            let idx = |m: &str| {
                names.iter().position(|n| n == m).ok_or_else(|| {
                    format!("contact.vdw.pairs[{k}]: material `{m}` is not used in this scenario")
                })
            };
            if !(p.hamaker_j.is_finite() && p.hamaker_j > 0.0) {
                return Err(format!(
                    "contact.vdw.pairs[{k}]: hamaker_j must be > 0 J, got {}",
                    p.hamaker_j
                ));
            }
            t.set_pair(
                names.len(),
                idx(&p.a)? as u16,
                idx(&p.b)? as u16,
                p.hamaker_j,
            );
        }
        if !self.pairs.is_empty() && t.n_materials != names.len() {
            t.set_pair(names.len(), 0, 0, f64::NAN);
        }
        Ok(t)
    }
}

fn yes() -> bool {
    true
}
fn one() -> f64 {
    1.0
}
fn epsd() -> String {
    "epsd".into()
}
fn dmt() -> CohesionKey {
    CohesionKey::Switch(true)
}

impl Default for ContactSpec {
    fn default() -> Self {
        ContactSpec {
            damping: DampingLaw::Paper,
            tangential: true,
            tangential_damping_ratio: 1.0,
            rolling: epsd(),
            k_roll: None,
            gamma_roll: None,
            rolling_damping_ratio: None,
            twisting: false,
            cohesion: dmt(),
            cohesion_energy_density: None,
            cohesion_limit: None,
            rolling_stiffness: None,
            cohesion_scaling: Default::default(),
            clump_mass: Default::default(),
            vdw: None,
            capillary: None,
            contact_potential: None,
        }
    }
}

impl ContactSpec {
    /// The contact model, checked.
    pub fn model(&self) -> Result<ContactModel, String> {
        let rolling = match self.rolling.as_str() {
            "off" | "none" => RollingLaw::Off,
            "epsd" => RollingLaw::Epsd {
                damping_ratio: self.rolling_damping_ratio.unwrap_or(0.3),
                stiffness: match &self.rolling_stiffness {
                    None => RollingStiffness::Epsd,
                    Some(RollingStiffnessKey::Convention(c)) => match c.as_str() {
                        "epsd" => RollingStiffness::Epsd,
                        "epsd2" => RollingStiffness::Epsd2,
                        other => return Err(format!(
                            "contact: rolling_stiffness = \"{other}\" is not one of \"epsd\", \"epsd2\" or a torque stiffness in N m/rad"
                        )),
                    },
                    Some(RollingStiffnessKey::Torque(k)) => {
                        if !(k.is_finite() && *k >= 0.0) {
                            return Err(format!(
                                "contact: rolling_stiffness must be >= 0 N m/rad, got {k}"
                            ));
                        }
                        RollingStiffness::Torque(*k)
                    }
                },
            },
            "sds" => {
                let k = self
                    .k_roll
                    .ok_or("contact: rolling = \"sds\" needs k_roll (N/m)")?;
                let g = self
                    .gamma_roll
                    .ok_or("contact: rolling = \"sds\" needs gamma_roll (N s/m)")?;
                if !(k >= 0.0 && g >= 0.0) {
                    return Err("contact: k_roll and gamma_roll must be >= 0".into());
                }
                RollingLaw::Sds {
                    k_roll: k,
                    gamma_roll: g,
                }
            }
            other => {
                return Err(format!(
                    "contact: rolling = \"{other}\" is not one of \"epsd\", \"sds\", \"off\""
                ))
            }
        };
        if !(self.tangential_damping_ratio >= 0.0) {
            return Err("contact: tangential_damping_ratio must be >= 0".into());
        }
        if self.rolling_stiffness.is_some() && !matches!(rolling, RollingLaw::Epsd { .. }) {
            return Err("contact: rolling_stiffness needs rolling = \"epsd\"".into());
        }
        if let Some(k) = self.cohesion_energy_density {
            if !(k.is_finite() && k >= 0.0) {
                return Err(format!(
                    "contact: cohesion_energy_density must be >= 0 J/m3, got {k}"
                ));
            }
        }
        Ok(ContactModel {
            damping: self.damping,
            tangential_damping_ratio: self.tangential_damping_ratio,
            tangential: self.tangential,
            rolling,
            twisting: self.twisting,
            cohesion: self.cohesion_law()? != CohesionLaw::Off,
            cohesion_scaling: self.cohesion_scaling,
            clump_mass: self.clump_mass,
            extra: Default::default(),
            cohesion_limit: crate::contact::CohesionLimits {
                default: match &self.cohesion_limit {
                    Some(name) => cohesion_limit(name).map_err(|e| format!("contact: {e}"))?,
                    None => CohesionLimit::default(),
                },
                pairs: Vec::new(),
            },
        })
    }

    /// The cohesion law of pairs without their own `cohesion` key.
    fn cohesion_law(&self) -> Result<CohesionLaw, String> {
        match &self.cohesion {
            CohesionKey::Switch(true) => Ok(CohesionLaw::Dmt),
            CohesionKey::Switch(false) => Ok(CohesionLaw::Off),
            CohesionKey::Law(name) => {
                CohesionLaw::parse(name).map_err(|e| format!("contact: cohesion = {e}"))
            }
        }
    }
}

/// `[[wall]]` of a scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// "plane", "blade", "cylinder" or "cone".
    pub kind: String,
    /// Name for outputs.
    #[serde(default)]
    pub name: Option<String>,
    /// Material name.
    pub material: String,
    /// plane: a point, m.
    #[serde(default)]
    pub point: Option<Vec3>,
    /// plane: inward normal.
    #[serde(default)]
    pub normal: Option<Vec3>,
    /// blade: lower corner at rest, m.
    #[serde(default)]
    pub lo: Option<Vec3>,
    /// blade: upper corner at rest, m.
    #[serde(default)]
    pub hi: Option<Vec3>,
    /// Velocity, m/s.
    #[serde(default)]
    pub velocity: Option<Vec3>,
    /// blade: start time of its motion, s (default 0); it holds still at `lo`, `hi` until then.
    #[serde(default)]
    pub start_s: Option<f64>,
    /// cylinder, cone: centre of the base circle, m.
    #[serde(default)]
    pub base: Option<Vec3>,
    /// cylinder, cone: axis from the base to the far end (normalised).
    #[serde(default)]
    pub axis: Option<Vec3>,
    /// cylinder, cone: length along the axis, m.
    #[serde(default)]
    pub length: Option<f64>,
    /// cylinder: radius, m.
    #[serde(default)]
    pub radius: Option<f64>,
    /// cone: radius at the base, m.
    #[serde(default)]
    pub radius_base: Option<f64>,
    /// cone: radius at the far end, m.
    #[serde(default)]
    pub radius_top: Option<f64>,
    /// cylinder, cone: angular velocity about the axis, rad/s (right-handed; default 0).
    #[serde(default)]
    pub spin: Option<f64>,
    /// Active window `[t_on_s, t_off_s]`: the wall acts for t_on ≤ t < t_off (default: always;
    /// a gate removed at t1 is `[0, t1]`; `t_off_s` may be `inf`).
    #[serde(default)]
    pub active: Option<[f64; 2]>,
}

/// `[bed]`: particles from a LAMMPS data file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BedSpec {
    /// Path of the data file, relative to the scenario file.
    pub file: PathBuf,
    /// Material of every atom.
    pub material: String,
    /// Periodic copies along x and y (default [1, 1]); the box grows accordingly.
    #[serde(default)]
    pub replicate: Option<[u32; 2]>,
}

/// `[lattice]`: spheres on a jittered simple-cubic lattice.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeSpec {
    /// Material of the spheres.
    pub material: String,
    /// Number of spheres.
    pub count: usize,
    /// Region lower corner, m.
    pub lo: Vec3,
    /// Region upper corner, m.
    pub hi: Vec3,
    /// Smallest radius, m.
    pub radius_min: f64,
    /// Largest radius, m (uniform by number between the two).
    pub radius_max: f64,
    /// Initial velocity, m/s.
    #[serde(default)]
    pub velocity: Option<Vec3>,
    /// Random velocity amplitude per component, m/s.
    #[serde(default)]
    pub velocity_jitter: Option<f64>,
}

/// `[powder]`: a powder (size and shape distributions) rain-inserted into a region, spheres and
/// rigid multi-sphere clumps mixed ([`crate::powder`], [`crate::powder::insert::rain`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowderSpec {
    /// A bundled powder: "ga" or "prep" (data/powders/).
    #[serde(default)]
    pub preset: Option<String>,
    /// A powder file (TOML, see docs/powders.md), relative to the scenario file.
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// Material of the particles (its density replaces the powder's).
    pub material: String,
    /// Number of particles (bodies) to insert.
    #[serde(default)]
    pub count: Option<usize>,
    /// Or the mass to insert, kg.
    #[serde(default)]
    pub mass_kg: Option<f64>,
    /// Insertion region, lower corner, m.
    pub lo: Vec3,
    /// Insertion region, upper corner, m (raised to hold the bodies at `fill_fraction`; the
    /// domain's top is raised with it when needed).
    pub hi: Vec3,
    /// Solid fraction of the rain, (0, 0.3] (default 0.15).
    #[serde(default)]
    pub fill_fraction: Option<f64>,
    /// Initial velocity of every body, m/s.
    #[serde(default)]
    pub velocity: Option<Vec3>,
    /// "powder" (default: the powder's shape distribution) or "spheres" (same sizes, all
    /// spheres: the P-size comparison).
    #[serde(default)]
    pub shape: Option<String>,
    /// Replace the powder's elongated fraction (ψ_S < 0.9), [0, 1]; see
    /// [`crate::powder::shape::ShapeDistribution::with_elongated_fraction`].
    #[serde(default)]
    pub elongated_fraction: Option<f64>,
}

/// `[domain]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// Lower corner, m.
    pub lo: Vec3,
    /// Upper corner, m.
    pub hi: Vec3,
    /// Periodic axes.
    #[serde(default)]
    pub periodic: [bool; 3],
}

/// `[output]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Write a CSV row every this many steps (0 = none; default steps/100).
    #[serde(default)]
    pub csv_every: Option<u64>,
    /// Write a VTK frame every this many steps (0 = only the final frame).
    #[serde(default)]
    pub vtk_every: Option<u64>,
    /// Write a checkpoint every this many steps (0 = only the final one).
    #[serde(default)]
    pub checkpoint_every: Option<u64>,
    /// Columns of series.csv (names from `output::CSV_COLUMNS`; default the first nine).
    #[serde(default)]
    pub csv_columns: Option<Vec<String>>,
    /// Append every contact's forces to pair_forces.csv every this many steps (0 = never,
    /// the default).
    #[serde(default)]
    pub pair_forces_every: Option<u64>,
    /// With `pair_forces_every`: also a VTK frame of the contacts (frames/pair_forces_*.vtp,
    /// collected by frames/pair_forces.pvd) at the same steps (default false).
    #[serde(default)]
    pub pair_forces_vtk: Option<bool>,
    /// Write the particles as a LAMMPS `read_data` file (particles.data) at the end of the run
    /// (default false).
    #[serde(default)]
    pub data_file: Option<bool>,
}

/// A scenario file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// "lammps_data" or "lattice".
    pub kind: String,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Number of steps.
    pub steps: u64,
    /// Time step, s (default 0.2 × Rayleigh time of the smallest particle).
    #[serde(default)]
    pub dt: Option<f64>,
    /// Verlet skin, m (default 0.2 × largest radius).
    #[serde(default)]
    pub skin: Option<f64>,
    /// Gravity, m/s² (default [0, 0, −9.81]).
    #[serde(default)]
    pub gravity: Option<Vec3>,
    /// Local (non-viscous, Cundall) damping coefficient of the kicks, 0 ≤ d < 1 (default 0;
    /// YADE's `NewtonIntegrator.damping`).
    #[serde(default)]
    pub local_damping: Option<f64>,
    /// Random seed (lattice jitter).
    #[serde(default)]
    pub seed: Option<u64>,
    /// Re-order particles every this many steps (default 1000; 0 = never).
    #[serde(default)]
    pub sort_every: Option<u64>,
    /// Overlap / radius that stops the run (default 0.2).
    #[serde(default)]
    pub max_overlap_fraction: Option<f64>,
    /// A materials library, relative to this file.
    #[serde(default)]
    pub materials_file: Option<PathBuf>,
    /// Materials defined or overridden here, by name.
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialEntry>,
    /// Pair properties defined or overridden here.
    #[serde(default)]
    pub pairs: Vec<PairEntry>,
    /// The box (lattice: required; lammps_data: from the file unless given).
    #[serde(default)]
    pub domain: Option<DomainSpec>,
    /// lammps_data: the bed.
    #[serde(default)]
    pub bed: Option<BedSpec>,
    /// lattice: the spheres.
    #[serde(default)]
    pub lattice: Option<LatticeSpec>,
    /// powder: the powder and its insertion.
    #[serde(default)]
    pub powder: Option<PowderSpec>,
    /// The contact model.
    #[serde(default)]
    pub contact: Option<ContactSpec>,
    /// Walls.
    #[serde(default)]
    pub wall: Vec<WallSpec>,
    /// Outputs.
    #[serde(default)]
    pub output: Option<OutputSpec>,
    /// Electrostatic field stage (off when absent).
    #[serde(default)]
    pub field: Option<crate::field::FieldSpec>,
    /// Triboelectric charge stage (off when absent).
    #[serde(default)]
    pub charge: Option<crate::charge::ChargeSpec>,
}

/// A loaded scenario: the world, ready to run, and what to run.
#[derive(Debug)]
pub struct Scenario {
    /// The world at step 0.
    pub world: World,
    /// Steps to run.
    pub steps: u64,
    /// CSV row interval.
    pub csv_every: u64,
    /// VTK frame interval (0 = final only).
    pub vtk_every: u64,
    /// Checkpoint interval (0 = final only).
    pub checkpoint_every: u64,
    /// Columns of the CSV series (indices into `output::CSV_COLUMNS`).
    pub csv_columns: Vec<usize>,
    /// Pair-force output interval, steps (0 = none).
    pub pair_forces_every: u64,
    /// Also VTK frames of the contacts at that interval.
    pub pair_forces_vtk: bool,
    /// Write a LAMMPS data file of the particles at the end of the run.
    pub data_file: bool,
    /// Description from the file.
    pub description: String,
}

/// Reads and builds a scenario; errors name the file and the key or line.
pub fn load(path: &Path) -> Result<Scenario, String> {
    load_with(path, |_, _| Ok(()))
}

/// [`load`], with `prepare` applied to the parsed file (and the directory relative paths
/// resolve against) before it is built: how the CLI resolves inputs it owns (`charge.from_json`).
pub fn load_with(
    path: &Path,
    prepare: impl FnOnce(&mut ScenarioFile, &Path) -> Result<(), String>,
) -> Result<Scenario, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut spec: ScenarioFile = toml::from_str(&text).map_err(|e| toml_error(path, e, &text))?;
    let base = path.parent().unwrap_or(Path::new("."));
    prepare(&mut spec, base).map_err(|e| format!("{}: {e}", path.display()))?;
    build(&spec, base).map_err(|e| format!("{}: {e}", path.display()))
}

/// Builds a scenario from its parsed file; relative paths resolve against `base`.
pub fn build(spec: &ScenarioFile, base: &Path) -> Result<Scenario, String> {
    let mut lib = match &spec.materials_file {
        Some(f) => MaterialLibrary::load(&base.join(f))?,
        None => MaterialLibrary::default(),
    };
    for (name, m) in &spec.materials {
        match lib.materials.get_mut(name) {
            Some(existing) => {
                // override given keys
                if m.density.is_some() {
                    existing.density = m.density.clone();
                }
                if m.youngs_modulus.is_some() {
                    existing.youngs_modulus = m.youngs_modulus.clone();
                }
                if m.poisson.is_some() {
                    existing.poisson = m.poisson.clone();
                }
                if m.sim_youngs_modulus.is_some() {
                    existing.sim_youngs_modulus = m.sim_youngs_modulus.clone();
                }
            }
            None => {
                lib.materials.insert(name.clone(), m.clone());
            }
        }
    }
    lib.pairs.extend(spec.pairs.iter().cloned());
    let contact = spec
        .contact
        .clone()
        .unwrap_or_default()
        .model()
        .map_err(|e| format!("key `contact`: {e}"))?;

    let mut names: Vec<String> = Vec::new();
    let mut index_of = |name: &str, b: &mut WorldBuilder, what: &str| -> Result<u16, String> {
        if let Some(k) = names.iter().position(|n| n == name) {
            return Ok(k as u16);
        }
        let m = lib.material(name).map_err(|e| format!("{what}: {e}"))?;
        names.push(name.to_string());
        Ok(b.material(m))
    };

    let mut domain = spec.domain.as_ref().map(|d| Domain {
        lo: d.lo,
        hi: d.hi,
        periodic: d.periodic,
    });
    let mut builder: WorldBuilder;
    match spec.kind.as_str() {
        "lammps_data" => {
            let bed = spec
                .bed
                .as_ref()
                .ok_or("kind = \"lammps_data\" needs a [bed] table")?;
            let file = base.join(&bed.file);
            let data = crate::lammps_data::read(&file)?;
            let rep = bed.replicate.unwrap_or([1, 1]);
            if rep[0] == 0 || rep[1] == 0 {
                return Err("bed.replicate: copies must be >= 1".into());
            }
            let l = [data.hi[0] - data.lo[0], data.hi[1] - data.lo[1]];
            let mut d = domain.clone().unwrap_or(Domain {
                lo: data.lo,
                hi: data.hi,
                periodic: [true, true, false],
            });
            d.hi[0] = d.lo[0] + l[0] * rep[0] as f64;
            d.hi[1] = d.lo[1] + l[1] * rep[1] as f64;
            domain = Some(d.clone());
            builder = WorldBuilder::new(d.clone());
            let m = index_of(&bed.material, &mut builder, "bed.material")?;
            let mut next_id = 0u64;
            for cx in 0..rep[0] {
                for cy in 0..rep[1] {
                    for a in &data.atoms {
                        let x = [a.x[0] + cx as f64 * l[0], a.x[1] + cy as f64 * l[1], a.x[2]];
                        next_id += 1;
                        let id = if rep == [1, 1] { a.id } else { next_id };
                        builder.sphere_full(id, m, x, a.v, a.omega, a.radius, a.density);
                    }
                }
            }
        }
        "lattice" => {
            let lat = spec
                .lattice
                .as_ref()
                .ok_or("kind = \"lattice\" needs a [lattice] table")?;
            let d = domain
                .clone()
                .ok_or("kind = \"lattice\" needs a [domain] table")?;
            builder = WorldBuilder::new(d);
            let m = index_of(&lat.material, &mut builder, "lattice.material")?;
            if !(lat.radius_min > 0.0 && lat.radius_max >= lat.radius_min) {
                return Err("lattice: need 0 < radius_min <= radius_max".into());
            }
            let spacing = 2.0 * lat.radius_max * 1.05;
            let dims: Vec<usize> = (0..3)
                .map(|k| (((lat.hi[k] - lat.lo[k]) / spacing).floor() as usize).max(0))
                .collect();
            let capacity = dims[0] * dims[1] * dims[2];
            if capacity < lat.count {
                return Err(format!(
                    "lattice: the region holds {capacity} sites of {spacing:.3e} m, fewer than count = {}",
                    lat.count
                ));
            }
            let mut rng = crate::rng::seeded(spec.seed.unwrap_or(1));
            let mut unit = || rand::RngExt::random::<f64>(&mut rng);
            let v0 = lat.velocity.unwrap_or([0.0; 3]);
            let vj = lat.velocity_jitter.unwrap_or(0.0);
            let mut placed = 0;
            'fill: for k in 0..dims[2] {
                for j in 0..dims[1] {
                    for i in 0..dims[0] {
                        if placed == lat.count {
                            break 'fill;
                        }
                        let r = lat.radius_min + (lat.radius_max - lat.radius_min) * unit();
                        let slack = 0.5 * spacing - r;
                        let x = [
                            lat.lo[0]
                                + (i as f64 + 0.5) * spacing
                                + slack * (2.0 * unit() - 1.0) * 0.9,
                            lat.lo[1]
                                + (j as f64 + 0.5) * spacing
                                + slack * (2.0 * unit() - 1.0) * 0.9,
                            lat.lo[2]
                                + (k as f64 + 0.5) * spacing
                                + slack * (2.0 * unit() - 1.0) * 0.9,
                        ];
                        let v = [
                            v0[0] + vj * (2.0 * unit() - 1.0),
                            v0[1] + vj * (2.0 * unit() - 1.0),
                            v0[2] + vj * (2.0 * unit() - 1.0),
                        ];
                        builder.sphere_with(m, x, v, [0.0; 3], r);
                        placed += 1;
                    }
                }
            }
        }
        "powder" => {
            let ps = spec
                .powder
                .as_ref()
                .ok_or("kind = \"powder\" needs a [powder] table")?;
            let mut d = domain
                .clone()
                .ok_or("kind = \"powder\" needs a [domain] table")?;
            let placed = insert_powder(ps, base, spec.seed.unwrap_or(1))?;
            if placed.0.region.max[2] > d.hi[2] && !d.periodic[2] {
                d.hi[2] = placed.0.region.max[2] + 0.05 * (d.hi[2] - d.lo[2]);
            }
            builder = WorldBuilder::new(d.clone());
            domain = Some(d);
            let m = index_of(&ps.material, &mut builder, "powder.material")?;
            builder.insertion(m, &placed.0, &placed.1);
        }
        other => {
            return Err(format!(
                "key `kind`: \"{other}\" is not one of \"lammps_data\", \"lattice\", \"powder\""
            ))
        }
    }
    let _ = domain;
    for (w_i, w) in spec.wall.iter().enumerate() {
        let what = format!("wall[{w_i}]");
        let m = index_of(&w.material, &mut builder, &format!("{what}.material"))?;
        let name = w.name.clone().unwrap_or_else(|| format!("{}{w_i}", w.kind));
        let round = [
            ("base", w.base.is_some()),
            ("axis", w.axis.is_some()),
            ("length", w.length.is_some()),
            ("radius", w.radius.is_some()),
            ("radius_base", w.radius_base.is_some()),
            ("radius_top", w.radius_top.is_some()),
            ("spin", w.spin.is_some()),
        ];
        if matches!(w.kind.as_str(), "plane" | "blade") {
            if let Some((k, _)) = round.iter().find(|(_, set)| *set) {
                return Err(format!(
                    "{what}.{k}: only a cylinder or a cone takes `{k}` (this wall is a {})",
                    w.kind
                ));
            }
        }
        let wall = match w.kind.as_str() {
            "plane" => {
                let p = w.point.ok_or(format!("{what}: a plane needs `point`"))?;
                let n = w.normal.ok_or(format!("{what}: a plane needs `normal`"))?;
                if crate::vec3::norm(n) == 0.0 {
                    return Err(format!("{what}: `normal` must not be zero"));
                }
                if w.start_s.is_some() {
                    return Err(format!(
                        "{what}.start_s: only a blade has a start time (a plane moves from t = 0)"
                    ));
                }
                let mut wl = Wall::plane(&name, p, n, m);
                if let (Some(v), crate::walls::WallShape::Plane(pl)) = (w.velocity, &mut wl.shape) {
                    pl.velocity = v;
                }
                wl
            }
            "blade" => {
                let lo = w.lo.ok_or(format!("{what}: a blade needs `lo`"))?;
                let hi = w.hi.ok_or(format!("{what}: a blade needs `hi`"))?;
                if (0..3).any(|k| hi[k] < lo[k]) {
                    return Err(format!("{what}: `hi` must be >= `lo` on every axis"));
                }
                let t_s = w.start_s.unwrap_or(0.0);
                if !(t_s.is_finite() && t_s >= 0.0) {
                    return Err(format!("{what}.start_s: must be >= 0 s, got {t_s}"));
                }
                Wall::blade(&name, lo, hi, w.velocity.unwrap_or([0.0; 3]), m).starting_at(t_s)
            }
            "cylinder" | "cone" => {
                let base = w.base.ok_or(format!("{what}: a {} needs `base`", w.kind))?;
                let axis = w.axis.ok_or(format!("{what}: a {} needs `axis`", w.kind))?;
                if crate::vec3::norm(axis) == 0.0 {
                    return Err(format!("{what}: `axis` must not be zero"));
                }
                let length = w.length.ok_or(format!("{what}: a {} needs `length`", w.kind))?;
                let (r0, r1) = if w.kind == "cylinder" {
                    if w.radius_base.is_some() || w.radius_top.is_some() {
                        return Err(format!(
                            "{what}: a cylinder takes `radius` (`radius_base`, `radius_top`: a cone)"
                        ));
                    }
                    let r = w.radius.ok_or(format!("{what}: a cylinder needs `radius`"))?;
                    (r, r)
                } else {
                    if w.radius.is_some() {
                        return Err(format!(
                            "{what}: a cone takes `radius_base` and `radius_top` (`radius`: a cylinder)"
                        ));
                    }
                    (
                        w.radius_base.ok_or(format!("{what}: a cone needs `radius_base`"))?,
                        w.radius_top.ok_or(format!("{what}: a cone needs `radius_top`"))?,
                    )
                };
                if w.velocity.is_some() || w.start_s.is_some() {
                    return Err(format!(
                        "{what}: a {} does not translate (`spin` sets its rotation)",
                        w.kind
                    ));
                }
                let wl = Wall::cone(&name, base, axis, length, r0, r1, m)
                    .spinning(w.spin.unwrap_or(0.0));
                if let crate::walls::WallShape::Cone(c) = &wl.shape {
                    c.validate().map_err(|e| format!("{what}: {e}"))?;
                }
                wl
            }
            other => {
                return Err(format!(
                    "{what}.kind: \"{other}\" is not one of \"plane\", \"blade\", \"cylinder\", \"cone\""
                ))
            }
        };
        let wall = match w.active {
            None => wall,
            Some([on, off]) => {
                if on.is_nan() || off.is_nan() || on == f64::INFINITY || on >= off {
                    return Err(format!(
                        "{what}.active: need [t_on_s, t_off_s] with t_on_s < t_off_s, got [{on}, {off}]"
                    ));
                }
                wall.active_during(on, off)
            }
        };
        builder.wall(wall);
    }
    // pair properties of every material pair in use, with each pair's cohesion law
    let mut contact = contact;
    let cs = spec.contact.clone().unwrap_or_default();
    let default_law = cs.cohesion_law()?;
    let n = names.len();
    let mut sjkr = crate::contact::sjkr::Sjkr::new(0.0);
    let mut any_sjkr = false;
    for a in 0..n {
        for b in a..n {
            let (Some(e), Some(mut p)) = (
                lib.pair_entry(&names[a], &names[b]),
                lib.pair(&names[a], &names[b]),
            ) else {
                continue;
            };
            let what = format!("pairs `{}` – `{}`", names[a], names[b]);
            let law = match &e.cohesion {
                Some(name) => {
                    CohesionLaw::parse(name).map_err(|m| format!("{what}: cohesion = {m}"))?
                }
                None => default_law,
            };
            let k_own = e.cohesion_energy_density.as_ref().map(|q| q.value());
            match law {
                CohesionLaw::Sjkr => {
                    let k = k_own.or(cs.cohesion_energy_density).ok_or(format!(
                        "{what}: cohesion = \"sjkr\" needs cohesion_energy_density (J/m3), here or in [contact]"
                    ))?;
                    if !(k.is_finite() && k >= 0.0) {
                        return Err(format!(
                            "{what}: cohesion_energy_density must be >= 0 J/m3, got {k}"
                        ));
                    }
                    sjkr.set_pair(n, a as u16, b as u16, k);
                    any_sjkr = true;
                    p.surface_energy = 0.0;
                }
                CohesionLaw::Dmt | CohesionLaw::Off => {
                    if k_own.is_some() {
                        return Err(format!(
                            "{what}: cohesion_energy_density needs cohesion = \"sjkr\""
                        ));
                    }
                    if law == CohesionLaw::Off {
                        p.surface_energy = 0.0;
                    } else {
                        contact.cohesion = true;
                    }
                }
            }
            if let Some(name) = &e.cohesion_limit {
                let l = cohesion_limit(name).map_err(|m| format!("{what}: {m}"))?;
                contact.cohesion_limit.pairs.push((a as u16, b as u16, l));
            }
            builder.pair(a as u16, b as u16, p);
        }
    }
    if any_sjkr {
        contact.extra.sjkr = Some(sjkr);
    }
    if let Some(v) = &cs.vdw {
        contact.extra.vdw = Some(v.term(&names)?);
    }
    contact.extra.capillary = cs.capillary;
    contact.extra.contact_potential = cs.contact_potential;
    // every switched-on term checks its parameters (the registry's ContactTerm::validate)
    contact.validate()?;
    builder.model(contact);
    builder.dt(spec.dt).skin(spec.skin);
    if let Some(d) = spec.local_damping {
        builder.local_damping(d);
    }
    if let Some(g) = spec.gravity {
        builder.gravity(g);
    }
    if let Some(s) = spec.sort_every {
        builder.sort_every(s);
    }
    if let Some(f) = spec.max_overlap_fraction {
        if !(f > 0.0) {
            return Err(format!("max_overlap_fraction must be > 0, got {f}"));
        }
        builder.max_overlap_fraction(f);
    }
    if spec.steps == 0 {
        return Err("key `steps` must be >= 1".into());
    }
    let mut world = builder.build()?;
    if let Some(c) = &spec.charge {
        let walls: Vec<String> = world.walls.iter().map(|w| w.name.clone()).collect();
        let setup = c.resolve(&walls)?;
        world.set_initial_charge(
            setup.initial_q_per_m,
            setup.initial_bipolar,
            setup.initial_seed,
        );
        world.enable_charge(setup.model)?;
    }
    if let Some(f) = &spec.field {
        world.enable_field(f.clone())?;
    }
    let out = spec.output.clone().unwrap_or(OutputSpec {
        csv_every: None,
        vtk_every: None,
        checkpoint_every: None,
        csv_columns: None,
        pair_forces_every: None,
        pair_forces_vtk: None,
        data_file: None,
    });
    if out.pair_forces_vtk == Some(true) && out.pair_forces_every.unwrap_or(0) == 0 {
        return Err("key `output.pair_forces_vtk`: needs `pair_forces_every` >= 1".into());
    }
    let csv_columns = match &out.csv_columns {
        Some(names) => crate::output::csv_column_indices(names)
            .map_err(|e| format!("key `output.csv_columns`: {e}"))?,
        None => (0..9).collect(),
    };
    Ok(Scenario {
        world,
        steps: spec.steps,
        csv_every: out.csv_every.unwrap_or((spec.steps / 100).max(1)),
        vtk_every: out.vtk_every.unwrap_or(0),
        checkpoint_every: out.checkpoint_every.unwrap_or(0),
        csv_columns,
        pair_forces_every: out.pair_forces_every.unwrap_or(0),
        pair_forces_vtk: out.pair_forces_vtk.unwrap_or(false),
        data_file: out.data_file.unwrap_or(false),
        description: spec.description.clone().unwrap_or_default(),
    })
}

/// Draws and rain-inserts the bodies of a `[powder]` table; returns the insertion and the
/// templates it used. Errors name the key.
fn insert_powder(
    ps: &PowderSpec,
    base: &Path,
    seed: u64,
) -> Result<
    (
        crate::powder::insert::Insertion,
        Vec<crate::powder::clump::ClumpTemplate>,
    ),
    String,
> {
    use crate::powder::{insert, preset, shape::ShapeDistribution, Powder};
    let mut powder: Powder = match (&ps.preset, &ps.file) {
        (Some(p), None) => Powder::preset(p).map_err(|e| format!("key `powder.preset`: {e}"))?,
        (None, Some(f)) => {
            preset::load(&base.join(f)).map_err(|e| format!("key `powder.file`: {e}"))?
        }
        _ => return Err("[powder]: give exactly one of `preset` and `file`".into()),
    };
    match ps.shape.as_deref().unwrap_or("powder") {
        "powder" => {}
        "spheres" => powder.shape = ShapeDistribution::spheres(),
        other => {
            return Err(format!(
                "key `powder.shape`: \"{other}\" is not one of \"powder\", \"spheres\""
            ))
        }
    }
    if let Some(f) = ps.elongated_fraction {
        powder.shape = powder
            .shape
            .with_elongated_fraction(f)
            .map_err(|e| format!("key `powder.elongated_fraction`: {e}"))?;
    }
    let library = powder
        .shape_library()
        .map_err(|e| format!("[powder]: clump generation failed: {e}"))?;
    let templates = library.templates();
    let mut rng = crate::rng::seeded(seed);
    let draws = match (ps.count, ps.mass_kg) {
        (Some(n), None) if n > 0 => powder.draw_count(n, &mut rng),
        (None, Some(m)) if m.is_finite() && m > 0.0 => powder.draw_mass(m, &mut rng),
        _ => return Err("[powder]: give exactly one of `count` (>= 1) and `mass_kg` (> 0)".into()),
    };
    let mut opts = insert::RainOptions::new(insert::Region {
        min: ps.lo,
        max: ps.hi,
    });
    if let Some(f) = ps.fill_fraction {
        opts.fill_fraction = f;
    }
    if let Some(v) = ps.velocity {
        opts.velocity = v;
    }
    let placed =
        insert::rain(&templates, &draws, &opts, &mut rng).map_err(|e| format!("[powder]: {e}"))?;
    if !placed.not_placed.is_empty() {
        return Err(format!(
            "[powder]: {} of {} bodies found no room in the region (lo {:?}, hi {:?} m); enlarge it or lower `fill_fraction`",
            placed.not_placed.len(),
            draws.len(),
            ps.lo,
            ps.hi
        ));
    }
    Ok((placed, templates))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn lattice_scenario_builds_and_errors_name_the_key() {
        let dir = std::env::temp_dir().join(format!("dem-scn-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = r#"
kind = "lattice"
steps = 10
[domain]
lo = [0.0, 0.0, 0.0]
hi = [1e-3, 1e-3, 2e-3]
periodic = [true, true, false]
[materials.steel]
density = { value = 7970.0, unit = "kg/m3", source = "paper Table 2" }
youngs_modulus = 193e9
poisson = 0.265
sim_youngs_modulus = 193e6
[[pairs]]
a = "steel"
b = "steel"
restitution = 0.3
sliding_friction = 0.4
[lattice]
material = "steel"
count = 20
lo = [0.0, 0.0, 0.0]
hi = [1e-3, 1e-3, 2e-3]
radius_min = 20e-6
radius_max = 40e-6
[[wall]]
kind = "plane"
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;
        let p = write(&dir, "good.toml", good);
        let s = load(&p).unwrap();
        assert_eq!(s.world.spheres.len(), 20);
        let bad = good.replace("count = 20", "count = 20\nradius = 3");
        let e = load(&write(&dir, "bad.toml", &bad)).unwrap_err();
        assert!(
            e.contains("bad.toml") && e.contains("line") && e.contains("radius"),
            "{e}"
        );
        let bad2 = good.replace("restitution = 0.3", "restitution = 1.3");
        let e = load(&write(&dir, "bad2.toml", &bad2)).unwrap_err();
        assert!(e.contains("restitution"), "{e}");
        let bad3 = good.replace("material = \"steel\"\ncount", "material = \"glass\"\ncount");
        let e = load(&write(&dir, "bad3.toml", &bad3)).unwrap_err();
        assert!(e.contains("lattice.material") && e.contains("glass"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_materials_library_carries_table_2() {
        let p = Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../data/materials.toml"
        ));
        let lib = MaterialLibrary::load(p).unwrap();
        let ga = lib.material("GA_SUS304").unwrap();
        assert_eq!(ga.youngs_modulus, 193e9);
        assert_eq!(ga.density, 7970.0);
        let pp = lib.pair("GA_SUS304", "GA_SUS304").unwrap();
        assert_eq!(
            (
                pp.sliding_friction,
                pp.rolling_friction,
                pp.surface_energy,
                pp.restitution
            ),
            (0.43, 0.36, 0.013, 0.33)
        );
        let prep = lib.pair("PREP_SUS304", "PREP_SUS304").unwrap();
        assert_eq!(
            (
                prep.sliding_friction,
                prep.rolling_friction,
                prep.surface_energy,
                prep.restitution
            ),
            (0.23, 0.12, 0.0005, 0.25)
        );
        assert_eq!(
            lib.pair("GA_SUS304", "optical_glass")
                .unwrap()
                .sliding_friction,
            0.31
        );
        assert_eq!(
            lib.pair("stainless_steel", "PREP_SUS304")
                .unwrap()
                .sliding_friction,
            0.31
        );
        assert_eq!(lib.material("optical_glass").unwrap().youngs_modulus, 5.3e9);
    }
}
