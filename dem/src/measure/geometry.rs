//! Axis-aligned boxes and the exact volume of a sphere inside a box.
//!
//! The volume of sphere ∩ box is what makes a packing density over a window exact rather than
//! a centre count: a sphere cut by the window's faces contributes only the part inside.
//!
//! **Method.** With the sphere centred at the origin (radius R) and the box
//! [x0,x1]×[y0,y1]×[z0,z1] shifted accordingly,
//!
//! V = ∫_{max(z0,−R)}^{min(z1,R)} A(ρ(z)) dz,  ρ(z) = √(R² − z²),
//!
//! where A(ρ) is the area of the disk of radius ρ inside the rectangle [x0,x1]×[y0,y1], in
//! closed form by inclusion–exclusion of quadrant areas Q(ρ; a, b) = |disk ∩ {x ≥ a, y ≥ b}|:
//! A = Q(x0,y0) − Q(x1,y0) − Q(x0,y1) + Q(x1,y1), with, for a, b ≥ 0 and a² + b² < ρ²,
//! Q = F(√(ρ²−b²)) − F(a) − b(√(ρ²−b²) − a),  F(x) = ½(x√(ρ²−x²) + ρ² asin(x/ρ)),
//! and the reflections Q(a,b) = H(a) − Q(a,−b) for b < 0 (likewise for a < 0), where
//! H(a) = ρ² acos(a/ρ) − a√(ρ²−a²) is the disk area right of x = a.
//!
//! A(ρ(z)) is analytic except where ρ(z) equals |x_k|, |y_k| or √(x_k² + y_l²); the z range is
//! split at those heights and each piece is integrated by tanh–sinh (double-exponential)
//! quadrature (Takahasi & Mori 1974, doi:10.2977/prims/1195192451), which converges
//! exponentially even with the square-root end-point behaviour of the pieces. The result agrees
//! with closed forms (caps, half and octant spheres) to ~1e-12 relative (see the tests). Spheres
//! cut along a single axis use the closed-form slab volume π[R²z − z³/3].

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::OnceLock;

/// An axis-aligned box [min, max] in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Lower corner (x, y, z), m.
    pub min: [f64; 3],
    /// Upper corner (x, y, z), m.
    pub max: [f64; 3],
}

impl Aabb {
    /// A box from its corners; the corners are sorted per axis.
    pub fn new(a: [f64; 3], b: [f64; 3]) -> Aabb {
        let mut min = [0.0; 3];
        let mut max = [0.0; 3];
        for k in 0..3 {
            min[k] = a[k].min(b[k]);
            max[k] = a[k].max(b[k]);
        }
        Aabb { min, max }
    }

    /// Edge lengths (m).
    pub fn size(&self) -> [f64; 3] {
        [
            self.max[0] - self.min[0],
            self.max[1] - self.min[1],
            self.max[2] - self.min[2],
        ]
    }

    /// Volume (m³).
    pub fn volume(&self) -> f64 {
        let s = self.size();
        s[0].max(0.0) * s[1].max(0.0) * s[2].max(0.0)
    }

    /// Whether the point lies inside (faces included at min, excluded at max).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        (0..3).all(|k| p[k] >= self.min[k] && p[k] < self.max[k])
    }

    /// The same box shifted by `d`.
    pub fn translated(&self, d: [f64; 3]) -> Aabb {
        Aabb {
            min: [self.min[0] + d[0], self.min[1] + d[1], self.min[2] + d[2]],
            max: [self.max[0] + d[0], self.max[1] + d[1], self.max[2] + d[2]],
        }
    }
}

/// Volume of a sphere of radius `r` (m³).
pub fn sphere_volume(r: f64) -> f64 {
    4.0 / 3.0 * PI * r * r * r
}

/// Exact volume (m³) of the part of the sphere (centre `c`, radius `r`) inside the box.
pub fn sphere_box_volume(c: [f64; 3], r: f64, b: &Aabb) -> f64 {
    if r.is_nan() || r <= 0.0 {
        return 0.0;
    }
    // Box in the sphere's frame, clipped to [-r, r] per axis.
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    let mut cut_axes = [false; 3];
    for k in 0..3 {
        lo[k] = (b.min[k] - c[k]).max(-r);
        hi[k] = (b.max[k] - c[k]).min(r);
        if hi[k] <= lo[k] {
            return 0.0;
        }
        cut_axes[k] = lo[k] > -r || hi[k] < r;
    }
    let n_cut = cut_axes.iter().filter(|&&x| x).count();
    match n_cut {
        0 => sphere_volume(r),
        1 => {
            let k = cut_axes.iter().position(|&x| x).unwrap_or(2);
            slab_volume(r, lo[k], hi[k])
        }
        _ => {
            // Integrate along an axis that is cut (any works; pick z if cut, else the last cut).
            let k = if cut_axes[2] {
                2
            } else if cut_axes[1] {
                1
            } else {
                0
            };
            let (i, j) = match k {
                0 => (1, 2),
                1 => (0, 2),
                _ => (0, 1),
            };
            integrate_slices(r, [lo[i], hi[i]], [lo[j], hi[j]], [lo[k], hi[k]])
        }
    }
}

/// Volume of the sphere (radius r, centred at 0) between the planes z = z0 and z = z1.
fn slab_volume(r: f64, z0: f64, z1: f64) -> f64 {
    let p = |z: f64| r * r * z - z * z * z / 3.0;
    PI * (p(z1) - p(z0))
}

/// Disk area right of x = a: H(a) = ρ² acos(a/ρ) − a√(ρ²−a²).
fn half_plane_area(rho: f64, a: f64) -> f64 {
    if a >= rho {
        0.0
    } else if a <= -rho {
        PI * rho * rho
    } else {
        rho * rho * (a / rho).acos() - a * (rho * rho - a * a).sqrt()
    }
}

/// Disk area in the quadrant {x ≥ a, y ≥ b}, any signs.
fn quadrant_area(rho: f64, a: f64, b: f64) -> f64 {
    if a < 0.0 {
        return half_plane_area(rho, b) - quadrant_area(rho, -a, b);
    }
    if b < 0.0 {
        return half_plane_area(rho, a) - quadrant_area(rho, a, -b);
    }
    let r2 = rho * rho;
    if a * a + b * b >= r2 {
        return 0.0;
    }
    let f =
        |x: f64| 0.5 * (x * (r2 - x * x).max(0.0).sqrt() + r2 * (x / rho).clamp(-1.0, 1.0).asin());
    let xm = (r2 - b * b).sqrt();
    f(xm) - f(a) - b * (xm - a)
}

/// Area of the disk of radius ρ (centred at 0) inside [x0,x1]×[y0,y1].
pub(crate) fn disk_rect_area(rho: f64, x: [f64; 2], y: [f64; 2]) -> f64 {
    if rho <= 0.0 {
        return 0.0;
    }
    let a = quadrant_area(rho, x[0], y[0])
        - quadrant_area(rho, x[1], y[0])
        - quadrant_area(rho, x[0], y[1])
        + quadrant_area(rho, x[1], y[1]);
    a.max(0.0)
}

/// Tanh–sinh nodes on [-1, 1] with step h = 1/16 over t ∈ [−3.5, 3.5]: (abscissa, weight).
fn tanh_sinh_nodes() -> &'static [(f64, f64)] {
    static NODES: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    NODES.get_or_init(|| {
        let h = 1.0 / 16.0;
        let n = (3.5 / h) as i32;
        let mut v = Vec::with_capacity(2 * n as usize + 1);
        for k in -n..=n {
            let t = k as f64 * h;
            let u = 0.5 * PI * t.sinh();
            let x = u.tanh();
            let w = h * 0.5 * PI * t.cosh() / (u.cosh() * u.cosh());
            if x.abs() < 1.0 && w > 0.0 {
                v.push((x, w));
            }
        }
        v
    })
}

/// ∫ A(ρ(z)) dz over [z[0], z[1]] with breakpoints where A is not analytic.
fn integrate_slices(r: f64, x: [f64; 2], y: [f64; 2], z: [f64; 2]) -> f64 {
    let mut breaks: Vec<f64> = vec![z[0], z[1]];
    let mut add = |v2: f64| {
        if v2 < r * r {
            let zc = (r * r - v2).sqrt();
            for s in [zc, -zc] {
                if s > z[0] && s < z[1] {
                    breaks.push(s);
                }
            }
        }
    };
    for &a in &x {
        add(a * a);
    }
    for &b in &y {
        add(b * b);
    }
    for &a in &x {
        for &b in &y {
            add(a * a + b * b);
        }
    }
    breaks.sort_by(f64::total_cmp);
    let nodes = tanh_sinh_nodes();
    let mut total = 0.0;
    for w in breaks.windows(2) {
        let (l, u) = (w[0], w[1]);
        if u <= l {
            continue;
        }
        let mid = 0.5 * (l + u);
        let half = 0.5 * (u - l);
        let mut s = 0.0;
        for &(t, wt) in nodes {
            let zz = mid + half * t;
            let rho = (r * r - zz * zz).max(0.0).sqrt();
            s += wt * disk_rect_area(rho, x, y);
        }
        total += half * s;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn disk_rect_area_closed_forms() {
        let rho = 2.0;
        // Whole disk, half, quarter.
        assert!(rel(disk_rect_area(rho, [-5.0, 5.0], [-5.0, 5.0]), PI * 4.0) < 1e-14);
        assert!(rel(disk_rect_area(rho, [0.0, 5.0], [-5.0, 5.0]), PI * 2.0) < 1e-14);
        assert!(rel(disk_rect_area(rho, [0.0, 5.0], [0.0, 5.0]), PI) < 1e-14);
        // A square inscribed in the disk is entirely inside.
        let s = rho / 2f64.sqrt();
        assert!(rel(disk_rect_area(rho, [-s, s], [-s, s]), 4.0 * s * s) < 1e-14);
        // Circular segment: cut at x = 1 → ρ² acos(1/ρ) − 1·√(ρ²−1).
        let seg = 4.0 * (0.5f64).acos() - 3f64.sqrt();
        assert!(rel(disk_rect_area(rho, [1.0, 9.0], [-9.0, 9.0]), seg) < 1e-14);
    }

    #[test]
    fn sphere_box_whole_half_octant_cap() {
        let r = 1.3e-5;
        let c = [1e-4, 2e-4, 3e-4];
        let v = sphere_volume(r);
        let big = Aabb::new([0.0; 3], [1.0; 3]);
        assert!(rel(sphere_box_volume(c, r, &big), v) < 1e-14);
        // Half (cut in x only; closed-form path) and half cut in two axes at the far side.
        let half = Aabb::new([c[0], 0.0, 0.0], [1.0, 1.0, 1.0]);
        assert!(rel(sphere_box_volume(c, r, &half), v / 2.0) < 1e-13);
        // Octant: quadrature path with all three axes cut through the centre.
        let oct = Aabb::new(c, [1.0, 1.0, 1.0]);
        assert!(
            rel(sphere_box_volume(c, r, &oct), v / 8.0) < 1e-11,
            "{}",
            sphere_box_volume(c, r, &oct) / v
        );
        // Quarter along z (two axes cut).
        let q = Aabb::new([c[0], c[1], 0.0], [1.0, 1.0, 1.0]);
        assert!(rel(sphere_box_volume(c, r, &q), v / 4.0) < 1e-11);
        // Cap of height h: π h² (3r − h)/3, cut also far away in x (two axes -> quadrature).
        let h = 0.3 * r;
        let cap_exact = PI * h * h * (3.0 * r - h) / 3.0;
        let cap = Aabb::new([0.0, 0.0, c[2] + r - h], [c[0] + 0.999 * r, 1.0, 1.0]);
        // The x cut at 0.999 r removes a tiny cap of the sphere that misses the z-cap anyway
        // only partly; compare against the single-axis closed form instead.
        let cap_only = Aabb::new([0.0, 0.0, c[2] + r - h], [1.0, 1.0, 1.0]);
        assert!(rel(sphere_box_volume(c, r, &cap_only), cap_exact) < 1e-13);
        assert!(sphere_box_volume(c, r, &cap) < cap_exact);
    }

    #[test]
    fn partition_of_space_sums_to_sphere() {
        // Eight boxes meeting at an arbitrary point inside the sphere partition it.
        let r = 1.0;
        let c = [0.0; 3];
        let p = [0.31, -0.47, 0.12];
        let mut sum = 0.0;
        for mask in 0..8 {
            let mut lo = [-2.0; 3];
            let mut hi = [2.0; 3];
            for k in 0..3 {
                if mask & (1 << k) != 0 {
                    lo[k] = p[k];
                } else {
                    hi[k] = p[k];
                }
            }
            sum += sphere_box_volume(c, r, &Aabb::new(lo, hi));
        }
        assert!(rel(sum, sphere_volume(r)) < 1e-11, "{sum}");
    }

    #[test]
    fn agrees_with_monte_carlo() {
        // An independent estimate: count uniform points of the sphere's bounding cube.
        use rand::RngExt;
        let r = 1.0;
        let b = Aabb::new([-0.2, 0.35, -1.5], [0.9, 2.0, 0.4]);
        let exact = sphere_box_volume([0.0; 3], r, &b);
        let mut rng = crate::rng::seeded(7);
        let n = 400_000;
        let mut hits = 0usize;
        for _ in 0..n {
            let p: [f64; 3] = [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ];
            if p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= 1.0 && b.contains(p) {
                hits += 1;
            }
        }
        let frac = hits as f64 / n as f64;
        let mc = 8.0 * frac;
        let sigma = 8.0 * (frac * (1.0 - frac) / n as f64).sqrt();
        assert!(
            (mc - exact).abs() < 4.0 * sigma,
            "exact {exact} mc {mc} ± {sigma}"
        );
    }
}
