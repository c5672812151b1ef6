//! The integrate stage: velocity Verlet for the spheres (v += ½dt F/m, x += dt v, ω += ½dt T/I,
//! then after the forces the second half kick), elementwise, so 1 and N threads agree.
//!
//! With a local (non-viscous, Cundall) damping coefficient d > 0 each component of a kick is
//! scaled by 1 − d·sgn(Δv·(v + Δv)): shortened where it speeds the particle up along that axis,
//! lengthened where it slows it down (sgn 0 = 0), the force's gravity part included. The sign is
//! taken against the velocity the kick leads to, so a body at rest is damped from its first
//! kick. With d = 0 the kick is the plain one, bit for bit.

use crate::particles::Spheres;
use crate::vec3::Vec3;
use rayon::prelude::*;

/// First half kick and drift of every sphere by `dt`, with local damping `damping` (0: none).
pub(crate) fn kick_drift(s: &mut Spheres, dt: f64, damping: f64, parallel: bool) {
    if damping > 0.0 {
        verlet::<true, true>(s, 0.5 * dt, dt, damping, parallel);
    } else {
        verlet::<true, false>(s, 0.5 * dt, dt, 0.0, parallel);
    }
}

/// Second half kick (`half` = ½dt) of every sphere with local damping `damping`; true when a
/// velocity or angular velocity became non-finite.
pub(crate) fn kick(s: &mut Spheres, half: f64, damping: f64, parallel: bool) -> bool {
    if damping > 0.0 {
        verlet::<false, true>(s, half, 0.0, damping, parallel)
    } else {
        verlet::<false, false>(s, half, 0.0, 0.0, parallel)
    }
}

/// The sign of `x`: −1, 0 or +1.
#[inline(always)]
pub(crate) fn sgn(x: f64) -> f64 {
    ((x > 0.0) as i32 - (x < 0.0) as i32) as f64
}

/// One component's velocity change `dv` from velocity `v` under local damping `d`.
#[inline(always)]
pub(crate) fn damped(dv: f64, v: f64, d: f64) -> f64 {
    dv * (1.0 - d * sgn(dv * (v + dv)))
}

/// A half kick by `half` of every sphere, v += half F/m, ω += half T/I (with `DAMP`, each
/// component scaled by the local damping `d`), and with `DRIFT` the drift x += dt v; without
/// it, true when a velocity or angular velocity became non-finite.
fn verlet<const DRIFT: bool, const DAMP: bool>(
    s: &mut Spheres,
    half: f64,
    dt: f64,
    d: f64,
    parallel: bool,
) -> bool {
    let (x, v, w) = (&mut s.x, &mut s.v, &mut s.omega);
    let (f, t, m, inertia) = (&s.force, &s.torque, &s.mass, &s.inertia);
    let one = |((((x, v), w), (f, t)), (m, inertia)): (
        (((&mut Vec3, &mut Vec3), &mut Vec3), (&Vec3, &Vec3)),
        (&f64, &f64),
    )| {
        let a = half / m;
        let b = half / inertia;
        for k in 0..3 {
            if DAMP {
                v[k] += damped(a * f[k], v[k], d);
            } else {
                v[k] += a * f[k];
            }
            if DRIFT {
                x[k] += dt * v[k];
            }
            if DAMP {
                w[k] += damped(b * t[k], w[k], d);
            } else {
                w[k] += b * t[k];
            }
        }
        let finite = v[0].is_finite()
            && v[1].is_finite()
            && v[2].is_finite()
            && w[0].is_finite()
            && w[1].is_finite()
            && w[2].is_finite();
        !(DRIFT || finite)
    };
    if parallel {
        x.par_iter_mut()
            .zip(v.par_iter_mut())
            .zip(w.par_iter_mut())
            .zip(f.par_iter().zip(t.par_iter()))
            .zip(m.par_iter().zip(inertia.par_iter()))
            .with_min_len(2048)
            .map(one)
            .fold(|| false, |a, b| a | b)
            .reduce(|| false, |a, b| a | b)
    } else {
        x.iter_mut()
            .zip(v.iter_mut())
            .zip(w.iter_mut())
            .zip(f.iter().zip(t.iter()))
            .zip(m.iter().zip(inertia.iter()))
            .map(one)
            .fold(false, |a, b| a | b)
    }
}
