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
use super::quat::Quat;
use super::{add, cross, scale, sub, Mat3, Vec3};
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
    /// Derived kinematics (rotation matrices, lever arms), rebuilt on demand; not serialised.
    #[serde(skip)]
    cache: Kinematics,
}

/// What the step derives from the orientations, once per drift: the rotation matrix of each
/// clump and the world-frame lever arm `R b_k` of each member, used by the placement, the second
/// half-step and the wrench alike (so all three see the same arms, bit for bit). `q[c]` is the
/// orientation row c was computed for: a row whose clump has turned since (or was changed from
/// outside) is recomputed before use, so the cache can never be stale.
#[derive(Debug, Clone, Default)]
struct Kinematics {
    q: Vec<Quat>,
    rot: Vec<Mat3>,
    /// Clump of each member entry.
    owner: Vec<u32>,
    /// World-frame lever arm of each member entry, m.
    arm: Vec<Vec3>,
    /// Scratch: member positions and velocities before the scatter into the spheres.
    x: Vec<Vec3>,
    v: Vec<Vec3>,
    /// Scratch: angular velocity of each clump.
    omega: Vec<Vec3>,
}

/// `R v`.
#[inline(always)]
fn mat_vec(r: &Mat3, v: Vec3) -> Vec3 {
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

/// World-frame lever arm `R(q) b` of a member at `b` in the body frame, m: the formula the
/// step uses (rotation matrix times offset), so members placed with it sit exactly where the
/// step would put them.
pub fn lever_arm(q: Quat, b: Vec3) -> Vec3 {
    mat_vec(&q.to_matrix(), b)
}

/// `Rᵀ v`.
#[inline(always)]
fn mat_t_vec(r: &Mat3, v: Vec3) -> Vec3 {
    [
        r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
        r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
        r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
    ]
}

/// World angular velocity `ω = R I⁻¹ Rᵀ L` from the cached rotation matrix.
#[inline(always)]
fn omega_of(b: &BodyState, r: &Mat3) -> Vec3 {
    let lb = mat_t_vec(r, b.angular_momentum);
    let i = b.inertia;
    mat_vec(r, [lb[0] / i[0], lb[1] / i[1], lb[2] / i[2]])
}

/// Rows per parallel chunk of the clump and member loops.
const CHUNK: usize = 512;

/// Runs `f(first_row, chunk_a, chunk_b)` over matching chunks of `a` and `b` (same length): in
/// parallel chunks of [`CHUNK`] rows when the pool has several threads, as one plain loop
/// otherwise. Each row is written by exactly one call, so the result does not depend on the
/// thread count. Returns whether any call returned true.
fn chunked<A: Send, B: Send, F>(a: &mut [A], b: &mut [B], f: F) -> bool
where
    F: Fn(usize, &mut [A], &mut [B]) -> bool + Sync,
{
    debug_assert_eq!(a.len(), b.len());
    if rayon::current_num_threads() > 1 && a.len() > CHUNK {
        a.par_chunks_mut(CHUNK)
            .zip(b.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(k, (a, b))| f(k * CHUNK, a, b))
            .reduce(|| false, |x, y| x | y)
    } else {
        f(0, a, b)
    }
}

/// The member-placement loop of [`Clumps::place`] over a range of clumps.
struct Rows<'a> {
    state: &'a [BodyState],
    start: &'a [u32],
    rot: &'a [Mat3],
    domain: &'a Domain,
    positions: bool,
    periodic: bool,
}

impl Rows<'_> {
    /// Members of clumps `c0..c1` (rows `start[c0]..start[c1]`): `out(row, x, v, ω)`; `x` is
    /// zero unless positions are placed.
    #[inline(always)]
    fn run<F: FnMut(usize, Vec3, Vec3, Vec3)>(
        &self,
        c0: usize,
        c1: usize,
        arm: &[Vec3],
        mut out: F,
    ) {
        for c in c0..c1 {
            let b = &self.state[c];
            let w = omega_of(b, &self.rot[c]);
            let (e0, e1) = (self.start[c] as usize, self.start[c + 1] as usize);
            for (e, &r) in (e0..e1).zip(arm[e0..e1].iter()) {
                let mut x = [0.0; 3];
                if self.positions {
                    x = add(b.position, r);
                    if self.periodic {
                        self.domain.wrap(&mut x);
                    }
                }
                out(e, x, add(b.velocity, cross(w, r)), w);
            }
        }
    }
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

    /// World-frame lever arm `q b_k` of every member entry (indexed like `member`), m, for the
    /// current orientations.
    pub fn arms(&mut self) -> &[Vec3] {
        self.refresh();
        &self.cache.arm
    }

    /// Brings the cached rotation matrices and lever arms up to the current orientations:
    /// rows whose orientation changed are recomputed (in parallel over clumps, then over
    /// members; each entry is a pure function of its clump's state, so the result does not
    /// depend on the thread count).
    fn refresh(&mut self) {
        let n = self.state.len();
        let nm = self.member.len();
        let k = &mut self.cache;
        if k.q.len() != n || k.owner.len() != nm {
            // first use, a checkpoint just loaded, or clumps were added: rebuild all
            let unset = Quat {
                w: f64::NAN,
                x: 0.0,
                y: 0.0,
                z: 0.0,
            };
            k.q = vec![unset; n];
            k.rot = vec![[[0.0; 3]; 3]; n];
            k.owner = vec![0; nm];
            for c in 0..n {
                for e in self.start[c]..self.start[c + 1] {
                    k.owner[e as usize] = c as u32;
                }
            }
            k.arm = vec![[0.0; 3]; nm];
        }
        let state = &self.state;
        let changed = chunked(&mut k.q, &mut k.rot, |first, q, rot| {
            let mut any = false;
            for (j, (q, r)) in q.iter_mut().zip(rot.iter_mut()).enumerate() {
                let o = state[first + j].orientation;
                if *q != o {
                    *q = o;
                    *r = o.to_matrix();
                    any = true;
                }
            }
            any
        });
        if changed {
            let (rot, offset) = (&k.rot, &self.offset);
            // the owner column rides along as the second (read-only) slice
            chunked(&mut k.arm, &mut k.owner, |first, arm, own| {
                for (j, (a, &c)) in arm.iter_mut().zip(own.iter()).enumerate() {
                    *a = mat_vec(&rot[c as usize], offset[first + j]);
                }
                false
            });
        }
    }

    /// Sums the members' forces and torques into each clump's wrench (see the module doc).
    pub fn wrench(&mut self, s: &Spheres, gravity: Vec3) {
        if self.state.is_empty() {
            return;
        }
        self.refresh();
        let (start, member, arm, state) = (&self.start, &self.member, &self.cache.arm, &self.state);
        chunked(&mut self.force, &mut self.torque, |first, f, t| {
            for (j, (f, t)) in f.iter_mut().zip(t.iter_mut()).enumerate() {
                let c = first + j;
                let mut fs = scale(gravity, state[c].mass);
                let mut ts = [0.0; 3];
                for k in start[c] as usize..start[c + 1] as usize {
                    let i = member[k] as usize;
                    let fc = sub(s.force[i], scale(gravity, s.mass[i]));
                    fs = add(fs, fc);
                    ts = add(ts, add(cross(arm[k], fc), s.torque[i]));
                }
                *f = fs;
                *t = ts;
            }
            false
        });
    }

    /// Half kick of every clump with its wrench over `h` and local damping `damping` (0: none;
    /// see [`super::body::Body::kick_damped`]); with `drift`, then drifts by `dt`.
    pub fn kick_drift(&mut self, h: f64, damping: f64, drift: Option<f64>) {
        let (force, torque) = (&self.force, &self.torque);
        let mut unit = vec![(); self.state.len()];
        chunked(&mut self.state, &mut unit, |first, st, _| {
            for (j, b) in st.iter_mut().enumerate() {
                if damping > 0.0 {
                    b.kick_damped(force[first + j], torque[first + j], h, damping);
                } else {
                    b.kick(force[first + j], torque[first + j], h);
                }
                if let Some(dt) = drift {
                    b.drift(dt);
                }
            }
            false
        });
    }

    /// Moves the members rigidly with their clumps: positions (when `positions`, wrapped into
    /// the periodic box), velocities and angular velocities, from the cached lever arms
    /// (recomputed only for clumps that turned). One thread: one loop over the clumps writing
    /// the spheres directly. Several: chunks of clumps compute their (contiguous) member rows
    /// in parallel into member order, then the rows are scattered into the spheres. A member
    /// belongs to one clump, every value is a pure function of its clump's state: the result
    /// does not depend on the thread count.
    pub fn place(&mut self, s: &mut Spheres, domain: &Domain, positions: bool) {
        if self.state.is_empty() {
            return;
        }
        self.refresh();
        let periodic = positions && domain.periodic.iter().any(|&p| p);
        let (state, start, k) = (&self.state[..], &self.start, &mut self.cache);
        let (rot, start) = (&k.rot, &start[..]);
        let rows = Rows {
            state,
            start,
            rot,
            domain,
            positions,
            periodic,
        };
        let n = state.len();
        let member = &self.member;
        if rayon::current_num_threads() <= 1 || n <= CHUNK {
            rows.run(0, n, &k.arm, |e, x, v, w| {
                let i = member[e] as usize;
                if positions {
                    s.x[i] = x;
                }
                s.v[i] = v;
                s.omega[i] = w;
            });
            return;
        }
        let nm = member.len();
        k.x.resize(nm, [0.0; 3]);
        k.v.resize(nm, [0.0; 3]);
        k.omega.resize(nm, [0.0; 3]);
        // split the member rows at the clump-chunk boundaries
        let mut parts = Vec::with_capacity(n / CHUNK + 1);
        let (mut xs, mut vs, mut ws) = (&mut k.x[..], &mut k.v[..], &mut k.omega[..]);
        let mut c0 = 0;
        while c0 < n {
            let c1 = (c0 + CHUNK).min(n);
            let len = (start[c1] - start[c0]) as usize;
            let (xa, xb) = std::mem::take(&mut xs).split_at_mut(len);
            let (va, vb) = std::mem::take(&mut vs).split_at_mut(len);
            let (wa, wb) = std::mem::take(&mut ws).split_at_mut(len);
            parts.push((c0, c1, xa, va, wa));
            (xs, vs, ws) = (xb, vb, wb);
            c0 = c1;
        }
        let arm = &k.arm;
        parts.par_iter_mut().for_each(|(c0, c1, xa, va, wa)| {
            let base = start[*c0] as usize;
            rows.run(*c0, *c1, arm, |e, x, v, w| {
                xa[e - base] = x;
                va[e - base] = v;
                wa[e - base] = w;
            });
        });
        drop(parts);
        for (e, &i) in member.iter().enumerate() {
            let i = i as usize;
            if positions {
                s.x[i] = k.x[e];
            }
            s.v[i] = k.v[e];
            s.omega[i] = k.omega[e];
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

    /// The parallel paths (more clumps than one chunk) give the serial result bit for bit:
    /// placement, wrench and kick–drift of 3000 spinning clumps on 1 and 3 threads.
    #[test]
    fn parallel_and_serial_clump_loops_are_bit_identical() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut s = Spheres::default();
                let mut c = Clumps::default();
                let domain = Domain {
                    lo: [0.0; 3],
                    hi: [1.0, 1.0, 1.0],
                    periodic: [true, true, false],
                };
                for k in 0..3000u64 {
                    let f = k as f64;
                    let mut b = BodyState::at_rest(
                        [(0.37 * f).fract(), (0.61 * f).fract(), 0.5],
                        Quat::from_axis_angle([1.0, f.sin(), 0.3], 0.01 * f),
                        1.0,
                        [1.0, 1.5 + 0.1 * f.cos(), 2.0],
                    );
                    b.velocity = [f.cos(), 0.1, -0.2];
                    b.set_angular_velocity([0.5, f.sin(), 2.0]);
                    let members: Vec<(u32, Vec3)> = (0..(1 + k % 4))
                        .map(|m| {
                            let i = s.len();
                            s.push(i as u64 + 1, 0, [0.0; 3], [0.0; 3], [0.0; 3], 0.01, 1.0);
                            s.force[i] = [0.1 * m as f64, f.cos(), 1.0];
                            s.torque[i] = [0.0, 0.01 * f.sin(), 0.0];
                            (i as u32, [0.02 * m as f64 - 0.03, 0.01, 0.0])
                        })
                        .collect();
                    c.push(k, b, &members);
                }
                c.place(&mut s, &domain, true);
                c.wrench(&s, [0.0, 0.0, -9.81]);
                c.kick_drift(1e-3, 0.0, Some(2e-3));
                c.place(&mut s, &domain, true);
                c.kick_drift(1e-3, 0.0, None);
                c.place(&mut s, &domain, false);
                (s.x, s.v, s.omega, c.state, c.force, c.torque)
            })
        };
        let (a, b) = (run(1), run(3));
        assert!(a.0 == b.0 && a.1 == b.1 && a.2 == b.2);
        assert!(a.3 == b.3 && a.4 == b.4 && a.5 == b.5);
    }
}
