//! Spreading set-ups written in one scenario file: a temporary gate holding the heap and removed
//! mid-run (it acts before its removal and not after; a checkpoint before the removal resumes
//! bit-identically across it), the blade's start time, particles read from a LAMMPS data file,
//! a size CSV, the cohesion law and each wall pair's own cohesion and bridges, the particle data
//! file at the end of each phase, and the refusals: a changed key on resume, an unknown key, a
//! bad particle file (one line, exit 2).

use std::path::{Path, PathBuf};

use serde_json::Value;
use tribospread::spread::run::{insertion, set_up};
use tribospread::spread::{
    data_files, report, run_with, CheckpointPlan, Phase, RunOptions, SpreadSpec,
};

mod common;
use common::{fails_with, stdout_ok};

/// Blade front face at the start: the rear face 0.5 mm plus the default 0.5 mm thickness (m).
const X_FRONT: f64 = 1.0e-3;
/// The gate plane x (m): 0.1 mm ahead of the insertion box (0.5 mm long), beyond the largest
/// radius, so that no sphere touches it when it is rained in.
const X_GATE: f64 = X_FRONT + 0.6e-3;
/// Gate removal (s), after the rained heap has landed.
const T_OFF: f64 = 0.012;
/// Blade start (s).
const T_BLADE: f64 = 0.018;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A heap of 200 spheres behind a glass gate removed at `T_OFF`, the blade starting at
/// `T_BLADE` for 0.4 mm.
fn gate_scenario(dir: &Path) -> PathBuf {
    write(
        dir,
        "gate.toml",
        &format!(
            "preset = \"prep\"\nseed = 3\n[powder]\nshape = \"spheres\"\n\
             [process]\nblade_start_s = {T_BLADE}\n\
             [[process.gates]]\nname = \"heap gate\"\npoint_m = [{X_GATE}, 0.0, 0.0]\n\
             normal = [-1.0, 0.0, 0.0]\nmaterial = \"glass\"\nactive_s = [0.0, {T_OFF}]\n\
             [domain]\nwidth_m = 0.4e-3\ntravel_m = 0.4e-3\npile_particles = 200\n\
             pile_length_m = 0.5e-3\npile_height_m = 0.6e-3\nmin_diameter_m = 50e-6\n\
             frames = 2\nsample_interval_s = 2e-4\n[measure]\nmass_flow_bin_s = 1e-3\n"
        ),
    )
}

/// The summary without the timings.
fn measurements(mut v: Value) -> Value {
    fn strip(v: &mut Value) {
        if let Some(o) = v.as_object_mut() {
            o.retain(|k, _| k != "wall_time_s" && !k.ends_with("_stage_s"));
            o.values_mut().for_each(strip);
        }
    }
    strip(&mut v);
    v
}

/// Spheres whose centre is past the gate plane, and the largest x + r (m).
fn past_gate(w: &dem::prelude::World) -> (usize, f64) {
    let s = &w.spheres;
    let n = s.x.iter().filter(|x| x[0] > X_GATE).count();
    let front = (0..s.len())
        .map(|i| s.x[i][0] + s.radius[i])
        .fold(f64::NEG_INFINITY, f64::max);
    (n, front)
}

#[test]
fn a_gate_holds_the_heap_until_its_removal_and_a_resume_across_it_is_bit_identical() {
    let d = common::fresh_scratch("spread-scenario-gate");
    let spec = SpreadSpec::from_file(&gate_scenario(&d)).unwrap();
    assert_eq!(spec.geometry().settle_time_s, T_BLADE);
    let plan = CheckpointPlan {
        path: d.join("spread.checkpoint"),
        every_wall_s: f64::INFINITY,
        resume: false,
    };
    let opts = RunOptions {
        checkpoint: Some(plan.clone()),
        ..RunOptions::default()
    };
    let mut st = set_up(&spec, insertion(&spec).unwrap(), &opts).unwrap();
    assert_eq!(
        st.world.walls.len(),
        5,
        "plate, blade, two glass sides, the gate"
    );
    let dt = st.layout.dt;
    // up to just before the removal: the gate holds every sphere behind it
    let k_before = (T_OFF / dt).floor() as u64 - 1;
    let mut front_max = f64::NEG_INFINITY;
    for k in (200..=k_before).step_by(200).chain([k_before]) {
        st.advance(Phase::Settle, k, &mut |_| {}).unwrap();
        let (n, front) = past_gate(&st.world);
        assert_eq!(n, 0, "{n} spheres past the gate at t = {} s", st.world.time);
        front_max = front_max.max(front);
    }
    assert!(
        front_max < X_GATE + 5e-6,
        "a sphere reaches {front_max} m, beyond the gate at {X_GATE} m"
    );
    // the heap leans on the gate: some sphere within 10 um of it
    assert!(
        front_max > X_GATE - 20e-6,
        "nothing leans on the gate: {front_max}"
    );
    let dem::walls::WallShape::Plane(gate) = &st.world.walls[4].shape else {
        panic!("wall 4 is not the gate plane");
    };
    assert_eq!(gate.point[0], X_GATE);
    // the checkpoint before the removal
    st.checkpoint(Phase::Settle, k_before).unwrap();
    assert!(plan.path.exists());
    // after the removal, up to the blade's start (the blade still closes the gap behind the
    // heap): spheres cross the gate's plane
    st.settle(&mut |_| {}).unwrap();
    let (n, _) = past_gate(&st.world);
    assert!(
        n >= 5,
        "only {n} spheres past the removed gate at t = {} s",
        st.world.time
    );
    assert!(st.blade_log.started_s.is_none());
    st.spread(&mut |_| {}).unwrap();
    let started = st.blade_log.started_s.unwrap();
    assert!(
        started >= T_BLADE && started < T_BLADE + dt,
        "blade started at {started} s"
    );
    st.relax(&mut |_| {}).unwrap();
    let m = st.measure(&mut |_| {}).unwrap();
    let (full, _) = st.report(m);
    assert!(full
        .softening
        .iter()
        .any(|s| s.contains("heap gate") && s.contains("0.012")));
    let a = measurements(report::summary(&full));
    assert_eq!(a["mass_balance"]["inserted"], 200);

    // resumed from the checkpoint before the removal: the same result, bit for bit
    let resumed = RunOptions {
        checkpoint: Some(CheckpointPlan {
            resume: true,
            ..plan
        }),
        ..RunOptions::default()
    };
    let (again, _) = run_with(&spec, &resumed, &mut |_| {}).unwrap();
    assert_eq!(a, measurements(report::summary(&again)));
    assert_eq!(full.series, again.series, "time series differ after resume");
    assert_eq!(full.mass_flow_series, again.mass_flow_series);
}

/// A small scenario (60 spheres, 4 ms settling, 0.4 mm travel) for the resume refusals.
fn tiny(dir: &Path, name: &str, extra: &str) -> PathBuf {
    write(
        dir,
        name,
        &format!(
            "preset = \"prep\"\nseed = 4\n{extra}[powder]\nshape = \"spheres\"\n[domain]\n\
             pile_particles = 60\ntravel_m = 0.4e-3\npile_length_m = 0.6e-3\n\
             pile_height_m = 0.6e-3\nsettle_time_s = 0.004\nframes = 2\n\
             [measure]\nmass_flow_bin_s = 1e-3\nsubwindows = {}\n",
            if extra.contains("subwindows") { 2 } else { 4 }
        ),
    )
}

/// A checkpoint of `scn` after 50 settle steps in `out/spread.checkpoint`.
fn checkpoint_of(scn: &Path, out: &Path) {
    std::fs::create_dir_all(out).unwrap();
    let spec = SpreadSpec::from_file(scn).unwrap();
    let opts = RunOptions {
        checkpoint: Some(CheckpointPlan {
            path: out.join("spread.checkpoint"),
            every_wall_s: f64::INFINITY,
            resume: false,
        }),
        ..RunOptions::default()
    };
    let mut st = set_up(&spec, insertion(&spec).unwrap(), &opts).unwrap();
    st.advance(Phase::Settle, 50, &mut |_| {}).unwrap();
    st.checkpoint(Phase::Settle, 50).unwrap();
}

#[test]
fn resume_refuses_a_changed_key_naming_it_and_applies_a_changeable_one() {
    let d = common::fresh_scratch("spread-scenario-resume");
    let scn = tiny(&d, "a.toml", "");
    let out = d.join("out");
    checkpoint_of(&scn, &out);
    let o = out.to_str().unwrap();
    // the gap differs: refused, naming the key and both values
    let gap = write(
        &d,
        "gap.toml",
        &std::fs::read_to_string(&scn)
            .unwrap()
            .replace("[domain]", "[process]\ngap_m = 200e-6\n[domain]"),
    );
    fails_with(
        &[
            "spread",
            "--scenario",
            gap.to_str().unwrap(),
            "--out",
            o,
            "--resume",
        ],
        &[
            "spread.checkpoint",
            "key 'process.gap_m'",
            "0.0003",
            "0.0002",
        ],
    );
    // a flag is a key too
    fails_with(
        &[
            "spread",
            "--scenario",
            scn.to_str().unwrap(),
            "--out",
            o,
            "--resume",
            "--seed",
            "9",
        ],
        &["spread.checkpoint", "key 'seed'"],
    );
    // a measure-phase key may change: the run goes on with it and says so
    let sub = tiny(&d, "sub.toml", "# subwindows\n");
    let run = common::run(&[
        "spread",
        "--scenario",
        sub.to_str().unwrap(),
        "--out",
        o,
        "--resume",
        "--json",
    ]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{err}");
    assert!(
        err.contains("resuming with changed keys: measure.subwindows: 4 -> 2"),
        "{err}"
    );
    let v: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["definitions"]["packing_subwindows"], 2);
}

#[test]
fn particles_from_a_data_file_are_the_pile() {
    let d = common::fresh_scratch("spread-scenario-particles");
    let spec0 = SpreadSpec::preset("prep").unwrap();
    let rho = spec0.powder.density_kg_m3;
    // a 4 x 3 x 3 lattice of 60 um spheres in front of the blade, inside the 0.5 mm width
    let mut atoms = Vec::new();
    for i in 0..4 {
        for j in 0..3 {
            for k in 0..3 {
                atoms.push(dem::lammps_data::DataAtom {
                    id: atoms.len() as u64 + 1,
                    kind: 1,
                    radius: 30e-6 + 1e-6 * (i + j + k) as f64,
                    density: rho,
                    x: [
                        X_FRONT + 0.1e-3 + 80e-6 * i as f64,
                        0.1e-3 + 120e-6 * j as f64,
                        40e-6 + 80e-6 * k as f64,
                    ],
                    v: [0.0, 0.0, -0.01 * k as f64],
                    omega: [0.0; 3],
                });
            }
        }
    }
    std::fs::create_dir_all(d.join("piles")).unwrap();
    dem::lammps_data::write(
        &d.join("piles/lattice.data"),
        [0.0; 3],
        [3e-3, 0.5e-3, 1e-3],
        &atoms,
    )
    .unwrap();
    // the path is relative to the scenario file's folder
    let scn = write(
        &d,
        "file.toml",
        "preset = \"prep\"\n[powder]\nparticles = \"piles/lattice.data\"\n[domain]\ntravel_m = 0.4e-3\n",
    );
    let spec = SpreadSpec::from_file(&scn).unwrap();
    let pile = insertion(&spec).unwrap();
    assert_eq!(pile.atoms.len(), 36);
    let st = set_up(&spec, pile, &RunOptions::default()).unwrap();
    let s = &st.world.spheres;
    assert_eq!(s.len(), 36);
    assert_eq!(st.inserted.bodies, 36);
    for a in &atoms {
        let i =
            s.x.iter()
                .position(|x| *x == a.x)
                .unwrap_or_else(|| panic!("atom {} at {:?} is not in the world", a.id, a.x));
        assert_eq!(s.radius[i], a.radius);
        assert_eq!(s.v[i], a.v);
        let m = rho * 4.0 / 3.0 * std::f64::consts::PI * a.radius.powi(3);
        assert!((s.mass[i] - m).abs() < 1e-12 * m);
    }
    assert!(st.inserted.size_source.contains("36 spheres read"));

    // a bad file: one line naming the file, the line and the problem, exit 2
    let text = std::fs::read_to_string(d.join("piles/lattice.data")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let first_atom = lines
        .iter()
        .position(|l| l.trim_start().starts_with("1 1 "))
        .expect("the first atom line");
    lines[first_atom] = "1 1 6e-5 x 0.0011 0.0001 0.00004".into();
    std::fs::write(d.join("piles/bad.data"), lines.join("\n")).unwrap();
    let bad = write(
        &d,
        "bad.toml",
        "preset = \"prep\"\n[powder]\nparticles = \"piles/bad.data\"\n",
    );
    fails_with(
        &["spread", "--scenario", bad.to_str().unwrap()],
        &[
            "bad.data",
            &format!("line {}", first_atom + 1),
            "not a number",
        ],
    );
    // a sphere behind the blade's front face
    let mut behind = atoms.clone();
    behind[5].x[0] = 0.7e-3;
    dem::lammps_data::write(
        &d.join("piles/behind.data"),
        [0.0; 3],
        [3e-3, 0.5e-3, 1e-3],
        &behind,
    )
    .unwrap();
    let scn = write(
        &d,
        "behind.toml",
        "preset = \"prep\"\n[powder]\nparticles = \"piles/behind.data\"\n",
    );
    fails_with(
        &["spread", "--scenario", scn.to_str().unwrap()],
        &["behind.data", "atom 6", "blade's front face"],
    );
    // a missing file is named with the key
    let scn = write(&d, "missing.toml", "[powder]\nparticles = \"nope.data\"\n");
    fails_with(
        &["spread", "--scenario", scn.to_str().unwrap()],
        &["missing.toml", "powder.particles", "nope.data"],
    );
}

#[test]
fn a_size_csv_gives_the_diameters() {
    let d = common::fresh_scratch("spread-scenario-size");
    write(
        &d,
        "psd.csv",
        "diameter_m, cumulative volume fraction\n50e-6, 0\n60e-6, 0.5\n70e-6, 1\n",
    );
    let scn = write(
        &d,
        "size.toml",
        "preset = \"prep\"\n[powder]\nsize = \"psd.csv\"\nshape = \"spheres\"\n[domain]\n\
         pile_particles = 80\nmin_diameter_m = 40e-6\n",
    );
    let spec = SpreadSpec::from_file(&scn).unwrap();
    let pile = insertion(&spec).unwrap();
    let r: Vec<f64> = pile.insertion.spheres.iter().map(|s| s.radius).collect();
    assert_eq!(r.len(), 80);
    assert!(r
        .iter()
        .all(|&r| (25e-6 - 1e-12..=35e-6 + 1e-12).contains(&r)));
    assert!(r.iter().any(|&r| r < 30e-6) && r.iter().any(|&r| r > 30e-6));
    assert!(pile.size_source.contains("psd.csv"), "{}", pile.size_source);
    // a bad row: the file and line named, exit 2
    write(&d, "bad.csv", "diameter_m, cum\n50e-6, 0\n60e-6; x\n");
    let bad = write(&d, "bad.toml", "[powder]\nsize = \"bad.csv\"\n");
    fails_with(
        &["spread", "--scenario", bad.to_str().unwrap()],
        &["bad.csv", "line 3"],
    );
}

#[test]
fn the_cohesion_law_reaches_every_pair() {
    let d = common::fresh_scratch("spread-scenario-cohesion");
    let scn = tiny(&d, "sjkr.toml", "");
    let text = std::fs::read_to_string(&scn).unwrap().replace(
        "shape = \"spheres\"\n",
        "shape = \"spheres\"\ncohesion = \"sjkr\"\ncohesion_energy_density_j_m3 = 2e5\n",
    );
    let spec = SpreadSpec::from_toml(&text, "sjkr.toml").unwrap();
    let st = set_up(&spec, insertion(&spec).unwrap(), &RunOptions::default()).unwrap();
    let sj = st.world.model.extra.sjkr.as_ref().expect("the SJKR term");
    assert_eq!(sj.energy_density_j_per_m3, 2e5);
    let dmt = SpreadSpec::from_toml(
        &text.replace(
            "cohesion = \"sjkr\"\ncohesion_energy_density_j_m3 = 2e5\n",
            "",
        ),
        "dmt.toml",
    )
    .unwrap();
    let st_dmt = set_up(&dmt, insertion(&dmt).unwrap(), &RunOptions::default()).unwrap();
    assert!(st_dmt.world.model.extra.sjkr.is_none() && st_dmt.world.model.cohesion);
    let off = SpreadSpec::from_toml(
        &text.replace(
            "cohesion = \"sjkr\"\ncohesion_energy_density_j_m3 = 2e5\n",
            "cohesion = \"off\"\n",
        ),
        "off.toml",
    )
    .unwrap();
    let st_off = set_up(&off, insertion(&off).unwrap(), &RunOptions::default()).unwrap();
    assert!(!st_off.world.model.cohesion && st_off.world.model.extra.sjkr.is_none());
    // sjkr without its energy density, or an energy density without sjkr, is refused
    for (t, key) in [
        (
            "[powder]\ncohesion = \"sjkr\"\n",
            "powder.cohesion_energy_density_j_m3",
        ),
        (
            "[powder]\ncohesion_energy_density_j_m3 = 1e5\n",
            "needs powder.cohesion",
        ),
    ] {
        let e = SpreadSpec::from_toml(t, "c.toml").unwrap_err().0;
        assert!(e.starts_with("c.toml") && e.contains(key), "{e}");
    }
}

#[test]
fn unknown_and_bad_gate_keys_are_one_line_exit_2() {
    let d = common::fresh_scratch("spread-scenario-keys");
    let scn = write(
        &d,
        "typo.toml",
        "preset = \"prep\"\n[[process.gates]]\npoint_m = [0.0015, 0.0, 0.0]\nnormal = [-1.0, 0.0, 0.0]\nactiv = [0.0, 0.01]\n",
    );
    fails_with(
        &["spread", "--scenario", scn.to_str().unwrap()],
        &["typo.toml", "line 5", "activ"],
    );
    for (name, body, needle) in [
        (
            "mat.toml",
            "[[process.gates]]\npoint_m = [0.0015, 0.0, 0.0]\nnormal = [-1.0, 0.0, 0.0]\nmaterial = \"wood\"\n",
            "process.gates[1].material",
        ),
        (
            "window.toml",
            "[[process.gates]]\npoint_m = [0.0015, 0.0, 0.0]\nnormal = [-1.0, 0.0, 0.0]\nactive = [0.02, 0.01]\n",
            "process.gates[1].active_s",
        ),
        (
            "normal.toml",
            "[[process.gates]]\npoint_m = [0.0015, 0.0, 0.0]\nnormal = [0.0, 0.0, 0.0]\n",
            "process.gates[1].normal",
        ),
        (
            "start.toml",
            "[process]\nblade_start_s = 0.01\n[domain]\nsettle_time_s = 0.02\n",
            "process.blade_start_s",
        ),
        (
            "sides.toml",
            "[process]\nsides = \"paper\"\n",
            "line 2",
        ),
    ] {
        let p = write(&d, name, body);
        fails_with(&["spread", "--scenario", p.to_str().unwrap()], &[name, needle]);
    }
    // open sides and the blade's stop are keys: the travel is the speed times the moving time
    let s = SpreadSpec::from_toml(
        "[process]\nsides = \"none\"\nblade_start_s = 0.01\nblade_stop_s = 0.03\n",
        "s.toml",
    )
    .unwrap();
    let g = s.geometry();
    assert_eq!(g.settle_time_s, 0.01);
    assert!((g.travel_m - 0.05 * 0.02).abs() < 1e-15);
    // the scenario with gates round-trips through its file form
    let s = SpreadSpec::from_file(&gate_scenario(&d)).unwrap();
    let back = SpreadSpec::from_toml(&toml::to_string(&s).unwrap(), "round trip").unwrap();
    assert_eq!(back, s);
    let _ = stdout_ok;
}

#[test]
fn open_sides_build_no_side_walls() {
    let d = common::fresh_scratch("spread-scenario-open");
    let scn = tiny(&d, "open.toml", "");
    let text = std::fs::read_to_string(&scn)
        .unwrap()
        .replace("[domain]", "[process]\nsides = \"none\"\n[domain]");
    let spec = SpreadSpec::from_toml(&text, "open.toml").unwrap();
    let st = set_up(&spec, insertion(&spec).unwrap(), &RunOptions::default()).unwrap();
    let names: Vec<&str> = st.world.walls.iter().map(|w| w.name.as_str()).collect();
    assert_eq!(names, ["plate", "blade"]);
    let w = spec.geometry().width_m;
    assert_eq!(st.layout.domain.lo[1], -w);
    assert_eq!(st.layout.domain.hi[1], 2.0 * w);
    assert!(st.layout.periodic_y.is_none());
}

#[test]
fn each_wall_pair_takes_its_own_cohesion_and_bridges() {
    let d = common::fresh_scratch("spread-scenario-pairs");
    // particle-particle DMT, the steel pairs SJKR, the glass pairs DMT at their own surface
    // energy; bridges at 20 deg between particles, at 50 deg on glass, none on steel
    let scn = tiny(
        &d,
        "pairs.toml",
        "[capillary]\nrelative_humidity = 0.4\ncontact_angle_deg = 20\n\
         contact_angle_glass_deg = 50\nbridges_steel = false\n",
    );
    let text = std::fs::read_to_string(&scn).unwrap().replace(
        "shape = \"spheres\"\n",
        "shape = \"spheres\"\ncohesion_steel = \"sjkr\"\n\
         cohesion_energy_density_steel_j_m3 = 3e5\nsurface_energy_glass_j_m2 = 2e-3\n",
    );
    let spec = SpreadSpec::from_toml(&text, "pairs.toml").unwrap();
    let st = set_up(&spec, insertion(&spec).unwrap(), &RunOptions::default()).unwrap();
    let w = &st.world;
    // the materials as the set-up builds them: powder, steel, glass
    let (pp, ps, pg) = (w.coeffs(0, 0), w.coeffs(0, 1), w.coeffs(0, 2));
    let gamma = spec.powder.surface_energy_j_m2;
    let factor = pp.cohesion_factor;
    assert!((pp.surface_energy - gamma * factor).abs() <= 1e-15 * gamma);
    assert_eq!(ps.surface_energy, 0.0, "SJKR on steel: no DMT there");
    assert!(
        (pg.surface_energy - 2e-3 * pg.cohesion_factor).abs() < 1e-15,
        "glass: its own γ, scaled: {}",
        pg.surface_energy
    );
    let sj = w.model.extra.sjkr.as_ref().expect("the SJKR term");
    assert_eq!(sj.energy_density(ps), 3e5);
    assert_eq!(sj.energy_density(pp), 0.0);
    assert_eq!(sj.energy_density(pg), 0.0);
    let cap = w
        .model
        .extra
        .capillary
        .as_ref()
        .expect("the capillary term");
    let deg = |c| cap.angle(c).map(f64::to_degrees);
    assert!((deg(pp).unwrap() - 20.0).abs() < 1e-12);
    assert!((deg(pg).unwrap() - 50.0).abs() < 1e-12);
    assert_eq!(deg(ps), None);
    // the summary names each pair's law
    let notes = st.notes();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("sjkr on the particle-steel pairs")),
        "{notes:?}"
    );
    assert!(notes
        .iter()
        .any(|n| n.contains("no capillary bridges between particles and steel")));
    // a parameter of a law the pair does not use, or a law without its parameter, is refused
    // naming the key
    for (t, key) in [
        (
            "[powder]\ncohesion_steel = \"sjkr\"\nsurface_energy_steel_j_m2 = 1e-3\ncohesion_energy_density_steel_j_m3 = 1e5\n",
            "powder.surface_energy_steel_j_m2",
        ),
        (
            "[powder]\ncohesion_energy_density_glass_j_m3 = 1e5\n",
            "powder.cohesion_energy_density_glass_j_m3",
        ),
        (
            "[powder]\ncohesion_glass = \"sjkr\"\n",
            "powder.cohesion_energy_density_glass_j_m3",
        ),
        ("[capillary]\ncontact_angle_steel_deg = 95\n", "capillary.contact_angle_steel_deg"),
    ] {
        let e = SpreadSpec::from_toml(t, "c.toml").unwrap_err().0;
        assert!(e.starts_with("c.toml") && e.contains(key), "{e}");
    }
}

#[test]
fn each_phase_ends_in_a_data_file_that_reads_back_as_the_state() {
    let d = common::fresh_scratch("spread-scenario-data-files");
    let scn = tiny(&d, "data.toml", "");
    let spec = SpreadSpec::from_file(&scn).unwrap();
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let opts = RunOptions {
        data_dir: Some(out.clone()),
        ..RunOptions::default()
    };
    let mut st = set_up(&spec, insertion(&spec).unwrap(), &opts).unwrap();
    let same = |file: &str, w: &dem::prelude::World| {
        let f = dem::lammps_data::read(&out.join(file)).unwrap();
        assert_eq!(f.atoms.len(), w.spheres.len(), "{file}");
        for a in &f.atoms {
            let i = w.spheres.id.iter().position(|&id| id == a.id).unwrap();
            assert_eq!(a.x, w.spheres.x[i], "{file}: position of {}", a.id);
            assert_eq!(a.v, w.spheres.v[i], "{file}: velocity of {}", a.id);
            assert_eq!(a.omega, w.spheres.omega[i], "{file}: spin of {}", a.id);
            assert_eq!(a.radius, w.spheres.radius[i], "{file}: radius of {}", a.id);
        }
    };
    st.settle(&mut |_| {}).unwrap();
    same(data_files::SETTLED, &st.world);
    st.spread(&mut |_| {}).unwrap();
    same(data_files::SPREAD, &st.world);
    st.relax(&mut |_| {}).unwrap();
    st.measure(&mut |_| {}).unwrap();
    same(data_files::FINAL, &st.world);
    // the settled pile is the pile of another scenario of the same set-up
    let again = write(
        &d,
        "again.toml",
        &std::fs::read_to_string(&scn)
            .unwrap()
            .replace("pile_particles = 60\n", "")
            .replace(
                "shape = \"spheres\"\n",
                "shape = \"spheres\"\nparticles = \"out/settled.data\"\n",
            ),
    );
    let spec2 = SpreadSpec::from_file(&again).unwrap();
    let pile = insertion(&spec2).unwrap();
    let f = dem::lammps_data::read(&out.join("settled.data")).unwrap();
    assert_eq!(pile.atoms.len(), f.atoms.len());
}
