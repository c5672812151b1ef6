//! Induced dipoles of metal cores: a conducting core of radius a in the local field E of the
//! other charges carries the dipole p = 4π ε0 a³ E (the conducting sphere's polarisability;
//! the paper's eq 10 has it against the image plane, δ π ε0 r² E_n²), and that dipole feels
//! the force (p·∇)E of every charge within a range, each charge the opposite force.
//!
//! For a source q_j at distance r = x_i − x_j (minimum image) the force on the dipole p_i is
//!
//! ```text
//! F_ij = k q_j [ p_i / r³ − 3 (p_i·r) r / r⁵ ],   k = 1/(4π ε0),
//! ```
//!
//! added to i, and −F_ij to j (the dipole's field on the charge); the image of q_j in the
//! grounded plane acts on the dipole alone (the plane takes the reaction). With one source the
//! sum is the induced-dipole attraction 2k q² a³ / r⁵ of a neutral core toward a charge, the
//! leading term of the image series (`tribospread electrostatics pair`: 0.82 of the series at a
//! gap of one radius, 0.90 at two, 0.94 at three). With many sources E is their whole field
//! (the held field of the stage, images included), so the term carries the polarisation of a
//! neutral core between charged neighbours that no pair model has.
//!
//! Pairs given the two-conductor force (module `near`, surface gap below `gap_radii` × the
//! smaller radius) already hold their mutual polarisation: for them the source's own field is
//! taken out of p_i before the product, so only the polarisation by third charges enters.
//! Members of one clump do not act on each other (rigid body). Left out: dipole–dipole
//! forces (second order in the polarisability) and a dipole's own image.
//!
//! Computed with the field of the other charges (every `update_every` steps, after a re-order;
//! with `dipole_every` = m only at every m-th of those evaluations and after a re-order) and
//! held in between like that field; serially in particle and cell order, so the result
//! does not depend on the thread count. A pair of two charges is visited once, from its lower
//! index, for both of its dipoles (they share the distance and its powers); a neutral target
//! is visited as a dipole only. Cell slabs whose sources are all beyond the range from the
//! target (by their extent along the axis) are skipped.

use super::Cells;
use crate::laws::{COULOMB_K, EPSILON_0};
use crate::neighbor::Domain;
use crate::particles::Spheres;
use crate::vec3::{dot, Vec3};

/// What the sum needs besides the particles and the held field.
pub(super) struct Polarise<'a> {
    /// Sources binned with `range`.
    pub(super) cells: &'a Cells,
    pub(super) domain: &'a Domain,
    /// The image plane's unit normal, when there is one (heights are in `cells`).
    pub(super) plane_normal: Option<Vec3>,
    /// Range on the centre distance, m.
    pub(super) range: f64,
    /// Film thickness (the core radius is the particle's radius less it), m.
    pub(super) film_m: f64,
    /// Pairs with a surface gap below this many smaller radii hold their mutual polarisation.
    pub(super) near_gap_radii: Option<f64>,
}

impl Polarise<'_> {
    /// The forces on the particles of `s` from the induced dipoles in the held field `e`
    /// (V/m, one per particle), into `out` (N). Returns the number of dipole–charge pairs.
    pub(super) fn forces(&self, s: &Spheres, e: &[Vec3], out: &mut Vec<Vec3>) -> u64 {
        let n = s.len();
        out.clear();
        out.resize(n, [0.0; 3]);
        let c = self.cells;
        if c.q.is_empty() {
            return 0;
        }
        let r2max = self.range * self.range;
        let nrm = self.plane_normal.unwrap_or([0.0; 3]);
        let mut pairs = 0;
        let (mut sx, mut sy, mut sz) = ([0usize; 5], [0usize; 5], [0usize; 5]);
        // per axis and cell slab: the extent of the sources in it, to skip the slabs, rows and
        // cells of a target's 5×5×5 block that no source of which is within range (their
        // sources would fail the range test below)
        let slabs = SlabExtents::of(c);
        // the bound is compared with the range enlarged by a relative 1e-9 (the rounding of r²)
        let r2skip = r2max * (1.0 + 1e-9);
        let (mut gx, mut gy, mut gz) = ([0.0f64; 5], [0.0f64; 5], [0.0f64; 5]);
        // per particle: the polarisability 4π ε0 a³ of its core and its dipole; per source its
        // height above the image plane (as binned)
        let alpha: Vec<f64> = s
            .radius
            .iter()
            .map(|&r| {
                let a = (r - self.film_m).max(0.0);
                4.0 * std::f64::consts::PI * EPSILON_0 * a * a * a
            })
            .collect();
        let pol: Vec<Vec3> = alpha
            .iter()
            .zip(e)
            .map(|(&al, e)| [al * e[0], al * e[1], al * e[2]])
            .collect();
        let mut height = vec![0.0; n];
        for (&i, &h) in c.idx.iter().zip(&c.h) {
            height[i as usize] = h;
        }
        for i in 0..n {
            let (alpha_i, p) = (alpha[i], pol[i]);
            // a charged target is itself a source: each pair of two charges is summed once,
            // from its lower index, for both dipoles (the other skips it)
            let qi = s.charge[i];
            let both = qi != 0.0;
            let kqi = COULOMB_K * qi;
            let xi = s.x[i];
            let nx = c.span(0, c.coord(&xi, 0), self.domain.periodic[0], &mut sx);
            let ny = c.span(1, c.coord(&xi, 1), self.domain.periodic[1], &mut sy);
            let nz = c.span(2, c.coord(&xi, 2), self.domain.periodic[2], &mut sz);
            slabs.gaps(0, xi[0], &sx[..nx], self.domain, &mut gx);
            slabs.gaps(1, xi[1], &sy[..ny], self.domain, &mut gy);
            slabs.gaps(2, xi[2], &sz[..nz], self.domain, &mut gz);
            let body_i = s.body[i];
            // the image of q_i, seen from a dipole j at x_j: x_j − x_i' = −d + 2 h_i n
            let hi2 = 2.0 * height[i];
            let mut fi = [0.0; 3];
            for (&cz, &hz) in sz[..nz].iter().zip(&gz) {
                if hz > r2skip {
                    continue;
                }
                for (&cy, &hy) in sy[..ny].iter().zip(&gy) {
                    let hzy = hz + hy;
                    if hzy > r2skip {
                        continue;
                    }
                    let row = (cz * c.dims[1] + cy) * c.dims[0];
                    for (&cx, &hx) in sx[..nx].iter().zip(&gx) {
                        if hzy + hx > r2skip {
                            continue;
                        }
                        let cell = row + cx;
                        let (mut a, b) = (c.start[cell] as usize, c.start[cell + 1] as usize);
                        if both {
                            // a cell's sources are in ascending index order
                            a += c.idx[a..b].partition_point(|&j| j as usize <= i);
                        }
                        for k in a..b {
                            let j = c.idx[k] as usize;
                            if j == i {
                                continue;
                            }
                            let xj = c.x[k];
                            let mut d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                            self.domain.min_image(&mut d);
                            let r2 = dot(d, d);
                            if r2 > r2max || r2 == 0.0 || s.body[j] == body_i {
                                continue;
                            }
                            let inv2 = 1.0 / r2;
                            let inv1 = inv2.sqrt();
                            let inv3 = inv2 * inv1;
                            let r = r2 * inv1;
                            let near = self.near_gap_radii.is_some_and(|g| {
                                r - s.radius[i] - s.radius[j] < g * s.radius[i].min(s.radius[j])
                            });
                            // dipole i in the field of q_j (its own polarisation by q_j taken
                            // out for a near pair: it is in the two-conductor force)
                            let kqj = COULOMB_K * c.q[k];
                            let mut pk = p;
                            if near {
                                let t = alpha_i * kqj * inv3;
                                for a in 0..3 {
                                    pk[a] -= t * d[a];
                                }
                            }
                            let f = dipole_force(pk, d, kqj, inv3, inv2);
                            for a in 0..3 {
                                fi[a] += f[a];
                                out[j][a] -= f[a];
                            }
                            if self.plane_normal.is_some() {
                                // the image −q_j at x_j − 2 h_j n: x_i − x_j' = d + 2 h_j n
                                let t = 2.0 * c.h[k];
                                let m = [d[0] + t * nrm[0], d[1] + t * nrm[1], d[2] + t * nrm[2]];
                                let f = image_force(p, m, -kqj);
                                for a in 0..3 {
                                    fi[a] += f[a];
                                }
                            }
                            pairs += 1;
                            if !both {
                                continue;
                            }
                            // dipole j in the field of q_i, at offset −d
                            let pj = pol[j];
                            let mut pk = pj;
                            if near {
                                let t = alpha[j] * kqi * inv3;
                                for a in 0..3 {
                                    pk[a] += t * d[a];
                                }
                            }
                            let md = [-d[0], -d[1], -d[2]];
                            let f = dipole_force(pk, md, kqi, inv3, inv2);
                            for a in 0..3 {
                                out[j][a] += f[a];
                                fi[a] -= f[a];
                            }
                            if self.plane_normal.is_some() {
                                let m = [
                                    hi2 * nrm[0] - d[0],
                                    hi2 * nrm[1] - d[1],
                                    hi2 * nrm[2] - d[2],
                                ];
                                let f = image_force(pj, m, -kqi);
                                for a in 0..3 {
                                    out[j][a] += f[a];
                                }
                            }
                            pairs += 1;
                        }
                    }
                }
            }
            for a in 0..3 {
                out[i][a] += fi[a];
            }
        }
        pairs
    }
}

/// The extent of the sources of each cell slab along each axis (the slab of cells with one
/// index along that axis), m: `lo[k][c]`, `hi[k][c]` (an empty slab: +∞, −∞).
struct SlabExtents {
    lo: [Vec<f64>; 3],
    hi: [Vec<f64>; 3],
}

impl SlabExtents {
    fn of(c: &Cells) -> SlabExtents {
        let mut e = SlabExtents {
            lo: std::array::from_fn(|k| vec![f64::INFINITY; c.dims[k]]),
            hi: std::array::from_fn(|k| vec![f64::NEG_INFINITY; c.dims[k]]),
        };
        let (dx, dy) = (c.dims[0], c.dims[1]);
        for cell in 0..c.start.len().saturating_sub(1) {
            let (a, b) = (c.start[cell] as usize, c.start[cell + 1] as usize);
            if a == b {
                continue;
            }
            let idx = [cell % dx, (cell / dx) % dy, cell / (dx * dy)];
            for x in &c.x[a..b] {
                for k in 0..3 {
                    let (lo, hi) = (&mut e.lo[k][idx[k]], &mut e.hi[k][idx[k]]);
                    *lo = lo.min(x[k]);
                    *hi = hi.max(x[k]);
                }
            }
        }
        e
    }

    /// For each slab of `span` along axis `k`: a lower bound on the square of the (minimum
    /// image) distance along k from `x` to any of its sources, m² (+∞ for an empty slab).
    /// A source y in [lo, hi] is at least |mi(x − (lo + hi)/2)| − (hi − lo)/2 away (every
    /// periodic image of the interval's centre is within (hi − lo)/2 of the image of y).
    fn gaps(&self, k: usize, x: f64, span: &[usize], domain: &Domain, out: &mut [f64; 5]) {
        for (o, &c) in out.iter_mut().zip(span) {
            let (lo, hi) = (self.lo[k][c], self.hi[k][c]);
            if lo > hi {
                *o = f64::INFINITY;
                continue;
            }
            let mut d = [0.0; 3];
            d[k] = x - 0.5 * (lo + hi);
            domain.min_image(&mut d);
            let g = (d[k].abs() - 0.5 * (hi - lo)).max(0.0);
            *o = g * g;
        }
    }
}

/// [`dipole_in_charge_field`] with 1/r³ = `inv3` and 1/r² = `inv2` given (the two directions of
/// a pair share them).
#[inline]
fn dipole_force(p: Vec3, r: Vec3, kq: f64, inv3: f64, inv2: f64) -> Vec3 {
    let pr = 3.0 * dot(p, r) * inv2;
    let k = kq * inv3;
    [
        k * (p[0] - pr * r[0]),
        k * (p[1] - pr * r[1]),
        k * (p[2] - pr * r[2]),
    ]
}

/// [`dipole_in_charge_field`] by one division and one root (an image's force).
#[inline]
fn image_force(p: Vec3, r: Vec3, kq: f64) -> Vec3 {
    let inv2 = 1.0 / dot(r, r);
    dipole_force(p, r, kq, inv2 * inv2.sqrt(), inv2)
}

/// Force on a dipole `p` (C·m) at offset `r` (m) from a point charge with k q = `kq` (V·m):
/// (p·∇)E = k q [p/r³ − 3 (p·r) r / r⁵], N.
#[inline]
pub fn dipole_in_charge_field(p: Vec3, r: Vec3, kq: f64) -> Vec3 {
    let r2 = dot(r, r);
    let inv3 = 1.0 / (r2 * r2.sqrt());
    let pr = 3.0 * dot(p, r) / r2;
    [
        kq * inv3 * (p[0] - pr * r[0]),
        kq * inv3 * (p[1] - pr * r[1]),
        kq * inv3 * (p[2] - pr * r[2]),
    ]
}
