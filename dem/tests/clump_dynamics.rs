//! Rigid multi-sphere clumps in the contact loop: rigid-body impact against the impulse closed
//! form, no self-contact, momentum conservation in clump–clump collisions, a rod resting on a
//! flat with the engine's contact law.

use dem::powder::clump::{ClumpTemplate, Sphere};
use dem::prelude::*;
use dem::rigid::quat::Quat;
use dem::rigid::{cross, dot, norm, sub};

const RHO: f64 = 7970.0;
const R: f64 = 50e-6;

fn steel() -> Material {
    Material::new("steel", RHO, 193e9, 0.265).softened(193e6)
}

fn open_box() -> Domain {
    Domain {
        lo: [-2e-3; 3],
        hi: [2e-3; 3],
        periodic: [false; 3],
    }
}

/// A straight rod of `n` equal spheres of radius R, centres `spacing` apart.
fn rod(n: usize, spacing: f64) -> ClumpTemplate {
    let spheres: Vec<Sphere> = (0..n)
        .map(|k| Sphere {
            centre: [(k as f64 - 0.5 * (n - 1) as f64) * spacing, 0.0, 0.0],
            radius: R,
        })
        .collect();
    ClumpTemplate::new(&spheres, RHO).unwrap()
}

/// A bent, asymmetric 3-sphere clump (unequal radii).
fn bent() -> ClumpTemplate {
    ClumpTemplate::new(
        &[
            Sphere {
                centre: [0.0, 0.0, 0.0],
                radius: R,
            },
            Sphere {
                centre: [70e-6, 0.0, 0.0],
                radius: 0.7 * R,
            },
            Sphere {
                centre: [-20e-6, 60e-6, 10e-6],
                radius: 0.8 * R,
            },
        ],
        RHO,
    )
    .unwrap()
}

/// A dumbbell tilted by 30° falls frictionless onto a plane with restitution `e` and the
/// member mass law `mass`: returns the clump before and after the bounce and the lower
/// member's lever r from the centre of mass and (r × n)·I⁻¹(r × n), 1/kg.
fn tilted_dumbbell_bounce(
    e: f64,
    mass: dem::rigid::contact_mass::ClumpMass,
) -> (
    ClumpTemplate,
    dem::rigid::body::BodyState,
    dem::rigid::body::BodyState,
    [f64; 3],
    f64,
) {
    let t = rod(2, 1.2 * R);
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(PairProps {
        restitution: e,
        sliding_friction: 0.0,
        rolling_friction: 0.0,
        surface_energy: 0.0,
    });
    b.model(ContactModel {
        tangential: false,
        rolling: RollingLaw::Off,
        cohesion: false,
        clump_mass: mass,
        ..ContactModel::default()
    });
    b.gravity([0.0; 3]);
    // long axis (body x) tilted 30° about world y; lowest member 1 µm above the plane z = 0
    let q = Quat::from_axis_angle([0.0, 1.0, 0.0], 30f64.to_radians());
    let lowest = t
        .world_spheres([0.0; 3], q)
        .map(|s| s.centre[2] - s.radius)
        .fold(f64::MAX, f64::min);
    let v0 = [0.0, 0.0, -0.2];
    let c = b.clump_with(m, [0.0, 0.0, -lowest + 1e-6], q, v0, [0.0; 3], &t);
    b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], m));
    let mut w = b.build().unwrap();
    let body0 = w.clumps.state[c];
    // the contact at the lower member (lever to the contact point: the member centre's offset,
    // its vertical part does not change r × n)
    let lower = t
        .spheres
        .iter()
        .map(|s| s.centre)
        .min_by(|a, b| {
            body0.member_position(*a)[2]
                .partial_cmp(&body0.member_position(*b)[2])
                .unwrap()
        })
        .unwrap();
    let r = body0.orientation.rotate(lower);
    let rxn = cross(r, [0.0, 0.0, 1.0]);
    // I⁻¹ in the world frame applied to rxn
    let rb = body0.orientation.rotate_inverse(rxn);
    let inv_i_rxn = body0.orientation.rotate([
        rb[0] / t.inertia[0],
        rb[1] / t.inertia[1],
        rb[2] / t.inertia[2],
    ]);
    let mut touched = false;
    for _ in 0..200_000 {
        w.step().unwrap();
        if w.stats.wall_contacts > 0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    assert!(touched);
    (t, body0, w.clumps.state[c], r, dot(rxn, inv_i_rxn))
}

/// Elastic (e = 1): the lower member takes a vertical impulse J at lever r from the centre of
/// mass; the impulse solution of the rigid body (Hertz contact time ≪ rotation time) is
/// J = −2 v_c / (1/M + (r×n)·I⁻¹(r×n)), V' = V + J n/M, L' = L + r × J n.
#[test]
fn tilted_dumbbell_bounce_matches_the_rigid_body_impulse_solution() {
    use dem::rigid::contact_mass::ClumpMass;
    let (t, body0, b1, r, rot) = tilted_dumbbell_bounce(1.0, ClumpMass::Exact);
    let vc = body0.velocity[2];
    let jn = -2.0 * vc / (1.0 / t.mass + rot);
    let vz_expected = vc + jn / t.mass;
    let l_expected = cross(r, [0.0, 0.0, jn]);
    let scale_v = vc.abs();
    assert!(
        (b1.velocity[2] - vz_expected).abs() < 0.01 * scale_v,
        "V'z = {:e}, expected {vz_expected:e}",
        b1.velocity[2]
    );
    assert!(b1.velocity[0].abs() < 1e-12 && b1.velocity[1].abs() < 1e-12);
    assert!(
        norm(sub(b1.angular_momentum, l_expected)) < 0.01 * norm(l_expected),
        "L' = {:?}, expected {l_expected:?}",
        b1.angular_momentum
    );
    // elastic: energy conserved through the bounce
    let e0 = body0.kinetic_energy();
    let e1 = b1.kinetic_energy();
    assert!((e1 - e0).abs() < 1e-3 * e0, "energy {e0:e} -> {e1:e}");
}

/// With restitution e = 0.5 the contact point's normal velocity reverses to −e times its
/// approach, J = −(1 + e) v_c / (1/M + (r×n)·I⁻¹(r×n)), when the damping sees the contact
/// point's exact effective mass (`clump_mass = "exact"`, the default); with the clump's mass
/// (`"body"`, LIGGGHTS' convention) the eccentric contact is over-damped and rebounds slower.
#[test]
fn an_eccentric_impact_meets_the_restitution_with_the_exact_member_mass() {
    use dem::rigid::contact_mass::ClumpMass;
    let e = 0.5;
    let bounce = |mass| {
        let (t, body0, b1, _, rot) = tilted_dumbbell_bounce(e, mass);
        let vc = body0.velocity[2];
        let jn = -(1.0 + e) * vc / (1.0 / t.mass + rot);
        (b1.velocity[2], vc + jn / t.mass, vc)
    };
    let (vz, want, vc) = bounce(ClumpMass::Exact);
    assert!(
        (vz - want).abs() < 0.02 * vc.abs(),
        "exact: V'z = {vz:e}, expected {want:e}"
    );
    let (vz_body, want_body, _) = bounce(ClumpMass::Body);
    assert_eq!(want, want_body);
    assert!(
        vz_body < want - 0.03 * vc.abs(),
        "body mass: V'z = {vz_body:e} should fall short of {want:e}"
    );
}

/// Overlapping members of one clump never see each other: the neighbour list holds no pair,
/// no force acts, the clump stays exactly at rest.
#[test]
fn members_of_one_clump_exert_no_force_on_each_other() {
    let t = rod(4, 0.8 * R); // heavily overlapping members
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(PairProps {
        restitution: 0.3,
        sliding_friction: 0.5,
        rolling_friction: 0.1,
        surface_energy: 0.013,
    });
    b.gravity([0.0; 3]);
    b.clump(
        m,
        [1e-4, 0.0, 0.0],
        Quat::from_axis_angle([1.0, 1.0, 0.0], 0.3),
        &t,
    );
    b.clump(m, [-3e-4, 1e-4, 0.0], Quat::IDENTITY, &bent());
    let mut w = b.build().unwrap();
    assert_eq!(w.nlist.len(), 0, "intra-clump pairs must not be listed");
    let x0 = w.spheres.x.clone();
    for _ in 0..2000 {
        w.step().unwrap();
    }
    assert_eq!(w.stats.contacts, 0);
    for (f, t) in w.spheres.force.iter().zip(w.spheres.torque.iter()) {
        assert_eq!(*f, [0.0; 3]);
        assert_eq!(*t, [0.0; 3]);
    }
    assert_eq!(w.spheres.x, x0);
    for c in &w.clumps.state {
        assert_eq!(c.velocity, [0.0; 3]);
        assert_eq!(c.angular_momentum, [0.0; 3]);
    }
}

/// Two asymmetric clumps and a sphere collide obliquely with friction, rolling resistance and
/// cohesion, without walls or gravity: total linear momentum Σ M V is conserved to round-off,
/// total angular momentum Σ (X × M V + L) to 1e-9 of its scale.
#[test]
fn clump_clump_collision_conserves_momentum() {
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(PairProps {
        restitution: 0.4,
        sliding_friction: 0.5,
        rolling_friction: 0.1,
        surface_energy: 0.013,
    });
    b.model(ContactModel {
        twisting: true,
        ..ContactModel::default()
    });
    b.gravity([0.0; 3]);
    let a = b.clump_with(
        m,
        [-1.2e-4, 0.0, 0.0],
        Quat::from_axis_angle([0.3, 1.0, 0.2], 0.7),
        [0.3, 0.02, 0.0],
        [0.0, 0.0, 200.0],
        &bent(),
    );
    let c = b.clump_with(
        m,
        [1.2e-4, 30e-6, 10e-6],
        Quat::from_axis_angle([1.0, 0.0, 0.5], 1.1),
        [-0.3, 0.0, 0.01],
        [100.0, 0.0, 0.0],
        &rod(3, 1.1 * R),
    );
    b.sphere_with(m, [0.0, 2.0e-4, 0.0], [0.0, -0.3, 0.0], [0.0; 3], 0.8 * R);
    let mut w = b.build().unwrap();
    let total_l = |w: &World| {
        let mut l = [0.0; 3];
        for s in &w.clumps.state {
            let p = [
                s.mass * s.velocity[0],
                s.mass * s.velocity[1],
                s.mass * s.velocity[2],
            ];
            let own = cross(s.position, p);
            for k in 0..3 {
                l[k] += own[k] + s.angular_momentum[k];
            }
        }
        let sp = &w.spheres;
        for i in 0..sp.len() {
            if dem::rigid::clumps::clump_of(sp.body[i]).is_none() {
                let p = [
                    sp.mass[i] * sp.v[i][0],
                    sp.mass[i] * sp.v[i][1],
                    sp.mass[i] * sp.v[i][2],
                ];
                let own = cross(sp.x[i], p);
                for k in 0..3 {
                    l[k] += own[k] + sp.inertia[i] * sp.omega[i][k];
                }
            }
        }
        l
    };
    let p0 = w.momentum();
    let l0 = total_l(&w);
    let pscale = w.clumps.state[a].mass * 0.3;
    let lscale = pscale * 1e-4 + norm(w.clumps.state[c].angular_momentum);
    let mut contacts = 0u64;
    for _ in 0..60_000 {
        w.step().unwrap();
        contacts = contacts.max(w.stats.contacts);
    }
    assert!(contacts >= 1, "the bodies must collide");
    let p1 = w.momentum();
    let l1 = total_l(&w);
    assert!(norm(sub(p1, p0)) < 1e-12 * pscale, "{p0:?} -> {p1:?}");
    assert!(
        norm(sub(l1, l0)) < 1e-9 * lscale,
        "{l0:?} -> {l1:?} (scale {lscale:e})"
    );
}

/// A three-sphere rod laid on a flat, with Hertz–Mindlin, friction, rolling resistance and DMT
/// cohesion, settles and then stays at rest: over the last 20 000 steps its centre moves less
/// than 1e-4 R sideways and it turns less than 1e-5 rad.
#[test]
fn rod_on_a_flat_stays_at_rest() {
    let t = rod(3, 1.2 * R);
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(PairProps {
        restitution: 0.3,
        sliding_friction: 0.4,
        rolling_friction: 0.1,
        surface_energy: 0.013,
    });
    b.model(ContactModel {
        twisting: true,
        ..ContactModel::default()
    });
    let c = b.clump(m, [0.0, 0.0, R + 0.2e-6], Quat::IDENTITY, &t);
    b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], m));
    let mut w = b.build().unwrap();
    for _ in 0..20_000 {
        w.step().unwrap();
    }
    let s0 = w.clumps.state[c];
    for _ in 0..20_000 {
        w.step().unwrap();
    }
    let s1 = w.clumps.state[c];
    let dx = ((s1.position[0] - s0.position[0]).powi(2)
        + (s1.position[1] - s0.position[1]).powi(2))
    .sqrt();
    assert!(dx < 1e-4 * R, "sideways drift {dx:e} m");
    let dq = s1.orientation.mul(s0.orientation.conj());
    let angle = 2.0 * (dq.x * dq.x + dq.y * dq.y + dq.z * dq.z).sqrt().asin();
    assert!(angle < 1e-5, "turned by {angle:e} rad");
    assert!(norm(s1.velocity) < 1e-6, "{:?}", s1.velocity);
    assert_eq!(w.stats.wall_contacts, 3, "all three members on the flat");
}

/// Coordination per body against per member sphere: two parallel 3-sphere rods touching
/// member by member (3 contacts, one body pair) and a sphere touching one end of the first rod
/// (1 contact): per sphere 2·4/7, per body 2·2/3.
#[test]
fn coordination_per_body_counts_each_touching_body_pair_once() {
    let t = rod(3, 1.5 * R);
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(PairProps {
        restitution: 0.3,
        sliding_friction: 0.5,
        rolling_friction: 0.0,
        surface_energy: 0.0,
    });
    b.model(ContactModel {
        cohesion: false,
        ..ContactModel::default()
    });
    b.gravity([0.0; 3]);
    let gap = 2.0 * R - 1e-8; // centre distance: a 10 nm overlap
    b.clump(m, [0.0, 0.0, 0.0], Quat::IDENTITY, &t);
    b.clump(m, [0.0, gap, 0.0], Quat::IDENTITY, &t);
    b.sphere(m, [1.5 * R, -gap, 0.0], R);
    let mut w = b.build().unwrap();
    w.compute_forces();
    assert_eq!(w.stats.contacts, 4);
    assert_eq!(w.body_count(), 3);
    assert!(
        (w.coordination() - 8.0 / 7.0).abs() < 1e-12,
        "{}",
        w.coordination()
    );
    assert!(
        (w.body_coordination() - 4.0 / 3.0).abs() < 1e-12,
        "{}",
        w.body_coordination()
    );
}

/// The overlap guard is per member sphere: a small satellite of a heavy clump driven into a
/// plane trips it with its own radius, and the error names the clump.
#[test]
fn overlap_guard_is_per_member_sphere_and_names_the_clump() {
    let rs = 0.2 * R;
    let t = ClumpTemplate::new(
        &[
            Sphere {
                centre: [0.0, 0.0, 0.0],
                radius: R,
            },
            Sphere {
                centre: [0.0, 0.0, -R],
                radius: rs,
            },
        ],
        RHO,
    )
    .unwrap();
    let world = |q: Quat, floor: Option<f64>| {
        let mut b = WorldBuilder::new(open_box());
        let m = b.material(steel());
        b.default_pair(PairProps {
            restitution: 0.9,
            sliding_friction: 0.0,
            rolling_friction: 0.0,
            surface_energy: 0.0,
        });
        b.model(ContactModel {
            cohesion: false,
            ..ContactModel::default()
        });
        b.gravity([0.0; 3]);
        let c = b.clump_with(m, [0.0; 3], q, [0.0, 0.0, -5.0], [0.0; 3], &t);
        if let Some(z) = floor {
            b.wall(Wall::plane("floor", [0.0, 0.0, z], [0.0, 0.0, 1.0], m));
        }
        (b.build().unwrap(), c)
    };
    let bottom = |w: &World| {
        (0..w.spheres.len())
            .map(|i| (w.spheres.x[i][2] - w.spheres.radius[i], w.spheres.radius[i]))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap()
    };
    // the satellite lies on the body's principal axis 1: turn that axis to point down
    let q = [1.0, -1.0]
        .into_iter()
        .map(|s| Quat::from_axis_angle([0.0, s, 0.0], std::f64::consts::FRAC_PI_2))
        .find(|&q| (bottom(&world(q, None).0).1 - rs).abs() < 1e-12)
        .expect("one of the quarter turns points the satellite down");
    let low = bottom(&world(q, None).0).0;
    let (mut w, c) = world(q, Some(low - 1e-6));
    let id = w.clumps.id[c];
    let err = (0..200_000)
        .find_map(|_| w.step().err())
        .expect("a 5 m/s impact of a heavy clump on its satellite must trip the guard");
    assert!(
        err.message
            .contains(&format!("member sphere of clump {id}")),
        "{}",
        err.message
    );
    assert!(
        err.message.contains(&format!("radius {rs:.3e} m")),
        "{}",
        err.message
    );
}
