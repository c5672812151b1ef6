//! `tribospread spread --export lammps` and `tribospread measure`: a run measured from its own
//! dumps gives its own measurements to the last digit; the exported deck of a small sphere
//! spreading set-up runs in LAMMPS (`lmp`) and `measure` reads its dumps; what LAMMPS cannot
//! express is refused naming the scenario key.
//!
//! Without `lmp` on the PATH the LAMMPS test fails, saying so, unless TRIBOSPREAD_NO_LAMMPS=1
//! (CI installs the Debian package `lammps`).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::peer::{export_spread, s, spread_export_refuses};
use common::{bin, fails_with, json, num, stdout_ok};

/// The example scenario: 200 PREP spheres, a gate, 0.6 mm of travel.
fn tiny() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/spread/scenarios/tiny_spheres.toml"
    ))
}

/// Runs the exported deck in `deck` with LAMMPS on one rank (`run.sh`); false when `lmp` is
/// missing and TRIBOSPREAD_NO_LAMMPS=1 says to skip (printed), a failure otherwise.
fn run_lammps(deck: &Path) -> bool {
    if Command::new("lmp").arg("-h").output().is_err() {
        let reason = "`lmp` is not on the PATH (Debian package `lammps`)";
        if std::env::var("TRIBOSPREAD_NO_LAMMPS").as_deref() == Ok("1") {
            println!("SKIPPED the LAMMPS run (TRIBOSPREAD_NO_LAMMPS=1): {reason}");
            return false;
        }
        panic!("{reason}; set TRIBOSPREAD_NO_LAMMPS=1 to run without LAMMPS");
    }
    common::peer::run_deck(deck, "LAMMPS");
    true
}

/// The summary less what depends on the process, not the run (wall time, the measure command's
/// own keys).
fn comparable(mut v: serde_json::Value) -> serde_json::Value {
    let o = v.as_object_mut().unwrap();
    for k in ["wall_time_s", "measured_from", "unavailable"] {
        o.remove(k);
    }
    v
}

#[test]
fn measure_on_a_runs_own_dumps_gives_its_measurements_to_the_last_digit() {
    let dir = common::fresh_scratch("spread-export-ours");
    let out = dir.join("ours");
    let ran = json(&[
        "spread",
        "--scenario",
        s(&tiny()),
        "--out",
        s(&out),
        "--dumps",
        "--json",
    ]);
    for f in ["dump.settled", "dump.spread", "dump.pairs", "dump.final"] {
        assert!(out.join(f).is_file(), "{f} written");
    }
    let measured = json(&["measure", s(&out), "--scenario", s(&tiny()), "--json"]);
    assert_eq!(
        measured["unavailable"],
        serde_json::json!([]),
        "every observable comes from the dumps"
    );
    // the run spread powder: a bed, contacts in front of the blade, mass through the gap
    assert!(
        num(&ran["mass_balance"], "bed") > 0.0,
        "{}",
        ran["mass_balance"]
    );
    assert!(num(&ran, "fc90_uN") > 0.0);
    for key in [
        "packing_density_pct",
        "sa_um",
        "mass_flow_mean_ug",
        "fc90_uN",
        "contact_force_mean_uN",
        "settled_pile_angle_deg",
    ] {
        assert_eq!(measured[key], ran[key], "{key}");
    }
    assert_eq!(measured["mass_balance"], ran["mass_balance"]);
    assert_eq!(comparable(measured), comparable(ran), "the whole summary");

    // the dumps of another insertion (another seed) are refused
    fails_with(
        &["measure", s(&out), "--scenario", s(&tiny()), "--seed", "8"],
        &["dump.settled", "another scenario or seed"],
    );

    // a truncated dump: one line naming the file and line
    let text = std::fs::read_to_string(out.join("dump.final")).unwrap();
    let cut: Vec<&str> = text.lines().collect();
    std::fs::write(out.join("dump.final"), cut[..cut.len() - 3].join("\n")).unwrap();
    fails_with(
        &["measure", s(&out), "--scenario", s(&tiny())],
        &["dump.final:", "the file ends"],
    );
    std::fs::remove_file(out.join("dump.final")).unwrap();
    fails_with(
        &["measure", s(&out), "--scenario", s(&tiny())],
        &["dump.final", "missing"],
    );
}

#[test]
fn a_killed_run_resumed_with_dumps_measures_as_the_uninterrupted_one() {
    // the killed run wrote snapshots past its checkpoint; the resumed one writes them again, and
    // the reader keeps the later copy of every step
    let dir = common::fresh_scratch("spread-export-resume");
    let (full, cut) = (dir.join("full"), dir.join("cut"));
    let t0 = Instant::now();
    stdout_ok(&[
        "spread",
        "--scenario",
        s(&tiny()),
        "--out",
        s(&full),
        "--dumps",
        "--checkpoint-every",
        "0",
    ]);
    let t_full = t0.elapsed();
    let mut child = bin()
        .args([
            "spread",
            "--scenario",
            s(&tiny()),
            "--out",
            s(&cut),
            "--dumps",
            "--checkpoint-every",
            "0.1",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let ck = cut.join("spread.checkpoint");
    let t1 = Instant::now();
    loop {
        std::thread::sleep(Duration::from_millis(20));
        if ck.exists() && cut.join("dump.spread").exists() && t1.elapsed() > t_full * 2 / 3 {
            break;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it could be killed with a checkpoint");
        }
    }
    child.kill().unwrap();
    let _ = child.wait();
    assert!(!cut.join("dump.final").exists(), "killed before the end");
    stdout_ok(&[
        "spread",
        "--scenario",
        s(&tiny()),
        "--out",
        s(&cut),
        "--dumps",
        "--resume",
    ]);
    let m = |d: &Path| json(&["measure", s(d), "--scenario", s(&tiny()), "--json"]);
    let (a, b) = (comparable(m(&full)), comparable(m(&cut)));
    assert!(num(&a, "packing_density_pct") > 0.0);
    assert_eq!(
        a, b,
        "the resumed run's dumps measure as the uninterrupted run's"
    );
}

#[test]
fn the_exported_deck_runs_in_lammps_and_measure_reads_its_dumps() {
    let dir = common::fresh_scratch("spread-export-lammps");
    let deck = dir.join("deck");
    export_spread(
        &tiny(),
        "lammps",
        &deck,
        &[
            "read_data particles.data",
            "region blade_moving block",
            "move v_bladex NULL NULL",
            "unfix gate1t1",
            "dump_modify spread sort id time yes format float %.17g every v_dumpnext",
            "compute pf all pair/local dist force fx fy fz p1 p2 p3",
            "write_dump all custom dump.final",
        ],
    );
    assert!(std::fs::read_to_string(deck.join("run.sh"))
        .unwrap()
        .contains("mpirun -np"));
    if !run_lammps(&deck) {
        return;
    }
    let m = json(&["measure", s(&deck), "--scenario", s(&tiny()), "--json"]);
    assert_eq!(m["unavailable"], serde_json::json!([]));
    let mb = &m["mass_balance"];
    assert_eq!(num(mb, "inserted"), 200.0);
    assert_eq!(
        num(mb, "bed") + num(mb, "pile") + num(mb, "lost"),
        200.0,
        "{mb}"
    );
    assert_eq!(num(mb, "lost"), 0.0, "LAMMPS keeps every sphere: {mb}");
    assert!(num(mb, "bed") > 0.0, "LAMMPS spread a bed: {mb}");
    let packing = num(&m, "packing_density_pct");
    assert!(packing > 0.0 && packing < 74.05, "packing {packing} %");
    assert!(
        num(&m, "fc90_uN") > 0.0,
        "contact forces read from dump.pairs"
    );
    assert!(num(&m["definitions"], "mass_flow_bins") >= 1.0);
}

#[test]
fn export_refuses_what_lammps_cannot_express_naming_the_key() {
    let dir = common::fresh_scratch("spread-export-refuse");
    let base = std::fs::read_to_string(tiny()).unwrap();
    spread_export_refuses(
        &dir,
        &base,
        "lammps",
        "cannot export to LAMMPS",
        &[
            (
                ("[powder]\n", "electrostatics = \"on\"\n[powder]\n"),
                "'electrostatics'",
            ),
            (
                (
                    "[powder]\n",
                    "[capillary]\nrelative_humidity = 0.4\n[powder]\n",
                ),
                "'capillary.relative_humidity'",
            ),
            (
                (
                    "[powder]\n",
                    "[powder]\ncohesion = \"sjkr\"\ncohesion_energy_density_j_m3 = 1e5\n",
                ),
                "'powder.cohesion'",
            ),
            (
                ("rolling_friction = 0.0", "rolling_friction = 0.12"),
                "'powder.rolling_friction'",
            ),
            (
                ("shape = \"spheres\"", "shape = \"prep\""),
                "'powder.clump_mass'",
            ),
            (
                ("[domain]\n", "[domain]\nlocal_damping = 0.03\n"),
                "'domain.local_damping'",
            ),
        ],
    );
    // rolling friction exports with the sds law, its spring and dashpot written as given
    let sds = base.replacen(
        "rolling_friction = 0.0",
        "rolling_friction = 0.12\nrolling_law = \"sds\"\nrolling_stiffness_n_m = 0.5\nrolling_damping_n_s_m = 1e-7",
        1,
    );
    let scn = dir.join("sds.toml");
    std::fs::write(&scn, sds).unwrap();
    stdout_ok(&[
        "spread",
        "--scenario",
        s(&scn),
        "--export",
        "lammps",
        s(&dir.join("sds")),
    ]);
    let input = std::fs::read_to_string(dir.join("sds").join("in.tribospread")).unwrap();
    assert!(
        input.contains(
            "rolling sds 5.00000000000000000e-1 9.99999999999999955e-8 1.19999999999999996e-1"
        ),
        "the deck's rolling law: {}",
        input
            .lines()
            .find(|l| l.starts_with("pair_coeff 1 1"))
            .unwrap_or("")
    );
    // a preset exports through the same checks: GA's rolling friction is refused by key
    fails_with(
        &[
            "spread",
            "--preset",
            "ga",
            "--export",
            "lammps",
            s(&dir.join("deck")),
        ],
        &["cannot export to LAMMPS", "'powder.rolling_friction'"],
    );
    fails_with(
        &[
            "spread",
            "--scenario",
            s(&tiny()),
            "--export",
            "gromacs",
            s(&dir.join("deck")),
        ],
        &["--export gromacs", "lammps", "liggghts"],
    );
}

/// The example scenario with clumps: 150 GA bodies, members damped with the body's mass.
fn tiny_clumps() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/spread/scenarios/tiny_clumps.toml"
    ))
}

#[test]
fn clumps_export_as_rigid_bodies_and_measure_counts_bodies_as_the_run() {
    let dir = common::fresh_scratch("spread-export-clumps");
    // our own run: the dumps give each sphere's clump, and measure gives the run's numbers
    let out = dir.join("ours");
    let ran = json(&[
        "spread",
        "--scenario",
        s(&tiny_clumps()),
        "--out",
        s(&out),
        "--dumps",
        "--json",
    ]);
    let head = std::fs::read_to_string(out.join("dump.final")).unwrap();
    assert!(
        head.contains("ITEM: ATOMS id type radius mass x y z vx vy vz mol"),
        "the dumps carry the clump of each sphere"
    );
    let measured = json(&[
        "measure",
        s(&out),
        "--scenario",
        s(&tiny_clumps()),
        "--json",
    ]);
    assert!(
        num(&ran["bed_orientation"], "multi_sphere_bodies") > 0.0,
        "clumps in the bed: {}",
        ran["bed_orientation"]
    );
    assert_eq!(comparable(measured), comparable(ran), "the whole summary");
    // dumps without the clump column are refused for a set-up with clumps
    let cut = dir.join("cut");
    std::fs::create_dir_all(&cut).unwrap();
    for f in ["dump.settled", "dump.spread", "dump.pairs", "dump.final"] {
        let t = std::fs::read_to_string(out.join(f)).unwrap();
        let t = t.replace(" mol\n", "\n");
        let t: String = if f == "dump.pairs" {
            t
        } else {
            t.lines()
                .map(|l| {
                    let w: Vec<&str> = l.split_whitespace().collect();
                    if w.len() == 11 && !l.starts_with("ITEM") {
                        w[..10].join(" ")
                    } else {
                        l.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n")
                + "\n"
        };
        std::fs::write(cut.join(f), t).unwrap();
    }
    fails_with(
        &["measure", s(&cut), "--scenario", s(&tiny_clumps())],
        &["dump.settled", "column `mol`"],
    );

    // the exported deck: rigid bodies, and LAMMPS keeps every body whole
    let deck = dir.join("deck");
    export_spread(
        &tiny_clumps(),
        "lammps",
        &deck,
        &[
            "read_data particles.data fix clumpmol NULL Molecules",
            "fix clumps members rigid/small molecule infile bodies.txt",
            "dump spread all custom 1 dump.spread id type radius mass x y z vx vy vz mol",
        ],
    );
    let bodies = std::fs::read_to_string(deck.join("bodies.txt")).unwrap();
    let n_clumps: usize = bodies
        .lines()
        .find(|l| !l.starts_with('#'))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert!(n_clumps > 0 && n_clumps <= 150, "{n_clumps} clumps");
    if !run_lammps(&deck) {
        return;
    }
    let m = json(&[
        "measure",
        s(&deck),
        "--scenario",
        s(&tiny_clumps()),
        "--json",
    ]);
    assert_eq!(m["unavailable"], serde_json::json!([]));
    let mb = &m["mass_balance"];
    assert_eq!(num(mb, "inserted"), 150.0);
    assert_eq!(
        num(mb, "bed") + num(mb, "pile") + num(mb, "lost"),
        150.0,
        "bodies, not spheres: {mb}"
    );
    assert_eq!(num(mb, "lost"), 0.0, "LAMMPS keeps every body: {mb}");
    assert!(num(mb, "bed") > 0.0, "LAMMPS spread a bed: {mb}");
    assert!(
        num(&m["bed_orientation"], "multi_sphere_bodies") > 0.0,
        "the bed's clumps are counted as bodies: {}",
        m["bed_orientation"]
    );
}
