//! Read-only visitors of the contacts: the geometry of every touching pair, and the force every
//! pair and particle–wall contact carries now — built and evaluated by the same code as the
//! step ([`ContactGeometry::pair`], [`crate::pipeline::walls::WallCtx::slot`],
//! [`crate::contact::evaluate`]) on a copy of each history, so the state is not changed.

use super::World;
use crate::contact::extra::PairBodies;
use crate::contact::{evaluate, ContactGeometry, ContactHistory, Side};
use crate::pipeline::walls::{wall_ctx, WallKin};
use crate::vec3::{axpy, scale, sub, Vec3};

/// The other body of a contact in a [`ContactRecord`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Other {
    /// Particle index j.
    Particle(usize),
    /// Wall index.
    Wall(usize),
}

/// One contact (δ > 0) and the force it carries now, split along the contact normal, as the
/// pair-force output writes it ([`World::for_each_contact_record`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRecord {
    /// Particle index i.
    pub i: usize,
    /// The other body.
    pub other: Other,
    /// Unit normal from the other body to i.
    pub n: Vec3,
    /// Overlap δ, m.
    pub overlap: f64,
    /// Contact point, m: the middle of the overlap on the line of centres (periodic images:
    /// measured from the centre of i).
    pub point: Vec3,
    /// Normal force on i, N: F_n n with F_n every term's normal force (Hertz, damping,
    /// cohesion, the extra terms), positive = repulsive.
    pub normal: Vec3,
    /// Tangential (friction) force on i, N: the total force less the normal part.
    pub tangential: Vec3,
}

impl ContactRecord {
    fn new(i: usize, other: Other, g: &ContactGeometry, x_i: Vec3, force: Vec3, f_n: f64) -> Self {
        let normal = scale(g.n, f_n);
        let tangential = sub(force, normal);
        ContactRecord {
            i,
            other,
            n: g.n,
            overlap: g.delta,
            point: axpy(x_i, -g.lever_i, g.n),
            normal,
            tangential,
        }
    }
}

impl World {
    /// The geometry of listed pair (i, j) now (None when the centres coincide).
    fn pair_geometry(&self, i: usize, j: usize) -> Option<ContactGeometry> {
        let s = &self.spheres;
        let (xi, xj) = (s.x[i], s.x[j]);
        let mut d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
        self.domain.min_image(&mut d);
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if r == 0.0 {
            return None;
        }
        let side = |p: usize| Side {
            radius: s.radius[p],
            mass: self.contact_mass[p],
            v: s.v[p],
            omega: s.omega[p],
        };
        let mut g = ContactGeometry::pair(d, r, side(i), side(j));
        if let (Some(a), Some(b)) = (self.member_arms.get(i), self.member_arms.get(j)) {
            let (mi, mj) = (self.contact_mass[i], self.contact_mass[j]);
            g.m_eff = crate::rigid::contact_mass::pair_effective_mass(a, b, mi, mj, g.n, g.m_eff);
        }
        Some(g)
    }

    /// Visits every particle–particle pair in contact: (i, j, history, geometry).
    /// For measurements (contact forces) and later stages (charge transfer). The geometry's
    /// liquid-bridge flag is set (a touching pair is always bridged when capillary forces are
    /// on).
    pub fn for_each_contact<F: FnMut(usize, usize, &ContactHistory, &ContactGeometry)>(
        &self,
        mut f: F,
    ) {
        let s = &self.spheres;
        let nl = &self.nlist;
        for i in 0..s.len() {
            for k in nl.start[i] as usize..nl.start[i + 1] as usize {
                let j = nl.j[k] as usize;
                if let Some(mut g) = self.pair_geometry(i, j) {
                    if g.delta > 0.0 {
                        g.liquid_bridge = true;
                        f(i, j, &nl.hist[k], &g);
                    }
                }
            }
        }
    }

    /// Visits every particle–particle contact with the force it carries now: `(i, j, force on i
    /// (N, j gets the opposite), normal force (N, + = repulsive))`, every registered term
    /// included (contact laws, and the extra terms: van der Waals, capillary, contact
    /// potential). For contact-force measurements (e.g. the force in a region in front of the
    /// blade).
    pub fn for_each_contact_force<F: FnMut(usize, usize, Vec3, f64)>(&self, mut f: F) {
        self.each_pair_force(|i, j, _, force, normal| f(i, j, force, normal));
    }

    /// Visits every particle–wall contact with its force: `(particle, wall index, force on the
    /// particle (N), normal force (N))`, every registered term included, as the step applies
    /// it (the extra terms' forces — van der Waals, capillary, contact potential — count, like
    /// the pair visitor's); the state is not changed.
    pub fn for_each_wall_contact_force<F: FnMut(usize, usize, Vec3, f64)>(&self, mut f: F) {
        self.each_wall_force(|i, w, _, force, normal| f(i, w, force, normal));
    }

    /// Visits every contact in touch (δ > 0) — particle pairs in the order of the pair list,
    /// then each particle's wall contacts — with its normal and tangential force, every
    /// registered term included, as the step applies them; the state is not changed. For the
    /// pair-force output, after a step.
    pub fn for_each_contact_record<F: FnMut(&ContactRecord)>(&self, mut f: F) {
        let x = &self.spheres.x;
        self.each_pair_force(|i, j, g, force, normal| {
            f(&ContactRecord::new(
                i,
                Other::Particle(j),
                g,
                x[i],
                force,
                normal,
            ))
        });
        self.each_wall_force(|i, w, g, force, normal| {
            f(&ContactRecord::new(
                i,
                Other::Wall(w),
                g,
                x[i],
                force,
                normal,
            ))
        });
    }

    /// Every touching listed pair in list order with its geometry and the force the step gives
    /// it: `(i, j, geometry, force on i (N), normal force (N))`, on a copy of its history.
    fn each_pair_force<F: FnMut(usize, usize, &ContactGeometry, Vec3, f64)>(&self, mut f: F) {
        let s = &self.spheres;
        let nl = &self.nlist;
        let nm = self.materials.len();
        let extra = self.model.extra_terms();
        for i in 0..s.len() {
            for k in nl.start[i] as usize..nl.start[i + 1] as usize {
                let j = nl.j[k] as usize;
                let Some(mut g) = self.pair_geometry(i, j) else {
                    continue;
                };
                if g.delta <= 0.0 {
                    continue;
                }
                let c = &self.coeffs[s.material[i] as usize * nm + s.material[j] as usize];
                let mut h = nl.hist[k];
                let bodies = || PairBodies {
                    charge: [s.charge[i], s.charge[j]],
                    radius: [s.radius[i], s.radius[j]],
                };
                if let Some(out) = evaluate(&self.model, extra, c, &mut g, &mut h, 0.0, bodies) {
                    f(i, j, &g, out.force, out.normal);
                }
            }
        }
    }

    /// Every touching particle–wall contact, particle by particle, with its geometry and the
    /// force the step gives it: `(i, wall index, geometry, force on i (N), normal force (N))`,
    /// on a copy of its history.
    fn each_wall_force<F: FnMut(usize, usize, &ContactGeometry, Vec3, f64)>(&self, mut f: F) {
        let nw = self.walls.len();
        if nw == 0 {
            return;
        }
        let s = &self.spheres;
        let extra = self.model.extra_terms();
        let ctx = wall_ctx!(self, 0.0);
        let p = WallKin::of(s);
        for i in 0..s.len() {
            for (w, wall) in self.walls.iter().enumerate() {
                let Some((mut g, pc, bodies)) = ctx.slot(&p, i, wall, 0.0) else {
                    continue;
                };
                if g.delta <= 0.0 {
                    continue;
                }
                let mut h = self.wall_hist[i * nw + w];
                if let Some(out) = evaluate(&self.model, extra, pc, &mut g, &mut h, 0.0, || bodies)
                {
                    f(i, w, &g, out.force, out.normal);
                }
            }
        }
    }
}
