//! Tests of the pipeline beside its stages: the order of a step's stages, the stage a
//! non-finite state is blamed on, and the zero-dt step.

use super::{Stage, STEP};
use crate::charge::ChargeModel;
use crate::field::FieldSpec;
use crate::laws::charge::CondenserModel;
use crate::prelude::*;

/// Three steel spheres in a closed box on a grounded floor (two touching), no gravity.
fn world() -> World {
    let mut b = WorldBuilder::new(Domain {
        lo: [0.0; 3],
        hi: [1e-3; 3],
        periodic: [false; 3],
    });
    let p = b.material(Material::new("steel", 7970.0, 193e9, 0.265).softened(193e6));
    b.default_pair(PairProps {
        restitution: 0.5,
        sliding_friction: 0.3,
        rolling_friction: 0.1,
        surface_energy: 0.0,
    });
    b.gravity([0.0, 0.0, -9.81]);
    let r = 40e-6;
    b.sphere(p, [3e-4, 5e-4, r - 1e-7], r);
    b.sphere(p, [3e-4 + 2.0 * r - 2e-7, 5e-4, r + 5e-7], r);
    b.sphere(p, [7e-4, 5e-4, 3e-4], r);
    b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], p));
    let mut w = b.build().unwrap();
    w.spheres.v[0] = [0.01, 0.0, -0.02];
    w
}

fn charge_model() -> ChargeModel {
    let mut m = ChargeModel::new(
        CondenserModel {
            efficiency: 1.0,
            contact_potential_v: 0.5,
            gap_m: 300e-9,
        },
        5710.5,
    );
    m.grounded = vec!["floor".into()];
    m
}

#[test]
fn a_step_runs_its_stages_in_the_documented_order() {
    let mut w = world();
    w.enable_charge(charge_model()).unwrap();
    w.enable_field(FieldSpec::default()).unwrap();
    w.set_initial_charge(1e-5, true, 3);
    w.step().unwrap(); // the first step also evaluates the initial forces
    w.scratch.trace.clear();
    w.step().unwrap();
    // no clumps in this world: their stage is skipped
    let expected: Vec<Stage> = STEP
        .iter()
        .copied()
        .filter(|&s| s != Stage::Clumps)
        .collect();
    assert_eq!(w.scratch.trace, expected);
    // without charge and field, their stages are skipped
    let mut plain = world();
    plain.step().unwrap();
    plain.scratch.trace.clear();
    plain.step().unwrap();
    assert_eq!(
        plain.scratch.trace,
        [
            Stage::Integrate,
            Stage::Neighbors,
            Stage::Pairs,
            Stage::Walls,
            Stage::Integrate
        ]
    );
}

#[test]
fn a_non_finite_force_names_the_field_stage() {
    // charges so large that the Coulomb force overflows: the field stage's force is infinite
    let mut w = world();
    w.enable_field(FieldSpec {
        image_plane: Some(String::new()),
        ..FieldSpec::default()
    })
    .unwrap();
    w.spheres.charge[1] = 1e150;
    w.spheres.charge[2] = 1e150;
    let e = w.step().unwrap_err();
    assert!(e.message.contains("from the field stage"), "{e}");
    // the same world without the field is finite
    let mut ok = world();
    ok.spheres.charge[1] = 1e150;
    ok.spheres.charge[2] = 1e150;
    ok.step().unwrap();
}

#[test]
fn a_non_finite_contact_force_names_the_pairs_stage() {
    // a non-finite contact mass of a touching sphere: its contact's dashpot force is not finite
    let mut w = world();
    w.contact_mass[1] = f64::NAN;
    assert_eq!(w.non_finite_stage(1), Stage::Pairs);
    // the same on the free sphere: no force on it is non-finite, the integration is blamed
    let mut w = world();
    w.contact_mass[2] = f64::NAN;
    assert_eq!(w.non_finite_stage(2), Stage::Integrate);
}

#[test]
fn a_zero_dt_step_moves_nothing_and_only_refreshes_the_forces() {
    let mut w = world();
    for _ in 0..2 {
        w.step().unwrap();
    }
    let (x, v, omega) = (
        w.spheres.x.clone(),
        w.spheres.v.clone(),
        w.spheres.omega.clone(),
    );
    let time = w.time;
    // the forces of this state with the springs not advanced
    let mut fresh = w.clone();
    fresh.compute_forces();
    w.dt = 0.0;
    w.step().unwrap();
    assert_eq!(w.spheres.x, x);
    assert_eq!(w.spheres.v, v);
    assert_eq!(w.spheres.omega, omega);
    assert_eq!(w.time, time);
    assert_eq!(w.spheres.force, fresh.spheres.force);
    assert_eq!(w.spheres.torque, fresh.spheres.torque);
    assert_eq!(w.nlist.hist, fresh.nlist.hist, "springs do not advance");
    assert!(
        w.stats.contacts + w.stats.wall_contacts > 0,
        "forces of touching spheres"
    );
}

/// With `[field.conductors]` the pair loop adds each near pair's conductor force in its own
/// visit of the pair (`FieldStage::prepare`): the forces equal those of the field stage's own
/// loop over the near pairs to round-off, for a touching pair and a pair 2 µm apart.
#[test]
fn the_pair_loop_adds_the_near_conductor_forces_of_the_field_stage() {
    use crate::field::NearConductors;
    let mut w = world();
    let r = 40e-6;
    let x1 = w.spheres.x[1];
    let (x3, r3) = ([x1[0] + 2.0 * r + 2e-6, x1[1], x1[2]], r);
    let mut b = WorldBuilder::new(w.domain);
    let p = b.material(Material::new("steel", 7970.0, 193e9, 0.265).softened(193e6));
    b.default_pair(PairProps {
        restitution: 0.5,
        sliding_friction: 0.3,
        rolling_friction: 0.1,
        surface_energy: 0.0,
    });
    b.gravity([0.0, 0.0, -9.81]);
    for k in 0..3 {
        b.sphere(p, w.spheres.x[k], w.spheres.radius[k]);
    }
    b.sphere(p, x3, r3);
    b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], p));
    w = b.build().unwrap();
    w.enable_charge(charge_model()).unwrap();
    w.enable_field(FieldSpec {
        update_every: 1,
        conductors: Some(NearConductors::new(18.9e-9, 12.0)),
        ..FieldSpec::default()
    })
    .unwrap();
    w.set_initial_charge(1e-5, true, 3);
    for _ in 0..3 {
        w.step().unwrap();
    }
    let (mut fused, mut apart, mut point) = (w.clone(), w.clone(), w.clone());
    fused.compute_forces();
    apart.scratch.near_in_field = true;
    apart.compute_forces();
    point.field.as_mut().unwrap().spec.conductors = None;
    point.compute_forces();
    assert_eq!(
        fused.field.as_ref().unwrap().near_pairs,
        2,
        "two near pairs"
    );
    assert_eq!(apart.field.as_ref().unwrap().near_pairs, 2);
    let mut moved = 0;
    for i in 0..w.spheres.len() {
        let (a, b, c) = (
            fused.spheres.force[i],
            apart.spheres.force[i],
            point.spheres.force[i],
        );
        let size = crate::vec3::norm(a);
        assert!(
            crate::vec3::norm(crate::vec3::sub(a, b)) <= 1e-12 * size,
            "particle {i}: pair loop {a:?} N, field loop {b:?} N"
        );
        // the conductor force, far above the round-off of the agreement (beside the contact
        // force of the touching pair it is a small part of the total)
        if crate::vec3::norm(crate::vec3::sub(a, c)) > 1e-6 * size {
            moved += 1;
        }
    }
    assert!(
        moved >= 3,
        "the conductor force acts on the near pairs ({moved} moved)"
    );
}
