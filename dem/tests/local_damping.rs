//! Local (non-viscous, Cundall) damping of the kicks against its closed forms: a sphere falling
//! freely accelerates at g(1 − d); a sphere oscillating on a plate (no contact damping) loses
//! the factor (1 − d)/(1 + d) of its kinetic energy at equilibrium every half period, for a
//! sphere and for a clump; d = 0 leaves a run bit-identical to a run that never sets it; a
//! coefficient outside [0, 1) is refused by key.

use dem::powder::clump::{ClumpTemplate, Sphere};
use dem::prelude::*;
use dem::rigid::quat::Quat;
use std::f64::consts::PI;

const RHO: f64 = 7970.0;
const R: f64 = 40e-6;

fn steel() -> Material {
    Material::new("steel", RHO, 193e9, 0.265).softened(193e6)
}

fn open_box() -> Domain {
    Domain {
        lo: [-1e-3; 3],
        hi: [1e-3; 3],
        periodic: [false; 3],
    }
}

fn elastic() -> PairProps {
    PairProps {
        restitution: 1.0,
        sliding_friction: 0.0,
        rolling_friction: 0.0,
        surface_energy: 0.0,
    }
}

fn frictionless() -> ContactModel {
    ContactModel {
        tangential: false,
        rolling: RollingLaw::Off,
        cohesion: false,
        ..ContactModel::default()
    }
}

/// A builder of steel spheres under gravity, elastic and frictionless contacts, local damping
/// `d` and time step `dt`; returns it with the steel material.
fn damped_world(d: f64, dt: f64) -> (WorldBuilder, u16) {
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(elastic())
        .model(frictionless())
        .gravity([0.0, 0.0, -9.81])
        .local_damping(d)
        .dt(Some(dt));
    (b, m)
}

#[test]
fn a_falling_sphere_accelerates_at_g_times_one_minus_d() {
    for d in [0.0, 0.02, 0.3] {
        let (mut b, m) = damped_world(d, 5e-7);
        b.sphere_with(m, [0.0, 0.0, 5e-4], [0.0; 3], [0.0; 3], R);
        let mut w = b.build().unwrap();
        for _ in 0..1000 {
            w.step().unwrap();
        }
        let expected = -9.81 * (1.0 - d) * w.time;
        let vz = w.spheres.v[0][2];
        assert!(
            (vz - expected).abs() <= 1e-12 * expected.abs(),
            "d = {d}: v_z {vz:e} m/s against −g(1 − d)t = {expected:e} m/s"
        );
    }
}

/// The peak of `energy` (kinetic energy, or a quantity proportional to it) between successive
/// reversals of the body's vertical velocity, over `passes` half periods.
fn peak_energies(mut w: World, passes: usize, energy: impl Fn(&World) -> f64) -> Vec<f64> {
    let mut peaks = Vec::new();
    let mut best = 0.0_f64;
    let mut vz_prev = -1.0;
    let vz = |w: &World| {
        if w.clumps.is_empty() {
            w.spheres.v[0][2]
        } else {
            w.clumps.state[0].velocity[2]
        }
    };
    while peaks.len() < passes && w.step < 2_000_000 {
        w.step().unwrap();
        best = best.max(energy(&w));
        let v = vz(&w);
        if (v > 0.0) != (vz_prev > 0.0) {
            // a turning point ends the half period whose peak was recorded
            if best > 0.0 {
                peaks.push(best);
            }
            best = 0.0;
        }
        vz_prev = v;
    }
    peaks
}

/// A sphere's vertical oscillation on a plate under gravity, far below lift-off: its mass, the
/// static overlap, the small-swing angular frequency and a release speed of a tenth of the
/// static overlap per radian.
struct Oscillator {
    delta: f64,
    omega: f64,
    v0: f64,
}

fn oscillator() -> Oscillator {
    let mass = RHO * 4.0 / 3.0 * PI * R.powi(3);
    let e_star = 193e6 / (2.0 * (1.0 - 0.265 * 0.265));
    let delta = (3.0 * mass * 9.81 / (4.0 * e_star * R.sqrt())).powf(2.0 / 3.0);
    let omega = (2.0 * e_star * (R * delta).sqrt() / mass).sqrt();
    Oscillator {
        delta,
        omega,
        v0: 0.1 * delta * omega,
    }
}

/// A builder with damping `d`, an elastic frictionless plate and a time step of 1/400 period.
fn on_a_plate(o: &Oscillator, d: f64) -> (WorldBuilder, u16) {
    let (mut b, m) = damped_world(d, 2.0 * PI / o.omega / 400.0);
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], m));
    (b, m)
}

/// Asserts that successive peaks (after the first) fall by (1 − d)/(1 + d) within 1 %.
fn assert_closed_form_loss(what: &str, peaks: &[f64], d: f64) {
    assert_eq!(peaks.len(), 6, "{what}: no oscillation");
    let expected = (1.0 - d) / (1.0 + d);
    for p in peaks.windows(2).skip(1) {
        let ratio = p[1] / p[0];
        assert!(
            (ratio - expected).abs() <= 0.01 * expected,
            "{what}: peak kinetic energy ratio {ratio} per half period against (1 − d)/(1 + d) = {expected}"
        );
    }
}

#[test]
fn an_oscillation_on_a_plate_loses_the_closed_form_fraction_each_half_period() {
    let o = oscillator();
    for d in [0.05, 0.2] {
        let (mut b, m) = on_a_plate(&o, d);
        b.sphere_with(m, [0.0, 0.0, R - o.delta], [0.0, 0.0, -o.v0], [0.0; 3], R);
        let peaks = peak_energies(b.build().unwrap(), 6, |w| {
            let v = w.spheres.v[0];
            v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
        });
        assert_closed_form_loss(&format!("sphere, d = {d}"), &peaks, d);
    }
}

#[test]
fn a_clump_on_a_plate_is_damped_like_a_sphere() {
    // two members side by side: the body's vertical oscillation is a sphere's with twice the mass
    // on two contacts
    let (o, d) = (oscillator(), 0.1);
    let (mut b, m) = on_a_plate(&o, d);
    let member = |x: f64| Sphere {
        centre: [x, 0.0, 0.0],
        radius: R,
    };
    let pair = ClumpTemplate::new(&[member(-R), member(R)], RHO).unwrap();
    b.clump_with(
        m,
        [0.0, 0.0, R - o.delta],
        Quat::IDENTITY,
        [0.0, 0.0, -o.v0],
        [0.0; 3],
        &pair,
    );
    let peaks = peak_energies(b.build().unwrap(), 6, |w| {
        let v = w.clumps.state[0].velocity;
        v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    });
    assert_closed_form_loss("clump", &peaks, d);
}

#[test]
fn zero_damping_is_the_undamped_run_bit_for_bit() {
    let run = |set: bool| {
        let mut b = WorldBuilder::new(open_box());
        let m = b.material(steel());
        b.default_pair(elastic())
            .model(ContactModel::default())
            .gravity([0.0, 0.0, -9.81])
            .dt(Some(2e-7));
        if set {
            b.local_damping(0.0);
        }
        b.sphere_with(
            m,
            [0.0, 0.0, 0.9 * R],
            [1e-3, 0.0, -2e-3],
            [0.0, 50.0, 0.0],
            R,
        );
        b.sphere_with(m, [1.5 * R, 0.0, 3.0 * R], [0.0; 3], [0.0; 3], R);
        b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], m));
        let mut w = b.build().unwrap();
        for _ in 0..3000 {
            w.step().unwrap();
        }
        (
            w.spheres.x.clone(),
            w.spheres.v.clone(),
            w.spheres.omega.clone(),
        )
    };
    assert_eq!(run(false), run(true));
}

#[test]
fn a_coefficient_outside_zero_to_one_is_refused_by_key() {
    for d in [-0.1, 1.0, f64::NAN] {
        let mut b = WorldBuilder::new(open_box());
        let m = b.material(steel());
        b.default_pair(elastic()).local_damping(d);
        b.sphere_with(m, [0.0, 0.0, 5e-4], [0.0; 3], [0.0; 3], R);
        let e = b.build().err().expect("refused");
        assert!(e.contains("local_damping"), "{e}");
    }
}
