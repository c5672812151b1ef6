//! Particle and pair-force snapshots of a spreading run as LAMMPS text dumps, and their reader.
//!
//! The same four files come from `tribospread spread --out DIR --dumps` and from the deck of
//! `tribospread spread --export lammps DIR` run by LAMMPS, so that `tribospread measure` measures
//! either with the code the run itself measures with ([`super::run::RunState::replay`]):
//!
//! | file | snapshots | content |
//! |---|---|---|
//! | `dump.settled` | the end of the settle phase | particles |
//! | `dump.spread` | every step of the spread phase a recorder samples (every sample, every frame, the last step) | particles |
//! | `dump.pairs` | the steps of `dump.spread` | contact forces |
//! | `dump.final` | the end of the relax phase | particles |
//!
//! Particle snapshots are `dump custom` text: `ITEM: TIME` (optional), `ITEM: TIMESTEP`,
//! `ITEM: NUMBER OF ATOMS`, `ITEM: BOX BOUNDS` and `ITEM: ATOMS` with (at least) the columns
//! `id radius mass x y z vx vy vz`, one line per sphere. Pair snapshots are `dump local` text with
//! `ITEM: ENTRIES id1 id2 fx fy fz fn` (this engine: total force on `id1`, signed normal force,
//! `id2 = 0` for a wall) or the LAMMPS columns of the exported deck, `c_pp[1] c_pp[2]` (atom ids
//! from `compute property/local patom1 patom2`) and `c_pf[1..8]` (`compute pair/local dist force
//! fx fy fz p1 p2 p3`: the signed normal force, its vector and the tangential force on the first
//! atom); neighbour pairs that do not touch (distance ≥ the sum of the radii) are left out.
//!
//! Values are written in the shortest form that reads back to the same f64, so a run measured
//! from its own dumps gives its own numbers to the last digit. A snapshot whose step repeats or
//! goes back (a run resumed from a checkpoint writes the steps after it again) replaces the
//! snapshots from that step on.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use dem::measure::Contact;

use super::Frame;

/// The particle snapshot at the end of the settle phase.
pub const SETTLED: &str = "dump.settled";
/// The particle snapshots of the spread phase.
pub const SPREAD: &str = "dump.spread";
/// The pair-force snapshots of the spread phase.
pub const PAIRS: &str = "dump.pairs";
/// The particle snapshot at the end of the relax phase.
pub const FINAL: &str = "dump.final";

/// The particle columns this engine writes (LAMMPS `dump custom` names).
pub const PARTICLE_COLUMNS: &str = "id type radius mass x y z vx vy vz";

/// The particle columns of a run with clumps or without: [`PARTICLE_COLUMNS`], then `mol` (the
/// clump's index from 1, 0 for a plain sphere) where some body is a clump.
pub fn particle_columns(clumps: bool) -> String {
    if clumps {
        format!("{PARTICLE_COLUMNS} mol")
    } else {
        PARTICLE_COLUMNS.to_string()
    }
}

/// Appends the particle snapshot of `fr` at `step` (ids `ids`, in the frame's order) to `path`.
pub fn append_particles(path: &Path, step: u64, ids: &[u64], fr: &Frame) -> Result<(), String> {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "ITEM: TIME\n{:e}\nITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}",
        fr.time,
        fr.x.len()
    );
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for x in &fr.x {
        for k in 0..3 {
            lo[k] = lo[k].min(x[k]);
            hi[k] = hi[k].max(x[k]);
        }
    }
    let _ = writeln!(t, "ITEM: BOX BOUNDS mm mm mm");
    for k in 0..3 {
        let _ = writeln!(t, "{:e} {:e}", lo[k], hi[k]);
    }
    let _ = writeln!(t, "ITEM: ATOMS {}", particle_columns(fr.clumps));
    for (i, (x, v)) in fr.x.iter().zip(&fr.v).enumerate() {
        let _ = write!(
            t,
            "{} 1 {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e}",
            ids[i], fr.r[i], fr.m[i], x[0], x[1], x[2], v[0], v[1], v[2]
        );
        if fr.clumps {
            let b = fr.body[i];
            let mol = if b >= fr.n_plain {
                b - fr.n_plain + 1
            } else {
                0
            };
            let _ = write!(t, " {mol}");
        }
        t.push('\n');
    }
    append(path, &t)
}

/// Appends the contact forces of `fr` at `step` to `path` (`id2 = 0`: a wall).
pub fn append_pairs(path: &Path, step: u64, ids: &[u64], fr: &Frame) -> Result<(), String> {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "ITEM: TIME\n{:e}\nITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{}\nITEM: ENTRIES id1 id2 fx fy fz fn",
        fr.time,
        fr.contacts.len()
    );
    for c in &fr.contacts {
        let _ = writeln!(
            t,
            "{} {} {:e} {:e} {:e} {:e}",
            ids[c.i],
            c.j.map_or(0, |j| ids[j]),
            c.force[0],
            c.force[1],
            c.force[2],
            c.normal_force
        );
    }
    append(path, &t)
}

fn append(path: &Path, text: &str) -> Result<(), String> {
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    f.write_all(text.as_bytes())
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Removes the dump files of `dir` (a run starting over).
pub fn clear(dir: &Path) -> Result<(), String> {
    for name in [SETTLED, SPREAD, PAIRS, FINAL] {
        let p = dir.join(name);
        if p.exists() {
            std::fs::remove_file(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        }
    }
    Ok(())
}

/// One particle snapshot read back.
#[derive(Debug, Clone)]
pub struct Particles {
    /// Step.
    pub step: u64,
    /// Time (s), when the file gives it.
    pub time: Option<f64>,
    /// Atom ids, in the file's order.
    pub ids: Vec<u64>,
    /// Positions (m).
    pub x: Vec<[f64; 3]>,
    /// Velocities (m/s).
    pub v: Vec<[f64; 3]>,
    /// Radii (m).
    pub r: Vec<f64>,
    /// Masses (kg).
    pub m: Vec<f64>,
    /// Clump of each sphere (`mol`: 0 for a plain sphere), when the file gives it.
    pub mol: Option<Vec<u64>>,
}

/// The distinct clump ids (`mol` > 0) of a snapshot, ascending.
fn clump_ids(mol: &[u64]) -> Vec<u64> {
    let mut clumps: Vec<u64> = mol.iter().copied().filter(|&m| m > 0).collect();
    clumps.sort_unstable();
    clumps.dedup();
    clumps
}

impl Particles {
    /// The number of bodies: every sphere, or with `mol` the plain spheres and the clumps.
    pub fn bodies(&self) -> usize {
        match &self.mol {
            Some(mol) => mol.iter().filter(|&&m| m == 0).count() + clump_ids(mol).len(),
            None => self.x.len(),
        }
    }

    /// The measurement frame of this snapshot with `contacts`, at time `time` (s). The bodies
    /// are numbered as a run numbers them: the plain spheres in the file's order, then the
    /// clumps in the order of their `mol`.
    pub fn frame(&self, time: f64, contacts: Vec<Contact>) -> Frame {
        let n = self.x.len();
        let (body, n_plain, n_bodies) = match &self.mol {
            Some(mol) if mol.iter().any(|&m| m > 0) => {
                let clumps = clump_ids(mol);
                let n_plain = mol.iter().filter(|&&m| m == 0).count();
                let mut next = 0usize;
                let body = mol
                    .iter()
                    .map(|&m| {
                        if m == 0 {
                            next += 1;
                            next - 1
                        } else {
                            n_plain + clumps.binary_search(&m).unwrap_or(0)
                        }
                    })
                    .collect();
                (body, n_plain, n_plain + clumps.len())
            }
            _ => ((0..n).collect(), n, n),
        };
        Frame {
            time,
            x: self.x.clone(),
            v: self.v.clone(),
            r: self.r.clone(),
            m: self.m.clone(),
            q: vec![0.0; n],
            contacts,
            clumps: n_bodies < n,
            body,
            n_plain,
            n_bodies,
        }
    }
}

/// One contact read back: ids of the pair (`None`: a wall), force on the first (N), signed
/// normal force (N); `dist_m` when the file gives the centre distance (LAMMPS), `overlap_m`
/// when it gives the overlap (LIGGGHTS).
#[derive(Debug, Clone, Copy)]
pub struct PairEntry {
    pub id1: u64,
    pub id2: Option<u64>,
    pub force: [f64; 3],
    pub normal_force: f64,
    pub dist_m: Option<f64>,
    pub overlap_m: Option<f64>,
}

/// One pair-force snapshot read back.
#[derive(Debug, Clone)]
pub struct Pairs {
    pub step: u64,
    pub time: Option<f64>,
    pub entries: Vec<PairEntry>,
}

impl Pairs {
    /// The contacts of this snapshot on `p` (same step): ids mapped to the snapshot's indices,
    /// pairs that do not touch left out. `file` names the source in errors.
    pub fn contacts(&self, p: &Particles, file: &Path) -> Result<Vec<Contact>, String> {
        let index: HashMap<u64, usize> = p.ids.iter().enumerate().map(|(k, &id)| (id, k)).collect();
        let at = |id: u64| {
            index.get(&id).copied().ok_or_else(|| {
                format!(
                    "{}: step {}: atom id {id} is not in the particle snapshot of that step",
                    file.display(),
                    self.step
                )
            })
        };
        let mut out = Vec::with_capacity(self.entries.len());
        for e in &self.entries {
            let i = at(e.id1)?;
            let j = match e.id2 {
                Some(id) => Some(at(id)?),
                None => None,
            };
            if let (Some(d), Some(j)) = (e.dist_m, j) {
                if d >= p.r[i] + p.r[j] {
                    continue;
                }
            }
            if e.overlap_m.is_some_and(|d| d <= 0.0) {
                continue;
            }
            out.push(Contact {
                i,
                j,
                force: e.force,
                normal_force: e.normal_force,
            });
        }
        Ok(out)
    }
}

/// A line reader naming the file and line in its errors.
struct Lines<'a> {
    path: &'a Path,
    lines: std::iter::Peekable<std::iter::Enumerate<std::str::Lines<'a>>>,
    at: usize,
}

impl<'a> Lines<'a> {
    fn next(&mut self, what: &str) -> Result<&'a str, String> {
        match self.lines.next() {
            Some((n, l)) => {
                self.at = n + 1;
                Ok(l)
            }
            None => Err(format!(
                "{}:{}: the file ends where {what} should be",
                self.path.display(),
                self.at + 1
            )),
        }
    }
    fn err(&self, msg: impl std::fmt::Display) -> String {
        format!("{}:{}: {msg}", self.path.display(), self.at)
    }
    fn done(&mut self) -> bool {
        while let Some((_, l)) = self.lines.peek() {
            if l.trim().is_empty() {
                self.lines.next();
            } else {
                return false;
            }
        }
        true
    }
}

/// The box of a snapshot: (lo, hi) per axis and whether the axis is periodic (`pp`).
type BoxBounds = [(f64, f64, bool); 3];

/// The header of one snapshot: (time, step, count, column names, box), after `ITEM: ATOMS` or
/// `ITEM: ENTRIES`.
#[allow(clippy::type_complexity)]
fn header(
    r: &mut Lines<'_>,
    rows: &str,
) -> Result<(Option<f64>, u64, usize, Vec<String>, Option<BoxBounds>), String> {
    let mut time = None;
    let mut bounds = None;
    let mut step = None;
    let mut count = None;
    loop {
        let l = r.next("an ITEM line")?.trim();
        let Some(item) = l.strip_prefix("ITEM:") else {
            return Err(r.err(format!("expected an ITEM line, found `{l}`")));
        };
        let item = item.trim();
        if item == "TIME" {
            let v = r.next("the time")?.trim();
            time = Some(
                v.parse::<f64>()
                    .map_err(|_| r.err(format!("the time `{v}` is not a number")))?,
            );
        } else if item == "TIMESTEP" {
            let v = r.next("the step")?.trim();
            step = Some(
                v.parse::<u64>()
                    .map_err(|_| r.err(format!("the step `{v}` is not a whole number")))?,
            );
        } else if item.starts_with("NUMBER OF") {
            let v = r.next("the count")?.trim();
            count = Some(
                v.parse::<usize>()
                    .map_err(|_| r.err(format!("the count `{v}` is not a whole number")))?,
            );
        } else if let Some(flags) = item.strip_prefix("BOX BOUNDS") {
            let flags: Vec<&str> = flags.split_whitespace().collect();
            let mut b = [(0.0, 0.0, false); 3];
            for (k, bk) in b.iter_mut().enumerate() {
                let l = r.next("a box bound")?;
                let v: Vec<f64> = l
                    .split_whitespace()
                    .take(2)
                    .map(|t| t.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| r.err(format!("the box bound `{l}` is not two numbers")))?;
                if v.len() != 2 {
                    return Err(r.err(format!("the box bound `{l}` is not two numbers")));
                }
                *bk = (v[0], v[1], flags.get(k) == Some(&"pp"));
            }
            bounds = Some(b);
        } else if let Some(cols) = item.strip_prefix(rows) {
            let step = step.ok_or_else(|| r.err("no ITEM: TIMESTEP before the rows"))?;
            let count = count.ok_or_else(|| r.err("no ITEM: NUMBER OF ... before the rows"))?;
            return Ok((
                time,
                step,
                count,
                cols.split_whitespace().map(String::from).collect(),
                bounds,
            ));
        } else {
            return Err(r.err(format!("unexpected `ITEM: {item}`")));
        }
    }
}

fn column(r: &Lines<'_>, cols: &[String], name: &str) -> Result<usize, String> {
    cols.iter()
        .position(|c| c == name)
        .ok_or_else(|| r.err(format!("no column `{name}` (columns: {})", cols.join(" "))))
}

/// The numbers of one row, exactly `n` of them.
fn row(r: &mut Lines<'_>, n: usize, buf: &mut Vec<f64>) -> Result<(), String> {
    let l = r.next("a row")?;
    buf.clear();
    for (k, tok) in l.split_whitespace().enumerate() {
        let v = tok
            .parse::<f64>()
            .map_err(|_| r.err(format!("column {} `{tok}` is not a number", k + 1)))?;
        buf.push(v);
    }
    if buf.len() != n {
        return Err(r.err(format!("{} values where the header names {n}", buf.len())));
    }
    Ok(())
}

fn read_text(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Keeps the last copy of every step: a snapshot at or before the previous one's step replaces
/// the snapshots from its step on.
fn push_in_order<T>(v: &mut Vec<T>, item: T, step: impl Fn(&T) -> u64) {
    let s = step(&item);
    while v.last().is_some_and(|p| step(p) >= s) {
        v.pop();
    }
    v.push(item);
}

/// The particle snapshots of a `dump custom` file.
pub fn read_particles(path: &Path) -> Result<Vec<Particles>, String> {
    let text = read_text(path)?;
    let mut r = Lines {
        path,
        lines: text.lines().enumerate().peekable(),
        at: 0,
    };
    let mut out: Vec<Particles> = Vec::new();
    let mut buf = Vec::new();
    while !r.done() {
        let (time, step, n, cols, _) = header(&mut r, "ATOMS")?;
        let c: Vec<usize> = ["id", "radius", "mass", "x", "y", "z", "vx", "vy", "vz"]
            .iter()
            .map(|name| column(&r, &cols, name))
            .collect::<Result<_, _>>()?;
        let mol_col = cols.iter().position(|c| c == "mol");
        let mut p = Particles {
            step,
            time,
            ids: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            v: Vec::with_capacity(n),
            r: Vec::with_capacity(n),
            m: Vec::with_capacity(n),
            mol: mol_col.map(|_| Vec::with_capacity(n)),
        };
        for _ in 0..n {
            row(&mut r, cols.len(), &mut buf)?;
            let id = buf[c[0]];
            if !(id >= 1.0 && id.fract() == 0.0) {
                return Err(r.err(format!("atom id {id} is not a whole number >= 1")));
            }
            if !(buf[c[1]] > 0.0 && buf[c[2]] > 0.0) {
                return Err(r.err("radius and mass must be positive"));
            }
            p.ids.push(id as u64);
            p.r.push(buf[c[1]]);
            p.m.push(buf[c[2]]);
            p.x.push([buf[c[3]], buf[c[4]], buf[c[5]]]);
            p.v.push([buf[c[6]], buf[c[7]], buf[c[8]]]);
            if let (Some(k), Some(mol)) = (mol_col, p.mol.as_mut()) {
                let m = buf[k];
                if !(m >= 0.0 && m.fract() == 0.0) {
                    return Err(r.err(format!("molecule id {m} is not a whole number >= 0")));
                }
                mol.push(m as u64);
            }
        }
        push_in_order(&mut out, p, |p| p.step);
    }
    if out.is_empty() {
        return Err(format!("{}: no snapshot", path.display()));
    }
    Ok(out)
}

/// The pair-force snapshots of a `dump local` file (this engine's or the exported deck's columns).
pub fn read_pairs(path: &Path) -> Result<Vec<Pairs>, String> {
    let text = read_text(path)?;
    let mut r = Lines {
        path,
        lines: text.lines().enumerate().peekable(),
        at: 0,
    };
    let mut out: Vec<Pairs> = Vec::new();
    let mut buf = Vec::new();
    while !r.done() {
        let (time, step, n, cols, bounds) = header(&mut r, "ENTRIES")?;
        let ours = cols.iter().any(|c| c == "id1");
        let liggghts = cols.iter().any(|c| c.starts_with("c_pg["));
        let lig_names: Vec<String> = (1..=16).map(|k| format!("c_pg[{k}]")).collect();
        let names: Vec<&str> = if ours {
            vec!["id1", "id2", "fx", "fy", "fz", "fn"]
        } else if liggghts {
            lig_names.iter().map(String::as_str).collect()
        } else {
            vec![
                "c_pp[1]", "c_pp[2]", "c_pf[1]", "c_pf[2]", "c_pf[3]", "c_pf[4]", "c_pf[5]",
                "c_pf[6]", "c_pf[7]", "c_pf[8]",
            ]
        };
        let c: Vec<usize> = names
            .iter()
            .map(|name| column(&r, &cols, name))
            .collect::<Result<_, _>>()?;
        let mut p = Pairs {
            step,
            time,
            entries: Vec::with_capacity(n),
        };
        for _ in 0..n {
            row(&mut r, cols.len(), &mut buf)?;
            let id = |v: f64| -> Result<u64, String> {
                if v >= 0.0 && v.fract() == 0.0 {
                    Ok(v as u64)
                } else {
                    Err(r.err(format!("atom id {v} is not a whole number")))
                }
            };
            if liggghts {
                // compute pair/gran/local pos id force delta contactPoint: x_i (1-3), x_j (4-6),
                // ids (7, 8), periodic flag (9), force on i (10-12), overlap (13), contact
                // point (14-16); the normal from x_i to the contact point, nearest image
                let g = |k: usize| buf[c[k - 1]];
                let mut d = [g(14) - g(1), g(15) - g(2), g(16) - g(3)];
                if let Some(b) = bounds {
                    for (k, dk) in d.iter_mut().enumerate() {
                        let (lo, hi, periodic) = b[k];
                        let len = hi - lo;
                        if periodic && len > 0.0 {
                            *dk -= len * (*dk / len).round();
                        }
                    }
                }
                let dn = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                if dn.is_nan() || dn <= 0.0 {
                    return Err(r.err("the contact point is at the first atom's centre"));
                }
                let f = [g(10), g(11), g(12)];
                p.entries.push(PairEntry {
                    id1: id(g(7))?,
                    id2: Some(id(g(8))?),
                    force: f,
                    normal_force: -(f[0] * d[0] + f[1] * d[1] + f[2] * d[2]) / dn,
                    dist_m: None,
                    overlap_m: Some(g(13)),
                });
                continue;
            }
            let (id1, id2) = (id(buf[c[0]])?, id(buf[c[1]])?);
            let e = if ours {
                PairEntry {
                    id1,
                    id2: (id2 > 0).then_some(id2),
                    force: [buf[c[2]], buf[c[3]], buf[c[4]]],
                    normal_force: buf[c[5]],
                    dist_m: None,
                    overlap_m: None,
                }
            } else {
                PairEntry {
                    id1,
                    id2: Some(id2),
                    force: [
                        buf[c[4]] + buf[c[7]],
                        buf[c[5]] + buf[c[8]],
                        buf[c[6]] + buf[c[9]],
                    ],
                    normal_force: buf[c[3]],
                    dist_m: Some(buf[c[2]]),
                    overlap_m: None,
                }
            };
            p.entries.push(e);
        }
        push_in_order(&mut out, p, |p| p.step);
    }
    Ok(out)
}

/// The dump files of a run folder.
#[derive(Debug, Clone)]
pub struct RunDumps {
    pub settled: Particles,
    pub spread: Vec<Particles>,
    /// Pair snapshots by step, when `dump.pairs` is there.
    pub pairs: Option<Vec<Pairs>>,
    pub fin: Particles,
    /// Where each came from, for errors.
    pub dir: PathBuf,
}

/// Reads the dumps of `dir`: `dump.settled`, `dump.spread`, `dump.final` (needed) and
/// `dump.pairs` (optional: the contact-force measurements are unavailable without it).
pub fn read_dir(dir: &Path) -> Result<RunDumps, String> {
    let need = |name: &str| {
        let p = dir.join(name);
        if p.is_file() {
            Ok(p)
        } else {
            Err(format!("{}: missing (the dumps of a run: {SETTLED}, {SPREAD}, {FINAL}; {PAIRS} for the contact forces)", p.display()))
        }
    };
    let last = |v: Vec<Particles>| v.into_iter().last().expect("read_particles gives one");
    let settled = last(read_particles(&need(SETTLED)?)?);
    let spread = read_particles(&need(SPREAD)?)?;
    let fin = last(read_particles(&need(FINAL)?)?);
    let pp = dir.join(PAIRS);
    let pairs = if pp.is_file() {
        Some(read_pairs(&pp)?)
    } else {
        None
    };
    Ok(RunDumps {
        settled,
        spread,
        pairs,
        fin,
        dir: dir.to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame {
            time: 1.0 / 3.0,
            x: vec![[0.1, 0.2 + 1e-17, -0.3], [1e-5 / 7.0, 2.0, 3.0]],
            v: vec![[0.0, -1e-300, 5.5], [1.0, 2.0, 3.0]],
            r: vec![2.5e-5, 1.0 / 7e5],
            m: vec![1e-9 / 3.0, 2e-9],
            q: vec![0.0; 2],
            contacts: vec![
                Contact {
                    i: 1,
                    j: Some(0),
                    force: [1e-6 / 3.0, 0.0, -2.0],
                    normal_force: -1e-7,
                },
                Contact {
                    i: 0,
                    j: None,
                    force: [0.0, 0.0, 1.0],
                    normal_force: 1.0,
                },
            ],
            body: vec![0, 1],
            n_plain: 2,
            n_bodies: 2,
            clumps: false,
        }
    }

    #[test]
    fn snapshots_read_back_to_the_bit_and_a_repeated_step_replaces_the_later_ones() {
        let dir = std::env::temp_dir().join(format!("tribospread-dumps-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        clear(&dir).unwrap();
        let (fr, ids) = (frame(), [7u64, 3]);
        let p = dir.join(SPREAD);
        for step in [10, 20, 30, 20, 30] {
            append_particles(&p, step, &ids, &fr).unwrap();
        }
        let snaps = read_particles(&p).unwrap();
        assert_eq!(
            snaps.iter().map(|s| s.step).collect::<Vec<_>>(),
            [10, 20, 30]
        );
        let s = &snaps[2];
        assert_eq!(s.ids, ids);
        assert_eq!(s.time, Some(fr.time));
        assert_eq!((&s.x, &s.v, &s.r, &s.m), (&fr.x, &fr.v, &fr.r, &fr.m));
        let pp = dir.join(PAIRS);
        append_pairs(&pp, 30, &ids, &fr).unwrap();
        let pairs = read_pairs(&pp).unwrap();
        let c = pairs[0].contacts(s, &pp).unwrap();
        assert_eq!(c, fr.contacts);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_bad_row_names_the_file_and_line() {
        let dir =
            std::env::temp_dir().join(format!("tribospread-dumps-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("dump.bad");
        std::fs::write(
            &p,
            "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS mm mm mm\n0 1\n0 1\n0 1\nITEM: ATOMS id radius mass x y z vx vy vz\n1 1e-5 1e-9 0 0 0 0 0 0\n2 1e-5 1e-9 0 zero 0 0 0 0\n",
        )
        .unwrap();
        let e = read_particles(&p).unwrap_err();
        assert!(e.contains("dump.bad:11:") && e.contains("`zero`"), "{e}");
        std::fs::write(
            &p,
            "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\nITEM: ATOMS id x y z\n1 0 0 0\n",
        )
        .unwrap();
        let e = read_particles(&p).unwrap_err();
        assert!(
            e.contains("dump.bad:5:") && e.contains("no column `radius`"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn liggghts_pair_rows_give_the_signed_normal_force_across_a_periodic_side() {
        let dir =
            std::env::temp_dir().join(format!("tribospread-dumps-lig-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("dump.pairs");
        let cols: Vec<String> = (1..=16).map(|k| format!("c_pg[{k}]")).collect();
        // pair 1: i just below y = 0 (box 0..1, periodic), written wrapped at y = 0.995, the
        // contact point unwrapped at y = 0.005: the nearest image gives n̂ = +y, and a
        // repulsive force on i along −y; pair 2: attraction (SJKR) along +x on i, j at +x;
        // pair 3: no overlap (left out)
        let rows = [
            "0.5 0.995 0.5 0.5 0.015 0.5 1 2 1 0 -3e-6 0 2e-2 0.5 0.005 0.5",
            "0.2 0.2 0.2 0.3 0.2 0.2 3 4 0 1e-7 0 0 1e-3 0.25 0.2 0.2",
            "0.2 0.2 0.2 0.3 0.2 0.2 3 1 0 0 0 0 -1e-3 0.25 0.2 0.2",
        ];
        std::fs::write(
            &p,
            format!(
                "ITEM: TIMESTEP\n9\nITEM: NUMBER OF ENTRIES\n3\nITEM: BOX BOUNDS ff pp ff\n0 1\n0 1\n0 1\nITEM: ENTRIES {}\n{}\n",
                cols.join(" "),
                rows.join("\n")
            ),
        )
        .unwrap();
        let pairs = read_pairs(&p).unwrap();
        let e = &pairs[0].entries;
        assert_eq!(e.len(), 3);
        assert_eq!((e[0].id1, e[0].id2), (1, Some(2)));
        assert!(
            (e[0].normal_force - 3e-6).abs() < 1e-18,
            "{}",
            e[0].normal_force
        );
        assert_eq!(e[0].force, [0.0, -3e-6, 0.0]);
        assert!(
            (e[1].normal_force + 1e-7).abs() < 1e-19,
            "{}",
            e[1].normal_force
        );
        let ps = Particles {
            step: 9,
            time: None,
            ids: vec![1, 2, 3, 4],
            x: vec![
                [0.5, 0.99, 0.5],
                [0.5, 0.01, 0.5],
                [0.2; 3],
                [0.3, 0.2, 0.2],
            ],
            v: vec![[0.0; 3]; 4],
            r: vec![0.02; 4],
            m: vec![1.0; 4],
            mol: None,
        };
        let c = pairs[0].contacts(&ps, &p).unwrap();
        assert_eq!(c.len(), 2, "the pair without overlap is left out");
        assert_eq!((c[0].i, c[0].j), (0, Some(1)));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
