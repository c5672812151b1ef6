//! The cell-multipole field sum against the direct sum, on the 10,000-sphere peer bed of
//! ../shared/bench/dem-peer/ (polydisperse, periodic in x and y, grounded floor holding the
//! images), every sphere at a random-sign 1e-5 C/kg.
//!
//! Measured: per particle, |F_multipole − F_direct| / |F_direct| of the electrostatic force
//! (the force with the field stage minus the force without it), with the direct sum at the
//! same cutoff (5 D_max). The bounds below are the ones docs/charge-in-dem.md states.
//! `cargo test -p dem --release --test field_multipole -- --nocapture` prints the table.

use dem::charge::set_initial_charge;
use dem::field::{FieldMethod, FieldSpec};
use dem::world::World;
use std::path::Path;

fn peer_bed() -> World {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../bench/dem/peer_10k.toml");
    let s = dem::scenario::load(Path::new(p)).expect("peer scenario");
    s.world
}

/// Electrostatic force on every particle under `spec`.
fn field_forces(w: &World, spec: FieldSpec) -> Vec<[f64; 3]> {
    let mut none = w.clone();
    none.compute_forces();
    let mut with = w.clone();
    with.enable_field(spec).unwrap();
    with.compute_forces();
    (0..w.spheres.len())
        .map(|i| {
            let a = with.spheres.force[i];
            let b = none.spheres.force[i];
            [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
        })
        .collect()
}

fn rel_errors(a: &[[f64; 3]], reference: &[[f64; 3]]) -> Vec<f64> {
    let mut e: Vec<f64> = a
        .iter()
        .zip(reference)
        .filter_map(|(x, y)| {
            let n = (y[0] * y[0] + y[1] * y[1] + y[2] * y[2]).sqrt();
            let d = ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt();
            (n > 0.0).then_some(d / n)
        })
        .collect();
    e.sort_by(f64::total_cmp);
    e
}

fn pct(e: &[f64], p: f64) -> f64 {
    e[((e.len() - 1) as f64 * p).round() as usize]
}

#[test]
fn multipole_field_is_within_the_stated_bound_of_the_direct_sum() {
    let mut w = peer_bed();
    set_initial_charge(&mut w, 1e-5, true, 7);
    let spec = |method, cut: f64| FieldSpec {
        cutoff_diameters: cut,
        update_every: 1,
        method,
        ..FieldSpec::default()
    };
    let direct = field_forces(&w, spec(FieldMethod::Direct, 5.0));
    let mp = field_forces(&w, spec(FieldMethod::Multipole, 5.0));
    let e = rel_errors(&mp, &direct);
    // the cutoff's own error, for scale: direct at 5 D against direct at half the period (10.25 D)
    let wide = field_forces(&w, spec(FieldMethod::Direct, 10.25));
    let ec = rel_errors(&direct, &wide);
    let em = rel_errors(&mp, &wide);
    println!("comparison                         median    p90       max");
    for (name, v) in [
        ("multipole 5D vs direct 5D", &e),
        ("direct 5D vs direct 10.25D", &ec),
        ("multipole 5D vs direct 10.25D", &em),
    ] {
        println!(
            "{name:34} {:.2e}  {:.2e}  {:.2e}",
            pct(v, 0.5),
            pct(v, 0.9),
            pct(v, 1.0)
        );
    }
    // measured 6.5e-2 / 1.7e-1: the two cutoffs differ (per source vs per far cell), the
    // expansion itself is ~1e-3 (next test)
    assert!(pct(&e, 0.5) < 0.10, "median {}", pct(&e, 0.5));
    assert!(pct(&e, 0.9) < 0.25, "p90 {}", pct(&e, 0.9));
    // against the wider sum, the multipole at 5 D is as good as the direct sum at 5 D
    // (measured 1.34e-1 vs 1.28e-1)
    assert!(
        pct(&em, 0.5) < 1.1 * pct(&ec, 0.5),
        "{} vs {}",
        pct(&em, 0.5),
        pct(&ec, 0.5)
    );
}

/// With the cutoff beyond the system every cell counts whole, so the difference from the
/// direct sum is the truncation of the expansions alone: a polydisperse charged heap
/// (non-periodic, grounded floor), 3000 spheres.
#[test]
fn multipole_expansion_error_alone_is_within_its_bound() {
    use dem::prelude::*;
    let mut b = WorldBuilder::new(Domain {
        lo: [0.0; 3],
        hi: [4e-3, 4e-3, 4e-3],
        periodic: [false; 3],
    });
    let p = b.material(Material::new("powder", 7970.0, 193e9, 0.265).softened(193e6));
    b.default_pair(PairProps {
        restitution: 0.5,
        sliding_friction: 0.3,
        rolling_friction: 0.0,
        surface_energy: 0.0,
    });
    // jittered lattice, radii 12.5-45 um, spacing 95 um
    let mut s = 3u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    for ix in 0..15 {
        for iy in 0..15 {
            for iz in 0..14 {
                let r = 12.5e-6 + 32.5e-6 * rnd();
                let x = [
                    (ix as f64 + 0.5) * 95e-6 + 2e-6 * rnd(),
                    (iy as f64 + 0.5) * 95e-6 + 2e-6 * rnd(),
                    50e-6 + iz as f64 * 95e-6 + 2e-6 * rnd(),
                ];
                b.sphere(p, x, r);
            }
        }
    }
    b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], p));
    let mut w = b.build().unwrap();
    set_initial_charge(&mut w, 1e-5, true, 3);
    let spec = |method| FieldSpec {
        // 30 x 90 um = 2.7 mm > the heap's diagonal (2.5 mm); cells of 170 um
        cutoff_diameters: 30.0,
        cells_per_cutoff: 16.0,
        update_every: 1,
        method,
        ..FieldSpec::default()
    };
    let direct = field_forces(&w, spec(FieldMethod::Direct));
    let mp = field_forces(&w, spec(FieldMethod::Multipole));
    let e = rel_errors(&mp, &direct);
    let mut m = w.clone();
    m.enable_field(spec(FieldMethod::Multipole)).unwrap();
    m.compute_forces();
    let (near, far) = m.field.as_ref().unwrap().last_work();
    let n = w.spheres.len() as u64;
    assert!(
        far > 0 && near < n * n / 5,
        "mostly far cells: near {near} far {far}"
    );
    println!(
        "expansion error alone (3150 spheres, all cells inside the cutoff): median {:.2e} p90 {:.2e} max {:.2e}",
        pct(&e, 0.5),
        pct(&e, 0.9),
        pct(&e, 1.0)
    );
    // measured (opening ratio 0.4): median 8.0e-3, p90 2.0e-2, max 0.11
    assert!(
        pct(&e, 0.5) < 1e-2 && pct(&e, 0.9) < 3e-2,
        "{} {}",
        pct(&e, 0.5),
        pct(&e, 0.9)
    );
}

/// Cost of one field evaluation on the peer bed (multipole, 5 D_max), one thread: the best of
/// `FIELD_COST_REPEAT` (default 7) timed evaluations, with the near/far work counters.
/// `RAYON_NUM_THREADS=1 cargo test -p dem --release --test field_multipole field_evaluation_cost -- --ignored --nocapture`
#[test]
#[ignore]
fn field_evaluation_cost() {
    let mut w = peer_bed();
    set_initial_charge(&mut w, 1e-5, true, 3);
    let repeat: usize = std::env::var("FIELD_COST_REPEAT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(7);
    let mut best = f64::INFINITY;
    for _ in 0..repeat {
        // a fresh stage evaluates the field at the next force computation
        w.enable_field(FieldSpec::default()).unwrap();
        w.compute_forces();
        best = best.min(w.field.as_ref().unwrap().time_s);
    }
    let (near, far) = w.field.as_ref().unwrap().last_work();
    let n = w.spheres.len() as f64;
    println!(
        "field evaluation: {:.2} ms ({:.2} us per particle); near-field source visits {:.0} (a symmetric pair counted once) and far cells {:.0} per particle",
        best * 1e3,
        best * 1e6 / n,
        near as f64 / n,
        far as f64 / n
    );
}

/// The field forces are bit-identical on 1 and 2 threads (the symmetric near sum adds the
/// contributions to each particle in an order fixed by the grid), with every particle charged
/// and with some uncharged (targets that are not sources), with and without the floor images.
#[test]
fn field_is_bit_identical_on_one_and_two_threads() {
    let mut w = peer_bed();
    set_initial_charge(&mut w, 1e-5, true, 9);
    let mut mixed = w.clone();
    for (i, q) in mixed.spheres.charge.iter_mut().enumerate() {
        if i % 7 == 3 {
            *q = 0.0;
        }
    }
    let spec = |plane: Option<&str>| FieldSpec {
        update_every: 1,
        image_plane: plane.map(String::from),
        ..FieldSpec::default()
    };
    for (name, world) in [("all charged", &w), ("one in 7 uncharged", &mixed)] {
        for plane in [None, Some("")] {
            let run = |threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                pool.install(|| field_forces(world, spec(plane)))
            };
            let (a, b) = (run(1), run(2));
            let same = a
                .iter()
                .zip(&b)
                .all(|(x, y)| (0..3).all(|k| x[k].to_bits() == y[k].to_bits()));
            assert!(
                same,
                "{name}, image plane {plane:?}: 1 and 2 threads differ"
            );
            assert!(a.iter().any(|f| f[2] != 0.0), "{name}: no field forces");
        }
    }
}
