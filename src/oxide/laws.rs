//! Thickness laws τ(d), ρ(d) fitted over several powders (weighted least squares, effective variance).

use super::*;
use serde::Serialize;

/// Exponential y = y0 exp(d/λ) or linear y = a + b d.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LawKind {
    Exponential,
    Linear,
}

/// One powder's point for a thickness law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThicknessPoint {
    pub thickness_m: f64,
    pub thickness_stderr_m: f64,
    pub value: f64,
    pub value_stderr: f64,
}

/// A fitted thickness law (parameters of the linear model in d: ln y for exponential, y for
/// linear).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThicknessLaw {
    pub kind: LawKind,
    pub intercept: f64,
    pub slope_per_m: f64,
    /// covariance of (intercept, slope).
    pub covariance: [[f64; 2]; 2],
    pub points: usize,
    pub chi2: f64,
    pub dof: usize,
}

/// A prediction with its 68 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Prediction {
    pub thickness_m: f64,
    pub value: f64,
    pub low: f64,
    pub high: f64,
}

impl ThicknessLaw {
    /// The law's value at thickness `d` (m) with the 68 % interval from the covariance.
    pub fn predict(&self, d: f64) -> Prediction {
        let y = self.intercept + self.slope_per_m * d;
        let c = &self.covariance;
        let var = c[0][0] + 2.0 * d * c[0][1] + d * d * c[1][1];
        let s = var.max(0.0).sqrt();
        match self.kind {
            LawKind::Exponential => Prediction {
                thickness_m: d,
                value: y.exp(),
                low: (y - s).exp(),
                high: (y + s).exp(),
            },
            LawKind::Linear => Prediction {
                thickness_m: d,
                value: y,
                low: y - s,
                high: y + s,
            },
        }
    }

    /// Exponential: the decay length λ = 1/b and its uncertainty, m.
    pub fn decay_length_m(&self) -> Option<(f64, f64)> {
        match self.kind {
            LawKind::Exponential => {
                let b = self.slope_per_m;
                Some((1.0 / b, self.covariance[1][1].sqrt() / (b * b)))
            }
            LawKind::Linear => None,
        }
    }

    /// Linear: the thickness below which the law predicts a value ≤ 0, m.
    pub fn zero_crossing_m(&self) -> Option<f64> {
        match self.kind {
            LawKind::Linear if self.slope_per_m != 0.0 => Some(-self.intercept / self.slope_per_m),
            _ => None,
        }
    }
}

/// Fits a thickness law over two or more powders (see the module doc).
pub fn fit_thickness_law(points: &[ThicknessPoint], kind: LawKind) -> Result<ThicknessLaw, String> {
    if points.len() < 2 {
        return Err(format!(
            "a thickness law needs at least 2 powders, got {}",
            points.len()
        ));
    }
    let mut xs = Vec::with_capacity(points.len());
    let mut ys = Vec::with_capacity(points.len());
    let mut sy = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        if !(p.thickness_m.is_finite()
            && p.value.is_finite()
            && p.value_stderr.is_finite()
            && p.thickness_stderr_m.is_finite())
        {
            return Err(format!("thickness point {i}: values must be finite"));
        }
        let (y, s) = match kind {
            LawKind::Exponential => {
                if p.value <= 0.0 {
                    return Err(format!(
                        "thickness point {i}: an exponential law needs values > 0, got {}",
                        p.value
                    ));
                }
                (p.value.ln(), p.value_stderr / p.value)
            }
            LawKind::Linear => (p.value, p.value_stderr),
        };
        xs.push(p.thickness_m);
        ys.push(y);
        sy.push(s);
    }
    let xmin = xs.iter().cloned().fold(f64::INFINITY, f64::min);
    let xmax = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !(xmax > xmin) {
        return Err("a thickness law needs powders of different thickness".into());
    }
    let unweighted = sy.iter().all(|&s| s == 0.0);
    let mut b = 0.0;
    let mut result = None;
    for _ in 0..50 {
        let w: Vec<f64> = (0..xs.len())
            .map(|i| {
                if unweighted {
                    1.0
                } else {
                    let v = sy[i] * sy[i] + (b * points[i].thickness_stderr_m).powi(2);
                    if v > 0.0 {
                        1.0 / v
                    } else {
                        1e300
                    }
                }
            })
            .collect();
        let (mut s, mut sx, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..xs.len() {
            s += w[i];
            sx += w[i] * xs[i];
            sxx += w[i] * xs[i] * xs[i];
            syy += w[i] * ys[i];
            sxy += w[i] * xs[i] * ys[i];
        }
        let det = s * sxx - sx * sx;
        let b_new = (s * sxy - sx * syy) / det;
        let a = (sxx * syy - sx * sxy) / det;
        let chi2: f64 = (0..xs.len())
            .map(|i| w[i] * (ys[i] - a - b_new * xs[i]).powi(2))
            .sum();
        let cov = [[sxx / det, -sx / det], [-sx / det, s / det]];
        let converged = (b_new - b).abs() <= 1e-12 * b_new.abs();
        b = b_new;
        result = Some((a, b_new, cov, chi2));
        if converged {
            break;
        }
    }
    let (a, b, mut cov, chi2) = result.ok_or("thickness law fit failed")?;
    let dof = xs.len() - 2;
    if dof > 0 {
        let red = chi2 / dof as f64;
        if red > 1.0 || unweighted {
            for row in cov.iter_mut() {
                for c in row.iter_mut() {
                    *c *= red;
                }
            }
        }
    }
    Ok(ThicknessLaw {
        kind,
        intercept: a,
        slope_per_m: b,
        covariance: cov,
        points: xs.len(),
        chi2,
        dof,
    })
}

/// The thickness points of τ over `powders`.
pub fn tau_points(powders: &[Powder]) -> Vec<ThicknessPoint> {
    powders
        .iter()
        .map(|p| ThicknessPoint {
            thickness_m: p.oxide_thickness_m.value,
            thickness_stderr_m: p.oxide_thickness_m.stderr.unwrap_or(0.0),
            value: p.tau_s.value,
            value_stderr: p.tau_s.stderr.unwrap_or(0.0),
        })
        .collect()
}

/// The thickness points of the DC resistivity over `powders`.
pub fn resistivity_points(powders: &[Powder]) -> Vec<ThicknessPoint> {
    powders
        .iter()
        .map(|p| ThicknessPoint {
            thickness_m: p.oxide_thickness_m.value,
            thickness_stderr_m: p.oxide_thickness_m.stderr.unwrap_or(0.0),
            value: p.dc_resistivity_ohm_m.value,
            value_stderr: p.dc_resistivity_ohm_m.stderr.unwrap_or(0.0),
        })
        .collect()
}
