//! Particle sizes and the insertion of the pile for the `spread` scenario, on the powder library
//! (`dem::powder`).
//!
//! **Sizes.** Diameters are drawn by number from the powder preset's size distribution
//! (`data/powders/<name>.toml`: the paper gives the range 25–180 µm; the D-values there are
//! assumptions and say so), truncated below at the scale's smallest diameter by inversion:
//! D = Q(F(d_min) + u (1 − F(d_min))), u uniform, Q the number quantile, F its CDF. The smallest
//! particle sets the time step (Rayleigh time ∝ R), so quick runs cut the fines.
//!
//! **Insertion.** The powder library's seeded rain insertion (`dem::powder::insert::rain`) of
//! spheres into the box in front of the blade at 30 % solid fraction (its box grows upward as
//! needed); every body placed or the run stops with the number that found no room.

use dem::powder::clump::ClumpTemplate;
use dem::powder::insert::{self, BodyDraw, RainOptions, Region};
use dem::powder::psd::{Basis, SizeDistribution, TabulatedPsd};
use dem::powder::Powder;
use rand::{RngExt, SeedableRng};

/// `n` diameters (m) of the powder preset `name`, truncated below at `d_min` (m), seeded; with
/// a one-line description of the distribution for the report.
pub fn sample_diameters(
    name: &str,
    n: usize,
    d_min: f64,
    seed: u64,
) -> Result<(Vec<f64>, String), String> {
    sample_sizes(name, Basis::Volume, n, d_min, seed)
}

/// `n` diameters (m) of `size` — a powder preset (`ga`, `prep`) or the path of a size CSV of
/// (diameter, cumulative fraction on `basis`) rows — truncated below at `d_min` (m), seeded;
/// with a one-line description of the distribution for the report.
pub fn sample_sizes(
    size: &str,
    basis: Basis,
    n: usize,
    d_min: f64,
    seed: u64,
) -> Result<(Vec<f64>, String), String> {
    let (dist, label, assumed) = if super::config::is_size_preset(size) {
        let powder = Powder::preset(size)?;
        let assumed = powder
            .assumptions
            .iter()
            .filter(|a| a.key.starts_with("size"))
            .count();
        (
            powder.size,
            format!("data/powders/{size}.toml"),
            Some(assumed),
        )
    } else {
        let t = TabulatedPsd::read_csv(std::path::Path::new(size), basis)?;
        (SizeDistribution::Table(t), size.to_string(), None)
    };
    let (lo, hi) = dist.range();
    if d_min >= hi {
        return Err(format!(
            "smallest diameter {:.1} um is not below the largest {:.1} um of powder '{size}'",
            d_min * 1e6,
            hi * 1e6
        ));
    }
    let f0 = dist.cdf(d_min.max(lo), Basis::Number).clamp(0.0, 1.0);
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
    let d: Vec<f64> = (0..n)
        .map(|_| {
            let u: f64 = rng.random();
            dist.quantile(f0 + u * (1.0 - f0), Basis::Number).max(d_min)
        })
        .collect();
    let dv = dist.d_values(Basis::Volume);
    let assumed = match assumed {
        Some(k) => format!(" ({k} size values assumed there)"),
        None => String::new(),
    };
    let source = format!(
        "{label}: D10/D50/D90 by volume {:.0}/{:.0}/{:.0} um, range {:.0}-{:.0} um{assumed}, truncated below {:.0} um for this scale",
        dv[0] * 1e6,
        dv[1] * 1e6,
        dv[2] * 1e6,
        lo * 1e6,
        hi * 1e6,
        d_min.max(lo) * 1e6
    );
    Ok((d, source))
}

/// The overlap with a wall, as a fraction of the radius, that a sphere read from a file may have:
/// a pile settled at a softened modulus rests on the plate, the blade and the sides with
/// overlaps of a few per cent of the radius.
pub const RESTING_OVERLAP: f64 = 0.1;

/// Spheres read from a LAMMPS/LIGGGHTS data file (`dem::lammps_data`), checked against the
/// set-up: every sphere of density `density` (kg/m³), inside the width in y (between glass
/// sides the whole sphere, with periodic sides its centre, open sides anywhere), above the
/// plate and ahead of the blade's front face `x_front` (m), each up to a resting overlap of
/// [`RESTING_OVERLAP`] radius.
pub fn read_particles(
    path: &str,
    density: f64,
    x_front: f64,
    width: f64,
    sides: super::Sides,
) -> Result<Vec<dem::lammps_data::DataAtom>, String> {
    let file = dem::lammps_data::read(std::path::Path::new(path))?;
    if file.atoms.is_empty() {
        return Err(format!("{path}: no atoms"));
    }
    for a in &file.atoms {
        let at = format!(
            "{path}: atom {} at ({:.4e}, {:.4e}, {:.4e}) m",
            a.id, a.x[0], a.x[1], a.x[2]
        );
        if !(a.radius.is_finite() && a.radius > 0.0) {
            return Err(format!(
                "{at}: diameter {} m is not positive",
                2.0 * a.radius
            ));
        }
        if !a
            .x
            .iter()
            .chain(&a.v)
            .chain(&a.omega)
            .all(|x| x.is_finite())
        {
            return Err(format!("{at}: a position or velocity is not finite"));
        }
        if (a.density - density).abs() > 1e-9 * density {
            return Err(format!(
                "{at}: density {} kg/m3 differs from powder.density_kg_m3 = {density} (set it to the file's)",
                a.density
            ));
        }
        // a resting contact with a wall (a settled pile written by a run) overlaps it a little
        let r_wall = (1.0 - RESTING_OVERLAP) * a.radius;
        if a.x[2] - r_wall < 0.0 {
            return Err(format!(
                "{at}: below the plate z = 0 (or overlapping it by more than {RESTING_OVERLAP} radius)"
            ));
        }
        if a.x[0] - r_wall < x_front {
            return Err(format!(
                "{at}: not ahead of the blade's front face x = {x_front:.4e} m (overlapping it by more than {RESTING_OVERLAP} radius)"
            ));
        }
        let r_in = match sides {
            super::Sides::Glass => r_wall,
            super::Sides::Periodic => 0.0,
            super::Sides::None => f64::NEG_INFINITY,
        };
        if r_in.is_finite() && (a.x[1] - r_in < 0.0 || a.x[1] + r_in > width) {
            return Err(format!(
                "{at}: outside the width 0..{width:.4e} m of the sides"
            ));
        }
    }
    Ok(file.atoms)
}

/// Centres (m), radii (m) and the top of the box used (m).
pub type Placed = (Vec<[f64; 3]>, Vec<f64>, f64);

/// Places spheres of the given diameters without overlaps in the box `[lo, hi]` (module doc).
pub fn insert_spheres(
    diameters: &[f64],
    lo: [f64; 3],
    hi: [f64; 3],
    seed: u64,
) -> Result<Placed, String> {
    let template = ClumpTemplate::sphere(1.0, 1.0).map_err(|e| e.to_string())?;
    let draws: Vec<BodyDraw> = diameters
        .iter()
        .map(|&d| BodyDraw {
            template: 0,
            diameter: d,
        })
        .collect();
    let mut opts = RainOptions::new(Region { min: lo, max: hi });
    opts.fill_fraction = 0.3;
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x5EED_1A5E);
    let ins = insert::rain(&[template], &draws, &opts, &mut rng).map_err(|e| e.to_string())?;
    if !ins.not_placed.is_empty() {
        return Err(format!(
            "pile insertion: {} of {} particles found no room",
            ins.not_placed.len(),
            diameters.len()
        ));
    }
    let pos = ins.spheres.iter().map(|s| s.centre).collect();
    let rad = ins.spheres.iter().map(|s| s.radius).collect();
    Ok((pos, rad, ins.region.max[2]))
}

/// The body shapes of a run: one template per shape class (volume-equivalent diameter 1 m),
/// the number weight of each class, and whether it is elongated (target ψ_S < 0.9).
#[derive(Debug, Clone)]
pub struct Shapes {
    /// Templates, scaled to each body's diameter by the insertion.
    pub templates: Vec<ClumpTemplate>,
    /// Number fraction of each class (sums to 1).
    pub weights: Vec<f64>,
    /// Elongated class (target ψ_S < 0.9).
    pub elongated: Vec<bool>,
    /// One line for the report.
    pub description: String,
}

impl Shapes {
    /// The elongated number fraction of the classes.
    pub fn elongated_fraction(&self) -> f64 {
        self.weights
            .iter()
            .zip(&self.elongated)
            .filter(|(_, &e)| e)
            .map(|(w, _)| w)
            .sum()
    }

    /// The class of a uniform number `u` in [0, 1).
    fn class_for(&self, u: f64) -> usize {
        let mut acc = 0.0;
        for (i, w) in self.weights.iter().enumerate() {
            acc += w;
            if u < acc {
                return i;
            }
        }
        self.weights.len() - 1
    }
}

/// The shape classes of the powder preset `shape` (`ga`, `prep`: multi-sphere clumps generated
/// by `dem::powder` from `data/powders/<shape>.toml`; `spheres`: one sphere class). With
/// `elongated_fraction` = f, the elongated classes are re-weighted to sum to f and the others
/// to 1 − f, each group keeping its internal proportions (a sphere class is added when the
/// distribution has no round class and f < 1).
pub fn shapes(shape: &str, elongated_fraction: Option<f64>) -> Result<Shapes, String> {
    let mut sh = if shape == "spheres" {
        Shapes {
            templates: vec![ClumpTemplate::sphere(1.0, 1.0).map_err(|e| e.to_string())?],
            weights: vec![1.0],
            elongated: vec![false],
            description: "spheres".into(),
        }
    } else {
        // `file:PATH`: clump templates from a file (dem::powder::templates), path relative to
        // the working directory; the rest of the particles are spheres
        let (powder, source) = match shape.strip_prefix("file:") {
            Some(path) => {
                let set = dem::powder::templates::TemplateSet::read(std::path::Path::new(path))?;
                (
                    Powder::preset("prep")?.with_templates(&set)?,
                    path.to_string(),
                )
            }
            None => (Powder::preset(shape)?, format!("data/powders/{shape}.toml")),
        };
        let lib = powder
            .shape_library()
            .map_err(|e| format!("shape distribution '{shape}': {e}"))?;
        let total: f64 = lib.classes.iter().map(|c| c.class.weight).sum();
        if !(total > 0.0) {
            return Err(format!(
                "shape distribution '{shape}': class weights sum to {total}"
            ));
        }
        Shapes {
            templates: lib.templates(),
            weights: lib.classes.iter().map(|c| c.class.weight / total).collect(),
            elongated: lib
                .classes
                .iter()
                .map(|c| c.class.target.sphericity < dem::powder::shape::ELONGATED_BELOW)
                .collect(),
            description: format!(
                "{source}: {} classes, multi-sphere clumps of up to {} spheres",
                lib.classes.len(),
                lib.classes
                    .iter()
                    .map(|c| c.template.len())
                    .max()
                    .unwrap_or(1)
            ),
        }
    };
    if let Some(f) = elongated_fraction {
        let f0 = sh.elongated_fraction();
        if f > 0.0 && f0 <= 0.0 {
            return Err(format!(
                "powder.elongated_fraction = {f}: the shape distribution '{shape}' has no elongated class"
            ));
        }
        if f < 1.0 && f0 >= 1.0 - 1e-12 {
            sh.templates
                .push(ClumpTemplate::sphere(1.0, 1.0).map_err(|e| e.to_string())?);
            sh.weights.push(0.0);
            sh.elongated.push(false);
        }
        let round: f64 = 1.0 - f0;
        let n_round = sh.elongated.iter().filter(|e| !**e).count().max(1);
        for (w, &e) in sh.weights.iter_mut().zip(&sh.elongated) {
            if e {
                *w *= f / f0;
            } else if round > 1e-12 {
                *w *= (1.0 - f) / round;
            } else {
                *w = (1.0 - f) / n_round as f64;
            }
        }
        sh.description.push_str(&format!(
            ", elongated fraction set to {f} (the distribution's {f0:.2})"
        ));
    }
    Ok(sh)
}

/// Rain insertion of bodies (spheres or clumps) of the given volume-equivalent diameters into
/// the box `[lo, hi]`, each body's class drawn from `shapes` (seeded); the insertion and the
/// top of the box used (m).
pub fn insert_bodies(
    diameters: &[f64],
    shapes: &Shapes,
    lo: [f64; 3],
    hi: [f64; 3],
    seed: u64,
) -> Result<(insert::Insertion, f64), String> {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x54A9_E5);
    let draws: Vec<BodyDraw> = diameters
        .iter()
        .map(|&d| {
            let u: f64 = rng.random();
            BodyDraw {
                template: shapes.class_for(u),
                diameter: d,
            }
        })
        .collect();
    let mut opts = RainOptions::new(Region { min: lo, max: hi });
    opts.fill_fraction = 0.3;
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x5EED_1A5E);
    let ins =
        insert::rain(&shapes.templates, &draws, &opts, &mut rng).map_err(|e| e.to_string())?;
    if !ins.not_placed.is_empty() {
        return Err(format!(
            "pile insertion: {} of {} particles found no room",
            ins.not_placed.len(),
            diameters.len()
        ));
    }
    let top = ins.region.max[2];
    Ok((ins, top))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_truncated_and_seeded() {
        let (a, src) = sample_diameters("ga", 3000, 40e-6, 3).unwrap();
        let (b, _) = sample_diameters("ga", 3000, 40e-6, 3).unwrap();
        assert_eq!(a, b);
        assert!(
            a.iter().all(|&x| (40e-6..=180e-6 + 1e-12).contains(&x)),
            "{src}"
        );
        assert!(sample_diameters("ga", 10, 200e-6, 1).is_err());
        // Truncation removes the fines: the truncated number median exceeds the full one.
        let (full, _) = sample_diameters("ga", 3000, 1e-9, 3).unwrap();
        let med = |v: &[f64]| {
            let mut s = v.to_vec();
            s.sort_by(f64::total_cmp);
            s[s.len() / 2]
        };
        assert!(med(&a) > med(&full));
    }

    #[test]
    fn elongated_fraction_reweights_the_classes() {
        let ga = shapes("ga", None).unwrap();
        // data/powders/ga.toml: 0.69 elongated (paper §2.1)
        assert!(
            (ga.elongated_fraction() - 0.69).abs() < 1e-9,
            "{}",
            ga.elongated_fraction()
        );
        assert!((ga.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        for f in [0.0, 0.3, 1.0] {
            let s = shapes("ga", Some(f)).unwrap();
            assert!((s.elongated_fraction() - f).abs() < 1e-12);
            assert!((s.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        // proportions inside the elongated group are kept
        let s = shapes("ga", Some(0.3)).unwrap();
        let (i, j) = (0, 1);
        assert!((s.weights[i] / s.weights[j] - ga.weights[i] / ga.weights[j]).abs() < 1e-12);
        assert!(shapes("spheres", Some(0.2)).is_err());
        assert_eq!(shapes("spheres", Some(0.0)).unwrap().weights, vec![1.0]);
    }

    #[test]
    fn shape_file_gives_the_templates_and_the_sphere_rest() {
        // data/powders/templates-example.toml: fractions 0.25, 0.15, 0.05, 0.15, spheres 0.40
        let s = shapes("file:data/powders/templates-example.toml", None).unwrap();
        assert_eq!(s.templates.len(), 5);
        assert_eq!(s.templates[0].len(), 2);
        assert!((s.weights[0] - 0.25).abs() < 1e-12 && (s.weights[4] - 0.4).abs() < 1e-12);
        assert!(s.templates[4].is_sphere());
        let e = shapes("file:no-such-templates.toml", None).unwrap_err();
        assert!(
            e.contains("no-such-templates.toml") && !e.contains('\n'),
            "{e}"
        );
    }

    #[test]
    fn clumps_are_inserted_without_overlaps_between_bodies() {
        let sh = shapes("ga", None).unwrap();
        let (dia, _) = sample_diameters("prep", 200, 40e-6, 5).unwrap();
        let (ins, top) =
            insert_bodies(&dia, &sh, [0.0, 0.0, 0.0], [1e-3, 0.5e-3, 1e-3], 9).unwrap();
        assert_eq!(ins.bodies.len(), 200);
        assert!(ins.spheres.len() > 200, "GA shapes give clumps");
        let s = &ins.spheres;
        for a in 0..s.len() {
            assert!(s[a].centre[2] + s[a].radius <= top + 1e-12);
            for b in 0..a {
                if s[a].body == s[b].body {
                    continue;
                }
                let d: f64 = (0..3)
                    .map(|k| (s[a].centre[k] - s[b].centre[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(d >= s[a].radius + s[b].radius - 1e-12);
            }
        }
    }

    #[test]
    fn insertion_has_no_overlaps() {
        let (dia, _) = sample_diameters("prep", 500, 25e-6, 5).unwrap();
        let (p, r, top) = insert_spheres(&dia, [0.0, 0.0, 0.0], [1e-3, 0.5e-3, 1e-3], 9).unwrap();
        assert_eq!(p.len(), 500);
        for i in 0..p.len() {
            assert!(p[i][0] - r[i] >= -1e-12 && p[i][0] + r[i] <= 1e-3 + 1e-12);
            assert!(p[i][2] - r[i] >= -1e-12 && p[i][2] + r[i] <= top + 1e-12);
            for j in 0..i {
                let dd: f64 = (0..3).map(|k| (p[i][k] - p[j][k]).powi(2)).sum();
                assert!(dd.sqrt() >= r[i] + r[j] - 1e-12);
            }
        }
    }
}
