//! Cost of rigid multi-sphere clumps against spheres: the same number of bodies with the same
//! drawn sizes (GA size distribution, data/powders/ga.toml), once all spheres, once with the GA
//! shape mix (69 % elongated clumps + satellite clumps), rain-inserted into a periodic box over a
//! floor and run for the same number of steps while they fall and pack.
//!
//! `cargo run --release -p dem --example clump_bench -- [BODIES] [STEPS] [THREADS]`
//! (defaults 5000, 3000, 1). Prints one line per case (`key=value`) and the ratios: cost per
//! body-step and per simulated second (the GA members are smaller, so the time step is too).

use dem::powder::shape::ShapeDistribution;
use dem::powder::{insert, Powder};
use dem::prelude::*;
use rand::SeedableRng;

fn case(spheres_only: bool, bodies: usize, steps: u64) -> (f64, f64, usize, usize, f64) {
    let mut powder = Powder::preset("ga").expect("GA preset");
    if spheres_only {
        powder.shape = ShapeDistribution::spheres();
    }
    let templates = powder.shape_library().expect("clumps").templates();
    let ga = Powder::preset("ga").expect("GA preset");
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
    let mut draws = ga.draw_count(bodies, &mut rng);
    if spheres_only {
        for d in draws.iter_mut() {
            d.template = 0;
        }
    }
    // footprint holding about 4 layers of D50 ≈ 73 µm (by volume) bodies
    let side = ((bodies as f64) / 4.0).sqrt() * 80e-6;
    let mut opts = insert::RainOptions::new(insert::Region {
        min: [0.0, 0.0, 0.0],
        max: [side, side, 0.5e-3],
    });
    opts.velocity = [0.0, 0.0, -0.2];
    opts.fill_fraction = 0.25;
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(8);
    let placed = insert::rain(&templates, &draws, &opts, &mut rng).expect("rain");
    assert!(placed.not_placed.is_empty(), "no room for every body");
    let top = placed.region.max[2];
    let mut b = WorldBuilder::new(Domain {
        lo: [0.0; 3],
        hi: [side, side, top + 0.5e-3],
        periodic: [true, true, false],
    });
    let m = b.material(Material::new("SUS304", 7970.0, 193e9, 0.265).softened(193e6));
    b.default_pair(PairProps {
        restitution: 0.3,
        sliding_friction: 0.4,
        rolling_friction: 0.1,
        surface_energy: 0.013,
    });
    b.model(ContactModel {
        twisting: true,
        ..ContactModel::default()
    });
    b.insertion(m, &placed, &templates);
    b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], m));
    let mut w = b.build().expect("world");
    // warm-up (first contacts, list builds), then the timed steps
    for _ in 0..200 {
        w.step().expect("stable");
    }
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        w.step().expect("stable");
    }
    let wall = t0.elapsed().as_secs_f64();
    (
        wall,
        w.dt,
        w.spheres.len(),
        w.clumps.len(),
        w.coordination(),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let bodies: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5000);
    let steps: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3000);
    let threads: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    pool.install(|| {
        let mut res = Vec::new();
        for (name, spheres_only) in [("spheres", true), ("ga_shape_mix", false)] {
            let (wall, dt, n_spheres, n_clumps, z) = case(spheres_only, bodies, steps);
            let per = wall / (bodies as f64 * steps as f64);
            println!(
                "case={name} bodies={bodies} spheres={n_spheres} clumps={n_clumps} threads={threads} steps={steps} dt_s={dt:.4e} wall_s={wall:.3} us_per_body_step={:.4} body_steps_per_s={:.4e} sphere_steps_per_s={:.4e} mean_coordination={z:.3}",
                per * 1e6,
                1.0 / per,
                n_spheres as f64 * steps as f64 / wall
            );
            res.push((per, dt));
        }
        let (s, g) = (res[0], res[1]);
        println!(
            "ratio_cost_per_body_step_ga_vs_spheres={:.3} ratio_cost_per_simulated_second={:.3}",
            g.0 / s.0,
            (g.0 / g.1) / (s.0 / s.1)
        );
    });
}
