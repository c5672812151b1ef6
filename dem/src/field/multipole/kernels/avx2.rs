//! The four-wide kernels (AVX2 and FMA, detected at run time): the near sum and the symmetric
//! pair sum of `sse2.rs` and the far-cell expansions of `avx512.rs`, four sources or cells per
//! instruction. A source and its image share one division: 1/|d|³ and 1/|m|³ are |m|³ and |d|³
//! over their product (the same terms to round-off).

use crate::laws::COULOMB_K;
use crate::vec3::Vec3;
use std::arch::x86_64::*;

/// Four lanes of x, y, z components.
type V4 = (__m256d, __m256d, __m256d);

/// The separation from a source's image in the plane of normal `n`, d + t n (t = 2h, h the
/// source's height above the plane), and its square plus `off` (1 on masked lanes).
#[inline(always)]
unsafe fn image(d: V4, t: __m256d, n: V4, off: __m256d) -> (V4, __m256d) {
    let mx = _mm256_add_pd(d.0, _mm256_mul_pd(t, n.0));
    let my = _mm256_add_pd(d.1, _mm256_mul_pd(t, n.1));
    let mz = _mm256_add_pd(d.2, _mm256_mul_pd(t, n.2));
    let m2 = _mm256_add_pd(
        _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(mx, mx), _mm256_mul_pd(my, my)),
            _mm256_mul_pd(mz, mz),
        ),
        off,
    );
    ((mx, my, mz), m2)
}

/// 1/|d|³ and 1/|m|³ from |d|² and |m|² by one division.
#[inline(always)]
unsafe fn inv_cubes(r2: __m256d, m2: __m256d, one: __m256d) -> (__m256d, __m256d) {
    let r3 = _mm256_mul_pd(r2, _mm256_sqrt_pd(r2));
    let m3 = _mm256_mul_pd(m2, _mm256_sqrt_pd(m2));
    let u = _mm256_div_pd(one, _mm256_mul_pd(r3, m3));
    (_mm256_mul_pd(m3, u), _mm256_mul_pd(r3, u))
}

/// The four lanes of `v` added in order.
#[inline(always)]
unsafe fn lanes(v: __m256d) -> f64 {
    let mut a = [0.0f64; 4];
    _mm256_storeu_pd(a.as_mut_ptr(), v);
    ((a[0] + a[1]) + a[2]) + a[3]
}

/// The near-field sum of [`crate::field::multipole::MultipoleGrid::near_sum`] over the
/// sources 0..4⌊m/4⌋, four at a time (same terms and masks; lanes summed at the end, a fixed
/// order).
///
/// # Safety
/// The processor must have AVX2.
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
pub(in crate::field::multipole) unsafe fn near_quads<const IMAGES: bool>(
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
    // every load reads k..k + 4 <= m (checked above)
    let xi = _mm256_set1_pd(x0[0]);
    let yi = _mm256_set1_pd(x0[1]);
    let zi = _mm256_set1_pd(x0[2]);
    let rc = _mm256_set1_pd(rc2);
    let zero = _mm256_setzero_pd();
    let one = _mm256_set1_pd(1.0);
    let kc = _mm256_set1_pd(COULOMB_K);
    let two = _mm256_set1_pd(2.0);
    let n = (
        _mm256_set1_pd(nrm[0]),
        _mm256_set1_pd(nrm[1]),
        _mm256_set1_pd(nrm[2]),
    );
    let (mut ex, mut ey, mut ez) = (zero, zero, zero);
    let mut k = 0;
    while k + 3 < m {
        let dx = _mm256_sub_pd(xi, _mm256_loadu_pd(sx.as_ptr().add(k)));
        let dy = _mm256_sub_pd(yi, _mm256_loadu_pd(sy.as_ptr().add(k)));
        let dz = _mm256_sub_pd(zi, _mm256_loadu_pd(sz.as_ptr().add(k)));
        let r2 = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
            _mm256_mul_pd(dz, dz),
        );
        let on = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_LE_OQ>(r2, rc),
            _mm256_cmp_pd::<_CMP_GT_OQ>(r2, zero),
        );
        let off = _mm256_andnot_pd(on, one);
        let qk = _mm256_and_pd(on, _mm256_mul_pd(kc, _mm256_loadu_pd(sq.as_ptr().add(k))));
        let r2s = _mm256_add_pd(r2, off);
        if IMAGES {
            let t = _mm256_mul_pd(two, _mm256_loadu_pd(sh.as_ptr().add(k)));
            let ((mx, my, mz), m2) = image((dx, dy, dz), t, n, off);
            let (y3, ym3) = inv_cubes(r2s, m2, one);
            let (s, si) = (_mm256_mul_pd(qk, y3), _mm256_mul_pd(qk, ym3));
            ex = _mm256_add_pd(ex, _mm256_mul_pd(s, dx));
            ey = _mm256_add_pd(ey, _mm256_mul_pd(s, dy));
            ez = _mm256_add_pd(ez, _mm256_mul_pd(s, dz));
            ex = _mm256_sub_pd(ex, _mm256_mul_pd(si, mx));
            ey = _mm256_sub_pd(ey, _mm256_mul_pd(si, my));
            ez = _mm256_sub_pd(ez, _mm256_mul_pd(si, mz));
        } else {
            let s = _mm256_div_pd(qk, _mm256_mul_pd(r2s, _mm256_sqrt_pd(r2s)));
            ex = _mm256_add_pd(ex, _mm256_mul_pd(s, dx));
            ey = _mm256_add_pd(ey, _mm256_mul_pd(s, dy));
            ez = _mm256_add_pd(ez, _mm256_mul_pd(s, dz));
        }
        k += 4;
    }
    [lanes(ex), lanes(ey), lanes(ez)]
}

/// The symmetric near sum of [`crate::field::multipole::MultipoleGrid::pair_sum`] (same terms,
/// masks and buffer slots), four sources per instruction; the last sources of a run that do
/// not fill four lanes in scalar code.
///
/// # Safety
/// The processor must have AVX2.
#[target_feature(enable = "avx2")]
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
    let kqi_s = -COULOMB_K * s.q[p];
    let hi2_s = 2.0 * s.h[p];
    let mut tail = [0.0f64; 4];
    // every load and store reads lanes k..k + 4 <= b <= m of the sources and j..j + 4 <=
    // off + (b - a) <= len of the buffers (asserted)
    let zero = _mm256_setzero_pd();
    let one = _mm256_set1_pd(1.0);
    let two = _mm256_set1_pd(2.0);
    let kc = _mm256_set1_pd(COULOMB_K);
    let rc = _mm256_set1_pd(rc2);
    let n = (
        _mm256_set1_pd(nrm[0]),
        _mm256_set1_pd(nrm[1]),
        _mm256_set1_pd(nrm[2]),
    );
    let kqi = _mm256_set1_pd(kqi_s);
    let kqh = _mm256_set1_pd(kqi_s * hi2_s);
    let (mut ex, mut ey, mut ez, mut en) = (zero, zero, zero, zero);
    for (r, &(a, b, shift, off)) in runs.iter().enumerate() {
        let a0 = if r == 0 { p + 1 } else { a };
        assert!(a0 >= a && b <= m && off + (b - a) <= bx.len());
        let x0 = [s.x[p] - shift[0], s.y[p] - shift[1], s.z[p] - shift[2]];
        let (xi, yi, zi) = (
            _mm256_set1_pd(x0[0]),
            _mm256_set1_pd(x0[1]),
            _mm256_set1_pd(x0[2]),
        );
        let mut k = a0;
        while k + 3 < b {
            let j = off + (k - a);
            let dx = _mm256_sub_pd(xi, _mm256_loadu_pd(s.x.as_ptr().add(k)));
            let dy = _mm256_sub_pd(yi, _mm256_loadu_pd(s.y.as_ptr().add(k)));
            let dz = _mm256_sub_pd(zi, _mm256_loadu_pd(s.z.as_ptr().add(k)));
            let r2 = _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                _mm256_mul_pd(dz, dz),
            );
            let on = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_LE_OQ>(r2, rc),
                _mm256_cmp_pd::<_CMP_GT_OQ>(r2, zero),
            );
            let off1 = _mm256_andnot_pd(on, one);
            let kqk = _mm256_and_pd(on, _mm256_mul_pd(kc, _mm256_loadu_pd(s.q.as_ptr().add(k))));
            let r2s = _mm256_add_pd(r2, off1);
            let (ox, oy, oz) = (
                _mm256_loadu_pd(bx.as_ptr().add(j)),
                _mm256_loadu_pd(by.as_ptr().add(j)),
                _mm256_loadu_pd(bz.as_ptr().add(j)),
            );
            let (nx, ny, nz);
            if IMAGES {
                let t = _mm256_mul_pd(two, _mm256_loadu_pd(s.h.as_ptr().add(k)));
                let (_, m2) = image((dx, dy, dz), t, n, off1);
                let (y3, ym3) = inv_cubes(r2s, m2, one);
                let a3 = _mm256_sub_pd(y3, ym3);
                let sk = _mm256_mul_pd(kqk, a3);
                ex = _mm256_add_pd(ex, _mm256_mul_pd(sk, dx));
                ey = _mm256_add_pd(ey, _mm256_mul_pd(sk, dy));
                ez = _mm256_add_pd(ez, _mm256_mul_pd(sk, dz));
                en = _mm256_add_pd(en, _mm256_mul_pd(_mm256_mul_pd(kqk, ym3), t));
                let c = _mm256_and_pd(on, _mm256_mul_pd(kqi, a3));
                let g = _mm256_and_pd(on, _mm256_mul_pd(kqh, ym3));
                nx = _mm256_add_pd(
                    ox,
                    _mm256_add_pd(_mm256_mul_pd(c, dx), _mm256_mul_pd(g, n.0)),
                );
                ny = _mm256_add_pd(
                    oy,
                    _mm256_add_pd(_mm256_mul_pd(c, dy), _mm256_mul_pd(g, n.1)),
                );
                nz = _mm256_add_pd(
                    oz,
                    _mm256_add_pd(_mm256_mul_pd(c, dz), _mm256_mul_pd(g, n.2)),
                );
            } else {
                let y3 = _mm256_div_pd(one, _mm256_mul_pd(r2s, _mm256_sqrt_pd(r2s)));
                let sk = _mm256_mul_pd(kqk, y3);
                ex = _mm256_add_pd(ex, _mm256_mul_pd(sk, dx));
                ey = _mm256_add_pd(ey, _mm256_mul_pd(sk, dy));
                ez = _mm256_add_pd(ez, _mm256_mul_pd(sk, dz));
                let c = _mm256_and_pd(on, _mm256_mul_pd(kqi, y3));
                nx = _mm256_add_pd(ox, _mm256_mul_pd(c, dx));
                ny = _mm256_add_pd(oy, _mm256_mul_pd(c, dy));
                nz = _mm256_add_pd(oz, _mm256_mul_pd(c, dz));
            }
            _mm256_storeu_pd(bx.as_mut_ptr().add(j), nx);
            _mm256_storeu_pd(by.as_mut_ptr().add(j), ny);
            _mm256_storeu_pd(bz.as_mut_ptr().add(j), nz);
            k += 4;
        }
        while k < b {
            let j = off + (k - a);
            let t = (kqi_s, hi2_s, &mut tail);
            super::pair_one::<IMAGES>(s, k, j, x0, rc2, nrm, t, [&mut *bx, &mut *by, &mut *bz]);
            k += 1;
        }
    }
    let [tx, ty, tz, tn] = tail;
    let e_n = lanes(en) + tn;
    [
        lanes(ex) + tx - e_n * nrm[0],
        lanes(ey) + ty - e_n * nrm[1],
        lanes(ez) + tz - e_n * nrm[2],
    ]
}

/// The far field of [`crate::field::multipole::MultipoleGrid::far_field`] at `x` from the far
/// cells of `f`, four cells per instruction (the scheme of the eight-wide `avx512::far_sum`):
/// the cells within the cutoff and not to be opened are expanded, with the images of their
/// charges as the cell's own expansion at the mirrored target (`image`: the mirrored target
/// and the plane's normal); the cells to be opened are listed in `opened`. Returns the field
/// and the number of cells expanded.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(in crate::field::multipole) unsafe fn far_sum(
    f: &super::super::expansion::FarSoa,
    x: Vec3,
    rc2: f64,
    open2: f64,
    image: Option<(Vec3, Vec3)>,
    opened: &mut Vec<u32>,
) -> (Vec3, u64) {
    use super::super::expansion::FarSoa;
    opened.clear();
    let len = f.len;
    // the rows are padded to a multiple of 8 (so of 4): every load below is in bounds
    assert!(f.v.len() == FarSoa::ROWS * len && f.count <= len && len.is_multiple_of(4));
    let row = |r: usize, k: usize| {
        // SAFETY: r < ROWS and k + 4 <= len (k steps by 4 below len, a multiple of 4).
        unsafe { _mm256_loadu_pd(f.v.as_ptr().add(r * len + k)) }
    };
    let xs = [
        _mm256_set1_pd(x[0]),
        _mm256_set1_pd(x[1]),
        _mm256_set1_pd(x[2]),
    ];
    let rc = _mm256_set1_pd(rc2);
    let op = _mm256_set1_pd(open2);
    let one = _mm256_set1_pd(1.0);
    let zero = _mm256_setzero_pd();
    let (mut ex, mut ey, mut ez) = (zero, zero, zero);
    let (mut gx, mut gy, mut gz) = (zero, zero, zero);
    let xm = image.map_or(x, |(xm, _)| xm);
    let xr = [
        _mm256_set1_pd(xm[0]),
        _mm256_set1_pd(xm[1]),
        _mm256_set1_pd(xm[2]),
    ];
    let lane_index = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
    let mut used = 0u64;
    let mut k = 0;
    while k < f.count {
        let rem = _mm256_set1_pd((f.count - k) as f64);
        let live = _mm256_cmp_pd::<_CMP_LT_OQ>(lane_index, rem);
        let r = [
            _mm256_sub_pd(xs[0], row(0, k)),
            _mm256_sub_pd(xs[1], row(1, k)),
            _mm256_sub_pd(xs[2], row(2, k)),
        ];
        let r2 = _mm256_fmadd_pd(
            r[0],
            r[0],
            _mm256_fmadd_pd(r[1], r[1], _mm256_mul_pd(r[2], r[2])),
        );
        let inside = _mm256_and_pd(live, _mm256_cmp_pd::<_CMP_LE_OQ>(r2, rc));
        let open = _mm256_and_pd(inside, _mm256_cmp_pd::<_CMP_LT_OQ>(r2, op));
        let mut bits = _mm256_movemask_pd(open) as u32;
        while bits != 0 {
            opened.push((k + bits.trailing_zeros() as usize) as u32);
            bits &= bits - 1;
        }
        let expand = _mm256_andnot_pd(open, inside);
        let ebits = _mm256_movemask_pd(expand) as u32;
        if ebits != 0 {
            used += ebits.count_ones() as u64;
            let e = expansion(r, _mm256_blendv_pd(one, r2, expand), expand, &row, k);
            ex = _mm256_add_pd(ex, e[0]);
            ey = _mm256_add_pd(ey, e[1]);
            ez = _mm256_add_pd(ez, e[2]);
            if image.is_some() {
                let ri = [
                    _mm256_sub_pd(xr[0], row(0, k)),
                    _mm256_sub_pd(xr[1], row(1, k)),
                    _mm256_sub_pd(xr[2], row(2, k)),
                ];
                let ri2 = _mm256_fmadd_pd(
                    ri[0],
                    ri[0],
                    _mm256_fmadd_pd(ri[1], ri[1], _mm256_mul_pd(ri[2], ri[2])),
                );
                let e = expansion(ri, _mm256_blendv_pd(one, ri2, expand), expand, &row, k);
                gx = _mm256_add_pd(gx, e[0]);
                gy = _mm256_add_pd(gy, e[1]);
                gz = _mm256_add_pd(gz, e[2]);
            }
        }
        k += 4;
    }
    let mut e = [lanes(ex), lanes(ey), lanes(ez)];
    if let Some((_, n)) = image {
        // E' = −M G = −G + 2 (G·n) n
        let g = [lanes(gx), lanes(gy), lanes(gz)];
        let gn2 = 2.0 * (g[0] * n[0] + g[1] * n[1] + g[2] * n[2]);
        for a in 0..3 {
            e[a] += gn2 * n[a] - g[a];
        }
    }
    (e, used)
}

/// E(R) = k [q R/r³ + 3 (p·R) R/r⁵ − p/r³ + (5/2)(RᵀQR) R/r⁷ − Q R/r⁵] of the cells of
/// lanes k..k + 4 (`r2`: |R|², 1 in unused lanes), zero outside the mask `lanes`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn expansion(
    r: [__m256d; 3],
    r2: __m256d,
    lanes: __m256d,
    row: &impl Fn(usize, usize) -> __m256d,
    k: usize,
) -> [__m256d; 3] {
    let ir = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_sqrt_pd(r2));
    let ir2 = _mm256_mul_pd(ir, ir);
    let ir3 = _mm256_mul_pd(ir, ir2);
    let ir5 = _mm256_mul_pd(ir3, ir2);
    let ir7 = _mm256_mul_pd(ir5, ir2);
    let q = row(3, k);
    let p = [row(4, k), row(5, k), row(6, k)];
    let m = [
        row(7, k),
        row(8, k),
        row(9, k),
        row(10, k),
        row(11, k),
        row(12, k),
    ];
    let pr = _mm256_fmadd_pd(
        p[0],
        r[0],
        _mm256_fmadd_pd(p[1], r[1], _mm256_mul_pd(p[2], r[2])),
    );
    // Q R with Q = [xx, yy, zz, xy, xz, yz]
    let qr = [
        _mm256_fmadd_pd(
            m[0],
            r[0],
            _mm256_fmadd_pd(m[3], r[1], _mm256_mul_pd(m[4], r[2])),
        ),
        _mm256_fmadd_pd(
            m[3],
            r[0],
            _mm256_fmadd_pd(m[1], r[1], _mm256_mul_pd(m[5], r[2])),
        ),
        _mm256_fmadd_pd(
            m[4],
            r[0],
            _mm256_fmadd_pd(m[5], r[1], _mm256_mul_pd(m[2], r[2])),
        ),
    ];
    let rqr = _mm256_fmadd_pd(
        r[0],
        qr[0],
        _mm256_fmadd_pd(r[1], qr[1], _mm256_mul_pd(r[2], qr[2])),
    );
    let radial = _mm256_fmadd_pd(
        q,
        ir3,
        _mm256_fmadd_pd(
            _mm256_mul_pd(_mm256_set1_pd(3.0), pr),
            ir5,
            _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(2.5), rqr), ir7),
        ),
    );
    let kc = _mm256_set1_pd(COULOMB_K);
    let comp = |a: usize| {
        let v = _mm256_fmsub_pd(
            radial,
            r[a],
            _mm256_fmadd_pd(p[a], ir3, _mm256_mul_pd(qr[a], ir5)),
        );
        _mm256_and_pd(lanes, _mm256_mul_pd(kc, v))
    };
    [comp(0), comp(1), comp(2)]
}
