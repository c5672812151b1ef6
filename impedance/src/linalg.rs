//! Dense linear algebra for the fitter, Lin-KK and the DRT, on faer: Cholesky solves and the
//! inverse of a symmetric positive-definite matrix (row-major n×n slices), and least squares
//! by column-pivoted Householder QR.

use faer::linalg::solvers::DenseSolveCore;
use faer::prelude::*;
use faer::Side;

fn mat(a: &[f64], m: usize, n: usize) -> Mat<f64> {
    Mat::from_fn(m, n, |i, j| a[i * n + j])
}

/// Solves A x = b in place for a symmetric positive-definite A (row-major n×n, only the lower
/// triangle is read). Returns false (and leaves `b` alone) when A is not positive definite
/// or the solution is not finite.
pub fn spd_solve(a: &[f64], n: usize, b: &mut [f64]) -> bool {
    if a.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let Ok(llt) = mat(a, n, n).llt(Side::Lower) else {
        return false;
    };
    let x = llt.solve(Col::from_fn(n, |i| b[i]));
    if (0..n).any(|i| !x[i].is_finite()) {
        return false;
    }
    for (i, v) in b.iter_mut().enumerate() {
        *v = x[i];
    }
    true
}

/// Inverse of a symmetric positive-definite matrix, computed with Jacobi scaling for
/// conditioning; `None` when it is singular.
pub fn spd_inverse(a: &[f64], n: usize) -> Option<Vec<f64>> {
    let d: Vec<f64> = (0..n).map(|i| a[i * n + i]).collect();
    if d.iter().any(|v| v.is_nan() || *v <= 0.0) || a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let s: Vec<f64> = d.iter().map(|v| 1.0 / v.sqrt()).collect();
    let m = Mat::from_fn(n, n, |i, j| a[i * n + j] * s[i] * s[j]);
    let llt = m.llt(Side::Lower).ok()?;
    let inv = llt.inverse();
    let mut out = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            out[i * n + j] = inv[(i, j)] * s[i] * s[j];
        }
    }
    if out.iter().all(|v| v.is_finite()) {
        Some(out)
    } else {
        None
    }
}

/// Least-squares solution of A x ≈ b (A row-major m×n, m ≥ n) by column-pivoted QR.
/// Columns that are numerically dependent (pivot below 1e-13 of the largest) get x = 0 and
/// the rest is solved again without them (a basic solution).
pub fn lstsq(a: &[f64], m: usize, n: usize, b: &[f64]) -> Vec<f64> {
    if n == 0 {
        return vec![];
    }
    let am = mat(a, m, n);
    let qr = am.col_piv_qr();
    let r = qr.R();
    let top = r[(0, 0)].abs();
    let rank = (0..n.min(m))
        .take_while(|&k| r[(k, k)].abs() > 1e-13 * top && top > 0.0)
        .count();
    if rank == n {
        let x = qr.solve_lstsq(Col::from_fn(m, |i| b[i]));
        return (0..n).map(|i| x[i]).collect();
    }
    let (fwd, _) = qr.P().arrays();
    let keep: Vec<usize> = {
        let mut k: Vec<usize> = fwd[..rank].to_vec();
        k.sort_unstable();
        k
    };
    let mut x = vec![0.0; n];
    if keep.is_empty() {
        return x;
    }
    let sub = Mat::from_fn(m, keep.len(), |i, j| a[i * n + keep[j]]);
    let y = sub.col_piv_qr().solve_lstsq(Col::from_fn(m, |i| b[i]));
    for (j, &c) in keep.iter().enumerate() {
        x[c] = y[j];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_and_solve() {
        let a = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let inv = spd_inverse(&a, 3).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let s: f64 = (0..3).map(|k| a[i * 3 + k] * inv[k * 3 + j]).sum();
                assert!((s - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        assert!(spd_inverse(&[1.0, 1.0, 1.0, 1.0], 2).is_none());
        let mut b = [1.0, 2.0, 3.0];
        assert!(spd_solve(&a, 3, &mut b));
        for i in 0..3 {
            let s: f64 = (0..3).map(|k| a[i * 3 + k] * b[k]).sum();
            assert!((s - [1.0, 2.0, 3.0][i]).abs() < 1e-12);
        }
        assert!(!spd_solve(&[1.0, 2.0, 2.0, 1.0], 2, &mut [1.0, 1.0]));
    }

    #[test]
    fn lstsq_recovers_a_line() {
        // y = 2 + 3x exactly
        let xs = [0.0, 1.0, 2.0, 3.0, 4.0];
        let a: Vec<f64> = xs.iter().flat_map(|x| [1.0, *x]).collect();
        let b: Vec<f64> = xs.iter().map(|x| 2.0 + 3.0 * x).collect();
        let s = lstsq(&a, 5, 2, &b);
        assert!((s[0] - 2.0).abs() < 1e-12 && (s[1] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn dependent_column_gets_zero() {
        // the second column repeats the first; the third is independent
        let xs = [0.0, 1.0, 2.0, 3.0, 4.0];
        let a: Vec<f64> = xs.iter().flat_map(|x| [1.0, 1.0, *x]).collect();
        let b: Vec<f64> = xs.iter().map(|x| 2.0 + 3.0 * x).collect();
        let s = lstsq(&a, 5, 3, &b);
        assert!((s[0] + s[1] - 2.0).abs() < 1e-12 && (s[2] - 3.0).abs() < 1e-12);
        assert!(s[0] == 0.0 || s[1] == 0.0, "{s:?}");
        let z = lstsq(&[0.0; 6], 3, 2, &[1.0, 2.0, 3.0]);
        assert_eq!(z, vec![0.0, 0.0]);
    }
}
