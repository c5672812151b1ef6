//! The `spread` scenario's configuration: presets (GA, PREP and the paper's four virtual
//! powders), scales (quick / standard / full) and TOML scenario files that override any key.
//!
//! Resolution order, later wins: the code defaults ([`SpreadSpec::default`], PREP powder and the
//! paper's process), the preset named by `preset` (files in `data/spread/`, embedded in the
//! binary), the keys of the scenario file, then command-line flags. The scale's geometry table
//! ([`Scale::geometry`]) fills the `[domain]` keys the file leaves unset.
//!
//! A scenario file is checked with the same types as the presets: an unknown key, a wrong type
//! or a value out of range is a one-line error naming the file, line and column or the key.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// Whether `size` names a bundled size distribution (`data/powders/`) rather than a CSV.
pub fn is_size_preset(size: &str) -> bool {
    size == "ga" || size == "prep"
}

/// Built-in presets: (name, TOML text).
pub const PRESETS: &[(&str, &str)] = &[
    ("ga", include_str!("../../data/spread/ga.toml")),
    ("prep", include_str!("../../data/spread/prep.toml")),
    ("p-size", include_str!("../../data/spread/p-size.toml")),
    ("p-shape", include_str!("../../data/spread/p-shape.toml")),
    (
        "p-friction",
        include_str!("../../data/spread/p-friction.toml"),
    ),
    (
        "p-cohesion",
        include_str!("../../data/spread/p-cohesion.toml"),
    ),
];

/// Simulation scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Under 2 minutes on a 2-core machine; every measurement, small statistics.
    Quick,
    /// The scale at which the numbers are meant to be set beside the paper's.
    Standard,
    /// Approaching the paper's size (hours).
    Full,
}

impl Scale {
    /// Parses `quick`, `standard` or `full`.
    pub fn parse(s: &str) -> Result<Scale, String> {
        match s {
            "quick" => Ok(Scale::Quick),
            "standard" => Ok(Scale::Standard),
            "full" => Ok(Scale::Full),
            _ => Err(format!("unknown scale '{s}' (use quick, standard or full)")),
        }
    }

    /// The name as written in files and output.
    pub fn name(&self) -> &'static str {
        match self {
            Scale::Quick => "quick",
            Scale::Standard => "standard",
            Scale::Full => "full",
        }
    }

    /// The geometry, softening and sampling of this scale.
    pub fn geometry(&self) -> DomainSpec {
        match self {
            Scale::Quick => DomainSpec {
                width_m: Some(0.5e-3),
                travel_m: Some(3.0e-3),
                pile_length_m: Some(1.6e-3),
                pile_height_m: Some(2.2e-3),
                pile_particles: Some(1500),
                sim_youngs_modulus_pa: Some(5e6),
                cohesion_scaling: None,
                local_damping: None,
                min_diameter_m: Some(40e-6),
                settle_time_s: Some(0.02),
                sample_interval_s: Some(2e-4),
                frames: Some(4),
            },
            Scale::Standard => DomainSpec {
                width_m: Some(1.0e-3),
                travel_m: Some(5.0e-3),
                pile_length_m: Some(2.0e-3),
                pile_height_m: Some(2.0e-3),
                pile_particles: Some(6000),
                sim_youngs_modulus_pa: Some(5e6),
                cohesion_scaling: None,
                local_damping: None,
                min_diameter_m: Some(30e-6),
                settle_time_s: Some(0.04),
                sample_interval_s: Some(1e-4),
                frames: Some(10),
            },
            Scale::Full => DomainSpec {
                width_m: Some(2.0e-3),
                travel_m: Some(20.0e-3),
                pile_length_m: Some(6.0e-3),
                pile_height_m: Some(5.0e-3),
                pile_particles: Some(120_000),
                sim_youngs_modulus_pa: Some(50e6),
                cohesion_scaling: None,
                local_damping: None,
                min_diameter_m: Some(25e-6),
                settle_time_s: Some(0.06),
                sample_interval_s: Some(5e-5),
                frames: Some(20),
            },
        }
    }
}

/// Electrostatics on or off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Electrostatics {
    /// No charge.
    Off,
    /// Triboelectric charging and electrostatic forces (when the engine has them).
    On,
}

impl Electrostatics {
    /// Parses `on` or `off`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "on" => Ok(Electrostatics::On),
            "off" => Ok(Electrostatics::Off),
            _ => Err(format!("unknown electrostatics '{s}' (use on or off)")),
        }
    }
}

/// `[electrostatics]`: the strength knobs of the charge and field stages (used when the mode is
/// `on`). Unset values come from the powder's oxide data (`data/oxide.toml`, `powder.oxide`).
///
/// In a scenario file `electrostatics` is either the mode (`electrostatics = "on"`) or a table:
///
/// ```toml
/// [electrostatics]
/// mode = "on"
/// charging_efficiency = 0.3      # condenser efficiency k, [0, 1]
/// initial_q_per_m_c_kg = -1e-4   # charge given to every particle before settling, C/kg
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChargeSpec {
    /// Condenser charging efficiency k (Matsusaka–Masuda), admissible [0, 1]; 0 = no contact
    /// charging (relaxation, breakdown and forces of the initial charge only). Default: the oxide
    /// data's value (1, an upper bound, assumed there).
    pub charging_efficiency: Option<f64>,
    /// Contact potential difference V_c of particle–wall contacts, V, admissible [−5, 5]
    /// (positive: charge flows onto the particle). Default: the oxide data's value (0.5 V,
    /// assumed). The engine holds one particle–wall potential, so the glass walls charge with
    /// the same V_c as the steel plate and blade (they do not conduct: only plate and blade are
    /// grounded).
    pub contact_potential_v: Option<f64>,
    /// Condenser gap z0, m, admissible (1e-9, 1e-5]. Default: the oxide data's (300 nm, assumed).
    pub condenser_gap_m: Option<f64>,
    /// DC resistivity of the powder bed ρ_DC, Ω·m, admissible [1e-3, 1e14]: sets the contact
    /// conductance G = 4R*/ρ_DC and the leak time π ε0 ρ_DC. Default: the oxide data's
    /// (GA 5710.5, PREP 23.21 Ω·m, the paper's Fig. 18a). Raise it to let a charge be retained.
    pub dc_resistivity_ohm_m: Option<f64>,
    /// Charge-to-mass ratio given to every particle before settling (a retained charge from
    /// handling), C/kg, admissible |q/m| ≤ 1e-2; each particle is then capped at air breakdown
    /// (q ≤ 4π R² ε0 E_c(R), Peek's surface field) when `breakdown` is on. Default 0.
    pub initial_q_per_m_c_kg: f64,
    /// Random signs of the initial charge (seeded by the scenario seed), default false.
    pub initial_bipolar: bool,
    /// Clamp charges at air breakdown, default true.
    pub breakdown: bool,
    /// Field cutoff in largest particle diameters, admissible [1, 20], default the engine's (5).
    pub field_cutoff_diameters: Option<f64>,
    /// Recompute the field of the other charges every this many steps, [1, 1000], default the
    /// engine's (50).
    pub field_update_every: Option<u64>,
    /// The multipole near-field kernels (`"auto"`, `"portable"`, `"one-sided"`,
    /// `"portable-one-sided"`, `"four-wide"`; [`dem::field::FieldKernel`]), default the
    /// engine's (`"auto"`): the same field to round-off; `"portable"` gives the same bits on
    /// every x86-64 processor.
    pub field_kernel: Option<dem::field::FieldKernel>,
    /// The charge model: "conductor" (default: metal cores under the powder's oxide film relax
    /// to ΔV = V_c across each conducting contact and keep the charge at separation; the near
    /// field of conductors between neighbours and at the plate) or "condenser" (Δq = k ε0 A/z0
    /// (V_c − ΔV) per contact, point charges).
    pub charge_model: Option<String>,
    /// The contact conductance: "chain" (default, G = 4R*/ρ_DC at the pressed cell's load) or
    /// "holm" (G ∝ the contact radius at the contact's own load, scaled from the pressed cell).
    pub conductance_law: Option<String>,
}

impl Default for ChargeSpec {
    fn default() -> Self {
        ChargeSpec {
            charging_efficiency: None,
            contact_potential_v: None,
            condenser_gap_m: None,
            dc_resistivity_ohm_m: None,
            initial_q_per_m_c_kg: 0.0,
            initial_bipolar: false,
            breakdown: true,
            field_cutoff_diameters: None,
            field_update_every: None,
            field_kernel: None,
            charge_model: None,
            conductance_law: None,
        }
    }
}

/// `[capillary]`: liquid bridges condensed from the air's humidity (the engine's Willett et al.
/// 2000 term, doi:10.1021/la000657y; bridge volume from the Kelvin equation per contact).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CapillarySpec {
    /// Relative humidity, fraction, admissible [0, 0.95]; 0 (default) = no bridges.
    pub relative_humidity: f64,
    /// Contact angle of water on the oxide, degrees, admissible [0, 85], default 0.
    pub contact_angle_deg: f64,
    /// Asperity gap added to the surface gap, m, admissible [0, 1e-6], default 0 (smooth).
    pub asperity_m: f64,
    /// Contact angle of the particle–steel bridges (plate, blade, steel gates), degrees, [0,
    /// 85]; unset = `contact_angle_deg`.
    pub contact_angle_steel_deg: Option<f64>,
    /// Contact angle of the particle–glass bridges (side walls, glass gates), degrees, [0, 85];
    /// unset = `contact_angle_deg`.
    pub contact_angle_glass_deg: Option<f64>,
    /// Whether bridges form between particles and steel (default true).
    pub bridges_steel: bool,
    /// Whether bridges form between particles and glass (default true).
    pub bridges_glass: bool,
}

impl Default for CapillarySpec {
    fn default() -> Self {
        CapillarySpec {
            relative_humidity: 0.0,
            contact_angle_deg: 0.0,
            asperity_m: 0.0,
            contact_angle_steel_deg: None,
            contact_angle_glass_deg: None,
            bridges_steel: true,
            bridges_glass: true,
        }
    }
}

impl CapillarySpec {
    /// The contact angle of the bridges against `surface` (degrees), or None when the pair
    /// forms none.
    pub fn angle_deg(&self, surface: Surface) -> Option<f64> {
        let (on, angle) = match surface {
            Surface::Steel => (self.bridges_steel, self.contact_angle_steel_deg),
            Surface::Glass => (self.bridges_glass, self.contact_angle_glass_deg),
        };
        on.then(|| angle.unwrap_or(self.contact_angle_deg))
    }

    /// True when a wall pair's bridges differ from the particle–particle ones.
    pub fn has_pair_bridges(&self) -> bool {
        Surface::ALL
            .iter()
            .any(|s| self.angle_deg(*s) != Some(self.contact_angle_deg))
    }
}

/// The `electrostatics` key as written: a mode or a table.
#[derive(Debug, Clone, PartialEq, Serialize)]
struct ElectrostaticsTable {
    mode: Electrostatics,
    #[serde(flatten)]
    knobs: ChargeSpec,
}

impl<'de> Deserialize<'de> for ElectrostaticsTable {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct T {
            #[serde(default = "off")]
            mode: Electrostatics,
            #[serde(default)]
            charging_efficiency: Option<f64>,
            #[serde(default)]
            contact_potential_v: Option<f64>,
            #[serde(default)]
            condenser_gap_m: Option<f64>,
            #[serde(default)]
            dc_resistivity_ohm_m: Option<f64>,
            #[serde(default)]
            initial_q_per_m_c_kg: f64,
            #[serde(default)]
            initial_bipolar: bool,
            #[serde(default = "yes")]
            breakdown: bool,
            #[serde(default)]
            field_cutoff_diameters: Option<f64>,
            #[serde(default)]
            field_update_every: Option<u64>,
            #[serde(default)]
            field_kernel: Option<dem::field::FieldKernel>,
            #[serde(default)]
            charge_model: Option<String>,
            #[serde(default)]
            conductance_law: Option<String>,
        }
        fn off() -> Electrostatics {
            Electrostatics::Off
        }
        fn yes() -> bool {
            true
        }
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = ElectrostaticsTable;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "\"on\", \"off\" or a table [electrostatics] with mode and strength keys",
                )
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
                Ok(ElectrostaticsTable {
                    mode: Electrostatics::parse(v).map_err(E::custom)?,
                    knobs: ChargeSpec::default(),
                })
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<Self::Value, A::Error> {
                let t = T::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
                Ok(ElectrostaticsTable {
                    mode: t.mode,
                    knobs: ChargeSpec {
                        charging_efficiency: t.charging_efficiency,
                        contact_potential_v: t.contact_potential_v,
                        condenser_gap_m: t.condenser_gap_m,
                        dc_resistivity_ohm_m: t.dc_resistivity_ohm_m,
                        initial_q_per_m_c_kg: t.initial_q_per_m_c_kg,
                        initial_bipolar: t.initial_bipolar,
                        breakdown: t.breakdown,
                        field_cutoff_diameters: t.field_cutoff_diameters,
                        field_update_every: t.field_update_every,
                        field_kernel: t.field_kernel,
                        charge_model: t.charge_model,
                        conductance_law: t.conductance_law,
                    },
                })
            }
        }
        d.deserialize_any(V)
    }
}

/// Side boundaries across the spreading direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sides {
    /// Optical-glass walls at y = 0 and y = W (the paper's set-up).
    Glass,
    /// Periodic in y.
    Periodic,
    /// No side boundary: open in y (particles that leave the width are lost).
    None,
}

/// A temporary plane wall of the spreading set-up (`[[process.gates]]`): a gate holding the
/// heap, a plug, a stop. It acts during `active_s` = [t_on, t_off) (seconds from the start of
/// the run; the engine's wall window, `dem::walls::Wall::active_during`) and not at all outside
/// it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GateSpec {
    /// Name in messages (default `gate N`).
    #[serde(default)]
    pub name: Option<String>,
    /// A point of the plane (m).
    pub point_m: [f64; 3],
    /// Normal pointing to the side the particles are on (any length, normalised).
    pub normal: [f64; 3],
    /// Material: `"glass"` (the optical glass of the sides) or `"steel"` (that of the plate and
    /// the blade).
    #[serde(default = "steel")]
    pub material: String,
    /// Active window [t_on, t_off) (s from the start of the run; `inf` = never removed).
    /// Default: always.
    #[serde(default = "always", alias = "active")]
    pub active_s: [f64; 2],
}

fn steel() -> String {
    "steel".into()
}

fn always() -> [f64; 2] {
    [0.0, f64::INFINITY]
}

/// The cohesion law of every particle pair (particle–particle and particle against the plate,
/// the blade, the glass sides and the gates).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CohesionLaw {
    /// DMT: pull-off 4πγR* with `surface_energy_j_m2` (scaled per `domain.cohesion_scaling`).
    #[default]
    Dmt,
    /// Simplified JKR (the LIGGGHTS `cohesion sjkr` law): F = k_c A over the overlap's lens
    /// area, with k_c = `cohesion_energy_density_j_m3` (not scaled with the modulus).
    Sjkr,
    /// No cohesion.
    Off,
}

impl CohesionLaw {
    /// The name as written in files.
    pub fn name(self) -> &'static str {
        match self {
            CohesionLaw::Dmt => "dmt",
            CohesionLaw::Sjkr => "sjkr",
            CohesionLaw::Off => "off",
        }
    }
}

/// The surfaces a particle meets besides other particles: the material of a wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// Stainless steel: the plate, the blade, steel gates.
    Steel,
    /// Optical glass: the side walls, glass gates.
    Glass,
}

impl Surface {
    /// Both, in the order the reports list them.
    pub const ALL: [Surface; 2] = [Surface::Steel, Surface::Glass];

    /// The name in keys (`cohesion_steel`, `contact_angle_glass_deg`).
    pub fn name(self) -> &'static str {
        match self {
            Surface::Steel => "steel",
            Surface::Glass => "glass",
        }
    }
}

/// The cohesion of one material pair as the scenario resolves it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairCohesion {
    /// The law.
    pub law: CohesionLaw,
    /// DMT surface energy γ (J/m², before the cohesion scaling); 0 unless the law is DMT.
    pub surface_energy_j_m2: f64,
    /// SJKR k_c (J/m³); 0 unless the law is SJKR.
    pub energy_density_j_m3: f64,
}

/// The basis of a tabulated size distribution's cumulative fraction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SizeBasis {
    /// Cumulative volume (mass) fraction.
    #[default]
    Volume,
    /// Cumulative number fraction.
    Number,
}

/// The powder: material, contacts and its size/shape distributions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PowderSpec {
    /// Size distribution: a preset name of `data/powders/` (`ga`, `prep`) or the path of a CSV
    /// of (diameter, cumulative fraction) rows (`dem::powder::psd::TabulatedPsd::read_csv`: a
    /// header `diameter_m` gives metres, `diameter_um` or none micrometres; fractions in [0, 1]
    /// or percent), on the basis `size_basis`. A relative path is relative to the scenario file.
    pub size: String,
    /// Basis of a size CSV's cumulative fraction: `"volume"` (default: laser diffraction) or
    /// `"number"`.
    pub size_basis: SizeBasis,
    /// Particles from a LAMMPS/LIGGGHTS `read_data` file (`atom_style sphere`: `id type diameter
    /// density x y z`, an optional `Velocities` section), placed as they are instead of the
    /// rained pile: spheres of the powder material (the density must equal `density_kg_m3`;
    /// `size`, `shape` and `domain.pile_particles` do not apply). Positions in the machine frame
    /// of the set-up (x along the travel, the blade's front face at 0.5 mm + the blade
    /// thickness, y across from 0 to the width, z up from the plate). A relative path is
    /// relative to the scenario file.
    pub particles: Option<String>,
    /// Cohesion law of every particle pair: `"dmt"` (default), `"sjkr"` or `"off"`.
    pub cohesion: CohesionLaw,
    /// SJKR cohesion energy density k_c (J/m³), with `cohesion = "sjkr"` on some pair (and
    /// only then): every SJKR pair without its own k_c.
    pub cohesion_energy_density_j_m3: Option<f64>,
    /// Cohesion law of the particle–stainless steel pairs (the plate, the blade, steel gates):
    /// `"dmt"`, `"sjkr"` or `"off"`; unset = `cohesion`.
    pub cohesion_steel: Option<CohesionLaw>,
    /// Cohesion law of the particle–glass pairs (glass side walls, glass gates); unset =
    /// `cohesion`.
    pub cohesion_glass: Option<CohesionLaw>,
    /// DMT surface energy of the particle–steel pairs (J/m²), with their law DMT; unset =
    /// `surface_energy_j_m2`.
    pub surface_energy_steel_j_m2: Option<f64>,
    /// DMT surface energy of the particle–glass pairs (J/m²), with their law DMT; unset =
    /// `surface_energy_j_m2`.
    pub surface_energy_glass_j_m2: Option<f64>,
    /// SJKR k_c of the particle–steel pairs (J/m³), with their law SJKR; unset =
    /// `cohesion_energy_density_j_m3`.
    pub cohesion_energy_density_steel_j_m3: Option<f64>,
    /// SJKR k_c of the particle–glass pairs (J/m³), with their law SJKR; unset =
    /// `cohesion_energy_density_j_m3`.
    pub cohesion_energy_density_glass_j_m3: Option<f64>,
    /// Shape distribution: `ga`, `prep` (multi-sphere clumps) or `spheres`.
    pub shape: String,
    /// Oxide data for electrostatics: a powder of `data/oxide.toml` (`ga`, `prep`).
    pub oxide: String,
    /// Solid density ρ_t (kg/m³).
    pub density_kg_m3: f64,
    /// Physical Young's modulus (Pa).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Particle–particle restitution e.
    pub restitution: f64,
    /// Particle–particle sliding friction χ_s.
    pub sliding_friction: f64,
    /// Particle–particle rolling friction χ_r.
    pub rolling_friction: f64,
    /// Surface energy γ (J/m²), DMT pull-off 4πγR*.
    pub surface_energy_j_m2: f64,
    /// Particle–optical glass friction.
    pub friction_glass: f64,
    /// Particle–stainless steel friction.
    pub friction_steel: f64,
    /// Fraction of elongated particles (ψ_S < 0.9), admissible [0, 1]: rescales the shape
    /// distribution's elongated classes to this total (the others to the rest). Unset: the
    /// distribution's own (GA 0.69, PREP 0.08). Acts only where clumps are built.
    pub elongated_fraction: Option<f64>,
    /// The mass a clump member shows the contact laws: `"exact"` (default: the contact point's
    /// effective mass 1/(1/M + (r×n)ᵀI⁻¹(r×n))) or `"body"` (the clump's mass M, as LIGGGHTS).
    pub clump_mass: dem::rigid::contact_mass::ClumpMass,
    /// The rolling law: `"epsd"` (default: Ai et al.'s elastic–plastic spring–dashpot, stiffness
    /// from the contact radius) or `"sds"` (a given spring and dashpot, LAMMPS' `rolling sds`,
    /// with `rolling_stiffness_n_m` and `rolling_damping_n_s_m`).
    pub rolling_law: RollingLawKey,
    /// The `"sds"` rolling spring k_roll, N/m.
    pub rolling_stiffness_n_m: Option<f64>,
    /// The `"sds"` rolling dashpot γ_roll, N·s/m.
    pub rolling_damping_n_s_m: Option<f64>,
}

/// `powder.rolling_law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RollingLawKey {
    /// Ai et al.'s EPSD law (the engine's default).
    #[default]
    Epsd,
    /// A spring k_roll and dashpot γ_roll (LAMMPS `rolling sds`).
    Sds,
}

impl PowderSpec {
    /// The engine's rolling law of the powder.
    pub fn rolling(&self) -> dem::contact::RollingLaw {
        match self.rolling_law {
            RollingLawKey::Epsd => dem::contact::RollingLaw::default(),
            RollingLawKey::Sds => dem::contact::RollingLaw::Sds {
                k_roll: self.rolling_stiffness_n_m.unwrap_or(0.0),
                gamma_roll: self.rolling_damping_n_s_m.unwrap_or(0.0),
            },
        }
    }

    /// The cohesion of the particle–particle pairs (`None`) or of the particles against a
    /// surface: the pair's own keys where set, the powder's otherwise.
    pub fn pair_cohesion(&self, surface: Option<Surface>) -> PairCohesion {
        let (law, gamma, k) = match surface {
            None => (self.cohesion, None, None),
            Some(Surface::Steel) => (
                self.cohesion_steel.unwrap_or(self.cohesion),
                self.surface_energy_steel_j_m2,
                self.cohesion_energy_density_steel_j_m3,
            ),
            Some(Surface::Glass) => (
                self.cohesion_glass.unwrap_or(self.cohesion),
                self.surface_energy_glass_j_m2,
                self.cohesion_energy_density_glass_j_m3,
            ),
        };
        PairCohesion {
            law,
            surface_energy_j_m2: match law {
                CohesionLaw::Dmt => gamma.unwrap_or(self.surface_energy_j_m2),
                _ => 0.0,
            },
            energy_density_j_m3: match law {
                CohesionLaw::Sjkr => k.or(self.cohesion_energy_density_j_m3).unwrap_or(0.0),
                _ => 0.0,
            },
        }
    }

    /// True when a pair's cohesion differs from the particle–particle one (a wall's own law,
    /// γ or k_c).
    pub fn has_pair_cohesion(&self) -> bool {
        let pp = self.pair_cohesion(None);
        Surface::ALL
            .iter()
            .any(|s| self.pair_cohesion(Some(*s)) != pp)
    }
}

impl Default for PowderSpec {
    /// PREP SUS304, the paper's Table 2.
    fn default() -> Self {
        PowderSpec {
            size: "prep".into(),
            size_basis: SizeBasis::Volume,
            particles: None,
            cohesion: CohesionLaw::Dmt,
            cohesion_energy_density_j_m3: None,
            cohesion_steel: None,
            cohesion_glass: None,
            surface_energy_steel_j_m2: None,
            surface_energy_glass_j_m2: None,
            cohesion_energy_density_steel_j_m3: None,
            cohesion_energy_density_glass_j_m3: None,
            shape: "prep".into(),
            oxide: "prep".into(),
            density_kg_m3: 7970.0,
            youngs_modulus_pa: 193e9,
            poisson: 0.265,
            restitution: 0.25,
            sliding_friction: 0.23,
            rolling_friction: 0.12,
            surface_energy_j_m2: 0.0005,
            friction_glass: 0.28,
            friction_steel: 0.31,
            elongated_fraction: None,
            clump_mass: Default::default(),
            rolling_law: RollingLawKey::Epsd,
            rolling_stiffness_n_m: None,
            rolling_damping_n_s_m: None,
        }
    }
}

/// The spreading process (the paper's §2.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProcessSpec {
    /// Blade speed (m/s).
    pub blade_speed_m_s: f64,
    /// Height of the blade's lower edge above the plate = layer thickness H (m).
    pub gap_m: f64,
    /// Blade thickness along x (m).
    pub blade_thickness_m: f64,
    /// Side boundaries: `"glass"`, `"periodic"` or `"none"`.
    pub sides: Sides,
    /// Time the blade starts moving (s from the start of the run; it moves from the first
    /// step at or after it). Unset: at `domain.settle_time_s`; set, it is the settle time
    /// (the two may not both be set).
    pub blade_start_s: Option<f64>,
    /// Time the blade stops (s from the start of the run): the travel is then
    /// `blade_speed_m_s` × (stop − start) (`domain.travel_m` may not be set with it).
    pub blade_stop_s: Option<f64>,
    /// Temporary plane walls (`[[process.gates]]`), each active over its window.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub gates: Vec<GateSpec>,
    /// Stainless steel (plate and blade): density (kg/m³), E (Pa), ν.
    pub steel_density_kg_m3: f64,
    /// Stainless steel Young's modulus (Pa).
    pub steel_youngs_modulus_pa: f64,
    /// Stainless steel Poisson's ratio.
    pub steel_poisson: f64,
    /// Optical glass density (kg/m³).
    pub glass_density_kg_m3: f64,
    /// Optical glass Young's modulus (Pa).
    pub glass_youngs_modulus_pa: f64,
    /// Optical glass Poisson's ratio.
    pub glass_poisson: f64,
}

impl Default for ProcessSpec {
    fn default() -> Self {
        ProcessSpec {
            blade_speed_m_s: 0.05,
            gap_m: 300e-6,
            blade_thickness_m: 0.5e-3,
            sides: Sides::Glass,
            blade_start_s: None,
            blade_stop_s: None,
            gates: Vec::new(),
            steel_density_kg_m3: 8060.0,
            steel_youngs_modulus_pa: 203e9,
            steel_poisson: 0.275,
            glass_density_kg_m3: 1180.0,
            glass_youngs_modulus_pa: 5.3e9,
            glass_poisson: 0.37,
        }
    }
}

/// Geometry and numerics; unset keys come from the scale.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DomainSpec {
    /// Width across (y) (m).
    pub width_m: Option<f64>,
    /// Blade travel over the plate (m): the deposition zone.
    pub travel_m: Option<f64>,
    /// Length of the insertion region in front of the blade (m).
    pub pile_length_m: Option<f64>,
    /// Height of the insertion region (m).
    pub pile_height_m: Option<f64>,
    /// Number of particles inserted.
    pub pile_particles: Option<usize>,
    /// Softened Young's modulus used for the contact forces (Pa).
    pub sim_youngs_modulus_pa: Option<f64>,
    /// How the surface energy follows the softened modulus: `"washino"` (default,
    /// γ_sim = γ (E*_sim/E*)^(2/5) per material pair, which keeps a bond's separation work and
    /// every two-body capture and rebound speed; no change at the physical modulus) or `"off"`
    /// (the physical γ at the softened modulus: bonds far stronger than the real ones).
    pub cohesion_scaling: Option<dem::contact::dmt::CohesionScaling>,
    /// Local (non-viscous, Cundall) damping coefficient of the integrator, 0 ≤ d < 1 (default
    /// 0): each component of a body's velocity change is scaled by 1 − d·sgn(Δv·(v + Δv)),
    /// gravity included — YADE's `NewtonIntegrator.damping`, the "numerical damping coefficient"
    /// of the paper's Table 2 (GA 0.02, PREP 0.03).
    pub local_damping: Option<f64>,
    /// Smallest diameter sampled (m); the size distribution is truncated below.
    pub min_diameter_m: Option<f64>,
    /// Settling time before the blade moves (s).
    pub settle_time_s: Option<f64>,
    /// Interval between measurement samples (s).
    pub sample_interval_s: Option<f64>,
    /// Side-view frames written (PNG and VTK).
    pub frames: Option<usize>,
}

/// Measurement settings (definitions in `dem::measure`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeasureSpec {
    /// Fraction of the travel left out at the start of the deposited bed.
    pub window_start_frac: f64,
    /// Fraction of the travel left out at the end.
    pub window_end_frac: f64,
    /// Sub-windows along x for the spread of ρ_PB.
    pub subwindows: usize,
    /// Height-map cell (resolution) (m).
    pub height_cell_m: f64,
    /// Pore threshold depth below the mean plane (m).
    pub pore_depth_m: f64,
    /// Smallest pore counted (cells).
    pub pore_min_cells: usize,
    /// Mass-flow time bin (s).
    pub mass_flow_bin_s: f64,
    /// Height bin of the RoI-v velocity profile (m).
    pub profile_dz_m: f64,
    /// RoI-f length in front of the blade (m).
    pub roi_f_length_m: f64,
    /// RoI-f height above the plate (m).
    pub roi_f_height_m: f64,
    /// Slab next to the glass wall for the PIV-like field (m).
    pub piv_slab_m: f64,
    /// Parcel cell of the PIV-like field (m).
    pub piv_cell_m: f64,
    /// Cells with fewer sphere-samples are invalid.
    pub piv_min_samples: u64,
    /// Edge-tracing column of the avalanche angle (m).
    pub avalanche_column_m: f64,
    /// Bond threshold of agglomerates: contacts with F_n below it are bonds (N).
    pub bond_threshold_n: f64,
    /// Regimes: half-angle of the alignment cone around +x (deg), `piv::regime`.
    pub regime_align_half_angle_deg: f64,
    /// Regimes: half-angle of the deposition cone around −x (deg).
    pub regime_deposition_half_angle_deg: f64,
    /// Regimes: minimum local coherence (0–1) for alignment and deposition.
    pub regime_min_coherence: f64,
    /// Regimes: cells slower than this fraction of the 90th-percentile speed are undetermined.
    pub regime_still_fraction: f64,
}

impl Default for MeasureSpec {
    fn default() -> Self {
        MeasureSpec {
            window_start_frac: 0.2,
            window_end_frac: 0.25,
            subwindows: 4,
            height_cell_m: 5e-6,
            pore_depth_m: 50e-6,
            pore_min_cells: 4,
            mass_flow_bin_s: 2e-3,
            profile_dz_m: 25e-6,
            roi_f_length_m: 300e-6,
            roi_f_height_m: 600e-6,
            piv_slab_m: 150e-6,
            piv_cell_m: 100e-6,
            piv_min_samples: 3,
            avalanche_column_m: 20e-6,
            bond_threshold_n: 0.0,
            regime_align_half_angle_deg: 30.0,
            regime_deposition_half_angle_deg: 30.0,
            regime_min_coherence: 0.7,
            regime_still_fraction: 0.05,
        }
    }
}

/// A fully resolved spreading scenario.
///
/// The strength knobs of the closed loop, in code:
/// `spec.electrostatics = Electrostatics::On; spec.charge.charging_efficiency = Some(k);`
/// (or `spec.charge.initial_q_per_m_c_kg = q_m`), `spec.capillary.relative_humidity = rh;`,
/// `spec.powder.elongated_fraction = Some(f);` then `spec.validate()`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawSpec", into = "RawSpec")]
pub struct SpreadSpec {
    /// Preset this scenario starts from (`ga`, `prep`, `p-size`, ...).
    pub preset: Option<String>,
    /// In a preset file: the preset whose keys it inherits (the virtual powders inherit PREP).
    pub base: Option<String>,
    /// Name in the output.
    pub name: String,
    /// One line on what the scenario is.
    pub description: String,
    /// Which property was swapped in from GA (virtual powders), for the report.
    pub swapped: Option<String>,
    /// Scale.
    pub scale: Scale,
    /// Random seed (insertion).
    pub seed: u64,
    /// Electrostatics on or off (TOML: `electrostatics = "on"` or `[electrostatics] mode`).
    pub electrostatics: Electrostatics,
    /// Strength knobs of the charge and field stages (TOML: the other `[electrostatics]` keys).
    pub charge: ChargeSpec,
    /// Liquid bridges from the humidity (`[capillary]`).
    pub capillary: CapillarySpec,
    /// The powder.
    pub powder: PowderSpec,
    /// The process.
    pub process: ProcessSpec,
    /// Geometry overrides of the scale.
    pub domain: DomainSpec,
    /// Measurement settings.
    pub measure: MeasureSpec,
}

/// [`SpreadSpec`] as written in a file (`electrostatics` a mode or a table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct RawSpec {
    preset: Option<String>,
    base: Option<String>,
    name: String,
    description: String,
    swapped: Option<String>,
    scale: Scale,
    seed: u64,
    electrostatics: ElectrostaticsTable,
    capillary: CapillarySpec,
    powder: PowderSpec,
    process: ProcessSpec,
    domain: DomainSpec,
    measure: MeasureSpec,
}

impl Default for RawSpec {
    fn default() -> Self {
        SpreadSpec::default().into()
    }
}

impl From<SpreadSpec> for RawSpec {
    fn from(s: SpreadSpec) -> Self {
        RawSpec {
            preset: s.preset,
            base: s.base,
            name: s.name,
            description: s.description,
            swapped: s.swapped,
            scale: s.scale,
            seed: s.seed,
            electrostatics: ElectrostaticsTable {
                mode: s.electrostatics,
                knobs: s.charge,
            },
            capillary: s.capillary,
            powder: s.powder,
            process: s.process,
            domain: s.domain,
            measure: s.measure,
        }
    }
}

impl TryFrom<RawSpec> for SpreadSpec {
    type Error = String;
    fn try_from(r: RawSpec) -> Result<Self, String> {
        Ok(SpreadSpec {
            preset: r.preset,
            base: r.base,
            name: r.name,
            description: r.description,
            swapped: r.swapped,
            scale: r.scale,
            seed: r.seed,
            electrostatics: r.electrostatics.mode,
            charge: r.electrostatics.knobs,
            capillary: r.capillary,
            powder: r.powder,
            process: r.process,
            domain: r.domain,
            measure: r.measure,
        })
    }
}

impl Default for SpreadSpec {
    fn default() -> Self {
        SpreadSpec {
            preset: None,
            base: None,
            name: "custom".into(),
            description: String::new(),
            swapped: None,
            scale: Scale::Quick,
            seed: 1,
            electrostatics: Electrostatics::Off,
            charge: ChargeSpec::default(),
            capillary: CapillarySpec::default(),
            powder: PowderSpec::default(),
            process: ProcessSpec::default(),
            domain: DomainSpec::default(),
            measure: MeasureSpec::default(),
        }
    }
}

/// A configuration error: one line naming the source and the place.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigError(pub String);

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ConfigError {}

/// Line and column (1-based) of byte offset `pos` in `text`.
fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let pos = pos.min(text.len());
    let before = &text[..pos];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(pos, |k| pos - k - 1) + 1;
    (line, col)
}

/// Parses TOML text as a table, checking it against [`SpreadSpec`]'s keys and types.
fn parse_checked(source: &str, text: &str) -> Result<toml::Table, ConfigError> {
    let place = |e: &toml::de::Error| match e.span() {
        Some(s) => {
            let (l, c) = line_col(text, s.start);
            format!("{source}: line {l}, column {c}: {}", e.message().trim())
        }
        None => format!("{source}: {}", e.message().trim()),
    };
    let table: toml::Table = toml::from_str(text).map_err(|e| ConfigError(place(&e)))?;
    let _: SpreadSpec = toml::from_str(text).map_err(|e| ConfigError(place(&e)))?;
    Ok(table)
}

/// Deep merge: keys of `over` replace those of `base`; tables merge recursively.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The TOML text of a built-in preset.
pub fn preset_text(name: &str) -> Option<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

fn preset_table(name: &str, source: &str) -> Result<toml::Table, ConfigError> {
    preset_table_depth(name, source, 0)
}

fn preset_table_depth(name: &str, source: &str, depth: usize) -> Result<toml::Table, ConfigError> {
    let text = preset_text(name).ok_or_else(|| {
        let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
        ConfigError(format!(
            "{source}: unknown preset '{name}' (one of {})",
            names.join(", ")
        ))
    })?;
    let file = format!("data/spread/{name}.toml");
    let own = parse_checked(&file, text)?;
    match own.get("base") {
        Some(toml::Value::String(b)) if depth < 4 => {
            let mut t = preset_table_depth(b, &format!("{file}: key 'base'"), depth + 1)?;
            t.remove("base");
            merge(&mut t, own);
            Ok(t)
        }
        Some(_) => Err(ConfigError(format!(
            "{file}: key 'base' must name a preset (at most 4 levels)"
        ))),
        None => Ok(own),
    }
}

impl SpreadSpec {
    /// A built-in preset, resolved.
    pub fn preset(name: &str) -> Result<SpreadSpec, ConfigError> {
        let t = preset_table(name, "--preset")?;
        Self::from_table(t, &format!("data/spread/{name}.toml"))
    }

    /// A scenario file: its `preset` (if any) overridden by its keys.
    pub fn from_file(path: &Path) -> Result<SpreadSpec, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ConfigError(format!("{}: cannot read: {e}", path.display())))?;
        let source = path.display().to_string();
        let mut spec = Self::from_toml(&text, &source)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        spec.resolve_paths(dir, &source)?;
        Ok(spec)
    }

    /// Makes the file paths of the scenario (`powder.particles`, `powder.size` when it is not
    /// a preset name) relative to `dir` (the scenario file's folder) and checks that they
    /// exist.
    pub fn resolve_paths(&mut self, dir: &Path, source: &str) -> Result<(), ConfigError> {
        let fix = |key: &str, v: &mut String| -> Result<(), ConfigError> {
            let p = Path::new(v.as_str());
            let full = if p.is_absolute() {
                p.to_path_buf()
            } else {
                dir.join(p)
            };
            if !full.is_file() {
                return Err(ConfigError(format!(
                    "{source}: key '{key}': {} is not a file",
                    full.display()
                )));
            }
            *v = full.display().to_string();
            Ok(())
        };
        if !is_size_preset(&self.powder.size) {
            fix("powder.size", &mut self.powder.size)?;
        }
        if let Some(f) = self.powder.particles.as_mut() {
            fix("powder.particles", f)?;
        }
        Ok(())
    }

    /// Scenario TOML text (`source` names it in errors).
    pub fn from_toml(text: &str, source: &str) -> Result<SpreadSpec, ConfigError> {
        let user = parse_checked(source, text)?;
        let mut table = match user.get("preset") {
            Some(toml::Value::String(p)) => preset_table(p, &format!("{source}: key 'preset'"))?,
            Some(_) => {
                return Err(ConfigError(format!(
                    "{source}: key 'preset' must be a string"
                )))
            }
            None => toml::Table::new(),
        };
        merge(&mut table, user);
        Self::from_table(table, source)
    }

    fn from_table(table: toml::Table, source: &str) -> Result<SpreadSpec, ConfigError> {
        let spec: SpreadSpec =
            toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| {
                    ConfigError(format!("{source}: {}", e.message().trim()))
                })?;
        spec.validate()
            .map_err(|e| ConfigError(format!("{source}: {e}")))?;
        Ok(spec)
    }

    /// The scale's geometry with this scenario's `[domain]` overrides applied.
    pub fn geometry(&self) -> ResolvedDomain {
        let g = self.scale.geometry();
        let d = &self.domain;
        let pick = |a: Option<f64>, b: Option<f64>| a.or(b).unwrap_or(0.0);
        let q = &self.process;
        let settle_time_s = q
            .blade_start_s
            .unwrap_or_else(|| pick(d.settle_time_s, g.settle_time_s));
        let travel_m = match q.blade_stop_s {
            Some(stop) => q.blade_speed_m_s * (stop - settle_time_s),
            None => pick(d.travel_m, g.travel_m),
        };
        ResolvedDomain {
            width_m: pick(d.width_m, g.width_m),
            travel_m,
            pile_length_m: pick(d.pile_length_m, g.pile_length_m),
            pile_height_m: pick(d.pile_height_m, g.pile_height_m),
            pile_particles: d.pile_particles.or(g.pile_particles).unwrap_or(0),
            sim_youngs_modulus_pa: pick(d.sim_youngs_modulus_pa, g.sim_youngs_modulus_pa),
            cohesion_scaling: d
                .cohesion_scaling
                .or(g.cohesion_scaling)
                .unwrap_or_default(),
            local_damping: pick(d.local_damping, g.local_damping),
            min_diameter_m: pick(d.min_diameter_m, g.min_diameter_m),
            settle_time_s,
            sample_interval_s: pick(d.sample_interval_s, g.sample_interval_s),
            frames: d.frames.or(g.frames).unwrap_or(0),
        }
    }

    /// Range checks, naming the key.
    pub fn validate(&self) -> Result<(), String> {
        fn pos(key: &str, v: f64) -> Result<(), String> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("key '{key}' must be a positive number, got {v}"))
            }
        }
        fn nonneg(key: &str, v: f64) -> Result<(), String> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("key '{key}' must be >= 0, got {v}"))
            }
        }
        let p = &self.powder;
        let q = &self.process;
        pos("powder.density_kg_m3", p.density_kg_m3)?;
        pos("powder.youngs_modulus_pa", p.youngs_modulus_pa)?;
        if !(0.0..0.5).contains(&p.poisson) {
            return Err(format!(
                "key 'powder.poisson' must be in [0, 0.5), got {}",
                p.poisson
            ));
        }
        if !(p.restitution > 0.0 && p.restitution <= 1.0) {
            return Err(format!(
                "key 'powder.restitution' must be in (0, 1], got {}",
                p.restitution
            ));
        }
        nonneg("powder.sliding_friction", p.sliding_friction)?;
        nonneg("powder.rolling_friction", p.rolling_friction)?;
        match p.rolling_law {
            RollingLawKey::Sds => {
                for (key, v) in [
                    ("powder.rolling_stiffness_n_m", p.rolling_stiffness_n_m),
                    ("powder.rolling_damping_n_s_m", p.rolling_damping_n_s_m),
                ] {
                    match v {
                        None => {
                            return Err(format!(
                                "key '{key}' is needed with powder.rolling_law = \"sds\""
                            ))
                        }
                        Some(x) => nonneg(key, x)?,
                    }
                }
            }
            RollingLawKey::Epsd => {
                for (key, v) in [
                    ("powder.rolling_stiffness_n_m", p.rolling_stiffness_n_m),
                    ("powder.rolling_damping_n_s_m", p.rolling_damping_n_s_m),
                ] {
                    if v.is_some() {
                        return Err(format!(
                            "key '{key}' is a parameter of powder.rolling_law = \"sds\", not of \"epsd\" (the default)"
                        ));
                    }
                }
            }
        }
        nonneg("powder.surface_energy_j_m2", p.surface_energy_j_m2)?;
        nonneg("powder.friction_glass", p.friction_glass)?;
        nonneg("powder.friction_steel", p.friction_steel)?;
        if p.size.is_empty() {
            return Err(
                "key 'powder.size' must be \"ga\", \"prep\" or the path of a size CSV".into(),
            );
        }
        if !["ga", "prep"].contains(&p.oxide.as_str()) {
            return Err(format!(
                "key 'powder.oxide' must be \"ga\" or \"prep\", got \"{}\"",
                p.oxide
            ));
        }
        if !["ga", "prep", "spheres"].contains(&p.shape.as_str()) && !p.shape.starts_with("file:") {
            return Err(format!(
                "key 'powder.shape' must be \"ga\", \"prep\", \"spheres\" or \"file:PATH\" (clump templates), got \"{}\"",
                p.shape
            ));
        }
        if let Some(f) = p.elongated_fraction {
            if !(0.0..=1.0).contains(&f) {
                return Err(format!(
                    "key 'powder.elongated_fraction' must be in [0, 1], got {f}"
                ));
            }
        }
        let c = &self.charge;
        let range = |key: &str, v: Option<f64>, lo: f64, hi: f64| -> Result<(), String> {
            match v {
                Some(v) if !(v >= lo && v <= hi) => {
                    Err(format!("key '{key}' must be in [{lo}, {hi}], got {v}"))
                }
                _ => Ok(()),
            }
        };
        range(
            "electrostatics.charging_efficiency",
            c.charging_efficiency,
            0.0,
            1.0,
        )?;
        range(
            "electrostatics.contact_potential_v",
            c.contact_potential_v,
            -5.0,
            5.0,
        )?;
        if let Some(z) = c.condenser_gap_m {
            if !(z > 1e-9 && z <= 1e-5) {
                return Err(format!(
                    "key 'electrostatics.condenser_gap_m' must be in (1e-9, 1e-5] m, got {z}"
                ));
            }
        }
        range(
            "electrostatics.dc_resistivity_ohm_m",
            c.dc_resistivity_ohm_m,
            1e-3,
            1e14,
        )?;
        range(
            "electrostatics.initial_q_per_m_c_kg",
            Some(c.initial_q_per_m_c_kg),
            -1e-2,
            1e-2,
        )?;
        range(
            "electrostatics.field_cutoff_diameters",
            c.field_cutoff_diameters,
            1.0,
            20.0,
        )?;
        if let Some(k) = c.field_update_every {
            if !(1..=1000).contains(&k) {
                return Err(format!(
                    "key 'electrostatics.field_update_every' must be in [1, 1000], got {k}"
                ));
            }
        }
        if let Some(m) = c.charge_model.as_deref() {
            if m != "conductor" && m != "condenser" {
                return Err(format!(
                    "key 'electrostatics.charge_model' must be \"conductor\" or \"condenser\", got \"{m}\""
                ));
            }
        }
        if let Some(m) = c.conductance_law.as_deref() {
            if m != "chain" && m != "holm" {
                return Err(format!(
                    "key 'electrostatics.conductance_law' must be \"chain\" or \"holm\", got \"{m}\""
                ));
            }
        }
        let cap = &self.capillary;
        range(
            "capillary.relative_humidity",
            Some(cap.relative_humidity),
            0.0,
            0.95,
        )?;
        range(
            "capillary.contact_angle_deg",
            Some(cap.contact_angle_deg),
            0.0,
            85.0,
        )?;
        range("capillary.asperity_m", Some(cap.asperity_m), 0.0, 1e-6)?;
        range(
            "capillary.contact_angle_steel_deg",
            cap.contact_angle_steel_deg,
            0.0,
            85.0,
        )?;
        range(
            "capillary.contact_angle_glass_deg",
            cap.contact_angle_glass_deg,
            0.0,
            85.0,
        )?;
        pos("process.blade_speed_m_s", q.blade_speed_m_s)?;
        pos("process.gap_m", q.gap_m)?;
        pos("process.blade_thickness_m", q.blade_thickness_m)?;
        pos("process.steel_density_kg_m3", q.steel_density_kg_m3)?;
        pos("process.steel_youngs_modulus_pa", q.steel_youngs_modulus_pa)?;
        pos("process.glass_density_kg_m3", q.glass_density_kg_m3)?;
        pos("process.glass_youngs_modulus_pa", q.glass_youngs_modulus_pa)?;
        for (k, v) in [
            ("process.steel_poisson", q.steel_poisson),
            ("process.glass_poisson", q.glass_poisson),
        ] {
            if !(0.0..0.5).contains(&v) {
                return Err(format!("key '{k}' must be in [0, 0.5), got {v}"));
            }
        }
        // every pair's cohesion: its law's parameter present and admissible, no parameter
        // for a law the pair does not use
        let k_ok = |key: &str, k: f64| {
            if k.is_finite() && k >= 0.0 {
                Ok(())
            } else {
                Err(format!("key '{key}' must be >= 0 J/m3, got {k}"))
            }
        };
        let mut powder_k_used = false;
        for surface in [None, Some(Surface::Steel), Some(Surface::Glass)] {
            let (law, law_key, gamma, gamma_key, k, k_key) = match surface {
                None => (
                    p.cohesion,
                    "powder.cohesion".to_string(),
                    None,
                    String::new(),
                    None,
                    String::new(),
                ),
                Some(s) => {
                    let n = s.name();
                    let (law, gamma, k) = match s {
                        Surface::Steel => (
                            p.cohesion_steel,
                            p.surface_energy_steel_j_m2,
                            p.cohesion_energy_density_steel_j_m3,
                        ),
                        Surface::Glass => (
                            p.cohesion_glass,
                            p.surface_energy_glass_j_m2,
                            p.cohesion_energy_density_glass_j_m3,
                        ),
                    };
                    (
                        law.unwrap_or(p.cohesion),
                        if law.is_some() {
                            format!("powder.cohesion_{n}")
                        } else {
                            "powder.cohesion".to_string()
                        },
                        gamma,
                        format!("powder.surface_energy_{n}_j_m2"),
                        k,
                        format!("powder.cohesion_energy_density_{n}_j_m3"),
                    )
                }
            };
            if let Some(g) = gamma {
                nonneg(&gamma_key, g)?;
                if law != CohesionLaw::Dmt {
                    return Err(format!(
                        "key '{gamma_key}' needs {law_key} = \"dmt\" (it is \"{}\")",
                        law.name()
                    ));
                }
            }
            if let Some(k) = k {
                k_ok(&k_key, k)?;
                if law != CohesionLaw::Sjkr {
                    return Err(format!(
                        "key '{k_key}' needs {law_key} = \"sjkr\" (it is \"{}\")",
                        law.name()
                    ));
                }
            }
            if law == CohesionLaw::Sjkr && k.is_none() {
                powder_k_used = true;
                match p.cohesion_energy_density_j_m3 {
                    Some(k) => k_ok("powder.cohesion_energy_density_j_m3", k)?,
                    None => {
                        return Err(format!(
                            "key '{law_key} = \"sjkr\"' needs 'powder.cohesion_energy_density_j_m3' (J/m3){}",
                            if surface.is_some() && law_key != "powder.cohesion" {
                                format!(" or '{k_key}'")
                            } else {
                                String::new()
                            }
                        ))
                    }
                }
            }
        }
        if !powder_k_used && p.cohesion_energy_density_j_m3.is_some() {
            return Err(format!(
                "key 'powder.cohesion_energy_density_j_m3' needs powder.cohesion = \"sjkr\" (it is \"{}\")",
                p.cohesion.name()
            ));
        }
        if p.particles.is_some() && self.domain.pile_particles.is_some() {
            return Err("key 'domain.pile_particles' cannot be set with 'powder.particles' (the file gives the particles)".into());
        }
        if let Some(t) = q.blade_start_s {
            nonneg("process.blade_start_s", t)?;
            if self.domain.settle_time_s.is_some() {
                return Err("key 'process.blade_start_s' cannot be set with 'domain.settle_time_s' (the blade's start ends the settling)".into());
            }
        }
        if let Some(t) = q.blade_stop_s {
            let start = self.geometry().settle_time_s;
            if !(t.is_finite() && t > start) {
                return Err(format!(
                    "key 'process.blade_stop_s' must be after the blade's start ({start} s), got {t}"
                ));
            }
            if self.domain.travel_m.is_some() {
                return Err("key 'process.blade_stop_s' cannot be set with 'domain.travel_m' (the travel is the blade speed times its moving time)".into());
            }
        }
        for (i, gate) in q.gates.iter().enumerate() {
            let key = format!("process.gates[{}]", i + 1);
            if !gate.point_m.iter().all(|x| x.is_finite()) {
                return Err(format!(
                    "key '{key}.point_m' must be finite, got {:?}",
                    gate.point_m
                ));
            }
            let n2: f64 = gate.normal.iter().map(|x| x * x).sum();
            if !(n2.is_finite() && n2 > 0.0) {
                return Err(format!(
                    "key '{key}.normal' must be a non-zero vector, got {:?}",
                    gate.normal
                ));
            }
            if gate.material != "glass" && gate.material != "steel" {
                return Err(format!(
                    "key '{key}.material' must be \"glass\" or \"steel\", got \"{}\"",
                    gate.material
                ));
            }
            let [on, off] = gate.active_s;
            if on.is_nan() || off.is_nan() || on == f64::INFINITY || on >= off {
                return Err(format!(
                    "key '{key}.active_s' must be [t_on_s, t_off_s] with t_on_s < t_off_s, got [{on}, {off}]"
                ));
            }
        }
        let g = self.geometry();
        pos("domain.width_m", g.width_m)?;
        pos("domain.travel_m", g.travel_m)?;
        pos("domain.pile_length_m", g.pile_length_m)?;
        pos("domain.pile_height_m", g.pile_height_m)?;
        if g.pile_particles == 0 {
            return Err("key 'domain.pile_particles' must be at least 1".into());
        }
        pos("domain.sim_youngs_modulus_pa", g.sim_youngs_modulus_pa)?;
        if g.sim_youngs_modulus_pa > p.youngs_modulus_pa {
            return Err(format!(
                "key 'domain.sim_youngs_modulus_pa' ({}) exceeds the physical modulus powder.youngs_modulus_pa ({})",
                g.sim_youngs_modulus_pa, p.youngs_modulus_pa
            ));
        }
        pos("domain.min_diameter_m", g.min_diameter_m)?;
        nonneg("domain.settle_time_s", g.settle_time_s)?;
        if !(g.local_damping >= 0.0 && g.local_damping < 1.0) {
            return Err(format!(
                "key 'domain.local_damping' must be in [0, 1), got {}",
                g.local_damping
            ));
        }
        pos("domain.sample_interval_s", g.sample_interval_s)?;
        let m = &self.measure;
        for (k, v) in [
            ("measure.window_start_frac", m.window_start_frac),
            ("measure.window_end_frac", m.window_end_frac),
        ] {
            if !(0.0..0.5).contains(&v) {
                return Err(format!("key '{k}' must be in [0, 0.5), got {v}"));
            }
        }
        if m.subwindows == 0 {
            return Err("key 'measure.subwindows' must be at least 1".into());
        }
        pos("measure.height_cell_m", m.height_cell_m)?;
        nonneg("measure.pore_depth_m", m.pore_depth_m)?;
        pos("measure.mass_flow_bin_s", m.mass_flow_bin_s)?;
        if m.mass_flow_bin_s < g.sample_interval_s {
            return Err(format!(
                "key 'measure.mass_flow_bin_s' ({}) is shorter than the sample interval ({})",
                m.mass_flow_bin_s, g.sample_interval_s
            ));
        }
        pos("measure.profile_dz_m", m.profile_dz_m)?;
        pos("measure.roi_f_length_m", m.roi_f_length_m)?;
        pos("measure.roi_f_height_m", m.roi_f_height_m)?;
        pos("measure.piv_slab_m", m.piv_slab_m)?;
        pos("measure.piv_cell_m", m.piv_cell_m)?;
        pos("measure.avalanche_column_m", m.avalanche_column_m)?;
        for (k, v, hi) in [
            (
                "measure.regime_align_half_angle_deg",
                m.regime_align_half_angle_deg,
                90.0,
            ),
            (
                "measure.regime_deposition_half_angle_deg",
                m.regime_deposition_half_angle_deg,
                90.0,
            ),
            ("measure.regime_min_coherence", m.regime_min_coherence, 1.0),
            (
                "measure.regime_still_fraction",
                m.regime_still_fraction,
                1.0,
            ),
        ] {
            if !(0.0..=hi).contains(&v) {
                return Err(format!("key '{k}' must be in [0, {hi}], got {v}"));
            }
        }
        if !m.bond_threshold_n.is_finite() {
            return Err("key 'measure.bond_threshold_n' must be finite".into());
        }
        Ok(())
    }
}

/// Geometry and numerics after the scale and overrides (see [`DomainSpec`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ResolvedDomain {
    /// Width across (m).
    pub width_m: f64,
    /// Blade travel (m).
    pub travel_m: f64,
    /// Insertion region length (m).
    pub pile_length_m: f64,
    /// Insertion region height (m).
    pub pile_height_m: f64,
    /// Particles inserted.
    pub pile_particles: usize,
    /// Softened modulus (Pa).
    pub sim_youngs_modulus_pa: f64,
    /// How γ follows the softened modulus.
    pub cohesion_scaling: dem::contact::dmt::CohesionScaling,
    /// Local (Cundall) damping coefficient of the integrator (0: none).
    pub local_damping: f64,
    /// Smallest diameter (m).
    pub min_diameter_m: f64,
    /// Settling time (s).
    pub settle_time_s: f64,
    /// Sample interval (s).
    pub sample_interval_s: f64,
    /// Frames written.
    pub frames: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_resolves() {
        for (name, _) in PRESETS {
            let s = SpreadSpec::preset(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.preset.as_deref(), Some(*name));
        }
    }

    #[test]
    fn virtual_powders_swap_one_ga_property_into_prep() {
        let ga = SpreadSpec::preset("ga").unwrap().powder;
        let prep = SpreadSpec::preset("prep").unwrap().powder;
        let size = SpreadSpec::preset("p-size").unwrap().powder;
        assert_eq!(
            size,
            PowderSpec {
                size: ga.size.clone(),
                ..prep.clone()
            }
        );
        let shape = SpreadSpec::preset("p-shape").unwrap().powder;
        assert_eq!(
            shape,
            PowderSpec {
                shape: ga.shape.clone(),
                ..prep.clone()
            }
        );
        let fr = SpreadSpec::preset("p-friction").unwrap().powder;
        assert_eq!(
            fr,
            PowderSpec {
                sliding_friction: ga.sliding_friction,
                rolling_friction: ga.rolling_friction,
                ..prep.clone()
            }
        );
        let co = SpreadSpec::preset("p-cohesion").unwrap().powder;
        assert_eq!(
            co,
            PowderSpec {
                surface_energy_j_m2: ga.surface_energy_j_m2,
                ..prep.clone()
            }
        );
        // Table 2 values.
        assert_eq!(
            (
                ga.sliding_friction,
                ga.rolling_friction,
                ga.surface_energy_j_m2
            ),
            (0.43, 0.36, 0.013)
        );
        assert_eq!(
            (
                prep.sliding_friction,
                prep.rolling_friction,
                prep.surface_energy_j_m2
            ),
            (0.23, 0.12, 0.0005)
        );
    }

    #[test]
    fn presets_agree_with_the_materials_file() {
        // data/materials.toml (the engine's Table 2 library) and the spread presets must give
        // the same particle and wall properties.
        let path =
            std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/data/materials.toml"));
        let lib = dem::scenario::MaterialLibrary::load(path).unwrap();
        for (preset, mat) in [("ga", "GA_SUS304"), ("prep", "PREP_SUS304")] {
            let p = SpreadSpec::preset(preset).unwrap();
            let m = lib.material(mat).unwrap();
            assert_eq!(
                (
                    p.powder.density_kg_m3,
                    p.powder.youngs_modulus_pa,
                    p.powder.poisson
                ),
                (m.density, m.youngs_modulus, m.poisson)
            );
            let pp = lib.pair(mat, mat).unwrap();
            assert_eq!(
                (
                    p.powder.restitution,
                    p.powder.sliding_friction,
                    p.powder.rolling_friction,
                    p.powder.surface_energy_j_m2
                ),
                (
                    pp.restitution,
                    pp.sliding_friction,
                    pp.rolling_friction,
                    pp.surface_energy
                )
            );
            assert_eq!(
                p.powder.friction_glass,
                lib.pair(mat, "optical_glass").unwrap().sliding_friction
            );
            assert_eq!(
                p.powder.friction_steel,
                lib.pair(mat, "stainless_steel").unwrap().sliding_friction
            );
            let steel = lib.material("stainless_steel").unwrap();
            let glass = lib.material("optical_glass").unwrap();
            let q = &p.process;
            assert_eq!(
                (
                    q.steel_density_kg_m3,
                    q.steel_youngs_modulus_pa,
                    q.steel_poisson
                ),
                (steel.density, steel.youngs_modulus, steel.poisson)
            );
            assert_eq!(
                (
                    q.glass_density_kg_m3,
                    q.glass_youngs_modulus_pa,
                    q.glass_poisson
                ),
                (glass.density, glass.youngs_modulus, glass.poisson)
            );
        }
    }

    #[test]
    fn the_rolling_law_takes_its_own_keys_only() {
        let spec = |extra: &str| {
            SpreadSpec::from_toml(&format!("preset = \"prep\"\n[powder]\n{extra}"), "s.toml")
                .and_then(|s| s.validate().map(|_| s).map_err(ConfigError))
        };
        let sds = spec(
            "rolling_law = \"sds\"\nrolling_stiffness_n_m = 0.5\nrolling_damping_n_s_m = 1e-7\n",
        )
        .unwrap();
        assert_eq!(
            sds.powder.rolling(),
            dem::contact::RollingLaw::Sds {
                k_roll: 0.5,
                gamma_roll: 1e-7
            }
        );
        assert_eq!(
            spec("").unwrap().powder.rolling(),
            dem::contact::RollingLaw::default()
        );
        for (extra, key) in [
            ("rolling_law = \"sds\"\nrolling_stiffness_n_m = 0.5\n", "rolling_damping_n_s_m"),
            ("rolling_stiffness_n_m = 0.5\n", "rolling_stiffness_n_m"),
            (
                "rolling_law = \"sds\"\nrolling_stiffness_n_m = -1.0\nrolling_damping_n_s_m = 0.0\n",
                "rolling_stiffness_n_m",
            ),
        ] {
            let e = spec(extra).unwrap_err().to_string();
            assert!(e.contains(key), "{extra}: {e}");
        }
    }

    #[test]
    fn scenario_overrides_its_preset() {
        let s = SpreadSpec::from_toml(
            "preset = \"ga\"\nseed = 7\n[process]\ngap_m = 200e-6\n",
            "s.toml",
        )
        .unwrap();
        assert_eq!(s.seed, 7);
        assert_eq!(s.process.gap_m, 200e-6);
        assert_eq!(s.powder.surface_energy_j_m2, 0.013);
        assert_eq!(s.process.blade_speed_m_s, 0.05);
    }

    #[test]
    fn strength_knobs_are_scenario_keys() {
        let s = SpreadSpec::from_toml(
            "preset = \"prep\"\n[electrostatics]\nmode = \"on\"\ncharging_efficiency = 0.25\n\
             initial_q_per_m_c_kg = -1e-4\n[capillary]\nrelative_humidity = 0.4\n[powder]\nelongated_fraction = 0.5\n",
            "s.toml",
        )
        .unwrap();
        assert_eq!(s.electrostatics, Electrostatics::On);
        assert_eq!(s.charge.charging_efficiency, Some(0.25));
        assert_eq!(s.charge.initial_q_per_m_c_kg, -1e-4);
        assert!(s.charge.breakdown);
        assert_eq!(s.capillary.relative_humidity, 0.4);
        assert_eq!(s.powder.elongated_fraction, Some(0.5));
        // the field's kernels by their scenario names
        let s = SpreadSpec::from_toml(
            "[electrostatics]\nmode = \"on\"\nfield_kernel = \"portable\"\n",
            "s.toml",
        )
        .unwrap();
        assert_eq!(
            s.charge.field_kernel,
            Some(dem::field::FieldKernel::Portable)
        );
        let e = SpreadSpec::from_toml("[electrostatics]\nfield_kernel = \"fast\"\n", "s.toml")
            .unwrap_err()
            .0;
        assert!(e.contains("fast") && e.starts_with("s.toml: line"), "{e}");
        // the short form
        let s = SpreadSpec::from_toml("electrostatics = \"on\"\n", "s.toml").unwrap();
        assert_eq!(s.electrostatics, Electrostatics::On);
        assert_eq!(s.charge, ChargeSpec::default());
        // a table without mode keeps electrostatics off
        let s = SpreadSpec::from_toml("[electrostatics]\ncharging_efficiency = 0.5\n", "s.toml")
            .unwrap();
        assert_eq!(s.electrostatics, Electrostatics::Off);
        // ranges and unknown keys
        for (text, key) in [
            (
                "[electrostatics]\ncharging_efficiency = 1.5\n",
                "electrostatics.charging_efficiency",
            ),
            (
                "[capillary]\nrelative_humidity = 0.99\n",
                "capillary.relative_humidity",
            ),
            (
                "[powder]\nelongated_fraction = -0.1\n",
                "powder.elongated_fraction",
            ),
            (
                "[electrostatics]\ninitial_q_per_m_c_kg = 1.0\n",
                "electrostatics.initial_q_per_m_c_kg",
            ),
        ] {
            let e = SpreadSpec::from_toml(text, "s.toml").unwrap_err().0;
            assert!(e.contains(key), "{e}");
        }
        let e = SpreadSpec::from_toml("[electrostatics]\nefficiency = 0.5\n", "s.toml")
            .unwrap_err()
            .0;
        assert!(
            e.contains("efficiency") && e.starts_with("s.toml: line"),
            "{e}"
        );
        let e = SpreadSpec::from_toml("electrostatics = \"maybe\"\n", "s.toml")
            .unwrap_err()
            .0;
        assert!(
            e.contains("maybe") && e.starts_with("s.toml: line 1"),
            "{e}"
        );
        // the code path the closed loop uses round-trips through the file form
        let mut spec = SpreadSpec::preset("ga").unwrap();
        spec.electrostatics = Electrostatics::On;
        spec.charge.charging_efficiency = Some(0.1);
        spec.capillary.relative_humidity = 0.3;
        let text = toml::to_string(&spec).unwrap();
        let back = SpreadSpec::from_toml(&text, "round trip").unwrap();
        assert_eq!(back, spec);
    }

    #[test]
    fn local_damping_is_off_by_default_a_domain_key_and_range_checked() {
        let s = SpreadSpec::preset("prep").unwrap();
        assert_eq!(s.geometry().local_damping, 0.0);
        let s = SpreadSpec::from_toml(
            "preset = \"prep\"\n[domain]\nlocal_damping = 0.03\n",
            "s.toml",
        )
        .unwrap();
        assert_eq!(s.geometry().local_damping, 0.03);
        s.validate().unwrap();
        let e = SpreadSpec::from_toml(
            "preset = \"prep\"\n[domain]\nlocal_damping = 1.5\n",
            "s.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("s.toml") && e.contains("domain.local_damping"),
            "{e}"
        );
    }

    #[test]
    fn cohesion_scaling_is_on_by_default_and_a_domain_key() {
        use dem::contact::dmt::CohesionScaling;
        let s = SpreadSpec::preset("ga").unwrap();
        assert_eq!(s.geometry().cohesion_scaling, CohesionScaling::Washino);
        let s = SpreadSpec::from_toml(
            "preset = \"ga\"\n[domain]\ncohesion_scaling = \"off\"\n",
            "s.toml",
        )
        .unwrap();
        assert_eq!(s.geometry().cohesion_scaling, CohesionScaling::Off);
        let e = SpreadSpec::from_toml("[domain]\ncohesion_scaling = \"maybe\"\n", "s.toml")
            .unwrap_err()
            .0;
        assert!(
            e.starts_with("s.toml: line 2") && e.contains("maybe"),
            "{e}"
        );
    }

    #[test]
    fn errors_name_file_place_and_key() {
        let e = SpreadSpec::from_toml("seed = 1\n[process]\ngapp = 3\n", "s.toml")
            .unwrap_err()
            .0;
        assert!(
            e.starts_with("s.toml: line 3, column 1") && e.contains("gapp"),
            "{e}"
        );
        let e = SpreadSpec::from_toml("[process]\ngap_m = \"x\"\n", "s.toml")
            .unwrap_err()
            .0;
        assert!(e.contains("line 2"), "{e}");
        let e = SpreadSpec::from_toml("[process]\ngap_m = -1.0\n", "s.toml")
            .unwrap_err()
            .0;
        assert!(e.contains("process.gap_m"), "{e}");
        let e = SpreadSpec::from_toml("preset = \"nope\"\n", "s.toml")
            .unwrap_err()
            .0;
        assert!(e.contains("unknown preset 'nope'"), "{e}");
        let e = SpreadSpec::from_toml("[domain]\nsim_youngs_modulus_pa = 1e12\n", "s.toml")
            .unwrap_err()
            .0;
        assert!(e.contains("exceeds the physical modulus"), "{e}");
        let e = SpreadSpec::from_toml("a = [", "s.toml").unwrap_err().0;
        assert!(e.starts_with("s.toml: line 1"), "{e}");
    }
}
