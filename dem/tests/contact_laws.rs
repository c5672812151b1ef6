//! The contact laws users of LIGGGHTS expect, against their closed forms: SJKR cohesion
//! (pair and sphere–plate pull-off), how cohesion enters the Coulomb limit, the EPSD rolling
//! stiffness in its three conventions (static torque and the small-rotation oscillation
//! period), the pair-force output of a contact, the LAMMPS data file of a world, and the
//! scenario keys that select them.

use dem::contact::damping::{damping_constant, DampingLaw};
use dem::contact::dmt::CohesionScaling;
use dem::contact::sjkr::{lens_area, pull_off, Sjkr};
use dem::contact::{
    resolve, CohesionLimit, ContactGeometry, ContactHistory, PairCoeffs, RollingStiffness, Side,
};
use dem::material::{effective_modulus, effective_shear_modulus};
use dem::prelude::*;
use std::f64::consts::PI;

const RHO: f64 = 7970.0;
const E: f64 = 193e6;
const NU: f64 = 0.265;
const R: f64 = 40e-6;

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

fn props(mu_s: f64, mu_r: f64, gamma: f64) -> PairProps {
    PairProps {
        restitution: 0.5,
        sliding_friction: mu_s,
        rolling_friction: mu_r,
        surface_energy: gamma,
    }
}

fn e_star() -> f64 {
    effective_modulus(E, NU, E, NU)
}

/// A model with SJKR k_c for every pair (DMT off, no rolling resistance).
fn sjkr_model(k_c: f64) -> ContactModel {
    let mut m = ContactModel {
        rolling: RollingLaw::Off,
        cohesion: false,
        ..ContactModel::default()
    };
    m.extra.sjkr = Some(Sjkr::new(k_c));
    m
}

/// Index of the sphere whose centre is nearest to `x`.
fn at(w: &World, x: [f64; 3]) -> usize {
    let d2 = |p: [f64; 3]| (0..3).map(|k| (p[k] - x[k]).powi(2)).sum::<f64>();
    (0..w.spheres.len())
        .min_by(|&a, &b| d2(w.spheres.x[a]).total_cmp(&d2(w.spheres.x[b])))
        .unwrap()
}

/// The largest value of `f` over (0, hi]: a fine scan, then a golden-section refinement.
fn maximum(f: impl Fn(f64) -> f64, hi: f64) -> f64 {
    let n = 400;
    let (mut best, mut xb) = (f64::NEG_INFINITY, 0.0);
    for k in 1..=n {
        let x = hi * k as f64 / n as f64;
        let v = f(x);
        if v > best {
            (best, xb) = (v, x);
        }
    }
    let (mut a, mut b) = (
        (xb - hi / n as f64).max(1e-3 * hi / n as f64),
        xb + hi / n as f64,
    );
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c) > f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    best.max(f(0.5 * (a + b)))
}

/// SJKR pull-off of two equal spheres and of a sphere on a plate, from the forces the engine
/// evaluates at a sweep of overlaps (no velocity: Hertz − SJKR), against
/// F_max = (2/3) π³ k_c³ R*² / E*² within 2 %.
#[test]
fn sjkr_pull_off_of_a_pair_and_a_plate_is_the_closed_form() {
    let k_c = 5e5;
    let es = e_star();
    // pair: sphere 1 moved along x to set the overlap; tensile = pull on sphere 0 towards +x
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(props(0.3, 0.0, 0.0))
        .model(sjkr_model(k_c))
        .gravity([0.0; 3])
        .skin(Some(0.5 * R));
    b.sphere(m, [0.0; 3], R);
    b.sphere(m, [2.0 * R - 1e-8, 0.0, 0.0], R);
    let w = std::cell::RefCell::new(b.build().unwrap());
    let (i0, i1) = {
        let w = w.borrow();
        (at(&w, [0.0; 3]), at(&w, [2.0 * R, 0.0, 0.0]))
    };
    let r_eff = 0.5 * R;
    let d_c = (PI * k_c * r_eff.sqrt() / es).powi(2);
    let pair = |delta: f64| {
        let mut w = w.borrow_mut();
        w.spheres.x[i1] = [2.0 * R - delta, 0.0, 0.0];
        w.compute_forces();
        w.spheres.force[i0][0]
    };
    let want = pull_off(k_c, r_eff, es);
    let got = maximum(pair, 4.0 * d_c);
    assert!(
        (got - want).abs() <= 0.02 * want,
        "pair pull-off {got:e} N vs closed form {want:e} N"
    );
    // the attraction itself is k_c times the lens area
    let delta = 0.3 * d_c;
    let hertz = 4.0 / 3.0 * es * r_eff.sqrt() * delta.powf(1.5);
    let f = pair(delta);
    let want_f = k_c * lens_area(R, R, delta) - hertz;
    assert!((f - want_f).abs() <= 1e-9 * want_f.abs(), "{f} vs {want_f}");

    // plate: the sphere above z = 0 with overlap δ; tensile = pull towards −z
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(props(0.3, 0.0, 0.0))
        .model(sjkr_model(k_c))
        .gravity([0.0; 3]);
    b.sphere(m, [0.0, 0.0, R - 1e-9], R);
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], m));
    let w = std::cell::RefCell::new(b.build().unwrap());
    let d_c = (PI * k_c * R.sqrt() / es).powi(2);
    let plate = |delta: f64| {
        let mut w = w.borrow_mut();
        w.spheres.x[0] = [0.0, 0.0, R - delta];
        w.compute_forces();
        -w.spheres.force[0][2]
    };
    let want = pull_off(k_c, R, es);
    let got = maximum(plate, 4.0 * d_c);
    assert!(
        (got - want).abs() <= 0.02 * want,
        "plate pull-off {got:e} N vs closed form {want:e} N"
    );
    // separated by a gap: no force at all
    assert_eq!(plate(-1e-9), 0.0);
}

/// A sliding contact (tangential speed far above the creep): |F_t| = μ_s F_n,crit with
/// F_n,crit = |F_Hertz + s F_coh|, s = 1 (raise), 0 (ignore), −1 (reduce), for DMT and SJKR.
#[test]
fn the_cohesion_limit_sets_the_sliding_force_as_documented() {
    let mu = 0.4;
    let (gamma, k_c) = (0.01, 5e5);
    let delta: f64 = 2e-8;
    let r_eff = 0.5 * R;
    let hertz = 4.0 / 3.0 * e_star() * r_eff.sqrt() * delta.powf(1.5);
    for (law, f_coh) in [
        ("dmt", 4.0 * PI * gamma * r_eff),
        ("sjkr", k_c * lens_area(R, R, delta)),
    ] {
        assert!(
            f_coh > 0.2 * hertz && f_coh < 5.0 * hertz,
            "{law}: {f_coh} vs {hertz}"
        );
        for (limit, s) in [
            (CohesionLimit::Raise, 1.0),
            (CohesionLimit::Ignore, 0.0),
            (CohesionLimit::Reduce, -1.0),
        ] {
            let mut model = if law == "dmt" {
                // the physical γ at the softened modulus: the closed forms use it
                ContactModel {
                    rolling: RollingLaw::Off,
                    cohesion_scaling: CohesionScaling::Off,
                    ..ContactModel::default()
                }
            } else {
                sjkr_model(k_c)
            };
            model.cohesion_limit.default = limit;
            let mut b = WorldBuilder::new(open_box());
            let m = b.material(steel());
            b.default_pair(props(mu, 0.0, if law == "dmt" { gamma } else { 0.0 }))
                .model(model)
                .gravity([0.0; 3]);
            b.sphere_with(m, [0.0; 3], [0.0, 2.0, 0.0], [0.0; 3], R);
            b.sphere(m, [2.0 * R - delta, 0.0, 0.0], R);
            let w = b.build().unwrap();
            let mut ft = None;
            w.for_each_contact_record(|c| ft = Some(c.tangential));
            let ft = ft.expect("one contact");
            let mag = ft.iter().map(|x| x * x).sum::<f64>().sqrt();
            let want = mu * (hertz + s * f_coh).abs();
            assert!(
                (mag - want).abs() <= 1e-9 * want,
                "{law} {limit:?}: |F_t| {mag:e} vs {want:e}"
            );
        }
    }
}

/// The softened modulus's scalings of the DMT γ on a sliding contact: `washino` scales the
/// pull-off in the normal force and in the sliding limit alike; `washino_limits` has the same
/// normal force but counts the physical pull-off in the limit, |F_t| = μ_s (F_Hertz + 4πγR*);
/// `off` has the physical pull-off in both.
#[test]
fn the_limits_scaling_counts_the_physical_pull_off_in_the_sliding_limit() {
    let mu = 0.4;
    let gamma = 0.05;
    let delta: f64 = 2e-8;
    let r_eff = 0.5 * R;
    let hertz = 4.0 / 3.0 * e_star() * r_eff.sqrt() * delta.powf(1.5);
    let f_po = 4.0 * PI * gamma * r_eff;
    let factor = (e_star() / effective_modulus(193e9, NU, 193e9, NU)).powf(0.4);
    assert!(factor < 0.1, "softened by {factor}");
    let run = |scaling: CohesionScaling| {
        let mut b = WorldBuilder::new(open_box());
        let m = b.material(steel());
        b.default_pair(props(mu, 0.0, gamma))
            .model(ContactModel {
                rolling: RollingLaw::Off,
                cohesion_scaling: scaling,
                ..ContactModel::default()
            })
            .gravity([0.0; 3]);
        b.sphere_with(m, [0.0; 3], [0.0, 2.0, 0.0], [0.0; 3], R);
        b.sphere(m, [2.0 * R - delta, 0.0, 0.0], R);
        let w = b.build().unwrap();
        let mut rec = None;
        w.for_each_contact_record(|c| rec = Some((c.tangential, c.normal)));
        let (ft, fn_) = rec.expect("one contact");
        let mag = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        (mag(ft), mag(fn_))
    };
    let (ft_w, fn_w) = run(CohesionScaling::Washino);
    let (ft_l, fn_l) = run(CohesionScaling::WashinoLimits);
    let (ft_o, _) = run(CohesionScaling::Off);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    assert!(
        close(ft_w, mu * (hertz + factor * f_po)),
        "washino: {ft_w:e}"
    );
    assert!(close(ft_l, mu * (hertz + f_po)), "washino_limits: {ft_l:e}");
    assert!(close(ft_o, mu * (hertz + f_po)), "off: {ft_o:e}");
    assert_eq!(fn_w, fn_l, "the same normal force");
    assert!(
        ft_l > 2.0 * ft_w,
        "the limit is raised: {ft_l:e} vs {ft_w:e}"
    );
}

/// The coefficients and a contact geometry of two equal spheres overlapping by `delta`, with
/// relative rotation `omega` (rad/s) about z.
fn rolling_contact(mu_r: f64, delta: f64, omega: f64) -> (PairCoeffs, ContactGeometry) {
    let mat = steel();
    let model = ContactModel::default();
    let c = PairCoeffs::mix(&mat, &mat, props(0.3, mu_r, 0.0), &model);
    let mass = RHO * 4.0 / 3.0 * PI * R.powi(3);
    let side = |w: f64| Side {
        radius: R,
        mass,
        v: [0.0; 3],
        omega: [0.0, 0.0, w],
    };
    let g = ContactGeometry::pair(
        [2.0 * R - delta, 0.0, 0.0],
        2.0 * R - delta,
        side(omega),
        side(0.0),
    );
    (c, g)
}

/// One step of a rolling spring from rest (ζ_r = 0): the torque is K_r θ, θ = ω dt, with K_r of
/// each convention: epsd 2.25 μ_r² (2E*a) R*², epsd2 (8G*a) R*², and the given K_r.
#[test]
fn rolling_stiffness_static_torque_in_each_convention() {
    let (mu_r, delta, omega, dt) = (0.3, 1e-7, 10.0, 1e-7);
    let r_eff = 0.5 * R;
    let a = (r_eff * delta).sqrt();
    let es = e_star();
    let gs = effective_shear_modulus(E, NU, E, NU);
    for (stiffness, k_torque) in [
        (
            RollingStiffness::Epsd,
            2.25 * mu_r * mu_r * 2.0 * es * a * r_eff * r_eff,
        ),
        (RollingStiffness::Epsd2, 8.0 * gs * a * r_eff * r_eff),
        (RollingStiffness::Torque(3e-9), 3e-9),
    ] {
        let model = ContactModel {
            tangential: false,
            rolling: RollingLaw::Epsd {
                damping_ratio: 0.0,
                stiffness,
            },
            cohesion: false,
            ..ContactModel::default()
        };
        let (c, g) = rolling_contact(mu_r, delta, omega);
        let mut h = ContactHistory::default();
        let out = resolve(&model, &c, &g, &mut h, dt, 0.0);
        let tz = out.torque_i[2];
        let want = -k_torque * omega * dt;
        assert!(
            (tz - want).abs() <= 1e-12 * want.abs(),
            "{stiffness:?}: torque {tz:e} vs {want:e}"
        );
        assert_eq!(out.torque_j[2], -tz);
        // far below the Coulomb limit μ_r R* F_n
        assert!(tz.abs() < 0.1 * mu_r * r_eff * out.normal);
    }
    // epsd2 over epsd is 8G*/(4.5 μ_r² E*): 26× for ν = 0.265 at μ_r = 0.12
    let ratio = 8.0 * gs / (4.5 * 0.12f64.powi(2) * es);
    assert!((ratio - 26.1).abs() < 0.1, "{ratio}");
}

/// A sphere resting on a plate (no sliding friction, so the spin does not couple to the
/// translation) rocks about its rest orientation under the rolling spring: the period of the
/// small-rotation oscillation is 2π √(I / K_r), I = (2/5) m R², K_r of each convention at the
/// static Hertz contact radius; within 1 %.
#[test]
fn rolling_stiffness_sets_the_small_rotation_period() {
    let mu_r = 0.1;
    let g = 9.81;
    let mass = RHO * 4.0 / 3.0 * PI * R.powi(3);
    let inertia = 0.4 * mass * R * R;
    let es = e_star();
    let gs = effective_shear_modulus(E, NU, E, NU);
    // static Hertz overlap under the weight
    let delta = (3.0 * mass * g / (4.0 * es * R.sqrt())).powf(2.0 / 3.0);
    let a = (R * delta).sqrt();
    for (stiffness, k_torque) in [
        (
            RollingStiffness::Epsd,
            2.25 * mu_r * mu_r * 2.0 * es * a * R * R,
        ),
        (RollingStiffness::Epsd2, 8.0 * gs * a * R * R),
        (RollingStiffness::Torque(2e-9), 2e-9),
    ] {
        let period = 2.0 * PI * (inertia / k_torque).sqrt();
        // a spin whose swing stays far below the Coulomb limit μ_r R m g
        let theta_max = 0.05 * mu_r * R * mass * g / k_torque;
        let omega0 = theta_max * 2.0 * PI / period;
        let mut b = WorldBuilder::new(open_box());
        let m = b.material(steel());
        b.default_pair(props(0.0, mu_r, 0.0))
            .model(ContactModel {
                tangential: false,
                rolling: RollingLaw::Epsd {
                    damping_ratio: 0.0,
                    stiffness,
                },
                cohesion: false,
                ..ContactModel::default()
            })
            .gravity([0.0, 0.0, -g])
            .dt(Some((period / 200.0).min(2.5e-7)));
        b.sphere_with(m, [0.0, 0.0, R - delta], [0.0; 3], [omega0, 0.0, 0.0], R);
        b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], m));
        let mut w = b.build().unwrap();
        // zero crossings of ω_x, linearly interpolated
        let mut crossings = Vec::new();
        let (mut t_prev, mut w_prev) = (w.time, w.spheres.omega[0][0]);
        while crossings.len() < 9 && w.time < 20.0 * period {
            w.step().unwrap();
            let (t, wx) = (w.time, w.spheres.omega[0][0]);
            if (wx > 0.0) != (w_prev > 0.0) {
                crossings.push(t_prev + (t - t_prev) * w_prev / (w_prev - wx));
            }
            (t_prev, w_prev) = (t, wx);
        }
        assert_eq!(crossings.len(), 9, "{stiffness:?}: no oscillation");
        let measured = (crossings[8] - crossings[0]) / 4.0;
        assert!(
            (measured - period).abs() <= 0.01 * period,
            "{stiffness:?}: period {measured:e} s vs 2π√(I/K_r) = {period:e} s"
        );
    }
}

/// Reads the rows of a pair-force file: (header, rows of fields).
fn read_csv(p: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// The pair-force output of a two-sphere contact (approaching and sliding, DMT) and of a
/// sphere on a plate equals the closed form: F_n = 4/3 E*√R* δ^{3/2} − ĉ√(m* k_n) v_n − 4πγR*
/// along n, and the sliding friction μ_s (F_Hertz + 4πγR*) against the slip.
#[test]
fn pair_force_output_of_a_contact_is_the_closed_form() {
    let (mu, gamma, e) = (0.4, 0.013, 0.5);
    let (delta, vn, vt) = (5e-8, 0.01, 1.0);
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(props(mu, 0.0, gamma))
        .model(ContactModel {
            rolling: RollingLaw::Off,
            cohesion_scaling: CohesionScaling::Off,
            ..ContactModel::default()
        })
        .gravity([0.0; 3]);
    // i at the origin moving towards j (+x) and sliding along +y; j at rest
    b.sphere_with(m, [0.0; 3], [vn, vt, 0.0], [0.0; 3], R);
    b.sphere(m, [2.0 * R - delta, 0.0, 0.0], R);
    // a third sphere on the plate z = −0.5 mm, at rest
    b.sphere(m, [5e-4, 0.0, -5e-4 + R - delta], R);
    b.wall(Wall::plane("plate", [0.0, 0.0, -5e-4], [0.0, 0.0, 1.0], m));
    let w = b.build().unwrap();
    let dir = std::env::temp_dir().join(format!("dem-pairforce-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("pair_forces.csv");
    let mut out = dem::output::PairForceCsv::create(&p, false).unwrap();
    assert_eq!(out.write(&w).unwrap(), 2);
    out.flush().unwrap();
    let (header, rows) = read_csv(&p);
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(header.join(","), dem::output::PAIR_FORCE_HEADER);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let num = |row: &Vec<String>, name: &str| row[col(name)].parse::<f64>().unwrap();
    let vec = |row: &Vec<String>, name: &str| {
        [
            num(row, &format!("{name}_x_N")),
            num(row, &format!("{name}_y_N")),
            num(row, &format!("{name}_z_N")),
        ]
    };
    let mass = w.spheres.mass[0];
    let es = e_star();
    let c_hat = damping_constant(DampingLaw::Paper, e);
    let close = |got: f64, want: f64, what: &str| {
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1e-30),
            "{what}: {got:e} vs {want:e}"
        );
    };
    let force = |r_eff: f64, m_eff: f64, v_n: f64| {
        let a = (r_eff * delta).sqrt();
        let hertz = 4.0 / 3.0 * es * a * delta;
        let eta = c_hat * (m_eff * 4.0 / 3.0 * es * a).sqrt();
        let pull = 4.0 * PI * gamma * r_eff;
        (hertz - eta * v_n - pull, hertz + pull)
    };
    let i0 = at(&w, [0.0; 3]);
    let pair = rows
        .iter()
        .find(|r| r[col("j_wall")].is_empty())
        .expect("the pair's row");
    let ids: Vec<u64> = [col("i_id"), col("j_id")]
        .iter()
        .map(|&k| pair[k].parse().unwrap())
        .collect();
    assert!(ids.contains(&w.spheres.id[i0]));
    // n points from j to i; v_n = (v_i − v_j)·n
    let sign = if ids[0] == w.spheres.id[i0] {
        1.0
    } else {
        -1.0
    };
    let (f_n, f_crit) = force(0.5 * R, 0.5 * mass, -vn);
    // F_n on i along n = −x (i is the sphere at the origin): a normal force vector −F_n x̂
    let normal = vec(pair, "normal");
    close(normal[0], sign * -f_n, "pair normal force");
    assert_eq!([normal[1], normal[2]], [0.0, 0.0]);
    let tangential = vec(pair, "tangential");
    close(tangential[1], sign * -mu * f_crit, "pair sliding force");
    close(num(pair, "overlap_m"), delta, "overlap");
    close(num(pair, "contact_x_m"), R - 0.5 * delta, "contact point");
    // the plate's row: at rest, F_n = F_Hertz − F_po with R* = R, m* = m; no friction
    let plate = rows
        .iter()
        .find(|r| r[col("j_wall")] == "plate")
        .expect("the plate's row");
    assert!(plate[col("j_id")].is_empty());
    let (f_n, _) = force(R, mass, 0.0);
    let normal = vec(plate, "normal");
    close(normal[2], f_n, "plate normal force");
    close(num(plate, "overlap_m"), delta, "plate overlap");
    assert_eq!(vec(plate, "tangential"), [0.0; 3]);
}

/// A world's spheres as a LAMMPS data file: written and read back, the same atoms; a world
/// built from the file has the same ids, positions, velocities, spins and radii.
#[test]
fn a_worlds_lammps_data_file_reads_back_the_same_particles() {
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    let glass = b.material(Material::new("glass", 2500.0, 63e9, 0.2).softened(63e6));
    b.default_pair(props(0.3, 0.1, 0.0)).gravity([0.0; 3]);
    for k in 0..6 {
        let f = k as f64;
        b.sphere_with(
            if k % 2 == 0 { m } else { glass },
            [1e-4 * f - 3e-4, 7e-5 * f.sin(), 1e-4 / (1.0 + f)],
            [0.01 * f, -0.02 / (1.0 + f), 1e-3 * f.cos()],
            [100.0 * f.sin(), -30.0 * f, 1.0 / 3.0],
            R * (1.0 + 0.1 * f),
        );
    }
    let w = b.build().unwrap();
    let data = dem::lammps_data::from_world(&w);
    let p = std::env::temp_dir().join(format!("dem-world-{}.data", std::process::id()));
    dem::lammps_data::write(&p, data.lo, data.hi, &data.atoms).unwrap();
    let back = dem::lammps_data::read(&p).unwrap();
    std::fs::remove_file(&p).ok();
    assert_eq!(back, data);
    assert_eq!(back.atoms.iter().map(|a| a.kind).max(), Some(2));
    let mut b = WorldBuilder::new(Domain {
        lo: back.lo,
        hi: back.hi,
        periodic: [false; 3],
    });
    let m2 = b.material(steel());
    let g2 = b.material(Material::new("glass", 2500.0, 63e9, 0.2).softened(63e6));
    b.default_pair(props(0.3, 0.1, 0.0)).gravity([0.0; 3]);
    for a in &back.atoms {
        let mat = if a.kind == 1 { m2 } else { g2 };
        b.sphere_full(a.id, mat, a.x, a.v, a.omega, a.radius, a.density);
    }
    let w2 = b.build().unwrap();
    for i in 0..w.spheres.len() {
        let j = (0..w2.spheres.len())
            .find(|&j| w2.spheres.id[j] == w.spheres.id[i])
            .unwrap();
        let (s, s2) = (&w.spheres, &w2.spheres);
        assert_eq!(
            (s.x[i], s.v[i], s.omega[i], s.radius[i], s.material[i]),
            (s2.x[j], s2.v[j], s2.omega[j], s2.radius[j], s2.material[j])
        );
        assert!((s.mass[i] - s2.mass[j]).abs() <= 1e-14 * s.mass[i]);
    }
}

const SCENARIO: &str = r#"
kind = "lattice"
steps = 10
[domain]
lo = [0.0, 0.0, 0.0]
hi = [1e-3, 1e-3, 1e-3]
[materials.powder]
density = 7970.0
youngs_modulus = 193e9
poisson = 0.265
sim_youngs_modulus = 193e6
[materials.plate]
density = 7970.0
youngs_modulus = 193e9
poisson = 0.265
sim_youngs_modulus = 193e6
[[pairs]]
a = "powder"
b = "powder"
restitution = 0.3
sliding_friction = 0.4
surface_energy = 0.013
cohesion = "sjkr"
cohesion_energy_density = { value = 3e5, unit = "J/m3" }
cohesion_limit = "reduce"
[[pairs]]
a = "powder"
b = "plate"
restitution = 0.3
sliding_friction = 0.4
surface_energy = 0.013
[lattice]
material = "powder"
count = 8
lo = [0.0, 0.0, 0.0]
hi = [1e-3, 1e-3, 1e-3]
radius_min = 20e-6
radius_max = 30e-6
[[wall]]
kind = "plane"
material = "plate"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[contact]
cohesion_limit = "ignore"
rolling_stiffness = "epsd2"
cohesion_scaling = "off"
"#;

/// The scenario keys: per pair `cohesion = "sjkr"` with `cohesion_energy_density` and
/// `cohesion_limit`, `[contact]` defaults, `rolling_stiffness`; bad values name the key.
#[test]
fn scenario_keys_select_the_laws_per_pair() {
    let dir = std::env::temp_dir().join(format!("dem-laws-scn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let load = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        dem::scenario::load(&p)
    };
    let s = load("good.toml", SCENARIO).unwrap();
    let w = &s.world;
    let pw = w.materials.iter().position(|m| m.name == "powder").unwrap() as u16;
    let pl = w.materials.iter().position(|m| m.name == "plate").unwrap() as u16;
    let (cc, cw) = (w.coeffs(pw, pw), w.coeffs(pw, pl));
    let t = w.model.extra.sjkr.as_ref().expect("the SJKR term is on");
    assert_eq!(
        (t.energy_density(cc), cc.surface_energy, cc.cohesion_limit),
        (3e5, 0.0, -1.0)
    );
    assert_eq!(
        (t.energy_density(cw), cw.surface_energy, cw.cohesion_limit),
        (0.0, 0.013, 0.0)
    );
    assert!(matches!(
        w.model.rolling,
        RollingLaw::Epsd {
            stiffness: RollingStiffness::Epsd2,
            ..
        }
    ));
    // a torque stiffness in N m/rad
    let s = load(
        "torque.toml",
        &SCENARIO.replace("rolling_stiffness = \"epsd2\"", "rolling_stiffness = 2e-9"),
    )
    .unwrap();
    assert!(matches!(
        s.world.model.rolling,
        RollingLaw::Epsd {
            stiffness: RollingStiffness::Torque(k),
            ..
        } if k == 2e-9
    ));
    for (bad, key) in [
        ("cohesion = \"sjkr\"", "cohesion = \"jkr\""),
        (
            "cohesion_energy_density = { value = 3e5, unit = \"J/m3\" }",
            "cohesion_energy_density = -1.0",
        ),
        ("cohesion_limit = \"ignore\"", "cohesion_limit = \"never\""),
        (
            "rolling_stiffness = \"epsd2\"",
            "rolling_stiffness = \"stiff\"",
        ),
    ] {
        let e = load("bad.toml", &SCENARIO.replace(bad, key)).unwrap_err();
        let k = key.split(' ').next().unwrap();
        assert!(e.contains("bad.toml") && e.contains(k), "{key}: {e}");
    }
    // a temporary wall: active = [t_on_s, t_off_s]
    let gate = SCENARIO.replace(
        "normal = [0.0, 0.0, 1.0]",
        "normal = [0.0, 0.0, 1.0]\nactive = [0.0, 2e-3]",
    );
    let s = load("gate.toml", &gate).unwrap();
    assert_eq!(s.world.walls[0].active, [0.0, 2e-3]);
    assert!(s.world.walls[0].is_active(1e-3) && !s.world.walls[0].is_active(2e-3));
    let e = load("bad.toml", &gate.replace("[0.0, 2e-3]", "[3e-3, 2e-3]")).unwrap_err();
    assert!(e.contains("wall[0].active"), "{e}");
    // sjkr without an energy density, and an energy density on a DMT pair
    let e = load(
        "bad.toml",
        &SCENARIO.replace(
            "cohesion_energy_density = { value = 3e5, unit = \"J/m3\" }\n",
            "",
        ),
    )
    .unwrap_err();
    assert!(e.contains("cohesion_energy_density"), "{e}");
    let e = load("bad.toml", &SCENARIO.replace("cohesion = \"sjkr\"\n", "")).unwrap_err();
    assert!(
        e.contains("cohesion_energy_density") && e.contains("sjkr"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// DMT and SJKR on the same material pair are refused when the world is built.
#[test]
fn dmt_and_sjkr_on_one_pair_are_refused() {
    let mut b = WorldBuilder::new(open_box());
    let m = b.material(steel());
    b.default_pair(props(0.3, 0.0, 0.013))
        .model(sjkr_model(1e5));
    let mut model = sjkr_model(1e5);
    model.cohesion = true;
    b.model(model);
    b.sphere(m, [0.0; 3], R);
    let e = b.build().unwrap_err();
    assert!(e.contains("DMT") && e.contains("SJKR"), "{e}");
}
