//! Synthetic camera frames of simulated particles, so that the same PIV runs on simulated and
//! recorded frames.
//!
//! The caller selects the particles of the slab next to the glass wall and passes their
//! positions projected on the camera plane (x along the spreading direction, z upward, [m]),
//! radii [m] and optionally a relative brightness and a depth (distance from the glass [m],
//! nearer particles are drawn over farther ones). Each particle is drawn as a lit sphere of its
//! projected size: `I(ρ) = I₀·b·(a + (1 − a)·√(1 − ρ²/R²)) + I_h·exp(−|ρ − ρ_h|²/(2σ_h²))`,
//! ambient fraction `a`, a specular highlight at `ρ_h = (−0.3 R, −0.3 R)` (light from the
//! upper left) with `σ_h = 0.2 R`, edge anti-aliased over one pixel; then a uniform
//! background, Gaussian camera noise (seeded) and 8-bit quantisation.
//!
//! Image mapping: `col = (x − origin_x)/s`, `row = (origin_z − z)/s` with s [m/px]; the
//! origin is the world position of the top-left corner of the frame (pixel edges at integer
//! coordinates, as in [`crate::correlate`]). Frames for PIV are rendered at the frame interval
//! Δt = 1/fps of the chosen frame rate; particles then move `v·Δt/s` px between frames.

use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use serde::Serialize;

use crate::image_io::Image;
use crate::PivError;

/// Particles in the camera plane, plain slices of equal length (SI units).
#[derive(Debug, Clone, Copy)]
pub struct ParticleSlice<'a> {
    /// Position along the spreading direction [m].
    pub x: &'a [f64],
    /// Height, upward [m].
    pub z: &'a [f64],
    /// Radius [m].
    pub radius: &'a [f64],
    /// Relative brightness (1 = nominal); `None` = all 1.
    pub brightness: Option<&'a [f64]>,
    /// Distance from the glass [m]; smaller is drawn on top. `None` = draw in the given order.
    pub depth: Option<&'a [f64]>,
}

/// A camera looking through the glass wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Camera {
    /// Image scale [m/px].
    pub m_per_px: f64,
    pub width: usize,
    pub height: usize,
    /// World x of the left edge of the frame [m].
    pub origin_x: f64,
    /// World z of the top edge of the frame [m].
    pub origin_z: f64,
    /// Exposure gain: grey level of a nominal particle's brightest diffuse point (0–255).
    pub exposure: f64,
    /// Ambient fraction `a` of the sphere shading (0–1).
    pub ambient: f64,
    /// Peak grey level added by the highlight.
    pub highlight: f64,
    /// Background grey level.
    pub background: f64,
    /// Standard deviation of the camera noise [grey levels].
    pub noise_sigma: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Camera {
    /// A camera with the given scale and frame size, the origin at (0, height·s), exposure 180,
    /// ambient 0.35, highlight 60, background 20, noise σ = 2 grey levels, seed 1.
    pub fn new(m_per_px: f64, width: usize, height: usize) -> Camera {
        Camera {
            m_per_px,
            width,
            height,
            origin_x: 0.0,
            origin_z: height as f64 * m_per_px,
            exposure: 180.0,
            ambient: 0.35,
            highlight: 60.0,
            background: 20.0,
            noise_sigma: 2.0,
            seed: 1,
        }
    }

    /// Image position (col, row) [px] of a world point (x, z) [m].
    pub fn to_pixel(&self, x: f64, z: f64) -> (f64, f64) {
        (
            (x - self.origin_x) / self.m_per_px,
            (self.origin_z - z) / self.m_per_px,
        )
    }
}

fn check_slice(p: &ParticleSlice, cam: &Camera) -> Result<(), PivError> {
    let n = p.x.len();
    if p.z.len() != n
        || p.radius.len() != n
        || p.brightness.is_some_and(|b| b.len() != n)
        || p.depth.is_some_and(|d| d.len() != n)
    {
        return Err(PivError::Settings(
            "render: particle slices differ in length".into(),
        ));
    }
    if !(cam.m_per_px > 0.0 && cam.m_per_px.is_finite()) || cam.width == 0 || cam.height == 0 {
        return Err(PivError::Settings(format!(
            "render: camera needs m_per_px > 0 and a non-empty frame, got {} m/px, {}×{} px",
            cam.m_per_px, cam.width, cam.height
        )));
    }
    Ok(())
}

/// Drawing order: far first, near last (drawn on top); ties keep the input order.
fn draw_order(p: &ParticleSlice) -> Vec<usize> {
    let mut order: Vec<usize> = (0..p.x.len()).collect();
    if let Some(d) = p.depth {
        order.sort_by(|&i, &j| d[j].total_cmp(&d[i]));
    }
    order
}

/// The image disc of particle `i`: centre (cx, cy) and radius r [px] (at least 1 px), and the
/// pixel box that may be covered; `None` when it lies outside the frame.
struct Disc {
    cx: f64,
    cy: f64,
    r: f64,
    cols: (usize, usize),
    rows: (usize, usize),
}

impl Disc {
    fn of(p: &ParticleSlice, i: usize, cam: &Camera) -> Option<Disc> {
        let (w, h) = (cam.width as f64, cam.height as f64);
        let (cx, cy) = cam.to_pixel(p.x[i], p.z[i]);
        let r = (p.radius[i] / cam.m_per_px).max(1.0);
        if !(cx.is_finite() && cy.is_finite() && r.is_finite())
            || cx + r < 0.0
            || cy + r < 0.0
            || cx - r > w
            || cy - r > h
        {
            return None;
        }
        Some(Disc {
            cx,
            cy,
            r,
            cols: (
                ((cx - r - 1.0).floor().max(0.0)) as usize,
                ((cx + r + 1.0).ceil().min(w - 1.0)) as usize,
            ),
            rows: (
                ((cy - r - 1.0).floor().max(0.0)) as usize,
                ((cy + r + 1.0).ceil().min(h - 1.0)) as usize,
            ),
        })
    }

    /// Coverage of the pixel (col, row): the disc edge anti-aliased over one pixel, and the
    /// distance of the pixel centre from the disc centre [px].
    #[inline]
    fn alpha(&self, col: usize, row: usize) -> (f64, f64) {
        let d = (col as f64 + 0.5 - self.cx).hypot(row as f64 + 0.5 - self.cy);
        ((self.r - d + 0.5).clamp(0.0, 1.0), d)
    }
}

/// Renders one 8-bit frame (grey values 0–255 as `f32`).
pub fn render_frame(p: &ParticleSlice, cam: &Camera) -> Result<Image, PivError> {
    check_slice(p, cam)?;
    if !(cam.noise_sigma >= 0.0) || !(0.0..=1.0).contains(&cam.ambient) {
        return Err(PivError::Settings(
            "render: noise_sigma must be ≥ 0 and ambient in [0, 1]".into(),
        ));
    }
    let mut img = Image::new(cam.width, cam.height);
    img.data.iter_mut().for_each(|g| *g = cam.background as f32);
    for i in draw_order(p) {
        let Some(disc) = Disc::of(p, i, cam) else {
            continue;
        };
        let r = disc.r;
        let b = p.brightness.map_or(1.0, |b| b[i]);
        let (hx, hy, hs) = (disc.cx - 0.3 * r, disc.cy - 0.3 * r, 0.2 * r);
        for row in disc.rows.0..=disc.rows.1 {
            let py = row as f64 + 0.5;
            for col in disc.cols.0..=disc.cols.1 {
                let px = col as f64 + 0.5;
                let (alpha, d) = disc.alpha(col, row);
                if alpha <= 0.0 {
                    continue;
                }
                let rho2 = (d / r).min(1.0).powi(2);
                let diffuse =
                    cam.exposure * b * (cam.ambient + (1.0 - cam.ambient) * (1.0 - rho2).sqrt());
                let spec = cam.highlight
                    * b
                    * (-((px - hx).powi(2) + (py - hy).powi(2)) / (2.0 * hs * hs)).exp();
                let g = &mut img.data[row * cam.width + col];
                *g = ((1.0 - alpha) * *g as f64 + alpha * (diffuse + spec)) as f32;
            }
        }
    }
    let mut rng = StdRng::seed_from_u64(cam.seed);
    let noise = Normal::new(0.0, cam.noise_sigma.max(1e-300))
        .map_err(|e| PivError::Settings(format!("render: {e}")))?;
    for g in img.data.iter_mut() {
        let nz = if cam.noise_sigma > 0.0 {
            noise.sample(&mut rng)
        } else {
            0.0
        };
        *g = ((*g as f64 + nz).round().clamp(0.0, 255.0)) as f32;
    }
    Ok(img)
}

/// Marker of a pixel that shows no particle in [`visible_particles`].
pub const NO_PARTICLE: u32 = u32::MAX;

/// Which particle each pixel shows: `ids[row * width + col]` = the index of the particle on
/// top there (coverage ≥ ½, the same discs and drawing order as [`render_frame`]), or
/// [`NO_PARTICLE`] for background. What a camera frame's grey pattern is made of, so that the
/// velocity a PIV window should see is the pixel-weighted mean of the visible particles.
pub fn visible_particles(p: &ParticleSlice, cam: &Camera) -> Result<Vec<u32>, PivError> {
    check_slice(p, cam)?;
    let mut ids = vec![NO_PARTICLE; cam.width * cam.height];
    for i in draw_order(p) {
        let Some(disc) = Disc::of(p, i, cam) else {
            continue;
        };
        for row in disc.rows.0..=disc.rows.1 {
            for col in disc.cols.0..=disc.cols.1 {
                if disc.alpha(col, row).0 >= 0.5 {
                    ids[row * cam.width + col] = i as u32;
                }
            }
        }
    }
    Ok(ids)
}

/// Column header of a particle table ([`write_particle_table`]).
pub const PARTICLE_TABLE_HEADER: &str = "x_m,z_m,depth_m,radius_m,vx_m_s,vz_m_s";

/// The particles of one rendered frame with their velocities: what the camera saw, for the
/// comparison of a PIV field with the simulation ([`crate::truth`]). SI units, z upward.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParticleTable {
    /// Position along the spreading direction [m].
    pub x: Vec<f64>,
    /// Height, upward [m].
    pub z: Vec<f64>,
    /// Distance from the glass [m] (0 when the renderer was given none).
    pub depth: Vec<f64>,
    /// Radius [m].
    pub radius: Vec<f64>,
    /// Velocity along x [m/s].
    pub vx: Vec<f64>,
    /// Velocity along z (upward) [m/s].
    pub vz: Vec<f64>,
}

impl ParticleTable {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The slice to render (depth as given, nominal brightness).
    pub fn slice(&self) -> ParticleSlice<'_> {
        ParticleSlice {
            x: &self.x,
            z: &self.z,
            radius: &self.radius,
            brightness: None,
            depth: Some(&self.depth),
        }
    }

    /// Reads a table written by [`write_particle_table`]; errors name the file, line and column.
    pub fn read(path: &std::path::Path) -> Result<ParticleTable, PivError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| PivError::file(path, format!("cannot read: {e}")))?;
        ParticleTable::from_csv_str(&text).map_err(|m| PivError::file(path, m))
    }

    /// Parses the CSV text of [`write_particle_table`] (header line first, `#` comments).
    pub fn from_csv_str(text: &str) -> Result<ParticleTable, String> {
        let mut t = ParticleTable::default();
        let mut header = false;
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if !header {
                if line != PARTICLE_TABLE_HEADER {
                    return Err(format!(
                        "line {}: expected the header `{PARTICLE_TABLE_HEADER}`",
                        n + 1
                    ));
                }
                header = true;
                continue;
            }
            let mut row = [0.0f64; 6];
            let mut fields = line.split(',');
            for (c, slot) in row.iter_mut().enumerate() {
                let f = fields
                    .next()
                    .ok_or_else(|| format!("line {}: 6 columns expected, found {c}", n + 1))?;
                *slot = f
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        format!(
                            "line {}, column {}: `{}` is not a finite number",
                            n + 1,
                            c + 1,
                            f.trim()
                        )
                    })?;
            }
            if fields.next().is_some() {
                return Err(format!("line {}: more than 6 columns", n + 1));
            }
            if !(row[3] > 0.0) {
                return Err(format!("line {}, column 4: radius must be > 0", n + 1));
            }
            t.x.push(row[0]);
            t.z.push(row[1]);
            t.depth.push(row[2]);
            t.radius.push(row[3]);
            t.vx.push(row[4]);
            t.vz.push(row[5]);
        }
        if !header {
            return Err(format!(
                "empty; expected the header `{PARTICLE_TABLE_HEADER}`"
            ));
        }
        Ok(t)
    }
}

/// Writes the particles of a rendered frame with their velocities `vx`, `vz` [m/s] (z upward)
/// as CSV ([`PARTICLE_TABLE_HEADER`], values in shortest round-trip form), so that a PIV field
/// of the frames can be compared with the simulation ([`crate::truth`]). The simulator writes
/// one beside each frame, with the frame's stem (`frame_00003.png` → `frame_00003.csv`).
pub fn write_particle_table(
    path: &std::path::Path,
    p: &ParticleSlice,
    vx: &[f64],
    vz: &[f64],
) -> Result<(), PivError> {
    let n = p.x.len();
    if p.z.len() != n
        || p.radius.len() != n
        || vx.len() != n
        || vz.len() != n
        || p.depth.is_some_and(|d| d.len() != n)
    {
        return Err(PivError::file(path, "particle slices differ in length"));
    }
    let mut out = String::with_capacity(64 * (n + 1));
    out.push_str(PARTICLE_TABLE_HEADER);
    out.push('\n');
    for i in 0..n {
        let d = p.depth.map_or(0.0, |d| d[i]);
        out.push_str(&format!(
            "{:e},{:e},{:e},{:e},{:e},{:e}\n",
            p.x[i], p.z[i], d, p.radius[i], vx[i], vz[i]
        ));
    }
    std::fs::write(path, out).map_err(|e| PivError::file(path, format!("cannot write: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn particle_lands_where_the_camera_maps_it() {
        let cam = Camera {
            noise_sigma: 0.0,
            ..Camera::new(5e-6, 64, 48)
        };
        // A 50 µm-radius particle (10 px) at x = 160 µm, z = 120 µm → col 32, row 48 − 24 = 24.
        let (x, z, r) = ([160e-6], [120e-6], [50e-6]);
        let img = render_frame(
            &ParticleSlice {
                x: &x,
                z: &z,
                radius: &r,
                brightness: None,
                depth: None,
            },
            &cam,
        )
        .unwrap();
        let (pc, pr) = cam.to_pixel(160e-6, 120e-6);
        assert!((pc - 32.0).abs() < 1e-9 && (pr - 24.0).abs() < 1e-9);
        // Intensity centroid above background = particle centre (the highlight pulls it up-left
        // slightly; the diffuse part is symmetric).
        let (mut s, mut sx, mut sy) = (0.0, 0.0, 0.0);
        for row in 0..48 {
            for col in 0..64 {
                let g = img.get(col, row) as f64 - cam.background;
                s += g;
                sx += g * (col as f64 + 0.5);
                sy += g * (row as f64 + 0.5);
            }
        }
        assert!(
            (sx / s - 32.0).abs() < 1.0 && (sy / s - 24.0).abs() < 1.0,
            "{} {}",
            sx / s,
            sy / s
        );
        assert_eq!(img.get(2, 2), 20.0);
        // Area above background ≈ πR² = 314 px².
        let area = img.data.iter().filter(|&&g| g > 41.5).count() as f64; // alpha > 1/2
        assert!((area - 314.0).abs() < 30.0, "{area}");
    }

    #[test]
    fn noise_is_seeded_and_nearest_particle_is_on_top() {
        let cam = Camera::new(1e-6, 32, 32);
        let (x, z, r) = ([16e-6, 16e-6], [16e-6, 16e-6], [5e-6, 5e-6]);
        let dim = [0.2, 1.0];
        let p = |depth: &'static [f64]| ParticleSlice {
            x: &x,
            z: &z,
            radius: &r,
            brightness: Some(&dim),
            depth: Some(depth),
        };
        let a = render_frame(&p(&[1.0, 2.0]), &cam).unwrap();
        let b = render_frame(&p(&[1.0, 2.0]), &cam).unwrap();
        assert_eq!(a, b);
        let c = render_frame(&p(&[2.0, 1.0]), &cam).unwrap();
        // Dim particle nearer (depth 1) in `a`: centre darker than in `c`.
        assert!(a.get(16, 16) + 50.0 < c.get(16, 16));
    }
}
