//! Rain insertion: fill a box with a powder's bodies — spheres and clumps — without overlaps, so
//! that the engine can let them fall and settle into a pile or a layer.
//!
//! Method: random sequential placement (Widom 1966, doi:10.1063/1.1727245; the "random
//! sequential addition" of Feder 1980). Bodies are placed largest first (a big body finds room
//! more easily in an empty box); each gets a uniformly random orientation (Shoemake's uniform
//! quaternion) and a uniformly random centre-of-mass position with its bounding sphere inside the
//! box, and is accepted when none of its member spheres comes closer than `gap` to a sphere
//! already placed (a cell grid of member spheres makes each test O(1)). Random sequential
//! placement jams near 38 % solid fraction for spheres, so the box is given a height for a
//! lower **rain** fraction (default 15 %): with `grow_upward` the box is stretched upwards to
//! `volume of solids / (footprint area × fill fraction)`, the way DEM codes pour a powder from a
//! tall insertion region (LIGGGHTS `fix insert/pack`, EDEM's dynamic factories). Seeded and
//! single-threaded: the same seed and inputs give the same bodies.

use super::clump::ClumpTemplate;
use crate::rigid::quat::Quat;
use crate::rigid::Vec3;
use rand::{Rng, RngExt};

/// An axis-aligned box (m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Region {
    pub min: Vec3,
    pub max: Vec3,
}

impl Region {
    /// Volume (m³).
    pub fn volume(&self) -> f64 {
        (0..3)
            .map(|k| (self.max[k] - self.min[k]).max(0.0))
            .product()
    }
}

/// One body to insert: a template (by index) and its volume-equivalent diameter.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BodyDraw {
    /// Index into the template list.
    pub template: usize,
    /// Volume-equivalent diameter (m).
    pub diameter: f64,
}

/// Options of [`rain`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RainOptions {
    /// The box to fill; with `grow_upward` its top is raised as needed.
    pub region: Region,
    /// Solid fraction of the rain (0 < f ≤ 0.3); sets the grown height.
    pub fill_fraction: f64,
    /// Raise the top of the box so that the bodies fit at `fill_fraction`.
    pub grow_upward: bool,
    /// Random positions tried per body before it is given up (or the box grows again).
    pub attempts: usize,
    /// Smallest clearance between member-sphere surfaces of different bodies (m).
    pub gap: f64,
    /// Velocity given to every body (m/s).
    pub velocity: Vec3,
}

impl RainOptions {
    /// Defaults for a region: 15 % fill, grow upwards, 200 attempts, no gap, at rest.
    pub fn new(region: Region) -> RainOptions {
        RainOptions {
            region,
            fill_fraction: 0.15,
            grow_upward: true,
            attempts: 200,
            gap: 0.0,
            velocity: [0.0; 3],
        }
    }
}

/// A placed body.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlacedBody {
    /// Index of the draw it came from.
    pub draw: usize,
    /// Template index.
    pub template: usize,
    /// Volume-equivalent diameter (m).
    pub diameter: f64,
    /// Centre of mass (m).
    pub position: Vec3,
    /// Orientation, body → world.
    pub orientation: Quat,
    /// Velocity (m/s).
    pub velocity: Vec3,
    /// Mass (kg).
    pub mass: f64,
    /// Principal moments of inertia (kg·m²), body frame.
    pub inertia: [f64; 3],
    /// First member sphere in [`Insertion::spheres`] and the number of members.
    pub first_sphere: usize,
    pub sphere_count: usize,
}

/// A placed member sphere, with the index of its body.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlacedSphere {
    pub body: usize,
    pub centre: Vec3,
    pub radius: f64,
    /// Centre in the body frame (m), for the engine's rigid-body update.
    pub body_offset: Vec3,
}

/// The outcome of an insertion.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Insertion {
    pub bodies: Vec<PlacedBody>,
    pub spheres: Vec<PlacedSphere>,
    /// The box actually used (its top may have been raised).
    pub region: Region,
    /// Draws that found no room (indices into the draw list).
    pub not_placed: Vec<usize>,
}

impl Insertion {
    /// Total mass placed (kg).
    pub fn mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Solid volume placed ÷ volume of the region used.
    pub fn solid_fraction(&self, templates: &[ClumpTemplate]) -> f64 {
        let v: f64 = self
            .bodies
            .iter()
            .map(|b| b.mass / templates[b.template].density)
            .sum();
        v / self.region.volume()
    }
}

/// Why an insertion cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InsertError {
    #[error("insertion region is empty or not finite (min {min:?}, max {max:?} m)")]
    BadRegion { min: Vec3, max: Vec3 },
    #[error("fill fraction {0} must be in (0, 0.3]")]
    BadFill(f64),
    #[error("draw {index}: template {template} does not exist ({available} templates)")]
    NoTemplate {
        index: usize,
        template: usize,
        available: usize,
    },
    #[error("draw {index}: diameter {diameter} m is not positive")]
    BadDiameter { index: usize, diameter: f64 },
    #[error("draw {index}: a body of bounding diameter {size:e} m does not fit in the region")]
    TooLarge { index: usize, size: f64 },
}

/// A dense cell grid over the region; each cell keeps the centres and radii of its spheres
/// contiguously (one cache-friendly run per cell).
struct Grid {
    cell: f64,
    origin: Vec3,
    dims: [usize; 3],
    cells: Vec<Vec<[f64; 4]>>,
}

impl Grid {
    fn new(region: &Region, cell: f64) -> Grid {
        let dims =
            [0, 1, 2].map(|k| (((region.max[k] - region.min[k]) / cell).ceil() as usize).max(1));
        Grid {
            cell,
            origin: region.min,
            dims,
            cells: vec![Vec::new(); dims[0] * dims[1] * dims[2]],
        }
    }

    fn coord(&self, p: Vec3, k: usize) -> i64 {
        ((p[k] - self.origin[k]) / self.cell).floor() as i64
    }

    fn index(&self, i: i64, j: i64, k: i64) -> Option<usize> {
        let d = self.dims;
        if i < 0 || j < 0 || k < 0 || i >= d[0] as i64 || j >= d[1] as i64 || k >= d[2] as i64 {
            return None;
        }
        Some((k as usize * d[1] + j as usize) * d[0] + i as usize)
    }

    fn insert(&mut self, p: Vec3, radius: f64) {
        let c = [0, 1, 2].map(|k| self.coord(p, k).clamp(0, self.dims[k] as i64 - 1));
        if let Some(idx) = self.index(c[0], c[1], c[2]) {
            self.cells[idx].push([p[0], p[1], p[2], radius]);
        }
    }

    /// Rebuilds the grid over a grown region.
    fn rebuild(&mut self, region: &Region, spheres: &[PlacedSphere]) {
        *self = Grid::new(region, self.cell);
        for s in spheres {
            self.insert(s.centre, s.radius);
        }
    }
}

/// Places the bodies `draws` (templates at unit volume-equivalent diameter or any scale: each is
/// rescaled to its draw's diameter) into the region. Bodies that find no room are listed in
/// [`Insertion::not_placed`], never dropped silently.
pub fn rain<R: Rng + ?Sized>(
    templates: &[ClumpTemplate],
    draws: &[BodyDraw],
    opts: &RainOptions,
    rng: &mut R,
) -> Result<Insertion, InsertError> {
    let mut region = opts.region;
    let ok_region = (0..3).all(|k| {
        region.min[k].is_finite() && region.max[k].is_finite() && region.max[k] > region.min[k]
    });
    if !ok_region {
        return Err(InsertError::BadRegion {
            min: region.min,
            max: region.max,
        });
    }
    if !(opts.fill_fraction > 0.0 && opts.fill_fraction <= 0.3) {
        return Err(InsertError::BadFill(opts.fill_fraction));
    }
    let mut scaled: Vec<ClumpTemplate> = Vec::with_capacity(draws.len());
    let mut solid = 0.0;
    let mut max_member: f64 = 0.0;
    let mut max_bound: f64 = 0.0;
    for (index, d) in draws.iter().enumerate() {
        let t = templates.get(d.template).ok_or(InsertError::NoTemplate {
            index,
            template: d.template,
            available: templates.len(),
        })?;
        if !(d.diameter.is_finite() && d.diameter > 0.0) {
            return Err(InsertError::BadDiameter {
                index,
                diameter: d.diameter,
            });
        }
        let s = t.scaled_to_diameter(d.diameter);
        solid += s.volume;
        max_member = s.spheres.iter().fold(max_member, |m, sp| m.max(sp.radius));
        max_bound = max_bound.max(s.bounding_radius);
        let width = (0..2)
            .map(|k| region.max[k] - region.min[k])
            .fold(f64::MAX, f64::min);
        if 2.0 * s.bounding_radius > width {
            return Err(InsertError::TooLarge {
                index,
                size: 2.0 * s.bounding_radius,
            });
        }
        scaled.push(s);
    }
    let footprint = (region.max[0] - region.min[0]) * (region.max[1] - region.min[1]);
    if opts.grow_upward {
        let need = solid / (footprint * opts.fill_fraction) + 2.0 * max_bound;
        if region.max[2] - region.min[2] < need {
            region.max[2] = region.min[2] + need;
        }
    }
    let mut order: Vec<usize> = (0..draws.len()).collect();
    order.sort_by(|&a, &b| {
        scaled[b]
            .bounding_radius
            .total_cmp(&scaled[a].bounding_radius)
            .then(a.cmp(&b))
    });

    // cell ≥ the largest contact distance, so the 27 neighbouring cells hold every candidate
    let mut grid = Grid::new(&region, (2.0 * max_member + opts.gap).max(1e-12));
    let mut out = Insertion {
        bodies: Vec::new(),
        spheres: Vec::new(),
        region,
        not_placed: Vec::new(),
    };
    let mut candidate: Vec<(Vec3, f64, Vec3)> = Vec::new();
    for &i in &order {
        let t = &scaled[i];
        let rb = t.bounding_radius;
        let mut placed = false;
        let mut tries = 0usize;
        let mut growths = 0usize;
        while !placed {
            if tries == opts.attempts {
                if !opts.grow_upward || growths == 20 {
                    break;
                }
                // the box is crowded here: raise its top by a few body sizes and keep going
                out.region.max[2] += 4.0 * rb;
                grid.rebuild(&out.region, &out.spheres);
                growths += 1;
                tries = 0;
            }
            tries += 1;
            let r = out.region;
            let mut p = [0.0; 3];
            let mut fits = true;
            for k in 0..3 {
                let (lo, hi) = (r.min[k] + rb, r.max[k] - rb);
                if hi < lo {
                    fits = false;
                    break;
                }
                let u: f64 = rng.random();
                p[k] = lo + u * (hi - lo);
            }
            let q = if t.is_sphere() {
                Quat::IDENTITY
            } else {
                Quat::uniform(rng.random(), rng.random(), rng.random())
            };
            if !fits {
                continue;
            }
            candidate.clear();
            candidate.extend(
                t.spheres
                    .iter()
                    .zip(t.world_spheres(p, q))
                    .map(|(b, w)| (w.centre, w.radius, b.centre)),
            );
            let clear = candidate.iter().all(|&(c, rad, _)| {
                let (ci, cj, ck) = (grid.coord(c, 0), grid.coord(c, 1), grid.coord(c, 2));
                for dk in -1..=1 {
                    for dj in -1..=1 {
                        for di in -1..=1 {
                            let Some(idx) = grid.index(ci + di, cj + dj, ck + dk) else {
                                continue;
                            };
                            for o in &grid.cells[idx] {
                                let d2 = (o[0] - c[0]).powi(2)
                                    + (o[1] - c[1]).powi(2)
                                    + (o[2] - c[2]).powi(2);
                                let min = o[3] + rad + opts.gap;
                                if d2 < min * min {
                                    return false;
                                }
                            }
                        }
                    }
                }
                true
            });
            if !clear {
                continue;
            }
            let body = out.bodies.len();
            let first = out.spheres.len();
            for &(c, rad, off) in &candidate {
                grid.insert(c, rad);
                out.spheres.push(PlacedSphere {
                    body,
                    centre: c,
                    radius: rad,
                    body_offset: off,
                });
            }
            out.bodies.push(PlacedBody {
                draw: i,
                template: draws[i].template,
                diameter: draws[i].diameter,
                position: p,
                orientation: q,
                velocity: opts.velocity,
                mass: t.mass,
                inertia: t.inertia,
                first_sphere: first,
                sphere_count: candidate.len(),
            });
            placed = true;
        }
        if !placed {
            out.not_placed.push(i);
        }
    }
    out.not_placed.sort_unstable();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::powder::clump::Sphere;

    fn templates() -> Vec<ClumpTemplate> {
        let pair = [
            Sphere {
                centre: [0.0; 3],
                radius: 1.0,
            },
            Sphere {
                centre: [1.4, 0.0, 0.0],
                radius: 0.8,
            },
        ];
        vec![
            ClumpTemplate::sphere(1.0, 7970.0).unwrap(),
            ClumpTemplate::new(&pair, 7970.0)
                .unwrap()
                .scaled_to_diameter(1.0),
        ]
    }

    fn draws(n: usize, seed: u64) -> Vec<BodyDraw> {
        let mut rng = crate::rng::seeded(seed);
        (0..n)
            .map(|_| BodyDraw {
                template: (rng.random::<f64>() < 0.6) as usize,
                diameter: 30e-6 + 120e-6 * rng.random::<f64>(),
            })
            .collect()
    }

    fn assert_no_overlap(ins: &Insertion) {
        // brute force over all member pairs of different bodies
        for (a, sa) in ins.spheres.iter().enumerate() {
            for sb in &ins.spheres[a + 1..] {
                if sa.body == sb.body {
                    continue;
                }
                let d = (0..3)
                    .map(|k| (sa.centre[k] - sb.centre[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    d >= sa.radius + sb.radius - 1e-15,
                    "bodies {} and {} overlap",
                    sa.body,
                    sb.body
                );
            }
        }
    }

    #[test]
    fn rain_places_every_body_without_overlap_inside_the_grown_box() {
        let t = templates();
        let d = draws(1500, 1);
        let region = Region {
            min: [0.0, 0.0, 1e-3],
            max: [2e-3, 1e-3, 1.5e-3],
        };
        let mut rng = crate::rng::seeded(9);
        let ins = rain(&t, &d, &RainOptions::new(region), &mut rng).unwrap();
        assert!(ins.not_placed.is_empty());
        assert_eq!(ins.bodies.len(), d.len());
        assert_no_overlap(&ins);
        for s in &ins.spheres {
            for k in 0..3 {
                assert!(
                    s.centre[k] - s.radius >= ins.region.min[k] - 1e-12
                        && s.centre[k] + s.radius <= ins.region.max[k] + 1e-12
                );
            }
        }
        // mass is the sum of the scaled templates, body offsets rebuild the world spheres
        let want: f64 = d
            .iter()
            .map(|b| t[b.template].scaled_to_diameter(b.diameter).mass)
            .sum();
        assert!((ins.mass() - want).abs() < 1e-12 * want);
        for b in &ins.bodies {
            for s in &ins.spheres[b.first_sphere..b.first_sphere + b.sphere_count] {
                let w = b.orientation.rotate(s.body_offset);
                for k in 0..3 {
                    assert!((b.position[k] + w[k] - s.centre[k]).abs() < 1e-15);
                }
            }
        }
        let f = ins.solid_fraction(&t);
        assert!(f > 0.05 && f <= 0.16, "fill {f}");
    }

    #[test]
    fn rain_is_seeded_and_reports_what_does_not_fit() {
        let t = templates();
        let d = draws(300, 2);
        let region = Region {
            min: [0.0; 3],
            max: [1e-3, 1e-3, 0.4e-3],
        };
        let run = |seed| {
            rain(
                &t,
                &d,
                &RainOptions::new(region),
                &mut crate::rng::seeded(seed),
            )
            .unwrap()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5).bodies[0].position, run(6).bodies[0].position);
        // a fixed box that is too small: the rest is reported, not dropped
        let opts = RainOptions {
            grow_upward: false,
            attempts: 50,
            ..RainOptions::new(region)
        };
        let ins = rain(&t, &d, &opts, &mut crate::rng::seeded(5)).unwrap();
        assert!(!ins.not_placed.is_empty());
        assert_eq!(ins.bodies.len() + ins.not_placed.len(), d.len());
        assert_no_overlap(&ins);
        let bad = RainOptions {
            fill_fraction: 0.6,
            ..RainOptions::new(region)
        };
        assert_eq!(
            rain(&t, &d, &bad, &mut crate::rng::seeded(5)),
            Err(InsertError::BadFill(0.6))
        );
    }
}
