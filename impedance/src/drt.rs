//! Distribution of relaxation times (DRT) by Tikhonov regularisation with non-negativity.
//!
//! Model: Z(ω) = R_∞ + jωL + Σₖ Rₖ/(1 + jωτₖ) on a fixed grid of τₖ, log-spaced with
//! [`DrtOptions::points_per_decade`] from a decade below 1/(2πf_max) to a decade above
//! 1/(2πf_min). The distribution is γ(ln τₖ) = Rₖ/Δln τ (Ω per unit of ln τ). Every unknown is
//! non-negative (R_∞, L, Rₖ ≥ 0). The fit minimises, in units scaled by max |Z|,
//!
//! ‖W(A x − Z)‖² + λ‖D x‖²,
//!
//! with real and imaginary parts stacked, W = 1/|Z| per point (relative residuals), and D the
//! second difference of the Rₖ (plus a ridge of 10⁻⁴λ on them so that the problem stays well
//! posed). The constrained problem is solved by the active-set method of Lawson & Hanson
//! (Solving Least Squares Problems, 1974, ch. 23) on the stacked system, with faer's QR for
//! each passive-set solve.
//!
//! λ: by generalised cross-validation (Golub, Heath & Wahba, Technometrics 21, 215 (1979)),
//! GCV(λ) = 2N‖W(A x_λ − Z)‖² / (2N − tr H_λ)², evaluated on the unconstrained Tikhonov
//! solution x_λ = (AᵀA + λDᵀD)⁻¹AᵀZ over a fixed grid λ = 10⁻¹⁰ … 10¹ (four values per
//! decade); the grid point of least GCV is taken. The choice is deterministic.
//!
//! Peaks: local maxima of γ above 1 % of its largest value; a peak spans the grid down to
//! the minima on either side, its resistance is the sum of the Rₖ in that span and its τ the
//! R-weighted geometric mean of the span's τₖ. Peaks holding less than 0.5 % of the total
//! polarisation resistance, and peaks beyond [`PEAK_MARGIN`] times the measured τ range, are
//! dropped.
//!
//! Credible intervals: a residual bootstrap with λ held at its value: the 2N weighted
//! residuals of the fit are resampled with replacement (splitmix64 generator from
//! [`DrtOptions::seed`], so the intervals are reproducible), added to the fitted values and
//! the DRT refitted, [`DrtOptions::bootstrap`] times. Each original peak is matched to the
//! replicate's peak nearest in ln τ (within one decade); the intervals are the 2.5 % and
//! 97.5 % quantiles of the matched τ and R. The count of replicates where a peak was found is
//! reported with it.

use crate::linalg;
use crate::spectrum::Spectrum;
use crate::C64;

/// Options of the DRT.
#[derive(Debug, Clone, Copy)]
pub struct DrtOptions {
    /// Regularisation parameter (in the scaled units of the module doc); `None` = GCV.
    pub lambda: Option<f64>,
    /// Grid points per decade of τ.
    pub points_per_decade: usize,
    /// Bootstrap replicates for the credible intervals (0: none).
    pub bootstrap: usize,
    /// Seed of the bootstrap.
    pub seed: u64,
}

impl Default for DrtOptions {
    fn default() -> Self {
        DrtOptions {
            lambda: None,
            points_per_decade: 10,
            bootstrap: 100,
            seed: 20_261_223,
        }
    }
}

/// One peak of the distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct DrtPeak {
    /// Its time constant (s).
    pub tau_s: f64,
    /// Its resistance (Ω).
    pub resistance_ohm: f64,
    /// 95 % bootstrap interval of τ (s).
    pub tau_ci95_s: (f64, f64),
    /// 95 % bootstrap interval of R (Ω).
    pub resistance_ci95_ohm: (f64, f64),
    /// Replicates in which the peak was found.
    pub found_in: usize,
}

/// The outcome of a DRT.
#[derive(Debug, Clone)]
pub struct DrtResult {
    /// Grid of τ (s).
    pub tau_s: Vec<f64>,
    /// γ(ln τ) on the grid (Ω).
    pub gamma_ohm: Vec<f64>,
    /// Rₖ on the grid (Ω).
    pub r_ohm: Vec<f64>,
    /// Series resistance (Ω).
    pub r_inf_ohm: f64,
    /// Series inductance (H).
    pub l_h: f64,
    /// λ used.
    pub lambda: f64,
    /// `gcv` or `user`.
    pub lambda_method: &'static str,
    /// (λ, GCV score) over the grid (empty when λ was given).
    pub gcv: Vec<(f64, f64)>,
    /// Frequencies (Hz).
    pub freq: Vec<f64>,
    /// Model at the data frequencies (Ω).
    pub z_fit: Vec<C64>,
    /// √(mean |Z−Ẑ|²/|Z|²).
    pub rel_rmse: f64,
    /// Peaks, by increasing τ.
    pub peaks: Vec<DrtPeak>,
    /// Σ Rₖ (Ω).
    pub polarisation_ohm: f64,
    /// Replicates of the bootstrap.
    pub bootstrap: usize,
}

/// A peak is reported only when its τ lies within this factor of the measured range
/// [1/(2πf_max), 1/(2πf_min)]: beyond it a few points of one part carry the whole peak, and its
/// τ and R are not determined by the data (the grid extends a decade further only so that arcs
/// at the ends of the band are not cut).
pub const PEAK_MARGIN: f64 = 3.0;

/// Fewest points the DRT accepts.
pub const MIN_POINTS: usize = 5;

/// The stacked, weighted problem in scaled units.
struct Problem {
    /// (2N) × n row-major design, n = 2 + M: R_∞, L·ω_max, Rₖ.
    a: Vec<f64>,
    rows: usize,
    n: usize,
    b: Vec<f64>,
    /// M − 2 + M regularisation rows (second difference, then ridge), over the n columns.
    d: Vec<f64>,
    d_rows: usize,
}

fn grid(freq: &[f64], ppd: usize) -> Vec<f64> {
    let fmin = freq.iter().copied().fold(f64::INFINITY, f64::min);
    let fmax = freq.iter().copied().fold(0.0f64, f64::max);
    let tp = 2.0 * std::f64::consts::PI;
    let lo = (1.0 / (tp * fmax)).log10() - 1.0;
    let hi = (1.0 / (tp * fmin)).log10() + 1.0;
    let m = (((hi - lo) * ppd as f64).ceil() as usize).max(2) + 1;
    (0..m)
        .map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / (m - 1) as f64))
        .collect()
}

fn build(s: &Spectrum, tau: &[f64], scale: f64) -> Problem {
    let nn = s.len();
    let m = tau.len();
    let n = 2 + m;
    let w = s.omega();
    let wmax = w.iter().copied().fold(0.0f64, f64::max);
    let rows = 2 * nn;
    let mut a = vec![0.0; rows * n];
    let mut b = vec![0.0; rows];
    for i in 0..nn {
        let az = s.z[i].norm() / scale;
        let (re, im) = (2 * i * n, (2 * i + 1) * n);
        a[re] = 1.0 / az;
        a[im + 1] = w[i] / wmax / az;
        for (k, t) in tau.iter().enumerate() {
            let x = w[i] * t;
            a[re + 2 + k] = 1.0 / (1.0 + x * x) / az;
            a[im + 2 + k] = -x / (1.0 + x * x) / az;
        }
        b[2 * i] = s.z[i].re / scale / az;
        b[2 * i + 1] = s.z[i].im / scale / az;
    }
    let nd = m.saturating_sub(2);
    let d_rows = nd + m;
    let mut d = vec![0.0; d_rows * n];
    for k in 0..nd {
        for (j, c) in [1.0, -2.0, 1.0].iter().enumerate() {
            d[k * n + 2 + k + j] = *c;
        }
    }
    let ridge = 1e-2; // sqrt(1e-4)
    for k in 0..m {
        d[(nd + k) * n + 2 + k] = ridge;
    }
    Problem {
        a,
        rows,
        n,
        b,
        d,
        d_rows,
    }
}

/// Stacks [A; √λ D] and [b; 0].
fn stacked(p: &Problem, b: &[f64], lambda: f64) -> (Vec<f64>, Vec<f64>, usize) {
    let sl = lambda.sqrt();
    let rows = p.rows + p.d_rows;
    let mut a = Vec::with_capacity(rows * p.n);
    a.extend_from_slice(&p.a);
    a.extend(p.d.iter().map(|v| v * sl));
    let mut y = b.to_vec();
    y.resize(rows, 0.0);
    (a, y, rows)
}

/// Lawson–Hanson non-negative least squares, min ‖A x − b‖ with x ≥ 0.
pub fn nnls(a: &[f64], m: usize, n: usize, b: &[f64]) -> Vec<f64> {
    let mut x = vec![0.0; n];
    let mut passive = vec![false; n];
    let grad = |x: &[f64]| -> Vec<f64> {
        let mut r = b.to_vec();
        for i in 0..m {
            let row = &a[i * n..(i + 1) * n];
            r[i] -= row.iter().zip(x).map(|(u, v)| u * v).sum::<f64>();
        }
        let mut g = vec![0.0; n];
        for i in 0..m {
            let row = &a[i * n..(i + 1) * n];
            for j in 0..n {
                g[j] += row[j] * r[i];
            }
        }
        g
    };
    let scale = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    let tol = 1e-12 * scale * a.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-300);
    let solve_passive = |passive: &[bool]| -> Vec<f64> {
        let cols: Vec<usize> = (0..n).filter(|&j| passive[j]).collect();
        let sub: Vec<f64> = (0..m)
            .flat_map(|i| cols.iter().map(move |&j| a[i * n + j]))
            .collect();
        let y = linalg::lstsq(&sub, m, cols.len(), b);
        let mut z = vec![0.0; n];
        for (k, &j) in cols.iter().enumerate() {
            z[j] = y[k];
        }
        z
    };
    for _ in 0..3 * n {
        let g = grad(&x);
        let pick = (0..n)
            .filter(|&j| !passive[j] && g[j] > tol)
            .max_by(|&p, &q| g[p].total_cmp(&g[q]));
        let Some(j) = pick else { break };
        passive[j] = true;
        let mut inner = 0;
        loop {
            let z = solve_passive(&passive);
            if (0..n).all(|k| !passive[k] || z[k] > 0.0) {
                x = z;
                break;
            }
            inner += 1;
            let mut alpha = f64::INFINITY;
            for k in 0..n {
                if passive[k] && z[k] <= 0.0 {
                    let d = x[k] - z[k];
                    if d > 0.0 {
                        alpha = alpha.min(x[k] / d);
                    } else {
                        alpha = 0.0;
                    }
                }
            }
            let alpha = if alpha.is_finite() { alpha } else { 0.0 };
            for k in 0..n {
                x[k] += alpha * (z[k] - x[k]);
                if passive[k] && x[k] <= 1e-15 * scale {
                    passive[k] = false;
                    x[k] = 0.0;
                }
            }
            if inner > 3 * n || !passive.iter().any(|p| *p) {
                break;
            }
        }
    }
    x
}

/// GCV score of the unconstrained Tikhonov solution at λ.
fn gcv(p: &Problem, lambda: f64) -> f64 {
    let n = p.n;
    let mut ata = vec![0.0; n * n];
    let mut atb = vec![0.0; n];
    for i in 0..p.rows {
        let row = &p.a[i * n..(i + 1) * n];
        for j in 0..n {
            atb[j] += row[j] * p.b[i];
            for k in 0..=j {
                ata[j * n + k] += row[j] * row[k];
            }
        }
    }
    let mut lhs = ata.clone();
    for i in 0..p.d_rows {
        let row = &p.d[i * n..(i + 1) * n];
        for j in 0..n {
            for k in 0..=j {
                lhs[j * n + k] += lambda * row[j] * row[k];
            }
        }
    }
    // a tiny ridge on R_inf and L keeps the system definite
    let diag_max = (0..n).map(|i| lhs[i * n + i]).fold(0.0f64, f64::max);
    for i in 0..n {
        lhs[i * n + i] += 1e-14 * diag_max;
    }
    for j in 0..n {
        for k in 0..j {
            lhs[k * n + j] = lhs[j * n + k];
            ata[k * n + j] = ata[j * n + k];
        }
    }
    let Some(inv) = linalg::spd_inverse(&lhs, n) else {
        return f64::INFINITY;
    };
    let x: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|k| inv[i * n + k] * atb[k]).sum())
        .collect();
    let mut rss = 0.0;
    for i in 0..p.rows {
        let f: f64 = (0..n).map(|j| p.a[i * n + j] * x[j]).sum();
        rss += (p.b[i] - f).powi(2);
    }
    // tr H = tr((AᵀA + λDᵀD)⁻¹ AᵀA)
    let mut tr = 0.0;
    for i in 0..n {
        for k in 0..n {
            tr += inv[i * n + k] * ata[k * n + i];
        }
    }
    let nr = p.rows as f64;
    nr * rss / (nr - tr).max(1e-12).powi(2)
}

/// Peaks (τ, R) of the Rₖ whose τ lies within `band` (s).
fn peaks_of(tau: &[f64], r: &[f64], band: (f64, f64)) -> Vec<(f64, f64)> {
    let m = r.len();
    let top = r.iter().copied().fold(0.0f64, f64::max);
    let total: f64 = r.iter().sum();
    if top <= 0.0 {
        return vec![];
    }
    let mut out = Vec::new();
    for k in 0..m {
        let left = if k == 0 { 0.0 } else { r[k - 1] };
        let right = if k + 1 == m { 0.0 } else { r[k + 1] };
        if !(r[k] > left && r[k] >= right && r[k] > 0.01 * top) {
            continue;
        }
        let mut lo = k;
        while lo > 0 && r[lo - 1] <= r[lo] && r[lo - 1] > 0.0 {
            lo -= 1;
        }
        let mut hi = k;
        while hi + 1 < m && r[hi + 1] <= r[hi] && r[hi + 1] > 0.0 {
            hi += 1;
        }
        let rs: f64 = r[lo..=hi].iter().sum();
        if rs < 0.005 * total {
            continue;
        }
        let lt: f64 = (lo..=hi).map(|i| r[i] * tau[i].ln()).sum::<f64>() / rs;
        let t = lt.exp();
        if t >= band.0 && t <= band.1 {
            out.push((t, rs));
        }
    }
    out
}

struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let pos = q * (v.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos - pos.floor());
    if i + 1 < v.len() {
        v[i] * (1.0 - f) + v[i + 1] * f
    } else {
        v[i]
    }
}

/// Computes the DRT of `s`. Errors (one line) for too few points, non-physical impedance or
/// a non-positive λ.
pub fn drt(s: &Spectrum, opts: &DrtOptions) -> Result<DrtResult, String> {
    s.check_physical()?;
    if s.len() < MIN_POINTS {
        return Err(format!(
            "{} points are too few for the DRT (at least {MIN_POINTS})",
            s.len()
        ));
    }
    if let Some(l) = opts.lambda {
        if !(l.is_finite() && l > 0.0) {
            return Err(format!("lambda {l}: must be positive"));
        }
    }
    let scale = s.z.iter().map(|z| z.norm()).fold(0.0f64, f64::max);
    let tau = grid(&s.freq, opts.points_per_decade.max(2));
    let p = build(s, &tau, scale);
    let (lambda, method, scores) = match opts.lambda {
        Some(l) => (l, "user", vec![]),
        None => {
            let scores: Vec<(f64, f64)> = (0..=44)
                .map(|k| {
                    let l = 10f64.powf(-10.0 + 0.25 * k as f64);
                    (l, gcv(&p, l))
                })
                .collect();
            let best = scores
                .iter()
                .copied()
                .filter(|(_, g)| g.is_finite())
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(1e-3, |(l, _)| l);
            (best, "gcv", scores)
        }
    };
    let solve = |b: &[f64]| -> Vec<f64> {
        let (a, y, rows) = stacked(&p, b, lambda);
        nnls(&a, rows, p.n, &y)
    };
    let x = solve(&p.b);
    let fitted: Vec<f64> = (0..p.rows)
        .map(|i| (0..p.n).map(|j| p.a[i * p.n + j] * x[j]).sum())
        .collect();
    let w = s.omega();
    let wmax = w.iter().copied().fold(0.0f64, f64::max);
    let r_ohm: Vec<f64> = x[2..].iter().map(|v| v * scale).collect();
    let r_inf_ohm = x[0] * scale;
    let l_h = x[1] * scale / wmax;
    let dln = (tau[1] / tau[0]).ln();
    let gamma_ohm: Vec<f64> = r_ohm.iter().map(|r| r / dln).collect();
    let z_fit: Vec<C64> = w
        .iter()
        .map(|&om| {
            let mut z = C64::new(r_inf_ohm, om * l_h);
            for (r, t) in r_ohm.iter().zip(&tau) {
                z += r / C64::new(1.0, om * t);
            }
            z
        })
        .collect();
    let rel_rmse =
        (s.z.iter()
            .zip(&z_fit)
            .map(|(z, m)| (z - m).norm_sqr() / z.norm_sqr())
            .sum::<f64>()
            / s.len() as f64)
            .sqrt();
    let tp = 2.0 * std::f64::consts::PI;
    let fmin = s.freq.iter().copied().fold(f64::INFINITY, f64::min);
    let fmax = s.freq.iter().copied().fold(0.0f64, f64::max);
    let band = (1.0 / (tp * fmax) / PEAK_MARGIN, PEAK_MARGIN / (tp * fmin));
    let found = peaks_of(&tau, &r_ohm, band);
    // bootstrap
    let resid: Vec<f64> = p.b.iter().zip(&fitted).map(|(b, f)| b - f).collect();
    let mut rng = SplitMix(opts.seed);
    let mut taus: Vec<Vec<f64>> = vec![vec![]; found.len()];
    let mut rs: Vec<Vec<f64>> = vec![vec![]; found.len()];
    for _ in 0..opts.bootstrap {
        let b: Vec<f64> = fitted
            .iter()
            .map(|f| f + resid[rng.below(resid.len())])
            .collect();
        let xb = solve(&b);
        let rb: Vec<f64> = xb[2..].iter().map(|v| v * scale).collect();
        let pb = peaks_of(&tau, &rb, band);
        for (i, (t0, _)) in found.iter().enumerate() {
            let near = pb
                .iter()
                .min_by(|a, b| (a.0 / t0).ln().abs().total_cmp(&(b.0 / t0).ln().abs()));
            if let Some((t, r)) = near {
                if (t / t0).ln().abs() <= std::f64::consts::LN_10 {
                    taus[i].push(*t);
                    rs[i].push(*r);
                }
            }
        }
    }
    let peaks = found
        .iter()
        .enumerate()
        .map(|(i, &(t, r))| DrtPeak {
            tau_s: t,
            resistance_ohm: r,
            tau_ci95_s: (quantile(&mut taus[i], 0.025), quantile(&mut taus[i], 0.975)),
            resistance_ci95_ohm: (quantile(&mut rs[i], 0.025), quantile(&mut rs[i], 0.975)),
            found_in: taus[i].len(),
        })
        .collect();
    Ok(DrtResult {
        polarisation_ohm: r_ohm.iter().sum(),
        tau_s: tau,
        gamma_ohm,
        r_ohm,
        r_inf_ohm,
        l_h,
        lambda,
        lambda_method: method,
        gcv: scores,
        freq: s.freq.clone(),
        z_fit,
        rel_rmse,
        peaks,
        bootstrap: opts.bootstrap,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nnls_keeps_unknowns_non_negative() {
        // min ‖x − (1, −2)‖ with x ≥ 0 → (1, 0)
        let x = nnls(&[1.0, 0.0, 0.0, 1.0], 2, 2, &[1.0, -2.0]);
        assert!((x[0] - 1.0).abs() < 1e-12 && x[1] == 0.0, "{x:?}");
    }

    #[test]
    fn grid_spans_a_decade_beyond_the_data() {
        let t = grid(&[1.0, 1e6], 10);
        let tp = 2.0 * std::f64::consts::PI;
        assert!((t[0] * tp * 1e6 - 0.1).abs() < 1e-9);
        assert!((t[t.len() - 1] * tp - 10.0).abs() < 1e-6);
    }
}
