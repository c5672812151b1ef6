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
//! tested); the scenario's `[field] kernel = "one-sided"` (or `"portable"`,
//! `"portable-one-sided"`: without AVX-512; [`FieldKernel`]) switches the kernels for tests
//! and measurements. The cost of one evaluation on the 10k peer bed, symmetric against
//! one-sided, is in docs/results.md (`bash bench/dem_field_cost.sh`).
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

//!
//! | file | concept |
//! |---|---|
//! | this file | the grid of sources, targets and cell multipoles; the per-cell passes (stencils, far cells, the symmetric near sum's buffers) |
//! | `expansion.rs` | a cell's multipole expansion and its field; the far cells as a structure of arrays |
//! | `kernels/` | the near-field kernels (scalar, SSE2, AVX2, AVX-512) and the [`FieldKernel`] option |

mod expansion;
mod kernels;
#[cfg(test)]
mod tests;

use crate::cells::{counting_sort, CellGrid};
use crate::neighbor::Domain;
use crate::vec3::{dot, sub, Vec3};
use expansion::{FarSoa, Multipole};
pub use kernels::FieldKernel;
pub(crate) use kernels::Kernels;
use kernels::{quad_kernel, wide_kernel};
use rayon::prelude::*;

/// A neighbouring cell of a stencil: its index and the shift that brings it next to the target.
#[derive(Debug, Clone, Copy)]
struct Neighbour {
    cell: u32,
    shift: Vec3,
}

/// Sources, targets and multipoles binned by cell (rebuilt at every field evaluation).
#[derive(Debug, Clone, Default)]
pub(crate) struct MultipoleGrid {
    /// The cells (width ≈ r_c / `cells_per_cutoff`).
    cells: CellGrid,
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
    /// Without `wide`: the near-field kernels run four sources per instruction (AVX2, detected
    /// at run time).
    quad: bool,
}

impl MultipoleGrid {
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
                self.cells.dims[k] = d;
                total = total.saturating_mul(d);
            }
            if total <= 4 * n + 64 {
                break;
            }
            w *= 1.26;
        }
        for k in 0..3 {
            self.cells.origin[k] = lo[k];
            self.cells.width[k] = len[k] / self.cells.dims[k] as f64;
            // cells whose centre can lie within r_c of a point of the target cell; never more
            // than the grid holds
            let reach = (cutoff / self.cells.width[k] + 0.5)
                .floor()
                .min(self.cells.dims[k] as f64);
            self.reach[k] = (reach as i64).max(1);
        }
        let total = self.cells.dims[0] * self.cells.dims[1] * self.cells.dims[2];
        let cells: Vec<usize> = xw.iter().map(|p| self.cells.cell(p)).collect();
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
        for cz in 0..self.cells.dims[2] {
            for cy in 0..self.cells.dims[1] {
                for cx in 0..self.cells.dims[0] {
                    let cell = self.cells.index([cx, cy, cz]);
                    let c = [
                        self.cells.origin[0] + (cx as f64 + 0.5) * self.cells.width[0],
                        self.cells.origin[1] + (cy as f64 + 0.5) * self.cells.width[1],
                        self.cells.origin[2] + (cz as f64 + 0.5) * self.cells.width[2],
                    ];
                    let mut mp = Multipole {
                        c,
                        ..Default::default()
                    };
                    for k in self.src_start[cell] as usize..self.src_start[cell + 1] as usize {
                        let d = [self.sx[k] - c[0], self.sy[k] - c[1], self.sz[k] - c[2]];
                        mp.add(self.sq[k], d);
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
        let d = self.cells.dims[k] as i64;
        let r = self.reach[k];
        let periodic = self.period[k] > 0.0;
        let (lo, hi) = if periodic && 2 * r + 1 >= d {
            let lo = -((d - 1) / 2);
            (lo, lo + d - 1)
        } else {
            (-r, r)
        };
        for o in lo..=hi {
            if let Some((nb, wraps)) = self.cells.axis_neighbour(k, c, o, periodic) {
                out.push((o, nb, wraps as f64 * self.period[k]));
            }
        }
    }

    /// The field of the other charges at every particle (indexed like the input), V/m, with
    /// the `kernels` of a [`FieldKernel`] choice ([`FieldKernel::kernels`]).
    pub(crate) fn fields(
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
        self.wide = kernels.wide && kernels.eight_wide && wide_kernel();
        self.quad = kernels.wide && !self.wide && quad_kernel();
        if self.sq.is_empty() {
            self.far_evals = 0;
            self.near_evals = 0;
            return;
        }
        // the symmetric near sum needs every source to be a target (the blade-image sources
        // are not: they keep the one-sided sum)
        let symmetric = kernels.symmetric && self.sidx.iter().all(|&i| (i as usize) < n);
        let total = self.cells.dims[0] * self.cells.dims[1] * self.cells.dims[2];
        let this = &*self;
        let rc2 = cutoff * cutoff;
        let hd = 0.5
            * (this.cells.width[0] * this.cells.width[0]
                + this.cells.width[1] * this.cells.width[1]
                + this.cells.width[2] * this.cells.width[2])
                .sqrt();
        // a periodic axis of fewer than 5 cells: the neighbour shifts do not give the minimum
        // image of every separation within the 27 cells
        let min_image = (0..3).any(|k| this.period[k] > 0.0 && this.cells.dims[k] < 5);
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
            // the far cells as rows of a structure of arrays, eight (four) cells per instruction
            let wide_far = cfg!(target_arch = "x86_64") && (this.wide || this.quad);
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
        let cz = cell / (self.cells.dims[0] * self.cells.dims[1]);
        let cy = (cell / self.cells.dims[0]) % self.cells.dims[1];
        let cx = cell % self.cells.dims[0];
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
                    let nb = self.cells.index([nx, ny, nz]);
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
            let nb = self.cells.index([x.1, y.1, z.1]);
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
            let d = self.cells.dims[k] as i64;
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
                        ox as f64 * self.cells.width[0],
                        oy as f64 * self.cells.width[1],
                        oz as f64 * self.cells.width[2],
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
            let image = ctx.plane.map(|(p0, n)| {
                let h2 = 2.0 * dot(sub(xi, p0), n);
                ([xi[0] - h2 * n[0], xi[1] - h2 * n[1], xi[2] - h2 * n[2]], n)
            });
            // SAFETY: a FarSoa is built only when the processor has AVX-512F (`wide`) or AVX2
            // and FMA (`quad`).
            let (de, used) = unsafe {
                if self.wide {
                    kernels::avx512::far_sum(fs, xi, ctx.rc2, ctx.open2, image, opened)
                } else {
                    kernels::avx2::far_sum(fs, xi, ctx.rc2, ctx.open2, image, opened)
                }
            };
            nf += used;
            if self.wide && !ctx.min_image {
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
                        Some((_, nrm)) => {
                            kernels::avx512::near_runs::<true>(&s, runs, xi, big, nrm)
                        }
                        None => kernels::avx512::near_runs::<false>(&s, runs, xi, big, [0.0; 3]),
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
