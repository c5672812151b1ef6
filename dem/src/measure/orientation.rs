//! Orientation of elongated multi-sphere bodies (clumps) in a region: nematic order parameters
//! against the vertical and the spreading direction.
//!
//! **Long axis.** For a body of member spheres k with mass shares m_k and centres x_k, the
//! mass-weighted second moment of the member centres about the body's centre of mass c,
//! M = Σ m_k (x_k − c)(x_k − c)ᵀ / Σ m_k, has its largest eigenvalue λ₁ along the body's long
//! axis n (cyclic Jacobi decomposition, [`crate::rigid::inertia::principal`]; a sphere's own
//! isotropic moment, (2/5) m r² I, would shift every eigenvalue alike and is left out).
//! Members split by a periodic boundary are unwrapped to the image nearest to the body's first
//! member. A body counts as elongated when λ₁ ≥ `anisotropy` · λ₂ (default 2; a
//! dimer has λ₂ = 0); a near-round body (a sphere with small satellites spread around it) has
//! no meaningful axis and is left out.
//!
//! **Order parameters.** For a unit vector e, S_e = ⟨P₂(n·e)⟩ = (3⟨(n·e)²⟩ − 1)/2 over the
//! elongated bodies whose centre of mass lies in the region: S = 0 for isotropic orientations,
//! 1 when every axis is along e, −1/2 when every axis is perpendicular to e. S_z < 0 is a bed
//! of bodies lying down; S_x > 0 is alignment with the spreading direction. The sample mean of
//! P₂ over N independent isotropic axes has the standard deviation √(1/(5N)) (Var P₂ = 1/5),
//! reported as `isotropic_sd` so that a value can be told from zero.
//!
//! Dense random packings of mildly elongated particles (dimers, spherocylinders, ellipsoids of
//! aspect ≈ 1.2–1.5) are denser than those of spheres (Donev et al., Science 303 (2004) 990,
//! doi:10.1126/science.1093010; Baule et al., Nat. Commun. 4 (2013) 2194,
//! doi:10.1038/ncomms3194); how the axes lie in a thin spread layer is what this measures.

use serde::{Deserialize, Serialize};

use super::geometry::Aabb;
use super::Snapshot;
use crate::rigid::inertia::principal;

/// Result of [`orientation`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Orientation {
    /// Multi-sphere bodies with their centre of mass in the region.
    pub bodies: usize,
    /// Of those, the elongated ones (λ₁ ≥ anisotropy · λ₂) that the order parameters average.
    pub elongated: usize,
    /// ⟨P₂(n·ẑ)⟩: 0 isotropic, 1 upright, −1/2 lying down (NaN without elongated bodies).
    pub order_z: f64,
    /// ⟨P₂(n·x̂)⟩ along the spreading direction.
    pub order_x: f64,
    /// ⟨P₂(n·ŷ)⟩ across the spreading direction.
    pub order_y: f64,
    /// √(1/(5N)): the standard deviation of an order parameter for N isotropic axes.
    pub isotropic_sd: f64,
}

/// Orientation of the elongated bodies whose centre of mass lies in `region` (see the module
/// doc); `anisotropy` is the eigenvalue ratio λ₁/λ₂ above which a body counts as elongated.
pub fn orientation(snap: &Snapshot, region: &Aabb, anisotropy: f64) -> Orientation {
    let mut out = Orientation {
        bodies: 0,
        elongated: 0,
        order_z: f64::NAN,
        order_x: f64::NAN,
        order_y: f64::NAN,
        isotropic_sd: f64::NAN,
    };
    let Some(bodies) = snap.bodies else {
        return out;
    };
    // members of each body, in sphere order (bodies are numbered densely from 0)
    let n_bodies = bodies.iter().copied().max().map_or(0, |b| b + 1);
    let mut start = vec![0usize; n_bodies + 1];
    for &b in bodies {
        start[b + 1] += 1;
    }
    for b in 0..n_bodies {
        start[b + 1] += start[b];
    }
    let mut fill = start.clone();
    let mut members = vec![0usize; bodies.len()];
    for (i, &b) in bodies.iter().enumerate() {
        members[fill[b]] = i;
        fill[b] += 1;
    }
    let (mut sum, mut count) = ([0.0f64; 3], 0usize);
    let mut local: Vec<[f64; 3]> = Vec::new();
    for b in 0..n_bodies {
        let list = &members[start[b]..start[b + 1]];
        if list.len() < 2 {
            continue;
        }
        // unwrap to the image nearest the first member
        let origin = snap.positions[list[0]];
        local.clear();
        let mut mass = 0.0;
        let mut c = [0.0; 3];
        for &i in list {
            let mut x = snap.positions[i];
            for a in 0..3 {
                if let Some([lo, hi]) = snap.periodic[a] {
                    let l = hi - lo;
                    x[a] -= l * ((x[a] - origin[a]) / l).round();
                }
            }
            let m = snap.masses[i];
            mass += m;
            for a in 0..3 {
                c[a] += m * x[a];
            }
            local.push(x);
        }
        if !(mass > 0.0) {
            continue;
        }
        for v in &mut c {
            *v /= mass;
        }
        // the centre of mass, folded back into the periodic box, must lie in the region
        let mut cf = c;
        for a in 0..3 {
            if let Some([lo, hi]) = snap.periodic[a] {
                cf[a] = lo + (cf[a] - lo).rem_euclid(hi - lo);
            }
        }
        if !(0..3).all(|a| cf[a] >= region.min[a] && cf[a] <= region.max[a]) {
            continue;
        }
        out.bodies += 1;
        let mut mm = [[0.0; 3]; 3];
        for (x, &i) in local.iter().zip(list) {
            let w = snap.masses[i] / mass;
            let d = [x[0] - c[0], x[1] - c[1], x[2] - c[2]];
            for r in 0..3 {
                for s in 0..3 {
                    mm[r][s] += w * d[r] * d[s];
                }
            }
        }
        // principal values ascending: the long axis is the last column
        let p = principal(&mm);
        let (l1, l2) = (p.moments[2], p.moments[1]);
        if !(l1 > 0.0) || l1 < anisotropy * l2 {
            continue;
        }
        let axis = [p.axes[0][2], p.axes[1][2], p.axes[2][2]];
        out.elongated += 1;
        count += 1;
        for a in 0..3 {
            sum[a] += 1.5 * axis[a] * axis[a] - 0.5;
        }
    }
    if count > 0 {
        let n = count as f64;
        out.order_x = sum[0] / n;
        out.order_y = sum[1] / n;
        out.order_z = sum[2] / n;
        out.isotropic_sd = (0.2 / n).sqrt();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dimers of two equal touching spheres (radius r) with the given axes, centred on a grid.
    fn dimers(axes: &[[f64; 3]], r: f64) -> (Vec<[f64; 3]>, Vec<f64>, Vec<f64>, Vec<usize>) {
        let (mut x, mut rad, mut m, mut body) = (vec![], vec![], vec![], vec![]);
        for (b, n) in axes.iter().enumerate() {
            let c = [(b % 10) as f64 * 1e-3, (b / 10) as f64 * 1e-3, 0.5e-3];
            for s in [-1.0, 1.0] {
                x.push([
                    c[0] + s * r * n[0],
                    c[1] + s * r * n[1],
                    c[2] + s * r * n[2],
                ]);
                rad.push(r);
                m.push(1.0);
                body.push(b);
            }
        }
        (x, rad, m, body)
    }

    fn region() -> Aabb {
        Aabb {
            min: [-1.0, -1.0, -1.0],
            max: [1.0, 1.0, 1.0],
        }
    }

    fn measure(axes: &[[f64; 3]], periodic: [Option<[f64; 2]>; 3]) -> Orientation {
        let (x, r, m, b) = dimers(axes, 10e-6);
        let v = vec![[0.0; 3]; x.len()];
        let mut s = Snapshot::spheres(0.0, &x, &v, &r, &m);
        s.bodies = Some(&b);
        s.periodic = periodic;
        orientation(&s, &region(), 2.0)
    }

    #[test]
    fn aligned_axes_give_the_closed_form_order() {
        let up = measure(&[[0.0, 0.0, 1.0]; 7], [None; 3]);
        assert_eq!((up.bodies, up.elongated), (7, 7));
        assert!((up.order_z - 1.0).abs() < 1e-12, "{up:?}");
        assert!((up.order_x + 0.5).abs() < 1e-12 && (up.order_y + 0.5).abs() < 1e-12);
        // axes at 45° in the x–z plane: P2(cos 45°) = (3/2)(1/2) − 1/2 = 1/4
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let tilt = measure(&[[h, 0.0, h]; 5], [None; 3]);
        assert!((tilt.order_z - 0.25).abs() < 1e-12 && (tilt.order_x - 0.25).abs() < 1e-12);
        assert!((tilt.order_y + 0.5).abs() < 1e-12);
        // the three order parameters always sum to zero (Σ n_a² = 1)
        assert!((tilt.order_x + tilt.order_y + tilt.order_z).abs() < 1e-12);
    }

    #[test]
    fn isotropic_axes_give_zero_within_the_stated_scatter() {
        // uniform directions on the sphere from a fixed low-discrepancy-free LCG
        let mut rng = crate::rng::seeded(12345);
        let mut u = || rand::RngExt::random::<f64>(&mut rng);
        let axes: Vec<[f64; 3]> = (0..2000)
            .map(|_| {
                let z = 2.0 * u() - 1.0;
                let phi = 2.0 * std::f64::consts::PI * u();
                let s = (1.0 - z * z).sqrt();
                [s * phi.cos(), s * phi.sin(), z]
            })
            .collect();
        let o = measure(&axes, [None; 3]);
        assert_eq!(o.elongated, 2000);
        assert!((o.isotropic_sd - (0.2f64 / 2000.0).sqrt()).abs() < 1e-15);
        for s in [o.order_x, o.order_y, o.order_z] {
            assert!(s.abs() < 4.0 * o.isotropic_sd, "{o:?}");
        }
    }

    #[test]
    fn a_body_split_by_the_periodic_boundary_is_unwrapped() {
        // one dimer along y straddling y = 0 of a periodic box [0, 1 mm]
        let x = vec![[0.5e-3, 0.995e-3, 0.5e-3], [0.5e-3, 0.005e-3, 0.5e-3]];
        let (r, m, b) = (vec![5e-6; 2], vec![1.0; 2], vec![0usize; 2]);
        let v = vec![[0.0; 3]; 2];
        let mut s = Snapshot::spheres(0.0, &x, &v, &r, &m);
        s.bodies = Some(&b);
        let wrapped = orientation(&s, &region(), 2.0);
        // without periodicity the "axis" spans the box; with it the 10 µm dimer lies along y
        s.periodic = [None, Some([0.0, 1e-3]), None];
        let o = orientation(&s, &region(), 2.0);
        assert_eq!(o.elongated, 1);
        assert!((o.order_y - 1.0).abs() < 1e-9, "{o:?}");
        assert!((wrapped.order_y - 1.0).abs() < 1e-9); // same axis direction either way
                                                       // the centre of mass folds to y ≈ 0 or 1 mm: a region in the middle holds no body
        let mid = Aabb {
            min: [-1.0, 0.2e-3, -1.0],
            max: [1.0, 0.8e-3, 1.0],
        };
        assert_eq!(orientation(&s, &mid, 2.0).bodies, 0);
        assert_eq!(orientation(&s, &region(), 2.0).bodies, 1);
    }

    #[test]
    fn round_bodies_and_spheres_are_left_out() {
        // a body of four spheres at the corners of a square: λ1 = λ2, no axis
        let x = vec![
            [1e-5, 0.0, 0.0],
            [-1e-5, 0.0, 0.0],
            [0.0, 1e-5, 0.0],
            [0.0, -1e-5, 0.0],
            [5e-4, 5e-4, 5e-4],
        ];
        let (r, m, b) = (vec![5e-6; 5], vec![1.0; 5], vec![0, 0, 0, 0, 1]);
        let v = vec![[0.0; 3]; 5];
        let mut s = Snapshot::spheres(0.0, &x, &v, &r, &m);
        s.bodies = Some(&b);
        let o = orientation(&s, &region(), 2.0);
        assert_eq!((o.bodies, o.elongated), (1, 0));
        assert!(o.order_z.is_nan());
        // without body ids nothing is a multi-sphere body
        s.bodies = None;
        assert_eq!(orientation(&s, &region(), 2.0).bodies, 0);
    }
}
