//! The near-field kernels of [`MultipoleGrid`] and the option that picks them.
//!
//! | kernel | sources per instruction | pairs |
//! |---|---|---|
//! | `avx512.rs` | eight (AVX-512F, detected at run time) | one-sided sums, symmetric pair sums, far-cell expansions |
//! | `avx2.rs` | four (AVX2 and FMA, detected at run time; where there is no AVX-512F) | one-sided sums, symmetric pair sums, far-cell expansions |
//! | `sse2.rs` | two (SSE2, every x86-64) | one-sided sums, symmetric pair sums |
//! | this file | one (scalar; the minimum-image variants and the tails) | both |
//!
//! The scenario's `[field] kernel` ([`FieldKernel`]) chooses among them; every choice gives the
//! same field to round-off (tested). Round-off is all they differ by, but a granular flow's
//! chaos grows a difference of round-off to the size of the seed scatter: a run with a field
//! gives the same bits on another processor only with the same kernels, and `"portable"` runs
//! the same kernels on every x86-64 processor (`"four-wide"` those of `"auto"` on a processor
//! without AVX-512F).

use super::{wrap, Ctx, MultipoleGrid, Run};
use crate::laws::COULOMB_K;
use crate::vec3::Vec3;
use serde::{Deserialize, Serialize};

#[cfg(target_arch = "x86_64")]
pub(super) mod avx2;
#[cfg(target_arch = "x86_64")]
pub(super) mod avx512;
#[cfg(target_arch = "x86_64")]
mod sse2;

/// Scenario `[field] kernel`: which near-field kernels the multipole method runs. Every choice
/// gives the same field to round-off; they differ in speed only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FieldKernel {
    /// The fastest this processor runs: eight-wide where it has AVX-512F (else four-wide
    /// where it has AVX2 and FMA), each source pair
    /// once to both bodies (Newton's third law) where every source is a target (default).
    #[default]
    Auto,
    /// Without AVX-512 and AVX2 (the SSE2 and scalar kernels), pairs once to both.
    Portable,
    /// Eight- or four-wide where available, every target summing its near sources itself.
    OneSided,
    /// Without AVX-512 and AVX2, every target summing its near sources itself.
    PortableOneSided,
    /// Four-wide (AVX2 and FMA) where the processor has them, even where it has AVX-512F,
    /// pairs once to both: the results of `Auto` on a processor without AVX-512F.
    FourWide,
}

impl FieldKernel {
    /// All choices, in the order of the documentation.
    pub const ALL: [FieldKernel; 5] = [
        FieldKernel::Auto,
        FieldKernel::Portable,
        FieldKernel::OneSided,
        FieldKernel::PortableOneSided,
        FieldKernel::FourWide,
    ];

    /// The kernels this choice runs.
    pub(crate) fn kernels(self) -> Kernels {
        Kernels {
            wide: matches!(
                self,
                FieldKernel::Auto | FieldKernel::OneSided | FieldKernel::FourWide
            ),
            symmetric: matches!(
                self,
                FieldKernel::Auto | FieldKernel::Portable | FieldKernel::FourWide
            ),
            eight_wide: self != FieldKernel::FourWide,
        }
    }
}

/// Which near-field kernels [`MultipoleGrid::fields`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Kernels {
    /// Eight sources per instruction where the processor has AVX-512F, four where it has AVX2
    /// (else two, SSE2, or one).
    pub wide: bool,
    /// Each source–source pair once, to both (Newton's third law), where every source is a target.
    pub symmetric: bool,
    /// With `wide`: eight sources per instruction where the processor has AVX-512F; false
    /// keeps the four-wide kernels (so that they are tested on such a processor too).
    pub eight_wide: bool,
}

/// True when the four-wide kernels can run here (x86-64 with AVX2 and FMA).
#[inline]
pub(super) fn quad_kernel() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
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

/// One source k of the symmetric near sum in scalar code (the sources left over by the SIMD
/// kernels' lanes, with the same terms in the same order): adds its field at the target p (and
/// its image's, the normal part apart) to `t.2` = [x, y, z, normal] and the field of p (and of
/// its image) at k to buffer slot `j`. `t.0` = −k q_p, `t.1` = 2 h_p; `x0` is p's position less
/// the run's shift.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_one<const IMAGES: bool>(
    s: &Sources,
    k: usize,
    j: usize,
    x0: Vec3,
    rc2: f64,
    nrm: Vec3,
    (kqi_s, hi2_s, t): (f64, f64, &mut [f64; 4]),
    [bx, by, bz]: [&mut [f64]; 3],
) {
    let d = [x0[0] - s.x[k], x0[1] - s.y[k], x0[2] - s.z[k]];
    let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if r2 <= rc2 && r2 > 0.0 {
        let kqk = COULOMB_K * s.q[k];
        let y3 = 1.0 / (r2 * r2.sqrt());
        let (a3, u, g) = if IMAGES {
            let th = 2.0 * s.h[k];
            let mm = [d[0] + th * nrm[0], d[1] + th * nrm[1], d[2] + th * nrm[2]];
            let m2 = mm[0] * mm[0] + mm[1] * mm[1] + mm[2] * mm[2];
            let ym3 = 1.0 / (m2 * m2.sqrt());
            (y3 - ym3, kqk * ym3 * th, kqi_s * hi2_s * ym3)
        } else {
            (y3, 0.0, 0.0)
        };
        t[0] += kqk * a3 * d[0];
        t[1] += kqk * a3 * d[1];
        t[2] += kqk * a3 * d[2];
        t[3] += u;
        let c = kqi_s * a3;
        bx[j] += c * d[0] + g * nrm[0];
        by[j] += c * d[1] + g * nrm[1];
        bz[j] += c * d[2] + g * nrm[2];
    }
}

/// True when the eight-wide near-field kernel can run here (x86-64 with AVX-512F).
#[inline]
pub(super) fn wide_kernel() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

impl MultipoleGrid {
    /// The one-sided near field at `xi` of the runs of sources `near` within the cutoff.
    #[inline]
    pub(super) fn near_one_sided(
        &self,
        xi: Vec3,
        near: &[(usize, usize, Vec3)],
        ctx: &Ctx,
    ) -> Vec3 {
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
    pub(super) fn near_dispatch(
        &self,
        a: usize,
        b: usize,
        xi: Vec3,
        sh: Vec3,
        rc2: f64,
        ctx: &Ctx,
    ) -> Vec3 {
        match (ctx.plane, ctx.min_image) {
            (Some((_, nrm)), false) => self.near_sum::<true, false>(a, b, xi, sh, rc2, nrm),
            (Some((_, nrm)), true) => self.near_sum::<true, true>(a, b, xi, sh, rc2, nrm),
            (None, false) => self.near_sum::<false, false>(a, b, xi, sh, rc2, [0.0; 3]),
            (None, true) => self.near_sum::<false, true>(a, b, xi, sh, rc2, [0.0; 3]),
        }
    }

    /// [`Self::pair_sum`] with the image and minimum-image variants chosen at run time.
    #[inline]
    pub(super) fn pair_dispatch(
        &self,
        p: usize,
        runs: &[Run],
        ctx: &Ctx,
        buf: &mut [Vec<f64>; 3],
    ) -> Vec3 {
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
        if self.quad && !ctx.min_image {
            let s = self.sources();
            // SAFETY: `quad` is set only when the processor has AVX2 (`quad_kernel`).
            return unsafe {
                match ctx.plane {
                    Some((_, nrm)) => avx2::pair_sum::<true>(&s, p, runs, ctx.rc2, nrm, bx, by, bz),
                    None => avx2::pair_sum::<false>(&s, p, runs, ctx.rc2, [0.0; 3], bx, by, bz),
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

    #[inline]
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(super) fn sources(&self) -> Sources<'_> {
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
    pub(super) fn pair_sum<const IMAGES: bool, const MIN_IMAGE: bool>(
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
    pub(super) fn near_sum<const IMAGES: bool, const MIN_IMAGE: bool>(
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
        if !MIN_IMAGE && self.quad {
            // four sources per instruction; the tail below
            // SAFETY: `quad` is set only when the processor has AVX2 (`quad_kernel`).
            let e = unsafe { avx2::near_quads::<IMAGES>(sx, sy, sz, sq, sh, x0, rc2, nrm) };
            ex = e[0];
            ey = e[1];
            ez = e[2];
            start = m - m % 4;
        } else if !MIN_IMAGE {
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
