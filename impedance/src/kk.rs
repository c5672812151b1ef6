//! Lin-KK validation (Schönleber, Klotz & Ivers-Tiffée, Electrochim. Acta 131, 20 (2014),
//! doi:10.1016/j.electacta.2014.01.034), in the variant impedance.py uses by default.
//!
//! Model: Ẑ = R₀ + Σₖ Rₖ/(1 + jωτₖ) (+ jωL) (+ 1/(jωC)), M elements with fixed
//! τ₁ = 1/(2πf_max) … τ_M = 1/(2πf_min), log-spaced. R₀ and Rₖ are fitted by linear least
//! squares to Z'/|Z| (columns divided by |Z|); L and 1/C then to the remaining Z''/|Z|.
//! M grows from 1 until μ = 1 − Σ_{Rₖ<0}|Rₖ| / Σ_{Rₖ≥0}|Rₖ| ≤ c (default c = 0.85), at most
//! 50. Residuals are (Z − Ẑ)/|Z| per point, real and imaginary apart.
//!
//! Representation: the series capacitance C (for spectra without a low-frequency intercept, e.g.
//! a blocking electrode or a 45° diffusion tail) and the series inductance L (for an inductive
//! high-frequency end) are chosen by the data unless the caller fixes them. Every combination is
//! tested with its own element number, and the pseudo-BIC of the verdict fit,
//! 2N·ln(χ²/2N) + k·ln(2N) with χ² the sum of squared relative residuals and k the number of
//! linear unknowns, decides: the simplest representation wins unless another one is lower by
//! more than [`REPRESENTATION_THRESHOLD`] (strong evidence). This is our variant of the automatic
//! representation choice of Yrjänä & Bobacka, Electrochim. Acta 504, 144951 (2024),
//! doi:10.1016/j.electacta.2024.144951, where the number of RC elements, the time-constant range
//! and the representation are decided together. Drift is not an element of either kind: a
//! drifting spectrum stays invalid whichever representation is taken.
//!
//! Verdict: the spectrum is called KK-valid when the RMS of all residuals is at most
//! `rms_tol` (default 1 %) and none exceeds `max_tol` (default 5 %). A linear,
//! causal, stationary measurement with 0.5 % noise passes; drift of the sample during the
//! sweep does not.

use crate::linalg;
use crate::spectrum::Spectrum;
use crate::C64;

/// Options of the test.
#[derive(Debug, Clone, Copy)]
pub struct KkOptions {
    /// μ cut-off.
    pub c: f64,
    /// Largest number of RC elements.
    pub max_m: usize,
    /// Add a series capacitance (for spectra without a low-frequency intercept); `None`
    /// lets the data decide (see the module doc).
    pub add_cap: Option<bool>,
    /// Add a series inductance (for an inductive high-frequency end); `None` lets the data
    /// decide.
    pub add_ind: Option<bool>,
    /// RMS level above which structured residuals make the data invalid.
    pub structure_floor: f64,
    /// RMS residual allowed for a valid verdict.
    pub rms_tol: f64,
    /// Largest single residual allowed for a valid verdict.
    pub max_tol: f64,
    /// Which parts of the data determine R₀ and Rₖ.
    pub fit_type: KkFit,
}

/// What the linear fit of the Lin-KK test uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KkFit {
    /// Z'/|Z| for R₀ and Rₖ, then Z''/|Z| for L (impedance.py's default).
    Real,
    /// Z'/|Z| and Z''/|Z| together for all unknowns (Schönleber 2014, eq 14).
    Complex,
}

impl Default for KkOptions {
    fn default() -> Self {
        KkOptions {
            c: 0.85,
            max_m: 50,
            add_cap: None,
            add_ind: None,
            rms_tol: 0.01,
            max_tol: 0.05,
            structure_floor: 0.005,
            fit_type: KkFit::Real,
        }
    }
}

/// Smallest decrease of the pseudo-BIC for which an extra series element is taken.
pub const REPRESENTATION_THRESHOLD: f64 = 10.0;

/// Fewest points the test accepts: with fewer, R₀, one RC element, L and C interpolate the
/// data and the residuals carry no evidence.
pub const MIN_POINTS: usize = 5;

/// One representation tried by the automatic choice.
#[derive(Debug, Clone, PartialEq)]
pub struct KkRepresentation {
    /// With a series capacitance.
    pub series_capacitance: bool,
    /// With a series inductance.
    pub series_inductance: bool,
    /// RMS of the relative residuals of its verdict fit.
    pub rms_residual: f64,
    /// Largest relative residual of its verdict fit.
    pub max_abs_residual: f64,
    /// Its pseudo-BIC.
    pub bic: f64,
}

impl KkRepresentation {
    /// The representation in words, e.g. `R0 + RC elements + series L`.
    pub fn name(&self) -> String {
        let mut v = vec!["R0 + RC elements"];
        if self.series_inductance {
            v.push("series L");
        }
        if self.series_capacitance {
            v.push("series C");
        }
        v.join(" + ")
    }
}

/// The outcome of a Lin-KK test.
#[derive(Debug, Clone)]
pub struct KkResult {
    /// Number of RC elements chosen.
    pub m: usize,
    /// μ at that M.
    pub mu: f64,
    /// Number of RC elements of the verdict fit, max(M, N/3).
    pub m_verdict: usize,
    /// Lag-1 autocorrelation z-score of the residuals.
    pub structure_z: f64,
    /// Cut-off used.
    pub c: f64,
    /// Series resistance R₀ (Ω).
    pub r0: f64,
    /// Rₖ (Ω).
    pub rk: Vec<f64>,
    /// τₖ (s).
    pub tau: Vec<f64>,
    /// Series inductance (H).
    pub l: f64,
    /// Series capacitance (F), when asked.
    pub cap: Option<f64>,
    /// Frequencies (Hz).
    pub freq: Vec<f64>,
    /// The KK model at each frequency.
    pub z_fit: Vec<C64>,
    /// (Z'−Ẑ')/|Z|.
    pub res_re: Vec<f64>,
    /// (Z''−Ẑ'')/|Z|.
    pub res_im: Vec<f64>,
    /// max |residual| over both parts.
    pub max_abs_residual: f64,
    /// RMS over both parts.
    pub rms_residual: f64,
    /// The verdict.
    pub valid: bool,
    /// The rule behind the verdict, in words.
    pub criterion: String,
    /// Whether the model has a series capacitance.
    pub series_capacitance: bool,
    /// Whether the model has a series inductance.
    pub series_inductance: bool,
    /// Why this representation: chosen by the caller or by the data (with the figures).
    pub representation_reason: String,
    /// Every representation tried (one when the caller fixed both).
    pub representations: Vec<KkRepresentation>,
}

/// Time constants of the test for M elements (impedance.py's distribution).
pub fn time_constants(freq: &[f64], m: usize) -> Vec<f64> {
    let fmin = freq.iter().copied().fold(f64::INFINITY, f64::min);
    let fmax = freq.iter().copied().fold(0.0f64, f64::max);
    let tmin = 1.0 / (2.0 * std::f64::consts::PI * fmax);
    let tmax = 1.0 / (2.0 * std::f64::consts::PI * fmin);
    let mut ts = vec![0.0; m];
    if m == 0 {
        return ts;
    }
    ts[0] = tmin;
    ts[m - 1] = tmax;
    for k in 2..m {
        ts[k - 1] =
            10f64.powf(tmin.log10() + (k - 1) as f64 / (m - 1) as f64 * (tmax / tmin).log10());
    }
    ts
}

struct Solution {
    r0: f64,
    rk: Vec<f64>,
    l: f64,
    inv_c: f64,
    mu: f64,
}

fn solve(s: &Spectrum, ts: &[f64], add_cap: bool, add_ind: bool, fit_type: KkFit) -> Solution {
    if fit_type == KkFit::Complex {
        return solve_complex(s, ts, add_cap, add_ind);
    }
    let n = s.len();
    let m = ts.len();
    let w = s.omega();
    let absz: Vec<f64> = s.z.iter().map(|z| z.norm()).collect();
    let cols = m + 1;
    let mut a = vec![0.0; n * cols];
    let mut b = vec![0.0; n];
    for i in 0..n {
        a[i * cols] = 1.0 / absz[i];
        for (k, t) in ts.iter().enumerate() {
            let x = w[i] * t;
            a[i * cols + k + 1] = 1.0 / (1.0 + x * x) / absz[i];
        }
        b[i] = s.z[i].re / absz[i];
    }
    let x = linalg::lstsq(&a, n, cols, &b);
    // imaginary part of the RC sum, then 1/C and L from the remainder
    let ncol = usize::from(add_cap) + usize::from(add_ind);
    let mut ai = vec![0.0; n * ncol];
    let mut bi = vec![0.0; n];
    for i in 0..n {
        let mut im = 0.0;
        for (k, t) in ts.iter().enumerate() {
            let xk = w[i] * t;
            im += -x[k + 1] * xk / (1.0 + xk * xk);
        }
        bi[i] = (s.z[i].im - im) / absz[i];
        if add_cap {
            ai[i * ncol] = -1.0 / (w[i] * absz[i]);
        }
        if add_ind {
            ai[i * ncol + ncol - 1] = w[i] / absz[i];
        }
    }
    let c = if ncol > 0 {
        linalg::lstsq(&ai, n, ncol, &bi)
    } else {
        vec![]
    };
    let inv_c = if add_cap { c[0] } else { 0.0 };
    let l = if add_ind { c[ncol - 1] } else { 0.0 };
    let rk = x[1..].to_vec();
    Solution {
        r0: x[0],
        mu: mu_of(&rk),
        rk,
        l,
        inv_c,
    }
}

fn mu_of(rk: &[f64]) -> f64 {
    let neg: f64 = rk.iter().filter(|r| **r < 0.0).map(|r| r.abs()).sum();
    let pos: f64 = rk.iter().filter(|r| **r >= 0.0).map(|r| r.abs()).sum();
    1.0 - neg / pos
}

fn solve_complex(s: &Spectrum, ts: &[f64], add_cap: bool, add_ind: bool) -> Solution {
    let n = s.len();
    let m = ts.len();
    let w = s.omega();
    let ci = m + 1 + usize::from(add_ind);
    let cols = ci + usize::from(add_cap);
    let mut a = vec![0.0; 2 * n * cols];
    let mut b = vec![0.0; 2 * n];
    for i in 0..n {
        let az = s.z[i].norm();
        let (re, im) = (2 * i * cols, (2 * i + 1) * cols);
        a[re] = 1.0 / az;
        for (k, t) in ts.iter().enumerate() {
            let x = w[i] * t;
            a[re + k + 1] = 1.0 / (1.0 + x * x) / az;
            a[im + k + 1] = -x / (1.0 + x * x) / az;
        }
        if add_ind {
            a[im + m + 1] = w[i] / az;
        }
        if add_cap {
            a[im + ci] = -1.0 / (w[i] * az);
        }
        b[2 * i] = s.z[i].re / az;
        b[2 * i + 1] = s.z[i].im / az;
    }
    let x = linalg::lstsq(&a, 2 * n, cols, &b);
    let rk = x[1..m + 1].to_vec();
    Solution {
        r0: x[0],
        mu: mu_of(&rk),
        rk,
        l: if add_ind { x[m + 1] } else { 0.0 },
        inv_c: if add_cap { x[ci] } else { 0.0 },
    }
}

fn model(ts: &[f64], sol: &Solution, omega: f64) -> C64 {
    let mut z = C64::new(sol.r0, omega * sol.l);
    for (r, t) in sol.rk.iter().zip(ts) {
        z += r / C64::new(1.0, omega * t);
    }
    if sol.inv_c != 0.0 {
        z += C64::new(0.0, -sol.inv_c / omega);
    }
    z
}

/// Runs the test, with the representation chosen by the data where `opts` leaves it open.
pub fn lin_kk(s: &Spectrum, opts: &KkOptions) -> KkResult {
    let caps: &[bool] = match opts.add_cap {
        Some(true) => &[true],
        Some(false) => &[false],
        None => &[false, true],
    };
    let inds: &[bool] = match opts.add_ind {
        Some(true) => &[true],
        Some(false) => &[false],
        None => &[false, true],
    };
    // simplest first: fewer extra elements, then L before C
    let mut tried: Vec<KkResult> = Vec::new();
    for extras in 0..=2 {
        for &ind in inds {
            for &cap in caps {
                if usize::from(cap) + usize::from(ind) == extras {
                    tried.push(lin_kk_with(s, opts, cap, ind));
                }
            }
        }
    }
    let reps: Vec<KkRepresentation> = tried
        .iter()
        .map(|r| KkRepresentation {
            series_capacitance: r.series_capacitance,
            series_inductance: r.series_inductance,
            rms_residual: r.rms_residual,
            max_abs_residual: r.max_abs_residual,
            bic: pseudo_bic(r),
        })
        .collect();
    let best = reps.iter().map(|r| r.bic).fold(f64::INFINITY, f64::min);
    // the simplest one within the threshold of the best
    let pick = reps
        .iter()
        .position(|r| r.bic <= best + REPRESENTATION_THRESHOLD)
        .unwrap_or(0);
    let mut out = tried.swap_remove(pick);
    let chosen = &reps[pick];
    out.representation_reason = if reps.len() == 1 {
        format!("{}: as asked", chosen.name())
    } else {
        let others: Vec<String> = reps
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != pick)
            .map(|(_, r)| format!("{} {:.1}", r.name(), r.bic))
            .collect();
        format!(
            "{}: chosen by the data, pseudo-BIC {:.1} (others: {}); an extra series element is \
             taken only when it lowers the pseudo-BIC by more than {}",
            chosen.name(),
            chosen.bic,
            others.join(", "),
            REPRESENTATION_THRESHOLD
        )
    };
    out.representations = reps;
    out
}

/// 2N·ln(χ²/2N) + k·ln(2N) of a verdict fit (χ² of the relative residuals).
fn pseudo_bic(r: &KkResult) -> f64 {
    let n = (2 * r.freq.len()) as f64;
    let chi2: f64 = r
        .res_re
        .iter()
        .chain(&r.res_im)
        .map(|x| x * x)
        .sum::<f64>()
        .max(1e-300);
    let k = r.m_verdict + 1 + usize::from(r.series_capacitance) + usize::from(r.series_inductance);
    n * (chi2 / n).ln() + k as f64 * n.ln()
}

/// The test with a fixed representation.
fn lin_kk_with(s: &Spectrum, opts: &KkOptions, add_cap: bool, add_ind: bool) -> KkResult {
    let fmin = s.freq.iter().copied().fold(f64::INFINITY, f64::min);
    let fmax = s.freq.iter().copied().fold(0.0f64, f64::max);
    let decades = (fmax / fmin).log10().ceil().max(1.0) as usize;
    let max_m = opts.max_m.max(1);
    let mut m = decades.min(max_m) - 1;
    let mut mu = 1.0;
    while mu > opts.c && m < max_m {
        m += 1;
        mu = solve(
            s,
            &time_constants(&s.freq, m),
            add_cap,
            add_ind,
            opts.fit_type,
        )
        .mu;
    }
    // the verdict fit: complex, with enough elements not to underfit
    let m_verdict = m.max(s.len() / 3).max(1);
    let ts = time_constants(&s.freq, m_verdict);
    let sol = solve(s, &ts, add_cap, add_ind, KkFit::Complex);
    let w = s.omega();
    let z_fit: Vec<C64> = w.iter().map(|&om| model(&ts, &sol, om)).collect();
    let mut res_re = Vec::with_capacity(s.len());
    let mut res_im = Vec::with_capacity(s.len());
    for (z, zf) in s.z.iter().zip(&z_fit) {
        let d = (z - zf) / z.norm();
        res_re.push(d.re);
        res_im.push(d.im);
    }
    let all = res_re.iter().chain(&res_im);
    let max_abs_residual = all.clone().fold(0.0f64, |a, r| a.max(r.abs()));
    let rms_residual = (all.map(|r| r * r).sum::<f64>() / (2 * s.len()) as f64).sqrt();
    let structure = lag1_z(&s.freq, &res_re, &res_im);
    let structured = rms_residual > opts.structure_floor && structure > 3.0;
    let enough = s.len() >= MIN_POINTS;
    let valid =
        enough && rms_residual <= opts.rms_tol && max_abs_residual <= opts.max_tol && !structured;
    let criterion = if !enough {
        format!(
            "{} points are too few for the test (at least {MIN_POINTS}): no verdict",
            s.len()
        )
    } else {
        format!(
        "valid when RMS residual <= {:.2} %, max |residual| <= {:.1} % and no structured residual above {:.2} % \
         (lag-1 autocorrelation z <= 3): RMS {:.3} %, max {:.3} %, z = {:.2}",
        100.0 * opts.rms_tol,
        100.0 * opts.max_tol,
        100.0 * opts.structure_floor,
        100.0 * rms_residual,
        100.0 * max_abs_residual,
        structure
    )
    };
    KkResult {
        m,
        mu,
        m_verdict,
        c: opts.c,
        r0: sol.r0,
        rk: sol.rk.clone(),
        tau: ts,
        l: sol.l,
        cap: if add_cap && sol.inv_c != 0.0 {
            Some(1.0 / sol.inv_c)
        } else {
            None
        },
        freq: s.freq.clone(),
        z_fit,
        res_re,
        res_im,
        max_abs_residual,
        rms_residual,
        structure_z: structure,
        valid,
        criterion,
        series_capacitance: add_cap,
        series_inductance: add_ind,
        representation_reason: String::new(),
        representations: Vec::new(),
    }
}

/// Lag-1 autocorrelation of the residuals ordered by frequency (real and imaginary parts
/// pooled), as a z-score ρ₁·√n; white noise gives |z| ≲ 2, drift gives large positive z.
pub fn lag1_z(freq: &[f64], re: &[f64], im: &[f64]) -> f64 {
    let mut idx: Vec<usize> = (0..freq.len()).collect();
    idx.sort_by(|&a, &b| freq[a].total_cmp(&freq[b]));
    let mut num = 0.0;
    let mut den = 0.0;
    let mut n = 0usize;
    for part in [re, im] {
        let mean = part.iter().sum::<f64>() / part.len() as f64;
        for w in idx.windows(2) {
            num += (part[w[0]] - mean) * (part[w[1]] - mean);
        }
        den += part.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
        n += part.len();
    }
    if den <= 0.0 {
        return 0.0;
    }
    num / den * (n as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::circuit::Circuit;

    #[test]
    fn time_constants_span_the_band() {
        let ts = time_constants(&[1.0, 10.0, 100.0], 3);
        let tp = 2.0 * std::f64::consts::PI;
        assert!((ts[0] - 1.0 / (tp * 100.0)).abs() < 1e-15);
        assert!((ts[1] - 1.0 / (tp * 10.0)).abs() < 1e-12);
        assert!((ts[2] - 1.0 / tp).abs() < 1e-12);
    }

    #[test]
    fn exact_rc_data_are_valid() {
        let c = Circuit::parse("R0-p(R1,C1)").unwrap();
        let f = crate::synth::log_frequencies(1.0, 1e6, 10);
        let s = Spectrum::new(f.clone(), c.spectrum(&f, &[100.0, 1e4, 1e-8]), "x").unwrap();
        let r = lin_kk(&s, &KkOptions::default());
        assert!(
            r.valid && r.max_abs_residual < 2e-3,
            "M={} mu={} {}",
            r.m,
            r.mu,
            r.criterion
        );
    }
}
