//! Two measurement tables of the charge and field stages, printed as Markdown.
//!
//! - `hold`: the error of holding the field of the other charges for k − 1 steps
//!   (`[field] update_every = k`), on a bipolar charged cloud of 300 spheres (R = 50 µm,
//!   ±1e-5 C/kg) falling at 0.3 m/s onto a grounded plate (charges drain on touching it): the
//!   electrostatic force on each particle with the held field against a fresh evaluation of the
//!   same state, sampled at six points of the run, one step before each refresh.
//! - `window`: the backward-Euler relaxation window on the peer bed of `bench/dem/peer_10k.toml`
//!   (10,000 settled SS304 spheres on a grounded floor; reads
//!   `../shared/bench/dem-peer/settled_bed_10k.data`), every sphere at a random-sign 1e-5 C/kg,
//!   GA resistivity, no field, 300 steps: CG iterations, solves, charge-stage time and the charge
//!   error against relaxing every step, for `relax_every` = k and looser solver tolerances, beside
//!   the change a 1 % larger contact conductance makes (the model's own sensitivity, for scale).
//!
//! `cargo run --release -p dem --example charge_tables -- [hold|window|all]` (default all).
//! `bash bench/dem_charge_tables.sh` runs it.

use dem::charge::{ChargeModel, RelaxSolver};
use dem::field::FieldSpec;
use dem::laws::charge::CondenserModel;
use dem::prelude::*;
use std::path::Path;

const R: f64 = 50e-6;

fn condenser(vc: f64) -> CondenserModel {
    CondenserModel {
        efficiency: 1.0,
        contact_potential_v: vc,
        gap_m: 300e-9,
    }
}

/// `n` spheres at random places above the plate, 2.2 R apart at least, bipolar 1e-5 C/kg.
fn charged_cloud(n: usize, seed: u64) -> World {
    let mut b = WorldBuilder::new(Domain {
        lo: [0.0; 3],
        hi: [2e-3, 2e-3, 2e-3],
        periodic: [false; 3],
    });
    let p = b.material(Material::new("powder", 7970.0, 193e9, 0.265).softened(193e6));
    let steel = b.material(Material::new("steel", 8060.0, 203e9, 0.275).softened(193e6));
    b.default_pair(PairProps {
        restitution: 0.5,
        sliding_friction: 0.3,
        rolling_friction: 0.0,
        surface_energy: 0.0,
    });
    b.gravity([0.0, 0.0, -9.81]);
    let mut s = seed;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut placed: Vec<[f64; 3]> = Vec::new();
    while placed.len() < n {
        let x = [
            2e-4 + 1.6e-3 * rnd(),
            2e-4 + 1.6e-3 * rnd(),
            1.2 * R + 6e-4 * rnd(),
        ];
        let free = placed.iter().all(|y| {
            ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt() > 2.2 * R
        });
        if free {
            placed.push(x);
        }
    }
    for x in &placed {
        b.sphere(p, *x, R);
    }
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], steel));
    let mut w = b.build().expect("charged cloud");
    w.set_initial_charge(1e-5, true, seed);
    for v in w.spheres.v.iter_mut() {
        v[2] = -0.3;
    }
    let mut m = ChargeModel::new(condenser(0.5), 1.0);
    m.conductance_per_reff_s_per_m = 4.0 / 5710.5;
    m.grounded = vec!["plate".into()];
    m.tolerance = 1e-10;
    w.enable_charge(m).expect("charge model");
    w
}

fn hold_table() {
    println!("| update_every k | held steps | median rel. error | p90 | max |");
    println!("|---|---|---|---|---|");
    for &k in &[2u64, 10, 50, 100, 200] {
        let mut w = charged_cloud(300, 21);
        w.enable_field(FieldSpec {
            update_every: k,
            ..FieldSpec::default()
        })
        .expect("field");
        let mut errs = Vec::new();
        for round in 0..6 {
            // advance to one step before the next refresh: the held field is k − 1 steps old
            let target = (round + 1) * 150 * k.max(2) / k * k + k - 1;
            while w.step < target {
                w.step().expect("step");
            }
            let mut held = w.clone();
            let mut fresh = w.clone();
            let mut none = w.clone();
            fresh.field.as_mut().unwrap().last_update = u64::MAX; // forces a re-evaluation
            none.field = None;
            held.compute_forces();
            fresh.compute_forces();
            none.compute_forces();
            for i in 0..w.spheres.len() {
                let fe: Vec<f64> = (0..3)
                    .map(|c| fresh.spheres.force[i][c] - none.spheres.force[i][c])
                    .collect();
                let de: Vec<f64> = (0..3)
                    .map(|c| held.spheres.force[i][c] - fresh.spheres.force[i][c])
                    .collect();
                let n = fe.iter().map(|x| x * x).sum::<f64>().sqrt();
                if n > 0.0 {
                    errs.push(de.iter().map(|x| x * x).sum::<f64>().sqrt() / n);
                }
            }
        }
        errs.sort_by(f64::total_cmp);
        let at = |p: f64| errs[((errs.len() - 1) as f64 * p) as usize];
        println!(
            "| {k} | {} | {:.2e} | {:.2e} | {:.2e} |",
            k - 1,
            at(0.5),
            at(0.9),
            at(1.0)
        );
    }
    println!();
    println!("(error of the electrostatic force: |F_held − F_fresh| / |F_fresh| per particle)");
}

fn peer_bed(k: u32) -> World {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../bench/dem/peer_10k.toml");
    let mut w = match dem::scenario::load(Path::new(path)) {
        Ok(s) => s.world,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    w.set_initial_charge(1e-5, true, 1);
    let mut m = ChargeModel::new(condenser(0.5), 5710.5);
    m.grounded = vec!["floor".into()];
    m.relax_every = k;
    w.enable_charge(m).expect("charge model");
    w
}

fn window_table() {
    let steps = 300;
    let q0 = peer_bed(1).spheres.charge.clone();
    let qmax = q0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut reference: Option<Vec<f64>> = None;
    println!("| relax_every k | case | CG iterations | solves | charge stage (s) | error vs k = 1 (rel. to charge moved) | max error / q_max |");
    println!("|---|---|---|---|---|---|---|");
    for (k, gscale, tol) in [
        (1u32, 1.0, 1e-6),
        (2, 1.0, 1e-6),
        (5, 1.0, 1e-6),
        (10, 1.0, 1e-6),
        (20, 1.0, 1e-6),
        (1, 1.01, 1e-6),
        (1, 1.0, 1e-5),
        (1, 1.0, 1e-4),
        (1, 1.0, 1e-3),
        (10, 1.0, 1e-4),
    ] {
        let mut w = peer_bed(k);
        let m = &mut w.charge.as_mut().unwrap().model;
        m.conductance_per_reff_s_per_m *= gscale;
        m.tolerance = tol;
        // the backward-Euler window (the default `auto` would relax pairwise at this Δt/τ)
        m.solver = RelaxSolver::Network;
        for _ in 0..steps {
            w.step().expect("step");
        }
        let c = w.charge.as_ref().unwrap();
        let q = &w.spheres.charge;
        let r = reference.get_or_insert_with(|| q.clone());
        let norm = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let moved = norm(r, &q0);
        let err = norm(r, q);
        let emax = r
            .iter()
            .zip(q)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let case = if gscale != 1.0 {
            "G × 1.01".to_string()
        } else {
            format!("tolerance {tol:e}")
        };
        println!(
            "| {k} | {case} | {} | {} | {:.3} | {:.3e} | {:.3e} |",
            c.iterations,
            c.solves,
            c.time_s,
            err / moved,
            emax / qmax
        );
    }
    println!();
    println!("({steps} steps, network solver; the first row is the reference)");
}

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "all".into());
    match which.as_str() {
        "hold" => hold_table(),
        "window" => window_table(),
        "all" => {
            hold_table();
            println!();
            window_table();
        }
        other => {
            eprintln!("error: table `{other}` is not one of hold, window, all");
            std::process::exit(2);
        }
    }
}
