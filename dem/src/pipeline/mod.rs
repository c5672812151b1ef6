//! The pipeline: the ordered, named, timed stages that advance a [`World`]'s state by one step,
//! and their scratch. Each stage is a function over explicit borrows of the state (the charge
//! and field stages see it through [`crate::state::Env`]); nothing is taken out of the world
//! and put back.
//!
//! One step, in this order ([`STEP`]; velocity Verlet):
//! 1. **integrate** — half kick and drift of the spheres, v += ½dt F/m, x += dt v,
//!    ω += ½dt T/I ([`integrate`]); clumps are kicked with their members' wrench, drifted
//!    (translation, and rotation by the symplectic splitting of [`crate::rigid::rotation`]) and
//!    their members placed rigidly; time and step advance;
//! 2. **neighbors** — the Verlet list rebuilt (periodic positions wrapped, particles re-ordered
//!    every `sort_every` steps) when a particle moved more than skin/2 ([`neighbors`]);
//! 3. **pairs** — gravity, then every listed pair: geometry built once, the contact model
//!    ([`crate::contact::evaluate`]), with the field stage's metal cores the conductor force of
//!    a near pair (its force forms handed over by [`crate::field::FieldStage::prepare`] before
//!    the loop, timed as the field stage's, which also recomputes the held field there when it
//!    is stale), and, with the charge stage on, its per-contact pass as the loop's
//!    [`crate::contact::hook::PairHook`] ([`pairs`]);
//! 4. **walls** — every particle against every wall, through the same contact model; with the
//!    charge stage on, each (particle, wall) slot's overlap and approach speed are written for
//!    it ([`walls`]);
//! 5. **field** — the electrostatic forces of the particle charges ([`crate::field`]);
//! 6. **clumps** — the members' forces and torques summed to each clump in a fixed order;
//! 7. **charge** — the contact charging, relaxation through the films and breakdown from
//!    what the pair and wall loops saw this step ([`crate::charge`]);
//! 8. **integrate** — the second half kick (clumps: their members' velocities set), then the
//!    guards: a non-finite state names the particle and the stage whose force on it is not
//!    finite ([`Stage`]); an overlap above `max_overlap_fraction` of the radius names the
//!    particle and the likely cause.
//!
//! The first step of a run (and the first after a change that invalidates the forces) first
//! evaluates stages 3–6 at the initial state without advancing any spring (no time has
//! passed); [`World::compute_forces`] does the same on demand. A step with dt = 0 moves nothing
//! and only refreshes the forces (and, with the charge stage on, runs its pass at dt = 0).
//!
//! Rigid multi-sphere clumps ([`crate::rigid::clumps`]): their members are ordinary spheres of
//! the contact loops. Intra-clump pairs are left out of the neighbour list when it is built.
//! The damping of a contact sees the clump's mass as the member's mass
//! ([`World::contact_mass`]); the time step is the Rayleigh time of the smallest sphere,
//! members included.
//!
//! Determinism: pair forces are summed to each particle in the order of the pair list, which is
//! a pure function of the state. With one thread the loop scatters directly; with more threads
//! the pairs are evaluated in parallel into a buffer and gathered per particle in the same
//! order, so 1 and N threads give bit-identical results (tested).

pub(crate) mod integrate;
pub(crate) mod neighbors;
pub(crate) mod pairs;
pub(crate) mod walls;

#[cfg(test)]
mod tests;

use crate::contact::hook::NoHook;
use crate::particles::Spheres;
use crate::rigid::clumps::clump_of;
use crate::vec3::{scale, Vec3};
use crate::world::{env, StabilityError, StepStats, World};
use pairs::{pair_ctx, PairBuf};
use rayon::prelude::*;
use std::fmt;
use walls::wall_ctx;

/// A named stage of the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Velocity-Verlet kicks and drift (spheres and clumps).
    Integrate,
    /// Neighbour-list rebuild and re-ordering.
    Neighbors,
    /// Gravity and particle–particle contact forces (with the charge stage's per-contact pass).
    Pairs,
    /// Particle–wall contact forces.
    Walls,
    /// Electrostatic field forces.
    Field,
    /// Clump wrenches.
    Clumps,
    /// Charging, relaxation, breakdown.
    Charge,
}

impl Stage {
    /// The stage's name in messages and timers.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Integrate => "integrate",
            Stage::Neighbors => "neighbors",
            Stage::Pairs => "pairs",
            Stage::Walls => "walls",
            Stage::Field => "field",
            Stage::Clumps => "clumps",
            Stage::Charge => "charge",
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The stages of one step, in order (a stage that is off — no walls, no field, no clumps, no
/// charge — is skipped).
pub const STEP: [Stage; 8] = [
    Stage::Integrate,
    Stage::Neighbors,
    Stage::Pairs,
    Stage::Walls,
    Stage::Field,
    Stage::Clumps,
    Stage::Charge,
    Stage::Integrate,
];

/// Timers per stage, s (wall clock, not part of the state). The field and charge stages keep
/// their own (`FieldStage::time_s`, `ChargeStage::time_s`).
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

/// The pipeline's scratch: buffers reused from step to step (not part of the state).
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    /// Per-pair results of the parallel pair loop.
    buf: Vec<PairBuf>,
    /// The stages run, in order (tests only).
    #[cfg(test)]
    pub(crate) trace: Vec<Stage>,
    /// Leave the near conductor pairs to the field stage's own loop instead of the pair loop
    /// (tests only: the two must agree).
    #[cfg(test)]
    pub(crate) near_in_field: bool,
}

impl Scratch {
    #[inline(always)]
    fn enter(&mut self, _stage: Stage) {
        #[cfg(test)]
        self.trace.push(_stage);
    }
}

/// True when the current rayon pool has more than one thread.
#[inline]
pub(crate) fn parallel() -> bool {
    rayon::current_num_threads() > 1
}

impl World {
    /// Advances one time step: the stages of [`STEP`], in order.
    pub fn step(&mut self) -> Result<(), StabilityError> {
        if !self.forces_valid {
            // setup: forces of the initial state, springs not advanced (no time has passed)
            self.compute_forces_with(0.0, false);
            self.forces_valid = true;
            if let Some(i) = first_non_finite_force(&self.spheres) {
                return Err(self.non_finite_error_at(i));
            }
        }
        let t0 = std::time::Instant::now();
        let dt = self.dt;
        let half = 0.5 * dt;
        let par = parallel();
        self.scratch.enter(Stage::Integrate);
        integrate::kick_drift(&mut self.spheres, dt, self.local_damping, par);
        if !self.clumps.is_empty() {
            // clumps: kick with the members' wrench, drift, move the members rigidly
            self.clumps.kick_drift(half, self.local_damping, Some(dt));
            self.clumps.place(&mut self.spheres, &self.domain, true);
        }
        self.time += dt;
        self.step += 1;
        let t1 = std::time::Instant::now();
        self.times.integrate += (t1 - t0).as_secs_f64();
        self.scratch.enter(Stage::Neighbors);
        let d2 = self.nlist.max_displacement_sq(&self.spheres.x);
        if 4.0 * d2 > self.skin * self.skin || !d2.is_finite() {
            if !d2.is_finite() {
                return Err(self.non_finite_error());
            }
            let sort = self.sort_every > 0 && self.step - self.last_sort >= self.sort_every;
            if let Err(msg) = neighbors::rebuild(self, sort) {
                return Err(StabilityError {
                    step: self.step,
                    particle_id: 0,
                    message: format!("{} stage: {msg}", Stage::Neighbors),
                });
            }
        } else {
            self.times.neighbor += t1.elapsed().as_secs_f64();
        }
        // the charge stage's per-contact pass runs inside the pair and wall loops; its
        // transfers, relaxation and breakdown follow the forces
        self.compute_forces_with(dt, true);
        if let Some(c) = self.charge.as_mut() {
            self.scratch.enter(Stage::Charge);
            let r = c.apply(&env!(self), &mut self.spheres, dt);
            if let Err(message) = r {
                return Err(StabilityError {
                    step: self.step,
                    particle_id: 0,
                    message,
                });
            }
        }
        let t2 = std::time::Instant::now();
        self.scratch.enter(Stage::Integrate);
        let bad = integrate::kick(&mut self.spheres, half, self.local_damping, par);
        let bad = bad
            || (!self.clumps.is_empty() && {
                self.clumps.kick_drift(half, self.local_damping, None);
                self.clumps.place(&mut self.spheres, &self.domain, false);
                self.clumps.first_non_finite().is_some()
            });
        self.times.integrate += t2.elapsed().as_secs_f64();
        if bad {
            return Err(self.non_finite_error());
        }
        if self.stats.max_overlap_ratio > self.max_overlap_fraction {
            return Err(self.overlap_error());
        }
        Ok(())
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

    /// The force stages (pairs, walls, field, clumps); the contact springs and ages advance by
    /// `dt_hist`. With `charge_pass` (a step) the pair and wall loops also run the charge
    /// stage's per-contact pass.
    fn compute_forces_with(&mut self, dt_hist: f64, charge_pass: bool) {
        let t0 = std::time::Instant::now();
        let n = self.spheres.len();
        if self.contact_mass.len() != n {
            self.update_contact_mass();
        }
        self.update_member_arms();
        self.check_invariants();
        let par = parallel();
        self.scratch.enter(Stage::Pairs);
        gravity(&mut self.spheres, self.gravity, par);
        // the field stage's part before the pair loop: its held field when stale, and the near
        // conductor pairs, whose force the pair loop adds in its visit of each pair
        // (timed as the field stage's, not the pairs')
        let t_field = std::time::Instant::now();
        #[cfg(test)]
        let fused = !self.scratch.near_in_field;
        #[cfg(not(test))]
        let fused = true;
        let near = match self.field.as_mut().filter(|_| fused) {
            Some(f) => f.prepare(&env!(self), &self.spheres),
            None => None,
        };
        let t_field = t_field.elapsed();
        let near_in_pairs = near.is_some();
        let ctx = pair_ctx!(self, dt_hist).with_near(near);
        let chunk = if par { pairs::CHUNK } else { usize::MAX };
        let charge = self.charge.as_mut().filter(|_| charge_pass);
        let tally = match charge {
            Some(c) => {
                let (hook, mut locals) = c.pair_pass(&env!(self), &self.spheres, dt_hist, chunk);
                let (nl, s, buf) = (&mut self.nlist, &mut self.spheres, &mut self.scratch.buf);
                pairs::pair_stage(&ctx, nl, s, buf, &hook, &mut locals, par)
            }
            None => {
                let (nl, s, buf) = (&mut self.nlist, &mut self.spheres, &mut self.scratch.buf);
                let mut locals = vec![
                    ();
                    if par {
                        nl.len().div_ceil(pairs::CHUNK)
                    } else {
                        1
                    }
                ];
                pairs::pair_stage(&ctx, nl, s, buf, &NoHook, &mut locals, par)
            }
        };
        let mut stats = StepStats::default();
        let (contacts, max_ratio, max_p) = tally;
        stats.contacts = contacts;
        stats.max_overlap_ratio = max_ratio;
        stats.max_overlap_particle = if max_p == u32::MAX { 0 } else { max_p };
        let t1 = std::time::Instant::now();
        self.times.pairs += (t1 - t0).saturating_sub(t_field).as_secs_f64();
        if !self.walls.is_empty() && n > 0 {
            self.scratch.enter(Stage::Walls);
            let nw = self.walls.len();
            let step = self.step;
            let touch = self
                .charge
                .as_mut()
                .filter(|_| charge_pass)
                .map(|c| c.wall_slots(n * nw, step));
            let ctx = wall_ctx!(self, self.range);
            let (count, max_ratio, max_p) = walls::wall_forces(
                &ctx,
                &mut self.spheres,
                &mut self.wall_hist,
                dt_hist,
                touch,
                par,
            );
            stats.wall_contacts = count;
            if max_ratio > stats.max_overlap_ratio {
                stats.max_overlap_ratio = max_ratio;
                stats.max_overlap_particle = max_p;
            }
        }
        self.times.walls += t1.elapsed().as_secs_f64();
        self.stats = stats;
        if let Some(f) = self.field.as_mut() {
            self.scratch.enter(Stage::Field);
            f.apply(&env!(self), &mut self.spheres, near_in_pairs);
        }
        if !self.clumps.is_empty() {
            self.scratch.enter(Stage::Clumps);
            self.clumps.wrench(&self.spheres, self.gravity);
        }
    }

    /// The invariants the unchecked reads of the pair loop rely on.
    fn check_invariants(&self) {
        let s = &self.spheres;
        let n = s.len();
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

    /// The guard of a non-finite state: names the first such particle and the stage whose
    /// force on it is not finite ([`World::non_finite_stage`]).
    #[cold]
    fn non_finite_error(&self) -> StabilityError {
        self.non_finite_error_at(first_non_finite(&self.spheres).unwrap_or(0))
    }

    /// [`World::non_finite_error`] for particle `i`.
    #[cold]
    fn non_finite_error_at(&self, i: usize) -> StabilityError {
        let s = &self.spheres;
        let stage = self.non_finite_stage(i);
        StabilityError {
            step: self.step,
            particle_id: s.id.get(i).copied().unwrap_or(0),
            message: format!(
                "non-finite position, velocity, angular velocity or force (from the {stage} stage): likely cause: the time step {:.3e} s is too large for the stiffness, or particles were created overlapping",
                self.dt
            ),
        }
    }

    /// The electrostatic forces of the present state, N per sphere: the field stage alone
    /// (point charges, images, eq 10, and with `[field.conductors]` the near field of the cores
    /// and their induced dipoles), evaluated on a copy of the world so that the run's held field
    /// and caches are untouched. None without a field stage. The forces are the physical ones:
    /// the attraction of touching cores is not scaled by the cohesion scaling
    /// ([`crate::contact::PairCoeffs::cohesion_factor`]) as the run's own step scales it.
    pub fn field_forces(&self) -> Option<Vec<Vec3>> {
        let mut w = self.clone();
        for f in w.spheres.force.iter_mut() {
            *f = [0.0; 3];
        }
        // the physical forces: touching conductors unscaled by the cohesion scaling
        for c in w.coeffs.iter_mut() {
            c.cohesion_factor = 1.0;
        }
        let f = w.field.as_mut()?;
        f.apply(&env!(w), &mut w.spheres, false);
        Some(w.spheres.force)
    }

    /// The stage that made particle `i`'s state non-finite: `charge` when its charge is not
    /// finite; else the first force stage whose force on it is not finite, re-evaluated stage
    /// by stage on a copy at the current positions (non-finite velocities read as zero,
    /// springs not advanced); `integrate` when every force is finite (the step overflowed).
    #[cold]
    pub fn non_finite_stage(&self, i: usize) -> Stage {
        let s = &self.spheres;
        if i >= s.len() {
            return Stage::Integrate;
        }
        if !s.charge[i].is_finite() {
            return Stage::Charge;
        }
        if !s.x[i].iter().all(|c| c.is_finite()) {
            return Stage::Integrate;
        }
        let mut w = self.clone();
        w.charge = None;
        for v in w.spheres.v.iter_mut().chain(w.spheres.omega.iter_mut()) {
            if !v.iter().all(|c| c.is_finite()) {
                *v = [0.0; 3];
            }
        }
        let finite = |w: &World| w.spheres.force[i].iter().all(|c| c.is_finite());
        gravity(&mut w.spheres, w.gravity, false);
        let ctx = pair_ctx!(w, 0.0);
        let mut buf = Vec::new();
        pairs::pair_stage(
            &ctx,
            &mut w.nlist,
            &mut w.spheres,
            &mut buf,
            &NoHook,
            &mut [()],
            false,
        );
        if !finite(&w) {
            return Stage::Pairs;
        }
        if !w.walls.is_empty() {
            let ctx = wall_ctx!(w, w.range);
            walls::wall_forces(&ctx, &mut w.spheres, &mut w.wall_hist, 0.0, None, false);
            if !finite(&w) {
                return Stage::Walls;
            }
        }
        if let Some(f) = w.field.as_mut() {
            f.apply(&env!(w), &mut w.spheres, false);
            if !finite(&w) {
                return Stage::Field;
            }
        }
        if w.clumps.first_non_finite().is_some() {
            return Stage::Clumps;
        }
        Stage::Integrate
    }

    /// The overlap guard's message: the stage that saw the contact (pairs or walls), the two
    /// sides (particle and body ids, member radii, or the wall), the overlap, the approach
    /// speed and normal force, the contact mass the damping used against the exact effective
    /// mass at the contact, and the likely cause judged from these numbers.
    #[cold]
    fn overlap_error(&self) -> StabilityError {
        let i = self.stats.max_overlap_particle as usize;
        let w = self.worst_contact(i);
        let s = &self.spheres;
        let m = &self.materials[s.material[i] as usize];
        let side = |p: usize| -> String {
            let body = match clump_of(s.body[p]) {
                Some(c) => format!(
                    "member sphere of clump {} (body mass {:.3e} kg)",
                    self.clumps.id.get(c).copied().unwrap_or(0),
                    self.clumps.state.get(c).map_or(f64::NAN, |b| b.mass)
                ),
                None => format!("plain sphere (mass {:.3e} kg)", s.mass[p]),
            };
            format!(
                "particle {} (radius {:.3e} m, {body})",
                s.id[p], s.radius[p]
            )
        };
        let other = match w.other {
            Other::Sphere(j) => side(j),
            Other::Wall(k) => {
                format!(
                    "wall '{}' (moving at {:.3e} m/s)",
                    self.walls[k].name, w.wall_speed
                )
            }
            Other::None => "no contact found".into(),
        };
        let stage = match w.other {
            Other::Wall(_) => Stage::Walls,
            _ => Stage::Pairs,
        };
        // the overlap a free Hertz impact at this approach speed reaches with the exact
        // effective mass: δ = (15 m v² / (16 E* √R*))^(2/5)
        let e_star = w.e_star;
        let impact = (15.0 * w.m_exact * w.vn * w.vn / (16.0 * e_star * w.r_eff.sqrt())).powf(0.4);
        let r_min = w.r_min;
        // the overlap the Hertz spring needs to carry the contact's normal force statically
        let f_el = w.force_n.max(0.0);
        let stat = (f_el / (4.0 / 3.0 * e_star * w.r_eff.sqrt())).powf(2.0 / 3.0);
        let cause = if impact / r_min > self.max_overlap_fraction {
            format!(
                "an impact: at {:.3e} m/s approach the Hertz contact of E* = {:.3e} Pa reaches {:.3} of the radius; stiffen the contact (raise the softened modulus) or slow the impacts",
                w.vn, e_star, impact / r_min
            )
        } else if let Other::Wall(k) = w.other {
            if w.wall_speed > 0.0 {
                format!(
                    "the moving wall '{}' presses the particle into a jammed arch or chain with a normal force of {:.3e} N (static Hertz overlap {:.3} of the radius at E* = {e_star:.3e} Pa)",
                    self.walls[k].name, w.force_n, stat / r_min
                )
            } else {
                format!(
                    "a sustained load of {:.3e} N on a wall contact (static Hertz overlap {:.3} of the radius at E* = {e_star:.3e} Pa): the softened modulus is too low for the load",
                    w.force_n, stat / r_min
                )
            }
        } else {
            format!(
                "a sustained load of {:.3e} N through a force chain (static Hertz overlap {:.3} of the radius at E* = {e_star:.3e} Pa; impact overlap at this approach speed {:.3}): the softened modulus is too low for the load, or the time step {:.3e} s too large for the contact",
                w.force_n, stat / r_min, impact / r_min, self.dt
            )
        };
        StabilityError {
            step: self.step,
            particle_id: s.id[i],
            message: format!(
                "{stage} stage: overlap {:.3} of the smaller radius {:.3e} m exceeds the limit {} at the contact of {} with {other}: overlap {:.3e} m, approach speed {:.3e} m/s, normal force {:.3e} N, contact mass of the damping {:.3e} kg against the exact effective mass {:.3e} kg (E = {:.3e} Pa, dt = {:.3e} s); likely cause: {cause}",
                self.stats.max_overlap_ratio,
                r_min,
                self.max_overlap_fraction,
                side(i),
                w.delta,
                w.vn,
                w.force_n,
                w.m_damping,
                w.m_exact,
                m.sim_youngs_modulus,
                self.dt
            ),
        }
    }

    /// Inverse of the exact effective mass of sphere `p` for a normal impulse along `n` at
    /// its contact point, 1/kg: 1/m for a plain sphere; for a clump member
    /// 1/M + (r × n)ᵀ I⁻¹ (r × n) with r its lever arm from the clump's centre of mass.
    pub fn inverse_contact_mass_along(&self, p: usize, n: Vec3) -> f64 {
        let s = &self.spheres;
        match clump_of(s.body[p]) {
            Some(c) => {
                let b = &self.clumps.state[c];
                let mut arm = crate::vec3::sub(s.x[p], b.position);
                self.domain.min_image(&mut arm);
                b.inverse_mass_along(arm, n)
            }
            None => 1.0 / s.mass[p],
        }
    }

    /// The contact of sphere `i` with the largest overlap over the smaller radius, among its
    /// listed pairs and the walls (cold: the guard's message).
    #[cold]
    fn worst_contact(&self, i: usize) -> Worst {
        let s = &self.spheres;
        let nm = self.materials.len();
        let mut best = Worst::default();
        let consider = |best: &mut Worst, other: Other, ratio: f64, make: &dyn Fn() -> Worst| {
            if ratio > best.ratio {
                *best = Worst {
                    other,
                    ratio,
                    ..make()
                };
            }
        };
        for p in 0..s.len() {
            for k in self.nlist.start[p] as usize..self.nlist.start[p + 1] as usize {
                let j = self.nlist.j[k] as usize;
                if p != i && j != i {
                    continue;
                }
                let o = if p == i { j } else { p };
                let mut d = crate::vec3::sub(s.x[i], s.x[o]);
                self.domain.min_image(&mut d);
                let r = crate::vec3::norm(d);
                let delta = s.radius[i] + s.radius[o] - r;
                if delta <= 0.0 || r == 0.0 {
                    continue;
                }
                let r_min = s.radius[i].min(s.radius[o]);
                let n = scale(d, 1.0 / r);
                consider(&mut best, Other::Sphere(o), delta / r_min, &|| {
                    let c = &self.coeffs[s.material[i] as usize * nm + s.material[o] as usize];
                    let r_eff = s.radius[i] * s.radius[o] / (s.radius[i] + s.radius[o]);
                    let vn = -crate::vec3::dot(crate::vec3::sub(s.v[i], s.v[o]), n);
                    let inv = self.inverse_contact_mass_along(i, n)
                        + self.inverse_contact_mass_along(o, n);
                    let (mi, mo) = (self.contact_mass[i], self.contact_mass[o]);
                    Worst {
                        delta,
                        r_min,
                        r_eff,
                        e_star: c.e_star,
                        vn,
                        force_n: 4.0 / 3.0 * c.e_star * r_eff.sqrt() * delta.powf(1.5),
                        m_damping: if self.member_arms.is_empty() {
                            mi * mo / (mi + mo)
                        } else {
                            1.0 / inv
                        },
                        m_exact: 1.0 / inv,
                        ..Worst::default()
                    }
                });
            }
        }
        for (k, wall) in self.walls.iter().enumerate() {
            if let Some(c) = wall.contact(s.x[i], s.radius[i], self.time, 0.0) {
                if c.delta <= 0.0 {
                    continue;
                }
                let r = s.radius[i];
                consider(&mut best, Other::Wall(k), c.delta / r, &|| {
                    let pc = &self.coeffs[s.material[i] as usize * nm + wall.material as usize];
                    let vn = -crate::vec3::dot(crate::vec3::sub(s.v[i], c.velocity), c.n);
                    Worst {
                        delta: c.delta,
                        r_min: r,
                        r_eff: r,
                        e_star: pc.e_star,
                        vn,
                        force_n: 4.0 / 3.0 * pc.e_star * r.sqrt() * c.delta.powf(1.5),
                        m_damping: if self.member_arms.is_empty() {
                            self.contact_mass[i]
                        } else {
                            1.0 / self.inverse_contact_mass_along(i, c.n)
                        },
                        m_exact: 1.0 / self.inverse_contact_mass_along(i, c.n),
                        wall_speed: crate::vec3::norm(c.velocity),
                        ..Worst::default()
                    }
                });
            }
        }
        best
    }
}

/// The other side of a contact named by the overlap guard.
#[derive(Debug, Clone, Copy, Default)]
enum Other {
    #[default]
    None,
    Sphere(usize),
    Wall(usize),
}

/// The contact with the largest overlap ratio of one sphere, as the guard reports it (SI).
#[derive(Debug, Clone, Copy, Default)]
struct Worst {
    other: Other,
    ratio: f64,
    delta: f64,
    r_min: f64,
    r_eff: f64,
    e_star: f64,
    /// Approach speed along the normal (positive: closing), m/s.
    vn: f64,
    /// Elastic (Hertz) normal force at the overlap, N.
    force_n: f64,
    m_damping: f64,
    m_exact: f64,
    /// Speed of the wall, m/s (0 for a sphere).
    wall_speed: f64,
}

/// The first sphere whose position, velocity or angular velocity is not finite.
fn first_non_finite(s: &Spheres) -> Option<usize> {
    (0..s.len()).find(|&i| {
        !(s.x[i]
            .iter()
            .chain(s.v[i].iter())
            .chain(s.omega[i].iter())
            .all(|c| c.is_finite()))
    })
}

/// The first sphere whose force or torque is not finite.
fn first_non_finite_force(s: &Spheres) -> Option<usize> {
    (0..s.len()).find(|&i| {
        !(s.force[i]
            .iter()
            .chain(s.torque[i].iter())
            .all(|c| c.is_finite()))
    })
}

/// Start of the force evaluation: every force is the body's weight m g, every torque zero.
fn gravity(s: &mut Spheres, g: Vec3, parallel: bool) {
    let init = |((f, t), &m): ((&mut Vec3, &mut Vec3), &f64)| {
        *f = scale(g, m);
        *t = [0.0; 3];
    };
    if parallel {
        s.force
            .par_iter_mut()
            .zip(s.torque.par_iter_mut())
            .zip(s.mass.par_iter())
            .with_min_len(4096)
            .for_each(init);
    } else {
        s.force
            .iter_mut()
            .zip(s.torque.iter_mut())
            .zip(s.mass.iter())
            .for_each(init);
    }
}
