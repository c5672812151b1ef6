//! Fitting one candidate's strength to the residual: the response of every observable to the
//! strength is sampled by simulator runs on a grid, interpolated piecewise-linearly, and the
//! strength minimising χ²(s) = Σ_j ((m_j − y_j(s))/σ_j)² is found by a dense scan. Its
//! uncertainty is the profile-likelihood interval χ² ≤ χ²_min + Δ (Δ = 1: 1σ; Δ = 3.84: 95 %),
//! valid for Gaussian errors with known σ (Wilks' theorem; e.g. James, *Statistical Methods in
//! Experimental Physics*, 2nd ed., §9.3).

use serde::{Deserialize, Serialize};

/// Response of the observables to a strength: (strength, predicted values) sorted by strength.
#[derive(Clone, Debug)]
pub struct Response {
    pub points: Vec<(f64, Vec<f64>)>,
}

impl Response {
    /// Builds a response from unsorted samples (duplicates of a strength are averaged).
    pub fn new(mut samples: Vec<(f64, Vec<f64>)>) -> Response {
        samples.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut points: Vec<(f64, Vec<f64>)> = Vec::new();
        let mut counts: Vec<usize> = Vec::new();
        for (s, y) in samples {
            match points.last_mut() {
                Some((ls, ly)) if (*ls - s).abs() <= 1e-12 * s.abs().max(1e-300) => {
                    let c = counts.last_mut().expect("counts follow points");
                    for (a, b) in ly.iter_mut().zip(&y) {
                        *a = (*a * *c as f64 + b) / (*c as f64 + 1.0);
                    }
                    *c += 1;
                }
                _ => {
                    points.push((s, y));
                    counts.push(1);
                }
            }
        }
        Response { points }
    }

    /// Interpolated prediction at strength `s` (clamped to the sampled range).
    pub fn at(&self, s: f64) -> Vec<f64> {
        let p = &self.points;
        if p.len() == 1 || s <= p[0].0 {
            return p[0].1.clone();
        }
        if s >= p[p.len() - 1].0 {
            return p[p.len() - 1].1.clone();
        }
        let i = p.partition_point(|q| q.0 <= s).clamp(1, p.len() - 1);
        let (s0, y0) = (&p[i - 1].0, &p[i - 1].1);
        let (s1, y1) = (&p[i].0, &p[i].1);
        let t = (s - s0) / (s1 - s0);
        y0.iter().zip(y1).map(|(a, b)| a + t * (b - a)).collect()
    }

    pub fn lo(&self) -> f64 {
        self.points[0].0
    }

    pub fn hi(&self) -> f64 {
        self.points[self.points.len() - 1].0
    }
}

/// χ² of predictions `y` against measured `m` with uncertainties `sigma`.
pub fn chi2(m: &[f64], sigma: &[f64], y: &[f64]) -> f64 {
    m.iter()
        .zip(sigma)
        .zip(y)
        .map(|((m, s), y)| ((m - y) / s).powi(2))
        .sum()
}

/// A fitted strength.
#[derive(Clone, Debug, PartialEq)]
pub struct StrengthFit {
    pub strength: f64,
    pub chi2: f64,
    /// 1σ profile interval.
    pub ci68: (f64, f64),
    /// 95 % profile interval.
    pub ci95: (f64, f64),
    /// The minimum lies on the lower / upper end of the sampled range with χ² still falling
    /// outward: the data ask for a strength beyond it.
    pub pinned_low: bool,
    pub pinned_high: bool,
}

impl StrengthFit {
    /// Half-width of the 1σ interval.
    pub fn sigma(&self) -> f64 {
        0.5 * (self.ci68.1 - self.ci68.0)
    }
}

/// Fits the strength of a response to measured values.
pub fn fit_strength(resp: &Response, m: &[f64], sigma: &[f64]) -> StrengthFit {
    fit_profile(resp.lo(), resp.hi(), &|s| chi2(m, sigma, &resp.at(s)))
}

/// Minimises a χ²-like profile `f` over the strengths lo..hi: a dense scan (4001 points), a
/// golden-section search in the cells around the best point, and the intervals
/// f ≤ f_min + 1 and f ≤ f_min + 3.84.
pub fn fit_profile(lo: f64, hi: f64, f: &dyn Fn(f64) -> f64) -> StrengthFit {
    let n = 4000;
    let grid: Vec<f64> = (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect();
    let c: Vec<f64> = grid.iter().map(|&s| f(s)).collect();
    let mut best = 0;
    for i in 1..c.len() {
        if c[i] < c[best] {
            best = i;
        }
    }
    // golden-section refinement inside the neighbouring cells
    let (mut a, mut b) = (grid[best.saturating_sub(1)], grid[(best + 1).min(n)]);
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - gr * (b - a), a + gr * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..60 {
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - gr * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + gr * (b - a);
            f2 = f(x2);
        }
    }
    let (mut s_hat, mut c_min) = if f1 < f2 { (x1, f1) } else { (x2, f2) };
    if c[best] < c_min {
        s_hat = grid[best];
        c_min = c[best];
    }
    let interval = |delta: f64| {
        let level = c_min + delta;
        let i0 = grid.partition_point(|&s| s < s_hat).min(n);
        // walk down
        let mut left = lo;
        let mut i = i0;
        while i > 0 {
            if c[i - 1] > level {
                let (sa, sb, ca, cb) = (grid[i - 1], grid[i], c[i - 1], c[i].min(level));
                left = if (ca - cb).abs() > 0.0 {
                    sb + (level - cb) * (sa - sb) / (ca - cb)
                } else {
                    sa
                };
                break;
            }
            i -= 1;
        }
        let mut right = hi;
        let mut i = i0;
        while i < n {
            if c[i + 1] > level {
                let (sa, sb, ca, cb) = (grid[i], grid[i + 1], c[i].min(level), c[i + 1]);
                right = if (cb - ca).abs() > 0.0 {
                    sa + (level - ca) * (sb - sa) / (cb - ca)
                } else {
                    sb
                };
                break;
            }
            i += 1;
        }
        (left.min(s_hat), right.max(s_hat))
    };
    let step = (hi - lo) / n as f64;
    StrengthFit {
        strength: s_hat,
        chi2: c_min,
        ci68: interval(1.0),
        ci95: interval(3.84),
        pinned_low: s_hat <= lo + 0.5 * step && c[0] <= c[1],
        pinned_high: s_hat >= hi - 0.5 * step && c[n] <= c[n - 1],
    }
}

/// The information criterion that ranks the declared model (k = 0) against one added effect
/// (k = 1) for a Gaussian likelihood with known σ over n observables.
///
/// - **AICc** = χ² + 2k + 2k(k + 1)/(n − k − 1) (Hurvich & Tsai 1989,
///   doi:10.1093/biomet/76.2.297) where it is defined for every model compared, n ≥ k_max + 2
///   (three observables for one added effect);
/// - **BIC** = χ² + k ln n (Schwarz 1978, doi:10.1214/aos/1176344136) below that (one or two
///   observables), where the AICc's correction divides by zero or turns negative. Its
///   differences read on the scale of 2 ln(Bayes factor) (Kass & Raftery 1995,
///   doi:10.1080/01621459.1995.10476572: 2–6 positive, 6–10 strong evidence).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Criterion {
    #[serde(rename = "AICc")]
    Aicc,
    #[serde(rename = "BIC")]
    Bic,
}

impl Criterion {
    /// AICc where it is defined for every model with up to `k_max` parameters over `n`
    /// observables, BIC otherwise.
    pub fn for_sample(n: usize, k_max: usize) -> Criterion {
        if n >= k_max + 2 {
            Criterion::Aicc
        } else {
            Criterion::Bic
        }
    }

    /// The criterion of a model with `k` added parameters and χ² `chi2` over `n` observables.
    pub fn value(self, chi2: f64, k: usize, n: usize) -> f64 {
        let (kf, nf) = (k as f64, n as f64);
        match self {
            Criterion::Aicc => {
                debug_assert!(n > k + 1, "AICc undefined at n = {n}, k = {k}");
                chi2 + 2.0 * kf + 2.0 * kf * (kf + 1.0) / (nf - kf - 1.0)
            }
            Criterion::Bic => chi2 + kf * nf.max(1.0).ln(),
        }
    }

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Aicc => "AICc",
            Criterion::Bic => "BIC",
        }
    }

    /// Why this criterion, for the report.
    pub fn why(self, n: usize) -> String {
        match self {
            Criterion::Aicc => format!("AICc ({n} observables: defined for one added effect)"),
            Criterion::Bic => format!(
                "BIC: with {n} observable(s) the AICc of one added effect is undefined (n - k - 1 = {})",
                n as i64 - 2
            ),
        }
    }
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, n = 9).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Probability that a χ² variable with `dof` degrees of freedom exceeds `chi2`: the
/// regularised upper incomplete gamma Q(dof/2, chi2/2) (series below a + 1, continued
/// fraction above; Press et al., *Numerical Recipes*, 3rd ed., §6.2).
pub fn chi2_survival(chi2: f64, dof: usize) -> f64 {
    if dof == 0 {
        return if chi2 > 0.0 { 0.0 } else { 1.0 };
    }
    let a = 0.5 * dof as f64;
    let x = 0.5 * chi2.max(0.0);
    if x == 0.0 {
        return 1.0;
    }
    let lg = ln_gamma(a);
    if x < a + 1.0 {
        let (mut sum, mut del, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..500 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        (1.0 - sum * (-x + a * x.ln() - lg).exp()).clamp(0.0, 1.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..500 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        ((-x + a * x.ln() - lg).exp() * h).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_response_gives_the_closed_form_fit_and_interval() {
        // y1 = 2 s, y2 = -s; m = (2, -1) at s = 1; sigma = (0.5, 0.25)
        let samples: Vec<(f64, Vec<f64>)> = (0..=10)
            .map(|i| {
                let s = i as f64 * 0.3;
                (s, vec![2.0 * s, -s])
            })
            .collect();
        let r = Response::new(samples);
        let m = [2.2, -0.9];
        let sg = [0.5, 0.25];
        let f = fit_strength(&r, &m, &sg);
        // weighted least squares: s = Σ a m/σ² / Σ a²/σ², var = 1/Σ a²/σ²
        let w: f64 = 4.0 / 0.25 + 1.0 / 0.0625;
        let s = (2.0 * 2.2 / 0.25 + 0.9 / 0.0625) / w;
        assert!((f.strength - s).abs() < 1e-6, "{} {s}", f.strength);
        assert!(
            (f.sigma() - 1.0 / w.sqrt()).abs() < 1e-4,
            "{} {}",
            f.sigma(),
            1.0 / w.sqrt()
        );
        let half95 = 0.5 * (f.ci95.1 - f.ci95.0);
        assert!((half95 - 1.96 / w.sqrt()).abs() < 1e-3);
        assert!(!f.pinned_high && !f.pinned_low);
    }

    #[test]
    fn a_minimum_beyond_the_range_is_pinned() {
        let r = Response::new((0..5).map(|i| (i as f64, vec![i as f64])).collect());
        let f = fit_strength(&r, &[10.0], &[1.0]);
        assert!(f.pinned_high && (f.strength - 4.0).abs() < 1e-9);
    }

    #[test]
    fn chi2_survival_matches_tables() {
        // P(χ²₁ > 3.841) = 0.05, P(χ²₂ > x) = exp(-x/2), P(χ²₅ > 11.07) = 0.05, P(χ²₁₀ > 23.21) = 0.01
        assert!((chi2_survival(3.841_459, 1) - 0.05).abs() < 1e-6);
        assert!((chi2_survival(4.0, 2) - (-2.0f64).exp()).abs() < 1e-12);
        assert!((chi2_survival(11.070_5, 5) - 0.05).abs() < 1e-5);
        assert!((chi2_survival(23.209_3, 10) - 0.01).abs() < 1e-5);
        assert_eq!(chi2_survival(0.0, 3), 1.0);
    }

    #[test]
    fn the_criterion_is_aicc_where_defined_and_bic_below() {
        assert_eq!(Criterion::for_sample(5, 1), Criterion::Aicc);
        assert_eq!(Criterion::for_sample(3, 1), Criterion::Aicc);
        assert_eq!(Criterion::for_sample(2, 1), Criterion::Bic);
        assert_eq!(Criterion::for_sample(1, 1), Criterion::Bic);
        let a = Criterion::Aicc;
        assert_eq!(a.value(3.0, 0, 5), 3.0);
        assert!((a.value(3.0, 1, 5) - (3.0 + 2.0 + 4.0 / 3.0)).abs() < 1e-12);
        // n = 3, k = 1: the correction 2·1·2/(3 − 2) = 4
        assert!((a.value(3.0, 1, 3) - 9.0).abs() < 1e-12);
        let b = Criterion::Bic;
        assert_eq!(b.value(3.0, 0, 2), 3.0);
        assert!((b.value(3.0, 1, 2) - (3.0 + 2f64.ln())).abs() < 1e-12);
        assert!(b.why(2).contains("undefined"));
    }
}
