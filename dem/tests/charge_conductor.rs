//! The conductor model of contact charging in running worlds: metal cores under oxide films
//! that relax to ΔV = V_c across each contact, keep the charge C_eff V_c when they separate,
//! sit at a biased wall's potential plus V_c, share charge with a floating wall; charge
//! conservation in a closed box; Holm's load-dependent conductance; thread independence and
//! bit-identical resume.

use dem::charge::{
    pair_mutual_capacitance, wall_capacitance, ChargeModel, ConductanceLaw, ConductorContacts,
};
use dem::laws::charge::{self_capacitance, CondenserModel};
use dem::laws::conductors::{sphere_plane_capacitance, SpherePair};
use dem::material::effective_modulus;
use dem::prelude::*;
use dem::walls::Electric;
use std::f64::consts::PI;

const RHO: f64 = 7970.0;
const E: f64 = 193e9;
const NU: f64 = 0.265;
const FILM: ConductorContacts = ConductorContacts {
    thickness_m: 18.9e-9,
    permittivity: 12.0,
};

fn builder(hi: [f64; 3], periodic: bool, gamma: f64) -> (WorldBuilder, u16, u16, u16) {
    let mut b = WorldBuilder::new(Domain {
        lo: [0.0; 3],
        hi,
        periodic: [periodic; 3],
    });
    let a = b.material(Material::new("powder-a", RHO, E, NU).softened(193e6));
    let c = b.material(Material::new("powder-b", RHO, E, NU).softened(193e6));
    let steel = b.material(Material::new("steel", 8060.0, 203e9, 0.275).softened(193e6));
    b.default_pair(PairProps {
        restitution: 0.5,
        sliding_friction: 0.3,
        rolling_friction: 0.0,
        surface_energy: gamma,
    });
    b.gravity([0.0; 3]);
    (b, a, c, steel)
}

/// The conductor model with contact conductance g per unit R* (S/m), particle–particle V_c
/// between the two powders and particle–wall V_c, no breakdown cap (the tests check the
/// relaxation's equilibrium, far below any cap here).
fn conductor(g: f64, vc_pp: f64, vc_wall: f64, grounded: &[&str]) -> ChargeModel {
    let mut m = ChargeModel::new(
        CondenserModel {
            efficiency: 1.0,
            contact_potential_v: vc_wall,
            gap_m: 300e-9,
        },
        1.0,
    );
    m.conductance_per_reff_s_per_m = g;
    m.particle_contact_potential_v = vc_pp;
    m.grounded = grounded.iter().map(|s| s.to_string()).collect();
    m.conductor = Some(FILM);
    m.tolerance = 1e-12;
    m.breakdown = false;
    m
}

/// The exact differential capacitance of two touching cores across the films.
fn exact_c_eff(ra: f64, rb: f64) -> f64 {
    let p = SpherePair::with_films(ra, rb, 0.0, FILM.film())
        .capacitance()
        .elastance();
    1.0 / (p[0][0] + p[1][1] - 2.0 * p[0][1])
}

/// Two unlike particles held in contact by DMT cohesion separate C_eff V_c (C_eff the exact
/// two-conductor value across the films, several times the series self-capacitance) and keep
/// it when pulled apart; the total stays zero to round-off.
#[test]
fn a_touching_pair_separates_c_eff_v_c_and_keeps_it_apart() {
    let (ra, rb) = (30e-6, 20e-6);
    let (mut b, pa, pb, _) = builder([1e-3; 3], false, 0.013);
    b.sphere(pa, [5e-4, 5e-4, 5e-4], ra);
    b.sphere(pb, [5e-4 + ra + rb - 10e-9, 5e-4, 5e-4], rb);
    let mut w = b.build().unwrap();
    let vc = 0.5;
    w.enable_charge(conductor(4.0 / 5710.5, vc, 0.0, &[]))
        .unwrap();
    for _ in 0..400 {
        w.step().unwrap();
    }
    let ia = (0..2).find(|&i| w.spheres.material[i] == pa).unwrap();
    let (qa, qb) = (w.spheres.charge[ia], w.spheres.charge[1 - ia]);
    let c_eff = exact_c_eff(ra, rb);
    let (ca, cb) = (self_capacitance(ra), self_capacitance(rb));
    assert!(
        c_eff > 3.0 * ca * cb / (ca + cb),
        "the films' mutual capacitance dominates: C_eff {c_eff} F"
    );
    assert!(
        (qa - c_eff * vc).abs() < 1e-6 * c_eff * vc,
        "q_a {qa} C, C_eff V_c {} C",
        c_eff * vc
    );
    assert!((qa + qb).abs() < 1e-12 * qa.abs(), "total {} C", qa + qb);
    assert!(
        (pair_mutual_capacitance(ra, rb, FILM) + ca * cb / (ca + cb) - c_eff).abs() < 1e-9 * c_eff
    );
    // pull the pair apart: no contact, no conduction, the charge stays
    for i in 0..2 {
        let s = if i == ia { -1.0 } else { 1.0 };
        w.spheres.x[i][0] += s * 50e-6;
        w.spheres.v[i] = [0.0; 3];
    }
    for _ in 0..50 {
        w.step().unwrap();
    }
    assert_eq!(
        w.spheres.charge[ia], qa,
        "the separated charge stays on the core"
    );
}

/// A particle resting on a grounded plate with a particle–plate contact potential ends at
/// V = V_c: its charge is the sphere–plane capacitance across its film times V_c.
#[test]
fn a_particle_on_a_grounded_plate_charges_to_its_sphere_plane_capacitance_times_v_c() {
    let r: f64 = 25e-6;
    let (mut b, pa, _, steel) = builder([1e-3; 3], false, 0.0);
    b.gravity([0.0, 0.0, -9.81]);
    let e_star = effective_modulus(193e6, NU, 193e6, 0.275);
    let m = 4.0 / 3.0 * PI * r.powi(3) * RHO;
    let delta = (m * 9.81 / (4.0 / 3.0 * e_star * r.sqrt())).powf(2.0 / 3.0);
    b.sphere(pa, [5e-4, 5e-4, r - delta], r);
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], steel));
    let mut w = b.build().unwrap();
    let vc = 0.3;
    w.enable_charge(conductor(4.0 / 5710.5, 0.0, vc, &["plate"]))
        .unwrap();
    for _ in 0..3000 {
        w.step().unwrap();
    }
    let c_sp = sphere_plane_capacitance(r - FILM.thickness_m, FILM.thickness_m / FILM.permittivity);
    let q = w.spheres.charge[0];
    assert!(
        (q - c_sp * vc).abs() < 1e-6 * c_sp * vc,
        "{q} C vs {} C",
        c_sp * vc
    );
    assert!((wall_capacitance(r, FILM) + self_capacitance(r) - c_sp).abs() < 1e-12 * c_sp);
    let st = w.charge.as_ref().unwrap();
    assert!(
        (st.to_ground_c + q).abs() < 1e-12 * q,
        "the plate supplied the charge"
    );
}

/// A plate held at 2 V with no contact potential brings a resting particle to 2 V: its charge
/// is its self-capacitance times 2 V (the film's capacitance to the plate holds no charge at
/// zero potential difference).
#[test]
fn a_plate_at_a_potential_brings_a_resting_particle_to_it() {
    let r: f64 = 25e-6;
    let (mut b, pa, _, steel) = builder([1e-3; 3], false, 0.0);
    b.gravity([0.0, 0.0, -9.81]);
    b.sphere(pa, [5e-4, 5e-4, r - 2e-9], r);
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], steel));
    let mut w = b.build().unwrap();
    let mut m = conductor(4.0 / 5710.5, 0.0, 0.0, &[]);
    m.wall_conditions = vec![("plate".into(), Electric::Potential(2.0))];
    w.enable_charge(m).unwrap();
    assert_eq!(w.walls[0].electric, Electric::Potential(2.0));
    for _ in 0..3000 {
        w.step().unwrap();
    }
    let want = self_capacitance(r) * 2.0;
    let q = w.spheres.charge[0];
    assert!((q - want).abs() < 1e-6 * want, "{q} C vs {want} C");
}

/// A charged particle on a floating plate of capacitance C_w shares its charge until both are
/// at one potential: q = C q0/(C + C_w); the plate holds the rest, and the sum is q0.
#[test]
fn a_floating_plate_shares_the_charge_of_a_particle_resting_on_it() {
    let r: f64 = 25e-6;
    let (mut b, pa, _, steel) = builder([1e-3; 3], false, 0.0);
    b.gravity([0.0, 0.0, -9.81]);
    b.sphere(pa, [5e-4, 5e-4, r - 2e-9], r);
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], steel));
    let mut w = b.build().unwrap();
    let q0 = 1e-14;
    w.spheres.charge[0] = q0;
    let c = self_capacitance(r);
    let cw = 4.0 * c;
    let mut m = conductor(4.0 / 5710.5, 0.0, 0.0, &[]);
    m.wall_conditions = vec![("plate".into(), Electric::Floating { capacitance_f: cw })];
    w.enable_charge(m).unwrap();
    for _ in 0..3000 {
        w.step().unwrap();
    }
    let q = w.spheres.charge[0];
    let qw = w.charge.as_ref().unwrap().wall_charge_c[0];
    let want = c * q0 / (c + cw);
    assert!((q - want).abs() < 1e-6 * q0, "{q} C vs {want} C");
    assert!((q + qw - q0).abs() < 1e-12 * q0, "{q} + {qw} vs {q0}");
}

/// Holm's constriction conductance: a pair resting under a light load conducts (a/a_cell)
/// times the chain law's G = g R*, so its charge relaxes that much slower. Measured by the
/// relaxation of a charged, like-material pair (V_c = 0) over the same steps.
#[test]
fn holm_conductance_scales_the_relaxation_rate_with_the_contact_radius() {
    let (ra, rb) = (30e-6, 30e-6);
    let run = |law: ConductanceLaw| {
        let (mut b, pa, _, _) = builder([1e-3; 3], false, 0.013);
        b.sphere(pa, [5e-4, 5e-4, 5e-4], ra);
        b.sphere(pa, [5e-4 + ra + rb - 10e-9, 5e-4, 5e-4], rb);
        let mut w = b.build().unwrap();
        w.spheres.charge[0] = 1e-14;
        let mut m = conductor(4.0 / 5710.5 * 1e-4, 0.0, 0.0, &[]);
        m.conductance_law = law;
        m.charging = false;
        w.enable_charge(m).unwrap();
        for _ in 0..200 {
            w.step().unwrap();
        }
        let dq = w.spheres.charge[0] - w.spheres.charge[1];
        (dq, w)
    };
    let (chain, _) = run(ConductanceLaw::Chain);
    let p_cell = 1.27e5;
    let (holm, w) = run(ConductanceLaw::Holm {
        cell_pressure_pa: p_cell,
    });
    // both decay from 1e-14 C; the Holm pair, at a contact radius below the cell's, keeps more
    assert!(chain < 1e-14 && holm < 1e-14, "{chain} {holm}");
    assert!(holm > chain, "holm {holm} C vs chain {chain} C");
    // the ratio of the decay rates is the ratio of the conductances, a/a_cell, at the contact's
    // radius (the load area of the resting pair, physical modulus)
    let e_phys = effective_modulus(E, NU, E, NU);
    let r_eff = ra * rb / (ra + rb);
    let a_cell = r_eff * (12.0 * p_cell / e_phys).cbrt();
    let e_sim = effective_modulus(193e6, NU, 193e6, NU);
    let delta = (ra + rb) - (w.spheres.x[1][0] - w.spheres.x[0][0]).abs();
    let a = (std::f64::consts::PI * (e_sim / e_phys).powf(2.0 / 3.0) * r_eff * delta / PI).sqrt();
    let rate = |dq: f64| -(dq / 1e-14).ln();
    let ratio = rate(holm) / rate(chain);
    assert!(
        (ratio - a / a_cell).abs() < 0.05 * a / a_cell,
        "rate ratio {ratio} vs a/a_cell {}",
        a / a_cell
    );
}

/// A periodic box of colliding particles of two materials with a contact potential between
/// them and random initial charges: no sinks, so the total charge is conserved to 1e-12 of
/// the charge moved; and the run does not depend on the thread count, and resumes from a
/// checkpoint bit for bit.
fn colliding_box(seed: u64, field: bool) -> World {
    colliding_box_with(seed, field, 1)
}

/// [`colliding_box`] with the induced dipoles refreshed at every `dipole_every`-th field
/// evaluation.
fn colliding_box_with(seed: u64, field: bool, dipole_every: u64) -> World {
    let l = 2.2e-4;
    let (mut b, pa, pb, _) = builder([l; 3], true, 0.0);
    let mut rng = dem::rng::seeded(seed);
    let mut placed: Vec<[f64; 3]> = Vec::new();
    use rand::RngExt;
    while placed.len() < 30 {
        let x = [
            rng.random::<f64>() * l,
            rng.random::<f64>() * l,
            rng.random::<f64>() * l,
        ];
        let clear = placed.iter().all(|y| {
            let mut d2 = 0.0;
            for k in 0..3 {
                let mut d = (x[k] - y[k]).abs();
                d = d.min(l - d);
                d2 += d * d;
            }
            d2 > (45e-6f64).powi(2)
        });
        if clear {
            placed.push(x);
        }
    }
    for (k, x) in placed.iter().enumerate() {
        b.sphere(if k % 2 == 0 { pa } else { pb }, *x, 20e-6);
    }
    let mut w = b.build().unwrap();
    for (k, v) in w.spheres.v.iter_mut().enumerate() {
        let s = (k as f64 * 0.7).sin();
        *v = [1.5 * s, -(k as f64).cos(), 1.2 * (1.3 * k as f64).sin()];
    }
    w.set_initial_charge(1e-6, true, seed);
    w.enable_charge(conductor(4.0 / 5710.5, 0.5, 0.0, &[]))
        .unwrap();
    if field {
        // the near field and the induced dipoles of the cores, held for 10 steps
        w.enable_field(dem::field::FieldSpec {
            update_every: 10,
            conductors: Some(dem::field::NearConductors {
                dipole_every,
                ..dem::field::NearConductors::new(FILM.thickness_m, FILM.permittivity)
            }),
            ..dem::field::FieldSpec::default()
        })
        .unwrap();
    }
    w
}

#[test]
fn charge_is_conserved_in_a_closed_box_of_conductors() {
    let mut w = colliding_box(3, false);
    let q0: f64 = w.spheres.charge.iter().sum();
    let scale: f64 = w.spheres.charge.iter().map(|q| q.abs()).sum();
    for _ in 0..1500 {
        w.step().unwrap();
    }
    let st = w.charge.as_ref().unwrap();
    assert!(st.contacts.iter().sum::<u32>() > 10, "particles collide");
    let q1: f64 = w.spheres.charge.iter().sum();
    assert!((q1 - q0).abs() < 1e-12 * scale, "{q0} C -> {q1} C");
}

/// The check of the test below for one refresh interval of the induced dipoles.
fn independent_of_the_thread_count_and_resumed_bit_identically(dipole_every: u64) {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut w = colliding_box_with(5, true, dipole_every);
            for _ in 0..600 {
                w.step().unwrap();
            }
            w
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.charge.as_ref().unwrap().contacts.iter().sum::<u32>() > 0);
    assert!(a.field.as_ref().unwrap().dipole_pairs > 0, "dipoles act");
    for i in 0..a.spheres.len() {
        assert_eq!(a.spheres.charge[i].to_bits(), b.spheres.charge[i].to_bits());
        for k in 0..3 {
            assert_eq!(a.spheres.x[i][k].to_bits(), b.spheres.x[i][k].to_bits());
        }
    }
    let mut w = colliding_box_with(5, true, dipole_every);
    for _ in 0..300 {
        w.step().unwrap();
    }
    let bytes = dem::checkpoint::to_bytes(&w).unwrap();
    let mut r = dem::checkpoint::from_bytes(&bytes).unwrap();
    for _ in 0..300 {
        w.step().unwrap();
        r.step().unwrap();
    }
    for i in 0..w.spheres.len() {
        assert_eq!(w.spheres.charge[i].to_bits(), r.spheres.charge[i].to_bits());
        assert_eq!(w.spheres.charge[i].to_bits(), a.spheres.charge[i].to_bits());
        for k in 0..3 {
            assert_eq!(w.spheres.x[i][k].to_bits(), r.spheres.x[i][k].to_bits());
        }
    }
}

#[test]
fn the_conductor_model_is_independent_of_the_thread_count_and_resumes_bit_identically() {
    independent_of_the_thread_count_and_resumed_bit_identically(1);
}

/// The same with the induced dipoles held over three field evaluations (the resume falls
/// inside a period: the run resumes with the held dipoles).
#[test]
fn held_induced_dipoles_are_independent_of_the_thread_count_and_resume_bit_identically() {
    independent_of_the_thread_count_and_resumed_bit_identically(3);
}

/// `dipole_every` holds the dipoles' forces between their refreshes: with 3 they are those of
/// the first evaluation until the fourth, and the run is that of the one refreshed at every
/// evaluation, bit for bit, until the first evaluation whose dipoles are held.
#[test]
fn the_induced_dipoles_are_held_for_dipole_every_field_evaluations() {
    let mut a = colliding_box_with(5, true, 1);
    let mut b = colliding_box_with(5, true, 3);
    let mut first_diff = None;
    for step in 1..=40u64 {
        a.step().unwrap();
        b.step().unwrap();
        let same = (0..a.spheres.len()).all(|i| {
            (0..3).all(|k| a.spheres.force[i][k].to_bits() == b.spheres.force[i][k].to_bits())
        });
        if !same && first_diff.is_none() {
            first_diff = Some(step);
        }
    }
    // field evaluations at the setup (step 0), then every 10 steps (and after a re-order,
    // which refreshes the dipoles too): the second is the first whose dipoles can be held
    assert!(
        first_diff.is_some_and(|s| s >= 10),
        "identical until the second evaluation, then held: first difference at {first_diff:?}"
    );
    assert_eq!(
        b.field.as_ref().unwrap().updates,
        a.field.as_ref().unwrap().updates
    );
}

/// Bad settings are refused with a message naming the key.
#[test]
fn the_conductor_model_refuses_the_pairwise_solver_and_relaxation_windows() {
    let mut m = conductor(1.0, 0.0, 0.0, &[]);
    m.solver = dem::charge::RelaxSolver::Pairwise;
    assert!(m.validate().unwrap_err().contains("pairwise"));
    let mut m = conductor(1.0, 0.0, 0.0, &[]);
    m.relax_every = 10;
    assert!(m.validate().unwrap_err().contains("relax_every"));
    let mut m = conductor(1.0, 0.0, 0.0, &[]);
    m.conductor = Some(ConductorContacts {
        thickness_m: -1.0,
        permittivity: 12.0,
    });
    assert!(m.validate().unwrap_err().contains("film_thickness_m"));
}

/// The field stage's force between two metal cores with `[field.conductors]` on equals the
/// two-conductor model's (laws::conductors, films in series) to 2 % — touching and 1 µm apart,
/// equal and unequal radii, charges (q, q), (q, 0), (q, q/10), (q, −q) — while without it the
/// stage gives the point-charge force, several times smaller (and for (q, 0) none).
#[test]
fn the_field_stage_gives_the_two_conductor_force_between_near_cores() {
    use dem::field::{FieldMethod, FieldSpec, NearConductors};
    let near = NearConductors::new(FILM.thickness_m, FILM.permittivity);
    let q = 1e-14;
    for &(ra, rb) in &[(50e-6, 50e-6), (12.5e-6, 90e-6)] {
        for &gap in &[-5e-9, 1e-6] {
            for &(qa, qb) in &[(q, q), (q, 0.0), (q, q / 10.0), (q, -q)] {
                let force = |conductors: Option<NearConductors>| {
                    let (mut b, pa, _, _) = builder([1e-3; 3], false, 0.0);
                    b.sphere(pa, [4e-4, 5e-4, 5e-4], ra);
                    b.sphere(pa, [4e-4 + ra + rb + gap, 5e-4, 5e-4], rb);
                    let mut w = b.build().unwrap();
                    let ia = (0..2)
                        .find(|&i| w.spheres.radius[i] == ra && w.spheres.x[i][0] < 4.1e-4)
                        .unwrap();
                    w.spheres.charge[ia] = qa;
                    w.spheres.charge[1 - ia] = qb;
                    w.compute_forces();
                    let f0 = w.spheres.force[1 - ia][0];
                    w.enable_field(FieldSpec {
                        update_every: 1,
                        method: FieldMethod::Direct,
                        image_plane: Some(String::new()),
                        conductors,
                        ..FieldSpec::default()
                    })
                    .unwrap();
                    w.compute_forces();
                    let physical = w.field_forces().unwrap()[1 - ia][0];
                    let k = w.coeffs(pa, pa).cohesion_factor;
                    (w.spheres.force[1 - ia][0] - f0, physical, k)
                };
                let (with, physical, k) = force(Some(near));
                let (point, _, _) = force(None);
                let want =
                    SpherePair::with_films(ra, rb, gap.max(0.0), FILM.film()).force([qa, qb]);
                assert!(
                    (physical - want).abs() <= 0.02 * want.abs(),
                    "R {ra}/{rb} gap {gap} q ({qa}, {qb}): stage {physical} N, conductors {want} N"
                );
                // touching films at 193 MPa: the excess over the point charges is scaled like
                // DMT's pull-off, (E*_sim/E*)^(2/5); apart, the physical force
                let scaled = if gap < 0.0 {
                    assert!(
                        (k - (193e6_f64 / E).powf(0.4)).abs() < 0.02 * k,
                        "factor {k}"
                    );
                    point + k * (want - point)
                } else {
                    want
                };
                assert!(
                    (with - scaled).abs() <= 0.02 * scaled.abs(),
                    "R {ra}/{rb} gap {gap} q ({qa}, {qb}): step {with} N, expected {scaled} N"
                );
                if qb != 0.0 && gap < 0.0 {
                    assert!(
                        (want - point).abs() > 0.3 * point.abs(),
                        "conductors change the force: {want} vs point {point}"
                    );
                }
            }
        }
    }
}

/// A charged core resting on the grounded plate: with `[field.conductors]` the field stage pulls
/// it with the sphere–plane attraction across its film, q²|∂C/∂s|/(2C²) (laws::conductors),
/// instead of eq 10's point-image q²/(16π ε0 r²), which is far smaller at film gaps.
#[test]
fn a_charged_core_on_the_plate_is_pulled_across_its_film() {
    use dem::field::{FieldMethod, FieldSpec, NearConductors};
    use dem::laws::conductors::sphere_plane_attraction;
    let r: f64 = 25e-6;
    let q = 1e-14;
    let force = |conductors: Option<NearConductors>| {
        let (mut b, pa, _, steel) = builder([1e-3; 3], false, 0.0);
        b.sphere(pa, [5e-4, 5e-4, r - 2e-9], r);
        b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], steel));
        let mut w = b.build().unwrap();
        w.spheres.charge[0] = q;
        w.compute_forces();
        let f0 = w.spheres.force[0][2];
        w.enable_field(FieldSpec {
            update_every: 1,
            method: FieldMethod::Direct,
            conductors,
            ..FieldSpec::default()
        })
        .unwrap();
        w.compute_forces();
        let physical = w.field_forces().unwrap()[0][2];
        let k = w.coeffs(pa, steel).cohesion_factor;
        (w.spheres.force[0][2] - f0, physical, k)
    };
    let near = NearConductors::new(FILM.thickness_m, FILM.permittivity);
    let (with, physical, k) = force(Some(near));
    let (point, _, _) = force(None);
    let want = -sphere_plane_attraction(
        q,
        r - FILM.thickness_m,
        FILM.thickness_m / FILM.permittivity,
    );
    assert!(
        (physical - want).abs() < 1e-9 * want.abs(),
        "{physical} N vs {want} N"
    );
    // the run's own step: the excess over eq 10's image scaled like DMT's pull-off at 193 MPa
    assert!(k < 0.1, "factor {k}");
    let scaled = point + k * (want - point);
    assert!(
        (with - scaled).abs() < 1e-9 * scaled.abs(),
        "{with} N vs {scaled} N"
    );
    let image = -q * q / (16.0 * PI * dem::laws::EPSILON_0 * r * r);
    assert!(
        (point - image).abs() < 1e-9 * image.abs(),
        "{point} vs {image}"
    );
    assert!(want.abs() > 10.0 * image.abs(), "{want} vs {image}");
}

/// A neutral core beyond the near pairs is pulled toward a charged one by its induced dipole:
/// the field stage gives exactly 2k q² a³/r⁵ (a the core radius), a lower bound of the image
/// series that approaches it with the gap (0.82, 0.90, 0.94 of it at gaps of 1, 2, 3 radii);
/// without induced dipoles the point-charge stage gives nothing.
#[test]
fn a_neutral_core_is_pulled_toward_a_charge_by_its_induced_dipole() {
    use dem::field::{FieldMethod, FieldSpec, NearConductors};
    let r = 50e-6;
    let q = 1e-14;
    let a = r - FILM.thickness_m;
    for &(gap_radii, lowest) in &[(1.0, 0.78), (2.0, 0.88), (3.0, 0.92)] {
        let gap = gap_radii * r;
        let force = |dipoles: bool| {
            let (mut b, pa, _, _) = builder([2e-3; 3], false, 0.0);
            b.sphere(pa, [5e-4, 1e-3, 1e-3], r);
            b.sphere(pa, [5e-4 + 2.0 * r + gap, 1e-3, 1e-3], r);
            let mut w = b.build().unwrap();
            let ia = (0..2).find(|&i| w.spheres.x[i][0] < 6e-4).unwrap();
            w.spheres.charge[ia] = q;
            w.compute_forces();
            let f0 = (w.spheres.force[1 - ia], w.spheres.force[ia]);
            let mut near = NearConductors::new(FILM.thickness_m, FILM.permittivity);
            near.induced_dipoles = dipoles;
            near.dipole_range_diameters = 4.0;
            w.enable_field(FieldSpec {
                update_every: 1,
                method: FieldMethod::Direct,
                image_plane: Some(String::new()),
                conductors: Some(near),
                ..FieldSpec::default()
            })
            .unwrap();
            w.compute_forces();
            let (fb, fa) = (w.spheres.force[1 - ia], w.spheres.force[ia]);
            (fb[0] - f0.0[0], fa[0] - f0.1[0])
        };
        let (on_b, on_a) = force(true);
        let dist = 2.0 * r + gap;
        let want = -2.0 * dem::laws::COULOMB_K * q * q * a.powi(3) / dist.powi(5);
        assert!(
            (on_b - want).abs() < 1e-9 * want.abs(),
            "gap {gap_radii} R: {on_b} N vs 2kq²a³/r⁵ = {want} N"
        );
        assert!(
            (on_a + on_b).abs() < 1e-12 * want.abs(),
            "reaction: {on_a} N vs {on_b} N"
        );
        let series = SpherePair::with_films(r, r, gap, FILM.film()).force([q, 0.0]);
        let ratio = on_b / series;
        assert!(
            ratio > lowest && ratio < 1.0,
            "gap {gap_radii} R: dipole / series = {ratio} ({on_b} N vs {series} N)"
        );
        let (off, _) = force(false);
        assert_eq!(off, 0.0, "without induced dipoles");
    }
}

/// Between many charged and neutral cores the induced-dipole forces are internal: without an
/// image plane they sum to zero (each dipole–charge pair acts on both), and they do not vanish.
#[test]
fn induced_dipole_forces_between_many_cores_sum_to_zero() {
    use dem::field::{FieldMethod, FieldSpec, NearConductors};
    let (mut b, pa, _, _) = builder([1e-3; 3], false, 0.0);
    let mut rng = dem::rng::seeded(7);
    use rand::RngExt;
    let mut placed: Vec<([f64; 3], f64)> = Vec::new();
    while placed.len() < 24 {
        let r = 20e-6 + 20e-6 * rng.random::<f64>();
        let x = [
            2e-4 + 6e-4 * rng.random::<f64>(),
            2e-4 + 6e-4 * rng.random::<f64>(),
            2e-4 + 6e-4 * rng.random::<f64>(),
        ];
        let clear = placed.iter().all(|&(y, ry)| {
            let d = ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt();
            d > r + ry + 2e-6
        });
        if clear {
            b.sphere(pa, x, r);
            placed.push((x, r));
        }
    }
    let mut w = b.build().unwrap();
    for i in 0..w.spheres.len() {
        w.spheres.charge[i] = if i % 3 == 0 {
            0.0
        } else {
            1e-14 * (rng.random::<f64>() - 0.5)
        };
    }
    let total = |w: &mut World, dipoles: bool| {
        let mut near = NearConductors::new(FILM.thickness_m, FILM.permittivity);
        near.induced_dipoles = dipoles;
        w.enable_field(FieldSpec {
            update_every: 1,
            method: FieldMethod::Direct,
            image_plane: Some(String::new()),
            conductors: Some(near),
            ..FieldSpec::default()
        })
        .unwrap();
        w.compute_forces();
        w.spheres.force.clone()
    };
    let with = total(&mut w, true);
    let without = total(&mut w, false);
    let mut sum = [0.0; 3];
    let mut scale = 0.0;
    for (f1, f0) in with.iter().zip(&without) {
        for k in 0..3 {
            sum[k] += f1[k] - f0[k];
            scale += (f1[k] - f0[k]).abs();
        }
    }
    assert!(scale > 0.0, "the dipoles add a force");
    for k in 0..3 {
        assert!(
            sum[k].abs() < 1e-12 * scale,
            "net {sum:?} N against {scale} N"
        );
    }
}
