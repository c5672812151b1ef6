//! A DEM world as a runnable LAMMPS input deck (`pair_style granular`, LAMMPS 2021 syntax): the
//! particles as a `read_data` file, one `pair_coeff` per material pair, one `fix wall/gran/region`
//! per plane wall and particle material, gravity, the time step, the run, particle dumps and a
//! final `write_data` that [`crate::lammps_data::read`] reads back.
//!
//! **How each law maps** (so that LAMMPS computes the same forces):
//! - *Moduli.* LAMMPS takes an explicit pair's E and ν as those of two identical bodies,
//!   E_eff = E/(2(1 − ν²)) and G_eff = E/(4(2 − ν)(1 + ν)); a granular wall has
//!   E_eff = E/(2(1 − ν)) and the same G_eff. Each pair and wall gets the (E, ν) that give this
//!   engine's E* and G* of the two materials (simulated moduli), solved from G*/E*.
//! - *Damping.* Every damping law here is F_d = −ĉ √(m* k_n) v_n with k_n = 4/3 E* a, as LAMMPS
//!   `damping tsuji` with ĉ = α(e) (Tsuji's polynomial): the deck passes the e′ with α(e′) = ĉ,
//!   so the dashpot is the same whatever law chose ĉ (a ĉ above α(0) = 1.2728 is refused).
//! - *Normal.* `dmt` with γ as below, γ = 0 without cohesion: LAMMPS' Coulomb limit is then
//!   |F_Hertz + F_pull-off|, the elastic force as here; with `hertz/material` it would count the
//!   dashpot too, and an oblique, spinning impact would leave with a few per cent more
//!   tangential impulse.
//! - *Tangential.* `mindlin` with k_t = 8 G* a written out (8 G* of the pair, not `NULL`, whose
//!   wall form in LAMMPS 2021 derives another stiffness), the tangential damping ratio and μ_s.
//! - *Rolling.* `sds` with the same k_roll, γ_roll, μ_r; the EPSD laws (k_r ∝ the contact
//!   radius) have no LAMMPS form and are refused.
//! - *Cohesion.* `dmt` with γ as the contact law here uses it (scaled with a softened modulus,
//!   [`crate::contact::dmt::CohesionScaling`]; pull-off 4πγR*, raising the Coulomb limit as
//!   here); `twisting marshall` when twisting is on.
//!
//! The pieces are public — [`data_file`], [`contact_args`] (the mapping of one material pair),
//! [`script_head`], [`wall_fixes`], [`script_dynamics`], [`run_sh`] and
//! [`refuse_unmapped_contacts`] — so that a deck with another protocol (the spreading
//! scenario's moving blade and gates) is written with the same mapping.
//!
//! - *Clumps.* Each clump is a LAMMPS rigid body (`fix rigid/small molecule`): its members carry
//!   the molecule id of the clump (`fix property/atom mol`, the data file's `Molecules` section,
//!   0 for a plain sphere) and image flags that keep each body whole across periodic sides; the
//!   body's mass, centre of mass, world inertia tensor, velocity and angular momentum are this
//!   engine's, given in `bodies.txt` (`infile`), so LAMMPS does not recompute them from the
//!   overlapping members; gravity acts at the centre of mass (`gravity` keyword); contacts
//!   inside a body are excluded (`neigh_modify exclude molecule/intra`). LAMMPS damps a member's
//!   contacts with the body's mass, so only `clump_mass = "body"` is exported.
//!
//! Refused with a message naming the feature (never dropped): charges and the field stage,
//! clumps with the exact contact mass, the extra pair terms (van der Waals, capillary bridges, contact potential, SJKR),
//! other cohesion limits, moving walls and blades, walls with an active window.

use crate::contact::damping::{damping_constant, tsuji_alpha};
use crate::contact::rolling::RollingLaw;
use crate::contact::CohesionLimit;
use crate::laws::hertz::{effective_modulus, effective_shear_modulus};
use crate::walls::WallShape;
use crate::world::World;
use std::fmt::Write as _;

/// The deck's files: the input script, the data file's contents and a launcher.
#[derive(Debug, Clone)]
pub struct LammpsDeck {
    /// `in.tribospread`.
    pub input: String,
    /// `particles.data`.
    pub data: String,
    /// `run.sh`.
    pub run_sh: String,
    /// `bodies.txt`, the rigid bodies' `infile` ([`bodies_file`]); `None` without clumps.
    pub bodies: Option<String>,
}

/// The `fix rigid/small` of a deck with clumps, whose `infile` is [`BODIES_FILE`].
pub const RIGID_FIX: &str = "clumps";
/// The rigid bodies' `infile` of a deck with clumps.
pub const BODIES_FILE: &str = "bodies.txt";

/// What the deck runs and writes.
#[derive(Debug, Clone, Copy)]
pub struct DeckOptions {
    /// Steps to run.
    pub steps: u64,
    /// Particle dump interval, steps (0: none).
    pub dump_every: u64,
    /// Thermo output interval, steps.
    pub thermo_every: u64,
}

/// Young's modulus and Poisson ratio that LAMMPS, reading them as two identical bodies
/// (`wall = false`: E/(2(1 − ν²)); `wall = true`: E/(2(1 − ν))), turns into `e_star` and the
/// shear modulus `g_star` (E/(4(2 − ν)(1 + ν)) in both). Err when no ν in (−1, 0.5] does.
pub fn lammps_moduli(e_star: f64, g_star: f64, wall: bool) -> Result<(f64, f64), String> {
    let ratio = |nu: f64| {
        let e = if wall {
            1.0 / (2.0 * (1.0 - nu))
        } else {
            1.0 / (2.0 * (1.0 - nu * nu))
        };
        (1.0 / (4.0 * (2.0 - nu) * (1.0 + nu))) / e
    };
    let target = g_star / e_star;
    // G/E falls with ν over (−1, 0.5] for both conventions: bisect
    let (mut lo, mut hi) = (-0.999_999, 0.5);
    if !(target <= ratio(lo) && target >= ratio(hi)) {
        return Err(format!(
            "G*/E* = {target:.4} has no LAMMPS {} equivalent (it needs ν outside (-1, 0.5])",
            if wall { "wall" } else { "pair" }
        ));
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let nu = 0.5 * (lo + hi);
    let e = if wall {
        e_star * 2.0 * (1.0 - nu)
    } else {
        e_star * 2.0 * (1.0 - nu * nu)
    };
    Ok((e, nu))
}

/// The restitution e′ LAMMPS `damping tsuji` turns into the damping constant `c_hat`
/// (α(e′) = ĉ, α Tsuji's polynomial, decreasing on [0, 1]).
pub fn tsuji_restitution_for(c_hat: f64) -> Result<f64, String> {
    if c_hat <= 0.0 {
        return Ok(1.0);
    }
    if c_hat > tsuji_alpha(0.0) {
        return Err(format!(
            "the damping constant {c_hat:.4} exceeds what LAMMPS damping tsuji can give (α(0) = {:.4})",
            tsuji_alpha(0.0)
        ));
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tsuji_alpha(mid) > c_hat {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The LAMMPS atom types of `world`'s particle materials in use: type k + 1 is material
/// `types[k]`.
pub fn particle_types(world: &World) -> Vec<u16> {
    let mut used: Vec<u16> = world.spheres.material.clone();
    used.sort_unstable();
    used.dedup();
    used
}

/// The atom type (from 1) of material `mat` among `types` ([`particle_types`]).
pub fn type_of(types: &[u16], mat: u16) -> usize {
    types.iter().position(|&u| u == mat).map_or(0, |k| k + 1)
}

/// The `read_data` file of `world`'s spheres (`atom_style sphere`): positions, diameters,
/// densities, velocities and angular velocities at full precision, in storage order.
pub fn data_file(world: &World, types: &[u16]) -> String {
    data_file_in(world, types, types.len(), bounds(world), "Atoms # sphere")
}

/// The `read_data` file of `world`'s spheres with `n_types` atom types (particle material k is
/// type k + 1 of `types`), the box `lo`..`hi` and the `Atoms` section's header line `atoms`:
/// `id type diameter density x y z` rows, then `Velocities` (v, ω) rows, in storage order.
pub fn data_file_in(
    world: &World,
    types: &[u16],
    n_types: usize,
    (lo, hi): ([f64; 3], [f64; 3]),
    atoms: &str,
) -> String {
    let s = &world.spheres;
    let mut d = String::new();
    let _ = writeln!(d, "# tribospread export: {} particles", s.len());
    let _ = writeln!(d, "\n{} atoms\n{} atom types\n", s.len(), n_types);
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(d, "{:.17e} {:.17e} {axis}lo {axis}hi", lo[k], hi[k]);
    }
    let _ = writeln!(d, "\n{atoms}\n");
    let bodies = member_images(world);
    for i in 0..s.len() {
        let r = s.radius[i];
        let density = s.mass[i] / (4.0 / 3.0 * std::f64::consts::PI * r * r * r);
        let _ = write!(
            d,
            "{} {} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}",
            s.id[i],
            type_of(types, s.material[i]),
            2.0 * r,
            density,
            s.x[i][0],
            s.x[i][1],
            s.x[i][2]
        );
        match &bodies {
            Some(b) => {
                let im = b.image[i];
                let _ = writeln!(d, " {} {} {}", im[0], im[1], im[2]);
            }
            None => d.push('\n'),
        }
    }
    let _ = writeln!(d, "\nVelocities\n");
    for i in 0..s.len() {
        let _ = writeln!(
            d,
            "{} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}",
            s.id[i], s.v[i][0], s.v[i][1], s.v[i][2], s.omega[i][0], s.omega[i][1], s.omega[i][2]
        );
    }
    // the fix section last: LAMMPS 2021 reads no section after it
    if let Some(b) = &bodies {
        let _ = writeln!(d, "\nMolecules\n");
        for i in 0..s.len() {
            let _ = writeln!(d, "{} {}", s.id[i], b.mol[i]);
        }
    }
    d
}

/// Molecule id (clump index + 1, 0 for a plain sphere) and image flags of every sphere of a world
/// with clumps: a member's flags put it at the body's centre of mass (wrapped into the box) plus
/// its lever arm, so that LAMMPS sees each body whole. `None` without clumps.
struct MemberImages {
    mol: Vec<usize>,
    image: Vec<[i64; 3]>,
}

fn member_images(world: &World) -> Option<MemberImages> {
    let c = &world.clumps;
    if c.is_empty() {
        return None;
    }
    let s = &world.spheres;
    let dom = &world.domain;
    let mut mol = vec![0usize; s.len()];
    let mut image = vec![[0i64; 3]; s.len()];
    for k in 0..c.len() {
        let b = &c.state[k];
        let mut xc = b.position;
        dom.wrap(&mut xc);
        for e in c.members(k) {
            let i = c.member[e] as usize;
            mol[i] = k + 1;
            let arm = crate::rigid::clumps::lever_arm(b.orientation, c.offset[e]);
            for a in 0..3 {
                if dom.periodic[a] {
                    let l = dom.hi[a] - dom.lo[a];
                    image[i][a] = ((xc[a] + arm[a] - s.x[i][a]) / l).round() as i64;
                }
            }
        }
    }
    Some(MemberImages { mol, image })
}

/// The rigid bodies' `infile` for `fix rigid/small` (LAMMPS 2021 format): the number of bodies,
/// then one line per clump — molecule id, mass, centre of mass (wrapped into the box), the world
/// inertia tensor `ixx iyy izz ixy ixz iyz`, the velocity, the world angular momentum and the
/// centre's image flags (0) — at full precision. `None` without clumps.
pub fn bodies_file(world: &World) -> Option<String> {
    let c = &world.clumps;
    if c.is_empty() {
        return None;
    }
    let mut f = String::new();
    let _ = writeln!(
        f,
        "# tribospread clumps: id mass xcm ycm zcm ixx iyy izz ixy ixz iyz vxcm vycm vzcm lx ly lz ixcm iycm izcm (SI)\n{}",
        c.len()
    );
    for k in 0..c.len() {
        let b = &c.state[k];
        let mut xc = b.position;
        world.domain.wrap(&mut xc);
        let r = b.orientation.to_matrix();
        // I = R diag(I1, I2, I3) Rᵀ
        let t = |p: usize, q: usize| {
            (0..3)
                .map(|a| r[p][a] * b.inertia[a] * r[q][a])
                .sum::<f64>()
        };
        let (v, l) = (b.velocity, b.angular_momentum);
        let _ = writeln!(
            f,
            "{} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} 0 0 0",
            k + 1,
            b.mass,
            xc[0],
            xc[1],
            xc[2],
            t(0, 0),
            t(1, 1),
            t(2, 2),
            t(0, 1),
            t(0, 2),
            t(1, 2),
            v[0],
            v[1],
            v[2],
            l[0],
            l[1],
            l[2]
        );
    }
    Some(f)
}

/// The `pair_style granular` arguments of material pair (`a`, `b`) — the mapping of the module
/// doc: moduli, damping, tangential, rolling, cohesion and twisting — for a pair of particles
/// (`wall = false`) or a particle on a granular wall of material `b` (`wall = true`).
pub fn contact_args(world: &World, a: u16, b: u16, wall: bool) -> Result<String, String> {
    let nm = world.materials.len();
    let m = &world.model;
    let p = world.pair_props[a as usize * nm + b as usize];
    let (ma, mb) = (&world.materials[a as usize], &world.materials[b as usize]);
    let (ea, eb) = (ma.sim_youngs_modulus, mb.sim_youngs_modulus);
    let e_star = effective_modulus(ea, ma.poisson, eb, mb.poisson);
    let g_star = effective_shear_modulus(ea, ma.poisson, eb, mb.poisson);
    let (e, nu) = lammps_moduli(e_star, g_star, wall)?;
    let c_hat = damping_constant(m.damping, p.restitution);
    let e_l = tsuji_restitution_for(c_hat)?;
    // γ as the contact law here uses it: scaled with the softened modulus
    let e_phys = effective_modulus(ma.youngs_modulus, ma.poisson, mb.youngs_modulus, mb.poisson);
    let gamma = p.surface_energy * m.cohesion_scaling.factor(e_star, e_phys);
    // `dmt` also without cohesion (γ = 0): its Coulomb limit is the elastic normal force, as
    // here, where `hertz/material` would count the dashpot in it
    let gamma = if m.cohesion { gamma.max(0.0) } else { 0.0 };
    let normal = format!("dmt {e:.17e} {e_l:.17e} {nu:.17e} {gamma:.17e}");
    let tangential = if m.tangential {
        // k_t = 8 G* a with this engine's G*, given explicitly (the `NULL` of LAMMPS 2021's
        // granular walls derives another stiffness from the wall's E and ν)
        format!(
            " tangential mindlin {:.17e} {:.17e} {:.17e}",
            8.0 * g_star,
            m.tangential_damping_ratio,
            p.sliding_friction
        )
    } else {
        " tangential linear_nohistory 0.0 0.0".to_string()
    };
    let rolling = match m.rolling {
        RollingLaw::Sds { k_roll, gamma_roll } if p.rolling_friction > 0.0 => format!(
            " rolling sds {k_roll:.17e} {gamma_roll:.17e} {:.17e}",
            p.rolling_friction
        ),
        _ => String::new(),
    };
    let twisting = if m.twisting { " twisting marshall" } else { "" };
    Ok(format!(
        "{normal} damping tsuji{tangential}{rolling}{twisting}"
    ))
}

/// The head of an input script: units, atom style, boundaries, `read_data particles.data`,
/// `pair_style granular` with one `pair_coeff` per pair of `types`, and a group `tK` per type.
pub fn script_head(world: &World, types: &[u16]) -> Result<String, String> {
    let mut f = String::new();
    let per = world.domain.periodic;
    let bc: Vec<&str> = per.iter().map(|&p| if p { "p" } else { "m" }).collect();
    let _ = writeln!(
        f,
        "units si\natom_style sphere\natom_modify map array\nboundary {} {} {}\nnewton off\ncomm_modify vel yes",
        bc[0], bc[1], bc[2]
    );
    if world.clumps.is_empty() {
        let _ = writeln!(f, "read_data particles.data");
    } else {
        let _ = writeln!(
            f,
            "# clumps: each member carries its clump's molecule id (0: a plain sphere)\n\
             fix clumpmol all property/atom mol ghost yes\nread_data particles.data fix clumpmol NULL Molecules"
        );
    }
    let _ = writeln!(f, "pair_style granular");
    let mat = |k: u16| &world.materials[k as usize];
    for (ia, &a) in types.iter().enumerate() {
        for &b in &types[ia..] {
            let args = contact_args(world, a, b, false)
                .map_err(|e| format!("pair {} / {}: {e}", mat(a).name, mat(b).name))?;
            let _ = writeln!(
                f,
                "pair_coeff {} {} {args}",
                type_of(types, a),
                type_of(types, b)
            );
        }
    }
    for &a in types {
        let k = type_of(types, a);
        let _ = writeln!(f, "group t{k} type {k}");
    }
    if !world.clumps.is_empty() {
        let _ = writeln!(
            f,
            "group members molecule > 0\ngroup free subtract all members\nneigh_modify exclude molecule/intra members"
        );
    }
    Ok(f)
}

/// One `fix wall/gran/region` per particle type on region `region` of wall material
/// `wall_material` (`name` in errors), with fix IDs `{id}t{K}`.
pub fn wall_fixes(
    world: &World,
    types: &[u16],
    id: &str,
    region: &str,
    wall_material: u16,
    name: &str,
) -> Result<String, String> {
    let mut f = String::new();
    for &a in types {
        let k = type_of(types, a);
        let args = contact_args(world, a, wall_material, true)
            .map_err(|e| format!("wall {name} / {}: {e}", world.materials[a as usize].name))?;
        let _ = writeln!(
            f,
            "fix {id}t{k} t{k} wall/gran/region granular {args} region {region}"
        );
    }
    Ok(f)
}

/// The `unfix` lines of the fixes [`wall_fixes`] wrote with `id`.
pub fn unfix_walls(types: &[u16], id: &str) -> String {
    let mut f = String::new();
    for &a in types {
        let _ = writeln!(f, "unfix {id}t{}", type_of(types, a));
    }
    f
}

/// Neighbour settings, the integrator, gravity and the time step of `world`.
pub fn script_dynamics(world: &World) -> String {
    let mut f = String::new();
    let skin = world.skin.max(1e-12);
    let clumps = !world.clumps.is_empty();
    let free = if clumps { "free" } else { "all" };
    let _ = writeln!(
        f,
        "neighbor {skin:.17e} bin\nneigh_modify delay 0 every 1 check yes\nfix integrate {free} nve/sphere"
    );
    let g = world.gravity;
    let gn = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    if gn > 0.0 {
        let _ = writeln!(
            f,
            "fix gravity {free} gravity {gn:.17e} vector {:.17e} {:.17e} {:.17e}",
            g[0] / gn,
            g[1] / gn,
            g[2] / gn
        );
    }
    if clumps {
        let _ = writeln!(
            f,
            "# the clumps as rigid bodies with this engine's mass, centre and inertia; gravity at the centre of mass\n\
             fix {RIGID_FIX} members rigid/small molecule infile {BODIES_FILE} reinit no{}\n\
             compute bodies all rigid/local {RIGID_FIX} id mol mass x y z vx vy vz omegax omegay omegaz\n\
             # thermo's `ke` divides by the degrees of freedom, which the rigid bodies make negative\n\
             compute kinetic all ke",
            if gn > 0.0 { " gravity gravity" } else { "" }
        );
    }
    let _ = writeln!(f, "timestep {:.17e}", world.dt);
    f
}

/// The thermo column of the kinetic energy: `ke`, or with clumps `c_kinetic` (Σ ½ m v² of the
/// spheres; thermo's `ke` needs degrees of freedom that the rigid bodies make negative).
pub fn kinetic_energy_column(world: &World) -> &'static str {
    if world.clumps.is_empty() {
        "ke"
    } else {
        "c_kinetic"
    }
}

/// `run.sh`: runs `in.tribospread` with LAMMPS on N MPI ranks (`mpirun -np N`, default 1).
pub fn run_sh() -> String {
    "#!/usr/bin/env bash\n# Runs the exported deck with LAMMPS on N MPI ranks (default 1): bash run.sh [N]\nset -euo pipefail\ncd \"$(dirname \"$0\")\"\nN=${1:-1}\nif [ \"$N\" -gt 1 ]; then exec mpirun -np \"$N\" lmp -in in.tribospread -log log.lammps; else exec lmp -in in.tribospread -log log.lammps; fi\n".to_string()
}

/// Writes the deck for `world` (at its current state) or says what it cannot express.
pub fn lammps_deck(world: &World, opt: DeckOptions) -> Result<LammpsDeck, String> {
    refuse_unmapped(world)?;
    let types = particle_types(world);
    let d = data_file(world, &types);
    let mut f = String::new();
    let _ = writeln!(
        f,
        "# LAMMPS input written by tribospread (pair_style granular; units SI). Run: bash run.sh [ranks]"
    );
    f.push_str(&script_head(world, &types)?);
    for (w_i, w) in world.walls.iter().enumerate() {
        let WallShape::Plane(p) = &w.shape else {
            unreachable!()
        };
        let _ = writeln!(
            f,
            "region w{w_i} plane {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} side in units box",
            p.point[0], p.point[1], p.point[2], p.normal[0], p.normal[1], p.normal[2]
        );
        f.push_str(&wall_fixes(
            world,
            &types,
            &format!("w{w_i}"),
            &format!("w{w_i}"),
            w.material,
            &w.name,
        )?);
    }
    f.push_str(&script_dynamics(world));
    if opt.dump_every > 0 {
        let _ = writeln!(
            f,
            "dump particles all custom {} dump.particles id type radius mass x y z vx vy vz omegax omegay omegaz\ndump_modify particles sort id",
            opt.dump_every
        );
    }
    if !world.clumps.is_empty() {
        f.push_str(&bodies_dump(BODIES_FINAL, opt.steps));
    }
    let _ = writeln!(
        f,
        "thermo_style custom step atoms {} cpu\nthermo {}\nrun {}\nwrite_data final.data nocoeff",
        kinetic_energy_column(world),
        opt.thermo_every.max(1),
        opt.steps
    );
    Ok(LammpsDeck {
        input: f,
        data: d,
        run_sh: run_sh(),
        bodies: bodies_file(world),
    })
}

/// The rigid bodies at the start and the end of a deck with clumps.
pub const BODIES_FINAL: &str = "bodies.final";

/// The dump of the rigid bodies' state (`compute rigid/local`: id, molecule, mass, centre,
/// velocity, angular velocity; SI, full precision) into `file` at step 0 and at step `end`, to be
/// written before the first `run`.
pub fn bodies_dump(file: &str, end: u64) -> String {
    format!(
        "dump bodies all local {} {file} c_bodies[*]\ndump_modify bodies format float %.17g\n",
        end.max(1)
    )
}

/// The box of the data file: the domain on periodic axes, the particles' extent (padded by a
/// diameter) on the others, which LAMMPS shrink-wraps (`boundary m`).
fn bounds(world: &World) -> ([f64; 3], [f64; 3]) {
    let s = &world.spheres;
    let mut lo = world.domain.lo;
    let mut hi = world.domain.hi;
    for k in 0..3 {
        if world.domain.periodic[k] {
            continue;
        }
        for i in 0..s.len() {
            lo[k] = lo[k].min(s.x[i][k] - 2.0 * s.radius[i]);
            hi[k] = hi[k].max(s.x[i][k] + 2.0 * s.radius[i]);
        }
    }
    (lo, hi)
}

/// The features of the particles and contact laws a LAMMPS granular deck cannot express (charges
/// and fields, local damping, clumps with the exact contact mass, extra pair terms, EPSD rolling, cohesion limits other than "raise"), as
/// one error naming the first; the walls are the caller's.
pub fn refuse_unmapped_contacts(world: &World) -> Result<(), String> {
    let no = |what: &str| Err(format!("cannot export to LAMMPS: {what}"));
    if world.charge.is_some() || world.field.is_some() {
        return no("charges and the electrostatic field stage have no LAMMPS granular equivalent");
    }
    if world.local_damping > 0.0 {
        return no("local damping (local_damping > 0) is not a LAMMPS integrator option");
    }
    if !world.clumps.is_empty()
        && world.model.clump_mass != crate::rigid::contact_mass::ClumpMass::Body
    {
        return no("clumps with the exact contact mass: LAMMPS damps a rigid body's member with the body's mass (use clump_mass = \"body\")");
    }
    if !world.model.extra.is_empty() {
        return no("the extra pair terms (van der Waals, capillary bridges, contact potential or SJKR) are not LAMMPS granular laws");
    }
    let nm = world.materials.len();
    if matches!(world.model.rolling, RollingLaw::Epsd { .. })
        && world.pair_props.iter().any(|p| p.rolling_friction > 0.0)
    {
        return no("the EPSD rolling law (stiffness from the contact radius) has no LAMMPS form; use rolling = \"sds\"");
    }
    for a in 0..nm as u16 {
        for b in 0..nm as u16 {
            let p = world.pair_props[a as usize * nm + b as usize];
            if world.model.cohesion
                && p.surface_energy > 0.0
                && world.model.cohesion_limit.of(a, b) != CohesionLimit::Raise
            {
                return no(
                    "a cohesion limit other than \"raise\" (LAMMPS dmt raises the Coulomb limit)",
                );
            }
        }
    }
    Ok(())
}

/// The features a LAMMPS granular deck cannot express, as one error naming the first.
fn refuse_unmapped(world: &World) -> Result<(), String> {
    let no = |what: &str| Err(format!("cannot export to LAMMPS: {what}"));
    refuse_unmapped_contacts(world)?;
    for w in &world.walls {
        match &w.shape {
            WallShape::Blade(_) => {
                return no(&format!(
                    "wall `{}` is a moving blade (a box under a motion law)",
                    w.name
                ))
            }
            WallShape::Plane(p) => {
                if p.velocity != [0.0; 3] {
                    return no(&format!("wall `{}` moves", w.name));
                }
            }
            WallShape::Cone(_) => {
                return no(&format!(
                    "wall `{}` is a cone or cylinder (the deck writes plane walls only)",
                    w.name
                ))
            }
        }
        if w.active[0].is_finite() || w.active[1].is_finite() {
            return no(&format!("wall `{}` has an active window", w.name));
        }
    }
    Ok(())
}
