//! Two conducting spheres against an independent oracle: Kelvin's image iteration.
//!
//! The oracle places the charge 4π ε0 R V at the centre of a sphere held at potential V and
//! then, generation by generation, images of the other sphere's newest charges (a charge q at
//! distance r from the centre of a sphere of radius R has its image −qR/r at R²/r from that
//! centre), until the newest images fall below 1e-18 of the total. The sums of the charges on
//! each sphere give the capacitance coefficients, and the Coulomb forces between the two
//! spheres' image sets give the force — no derivative of a capacitance is taken, so the force
//! is checked independently of the law's ½ Vᵀ ∂C/∂d V.

use dem::laws::conductors::{sphere_plane_attraction, sphere_plane_capacitance, SpherePair};
use dem::laws::{COULOMB_K, EPSILON_0};
use std::f64::consts::PI;

/// Image charges (position on the axis, charge) inside sphere A (centre 0, radius a) and
/// sphere B (centre d, radius b) for potentials (va, vb).
fn images(a: f64, b: f64, d: f64, va: f64, vb: f64) -> (Vec<(f64, f64)>, Vec<(f64, f64)>) {
    let k = 4.0 * PI * EPSILON_0;
    let mut in_a = vec![(0.0, k * a * va)];
    let mut in_b = vec![(d, k * b * vb)];
    let (mut new_a, mut new_b) = (in_a.clone(), in_b.clone());
    let mut total = (k * a * va).abs() + (k * b * vb).abs();
    for _ in 0..200_000 {
        // images in B of A's newest charges, and in A of B's newest charges
        let img_b: Vec<(f64, f64)> = new_a
            .iter()
            .map(|&(z, q)| {
                let r = d - z;
                (d - b * b / r, -q * b / r)
            })
            .collect();
        let img_a: Vec<(f64, f64)> = new_b
            .iter()
            .map(|&(z, q)| (a * a / z, -q * a / z))
            .collect();
        let newest: f64 = img_a.iter().chain(&img_b).map(|p| p.1.abs()).sum();
        in_a.extend_from_slice(&img_a);
        in_b.extend_from_slice(&img_b);
        total += newest;
        new_a = img_a;
        new_b = img_b;
        if newest < 1e-18 * total {
            return (in_a, in_b);
        }
    }
    panic!("image iteration did not converge");
}

/// Capacitance matrix by the image iteration, F.
fn oracle_capacitance(a: f64, b: f64, gap: f64) -> [[f64; 2]; 2] {
    let d = a + b + gap;
    let sum = |v: &[(f64, f64)]| v.iter().map(|p| p.1).sum::<f64>();
    let (a1, b1) = images(a, b, d, 1.0, 0.0);
    let (a2, b2) = images(a, b, d, 0.0, 1.0);
    [[sum(&a1), sum(&a2)], [sum(&b1), sum(&b2)]]
}

/// Force on B along +z (positive = repulsive) for charges q, N, by Coulomb sums over images.
fn oracle_force(a: f64, b: f64, gap: f64, q: [f64; 2]) -> f64 {
    let c = oracle_capacitance(a, b, gap);
    let det = c[0][0] * c[1][1] - c[0][1] * c[1][0];
    let va = (c[1][1] * q[0] - c[0][1] * q[1]) / det;
    let vb = (-c[1][0] * q[0] + c[0][0] * q[1]) / det;
    let d = a + b + gap;
    let (a1, b1) = images(a, b, d, 1.0, 0.0);
    let (a2, b2) = images(a, b, d, 0.0, 1.0);
    // superpose: the image sets of the two columns sit at the same positions only for the
    // starting charges, so keep them as separate point sets scaled by the potentials
    let set_a: Vec<(f64, f64)> = a1
        .iter()
        .map(|&(z, q)| (z, q * va))
        .chain(a2.iter().map(|&(z, q)| (z, q * vb)))
        .collect();
    let set_b: Vec<(f64, f64)> = b1
        .iter()
        .map(|&(z, q)| (z, q * va))
        .chain(b2.iter().map(|&(z, q)| (z, q * vb)))
        .collect();
    let mut f = 0.0;
    for &(zi, qi) in &set_a {
        for &(zj, qj) in &set_b {
            let r = zj - zi;
            f += COULOMB_K * qi * qj / (r * r);
        }
    }
    f
}

const RADII: [(f64, f64); 2] = [(50e-6, 50e-6), (12.5e-6, 90e-6)];
const GAPS: [f64; 4] = [1e-6, 2e-7, 5e-8, 2e-8];

#[test]
fn capacitance_matrix_matches_the_image_iteration_to_1e8() {
    for &(a, b) in &RADII {
        for &gap in &GAPS {
            let law = SpherePair {
                radius_a: a,
                radius_b: b,
                gap,
            }
            .capacitance()
            .c;
            let oracle = oracle_capacitance(a, b, gap);
            for r in 0..2 {
                for c in 0..2 {
                    let rel = (law[r][c] - oracle[r][c]) / oracle[r][c];
                    assert!(
                        rel.abs() < 1e-8,
                        "a {a:e}, b {b:e}, gap {gap:e}: C[{r}][{c}] {} vs oracle {}",
                        law[r][c],
                        oracle[r][c]
                    );
                }
            }
        }
    }
}

#[test]
fn force_matches_the_image_iteration_to_1e6() {
    let q = 1e-14;
    for &(a, b) in &RADII {
        for &gap in &GAPS {
            let pair = SpherePair {
                radius_a: a,
                radius_b: b,
                gap,
            };
            for charges in [[q, q], [q, 0.0], [q, q / 10.0], [q, -q]] {
                let law = pair.force(charges);
                let oracle = oracle_force(a, b, gap, charges);
                let rel = (law - oracle) / oracle;
                assert!(
                    rel.abs() < 1e-6,
                    "a {a:e}, b {b:e}, gap {gap:e}, q {charges:?}: {law:e} N vs oracle {oracle:e} N"
                );
            }
        }
    }
}

#[test]
fn a_charged_sphere_attracts_a_neutral_one_and_unequal_like_charges_attract_near_contact() {
    let pair = SpherePair {
        radius_a: 50e-6,
        radius_b: 50e-6,
        gap: 2e-8,
    };
    let q = 1e-14;
    assert!(pair.force([q, 0.0]) < 0.0);
    assert!(pair.force([q, q / 10.0]) < 0.0);
    // equal like charges on equal spheres repel at any gap
    assert!(pair.force([q, q]) > 0.0);
    // at film gaps the attraction of a neutral neighbour is tens of times the point-charge
    // Coulomb force of the same charges at centre distance (which is zero for q_b = 0), and far
    // larger than the point-charge force between q and q/10
    let d = pair.centre_distance();
    let point = COULOMB_K * q * (q / 10.0) / (d * d);
    assert!(pair.force([q, q / 10.0]).abs() > 10.0 * point);
}

#[test]
fn far_field_limits_are_coulomb_and_self_capacitance() {
    let (a, b) = (12.5e-6, 90e-6);
    let gap = 1e-2;
    let pair = SpherePair {
        radius_a: a,
        radius_b: b,
        gap,
    };
    let c = pair.capacitance().c;
    let k = 4.0 * PI * EPSILON_0;
    assert!((c[0][0] / (k * a) - 1.0).abs() < 1e-4);
    assert!((c[1][1] / (k * b) - 1.0).abs() < 1e-4);
    let d = pair.centre_distance();
    let q = [3e-15, -2e-15];
    let coulomb = COULOMB_K * q[0] * q[1] / (d * d);
    assert!((pair.force(q) / coulomb - 1.0).abs() < 1e-3);
}

#[test]
fn sphere_plane_matches_the_image_iteration_of_a_sphere_and_its_mirror() {
    // a sphere at potential V above a grounded plane = the sphere and its mirror at −V
    let r = 50e-6;
    for &gap in &[1e-6, 1e-7, 2e-8] {
        let c_law = sphere_plane_capacitance(r, gap);
        let c = oracle_capacitance(r, r, 2.0 * gap);
        // charge on a for potentials (1, −1)
        let c_oracle = c[0][0] - c[0][1];
        assert!(((c_law - c_oracle) / c_oracle).abs() < 5e-3, "gap {gap:e}");
        let q = 1e-14;
        let f_law = sphere_plane_attraction(q, r, gap);
        let f_oracle = -oracle_force(r, r, 2.0 * gap, [q, -q]);
        assert!(((f_law - f_oracle) / f_oracle).abs() < 1e-2, "gap {gap:e}");
    }
}
