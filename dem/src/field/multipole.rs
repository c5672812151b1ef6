//! Cell multipoles for the far part of the field sum (the default `method = "multipole"` of
//! [`super::FieldStage`]).
//!
//! Charges (sources) and all particles (targets) are binned in one grid of cells of width
//! w ≈ r_c / `cells_per_cutoff` (3 by default). For a target in cell T:
//! - **near field**: every source in the 27 cells around T (Chebyshev cell distance ≤ 1) is
//!   summed exactly, with its image, if its centre lies within r_c (minimum image on periodic
//!   axes) — the same terms as the direct sum;
//! - **far field**: every other cell S within the stencil whose geometric centre c_S lies within
//!   r_c of the target contributes the field of its multipole expansion about c_S to
//!   quadrupole order, and so does its mirror image in the grounded plane:
//!
//! ```text
//! q = Σ q_j,  p = Σ q_j d_j,  Q = Σ q_j (3 d_j d_jᵀ − |d_j|² I),   d_j = x_j − c_S
//! E(R) = k [ q R/r³ + 3 (p·R) R/r⁵ − p/r³ + (5/2)(RᵀQR) R/r⁷ − Q R/r⁵ ],   R = x − c_S
//! image (plane through p0, normal n, M = I − 2 n nᵀ):  c' = c_S − 2((c_S − p0)·n) n,
//!   q' = −q,  p' = −M p,  Q' = −M Q M
//! ```
//!
//! (the Cartesian multipole expansion of the Coulomb potential, e.g. Jackson, *Classical
//! Electrodynamics*, 3rd ed., §4.1; the image of a multipole in a grounded plane follows from
//! the image of each charge). A far cell is at least 1.5 w from any target of T, its sources at
//! most √3/2 w from c_S, so the truncation error of a single source is bounded by about
//! (0.58)³ of its field and is far smaller for typical arrangements (measured in
//! dem/tests/field_multipole.rs and docs/charge-in-dem.md). The cutoff of a far cell is applied
//! to its centre, so sources within a cell width of r_c are kept or dropped with their cell:
//! the difference from the exact per-source cutoff is measured with the expansion error.
//!
//! **Symmetric near field** (Newton's third law). When every source is a target (the field of
//! the particles' own charges; not the blade-image sources), each pair of sources in the 27
//! near cells is evaluated once: cell T pairs its sources with the later sources of T and with
//! the sources of the near cells of higher index (a half stencil; each near cell appears once
//! in the 27 and the relation is symmetric, so every pair is met once). The pair and its
//! images share one distance, |x_i − x_j'| = |x_i' − x_j| = |m|, m = d + 2 h_j n, d = x_i − x_j:
//!
//! ```text
//! E_i += k q_j [ (1/|d|³ − 1/|m|³) d − 2 h_j n/|m|³ ]
//! E_j −= k q_i [ (1/|d|³ − 1/|m|³) d + 2 h_i n/|m|³ ]
//! ```
//!
//! kept or dropped together on |d| ≤ r_c (minimum image where a periodic axis has fewer than
//! five cells). Contributions to another cell's sources go to that pass's own buffer, and a
//! serial pass adds the buffers in cell order, so the order of every addition is fixed by the
//! grid, not by the threads. Targets without a charge, and all targets of the blade-image
//! evaluation, sum their near sources one-sided; the opened far cells are per target, so
//! one-sided too. The symmetric sum equals the one-sided one to round-off (≤ 1e-14 relative,
//! tested); `DEM_FIELD_KERNEL=one-sided` (or `portable`, `portable-one-sided`: without
//! AVX-512) switches the kernels for tests and measurements. Measured on the 10k peer bed, one
//! thread, one evaluation (docs/charge-in-dem.md, "Cost, issue 5 field session"): 15.7–16.2 ms
//! against 17.3–17.7 ms one-sided and 22.2 ms before this work; 444 instead of 658 near-field
//! source visits per particle (≈ 230 of them the opened far cells', one-sided).
//!
//! **Far cells** of a target cell are listed nearest first (one sorted offset list per
//! evaluation), so that the cells one target expands share the eight-wide groups, and a
//! cell's image is not stored: the image of a cell's charges has the potential
//! φ'(x) = −φ(R(x)) (R the reflection in the plane, M its linear part), so its field is
//! −M E(R(x)) — the cell's own expansion evaluated at the mirrored target.
//!
//! Every target sums its cells in a fixed stencil order and each cell's sources in their
//! binned order, so the result does not depend on the number of threads (tested bit for bit
//! on 1 and 2 threads).

use crate::laws::COULOMB_K;
use crate::neighbor::Domain;
use crate::vec3::{dot, sub, Vec3};
use rayon::prelude::*;

/// Monopole, dipole and traceless quadrupole of one cell about its centre `c`.
#[derive(Debug, Clone, Copy, Default)]
struct Multipole {
    c: Vec3,
    q: f64,
    p: Vec3,
    /// xx, yy, zz, xy, xz, yz
    quad: [f64; 6],
}

impl Multipole {
    /// Field at separation `r` = x − c, V/m.
    #[inline(always)]
    fn field(&self, r: Vec3) -> Vec3 {
        let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        let ir = 1.0 / r2.sqrt();
        let ir2 = ir * ir;
        let ir3 = ir * ir2;
        let ir5 = ir3 * ir2;
        let ir7 = ir5 * ir2;
        let p = self.p;
        let m = &self.quad;
        let pr = p[0] * r[0] + p[1] * r[1] + p[2] * r[2];
        let qr = [
            m[0] * r[0] + m[3] * r[1] + m[4] * r[2],
            m[3] * r[0] + m[1] * r[1] + m[5] * r[2],
            m[4] * r[0] + m[5] * r[1] + m[2] * r[2],
        ];
        let rqr = r[0] * qr[0] + r[1] * qr[1] + r[2] * qr[2];
        let radial = self.q * ir3 + 3.0 * pr * ir5 + 2.5 * rqr * ir7;
        [
            COULOMB_K * (radial * r[0] - p[0] * ir3 - qr[0] * ir5),
            COULOMB_K * (radial * r[1] - p[1] * ir3 - qr[1] * ir5),
            COULOMB_K * (radial * r[2] - p[2] * ir3 - qr[2] * ir5),
        ]
    }

    /// The multipole of the images of this cell's charges in the plane (p0, n).
    fn mirrored(&self, p0: Vec3, n: Vec3) -> Multipole {
        let hc = dot(sub(self.c, p0), n);
        let c = [
            self.c[0] - 2.0 * hc * n[0],
            self.c[1] - 2.0 * hc * n[1],
            self.c[2] - 2.0 * hc * n[2],
        ];
        let mut mm = [[0.0; 3]; 3];
        for (a, row) in mm.iter_mut().enumerate() {
            for (b, v) in row.iter_mut().enumerate() {
                *v = if a == b { 1.0 } else { 0.0 } - 2.0 * n[a] * n[b];
            }
        }
        let pn = dot(self.p, n);
        let p = [
            -(self.p[0] - 2.0 * pn * n[0]),
            -(self.p[1] - 2.0 * pn * n[1]),
            -(self.p[2] - 2.0 * pn * n[2]),
        ];
        let m = &self.quad;
        let qf = [[m[0], m[3], m[4]], [m[3], m[1], m[5]], [m[4], m[5], m[2]]];
        // −M Q M
        let mut out = [[0.0; 3]; 3];
        for (a, row) in out.iter_mut().enumerate() {
            for (b, v) in row.iter_mut().enumerate() {
                let mut s = 0.0;
                for (k, mk) in mm[a].iter().enumerate() {
                    for l in 0..3 {
                        s += mk * qf[k][l] * mm[l][b];
                    }
                }
                *v = -s;
            }
        }
        Multipole {
            c,
            q: -self.q,
            p,
            quad: [
                out[0][0], out[1][1], out[2][2], out[0][1], out[0][2], out[1][2],
            ],
        }
    }
}

/// A neighbouring cell of a stencil: its index and the shift that brings it next to the target.
#[derive(Debug, Clone, Copy)]
struct Neighbour {
    cell: u32,
    shift: Vec3,
}

/// Sources, targets and multipoles binned by cell (rebuilt at every field evaluation).
#[derive(Debug, Clone, Default)]
pub(crate) struct MultipoleGrid {
    dims: [usize; 3],
    origin: Vec3,
    width: Vec3,
    /// Periodic length per axis (0 = not periodic).
    period: Vec3,
    reach: [i64; 3],
    src_start: Vec<u32>,
    sx: Vec<f64>,
    sy: Vec<f64>,
    sz: Vec<f64>,
    sq: Vec<f64>,
    sh: Vec<f64>,
    sidx: Vec<u32>,
    tgt_start: Vec<u32>,
    tidx: Vec<u32>,
    tx: Vec<Vec3>,
    mp: Vec<Multipole>,
    mpi: Vec<Multipole>,
    /// Far-field cell evaluations and near-field pair evaluations of the last update.
    pub far_evals: u64,
    pub near_evals: u64,
    /// The near-field kernel runs eight sources per instruction (AVX-512, detected at run time).
    wide: bool,
}

impl MultipoleGrid {
    #[inline]
    fn coord(&self, p: &Vec3, k: usize) -> usize {
        let c = ((p[k] - self.origin[k]) / self.width[k]).floor();
        if c < 0.0 {
            0
        } else {
            (c as usize).min(self.dims[k] - 1)
        }
    }

    #[inline]
    fn cell_of(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Bins the particles (targets: the first `n_targets` of `x`; sources: every entry with a
    /// charge) and computes the cell multipoles. `plane`: the image plane.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn build(
        &mut self,
        domain: &Domain,
        x: &[Vec3],
        q: &[f64],
        n_targets: usize,
        cutoff: f64,
        cells_per_cutoff: f64,
        plane: Option<(Vec3, Vec3)>,
    ) {
        let n = x.len();
        // wrapped copies of the positions (periodic axes)
        let xw: Vec<Vec3> = x
            .iter()
            .map(|p| {
                let mut p = *p;
                for k in 0..3 {
                    if domain.periodic[k] {
                        let l = domain.length(k);
                        let t = ((p[k] - domain.lo[k]) / l).floor();
                        p[k] -= t * l;
                        if p[k] >= domain.hi[k] {
                            p[k] = domain.lo[k];
                        }
                    }
                }
                p
            })
            .collect();
        let mut w = cutoff / cells_per_cutoff;
        let mut lo = [0.0; 3];
        let mut len = [0.0; 3];
        for k in 0..3 {
            self.period[k] = if domain.periodic[k] {
                domain.length(k)
            } else {
                0.0
            };
            if domain.periodic[k] {
                lo[k] = domain.lo[k];
                len[k] = domain.length(k);
            } else {
                let a = xw.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
                let b = xw.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
                if a.is_finite() {
                    lo[k] = a;
                    len[k] = (b - a) * (1.0 + 1e-12) + 1e-15;
                } else {
                    len[k] = 1.0;
                }
            }
        }
        // bound the number of cells (sparse or wide systems): widen the cells
        loop {
            let mut total = 1usize;
            for k in 0..3 {
                let d = ((len[k] / w).floor() as usize).clamp(1, 1 << 20);
                self.dims[k] = d;
                total = total.saturating_mul(d);
            }
            if total <= 4 * n + 64 {
                break;
            }
            w *= 1.26;
        }
        for k in 0..3 {
            self.origin[k] = lo[k];
            self.width[k] = len[k] / self.dims[k] as f64;
            // cells whose centre can lie within r_c of a point of the target cell; never more
            // than the grid holds
            let reach = (cutoff / self.width[k] + 0.5)
                .floor()
                .min(self.dims[k] as f64);
            self.reach[k] = (reach as i64).max(1);
        }
        let total = self.dims[0] * self.dims[1] * self.dims[2];
        let cells: Vec<usize> = xw
            .iter()
            .map(|p| self.cell_of([self.coord(p, 0), self.coord(p, 1), self.coord(p, 2)]))
            .collect();
        // targets: every particle (the first n_targets entries; the rest are image sources)
        counting_sort(
            &cells,
            |i| i < n_targets,
            total,
            &mut self.tgt_start,
            &mut self.tidx,
        );
        self.tx.clear();
        self.tx.extend(self.tidx.iter().map(|&i| xw[i as usize]));
        // sources: charged particles
        let mut sidx = std::mem::take(&mut self.sidx);
        counting_sort(
            &cells,
            |i| q[i] != 0.0,
            total,
            &mut self.src_start,
            &mut sidx,
        );
        self.sidx = sidx;
        let m = self.sidx.len();
        for v in [
            &mut self.sx,
            &mut self.sy,
            &mut self.sz,
            &mut self.sq,
            &mut self.sh,
        ] {
            v.clear();
            v.reserve(m);
        }
        for &i in &self.sidx {
            let p = xw[i as usize];
            self.sx.push(p[0]);
            self.sy.push(p[1]);
            self.sz.push(p[2]);
            self.sq.push(q[i as usize]);
            self.sh.push(match plane {
                Some((p0, nrm)) => dot(sub(p, p0), nrm),
                None => 0.0,
            });
        }
        // multipoles about the cell centres
        self.mp.clear();
        self.mp.resize(total, Multipole::default());
        for cz in 0..self.dims[2] {
            for cy in 0..self.dims[1] {
                for cx in 0..self.dims[0] {
                    let cell = self.cell_of([cx, cy, cz]);
                    let c = [
                        self.origin[0] + (cx as f64 + 0.5) * self.width[0],
                        self.origin[1] + (cy as f64 + 0.5) * self.width[1],
                        self.origin[2] + (cz as f64 + 0.5) * self.width[2],
                    ];
                    let mut mp = Multipole {
                        c,
                        ..Default::default()
                    };
                    for k in self.src_start[cell] as usize..self.src_start[cell + 1] as usize {
                        let qj = self.sq[k];
                        let d = [self.sx[k] - c[0], self.sy[k] - c[1], self.sz[k] - c[2]];
                        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                        mp.q += qj;
                        for a in 0..3 {
                            mp.p[a] += qj * d[a];
                        }
                        mp.quad[0] += qj * (3.0 * d[0] * d[0] - d2);
                        mp.quad[1] += qj * (3.0 * d[1] * d[1] - d2);
                        mp.quad[2] += qj * (3.0 * d[2] * d[2] - d2);
                        mp.quad[3] += qj * 3.0 * d[0] * d[1];
                        mp.quad[4] += qj * 3.0 * d[0] * d[2];
                        mp.quad[5] += qj * 3.0 * d[1] * d[2];
                    }
                    self.mp[cell] = mp;
                }
            }
        }
        self.mpi.clear();
        if let Some((p0, nrm)) = plane {
            self.mpi.extend(self.mp.iter().map(|m| m.mirrored(p0, nrm)));
        }
    }

    /// The stencil offsets along axis k: (offset, neighbour coordinate, shift).
    fn axis_stencil(&self, k: usize, c: usize, out: &mut Vec<(i64, usize, f64)>) {
        out.clear();
        let d = self.dims[k] as i64;
        let r = self.reach[k];
        let periodic = self.period[k] > 0.0;
        let (lo, hi) = if periodic && 2 * r + 1 >= d {
            let lo = -((d - 1) / 2);
            (lo, lo + d - 1)
        } else {
            (-r, r)
        };
        for o in lo..=hi {
            let nb = c as i64 + o;
            if periodic {
                let (nb2, s) = if nb < 0 {
                    (nb + d, -self.period[k])
                } else if nb >= d {
                    (nb - d, self.period[k])
                } else {
                    (nb, 0.0)
                };
                out.push((o, nb2 as usize, s));
            } else if nb >= 0 && nb < d {
                out.push((o, nb as usize, 0.0));
            }
        }
    }

    /// The field of the other charges at every particle (indexed like the input), V/m, with
    /// the kernels this processor runs fastest (see [`Kernels::auto`]).
    pub(crate) fn fields(
        &mut self,
        cutoff: f64,
        theta: f64,
        plane: Option<(Vec3, Vec3)>,
        n: usize,
        out: &mut Vec<Vec3>,
    ) {
        self.fields_with(cutoff, theta, plane, n, out, Kernels::auto());
    }

    /// [`Self::fields`] with the kernels chosen by the caller (tests compare them).
    pub(crate) fn fields_with(
        &mut self,
        cutoff: f64,
        theta: f64,
        plane: Option<(Vec3, Vec3)>,
        n: usize,
        out: &mut Vec<Vec3>,
        kernels: Kernels,
    ) {
        out.clear();
        out.resize(n, [0.0; 3]);
        self.wide = kernels.wide && wide_kernel();
        if self.sq.is_empty() {
            self.far_evals = 0;
            self.near_evals = 0;
            return;
        }
        // the symmetric near sum needs every source to be a target (the blade-image sources
        // are not: they keep the one-sided sum)
        let symmetric = kernels.symmetric && self.sidx.iter().all(|&i| (i as usize) < n);
        let total = self.dims[0] * self.dims[1] * self.dims[2];
        let this = &*self;
        let rc2 = cutoff * cutoff;
        let hd = 0.5
            * (this.width[0] * this.width[0]
                + this.width[1] * this.width[1]
                + this.width[2] * this.width[2])
                .sqrt();
        // a periodic axis of fewer than 5 cells: the neighbour shifts do not give the minimum
        // image of every separation within the 27 cells
        let min_image = (0..3).any(|k| this.period[k] > 0.0 && this.dims[k] < 5);
        // a far cell closer than hd/θ to the target is summed source by source
        let open2 = (hd / theta) * (hd / theta);
        let far_offsets = this.far_offsets(cutoff + hd);
        let ctx = Ctx {
            rc2,
            open2,
            plane,
            min_image,
        };
        let per_cell = |sc: &mut Scratch, cell: usize| -> CellPart {
            let (ta, tb) = (
                this.tgt_start[cell] as usize,
                this.tgt_start[cell + 1] as usize,
            );
            let mut part = CellPart::default();
            if ta == tb {
                return part;
            }
            this.stencil(cell, &far_offsets, symmetric, &mut sc.st, &mut sc.ax);
            let Scratch {
                st,
                far_soa,
                opened,
                runs,
                ..
            } = sc;
            let (sa, sb) = (
                this.src_start[cell] as usize,
                this.src_start[cell + 1] as usize,
            );
            part.e.reserve(tb - ta);
            // the far cells as rows of a structure of arrays, eight cells per instruction
            let wide_far = cfg!(target_arch = "x86_64") && this.wide;
            if wide_far {
                far_soa.fill(this, &st.far);
            }
            // the targets that are sources of this cell, in the same (ascending) order
            let mut next_src = sa;
            for t in ta..tb {
                let xi = this.tx[t];
                let is_src = symmetric && next_src < sb && this.sidx[next_src] == this.tidx[t];
                let mut e = [0.0; 3];
                if is_src {
                    next_src += 1;
                } else {
                    e = this.near_one_sided(xi, &st.near, &ctx);
                    part.nn += st.near.iter().map(|r| (r.1 - r.0) as u64).sum::<u64>();
                }
                let (de, nf, nn) = this.far_field(
                    xi,
                    &st.far,
                    wide_far.then_some(&*far_soa),
                    opened,
                    runs,
                    &ctx,
                );
                part.nf += nf;
                part.nn += nn;
                part.e.push([e[0] + de[0], e[1] + de[1], e[2] + de[2]]);
            }
            if symmetric && sb > sa {
                // every pair of this cell's sources with the later sources of this cell and
                // with the sources of the forward cells, once: to both
                let len = st.forward.last().map_or(sb - sa, |r| r.3 + r.1 - r.0);
                part.buf = [vec![0.0; len], vec![0.0; len], vec![0.0; len]];
                for p in sa..sb {
                    let de = this.pair_dispatch(p, &st.forward, &ctx, &mut part.buf);
                    part.nn += st.forward.iter().map(|r| (r.1 - r.0) as u64).sum::<u64>()
                        - (p + 1 - sa) as u64;
                    // the field at p of the pairs it is the first of: own buffer slot
                    let k = p - sa;
                    part.buf[0][k] += de[0];
                    part.buf[1][k] += de[1];
                    part.buf[2][k] += de[2];
                }
                part.runs = st.forward.iter().map(|r| (r.0, r.1, r.3)).collect();
            }
            part
        };
        let parts: Vec<CellPart> = if rayon::current_num_threads() > 1 {
            (0..total)
                .into_par_iter()
                .with_min_len(16)
                .map_init(Scratch::default, per_cell)
                .collect()
        } else {
            let mut sc = Scratch::default();
            (0..total).map(|c| per_cell(&mut sc, c)).collect()
        };
        // the symmetric near field: the contributions to each source in cell order (fixed by
        // the grid, not by the threads)
        let mut acc: Vec<Vec3> = Vec::new();
        if symmetric {
            acc.resize(self.sq.len(), [0.0; 3]);
            for part in &parts {
                for &(a, b, off) in &part.runs {
                    for (j, v) in acc[a..b].iter_mut().enumerate() {
                        v[0] += part.buf[0][off + j];
                        v[1] += part.buf[1][off + j];
                        v[2] += part.buf[2][off + j];
                    }
                }
            }
        }
        let (mut nf, mut nn) = (0u64, 0u64);
        for (cell, part) in parts.into_iter().enumerate() {
            nf += part.nf;
            nn += part.nn;
            let ta = self.tgt_start[cell] as usize;
            let (mut ns, sb) = (
                self.src_start[cell] as usize,
                self.src_start[cell + 1] as usize,
            );
            for (k, e) in part.e.into_iter().enumerate() {
                let i = self.tidx[ta + k];
                let mut e = e;
                if symmetric && ns < sb && self.sidx[ns] == i {
                    let a = acc[ns];
                    e = [a[0] + e[0], a[1] + e[1], a[2] + e[2]];
                    ns += 1;
                }
                out[i as usize] = e;
            }
        }
        self.far_evals = nf;
        self.near_evals = nn;
    }

    /// The neighbour cells of target cell `cell`: the 27 near cells as runs of adjacent
    /// sources, the far cells within `reach_far` of its centre, and (with `forward`) the
    /// half stencil of the symmetric sum: the cell's own sources followed by the near cells of
    /// higher index, as runs (a, b, shift, buffer offset).
    fn stencil(
        &self,
        cell: usize,
        far_offsets: &[[i64; 3]],
        forward: bool,
        st: &mut Stencil,
        ax: &mut [Vec<(i64, usize, f64)>; 3],
    ) {
        let cz = cell / (self.dims[0] * self.dims[1]);
        let cy = (cell / self.dims[0]) % self.dims[1];
        let cx = cell % self.dims[0];
        self.axis_stencil(0, cx, &mut ax[0]);
        self.axis_stencil(1, cy, &mut ax[1]);
        self.axis_stencil(2, cz, &mut ax[2]);
        st.near.clear();
        st.far.clear();
        st.forward.clear();
        let (sa, sb) = (
            self.src_start[cell] as usize,
            self.src_start[cell + 1] as usize,
        );
        if forward && sb > sa {
            st.forward.push((sa, sb, [0.0; 3], 0));
        }
        let near = |v: &[(i64, usize, f64)]| -> ([(usize, f64); 3], usize) {
            let mut out = [(0, 0.0); 3];
            let mut m = 0;
            for &(o, c, sh) in v {
                if o.abs() <= 1 {
                    out[m] = (c, sh);
                    m += 1;
                }
            }
            (out, m)
        };
        let ((zs, mz), (ys, my), (xs, mx)) = (near(&ax[2]), near(&ax[1]), near(&ax[0]));
        for &(nz, shz) in &zs[..mz] {
            for &(ny, shy) in &ys[..my] {
                for &(nx, shx) in &xs[..mx] {
                    let nb = self.cell_of([nx, ny, nz]);
                    if self.src_start[nb] == self.src_start[nb + 1] {
                        continue;
                    }
                    let shift = [shx, shy, shz];
                    {
                        // near cells as runs of sources: cells adjacent along x with the same
                        // shift hold adjacent source ranges, summed in one call
                        let (a, b) = (self.src_start[nb] as usize, self.src_start[nb + 1] as usize);
                        match st.near.last_mut() {
                            Some(last) if last.1 == a && last.2 == shift => last.1 = b,
                            _ => st.near.push((a, b, shift)),
                        }
                        // each near cell appears once in the 27 (distinct cells, or the whole
                        // periodic axis once), and the relation is symmetric: the pair of cells
                        // is summed from the lower index
                        if forward && nb > cell && sb > sa {
                            match st.forward.last_mut() {
                                Some(last) if last.1 == a && last.2 == shift => last.1 = b,
                                _ => {
                                    let off = st.forward.last().map_or(0, |r| r.3 + r.1 - r.0);
                                    st.forward.push((a, b, shift, off));
                                }
                            }
                        }
                    }
                }
            }
        }
        // the far cells in the order of `far_offsets` (by distance from the cell's centre), so
        // that the cells a target of this cell expands are mostly adjacent in the eight-wide
        // far kernel
        let at = |k: usize, o: i64| {
            let v = &ax[k];
            let i = o - v.first()?.0;
            (i >= 0 && (i as usize) < v.len()).then(|| v[i as usize])
        };
        for o in far_offsets {
            let (Some(x), Some(y), Some(z)) = (at(0, o[0]), at(1, o[1]), at(2, o[2])) else {
                continue;
            };
            let nb = self.cell_of([x.1, y.1, z.1]);
            if self.src_start[nb] == self.src_start[nb + 1] {
                continue;
            }
            st.far.push(Neighbour {
                cell: nb as u32,
                shift: [x.2, y.2, z.2],
            });
        }
    }

    /// The offsets of the far cells of the stencil (Chebyshev distance ≥ 2, within the
    /// stencil's range on every axis, centre within `reach_far` of the target cell's centre),
    /// nearest first (ties in z, y, x order).
    fn far_offsets(&self, reach_far: f64) -> Vec<[i64; 3]> {
        let range = |k: usize| {
            let d = self.dims[k] as i64;
            let r = self.reach[k];
            if self.period[k] > 0.0 && 2 * r + 1 >= d {
                let lo = -((d - 1) / 2);
                (lo, lo + d - 1)
            } else {
                (-r, r)
            }
        };
        let (rx, ry, rz) = (range(0), range(1), range(2));
        let mut out = Vec::new();
        // a bound only (a cell beyond it is farther than r_c from every target of the cell):
        // the margin keeps the cells at the bound whatever the rounding
        let lim = reach_far * reach_far * (1.0 + 1e-9);
        for oz in rz.0..=rz.1 {
            for oy in ry.0..=ry.1 {
                for ox in rx.0..=rx.1 {
                    if ox.abs() <= 1 && oy.abs() <= 1 && oz.abs() <= 1 {
                        continue;
                    }
                    let r = [
                        ox as f64 * self.width[0],
                        oy as f64 * self.width[1],
                        oz as f64 * self.width[2],
                    ];
                    let d2 = dot(r, r);
                    if d2 <= lim {
                        out.push((d2, [ox, oy, oz]));
                    }
                }
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out.into_iter().map(|(_, o)| o).collect()
    }

    /// The far field at `xi`: the expansions of the far cells within the cutoff and, source by
    /// source, the opened ones. Returns the field, the cells expanded and the sources visited.
    fn far_field(
        &self,
        xi: Vec3,
        far: &[Neighbour],
        far_soa: Option<&FarSoa>,
        opened: &mut Vec<u32>,
        runs: &mut Vec<(usize, usize, Vec3)>,
        ctx: &Ctx,
    ) -> (Vec3, u64, u64) {
        let (mut nf, mut nn) = (0u64, 0u64);
        let mut e = [0.0; 3];
        let big = f64::INFINITY;
        #[cfg(target_arch = "x86_64")]
        if let Some(fs) = far_soa {
            // SAFETY: a FarSoa is built only when the processor has AVX-512F (`wide`).
            let image = ctx.plane.map(|(p0, n)| {
                let h2 = 2.0 * dot(sub(xi, p0), n);
                ([xi[0] - h2 * n[0], xi[1] - h2 * n[1], xi[2] - h2 * n[2]], n)
            });
            let (de, used) = unsafe { avx512::far_sum(fs, xi, ctx.rc2, ctx.open2, image, opened) };
            nf += used;
            if !ctx.min_image {
                // the opened cells as runs of adjacent sources, summed in one call
                runs.clear();
                for &o in opened.iter() {
                    let nb = &far[o as usize];
                    let c = nb.cell as usize;
                    let (a, b) = (self.src_start[c] as usize, self.src_start[c + 1] as usize);
                    nn += (b - a) as u64;
                    match runs.last_mut() {
                        Some(last) if last.1 == a && last.2 == nb.shift => last.1 = b,
                        _ => runs.push((a, b, nb.shift)),
                    }
                }
                let s = self.sources();
                // SAFETY: as above.
                let dn = unsafe {
                    match ctx.plane {
                        Some((_, nrm)) => avx512::near_runs::<true>(&s, runs, xi, big, nrm),
                        None => avx512::near_runs::<false>(&s, runs, xi, big, [0.0; 3]),
                    }
                };
                return ([dn[0] + de[0], dn[1] + de[1], dn[2] + de[2]], nf, nn);
            }
            for &o in opened.iter() {
                let nb = &far[o as usize];
                let c = nb.cell as usize;
                let (a, b) = (self.src_start[c] as usize, self.src_start[c + 1] as usize);
                nn += (b - a) as u64;
                let dn = self.near_dispatch(a, b, xi, nb.shift, big, ctx);
                e = [e[0] + dn[0], e[1] + dn[1], e[2] + dn[2]];
            }
            return ([e[0] + de[0], e[1] + de[1], e[2] + de[2]], nf, nn);
        }
        let _ = (far_soa, opened, &runs);
        for nb in far {
            let m = &self.mp[nb.cell as usize];
            let r = [
                xi[0] - m.c[0] - nb.shift[0],
                xi[1] - m.c[1] - nb.shift[1],
                xi[2] - m.c[2] - nb.shift[2],
            ];
            let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
            if r2 > ctx.rc2 {
                continue;
            }
            if r2 < ctx.open2 {
                // opened: every source of the cell (no per-source cutoff: the cell counts
                // whole, as an expanded one would)
                let c = nb.cell as usize;
                let (a, b) = (self.src_start[c] as usize, self.src_start[c + 1] as usize);
                nn += (b - a) as u64;
                let de = self.near_dispatch(a, b, xi, nb.shift, big, ctx);
                e = [e[0] + de[0], e[1] + de[1], e[2] + de[2]];
                continue;
            }
            nf += 1;
            let de = m.field(r);
            e = [e[0] + de[0], e[1] + de[1], e[2] + de[2]];
            if ctx.plane.is_some() {
                let mi = &self.mpi[nb.cell as usize];
                let ri = [
                    xi[0] - mi.c[0] - nb.shift[0],
                    xi[1] - mi.c[1] - nb.shift[1],
                    xi[2] - mi.c[2] - nb.shift[2],
                ];
                let de = mi.field(ri);
                e = [e[0] + de[0], e[1] + de[1], e[2] + de[2]];
            }
        }
        (e, nf, nn)
    }

    /// The one-sided near field at `xi` of the runs of sources `near` within the cutoff.
    fn near_one_sided(&self, xi: Vec3, near: &[(usize, usize, Vec3)], ctx: &Ctx) -> Vec3 {
        #[cfg(target_arch = "x86_64")]
        if self.wide && !ctx.min_image {
            let s = self.sources();
            // SAFETY: `wide` is set only when the processor has AVX-512F (`wide_kernel`).
            return unsafe {
                match ctx.plane {
                    Some((_, nrm)) => avx512::near_runs::<true>(&s, near, xi, ctx.rc2, nrm),
                    None => avx512::near_runs::<false>(&s, near, xi, ctx.rc2, [0.0; 3]),
                }
            };
        }
        let mut e = [0.0; 3];
        for &(a, b, sh) in near {
            let de = self.near_dispatch(a, b, xi, sh, ctx.rc2, ctx);
            e = [e[0] + de[0], e[1] + de[1], e[2] + de[2]];
        }
        e
    }

    /// [`Self::near_sum`] with the image and minimum-image variants chosen at run time.
    #[inline]
    fn near_dispatch(&self, a: usize, b: usize, xi: Vec3, sh: Vec3, rc2: f64, ctx: &Ctx) -> Vec3 {
        match (ctx.plane, ctx.min_image) {
            (Some((_, nrm)), false) => self.near_sum::<true, false>(a, b, xi, sh, rc2, nrm),
            (Some((_, nrm)), true) => self.near_sum::<true, true>(a, b, xi, sh, rc2, nrm),
            (None, false) => self.near_sum::<false, false>(a, b, xi, sh, rc2, [0.0; 3]),
            (None, true) => self.near_sum::<false, true>(a, b, xi, sh, rc2, [0.0; 3]),
        }
    }

    /// [`Self::pair_sum`] with the image and minimum-image variants chosen at run time.
    #[inline]
    fn pair_dispatch(&self, p: usize, runs: &[Run], ctx: &Ctx, buf: &mut [Vec<f64>; 3]) -> Vec3 {
        let [bx, by, bz] = buf;
        #[cfg(target_arch = "x86_64")]
        if self.wide && !ctx.min_image {
            let s = self.sources();
            // SAFETY: `wide` is set only when the processor has AVX-512F (`wide_kernel`).
            return unsafe {
                match ctx.plane {
                    Some((_, nrm)) => {
                        avx512::pair_sum::<true>(&s, p, runs, ctx.rc2, nrm, bx, by, bz)
                    }
                    None => avx512::pair_sum::<false>(&s, p, runs, ctx.rc2, [0.0; 3], bx, by, bz),
                }
            };
        }
        #[cfg(target_arch = "x86_64")]
        if !ctx.min_image {
            let s = self.sources();
            return match ctx.plane {
                Some((_, nrm)) => sse2::pair_sum::<true>(&s, p, runs, ctx.rc2, nrm, bx, by, bz),
                None => sse2::pair_sum::<false>(&s, p, runs, ctx.rc2, [0.0; 3], bx, by, bz),
            };
        }
        match (ctx.plane, ctx.min_image) {
            (Some((_, nrm)), false) => self.pair_sum::<true, false>(p, runs, ctx.rc2, nrm, buf),
            (Some((_, nrm)), true) => self.pair_sum::<true, true>(p, runs, ctx.rc2, nrm, buf),
            (None, false) => self.pair_sum::<false, false>(p, runs, ctx.rc2, [0.0; 3], buf),
            (None, true) => self.pair_sum::<false, true>(p, runs, ctx.rc2, [0.0; 3], buf),
        }
    }

    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    fn sources(&self) -> Sources<'_> {
        Sources {
            x: &self.sx,
            y: &self.sy,
            z: &self.sz,
            q: &self.sq,
            h: &self.sh,
        }
    }

    /// The symmetric near sum of source `p`: every pair (p, k) with k a later source of its own
    /// cell or a source of a forward run (`runs[0]` is the own cell, from its first source at
    /// buffer offset 0; it may run on into the next cell), within the cutoff, evaluated once. Returns
    /// the field at p; adds the field of p (and of its image) at k to the buffer slot of k.
    /// With the separation d = x_p − x_k and the heights h above the plane, |x_p − x_k'| =
    /// |x_p' − x_k| = |m|, m = d + 2 h_k n, and
    ///
    /// ```text
    /// E_p += k q_k [ (1/|d|³ − 1/|m|³) d − 2 h_k n/|m|³ ]
    /// E_k += −k q_p [ (1/|d|³ − 1/|m|³) d + 2 h_p n/|m|³ ]
    /// ```
    ///
    /// (the image of p seen from k: x_k − x_p' = 2 h_p n − d). The pair and its images are kept
    /// or dropped together on |d| ≤ r_c; with `MIN_IMAGE`, d is the minimum image (the same
    /// for both, negated).
    #[allow(clippy::too_many_arguments)]
    fn pair_sum<const IMAGES: bool, const MIN_IMAGE: bool>(
        &self,
        p: usize,
        runs: &[Run],
        rc2: f64,
        nrm: Vec3,
        buf: &mut [Vec<f64>; 3],
    ) -> Vec3 {
        let per = self.period;
        let xi = [self.sx[p], self.sy[p], self.sz[p]];
        let kqi = COULOMB_K * self.sq[p];
        let hi2 = 2.0 * self.sh[p];
        let (mut ex, mut ey, mut ez, mut en) = (0.0, 0.0, 0.0, 0.0);
        let [bx, by, bz] = buf;
        for (r, &(a, b, shift, off)) in runs.iter().enumerate() {
            let a0 = if r == 0 { p + 1 } else { a };
            let x0 = [xi[0] - shift[0], xi[1] - shift[1], xi[2] - shift[2]];
            for k in a0..b {
                let j = off + (k - a);
                let mut dx = x0[0] - self.sx[k];
                let mut dy = x0[1] - self.sy[k];
                let mut dz = x0[2] - self.sz[k];
                if MIN_IMAGE {
                    dx = wrap(dx, per[0]);
                    dy = wrap(dy, per[1]);
                    dz = wrap(dz, per[2]);
                }
                let r2 = dx * dx + dy * dy + dz * dz;
                if r2 > rc2 || r2 == 0.0 {
                    continue;
                }
                let kqk = COULOMB_K * self.sq[k];
                let y3 = 1.0 / (r2 * r2.sqrt());
                if IMAGES {
                    let t = 2.0 * self.sh[k];
                    let mx = dx + t * nrm[0];
                    let my = dy + t * nrm[1];
                    let mz = dz + t * nrm[2];
                    let m2 = mx * mx + my * my + mz * mz;
                    let ym3 = 1.0 / (m2 * m2.sqrt());
                    let a = y3 - ym3;
                    let (s, u) = (kqk * a, kqk * ym3 * t);
                    ex += s * dx;
                    ey += s * dy;
                    ez += s * dz;
                    en += u;
                    let (c, g) = (kqi * a, kqi * ym3 * hi2);
                    bx[j] -= c * dx + g * nrm[0];
                    by[j] -= c * dy + g * nrm[1];
                    bz[j] -= c * dz + g * nrm[2];
                } else {
                    let s = kqk * y3;
                    ex += s * dx;
                    ey += s * dy;
                    ez += s * dz;
                    let c = kqi * y3;
                    bx[j] -= c * dx;
                    by[j] -= c * dy;
                    bz[j] -= c * dz;
                }
            }
        }
        [ex - en * nrm[0], ey - en * nrm[1], ez - en * nrm[2]]
    }
    /// Exact field at `xi` of sources a..b (and their images when `IMAGES`) within the cutoff,
    /// the sources displaced by `shift` (the periodic image next to the target cell); with
    /// `MIN_IMAGE` (a periodic axis of fewer than 5 cells) the minimum image of every
    /// separation instead. The target itself is the source at zero distance: masked out with
    /// its image. Branch-free, so that the loop vectorises.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn near_sum<const IMAGES: bool, const MIN_IMAGE: bool>(
        &self,
        a: usize,
        b: usize,
        xi: Vec3,
        shift: Vec3,
        rc2: f64,
        nrm: Vec3,
    ) -> Vec3 {
        let (mut ex, mut ey, mut ez) = (0.0, 0.0, 0.0);
        let per = self.period;
        let x0 = [xi[0] - shift[0], xi[1] - shift[1], xi[2] - shift[2]];
        let sx = &self.sx[a..b];
        let sy = &self.sy[a..b];
        let sz = &self.sz[a..b];
        let sq = &self.sq[a..b];
        let sh = &self.sh[a..b];
        let m = sx.len();
        let (sy, sz, sq, sh) = (&sy[..m], &sz[..m], &sq[..m], &sh[..m]);
        let mut start = 0;
        #[cfg(target_arch = "x86_64")]
        if !MIN_IMAGE && self.wide {
            // SAFETY: `wide` is set only when the processor has AVX-512F (`wide_kernel`).
            return unsafe { avx512::near_sum::<IMAGES>(sx, sy, sz, sq, sh, x0, rc2, nrm) };
        }
        #[cfg(target_arch = "x86_64")]
        if !MIN_IMAGE {
            // two sources per instruction (SSE2 is part of every x86-64); the tail below
            let e = sse2::near_pairs::<IMAGES>(sx, sy, sz, sq, sh, x0, rc2, nrm);
            ex = e[0];
            ey = e[1];
            ez = e[2];
            start = m - m % 2;
        }
        for k in start..m {
            let mut dx = x0[0] - sx[k];
            let mut dy = x0[1] - sy[k];
            let mut dz = x0[2] - sz[k];
            if MIN_IMAGE {
                let wrap = |d: f64, l: f64| {
                    if l > 0.0 {
                        if d > 0.5 * l {
                            d - l
                        } else if d < -0.5 * l {
                            d + l
                        } else {
                            d
                        }
                    } else {
                        d
                    }
                };
                dx = wrap(dx, per[0]);
                dy = wrap(dy, per[1]);
                dz = wrap(dz, per[2]);
            }
            let r2 = dx * dx + dy * dy + dz * dz;
            let on = ((r2 <= rc2) & (r2 > 0.0)) as u8 as f64;
            let qk = on * (COULOMB_K * sq[k]);
            let r2s = r2 + (1.0 - on);
            let s = qk / (r2s * r2s.sqrt());
            ex += s * dx;
            ey += s * dy;
            ez += s * dz;
            if IMAGES {
                let t = 2.0 * sh[k];
                let mx = dx + t * nrm[0];
                let my = dy + t * nrm[1];
                let mz = dz + t * nrm[2];
                let m2 = mx * mx + my * my + mz * mz + (1.0 - on);
                let si = qk / (m2 * m2.sqrt());
                ex -= si * mx;
                ey -= si * my;
                ez -= si * mz;
            }
        }
        [ex, ey, ez]
    }
}

/// The far cells of one target cell as a structure of arrays for the eight-wide kernel:
/// row r of cell k at `v[r * len + k]`, `len` the count padded to a multiple of 8 (padding:
/// zero multipoles, never used). Rows: centre + shift (3), q, p (3), Q (6). The images'
/// expansions are not stored: the field of a cell's mirror image at x is −M times the cell's
/// own expansion evaluated at the mirrored point R(x) (M the reflection; see
/// [`avx512::far_sum`]).
#[derive(Debug, Clone, Default)]
struct FarSoa {
    v: Vec<f64>,
    len: usize,
    count: usize,
}

impl FarSoa {
    const ROWS: usize = 13;

    /// Fills `self` with the far cells `far` (the buffer is reused between cells).
    fn fill(&mut self, grid: &MultipoleGrid, far: &[Neighbour]) {
        let count = far.len();
        let len = count.div_ceil(8) * 8;
        self.v.clear();
        self.v.resize(Self::ROWS * len, 0.0);
        let (rows, _) = self.v.split_at_mut(Self::ROWS * len);
        let mut row = rows.chunks_exact_mut(len.max(1));
        let mut next = || row.next().unwrap_or(&mut []);
        let (cx, cy, cz, q) = (next(), next(), next(), next());
        let (px, py, pz) = (next(), next(), next());
        let m: [&mut [f64]; 6] = [next(), next(), next(), next(), next(), next()];
        let [m0, m1, m2, m3, m4, m5] = m;
        for (k, nb) in far.iter().enumerate() {
            let c = &grid.mp[nb.cell as usize];
            cx[k] = c.c[0] + nb.shift[0];
            cy[k] = c.c[1] + nb.shift[1];
            cz[k] = c.c[2] + nb.shift[2];
            q[k] = c.q;
            px[k] = c.p[0];
            py[k] = c.p[1];
            pz[k] = c.p[2];
            m0[k] = c.quad[0];
            m1[k] = c.quad[1];
            m2[k] = c.quad[2];
            m3[k] = c.quad[3];
            m4[k] = c.quad[4];
            m5[k] = c.quad[5];
        }
        self.len = len;
        self.count = count;
    }
}

/// Which near-field kernels [`MultipoleGrid::fields_with`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Kernels {
    /// Eight sources per instruction where the processor has AVX-512F (else two, SSE2, or one).
    pub wide: bool,
    /// Each source–source pair once, to both (Newton's third law), where every source is a target.
    pub symmetric: bool,
}

impl Kernels {
    /// The fastest kernels: wide and symmetric, unless the environment variable
    /// `DEM_FIELD_KERNEL` says `portable` (no AVX-512: the SSE2/scalar paths), `one-sided`
    /// (every target sums its near sources itself) or `portable-one-sided` (both) — a switch
    /// for tests and measurements; the results agree to round-off.
    pub(crate) fn auto() -> Kernels {
        let v = std::env::var("DEM_FIELD_KERNEL").unwrap_or_default();
        Kernels {
            wide: !v.starts_with("portable"),
            symmetric: !v.ends_with("one-sided"),
        }
    }
}

/// The settings of one field evaluation shared by the per-cell passes.
struct Ctx {
    rc2: f64,
    open2: f64,
    plane: Option<(Vec3, Vec3)>,
    min_image: bool,
}

/// A run of adjacent sources a..b of the symmetric half stencil: (a, b, shift of the sources,
/// offset of its slots in the cell's buffer).
pub(crate) type Run = (usize, usize, Vec3, usize);

/// The neighbour cells of one target cell.
#[derive(Default)]
struct Stencil {
    /// Near cells (Chebyshev distance ≤ 1) as runs of sources (a, b, shift).
    near: Vec<(usize, usize, Vec3)>,
    /// Far cells within the cutoff plus a half-diagonal of the centre.
    far: Vec<Neighbour>,
    /// Half stencil: the own cell first, then the near cells of higher index.
    forward: Vec<Run>,
}

/// Buffers of one thread's per-cell passes, reused from cell to cell.
#[derive(Default)]
struct Scratch {
    st: Stencil,
    ax: [Vec<(i64, usize, f64)>; 3],
    far_soa: FarSoa,
    opened: Vec<u32>,
    runs: Vec<(usize, usize, Vec3)>,
}

/// What one target cell's pass returns.
#[derive(Default)]
struct CellPart {
    /// Per target: the far field, plus the one-sided near field of a target that is not
    /// summed symmetrically.
    e: Vec<Vec3>,
    /// The symmetric near field of the cell's pairs at each source of the runs, by slot.
    buf: [Vec<f64>; 3],
    /// (a, b, slot offset) of the runs in `buf`.
    runs: Vec<(usize, usize, usize)>,
    nf: u64,
    nn: u64,
}

/// The sources' columns, for the wide kernels.
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(crate) struct Sources<'a> {
    x: &'a [f64],
    y: &'a [f64],
    z: &'a [f64],
    q: &'a [f64],
    h: &'a [f64],
}

/// d wrapped to the minimum image of a periodic length `l` (`l` = 0: not periodic).
#[inline(always)]
fn wrap(d: f64, l: f64) -> f64 {
    if l > 0.0 {
        if d > 0.5 * l {
            d - l
        } else if d < -0.5 * l {
            d + l
        } else {
            d
        }
    } else {
        d
    }
}

/// True when the eight-wide near-field kernel can run here (x86-64 with AVX-512F).
fn wide_kernel() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use crate::laws::COULOMB_K;
    use crate::vec3::Vec3;
    use std::arch::x86_64::*;

    /// 1/√x to double precision: the 14-bit hardware estimate refined by two Newton steps
    /// y ← y (3/2 − x y²/2) (relative error 2⁻¹⁴ → ~10⁻⁸ → below the f64 round-off), in
    /// place of a square root and a division.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn rsqrt(x: __m512d) -> __m512d {
        let half = _mm512_mul_pd(x, _mm512_set1_pd(0.5));
        let c = _mm512_set1_pd(1.5);
        let mut y = _mm512_rsqrt14_pd(x);
        for _ in 0..2 {
            let t = _mm512_fnmadd_pd(_mm512_mul_pd(half, y), y, c);
            y = _mm512_mul_pd(y, t);
        }
        y
    }

    /// The field at `x` of the cells of `f` whose centre lies within the cutoff (r² ≤ `rc2`)
    /// and which are not opened (r² ≥ `open2`), by their expansions
    /// ([`super::Multipole::field`], the same terms) and, with `image`, those of their images,
    /// eight cells per instruction. The opened cells (r² < `open2`, within the cutoff) are
    /// listed in `opened` (indices into the far list, ascending) for the caller to sum source by
    /// source. Returns the field and the number of cells expanded.
    ///
    /// `image` = (R(x), n): the target mirrored in the plane and the plane's normal. The image
    /// of a cell (charges −q_j at R(x_j)) has the potential φ'(x) = −φ(R(x)), so its field is
    /// E'(x) = −M E(R(x)), M = I − 2 n nᵀ: the cells' own expansions are summed at R(x) and the
    /// sum is reflected once (the same terms as the mirrored multipoles of the scalar path).
    ///
    /// # Safety
    /// The processor must have AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn far_sum(
        f: &super::FarSoa,
        x: Vec3,
        rc2: f64,
        open2: f64,
        image: Option<(Vec3, Vec3)>,
        opened: &mut Vec<u32>,
    ) -> (Vec3, u64) {
        opened.clear();
        let len = f.len;
        assert!(f.v.len() == super::FarSoa::ROWS * len && f.count <= len);
        let row = |r: usize, k: usize| {
            // SAFETY: r < ROWS and k + 8 <= len (k steps by 8 below len, a multiple of 8).
            unsafe { _mm512_loadu_pd(f.v.as_ptr().add(r * len + k)) }
        };
        let xs = [
            _mm512_set1_pd(x[0]),
            _mm512_set1_pd(x[1]),
            _mm512_set1_pd(x[2]),
        ];
        let rc = _mm512_set1_pd(rc2);
        let op = _mm512_set1_pd(open2);
        let one = _mm512_set1_pd(1.0);
        let zero = _mm512_setzero_pd();
        let (mut ex, mut ey, mut ez) = (zero, zero, zero);
        let (mut gx, mut gy, mut gz) = (zero, zero, zero);
        let xm = image.map_or(x, |(xm, _)| xm);
        let xr = [
            _mm512_set1_pd(xm[0]),
            _mm512_set1_pd(xm[1]),
            _mm512_set1_pd(xm[2]),
        ];
        let mut used = 0u64;
        let mut k = 0;
        while k < f.count {
            let rem = f.count - k;
            let live: __mmask8 = if rem >= 8 { 0xff } else { (1u8 << rem) - 1 };
            let r = [
                _mm512_sub_pd(xs[0], row(0, k)),
                _mm512_sub_pd(xs[1], row(1, k)),
                _mm512_sub_pd(xs[2], row(2, k)),
            ];
            let r2 = _mm512_fmadd_pd(
                r[0],
                r[0],
                _mm512_fmadd_pd(r[1], r[1], _mm512_mul_pd(r[2], r[2])),
            );
            let inside = live & _mm512_cmp_pd_mask::<_CMP_LE_OQ>(r2, rc);
            let open = inside & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(r2, op);
            let mut bits = open;
            while bits != 0 {
                opened.push((k + bits.trailing_zeros() as usize) as u32);
                bits &= bits - 1;
            }
            let expand = inside & !open;
            if expand != 0 {
                used += expand.count_ones() as u64;
                let e = expansion(r, _mm512_mask_blend_pd(expand, one, r2), expand, &row, 0, k);
                ex = _mm512_add_pd(ex, e[0]);
                ey = _mm512_add_pd(ey, e[1]);
                ez = _mm512_add_pd(ez, e[2]);
                if image.is_some() {
                    let ri = [
                        _mm512_sub_pd(xr[0], row(0, k)),
                        _mm512_sub_pd(xr[1], row(1, k)),
                        _mm512_sub_pd(xr[2], row(2, k)),
                    ];
                    let ri2 = _mm512_fmadd_pd(
                        ri[0],
                        ri[0],
                        _mm512_fmadd_pd(ri[1], ri[1], _mm512_mul_pd(ri[2], ri[2])),
                    );
                    let e = expansion(
                        ri,
                        _mm512_mask_blend_pd(expand, one, ri2),
                        expand,
                        &row,
                        0,
                        k,
                    );
                    gx = _mm512_add_pd(gx, e[0]);
                    gy = _mm512_add_pd(gy, e[1]);
                    gz = _mm512_add_pd(gz, e[2]);
                }
            }
            k += 8;
        }
        let mut e = [
            _mm512_reduce_add_pd(ex),
            _mm512_reduce_add_pd(ey),
            _mm512_reduce_add_pd(ez),
        ];
        if let Some((_, n)) = image {
            // E' = −M G = −G + 2 (G·n) n
            let g = [
                _mm512_reduce_add_pd(gx),
                _mm512_reduce_add_pd(gy),
                _mm512_reduce_add_pd(gz),
            ];
            let gn2 = 2.0 * (g[0] * n[0] + g[1] * n[1] + g[2] * n[2]);
            for a in 0..3 {
                e[a] += gn2 * n[a] - g[a];
            }
        }
        (e, used)
    }

    /// E(R) = k [q R/r³ + 3 (p·R) R/r⁵ − p/r³ + (5/2)(RᵀQR) R/r⁷ − Q R/r⁵] of the cells at
    /// rows `base`.. of lanes k..k + 8 (`r2`: |R|², 1 in unused lanes), zero outside `lanes`.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn expansion(
        r: [__m512d; 3],
        r2: __m512d,
        lanes: __mmask8,
        row: &impl Fn(usize, usize) -> __m512d,
        base: usize,
        k: usize,
    ) -> [__m512d; 3] {
        let ir = rsqrt(r2);
        let ir2 = _mm512_mul_pd(ir, ir);
        let ir3 = _mm512_mul_pd(ir, ir2);
        let ir5 = _mm512_mul_pd(ir3, ir2);
        let ir7 = _mm512_mul_pd(ir5, ir2);
        let q = row(base + 3, k);
        let p = [row(base + 4, k), row(base + 5, k), row(base + 6, k)];
        let m = [
            row(base + 7, k),
            row(base + 8, k),
            row(base + 9, k),
            row(base + 10, k),
            row(base + 11, k),
            row(base + 12, k),
        ];
        let pr = _mm512_fmadd_pd(
            p[0],
            r[0],
            _mm512_fmadd_pd(p[1], r[1], _mm512_mul_pd(p[2], r[2])),
        );
        // Q R with Q = [xx, yy, zz, xy, xz, yz]
        let qr = [
            _mm512_fmadd_pd(
                m[0],
                r[0],
                _mm512_fmadd_pd(m[3], r[1], _mm512_mul_pd(m[4], r[2])),
            ),
            _mm512_fmadd_pd(
                m[3],
                r[0],
                _mm512_fmadd_pd(m[1], r[1], _mm512_mul_pd(m[5], r[2])),
            ),
            _mm512_fmadd_pd(
                m[4],
                r[0],
                _mm512_fmadd_pd(m[5], r[1], _mm512_mul_pd(m[2], r[2])),
            ),
        ];
        let rqr = _mm512_fmadd_pd(
            r[0],
            qr[0],
            _mm512_fmadd_pd(r[1], qr[1], _mm512_mul_pd(r[2], qr[2])),
        );
        let radial = _mm512_fmadd_pd(
            q,
            ir3,
            _mm512_fmadd_pd(
                _mm512_mul_pd(_mm512_set1_pd(3.0), pr),
                ir5,
                _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(2.5), rqr), ir7),
            ),
        );
        let kc = _mm512_set1_pd(COULOMB_K);
        let comp = |a: usize| {
            let v = _mm512_fmsub_pd(
                radial,
                r[a],
                _mm512_fmadd_pd(p[a], ir3, _mm512_mul_pd(qr[a], ir5)),
            );
            _mm512_maskz_mul_pd(lanes, kc, v)
        };
        [comp(0), comp(1), comp(2)]
    }

    /// The near-field terms of sources k..k + 8 (`live` lanes) at x (`xs`, already displaced by
    /// the sources' shift), added to the accumulators `acc` (x, y, z): the same terms and masks
    /// as [`super::MultipoleGrid::near_sum`]; 1/r³ = (1/√r²)³ from [`rsqrt`].
    ///
    /// # Safety
    /// The processor must have AVX-512F, and lanes k..k + popcount(live) of the five source
    /// columns must be in bounds (`live` a prefix mask).
    #[inline]
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn near_lanes<const IMAGES: bool>(
        s: &super::Sources,
        k: usize,
        live: __mmask8,
        xs: [__m512d; 3],
        rc: __m512d,
        nv: [__m512d; 3],
        acc: &mut [__m512d; 3],
    ) {
        let zero = _mm512_setzero_pd();
        let one = _mm512_set1_pd(1.0);
        // SAFETY: the caller keeps lanes k..k + popcount(live) in bounds.
        let (px, py, pz, pq) = unsafe {
            (
                _mm512_maskz_loadu_pd(live, s.x.as_ptr().add(k)),
                _mm512_maskz_loadu_pd(live, s.y.as_ptr().add(k)),
                _mm512_maskz_loadu_pd(live, s.z.as_ptr().add(k)),
                _mm512_maskz_loadu_pd(live, s.q.as_ptr().add(k)),
            )
        };
        let dx = _mm512_sub_pd(xs[0], px);
        let dy = _mm512_sub_pd(xs[1], py);
        let dz = _mm512_sub_pd(xs[2], pz);
        let r2 = _mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dz, dz)));
        let on = live
            & _mm512_cmp_pd_mask::<_CMP_LE_OQ>(r2, rc)
            & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(r2, zero);
        let qk = _mm512_maskz_mul_pd(on, _mm512_set1_pd(COULOMB_K), pq);
        let y = rsqrt(_mm512_mask_blend_pd(on, one, r2));
        let sc = _mm512_mul_pd(qk, _mm512_mul_pd(y, _mm512_mul_pd(y, y)));
        acc[0] = _mm512_fmadd_pd(sc, dx, acc[0]);
        acc[1] = _mm512_fmadd_pd(sc, dy, acc[1]);
        acc[2] = _mm512_fmadd_pd(sc, dz, acc[2]);
        if IMAGES {
            // SAFETY: as above.
            let ph = unsafe { _mm512_maskz_loadu_pd(live, s.h.as_ptr().add(k)) };
            let t = _mm512_mul_pd(_mm512_set1_pd(2.0), ph);
            let mx = _mm512_fmadd_pd(t, nv[0], dx);
            let my = _mm512_fmadd_pd(t, nv[1], dy);
            let mz = _mm512_fmadd_pd(t, nv[2], dz);
            let m2 = _mm512_fmadd_pd(mx, mx, _mm512_fmadd_pd(my, my, _mm512_mul_pd(mz, mz)));
            let yi2 = rsqrt(_mm512_mask_blend_pd(on, one, m2));
            let si = _mm512_mul_pd(qk, _mm512_mul_pd(yi2, _mm512_mul_pd(yi2, yi2)));
            acc[0] = _mm512_fnmadd_pd(si, mx, acc[0]);
            acc[1] = _mm512_fnmadd_pd(si, my, acc[1]);
            acc[2] = _mm512_fnmadd_pd(si, mz, acc[2]);
        }
    }

    /// The near-field sum of [`super::MultipoleGrid::near_sum`] (same terms and masks), eight
    /// sources per instruction, the tail masked. The lanes are summed at the end in a fixed
    /// order.
    ///
    /// # Safety
    /// The processor must have AVX-512F.
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn near_sum<const IMAGES: bool>(
        sx: &[f64],
        sy: &[f64],
        sz: &[f64],
        sq: &[f64],
        sh: &[f64],
        x0: Vec3,
        rc2: f64,
        nrm: Vec3,
    ) -> Vec3 {
        let s = super::Sources {
            x: sx,
            y: sy,
            z: sz,
            q: sq,
            h: sh,
        };
        // SAFETY: AVX-512F as required of the caller.
        unsafe { near_runs::<IMAGES>(&s, &[(0, sx.len(), [0.0; 3])], x0, rc2, nrm) }
    }

    /// The one-sided near-field sum at `x` over several runs of sources (a, b, shift), the
    /// field kept in registers across the runs and its lanes summed once at the end.
    ///
    /// # Safety
    /// The processor must have AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn near_runs<const IMAGES: bool>(
        s: &super::Sources,
        runs: &[(usize, usize, Vec3)],
        x: Vec3,
        rc2: f64,
        nrm: Vec3,
    ) -> Vec3 {
        let m = s.x.len();
        assert!(s.y.len() == m && s.z.len() == m && s.q.len() == m && s.h.len() == m);
        let rc = _mm512_set1_pd(rc2);
        let nv = [
            _mm512_set1_pd(nrm[0]),
            _mm512_set1_pd(nrm[1]),
            _mm512_set1_pd(nrm[2]),
        ];
        let zero = _mm512_setzero_pd();
        let mut acc = [zero, zero, zero];
        for &(a, b, sh) in runs {
            assert!(a <= b && b <= m);
            let xs = [
                _mm512_set1_pd(x[0] - sh[0]),
                _mm512_set1_pd(x[1] - sh[1]),
                _mm512_set1_pd(x[2] - sh[2]),
            ];
            let mut k = a;
            while k < b {
                let rem = b - k;
                let live: __mmask8 = if rem >= 8 { 0xff } else { (1u8 << rem) - 1 };
                // SAFETY: lanes k..k + min(rem, 8) < b <= m (asserted).
                unsafe { near_lanes::<IMAGES>(s, k, live, xs, rc, nv, &mut acc) };
                k += 8;
            }
        }
        [
            _mm512_reduce_add_pd(acc[0]),
            _mm512_reduce_add_pd(acc[1]),
            _mm512_reduce_add_pd(acc[2]),
        ]
    }

    /// The symmetric near sum of [`super::MultipoleGrid::pair_sum`] (same terms, masks and
    /// buffer slots), eight sources per instruction, the tails masked; the field at p is kept
    /// in registers over all runs and its lanes summed at the end in a fixed order.
    ///
    /// # Safety
    /// The processor must have AVX-512F.
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn pair_sum<const IMAGES: bool>(
        s: &super::Sources,
        p: usize,
        runs: &[super::Run],
        rc2: f64,
        nrm: Vec3,
        bx: &mut [f64],
        by: &mut [f64],
        bz: &mut [f64],
    ) -> Vec3 {
        let m = s.x.len();
        assert!(s.y.len() == m && s.z.len() == m && s.q.len() == m && s.h.len() == m);
        assert!(p < m && by.len() == bx.len() && bz.len() == bx.len());
        let zero = _mm512_setzero_pd();
        let one = _mm512_set1_pd(1.0);
        let two = _mm512_set1_pd(2.0);
        let kc = _mm512_set1_pd(COULOMB_K);
        let rc = _mm512_set1_pd(rc2);
        let (n0, n1, n2) = (
            _mm512_set1_pd(nrm[0]),
            _mm512_set1_pd(nrm[1]),
            _mm512_set1_pd(nrm[2]),
        );
        let kqi = _mm512_set1_pd(-COULOMB_K * s.q[p]);
        let hi2 = _mm512_set1_pd(2.0 * s.h[p]);
        let (mut ex, mut ey, mut ez, mut en) = (zero, zero, zero, zero);
        for (r, &(a, b, shift, off)) in runs.iter().enumerate() {
            let a0 = if r == 0 { p + 1 } else { a };
            assert!(a0 >= a && b <= m && off + (b - a) <= bx.len());
            let xi = _mm512_set1_pd(s.x[p] - shift[0]);
            let yi = _mm512_set1_pd(s.y[p] - shift[1]);
            let zi = _mm512_set1_pd(s.z[p] - shift[2]);
            let mut k = a0;
            while k < b {
                let rem = b - k;
                let live: __mmask8 = if rem >= 8 { 0xff } else { (1u8 << rem) - 1 };
                let j = off + (k - a);
                // SAFETY: the masked loads and stores touch only lanes k..k + rem < b <= m of
                // the sources and j..j + rem <= off + (b - a) <= len of the buffers (asserted).
                let (px, py, pz, pq) = unsafe {
                    (
                        _mm512_maskz_loadu_pd(live, s.x.as_ptr().add(k)),
                        _mm512_maskz_loadu_pd(live, s.y.as_ptr().add(k)),
                        _mm512_maskz_loadu_pd(live, s.z.as_ptr().add(k)),
                        _mm512_maskz_loadu_pd(live, s.q.as_ptr().add(k)),
                    )
                };
                let dx = _mm512_sub_pd(xi, px);
                let dy = _mm512_sub_pd(yi, py);
                let dz = _mm512_sub_pd(zi, pz);
                let r2 = _mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dz, dz)));
                let on = live
                    & _mm512_cmp_pd_mask::<_CMP_LE_OQ>(r2, rc)
                    & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(r2, zero);
                if on == 0 {
                    k += 8;
                    continue;
                }
                let kqk = _mm512_maskz_mul_pd(on, kc, pq);
                let y = rsqrt(_mm512_mask_blend_pd(on, one, r2));
                let y3 = _mm512_mul_pd(y, _mm512_mul_pd(y, y));
                // SAFETY: as above.
                let (ox, oy, oz) = unsafe {
                    (
                        _mm512_maskz_loadu_pd(live, bx.as_ptr().add(j)),
                        _mm512_maskz_loadu_pd(live, by.as_ptr().add(j)),
                        _mm512_maskz_loadu_pd(live, bz.as_ptr().add(j)),
                    )
                };
                let (nx, ny, nz);
                if IMAGES {
                    // SAFETY: as above.
                    let ph = unsafe { _mm512_maskz_loadu_pd(live, s.h.as_ptr().add(k)) };
                    let t = _mm512_mul_pd(two, ph);
                    let mx = _mm512_fmadd_pd(t, n0, dx);
                    let my = _mm512_fmadd_pd(t, n1, dy);
                    let mz = _mm512_fmadd_pd(t, n2, dz);
                    let m2 =
                        _mm512_fmadd_pd(mx, mx, _mm512_fmadd_pd(my, my, _mm512_mul_pd(mz, mz)));
                    let ym = rsqrt(_mm512_mask_blend_pd(on, one, m2));
                    let ym3 = _mm512_mul_pd(ym, _mm512_mul_pd(ym, ym));
                    let a3 = _mm512_sub_pd(y3, ym3);
                    let sk = _mm512_mul_pd(kqk, a3);
                    ex = _mm512_fmadd_pd(sk, dx, ex);
                    ey = _mm512_fmadd_pd(sk, dy, ey);
                    ez = _mm512_fmadd_pd(sk, dz, ez);
                    en = _mm512_fmadd_pd(_mm512_mul_pd(kqk, ym3), t, en);
                    // −k q_p [(1/|d|³ − 1/|m|³) d + 2 h_p n/|m|³], zero outside `on`
                    let c = _mm512_maskz_mul_pd(on, kqi, a3);
                    let g = _mm512_maskz_mul_pd(on, _mm512_mul_pd(kqi, hi2), ym3);
                    nx = _mm512_fmadd_pd(c, dx, _mm512_fmadd_pd(g, n0, ox));
                    ny = _mm512_fmadd_pd(c, dy, _mm512_fmadd_pd(g, n1, oy));
                    nz = _mm512_fmadd_pd(c, dz, _mm512_fmadd_pd(g, n2, oz));
                } else {
                    let sk = _mm512_mul_pd(kqk, y3);
                    ex = _mm512_fmadd_pd(sk, dx, ex);
                    ey = _mm512_fmadd_pd(sk, dy, ey);
                    ez = _mm512_fmadd_pd(sk, dz, ez);
                    let c = _mm512_maskz_mul_pd(on, kqi, y3);
                    nx = _mm512_fmadd_pd(c, dx, ox);
                    ny = _mm512_fmadd_pd(c, dy, oy);
                    nz = _mm512_fmadd_pd(c, dz, oz);
                }
                // SAFETY: as above.
                unsafe {
                    _mm512_mask_storeu_pd(bx.as_mut_ptr().add(j), live, nx);
                    _mm512_mask_storeu_pd(by.as_mut_ptr().add(j), live, ny);
                    _mm512_mask_storeu_pd(bz.as_mut_ptr().add(j), live, nz);
                }
                k += 8;
            }
        }
        let e_n = _mm512_reduce_add_pd(en);
        [
            _mm512_reduce_add_pd(ex) - e_n * nrm[0],
            _mm512_reduce_add_pd(ey) - e_n * nrm[1],
            _mm512_reduce_add_pd(ez) - e_n * nrm[2],
        ]
    }
}

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use crate::laws::COULOMB_K;
    use crate::vec3::Vec3;
    use std::arch::x86_64::*;

    /// The near-field sum of [`super::MultipoleGrid::near_sum`] over the sources 0..2⌊m/2⌋,
    /// two at a time (same terms and masks; lanes summed at the end, a fixed order).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn near_pairs<const IMAGES: bool>(
        sx: &[f64],
        sy: &[f64],
        sz: &[f64],
        sq: &[f64],
        sh: &[f64],
        x0: Vec3,
        rc2: f64,
        nrm: Vec3,
    ) -> Vec3 {
        let m = sx.len();
        assert!(sy.len() == m && sz.len() == m && sq.len() == m && sh.len() == m);
        // SAFETY: SSE2 is in the x86-64 baseline; every load reads k, k + 1 < m (checked above).
        unsafe {
            let xi = _mm_set1_pd(x0[0]);
            let yi = _mm_set1_pd(x0[1]);
            let zi = _mm_set1_pd(x0[2]);
            let rc = _mm_set1_pd(rc2);
            let zero = _mm_setzero_pd();
            let one = _mm_set1_pd(1.0);
            let kc = _mm_set1_pd(COULOMB_K);
            let two = _mm_set1_pd(2.0);
            let (n0, n1, n2) = (
                _mm_set1_pd(nrm[0]),
                _mm_set1_pd(nrm[1]),
                _mm_set1_pd(nrm[2]),
            );
            let (mut ex, mut ey, mut ez) = (zero, zero, zero);
            let mut k = 0;
            while k + 1 < m {
                let dx = _mm_sub_pd(xi, _mm_loadu_pd(sx.as_ptr().add(k)));
                let dy = _mm_sub_pd(yi, _mm_loadu_pd(sy.as_ptr().add(k)));
                let dz = _mm_sub_pd(zi, _mm_loadu_pd(sz.as_ptr().add(k)));
                let r2 = _mm_add_pd(
                    _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)),
                    _mm_mul_pd(dz, dz),
                );
                let on = _mm_and_pd(_mm_cmple_pd(r2, rc), _mm_cmpgt_pd(r2, zero));
                let off = _mm_andnot_pd(on, one);
                let qk = _mm_and_pd(on, _mm_mul_pd(kc, _mm_loadu_pd(sq.as_ptr().add(k))));
                let r2s = _mm_add_pd(r2, off);
                let s = _mm_div_pd(qk, _mm_mul_pd(r2s, _mm_sqrt_pd(r2s)));
                ex = _mm_add_pd(ex, _mm_mul_pd(s, dx));
                ey = _mm_add_pd(ey, _mm_mul_pd(s, dy));
                ez = _mm_add_pd(ez, _mm_mul_pd(s, dz));
                if IMAGES {
                    let t = _mm_mul_pd(two, _mm_loadu_pd(sh.as_ptr().add(k)));
                    let mx = _mm_add_pd(dx, _mm_mul_pd(t, n0));
                    let my = _mm_add_pd(dy, _mm_mul_pd(t, n1));
                    let mz = _mm_add_pd(dz, _mm_mul_pd(t, n2));
                    let m2 = _mm_add_pd(
                        _mm_add_pd(
                            _mm_add_pd(_mm_mul_pd(mx, mx), _mm_mul_pd(my, my)),
                            _mm_mul_pd(mz, mz),
                        ),
                        off,
                    );
                    let si = _mm_div_pd(qk, _mm_mul_pd(m2, _mm_sqrt_pd(m2)));
                    ex = _mm_sub_pd(ex, _mm_mul_pd(si, mx));
                    ey = _mm_sub_pd(ey, _mm_mul_pd(si, my));
                    ez = _mm_sub_pd(ez, _mm_mul_pd(si, mz));
                }
                k += 2;
            }
            let mut a = [0.0f64; 2];
            let mut b = [0.0f64; 2];
            let mut c = [0.0f64; 2];
            _mm_storeu_pd(a.as_mut_ptr(), ex);
            _mm_storeu_pd(b.as_mut_ptr(), ey);
            _mm_storeu_pd(c.as_mut_ptr(), ez);
            [a[0] + a[1], b[0] + b[1], c[0] + c[1]]
        }
    }
    /// The symmetric near sum of [`super::MultipoleGrid::pair_sum`] (same terms, masks and
    /// buffer slots), two sources per instruction; an odd last source of a run in scalar code.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn pair_sum<const IMAGES: bool>(
        s: &super::Sources,
        p: usize,
        runs: &[super::Run],
        rc2: f64,
        nrm: Vec3,
        bx: &mut [f64],
        by: &mut [f64],
        bz: &mut [f64],
    ) -> Vec3 {
        let m = s.x.len();
        assert!(s.y.len() == m && s.z.len() == m && s.q.len() == m && s.h.len() == m);
        assert!(p < m && by.len() == bx.len() && bz.len() == bx.len());
        let kqi_s = -COULOMB_K * s.q[p];
        let hi2_s = 2.0 * s.h[p];
        let (mut tx, mut ty, mut tz, mut tn) = (0.0, 0.0, 0.0, 0.0);
        // SAFETY: SSE2 is in the x86-64 baseline; every load and store reads lanes k, k + 1 < b
        // <= m of the sources and j, j + 1 < off + (b - a) <= len of the buffers (asserted).
        unsafe {
            let zero = _mm_setzero_pd();
            let one = _mm_set1_pd(1.0);
            let two = _mm_set1_pd(2.0);
            let kc = _mm_set1_pd(COULOMB_K);
            let rc = _mm_set1_pd(rc2);
            let (n0, n1, n2) = (
                _mm_set1_pd(nrm[0]),
                _mm_set1_pd(nrm[1]),
                _mm_set1_pd(nrm[2]),
            );
            let kqi = _mm_set1_pd(kqi_s);
            let kqh = _mm_set1_pd(kqi_s * hi2_s);
            let (mut ex, mut ey, mut ez, mut en) = (zero, zero, zero, zero);
            for (r, &(a, b, shift, off)) in runs.iter().enumerate() {
                let a0 = if r == 0 { p + 1 } else { a };
                assert!(a0 >= a && b <= m && off + (b - a) <= bx.len());
                let x0 = [s.x[p] - shift[0], s.y[p] - shift[1], s.z[p] - shift[2]];
                let (xi, yi, zi) = (_mm_set1_pd(x0[0]), _mm_set1_pd(x0[1]), _mm_set1_pd(x0[2]));
                let mut k = a0;
                while k + 1 < b {
                    let j = off + (k - a);
                    let dx = _mm_sub_pd(xi, _mm_loadu_pd(s.x.as_ptr().add(k)));
                    let dy = _mm_sub_pd(yi, _mm_loadu_pd(s.y.as_ptr().add(k)));
                    let dz = _mm_sub_pd(zi, _mm_loadu_pd(s.z.as_ptr().add(k)));
                    let r2 = _mm_add_pd(
                        _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)),
                        _mm_mul_pd(dz, dz),
                    );
                    let on = _mm_and_pd(_mm_cmple_pd(r2, rc), _mm_cmpgt_pd(r2, zero));
                    let off1 = _mm_andnot_pd(on, one);
                    let kqk = _mm_and_pd(on, _mm_mul_pd(kc, _mm_loadu_pd(s.q.as_ptr().add(k))));
                    let r2s = _mm_add_pd(r2, off1);
                    let y3 = _mm_div_pd(one, _mm_mul_pd(r2s, _mm_sqrt_pd(r2s)));
                    let (ox, oy, oz) = (
                        _mm_loadu_pd(bx.as_ptr().add(j)),
                        _mm_loadu_pd(by.as_ptr().add(j)),
                        _mm_loadu_pd(bz.as_ptr().add(j)),
                    );
                    let (nx, ny, nz);
                    if IMAGES {
                        let t = _mm_mul_pd(two, _mm_loadu_pd(s.h.as_ptr().add(k)));
                        let mx = _mm_add_pd(dx, _mm_mul_pd(t, n0));
                        let my = _mm_add_pd(dy, _mm_mul_pd(t, n1));
                        let mz = _mm_add_pd(dz, _mm_mul_pd(t, n2));
                        let m2 = _mm_add_pd(
                            _mm_add_pd(
                                _mm_add_pd(_mm_mul_pd(mx, mx), _mm_mul_pd(my, my)),
                                _mm_mul_pd(mz, mz),
                            ),
                            off1,
                        );
                        let ym3 = _mm_div_pd(one, _mm_mul_pd(m2, _mm_sqrt_pd(m2)));
                        let a3 = _mm_sub_pd(y3, ym3);
                        let sk = _mm_mul_pd(kqk, a3);
                        ex = _mm_add_pd(ex, _mm_mul_pd(sk, dx));
                        ey = _mm_add_pd(ey, _mm_mul_pd(sk, dy));
                        ez = _mm_add_pd(ez, _mm_mul_pd(sk, dz));
                        en = _mm_add_pd(en, _mm_mul_pd(_mm_mul_pd(kqk, ym3), t));
                        let c = _mm_and_pd(on, _mm_mul_pd(kqi, a3));
                        let g = _mm_and_pd(on, _mm_mul_pd(kqh, ym3));
                        nx = _mm_add_pd(ox, _mm_add_pd(_mm_mul_pd(c, dx), _mm_mul_pd(g, n0)));
                        ny = _mm_add_pd(oy, _mm_add_pd(_mm_mul_pd(c, dy), _mm_mul_pd(g, n1)));
                        nz = _mm_add_pd(oz, _mm_add_pd(_mm_mul_pd(c, dz), _mm_mul_pd(g, n2)));
                    } else {
                        let sk = _mm_mul_pd(kqk, y3);
                        ex = _mm_add_pd(ex, _mm_mul_pd(sk, dx));
                        ey = _mm_add_pd(ey, _mm_mul_pd(sk, dy));
                        ez = _mm_add_pd(ez, _mm_mul_pd(sk, dz));
                        let c = _mm_and_pd(on, _mm_mul_pd(kqi, y3));
                        nx = _mm_add_pd(ox, _mm_mul_pd(c, dx));
                        ny = _mm_add_pd(oy, _mm_mul_pd(c, dy));
                        nz = _mm_add_pd(oz, _mm_mul_pd(c, dz));
                    }
                    _mm_storeu_pd(bx.as_mut_ptr().add(j), nx);
                    _mm_storeu_pd(by.as_mut_ptr().add(j), ny);
                    _mm_storeu_pd(bz.as_mut_ptr().add(j), nz);
                    k += 2;
                }
                if k < b {
                    let j = off + (k - a);
                    let d = [x0[0] - s.x[k], x0[1] - s.y[k], x0[2] - s.z[k]];
                    let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    if r2 <= rc2 && r2 > 0.0 {
                        let kqk = COULOMB_K * s.q[k];
                        let y3 = 1.0 / (r2 * r2.sqrt());
                        let (a3, u, g) = if IMAGES {
                            let t = 2.0 * s.h[k];
                            let mm = [d[0] + t * nrm[0], d[1] + t * nrm[1], d[2] + t * nrm[2]];
                            let m2 = mm[0] * mm[0] + mm[1] * mm[1] + mm[2] * mm[2];
                            let ym3 = 1.0 / (m2 * m2.sqrt());
                            (y3 - ym3, kqk * ym3 * t, kqi_s * hi2_s * ym3)
                        } else {
                            (y3, 0.0, 0.0)
                        };
                        tx += kqk * a3 * d[0];
                        ty += kqk * a3 * d[1];
                        tz += kqk * a3 * d[2];
                        tn += u;
                        let c = kqi_s * a3;
                        bx[j] += c * d[0] + g * nrm[0];
                        by[j] += c * d[1] + g * nrm[1];
                        bz[j] += c * d[2] + g * nrm[2];
                    }
                }
            }
            let mut a = [[0.0f64; 2]; 4];
            _mm_storeu_pd(a[0].as_mut_ptr(), ex);
            _mm_storeu_pd(a[1].as_mut_ptr(), ey);
            _mm_storeu_pd(a[2].as_mut_ptr(), ez);
            _mm_storeu_pd(a[3].as_mut_ptr(), en);
            let e_n = a[3][0] + a[3][1] + tn;
            [
                a[0][0] + a[0][1] + tx - e_n * nrm[0],
                a[1][0] + a[1][1] + ty - e_n * nrm[1],
                a[2][0] + a[2][1] + tz - e_n * nrm[2],
            ]
        }
    }
}

/// Stable counting sort of the indices i with `keep(i)` by `cells[i]`.
fn counting_sort(
    cells: &[usize],
    keep: impl Fn(usize) -> bool,
    total: usize,
    start: &mut Vec<u32>,
    idx: &mut Vec<u32>,
) {
    start.clear();
    start.resize(total + 1, 0);
    let mut m = 0;
    for (i, &c) in cells.iter().enumerate() {
        if keep(i) {
            start[c + 1] += 1;
            m += 1;
        }
    }
    for k in 0..total {
        start[k + 1] += start[k];
    }
    idx.clear();
    idx.resize(m, 0);
    let mut fill: Vec<u32> = start[..total].to_vec();
    for (i, &c) in cells.iter().enumerate() {
        if keep(i) {
            idx[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(q: f64, xq: Vec3, x: Vec3) -> Vec3 {
        let d = sub(x, xq);
        let r2 = dot(d, d);
        let s = COULOMB_K * q / (r2 * r2.sqrt());
        [s * d[0], s * d[1], s * d[2]]
    }

    /// The eight-wide near-field kernel (where the processor has it) equals the point-charge
    /// sum with images and the cutoff to round-off, for every tail length.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn wide_near_kernel_equals_the_point_charge_sum() {
        if !wide_kernel() {
            return;
        }
        let mut seed = 5u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let nrm = [0.0, 0.0, 1.0];
        for m in [1usize, 7, 8, 9, 18, 33] {
            let src: Vec<(Vec3, f64)> = (0..m)
                .map(|_| {
                    let x = [1e-4 * rnd(), 1e-4 * rnd(), 2e-5 + 1e-4 * rnd()];
                    (x, (rnd() - 0.5) * 1e-14)
                })
                .collect();
            let col = |k: usize| src.iter().map(|(x, _)| x[k]).collect::<Vec<_>>();
            let (sx, sy, sz) = (col(0), col(1), col(2));
            let sq: Vec<f64> = src.iter().map(|s| s.1).collect();
            let sh = sz.clone(); // heights above the plane z = 0
                                 // the target at a source (masked out with its image) and a cutoff that drops some
            let x0 = src[0].0;
            let rc2 = 0.8e-4 * 0.8e-4;
            let wide = unsafe { avx512::near_sum::<true>(&sx, &sy, &sz, &sq, &sh, x0, rc2, nrm) };
            let mut e = [0.0; 3];
            for (x, q) in &src {
                let d = sub(x0, *x);
                let r2 = dot(d, d);
                if r2 == 0.0 || r2 > rc2 {
                    continue;
                }
                let xm = [x[0], x[1], -x[2]];
                let (f, g) = (point(*q, *x, x0), point(-*q, xm, x0));
                e = [e[0] + f[0] + g[0], e[1] + f[1] + g[1], e[2] + f[2] + g[2]];
            }
            let scale = dot(e, e).sqrt().max(1e-30);
            for k in 0..3 {
                assert!(
                    (wide[k] - e[k]).abs() <= 1e-13 * scale,
                    "m {m}: {wide:?} vs {e:?}"
                );
            }
        }
    }

    /// A cell's expansion converges to the direct field of its charges like (a/r)³, and its
    /// mirror equals the expansion of the mirrored charges.
    #[test]
    fn expansion_matches_point_charges_and_mirrors() {
        let c = [0.1, -0.2, 0.3];
        let src = [
            ([0.12, -0.21, 0.33], 1.0e-12),
            ([0.07, -0.18, 0.29], -2.0e-12),
            ([0.11, -0.24, 0.27], 0.5e-12),
        ];
        let mut m = Multipole {
            c,
            ..Default::default()
        };
        for (x, q) in src {
            let d = sub(x, c);
            let d2 = dot(d, d);
            m.q += q;
            for a in 0..3 {
                m.p[a] += q * d[a];
            }
            m.quad[0] += q * (3.0 * d[0] * d[0] - d2);
            m.quad[1] += q * (3.0 * d[1] * d[1] - d2);
            m.quad[2] += q * (3.0 * d[2] * d[2] - d2);
            m.quad[3] += q * 3.0 * d[0] * d[1];
            m.quad[4] += q * 3.0 * d[0] * d[2];
            m.quad[5] += q * 3.0 * d[1] * d[2];
        }
        let mut last = f64::INFINITY;
        for &dist in &[0.2, 0.4, 0.8, 1.6] {
            let x = [c[0] + dist * 0.6, c[1] + dist * 0.48, c[2] + dist * 0.64];
            let mut e = [0.0; 3];
            for (xs, q) in src {
                let f = point(q, xs, x);
                e = [e[0] + f[0], e[1] + f[1], e[2] + f[2]];
            }
            let a = m.field(sub(x, c));
            let err = dot(sub(a, e), sub(a, e)).sqrt() / dot(e, e).sqrt();
            // third order: the error falls ~8x per doubling of the distance
            assert!(err < last / 6.0, "dist {dist}: error {err} after {last}");
            last = err;
        }
        assert!(last < 5e-4, "{last}");
        // mirror in the plane through p0 with normal n
        let p0 = [0.0, 0.0, -0.1];
        let n = [0.0, 0.6, 0.8];
        let mi = m.mirrored(p0, n);
        let x = [0.9, 0.4, 1.2];
        let mut e = [0.0; 3];
        for (xs, q) in src {
            let h = dot(sub(xs, p0), n);
            let xm = [
                xs[0] - 2.0 * h * n[0],
                xs[1] - 2.0 * h * n[1],
                xs[2] - 2.0 * h * n[2],
            ];
            let f = point(-q, xm, x);
            e = [e[0] + f[0], e[1] + f[1], e[2] + f[2]];
        }
        let a = mi.field(sub(x, mi.c));
        let err = dot(sub(a, e), sub(a, e)).sqrt() / dot(e, e).sqrt();
        assert!(err < 1e-3, "mirror error {err}");
    }

    /// A random bed of `n` spheres in [0, l]² × [z0, z0 + hz], a fraction of them uncharged.
    fn random_bed(n: usize, l: f64, hz: f64, seed: u64) -> (Vec<Vec3>, Vec<f64>) {
        let mut s = seed;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut x = Vec::with_capacity(n);
        let mut q = Vec::with_capacity(n);
        for _ in 0..n {
            x.push([l * rnd(), l * rnd(), 2e-5 + hz * rnd()]);
            // one in eight uncharged (targets that are not sources: the one-sided sum)
            let c = if rnd() < 0.125 {
                0.0
            } else {
                (rnd() - 0.5) * 2e-14
            };
            q.push(c);
        }
        (x, q)
    }

    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        domain: &Domain,
        x: &[Vec3],
        q: &[f64],
        n_targets: usize,
        cutoff: f64,
        cells: f64,
        plane: Option<(Vec3, Vec3)>,
        k: Kernels,
    ) -> (Vec<Vec3>, u64) {
        let mut g = MultipoleGrid::default();
        g.build(domain, x, q, n_targets, cutoff, cells, plane);
        let mut out = Vec::new();
        g.fields_with(cutoff, 0.4, plane, n_targets, &mut out, k);
        (out, g.near_evals)
    }

    /// max over particles of |a − b| / |b| (particles with a nonzero field).
    fn max_rel(a: &[Vec3], b: &[Vec3]) -> f64 {
        a.iter()
            .zip(b)
            .filter(|(_, y)| dot(**y, **y) > 0.0)
            .map(|(x, y)| {
                let d = sub(*x, *y);
                (dot(d, d) / dot(*y, *y)).sqrt()
            })
            .fold(0.0, f64::max)
    }

    /// The symmetric near sum (each source pair once, to both) equals the one-sided sum (every
    /// target summing its sources) to round-off: with a grounded plane and without, bounded and
    /// periodic axes, periodic axes of fewer than five cells (minimum image), targets without a
    /// charge, on the wide and on the portable kernels. The blade-image case (sources that are
    /// not targets) keeps the one-sided sum.
    #[test]
    fn symmetric_near_sum_equals_the_one_sided_sum() {
        let plane = Some(([0.0; 3], [0.0, 0.0, 1.0]));
        let cases = [
            // (period in x and y or bounded, cutoff, cells per cutoff, plane)
            ("bounded, plane", [false, false], 3e-4, 3.0, plane),
            ("periodic x y, plane", [true, true], 3e-4, 3.0, plane),
            ("periodic x, no plane", [true, false], 3e-4, 3.0, None),
            // 1.6 mm period, cells of 0.4 mm: four cells per period (minimum image)
            (
                "periodic, 4 cells (minimum image)",
                [true, true],
                6e-4,
                1.5,
                plane,
            ),
        ];
        let l = 1.6e-3;
        let (x, q) = random_bed(1500, l, 6e-4, 11);
        let n = x.len();
        for (name, per, cutoff, cells, plane) in cases {
            let domain = Domain {
                lo: [0.0; 3],
                hi: [l, l, 1e-3],
                periodic: [per[0], per[1], false],
            };
            for wide in [true, false] {
                let k = |symmetric| Kernels { wide, symmetric };
                let (one, n1) = evaluate(&domain, &x, &q, n, cutoff, cells, plane, k(false));
                let (sym, n2) = evaluate(&domain, &x, &q, n, cutoff, cells, plane, k(true));
                let e = max_rel(&sym, &one);
                eprintln!("{name} wide {wide}: {e:.2e} visits {n1} -> {n2}");
                assert!(
                    e <= 1e-12,
                    "{name}, wide {wide}: max relative difference {e:.2e}"
                );
                assert!(n2 < n1, "{name}: pair visits {n2} vs {n1}");
                // the field is not trivially small: every charged target sees others
                assert!(sym.iter().filter(|v| dot(**v, **v) > 0.0).count() > n * 9 / 10);
            }
        }
        // sources that are not targets (the blade's images): one-sided, whatever is asked
        let domain = Domain {
            lo: [0.0; 3],
            hi: [l, l, 1e-3],
            periodic: [true, true, false],
        };
        let mut qs = vec![0.0; n];
        let mut xs = x.clone();
        for i in 0..n {
            xs.push([x[i][0], x[i][1], -x[i][2]]);
            qs.push(-q[i]);
        }
        let k = |symmetric| Kernels {
            wide: true,
            symmetric,
        };
        let (a, _) = evaluate(&domain, &xs, &qs, n, 3e-4, 3.0, None, k(true));
        let (b, _) = evaluate(&domain, &xs, &qs, n, 3e-4, 3.0, None, k(false));
        assert_eq!(a, b);
    }

    /// The wide (AVX-512) and the portable (SSE2 and scalar) kernels give the same field to
    /// round-off, symmetric and one-sided.
    #[test]
    fn wide_and_portable_kernels_agree() {
        if !wide_kernel() {
            return;
        }
        let l = 1.6e-3;
        let (x, q) = random_bed(1500, l, 6e-4, 5);
        let domain = Domain {
            lo: [0.0; 3],
            hi: [l, l, 1e-3],
            periodic: [true, true, false],
        };
        let plane = Some(([0.0; 3], [0.0, 0.0, 1.0]));
        for symmetric in [true, false] {
            let k = |wide| Kernels { wide, symmetric };
            let n = x.len();
            let (w, _) = evaluate(&domain, &x, &q, n, 3e-4, 3.0, plane, k(true));
            let (p, _) = evaluate(&domain, &x, &q, n, 3e-4, 3.0, plane, k(false));
            let e = max_rel(&w, &p);
            assert!(e <= 1e-12, "symmetric {symmetric}: {e:.2e}");
        }
    }
}
