//! Shape raises the angle of repose: the GA shape mix (rigid multi-sphere clumps, data/powders/
//! ga.toml) heaps steeper than spheres of the same size distribution and the same friction.
//!
//! **Heap** (`heap_of_ga_clumps_is_steeper_than_of_spheres`): a quasi-2-D sandpile on a finite
//! table. A slab periodic in y (4 D50 thick) holds a static table (a box wall, x ∈ [−B, B],
//! with a low rim at each edge); bodies are rain-inserted over the whole table width and fall
//! onto it; what the table cannot hold flows over its edges onto a catch floor far below. The
//! pile left on the table stands at the angle of repose. Measured two ways: from the summit
//! height h over the table centre, α_h = arctan(h/B), and by the edge-tracing linear regression
//! of `measure::avalanche` on both faces (the paper's Appendix A method). Same seed, same size
//! draws for both powders; only the shapes differ.
//!
//! **Proxy** (`a_rod_along_an_incline_stays_where_a_sphere_rolls`, always fast): on a slope
//! with μ_r < tan θ < μ_s a sphere rolls away, a two-sphere rod lying along the slope cannot
//! roll and stays — the mechanism by which elongated particles raise the angle of repose.

use dem::measure::avalanche::{avalanche_angle, AvalancheParams, Face};
use dem::measure::Snapshot;
use dem::powder::clump::{ClumpTemplate, Sphere};
use dem::powder::shape::ShapeDistribution;
use dem::powder::{insert, Powder};
use dem::prelude::*;
use dem::rigid::quat::Quat;
use rand::SeedableRng;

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
    /// Edge-regression angles of the −x and +x faces, degrees.
    faces_deg: [Option<f64>; 2],
    bodies_on_table: usize,
    clumps: usize,
    steps: u64,
}

fn heap(spheres_only: bool, bodies: usize, seed: u64) -> Heap {
    let mut powder = Powder::preset("ga").unwrap();
    if spheres_only {
        powder.shape = ShapeDistribution::spheres();
    }
    let library = powder.shape_library().unwrap();
    let templates = library.templates();
    // the same size draws for both powders: sizes from their own generator stream
    let mut size_rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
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
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed + 1);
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
    let (ids, _) = world.body_indices();
    let mut on_table: Vec<usize> = keep.iter().map(|&i| ids[i]).collect();
    on_table.sort_unstable();
    on_table.dedup();
    Heap {
        angle_from_height_deg: (summit / b_half).atan().to_degrees(),
        faces_deg: faces,
        bodies_on_table: on_table.len(),
        clumps,
        steps,
    }
}

/// The heap: 800 bodies each, too slow for the default run (≈ 2 × 10⁸ sphere-steps for the GA
/// mix); run it with
/// `cargo test -p dem --release --test clump_heap -- --ignored --nocapture`
/// (`HEAP_BODIES=N` and `HEAP_SEED=S` change the size and the seed). The figures of
/// docs/powders.md come from it. The default run keeps the fast proxy below.
#[test]
#[ignore]
fn heap_of_ga_clumps_is_steeper_than_of_spheres() {
    let n: usize = std::env::var("HEAP_BODIES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(800);
    let seed: u64 = std::env::var("HEAP_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(11);
    let t0 = std::time::Instant::now();
    let sp = heap(true, n, seed);
    let t1 = t0.elapsed().as_secs_f64();
    let ga = heap(false, n, seed);
    let t2 = t0.elapsed().as_secs_f64() - t1;
    eprintln!("spheres: {sp:?} ({t1:.1} s)\nGA mix:  {ga:?} ({t2:.1} s)");
    assert_eq!(sp.clumps, 0);
    assert!(ga.clumps > n / 2, "GA: {} clumps of {n}", ga.clumps);
    assert!(
        ga.bodies_on_table > 50 && sp.bodies_on_table > 50,
        "piles too small"
    );
    let mean = |h: &Heap| {
        let f: Vec<f64> = h.faces_deg.iter().flatten().copied().collect();
        assert_eq!(f.len(), 2, "both faces must be traced: {h:?}");
        0.5 * (f[0] + f[1])
    };
    let (fs, fg) = (mean(&sp), mean(&ga));
    eprintln!(
        "summit angle: spheres {:.1}°, GA {:.1}°; mean face angle: spheres {fs:.1}°, GA {fg:.1}°",
        sp.angle_from_height_deg, ga.angle_from_height_deg
    );
    assert!(
        ga.angle_from_height_deg > sp.angle_from_height_deg,
        "summit angle GA {:.1}° vs spheres {:.1}°",
        ga.angle_from_height_deg,
        sp.angle_from_height_deg
    );
    assert!(
        fg > fs + 2.0,
        "mean face angle GA {fg:.1}° vs spheres {fs:.1}°"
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
