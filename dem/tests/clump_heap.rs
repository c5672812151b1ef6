//! Shape raises the angle of repose: the GA shape mix (rigid multi-sphere clumps, data/powders/
//! ga.toml) heaps steeper than spheres of the same size distribution and the same friction.
//!
//! The heap itself (`tests/heap/mod.rs`: a quasi-2-D sandpile on a finite table, six seeds of
//! 800 bodies, several minutes in release) is a bench: `bash bench/dem_heap.sh` prints its table
//! and draws docs/img/heap_profiles.svg. Here: the heap's angle estimators against closed forms,
//! and the mechanism on its own.
//!
//! **Proxy** (`a_rod_along_an_incline_stays_where_a_sphere_rolls`): on a slope with
//! μ_r < tan θ < μ_s a sphere rolls away, a two-sphere rod lying along the slope cannot roll and
//! stays — the mechanism by which elongated particles raise the angle of repose.

use dem::powder::clump::{ClumpTemplate, Sphere};
use dem::prelude::*;
use dem::rigid::quat::Quat;

mod heap;
use heap::{pair, powder_material, profile_angles, RHO};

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
