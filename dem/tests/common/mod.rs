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
