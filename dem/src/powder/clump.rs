//! Multi-sphere rigid clumps: member spheres, mass, centre of mass and inertia tensor of
//! **overlapping** spheres, principal axes.
//!
//! A clump is the union of its member spheres with uniform density ρ; overlaps are counted once
//! (summing the spheres as if disjoint would overstate mass and inertia by the lens volumes).
//!
//! - One sphere: `V = 4/3 π R³`, `I = 2/5 m R²`.
//! - Two spheres (closed form): the union is `S1 + S2 − cap1 − cap2`, the two spherical caps of
//!   the lens cut by the radical plane at distance `a1 = (d² + R1² − R2²)/(2d)` from centre 1.
//!   For a cap `{s ≥ a}` of a sphere of radius R (s along its axis, from the sphere's centre):
//!   `V = π[R²s − s³/3]_a^R`, `∫s dV = π[R²s²/2 − s⁴/4]_a^R`, `∫s² dV = π[R²s³/3 − s⁵/5]_a^R`,
//!   `∫x² dV = (π/4)[R⁴s − 2R²s³/3 + s⁵/5]_a^R` for each transverse coordinate x.
//! - Three or more spheres (triple overlaps allowed): converged integration. Each slice x = const
//!   of the union is a union of disks of radii `√(R_i² − (x − x_i)²)`, whose area and moments
//!   are exact ([`silhouette`](super::shape::silhouette)); the slices are integrated along x by
//!   tanh–sinh between breakpoints — the spheres' ends `x_i ± R_i` and the x-extremes of every
//!   pairwise intersection circle, where the slice topology changes — so that each panel sees
//!   only endpoint singularities (of type `(x−x0)^{3/2}`), which tanh–sinh integrates to a
//!   relative error of about 1e-12.
//!
//! Inertia about the centre of mass `I = ρ (tr S 𝟙 − S)` with `S = ∫ r rᵀ dV`; the template is
//! stored in its principal frame (origin at the centre of mass, axes with I1 ≤ I2 ≤ I3), which is
//! the frame [`rigid::rotation`](crate::rigid::rotation) integrates in.

use super::numeric::tanh_sinh;
use super::shape::{silhouette, Disk, MajorAxis, ShapeMetrics};
use crate::rigid::inertia::{inertia_from_second_moment, mat_vec, principal, transpose};
use crate::rigid::quat::Quat;
use crate::rigid::{norm, sub, Mat3, Vec3};
use std::f64::consts::PI;

/// A member sphere: centre and radius (m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sphere {
    pub centre: Vec3,
    pub radius: f64,
}

/// Volume, first and second moments of a solid (unit density), about the coordinate origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VolumeMoments {
    /// V (m³).
    pub volume: f64,
    /// ∫ r dV (m⁴).
    pub first: Vec3,
    /// S = ∫ r rᵀ dV (m⁵).
    pub second: Mat3,
}

impl VolumeMoments {
    /// Centroid `∫ r dV / V`.
    pub fn centroid(&self) -> Vec3 {
        [
            self.first[0] / self.volume,
            self.first[1] / self.volume,
            self.first[2] / self.volume,
        ]
    }

    /// Second-moment tensor about the centroid, `S − V c cᵀ`.
    pub fn central_second(&self) -> Mat3 {
        let c = self.centroid();
        let mut s = self.second;
        for a in 0..3 {
            for b in 0..3 {
                s[a][b] -= self.volume * c[a] * c[b];
            }
        }
        s
    }

    fn add(&mut self, o: &VolumeMoments, sign: f64) {
        self.volume += sign * o.volume;
        for a in 0..3 {
            self.first[a] += sign * o.first[a];
            for b in 0..3 {
                self.second[a][b] += sign * o.second[a][b];
            }
        }
    }
}

/// Moments of a whole sphere about the origin.
fn sphere_moments(s: &Sphere) -> VolumeMoments {
    let r = s.radius;
    let v = 4.0 / 3.0 * PI * r * r * r;
    let own = 4.0 * PI * r.powi(5) / 15.0;
    let c = s.centre;
    let mut second = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            second[a][b] = v * c[a] * c[b] + if a == b { own } else { 0.0 };
        }
    }
    VolumeMoments {
        volume: v,
        first: [v * c[0], v * c[1], v * c[2]],
        second,
    }
}

/// Moments about the origin of the cap `{(p − c)·u ≥ a}` of the sphere (c, R), u a unit vector.
fn cap_moments(c: Vec3, r: f64, u: Vec3, a: f64) -> VolumeMoments {
    let a = a.clamp(-r, r);
    let r2 = r * r;
    let prim = |s: f64| {
        (
            PI * (r2 * s - s * s * s / 3.0),
            PI * (r2 * s * s / 2.0 - s.powi(4) / 4.0),
            PI * (r2 * s.powi(3) / 3.0 - s.powi(5) / 5.0),
            PI / 4.0 * (r2 * r2 * s - 2.0 * r2 * s.powi(3) / 3.0 + s.powi(5) / 5.0),
        )
    };
    let (v1, m1, ss1, xx1) = prim(r);
    let (v0, m0, ss0, xx0) = prim(a);
    let (v, m_s, ss, xx) = (v1 - v0, m1 - m0, ss1 - ss0, xx1 - xx0);
    // about the sphere centre: first = m_s u, second = xx (𝟙 − u uᵀ) + ss u uᵀ
    let mut second = [[0.0; 3]; 3];
    let first_c = [m_s * u[0], m_s * u[1], m_s * u[2]];
    for i in 0..3 {
        for j in 0..3 {
            let uu = u[i] * u[j];
            let local = xx * (if i == j { 1.0 } else { 0.0 } - uu) + ss * uu;
            // shift the origin: ∫(c + r)(c + r)ᵀ = S_c + c m1ᵀ + m1 cᵀ + V c cᵀ
            second[i][j] = local + c[i] * first_c[j] + first_c[i] * c[j] + v * c[i] * c[j];
        }
    }
    VolumeMoments {
        volume: v,
        first: [
            first_c[0] + v * c[0],
            first_c[1] + v * c[1],
            first_c[2] + v * c[2],
        ],
        second,
    }
}

/// Exact moments of the union of two spheres (closed form).
pub fn two_sphere_moments(s1: &Sphere, s2: &Sphere) -> VolumeMoments {
    let (r1, r2) = (s1.radius, s2.radius);
    let dvec = sub(s2.centre, s1.centre);
    let d = norm(dvec);
    let mut m = VolumeMoments::default();
    if d >= r1 + r2 {
        m.add(&sphere_moments(s1), 1.0);
        m.add(&sphere_moments(s2), 1.0);
        return m;
    }
    if d + r2 <= r1 {
        return sphere_moments(s1);
    }
    if d + r1 <= r2 {
        return sphere_moments(s2);
    }
    let u = [dvec[0] / d, dvec[1] / d, dvec[2] / d];
    let a1 = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
    let a2 = d - a1;
    m.add(&sphere_moments(s1), 1.0);
    m.add(&sphere_moments(s2), 1.0);
    m.add(&cap_moments(s1.centre, r1, u, a1), -1.0);
    m.add(&cap_moments(s2.centre, r2, [-u[0], -u[1], -u[2]], a2), -1.0);
    m
}

/// Moments of the union of any number of spheres by exact slices integrated along x (see the
/// module docs); `rel_tol` is the convergence target of each panel (1e-12 is typical).
pub fn sliced_moments(spheres: &[Sphere], rel_tol: f64) -> VolumeMoments {
    let mut bps: Vec<f64> = Vec::new();
    for s in spheres {
        bps.push(s.centre[0] - s.radius);
        bps.push(s.centre[0] + s.radius);
    }
    for (i, a) in spheres.iter().enumerate() {
        for b in &spheres[i + 1..] {
            let dv = sub(b.centre, a.centre);
            let d = norm(dv);
            if d >= a.radius + b.radius || d + a.radius <= b.radius || d + b.radius <= a.radius {
                continue;
            }
            let ux = dv[0] / d;
            let t = (d * d + a.radius * a.radius - b.radius * b.radius) / (2.0 * d);
            let rho = (a.radius * a.radius - t * t).max(0.0).sqrt();
            let cx = a.centre[0] + t * ux;
            let ext = rho * (1.0 - ux * ux).max(0.0).sqrt();
            bps.push(cx - ext);
            bps.push(cx + ext);
        }
    }
    bps.sort_by(|a, b| a.total_cmp(b));
    bps.dedup_by(|a, b| (*a - *b).abs() <= 1e-14 * (a.abs() + b.abs() + 1e-300));
    let mut disks: Vec<Disk> = Vec::with_capacity(spheres.len());
    // integrand: [A, ∫y, ∫z, ∫y², ∫z², ∫yz] of the slice at x, times 1, x, x²
    let mut slice = |x: f64| -> [f64; 10] {
        disks.clear();
        for s in spheres {
            let h = x - s.centre[0];
            let r2 = s.radius * s.radius - h * h;
            if r2 > 0.0 {
                disks.push(Disk {
                    centre: [s.centre[1], s.centre[2]],
                    radius: r2.sqrt(),
                });
            }
        }
        let sil = silhouette(&disks);
        let a = sil.area;
        [
            a,
            x * a,
            x * x * a,
            sil.first[0],
            sil.first[1],
            x * sil.first[0],
            x * sil.first[1],
            sil.second[0],
            sil.second[1],
            sil.second[2],
        ]
    };
    let mut tot = [0.0; 10];
    for w in bps.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b - a <= 0.0 {
            continue;
        }
        let part = tanh_sinh(a, b, rel_tol, &mut slice);
        for k in 0..10 {
            tot[k] += part[k];
        }
    }
    let [v, mx, sxx, my, mz, sxy, sxz, syy, szz, syz] = tot;
    VolumeMoments {
        volume: v,
        first: [mx, my, mz],
        second: [[sxx, sxy, sxz], [sxy, syy, syz], [sxz, syz, szz]],
    }
}

/// Exact moments of a union of spheres: closed form for one or two, converged slices otherwise.
pub fn union_moments(spheres: &[Sphere]) -> VolumeMoments {
    match spheres {
        [] => VolumeMoments::default(),
        [s] => sphere_moments(s),
        [a, b] => two_sphere_moments(a, b),
        _ => sliced_moments(spheres, 1e-12),
    }
}

/// Why a set of spheres is not a valid clump.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClumpError {
    #[error("a clump needs at least one sphere")]
    Empty,
    #[error("sphere {index}: radius {radius} m is not a positive finite number")]
    BadRadius { index: usize, radius: f64 },
    #[error("sphere {index}: centre is not finite")]
    BadCentre { index: usize },
    #[error("sphere {index} does not overlap or touch the rest of the clump (a rigid clump must be connected)")]
    Disconnected { index: usize },
    #[error("density {0} kg/m³ is not a positive finite number")]
    BadDensity(f64),
}

/// A rigid multi-sphere body in its principal frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClumpTemplate {
    /// Member spheres in the body frame (origin at the centre of mass, principal axes).
    pub spheres: Vec<Sphere>,
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Volume of the union (m³).
    pub volume: f64,
    /// Mass ρV (kg).
    pub mass: f64,
    /// Principal moments I1 ≤ I2 ≤ I3 about the centre of mass (kg·m²).
    pub inertia: [f64; 3],
    /// Radius of the smallest sphere about the centre of mass that contains every member (m).
    pub bounding_radius: f64,
    /// Centre of mass in the frame the spheres were given in (m).
    pub input_centre_of_mass: Vec3,
    /// Rotation from the body frame to the frame the spheres were given in.
    pub input_orientation: Quat,
}

impl ClumpTemplate {
    /// A clump from spheres given in any frame; they must overlap (or touch) into one body.
    pub fn new(spheres: &[Sphere], density: f64) -> Result<ClumpTemplate, ClumpError> {
        if spheres.is_empty() {
            return Err(ClumpError::Empty);
        }
        if !(density.is_finite() && density > 0.0) {
            return Err(ClumpError::BadDensity(density));
        }
        for (index, s) in spheres.iter().enumerate() {
            if !(s.radius.is_finite() && s.radius > 0.0) {
                return Err(ClumpError::BadRadius {
                    index,
                    radius: s.radius,
                });
            }
            if !s.centre.iter().all(|c| c.is_finite()) {
                return Err(ClumpError::BadCentre { index });
            }
        }
        if let Some(index) = first_disconnected(spheres) {
            return Err(ClumpError::Disconnected { index });
        }
        // shift to the mean centre before integrating (keeps the moments well conditioned)
        let n = spheres.len() as f64;
        let mut o = [0.0; 3];
        for s in spheres {
            for k in 0..3 {
                o[k] += s.centre[k] / n;
            }
        }
        let local: Vec<Sphere> = spheres
            .iter()
            .map(|s| Sphere {
                centre: sub(s.centre, o),
                radius: s.radius,
            })
            .collect();
        let m = union_moments(&local);
        let c = m.centroid();
        let sc = m.central_second();
        let inertia_tensor = inertia_from_second_moment(&sc);
        let p = principal(&inertia_tensor);
        let rt = transpose(&p.axes); // input → body
        let body: Vec<Sphere> = local
            .iter()
            .map(|s| Sphere {
                centre: mat_vec(&rt, sub(s.centre, c)),
                radius: s.radius,
            })
            .collect();
        let bounding_radius = body
            .iter()
            .fold(0.0f64, |b, s| b.max(norm(s.centre) + s.radius));
        Ok(ClumpTemplate {
            spheres: body,
            density,
            volume: m.volume,
            mass: density * m.volume,
            inertia: p.moments.map(|i| i * density),
            bounding_radius,
            input_centre_of_mass: [c[0] + o[0], c[1] + o[1], c[2] + o[2]],
            input_orientation: Quat::from_matrix(&p.axes),
        })
    }

    /// A single sphere of diameter `d` (m).
    pub fn sphere(diameter: f64, density: f64) -> Result<ClumpTemplate, ClumpError> {
        ClumpTemplate::new(
            &[Sphere {
                centre: [0.0; 3],
                radius: 0.5 * diameter,
            }],
            density,
        )
    }

    /// Number of member spheres.
    pub fn len(&self) -> usize {
        self.spheres.len()
    }

    /// Whether the template has no member (never true for a template built by [`ClumpTemplate::new`]).
    pub fn is_empty(&self) -> bool {
        self.spheres.is_empty()
    }

    /// Radius of the smallest member sphere (m): it sets the Rayleigh time step of a clump.
    pub fn min_radius(&self) -> f64 {
        self.spheres
            .iter()
            .fold(f64::INFINITY, |m, s| m.min(s.radius))
    }

    /// Whether this is a plain sphere (one member).
    pub fn is_sphere(&self) -> bool {
        self.spheres.len() == 1
    }

    /// Volume-equivalent diameter `(6V/π)^{1/3}` (m) — the size a laser-diffraction size
    /// distribution assigns to the particle.
    pub fn volume_equivalent_diameter(&self) -> f64 {
        (6.0 * self.volume / PI).cbrt()
    }

    /// The template scaled by a length factor `k`: lengths × k, mass × k³, inertia × k⁵.
    pub fn scaled(&self, k: f64) -> ClumpTemplate {
        let mut t = self.clone();
        for s in t.spheres.iter_mut() {
            s.centre = s.centre.map(|c| c * k);
            s.radius *= k;
        }
        t.volume *= k * k * k;
        t.mass *= k * k * k;
        t.inertia = t.inertia.map(|i| i * k.powi(5));
        t.bounding_radius *= k;
        t.input_centre_of_mass = t.input_centre_of_mass.map(|c| c * k);
        t
    }

    /// The template scaled to a volume-equivalent diameter `d` (m).
    pub fn scaled_to_diameter(&self, d: f64) -> ClumpTemplate {
        self.scaled(d / self.volume_equivalent_diameter())
    }

    /// The member spheres in the world, for a body at `position` (its centre of mass) with
    /// orientation `q` (body → world).
    pub fn world_spheres(&self, position: Vec3, q: Quat) -> impl Iterator<Item = Sphere> + '_ {
        self.spheres.iter().map(move |s| {
            let r = q.rotate(s.centre);
            Sphere {
                centre: [position[0] + r[0], position[1] + r[1], position[2] + r[2]],
                radius: s.radius,
            }
        })
    }

    /// ψ_S and φ_R of the resting silhouette: projected along the principal axis of the largest
    /// moment of inertia (body axis 3), see [`shape`](super::shape).
    pub fn shape(&self, axis: MajorAxis) -> ShapeMetrics {
        let disks: Vec<Disk> = self
            .spheres
            .iter()
            .map(|s| Disk {
                centre: [s.centre[0], s.centre[1]],
                radius: s.radius,
            })
            .collect();
        silhouette(&disks).metrics(axis, &disks)
    }
}

/// Index of a sphere not connected (by overlap or contact) to sphere 0, if any.
fn first_disconnected(spheres: &[Sphere]) -> Option<usize> {
    let n = spheres.len();
    let mut seen = vec![false; n];
    let mut stack = vec![0usize];
    seen[0] = true;
    while let Some(i) = stack.pop() {
        for j in 0..n {
            if !seen[j] {
                let d = norm(sub(spheres[i].centre, spheres[j].centre));
                if d <= (spheres[i].radius + spheres[j].radius) * (1.0 + 1e-9) {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    seen.iter().position(|s| !s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sph(c: Vec3, r: f64) -> Sphere {
        Sphere {
            centre: c,
            radius: r,
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    /// Union of two spheres on the x axis by composite Simpson over slices: each slice is the
    /// larger of two concentric disks. Independent of the cap formulas. Returns
    /// (V, x̄, ∫(x−x̄)² dV, ∫ a⁴/4 ·π dx (= ∫y² dV)).
    fn coaxial_simpson(x1: f64, r1: f64, x2: f64, r2: f64, n: usize) -> (f64, f64, f64, f64) {
        let a2 = |x: f64| {
            ((r1 * r1 - (x - x1).powi(2)).max(0.0)).max((r2 * r2 - (x - x2).powi(2)).max(0.0))
        };
        let (lo, hi) = ((x1 - r1).min(x2 - r2), (x1 + r1).max(x2 + r2));
        let d = x2 - x1;
        let switch = x1 + (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
        let mut pieces = vec![lo, hi];
        if switch > lo && switch < hi {
            pieces.insert(1, switch);
        }
        let mut acc = [0.0; 4];
        for w in pieces.windows(2) {
            let (a, b) = (w[0], w[1]);
            let h = (b - a) / n as f64;
            for i in 0..=n {
                let x = a + i as f64 * h;
                let c = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                let s = a2(x);
                acc[0] += c * h / 3.0 * PI * s;
                acc[1] += c * h / 3.0 * PI * s * x;
                acc[2] += c * h / 3.0 * PI * s * x * x;
                acc[3] += c * h / 3.0 * PI * s * s / 4.0;
            }
        }
        let v = acc[0];
        let xb = acc[1] / v;
        (v, xb, acc[2] - v * xb * xb, acc[3])
    }

    #[test]
    fn two_overlapping_spheres_match_the_lens_formula_and_slices() {
        for &(r1, r2, d) in &[
            (1.0, 1.0, 1.2),
            (1.0, 0.6, 0.9),
            (50e-6, 30e-6, 60e-6),
            (1.0, 0.3, 0.8),
        ] {
            let m = two_sphere_moments(&sph([0.0; 3], r1), &sph([d, 0.0, 0.0], r2));
            // lens volume, Wolfram MathWorld "Sphere-Sphere Intersection"
            let lens = PI
                * (r1 + r2 - d).powi(2)
                * (d * d + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2).powi(2))
                / (12.0 * d);
            let v = 4.0 / 3.0 * PI * (r1.powi(3) + r2.powi(3)) - lens;
            assert!(rel(m.volume, v) < 1e-13, "volume {} vs {}", m.volume, v);
            let (vs, xb, sxx, syy) = coaxial_simpson(0.0, r1, d, r2, 20_000);
            assert!(rel(m.volume, vs) < 1e-9);
            assert!(
                rel(m.centroid()[0], xb) < 1e-9,
                "{} vs {xb}",
                m.centroid()[0]
            );
            let c = m.central_second();
            assert!(rel(c[0][0], sxx) < 1e-9, "{} vs {sxx}", c[0][0]);
            assert!(rel(c[1][1], syy) < 1e-9 && rel(c[2][2], syy) < 1e-9);
            assert!(c[0][1].abs() < 1e-12 * syy.abs());
        }
    }

    #[test]
    fn closed_form_and_slice_integration_agree_for_two_spheres_in_any_orientation() {
        let a = sph([0.1, -0.2, 0.3], 1.0);
        let b = sph([0.7, 0.5, -0.1], 0.7);
        let exact = two_sphere_moments(&a, &b);
        let sliced = sliced_moments(&[a, b], 1e-12);
        assert!(rel(sliced.volume, exact.volume) < 1e-10);
        for i in 0..3 {
            assert!((sliced.first[i] - exact.first[i]).abs() < 1e-10 * exact.volume);
            for j in 0..3 {
                assert!(
                    (sliced.second[i][j] - exact.second[i][j]).abs()
                        < 1e-10 * exact.second[0][0].abs()
                );
            }
        }
    }

    #[test]
    fn three_spheres_without_a_triple_overlap_follow_inclusion_exclusion() {
        let s = [
            sph([0.0, 0.0, 0.0], 1.0),
            sph([1.5, 0.3, 0.0], 0.8),
            sph([2.7, 0.0, 0.4], 0.9),
        ];
        // s0 ∩ s2 is empty, so V = |s0 ∪ s1| + |s1 ∪ s2| − |s1|
        let mut ie = two_sphere_moments(&s[0], &s[1]);
        ie.add(&two_sphere_moments(&s[1], &s[2]), 1.0);
        ie.add(&sphere_moments(&s[1]), -1.0);
        let sl = sliced_moments(&s, 1e-12);
        assert!(rel(sl.volume, ie.volume) < 1e-10);
        for i in 0..3 {
            for j in 0..3 {
                assert!((sl.second[i][j] - ie.second[i][j]).abs() < 1e-9 * ie.second[0][0]);
            }
        }
    }

    #[test]
    fn triple_overlaps_converge_to_a_voxel_count() {
        // four spheres meeting near one point: triple and quadruple overlaps
        let s = [
            sph([0.0, 0.0, 0.0], 1.0),
            sph([1.2, 0.0, 0.0], 0.8),
            sph([0.6, 1.0, 0.0], 0.9),
            sph([0.6, 0.4, 0.9], 0.7),
        ];
        let sl = sliced_moments(&s, 1e-12);
        // midpoint voxel count on a 160³ grid: an independent (slow, first-order) estimate
        let n = 160;
        let (lo, hi) = ([-1.0, -1.0, -1.0], [2.0, 1.9, 1.6]);
        let h = [
            (hi[0] - lo[0]) / n as f64,
            (hi[1] - lo[1]) / n as f64,
            (hi[2] - lo[2]) / n as f64,
        ];
        let (mut v, mut sxx) = (0.0, 0.0);
        for i in 0..n {
            let x = lo[0] + (i as f64 + 0.5) * h[0];
            for j in 0..n {
                let y = lo[1] + (j as f64 + 0.5) * h[1];
                for k in 0..n {
                    let z = lo[2] + (k as f64 + 0.5) * h[2];
                    if s.iter().any(|s| {
                        (x - s.centre[0]).powi(2)
                            + (y - s.centre[1]).powi(2)
                            + (z - s.centre[2]).powi(2)
                            < s.radius * s.radius
                    }) {
                        v += 1.0;
                        sxx += x * x;
                    }
                }
            }
        }
        let dv = h[0] * h[1] * h[2];
        assert!(rel(sl.volume, v * dv) < 2e-3, "{} vs {}", sl.volume, v * dv);
        assert!(rel(sl.second[0][0], sxx * dv) < 3e-3);
        // and it is well below the disjoint sum
        let disjoint: f64 = s.iter().map(|s| 4.0 / 3.0 * PI * s.radius.powi(3)).sum();
        assert!(
            sl.volume < 0.85 * disjoint,
            "{} vs disjoint {}",
            sl.volume,
            disjoint
        );
    }

    #[test]
    fn template_is_in_its_principal_frame() {
        let spheres = [
            sph([1.0, 2.0, 3.0], 40e-6),
            sph([1.0 + 30e-6, 2.0 + 20e-6, 3.0], 30e-6),
            sph([1.0, 2.0 - 35e-6, 3.0 + 10e-6], 25e-6),
        ];
        let t = ClumpTemplate::new(&spheres, 7970.0).unwrap();
        assert!(t.inertia[0] <= t.inertia[1] && t.inertia[1] <= t.inertia[2]);
        // centroid of the body-frame members is the origin: recompute the moments there
        let m = union_moments(&t.spheres);
        let c = m.centroid();
        assert!(norm(c) < 1e-9 * 40e-6, "{c:?}");
        let i = inertia_from_second_moment(&m.central_second());
        for a in 0..3 {
            assert!(rel(i[a][a] * 7970.0, t.inertia[a]) < 1e-9);
            for b in 0..3 {
                if a != b {
                    assert!(i[a][b].abs() < 1e-9 * i[2][2]);
                }
            }
        }
        // body → input frame round trip of a member centre
        let w: Vec<Sphere> = t
            .world_spheres(t.input_centre_of_mass, t.input_orientation)
            .collect();
        for (a, b) in w.iter().zip(spheres.iter()) {
            assert!(
                norm(sub(a.centre, b.centre)) < 1e-12,
                "{:?} vs {:?}",
                a.centre,
                b.centre
            );
        }
        // scaling laws
        let s2 = t.scaled(2.0);
        assert!(
            rel(s2.mass, 8.0 * t.mass) < 1e-14 && rel(s2.inertia[2], 32.0 * t.inertia[2]) < 1e-14
        );
        let d = t.scaled_to_diameter(100e-6).volume_equivalent_diameter();
        assert!(rel(d, 100e-6) < 1e-12);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Invariants of any connected clump: max member ≤ V ≤ disjoint sum; the principal moments
        /// obey the triangle inequality I1 + I2 ≥ I3 (true of every real body); slices agree with
        /// the closed form whenever the clump has two members.
        #[test]
        fn random_clumps_obey_the_invariants(
            n in 2usize..=5,
            seed in proptest::prelude::any::<u64>(),
        ) {
            use rand::RngExt;
            let mut rng = crate::rng::seeded(seed);
            let mut spheres = vec![sph([0.0; 3], 1.0)];
            for _ in 1..n {
                // attach to a random earlier member, overlapping it
                let host = spheres[rng.random_range(0..spheres.len())];
                let r = 0.3 + 0.7 * rng.random::<f64>();
                let q = Quat::uniform(rng.random(), rng.random(), rng.random());
                let dir = q.rotate([1.0, 0.0, 0.0]);
                let d = (0.2 + 0.75 * rng.random::<f64>()) * (host.radius + r);
                spheres.push(sph([host.centre[0] + d * dir[0], host.centre[1] + d * dir[1], host.centre[2] + d * dir[2]], r));
            }
            let t = ClumpTemplate::new(&spheres, 1.0).unwrap();
            let vols: Vec<f64> = spheres.iter().map(|s| 4.0 / 3.0 * PI * s.radius.powi(3)).collect();
            let max = vols.iter().cloned().fold(0.0, f64::max);
            let sum: f64 = vols.iter().sum();
            proptest::prop_assert!(t.volume >= max * (1.0 - 1e-10) && t.volume <= sum * (1.0 + 1e-10));
            let [i1, i2, i3] = t.inertia;
            proptest::prop_assert!(i1 > 0.0 && i1 <= i2 && i2 <= i3 && i1 + i2 >= i3 * (1.0 - 1e-10));
            if n == 2 {
                let exact = two_sphere_moments(&spheres[0], &spheres[1]);
                let sliced = sliced_moments(&spheres, 1e-12);
                proptest::prop_assert!(rel(sliced.volume, exact.volume) < 1e-9);
            }
        }
    }

    #[test]
    fn single_sphere_and_bad_clumps() {
        let t = ClumpTemplate::sphere(100e-6, 7970.0).unwrap();
        let m = 7970.0 * PI / 6.0 * 1e-12;
        assert!(rel(t.mass, m) < 1e-14);
        assert!(rel(t.inertia[0], 0.4 * m * 2.5e-9) < 1e-13);
        assert_eq!(ClumpTemplate::new(&[], 1.0), Err(ClumpError::Empty));
        let far = [sph([0.0; 3], 1.0), sph([3.0, 0.0, 0.0], 1.0)];
        assert_eq!(
            ClumpTemplate::new(&far, 1.0),
            Err(ClumpError::Disconnected { index: 1 })
        );
        assert!(matches!(
            ClumpTemplate::new(&[sph([0.0; 3], -1.0)], 1.0),
            Err(ClumpError::BadRadius { .. })
        ));
        assert!(matches!(
            ClumpTemplate::new(&[sph([0.0; 3], 1.0)], f64::NAN),
            Err(ClumpError::BadDensity(_))
        ));
    }
}
