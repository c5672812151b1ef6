//! The surface energy's scaling for a softened modulus (`dem::contact::dmt::CohesionScaling`):
//! the work to separate a two-sphere DMT bond, measured on the engine's own force law, at a
//! softened modulus with the scaling equals the physical modulus's; without it, it does not.
//! The same holds for the contact-potential attraction of touching cores, constant over the
//! overlap like DMT's pull-off and scaled by the same factor.

use dem::contact::dmt::CohesionScaling;
use dem::prelude::*;

const R: f64 = 25e-6;
const GAMMA: f64 = 0.013;
const E_PHYS: f64 = 193e9;

/// Two R = 25 µm SUS304 spheres (GA γ) at simulated modulus `e_sim`, no gravity, at rest.
fn pair(e_sim: f64, scaling: CohesionScaling) -> World {
    pair_with(e_sim, scaling, false)
}

/// The pair of [`pair`]; with `potential`, bonded instead by the contact-potential attraction
/// of 0.5 V across the GA film's equivalent gap (18.9 nm / 12) and no DMT.
fn pair_with(e_sim: f64, scaling: CohesionScaling, potential: bool) -> World {
    let mut extra = dem::contact::ExtraTerms::default();
    if potential {
        extra.contact_potential = Some(dem::contact::contact_potential::ContactPotential {
            u_v: 0.5,
            gap_m: 18.9e-9 / 12.0,
        });
    }
    let mut b = WorldBuilder::new(Domain {
        lo: [-1e-3; 3],
        hi: [1e-3; 3],
        periodic: [false; 3],
    });
    let m = b.material(Material::new("powder", 7970.0, E_PHYS, 0.265).softened(e_sim));
    b.default_pair(PairProps {
        restitution: 0.33,
        sliding_friction: 0.43,
        rolling_friction: 0.0,
        surface_energy: if potential { 0.0 } else { GAMMA },
    })
    .model(ContactModel {
        rolling: RollingLaw::Off,
        cohesion_scaling: scaling,
        extra,
        ..ContactModel::default()
    })
    .gravity([0.0; 3]);
    b.sphere(m, [-R, 0.0, 0.0], R);
    b.sphere(m, [R, 0.0, 0.0], R);
    b.build().expect("two spheres")
}

/// The normal force on sphere 1 along +x (repulsive positive) at overlap `delta`, N.
fn normal_force(w: &mut World, delta: f64) -> f64 {
    w.spheres.x[0] = [-R + 0.5 * delta, 0.0, 0.0];
    w.spheres.x[1] = [R - 0.5 * delta, 0.0, 0.0];
    w.compute_forces();
    w.spheres.force[1][0]
}

/// Work to separate the bond quasi-statically from its zero-load overlap (found by bisection on
/// the engine's force) to contact loss, ∫ −F dδ by the midpoint rule, J.
fn separation_work(e_sim: f64, scaling: CohesionScaling) -> f64 {
    work_of(pair(e_sim, scaling))
}

fn work_of(mut w: World) -> f64 {
    let (mut lo, mut hi) = (1e-15, 0.5 * R);
    assert!(normal_force(&mut w, lo) < 0.0 && normal_force(&mut w, hi) > 0.0);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if normal_force(&mut w, mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let d_eq = 0.5 * (lo + hi);
    let n = 4000;
    let h = d_eq / n as f64;
    (0..n)
        .map(|k| -normal_force(&mut w, (k as f64 + 0.5) * h) * h)
        .sum()
}

#[test]
fn scaled_separation_work_at_a_softened_modulus_equals_the_physical_one() {
    let physical = separation_work(E_PHYS, CohesionScaling::Washino);
    for e_sim in [5e6, 50e6] {
        let scaled = separation_work(e_sim, CohesionScaling::Washino);
        assert!(
            (scaled / physical - 1.0).abs() < 0.05,
            "E_sim = {e_sim:e} Pa: scaled work {scaled:.4e} J against physical {physical:.4e} J"
        );
        let unscaled = separation_work(e_sim, CohesionScaling::Off);
        assert!(
            (unscaled / physical - 1.0).abs() > 0.05,
            "E_sim = {e_sim:e} Pa: unscaled work {unscaled:.4e} J matches the physical one"
        );
        assert!(unscaled > 10.0 * physical, "{unscaled:e} vs {physical:e}");
    }
}

#[test]
fn the_contact_potential_attraction_keeps_its_separation_work_when_softened() {
    let work = |e, sc| work_of(pair_with(e, sc, true));
    let physical = work(E_PHYS, CohesionScaling::Washino);
    for e_sim in [5e6, 50e6] {
        let scaled = work(e_sim, CohesionScaling::Washino);
        assert!(
            (scaled / physical - 1.0).abs() < 0.05,
            "E_sim = {e_sim:e} Pa: scaled work {scaled:.4e} J against physical {physical:.4e} J"
        );
        let unscaled = work(e_sim, CohesionScaling::Off);
        assert!(unscaled > 10.0 * physical, "{unscaled:e} vs {physical:e}");
    }
}
