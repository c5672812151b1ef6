//! The clump table of a [`World`](crate::world::World): rigid multi-sphere bodies whose member
//! spheres are ordinary contact spheres of [`Spheres`].
//!
//! **Layout.** One row per clump (struct of arrays): its stable id, its [`BodyState`] (centre of
//! mass, velocity, orientation, world angular momentum, mass, principal moments), and the wrench
//! of the last force evaluation. Its members are a CSR range `start[c]..start[c + 1]` of
//! `member` (sphere index, kept current when the spheres are re-ordered) and `offset` (member
//! centre in the body's principal frame, m). A member sphere carries the label
//! `Spheres::body[i] = MEMBER | c` ([`member_label`]); a plain sphere keeps `body[i] == i`, so
//! "same body" is one compare, and the neighbour list leaves intra-body pairs out when it is
//! built (no per-contact cost).
//!
//! **Masses.** A member's `Spheres::mass` is its share of the body mass (by member-sphere volume;
//! the shares add up to the body mass M, so sums of sphere masses — mass flow, packing — stay
//! right). The contact laws see the **body mass** M as the member's mass in the effective mass
//! m* = m_i m_j/(m_i + m_j) of the damping (as LIGGGHTS `fix multisphere` and EDEM do): the
//! world keeps a per-sphere contact mass for that.
//!
//! **Wrench** (summed over members in CSR order, fixed, so runs are bit-identical):
//! `F = M g + Σ (F_i − m_i g)`, `T = Σ [(q b_i) × (F_i − m_i g) + τ_i]`, where `F_i` is the
//! member's total force (its gravity share `m_i g` included by the force stage, removed here
//! so that gravity acts at the centre of mass exactly) and `τ_i` its contact torque about its
//! own centre; the lever arm is `q b_i`, not `x_i − X`, so periodic wrapping of members does
//! not matter.
//!
//! **Step** (velocity Verlet, the rotation by the symplectic splitting of
//! [`rotation`](super::rotation)): `kick(F, T, h/2)`, `drift(h)`, place members
//! (`x_i = X + q b_i` wrapped into periodic boxes, `v_i = V + ω × q b_i`, `ω_i = ω`), forces,
//! wrench, `kick(F, T, h/2)`, member velocities. References: Favier et al., Eng. Comput. 16
//! (1999) 467, doi:10.1108/02644409910271894 (multi-sphere DEM); Kruggel-Emden et al., Powder
//! Technol. 171 (2007) 157, doi:10.1016/j.powtec.2006.10.004 (rotation of non-spherical DEM
//! bodies).

use super::body::BodyState;
use super::{add, cross, scale, sub, Vec3};
use crate::neighbor::Domain;
use crate::particles::Spheres;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Flag bit of a member label in `Spheres::body` (plain spheres have `body[i] == i < MEMBER`).
pub const MEMBER: u32 = 1 << 31;

/// The `Spheres::body` label of the members of clump `c`.
#[inline]
pub fn member_label(c: usize) -> u32 {
    MEMBER | c as u32
}

/// The clump of a sphere with label `body`, or `None` for a plain sphere.
#[inline]
pub fn clump_of(body: u32) -> Option<usize> {
    if body & MEMBER != 0 {
        Some((body & !MEMBER) as usize)
    } else {
        None
    }
}

/// All clumps of a world.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Clumps {
    /// Stable id of each clump (the id of its first member sphere when it was built).
    pub id: Vec<u64>,
    /// Rigid-body state of each clump.
    pub state: Vec<BodyState>,
    /// CSR row starts into `member`/`offset` (len = clumps + 1, or 0 when empty).
    pub start: Vec<u32>,
    /// Sphere index of each member.
    pub member: Vec<u32>,
    /// Member centre in the body (principal) frame, m.
    pub offset: Vec<Vec3>,
    /// Force on each clump from the last force evaluation (gravity included), N.
    pub force: Vec<Vec3>,
    /// Torque on each clump about its centre of mass, world frame, N·m.
    pub torque: Vec<Vec3>,
}

impl Clumps {
    /// Number of clumps.
    pub fn len(&self) -> usize {
        self.state.len()
    }

    /// True when there is no clump.
    pub fn is_empty(&self) -> bool {
        self.state.is_empty()
    }

    /// Member entries of clump `c` (indices into `member`/`offset`).
    #[inline]
    pub fn members(&self, c: usize) -> std::ops::Range<usize> {
        self.start[c] as usize..self.start[c + 1] as usize
    }

    /// Appends a clump with members `(sphere index, body-frame offset)`; returns its index.
    pub fn push(&mut self, id: u64, state: BodyState, members: &[(u32, Vec3)]) -> usize {
        if self.start.is_empty() {
            self.start.push(0);
        }
        for &(i, b) in members {
            self.member.push(i);
            self.offset.push(b);
        }
        self.start.push(self.member.len() as u32);
        self.id.push(id);
        self.state.push(state);
        self.force.push([0.0; 3]);
        self.torque.push([0.0; 3]);
        self.state.len() - 1
    }

    /// Follows a re-ordering of the spheres: `inv[old] = new` index.
    pub fn remap(&mut self, inv: &[u32]) {
        for m in self.member.iter_mut() {
            *m = inv[*m as usize];
        }
    }

    /// Sums the members' forces and torques into each clump's wrench (see the module doc).
    pub fn wrench(&mut self, s: &Spheres, gravity: Vec3) {
        let (start, member, offset) = (&self.start, &self.member, &self.offset);
        let one = |(c, ((f, t), b)): (usize, ((&mut Vec3, &mut Vec3), &BodyState))| {
            let mut fs = scale(gravity, b.mass);
            let mut ts = [0.0; 3];
            for k in start[c] as usize..start[c + 1] as usize {
                let i = member[k] as usize;
                let fc = sub(s.force[i], scale(gravity, s.mass[i]));
                let r = b.orientation.rotate(offset[k]);
                fs = add(fs, fc);
                ts = add(ts, add(cross(r, fc), s.torque[i]));
            }
            *f = fs;
            *t = ts;
        };
        if rayon::current_num_threads() > 1 {
            self.force
                .par_iter_mut()
                .zip(self.torque.par_iter_mut())
                .zip(self.state.par_iter())
                .enumerate()
                .with_min_len(512)
                .for_each(one);
        } else {
            self.force
                .iter_mut()
                .zip(self.torque.iter_mut())
                .zip(self.state.iter())
                .enumerate()
                .for_each(one);
        }
    }

    /// Half kick of every clump with its wrench over `h`; with `drift`, then drifts by `dt`.
    pub fn kick_drift(&mut self, h: f64, drift: Option<f64>) {
        let one = |((b, f), t): ((&mut BodyState, &Vec3), &Vec3)| {
            b.kick(*f, *t, h);
            if let Some(dt) = drift {
                b.drift(dt);
            }
        };
        if rayon::current_num_threads() > 1 {
            self.state
                .par_iter_mut()
                .zip(self.force.par_iter())
                .zip(self.torque.par_iter())
                .with_min_len(512)
                .for_each(one);
        } else {
            self.state
                .iter_mut()
                .zip(self.force.iter())
                .zip(self.torque.iter())
                .for_each(one);
        }
    }

    /// Moves the members rigidly with their clumps: positions (when `positions`, wrapped into
    /// the periodic box), velocities and angular velocities. Serial: a member belongs to one
    /// clump, the writes do not depend on the order.
    pub fn place(&self, s: &mut Spheres, domain: &Domain, positions: bool) {
        let periodic = domain.periodic.iter().any(|&p| p);
        for (c, b) in self.state.iter().enumerate() {
            let w = b.angular_velocity();
            for k in self.members(c) {
                let i = self.member[k] as usize;
                let r = b.orientation.rotate(self.offset[k]);
                if positions {
                    let mut x = add(b.position, r);
                    if periodic {
                        domain.wrap(&mut x);
                    }
                    s.x[i] = x;
                }
                s.v[i] = add(b.velocity, cross(w, r));
                s.omega[i] = w;
            }
        }
    }

    /// Wraps the centres of mass into the periodic box (members are placed from them).
    pub fn wrap(&mut self, domain: &Domain) {
        for b in self.state.iter_mut() {
            domain.wrap(&mut b.position);
        }
    }

    /// Index of the first clump whose state is not finite.
    pub fn first_non_finite(&self) -> Option<usize> {
        self.state.iter().position(|b| {
            !(b.position
                .iter()
                .chain(b.velocity.iter())
                .chain(b.angular_momentum.iter())
                .all(|c| c.is_finite())
                && b.orientation.w.is_finite())
        })
    }

    /// Linear momentum of all clumps Σ M V, kg·m/s.
    pub fn momentum(&self) -> Vec3 {
        let mut p = [0.0; 3];
        for b in &self.state {
            p = add(p, scale(b.velocity, b.mass));
        }
        p
    }

    /// Translational and rotational kinetic energy of all clumps, J.
    pub fn kinetic_energy(&self) -> (f64, f64) {
        let mut et = 0.0;
        let mut er = 0.0;
        for b in &self.state {
            let v = b.velocity;
            let t = 0.5 * b.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            et += t;
            er += b.kinetic_energy() - t;
        }
        (et, er)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::quat::Quat;

    #[test]
    fn labels_round_trip_and_plain_spheres_are_not_members() {
        assert_eq!(clump_of(member_label(0)), Some(0));
        assert_eq!(clump_of(member_label(12345)), Some(12345));
        assert_eq!(clump_of(7), None);
    }

    #[test]
    fn gravity_acts_at_the_centre_of_mass_whatever_the_member_shares() {
        // two members with unequal mass shares, no contact force: no torque, force M g
        let mut s = Spheres::default();
        let g = [0.0, 0.0, -9.81];
        let b = BodyState::at_rest([0.0; 3], Quat::IDENTITY, 3.0, [1.0, 2.0, 2.0]);
        for (k, m) in [(0, 0.5), (1, 2.5)] {
            s.push(k + 1, 0, [k as f64, 0.0, 0.0], [0.0; 3], [0.0; 3], 0.1, 1.0);
            s.mass[k as usize] = m;
            s.force[k as usize] = scale(g, m);
        }
        let mut c = Clumps::default();
        c.push(1, b, &[(0, [-0.5, 0.0, 0.0]), (1, [0.5, 0.0, 0.0])]);
        c.wrench(&s, g);
        assert_eq!(c.force[0], scale(g, 3.0));
        assert_eq!(c.torque[0], [0.0; 3]);
    }
}
