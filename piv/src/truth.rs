//! The velocity field a PIV run on rendered frames should find, from the simulator's own
//! particles, and the agreement of a measured field with it.
//!
//! `tribospread spread --render-frames DIR` writes, per frame, the rendered image
//! (`frame_NNNNN.png`), the particles it shows with their velocities (`frame_NNNNN.csv`,
//! [`crate::render::ParticleTable`]) and once the camera (`camera.toml`, [`RenderedCamera`]).
//! A PIV window sees the grey pattern of the particle surfaces inside it, so the like-for-like
//! reference of a window is the **pixel-weighted mean velocity of the particles visible in it**:
//!
//! `u_ref = Σ_pixels v_x(id(p)) / N_p`, `v_ref = −Σ_pixels v_z(id(p)) / N_p`,
//!
//! over the `N_p` pixels of the interrogation window (its `window × window` px square around
//! the reported centre) that show a particle, `id(p)` from [`crate::render::visible_particles`]
//! (same discs, same occlusion as the rendered frame). Lab frame, image axes (u rightward,
//! v downward), m/s. A particle's velocity is the mean of its velocities in frame A and frame B
//! (the displacement between the frames is what PIV measures; particles are matched between the
//! two tables by their radius and predicted position), or its frame-A velocity when unmatched.
//! The window's *coverage* is `N_p / window²`; windows below a minimum coverage (half by
//! default) show mostly background and are left out of the comparison, as an experimentalist
//! masks the empty part of a frame.
//!
//! [`Agreement`] states, over the covered windows: how many PIV vectors are valid; RMS, median
//! and median-absolute differences of u and v [mm/s]; Pearson correlation of u and of v; and the
//! least-squares gain `k = Σ(u_p u_r + v_p v_r)/Σ(u_r² + v_r²)` of the PIV field over the
//! reference, which is 1 for a right calibration and moves one-for-one with a wrong image scale
//! or frame interval (k = 1.2 for a scale 20 % too large).

use std::path::Path;

use serde::Serialize;

use crate::field::{median, VectorField};
use crate::render::{visible_particles, Camera, ParticleTable, NO_PARTICLE};
use crate::PivError;

/// The camera of rendered frames, as `camera.toml` describes it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RenderedCamera {
    /// Scale, frame size and origin (the rendering settings beyond these are not needed).
    pub camera: Camera,
    /// Time between consecutive frames [s].
    pub dt_s: f64,
    /// Slab next to the glass that was rendered [m], when given.
    pub slab_m: Option<f64>,
    /// Blade speed of the run [m/s], when given.
    pub blade_speed_m_s: Option<f64>,
}

impl RenderedCamera {
    /// Parses `camera.toml`: `um_per_px`, `dt_s`, `origin_x_m`, `origin_z_m`, `width_px`,
    /// `height_px` required; `slab_m`, `blade_speed_m_s`, `first_frame_t_s` optional.
    /// `source` names the file in errors.
    pub fn from_toml_str(text: &str, source: &str) -> Result<RenderedCamera, PivError> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            PivError::Settings(format!("{source}: {}", e.message()))
        })?;
        let num = |key: &str| -> Result<Option<f64>, PivError> {
            match table.get(key) {
                None => Ok(None),
                Some(v) => v
                    .as_float()
                    .or_else(|| v.as_integer().map(|i| i as f64))
                    .filter(|x| x.is_finite())
                    .map(Some)
                    .ok_or_else(|| {
                        PivError::Settings(format!("{source}: key `{key}` must be a finite number"))
                    }),
            }
        };
        let need = |key: &str| -> Result<f64, PivError> {
            num(key)?.ok_or_else(|| PivError::Settings(format!("{source}: key `{key}` missing")))
        };
        for key in table.keys() {
            if ![
                "um_per_px",
                "dt_s",
                "origin_x_m",
                "origin_z_m",
                "width_px",
                "height_px",
                "slab_m",
                "blade_speed_m_s",
                "first_frame_t_s",
            ]
            .contains(&key.as_str())
            {
                return Err(PivError::Settings(format!(
                    "{source}: unknown key `{key}` (a camera.toml of spread --render-frames)"
                )));
            }
        }
        let um = need("um_per_px")?;
        let dt = need("dt_s")?;
        let (w, h) = (need("width_px")?, need("height_px")?);
        if !(um > 0.0) || !(dt > 0.0) {
            return Err(PivError::Settings(format!(
                "{source}: um_per_px and dt_s must be > 0"
            )));
        }
        if !(w >= 1.0 && h >= 1.0 && w.fract() == 0.0 && h.fract() == 0.0 && w * h < 1e9) {
            return Err(PivError::Settings(format!(
                "{source}: width_px and height_px must be whole numbers ≥ 1"
            )));
        }
        let mut camera = Camera::new(um * 1e-6, w as usize, h as usize);
        camera.origin_x = need("origin_x_m")?;
        camera.origin_z = need("origin_z_m")?;
        Ok(RenderedCamera {
            camera,
            dt_s: dt,
            slab_m: num("slab_m")?,
            blade_speed_m_s: num("blade_speed_m_s")?,
        })
    }

    /// Reads `camera.toml`.
    pub fn read(path: &Path) -> Result<RenderedCamera, PivError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| PivError::file(path, format!("cannot read: {e}")))?;
        RenderedCamera::from_toml_str(&text, &path.display().to_string())
    }
}

/// The simulator's velocity on a PIV grid (lab frame, image axes, m/s).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReferenceField {
    pub rows: usize,
    pub cols: usize,
    /// Window-centre x of each column [px].
    pub x: Vec<f64>,
    /// Window-centre y of each row [px] (downward).
    pub y: Vec<f64>,
    /// Pixel-weighted mean velocity of the visible particles, +x [m/s]; NaN where none.
    pub u: Vec<f64>,
    /// The same, +y = downward [m/s].
    pub v: Vec<f64>,
    /// Fraction of the window's pixels that show a particle.
    pub coverage: Vec<f64>,
    /// Interrogation window [px].
    pub window: usize,
}

/// Velocity of each particle of `a`: the mean of its velocities in `a` and `b` where it is
/// found in `b` (same radius, nearest to `x_a + v_a·dt`, closer than half its radius),
/// otherwise its velocity in `a`. Returns (vx, vz, matched count).
pub fn midpoint_velocities(
    a: &ParticleTable,
    b: Option<&ParticleTable>,
    dt_s: f64,
) -> (Vec<f64>, Vec<f64>, usize) {
    let mut vx = a.vx.clone();
    let mut vz = a.vz.clone();
    let Some(b) = b else {
        return (vx, vz, 0);
    };
    // Index of b by radius bits: radii come from a continuous distribution and are written in
    // round-trip form, so equal bits identify the same body (ties resolved by position).
    let mut by_radius: std::collections::HashMap<u64, Vec<usize>> =
        std::collections::HashMap::new();
    for j in 0..b.len() {
        by_radius.entry(b.radius[j].to_bits()).or_default().push(j);
    }
    let mut matched = 0;
    for i in 0..a.len() {
        let Some(cands) = by_radius.get(&a.radius[i].to_bits()) else {
            continue;
        };
        let (px, pz) = (a.x[i] + a.vx[i] * dt_s, a.z[i] + a.vz[i] * dt_s);
        let best = cands
            .iter()
            .map(|&j| (j, (b.x[j] - px).hypot(b.z[j] - pz)))
            .min_by(|p, q| p.1.total_cmp(&q.1));
        if let Some((j, d)) = best {
            if d < 0.5 * a.radius[i] {
                vx[i] = 0.5 * (a.vx[i] + b.vx[j]);
                vz[i] = 0.5 * (a.vz[i] + b.vz[j]);
                matched += 1;
            }
        }
    }
    (vx, vz, matched)
}

/// The reference field on the grid of `x`, `y` (window centres [px]) with `window` px windows,
/// from the particles of frame A (`a`) and, for the midpoint velocity, frame B (`b`).
pub fn reference_field(
    a: &ParticleTable,
    b: Option<&ParticleTable>,
    cam: &RenderedCamera,
    x: &[f64],
    y: &[f64],
    window: usize,
) -> Result<ReferenceField, PivError> {
    if window == 0 {
        return Err(PivError::Settings(
            "reference field: window must be ≥ 1 px".into(),
        ));
    }
    let c = &cam.camera;
    let ids = visible_particles(&a.slice(), c)?;
    let (vx, vz, _) = midpoint_velocities(a, b, cam.dt_s);
    let (rows, cols) = (y.len(), x.len());
    let mut out = ReferenceField {
        rows,
        cols,
        x: x.to_vec(),
        y: y.to_vec(),
        u: vec![f64::NAN; rows * cols],
        v: vec![f64::NAN; rows * cols],
        coverage: vec![0.0; rows * cols],
        window,
    };
    let half = window as f64 / 2.0;
    let span = |centre: f64, len: usize| {
        let lo = (centre - half).round().max(0.0) as usize;
        let hi = ((centre + half).round().max(0.0) as usize).min(len);
        (lo, hi)
    };
    for (i, &yc) in y.iter().enumerate() {
        let (r0, r1) = span(yc, c.height);
        for (j, &xc) in x.iter().enumerate() {
            let (c0, c1) = span(xc, c.width);
            let (mut n, mut su, mut sv) = (0usize, 0.0, 0.0);
            for row in r0..r1 {
                for col in c0..c1 {
                    let id = ids[row * c.width + col];
                    if id != NO_PARTICLE {
                        n += 1;
                        su += vx[id as usize];
                        sv -= vz[id as usize];
                    }
                }
            }
            let k = i * cols + j;
            out.coverage[k] = n as f64 / (window * window) as f64;
            if n > 0 {
                out.u[k] = su / n as f64;
                out.v[k] = sv / n as f64;
            }
        }
    }
    Ok(out)
}

impl ReferenceField {
    /// Time average over fields of one grid: per window, the mean velocity over the fields in
    /// which its coverage is at least `min_coverage`, and the mean coverage over all fields.
    /// `None` when the grids differ or `fields` is empty.
    pub fn time_average(fields: &[ReferenceField], min_coverage: f64) -> Option<ReferenceField> {
        let first = fields.first()?;
        if fields.iter().any(|f| {
            f.rows != first.rows || f.cols != first.cols || f.x != first.x || f.y != first.y
        }) {
            return None;
        }
        let mut out = first.clone();
        for k in 0..first.u.len() {
            let (mut n, mut su, mut sv, mut cov) = (0usize, 0.0, 0.0, 0.0);
            for f in fields {
                cov += f.coverage[k];
                if f.coverage[k] >= min_coverage && f.u[k].is_finite() && f.v[k].is_finite() {
                    n += 1;
                    su += f.u[k];
                    sv += f.v[k];
                }
            }
            out.coverage[k] = cov / fields.len() as f64;
            (out.u[k], out.v[k]) = if n > 0 {
                (su / n as f64, sv / n as f64)
            } else {
                (f64::NAN, f64::NAN)
            };
        }
        Some(out)
    }
}

/// Agreement of a PIV field with the reference, over the windows covered by particles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Agreement {
    /// Minimum coverage of a compared window.
    pub min_coverage: f64,
    /// Windows of the grid.
    pub windows: usize,
    /// Windows with coverage ≥ `min_coverage` (and a reference velocity).
    pub covered: usize,
    /// Covered windows whose PIV vector is valid (the compared ones).
    pub valid: usize,
    /// `valid / covered`.
    pub valid_fraction: f64,
    /// RMS of u_piv − u_sim and of v_piv − v_sim [mm/s].
    pub rms_du_mm_s: f64,
    pub rms_dv_mm_s: f64,
    /// Median of the signed differences (bias) [mm/s].
    pub median_du_mm_s: f64,
    pub median_dv_mm_s: f64,
    /// Median of the absolute differences [mm/s].
    pub median_abs_du_mm_s: f64,
    pub median_abs_dv_mm_s: f64,
    /// Pearson correlation of u_piv with u_sim, and of v.
    pub correlation_u: f64,
    pub correlation_v: f64,
    /// Least-squares gain of the PIV field over the reference (1 = right calibration).
    pub gain: f64,
    /// RMS of the reference u and v over the compared windows [mm/s] (the scale of the flow).
    pub rms_u_sim_mm_s: f64,
    pub rms_v_sim_mm_s: f64,
    /// Median of the reference u and of the PIV u over the compared windows [mm/s].
    pub median_u_sim_mm_s: f64,
    pub median_u_piv_mm_s: f64,
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    if a.len() < 2 {
        return f64::NAN;
    }
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    sab / (saa * sbb).sqrt()
}

/// Compares `field` (px/frame, converted with `m_per_px / dt_s`, the calibration the PIV run
/// used) with `reference` on the same grid, over the windows with coverage ≥ `min_coverage`.
pub fn compare(
    field: &VectorField,
    m_per_s_per_px_frame: f64,
    reference: &ReferenceField,
    min_coverage: f64,
) -> Result<Agreement, PivError> {
    if field.rows != reference.rows
        || field.cols != reference.cols
        || field.x != reference.x
        || field.y != reference.y
    {
        return Err(PivError::Settings(format!(
            "comparison: PIV grid {}×{} differs from the reference grid {}×{}",
            field.rows, field.cols, reference.rows, reference.cols
        )));
    }
    let mut covered = 0;
    let (mut up, mut vp, mut ur, mut vr) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..field.len() {
        if !(reference.coverage[k] >= min_coverage
            && reference.u[k].is_finite()
            && reference.v[k].is_finite())
        {
            continue;
        }
        covered += 1;
        if field.is_valid(k) && field.u[k].is_finite() && field.v[k].is_finite() {
            up.push(field.u[k] * m_per_s_per_px_frame * 1e3);
            vp.push(field.v[k] * m_per_s_per_px_frame * 1e3);
            ur.push(reference.u[k] * 1e3);
            vr.push(reference.v[k] * 1e3);
        }
    }
    let n = up.len();
    let rms = |a: &[f64], b: &[f64]| {
        (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
    };
    let diffs = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<f64>>();
    let (mut du, mut dv) = (diffs(&up, &ur), diffs(&vp, &vr));
    let mut adu: Vec<f64> = du.iter().map(|d| d.abs()).collect();
    let mut adv: Vec<f64> = dv.iter().map(|d| d.abs()).collect();
    let num: f64 = (0..n).map(|k| up[k] * ur[k] + vp[k] * vr[k]).sum();
    let den: f64 = (0..n).map(|k| ur[k] * ur[k] + vr[k] * vr[k]).sum();
    let zeros = vec![0.0; n];
    Ok(Agreement {
        min_coverage,
        windows: field.len(),
        covered,
        valid: n,
        valid_fraction: if covered > 0 {
            n as f64 / covered as f64
        } else {
            f64::NAN
        },
        rms_du_mm_s: rms(&up, &ur),
        rms_dv_mm_s: rms(&vp, &vr),
        median_du_mm_s: median(&mut du),
        median_dv_mm_s: median(&mut dv),
        median_abs_du_mm_s: median(&mut adu),
        median_abs_dv_mm_s: median(&mut adv),
        correlation_u: pearson(&up, &ur),
        correlation_v: pearson(&vp, &vr),
        gain: if den > 0.0 { num / den } else { f64::NAN },
        rms_u_sim_mm_s: rms(&ur, &zeros),
        rms_v_sim_mm_s: rms(&vr, &zeros),
        median_u_sim_mm_s: median(&mut ur.clone()),
        median_u_piv_mm_s: median(&mut up.clone()),
    })
}

/// CSV of a comparison: `x_px,y_px,u_piv_m_s,v_piv_m_s,u_sim_m_s,v_sim_m_s,coverage,valid`
/// (v downward, lab frame; `nan` where none).
pub fn comparison_csv(
    field: &VectorField,
    m_per_s_per_px_frame: f64,
    reference: &ReferenceField,
) -> String {
    let f = |x: f64| {
        if x.is_finite() {
            format!("{x:.6e}")
        } else {
            "nan".into()
        }
    };
    let mut out =
        String::from("x_px,y_px,u_piv_m_s,v_piv_m_s,u_sim_m_s,v_sim_m_s,coverage,valid\n");
    for i in 0..reference.rows.min(field.rows) {
        for j in 0..reference.cols.min(field.cols) {
            let k = i * reference.cols + j;
            out.push_str(&format!(
                "{},{},{},{},{},{},{:.4},{}\n",
                reference.x[j],
                reference.y[i],
                f(field.u[k] * m_per_s_per_px_frame),
                f(field.v[k] * m_per_s_per_px_frame),
                f(reference.u[k]),
                f(reference.v[k]),
                reference.coverage[k],
                u8::from(field.is_valid(k))
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera_toml() -> &'static str {
        "um_per_px = 5\ndt_s = 2e-4\norigin_x_m = 0.0\norigin_z_m = 6.4e-4\nwidth_px = 128\n\
         height_px = 128\nslab_m = 1.5e-4\nblade_speed_m_s = 0.05\nfirst_frame_t_s = 0.05\n"
    }

    #[test]
    fn camera_file_is_read_and_checked() {
        let c = RenderedCamera::from_toml_str(camera_toml(), "camera.toml").unwrap();
        assert_eq!((c.camera.width, c.camera.height), (128, 128));
        assert!((c.camera.m_per_px - 5e-6).abs() < 1e-18 && c.dt_s == 2e-4);
        assert_eq!(c.camera.to_pixel(0.0, 6.4e-4), (0.0, 0.0));
        let e = RenderedCamera::from_toml_str("um_per_px = 5\n", "cam.toml").unwrap_err();
        assert!(e.to_string().contains("cam.toml") && e.to_string().contains("dt_s"));
        let e = RenderedCamera::from_toml_str(&format!("{}bogus = 1\n", camera_toml()), "c")
            .unwrap_err();
        assert!(e.to_string().contains("bogus"), "{e}");
    }

    #[test]
    fn window_reference_is_the_pixel_weighted_visible_velocity() {
        let cam = RenderedCamera::from_toml_str(camera_toml(), "camera.toml").unwrap();
        // Two particles of radius 40 µm (8 px): A far at col 32, B near at col 40 (overlapping,
        // B on top), both at row 32; a third, alone, at (96, 96).
        let s = 5e-6;
        let t = ParticleTable {
            x: vec![32.0 * s, 40.0 * s, 96.0 * s],
            z: vec![(128.0 - 32.0) * s, (128.0 - 32.0) * s, (128.0 - 96.0) * s],
            depth: vec![1e-4, 0.0, 0.0],
            radius: vec![40e-6; 3],
            vx: vec![0.01, 0.03, -0.02],
            vz: vec![0.0, 0.0, 0.005],
        };
        let ids = visible_particles(&t.slice(), &cam.camera).unwrap();
        let count = |id: u32| ids.iter().filter(|&&i| i == id).count() as f64;
        let (na, nb) = (count(0), count(1));
        assert!((nb - std::f64::consts::PI * 64.0).abs() < 12.0, "{nb}");
        assert!(na < nb && na > 50.0, "{na} {nb}");
        let r = reference_field(&t, None, &cam, &[36.0, 96.0], &[32.0, 96.0], 32).unwrap();
        let expect = (0.01 * na + 0.03 * nb) / (na + nb);
        assert!((r.u[0] - expect).abs() < 1e-12, "{} {expect}", r.u[0]);
        assert!((r.coverage[0] - (na + nb) / 1024.0).abs() < 1e-12);
        // Lone particle: its velocity, v downward = −v_z.
        assert!((r.u[3] + 0.02).abs() < 1e-12 && (r.v[3] + 0.005).abs() < 1e-12);
        assert!(r.u[1].is_nan() && r.coverage[1] == 0.0);
    }

    #[test]
    fn particles_are_matched_between_frames() {
        let a = ParticleTable {
            x: vec![1e-4, 2e-4],
            z: vec![1e-4, 1e-4],
            depth: vec![0.0; 2],
            radius: vec![3.1e-5, 2.7e-5],
            vx: vec![0.05, 0.0],
            vz: vec![0.0, 0.0],
        };
        // b lists them in the other order, the first one moved by v·dt with a new velocity.
        let b = ParticleTable {
            x: vec![2e-4, 1e-4 + 0.05 * 2e-4],
            z: vec![1e-4, 1e-4],
            depth: vec![0.0; 2],
            radius: vec![2.7e-5, 3.1e-5],
            vx: vec![0.01, 0.07],
            vz: vec![0.0, 0.002],
        };
        let (vx, vz, m) = midpoint_velocities(&a, Some(&b), 2e-4);
        assert_eq!(m, 2);
        assert!((vx[0] - 0.06).abs() < 1e-15 && (vz[0] - 0.001).abs() < 1e-15);
        assert!((vx[1] - 0.005).abs() < 1e-15);
    }

    #[test]
    fn comparison_statistics_and_gain() {
        let n = 3;
        let field = VectorField {
            rows: 1,
            cols: n,
            x: vec![16.0, 32.0, 48.0],
            y: vec![16.0],
            // px/frame; scale 0.025 (m/s)/(px/frame): 1, 2, 3 px → 25, 50, 75 mm/s.
            u: vec![1.0, 2.0, 3.0],
            v: vec![0.0, 0.0, 0.4],
            s2n: vec![2.0; n],
            flags: vec![0, 0, 0],
            replaced: vec![false; n],
            window: 32,
            search: 32,
            step: 16,
        };
        let reference = ReferenceField {
            rows: 1,
            cols: n,
            x: field.x.clone(),
            y: field.y.clone(),
            u: vec![0.020, 0.040, 0.060],
            v: vec![0.0, 0.0, 0.0],
            coverage: vec![0.9, 0.9, 0.9],
            window: 32,
        };
        let a = compare(&field, 0.025, &reference, 0.5).unwrap();
        assert_eq!((a.covered, a.valid), (3, 3));
        assert!((a.gain - 1.25).abs() < 1e-12, "{}", a.gain);
        // du = 5, 10, 15 mm/s; dv = 0, 0, 10 mm/s.
        assert!((a.rms_du_mm_s - (350.0f64 / 3.0).sqrt()).abs() < 1e-9);
        assert!((a.median_du_mm_s - 10.0).abs() < 1e-9 && (a.median_abs_dv_mm_s).abs() < 1e-12);
        assert!((a.correlation_u - 1.0).abs() < 1e-12);
        let mut cov = reference.clone();
        cov.coverage[2] = 0.2;
        let b = compare(&field, 0.025, &cov, 0.5).unwrap();
        assert_eq!((b.covered, b.valid), (2, 2));
        assert!((b.gain - 1.25).abs() < 1e-12);
    }
}
