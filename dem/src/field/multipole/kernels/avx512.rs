//! The eight-wide kernels (AVX-512F, detected at run time): near sums, the symmetric pair
//! sum and the far-cell expansions, eight sources or cells per instruction.

use crate::field::multipole::expansion::FarSoa;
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
/// ([`crate::field::multipole::Multipole::field`], the same terms) and, with `image`, those of their images,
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
pub(in crate::field::multipole) unsafe fn far_sum(
    f: &FarSoa,
    x: Vec3,
    rc2: f64,
    open2: f64,
    image: Option<(Vec3, Vec3)>,
    opened: &mut Vec<u32>,
) -> (Vec3, u64) {
    opened.clear();
    let len = f.len;
    assert!(f.v.len() == FarSoa::ROWS * len && f.count <= len);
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
/// as [`crate::field::multipole::MultipoleGrid::near_sum`]; 1/r³ = (1/√r²)³ from [`rsqrt`].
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

/// The near-field sum of [`crate::field::multipole::MultipoleGrid::near_sum`] (same terms and masks), eight
/// sources per instruction, the tail masked. The lanes are summed at the end in a fixed
/// order.
///
/// # Safety
/// The processor must have AVX-512F.
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
pub(in crate::field::multipole) unsafe fn near_sum<const IMAGES: bool>(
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
pub(in crate::field::multipole) unsafe fn near_runs<const IMAGES: bool>(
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

/// The symmetric near sum of [`crate::field::multipole::MultipoleGrid::pair_sum`] (same terms, masks and
/// buffer slots), eight sources per instruction, the tails masked; the field at p is kept
/// in registers over all runs and its lanes summed at the end in a fixed order.
///
/// # Safety
/// The processor must have AVX-512F.
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
pub(in crate::field::multipole) unsafe fn pair_sum<const IMAGES: bool>(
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
                let m2 = _mm512_fmadd_pd(mx, mx, _mm512_fmadd_pd(my, my, _mm512_mul_pd(mz, mz)));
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
