//! Levenberg–Marquardt for small dense nonlinear least squares, min ½‖r(x)‖².
//!
//! Step: (JᵀJ + λ D) h = −Jᵀr with Marquardt's scaling D = diag(JᵀJ) (floored), gain-ratio
//! control of λ after Nielsen (Madsen, Nielsen & Tingleff, "Methods for non-linear least
//! squares problems", IMM DTU 2004, §3.2). Stops on a small relative decrease of the cost
//! (ftol), a small step (xtol) or a small scaled gradient (gtol). All buffers are allocated
//! once per call; the residual callback writes into them. The step's linear system is solved
//! by faer's Cholesky factorisation.

use crate::linalg;

/// A least-squares problem: residuals r(x) and, when asked, the Jacobian (row-major,
/// `n_res × n_par`). Returns false when the residuals are not finite.
pub trait Residuals {
    /// Number of residuals.
    fn n_res(&self) -> usize;
    /// Number of unknowns.
    fn n_par(&self) -> usize;
    /// Fills `r` (and `jac` when given).
    fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> bool;
}

/// Stopping rules.
#[derive(Debug, Clone, Copy)]
pub struct LmOptions {
    /// Maximum number of iterations.
    pub max_iter: usize,
    /// Relative decrease of the cost below which it stops.
    pub ftol: f64,
    /// Relative step below which it stops.
    pub xtol: f64,
    /// Scaled gradient below which it stops.
    pub gtol: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iter: 300,
            ftol: 1e-13,
            xtol: 1e-12,
            gtol: 1e-12,
        }
    }
}

/// Outcome of a minimisation.
#[derive(Debug, Clone)]
pub struct LmReport {
    /// Best point.
    pub x: Vec<f64>,
    /// ½‖r‖² at `x`.
    pub cost: f64,
    /// Residual evaluations.
    pub nfev: usize,
    /// Whether a stopping rule other than the iteration limit ended it.
    pub converged: bool,
    /// Which rule ended it.
    pub message: &'static str,
}

/// Minimises ½‖r(x)‖² from `x0`.
pub fn minimize<P: Residuals>(prob: &mut P, x0: &[f64], opts: &LmOptions) -> LmReport {
    let m = prob.n_res();
    let n = prob.n_par();
    let mut x = x0.to_vec();
    let mut r = vec![0.0; m];
    let mut jac = vec![0.0; m * n];
    let mut nfev = 1;
    if !prob.eval(&x, &mut r, Some(&mut jac)) {
        return LmReport {
            x,
            cost: f64::INFINITY,
            nfev,
            converged: false,
            message: "non-finite residuals at the start",
        };
    }
    let mut cost = 0.5 * dot(&r, &r);
    if n == 0 {
        return LmReport {
            x,
            cost,
            nfev,
            converged: true,
            message: "no free parameter",
        };
    }
    let mut a = vec![0.0; n * n];
    let mut g = vec![0.0; n];
    let mut lhs = vec![0.0; n * n];
    let mut h = vec![0.0; n];
    let mut xn = vec![0.0; n];
    let mut rn = vec![0.0; m];
    normal_equations(&jac, &r, m, n, &mut a, &mut g);
    let maxdiag = (0..n).map(|i| a[i * n + i]).fold(0.0f64, f64::max);
    let mut lambda = 1e-3 * maxdiag.max(1e-300);
    let mut nu = 2.0;
    let mut small_steps = 0;
    for _ in 0..opts.max_iter {
        // scaled gradient test
        let gmax = (0..n)
            .map(|i| g[i].abs() / (a[i * n + i].sqrt() * (2.0 * cost).sqrt()).max(1e-300))
            .fold(0.0f64, f64::max);
        if gmax < opts.gtol || cost == 0.0 {
            return LmReport {
                x,
                cost,
                nfev,
                converged: true,
                message: "gradient below tolerance",
            };
        }
        let dmax = (0..n).map(|i| a[i * n + i]).fold(0.0f64, f64::max);
        let dfloor = 1e-12 * dmax.max(1e-300);
        lhs.copy_from_slice(&a);
        for i in 0..n {
            lhs[i * n + i] += lambda * a[i * n + i].max(dfloor);
        }
        for i in 0..n {
            h[i] = -g[i];
        }
        if !linalg::spd_solve(&lhs, n, &mut h) {
            lambda *= nu;
            nu *= 2.0;
            if lambda > 1e30 {
                return LmReport {
                    x,
                    cost,
                    nfev,
                    converged: true,
                    message: "no further decrease possible",
                };
            }
            continue;
        }
        let hnorm = norm(&h);
        let xnorm = norm(&x);
        if hnorm <= opts.xtol * (xnorm + opts.xtol) {
            return LmReport {
                x,
                cost,
                nfev,
                converged: true,
                message: "step below tolerance",
            };
        }
        for i in 0..n {
            xn[i] = x[i] + h[i];
        }
        nfev += 1;
        let ok = prob.eval(&xn, &mut rn, None);
        let cost_new = if ok {
            0.5 * dot(&rn, &rn)
        } else {
            f64::INFINITY
        };
        // predicted decrease: ½ hᵀ(λ D h − g)
        let mut pred = 0.0;
        for i in 0..n {
            pred += h[i] * (lambda * a[i * n + i].max(dfloor) * h[i] - g[i]);
        }
        pred *= 0.5;
        let rho = if pred > 0.0 {
            (cost - cost_new) / pred
        } else {
            -1.0
        };
        if rho > 0.0 && cost_new.is_finite() {
            let decrease = cost - cost_new;
            x.copy_from_slice(&xn);
            nfev += 1;
            prob.eval(&x, &mut r, Some(&mut jac));
            cost = 0.5 * dot(&r, &r);
            normal_equations(&jac, &r, m, n, &mut a, &mut g);
            lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
            lambda = lambda.max(1e-300);
            nu = 2.0;
            if decrease <= opts.ftol * cost.max(1e-300) {
                small_steps += 1;
                if small_steps >= 2 {
                    return LmReport {
                        x,
                        cost,
                        nfev,
                        converged: true,
                        message: "relative decrease below tolerance",
                    };
                }
            } else {
                small_steps = 0;
            }
        } else {
            lambda *= nu;
            nu *= 2.0;
            if lambda > 1e30 * maxdiag.max(1.0) {
                return LmReport {
                    x,
                    cost,
                    nfev,
                    converged: true,
                    message: "no further decrease possible",
                };
            }
        }
    }
    LmReport {
        x,
        cost,
        nfev,
        converged: false,
        message: "iteration limit reached",
    }
}

fn normal_equations(jac: &[f64], r: &[f64], m: usize, n: usize, a: &mut [f64], g: &mut [f64]) {
    a.iter_mut().for_each(|v| *v = 0.0);
    g.iter_mut().for_each(|v| *v = 0.0);
    for k in 0..m {
        let row = &jac[k * n..(k + 1) * n];
        for i in 0..n {
            g[i] += row[i] * r[k];
            for j in 0..=i {
                a[i * n + j] += row[i] * row[j];
            }
        }
    }
    for i in 0..n {
        for j in 0..i {
            a[j * n + i] = a[i * n + j];
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as least squares: r = (10(x1 − x0²), 1 − x0), minimum at (1, 1).
    struct Rosen;
    impl Residuals for Rosen {
        fn n_res(&self) -> usize {
            2
        }
        fn n_par(&self) -> usize {
            2
        }
        fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> bool {
            r[0] = 10.0 * (x[1] - x[0] * x[0]);
            r[1] = 1.0 - x[0];
            if let Some(j) = jac {
                j.copy_from_slice(&[-20.0 * x[0], 10.0, -1.0, 0.0]);
            }
            true
        }
    }

    #[test]
    fn solves_rosenbrock() {
        let rep = minimize(&mut Rosen, &[-1.2, 1.0], &LmOptions::default());
        assert!(rep.converged, "{}", rep.message);
        assert!(
            (rep.x[0] - 1.0).abs() < 1e-8 && (rep.x[1] - 1.0).abs() < 1e-8,
            "{:?}",
            rep.x
        );
    }
}
