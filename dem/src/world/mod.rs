//! The world: the state of a simulation — particles, clumps, walls with their motion law and
//! electrical condition, materials and the contact model, the neighbour list with its per-pair
//! histories, time and step, and the persistent state of the charge and field stages — and
//! its builder ([`WorldBuilder`]) and read-only visitors ([`World::for_each_contact`],
//! [`World::for_each_contact_force`], [`World::for_each_wall_contact_force`]).
//!
//! The step is not here: [`crate::pipeline`] owns the ordered, named, timed stages that
//! advance the state ([`World::step`] runs them). A checkpoint is this struct
//! ([`crate::checkpoint`]).

mod builder;
mod visit;

pub use crate::pipeline::{Stage, StageTimes};
pub use builder::{Placed, WorldBuilder};
pub use visit::{ContactRecord, Other};

use crate::charge::{ChargeModel, ChargeStage};
use crate::contact::{ContactHistory, ContactModel, PairCoeffs};
use crate::field::{FieldSpec, FieldStage};
use crate::material::{Material, PairProps};
use crate::neighbor::{Domain, NeighborList};
use crate::particles::Spheres;
use crate::rigid::clumps::{clump_of, Clumps};
use crate::state::Env;
use crate::vec3::Vec3;
use crate::walls::{Electric, Wall};
use serde::{Deserialize, Serialize};
use std::fmt;

/// The [`Env`] of a world, borrowing its fields one by one (so that a stage of the same world
/// can be borrowed mutably beside it).
macro_rules! env {
    ($w:expr) => {
        $crate::state::Env {
            domain: &$w.domain,
            nlist: &$w.nlist,
            walls: &$w.walls,
            clumps: &$w.clumps,
            coeffs: &$w.coeffs,
            n_materials: $w.materials.len(),
            time: $w.time,
            step: $w.step,
        }
    };
}
pub(crate) use env;

/// Default time step as a fraction of the Rayleigh time of the smallest particle.
pub const DEFAULT_DT_FRACTION: f64 = 0.2;
/// Largest time step accepted, as a fraction of that Rayleigh time.
pub const MAX_DT_FRACTION: f64 = 0.5;

/// Why a run stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityError {
    /// Step at which the problem was seen.
    pub step: u64,
    /// Stable id of the particle.
    pub particle_id: u64,
    /// What went wrong and the likely cause.
    pub message: String,
}

impl fmt::Display for StabilityError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unstable at step {}: particle {}: {}",
            self.step, self.particle_id, self.message
        )
    }
}

impl std::error::Error for StabilityError {}

/// Counters of the last force evaluation.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct StepStats {
    /// Particle–particle contacts (δ > 0).
    pub contacts: u64,
    /// Particle–wall contacts.
    pub wall_contacts: u64,
    /// Largest overlap / smaller radius over all contacts.
    pub max_overlap_ratio: f64,
    /// Index of the particle with the largest overlap ratio.
    pub max_overlap_particle: u32,
}

/// The state of the simulated system — particles, clumps, walls, materials and the contact
/// model, the neighbour list with its per-pair histories, time and step, and the persistent
/// state of the charge and field stages — with the coefficients derived from it.
/// Serialisable: a checkpoint is this struct (the derived data and the pipeline's scratch are
/// skipped and rebuilt by [`World::prepare`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct World {
    /// The box.
    pub domain: Domain,
    /// Particles.
    pub spheres: Spheres,
    /// Materials (index = material id).
    pub materials: Vec<Material>,
    /// Contact properties per material pair, row-major `n_mat × n_mat`.
    pub pair_props: Vec<PairProps>,
    /// Contact model.
    pub model: ContactModel,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Gravity, m/s².
    pub gravity: Vec3,
    /// Local (non-viscous, Cundall) damping coefficient of the kicks, 0 ≤ d < 1 (0: none; YADE's
    /// `NewtonIntegrator.damping`, gravity damped as there by default).
    pub local_damping: f64,
    /// Time step, s.
    pub dt: f64,
    /// Verlet skin, m.
    pub skin: f64,
    /// Simulated time, s.
    pub time: f64,
    /// Steps done.
    pub step: u64,
    /// Stop when an overlap exceeds this fraction of the smaller radius.
    pub max_overlap_fraction: f64,
    /// Re-order particles along the cell grid every this many steps (0 = never).
    pub sort_every: u64,
    /// Step of the last re-ordering.
    pub last_sort: u64,
    /// Neighbour list and pair histories.
    pub nlist: NeighborList,
    /// History of each particle against each wall, `wall_hist[i * n_walls + w]`.
    pub wall_hist: Vec<ContactHistory>,
    /// Statistics of the last force evaluation.
    pub stats: StepStats,
    /// Whether `spheres.force`/`torque` hold the forces of the current state.
    pub forces_valid: bool,
    /// Mixed coefficients per material pair (derived).
    #[serde(skip)]
    pub(crate) coeffs: Vec<PairCoeffs>,
    /// Largest range of a beyond-contact term, m (derived).
    #[serde(skip)]
    pub(crate) range: f64,
    /// The pipeline's scratch (not part of the state).
    #[serde(skip)]
    pub(crate) scratch: crate::pipeline::Scratch,
    /// Stage timers (not serialised).
    #[serde(skip)]
    pub times: StageTimes,
    /// Electrostatic field stage (`None` = off; see [`crate::field`]): its settings and the
    /// held field.
    pub field: Option<crate::field::FieldStage>,
    /// Triboelectric charge stage (`None` = off; see [`crate::charge`]): its model and
    /// persistent state (per-contact charge state, the relaxation's warm start, totals).
    pub charge: Option<crate::charge::ChargeStage>,
    /// Rigid multi-sphere clumps (their members are spheres of `spheres`).
    pub clumps: Clumps,
    /// Mass each sphere shows the contact laws (its own; a clump member: the clump's), kg.
    #[serde(skip)]
    pub(crate) contact_mass: Vec<f64>,
    /// Each member's lever for the exact effective mass at a contact, refreshed before every
    /// force evaluation; empty without clumps or with `clump_mass = "body"`.
    #[serde(skip)]
    pub(crate) member_arms: Vec<crate::rigid::contact_mass::MemberArm>,
}

impl World {
    /// Recomputes everything derived from the serialised state (pair coefficients, the
    /// reverse neighbour index). Called by the builder and after loading a checkpoint.
    pub fn prepare(&mut self) -> Result<(), String> {
        let nm = self.materials.len();
        if self.pair_props.len() != nm * nm {
            return Err("pair property table does not match the materials".into());
        }
        self.coeffs = (0..nm * nm)
            .map(|k| {
                PairCoeffs::mix(
                    &self.materials[k / nm],
                    &self.materials[k % nm],
                    self.pair_props[k],
                    &self.model,
                )
                .with_materials(k / nm, k % nm)
                .with_pair_laws(&self.model)
            })
            .collect();
        let names: Vec<String> = self.materials.iter().map(|m| m.name.clone()).collect();
        crate::contact::vdw::check_double_count(&self.model, &self.coeffs, &names)?;
        crate::contact::sjkr::check_double_count(&self.model, &self.coeffs, &names)?;
        self.range = self
            .coeffs
            .iter()
            .map(|c| self.model.extra.range(c))
            .fold(0.0, f64::max);
        if !self.nlist.start.is_empty() {
            self.nlist.build_reverse(self.spheres.len());
        }
        self.update_contact_mass();
        Ok(())
    }

    /// Mass each sphere shows the contact laws before its lever is counted, kg: its own for a
    /// plain sphere, its clump's for a clump member. With `[contact] clump_mass = "exact"` (the
    /// default) a member's contact then adds (r × n)ᵀ I⁻¹ (r × n) to the inverse mass
    /// ([`crate::rigid::contact_mass`]); with `"body"` the clump's mass is the member's, as in
    /// LIGGGHTS `fix multisphere`. Indexed like [`World::spheres`].
    pub fn contact_mass(&self) -> &[f64] {
        &self.contact_mass
    }

    /// Refreshes the members' levers ([`World::member_arms`]) from the clumps' present poses.
    pub(crate) fn update_member_arms(&mut self) {
        if self.clumps.state.is_empty()
            || self.model.clump_mass == crate::rigid::contact_mass::ClumpMass::Body
        {
            self.member_arms.clear();
            return;
        }
        crate::rigid::contact_mass::fill_member_arms(
            &mut self.member_arms,
            &self.clumps,
            &self.spheres.x,
            &self.domain,
        );
    }

    pub(crate) fn update_contact_mass(&mut self) {
        let s = &self.spheres;
        self.contact_mass.clear();
        self.contact_mass
            .extend(
                s.mass
                    .iter()
                    .zip(s.body.iter())
                    .map(|(&m, &b)| match clump_of(b) {
                        Some(c) => self.clumps.state.get(c).map_or(m, |st| st.mass),
                        None => m,
                    }),
            );
    }

    /// Dense body index of every sphere (plain spheres and clumps numbered together: plain
    /// sphere i → its rank among plain spheres, clump c → plain count + c), and the number of
    /// bodies. For measurements that work per particle (`measure::Snapshot::bodies`).
    pub fn body_indices(&self) -> (Vec<usize>, usize) {
        let s = &self.spheres;
        let mut out = vec![0usize; s.len()];
        let mut plain = 0usize;
        for (i, &b) in s.body.iter().enumerate() {
            if clump_of(b).is_none() {
                out[i] = plain;
                plain += 1;
            }
        }
        for (i, &b) in s.body.iter().enumerate() {
            if let Some(c) = clump_of(b) {
                out[i] = plain + c;
            }
        }
        (out, plain + self.clumps.len())
    }

    /// Stable body id of every sphere: its own id for a plain sphere, the clump's id for a
    /// member (what the VTK output writes as `body`).
    pub fn body_ids(&self) -> Vec<u64> {
        let s = &self.spheres;
        s.body
            .iter()
            .zip(s.id.iter())
            .map(|(&b, &id)| match clump_of(b) {
                Some(c) => self.clumps.id.get(c).copied().unwrap_or(id),
                None => id,
            })
            .collect()
    }

    /// Number of bodies: plain spheres plus clumps.
    pub fn body_count(&self) -> usize {
        self.spheres.len() - self.clumps.member.len() + self.clumps.len()
    }

    /// Linear momentum of all bodies Σ m v (plain spheres and clumps), kg·m/s.
    pub fn momentum(&self) -> Vec3 {
        let s = &self.spheres;
        let mut p = self.clumps.momentum();
        for i in 0..s.len() {
            if clump_of(s.body[i]).is_none() {
                for k in 0..3 {
                    p[k] += s.mass[i] * s.v[i][k];
                }
            }
        }
        p
    }

    /// Kinetic energy of all bodies, translational and rotational, J.
    pub fn kinetic_energy(&self) -> (f64, f64) {
        let s = &self.spheres;
        let (mut et, mut er) = self.clumps.kinetic_energy();
        for i in 0..s.len() {
            if clump_of(s.body[i]).is_none() {
                let (v, w) = (s.v[i], s.omega[i]);
                et += 0.5 * s.mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
                er += 0.5 * s.inertia[i] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
            }
        }
        (et, er)
    }

    /// The mixed coefficients of material pair (a, b).
    pub fn coeffs(&self, a: u16, b: u16) -> &PairCoeffs {
        &self.coeffs[a as usize * self.materials.len() + b as usize]
    }

    /// Mean coordination number 2 · contacts / N (particle–particle contacts only, as LAMMPS
    /// `compute contact/atom`).
    pub fn coordination(&self) -> f64 {
        if self.spheres.is_empty() {
            0.0
        } else {
            2.0 * self.stats.contacts as f64 / self.spheres.len() as f64
        }
    }

    /// Mean coordination number per **body**: 2 · (body pairs touching through at least one
    /// member-sphere contact) / bodies. Equal to [`World::coordination`] without clumps; with
    /// clumps, two clumps touching through two member pairs count once, and contacts between
    /// the members of one body do not exist (they are excluded from the neighbour list).
    pub fn body_coordination(&self) -> f64 {
        let n = self.body_count();
        if n == 0 {
            return 0.0;
        }
        if self.clumps.is_empty() {
            return self.coordination();
        }
        let (body, _) = self.body_indices();
        let mut pairs = Vec::with_capacity(self.stats.contacts as usize);
        self.for_each_contact(|i, j, _, _| {
            let (a, b) = (body[i], body[j]);
            pairs.push((a.min(b), a.max(b)));
        });
        pairs.sort_unstable();
        pairs.dedup();
        2.0 * pairs.len() as f64 / n as f64
    }
}

impl World {
    /// The read-only view of the state the stages read besides the particles.
    pub fn env(&self) -> Env<'_> {
        env!(self)
    }

    /// Switches the charge stage on (charging and relaxation once per step). The walls named
    /// in `model.grounded` become grounded ([`Electric::Grounded`]), those in
    /// `model.wall_conditions` take theirs (at a potential, floating); every other wall keeps its
    /// condition.
    pub fn enable_charge(&mut self, model: ChargeModel) -> Result<(), String> {
        let stage = ChargeStage::new(model, &self.walls, &self.spheres)?;
        for w in &mut self.walls {
            if stage.model.grounded.iter().any(|g| g == &w.name) {
                w.electric = Electric::Grounded;
            }
            if let Some((_, e)) = stage
                .model
                .wall_conditions
                .iter()
                .find(|(n, _)| n == &w.name)
            {
                w.electric = *e;
            }
        }
        self.charge = Some(stage);
        Ok(())
    }

    /// Switches the electrostatic field stage on; forces are recomputed before the next step.
    pub fn enable_field(&mut self, spec: FieldSpec) -> Result<(), String> {
        self.field = Some(FieldStage::new(spec, &env!(self), &self.spheres)?);
        self.forces_valid = false;
        Ok(())
    }

    /// Sets every body's initial charge ([`crate::charge::set_initial_charge`]).
    pub fn set_initial_charge(&mut self, q_per_m: f64, bipolar: bool, seed: u64) {
        crate::charge::set_initial_charge(&mut self.spheres, &self.clumps, q_per_m, bipolar, seed);
    }
}
