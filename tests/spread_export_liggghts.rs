//! The LIGGGHTS decks (`tribospread dem export --engine liggghts`, `tribospread spread --export
//! liggghts`), run with `liggghts`: a two-sphere impact rebounds with this engine's restitution,
//! an SJKR-cohesive sphere rests on a plate at this engine's overlap (weight plus the SJKR
//! attraction k_c π δ(2R − δ) pressing it in), each within 1 %; the deck of a small SJKR
//! spreading set-up runs to its end and `measure` reads its dumps; what LIGGGHTS cannot express
//! is refused naming the key.
//!
//! Without `liggghts` on the PATH the LIGGGHTS runs fail, saying so, unless
//! TRIBOSPREAD_NO_LIGGGHTS=1 (then they print why they are skipped; CI installs the Debian
//! package `liggghts`).

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::peer::{
    check_restitution, dem_export_refuses, export_spread, head_on_pair, ours_and_export, s,
    spread_export_refuses, Rows,
};
use common::{json, num};

const R: f64 = 50e-6;

/// Whether `liggghts` can be run; panics without it unless TRIBOSPREAD_NO_LIGGGHTS=1.
fn have_liggghts(what: &str) -> bool {
    let ok = Command::new("liggghts")
        .args(["-log", "none", "-h"])
        .stdin(std::process::Stdio::null())
        .output()
        .is_ok();
    if !ok {
        let reason = "`liggghts` is not on the PATH (Debian package `liggghts`)";
        if std::env::var("TRIBOSPREAD_NO_LIGGGHTS").as_deref() == Ok("1") {
            println!("SKIPPED {what} (TRIBOSPREAD_NO_LIGGGHTS=1): {reason}");
            return false;
        }
        panic!("{reason}; set TRIBOSPREAD_NO_LIGGGHTS=1 to run without LIGGGHTS");
    }
    true
}

/// A dem scenario of particles `atoms` with `velocities`, the ball/plate materials without
/// surface energy, `contact` (more `[contact]` keys) and `extra` (walls, other tables).
fn scenario(
    dir: &Path,
    atoms: &str,
    velocities: &str,
    steps: u64,
    gravity: f64,
    contact: &str,
    extra: &str,
) -> PathBuf {
    common::peer::scenario(dir, atoms, velocities, steps, gravity, 0.0, contact, extra)
}

/// (id, position, velocity) rows of the deck's `dump.final` (`id type radius mass x y z vx vy vz
/// ...`).
fn read_dump(p: &Path) -> Rows {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut rows = Vec::new();
    let mut atoms = false;
    for l in text.lines() {
        if l.starts_with("ITEM: ATOMS") {
            assert!(
                l.contains("id type radius mass x y z vx vy vz"),
                "columns of {}: {l}",
                p.display()
            );
            atoms = true;
            continue;
        }
        if atoms {
            let f: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            rows.push((f[0] as u64, [f[4], f[5], f[6]], [f[7], f[8], f[9]]));
        }
    }
    assert!(!rows.is_empty(), "{}: no particles", p.display());
    rows
}

/// Runs the scenario here and, exported, in LIGGGHTS; the final particles of each (None for
/// LIGGGHTS when it is missing and TRIBOSPREAD_NO_LIGGGHTS=1).
fn both(dir: &Path, scn: &Path) -> (Rows, Option<Rows>) {
    let (mine, deck) = ours_and_export(dir, scn, "liggghts");
    let input = std::fs::read_to_string(deck.join("in.tribospread")).unwrap();
    assert!(input.contains("pair_style gran model hertz tangential history"));
    if !have_liggghts("the LIGGGHTS run") {
        return (mine, None);
    }
    common::peer::run_deck(&deck, "LIGGGHTS");
    (mine, Some(read_dump(&deck.join("dump.final"))))
}

#[test]
fn a_two_sphere_impact_rebounds_with_the_same_restitution_in_liggghts() {
    let dir = common::fresh_scratch("liggghts-impact");
    let v0 = 0.2;
    let gap = 1e-6;
    let (atoms, vel) = head_on_pair(R, gap, v0);
    let scn = scenario(&dir, &atoms, &vel, 1500, 0.0, "", "");
    let (mine, lig) = both(&dir, &scn);
    check_restitution(&mine, lig.as_ref(), "LIGGGHTS", v0, 0.5);
}

#[test]
fn an_sjkr_cohesive_sphere_rests_on_the_plate_at_the_same_overlap_in_liggghts() {
    let dir = common::fresh_scratch("liggghts-rest");
    let k_c = 1e5;
    let atoms = format!("1 1 {} 7970 0 0 {}\n", 2.0 * R, R + 1e-7);
    let wall = r#"[[wall]]
kind = "plane"
name = "plate"
material = "plate"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;
    let contact = format!("cohesion = \"sjkr\"\ncohesion_energy_density = {k_c}");
    let scn = scenario(
        &dir,
        &atoms,
        "1 0 0 0 0 0 0\n",
        20000,
        -9.81,
        &contact,
        wall,
    );
    let deck_text = {
        let (mine, lig) = both(&dir, &scn);
        let overlap = |p: &[(u64, [f64; 3], [f64; 3])]| R - p[0].1[2];
        let d_ours = overlap(&mine);
        // the closed form: 4/3 E* √R δ^(3/2) = m g + k_c π δ (2R − δ), by bisection
        let nu = |n: f64| 1.0 - n * n;
        let e_star = 1.0 / (nu(0.265) / 193e6 + nu(0.275) / 203e6);
        let m = 7970.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
        let excess = |d: f64| {
            4.0 / 3.0 * e_star * R.sqrt() * d.powf(1.5)
                - m * 9.81
                - k_c * std::f64::consts::PI * d * (2.0 * R - d)
        };
        let (mut lo, mut hi) = (1e-15, 1e-6);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if excess(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let want = 0.5 * (lo + hi);
        // the attraction is a real share of the load
        let pull = k_c * std::f64::consts::PI * want * (2.0 * R - want);
        assert!(
            pull > 0.3 * m * 9.81,
            "SJKR {pull} N against weight {}",
            m * 9.81
        );
        assert!(
            (d_ours - want).abs() < 0.01 * want,
            "overlap {d_ours} m vs closed form {want} m"
        );
        if let Some(l) = lig {
            let d_l = overlap(&l);
            assert!(
                (d_l - d_ours).abs() < 0.01 * d_ours,
                "resting overlap: LIGGGHTS {d_l} m, this engine {d_ours} m"
            );
        }
        std::fs::read_to_string(dir.join("liggghts/in.tribospread")).unwrap()
    };
    for needle in [
        "cohesion sjkr",
        "cohesionEnergyDensity peratomtypepair 2",
        "primitive type 2 zplane",
    ] {
        assert!(deck_text.contains(needle), "the deck lacks `{needle}`");
    }
}

fn tiny_sjkr() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/spread/scenarios/tiny_sjkr.toml"
    ))
}

#[test]
fn the_exported_spreading_deck_runs_in_liggghts_and_measure_reads_its_dumps() {
    let dir = common::fresh_scratch("liggghts-spread");
    let deck = dir.join("deck");
    export_spread(
        &tiny_sjkr(),
        "liggghts",
        &deck,
        &[
            "read_data particles.data",
            "pair_style gran model hertz tangential history cohesion sjkr",
            "fix blade_moving all mesh/surface file blade_moving.stl",
            "move/mesh mesh blade_moving linear",
            "unfix gate1",
            "compute pg all pair/gran/local pos id force delta contactPoint",
            "dump_modify spread sort id every v_dumpnext",
            "dump final all custom 1 dump.final",
        ],
    );
    for f in ["blade_closed.stl", "blade_moving.stl"] {
        let stl = std::fs::read_to_string(deck.join(f)).unwrap();
        assert!(stl.starts_with("solid ") && stl.matches("endfacet").count() >= 12);
    }
    assert!(std::fs::read_to_string(deck.join("run.sh"))
        .unwrap()
        .contains("mpirun -np \"$N\" liggghts"));
    if !have_liggghts("the LIGGGHTS spreading run") {
        return;
    }
    common::peer::run_deck(&deck, "LIGGGHTS");
    let m = json(&["measure", s(&deck), "--scenario", s(&tiny_sjkr()), "--json"]);
    assert_eq!(m["unavailable"], serde_json::json!([]));
    let mb = &m["mass_balance"];
    assert_eq!(num(mb, "inserted"), 200.0);
    assert_eq!(
        num(mb, "bed") + num(mb, "pile") + num(mb, "lost"),
        200.0,
        "{mb}"
    );
    assert_eq!(num(mb, "lost"), 0.0, "LIGGGHTS keeps every sphere: {mb}");
    assert!(num(mb, "bed") > 0.0, "LIGGGHTS spread a bed: {mb}");
    assert!(
        num(&m, "fc90_uN") > 0.0,
        "contact forces read from dump.pairs"
    );
    // the pair dump's normal forces are mostly repulsive (the compressed pile): the sign of
    // −F·n̂ read from the contact point
    let mean = num(&m, "contact_force_mean_uN");
    assert!(mean > 0.0, "mean contact force {mean} uN");
}

#[test]
fn export_refuses_what_liggghts_cannot_express_naming_the_key() {
    let dir = common::fresh_scratch("liggghts-refuse");
    let base = std::fs::read_to_string(tiny_sjkr()).unwrap();
    spread_export_refuses(
        &dir,
        &base,
        "liggghts",
        "cannot export to LIGGGHTS",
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
                    "cohesion = \"sjkr\"\ncohesion_energy_density_j_m3 = 1e5\n",
                    "cohesion = \"dmt\"\n",
                ),
                "'powder.cohesion'",
            ),
            (
                ("shape = \"spheres\"", "shape = \"prep\""),
                "'powder.shape'",
            ),
            (
                ("[domain]\n", "[domain]\nlocal_damping = 0.02\n"),
                "'domain.local_damping'",
            ),
        ],
    );
    // the dem deck: DMT cohesion and van der Waals are refused by name
    let atoms = format!("1 1 {} 7970 0 0 {}\n", 2.0 * R, R + 1e-7);
    for (contact, needle) in [
        ("[contact.vdw]\nhamaker_j = 1e-19\n", "van der Waals"),
        ("rolling = \"sds\"\nk_roll = 1.0\ngamma_roll = 0.0\n", "sds"),
    ] {
        let scn = scenario(
            &dir.join("dem"),
            &atoms,
            "1 0 0 0 0 0 0\n",
            10,
            -9.81,
            contact,
            "",
        );
        let mut text = std::fs::read_to_string(&scn).unwrap();
        if needle == "sds" {
            text = text.replace("rolling_friction = 0.0", "rolling_friction = 0.1");
        }
        std::fs::write(&scn, text).unwrap();
        let deck = dir.join("deck");
        dem_export_refuses(&scn, "liggghts", &deck, "cannot export to LIGGGHTS", needle);
    }
    let scn = scenario(
        &dir.join("dmt"),
        &atoms,
        "1 0 0 0 0 0 0\n",
        10,
        -9.81,
        "",
        "",
    );
    let text = std::fs::read_to_string(&scn)
        .unwrap()
        .replace("surface_energy = 0.0", "surface_energy = 0.013");
    std::fs::write(&scn, text).unwrap();
    let deck = dir.join("deck");
    dem_export_refuses(&scn, "liggghts", &deck, "cannot export to LIGGGHTS", "DMT");
}
