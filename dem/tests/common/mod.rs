//! Set-up shared by the dem tests: a closed box without gravity and one steel powder material,
//! so that only the electrostatic forces act; the path of a file of `../shared/`.
#![allow(dead_code)]

use dem::prelude::*;
use std::path::PathBuf;

/// A file or folder of `../shared/` (the brief's data beside the repository) that must exist:
/// panics naming the path when it does not, so a test that needs the data fails instead of
/// passing without them.
pub fn shared_or_panic(path: &str) -> PathBuf {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/")).join(path);
    assert!(
        p.exists(),
        "{} is missing: the tests read the brief's data beside the repository (../shared/{path})",
        p.display()
    );
    p
}

/// The 10,000-sphere peer bed of `bench/dem/peer_10k.toml` (it reads
/// `../shared/bench/dem-peer/settled_bed_10k.data`; panics naming that file when it is missing).
pub fn peer_scenario() -> dem::scenario::Scenario {
    shared_or_panic("bench/dem-peer/settled_bed_10k.data");
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../bench/dem/peer_10k.toml");
    dem::scenario::load(std::path::Path::new(p)).expect("peer scenario bench/dem/peer_10k.toml")
}

/// A builder for the box [0, hi] (no periodic axis, no gravity) with one stainless powder
/// material (physical 193 GPa, contacts softened to `e_sim` Pa) as the default pair; returns
/// the builder and the material index.
pub fn field_box(hi: [f64; 3], e_sim: f64) -> (WorldBuilder, u16) {
    let mut b = WorldBuilder::new(Domain {
        lo: [0.0; 3],
        hi,
        periodic: [false; 3],
    });
    let p = b.material(Material::new("powder", 7970.0, 193e9, 0.265).softened(e_sim));
    b.default_pair(PairProps {
        restitution: 0.5,
        sliding_friction: 0.3,
        rolling_friction: 0.0,
        surface_energy: 0.0,
    });
    b.gravity([0.0; 3]);
    (b, p)
}

/// The world `build` makes, run `steps` steps on a pool of `threads` threads.
pub fn run_on_threads(threads: usize, steps: u64, build: impl Fn() -> World + Sync) -> World {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut w = build();
        for _ in 0..steps {
            w.step().unwrap();
        }
        w
    })
}

/// Asserts that two worlds hold the same spheres bit for bit: ids, bodies, positions,
/// velocities and spins (bit equality: `==` on f64 would pass −0.0 against 0.0).
pub fn assert_same_spheres(a: &World, b: &World) {
    assert_eq!(a.spheres.len(), b.spheres.len());
    for i in 0..a.spheres.len() {
        assert_eq!(a.spheres.id[i], b.spheres.id[i]);
        assert_eq!(a.spheres.body[i], b.spheres.body[i]);
        for (name, x, y) in [
            ("x", &a.spheres.x[i], &b.spheres.x[i]),
            ("v", &a.spheres.v[i], &b.spheres.v[i]),
            ("omega", &a.spheres.omega[i], &b.spheres.omega[i]),
        ] {
            for k in 0..3 {
                assert_eq!(x[k].to_bits(), y[k].to_bits(), "{name} of particle {i}");
            }
        }
    }
}
