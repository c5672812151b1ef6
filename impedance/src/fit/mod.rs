//! Weighted complex nonlinear least squares (CNLS) for equivalent circuits.
//!
//! Minimises χ² = Σₖ wₖ'²(Ẑ'ₖ − Z'ₖ)² + wₖ''²(Ẑ''ₖ − Z''ₖ)² over the stacked real and imaginary
//! residuals (Macdonald & Garber, J. Electrochem. Soc. 124, 1022 (1977); Boukamp, Solid State
//! Ionics 20, 31 (1986)). Weights ([`Weight`]): modulus wₖ = 1/|Zₖ| (default), proportional
//! w' = 1/|Z'ₖ|, w'' = 1/|Z''ₖ|, unit w = 1, Boukamp wₖ = 1/|Ẑₖ| (the model's modulus, with
//! its derivative in the Jacobian).
//!
//! The solver is our Levenberg–Marquardt ([`lm`]) with the analytic Jacobian from the
//! elements' ∂Z/∂p. Positive parameters are fitted as u = ln p; exponents 0 < n ≤ 1 as
//! n = 1/(1+e^(−u)). Parameters can be fixed. Without a user guess, the data-driven
//! guesses of [`guess`] seed a deterministic multi-start and the lowest χ² wins; the
//! multi-start of a circuit with at most one arc stops early at a converged start whose
//! residuals pass the runs test (|z| < 2 on both parts), i.e. already look like noise.
//!
//! Statistics at the optimum, in natural parameters with J = ∂r/∂p: covariance
//! Σ = s²(JᵀJ)⁻¹ with s² = χ²/ν, ν = 2N − m (as `curve_fit` without absolute σ), standard
//! errors √Σᵢᵢ, 95 % intervals p ± t₀.₉₇₅,ν·σ, correlation Σᵢⱼ/√(ΣᵢᵢΣⱼⱼ). Reduced
//! χ² = χ²/ν; relative RMS error √(mean |Z−Ẑ|²/|Z|²); information criteria with n = 2N
//! residuals and k = m free parameters: AIC = n ln(χ²/n) + 2k, BIC = n ln(χ²/n) + k ln n.

pub(crate) mod guess;
pub mod lm;

use std::fmt;

use crate::circuit::{Circuit, ParamKind};
use crate::linalg;
use crate::spectrum::Spectrum;
use crate::C64;

/// Weighting of the residuals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Weight {
    /// 1/|Z| on both parts (default).
    #[default]
    Modulus,
    /// 1/|Z'| on the real part, 1/|Z''| on the imaginary part.
    Proportional,
    /// No weighting (impedance.py's default).
    Unit,
    /// 1/|Ẑ| of the model (Boukamp 1986).
    Boukamp,
}

impl Weight {
    /// Parses `modulus|proportional|unit|boukamp`.
    pub fn parse(s: &str) -> Option<Weight> {
        match s.to_ascii_lowercase().as_str() {
            "modulus" => Some(Weight::Modulus),
            "proportional" => Some(Weight::Proportional),
            "unit" => Some(Weight::Unit),
            "boukamp" => Some(Weight::Boukamp),
            _ => None,
        }
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Weight::Modulus => "modulus",
            Weight::Proportional => "proportional",
            Weight::Unit => "unit",
            Weight::Boukamp => "boukamp",
        }
    }
}

/// Options of a fit.
#[derive(Debug, Clone)]
pub struct FitOptions {
    /// Residual weighting.
    pub weight: Weight,
    /// User guesses by parameter name. A guess for every free parameter means a single
    /// start from it (as impedance.py); otherwise the guesses replace the automatic ones in
    /// every start of the multi-start.
    pub initial: Vec<(String, f64)>,
    /// Parameters held at a value.
    pub fixed: Vec<(String, f64)>,
    /// A warm start (natural values, NaN = use the automatic guess), tried first.
    pub warm: Option<Vec<f64>>,
    /// Whether to run the multi-start (true by default).
    pub multistart: bool,
    /// Solver limits.
    pub lm: lm::LmOptions,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            weight: Weight::Modulus,
            initial: Vec::new(),
            fixed: Vec::new(),
            warm: None,
            multistart: true,
            lm: lm::LmOptions::default(),
        }
    }
}

/// Why a fit could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// A --initial/--fix name that is not a parameter of the circuit.
    #[error("parameter '{name}' is not in circuit {circuit} (its parameters: {known})")]
    UnknownParameter {
        name: String,
        circuit: String,
        known: String,
    },
    /// A value outside the parameter's range.
    #[error("parameter '{name}' = {value} is out of range ({rule})")]
    BadValue {
        name: String,
        value: f64,
        rule: &'static str,
    },
    /// Impedances that cannot be fitted (zero, or a scale that overflows).
    #[error("{0}")]
    NonPhysical(String),
    /// Fewer points than free parameters.
    #[error("{points} points are fewer than the {free} free parameters of {circuit}")]
    TooFewPoints {
        points: usize,
        free: usize,
        circuit: String,
    },
}

/// The result of a fit.
#[derive(Debug, Clone)]
pub struct FitResult {
    /// The fitted circuit.
    pub circuit: Circuit,
    /// Weighting used.
    pub weight: Weight,
    /// Frequencies (Hz) of the fitted points.
    pub freq: Vec<f64>,
    /// Data.
    pub z: Vec<C64>,
    /// Model at the optimum.
    pub z_fit: Vec<C64>,
    /// Parameter values (natural units, in the circuit's order).
    pub values: Vec<f64>,
    /// Whether each parameter was held fixed.
    pub fixed: Vec<bool>,
    /// Standard errors (0 for fixed, +∞ when not identifiable).
    pub stderr: Vec<f64>,
    /// Covariance, row-major n×n (zero rows/columns for fixed parameters).
    pub covariance: Vec<f64>,
    /// Correlation, row-major n×n.
    pub correlation: Vec<f64>,
    /// Weighted χ².
    pub chi2: f64,
    /// χ²/ν.
    pub chi2_reduced: f64,
    /// Degrees of freedom ν = 2N − m.
    pub dof: usize,
    /// √(mean |Z−Ẑ|²/|Z|²).
    pub rel_rmse: f64,
    /// Akaike information criterion.
    pub aic: f64,
    /// Bayesian information criterion.
    pub bic: f64,
    /// Residual evaluations over all starts.
    pub nfev: usize,
    /// Whether the best start converged.
    pub converged: bool,
    /// The stopping rule of the best start.
    pub message: &'static str,
}

impl FitResult {
    /// Number of points.
    pub fn n_points(&self) -> usize {
        self.freq.len()
    }

    /// Number of free parameters.
    pub fn n_free(&self) -> usize {
        self.fixed.iter().filter(|f| !**f).count()
    }

    /// Value of a parameter by name.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.circuit.index_of(name).map(|i| self.values[i])
    }

    /// Half-width of the 95 % interval of parameter `i`.
    pub fn ci95_half(&self, i: usize) -> f64 {
        t_quantile_975(self.dof.max(1) as f64) * self.stderr[i]
    }

    /// Relative residuals (Z − Ẑ)/|Z| per point.
    pub fn rel_residuals(&self) -> Vec<C64> {
        self.z
            .iter()
            .zip(&self.z_fit)
            .map(|(z, m)| (z - m) / z.norm())
            .collect()
    }
}

impl fmt::Display for FitResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "circuit {}  weight {}  points {}",
            self.circuit,
            self.weight.name(),
            self.n_points()
        )?;
        writeln!(
            f,
            "{:<10} {:>14} {:>12} {:>27}  unit",
            "parameter", "value", "stderr", "95% interval"
        )?;
        for (i, p) in self.circuit.params().iter().enumerate() {
            let v = self.values[i];
            if self.fixed[i] {
                writeln!(
                    f,
                    "{:<10} {:>14.6e} {:>12} {:>27}  {}",
                    p.name, v, "fixed", "", p.unit
                )?;
            } else {
                let h = self.ci95_half(i);
                writeln!(
                    f,
                    "{:<10} {:>14.6e} {:>12.3e} [{:>12.5e}, {:>12.5e}]  {}",
                    p.name,
                    v,
                    self.stderr[i],
                    v - h,
                    v + h,
                    p.unit
                )?;
            }
        }
        write!(
            f,
            "chi2 {:.4e}  chi2_reduced {:.4e}  rel_rmse {:.4e}  AIC {:.2}  BIC {:.2}  nfev {}  converged {}",
            self.chi2, self.chi2_reduced, self.rel_rmse, self.aic, self.bic, self.nfev, self.converged
        )
    }
}

/// Transforms between natural parameters p and fitted unknowns u.
#[inline]
fn to_natural(kind: ParamKind, u: f64) -> (f64, f64) {
    match kind {
        ParamKind::Positive => {
            let p = u.clamp(-745.0, 709.0).exp();
            (p, p)
        }
        ParamKind::Exponent => {
            let p = 1.0 / (1.0 + (-u.clamp(-40.0, 40.0)).exp());
            (p, p * (1.0 - p))
        }
    }
}

#[inline]
fn to_unknown(kind: ParamKind, p: f64) -> f64 {
    match kind {
        ParamKind::Positive => p.max(1e-300).ln(),
        ParamKind::Exponent => {
            let p = p.clamp(1e-6, 1.0 - 1e-9);
            (p / (1.0 - p)).ln()
        }
    }
}

fn check_value(name: &str, kind: ParamKind, value: f64) -> Result<(), FitError> {
    let ok = match kind {
        ParamKind::Positive => value.is_finite() && value > 0.0,
        ParamKind::Exponent => value.is_finite() && value > 0.0 && value <= 1.0,
    };
    if ok {
        Ok(())
    } else {
        Err(FitError::BadValue {
            name: name.to_string(),
            value,
            rule: match kind {
                ParamKind::Positive => "must be positive",
                ParamKind::Exponent => "must satisfy 0 < n <= 1",
            },
        })
    }
}

/// The CNLS problem in the fitted unknowns.
struct Problem<'a> {
    circuit: &'a Circuit,
    omega: Vec<f64>,
    z: &'a [C64],
    w_re: Vec<f64>,
    w_im: Vec<f64>,
    boukamp: bool,
    free: Vec<usize>,
    kinds: Vec<ParamKind>,
    p: Vec<f64>,
    dpdu: Vec<f64>,
    dz: Vec<C64>,
    /// When true, the Jacobian is ∂r/∂p (natural) instead of ∂r/∂u.
    natural: bool,
}

impl<'a> Problem<'a> {
    fn new(
        circuit: &'a Circuit,
        s: &'a Spectrum,
        weight: Weight,
        free: Vec<usize>,
        p: Vec<f64>,
    ) -> Self {
        let n = s.len();
        let (mut w_re, mut w_im) = (vec![1.0; n], vec![1.0; n]);
        for k in 0..n {
            let m = s.z[k].norm().max(1e-300);
            match weight {
                Weight::Modulus => {
                    w_re[k] = 1.0 / m;
                    w_im[k] = 1.0 / m;
                }
                Weight::Proportional => {
                    w_re[k] = 1.0 / s.z[k].re.abs().max(1e-3 * m);
                    w_im[k] = 1.0 / s.z[k].im.abs().max(1e-3 * m);
                }
                Weight::Unit | Weight::Boukamp => {}
            }
        }
        let kinds = free.iter().map(|&i| circuit.params()[i].kind).collect();
        let np = circuit.n_params();
        Problem {
            circuit,
            omega: s.omega(),
            z: &s.z,
            w_re,
            w_im,
            boukamp: weight == Weight::Boukamp,
            dpdu: vec![1.0; free.len()],
            free,
            kinds,
            p,
            dz: vec![C64::new(0.0, 0.0); np],
            natural: false,
        }
    }

    fn set_unknowns(&mut self, u: &[f64]) {
        for (j, &i) in self.free.iter().enumerate() {
            let (p, d) = to_natural(self.kinds[j], u[j]);
            self.p[i] = p;
            self.dpdu[j] = d;
        }
    }
}

impl lm::Residuals for Problem<'_> {
    fn n_res(&self) -> usize {
        2 * self.z.len()
    }
    fn n_par(&self) -> usize {
        self.free.len()
    }
    fn eval(&mut self, u: &[f64], r: &mut [f64], mut jac: Option<&mut [f64]>) -> bool {
        if !self.natural {
            self.set_unknowns(u);
        }
        let m = self.free.len();
        let mut finite = true;
        for k in 0..self.z.len() {
            let zm = self
                .circuit
                .impedance_with_jacobian(self.omega[k], &self.p, &mut self.dz);
            let d = zm - self.z[k];
            let (wr, wi, bm) = if self.boukamp {
                let a = zm.norm().max(1e-300);
                (1.0 / a, 1.0 / a, Some(a))
            } else {
                (self.w_re[k], self.w_im[k], None)
            };
            r[2 * k] = wr * d.re;
            r[2 * k + 1] = wi * d.im;
            finite &= r[2 * k].is_finite() && r[2 * k + 1].is_finite();
            if let Some(j) = jac.as_deref_mut() {
                for (c, &i) in self.free.iter().enumerate() {
                    let mut g = self.dz[i];
                    if !self.natural {
                        g *= self.dpdu[c];
                    }
                    let (mut jr, mut ji) = (wr * g.re, wi * g.im);
                    if let Some(a) = bm {
                        // r = d/|Ẑ|: ∂r = ∂Ẑ/|Ẑ| − d·Re(conj(Ẑ)∂Ẑ)/|Ẑ|³
                        let dm = (zm.conj() * g).re / a;
                        jr -= d.re * dm / (a * a);
                        ji -= d.im * dm / (a * a);
                    }
                    j[(2 * k) * m + c] = jr;
                    j[(2 * k + 1) * m + c] = ji;
                }
            }
        }
        finite
    }
}

/// Fits `circuit` to `spectrum`.
pub fn fit(
    spectrum: &Spectrum,
    circuit: &Circuit,
    opts: &FitOptions,
) -> Result<FitResult, FitError> {
    spectrum.check_physical().map_err(FitError::NonPhysical)?;
    let np = circuit.n_params();
    let names = circuit.param_names();
    let unknown = |name: &str| FitError::UnknownParameter {
        name: name.to_string(),
        circuit: circuit.to_string(),
        known: names.join(", "),
    };
    let mut fixed = vec![false; np];
    let mut fixed_val = vec![f64::NAN; np];
    for (name, v) in &opts.fixed {
        let i = circuit.index_of(name).ok_or_else(|| unknown(name))?;
        check_value(name, circuit.params()[i].kind, *v)?;
        fixed[i] = true;
        fixed_val[i] = *v;
    }
    let mut user = vec![f64::NAN; np];
    for (name, v) in &opts.initial {
        let i = circuit.index_of(name).ok_or_else(|| unknown(name))?;
        check_value(name, circuit.params()[i].kind, *v)?;
        user[i] = *v;
    }
    let free: Vec<usize> = (0..np).filter(|&i| !fixed[i]).collect();
    if spectrum.len() < free.len() {
        return Err(FitError::TooFewPoints {
            points: spectrum.len(),
            free: free.len(),
            circuit: circuit.to_string(),
        });
    }
    let auto = guess::starts(spectrum, circuit);
    let fill = |base: &[f64]| -> Vec<f64> {
        (0..np)
            .map(|i| {
                if fixed[i] {
                    fixed_val[i]
                } else if user[i].is_finite() {
                    user[i]
                } else {
                    base[i]
                }
            })
            .collect()
    };
    let mut starts: Vec<Vec<f64>> = Vec::new();
    let user_complete = free.iter().all(|&i| user[i].is_finite()) && !free.is_empty();
    if let Some(w) = &opts.warm {
        let w: Vec<f64> = (0..np)
            .map(|i| {
                if w.get(i).is_some_and(|v| v.is_finite() && *v > 0.0) {
                    w[i]
                } else {
                    auto[0][i]
                }
            })
            .collect();
        starts.push(fill(&w));
    }
    if user_complete {
        starts.push(fill(&auto[0]));
    } else if opts.multistart {
        starts.extend(auto.iter().map(|a| fill(a)));
    } else {
        starts.push(fill(&auto[0]));
    }

    let mut prob = Problem::new(circuit, spectrum, opts.weight, free.clone(), fill(&auto[0]));
    let mut best: Option<lm::LmReport> = None;
    let mut nfev = 0;
    let mut order: Vec<usize> = (0..spectrum.len()).collect();
    order.sort_by(|&a, &b| spectrum.freq[a].total_cmp(&spectrum.freq[b]));
    let mut r = vec![0.0; 2 * spectrum.len()];
    // early exit only where the starts differ just in the position of one arc
    let single_arc = auto.len() <= 3;
    for st in &starts {
        prob.p.copy_from_slice(st);
        let u0: Vec<f64> = free
            .iter()
            .enumerate()
            .map(|(j, &i)| to_unknown(prob.kinds[j], st[i]))
            .collect();
        let rep = lm::minimize(&mut prob, &u0, &opts.lm);
        nfev += rep.nfev;
        let done =
            single_arc && rep.converged && random_residuals(&mut prob, &rep.x, &order, &mut r);
        if best
            .as_ref()
            .is_none_or(|b| rep.cost < b.cost || !b.cost.is_finite())
        {
            best = Some(rep);
        }
        if done && best.as_ref().is_some_and(|b| b.converged) {
            // a start whose residuals look like noise (runs test on both parts) is the global
            // optimum for all practical purposes: the other starts are skipped
            break;
        }
    }
    let best = best.unwrap_or(lm::LmReport {
        x: vec![],
        cost: f64::INFINITY,
        nfev: 0,
        converged: false,
        message: "no start",
    });
    if !best.x.is_empty() || free.is_empty() {
        prob.set_unknowns(&best.x);
    }
    Ok(finish(
        prob,
        spectrum,
        circuit,
        opts.weight,
        fixed,
        nfev,
        best.converged,
        best.message,
    ))
}

/// True when the weighted residuals at `x`, ordered by frequency, pass the runs test
/// (|z| < 2) on both the real and the imaginary part.
fn random_residuals(prob: &mut Problem<'_>, x: &[f64], order: &[usize], r: &mut [f64]) -> bool {
    use lm::Residuals;
    if !prob.eval(x, r, None) {
        return false;
    }
    let re: Vec<f64> = order.iter().map(|&k| r[2 * k]).collect();
    let im: Vec<f64> = order.iter().map(|&k| r[2 * k + 1]).collect();
    let (a, b) = (
        crate::diagnose::residual::runs_z(&re),
        crate::diagnose::residual::runs_z(&im),
    );
    a > -2.0 && b > -2.0
}

#[allow(clippy::too_many_arguments)]
fn finish(
    mut prob: Problem<'_>,
    s: &Spectrum,
    circuit: &Circuit,
    weight: Weight,
    fixed: Vec<bool>,
    nfev: usize,
    converged: bool,
    message: &'static str,
) -> FitResult {
    use lm::Residuals;
    let n = s.len();
    let np = circuit.n_params();
    let m = prob.free.len();
    let mut r = vec![0.0; 2 * n];
    let mut jac = vec![0.0; 2 * n * m];
    prob.natural = true;
    let u = vec![0.0; m];
    let finite = prob.eval(&u, &mut r, Some(&mut jac));
    let chi2: f64 = if finite {
        r.iter().map(|x| x * x).sum()
    } else {
        f64::INFINITY
    };
    let values = prob.p.clone();
    let dof = (2 * n).saturating_sub(m);
    let s2 = if dof > 0 { chi2 / dof as f64 } else { f64::NAN };
    let mut a = vec![0.0; m * m];
    for k in 0..2 * n {
        for i in 0..m {
            for j in 0..m {
                a[i * m + j] += jac[k * m + i] * jac[k * m + j];
            }
        }
    }
    let inv = linalg::spd_inverse(&a, m);
    let mut cov = vec![0.0; np * np];
    let mut stderr = vec![0.0; np];
    for (ci, &i) in prob.free.iter().enumerate() {
        for (cj, &j) in prob.free.iter().enumerate() {
            cov[i * np + j] = match &inv {
                Some(v) => s2 * v[ci * m + cj],
                None => f64::NAN,
            };
        }
        let v = cov[i * np + i];
        stderr[i] = if v.is_finite() && v >= 0.0 {
            v.sqrt()
        } else {
            f64::INFINITY
        };
    }
    let mut corr = vec![0.0; np * np];
    for i in 0..np {
        for j in 0..np {
            corr[i * np + j] = if i == j {
                1.0
            } else if fixed[i] || fixed[j] {
                0.0
            } else {
                cov[i * np + j] / (cov[i * np + i] * cov[j * np + j]).sqrt()
            };
        }
    }
    let z_fit = circuit.spectrum(&s.freq, &values);
    let rel_rmse =
        (s.z.iter()
            .zip(&z_fit)
            .map(|(z, m)| (z - m).norm_sqr() / z.norm_sqr())
            .sum::<f64>()
            / n as f64)
            .sqrt();
    let nres = (2 * n) as f64;
    let ll = nres * (chi2 / nres).max(1e-300).ln();
    FitResult {
        circuit: circuit.clone(),
        weight,
        freq: s.freq.clone(),
        z: s.z.clone(),
        z_fit,
        values,
        fixed,
        stderr,
        covariance: cov,
        correlation: corr,
        chi2,
        chi2_reduced: s2,
        dof,
        rel_rmse,
        aic: ll + 2.0 * m as f64,
        bic: ll + m as f64 * nres.ln(),
        nfev,
        converged: converged && finite,
        message,
    }
}

/// 0.975 quantile of Student's t with ν degrees of freedom (Cornish–Fisher expansion about
/// the normal quantile; Abramowitz & Stegun 26.7.5), exact table for ν ≤ 10.
pub fn t_quantile_975(nu: f64) -> f64 {
    let table = [
        12.706204736,
        4.302652730,
        3.182446305,
        2.776445105,
        2.570581836,
        2.446911851,
        2.364624252,
        2.306004135,
        2.262157163,
        2.228138852,
    ];
    if nu < 10.5 {
        return table[(nu.round().max(1.0) as usize - 1).min(9)];
    }
    let z: f64 = 1.959963984540054;
    let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
    z + (z3 + z) / (4.0 * nu)
        + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * nu * nu)
        + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * nu.powi(3))
        + (79.0 * z.powi(9) + 776.0 * z7 + 1482.0 * z5 - 1920.0 * z3 - 945.0 * z)
            / (92160.0 * nu.powi(4))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_tables() {
        // Reference values from standard t tables.
        for (nu, t) in [
            (5.0, 2.570582),
            (10.0, 2.228139),
            (30.0, 2.042272),
            (120.0, 1.979930),
        ] {
            assert!(
                (t_quantile_975(nu) - t).abs() < 2e-4,
                "nu={nu}: {}",
                t_quantile_975(nu)
            );
        }
    }

    #[test]
    fn noiseless_rc_is_recovered_exactly() {
        let c = Circuit::parse("R0-p(R1,C1)").unwrap();
        let truth = [483.2, 90152.7, 3.28e-6 / 90152.7];
        let f: Vec<f64> = (0..64).map(|i| 10f64.powf(i as f64 / 10.0)).collect();
        let s = Spectrum::new(f.clone(), c.spectrum(&f, &truth), "x").unwrap();
        for w in [
            Weight::Modulus,
            Weight::Proportional,
            Weight::Unit,
            Weight::Boukamp,
        ] {
            let r = fit(
                &s,
                &c,
                &FitOptions {
                    weight: w,
                    ..Default::default()
                },
            )
            .unwrap();
            for (k, (v, t)) in r.values.iter().zip(&truth).enumerate() {
                assert!((v / t - 1.0).abs() < 1e-7, "{w:?} {k}: {v}");
            }
            assert!(r.converged);
        }
    }

    #[test]
    fn fixed_and_unknown_parameters() {
        let c = Circuit::parse("R0-p(R1,C1)").unwrap();
        let truth = [100.0, 1000.0, 1e-6];
        let f: Vec<f64> = (0..40).map(|i| 10f64.powf(i as f64 / 8.0)).collect();
        let s = Spectrum::new(f.clone(), c.spectrum(&f, &truth), "x").unwrap();
        let o = FitOptions {
            fixed: vec![("R0".into(), 100.0)],
            ..Default::default()
        };
        let r = fit(&s, &c, &o).unwrap();
        assert_eq!(r.values[0], 100.0);
        assert!(r.fixed[0] && r.stderr[0] == 0.0);
        assert!((r.values[1] / 1000.0 - 1.0).abs() < 1e-8);
        let o = FitOptions {
            initial: vec![("R9".into(), 1.0)],
            ..Default::default()
        };
        assert!(matches!(
            fit(&s, &c, &o),
            Err(FitError::UnknownParameter { .. })
        ));
        let short = s.filter(|f, _| f < 1.5);
        assert!(matches!(
            fit(&short, &c, &FitOptions::default()),
            Err(FitError::TooFewPoints { .. })
        ));
    }
}
