//! A Gaussian-process emulator of a simulator's response (Rasmussen & Williams 2006, *Gaussian
//! Processes for Machine Learning*, ch. 2 and 5), and the space-filling designs it is trained on.
//!
//! One [`Gp`] models one observable as a function of d inputs normalised to [0, 1]:
//!
//! * kernel: Matérn 5/2 (default; the response of a DEM bed is smooth but not analytic) or the
//!   squared exponential, with one length scale per input and a signal variance σ_f²:
//!   k(x, x') = σ_f² (1 + √5 r + 5r²/3) e^(−√5 r), r² = Σ_i ((x_i − x'_i)/ℓ_i)²;
//! * noise: training point i is the mean of w_i seeds, so its noise variance is σ_n²/w_i; σ_n²
//!   is a hyperparameter bounded below by the seed-to-seed variance of one run measured at the
//!   design points (`noise_floor`): the emulator never claims to know a mean better than its
//!   seeds do;
//! * targets are standardised (mean and sd of the training values) before the fit, and
//!   predictions are scaled back;
//! * hyperparameters (ln ℓ_i, ln σ_f², ln(σ_n² − floor)) maximise the log marginal likelihood
//!   −½ yᵀK⁻¹y − ½ ln|K| − (n/2) ln 2π, by Nelder–Mead from a fixed start and from seeded
//!   random starts inside bounded boxes; the best start wins (ties by start order), so the fit
//!   is deterministic for a seed and independent of the thread count;
//! * a constant term of the targets' variance is added to every covariance, so the level of the
//!   response is learned with its uncertainty, not fixed at the training mean;
//! * prediction: mean m + s k*ᵀK⁻¹y and variance s²(k(x, x) − k*ᵀK⁻¹k*) of the latent mean
//!   response (the noise of one run is not in it), by a dense Cholesky factorisation.
//!
//! [`latin_hypercube_maximin`] gives the design: of many seeded Latin hypercubes, the one whose
//! smallest pairwise distance is largest (Morris & Mitchell 1995).

use super::rng::SplitMix64;
use serde::{Deserialize, Serialize};

/// Covariance function of a [`Gp`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kernel {
    /// Matérn ν = 5/2.
    Matern52,
    /// Squared exponential σ_f² exp(−r²/2).
    SquaredExponential,
}

impl Kernel {
    pub fn key(self) -> &'static str {
        match self {
            Kernel::Matern52 => "matern52",
            Kernel::SquaredExponential => "squared_exponential",
        }
    }

    pub fn from_key(k: &str) -> Option<Kernel> {
        match k {
            "matern52" => Some(Kernel::Matern52),
            "squared_exponential" => Some(Kernel::SquaredExponential),
            _ => None,
        }
    }

    /// Correlation at scaled distance² `r2`.
    fn corr(self, r2: f64) -> f64 {
        match self {
            Kernel::Matern52 => {
                let r = (5.0 * r2).sqrt();
                (1.0 + r + r * r / 3.0) * (-r).exp()
            }
            Kernel::SquaredExponential => (-0.5 * r2).exp(),
        }
    }
}

/// Hyperparameters of a [`Gp`], on the standardised target scale.
#[derive(Clone, Debug, PartialEq)]
pub struct Hyper {
    /// one length scale per input, in normalised input units.
    pub length_scales: Vec<f64>,
    /// signal variance σ_f² (standardised).
    pub signal_var: f64,
    /// noise variance σ_n² of one run (standardised), ≥ the floor.
    pub noise_var: f64,
}

/// Training data of one observable: normalised inputs, targets (means over `weights` seeds).
#[derive(Clone, Debug, PartialEq)]
pub struct TrainingData {
    /// n points × d inputs in [0, 1].
    pub x: Vec<Vec<f64>>,
    /// target values (any unit; the GP standardises them).
    pub y: Vec<f64>,
    /// seeds averaged in each target (≥ 1).
    pub weights: Vec<f64>,
    /// seed-to-seed variance of one run, in the unit of `y` (the lower bound of σ_n²).
    pub noise_floor: f64,
}

/// Options of the hyperparameter fit.
#[derive(Clone, Copy, Debug)]
pub struct FitOptions {
    pub kernel: Kernel,
    /// random starts besides the fixed one.
    pub starts: usize,
    /// Nelder–Mead iterations per start.
    pub iterations: usize,
    pub seed: u64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            kernel: Kernel::Matern52,
            starts: 8,
            iterations: 300,
            seed: 1,
        }
    }
}

/// Bounds of the fitted hyperparameters (natural logs): length scales, signal variance, noise
/// variance above the floor (standardised units).
const LN_ELL: (f64, f64) = (-4.6, 2.3); // 0.01 … 10
const LN_SIGNAL: (f64, f64) = (-9.2, 4.6); // 1e-4 … 100
const LN_EXTRA_NOISE: (f64, f64) = (-23.0, 1.0); // 1e-10 … 2.7
/// Prior variance of a constant term in every covariance (standardised: the variance of the
/// training targets): the level of the response is learned with its uncertainty (a vague prior
/// on a constant mean, Rasmussen & Williams §2.7) instead of being fixed at the training mean,
/// so that a flat response seen through seed noise keeps the uncertainty of its level.
const MEAN_VAR: f64 = 1.0;
/// Smallest noise variance (standardised) in K, which keeps the factorisation well posed when
/// the seeds do not scatter at all.
const JITTER: f64 = 1e-10;

/// A fitted Gaussian process of one observable.
#[derive(Clone, Debug)]
pub struct Gp {
    pub kernel: Kernel,
    pub data: TrainingData,
    pub hyper: Hyper,
    /// standardisation: y = mean + scale · ỹ.
    pub mean: f64,
    pub scale: f64,
    /// log marginal likelihood at the hyperparameters (standardised targets).
    pub log_marginal_likelihood: f64,
    chol: Vec<f64>,
    alpha: Vec<f64>,
}

/// Mean and standard scale of targets (scale 1 for constant targets without scatter).
fn standardise(d: &TrainingData) -> (f64, f64) {
    let n = d.y.len().max(1) as f64;
    let mean = d.y.iter().sum::<f64>() / n;
    let var = d.y.iter().map(|y| (y - mean) * (y - mean)).sum::<f64>() / n;
    let mut scale = var.sqrt();
    if !(scale.is_finite() && scale > 0.0) {
        scale = d.noise_floor.sqrt();
    }
    if !(scale.is_finite() && scale > 0.0) {
        scale = mean.abs().max(1e-300);
    }
    (mean, scale)
}

/// Lower Cholesky factor of the n × n row-major `a` in place; None if not positive definite.
fn cholesky(a: &mut [f64], n: usize) -> Option<()> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d.is_finite() && d > 0.0) {
            return None;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
        for k in j + 1..n {
            a[j * n + k] = 0.0;
        }
    }
    Some(())
}

/// Solves L z = b (forward).
fn forward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// Solves Lᵀ z = b (backward).
fn backward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

fn scaled_dist2(a: &[f64], b: &[f64], ell: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(ell)
        .map(|((a, b), l)| ((a - b) / l).powi(2))
        .sum()
}

/// Cholesky factor, α = K⁻¹ỹ and log marginal likelihood for standardised targets `yt`.
fn factor(
    kernel: Kernel,
    d: &TrainingData,
    yt: &[f64],
    h: &Hyper,
) -> Option<(Vec<f64>, Vec<f64>, f64)> {
    let n = d.x.len();
    let mut k = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let c = MEAN_VAR
                + h.signal_var * kernel.corr(scaled_dist2(&d.x[i], &d.x[j], &h.length_scales));
            k[i * n + j] = c;
            k[j * n + i] = c;
        }
        k[i * n + i] += h.noise_var.max(JITTER) / d.weights[i];
    }
    cholesky(&mut k, n)?;
    let mut alpha = yt.to_vec();
    forward(&k, n, &mut alpha);
    let quad: f64 = alpha.iter().map(|a| a * a).sum();
    backward(&k, n, &mut alpha);
    let logdet: f64 = (0..n).map(|i| k[i * n + i].ln()).sum();
    let lml = -0.5 * quad - logdet - 0.5 * n as f64 * (2.0 * std::f64::consts::PI).ln();
    Some((k, alpha, lml))
}

/// Nelder–Mead minimisation of `f` from `x0` inside the box `lo..hi` (points clamped).
fn nelder_mead(
    f: &dyn Fn(&[f64]) -> f64,
    x0: &[f64],
    lo: &[f64],
    hi: &[f64],
    iterations: usize,
) -> (Vec<f64>, f64) {
    let d = x0.len();
    let clamp = |x: &mut Vec<f64>| {
        for i in 0..d {
            x[i] = x[i].clamp(lo[i], hi[i]);
        }
    };
    let mut simplex: Vec<Vec<f64>> = vec![x0.to_vec()];
    for i in 0..d {
        let mut p = x0.to_vec();
        let step = 0.2 * (hi[i] - lo[i]);
        p[i] = if p[i] + step <= hi[i] {
            p[i] + step
        } else {
            p[i] - step
        };
        simplex.push(p);
    }
    let mut fv: Vec<f64> = simplex.iter().map(|p| f(p)).collect();
    for _ in 0..iterations {
        let mut order: Vec<usize> = (0..=d).collect();
        order.sort_by(|&a, &b| fv[a].total_cmp(&fv[b]).then(a.cmp(&b)));
        simplex = order.iter().map(|&i| simplex[i].clone()).collect();
        fv = order.iter().map(|&i| fv[i]).collect();
        if (fv[d] - fv[0]).abs() <= 1e-10 * (1.0 + fv[0].abs()) {
            break;
        }
        let centroid: Vec<f64> = (0..d)
            .map(|j| simplex[..d].iter().map(|p| p[j]).sum::<f64>() / d as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            let mut p: Vec<f64> = (0..d)
                .map(|j| centroid[j] + t * (simplex[d][j] - centroid[j]))
                .collect();
            clamp(&mut p);
            p
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        if fr < fv[0] {
            let xe = along(-2.0);
            let fe = f(&xe);
            if fe < fr {
                simplex[d] = xe;
                fv[d] = fe;
            } else {
                simplex[d] = xr;
                fv[d] = fr;
            }
        } else if fr < fv[d - 1] {
            simplex[d] = xr;
            fv[d] = fr;
        } else {
            let xc = if fr < fv[d] { along(-0.5) } else { along(0.5) };
            let fc = f(&xc);
            if fc < fv[d].min(fr) {
                simplex[d] = xc;
                fv[d] = fc;
            } else {
                for i in 1..=d {
                    let p: Vec<f64> = (0..d)
                        .map(|j| simplex[0][j] + 0.5 * (simplex[i][j] - simplex[0][j]))
                        .collect();
                    fv[i] = f(&p);
                    simplex[i] = p;
                }
            }
        }
    }
    let best = (0..=d)
        .min_by(|&a, &b| fv[a].total_cmp(&fv[b]).then(a.cmp(&b)))
        .unwrap_or(0);
    (simplex[best].clone(), fv[best])
}

impl Gp {
    /// Checks the training data: one input row per target, inputs in [0, 1], finite values.
    pub fn check(d: &TrainingData) -> Result<(), String> {
        let n = d.x.len();
        if n == 0 {
            return Err("no training points".into());
        }
        if d.y.len() != n || d.weights.len() != n {
            return Err(format!(
                "{n} input rows but {} targets and {} weights",
                d.y.len(),
                d.weights.len()
            ));
        }
        let dim = d.x[0].len();
        if dim == 0 {
            return Err("inputs have no dimension".into());
        }
        for (i, x) in d.x.iter().enumerate() {
            if x.len() != dim
                || x.iter()
                    .any(|v| !(v.is_finite() && (-1e-12..=1.0 + 1e-12).contains(v)))
            {
                return Err(format!("input row {i} is not {dim} numbers in [0, 1]"));
            }
        }
        if d.y.iter().any(|v| !v.is_finite()) {
            return Err("a target is not finite".into());
        }
        if d.weights.iter().any(|w| !(w.is_finite() && *w >= 1.0)) {
            return Err("a weight (seeds per point) is below 1".into());
        }
        if !(d.noise_floor.is_finite() && d.noise_floor >= 0.0) {
            return Err("the noise floor is not a variance >= 0".into());
        }
        Ok(())
    }

    /// Fits the hyperparameters by maximising the log marginal likelihood.
    pub fn fit(data: TrainingData, opts: &FitOptions) -> Result<Gp, String> {
        Gp::check(&data)?;
        let (mean, scale) = standardise(&data);
        let yt: Vec<f64> = data.y.iter().map(|y| (y - mean) / scale).collect();
        let floor = data.noise_floor / (scale * scale);
        let dim = data.x[0].len();
        let unpack = |p: &[f64]| Hyper {
            length_scales: p[..dim].iter().map(|v| v.exp()).collect(),
            signal_var: p[dim].exp(),
            noise_var: floor + p[dim + 1].exp(),
        };
        let neg_lml = |p: &[f64]| -> f64 {
            match factor(opts.kernel, &data, &yt, &unpack(p)) {
                Some((_, _, l)) if l.is_finite() => -l,
                _ => 1e300,
            }
        };
        let mut lo = vec![LN_ELL.0; dim];
        let mut hi = vec![LN_ELL.1; dim];
        lo.extend([LN_SIGNAL.0, LN_EXTRA_NOISE.0]);
        hi.extend([LN_SIGNAL.1, LN_EXTRA_NOISE.1]);
        // fixed start: ℓ = 0.3, σ_f² = 1, little noise above the floor
        let mut starts: Vec<Vec<f64>> = vec![{
            let mut p = vec![0.3f64.ln(); dim];
            p.extend([0.0, (1e-3f64).ln()]);
            p
        }];
        let mut rng = SplitMix64::derived(opts.seed, 0x6A09_E667);
        for _ in 0..opts.starts {
            starts.push(
                lo.iter()
                    .zip(&hi)
                    .map(|(a, b)| a + (b - a) * rng.uniform())
                    .collect(),
            );
        }
        let mut best: Option<(Vec<f64>, f64)> = None;
        for s in &starts {
            let (p, v) = nelder_mead(&neg_lml, s, &lo, &hi, opts.iterations);
            if best.as_ref().is_none_or(|b| v < b.1) {
                best = Some((p, v));
            }
        }
        let (p, _) = best.ok_or("no start")?;
        Gp::with_hyper(opts.kernel, data, unpack(&p))
    }

    /// A GP with given hyperparameters (standardised units), e.g. loaded from a file.
    pub fn with_hyper(kernel: Kernel, data: TrainingData, hyper: Hyper) -> Result<Gp, String> {
        Gp::check(&data)?;
        if hyper.length_scales.len() != data.x[0].len() {
            return Err(format!(
                "{} length scales for {} inputs",
                hyper.length_scales.len(),
                data.x[0].len()
            ));
        }
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(hyper.length_scales.iter().all(|&l| ok(l))
            && ok(hyper.signal_var)
            && ok(hyper.noise_var))
        {
            return Err("hyperparameters must be finite and > 0".into());
        }
        let (mean, scale) = standardise(&data);
        let yt: Vec<f64> = data.y.iter().map(|y| (y - mean) / scale).collect();
        let (chol, alpha, lml) = factor(kernel, &data, &yt, &hyper)
            .ok_or("the covariance matrix is not positive definite at these hyperparameters")?;
        Ok(Gp {
            kernel,
            data,
            hyper,
            mean,
            scale,
            log_marginal_likelihood: lml,
            chol,
            alpha,
        })
    }

    /// Predictive mean and variance of the latent mean response at normalised input `x`.
    pub fn predict(&self, x: &[f64]) -> (f64, f64) {
        let n = self.data.x.len();
        let h = &self.hyper;
        let mut ks: Vec<f64> = self
            .data
            .x
            .iter()
            .map(|xi| {
                MEAN_VAR + h.signal_var * self.kernel.corr(scaled_dist2(xi, x, &h.length_scales))
            })
            .collect();
        let mu: f64 = ks.iter().zip(&self.alpha).map(|(a, b)| a * b).sum();
        forward(&self.chol, n, &mut ks);
        let v = (MEAN_VAR + h.signal_var - ks.iter().map(|a| a * a).sum::<f64>()).max(0.0);
        (self.mean + self.scale * mu, self.scale * self.scale * v)
    }

    /// Noise sd of one run in the unit of the targets.
    pub fn noise_sd(&self) -> f64 {
        self.hyper.noise_var.sqrt() * self.scale
    }

    /// Signal sd in the unit of the targets.
    pub fn signal_sd(&self) -> f64 {
        self.hyper.signal_var.sqrt() * self.scale
    }
}

/// A Latin hypercube of `n` points in [0, 1]^`dim`, the most space-filling (largest smallest
/// pairwise distance; ties to the first) of `tries` seeded ones. Each coordinate has one point
/// in each of its n strata; a point lies uniformly inside its stratum.
pub fn latin_hypercube_maximin(n: usize, dim: usize, tries: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::derived(seed, 0x1A71_CE11);
    let mut best: Option<(Vec<Vec<f64>>, f64)> = None;
    for _ in 0..tries.max(1) {
        let mut pts = vec![vec![0.0; dim]; n];
        for j in 0..dim {
            let mut perm: Vec<usize> = (0..n).collect();
            for i in (1..n).rev() {
                let k = (rng.next_u64() % (i as u64 + 1)) as usize;
                perm.swap(i, k);
            }
            for (p, &q) in pts.iter_mut().zip(&perm) {
                p[j] = (q as f64 + rng.uniform()) / n as f64;
            }
        }
        let d = min_distance(&pts);
        if best.as_ref().is_none_or(|b| d > b.1) {
            best = Some((pts, d));
        }
    }
    best.map(|b| b.0).unwrap_or_default()
}

/// Smallest pairwise Euclidean distance of a point set (∞ for fewer than two points).
pub fn min_distance(pts: &[Vec<f64>]) -> f64 {
    let mut d = f64::INFINITY;
    for i in 0..pts.len() {
        for j in 0..i {
            d = d.min(scaled_dist2(&pts[i], &pts[j], &vec![1.0; pts[i].len()]).sqrt());
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Noisy samples of `f` at a design, `reps` seeds averaged per point, noise sd `s`.
    fn noisy(
        f: &dyn Fn(&[f64]) -> f64,
        x: &[Vec<f64>],
        reps: usize,
        s: f64,
        seed: u64,
    ) -> TrainingData {
        let mut rng = SplitMix64::new(seed);
        let mut y = Vec::new();
        let mut ss = 0.0;
        for xi in x {
            let runs: Vec<f64> = (0..reps).map(|_| f(xi) + s * rng.normal()).collect();
            let m = runs.iter().sum::<f64>() / reps as f64;
            ss += runs.iter().map(|r| (r - m).powi(2)).sum::<f64>();
            y.push(m);
        }
        TrainingData {
            x: x.to_vec(),
            y,
            weights: vec![reps as f64; x.len()],
            noise_floor: ss / (x.len() * (reps - 1)) as f64,
        }
    }

    /// Coverage (fraction of held-out points inside 2σ) and RMSE against the true function.
    fn check_held_out(gp: &Gp, f: &dyn Fn(&[f64]) -> f64, held: &[Vec<f64>]) -> (f64, f64) {
        let mut inside = 0;
        let mut se = 0.0;
        for x in held {
            let (m, v) = gp.predict(x);
            let e = m - f(x);
            se += e * e;
            if e.abs() <= 2.0 * v.sqrt() {
                inside += 1;
            }
        }
        (
            inside as f64 / held.len() as f64,
            (se / held.len() as f64).sqrt(),
        )
    }

    #[test]
    fn recovers_a_noisy_sine_within_its_predictive_variance() {
        let f = |x: &[f64]| (2.0 * std::f64::consts::PI * x[0]).sin();
        let x = latin_hypercube_maximin(14, 1, 50, 3);
        let d = noisy(&f, &x, 3, 0.05, 11);
        let gp = Gp::fit(d.clone(), &FitOptions::default()).unwrap();
        let held: Vec<Vec<f64>> = (0..101)
            .map(|i| vec![0.02 + 0.96 * i as f64 / 100.0])
            .collect();
        let (cover, rmse) = check_held_out(&gp, &f, &held);
        assert!(cover >= 0.9, "coverage {cover}");
        assert!(rmse < 0.08, "rmse {rmse}");
        // the fitted noise is at least the seed scatter
        assert!(gp.hyper.noise_var * gp.scale * gp.scale >= d.noise_floor * (1.0 - 1e-12));
        // deterministic for a seed
        let again = Gp::fit(d, &FitOptions::default()).unwrap();
        assert_eq!(gp.hyper, again.hyper);
        assert_eq!(gp.predict(&[0.37]), again.predict(&[0.37]));
    }

    #[test]
    fn recovers_a_noisy_smooth_2d_function() {
        let f = |x: &[f64]| (3.0 * x[0]).sin() * (1.0 + x[1] * x[1]) + 0.5 * x[1];
        let x = latin_hypercube_maximin(40, 2, 50, 5);
        let d = noisy(&f, &x, 2, 0.03, 17);
        let gp = Gp::fit(d, &FitOptions::default()).unwrap();
        let mut held = Vec::new();
        for i in 0..15 {
            for j in 0..15 {
                held.push(vec![
                    0.05 + 0.9 * i as f64 / 14.0,
                    0.05 + 0.9 * j as f64 / 14.0,
                ]);
            }
        }
        let (cover, rmse) = check_held_out(&gp, &f, &held);
        assert!(cover >= 0.9, "coverage {cover}");
        assert!(rmse < 0.06, "rmse {rmse}");
        // the squared exponential fits it too
        let opts = FitOptions {
            kernel: Kernel::SquaredExponential,
            ..FitOptions::default()
        };
        let d = noisy(&f, &x, 2, 0.03, 17);
        let gp = Gp::fit(d, &opts).unwrap();
        let (cover, rmse) = check_held_out(&gp, &f, &held);
        assert!(
            cover >= 0.9 && rmse < 0.06,
            "SE coverage {cover} rmse {rmse}"
        );
    }

    #[test]
    fn interpolates_noise_free_data_and_is_unsure_far_from_it() {
        let f = |x: &[f64]| x[0] * x[0];
        let x: Vec<Vec<f64>> = (0..6).map(|i| vec![0.1 * i as f64]).collect();
        let d = TrainingData {
            y: x.iter().map(|p| f(p)).collect(),
            x,
            weights: vec![1.0; 6],
            noise_floor: 0.0,
        };
        let gp = Gp::fit(d, &FitOptions::default()).unwrap();
        let (m, v) = gp.predict(&[0.3]);
        assert!((m - 0.09).abs() < 1e-4 && v < 1e-6, "{m} {v}");
        let (_, v_far) = gp.predict(&[1.0]);
        assert!(v_far > 100.0 * v.max(1e-12), "{v_far}");
    }

    #[test]
    fn the_design_is_space_filling_and_reproducible() {
        let a = latin_hypercube_maximin(12, 2, 100, 9);
        assert_eq!(a, latin_hypercube_maximin(12, 2, 100, 9));
        assert_ne!(a, latin_hypercube_maximin(12, 2, 100, 10));
        // one point per stratum in each coordinate
        for j in 0..2 {
            let mut strata: Vec<usize> = a.iter().map(|p| (p[j] * 12.0) as usize).collect();
            strata.sort();
            assert_eq!(strata, (0..12).collect::<Vec<_>>());
        }
        // maximin beats a single random hypercube of the same seed stream
        let single = latin_hypercube_maximin(12, 2, 1, 9);
        assert!(min_distance(&a) >= min_distance(&single));
        // and a typical random hypercube: larger than the median over 50 single draws
        let mut singles: Vec<f64> = (0..50)
            .map(|s| min_distance(&latin_hypercube_maximin(12, 2, 1, 1000 + s)))
            .collect();
        singles.sort_by(f64::total_cmp);
        assert!(
            min_distance(&a) > singles[25],
            "{} vs {}",
            min_distance(&a),
            singles[25]
        );
        // 1-D: no gap wider than two strata
        let mut b: Vec<f64> = latin_hypercube_maximin(10, 1, 100, 4)
            .iter()
            .map(|p| p[0])
            .collect();
        b.sort_by(f64::total_cmp);
        assert!(b.windows(2).all(|w| w[1] - w[0] < 0.2), "{b:?}");
    }

    #[test]
    fn bad_training_data_are_errors() {
        let d = TrainingData {
            x: vec![vec![0.2], vec![1.5]],
            y: vec![1.0, 2.0],
            weights: vec![1.0, 1.0],
            noise_floor: 0.0,
        };
        assert!(Gp::fit(d, &FitOptions::default())
            .unwrap_err()
            .contains("row 1"));
    }
}
