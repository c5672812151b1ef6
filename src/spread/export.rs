//! A spreading scenario as a runnable LAMMPS deck (`tribospread spread --export lammps DIR`):
//! the same pile, walls, protocol and contact laws, with dumps that `tribospread measure` reads.
//!
//! The deck is built from the world that [`run::set_up`] builds from the scenario (the same
//! insertion, seed, softened modulus, time step and cohesion scaling), with the mapping of
//! each material pair's laws that `dem::export` gives (`contact_args`):
//! - the pile as `particles.data` (`read_data`, `atom_style sphere`);
//! - the plate, and the glass sides, as `fix wall/gran/region` on plane regions; periodic sides
//!   as a periodic y boundary; open sides as a shrink-wrapped one;
//! - the blade as a `block` region (`side out`) under `fix wall/gran/region`: down to the plate
//!   during the settle phase; from the blade's start raised to the gap and moving with
//!   `move v_bladex NULL NULL` (x = blade speed × time since the start, held at its last value
//!   from the blade's stop on, so that the blade rests where it stopped during the relax phase);
//!   LAMMPS takes the wall velocity from the region's motion. The fix is replaced once, at the
//!   start, where the blade's contacts begin a new tangential history (this engine keeps the
//!   blade's histories as the gap opens);
//! - each gate (`[[process.gates]]`) as a plane region whose fix is added at the first step at or
//!   after `active_s[0]` and removed (`unfix`) at the first step at or after `active_s[1]`: the
//!   run is split into `run` segments at these steps and at the blade's start and stop;
//! - gravity, the time step, the neighbour skin of the engine;
//! - the dumps of `dumps` (`write_dump` at the end of the settle and relax phases; during the
//!   spread phase `dump custom` of the particles and `dump local` of `compute property/local
//!   patom1 patom2` with `compute pair/local dist force fx fy fz p1 p2 p3` at the steps the
//!   recorders sample, chosen by an equal-style variable through `dump_modify every`), all at
//!   full precision and sorted by atom id;
//! - clumps as rigid bodies (`fix rigid/small` with this engine's mass, centre and inertia in
//!   `bodies.txt`, [`dem::export`]); the particle dumps then carry the clump of each sphere
//!   (`mol`), so that `measure` counts bodies as the run does;
//! - `run.sh` running it on N MPI ranks.
//!
//! What LAMMPS' granular package cannot express (local damping among it) is refused naming the
//! scenario key and the reason ([`refuse`]), never dropped.

use std::fmt::Write as _;

use dem::export as dx;

use super::config::{CohesionLaw, Electrostatics, RollingLawKey, Sides, SpreadSpec};
use super::run::{self, BLADE};
use super::{dumps, RunOptions};

/// The deck's files.
#[derive(Debug, Clone)]
pub struct SpreadDeck {
    /// `in.tribospread`.
    pub input: String,
    /// `particles.data`.
    pub data: String,
    /// `run.sh`.
    pub run_sh: String,
    /// Other files of the deck (name, contents): the LIGGGHTS deck's blade meshes.
    pub extra: Vec<(String, String)>,
    /// Spheres in the deck.
    pub particles: usize,
    /// Steps of the whole run.
    pub steps: u64,
    /// Time step (s).
    pub dt_s: f64,
}

/// The scenario's features that neither engine's granular laws express (electrostatics,
/// capillary bridges, a wall pair's own cohesion), as one error naming the key; `engine` names
/// the target.
pub(super) fn refuse_common(spec: &SpreadSpec, engine: &str) -> Result<(), String> {
    let no = |key: &str, why: &str| Err(format!("cannot export to {engine}: key '{key}': {why}"));
    if spec.electrostatics == Electrostatics::On {
        return no(
            "electrostatics",
            &format!("\"on\": charges, the field stage and the conducting-particle forces have no {engine} granular equivalent"),
        );
    }
    if spec.capillary.relative_humidity > 0.0 {
        return no(
            "capillary.relative_humidity",
            &format!("capillary bridges are not a {engine} granular law (set it to 0 to export)"),
        );
    }
    if spec.geometry().local_damping > 0.0 {
        return no(
            "domain.local_damping",
            &format!("local (Cundall) damping is not a {engine} integrator option (set it to 0 to export)"),
        );
    }
    let p = &spec.powder;
    for (key, set) in [
        ("powder.cohesion_steel", p.cohesion_steel.is_some()),
        ("powder.cohesion_glass", p.cohesion_glass.is_some()),
        (
            "powder.surface_energy_steel_j_m2",
            p.surface_energy_steel_j_m2.is_some(),
        ),
        (
            "powder.surface_energy_glass_j_m2",
            p.surface_energy_glass_j_m2.is_some(),
        ),
        (
            "powder.cohesion_energy_density_steel_j_m3",
            p.cohesion_energy_density_steel_j_m3.is_some(),
        ),
        (
            "powder.cohesion_energy_density_glass_j_m3",
            p.cohesion_energy_density_glass_j_m3.is_some(),
        ),
    ] {
        if set {
            return no(
                key,
                "a wall pair's own cohesion is not written into the deck (every pair takes the particle-particle law there; remove the key to export)",
            );
        }
    }
    Ok(())
}

/// The scenario's clumps, refused naming `powder.shape` (the LIGGGHTS deck).
pub(super) fn refuse_clumps(
    spec: &SpreadSpec,
    w: &dem::world::World,
    engine: &str,
    how: &str,
) -> Result<(), String> {
    if !w.clumps.is_empty() {
        return Err(format!(
            "cannot export to {engine}: key 'powder.shape': \"{}\" builds multi-sphere clumps: {how}",
            spec.powder.shape
        ));
    }
    Ok(())
}

/// The scenario's features that LAMMPS' granular package cannot express, as one error naming
/// the key and the reason.
pub fn refuse(spec: &SpreadSpec) -> Result<(), String> {
    let no = |key: &str, why: &str| Err(format!("cannot export to LAMMPS: key '{key}': {why}"));
    refuse_common(spec, "LAMMPS")?;
    if spec.powder.cohesion == CohesionLaw::Sjkr {
        return no(
            "powder.cohesion",
            "\"sjkr\": the SJKR cohesion has no pair_style granular form (use \"dmt\" or \"off\")",
        );
    }
    if spec.powder.rolling_friction > 0.0 && spec.powder.rolling_law == RollingLawKey::Epsd {
        return no(
            "powder.rolling_friction",
            "the EPSD rolling law (powder.rolling_law = \"epsd\", stiffness from the contact radius) has no LAMMPS form (set it to 0, or use powder.rolling_law = \"sds\" with rolling_stiffness_n_m and rolling_damping_n_s_m)",
        );
    }
    Ok(())
}

/// The first step at or after time `t` (s) at time step `dt`; `None` for +∞.
pub(super) fn step_at(t: f64, dt: f64) -> Option<u64> {
    if t == f64::INFINITY {
        None
    } else if t <= 0.0 {
        Some(0)
    } else {
        Some((t / dt).ceil() as u64)
    }
}

/// A gate of the deck: its index in `[[process.gates]]`, id, the step its wall is added at and
/// the step it is removed at (`None`: never).
pub(super) struct GateSteps {
    pub index: usize,
    pub id: String,
    pub on: u64,
    pub off: Option<u64>,
}

/// The gates that act during a run of `end` steps of `dt` (s).
pub(super) fn gate_steps(spec: &SpreadSpec, dt: f64, end: u64) -> Vec<GateSteps> {
    spec.process
        .gates
        .iter()
        .enumerate()
        .filter_map(|(i, g)| {
            let on = step_at(g.active_s[0], dt)?;
            let off = step_at(g.active_s[1], dt);
            (on < end && off.is_none_or(|o| o > on)).then(|| GateSteps {
                index: i,
                id: format!("gate{}", i + 1),
                on,
                off,
            })
        })
        .collect()
}

/// The steps the run is split at: the phases' ends `s0`, `s1`, `end` and the gates' steps.
pub(super) fn run_stops(s0: u64, s1: u64, end: u64, gates: &[GateSteps]) -> Vec<u64> {
    let mut stops: Vec<u64> = vec![s0, s1, end];
    for g in gates {
        stops.push(g.on);
        stops.extend(g.off.filter(|&o| o < end));
    }
    stops.retain(|&s| s <= end);
    stops.sort_unstable();
    stops.dedup();
    stops
}

/// The equal-style variables of the spread phase's dump steps (`v_dumpnext`: the next step a
/// recorder samples, every `every` steps (samples), every `frame_every` (frames) and the phase's
/// last, `s0`..`s1`; past the phase a step beyond the run). Both engines' syntax.
pub(super) fn dump_step_variables(
    s0: u64,
    s1: u64,
    end: u64,
    every: u64,
    frame_every: u64,
) -> String {
    format!(
        "# the spread phase's dump steps: every {every} steps (samples), every {frame_every} (frames) and its last\n\
         variable dumpsample equal \"{s0}+(floor((step-{s0})/{every})+1)*{every}\"\n\
         variable dumpframe equal \"{s0}+(floor((step-{s0})/{frame_every})+1)*{frame_every}\"\n\
         variable dumpfirst equal \"(v_dumpsample<v_dumpframe)*v_dumpsample+(v_dumpsample>=v_dumpframe)*v_dumpframe\"\n\
         variable dumpnext equal \"(step<{s1})*((v_dumpfirst<{s1})*v_dumpfirst+(v_dumpfirst>={s1})*{s1})+(step>={s1})*({end}+1000000000)\"\n"
    )
}

/// The deck of `spec`, or why it cannot be written.
pub fn lammps_deck(spec: &SpreadSpec) -> Result<SpreadDeck, String> {
    spec.validate()?;
    refuse(spec)?;
    let pile = run::insertion(spec)?;
    let st = run::set_up(spec, pile, &RunOptions::default())?;
    let w = &st.world;
    if !w.clumps.is_empty() && w.model.clump_mass != dem::rigid::contact_mass::ClumpMass::Body {
        return Err(format!(
            "cannot export to LAMMPS: key 'powder.clump_mass': \"exact\" (the default): LAMMPS damps a rigid body's member with the body's mass; set it to \"body\" to export the clumps of powder.shape = \"{}\"",
            spec.powder.shape
        ));
    }
    dx::refuse_unmapped_contacts(w)?;
    let types = dx::particle_types(w);
    let l = &st.layout;
    let q = &spec.process;
    let dt = l.dt;
    let (s0, n, r) = (l.settle_steps, l.spread_steps, l.relax_steps);
    let (s1, end) = (s0 + n, s0 + n + r);
    let vb = q.blade_speed_m_s;
    let b = l.blade;
    let steel = w.walls[BLADE].material;

    let mut f = String::new();
    let _ = writeln!(
        f,
        "# LAMMPS deck of the spreading scenario `{}` written by `tribospread spread --export lammps`\n\
         # (pair_style granular, units SI). Run: bash run.sh [ranks]; measure: tribospread measure DIR --scenario FILE\n\
         # steps: settle 0-{s0}, spread {s0}-{s1} (blade at {vb} m/s), relax {s1}-{end}; dt {dt:e} s",
        spec.name
    );
    f.push_str(&dx::script_head(w, &types)?);
    let region_plane = |f: &mut String, id: &str, p: [f64; 3], nrm: [f64; 3]| {
        let _ = writeln!(
            f,
            "region {id} plane {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} side in units box",
            p[0], p[1], p[2], nrm[0], nrm[1], nrm[2]
        );
    };
    // fixed walls: the plate, the glass sides
    for (k, wall) in w.walls.iter().enumerate() {
        if k == BLADE || wall.active != [f64::NEG_INFINITY, f64::INFINITY] {
            continue;
        }
        let dem::walls::WallShape::Plane(p) = &wall.shape else {
            return Err(format!(
                "cannot export to LAMMPS: wall `{}` is not a plane",
                wall.name
            ));
        };
        let id = format!("wall{k}");
        let _ = writeln!(f, "# {}", wall.name);
        region_plane(&mut f, &id, p.point, p.normal);
        f.push_str(&dx::wall_fixes(
            w,
            &types,
            &id,
            &id,
            wall.material,
            &wall.name,
        )?);
    }
    // the blade: a block, side out
    let block = |f: &mut String, id: &str, x0: f64, z0: f64, moving: bool| {
        let _ = writeln!(
            f,
            "region {id} block {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} side out{} units box",
            x0,
            x0 + b.thickness,
            -1e-3,
            b.width + 1e-3,
            z0,
            b.top,
            if moving { " move v_bladex NULL NULL" } else { "" }
        );
    };
    // gates: (index, region id, on step, off step)
    let gates = gate_steps(spec, dt, end);
    let gate_wall = |i: usize| &w.walls[w.walls.len() - q.gates.len() + i];
    let add_gate = |f: &mut String, i: usize, id: &str| -> Result<(), String> {
        let g = &q.gates[i];
        let wall = gate_wall(i);
        let _ = writeln!(f, "# gate `{}`", wall.name);
        let nrm: f64 = g.normal.iter().map(|x| x * x).sum::<f64>().sqrt();
        region_plane(f, id, g.point_m, g.normal.map(|x| x / nrm));
        f.push_str(&dx::wall_fixes(
            w,
            &types,
            id,
            id,
            wall.material,
            &wall.name,
        )?);
        Ok(())
    };
    let _ = writeln!(f, "# blade, gap closed (settle phase)");
    block(&mut f, "blade_closed", b.x_rear0, 0.0, false);
    f.push_str(&dx::wall_fixes(
        w,
        &types,
        "blade",
        "blade_closed",
        steel,
        "blade",
    )?);
    f.push_str(&dx::script_dynamics(w));
    let _ = writeln!(
        f,
        "thermo_style custom step time atoms {} cpu\nthermo {}\nthermo_modify norm no",
        dx::kinetic_energy_column(w),
        (end / 100).max(1)
    );
    let _ = writeln!(
        f,
        "compute pp all property/local patom1 patom2\ncompute pf all pair/local dist force fx fy fz p1 p2 p3"
    );
    let (every, frame_every) = (l.sample_every, l.frame_every);
    f.push_str(&dump_step_variables(s0, s1, end, every, frame_every));
    let _ = writeln!(
        f,
        "variable bladex equal \"{vb:.17e}*((step<{s1})*step+(step>={s1})*{s1}-{s0})*{dt:.17e}\""
    );
    let particle_cols = dumps::particle_columns(!w.clumps.is_empty());
    let modify = "modify sort id time yes format float %.17g";
    let events = |f: &mut String, at: u64| -> Result<(), String> {
        for g in &gates {
            if g.off == Some(at) && g.on < at {
                let _ = writeln!(f, "# gate `{}` removed", gate_wall(g.index).name);
                f.push_str(&dx::unfix_walls(&types, &g.id));
            }
        }
        for g in &gates {
            if g.on == at {
                add_gate(f, g.index, &g.id)?;
            }
        }
        if at == s0 {
            let _ = writeln!(
                f,
                "# end of the settle phase: the gap opens, the blade moves\n\
                 write_dump all custom {} {particle_cols} {modify}",
                dumps::SETTLED
            );
            f.push_str(&dx::unfix_walls(&types, "blade"));
            block(f, "blade_moving", b.x_rear0, q.gap_m, true);
            f.push_str(&dx::wall_fixes(
                w,
                &types,
                "blade",
                "blade_moving",
                steel,
                "blade",
            )?);
            let _ = writeln!(
                f,
                "dump spread all custom 1 {} {particle_cols}\ndump_modify spread sort id time yes format float %.17g every v_dumpnext\n\
                 dump pairs all local 1 {} c_pp[1] c_pp[2] c_pf[1] c_pf[2] c_pf[3] c_pf[4] c_pf[5] c_pf[6] c_pf[7] c_pf[8]\n\
                 dump_modify pairs time yes format float %.17g every v_dumpnext",
                dumps::SPREAD,
                dumps::PAIRS
            );
        }
        if at == s1 {
            let _ = writeln!(
                f,
                "# end of the spread phase: the blade stops where it is (v_bladex stays at its value)\nundump spread\nundump pairs"
            );
        }
        if at == end {
            let _ = writeln!(
                f,
                "# end of the relax phase\nwrite_dump all custom {} {particle_cols} {modify}",
                dumps::FINAL
            );
        }
        Ok(())
    };
    if !w.clumps.is_empty() {
        f.push_str(&dx::bodies_dump(dx::BODIES_FINAL, end));
    }
    let stops = run_stops(s0, s1, end, &gates);
    let mut at = 0u64;
    events(&mut f, 0)?;
    for s in stops {
        if s > at {
            let _ = writeln!(f, "run {}", s - at);
            at = s;
            events(&mut f, at)?;
        }
    }
    let _ = writeln!(f, "write_data final.data nocoeff");
    Ok(SpreadDeck {
        input: f,
        data: dx::data_file(w, &types),
        run_sh: dx::run_sh(),
        extra: dx::bodies_file(w)
            .map(|b| vec![(dx::BODIES_FILE.to_string(), b)])
            .unwrap_or_default(),
        particles: w.spheres.len(),
        steps: end,
        dt_s: dt,
    })
}

/// Writes the deck's files into `dir`; the paths written.
pub fn write(deck: &SpreadDeck, dir: &std::path::Path) -> Result<Vec<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut out = Vec::new();
    let files = [
        ("in.tribospread", &deck.input),
        ("particles.data", &deck.data),
        ("run.sh", &deck.run_sh),
    ];
    let extra = deck.extra.iter().map(|(n, t)| (n.as_str(), t));
    for (name, text) in files.into_iter().chain(extra) {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))?;
        out.push(p.display().to_string());
    }
    Ok(out)
}

/// Sides of the scenario as the deck writes them, for the CLI's message.
pub fn sides_name(s: Sides) -> &'static str {
    match s {
        Sides::Glass => "glass planes",
        Sides::Periodic => "periodic",
        Sides::None => "open",
    }
}
