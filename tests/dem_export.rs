//! `tribospread dem export --engine lammps`: the exported deck, run with LAMMPS (`lmp`), gives
//! the restitution of a two-sphere impact and the resting overlap of a DMT-cohesive sphere on a
//! plate (weight plus the pull-off 4πγR pressing it in, γ scaled with the softened modulus)
//! that this engine gives, within 1 %; an oblique spinning sphere leaves the plate with the same
//! velocity, and a tilted, spinning three-sphere clump (a `fix rigid/small` body) with the same
//! velocity and angular velocity, within 0.2 % and 1 %.
//! Without `lmp` on the PATH the LAMMPS runs are skipped with a printed reason (CI installs the
//! Debian package `lammps`); the refusals are tested either way.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::peer::{
    check_restitution, dem_export_refuses, head_on_pair, ours_and_export, read_data, Rows,
};

const R: f64 = 50e-6;

/// The plate z = 0 (material "plate") as a scenario wall.
const PLATE: &str = r#"[[wall]]
kind = "plane"
name = "plate"
material = "plate"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;

/// A scenario of particles `atoms` with `velocities`, the ball/plate materials (ball–plate
/// γ = 0.013 J/m²) and `extra` (walls, contact keys).
fn scenario(
    dir: &Path,
    atoms: &str,
    velocities: &str,
    steps: u64,
    gravity: f64,
    extra: &str,
) -> PathBuf {
    common::peer::scenario(dir, atoms, velocities, steps, gravity, 0.013, "", extra)
}

/// Runs the exported deck in `deck` with LAMMPS (`run.sh`, one rank); false, with the reason
/// printed, when `lmp` is not installed.
fn run_lammps(deck: &Path) -> bool {
    if Command::new("lmp").arg("-h").output().is_err() {
        println!("SKIPPED the LAMMPS run: `lmp` is not on the PATH (Debian package `lammps`)");
        return false;
    }
    common::peer::run_deck(deck, "LAMMPS");
    true
}

/// Runs the scenario here and, exported, in LAMMPS; the final particles of each (None for
/// LAMMPS when `lmp` is missing, with the reason printed).
fn both(dir: &Path, scn: &Path) -> (Rows, Option<Rows>) {
    let (mine, deck) = ours_and_export(dir, scn, "lammps");
    for f in ["in.tribospread", "particles.data", "run.sh"] {
        assert!(deck.join(f).is_file(), "{f} written");
    }
    if !run_lammps(&deck) {
        return (mine, None);
    }
    (mine, Some(read_data(&deck.join("final.data"))))
}

#[test]
fn a_two_sphere_impact_rebounds_with_the_same_restitution_in_lammps() {
    let dir = common::fresh_scratch("dem-export-impact");
    let v0 = 0.2;
    let gap = 1e-6;
    let (atoms, vel) = head_on_pair(R, gap, v0);
    let scn = scenario(&dir, &atoms, &vel, 1500, 0.0, "");
    let (mine, lammps) = both(&dir, &scn);
    check_restitution(&mine, lammps.as_ref(), "LAMMPS", v0, 0.5);
}

#[test]
fn a_cohesive_sphere_rests_on_the_plate_at_the_same_overlap_in_lammps() {
    let dir = common::fresh_scratch("dem-export-rest");
    let atoms = format!("1 1 {} 7970 0 0 {}\n", 2.0 * R, R + 1e-7);
    let scn = scenario(&dir, &atoms, "1 0 0 0 0 0 0\n", 20000, -9.81, PLATE);
    let (mine, lammps) = both(&dir, &scn);
    let overlap = |p: &[(u64, [f64; 3], [f64; 3])]| R - p[0].1[2];
    let d_ours = overlap(&mine);
    // the closed form: 4/3 E* √R δ^(3/2) = m g + 4π γ R
    let nu = |n: f64| 1.0 - n * n;
    let e_star = 1.0 / (nu(0.265) / 193e6 + nu(0.275) / 203e6);
    let m = 7970.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    // γ scaled with the softened modulus (the default cohesion scaling): (E*_sim/E*)^(2/5)
    let e_phys = 1.0 / (nu(0.265) / 193e9 + nu(0.275) / 203e9);
    let gamma = 0.013 * (e_star / e_phys).powf(0.4);
    let load = m * 9.81 + 4.0 * std::f64::consts::PI * gamma * R;
    let want = (load / (4.0 / 3.0 * e_star * R.sqrt())).powf(2.0 / 3.0);
    assert!(
        (d_ours - want).abs() < 0.01 * want,
        "overlap {d_ours} m vs closed form {want} m"
    );
    if let Some(l) = lammps {
        let d_l = overlap(&l);
        assert!(
            (d_l - d_ours).abs() < 0.01 * d_ours,
            "resting overlap: LAMMPS {d_l} m, this engine {d_ours} m"
        );
    }
}

#[test]
fn export_refuses_what_lammps_cannot_express() {
    let dir = common::fresh_scratch("dem-export-refuse");
    let atoms = format!("1 1 {} 7970 0 0 {}\n", 2.0 * R, R + 1e-7);
    for (extra, needle) in [
        ("[contact.vdw]\nhamaker_j = 1e-19\n", "extra pair terms"),
        ("[charge]\ndc_resistivity_ohm_m = 5710.5\n", "charges"),
        ("rolling = \"epsd\"\n", "EPSD"),
    ] {
        let (contact, rest) = if extra.starts_with("[charge]") {
            ("", extra)
        } else {
            (extra, "")
        };
        let scn = scenario(&dir, &atoms, "1 0 0 0 0 0 0\n", 10, -9.81, contact);
        let mut text = std::fs::read_to_string(&scn).unwrap();
        text.push_str(rest);
        if needle == "EPSD" {
            text = text.replace("rolling_friction = 0.0", "rolling_friction = 0.1");
        }
        std::fs::write(&scn, text).unwrap();
        let deck = dir.join("deck");
        dem_export_refuses(&scn, "lammps", &deck, "cannot export to LAMMPS", needle);
    }
}

/// A bent, asymmetric three-sphere clump (unequal, overlapping members), tilted, thrown onto
/// the plate with friction: exported as a LAMMPS rigid body (`fix rigid/small` with this
/// engine's mass, centre and inertia), it leaves the bounce with the same centre-of-mass
/// velocity and angular velocity within 1 % (members damped with the body's mass, LAMMPS'
/// convention, `clump_mass = "body"`).
#[test]
fn a_tilted_clump_bounces_with_the_same_velocity_and_spin_in_lammps() {
    use dem::powder::clump::{ClumpTemplate, Sphere};
    use dem::prelude::*;
    use dem::rigid::contact_mass::ClumpMass;
    use dem::rigid::quat::Quat;

    let dir = common::fresh_scratch("dem-export-clump");
    let sphere = |c: [f64; 3], r: f64| Sphere {
        centre: c,
        radius: r,
    };
    let t = ClumpTemplate::new(
        &[
            sphere([0.0, 0.0, 0.0], R),
            sphere([70e-6, 0.0, 0.0], 0.7 * R),
            sphere([-20e-6, 60e-6, 10e-6], 0.8 * R),
        ],
        7970.0,
    )
    .unwrap();
    let mut b = WorldBuilder::new(Domain {
        lo: [-2e-3; 3],
        hi: [2e-3; 3],
        periodic: [false; 3],
    });
    let ball = b.material(Material::new("ball", 7970.0, 193e9, 0.265).softened(193e6));
    let plate = b.material(Material::new("plate", 8060.0, 203e9, 0.275).softened(203e6));
    b.default_pair(PairProps {
        restitution: 0.5,
        sliding_friction: 0.3,
        rolling_friction: 0.0,
        surface_energy: 0.0,
    });
    b.model(ContactModel {
        rolling: RollingLaw::Off,
        cohesion: false,
        twisting: false,
        clump_mass: ClumpMass::Body,
        ..ContactModel::default()
    });
    b.gravity([0.0, 0.0, -9.81]);
    b.dt(Some(2e-8));
    let q = Quat::from_axis_angle([1.0, 1.0, 0.0], 35f64.to_radians());
    let lowest = t
        .world_spheres([0.0; 3], q)
        .map(|s| s.centre[2] - s.radius)
        .fold(f64::MAX, f64::min);
    let c = b.clump_with(
        ball,
        [0.0, 0.0, -lowest + 0.5e-6],
        q,
        [0.05, 0.02, -0.2],
        [300.0, -200.0, 100.0],
        &t,
    );
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], plate));
    let mut w = b.build().unwrap();
    let steps = 4000;
    let deck = dem::export::lammps_deck(
        &w,
        dem::export::DeckOptions {
            steps,
            dump_every: 0,
            thermo_every: 1000,
        },
    )
    .unwrap();
    let bodies = deck
        .bodies
        .as_deref()
        .expect("a deck with clumps has bodies.txt");
    for needle in [
        "fix clumpmol all property/atom mol ghost yes",
        "rigid/small molecule infile bodies.txt",
        "neigh_modify exclude molecule/intra members",
        "fix integrate free nve/sphere",
    ] {
        assert!(deck.input.contains(needle), "the deck lacks `{needle}`");
    }
    for (name, text) in [
        ("in.tribospread", &deck.input),
        ("particles.data", &deck.data),
        ("run.sh", &deck.run_sh),
        (dem::export::BODIES_FILE, &bodies.to_string()),
    ] {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let before = w.clumps.state[c];
    let mut touched = false;
    for _ in 0..steps {
        w.step().unwrap();
        touched |= w.stats.wall_contacts > 0;
    }
    assert!(touched, "the clump reached the plate");
    assert_eq!(w.stats.wall_contacts, 0, "and left it within the run");
    let after = w.clumps.state[c];
    let ours_v = after.velocity;
    let ours_w = after.angular_velocity();
    // the bounce changed both (friction turns it)
    assert!(ours_v[2] > 0.0, "rebounds: {ours_v:?}");
    let dw: f64 = (0..3)
        .map(|k| (ours_w[k] - before.angular_velocity()[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(dw > 100.0, "the spin changes by {dw} rad/s");
    if !run_lammps(&dir) {
        return;
    }
    // the last entry of bodies.final: id mol mass x y z vx vy vz wx wy wz
    let text = std::fs::read_to_string(dir.join(dem::export::BODIES_FINAL)).unwrap();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(last.len(), 12, "{text}");
    assert!(
        (last[2] - before.mass).abs() < 1e-12 * before.mass,
        "LAMMPS takes the body mass from bodies.txt: {} vs {}",
        last[2],
        before.mass
    );
    let (lv, lw) = ([last[6], last[7], last[8]], [last[9], last[10], last[11]]);
    let dist = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
    let norm = |a: [f64; 3]| dist(a, [0.0; 3]);
    assert!(
        dist(lv, ours_v) < 0.01 * norm(ours_v),
        "velocity after the bounce: LAMMPS {lv:?}, this engine {ours_v:?}"
    );
    assert!(
        dist(lw, ours_w) < 0.01 * norm(ours_w),
        "angular velocity after the bounce: LAMMPS {lw:?}, this engine {ours_w:?}"
    );
}

/// A sphere thrown obliquely and spinning onto the cohesive plate: sliding and sticking in the
/// Mindlin spring, it leaves with the same velocity in LAMMPS within 0.2 % (the Coulomb limit
/// without the dashpot and k_t = 8 G* a, as the mapping writes them; with `hertz/material` and
/// `mindlin NULL` the tangential velocity differed by 0.6 %, without cohesion by 3 %).
#[test]
fn an_oblique_spinning_sphere_leaves_the_plate_with_the_same_velocity_in_lammps() {
    let dir = common::fresh_scratch("dem-export-oblique");
    let atoms = format!("1 1 {} 7970 0 0 {}\n", 2.0 * R, R + 0.5e-6);
    let scn = scenario(
        &dir,
        &atoms,
        "1 0.05 0.02 -0.2 300 -200 100\n",
        4000,
        -9.81,
        PLATE,
    );
    let (mine, lammps) = both(&dir, &scn);
    let v = mine[0].2;
    // friction took part: the tangential velocity fell, the sphere rebounded
    assert!(v[0] < 0.045 && v[0] > 0.0 && v[2] > 0.0, "{v:?}");
    if let Some(l) = lammps {
        let lv = l[0].2;
        let d: f64 = (0..3).map(|k| (lv[k] - v[k]).powi(2)).sum::<f64>().sqrt();
        let n: f64 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(
            d < 0.002 * n,
            "velocity after the bounce: LAMMPS {lv:?}, this engine {v:?}"
        );
    }
}
