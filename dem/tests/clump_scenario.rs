//! The `[powder]` scenario table: a powder rain-inserted as spheres and clumps, run, written to
//! VTK with body ids; one-line errors naming the key.

use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tribospread_clump_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const SCENARIO: &str = r#"
kind = "powder"
steps = 200
seed = 5
[domain]
lo = [0.0, 0.0, 0.0]
hi = [1e-3, 1e-3, 1e-3]
periodic = [true, true, false]
[materials.steel]
density = 7970.0
youngs_modulus = 193e9
poisson = 0.265
sim_youngs_modulus = 193e6
[[pairs]]
a = "steel"
b = "steel"
restitution = 0.3
sliding_friction = 0.4
[powder]
preset = "ga"
material = "steel"
count = 120
lo = [0.0, 0.0, 0.0]
hi = [1e-3, 1e-3, 0.5e-3]
[[wall]]
kind = "plane"
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;

#[test]
fn a_powder_scenario_mixes_clumps_and_spheres_and_writes_body_ids() {
    let dir = scratch("ok");
    let p = dir.join("ga.toml");
    std::fs::write(&p, SCENARIO).unwrap();
    let mut s = dem::scenario::load(&p).unwrap();
    let w = &mut s.world;
    assert_eq!(w.body_count(), 120);
    assert!(
        w.clumps.len() > 40,
        "GA: 69 % elongated, {} clumps",
        w.clumps.len()
    );
    assert!(w.clumps.len() < 120);
    for _ in 0..s.steps {
        w.step().unwrap();
    }
    // VTK: members of one clump share the body id, bodies differ
    let vtp = dir.join("f.vtp");
    dem::output::write_vtp(w, &vtp).unwrap();
    let text = std::fs::read_to_string(&vtp).unwrap();
    assert!(text.contains("Name=\"body\""), "body array missing");
    let ids = w.body_ids();
    let (dense, nb) = w.body_indices();
    assert_eq!(nb, 120);
    let mut distinct = ids.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(distinct.len(), 120);
    for c in 0..w.clumps.len() {
        let r = w.clumps.members(c);
        let first = w.clumps.member[r.start] as usize;
        for k in r {
            let i = w.clumps.member[k] as usize;
            assert_eq!(ids[i], ids[first]);
            assert_eq!(dense[i], dense[first]);
        }
    }
    // the same powder as spheres only: same count, no clump
    let sp = SCENARIO.replace("preset = \"ga\"", "preset = \"ga\"\nshape = \"spheres\"");
    std::fs::write(&p, sp).unwrap();
    let s2 = dem::scenario::load(&p).unwrap();
    assert_eq!(s2.world.clumps.len(), 0);
    assert_eq!(s2.world.spheres.len(), 120);
    // elongated fraction knob: 0 leaves only the round classes (spheres 0.16 and satellite
    // clumps 0.15 of the GA preset, renormalised): about half as many clumps
    let ef = SCENARIO.replace(
        "preset = \"ga\"",
        "preset = \"ga\"\nelongated_fraction = 0.0",
    );
    std::fs::write(&p, ef).unwrap();
    let s3 = dem::scenario::load(&p).unwrap();
    let n3 = s3.world.clumps.len();
    assert!(n3 > 30 && n3 < 90, "{n3} clumps (GA: {})", w.clumps.len());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn powder_scenario_errors_name_the_key() {
    let dir = scratch("bad");
    let p = dir.join("bad.toml");
    for (from, to, want) in [
        ("preset = \"ga\"", "preset = \"gx\"", "powder.preset"),
        ("count = 120", "count = 0", "count"),
        ("count = 120", "count = 120\nmass_kg = 1e-6", "exactly one"),
        (
            "preset = \"ga\"",
            "preset = \"ga\"\nshape = \"cubes\"",
            "powder.shape",
        ),
        (
            "preset = \"ga\"",
            "preset = \"ga\"\nelongated_fraction = 1.5",
            "elongated_fraction",
        ),
        ("count = 120", "count = 120\ncolour = 1", "colour"),
    ] {
        let text = SCENARIO.replace(from, to);
        std::fs::write(&p, text).unwrap();
        let e = match dem::scenario::load(&p) {
            Ok(_) => panic!("{want}: accepted"),
            Err(e) => e,
        };
        assert!(e.contains("bad.toml") && e.contains(want), "{want}: {e}");
        assert!(!e.contains('\n'), "one line: {e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
