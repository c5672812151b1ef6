//! The exact silhouette of a union of disks (module doc of [`super`]) and its shape metrics.

use crate::powder::clump::Sphere;
use crate::powder::numeric::gauss_legendre;
use crate::rigid::{cross, dot, norm, Vec3};

/// A disk in the projection plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disk {
    pub centre: [f64; 2],
    pub radius: f64,
}

/// Area, perimeter and moments of a union of disks (units of the input length).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Silhouette {
    pub area: f64,
    pub perimeter: f64,
    /// ∫x dA, ∫y dA.
    pub first: [f64; 2],
    /// ∫x² dA, ∫y² dA, ∫xy dA about the origin of the input coordinates.
    pub second: [f64; 3],
}

/// Which length is the major axis 2·r_m in ψ_S = (r_a/r_m)².
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MajorAxis {
    /// Major axis of the ellipse with the same area and second moments (ImageJ "Major").
    #[default]
    Ellipse,
    /// Maximum caliper (Feret) diameter.
    Feret,
}

/// Shape metrics of one silhouette.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ShapeMetrics {
    /// ψ_S = (r_a/r_m)² (eq 1).
    pub sphericity: f64,
    /// φ_R = (r_a/r_p)² = 4πA/P² (eq 2).
    pub roundness: f64,
    /// Projected area (input length²).
    pub area: f64,
    /// Perimeter (input length).
    pub perimeter: f64,
    /// Major axis 2·r_m (input length).
    pub major_axis: f64,
}

/// Exact area, perimeter and moments of a union of disks.
pub fn silhouette(disks: &[Disk]) -> Silhouette {
    let (gx, gw) = gauss_legendre();
    let mut s = Silhouette::default();
    let n = disks.len();
    let tau = std::f64::consts::TAU;
    let mut covered: Vec<(f64, f64)> = Vec::with_capacity(2 * n);
    'circles: for i in 0..n {
        let di = disks[i];
        let ri = di.radius;
        if !(ri > 0.0) {
            continue;
        }
        covered.clear();
        for (j, dj) in disks.iter().enumerate() {
            if j == i || !(dj.radius > 0.0) {
                continue;
            }
            let rj = dj.radius;
            let dx = dj.centre[0] - di.centre[0];
            let dy = dj.centre[1] - di.centre[1];
            let d = (dx * dx + dy * dy).sqrt();
            let same = d <= 1e-12 * ri.max(rj) && (ri - rj).abs() <= 1e-12 * ri.max(rj);
            if same {
                if j < i {
                    continue 'circles; // duplicate: the first copy carries the boundary
                }
                continue;
            }
            if d >= ri + rj {
                continue;
            }
            if d + ri <= rj {
                continue 'circles; // i lies inside j
            }
            if d + rj <= ri {
                continue; // j lies inside i
            }
            let cos_a = ((ri * ri + d * d - rj * rj) / (2.0 * ri * d)).clamp(-1.0, 1.0);
            let alpha = cos_a.acos();
            let beta = dy.atan2(dx);
            let start = (beta - alpha).rem_euclid(tau);
            let end = start + 2.0 * alpha;
            if end > tau {
                covered.push((start, tau));
                covered.push((0.0, end - tau));
            } else {
                covered.push((start, end));
            }
        }
        covered.sort_by(|a, b| a.0.total_cmp(&b.0));
        // exposed = [0, 2π) minus the union of covered intervals
        let mut arcs: Vec<(f64, f64)> = Vec::new();
        let mut cursor = 0.0;
        for &(a, b) in covered.iter() {
            if a > cursor {
                arcs.push((cursor, a));
            }
            cursor = f64::max(cursor, b);
        }
        if cursor < tau {
            arcs.push((cursor, tau));
        }
        let (cx, cy) = (di.centre[0], di.centre[1]);
        for (t0, t1) in arcs {
            let span = t1 - t0;
            if span <= 0.0 {
                continue;
            }
            s.perimeter += ri * span;
            let panels = (span / std::f64::consts::FRAC_PI_4).ceil().max(1.0) as usize;
            let hw = 0.5 * span / panels as f64;
            for p in 0..panels {
                let mid = t0 + (2 * p + 1) as f64 * hw;
                for (xk, wk) in gx.iter().zip(gw.iter()) {
                    let th = mid + hw * xk;
                    let (sn, cs) = th.sin_cos();
                    let x = cx + ri * cs;
                    let y = cy + ri * sn;
                    let dxd = -ri * sn; // dx/dθ
                    let dyd = ri * cs; // dy/dθ
                    let w = wk * hw;
                    s.area += w * 0.5 * (x * dyd - y * dxd);
                    s.first[0] += w * 0.5 * x * x * dyd;
                    s.first[1] -= w * 0.5 * y * y * dxd;
                    s.second[0] += w * x * x * x / 3.0 * dyd;
                    s.second[1] -= w * y * y * y / 3.0 * dxd;
                    s.second[2] += w * 0.5 * x * x * y * dyd;
                }
            }
        }
    }
    s
}

impl Silhouette {
    /// ψ_S, φ_R and the lengths they come from. `disks` are needed only for the Feret axis.
    pub fn metrics(&self, axis: MajorAxis, disks: &[Disk]) -> ShapeMetrics {
        let a = self.area;
        let p = self.perimeter;
        let roundness = if p > 0.0 {
            4.0 * std::f64::consts::PI * a / (p * p)
        } else {
            0.0
        };
        let (sphericity, major_axis) = match axis {
            MajorAxis::Ellipse => {
                let (mx, my) = (self.first[0] / a, self.first[1] / a);
                let cxx = self.second[0] / a - mx * mx;
                let cyy = self.second[1] / a - my * my;
                let cxy = self.second[2] / a - mx * my;
                let tr = 0.5 * (cxx + cyy);
                let dis = (0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy).sqrt();
                let l1 = tr + dis;
                let l2 = (tr - dis).max(0.0);
                let psi = if l1 > 0.0 { (l2 / l1).sqrt() } else { 1.0 };
                // semi-major a_e with π a_e b_e = A and a_e/b_e = 1/ψ
                let a_e = (a / (std::f64::consts::PI * psi.max(1e-300))).sqrt();
                (psi, 2.0 * a_e)
            }
            MajorAxis::Feret => {
                let mut f = 0.0f64;
                for (i, di) in disks.iter().enumerate() {
                    for dj in &disks[i..] {
                        let d = ((di.centre[0] - dj.centre[0]).powi(2)
                            + (di.centre[1] - dj.centre[1]).powi(2))
                        .sqrt();
                        f = f.max(d + di.radius + dj.radius);
                    }
                }
                let rm = 0.5 * f;
                let psi = if rm > 0.0 {
                    a / (std::f64::consts::PI * rm * rm)
                } else {
                    0.0
                };
                (psi, f)
            }
        };
        ShapeMetrics {
            sphericity,
            roundness,
            area: a,
            perimeter: p,
            major_axis,
        }
    }
}

/// Two unit vectors spanning the plane perpendicular to `dir` (right-handed with it).
fn plane_basis(dir: Vec3) -> (Vec3, Vec3) {
    let n = norm(dir);
    let d = [dir[0] / n, dir[1] / n, dir[2] / n];
    let helper = if d[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = cross(helper, d);
    let l = norm(e1);
    let e1 = [e1[0] / l, e1[1] / l, e1[2] / l];
    let e2 = cross(d, e1);
    (e1, e2)
}

/// The disks a set of spheres casts on the plane perpendicular to `dir`.
pub fn project(spheres: &[Sphere], dir: Vec3) -> Vec<Disk> {
    let (e1, e2) = plane_basis(dir);
    spheres
        .iter()
        .map(|s| Disk {
            centre: [dot(s.centre, e1), dot(s.centre, e2)],
            radius: s.radius,
        })
        .collect()
}

/// ψ_S and φ_R of the silhouette of `spheres` viewed along `dir`.
pub fn metrics_along(spheres: &[Sphere], dir: Vec3, axis: MajorAxis) -> ShapeMetrics {
    let disks = project(spheres, dir);
    silhouette(&disks).metrics(axis, &disks)
}

/// ψ_S and φ_R averaged over `n` directions spread evenly over the sphere (Fibonacci lattice;
/// a half-sphere suffices since a silhouette and its mirror image agree, but the full sphere is
/// used for simplicity). Area, perimeter and major axis are averaged too.
pub fn orientation_averaged(spheres: &[Sphere], n: usize, axis: MajorAxis) -> ShapeMetrics {
    let n = n.max(1);
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut acc = ShapeMetrics {
        sphericity: 0.0,
        roundness: 0.0,
        area: 0.0,
        perimeter: 0.0,
        major_axis: 0.0,
    };
    for i in 0..n {
        let z = 1.0 - (2 * i + 1) as f64 / n as f64;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let th = golden * i as f64;
        let m = metrics_along(spheres, [r * th.cos(), r * th.sin(), z], axis);
        acc.sphericity += m.sphericity;
        acc.roundness += m.roundness;
        acc.area += m.area;
        acc.perimeter += m.perimeter;
        acc.major_axis += m.major_axis;
    }
    let k = 1.0 / n as f64;
    ShapeMetrics {
        sphericity: acc.sphericity * k,
        roundness: acc.roundness * k,
        area: acc.area * k,
        perimeter: acc.perimeter * k,
        major_axis: acc.major_axis * k,
    }
}
