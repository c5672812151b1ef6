//! Cost of rigid multi-sphere clumps against spheres: the same number of bodies with the same
//! drawn sizes (GA size distribution, data/powders/ga.toml), once all spheres, once with the GA
//! shape mix (69 % elongated clumps + satellite clumps), rain-inserted into a periodic box over a
//! floor and run for the same number of steps while they fall and pack.
//!
//! `cargo run --release -p dem --example clump_bench -- [BODIES] [STEPS] [THREADS] [WARMUP_US] [REPEATS]`
//! (defaults 5000, 2000, 1, 1200, 2). The bodies are thrown down at 0.4 m/s from a rain at 30 %
//! solid fraction and run WARMUP_US µs of simulated time until they are packed on the floor (in
//! contact, as in a pile or a spread layer); then STEPS steps are timed on a copy, REPEATS times per case, the
//! cases alternating (the machine may be shared: the fastest repeat is kept). Prints one line per
//! case (`key=value`, with the stage times) and the ratios: cost per body-step and per simulated
//! second (the GA satellites are smaller, so the time step is too).

use dem::powder::shape::ShapeDistribution;
use dem::powder::{insert, Powder};
use dem::prelude::*;

fn build(spheres_only: bool, bodies: usize, warmup_s: f64) -> World {
    let mut powder = Powder::preset("ga").expect("GA preset");
    if spheres_only {
        powder.shape = ShapeDistribution::spheres();
    }
    let templates = powder.shape_library().expect("clumps").templates();
    let ga = Powder::preset("ga").expect("GA preset");
    let mut rng = dem::rng::seeded(7);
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
        max: [side, side, 0.3e-3],
    });
    opts.velocity = [0.0, 0.0, -0.4];
    opts.fill_fraction = 0.3;
    let mut rng = dem::rng::seeded(8);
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
    while w.time < warmup_s {
        w.step().expect("stable");
    }
    w
}

/// Times `steps` steps on a copy of the packed world: (wall s, stage times).
fn time(w: &World, steps: u64) -> (f64, dem::world::StageTimes) {
    let mut w = w.clone();
    w.times = Default::default();
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        w.step().expect("stable");
    }
    (t0.elapsed().as_secs_f64(), w.times)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |k: usize, d: u64| -> u64 { args.get(k).and_then(|s| s.parse().ok()).unwrap_or(d) };
    let bodies = arg(1, 5000) as usize;
    let steps = arg(2, 2000);
    let threads = arg(3, 1) as usize;
    let warmup_s = arg(4, 1200) as f64 * 1e-6;
    let repeats = arg(5, 2) as usize;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    pool.install(|| {
        let worlds: Vec<(&str, World)> = [("spheres", true), ("ga_shape_mix", false)]
            .into_iter()
            .map(|(name, only)| (name, build(only, bodies, warmup_s)))
            .collect();
        let mut best = vec![(f64::INFINITY, dem::world::StageTimes::default()); 2];
        for _ in 0..repeats {
            for (k, (_, w)) in worlds.iter().enumerate() {
                let t = time(w, steps);
                if t.0 < best[k].0 {
                    best[k] = t;
                }
            }
        }
        let mut res = Vec::new();
        for (k, (name, w)) in worlds.iter().enumerate() {
            let (wall, st) = best[k];
            let per = wall / (bodies as f64 * steps as f64);
            println!(
                "case={name} bodies={bodies} spheres={} clumps={} threads={threads} steps={steps} dt_s={:.4e} wall_s={wall:.3} us_per_body_step={:.4} body_steps_per_s={:.4e} sphere_steps_per_s={:.4e} mean_coordination={:.3} stage_s: integrate={:.3} neighbor={:.3} pairs={:.3} walls={:.3}",
                w.spheres.len(),
                w.clumps.len(),
                w.dt,
                per * 1e6,
                1.0 / per,
                w.spheres.len() as f64 * steps as f64 / wall,
                w.coordination(),
                st.integrate,
                st.neighbor,
                st.pairs,
                st.walls
            );
            res.push((per, w.dt));
        }
        let (s, g) = (res[0], res[1]);
        println!(
            "ratio_cost_per_body_step_ga_vs_spheres={:.3} ratio_cost_per_simulated_second={:.3}",
            g.0 / s.0,
            (g.0 / g.1) / (s.0 / s.1)
        );
    });
}
