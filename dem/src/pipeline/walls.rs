//! The wall-forces stage: every particle against every wall, its geometry built once
//! ([`ContactGeometry::wall`]) and its force from the same [`crate::contact::evaluate`] as a
//! particle pair. For a stage that reads the wall contacts afterwards (the charge stage), the
//! loop writes what it saw on each (particle, wall) slot into the [`WallTouch`] slice it is
//! handed.

use super::pairs::{max_with_count, Tally, NO_TALLY};
use crate::contact::extra::PairBodies;
use crate::contact::hook::WallTouch;
use crate::contact::{evaluate, ContactGeometry, ContactHistory, ContactModel, PairCoeffs, Side};
use crate::particles::Spheres;
use crate::vec3::{add, dot, scale, Vec3};
use crate::walls::Wall;
use rayon::prelude::*;

/// Read-only data of the wall loop.
pub(crate) struct WallCtx<'a> {
    pub(crate) walls: &'a [Wall],
    pub(crate) coeffs: &'a [PairCoeffs],
    pub(crate) nm: usize,
    pub(crate) model: &'a ContactModel,
    /// Contact mass of each sphere.
    pub(crate) mass: &'a [f64],
    /// Members' levers for the exact effective mass (empty: none).
    pub(crate) arms: &'a [crate::rigid::contact_mass::MemberArm],
    pub(crate) time: f64,
    pub(crate) range: f64,
}

/// The [`WallCtx`] of world `$w`, slots visited within `$range` of touching (borrowing the
/// world's fields one by one, so that its spheres can be borrowed mutably beside it).
macro_rules! wall_ctx {
    ($w:expr, $range:expr) => {
        $crate::pipeline::walls::WallCtx {
            walls: &$w.walls,
            coeffs: &$w.coeffs,
            nm: $w.materials.len(),
            model: &$w.model,
            mass: &$w.contact_mass,
            arms: &$w.member_arms,
            time: $w.time,
            range: $range,
        }
    };
}
pub(crate) use wall_ctx;

/// The [`WallKin`] of spheres `$s` (borrowing the fields one by one, so that the forces can be
/// borrowed mutably beside it).
macro_rules! wall_kin {
    ($s:expr) => {
        WallKin {
            x: &$s.x,
            v: &$s.v,
            omega: &$s.omega,
            radius: &$s.radius,
            material: &$s.material,
            charge: &$s.charge,
        }
    };
}

/// The particle data the wall loop reads (borrowed apart from the forces it writes).
#[derive(Clone, Copy)]
pub(crate) struct WallKin<'a> {
    pub(crate) x: &'a [Vec3],
    pub(crate) v: &'a [Vec3],
    pub(crate) omega: &'a [Vec3],
    pub(crate) radius: &'a [f64],
    pub(crate) material: &'a [u16],
    pub(crate) charge: &'a [f64],
}

impl<'a> WallKin<'a> {
    /// The fields of `s`.
    pub(crate) fn of(s: &'a Spheres) -> Self {
        wall_kin!(s)
    }
}

impl WallCtx<'_> {
    /// The geometry, coefficients and body data of particle `i` against `wall`, if within
    /// `range` of touching: the one place the wall loop and the wall-force visitor build them.
    #[inline(always)]
    pub(crate) fn slot(
        &self,
        p: &WallKin,
        i: usize,
        wall: &Wall,
        range: f64,
    ) -> Option<(ContactGeometry, &PairCoeffs, PairBodies)> {
        let r = p.radius[i];
        let c = wall.contact(p.x[i], r, self.time, range)?;
        let mut g = ContactGeometry::wall(
            &c,
            Side {
                radius: r,
                mass: self.mass[i],
                v: p.v[i],
                omega: p.omega[i],
            },
        );
        if let Some(a) = self.arms.get(i) {
            g.m_eff = crate::rigid::contact_mass::wall_effective_mass(a, self.mass[i], g.n);
        }
        let pc = &self.coeffs[p.material[i] as usize * self.nm + wall.material as usize];
        let bodies = PairBodies {
            charge: [p.charge[i], 0.0],
            radius: [r, f64::INFINITY],
        };
        Some((g, pc, bodies))
    }

    /// Particle `i` against every wall: adds its wall forces and torques to `f` and `t`,
    /// advances (by `dt`) or clears its wall histories `hist[w]`, fills `tap[w]` when given;
    /// returns its wall contacts and largest overlap ratio. Inlined into each loop of
    /// [`wall_forces`], so that no call is made per particle.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn particle(
        &self,
        p: &WallKin,
        i: usize,
        f: &mut Vec3,
        t: &mut Vec3,
        hist: &mut [ContactHistory],
        mut tap: Option<&mut [WallTouch]>,
        dt: f64,
    ) -> Tally {
        let mut count = 0u64;
        let mut best = (0.0f64, u32::MAX);
        for (w, (wall, h)) in self.walls.iter().zip(hist.iter_mut()).enumerate() {
            let Some((mut g, pc, bodies)) = self.slot(p, i, wall, self.range) else {
                if let Some(tp) = tap.as_deref_mut() {
                    tp[w] = WallTouch::default();
                }
                if h.is_active() {
                    *h = ContactHistory::default();
                }
                continue;
            };
            if let Some(tp) = tap.as_deref_mut() {
                tp[w] = WallTouch {
                    delta: g.delta,
                    vn: -dot(g.vr, g.n),
                };
            }
            let Some(out) = evaluate(
                self.model,
                self.model.extra_terms(),
                pc,
                &mut g,
                h,
                dt,
                || bodies,
            ) else {
                continue;
            };
            if g.delta <= 0.0 {
                // beyond contact: the extra terms' normal force only
                *f = add(*f, scale(g.n, out.normal));
                continue;
            }
            *f = add(*f, out.force);
            *t = add(*t, out.torque_i);
            count += 1;
            let ratio = g.delta / p.radius[i];
            if ratio > best.0 {
                best = (ratio, i as u32);
            }
        }
        (count, best.0, best.1)
    }
}

/// The wall loop: adds each particle's wall forces and torques, advances (by `dt`) or clears
/// its wall histories `hist[i * n_walls + w]`, and fills `touch` (same layout) when given.
/// Returns the wall contacts and the largest overlap ratio.
pub(crate) fn wall_forces(
    ctx: &WallCtx,
    s: &mut Spheres,
    hist: &mut [ContactHistory],
    dt: f64,
    touch: Option<&mut [WallTouch]>,
    parallel: bool,
) -> Tally {
    let nw = ctx.walls.len();
    // the particle data read, borrowed apart from the forces written
    let p = wall_kin!(s);
    let (force, torque) = (&mut s.force, &mut s.torque);
    match (parallel, touch) {
        (true, None) => force
            .par_iter_mut()
            .zip(torque.par_iter_mut())
            .zip(hist.par_chunks_mut(nw))
            .enumerate()
            .with_min_len(1024)
            .map(|(i, ((f, t), h))| ctx.particle(&p, i, f, t, h, None, dt))
            .reduce(|| NO_TALLY, max_with_count),
        (true, Some(tap)) => force
            .par_iter_mut()
            .zip(torque.par_iter_mut())
            .zip(hist.par_chunks_mut(nw))
            .zip(tap.par_chunks_mut(nw))
            .enumerate()
            .with_min_len(1024)
            .map(|(i, (((f, t), h), tp))| ctx.particle(&p, i, f, t, h, Some(tp), dt))
            .reduce(|| NO_TALLY, max_with_count),
        (false, None) => force
            .iter_mut()
            .zip(torque.iter_mut())
            .zip(hist.chunks_mut(nw))
            .enumerate()
            .map(|(i, ((f, t), h))| ctx.particle(&p, i, f, t, h, None, dt))
            .fold(NO_TALLY, max_with_count),
        (false, Some(tap)) => force
            .iter_mut()
            .zip(torque.iter_mut())
            .zip(hist.chunks_mut(nw))
            .zip(tap.chunks_mut(nw))
            .enumerate()
            .map(|(i, (((f, t), h), tp))| ctx.particle(&p, i, f, t, h, Some(tp), dt))
            .fold(NO_TALLY, max_with_count),
    }
}
