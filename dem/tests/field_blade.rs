//! Images in a grounded blade: a charge in front of the blade's leading face feels its own
//! image (and, with the grounded floor, the double image of the corner), against closed forms.

use dem::field::{FieldMethod, FieldSpec};
use dem::laws::COULOMB_K;
use dem::prelude::*;

mod common;

const R: f64 = 40e-6;

/// One charged sphere at height h above the plate, at distance d in front of the face x = 1 mm
/// of a blade moving in +x (its face is the leading one), the blade's bottom edge below the
/// sphere (at `bottom`).
fn world(d: f64, h: f64, bottom: f64) -> World {
    let (mut b, p) = common::field_box([4e-3, 2e-3, 2e-3], 193e6);
    b.sphere(p, [1e-3 + d, 1e-3, h], R);
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], p));
    b.wall(Wall::blade(
        "blade",
        [0.5e-3, 0.0, bottom],
        [1e-3, 2e-3, 1.5e-3],
        [1e-9, 0.0, 0.0],
        p,
    ));
    let mut w = b.build().unwrap();
    w.spheres.charge[0] = 2e-14;
    w
}

fn force(mut w: World, spec: FieldSpec) -> [f64; 3] {
    w.enable_field(spec).unwrap();
    w.compute_forces();
    w.spheres.force[0]
}

#[test]
fn a_charge_in_front_of_a_grounded_blade_feels_the_corner_images() {
    let (d, h) = (150e-6, 300e-6);
    let q: f64 = 2e-14;
    let k = COULOMB_K * q * q;
    for method in [FieldMethod::Multipole, FieldMethod::Direct] {
        // blade images only
        let f = force(
            world(d, h, 0.5 * h),
            FieldSpec {
                image_plane: Some(String::new()),
                image_blade: Some("blade".into()),
                method,
                ..FieldSpec::default()
            },
        );
        let fx = -k / (4.0 * d * d);
        assert!(
            (f[0] - fx).abs() < 1e-9 * fx.abs(),
            "{method:?}: {} vs {fx}",
            f[0]
        );
        assert!(f[1].abs() < 1e-9 * fx.abs() && f[2].abs() < 1e-9 * fx.abs());
        // blade and floor: the three images of the corner
        let f = force(
            world(d, h, 0.5 * h),
            FieldSpec {
                image_blade: Some("blade".into()),
                method,
                ..FieldSpec::default()
            },
        );
        let r3 = (4.0 * d * d + 4.0 * h * h).powf(1.5);
        let fx = -k / (4.0 * d * d) + k * 2.0 * d / r3;
        let fz = -k / (4.0 * h * h) + k * 2.0 * h / r3;
        assert!(
            (f[0] - fx).abs() < 1e-9 * fx.abs(),
            "{method:?}: {} vs {fx}",
            f[0]
        );
        assert!(
            (f[2] - fz).abs() < 1e-9 * fz.abs(),
            "{method:?}: {} vs {fz}",
            f[2]
        );
    }
    // a charge below the blade's bottom edge (in the gap) has no blade image
    let f = force(
        world(d, h, 2.0 * h),
        FieldSpec {
            image_plane: Some(String::new()),
            image_blade: Some("blade".into()),
            ..FieldSpec::default()
        },
    );
    assert_eq!(f, [0.0; 3]);
}

#[test]
fn blade_images_default_to_a_grounded_blade_and_bad_names_are_refused() {
    let w = world(150e-6, 300e-6, 150e-6);
    let mut a = w.clone();
    a.enable_field(FieldSpec::default()).unwrap();
    assert!(
        a.field.as_ref().unwrap().image_blade(&a.walls).is_none(),
        "no charge stage: not grounded"
    );
    let e = w
        .clone()
        .enable_field(FieldSpec {
            image_blade: Some("nope".into()),
            ..FieldSpec::default()
        })
        .unwrap_err();
    assert!(e.contains("no wall named `nope`"), "{e}");
    let e = w
        .clone()
        .enable_field(FieldSpec {
            image_blade: Some("plate".into()),
            ..FieldSpec::default()
        })
        .unwrap_err();
    assert!(e.contains("not a blade"), "{e}");
    let mut g = w.clone();
    let mut m = dem::charge::ChargeModel::new(
        dem::laws::charge::CondenserModel {
            efficiency: 1.0,
            contact_potential_v: 0.5,
            gap_m: 300e-9,
        },
        5710.5,
    );
    m.grounded = vec!["plate".into(), "blade".into()];
    g.enable_charge(m).unwrap();
    g.enable_field(FieldSpec::default()).unwrap();
    assert!(
        g.field.as_ref().unwrap().image_blade(&g.walls).is_some(),
        "grounded blade holds images"
    );
    // a blade at rest has no leading face: none by default, refused when named
    if let dem::walls::WallShape::Blade(b) = &mut g.walls[1].shape {
        b.velocity = [0.0; 3];
    }
    g.enable_field(FieldSpec::default()).unwrap();
    assert!(g.field.as_ref().unwrap().image_blade(&g.walls).is_none());
    let e = g
        .enable_field(FieldSpec {
            image_blade: Some("blade".into()),
            ..FieldSpec::default()
        })
        .unwrap_err();
    assert!(e.contains("does not move"), "{e}");
}

/// The blade's electrical condition is a property of its wall: switching the field stage on
/// before the charge stage grounds the blade gives the same images and forces as the other
/// order (the field stage reads the wall each time it recomputes the field).
#[test]
fn field_before_charge_keeps_the_grounded_blade_images() {
    let model = || {
        let mut m = dem::charge::ChargeModel::new(
            dem::laws::charge::CondenserModel {
                efficiency: 1.0,
                contact_potential_v: 0.5,
                gap_m: 300e-9,
            },
            5710.5,
        );
        m.grounded = vec!["plate".into(), "blade".into()];
        m
    };
    let spec = FieldSpec {
        image_plane: Some(String::new()),
        ..FieldSpec::default()
    };
    let w = world(150e-6, 300e-6, 150e-6);
    let mut charge_first = w.clone();
    charge_first.enable_charge(model()).unwrap();
    charge_first.enable_field(spec.clone()).unwrap();
    charge_first.compute_forces();
    let mut field_first = w.clone();
    field_first.enable_field(spec.clone()).unwrap();
    field_first.enable_charge(model()).unwrap();
    field_first.compute_forces();
    let mut insulating = w.clone();
    insulating.enable_field(spec).unwrap();
    insulating.compute_forces();
    assert_eq!(
        field_first.walls[1].electric,
        dem::walls::Electric::Grounded
    );
    assert!(field_first
        .field
        .as_ref()
        .unwrap()
        .image_blade(&field_first.walls)
        .is_some());
    assert_eq!(field_first.spheres.force[0], charge_first.spheres.force[0]);
    // the image attracts the charge towards the blade face (−x): absent on an insulating blade
    let image_fx = field_first.spheres.force[0][0] - insulating.spheres.force[0][0];
    assert!(image_fx < 0.0, "blade image force {image_fx} N");
}
