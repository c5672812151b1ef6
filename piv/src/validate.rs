//! Validation of a raw vector field, outlier replacement and masks.
//!
//! Each test runs on the raw field and sets its own flag bit (see [`crate::field`]); a vector
//! is valid when no bit is set:
//! * signal-to-noise: `s2n < s2n_threshold` (Keane & Adrian 1992);
//! * global range: `u ∉ [u_min, u_max]` or `v ∉ [v_min, v_max]` [px/frame];
//! * normalised median test (Westerweel & Scarano 2005, doi:10.1007/s00348-005-0016-6), per
//!   component: with the neighbours Uᵢ in the (2n+1)² box (n = `median_size`, centre excluded,
//!   NaN/masked ignored), `U_m = median(Uᵢ)`, `r_m = median|Uᵢ − U_m|`, the vector fails when
//!   `|U₀ − U_m| / (r_m + ε) > r*` for u or for v (ε = 0.1 px, r* = 2 by default). With
//!   `median_includes_centre` the median U_m also includes U₀ (OpenPIV's variant); the residual
//!   median always excludes it.
//!
//! Replacement (local mean): flagged vectors are set to NaN and then, in sweeps, every NaN that
//! has finite neighbours in the (2k+1)² box (centre excluded) takes their mean, all points of a
//! sweep updated together, until no value changes by more than `tol` or `max_iter` sweeps.
//!
//! Masks mark pixels to ignore (the blade, the wall): a window is skipped when its centre pixel
//! is masked. A mask is a grey image (non-zero = masked) or a TOML with `[[rect]]` tables
//! (`x0, y0, x1, y1` [px], inclusive–exclusive) and `[[polygon]]` tables (`points = [[x, y], …]`
//! [px]).

use std::path::Path;

use serde::Serialize;

use crate::field::{
    median, VectorField, FLAG_GLOBAL, FLAG_MASKED, FLAG_MEDIAN, FLAG_NAN, FLAG_S2N,
};
use crate::PivError;

/// Thresholds of the validation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ValidationSettings {
    /// Minimum signal-to-noise ratio (`None` = no test).
    pub s2n_threshold: Option<f64>,
    /// Global range of u [px/frame] (`None` = no test).
    pub u_range: Option<(f64, f64)>,
    /// Global range of v [px/frame].
    pub v_range: Option<(f64, f64)>,
    /// Normalised median test: ε [px/frame] and r* (`None` = no test).
    pub median: Option<(f64, f64)>,
    /// Neighbourhood half-size n of the median test.
    pub median_size: usize,
    /// Include the centre vector in U_m (OpenPIV's variant).
    pub median_includes_centre: bool,
}

impl Default for ValidationSettings {
    fn default() -> Self {
        ValidationSettings {
            s2n_threshold: Some(1.2),
            u_range: None,
            v_range: None,
            median: Some((0.1, 2.0)),
            median_size: 1,
            median_includes_centre: false,
        }
    }
}

/// Counts of the flags set by [`validate`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Validity {
    pub nan: usize,
    pub masked: usize,
    pub s2n: usize,
    pub global: usize,
    pub median: usize,
    pub valid: usize,
}

/// Sets the flags of `field` (keeping NaN and mask flags) and returns the counts.
pub fn validate(field: &mut VectorField, s: &ValidationSettings) -> Validity {
    let n = field.len();
    for k in 0..n {
        field.flags[k] &= FLAG_NAN | FLAG_MASKED;
        if !(field.u[k].is_finite() && field.v[k].is_finite()) && field.flags[k] & FLAG_MASKED == 0
        {
            field.flags[k] |= FLAG_NAN;
        }
    }
    for k in 0..n {
        if field.flags[k] != 0 {
            continue;
        }
        if let Some(t) = s.s2n_threshold {
            if field.s2n[k] < t || field.s2n[k].is_nan() {
                field.flags[k] |= FLAG_S2N;
            }
        }
        let out = |x: f64, r: Option<(f64, f64)>| r.is_some_and(|(lo, hi)| x < lo || x > hi);
        if out(field.u[k], s.u_range) || out(field.v[k], s.v_range) {
            field.flags[k] |= FLAG_GLOBAL;
        }
    }
    if let Some((eps, thr)) = s.median {
        let flags: Vec<bool> = (0..n)
            .map(|k| {
                field.u[k].is_finite()
                    && field.v[k].is_finite()
                    && (norm_median_residual(field, k, 0, s) > thr
                        || norm_median_residual(field, k, 1, s) > thr)
                    && eps.is_finite()
            })
            .collect();
        for (k, f) in flags.into_iter().enumerate() {
            if f {
                field.flags[k] |= FLAG_MEDIAN;
            }
        }
    }
    count(field)
}

fn count(field: &VectorField) -> Validity {
    let c = |bit: u8| field.flags.iter().filter(|&&f| f & bit != 0).count();
    Validity {
        nan: c(FLAG_NAN),
        masked: c(FLAG_MASKED),
        s2n: c(FLAG_S2N),
        global: c(FLAG_GLOBAL),
        median: c(FLAG_MEDIAN),
        valid: field.valid_count(),
    }
}

/// Normalised median residual r₀* of component `comp` (0 = u, 1 = v) at vector `k`;
/// 0 when it has no finite neighbour.
pub fn norm_median_residual(
    field: &VectorField,
    k: usize,
    comp: usize,
    s: &ValidationSettings,
) -> f64 {
    let c = if comp == 0 { &field.u } else { &field.v };
    let (eps, _) = s.median.unwrap_or((0.1, 2.0));
    let (i, j) = (k / field.cols, k % field.cols);
    let m = s.median_size.max(1);
    let mut nb = Vec::with_capacity((2 * m + 1).pow(2));
    for ii in i.saturating_sub(m)..=(i + m).min(field.rows - 1) {
        for jj in j.saturating_sub(m)..=(j + m).min(field.cols - 1) {
            let q = ii * field.cols + jj;
            if q != k && c[q].is_finite() && field.flags[q] & FLAG_MASKED == 0 {
                nb.push(c[q]);
            }
        }
    }
    if nb.is_empty() {
        return 0.0;
    }
    let um = if s.median_includes_centre {
        let mut with = nb.clone();
        with.push(c[k]);
        median(&mut with)
    } else {
        median(&mut nb.clone())
    };
    let mut res: Vec<f64> = nb.iter().map(|x| (x - um).abs()).collect();
    let rm = median(&mut res);
    (c[k] - um).abs() / (rm + eps)
}

/// Replaces flagged vectors by the local mean of their neighbours (module docs); marks them
/// `replaced`. Vectors with no finite neighbour after `max_iter` sweeps stay NaN.
pub fn replace_outliers(field: &mut VectorField, max_iter: usize, tol: f64, kernel: usize) {
    let (rows, cols) = (field.rows, field.cols);
    let n = field.len();
    let bad: Vec<bool> = (0..n)
        .map(|k| field.flags[k] != 0 && field.flags[k] & FLAG_MASKED == 0)
        .collect();
    for k in 0..n {
        if bad[k] {
            field.u[k] = f64::NAN;
            field.v[k] = f64::NAN;
            field.replaced[k] = true;
        }
    }
    let kk = kernel.max(1);
    for _ in 0..max_iter.max(1) {
        let (mut nu, mut nv) = (field.u.clone(), field.v.clone());
        let mut change: f64 = 0.0;
        for k in 0..n {
            if !bad[k] {
                continue;
            }
            let (i, j) = (k / cols, k % cols);
            let (mut su, mut sv, mut cnt) = (0.0, 0.0, 0usize);
            for ii in i.saturating_sub(kk)..=(i + kk).min(rows - 1) {
                for jj in j.saturating_sub(kk)..=(j + kk).min(cols - 1) {
                    let q = ii * cols + jj;
                    if q != k
                        && field.u[q].is_finite()
                        && field.v[q].is_finite()
                        && field.flags[q] & FLAG_MASKED == 0
                    {
                        su += field.u[q];
                        sv += field.v[q];
                        cnt += 1;
                    }
                }
            }
            if cnt > 0 {
                let (a, b) = (su / cnt as f64, sv / cnt as f64);
                let d = if field.u[k].is_finite() {
                    (a - field.u[k]).abs().max((b - field.v[k]).abs())
                } else {
                    f64::INFINITY
                };
                change = change.max(d);
                nu[k] = a;
                nv[k] = b;
            }
        }
        field.u = nu;
        field.v = nv;
        if change <= tol {
            break;
        }
    }
}

/// Pixels to ignore, `masked[row * width + col]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mask {
    pub width: usize,
    pub height: usize,
    pub masked: Vec<bool>,
}

impl Mask {
    /// An empty mask.
    pub fn new(width: usize, height: usize) -> Mask {
        Mask {
            width,
            height,
            masked: vec![false; width * height],
        }
    }

    /// Masks the pixels around which a `window × window` px box of `img` has a grey-value
    /// standard deviation below `min_std` [grey levels]: empty background, where a window holds
    /// only camera noise and its correlation peak is noise (PIVlab's and OpenPIV's users mask
    /// such regions by hand). Box sums from summed-area tables, O(pixels). The box is clipped
    /// at the frame's edges.
    pub fn low_contrast(img: &crate::image_io::Image, window: usize, min_std: f64) -> Mask {
        let (w, h) = (img.width, img.height);
        let mut mask = Mask::new(w, h);
        if w == 0 || h == 0 || !(min_std > 0.0) {
            return mask;
        }
        // Summed-area tables of g and g² with a zero first row and column.
        let mut s1 = vec![0.0f64; (w + 1) * (h + 1)];
        let mut s2 = vec![0.0f64; (w + 1) * (h + 1)];
        for r in 0..h {
            let (mut a1, mut a2) = (0.0, 0.0);
            for c in 0..w {
                let g = img.get(c, r) as f64;
                a1 += g;
                a2 += g * g;
                s1[(r + 1) * (w + 1) + c + 1] = s1[r * (w + 1) + c + 1] + a1;
                s2[(r + 1) * (w + 1) + c + 1] = s2[r * (w + 1) + c + 1] + a2;
            }
        }
        let half = window.max(1) / 2;
        let box_sum = |t: &[f64], r0: usize, r1: usize, c0: usize, c1: usize| {
            t[r1 * (w + 1) + c1] - t[r0 * (w + 1) + c1] - t[r1 * (w + 1) + c0]
                + t[r0 * (w + 1) + c0]
        };
        for r in 0..h {
            let (r0, r1) = (r.saturating_sub(half), (r + half).min(h));
            for c in 0..w {
                let (c0, c1) = (c.saturating_sub(half), (c + half).min(w));
                let n = ((r1 - r0) * (c1 - c0)) as f64;
                let m = box_sum(&s1, r0, r1, c0, c1) / n;
                let var = (box_sum(&s2, r0, r1, c0, c1) / n - m * m).max(0.0);
                mask.masked[r * w + c] = var.sqrt() < min_std;
            }
        }
        mask
    }

    /// Masks every pixel masked in `other` too (same size; a mismatch leaves `self` as it is).
    pub fn union(&mut self, other: &Mask) {
        if (self.width, self.height) == (other.width, other.height) {
            for (a, &b) in self.masked.iter_mut().zip(&other.masked) {
                *a |= b;
            }
        }
    }

    /// Whether the pixel containing image point (x, y) [px] is masked; outside = masked.
    pub fn is_masked(&self, x: f64, y: f64) -> bool {
        if !(x >= 0.0 && y >= 0.0) {
            return true;
        }
        let (c, r) = (x.floor() as usize, y.floor() as usize);
        if c >= self.width || r >= self.height {
            return true;
        }
        self.masked[r * self.width + c]
    }

    /// Reads a mask for a `width × height` frame: `.toml` as rectangles/polygons, anything
    /// else as an image (non-zero = masked, must have the frame's size).
    pub fn read(path: &Path, width: usize, height: usize) -> Result<Mask, PivError> {
        let is_toml = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
        if is_toml {
            let text = std::fs::read_to_string(path)
                .map_err(|e| PivError::file(path, format!("cannot read: {e}")))?;
            return Mask::from_toml_str(&text, width, height).map_err(|m| PivError::file(path, m));
        }
        let img = crate::image_io::read_image(path)?;
        if (img.width, img.height) != (width, height) {
            return Err(PivError::file(
                path,
                format!(
                    "mask is {}×{} px but the frames are {width}×{height} px",
                    img.width, img.height
                ),
            ));
        }
        Ok(Mask {
            width,
            height,
            masked: img.data.iter().map(|&g| g > 0.0).collect(),
        })
    }

    /// Parses `[[rect]]` and `[[polygon]]` tables (module docs); errors name the table.
    pub fn from_toml_str(text: &str, width: usize, height: usize) -> Result<Mask, String> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| e.message().to_string())?;
        let mut mask = Mask::new(width, height);
        let num = |v: &toml::Value, what: &str| -> Result<f64, String> {
            v.as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .ok_or_else(|| format!("{what} must be a number"))
        };
        for (key, value) in &table {
            let items = value
                .as_array()
                .ok_or_else(|| format!("`{key}` must be an array of tables ([[{key}]])"))?;
            for (idx, item) in items.iter().enumerate() {
                let t = item
                    .as_table()
                    .ok_or_else(|| format!("{key}[{idx}] must be a table"))?;
                let get = |name: &str| -> Result<f64, String> {
                    let v = t
                        .get(name)
                        .ok_or_else(|| format!("{key}[{idx}]: missing key `{name}`"))?;
                    num(v, &format!("{key}[{idx}].{name}"))
                };
                match key.as_str() {
                    "rect" => {
                        let (x0, y0, x1, y1) = (get("x0")?, get("y0")?, get("x1")?, get("y1")?);
                        for r in 0..height {
                            let yc = r as f64 + 0.5;
                            for c in 0..width {
                                let xc = c as f64 + 0.5;
                                if xc >= x0 && xc < x1 && yc >= y0 && yc < y1 {
                                    mask.masked[r * width + c] = true;
                                }
                            }
                        }
                    }
                    "polygon" => {
                        let pts = t
                            .get("points")
                            .and_then(|p| p.as_array())
                            .ok_or_else(|| format!("polygon[{idx}]: missing array `points`"))?;
                        let mut poly = Vec::with_capacity(pts.len());
                        for (pi, p) in pts.iter().enumerate() {
                            let xy = p.as_array().filter(|a| a.len() == 2).ok_or_else(|| {
                                format!("polygon[{idx}].points[{pi}] must be [x, y]")
                            })?;
                            poly.push((num(&xy[0], "x")?, num(&xy[1], "y")?));
                        }
                        if poly.len() < 3 {
                            return Err(format!("polygon[{idx}] needs at least 3 points"));
                        }
                        for r in 0..height {
                            for c in 0..width {
                                if point_in_polygon(c as f64 + 0.5, r as f64 + 0.5, &poly) {
                                    mask.masked[r * width + c] = true;
                                }
                            }
                        }
                    }
                    other => {
                        return Err(format!(
                            "unknown table `{other}` (expected [[rect]] or [[polygon]])"
                        ))
                    }
                }
            }
        }
        Ok(mask)
    }
}

/// Even–odd rule.
fn point_in_polygon(x: f64, y: f64, poly: &[(f64, f64)]) -> bool {
    let mut inside = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (xi, yi) = poly[i];
        let (xj, yj) = poly[j];
        if (yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi {
            inside = !inside;
        }
        j = i;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn low_contrast_mask_marks_empty_background_only() {
        // Left half: uniform grey 20 with ±2 alternating noise (std 2); right half: a
        // checkerboard of 0/100 (std 50).
        let mut img = crate::image_io::Image::new(64, 32);
        for r in 0..32 {
            for c in 0..64 {
                img.data[r * 64 + c] = if c < 32 {
                    if (r + c) % 2 == 0 {
                        22.0
                    } else {
                        18.0
                    }
                } else if (r / 2 + c / 2) % 2 == 0 {
                    100.0
                } else {
                    0.0
                };
            }
        }
        let m = Mask::low_contrast(&img, 16, 5.0);
        assert!(m.is_masked(8.5, 16.5) && m.is_masked(20.5, 4.5));
        assert!(!m.is_masked(40.5, 16.5) && !m.is_masked(60.5, 30.5));
        // Brute-force std of the box around (col 24, row 16): 16 px box straddling nothing
        // bright → masked; around col 30 the box reaches the checkerboard → not masked.
        assert!(!m.is_masked(30.5, 16.5));
        let mut u = Mask::new(64, 32);
        u.union(&m);
        assert_eq!(u, m);
        assert!(!Mask::low_contrast(&img, 16, 0.0).masked.iter().any(|&b| b));
    }

    fn field(rows: usize, cols: usize, u: Vec<f64>, v: Vec<f64>) -> VectorField {
        let n = rows * cols;
        VectorField {
            rows,
            cols,
            x: (0..cols).map(|j| j as f64).collect(),
            y: (0..rows).map(|i| i as f64).collect(),
            u,
            v,
            s2n: vec![2.0; n],
            flags: vec![0; n],
            replaced: vec![false; n],
            window: 32,
            search: 32,
            step: 16,
        }
    }

    /// Westerweel & Scarano's normalised residual on a hand-computed 3×3 case.
    #[test]
    fn normalised_median_by_hand() {
        // Neighbours of the centre: 1, 2, 3, 4, 5, 6, 7, 8 → U_m = 4.5; |Uᵢ − U_m| = 3.5, 2.5,
        // 1.5, 0.5, 0.5, 1.5, 2.5, 3.5 → r_m = 2; centre 10: r* = 5.5 / 2.1.
        let u = vec![1.0, 2.0, 3.0, 4.0, 10.0, 5.0, 6.0, 7.0, 8.0];
        let f = field(3, 3, u, vec![0.0; 9]);
        let s = ValidationSettings::default();
        let r = norm_median_residual(&f, 4, 0, &s);
        assert!((r - 5.5 / 2.1).abs() < 1e-12, "{r}");
        // With the centre in the median: U_m = median(1..8, 10) = 5 → residuals 4,3,2,1,0,1,2,3
        // → r_m = 2; r* = 5 / 2.1.
        let s2 = ValidationSettings {
            median_includes_centre: true,
            ..s
        };
        assert!((norm_median_residual(&f, 4, 0, &s2) - 5.0 / 2.1).abs() < 1e-12);
    }

    #[test]
    fn injected_outliers_are_caught_and_replaced() {
        let (rows, cols) = (12, 14);
        let mut u = vec![0.0; rows * cols];
        let mut v = vec![0.0; rows * cols];
        for i in 0..rows {
            for j in 0..cols {
                // Smooth shear with small noise.
                u[i * cols + j] = 2.0 + 0.1 * i as f64 + 0.01 * ((i * 7 + j * 3) % 5) as f64;
                v[i * cols + j] = -1.0 + 0.05 * j as f64;
            }
        }
        let bad = [(3, 4), (7, 10), (0, 0), (11, 13), (5, 5)];
        for &(i, j) in &bad {
            u[i * cols + j] += 6.0;
            v[i * cols + j] -= 4.0;
        }
        let truth_u = 2.0 + 0.1 * 5.0;
        let mut f = field(rows, cols, u, v);
        let c = validate(&mut f, &ValidationSettings::default());
        for &(i, j) in &bad {
            assert_ne!(
                f.flags[i * cols + j] & FLAG_MEDIAN,
                0,
                "({i},{j}) not caught"
            );
        }
        assert_eq!(c.median, bad.len(), "false positives: {c:?}");
        replace_outliers(&mut f, 10, 1e-3, 2);
        let k = 5 * cols + 5;
        assert!(
            f.replaced[k] && (f.u[k] - truth_u).abs() < 0.1,
            "{}",
            f.u[k]
        );
    }

    #[test]
    fn masks_from_toml() {
        let m = Mask::from_toml_str(
            "[[rect]]\nx0 = 2\ny0 = 0\nx1 = 4\ny1 = 3\n[[polygon]]\npoints = [[6,6],[9,6],[9,9]]\n",
            10,
            10,
        )
        .unwrap();
        assert!(m.is_masked(2.5, 0.5) && m.is_masked(3.9, 2.9));
        assert!(!m.is_masked(4.1, 1.0) && !m.is_masked(1.9, 1.0));
        assert!(m.is_masked(8.5, 7.5) && !m.is_masked(6.5, 8.5));
        let e = Mask::from_toml_str("[[rect]]\nx0 = 2\n", 10, 10).unwrap_err();
        assert!(e.contains("rect[0]: missing key `y0`"), "{e}");
    }
}
