//! The world: particles, walls, materials, the contact model and the neighbour list, advanced
//! by velocity Verlet.
//!
//! One step (the pipeline, in plain sight in [`World::step`]):
//! 1. half kick and drift: v += ½dt F/m, x += dt v, ω += ½dt T/I;
//! 2. neighbour check: rebuild the list (wrapping periodic positions, and re-ordering particles
//!    along the cell grid every `sort_every` steps) when a particle moved more than skin/2;
//! 3. forces: gravity, then every listed pair ([`crate::contact::resolve`]), then the walls;
//! 4. second half kick, and the stability guard (non-finite state, overlap above a fraction of
//!    the radius) that names the particle, the step and the likely cause.
//!
//! Rigid multi-sphere clumps ([`crate::rigid::clumps`]): their members are ordinary spheres of
//! the contact loop. After the sphere kick–drift, each clump is kicked with the wrench of its
//! members, drifted (translation, and rotation by the symplectic splitting of
//! [`crate::rigid::rotation`]) and its members are placed rigidly (x, v, ω); after the force
//! evaluation the members' forces and torques are summed to the clump in a fixed order, and the
//! second half kick sets the members' velocities. Intra-clump pairs are left out of the
//! neighbour list when it is built. The damping of a contact sees the clump's mass as the
//! member's mass ([`World::contact_mass`]); the time step is the Rayleigh time of the smallest
//! sphere, members included. Plain spheres take the same path as without clumps.
//!
//! Determinism: pair forces are summed to each particle in the order of the pair list, which is
//! a pure function of the state. With one thread the loop scatters directly; with more threads
//! the pairs are evaluated in parallel into a buffer and gathered per particle in the same
//! order, so 1 and N threads give bit-identical results (tested).

use crate::charge::{PairCharging, PairLists, PairState, PairTap, WallTap};
use crate::contact::extra::PairBodies;
use crate::contact::{resolve, ContactGeometry, ContactHistory, ContactModel, PairCoeffs, PairOut};
use crate::material::{rayleigh_time, Material, PairProps};
use crate::neighbor::{Domain, Grid, NeighborList};
use crate::particles::Spheres;
use crate::powder::clump::ClumpTemplate;
use crate::powder::insert::Insertion;
use crate::rigid::body::BodyState;
use crate::rigid::clumps::{clump_of, member_label, Clumps};
use crate::rigid::quat::Quat;
use crate::vec3::{add, dot, scale, sub, Vec3};
use crate::walls::Wall;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;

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

/// Timers per stage, s (wall clock, not part of the state).
#[derive(Debug, Clone, Copy, Default)]
pub struct StageTimes {
    /// Integration.
    pub integrate: f64,
    /// Neighbour list.
    pub neighbor: f64,
    /// Pair forces.
    pub pairs: f64,
    /// Wall forces.
    pub walls: f64,
}

/// The charge stage's per-contact pass as the pair loop sees it: constants, the per-pair state
/// aligned with the neighbour list, and the compact list of the step's charge events (one
/// list per pair chunk, in pair order, with the relaxation's edges; [`PairLists`]).
type ChargePass<'a> = (PairCharging<'a>, PairState<'a>, &'a mut Vec<PairLists>);

/// Buffer entry of the parallel pair path.
#[derive(Debug, Clone, Copy, Default)]
struct PairBuf {
    f: Vec3,
    ti: Vec3,
    tj: Vec3,
    active: bool,
}

/// Deterministic reduction of (count, max ratio, particle): counts add, the larger ratio wins,
/// ties go to the lower index — the result does not depend on how the work was split.
fn max_with_count(a: (u64, f64, u32), b: (u64, f64, u32)) -> (u64, f64, u32) {
    let c = a.0 + b.0;
    if b.1 > a.1 || (b.1 == a.1 && b.2 < a.2) {
        (c, b.1, b.2)
    } else {
        (c, a.1, a.2)
    }
}

/// A pair loop's contact count and largest overlap ratio, (count, ratio, particle): the
/// particle is the smaller sphere of the pair (ties: the lower index), u32::MAX for none.
/// Folded with [`max_with_count`], so that serial and parallel loops report the same.
#[inline(always)]
fn tally_contact(t: &mut (u64, f64, u32), ratio: f64, i: usize, j: usize, radius: &[f64]) {
    t.0 += 1;
    let p = if radius[i] <= radius[j] {
        i as u32
    } else {
        j as u32
    };
    if ratio > t.1 || (ratio == t.1 && p < t.2) {
        t.1 = ratio;
        t.2 = p;
    }
}

/// One listed pair k = (i, j) of a pair loop, with the charge stage's per-contact pass when
/// `CHARGE` (and `charge` is given: the per-pair state and the index `kk` of the pair in it):
/// in contact, the contact's charge state is updated and listed ([`PairCharging::touch`],
/// [`PairCharging::record`]); apart, its contact ends.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_with_charge<const CHARGE: bool>(
    ctx: &PairCtx,
    s: &Spheres,
    i: usize,
    j: usize,
    k: usize,
    h: &mut ContactHistory,
    charge: Option<(&PairCharging, &mut PairState, usize, &mut PairLists)>,
) -> Option<(PairOut, f64)> {
    match (CHARGE, charge) {
        (true, Some((pc, ps, kk, lists))) => {
            let mut tap = PairTap::default();
            let res = ctx.pair(s, i, j, h, Some((pc, &mut *ps, kk, &mut tap)));
            if matches!(res, Some((_, ratio)) if ratio > 0.0) {
                pc.record(lists, i, j, k, &tap);
            } else {
                PairCharging::apart(ps, kk);
            }
            res
        }
        _ => ctx.pair(s, i, j, h, None),
    }
}

/// The whole simulated system. Serialisable: a checkpoint is this struct.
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
    #[serde(skip)]
    coeffs: Vec<PairCoeffs>,
    #[serde(skip)]
    range: f64,
    #[serde(skip)]
    buf: Vec<PairBuf>,
    /// Stage timers (not serialised).
    #[serde(skip)]
    pub times: StageTimes,
    /// Electrostatic field stage (`None` = off; see [`crate::field`]).
    pub field: Option<crate::field::FieldStage>,
    /// Triboelectric charge stage (`None` = off; see [`crate::charge`]).
    pub charge: Option<crate::charge::ChargeStage>,
    /// Rigid multi-sphere clumps (their members are spheres of `spheres`).
    pub clumps: Clumps,
    /// Mass each sphere shows the contact laws (its own; a clump member: the clump's), kg.
    #[serde(skip)]
    contact_mass: Vec<f64>,
}

/// What a body added by [`WorldBuilder::insertion`] became.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placed {
    /// A plain sphere (index into [`World::spheres`]).
    Sphere(usize),
    /// A clump (index into [`World::clumps`]).
    Clump(usize),
}

/// Builds a [`World`] in code.
#[derive(Debug, Clone)]
pub struct WorldBuilder {
    domain: Domain,
    spheres: Spheres,
    materials: Vec<Material>,
    pairs: Vec<((u16, u16), PairProps)>,
    default_pair: Option<PairProps>,
    model: ContactModel,
    walls: Vec<Wall>,
    gravity: Vec3,
    dt: Option<f64>,
    skin: Option<f64>,
    max_overlap_fraction: f64,
    sort_every: u64,
    clumps: Clumps,
}

impl WorldBuilder {
    /// A builder for the box `domain`; gravity −9.81 m/s² along z.
    pub fn new(domain: Domain) -> Self {
        WorldBuilder {
            domain,
            spheres: Spheres::default(),
            materials: Vec::new(),
            pairs: Vec::new(),
            default_pair: None,
            model: ContactModel::default(),
            walls: Vec::new(),
            gravity: [0.0, 0.0, -9.81],
            dt: None,
            skin: None,
            max_overlap_fraction: 0.2,
            sort_every: 1000,
            clumps: Clumps::default(),
        }
    }

    /// Adds a material; returns its index.
    pub fn material(&mut self, m: Material) -> u16 {
        self.materials.push(m);
        (self.materials.len() - 1) as u16
    }

    /// Sets the contact properties of materials `a` and `b` (symmetric).
    pub fn pair(&mut self, a: u16, b: u16, props: PairProps) -> &mut Self {
        self.pairs.push(((a, b), props));
        self
    }

    /// Contact properties for every pair not set with [`Self::pair`].
    pub fn default_pair(&mut self, props: PairProps) -> &mut Self {
        self.default_pair = Some(props);
        self
    }

    /// Adds a solid sphere at rest; returns its index.
    pub fn sphere(&mut self, material: u16, x: Vec3, radius: f64) -> usize {
        self.sphere_with(material, x, [0.0; 3], [0.0; 3], radius)
    }

    /// Adds a solid sphere with velocity and angular velocity; density from its material.
    pub fn sphere_with(
        &mut self,
        material: u16,
        x: Vec3,
        v: Vec3,
        omega: Vec3,
        radius: f64,
    ) -> usize {
        let density = self
            .materials
            .get(material as usize)
            .map(|m| m.density)
            .unwrap_or(f64::NAN);
        let id = self.spheres.len() as u64 + 1;
        self.spheres
            .push(id, material, x, v, omega, radius, density)
    }

    /// Adds a sphere with an explicit id and density (e.g. read from a data file).
    #[allow(clippy::too_many_arguments)]
    pub fn sphere_full(
        &mut self,
        id: u64,
        material: u16,
        x: Vec3,
        v: Vec3,
        omega: Vec3,
        radius: f64,
        density: f64,
    ) -> usize {
        self.spheres
            .push(id, material, x, v, omega, radius, density)
    }

    /// Adds a rigid clump at rest: `template` (at its real size, body frame = principal frame,
    /// e.g. from [`crate::powder::ShapeLibrary`] scaled with
    /// [`ClumpTemplate::scaled_to_diameter`]) with its centre of mass at `position` and
    /// orientation `orientation` (body → world). Mass and inertia are the template's, rescaled
    /// to the density of `material`. Returns the clump index (into [`World::clumps`]).
    pub fn clump(
        &mut self,
        material: u16,
        position: Vec3,
        orientation: Quat,
        template: &ClumpTemplate,
    ) -> usize {
        self.clump_with(
            material,
            position,
            orientation,
            [0.0; 3],
            [0.0; 3],
            template,
        )
    }

    /// Adds a rigid clump with a centre-of-mass velocity (m/s) and a world angular velocity
    /// (rad/s); see [`Self::clump`].
    pub fn clump_with(
        &mut self,
        material: u16,
        position: Vec3,
        orientation: Quat,
        velocity: Vec3,
        omega: Vec3,
        template: &ClumpTemplate,
    ) -> usize {
        let density = self
            .materials
            .get(material as usize)
            .map(|m| m.density)
            .unwrap_or(f64::NAN);
        let k = density / template.density;
        let mut b = BodyState::at_rest(
            position,
            orientation.normalized(),
            template.mass * k,
            template.inertia.map(|i| i * k),
        );
        b.velocity = velocity;
        b.set_angular_velocity(omega);
        let members: Vec<(Vec3, f64)> = template
            .spheres
            .iter()
            .map(|m| (m.centre, m.radius))
            .collect();
        self.push_clump(material, b, &members)
    }

    /// Adds every body of a rain insertion ([`crate::powder::insert::rain`]) of `material`:
    /// one-member bodies as plain spheres (the fast path), the others as clumps. `templates` are
    /// the templates the insertion was made from (their density is rescaled to the material's).
    /// Returns what each placed body became, in the order of `placed.bodies`.
    pub fn insertion(
        &mut self,
        material: u16,
        placed: &Insertion,
        templates: &[ClumpTemplate],
    ) -> Vec<Placed> {
        let density = self
            .materials
            .get(material as usize)
            .map(|m| m.density)
            .unwrap_or(f64::NAN);
        let mut out = Vec::with_capacity(placed.bodies.len());
        for b in &placed.bodies {
            let members = &placed.spheres[b.first_sphere..b.first_sphere + b.sphere_count];
            let t_density = templates
                .get(b.template)
                .map(|t| t.density)
                .unwrap_or(density);
            let k = density / t_density;
            if members.len() == 1 {
                let m = &members[0];
                out.push(Placed::Sphere(
                    self.sphere_with(material, m.centre, b.velocity, [0.0; 3], m.radius),
                ));
            } else {
                let mut st = BodyState::at_rest(
                    b.position,
                    b.orientation,
                    b.mass * k,
                    b.inertia.map(|i| i * k),
                );
                st.velocity = b.velocity;
                let mm: Vec<(Vec3, f64)> =
                    members.iter().map(|m| (m.body_offset, m.radius)).collect();
                out.push(Placed::Clump(self.push_clump(material, st, &mm)));
            }
        }
        out
    }

    /// Member spheres of a clump: (offset in the body frame, radius); mass shares by volume.
    fn push_clump(&mut self, material: u16, b: BodyState, members: &[(Vec3, f64)]) -> usize {
        let c = self.clumps.len();
        let vsum: f64 = members.iter().map(|m| m.1 * m.1 * m.1).sum();
        let w = b.angular_velocity();
        let mut entries = Vec::with_capacity(members.len());
        let first_id = self.spheres.len() as u64 + 1;
        for &(off, r) in members {
            let rw = crate::rigid::clumps::lever_arm(b.orientation, off);
            let x = add(b.position, rw);
            let v = add(b.velocity, crate::rigid::cross(w, rw));
            let id = self.spheres.len() as u64 + 1;
            let i = self.spheres.push(id, material, x, v, w, r, 1.0);
            let share = b.mass * r * r * r / vsum;
            self.spheres.mass[i] = share;
            self.spheres.inertia[i] = 0.4 * share * r * r;
            self.spheres.body[i] = member_label(c);
            entries.push((i as u32, off));
        }
        self.clumps.push(first_id, b, &entries)
    }

    /// The clumps added so far.
    pub fn clumps(&self) -> &Clumps {
        &self.clumps
    }

    /// Adds a wall.
    pub fn wall(&mut self, w: Wall) -> &mut Self {
        self.walls.push(w);
        self
    }

    /// Sets the contact model.
    pub fn model(&mut self, m: ContactModel) -> &mut Self {
        self.model = m;
        self
    }

    /// Sets gravity, m/s².
    pub fn gravity(&mut self, g: Vec3) -> &mut Self {
        self.gravity = g;
        self
    }

    /// Sets the time step (None = 0.2 × Rayleigh time of the smallest particle).
    pub fn dt(&mut self, dt: Option<f64>) -> &mut Self {
        self.dt = dt;
        self
    }

    /// Sets the Verlet skin, m (None = 0.2 × largest radius).
    pub fn skin(&mut self, skin: Option<f64>) -> &mut Self {
        self.skin = skin;
        self
    }

    /// Stop when an overlap exceeds this fraction of the smaller radius (default 0.2).
    pub fn max_overlap_fraction(&mut self, f: f64) -> &mut Self {
        self.max_overlap_fraction = f;
        self
    }

    /// Re-order particles every this many steps (0 = never; default 1000).
    pub fn sort_every(&mut self, n: u64) -> &mut Self {
        self.sort_every = n;
        self
    }

    /// The spheres added so far.
    pub fn spheres(&self) -> &Spheres {
        &self.spheres
    }

    /// Validates everything, mixes the pair coefficients, sets the time step and builds the
    /// neighbour list. Errors are one-line messages naming the bad item.
    pub fn build(self) -> Result<World, String> {
        let nm = self.materials.len();
        if nm == 0 {
            return Err("no material defined".into());
        }
        for m in &self.materials {
            m.validate()?;
        }
        for k in 0..3 {
            if !(self.domain.hi[k] > self.domain.lo[k]) {
                return Err(format!(
                    "domain: hi must exceed lo along {}",
                    ["x", "y", "z"][k]
                ));
            }
        }
        let mut props: Vec<Option<PairProps>> = vec![None; nm * nm];
        for &((a, b), p) in &self.pairs {
            if a as usize >= nm || b as usize >= nm {
                return Err(format!("pair ({a}, {b}): unknown material index"));
            }
            p.validate(&format!(
                "pair {}–{}",
                self.materials[a as usize].name, self.materials[b as usize].name
            ))?;
            props[a as usize * nm + b as usize] = Some(p);
            props[b as usize * nm + a as usize] = Some(p);
        }
        let mut pair_props = Vec::with_capacity(nm * nm);
        for a in 0..nm {
            for b in 0..nm {
                match props[a * nm + b].or(self.default_pair) {
                    Some(p) => pair_props.push(p),
                    None => {
                        // only an error if the pair can meet
                        pair_props.push(PairProps::default());
                    }
                }
            }
        }
        let s = &self.spheres;
        let mut used = vec![false; nm];
        for i in 0..s.len() {
            let m = s.material[i] as usize;
            if m >= nm {
                return Err(format!("particle {}: unknown material index {m}", s.id[i]));
            }
            used[m] = true;
            let r = s.radius[i];
            if !(r.is_finite() && r > 0.0) {
                return Err(format!(
                    "particle {}: radius must be > 0 m, got {r}",
                    s.id[i]
                ));
            }
            if !s.x[i].iter().all(|c| c.is_finite()) || !s.v[i].iter().all(|c| c.is_finite()) {
                return Err(format!(
                    "particle {}: non-finite position or velocity",
                    s.id[i]
                ));
            }
        }
        for (c, b) in self.clumps.state.iter().enumerate() {
            let ok = b.mass.is_finite()
                && b.mass > 0.0
                && b.inertia.iter().all(|&i| i.is_finite() && i > 0.0)
                && b.position
                    .iter()
                    .chain(b.velocity.iter())
                    .all(|x| x.is_finite())
                && b.angular_momentum.iter().all(|x| x.is_finite());
            if !ok {
                return Err(format!(
                    "clump {} (id {}): mass, inertia, position and velocity must be finite, mass and inertia > 0 (mass {:e} kg, inertia {:?} kg·m²)",
                    c, self.clumps.id[c], b.mass, b.inertia
                ));
            }
        }
        for w in &self.walls {
            if w.material as usize >= nm {
                return Err(format!(
                    "wall {}: unknown material index {}",
                    w.name, w.material
                ));
            }
        }
        // every pair of materials that can meet needs properties
        let mut meets: Vec<(usize, usize)> = Vec::new();
        for a in 0..nm {
            for b in a..nm {
                if used[a] && used[b] {
                    meets.push((a, b));
                }
            }
            if used[a] {
                for w in &self.walls {
                    let b = w.material as usize;
                    meets.push((a.min(b), a.max(b)));
                }
            }
        }
        for (a, b) in meets {
            if props[a * nm + b].is_none() && self.default_pair.is_none() {
                return Err(format!(
                    "no contact properties for the material pair {} – {}",
                    self.materials[a].name, self.materials[b].name
                ));
            }
        }
        // time step
        let mut t_r = f64::INFINITY;
        let mut smallest = 0usize;
        for i in 0..s.len() {
            let m = &self.materials[s.material[i] as usize];
            let t = rayleigh_time(s.radius[i], m.density, m.sim_youngs_modulus, m.poisson);
            if t < t_r {
                t_r = t;
                smallest = i;
            }
        }
        let dt = match self.dt {
            None => {
                if t_r.is_finite() {
                    DEFAULT_DT_FRACTION * t_r
                } else {
                    1e-6
                }
            }
            Some(dt) => {
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(format!("dt must be > 0 s, got {dt}"));
                }
                if t_r.is_finite() && dt > MAX_DT_FRACTION * t_r {
                    return Err(format!(
                        "unsafe time step: dt = {dt:.4e} s exceeds {MAX_DT_FRACTION} × the Rayleigh time {t_r:.4e} s of the smallest particle (id {}, radius {:.3e} m, E = {:.3e} Pa); use dt <= {:.4e} s (default {:.4e} s) or soften the modulus",
                        s.id[smallest],
                        s.radius[smallest],
                        self.materials[s.material[smallest] as usize].sim_youngs_modulus,
                        MAX_DT_FRACTION * t_r,
                        DEFAULT_DT_FRACTION * t_r
                    ));
                }
                dt
            }
        };
        let rmax = s.radius.iter().cloned().fold(0.0, f64::max);
        let skin = self.skin.unwrap_or(0.2 * rmax.max(1e-12));
        if !(skin.is_finite() && skin > 0.0) {
            return Err(format!("skin must be > 0 m, got {skin}"));
        }
        let n = s.len();
        let nw = self.walls.len();
        let mut world = World {
            domain: self.domain,
            spheres: self.spheres,
            materials: self.materials,
            pair_props,
            model: self.model,
            walls: self.walls,
            gravity: self.gravity,
            dt,
            skin,
            time: 0.0,
            step: 0,
            max_overlap_fraction: self.max_overlap_fraction,
            sort_every: self.sort_every,
            last_sort: 0,
            nlist: NeighborList::default(),
            wall_hist: vec![ContactHistory::default(); n * nw],
            stats: StepStats::default(),
            forces_valid: false,
            coeffs: Vec::new(),
            range: 0.0,
            buf: Vec::new(),
            times: StageTimes::default(),
            field: None,
            charge: None,
            clumps: self.clumps,
            contact_mass: Vec::new(),
        };
        world.prepare()?;
        world.rebuild(world.sort_every > 0)?;
        Ok(world)
    }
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
            })
            .collect();
        let names: Vec<String> = self.materials.iter().map(|m| m.name.clone()).collect();
        crate::contact::vdw::check_double_count(&self.model, &self.coeffs, &names)?;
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

    /// Mass each sphere shows the contact laws, kg: its own for a plain sphere, its clump's for a
    /// clump member (the body mass enters the effective mass of the damping, as in LIGGGHTS
    /// `fix multisphere`). Indexed like [`World::spheres`].
    pub fn contact_mass(&self) -> &[f64] {
        &self.contact_mass
    }

    fn update_contact_mass(&mut self) {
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

    /// Rebuilds the neighbour list (and re-orders particles when `sort`).
    fn rebuild(&mut self, sort: bool) -> Result<(), String> {
        let t0 = std::time::Instant::now();
        let n = self.spheres.len();
        for i in 0..n {
            let mut x = self.spheres.x[i];
            self.domain.wrap(&mut x);
            self.spheres.x[i] = x;
        }
        let rmax = self.spheres.radius.iter().cloned().fold(0.0, f64::max);
        let extra = self.skin + self.range;
        let width = 2.0 * rmax + extra;
        let mut grid = Grid::bin(&self.domain, &self.spheres.x, width)?;
        let mut remap: Option<Vec<u32>> = None;
        if sort && n > 0 {
            let order = grid.list.clone();
            let mut inv = vec![0u32; n];
            for (k, &o) in order.iter().enumerate() {
                inv[o as usize] = k as u32;
            }
            self.spheres.permute(&order);
            if !self.clumps.is_empty() {
                self.clumps.remap(&inv);
            }
            let nw = self.walls.len();
            if nw > 0 {
                let old = std::mem::take(&mut self.wall_hist);
                for &o in &order {
                    self.wall_hist
                        .extend_from_slice(&old[o as usize * nw..(o as usize + 1) * nw]);
                }
            }
            grid = Grid::bin(&self.domain, &self.spheres.x, width)?;
            remap = Some(inv);
            self.last_sort = self.step;
        }
        if !self.clumps.is_empty() {
            self.clumps.wrap(&self.domain);
        }
        self.nlist.build_excluding(
            &grid,
            &self.domain,
            &self.spheres.x,
            &self.spheres.radius,
            extra,
            remap.as_deref(),
            (!self.clumps.is_empty()).then_some(&self.spheres.body[..]),
        );
        if remap.is_some() {
            self.update_contact_mass();
        }
        self.times.neighbor += t0.elapsed().as_secs_f64();
        Ok(())
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), StabilityError> {
        if !self.forces_valid {
            // setup: forces of the initial state, springs not advanced (no time has passed)
            self.compute_forces_with(0.0, false);
            self.forces_valid = true;
        }
        let t0 = std::time::Instant::now();
        let dt = self.dt;
        let half = 0.5 * dt;
        {
            let s = &mut self.spheres;
            let (x, v, w) = (&mut s.x, &mut s.v, &mut s.omega);
            let (f, t, m, inertia) = (&s.force, &s.torque, &s.mass, &s.inertia);
            let kick_drift = |((((x, v), w), (f, t)), (m, inertia)): (
                (((&mut Vec3, &mut Vec3), &mut Vec3), (&Vec3, &Vec3)),
                (&f64, &f64),
            )| {
                let a = half / m;
                let b = half / inertia;
                for k in 0..3 {
                    v[k] += a * f[k];
                    x[k] += dt * v[k];
                    w[k] += b * t[k];
                }
            };
            if parallel() {
                x.par_iter_mut()
                    .zip(v.par_iter_mut())
                    .zip(w.par_iter_mut())
                    .zip(f.par_iter().zip(t.par_iter()))
                    .zip(m.par_iter().zip(inertia.par_iter()))
                    .with_min_len(2048)
                    .for_each(kick_drift);
            } else {
                x.iter_mut()
                    .zip(v.iter_mut())
                    .zip(w.iter_mut())
                    .zip(f.iter().zip(t.iter()))
                    .zip(m.iter().zip(inertia.iter()))
                    .for_each(kick_drift);
            }
        }
        if !self.clumps.is_empty() {
            // clumps: kick with the members' wrench, drift, move the members rigidly
            self.clumps.kick_drift(half, Some(dt));
            self.clumps.place(&mut self.spheres, &self.domain, true);
        }
        self.time += dt;
        self.step += 1;
        let t1 = std::time::Instant::now();
        self.times.integrate += (t1 - t0).as_secs_f64();
        let d2 = self.nlist.max_displacement_sq(&self.spheres.x);
        if 4.0 * d2 > self.skin * self.skin || !d2.is_finite() {
            if !d2.is_finite() {
                return Err(self.non_finite_error());
            }
            let sort = self.sort_every > 0 && self.step - self.last_sort >= self.sort_every;
            if let Err(msg) = self.rebuild(sort) {
                return Err(StabilityError {
                    step: self.step,
                    particle_id: 0,
                    message: msg,
                });
            }
        } else {
            self.times.neighbor += t1.elapsed().as_secs_f64();
        }
        // the charge stage's per-contact pass runs inside this pair loop; its transfers,
        // relaxation and breakdown follow
        self.compute_forces_with(self.dt, true);
        if let Some(mut c) = self.charge.take() {
            let r = c.apply(self, self.dt);
            self.charge = Some(c);
            if let Err(message) = r {
                return Err(StabilityError {
                    step: self.step,
                    particle_id: 0,
                    message,
                });
            }
        }
        let t2 = std::time::Instant::now();
        let bad = {
            let s = &mut self.spheres;
            let (v, w) = (&mut s.v, &mut s.omega);
            let (f, t, m, inertia) = (&s.force, &s.torque, &s.mass, &s.inertia);
            let kick = |(((v, w), (f, t)), (m, inertia)): (
                ((&mut Vec3, &mut Vec3), (&Vec3, &Vec3)),
                (&f64, &f64),
            )| {
                let a = half / m;
                let b = half / inertia;
                for k in 0..3 {
                    v[k] += a * f[k];
                    w[k] += b * t[k];
                }
                !(v[0].is_finite()
                    && v[1].is_finite()
                    && v[2].is_finite()
                    && w[0].is_finite()
                    && w[1].is_finite()
                    && w[2].is_finite())
            };
            if parallel() {
                v.par_iter_mut()
                    .zip(w.par_iter_mut())
                    .zip(f.par_iter().zip(t.par_iter()))
                    .zip(m.par_iter().zip(inertia.par_iter()))
                    .with_min_len(2048)
                    .map(kick)
                    .any(|b| b)
            } else {
                v.iter_mut()
                    .zip(w.iter_mut())
                    .zip(f.iter().zip(t.iter()))
                    .zip(m.iter().zip(inertia.iter()))
                    .map(kick)
                    .fold(false, |a, b| a | b)
            }
        };
        let bad = bad
            || (!self.clumps.is_empty() && {
                self.clumps.kick_drift(half, None);
                self.clumps.place(&mut self.spheres, &self.domain, false);
                self.clumps.first_non_finite().is_some()
            });
        self.times.integrate += t2.elapsed().as_secs_f64();
        if bad {
            return Err(self.non_finite_error());
        }
        if self.stats.max_overlap_ratio > self.max_overlap_fraction {
            let i = self.stats.max_overlap_particle as usize;
            let m = &self.materials[self.spheres.material[i] as usize];
            // the guard is per member sphere: the overlap over the smaller contacting sphere's
            // radius; a clump member is named with its clump, whose mass drives the contact
            let member = clump_of(self.spheres.body[i])
                .and_then(|c| Some((self.clumps.id.get(c)?, self.clumps.state.get(c)?.mass)))
                .map(|(id, mass)| format!(", a member sphere of clump {id} of mass {mass:.3e} kg"))
                .unwrap_or_default();
            return Err(StabilityError {
                step: self.step,
                particle_id: self.spheres.id[i],
                message: format!(
                    "overlap {:.3} of the radius exceeds the limit {} (radius {:.3e} m, speed {:.3e} m/s{member}): likely cause: the contact is too soft for the impact speed (E = {:.3e} Pa) or the time step {:.3e} s is too large",
                    self.stats.max_overlap_ratio,
                    self.max_overlap_fraction,
                    self.spheres.radius[i],
                    crate::vec3::norm(self.spheres.v[i]),
                    m.sim_youngs_modulus,
                    self.dt
                ),
            });
        }
        Ok(())
    }

    fn non_finite_error(&self) -> StabilityError {
        let s = &self.spheres;
        let i = (0..s.len())
            .find(|&i| {
                !(s.x[i]
                    .iter()
                    .chain(s.v[i].iter())
                    .chain(s.omega[i].iter())
                    .all(|c| c.is_finite()))
            })
            .unwrap_or(0);
        StabilityError {
            step: self.step,
            particle_id: s.id.get(i).copied().unwrap_or(0),
            message: format!(
                "non-finite position, velocity or angular velocity: likely cause: the time step {:.3e} s is too large for the stiffness, or particles were created overlapping",
                self.dt
            ),
        }
    }

    /// Runs `steps` steps, calling `observer` after every `every` steps (and after the last).
    pub fn run<F: FnMut(&World)>(
        &mut self,
        steps: u64,
        every: u64,
        mut observer: F,
    ) -> Result<(), StabilityError> {
        for k in 1..=steps {
            self.step()?;
            if (every > 0 && k % every == 0) || k == steps {
                observer(self);
            }
        }
        Ok(())
    }

    /// Computes all forces and torques of the current state into `spheres.force`/`torque`,
    /// without advancing the contact springs (as at the start of a run).
    pub fn compute_forces(&mut self) {
        self.compute_forces_with(0.0, false);
    }

    /// Computes all forces; the contact springs and ages advance by `dt_hist`. With
    /// `charge_pass` (a step) the pair loop also runs the charge stage's per-contact pass
    /// ([`crate::charge::ChargeStage::pair_pass`]).
    fn compute_forces_with(&mut self, dt_hist: f64, charge_pass: bool) {
        let t0 = std::time::Instant::now();
        let n = self.spheres.len();
        if self.contact_mass.len() != n {
            self.update_contact_mass();
        }
        {
            // the invariant the unchecked reads of the pair loop rely on
            let s = &self.spheres;
            assert!(
                [
                    self.contact_mass.len(),
                    s.v.len(),
                    s.omega.len(),
                    s.radius.len(),
                    s.mass.len(),
                    s.material.len(),
                    s.charge.len(),
                    s.force.len(),
                    s.torque.len()
                ]
                .iter()
                .all(|&l| l == n),
                "particle arrays differ in length"
            );
            assert!(
                self.nlist.start.len() == n + 1,
                "neighbour list does not match the particles"
            );
            assert!(
                self.nlist.max_j < n as u32 || self.nlist.j.is_empty(),
                "neighbour list index out of range"
            );
        }
        let g = self.gravity;
        {
            let s = &mut self.spheres;
            let m = &s.mass;
            let init = |(i, (f, t)): (usize, (&mut Vec3, &mut Vec3))| {
                *f = scale(g, m[i]);
                *t = [0.0; 3];
            };
            if parallel() {
                s.force
                    .par_iter_mut()
                    .zip(s.torque.par_iter_mut())
                    .enumerate()
                    .with_min_len(4096)
                    .for_each(init);
            } else {
                s.force
                    .iter_mut()
                    .zip(s.torque.iter_mut())
                    .enumerate()
                    .for_each(init);
            }
        }
        let mut stats = StepStats::default();
        let mut charge = if charge_pass {
            self.charge.take()
        } else {
            None
        };
        {
            let mut pass = charge.as_mut().map(|c| c.pair_pass(self, dt_hist));
            if !parallel() {
                self.pairs_serial(&mut stats, dt_hist, pass.as_mut());
            } else {
                self.pairs_parallel(&mut stats, dt_hist, pass.as_mut());
            }
        }
        if charge.is_some() {
            self.charge = charge;
        }
        let t1 = std::time::Instant::now();
        self.times.pairs += (t1 - t0).as_secs_f64();
        if !self.walls.is_empty() && n > 0 {
            // the charge stage reads each particle–wall contact's overlap and approach speed
            // from this loop (no second Wall::contact per particle and wall)
            let nw = self.walls.len();
            let mut tap = if charge_pass {
                self.charge.as_mut().map(|c| c.take_wall_tap(n * nw))
            } else {
                None
            };
            self.wall_forces(&mut stats, dt_hist, tap.as_deref_mut());
            if let (Some(c), Some(tap)) = (self.charge.as_mut(), tap) {
                c.put_wall_tap(tap, self.step);
            }
        }
        self.times.walls += t1.elapsed().as_secs_f64();
        self.stats = stats;
        if let Some(mut f) = self.field.take() {
            f.apply(self);
            self.field = Some(f);
        }
        if !self.clumps.is_empty() {
            self.clumps.wrench(&self.spheres, self.gravity);
        }
    }

    fn pairs_serial(
        &mut self,
        stats: &mut StepStats,
        dt_hist: f64,
        charge: Option<&mut ChargePass>,
    ) {
        // two instances, so that the loop without the charge stage carries none of its tests
        if charge.is_some() {
            self.pairs_serial_with::<true>(stats, dt_hist, charge)
        } else {
            self.pairs_serial_with::<false>(stats, dt_hist, None)
        }
    }

    fn pairs_serial_with<const CHARGE: bool>(
        &mut self,
        stats: &mut StepStats,
        dt_hist: f64,
        mut charge: Option<&mut ChargePass>,
    ) {
        let ctx = PairCtx::new(
            &self.domain,
            &self.contact_mass,
            &self.coeffs,
            self.materials.len(),
            &self.model,
            dt_hist,
            self.range,
        );
        let nl = &mut self.nlist;
        let s = &mut self.spheres;
        let n = s.len();
        let mut tally = (0u64, 0.0f64, u32::MAX);
        if CHARGE {
            if let Some(c) = charge.as_mut() {
                // one list in the serial loop: everything in pair order
                if c.2.is_empty() {
                    c.2.push(PairLists::default());
                }
            }
        }
        for i in 0..n {
            let (a, b) = (nl.start[i] as usize, nl.start[i + 1] as usize);
            if a == b {
                continue;
            }
            // i's sums stay in registers over its row; j's are scattered. The order of the
            // additions into each particle is still that of the pair list: every contribution to
            // i from earlier rows (as j) is already in s.force[i].
            let mut fi = s.force[i];
            let mut ti = s.torque[i];
            for (kk, (&j, h)) in nl.j[a..b].iter().zip(nl.hist[a..b].iter_mut()).enumerate() {
                let j = j as usize;
                let k = a + kk;
                let ch = match charge.as_mut() {
                    Some(c) if CHARGE => Some((&c.0, &mut c.1, k, &mut c.2[0])),
                    _ => None,
                };
                let res = pair_with_charge::<CHARGE>(&ctx, s, i, j, k, h, ch);
                if let Some((out, ratio)) = res {
                    if ratio > 0.0 {
                        tally_contact(&mut tally, ratio, i, j, &s.radius);
                    }
                    fi = add(fi, out.force);
                    ti = add(ti, out.torque_i);
                    let fj = &mut s.force[j];
                    *fj = sub(*fj, out.force);
                    let tj = &mut s.torque[j];
                    *tj = add(*tj, out.torque_j);
                }
            }
            s.force[i] = fi;
            s.torque[i] = ti;
        }
        let (contacts, max_ratio, max_p) = tally;
        stats.contacts = contacts;
        stats.max_overlap_ratio = max_ratio;
        stats.max_overlap_particle = if max_p == u32::MAX { 0 } else { max_p };
    }

    fn pairs_parallel(
        &mut self,
        stats: &mut StepStats,
        dt_hist: f64,
        charge: Option<&mut ChargePass>,
    ) {
        // two instances, as in the serial path
        if charge.is_some() {
            self.pairs_parallel_with::<true>(stats, dt_hist, charge)
        } else {
            self.pairs_parallel_with::<false>(stats, dt_hist, None)
        }
    }

    fn pairs_parallel_with<const CHARGE: bool>(
        &mut self,
        stats: &mut StepStats,
        dt_hist: f64,
        charge: Option<&mut ChargePass>,
    ) {
        let ctx = PairCtx::new(
            &self.domain,
            &self.contact_mass,
            &self.coeffs,
            self.materials.len(),
            &self.model,
            dt_hist,
            self.range,
        );
        let np = self.nlist.len();
        if self.buf.len() != np {
            self.buf.resize(np, PairBuf::default());
        }
        // 1. every pair in parallel, over fixed-size pair chunks (no allocation)
        const CHUNK: usize = 1024;
        // the charge stage's per-pair state and its event list, in the same chunks (empty
        // without it)
        let (pc, mut ch_chunks): (
            Option<PairCharging>,
            Vec<(Option<PairState>, Option<&mut PairLists>)>,
        ) = match charge {
            Some((pc, st, ev)) => {
                ev.resize_with(np.div_ceil(CHUNK), PairLists::default);
                (
                    Some(*pc),
                    st.reborrow()
                        .chunks(CHUNK)
                        .into_iter()
                        .map(Some)
                        .zip(ev.iter_mut().map(Some))
                        .collect(),
                )
            }
            None => (
                None,
                std::iter::repeat_with(|| (None, None))
                    .take(np.div_ceil(CHUNK))
                    .collect(),
            ),
        };
        let (contacts, max_ratio, max_p) = {
            let nl = &mut self.nlist;
            let s = &self.spheres;
            let (pi, jv) = (&nl.pair_i, &nl.j);
            nl.hist
                .par_chunks_mut(CHUNK)
                .zip(self.buf.par_chunks_mut(CHUNK))
                .zip(ch_chunks.par_iter_mut())
                .enumerate()
                .map(|(c, ((h, b), (cst, cev)))| {
                    let base = c * CHUNK;
                    let mut tally = (0u64, 0.0f64, u32::MAX);
                    for (kk, (h, b)) in h.iter_mut().zip(b.iter_mut()).enumerate() {
                        let k = base + kk;
                        let i = pi[k] as usize;
                        let j = jv[k] as usize;
                        let ch = match (&pc, cev.as_deref_mut()) {
                            (Some(pc), Some(ev)) if CHARGE => {
                                cst.as_mut().map(|ps| (pc, ps, kk, &mut *ev))
                            }
                            _ => None,
                        };
                        let res = pair_with_charge::<CHARGE>(&ctx, s, i, j, k, h, ch);
                        match res {
                            Some((out, ratio)) => {
                                *b = PairBuf {
                                    f: out.force,
                                    ti: out.torque_i,
                                    tj: out.torque_j,
                                    active: true,
                                };
                                if ratio > 0.0 {
                                    tally_contact(&mut tally, ratio, i, j, &s.radius);
                                }
                            }
                            None => b.active = false,
                        }
                    }
                    tally
                })
                .reduce(|| (0u64, 0.0f64, u32::MAX), max_with_count)
        };
        // 2. gather in the serial order: first as j (ascending pair index), then as i
        {
            let nl = &self.nlist;
            let buf = &self.buf;
            let s = &mut self.spheres;
            s.force
                .par_iter_mut()
                .zip(s.torque.par_iter_mut())
                .enumerate()
                .with_min_len(1024)
                .for_each(|(p, (f, t))| {
                    let mut fp = *f;
                    let mut tp = *t;
                    for &k in &nl.rev_k[nl.rev_start[p] as usize..nl.rev_start[p + 1] as usize] {
                        let b = &buf[k as usize];
                        if b.active {
                            fp = sub(fp, b.f);
                            tp = add(tp, b.tj);
                        }
                    }
                    for b in &buf[nl.start[p] as usize..nl.start[p + 1] as usize] {
                        if b.active {
                            fp = add(fp, b.f);
                            tp = add(tp, b.ti);
                        }
                    }
                    *f = fp;
                    *t = tp;
                });
        }
        stats.contacts = contacts;
        stats.max_overlap_ratio = max_ratio;
        stats.max_overlap_particle = if max_p == u32::MAX { 0 } else { max_p };
    }

    fn wall_forces(&mut self, stats: &mut StepStats, dt: f64, charge_tap: Option<&mut [WallTap]>) {
        let nm = self.materials.len();
        let coeffs = &self.coeffs;
        let model = &self.model;
        let walls = &self.walls;
        let time = self.time;
        let range = self.range;
        let nw = walls.len();
        let s = &mut self.spheres;
        let (x, v, om, r, m, mat, q) = (
            &s.x,
            &s.v,
            &s.omega,
            &s.radius,
            &self.contact_mass,
            &s.material,
            &s.charge,
        );
        let one =
            |(i, ((f, t), hist)): (usize, ((&mut Vec3, &mut Vec3), &mut [ContactHistory])),
             mut tap: Option<&mut [WallTap]>| {
                let mut count = 0u64;
                let mut best = (0.0f64, u32::MAX);
                for (w, wall) in walls.iter().enumerate() {
                    let h = &mut hist[w];
                    let Some(c) = wall.contact(x[i], r[i], time, range) else {
                        if let Some(tp) = tap.as_deref_mut() {
                            tp[w] = WallTap::default();
                        }
                        if h.is_active() {
                            *h = ContactHistory::default();
                        }
                        continue;
                    };
                    if let Some(tp) = tap.as_deref_mut() {
                        tp[w] = WallTap::new(c.delta, -dot(sub(v[i], c.velocity), c.n));
                    }
                    let pc = &coeffs[mat[i] as usize * nm + wall.material as usize];
                    let mut g = ContactGeometry {
                        n: c.n,
                        delta: c.delta,
                        r_eff: r[i],
                        m_eff: m[i],
                        lever_i: r[i] - 0.5 * c.delta,
                        lever_j: 0.0,
                        vr: sub(v[i], c.velocity),
                        wr: scale(om[i], r[i]),
                        relrot: om[i],
                        liquid_bridge: false,
                    };
                    if let Some(cap) = &model.extra.capillary {
                        h.liquid_bridge = cap.bridge_state(h.liquid_bridge, &g);
                        g.liquid_bridge = h.liquid_bridge;
                    }
                    let extra = if model.extra.is_empty() {
                        0.0
                    } else {
                        model.extra.normal_force(
                            &g,
                            pc,
                            &PairBodies {
                                charge: [q[i], 0.0],
                                radius: [r[i], f64::INFINITY],
                            },
                        )
                    };
                    if c.delta <= 0.0 {
                        if h.age > 0.0 {
                            h.separate();
                        }
                        if extra != 0.0 {
                            *f = add(*f, scale(c.n, extra));
                        }
                        continue;
                    }
                    let out = resolve(model, pc, &g, h, dt, extra);
                    *f = add(*f, out.force);
                    *t = add(*t, out.torque_i);
                    count += 1;
                    let ratio = c.delta / r[i];
                    if ratio > best.0 {
                        best = (ratio, i as u32);
                    }
                }
                (count, best.0, best.1)
            };
        let combine = max_with_count;
        let (count, max_ratio, max_p) = match (parallel(), charge_tap) {
            (true, None) => s
                .force
                .par_iter_mut()
                .zip(s.torque.par_iter_mut())
                .zip(self.wall_hist.par_chunks_mut(nw))
                .enumerate()
                .with_min_len(1024)
                .map(|x| one(x, None))
                .reduce(|| (0u64, 0.0f64, u32::MAX), combine),
            (true, Some(tap)) => s
                .force
                .par_iter_mut()
                .zip(s.torque.par_iter_mut())
                .zip(self.wall_hist.par_chunks_mut(nw))
                .zip(tap.par_chunks_mut(nw))
                .enumerate()
                .with_min_len(1024)
                .map(|(i, (x, tp))| one((i, x), Some(tp)))
                .reduce(|| (0u64, 0.0f64, u32::MAX), combine),
            (false, None) => s
                .force
                .iter_mut()
                .zip(s.torque.iter_mut())
                .zip(self.wall_hist.chunks_mut(nw))
                .enumerate()
                .map(|x| one(x, None))
                .fold((0u64, 0.0f64, u32::MAX), combine),
            (false, Some(tap)) => s
                .force
                .iter_mut()
                .zip(s.torque.iter_mut())
                .zip(self.wall_hist.chunks_mut(nw))
                .zip(tap.chunks_mut(nw))
                .enumerate()
                .map(|(i, (x, tp))| one((i, x), Some(tp)))
                .fold((0u64, 0.0f64, u32::MAX), combine),
        };
        stats.wall_contacts = count;
        if max_ratio > stats.max_overlap_ratio {
            stats.max_overlap_ratio = max_ratio;
            stats.max_overlap_particle = max_p;
        }
    }

    /// Visits every particle–particle pair in contact: (i, j, history, geometry).
    /// For measurements (contact forces) and later stages (charge transfer).
    pub fn for_each_contact<F: FnMut(usize, usize, &ContactHistory, &ContactGeometry)>(
        &self,
        mut f: F,
    ) {
        let s = &self.spheres;
        let nl = &self.nlist;
        for i in 0..s.len() {
            for k in nl.start[i] as usize..nl.start[i + 1] as usize {
                let j = nl.j[k] as usize;
                if let Some(g) = geometry(&self.domain, s, &self.contact_mass, i, j) {
                    if g.delta > 0.0 {
                        f(i, j, &nl.hist[k], &g);
                    }
                }
            }
        }
    }
}

impl World {
    /// Visits every particle–particle contact with the force it carries now: `(i, j, force on i
    /// (N, j gets the opposite), normal force (N, + = repulsive))`. The contact laws are evaluated
    /// on a copy of each history, so the state is not changed. For contact-force measurements
    /// (e.g. the force in a region in front of the blade).
    pub fn for_each_contact_force<F: FnMut(usize, usize, Vec3, f64)>(&self, mut f: F) {
        let s = &self.spheres;
        let nl = &self.nlist;
        let nm = self.materials.len();
        for i in 0..s.len() {
            for k in nl.start[i] as usize..nl.start[i + 1] as usize {
                let j = nl.j[k] as usize;
                if let Some(g) = geometry(&self.domain, s, &self.contact_mass, i, j) {
                    if g.delta > 0.0 {
                        let c = &self.coeffs[s.material[i] as usize * nm + s.material[j] as usize];
                        let mut h = nl.hist[k];
                        let extra = if self.model.extra.is_empty() {
                            0.0
                        } else {
                            self.model.extra.normal_force(
                                &g,
                                c,
                                &PairBodies {
                                    charge: [s.charge[i], s.charge[j]],
                                    radius: [s.radius[i], s.radius[j]],
                                },
                            )
                        };
                        let out = resolve(&self.model, c, &g, &mut h, 0.0, extra);
                        f(i, j, out.force, out.normal);
                    }
                }
            }
        }
    }

    /// Visits every particle–wall contact with its force: `(particle, wall index, force on the
    /// particle (N), normal force (N))`; the state is not changed.
    pub fn for_each_wall_contact_force<F: FnMut(usize, usize, Vec3, f64)>(&self, mut f: F) {
        let s = &self.spheres;
        let nm = self.materials.len();
        let nw = self.walls.len();
        for i in 0..s.len() {
            for (w, wall) in self.walls.iter().enumerate() {
                let Some(c) = wall.contact(s.x[i], s.radius[i], self.time, 0.0) else {
                    continue;
                };
                if c.delta <= 0.0 {
                    continue;
                }
                let pc = &self.coeffs[s.material[i] as usize * nm + wall.material as usize];
                let g = ContactGeometry {
                    n: c.n,
                    delta: c.delta,
                    r_eff: s.radius[i],
                    m_eff: self.contact_mass[i],
                    lever_i: s.radius[i] - 0.5 * c.delta,
                    lever_j: 0.0,
                    vr: sub(s.v[i], c.velocity),
                    wr: scale(s.omega[i], s.radius[i]),
                    relrot: s.omega[i],
                    liquid_bridge: true,
                };
                let mut h = self.wall_hist[i * nw + w];
                let out = resolve(&self.model, pc, &g, &mut h, 0.0, 0.0);
                f(i, w, out.force, out.normal);
            }
        }
    }
}

/// Geometry of pair (i, j) if they overlap or are within reach (δ > −∞ means always computed).
#[inline(always)]
fn geometry(
    domain: &Domain,
    s: &Spheres,
    mass: &[f64],
    i: usize,
    j: usize,
) -> Option<ContactGeometry> {
    let xi = s.x[i];
    let xj = s.x[j];
    let mut d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
    domain.min_image(&mut d);
    let rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let ri = s.radius[i];
    let rj = s.radius[j];
    let r = rsq.sqrt();
    if r == 0.0 {
        return None;
    }
    let rinv = 1.0 / r;
    let n = [d[0] * rinv, d[1] * rinv, d[2] * rinv];
    let delta = ri + rj - r;
    let mi = mass[i];
    let mj = mass[j];
    let wi = s.omega[i];
    let wj = s.omega[j];
    Some(ContactGeometry {
        n,
        delta,
        r_eff: ri * rj / (ri + rj),
        m_eff: mi * mj / (mi + mj),
        lever_i: ri - 0.5 * delta,
        lever_j: rj - 0.5 * delta,
        vr: sub(s.v[i], s.v[j]),
        wr: [
            ri * wi[0] + rj * wj[0],
            ri * wi[1] + rj * wj[1],
            ri * wi[2] + rj * wj[2],
        ],
        relrot: sub(wi, wj),
        // in contact a bridge always joins the pair; the visitors only read pairs in contact
        liquid_bridge: delta > 0.0,
    })
}

/// True when the current rayon pool has more than one thread.
#[inline]
fn parallel() -> bool {
    rayon::current_num_threads() > 1
}

/// Read-only data of the pair loop.
struct PairCtx<'a> {
    /// Periodic length per axis (0 = not periodic).
    period: Vec3,
    /// Contact mass of each sphere ([`World::contact_mass`]).
    mass: &'a [f64],
    coeffs: &'a [PairCoeffs],
    nm: usize,
    model: &'a ContactModel,
    dt: f64,
    range: f64,
    has_extra: bool,
}

impl<'a> PairCtx<'a> {
    fn new(
        domain: &'a Domain,
        mass: &'a [f64],
        coeffs: &'a [PairCoeffs],
        nm: usize,
        model: &'a ContactModel,
        dt: f64,
        range: f64,
    ) -> Self {
        let mut period = [0.0; 3];
        for k in 0..3 {
            if domain.periodic[k] {
                period[k] = domain.length(k);
            }
        }
        PairCtx {
            period,
            mass,
            coeffs,
            nm,
            model,
            dt,
            range,
            has_extra: !model.extra.is_empty(),
        }
    }

    /// One pair: Some((force out, overlap ratio)) when a force acts (ratio 0 for beyond-contact).
    ///
    /// `i` and `j` must be below `s.len()`; every array of `s` has that length (the builder
    /// and `permute` keep them equal, and the neighbour list only holds indices below it).
    /// The hot loop therefore reads `s` without bounds checks (checked in debug builds).
    #[inline(always)]
    fn pair(
        &self,
        s: &Spheres,
        i: usize,
        j: usize,
        h: &mut ContactHistory,
        charge: Option<(&PairCharging, &mut PairState, usize, &mut PairTap)>,
    ) -> Option<(PairOut, f64)> {
        macro_rules! at {
            ($v:expr, $k:expr) => {{
                debug_assert!($k < $v.len());
                // SAFETY: see the doc comment: i, j < s.len() == $v.len().
                unsafe { *$v.get_unchecked($k) }
            }};
        }
        let xi = at!(s.x, i);
        let xj = at!(s.x, j);
        let mut d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
        for k in 0..3 {
            let l = self.period[k];
            if l > 0.0 {
                if d[k] > 0.5 * l {
                    d[k] -= l;
                } else if d[k] < -0.5 * l {
                    d[k] += l;
                }
            }
        }
        let rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let ri = at!(s.radius, i);
        let rj = at!(s.radius, j);
        let reach = ri + rj + self.range;
        if rsq >= reach * reach || rsq == 0.0 {
            if h.is_active() {
                *h = ContactHistory::default();
            }
            return None;
        }
        let r = rsq.sqrt();
        let rinv = 1.0 / r;
        let n = [d[0] * rinv, d[1] * rinv, d[2] * rinv];
        let delta = ri + rj - r;
        let mi = at!(self.mass, i);
        let mj = at!(self.mass, j);
        let wi = at!(s.omega, i);
        let wj = at!(s.omega, j);
        let mut g = ContactGeometry {
            n,
            delta,
            r_eff: ri * rj / (ri + rj),
            m_eff: mi * mj / (mi + mj),
            lever_i: ri - 0.5 * delta,
            lever_j: rj - 0.5 * delta,
            vr: sub(at!(s.v, i), at!(s.v, j)),
            wr: [
                ri * wi[0] + rj * wj[0],
                ri * wi[1] + rj * wj[1],
                ri * wi[2] + rj * wj[2],
            ],
            relrot: sub(wi, wj),
            liquid_bridge: false,
        };
        if let Some(cap) = &self.model.extra.capillary {
            h.liquid_bridge = cap.bridge_state(h.liquid_bridge, &g);
            g.liquid_bridge = h.liquid_bridge;
        }
        let ck = at!(s.material, i) as usize * self.nm + at!(s.material, j) as usize;
        let c = &self.coeffs[ck];
        let extra = if self.has_extra {
            self.model.extra.normal_force(
                &g,
                c,
                &PairBodies {
                    charge: [s.charge[i], s.charge[j]],
                    radius: [ri, rj],
                },
            )
        } else {
            0.0
        };
        if delta <= 0.0 {
            if h.age > 0.0 {
                h.separate();
            }
            if extra == 0.0 {
                return None;
            }
            return Some((
                PairOut {
                    force: scale(n, extra),
                    normal: extra,
                    ..Default::default()
                },
                0.0,
            ));
        }
        if let Some((pc, ps, kk, tap)) = charge {
            // in contact: the charge stage's per-contact pass (crate::charge)
            pc.touch(ps, kk, tap, ck, c, &g);
        }
        let out = resolve(self.model, c, &g, h, self.dt, extra);
        Some((out, delta / ri.min(rj)))
    }
}
