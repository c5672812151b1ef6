//! A spreading scenario as a runnable LIGGGHTS-PUBLIC 3.8 deck (`tribospread spread --export
//! liggghts DIR`): the same pile, walls, protocol and contact laws as the LAMMPS deck
//! ([`super::export`], whose schedule of phases, gates and dump steps it shares), in LIGGGHTS'
//! syntax, with dumps that `tribospread measure` reads.
//!
//! The deck is built from the world that [`run::set_up`] builds from the scenario, with the
//! mapping of the contact laws that `dem::export_liggghts` gives (Hertz with the dashpot of the
//! restitution, `tangential history`, `cohesion sjkr`, `rolling_friction epsd3` with Ai et al.'s
//! stiffness; its module doc lists where LIGGGHTS' laws differ):
//! - the pile as `particles.data` (`read_data`, `atom_style granular`), one atom type per
//!   material: the powder, then the steel of the plate and blade and the glass of the sides
//!   and gates;
//! - the box of the engine's domain with fixed (`f`) boundaries (what leaves it is lost, as in
//!   this engine), periodic in y for periodic sides; `processors * 1 1` splits it along the
//!   travel;
//! - the plate, the glass sides and the gates as `primitive` plane walls (`xplane`, `yplane`,
//!   `zplane`; a gate whose normal is not along an axis is refused);
//! - the blade as two meshes of its box written by us (`blade_closed.stl`, down to the plate,
//!   and `blade_moving.stl`, raised to the gap; faces cut into squares of at most 0.1 mm):
//!   the closed one's `fix wall/gran` acts during the settle phase; at the blade's start it is
//!   removed and the raised one's added, moved by `fix move/mesh ... linear` at the blade
//!   speed until the blade's stop, where the motion is removed and the mesh rests where it
//!   stopped. The raised blade's contacts begin a new tangential history;
//! - each gate's wall added at the first step at or after `active_s[0]` and removed at the
//!   first step at or after `active_s[1]`: the run is split into `run` segments at these steps
//!   and at the blade's start and stop;
//! - gravity, the time step, the neighbour skin of the engine;
//! - the dumps of `dumps`: `dump.settled` and `dump.final` written by a `dump` and a `run 0` at
//!   the ends of the settle and relax phases; during the spread phase `dump custom` of the
//!   particles and `dump local` of `compute pair/gran/local pos id force delta contactPoint`
//!   (positions, ids, the force on the first atom, the overlap and the contact point, from
//!   which `measure` takes the normal) at the steps the recorders sample, chosen by an
//!   equal-style variable through `dump_modify every`; all at full precision (`%.17g`), the
//!   particles sorted by id;
//! - `run.sh` running it on N MPI ranks.
//!
//! What LIGGGHTS cannot express is refused naming the scenario key: electrostatics, capillary
//! bridges, DMT cohesion (use `cohesion = "sjkr"` or `"off"`), clumps.

use std::fmt::Write as _;

use dem::export as dx;
use dem::export_liggghts as lx;

use super::config::{CohesionLaw, SpreadSpec};
use super::export::{self as ex, SpreadDeck};
use super::run::{self, BLADE};
use super::{dumps, RunOptions};

/// Largest side of a blade mesh's squares (m).
const MESH_CELL_M: f64 = 1e-4;

/// The scenario's features that LIGGGHTS cannot express, as one error naming the key.
pub fn refuse(spec: &SpreadSpec) -> Result<(), String> {
    ex::refuse_common(spec, "LIGGGHTS")?;
    if spec.powder.cohesion == CohesionLaw::Dmt && spec.powder.surface_energy_j_m2 > 0.0 {
        return Err("cannot export to LIGGGHTS: key 'powder.cohesion': \"dmt\": DMT cohesion has no LIGGGHTS form (use \"sjkr\" with powder.cohesion_energy_density_j_m3, or \"off\")".into());
    }
    Ok(())
}

/// An ASCII STL of the box `lo`..`hi`, each face cut into squares of at most
/// [`MESH_CELL_M`], two triangles each, normals outward.
pub fn box_stl(name: &str, lo: [f64; 3], hi: [f64; 3]) -> String {
    let mut s = format!("solid {name}\n");
    // each face: the fixed axis k at lo or hi, spanned by axes u and v (right-handed with the
    // outward normal)
    for k in 0..3 {
        let (u, v) = ((k + 1) % 3, (k + 2) % 3);
        for (c, sign) in [(lo[k], -1.0), (hi[k], 1.0)] {
            let nu = (((hi[u] - lo[u]) / MESH_CELL_M).ceil() as usize).max(1);
            let nv = (((hi[v] - lo[v]) / MESH_CELL_M).ceil() as usize).max(1);
            let at = |i: usize, j: usize| {
                let mut p = [0.0; 3];
                p[k] = c;
                p[u] = lo[u] + (hi[u] - lo[u]) * i as f64 / nu as f64;
                p[v] = lo[v] + (hi[v] - lo[v]) * j as f64 / nv as f64;
                p
            };
            let mut n = [0.0; 3];
            n[k] = sign;
            for i in 0..nu {
                for j in 0..nv {
                    let (a, b, c2, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                    // u × v = +k: counter-clockwise seen from +k
                    let tris = if sign > 0.0 {
                        [[a, b, c2], [a, c2, d]]
                    } else {
                        [[a, c2, b], [a, d, c2]]
                    };
                    for t in tris {
                        let _ = writeln!(s, "facet normal {} {} {}\nouter loop", n[0], n[1], n[2]);
                        for p in t {
                            let _ = writeln!(s, "vertex {:.17e} {:.17e} {:.17e}", p[0], p[1], p[2]);
                        }
                        let _ = writeln!(s, "endloop\nendfacet");
                    }
                }
            }
        }
    }
    let _ = writeln!(s, "endsolid {name}");
    s
}

/// The LIGGGHTS deck of `spec`, or why it cannot be written.
pub fn liggghts_deck(spec: &SpreadSpec) -> Result<SpreadDeck, String> {
    spec.validate()?;
    refuse(spec)?;
    let pile = run::insertion(spec)?;
    let st = run::set_up(spec, pile, &RunOptions::default())?;
    let w = &st.world;
    ex::refuse_clumps(
        spec,
        w,
        "LIGGGHTS",
        "LIGGGHTS-PUBLIC builds fix multisphere bodies only from its own templates at insertion, not at given positions and orientations (use \"spheres\", or export to LAMMPS, which takes clumps as rigid bodies)",
    )?;
    lx::refuse_unmapped_contacts(w)?;
    let types = lx::Types::of(w, &[]);
    let l = &st.layout;
    let q = &spec.process;
    let dt = l.dt;
    let (s0, n, r) = (l.settle_steps, l.spread_steps, l.relax_steps);
    let (s1, end) = (s0 + n, s0 + n + r);
    let vb = q.blade_speed_m_s;
    let b = l.blade;
    let steel = w.walls[BLADE].material;
    let d = &w.domain;
    let bc = d.periodic.map(|p| if p { "p" } else { "f" });

    let mut f = String::new();
    let _ = writeln!(
        f,
        "# LIGGGHTS deck of the spreading scenario `{}` written by `tribospread spread --export liggghts`\n\
         # (pair_style gran, units SI). Run: bash run.sh [ranks]; measure: tribospread measure DIR --scenario FILE\n\
         # steps: settle 0-{s0}, spread {s0}-{s1} (blade at {vb} m/s), relax {s1}-{end}; dt {dt:e} s",
        spec.name
    );
    f.push_str(&lx::script_head(w, &types, bc, "processors * 1 1\n")?);
    // fixed walls: the plate, the glass sides
    for (k, wall) in w.walls.iter().enumerate() {
        if k == BLADE || wall.active != [f64::NEG_INFINITY, f64::INFINITY] {
            continue;
        }
        let dem::walls::WallShape::Plane(p) = &wall.shape else {
            return Err(format!(
                "cannot export to LIGGGHTS: wall `{}` is not a plane",
                wall.name
            ));
        };
        let _ = writeln!(f, "# {}", wall.name);
        f.push_str(&lx::plane_wall(
            w,
            &types,
            &format!("wall{k}"),
            p.point,
            p.normal,
            wall.material,
            &wall.name,
        )?);
    }
    // the blade: its box as two meshes, inside the box's y range
    let eps = 1e-9;
    let (y0, y1) = (
        (-1e-3f64).max(d.lo[1] + eps),
        (b.width + 1e-3).min(d.hi[1] - eps),
    );
    let blade_box = |z0: f64| ([b.x_rear0, y0, z0], [b.x_rear0 + b.thickness, y1, b.top]);
    let (c_lo, c_hi) = blade_box(0.0);
    let (m_lo, m_hi) = blade_box(q.gap_m);
    let extra = vec![
        (
            "blade_closed.stl".to_string(),
            box_stl("blade_closed", c_lo, c_hi),
        ),
        (
            "blade_moving.stl".to_string(),
            box_stl("blade_moving", m_lo, m_hi),
        ),
    ];
    let steel_t = types.of_material(steel);
    let _ = writeln!(
        f,
        "# blade: gap closed (settle phase) and raised to the gap (from the blade's start)\n\
         fix blade_closed all mesh/surface file blade_closed.stl type {steel_t}\n\
         fix blade_moving all mesh/surface file blade_moving.stl type {steel_t}"
    );
    f.push_str(&lx::mesh_wall(w, "blade", "blade_closed")?);
    let gates = ex::gate_steps(spec, dt, end);
    let gate_wall = |i: usize| &w.walls[w.walls.len() - q.gates.len() + i];
    f.push_str(&dx::script_dynamics(w));
    // (LIGGGHTS wants the pair compute defined before the first run)
    let _ = writeln!(
        f,
        "compute pg all pair/gran/local pos id force delta contactPoint"
    );
    let _ = writeln!(
        f,
        "thermo_style custom step time atoms ke cpu\nthermo {}\nthermo_modify norm no lost ignore",
        (end / 100).max(1)
    );
    f.push_str(&ex::dump_step_variables(
        s0,
        s1,
        end,
        l.sample_every,
        l.frame_every,
    ));
    let particle_cols = dumps::PARTICLE_COLUMNS;
    let n_cols = particle_cols.split_whitespace().count();
    let events = |f: &mut String, at: u64| -> Result<(), String> {
        for g in &gates {
            if g.off == Some(at) && g.on < at {
                let _ = writeln!(
                    f,
                    "# gate `{}` removed\nunfix {}",
                    gate_wall(g.index).name,
                    g.id
                );
            }
        }
        for g in &gates {
            if g.on == at {
                let gate = &q.gates[g.index];
                let wall = gate_wall(g.index);
                let _ = writeln!(f, "# gate `{}`", wall.name);
                f.push_str(&lx::plane_wall(
                    w,
                    &types,
                    &g.id,
                    gate.point_m,
                    gate.normal,
                    wall.material,
                    &wall.name,
                )?);
            }
        }
        if at == s0 {
            let _ = writeln!(
                f,
                "# end of the settle phase: the gap opens, the blade moves"
            );
            f.push_str(&lx::dump_now("settled", dumps::SETTLED, particle_cols));
            let _ = writeln!(
                f,
                "unfix blade\nfix blade_motion all move/mesh mesh blade_moving linear {vb:.17e} 0.0 0.0"
            );
            f.push_str(&lx::mesh_wall(w, "blade", "blade_moving")?);
            let _ = writeln!(
                f,
                "dump spread all custom 1 {} {particle_cols}\n\
                 dump_modify spread sort id every v_dumpnext format \"{}\"\n\
                 dump pairs all local 1 {} {}\n\
                 dump_modify pairs every v_dumpnext format \"{}\"",
                dumps::SPREAD,
                lx::full_precision(n_cols, 2),
                dumps::PAIRS,
                (1..=16)
                    .map(|k| format!("c_pg[{k}]"))
                    .collect::<Vec<_>>()
                    .join(" "),
                lx::full_precision(16, 0)
            );
        }
        if at == s1 {
            let _ = writeln!(
                f,
                "# end of the spread phase: the blade stops where it is\nunfix blade_motion\nundump spread\nundump pairs"
            );
        }
        if at == end {
            let _ = writeln!(f, "# end of the relax phase");
            f.push_str(&lx::dump_now("final", dumps::FINAL, particle_cols));
        }
        Ok(())
    };
    let mut at = 0u64;
    events(&mut f, 0)?;
    for s in ex::run_stops(s0, s1, end, &gates) {
        if s > at {
            let _ = writeln!(f, "run {}", s - at);
            at = s;
            events(&mut f, at)?;
        }
    }
    Ok(SpreadDeck {
        input: f,
        data: lx::data_file(w, &types, d.lo, d.hi),
        run_sh: lx::run_sh(),
        extra,
        particles: w.spheres.len(),
        steps: end,
        dt_s: dt,
    })
}
