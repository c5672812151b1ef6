//! The contact laws against their closed forms, printed as a Markdown table: restitution of
//! head-on sphere–sphere and sphere–wall impacts against the target e, the duration of an
//! undamped impact against Hertz's t_c, the force–overlap law against 4/3 E*√R* δ^{3/2}, and the
//! DMT pull-off: a sphere under a ceiling pulled at 0.95 and 1.05 × 4πγR holds and falls.
//! (The tests of `dem/tests/physics.rs` assert the same checks.) Two R = 50 µm SS304 spheres,
//! E_sim = 193 MPa, ν = 0.265; a fraction of a second in release.
//!
//! `cargo run --release -p dem --example contact_laws`

use dem::laws::hertz::HertzImpact;
use dem::material::{effective_modulus, rayleigh_time};
use dem::prelude::*;
use std::f64::consts::PI;

const RHO: f64 = 7970.0;
const E: f64 = 193e6;
const NU: f64 = 0.265;
const R: f64 = 50e-6;

fn steel() -> Material {
    Material::new("steel", RHO, 193e9, NU).softened(E)
}

fn open_box() -> Domain {
    Domain {
        lo: [-1e-3; 3],
        hi: [1e-3; 3],
        periodic: [false; 3],
    }
}

fn frictionless(e: f64) -> PairProps {
    PairProps {
        restitution: e,
        sliding_friction: 0.0,
        rolling_friction: 0.0,
        surface_energy: 0.0,
    }
}

fn model_plain() -> ContactModel {
    ContactModel {
        tangential: false,
        rolling: RollingLaw::Off,
        cohesion: false,
        ..ContactModel::default()
    }
}

fn t_rayleigh() -> f64 {
    rayleigh_time(R, RHO, E, NU)
}

/// Head-on impact of two equal spheres at relative speed 2 v0: (restitution, contact duration s).
fn pair_impact(e: f64, dt_frac: f64) -> (f64, f64) {
    let v0 = 0.05;
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(frictionless(e))
        .model(model_plain())
        .gravity([0.0; 3])
        .dt(Some(dt_frac * t_rayleigh()));
    b.sphere_with(m, [-R - 1e-7, 0.0, 0.0], [v0, 0.0, 0.0], [0.0; 3], R);
    b.sphere_with(m, [R + 1e-7, 0.0, 0.0], [-v0, 0.0, 0.0], [0.0; 3], R);
    let mut w = b.build().expect("two spheres");
    let (mut t_in, mut t_out) = (None, None);
    for _ in 0..2_000_000 {
        w.step().expect("step");
        let c = w.stats.contacts > 0;
        if c && t_in.is_none() {
            t_in = Some(w.time);
        }
        if !c && t_in.is_some() {
            t_out = Some(w.time);
            break;
        }
    }
    let vrel = w.spheres.v[1][0] - w.spheres.v[0][0];
    let tc = match (t_in, t_out) {
        (Some(a), Some(b)) => b - a,
        _ => f64::NAN,
    };
    (vrel / (2.0 * v0), tc)
}

/// A sphere dropped on a floor at v0: rebound speed / v0.
fn wall_impact(e: f64) -> f64 {
    let v0 = 0.05;
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(frictionless(e))
        .model(model_plain())
        .gravity([0.0; 3])
        .dt(Some(0.05 * t_rayleigh()));
    b.sphere_with(m, [0.0, 0.0, R + 1e-7], [0.0, 0.0, -v0], [0.0; 3], R);
    b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], m));
    let mut w = b.build().expect("sphere and floor");
    let mut touched = false;
    for _ in 0..1_000_000 {
        w.step().expect("step");
        if w.stats.wall_contacts > 0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    w.spheres.v[0][2] / v0
}

/// A sphere under a ceiling, pulled down by `factor` × the DMT pull-off 4πγR for 20,000 steps:
/// the centre's height (m; −R while it holds).
fn hanging(factor: f64, gamma: f64) -> f64 {
    let mass = RHO * 4.0 / 3.0 * PI * R.powi(3);
    let pull = 4.0 * PI * gamma * R;
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(PairProps {
        restitution: 0.3,
        sliding_friction: 0.4,
        rolling_friction: 0.0,
        surface_energy: gamma,
    })
    .model(ContactModel {
        rolling: RollingLaw::Off,
        ..ContactModel::default()
    })
    .gravity([0.0, 0.0, -factor * pull / mass])
    .dt(Some(0.2 * t_rayleigh()));
    b.sphere(m, [0.0, 0.0, -R + 1e-8], R);
    b.wall(Wall::plane("ceiling", [0.0; 3], [0.0, 0.0, -1.0], m));
    let mut w = b.build().expect("sphere and ceiling");
    for _ in 0..20_000 {
        w.step().expect("step");
    }
    w.spheres.x[0][2]
}

fn main() {
    println!("| check | measured | closed form | relative difference |");
    println!("|---|---|---|---|");
    for e in [0.25, 0.33, 0.9] {
        let (got, _) = pair_impact(e, 0.05);
        println!(
            "| restitution, sphere–sphere, target e = {e} | {got:.4} | {e} | {:+.2e} |",
            (got - e) / e
        );
    }
    for e in [0.25, 0.33, 0.9] {
        let got = wall_impact(e);
        println!(
            "| restitution, sphere–wall, target e = {e} | {got:.4} | {e} | {:+.2e} |",
            (got - e) / e
        );
    }
    let (e1, tc) = pair_impact(1.0, 0.02);
    let m = RHO * 4.0 / 3.0 * PI * R.powi(3);
    let es = effective_modulus(E, NU, E, NU);
    let hertz = HertzImpact {
        e_star: es,
        r_eff: R / 2.0,
        m_eff: m / 2.0,
        speed: 0.1,
    }
    .duration();
    println!(
        "| undamped impact at 0.1 m/s: contact duration (µs) | {:.4} | {:.4} (Hertz) | {:+.2e} |",
        tc * 1e6,
        hertz * 1e6,
        (tc - hertz) / hertz
    );
    println!(
        "| undamped impact: restitution | {e1:.5} | 1 | {:+.2e} |",
        e1 - 1.0
    );
    // the engine's contact force at a few overlaps, unequal spheres (R1 = R, R2 = 2R)
    for delta in [1e-8, 1e-7, 1e-6] {
        let mut b = WorldBuilder::new(open_box());
        let m = b.material(steel());
        b.default_pair(frictionless(0.5))
            .model(model_plain())
            .gravity([0.0; 3]);
        b.sphere(m, [-R, 0.0, 0.0], R);
        b.sphere(m, [2.0 * R - delta, 0.0, 0.0], 2.0 * R);
        let mut w = b.build().expect("two spheres");
        w.compute_forces();
        let i = if w.spheres.radius[0] == R { 0 } else { 1 };
        let f = w.spheres.force[i][0].abs();
        let r_eff = R * 2.0 * R / (3.0 * R);
        let closed = 4.0 / 3.0 * es * r_eff.sqrt() * delta.powf(1.5);
        println!(
            "| contact force at δ = {delta:e} m, R1 = 50 µm, R2 = 100 µm (N) | {f:.6e} | {closed:.6e} (4/3 E*√R* δ^1.5) | {:+.2e} |",
            (f - closed) / closed
        );
    }
    let gamma = 0.013;
    for factor in [0.95, 1.05] {
        let z = hanging(factor, gamma);
        let state = if z > -R { "holds" } else { "falls" };
        let expect = if factor < 1.0 { "holds" } else { "falls" };
        println!(
            "| DMT, pulled at {factor} × 4πγR (γ = {gamma} J/m²) | {state} (centre at {:.1} µm) | {expect} | – |",
            z * 1e6
        );
    }
}
