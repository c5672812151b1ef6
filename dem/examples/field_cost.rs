//! Cost of one electrostatic field evaluation (the field stage alone), printed as Markdown.
//!
//! - **Peer bed**: the 10,000-sphere bed of `bench/dem/peer_10k.toml` (it reads
//!   `../shared/bench/dem-peer/settled_bed_10k.data`), every sphere at a random-sign 1e-5 C/kg,
//!   the default field (cell multipole far field, 5 D_max cutoff, floor images): the best of
//!   REPEAT timed evaluations, with the near- and far-field work per particle.
//! - **Blade images**: a charged pile of 4,800 spheres (R = 20 µm, a 40 × 20 × 6 lattice of
//!   spacing 2.5 R, ±1e-5 C/kg) in front of a moving grounded blade on a grounded plate, one
//!   evaluation with and one without the blade's images (summed as a second source set), best of
//!   REPEAT each, the cases alternating.
//!
//! `cargo run --release -p dem --example field_cost -- [REPEAT]` (default 7; run it with
//! `RAYON_NUM_THREADS=1` for the one-thread figures). `bash bench/dem_field_cost.sh` runs it.

use dem::field::FieldSpec;
use dem::prelude::*;
use std::path::Path;

fn peer_bed_cost(repeat: usize) {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../bench/dem/peer_10k.toml");
    let mut w = match dem::scenario::load(Path::new(p)) {
        Ok(s) => s.world,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    w.set_initial_charge(1e-5, true, 3);
    let mut best = f64::INFINITY;
    for _ in 0..repeat {
        // a fresh stage evaluates the field at the next force computation
        w.enable_field(FieldSpec::default()).expect("default field");
        w.compute_forces();
        best = best.min(w.field.as_ref().unwrap().time_s);
    }
    let (near, far) = w.field.as_ref().unwrap().last_work();
    let n = w.spheres.len() as f64;
    println!("| case | particles | one evaluation (ms) | per particle (µs) | near-field source visits per particle | far cells per particle |");
    println!("|---|---|---|---|---|---|");
    println!(
        "| peer bed, multipole, 5 D_max, floor images | {} | {:.2} | {:.2} | {:.0} | {:.0} |",
        w.spheres.len(),
        best * 1e3,
        best * 1e6 / n,
        near as f64 / n,
        far as f64 / n
    );
    println!();
    println!("(a symmetric near-field pair is counted once; best of {repeat})");
}

fn blade_pile(blade_images: bool) -> (World, FieldSpec) {
    let r = 20e-6;
    let mut b = WorldBuilder::new(Domain {
        lo: [0.0; 3],
        hi: [4e-3, 2.2e-3, 2e-3],
        periodic: [false; 3],
    });
    let p = b.material(Material::new("powder", 7970.0, 193e9, 0.265).softened(193e6));
    b.default_pair(PairProps {
        restitution: 0.5,
        sliding_friction: 0.3,
        rolling_friction: 0.0,
        surface_energy: 0.0,
    });
    b.gravity([0.0; 3]);
    let a = 2.5 * r;
    for ix in 0..40 {
        for iy in 0..20 {
            for iz in 0..6 {
                b.sphere(
                    p,
                    [
                        1.05e-3 + a * ix as f64,
                        0.1e-3 + a * iy as f64,
                        r + 1e-7 + a * iz as f64,
                    ],
                    r,
                );
            }
        }
    }
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], p));
    b.wall(Wall::blade(
        "blade",
        [0.5e-3, 0.0, 0.1e-3],
        [1e-3, 2.2e-3, 1.5e-3],
        [0.05, 0.0, 0.0],
        p,
    ));
    let mut w = b.build().expect("blade pile");
    w.set_initial_charge(1e-5, true, 5);
    let spec = FieldSpec {
        image_blade: Some(if blade_images {
            "blade".into()
        } else {
            String::new()
        }),
        ..FieldSpec::default()
    };
    (w, spec)
}

fn blade_image_cost(repeat: usize) {
    let mut best = [f64::INFINITY; 2];
    let mut n = 0;
    for _ in 0..repeat {
        for (k, on) in [false, true].into_iter().enumerate() {
            let (mut w, spec) = blade_pile(on);
            n = w.spheres.len();
            w.enable_field(spec).expect("blade field");
            w.compute_forces();
            best[k] = best[k].min(w.field.as_ref().unwrap().time_s);
        }
    }
    println!(
        "| pile in front of the blade | spheres | without blade images (ms) | with (ms) | ratio |"
    );
    println!("|---|---|---|---|---|");
    println!(
        "| 40 × 20 × 6 lattice, R 20 µm, ±1e-5 C/kg | {n} | {:.2} | {:.2} | {:.2}× |",
        best[0] * 1e3,
        best[1] * 1e3,
        best[1] / best[0]
    );
    println!();
    println!("(best of {repeat} each)");
}

fn main() {
    let repeat: usize = match std::env::args().nth(1) {
        None => 7,
        Some(s) => match s.parse() {
            Ok(n) if n > 0 => n,
            _ => {
                eprintln!("error: REPEAT `{s}` is not a positive whole number");
                std::process::exit(2);
            }
        },
    };
    peer_bed_cost(repeat);
    println!();
    blade_image_cost(repeat);
}
