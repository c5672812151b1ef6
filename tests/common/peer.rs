//! The small worlds that the export tests run both here and in a peer engine (LAMMPS, LIGGGHTS):
//! a scenario of a few spheres read from a LAMMPS data body, this engine's run of it, its export,
//! and the rows of a LAMMPS data file.

use super::run;
use std::path::{Path, PathBuf};

/// (id, position m, velocity m/s) per particle, by id.
pub type Rows = Vec<(u64, [f64; 3], [f64; 3])>;

/// A `dem` scenario in `dir` of particles `atoms` (`id type d rho x y z` rows) with `velocities`
/// (`id vx vy vz wx wy wz` rows), the ball/plate materials at a thousandth of their modulus, the
/// ball–plate pair's surface energy `plate_gamma` (J/m²), then `contact` (more `[contact]` keys)
/// and `extra` (walls, other tables).
#[allow(clippy::too_many_arguments)]
pub fn scenario(
    dir: &Path,
    atoms: &str,
    velocities: &str,
    steps: u64,
    gravity: f64,
    plate_gamma: f64,
    contact: &str,
    extra: &str,
) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let n = atoms.lines().filter(|l| !l.trim().is_empty()).count();
    let data = format!(
        "test particles\n\n{n} atoms\n1 atom types\n\n-1e-3 1e-3 xlo xhi\n-1e-3 1e-3 ylo yhi\n-1e-3 1e-3 zlo zhi\n\nAtoms # sphere\n\n{atoms}\nVelocities\n\n{velocities}\n"
    );
    std::fs::write(dir.join("atoms.data"), data).unwrap();
    let text = format!(
        r#"kind = "lammps_data"
steps = {steps}
dt = 2e-8
gravity = [0.0, 0.0, {gravity}]
[materials.ball]
density = 7970.0
youngs_modulus = 193e9
sim_youngs_modulus = 193e6
poisson = 0.265
[materials.plate]
density = 8060.0
youngs_modulus = 203e9
sim_youngs_modulus = 203e6
poisson = 0.275
[[pairs]]
a = "ball"
b = "ball"
restitution = 0.5
sliding_friction = 0.3
rolling_friction = 0.0
surface_energy = 0.0
[[pairs]]
a = "ball"
b = "plate"
restitution = 0.4
sliding_friction = 0.3
rolling_friction = 0.0
surface_energy = {plate_gamma:?}
[domain]
lo = [-1e-3, -1e-3, -1e-3]
hi = [1e-3, 1e-3, 1e-3]
periodic = [false, false, false]
[bed]
file = "atoms.data"
material = "ball"
[contact]
damping = "exact"
twisting = false
{contact}
{extra}
[output]
csv_every = 100
vtk_every = 0
data_file = true
"#
    );
    let p = dir.join("scenario.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// The path as a `&str` (test paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs `scn` here into `dir/ours` (one thread) and exports it for `engine` into `dir/ENGINE`:
/// this engine's final particles and the deck's folder. Panics with the stderr of a failure.
pub fn ours_and_export(dir: &Path, scn: &Path, engine: &str) -> (Rows, PathBuf) {
    let ours = dir.join("ours");
    let out = run(&[
        "dem",
        "run",
        s(scn),
        "--out",
        s(&ours),
        "--threads",
        "1",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mine = read_data(&ours.join("particles.data"));
    let deck = dir.join(engine);
    let out = run(&dem_export_args(scn, engine, &deck));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (mine, deck)
}

/// (id, position, velocity) rows of a LAMMPS data file's Atoms and Velocities sections.
pub fn read_data(p: &Path) -> Rows {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let (mut x, mut v) = (
        std::collections::BTreeMap::new(),
        std::collections::BTreeMap::new(),
    );
    let mut sec = "";
    for l in text.lines() {
        let t = l.trim();
        if t.starts_with("Atoms") {
            sec = "a";
            continue;
        }
        if t.starts_with("Velocities") {
            sec = "v";
            continue;
        }
        if t.chars().next().is_some_and(|c| c.is_alphabetic()) {
            sec = "";
            continue;
        }
        let f: Vec<f64> = t
            .split_whitespace()
            .filter_map(|s| s.parse().ok())
            .collect();
        match sec {
            "a" if f.len() >= 7 => {
                x.insert(f[0] as u64, [f[4], f[5], f[6]]);
            }
            "v" if f.len() >= 4 => {
                v.insert(f[0] as u64, [f[1], f[2], f[3]]);
            }
            _ => {}
        }
    }
    x.into_iter().map(|(id, xi)| (id, xi, v[&id])).collect()
}

/// Exports the spreading set-up `scenario` for `engine` into `deck` (`spread --export`), checks
/// that its input deck holds each of `needles`, and returns that deck's text.
pub fn export_spread(scenario: &Path, engine: &str, deck: &Path, needles: &[&str]) -> String {
    let out = run(&[
        "spread",
        "--scenario",
        s(scenario),
        "--export",
        engine,
        s(deck),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let input = std::fs::read_to_string(deck.join("in.tribospread")).unwrap();
    for needle in needles {
        assert!(input.contains(needle), "the deck lacks `{needle}`");
    }
    input
}

/// Each `(find, replace)` edit of the spreading set-up `base`, applied alone, makes
/// `spread --export ENGINE` refuse with `banner` and the edit's key, writing no input deck
/// (the scenarios and decks go into `dir`).
pub fn spread_export_refuses(
    dir: &Path,
    base: &str,
    engine: &str,
    banner: &str,
    edits: &[((&str, &str), &str)],
) {
    for &(edit, key) in edits {
        let text = base.replacen(edit.0, edit.1, 1);
        assert_ne!(text, base, "the edit {edit:?} applies");
        let scn = dir.join("refused.toml");
        std::fs::write(&scn, text).unwrap();
        let deck = dir.join("deck");
        super::fails_with(
            &[
                "spread",
                "--scenario",
                s(&scn),
                "--export",
                engine,
                s(&deck),
            ],
            &[banner, key],
        );
        assert!(
            !deck.join("in.tribospread").exists(),
            "{key}: a deck was written"
        );
    }
}

/// `dem export` of the scenario `scn` for `engine` into `deck` fails with the refusal `banner`
/// and `needle` in its one-line error.
pub fn dem_export_refuses(scn: &Path, engine: &str, deck: &Path, banner: &str, needle: &str) {
    super::fails_with(&dem_export_args(scn, engine, deck), &[banner, needle]);
}

/// The arguments of `dem export SCN --engine ENGINE --out DECK`.
fn dem_export_args<'a>(scn: &'a Path, engine: &'a str, deck: &'a Path) -> [&'a str; 7] {
    [
        "dem",
        "export",
        s(scn),
        "--engine",
        engine,
        "--out",
        s(deck),
    ]
}

/// The head-on impact of two steel spheres (7970 kg/m³) of radius `r` (m) whose surfaces are
/// `gap` (m) apart, approaching at ±`v0` (m/s) along x: the `atoms` and `velocities` rows of
/// [`scenario`].
pub fn head_on_pair(r: f64, gap: f64, v0: f64) -> (String, String) {
    let atoms = format!(
        "1 1 {d} 7970 {x1} 0 0\n2 1 {d} 7970 {x2} 0 0\n",
        d = 2.0 * r,
        x1 = -(r + 0.5 * gap),
        x2 = r + 0.5 * gap
    );
    let velocities = format!("1 {v0} 0 0 0 0 0\n2 {} 0 0 0 0 0\n", -v0);
    (atoms, velocities)
}

/// Checks the rebound of a [`head_on_pair`] at ±`v0`: this engine's restitution (v₂ − v₁)/(2 v0)
/// within 0.01 of `e`, and the peer's (`peer` names it; none when it did not run) within 1 % of
/// this engine's.
pub fn check_restitution(mine: &Rows, peer: Option<&Rows>, peer_name: &str, v0: f64, e: f64) {
    let rest = |p: &Rows| (p[1].2[0] - p[0].2[0]) / (2.0 * v0);
    let e_ours = rest(mine);
    assert!(
        (e_ours - e).abs() < 0.01,
        "our restitution {e_ours} for e = {e}"
    );
    if let Some(l) = peer {
        let e_l = rest(l);
        assert!(
            (e_l - e_ours).abs() < 0.01 * e_ours,
            "restitution: {peer_name} {e_l}, this engine {e_ours}"
        );
    }
}

/// Runs an exported deck's `run.sh` (one rank) and fails the test, with the engine's output,
/// when it does not succeed.
pub fn run_deck(deck: &Path, engine: &str) {
    let st = std::process::Command::new("bash")
        .arg(deck.join("run.sh"))
        .output()
        .expect("bash runs run.sh");
    assert!(
        st.status.success(),
        "{engine} failed: {}\n{}",
        String::from_utf8_lossy(&st.stdout),
        String::from_utf8_lossy(&st.stderr)
    );
}
