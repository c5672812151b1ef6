//! `piv::truth` on frames rendered from particles with a known velocity field (no simulator):
//! a dense layer of lit spheres in simple shear, u(z) = u0 + γ̇·z, moved exactly by u·Δt
//! between the frames. The reference built from the particle tables must equal the imposed
//! field, and PIV with window deformation must agree with it (gain within 3 % of 1).

use piv::correlate::{GridOrigin, PivSettings};
use piv::multipass::piv_multipass_with;
use piv::render::{render_frame, Camera, ParticleTable};
use piv::truth::{compare, reference_field, RenderedCamera};
use piv::validate::{validate, ValidationSettings};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

#[test]
fn rendered_shear_layer_reference_and_piv_agree() {
    let (s, w, h) = (5e-6, 256usize, 256usize);
    let dt = 2e-4;
    let (u0, shear) = (0.02, 40.0); // 20 mm/s at z = 0, +40 mm/s per mm of height
    let mut cam = Camera::new(s, w, h);
    cam.seed = 7;
    let mut rng = StdRng::seed_from_u64(11);
    // Particles of radius 15–35 µm over the frame plus a margin, random depth (occlusion).
    let mut a = ParticleTable::default();
    for _ in 0..1400 {
        let x = rng.random_range(-0.1e-3..1.38e-3);
        let z = rng.random_range(0.0..1.28e-3);
        a.x.push(x);
        a.z.push(z);
        a.radius.push(rng.random_range(15e-6..35e-6));
        a.depth.push(rng.random_range(0.0..1.5e-4));
        a.vx.push(u0 + shear * z);
        a.vz.push(0.0);
    }
    let mut b = a.clone();
    for i in 0..b.len() {
        b.x[i] += b.vx[i] * dt;
    }
    let (fa, fb) = (
        render_frame(&a.slice(), &cam).unwrap(),
        render_frame(&b.slice(), &Camera { seed: 8, ..cam }).unwrap(),
    );
    let base = PivSettings::new(32, 16, 32);
    let passes = [
        PivSettings {
            window: 64,
            search: 64,
            step: 32,
            origin: GridOrigin::Centred,
            ..base
        },
        base,
        base,
    ];
    let vs = ValidationSettings::default();
    let mut field = piv_multipass_with(&fa, &fb, &passes, None, &vs, true).unwrap();
    validate(&mut field, &vs);
    let rc = RenderedCamera {
        camera: cam,
        dt_s: dt,
        slab_m: None,
        blade_speed_m_s: None,
    };
    let reference = reference_field(&a, Some(&b), &rc, &field.x, &field.y, field.window).unwrap();
    // The reference is the imposed field up to the spread of heights inside a window: at the
    // window centre height z_c, u0 + γ̇ z_c within γ̇ × (window/2 · s) = 3.2 mm/s.
    for i in 0..reference.rows {
        let zc = (h as f64 - reference.y[i]) * s;
        for j in 0..reference.cols {
            let k = i * reference.cols + j;
            if reference.coverage[k] > 0.5 {
                let expect = u0 + shear * zc;
                assert!(
                    (reference.u[k] - expect).abs() < 3.2e-3 && reference.v[k].abs() < 1e-12,
                    "window ({}, {}): {} vs {expect}",
                    reference.x[j],
                    reference.y[i],
                    reference.u[k]
                );
            }
        }
    }
    let agree = compare(&field, s / dt, &reference, 0.5).unwrap();
    eprintln!("{agree:?}");
    assert!(agree.covered > 150, "{agree:?}");
    assert!((agree.gain - 1.0).abs() < 0.03, "{agree:?}");
    assert!(agree.correlation_u > 0.95, "{agree:?}");
    assert!(agree.rms_du_mm_s < 0.1 * agree.rms_u_sim_mm_s, "{agree:?}");
}
