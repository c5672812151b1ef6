//! An impedance spectrum: frequencies f (Hz), complex impedance Z (Ω) and an optional
//! per-point standard deviation σ (Ω, applied to both the real and the imaginary part).
//!
//! Every constructor checks the data: at least one point, finite values, f > 0 and no
//! duplicated frequency. Readers check the same rules row by row so that their errors can
//! name the line; [`Spectrum::new`] is the check of last resort for data built in code.

use crate::C64;

/// One measured (or synthesised) spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Frequencies in Hz, in the order of the file.
    pub freq: Vec<f64>,
    /// Complex impedance in Ω.
    pub z: Vec<C64>,
    /// Optional standard deviation of each point in Ω.
    pub sigma: Option<Vec<f64>>,
    /// Where the data came from (file name, with the cycle for multi-cycle files).
    pub label: String,
}

impl Spectrum {
    /// Builds and checks a spectrum. The error names the 1-based point index.
    pub fn new(freq: Vec<f64>, z: Vec<C64>, label: impl Into<String>) -> Result<Spectrum, String> {
        let s = Spectrum {
            freq,
            z,
            sigma: None,
            label: label.into(),
        };
        s.check()?;
        Ok(s)
    }

    /// Checks the rules listed in the module doc.
    pub fn check(&self) -> Result<(), String> {
        if self.freq.len() != self.z.len() {
            return Err(format!(
                "{} frequencies but {} impedances",
                self.freq.len(),
                self.z.len()
            ));
        }
        if self.freq.is_empty() {
            return Err("no data points".into());
        }
        for (i, (&f, z)) in self.freq.iter().zip(&self.z).enumerate() {
            if !f.is_finite() || !z.re.is_finite() || !z.im.is_finite() {
                return Err(format!("point {}: value is NaN or infinite", i + 1));
            }
            if f <= 0.0 {
                return Err(format!("point {}: frequency {f} Hz is not positive", i + 1));
            }
        }
        if let Some(i) = first_duplicate(&self.freq) {
            return Err(format!(
                "point {}: duplicated frequency {} Hz",
                i + 1,
                self.freq[i]
            ));
        }
        if let Some(s) = &self.sigma {
            if s.len() != self.freq.len() || s.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err("sigma must be finite and positive for every point".into());
            }
        }
        Ok(())
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.freq.len()
    }

    /// True when there is no point (never for a checked spectrum).
    pub fn is_empty(&self) -> bool {
        self.freq.is_empty()
    }

    /// Angular frequencies ω = 2πf in rad/s.
    pub fn omega(&self) -> Vec<f64> {
        self.freq
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect()
    }

    /// The points with `fmin ≤ f ≤ fmax` (either bound optional).
    pub fn band(&self, fmin: Option<f64>, fmax: Option<f64>) -> Spectrum {
        self.filter(|f, _| fmin.is_none_or(|lo| f >= lo) && fmax.is_none_or(|hi| f <= hi))
    }

    /// The points for which `keep(f, z)` is true.
    pub fn filter(&self, keep: impl Fn(f64, C64) -> bool) -> Spectrum {
        let mut out = Spectrum {
            freq: Vec::new(),
            z: Vec::new(),
            sigma: self.sigma.as_ref().map(|_| Vec::new()),
            label: self.label.clone(),
        };
        for i in 0..self.len() {
            if keep(self.freq[i], self.z[i]) {
                out.freq.push(self.freq[i]);
                out.z.push(self.z[i]);
                if let (Some(d), Some(s)) = (out.sigma.as_mut(), self.sigma.as_ref()) {
                    d.push(s[i]);
                }
            }
        }
        out
    }
}

/// Largest |Z| accepted (Ω): far above any measurable impedance (TΩ), low enough that sums of
/// squares of Z stay finite.
pub const MAX_ABS_Z_OHM: f64 = 1e20;
/// Smallest |Z| accepted (Ω): far below any measurable impedance (µΩ).
pub const MIN_ABS_Z_OHM: f64 = 1e-15;

impl Spectrum {
    /// Checks that every impedance is physical for fitting and testing: none zero, none
    /// below [`MIN_ABS_Z_OHM`] or above [`MAX_ABS_Z_OHM`] (where squares and products of Z
    /// overflow). The error names the 1-based point and its frequency.
    pub fn check_physical(&self) -> Result<(), String> {
        if !self.z.is_empty() && self.z.iter().all(|z| z.re == 0.0 && z.im == 0.0) {
            return Err("zero impedance at every point: not a measured spectrum".into());
        }
        for (i, (f, z)) in self.freq.iter().zip(&self.z).enumerate() {
            let m = z.norm();
            if m == 0.0 {
                return Err(format!("point {} (f = {f} Hz): zero impedance", i + 1));
            }
            if !m.is_finite() || m > MAX_ABS_Z_OHM {
                return Err(format!(
                    "point {} (f = {f} Hz): |Z| = {m:.3e} Ohm is non-physical (above {MAX_ABS_Z_OHM:e} Ohm: scale overflow)",
                    i + 1
                ));
            }
            if m < MIN_ABS_Z_OHM {
                return Err(format!(
                    "point {} (f = {f} Hz): |Z| = {m:.3e} Ohm is non-physical (below {MIN_ABS_Z_OHM:e} Ohm)",
                    i + 1
                ));
            }
        }
        Ok(())
    }
}

/// Index of the first frequency that repeats an earlier one (exact or within 1e-12 relative).
pub(crate) fn first_duplicate(freq: &[f64]) -> Option<usize> {
    let mut idx: Vec<usize> = (0..freq.len()).collect();
    idx.sort_by(|&a, &b| freq[a].total_cmp(&freq[b]).then(a.cmp(&b)));
    let mut worst: Option<usize> = None;
    for w in idx.windows(2) {
        let (a, b) = (freq[w[0]], freq[w[1]]);
        if (b - a).abs() <= 1e-12 * a.abs().max(b.abs()) {
            let later = w[0].max(w[1]);
            worst = Some(worst.map_or(later, |x: usize| x.min(later)));
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_points() {
        let z = vec![C64::new(1.0, -1.0); 3];
        assert!(Spectrum::new(vec![1.0, 2.0, 3.0], z.clone(), "a").is_ok());
        let e = Spectrum::new(vec![1.0, -2.0, 3.0], z.clone(), "a").unwrap_err();
        assert!(e.contains("point 2") && e.contains("not positive"), "{e}");
        let e = Spectrum::new(vec![1.0, 2.0, 1.0], z.clone(), "a").unwrap_err();
        assert!(e.contains("point 3") && e.contains("duplicated"), "{e}");
        let e = Spectrum::new(vec![1.0, f64::NAN, 3.0], z, "a").unwrap_err();
        assert!(e.contains("NaN"), "{e}");
        assert!(Spectrum::new(vec![], vec![], "a").is_err());
    }

    #[test]
    fn refuses_zero_and_overflowing_impedance() {
        let f = vec![1.0, 2.0, 3.0];
        let zero = Spectrum::new(f.clone(), vec![C64::new(0.0, 0.0); 3], "a").unwrap();
        assert!(zero
            .check_physical()
            .unwrap_err()
            .contains("zero impedance"));
        let huge = Spectrum::new(f.clone(), vec![C64::new(1e300, -1e300); 3], "a").unwrap();
        let e = huge.check_physical().unwrap_err();
        assert!(e.contains("point 1") && e.contains("overflow"), "{e}");
        let mut z = vec![C64::new(1e-6, -1e-6); 3];
        assert!(Spectrum::new(f.clone(), z.clone(), "a")
            .unwrap()
            .check_physical()
            .is_ok());
        z[1] = C64::new(0.0, 0.0);
        let e = Spectrum::new(f, z, "a")
            .unwrap()
            .check_physical()
            .unwrap_err();
        assert!(e.contains("point 2") && e.contains("zero"), "{e}");
    }

    #[test]
    fn band_keeps_inside_points() {
        let s = Spectrum::new(vec![1.0, 10.0, 100.0], vec![C64::new(1.0, 0.0); 3], "a").unwrap();
        assert_eq!(s.band(Some(5.0), None).freq, vec![10.0, 100.0]);
        assert_eq!(s.band(None, Some(10.0)).freq, vec![1.0, 10.0]);
    }
}
