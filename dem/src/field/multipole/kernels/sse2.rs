//! The two-wide kernels (SSE2, part of every x86-64): the near sum and the symmetric pair
//! sum, two sources per instruction.

use crate::laws::COULOMB_K;
use crate::vec3::Vec3;
use std::arch::x86_64::*;

/// Two lanes of x, y, z components.
type V2 = (__m128d, __m128d, __m128d);

/// The separation from a source's image in the plane of normal `n`, d + t n (t = 2h, h the
/// source's height above the plane), and its square plus `off` (1 on masked lanes).
#[inline(always)]
unsafe fn image(d: V2, t: __m128d, n: V2, off: __m128d) -> (V2, __m128d) {
    let mx = _mm_add_pd(d.0, _mm_mul_pd(t, n.0));
    let my = _mm_add_pd(d.1, _mm_mul_pd(t, n.1));
    let mz = _mm_add_pd(d.2, _mm_mul_pd(t, n.2));
    let m2 = _mm_add_pd(
        _mm_add_pd(
            _mm_add_pd(_mm_mul_pd(mx, mx), _mm_mul_pd(my, my)),
            _mm_mul_pd(mz, mz),
        ),
        off,
    );
    ((mx, my, mz), m2)
}

/// The near-field sum of [`crate::field::multipole::MultipoleGrid::near_sum`] over the sources 0..2⌊m/2⌋,
/// two at a time (same terms and masks; lanes summed at the end, a fixed order).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(in crate::field::multipole) fn near_pairs<const IMAGES: bool>(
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
                let ((mx, my, mz), m2) = image((dx, dy, dz), t, (n0, n1, n2), off);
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
/// The symmetric near sum of [`crate::field::multipole::MultipoleGrid::pair_sum`] (same terms, masks and
/// buffer slots), two sources per instruction; an odd last source of a run in scalar code.
#[allow(clippy::too_many_arguments)]
pub(in crate::field::multipole) fn pair_sum<const IMAGES: bool>(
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
                    let (_, m2) = image((dx, dy, dz), t, (n0, n1, n2), off1);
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
                let t = (kqi_s, hi2_s, &mut tail);
                super::pair_one::<IMAGES>(s, k, j, x0, rc2, nrm, t, [&mut *bx, &mut *by, &mut *bz]);
            }
        }
        let mut a = [[0.0f64; 2]; 4];
        _mm_storeu_pd(a[0].as_mut_ptr(), ex);
        _mm_storeu_pd(a[1].as_mut_ptr(), ey);
        _mm_storeu_pd(a[2].as_mut_ptr(), ez);
        _mm_storeu_pd(a[3].as_mut_ptr(), en);
        let [tx, ty, tz, tn] = tail;
        let e_n = a[3][0] + a[3][1] + tn;
        [
            a[0][0] + a[0][1] + tx - e_n * nrm[0],
            a[1][0] + a[1][1] + ty - e_n * nrm[1],
            a[2][0] + a[2][1] + tz - e_n * nrm[2],
        ]
    }
}
