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
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (detected above).
            return unsafe { self.forces_avx2(s, e, out) };
        }
        self.forces_any(s, e, out)
    }

    /// [`Self::forces_any`] compiled for AVX2 (four pairs per instruction in [`pair_rows`];
    /// the same operations in the same order, so the same result bit for bit).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn forces_avx2(&self, s: &Spheres, e: &[Vec3], out: &mut Vec<Vec3>) -> u64 {
        self.forces_any(s, e, out)
    }

    /// The sum of [`Self::forces`]: per target, the sources in range of the cells within
    /// range, compacted ([`PairRows`]); their forces in one branch-free pass ([`pair_rows`]),
    /// added to the target in source order and to the sources' slots, which are added to the
    /// particles after the last target.
    #[inline(always)]
    fn forces_any(&self, s: &Spheres, e: &[Vec3], out: &mut Vec<Vec3>) -> u64 {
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
        let src = SourceRows::of(c, s, &alpha, &pol);
        let m = c.q.len();
        // the sources' forces by slot, and one target's pairs in range (compacted)
        let mut fs = [vec![0.0; m], vec![0.0; m], vec![0.0; m]];
        let mut pr = PairRows::new(m);
        // the minimum image along periodic axes (half length ∞ elsewhere: never wraps)
        let mut len = [0.0; 3];
        let mut half = [f64::INFINITY; 3];
        for k in 0..3 {
            if self.domain.periodic[k] {
                len[k] = self.domain.hi[k] - self.domain.lo[k];
                half[k] = 0.5 * len[k];
            }
        }
        let wrap = |d: f64, k: usize| {
            if d > half[k] {
                d - len[k]
            } else if d < -half[k] {
                d + len[k]
            } else {
                d
            }
        };
        let plane = self.plane_normal.is_some();
        let near = self.near_gap_radii;
        for i in 0..n {
            // a charged target is itself a source: each pair of two charges is summed once,
            // from its lower index, for both dipoles (the other skips it)
            let qi = s.charge[i];
            let both = qi != 0.0;
            let xi = s.x[i];
            let nx = c.span(0, c.coord(&xi, 0), self.domain.periodic[0], &mut sx);
            let ny = c.span(1, c.coord(&xi, 1), self.domain.periodic[1], &mut sy);
            let nz = c.span(2, c.coord(&xi, 2), self.domain.periodic[2], &mut sz);
            slabs.gaps(0, xi[0], &sx[..nx], self.domain, &mut gx);
            slabs.gaps(1, xi[1], &sy[..ny], self.domain, &mut gy);
            slabs.gaps(2, xi[2], &sz[..nz], self.domain, &mut gz);
            let t = Target {
                p: pol[i],
                alpha: alpha[i],
                kq: COULOMB_K * qi,
                // the image of q_i, seen from a dipole j at x_j: x_j − x_i' = −d + 2 h_i n
                h2: 2.0 * height[i],
                radius: s.radius[i],
                body: s.body[i] as f64,
                nrm,
                gap: near.unwrap_or(0.0),
            };
            let mut cnt = 0;
            for (&cz, &hz) in sz[..nz].iter().zip(&gz) {
                if hz > r2skip {
                    continue;
                }
                for (&cy, &hy) in sy[..ny].iter().zip(&gy) {
                    let hzy = hz + hy;
                    if hzy > r2skip {
                        continue;
                    }
                    let row_start = (cz * c.dims[1] + cy) * c.dims[0];
                    for (&cx, &hx) in sx[..nx].iter().zip(&gx) {
                        if hzy + hx > r2skip {
                            continue;
                        }
                        let cell = row_start + cx;
                        let (mut a, b) = (c.start[cell] as usize, c.start[cell + 1] as usize);
                        if both {
                            // a cell's sources are in ascending index order
                            a += c.idx[a..b].partition_point(|&j| j as usize <= i);
                        }
                        // the sources in range, compacted (branch-free: every source is
                        // written, the count advances only for those that act)
                        for k in a..b {
                            let d = [
                                wrap(xi[0] - src.x[k], 0),
                                wrap(xi[1] - src.y[k], 1),
                                wrap(xi[2] - src.z[k], 2),
                            ];
                            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                            let ok = (r2 <= r2max) & (r2 != 0.0) & (src.body[k] != t.body);
                            pr.dx[cnt] = d[0];
                            pr.dy[cnt] = d[1];
                            pr.dz[cnt] = d[2];
                            pr.r2[cnt] = r2;
                            pr.slot[cnt] = k as u32;
                            cnt += ok as usize;
                        }
                    }
                }
            }
            pr.gather(&src, cnt);
            match (both, plane, near.is_some()) {
                (false, false, false) => pair_rows::<false, false, false>(&t, &mut pr, cnt),
                (false, false, true) => pair_rows::<false, false, true>(&t, &mut pr, cnt),
                (false, true, false) => pair_rows::<false, true, false>(&t, &mut pr, cnt),
                (false, true, true) => pair_rows::<false, true, true>(&t, &mut pr, cnt),
                (true, false, false) => pair_rows::<true, false, false>(&t, &mut pr, cnt),
                (true, false, true) => pair_rows::<true, false, true>(&t, &mut pr, cnt),
                (true, true, false) => pair_rows::<true, true, false>(&t, &mut pr, cnt),
                (true, true, true) => pair_rows::<true, true, true>(&t, &mut pr, cnt),
            }
            // the pairs' forces in source order: to the target, and to each source's slot
            let mut fi = [0.0; 3];
            for k in 0..cnt {
                let j = pr.slot[k] as usize;
                fi[0] += pr.fi[0][k];
                fi[1] += pr.fi[1][k];
                fi[2] += pr.fi[2][k];
                fs[0][j] += pr.fj[0][k];
                fs[1][j] += pr.fj[1][k];
                fs[2][j] += pr.fj[2][k];
            }
            pairs += if both { 2 * cnt as u64 } else { cnt as u64 };
            for a in 0..3 {
                out[i][a] += fi[a];
            }
        }
        for (k, &j) in c.idx.iter().enumerate() {
            let o = &mut out[j as usize];
            o[0] += fs[0][k];
            o[1] += fs[1][k];
            o[2] += fs[2][k];
        }
        pairs
    }
}

/// The target of [`pair_rows`]: its dipole, polarisability, k q, twice its height
/// above the image plane, radius and body, and the sum's constants.
struct Target {
    p: Vec3,
    alpha: f64,
    kq: f64,
    h2: f64,
    radius: f64,
    body: f64,
    nrm: Vec3,
    /// Pairs with a surface gap below this many smaller radii hold their mutual polarisation.
    gap: f64,
}

/// The sources of [`Cells`] by slot as columns: position, k q, twice the height above the
/// image plane, radius, body, polarisability and dipole.
struct SourceRows {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    kq: Vec<f64>,
    h2: Vec<f64>,
    radius: Vec<f64>,
    body: Vec<f64>,
    alpha: Vec<f64>,
    px: Vec<f64>,
    py: Vec<f64>,
    pz: Vec<f64>,
}

impl SourceRows {
    fn of(c: &Cells, s: &Spheres, alpha: &[f64], pol: &[Vec3]) -> SourceRows {
        let m = c.idx.len();
        let mut r = SourceRows {
            x: Vec::with_capacity(m),
            y: Vec::with_capacity(m),
            z: Vec::with_capacity(m),
            kq: Vec::with_capacity(m),
            h2: Vec::with_capacity(m),
            radius: Vec::with_capacity(m),
            body: Vec::with_capacity(m),
            alpha: Vec::with_capacity(m),
            px: Vec::with_capacity(m),
            py: Vec::with_capacity(m),
            pz: Vec::with_capacity(m),
        };
        for (k, &j) in c.idx.iter().enumerate() {
            let j = j as usize;
            r.x.push(c.x[k][0]);
            r.y.push(c.x[k][1]);
            r.z.push(c.x[k][2]);
            r.kq.push(COULOMB_K * c.q[k]);
            r.h2.push(2.0 * c.h[k]);
            r.radius.push(s.radius[j]);
            r.body.push(s.body[j] as f64);
            r.alpha.push(alpha[j]);
            r.px.push(pol[j][0]);
            r.py.push(pol[j][1]);
            r.pz.push(pol[j][2]);
        }
        r
    }
}

/// One target's pairs in range, compacted: separation d = x_i − x_j (minimum image), |d|²
/// and slot of each source; the source's columns gathered by [`PairRows::gather`]; the forces
/// on the target and on the source of each pair ([`pair_rows`]).
struct PairRows {
    dx: Vec<f64>,
    dy: Vec<f64>,
    dz: Vec<f64>,
    r2: Vec<f64>,
    slot: Vec<u32>,
    kq: Vec<f64>,
    h2: Vec<f64>,
    radius: Vec<f64>,
    alpha: Vec<f64>,
    px: Vec<f64>,
    py: Vec<f64>,
    pz: Vec<f64>,
    fi: [Vec<f64>; 3],
    fj: [Vec<f64>; 3],
}

impl PairRows {
    /// Room for `m` pairs (every source).
    fn new(m: usize) -> PairRows {
        let col = || vec![0.0; m];
        PairRows {
            dx: col(),
            dy: col(),
            dz: col(),
            r2: col(),
            slot: vec![0; m],
            kq: col(),
            h2: col(),
            radius: col(),
            alpha: col(),
            px: col(),
            py: col(),
            pz: col(),
            fi: [col(), col(), col()],
            fj: [col(), col(), col()],
        }
    }

    /// The columns of the sources of the first `cnt` pairs, from `src` by slot.
    fn gather(&mut self, src: &SourceRows, cnt: usize) {
        for (k, &j) in self.slot[..cnt].iter().enumerate() {
            let j = j as usize;
            self.kq[k] = src.kq[j];
            self.h2[k] = src.h2[j];
            self.radius[k] = src.radius[j];
            self.alpha[k] = src.alpha[j];
            self.px[k] = src.px[j];
            self.py[k] = src.py[j];
            self.pz[k] = src.pz[j];
        }
    }
}

/// The forces of the first `cnt` pairs of `pr` with the target `t` (every pair acts): on the
/// target into `pr.fi`, on the source into `pr.fj`, with the images of both in the plane
/// (`PLANE`), the source's dipole too where it carries a charge itself (`BOTH`), and the near
/// pairs' own polarisation taken out (`NEAR`). Branch-free over contiguous columns, so that it
/// runs several pairs per instruction.
#[inline(always)]
fn pair_rows<const BOTH: bool, const PLANE: bool, const NEAR: bool>(
    t: &Target,
    pr: &mut PairRows,
    cnt: usize,
) {
    let (dx, dy, dz, r2v) = (&pr.dx[..cnt], &pr.dy[..cnt], &pr.dz[..cnt], &pr.r2[..cnt]);
    let (kq, h2, rad) = (&pr.kq[..cnt], &pr.h2[..cnt], &pr.radius[..cnt]);
    let (alp, px, py, pz) = (
        &pr.alpha[..cnt],
        &pr.px[..cnt],
        &pr.py[..cnt],
        &pr.pz[..cnt],
    );
    let [fix, fiy, fiz] = &mut pr.fi;
    let [fjx, fjy, fjz] = &mut pr.fj;
    let (fix, fiy, fiz) = (&mut fix[..cnt], &mut fiy[..cnt], &mut fiz[..cnt]);
    let (fjx, fjy, fjz) = (&mut fjx[..cnt], &mut fjy[..cnt], &mut fjz[..cnt]);
    let (p, nrm) = (t.p, t.nrm);
    for k in 0..cnt {
        let d = [dx[k], dy[k], dz[k]];
        let r2 = r2v[k];
        let inv2 = 1.0 / r2;
        let inv1 = inv2.sqrt();
        let inv3 = inv2 * inv1;
        let kqj = kq[k];
        let near = NEAR && {
            let r = r2 * inv1;
            let rj = rad[k];
            let rmin = if t.radius < rj { t.radius } else { rj };
            r - t.radius - rj < t.gap * rmin
        };
        // dipole i in the field of q_j (its own polarisation by q_j taken out for a near
        // pair: it is in the two-conductor force)
        let s1 = if near { t.alpha * kqj * inv3 } else { 0.0 };
        let pk = [p[0] - s1 * d[0], p[1] - s1 * d[1], p[2] - s1 * d[2]];
        let f = dipole_force(pk, d, kqj, inv3, inv2);
        let mut fi = f;
        let mut fj = [-f[0], -f[1], -f[2]];
        // the images: |x_i − x_j'| = |x_j − x_i'| (a reflection keeps distances), so the two
        // share one distance
        let (mut invm2, mut invm3) = (0.0, 0.0);
        if PLANE {
            // the image −q_j at x_j − 2 h_j n: x_i − x_j' = d + 2 h_j n
            let m = [
                d[0] + h2[k] * nrm[0],
                d[1] + h2[k] * nrm[1],
                d[2] + h2[k] * nrm[2],
            ];
            invm2 = 1.0 / (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
            invm3 = invm2 * invm2.sqrt();
            let g = dipole_force(p, m, -kqj, invm3, invm2);
            fi = [fi[0] + g[0], fi[1] + g[1], fi[2] + g[2]];
        }
        if BOTH {
            // dipole j in the field of q_i, at offset −d
            let pj = [px[k], py[k], pz[k]];
            let s2 = if near { alp[k] * t.kq * inv3 } else { 0.0 };
            let pk = [pj[0] + s2 * d[0], pj[1] + s2 * d[1], pj[2] + s2 * d[2]];
            let md = [-d[0], -d[1], -d[2]];
            let f = dipole_force(pk, md, t.kq, inv3, inv2);
            fj = [fj[0] + f[0], fj[1] + f[1], fj[2] + f[2]];
            fi = [fi[0] - f[0], fi[1] - f[1], fi[2] - f[2]];
            if PLANE {
                let m = [
                    t.h2 * nrm[0] - d[0],
                    t.h2 * nrm[1] - d[1],
                    t.h2 * nrm[2] - d[2],
                ];
                let g = dipole_force(pj, m, -t.kq, invm3, invm2);
                fj = [fj[0] + g[0], fj[1] + g[1], fj[2] + g[2]];
            }
        }
        fix[k] = fi[0];
        fiy[k] = fi[1];
        fiz[k] = fi[2];
        fjx[k] = fj[0];
        fjy[k] = fj[1];
        fjz[k] = fj[2];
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
