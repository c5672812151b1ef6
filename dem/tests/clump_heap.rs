//! Shape raises the angle of repose: the GA shape mix (rigid multi-sphere clumps, data/powders/
//! ga.toml) heaps steeper than spheres of the same size distribution and the same friction.
//!
//! **Heap** (`heap_of_ga_clumps_is_steeper_than_of_spheres`): a quasi-2-D sandpile on a finite
//! table. A slab periodic in y (4 D50 thick) holds a static table (a box wall, x ∈ [−B, B],
//! with a low rim at each edge); bodies are rain-inserted over the whole table width and fall
//! onto it; what the table cannot hold flows over its edges onto a catch floor far below. The
//! pile left on the table stands at the angle of repose. Measured four ways: from the summit
//! height h over the table centre, α_h = arctan(h/B); from the cross-section A under the top
//! profile, α_A = arctan(A/B²) (the angle of the triangular pile of the same cross-section:
//! the whole surface averaged, biased high by the layer the rims hold and by the pile's rounded
//! top, so a comparative measure); by one least-squares fit of both flanks of the top profile,
//! h = a − s|x| over 0.1 B < |x| < 0.9 B; and by the edge-tracing linear regression of
//! `measure::avalanche` on each face (the paper's Appendix A method). Same seed, same size
//! draws for both powders; only the shapes differ; several seeds.
//!
//! **Proxy** (`a_rod_along_an_incline_stays_where_a_sphere_rolls`, always fast): on a slope
//! with μ_r < tan θ < μ_s a sphere rolls away, a two-sphere rod lying along the slope cannot
//! roll and stays — the mechanism by which elongated particles raise the angle of repose.

use dem::measure::avalanche::{avalanche_angle, trace_edge, AvalancheParams, Face};
use dem::measure::Snapshot;
use dem::powder::clump::{ClumpTemplate, Sphere};
use dem::powder::shape::ShapeDistribution;
use dem::powder::{insert, Powder};
use dem::prelude::*;
use dem::rigid::quat::Quat;

const RHO: f64 = 7970.0;

fn powder_material() -> Material {
    Material::new("powder", RHO, 193e9, 0.265).softened(5e6)
}

fn pair() -> PairProps {
    PairProps {
        restitution: 0.3,
        sliding_friction: 0.5,
        rolling_friction: 0.05,
        surface_energy: 0.0,
    }
}

/// Result of one heap.
#[derive(Debug)]
struct Heap {
    /// arctan(summit height / table half-width), degrees.
    angle_from_height_deg: f64,
    /// arctan(A / B²) from the cross-section A = ∫ h(x) dx under the top profile, degrees.
    angle_from_area_deg: f64,
    /// Both flanks' top profile fitted together, h = a − s |x| for 0.1 B < |x| < 0.9 B:
    /// arctan s, degrees.
    angle_two_flank_deg: f64,
    /// Edge-regression angles of the −x and +x faces, degrees.
    faces_deg: [Option<f64>; 2],
    bodies_on_table: usize,
    clumps: usize,
    #[allow(dead_code)] // printed with the struct
    steps: u64,
    wall_s: f64,
}

/// Angles of a pile on a table x ∈ [−B, B] from its top profile h(x) (column centre, height
/// above the table): the area angle arctan(∫h dx / B²) — exact for a triangular pile,
/// h = tan α (B − |x|), and an average over the whole surface — and the two-flank regression
/// angle, the ordinary least-squares fit of h = a − s|x| to the columns with 0.1 B < |x| <
/// 0.9 B (both flanks share one slope; the foot and the summit are left out).
fn profile_angles(profile: &[[f64; 2]], b_half: f64) -> (f64, f64) {
    let dx = profile.get(1).map_or(b_half, |p| p[0] - profile[0][0]);
    let area: f64 = profile
        .iter()
        .filter(|p| p[0].abs() < b_half)
        .map(|p| p[1] * dx)
        .sum();
    let pts: Vec<(f64, f64)> = profile
        .iter()
        .map(|p| (p[0].abs(), p[1]))
        .filter(|&(u, _)| u > 0.1 * b_half && u < 0.9 * b_half)
        .collect();
    let n = pts.len() as f64;
    let (mu, mh) = pts
        .iter()
        .fold((0.0, 0.0), |a, &(u, h)| (a.0 + u / n, a.1 + h / n));
    let (suh, suu) = pts.iter().fold((0.0, 0.0), |a, &(u, h)| {
        (a.0 + (u - mu) * (h - mh), a.1 + (u - mu) * (u - mu))
    });
    let slope = -suh / suu;
    (
        (area / (b_half * b_half)).atan().to_degrees(),
        slope.atan().to_degrees(),
    )
}

fn heap(spheres_only: bool, bodies: usize, seed: u64) -> Heap {
    let mut powder = Powder::preset("ga").unwrap();
    if spheres_only {
        powder.shape = ShapeDistribution::spheres();
    }
    let library = powder.shape_library().unwrap();
    let templates = library.templates();
    // the same size draws for both powders: sizes from their own generator stream
    let mut size_rng = dem::rng::seeded(seed);
    let ga = Powder::preset("ga").unwrap();
    let mut draws = ga.draw_count(bodies, &mut size_rng);
    for d in draws.iter_mut() {
        // a narrow size range keeps the smallest member (the time step) and the slab sensible
        d.diameter = d.diameter.clamp(60e-6, 100e-6);
        if spheres_only {
            d.template = 0;
        }
    }
    let b_half = 0.6e-3;
    let w = 0.3e-3;
    let mut opts = insert::RainOptions::new(insert::Region {
        min: [-b_half, 0.0, 0.1e-3],
        max: [b_half, w, 0.4e-3],
    });
    opts.velocity = [0.0, 0.0, -0.1];
    opts.fill_fraction = 0.2;
    let mut rng = dem::rng::seeded(seed + 1);
    let placed = insert::rain(&templates, &draws, &opts, &mut rng).unwrap();
    assert!(placed.not_placed.is_empty());
    let top = placed.region.max[2];
    let floor_z = -0.6e-3;
    let mut b = WorldBuilder::new(Domain {
        lo: [-3e-3, 0.0, floor_z - 0.1e-3],
        hi: [3e-3, w, top + 0.2e-3],
        periodic: [false, true, false],
    });
    let m = b.material(powder_material());
    b.default_pair(pair());
    b.model(ContactModel {
        cohesion: false,
        ..ContactModel::default()
    });
    b.insertion(m, &placed, &templates);
    let (y0, y1) = (-1e-3, w + 1e-3);
    b.wall(Wall::blade(
        "table",
        [-b_half, y0, -0.1e-3],
        [b_half, y1, 0.0],
        [0.0; 3],
        m,
    ));
    for (x0, x1) in [(-b_half, -b_half + 20e-6), (b_half - 20e-6, b_half)] {
        b.wall(Wall::blade(
            "rim",
            [x0, y0, 0.0],
            [x1, y1, 30e-6],
            [0.0; 3],
            m,
        ));
    }
    b.wall(Wall::plane(
        "catch",
        [0.0, 0.0, floor_z],
        [0.0, 0.0, 1.0],
        m,
    ));
    let mut world = b.build().unwrap();
    let clumps = world.clumps.len();
    let t0 = std::time::Instant::now();
    // fall (≈ 10 ms from the top of the rain) and settle: stop when the kinetic energy per
    // body on the table is below 1e-3 of the potential energy of one diameter, or at 80 ms
    let e_ref = powder.particle_mass(80e-6) * 9.81 * 80e-6;
    let t_end = 0.08;
    let mut steps = 0u64;
    while world.time < t_end {
        for _ in 0..2000 {
            world.step().unwrap();
        }
        steps += 2000;
        if world.time > 0.02 {
            let (et, er) = world.kinetic_energy();
            if et + er < 1e-3 * e_ref * bodies as f64 {
                break;
            }
        }
    }
    // the pile on the table: spheres above the table top, inside its width
    let s = &world.spheres;
    let keep: Vec<usize> = (0..s.len())
        .filter(|&i| s.x[i][2] > 0.0 && s.x[i][0].abs() < b_half)
        .collect();
    let pos: Vec<[f64; 3]> = keep.iter().map(|&i| s.x[i]).collect();
    let vel: Vec<[f64; 3]> = keep.iter().map(|&i| s.v[i]).collect();
    let rad: Vec<f64> = keep.iter().map(|&i| s.radius[i]).collect();
    let mas: Vec<f64> = keep.iter().map(|&i| s.mass[i]).collect();
    let snap = Snapshot::spheres(world.time, &pos, &vel, &rad, &mas);
    let summit = pos
        .iter()
        .zip(rad.iter())
        .filter(|(x, _)| x[0].abs() < 0.15 * b_half)
        .map(|(x, r)| x[2] + r)
        .fold(0.0, f64::max);
    let mut faces = [None, None];
    for (k, face) in [Face::MinusX, Face::PlusX].into_iter().enumerate() {
        let mut p = AvalancheParams::new([-b_half, b_half], 40e-6, 0.0);
        p.face = face;
        faces[k] = avalanche_angle(&snap, &p).angle_deg;
    }
    let profile = trace_edge(&snap, &AvalancheParams::new([-b_half, b_half], 40e-6, 0.0));
    let (angle_from_area_deg, angle_two_flank_deg) = profile_angles(&profile, b_half);
    let (ids, _) = world.body_indices();
    let mut on_table: Vec<usize> = keep.iter().map(|&i| ids[i]).collect();
    on_table.sort_unstable();
    on_table.dedup();
    Heap {
        angle_from_height_deg: (summit / b_half).atan().to_degrees(),
        angle_from_area_deg,
        angle_two_flank_deg,
        faces_deg: faces,
        bodies_on_table: on_table.len(),
        clumps,
        steps,
        wall_s: t0.elapsed().as_secs_f64(),
    }
}

/// The estimators against closed forms: a triangular pile of angle α and a pile with a
/// lopsided summit.
#[test]
fn profile_angles_of_a_triangle_are_its_angle() {
    let b = 0.6e-3;
    for alpha in [20.0f64, 33.0, 41.0] {
        let t = alpha.to_radians().tan();
        let profile: Vec<[f64; 2]> = (0..24)
            .map(|k| {
                let x = -b + (k as f64 + 0.5) * (2.0 * b / 24.0);
                [x, t * (b - x.abs())]
            })
            .collect();
        let (area, flank) = profile_angles(&profile, b);
        // an even column count puts the summit on a column boundary: the midpoint sum is exact
        assert!((area - alpha).abs() < 1e-9, "{area} vs {alpha}");
        assert!((flank - alpha).abs() < 1e-9, "{flank} vs {alpha}");
    }
    // one flank at 30°, the other at 40°: the two-flank fit gives a slope between them
    let profile: Vec<[f64; 2]> = (0..24)
        .map(|k| {
            let x = -b + (k as f64 + 0.5) * (2.0 * b / 24.0);
            let a: f64 = if x < 0.0 { 30.0 } else { 40.0 };
            [x, a.to_radians().tan() * (b - x.abs())]
        })
        .collect();
    let (area, flank) = profile_angles(&profile, b);
    let mean = 0.5 * (30f64.to_radians().tan() + 40f64.to_radians().tan());
    assert!((flank.to_radians().tan() - mean).abs() < 1e-9);
    assert!((area.to_radians().tan() - mean).abs() < 1e-9);
}

/// The heap, for several seeds: 800 bodies each, too slow for the default run (≈ 2 × 10⁸
/// sphere-steps per GA heap, about 80 s per seed in release here); run it with
/// `cargo test -p dem --release --test clump_heap -- --ignored --nocapture`
/// (`HEAP_SEEDS="11 12 13 14 15 16"` is the default, `HEAP_BODIES=N` changes the size).
/// Criterion: for **every** seed the GA pile is steeper than the sphere pile by the two
/// measures that see the whole pile — the area angle and the summit angle — and, averaged
/// over the seeds, by more than 2° in the area angle and in the two-flank regression (one
/// seed of six ties in the two-flank fit, the flanks of a 400-body pile scatter by several
/// degrees; single-face angles scatter by up to 8° and are only printed). The figures of
/// docs/powders.md come from it. The default run keeps the fast proxy below and the
/// estimators' closed-form test above.
#[test]
#[ignore]
fn heap_of_ga_clumps_is_steeper_than_of_spheres() {
    let n: usize = std::env::var("HEAP_BODIES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(800);
    let seeds: Vec<u64> = std::env::var("HEAP_SEEDS")
        .unwrap_or_else(|_| "11 12 13 14 15 16".into())
        .split_whitespace()
        .filter_map(|s| s.parse().ok())
        .collect();
    assert!(!seeds.is_empty(), "HEAP_SEEDS holds no seed");
    let mut rows = Vec::new();
    let fmt = |a: Option<f64>| a.map_or("-".to_string(), |a| format!("{a:.1}"));
    for &seed in &seeds {
        let sp = heap(true, n, seed);
        let ga = heap(false, n, seed);
        eprintln!("seed {seed}\n  spheres: {sp:?}\n  GA mix:  {ga:?}");
        assert_eq!(sp.clumps, 0);
        assert!(ga.clumps > n / 2, "GA: {} clumps of {n}", ga.clumps);
        assert!(
            ga.bodies_on_table > 50 && sp.bodies_on_table > 50,
            "piles too small"
        );
        eprintln!(
            "| {seed} | {} / {} | {:.1} → {:.1} | {:.1} → {:.1} | {:.1} → {:.1} | {}, {} → {}, {} | {:.0} / {:.0} s |",
            sp.bodies_on_table,
            ga.bodies_on_table,
            sp.angle_from_area_deg,
            ga.angle_from_area_deg,
            sp.angle_two_flank_deg,
            ga.angle_two_flank_deg,
            sp.angle_from_height_deg,
            ga.angle_from_height_deg,
            fmt(sp.faces_deg[0]),
            fmt(sp.faces_deg[1]),
            fmt(ga.faces_deg[0]),
            fmt(ga.faces_deg[1]),
            sp.wall_s,
            ga.wall_s,
        );
        rows.push((seed, sp, ga));
    }
    let k = rows.len() as f64;
    let mean =
        |f: &dyn Fn(&Heap) -> f64| rows.iter().map(|(_, sp, ga)| f(ga) - f(sp)).sum::<f64>() / k;
    let d_area = mean(&|h| h.angle_from_area_deg);
    let d_flank = mean(&|h| h.angle_two_flank_deg);
    let d_summit = mean(&|h| h.angle_from_height_deg);
    eprintln!(
        "mean GA − spheres over {} seeds: area {d_area:+.1}°, two-flank {d_flank:+.1}°, summit {d_summit:+.1}°",
        rows.len()
    );
    for (seed, sp, ga) in &rows {
        assert!(
            ga.angle_from_area_deg > sp.angle_from_area_deg,
            "seed {seed}: area angle GA {:.1}° vs spheres {:.1}°",
            ga.angle_from_area_deg,
            sp.angle_from_area_deg
        );
        assert!(
            ga.angle_from_height_deg > sp.angle_from_height_deg,
            "seed {seed}: summit angle GA {:.1}° vs spheres {:.1}°",
            ga.angle_from_height_deg,
            sp.angle_from_height_deg
        );
    }
    assert!(
        d_area > 2.0 && d_flank > 2.0,
        "mean differences: area {d_area:.1}°, two-flank {d_flank:.1}°"
    );
}

/// Proxy: slope θ with tan θ = 0.25, between the rolling (0.05) and sliding (0.5) friction.
#[test]
fn a_rod_along_an_incline_stays_where_a_sphere_rolls() {
    let r = 40e-6;
    let theta = 0.25f64.atan();
    let g = 9.81;
    let mut b = WorldBuilder::new(Domain {
        lo: [-5e-3, -1e-3, -1e-3],
        hi: [5e-3, 1e-3, 1e-3],
        periodic: [false; 3],
    });
    let m = b.material(powder_material());
    b.default_pair(pair());
    b.model(ContactModel {
        cohesion: false,
        ..ContactModel::default()
    });
    // the incline is the plane z = 0 with gravity tilted down-slope along −x
    b.gravity([-g * theta.sin(), 0.0, -g * theta.cos()]);
    let rod = ClumpTemplate::new(
        &[
            Sphere {
                centre: [-0.6 * r, 0.0, 0.0],
                radius: r,
            },
            Sphere {
                centre: [0.6 * r, 0.0, 0.0],
                radius: r,
            },
        ],
        RHO,
    )
    .unwrap();
    let c = b.clump(m, [0.0, -0.4e-3, r], Quat::IDENTITY, &rod);
    let s = b.sphere(m, [0.0, 0.4e-3, r], r);
    b.wall(Wall::plane("incline", [0.0; 3], [0.0, 0.0, 1.0], m));
    let mut w = b.build().unwrap();
    for _ in 0..40_000 {
        w.step().unwrap();
    }
    let t = w.time;
    let rod_x = w.clumps.state[c].position[0];
    let sphere_x = w.spheres.x[w
        .spheres
        .id
        .iter()
        .position(|&id| id == (s + 1) as u64)
        .unwrap()][0];
    // a rolling solid sphere accelerates at (5/7) g sin θ minus rolling resistance
    let free = 0.5 * (5.0 / 7.0) * g * theta.sin() * t * t;
    eprintln!(
        "t = {t:.3e} s: rod moved {rod_x:.3e} m, sphere {sphere_x:.3e} m (free roll {free:.3e} m)"
    );
    assert!(
        sphere_x < -0.3 * free,
        "the sphere must roll: {sphere_x:e} m"
    );
    assert!(rod_x.abs() < 1e-3 * r, "the rod must stay: {rod_x:e} m");
}
