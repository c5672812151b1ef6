//! Liquid bridges in the engine: formation on contact, force on separation out to the rupture
//! distance, no force on approach (hysteresis), survival across neighbour-list rebuilds, the
//! contact value held whatever the (softened) overlap, and sphere–plate bridges.
//!
//! Reference values are computed here from the published closed forms, independently of the
//! engine's law module: Willett et al. (2000) F = 2π R γ cos θ/(1 + 2.1 S + 10 S²),
//! S = (s/2)√(R/V), R = 2R*; rupture (1 + θ/2)(V^(1/3) + 0.1 V^(2/3)/R); Kelvin volume
//! V = 4π R* r_K² cos²θ with r_K = λ_K/ln(1/RH).

use dem::contact::capillary::{Capillary, PairBridge};
use dem::prelude::*;
use std::f64::consts::PI;

const R: f64 = 50e-6;
const GAMMA: f64 = 0.072;
const THETA: f64 = 0.3;
const RH: f64 = 0.4;
const LAMBDA_K: f64 = 0.072 * 1.807e-5 / (8.314_462_618 * 298.15);

/// Heavy spheres (density × 1e6): the bridge barely accelerates them within a step, so the
/// imposed path holds.
fn heavy() -> Material {
    Material::new("heavy steel", 7970.0e6, 193e9, 0.265).softened(5e6)
}

fn props() -> PairProps {
    PairProps {
        restitution: 0.5,
        sliding_friction: 0.0,
        rolling_friction: 0.0,
        surface_energy: 0.0,
    }
}

fn capillary(asperity: f64) -> Capillary {
    Capillary {
        relative_humidity: RH,
        contact_angle_rad: THETA,
        asperity_m: asperity,
        ..Capillary::default()
    }
}

fn model(cap: Option<Capillary>) -> ContactModel {
    let mut m = ContactModel {
        tangential: false,
        rolling: RollingLaw::Off,
        cohesion: false,
        ..ContactModel::default()
    };
    m.extra.capillary = cap;
    m
}

/// Willett's force and rupture gap for effective radius `r_eff`, computed from the formulas.
fn willett(r_eff: f64, gap: f64) -> f64 {
    willett_at(THETA, r_eff, gap)
}

/// [`willett`] at contact angle `theta` (rad).
fn willett_at(theta: f64, r_eff: f64, gap: f64) -> f64 {
    let rk = LAMBDA_K / (1.0 / RH).ln();
    let v = 4.0 * PI * r_eff * rk * rk * theta.cos().powi(2);
    let r = 2.0 * r_eff;
    let s_rup = (1.0 + theta / 2.0) * (v.cbrt() + 0.1 * v.powf(2.0 / 3.0) / r);
    if gap > s_rup {
        return 0.0;
    }
    let s = 0.5 * gap * (r / v).sqrt();
    2.0 * PI * r * GAMMA * theta.cos() / (1.0 + 2.1 * s + 10.0 * s * s)
}

fn rupture_gap(r_eff: f64) -> f64 {
    let rk = LAMBDA_K / (1.0 / RH).ln();
    let v = 4.0 * PI * r_eff * rk * rk * THETA.cos().powi(2);
    (1.0 + THETA / 2.0) * (v.cbrt() + 0.1 * v.powf(2.0 / 3.0) / (2.0 * r_eff))
}

/// A path of surface gaps (m; negative = overlap) in steps of about `ds`.
fn path(points: &[f64], ds: f64) -> Vec<f64> {
    let mut out = vec![points[0]];
    for w in points.windows(2) {
        let n = ((w[1] - w[0]).abs() / ds).ceil() as usize;
        for k in 1..=n {
            out.push(w[0] + (w[1] - w[0]) * k as f64 / n as f64);
        }
    }
    out
}

/// Drives sphere 1 (or a sphere above a plate) along the gap path with `step()`: the position is
/// imposed and the velocity zeroed before each step. Returns (gap after the step, normal force on
/// the moving sphere along the separation direction, + = repulsive) per step, and the number of
/// neighbour-list builds.
fn drive(gaps: &[f64], asperity: f64, plate: bool, skin: f64) -> (Vec<(f64, f64)>, u64) {
    let dom = Domain {
        lo: [-1e-3; 3],
        hi: [1e-3; 3],
        periodic: [false; 3],
    };
    let mut b = WorldBuilder::new(dom);
    let m = b.material(heavy());
    b.default_pair(props())
        .model(model(Some(capillary(asperity))))
        .gravity([0.0; 3])
        .skin(Some(skin))
        // a step far below the Rayleigh time: the drift of a step, F dt²/m, is < 1e-13 m
        .dt(Some(1e-6));
    let moving = if plate {
        b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], m));
        b.sphere(m, [0.0, 0.0, R + gaps[0]], R)
    } else {
        b.sphere(m, [0.0; 3], R);
        b.sphere(m, [2.0 * R + gaps[0], 0.0, 0.0], R)
    };
    let mut w = b.build().unwrap();
    let axis = if plate { 2 } else { 0 };
    let fixed_x = [0.0; 3];
    let mut out = Vec::new();
    for &s in gaps {
        let i = w
            .spheres
            .id
            .iter()
            .position(|&id| id == moving as u64 + 1)
            .unwrap();
        let mut x = [0.0; 3];
        x[axis] = if plate { R + s } else { 2.0 * R + s };
        w.spheres.x[i] = x;
        w.spheres.v[i] = [0.0; 3];
        if !plate {
            let j = 1 - i;
            w.spheres.x[j] = fixed_x;
            w.spheres.v[j] = [0.0; 3];
        }
        w.step().unwrap();
        let i = w
            .spheres
            .id
            .iter()
            .position(|&id| id == moving as u64 + 1)
            .unwrap();
        let gap = if plate {
            w.spheres.x[i][2] - R
        } else {
            let j = 1 - i;
            w.spheres.x[i][0] - w.spheres.x[j][0] - 2.0 * R
        };
        out.push((gap, w.spheres.force[i][axis]));
    }
    (out, w.nlist.builds)
}

fn check_cycle(plate: bool, asperity: f64) {
    let r_eff = if plate { R } else { R / 2.0 };
    let s_rup = rupture_gap(r_eff);
    assert!(s_rup > 20e-9 && s_rup < 100e-9, "rupture gap {s_rup}");
    let ds = s_rup / 150.0;
    // approach from 3 s_rup into contact (overlap 20 nm), separate to 2 s_rup (rupture),
    // approach again to s_rup/3 without touching, withdraw to 2 s_rup
    let legs = [3.0 * s_rup, -20e-9, 2.0 * s_rup, s_rup / 3.0, 2.0 * s_rup];
    let gaps = path(&legs, ds);
    // a skin of 8 nm: the list is rebuilt many times during the cycle
    let (rec, builds) = drive(&gaps, asperity, plate, 8e-9);
    assert!(
        builds > 20,
        "the cycle should rebuild the neighbour list, got {builds} builds"
    );
    let first_contact = rec.iter().position(|&(g, _)| g < 0.0).unwrap();
    let last_contact = rec.iter().rposition(|&(g, _)| g < 0.0).unwrap();
    let turn = last_contact
        + rec[last_contact..]
            .windows(2)
            .position(|w| w[1].0 < w[0].0)
            .unwrap();
    // 1. approach before contact: no force at all, even inside the rupture distance
    let mut inside = 0;
    for &(g, f) in &rec[..first_contact] {
        assert!(f == 0.0, "force {f} N on approach at gap {g} m");
        if g < s_rup {
            inside += 1;
        }
    }
    assert!(inside > 100, "{inside} approach samples inside s_rup");
    // 2. separation: Willett's force at gap + asperity out to the rupture distance, then none
    let mut seen = (0, 0);
    for &(g, f) in &rec[last_contact + 1..=turn] {
        let want = willett(r_eff, g + asperity);
        if g + asperity <= s_rup * (1.0 - 1e-9) {
            assert!(want > 0.0);
            assert!(
                (-f - want).abs() <= 1e-9 * want,
                "separation at gap {g:e} m: force {f:e} N, Willett {want:e} N"
            );
            seen.0 += 1;
        } else if g + asperity > s_rup * (1.0 + 1e-9) {
            assert!(f == 0.0, "force {f} N beyond rupture at gap {g} m");
            seen.1 += 1;
        }
    }
    assert!(seen.0 > 100 && seen.1 > 50, "{seen:?}");
    // 3. re-approach after rupture, without contact: no force (not re-formed)
    for &(g, f) in &rec[turn + 1..] {
        assert!(g > 0.0);
        assert!(
            f == 0.0,
            "force {f} N at gap {g} m after rupture, before any new contact"
        );
    }
}

#[test]
fn sphere_pair_bridge_forms_on_contact_and_ruptures_at_the_rupture_distance() {
    check_cycle(false, 0.0);
}

#[test]
fn rough_sphere_pair_bridge_spans_the_asperity_gap() {
    check_cycle(false, 5e-9);
}

#[test]
fn sphere_plate_bridge_has_the_same_hysteresis() {
    check_cycle(true, 2e-9);
}

/// In contact the bridge adds its contact value F(s_a), whatever the overlap (compared at equal
/// overlap with the same pair without the bridge).
#[test]
fn in_contact_the_bridge_force_is_the_contact_value_at_any_overlap() {
    let asperity = 5e-9;
    let force_at = |overlap: f64, cap: bool| -> f64 {
        let dom = Domain {
            lo: [-1e-3; 3],
            hi: [1e-3; 3],
            periodic: [false; 3],
        };
        let mut b = WorldBuilder::new(dom);
        let m = b.material(heavy());
        b.default_pair(props())
            .model(model(if cap { Some(capillary(asperity)) } else { None }))
            .gravity([0.0; 3]);
        b.sphere(m, [0.0; 3], R);
        b.sphere(m, [2.0 * R - overlap, 0.0, 0.0], R);
        let mut w = b.build().unwrap();
        w.compute_forces();
        let i = w.spheres.id.iter().position(|&id| id == 2).unwrap();
        w.spheres.force[i][0]
    };
    let contact_value = willett(R / 2.0, asperity);
    // the smooth-sphere value is ~60x larger: a gap that shrank with the overlap would reach it
    assert!(willett(R / 2.0, 0.0) > 20.0 * contact_value);
    for overlap in [1e-9, 4e-9, 10e-9, 100e-9, 1e-6] {
        let diff = force_at(overlap, false) - force_at(overlap, true);
        assert!(
            (diff - contact_value).abs() <= 1e-6 * contact_value,
            "overlap {overlap:e} m: bridge adds {diff:e} N, contact value {contact_value:e} N"
        );
    }
}

/// A bridge stretched across a gap survives a checkpoint: the restored world pulls with the
/// same force as the original at the next step (and the force is the bridge's, not zero).
#[test]
fn a_stretched_bridge_survives_a_checkpoint() {
    let dom = Domain {
        lo: [-1e-3; 3],
        hi: [1e-3; 3],
        periodic: [false; 3],
    };
    let mut b = WorldBuilder::new(dom);
    let m = b.material(heavy());
    b.default_pair(props())
        .model(model(Some(capillary(0.0))))
        .gravity([0.0; 3])
        .dt(Some(1e-6));
    b.sphere(m, [0.0; 3], R);
    b.sphere(m, [2.0 * R + 50e-9, 0.0, 0.0], R);
    let mut w = b.build().unwrap();
    let s_rup = rupture_gap(R / 2.0);
    let place = |w: &mut World, gap: f64| {
        for i in 0..2 {
            let id = w.spheres.id[i];
            w.spheres.x[i] = if id == 1 {
                [0.0; 3]
            } else {
                [2.0 * R + gap, 0.0, 0.0]
            };
            w.spheres.v[i] = [0.0; 3];
        }
    };
    for gap in path(&[50e-9, -10e-9, 0.5 * s_rup], 0.5e-9) {
        place(&mut w, gap);
        w.step().unwrap();
    }
    let bytes = dem::checkpoint::to_bytes(&w).unwrap();
    let mut restored = dem::checkpoint::from_bytes(&bytes).unwrap();
    place(&mut w, 0.5 * s_rup);
    place(&mut restored, 0.5 * s_rup);
    w.step().unwrap();
    restored.step().unwrap();
    let f = |w: &World| {
        let i = w.spheres.id.iter().position(|&id| id == 2).unwrap();
        w.spheres.force[i][0]
    };
    assert!(f(&w) < 0.0, "no bridge force at s_rup/2: {}", f(&w));
    assert_eq!(f(&w), f(&restored));
}

/// A sphere touched to a plate of a second material and pulled to `gap`: the normal force on it
/// (+ = repulsive) with the sphere–plate pair's bridges set to `bridge`, N.
fn plate_pair_force(bridge: PairBridge, gap: f64) -> f64 {
    let dom = Domain {
        lo: [-1e-3; 3],
        hi: [1e-3; 3],
        periodic: [false; 3],
    };
    let mut b = WorldBuilder::new(dom);
    let m = b.material(heavy());
    let plate = b.material(Material::new("plate", 7970.0e6, 193e9, 0.265).softened(5e6));
    let mut cap = capillary(0.0);
    cap.set_pair(2, m, plate, bridge);
    b.default_pair(props())
        .model(model(Some(cap)))
        .gravity([0.0; 3])
        .dt(Some(1e-6));
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], plate));
    b.sphere(m, [0.0, 0.0, R - 10e-9], R);
    let mut w = b.build().unwrap();
    w.step().unwrap();
    w.spheres.x[0] = [0.0, 0.0, R + gap];
    w.spheres.v[0] = [0.0; 3];
    w.step().unwrap();
    w.spheres.force[0][2]
}

#[test]
fn a_material_pair_has_its_own_contact_angle_or_no_bridges() {
    let gap = 5e-9;
    // the pair's own angle: Willett's force at that angle, not at the term's
    let theta2 = 1.0;
    let f = plate_pair_force(PairBridge::Angle(theta2), gap);
    let want = -willett_at(theta2, R, gap);
    assert!(
        ((f - want) / want).abs() < 1e-3,
        "force {f} N against Willett at {theta2} rad {want} N"
    );
    assert!(
        ((f + willett(R, gap)) / willett(R, gap)).abs() > 0.1,
        "the pair's angle changes the force"
    );
    // the default: the term's angle
    let f0 = plate_pair_force(PairBridge::Default, gap);
    let want0 = -willett(R, gap);
    assert!(((f0 - want0) / want0).abs() < 1e-3, "{f0} against {want0}");
    // no bridges between these materials: no force after the contact at all
    assert_eq!(plate_pair_force(PairBridge::Off, gap), 0.0);
    // a bad angle is refused naming the table
    let mut bad = capillary(0.0);
    bad.set_pair(2, 0, 1, PairBridge::Angle(2.0));
    let e = bad.validate().unwrap_err();
    assert!(e.contains("pair's contact angle"), "{e}");
}
