//! A DEM world as a runnable LIGGGHTS-PUBLIC 3.8 input deck (`pair_style gran`, `units si`): the
//! particles as a `read_data` file (`atom_style granular`), one atom type per material (the
//! particles' first, then the walls'), the materials as `fix property/global` tables, the same
//! contact model in `pair_style gran` and in every `fix wall/gran`, plane walls as `primitive`
//! walls, gravity, the time step, the run and a final particle dump (`dump.final`).
//!
//! **How each law maps** (LIGGGHTS' `hertz` normal model, `tangential history`, `cohesion sjkr`,
//! `rolling_friction epsd2 / epsd3`):
//! - *Moduli.* LIGGGHTS mixes each type's Young's modulus and Poisson ratio as this engine does,
//!   E* = 1/((1 − ν₁²)/E₁ + (1 − ν₂²)/E₂) and G* = 1/(2(2 − ν₁)(1 + ν₁)/E₁ + 2(2 − ν₂)(1 + ν₂)/E₂),
//!   walls included (a wall is a type of its own): each type gets its material's simulated
//!   modulus and Poisson ratio as they are.
//! - *Damping.* LIGGGHTS' hertz dashpot is −2√(5/6) β(e) √(S_n m*) v_n with S_n = 2E*a and
//!   β(e) = ln e/√(ln²e + π²): this engine's shared form ĉ √(m* 4/3 E* a) with ĉ = √5 |β|, the
//!   [`crate::contact::DampingLaw::Paper`] law. The deck passes `coefficientRestitution` e′ with
//!   √5 |β(e′)| = ĉ, so the dashpot is the same whatever law chose ĉ (ĉ ≥ √5 is refused).
//! - *Tangential.* `tangential history`: k_t = 8G*a, Coulomb limit μ_s |F_n|. LIGGGHTS damps the
//!   tangential spring with −2√(5/6) β √(S_t m*) (S_t = 8G*a), i.e. √(4G*/E*) times η_n (0.92 for
//!   like spheres of ν = 0.265), where this engine uses `tangential_damping_ratio` × η_n (1 by
//!   default); a ratio of 0 is written as `tangential_damping off`.
//! - *Coulomb limits.* LIGGGHTS bounds the tangential force by μ_s |F_n| and the rolling torque by
//!   μ_r R* |F_n| with F_n = Hertz + dashpot; this engine uses F_n,crit = |F_Hertz + s F_coh|
//!   without the dashpot. Cohesion enters LIGGGHTS' limit only with `tangential_reduce on`
//!   (lowered: [`CohesionLimit::Reduce`]); `ignore` and `raise` are both written as
//!   `tangential_reduce off`, so a `raise` pair (the default) has a lower limit in LIGGGHTS.
//! - *Rolling.* The EPSD law with Ai et al.'s stiffness, K_r = 2.25 μ_r² (2E*a) R*², is
//!   `rolling_friction epsd3` with `rollingStiffness` 3.375 (epsd3 multiplies LIGGGHTS' secant
//!   k_n = 4/3 E*a; its `epsd` fixes the factor at 2.25, two thirds of Ai's value with the
//!   tangent stiffness 2E*a that this engine uses). `coefficientRollingViscousDamping` is the
//!   damping ratio ζ_r; LIGGGHTS applies it as 2ζ_r √(I_r K_r) with I_r = 1.4 m_i r_i² m_j r_j² /
//!   (m_i r_i² + m_j r_j²), and only while the spring does not slide, where this engine uses
//!   2ζ_r √(m* R*² K_r) throughout (2.4× less for like spheres). The `epsd2` stiffness (k_t R*²)
//!   is `rolling_friction epsd2`, which has no dashpot (ζ_r must be 0). A given torque stiffness
//!   and `sds` are refused.
//! - *Cohesion.* SJKR is `cohesion sjkr` with `cohesionEnergyDensity` = k_c per type pair: the
//!   same force, k_c times the lens area of the two undeformed surfaces. DMT has no LIGGGHTS
//!   form and is refused.
//!
//! Refused with a message naming the feature (never dropped): charges and the field stage,
//! clumps, van der Waals, capillary bridges and the contact potential, DMT cohesion, twisting
//! resistance, the tangential spring switched off, plane walls that are not normal to an axis,
//! moving walls, blades and cones (the spreading export writes its blade as a moving mesh), walls
//! with an active window.

use crate::contact::damping::{beta, damping_constant};
use crate::contact::rolling::{RollingLaw, RollingStiffness};
use crate::contact::CohesionLimit;
use crate::export as dx;
use crate::walls::WallShape;
use crate::world::World;
use std::fmt::Write as _;

/// The deck's files: the input script, the data file's contents and a launcher.
#[derive(Debug, Clone)]
pub struct LiggghtsDeck {
    /// `in.tribospread`.
    pub input: String,
    /// `particles.data`.
    pub data: String,
    /// `run.sh`.
    pub run_sh: String,
}

/// The particle columns of the deck's particle dumps (LIGGGHTS `dump custom` names).
pub const DUMP_COLUMNS: &str = "id type radius mass x y z vx vy vz omegax omegay omegaz";

/// The atom types of a deck: type k + 1 is material `materials[k]`; the particles' materials
/// come first (`n_particle`), then the walls' materials that no particle has.
#[derive(Debug, Clone)]
pub struct Types {
    /// Material of each atom type.
    pub materials: Vec<u16>,
    /// How many of them particles have.
    pub n_particle: usize,
}

impl Types {
    /// The types of `world`: its particles' materials, then its walls' and `extra` materials.
    pub fn of(world: &World, extra: &[u16]) -> Types {
        let mut materials = dx::particle_types(world);
        let n_particle = materials.len();
        let mut walls: Vec<u16> = world.walls.iter().map(|w| w.material).collect();
        walls.extend_from_slice(extra);
        walls.sort_unstable();
        walls.dedup();
        for m in walls {
            if !materials.contains(&m) {
                materials.push(m);
            }
        }
        Types {
            materials,
            n_particle,
        }
    }

    /// The atom type (from 1) of material `mat` (0 when it has none).
    pub fn of_material(&self, mat: u16) -> usize {
        dx::type_of(&self.materials, mat)
    }
}

/// The features of the particles and contact laws a LIGGGHTS deck cannot express, as one error
/// naming the first; the walls are the caller's.
pub fn refuse_unmapped_contacts(world: &World) -> Result<(), String> {
    let no = |what: &str| Err(format!("cannot export to LIGGGHTS: {what}"));
    let m = &world.model;
    if world.charge.is_some() || world.field.is_some() {
        return no(
            "charges and the electrostatic field stage have no LIGGGHTS granular equivalent",
        );
    }
    if world.local_damping > 0.0 {
        return no("local damping (local_damping > 0) is not a LIGGGHTS integrator option");
    }
    if !world.clumps.is_empty() {
        return no("multi-sphere clumps (the deck writes spheres only)");
    }
    if m.extra.vdw.is_some() || m.extra.capillary.is_some() || m.extra.contact_potential.is_some() {
        return no("van der Waals, capillary bridges and the contact potential are not LIGGGHTS pair gran laws (SJKR is)");
    }
    if m.cohesion && world.pair_props.iter().any(|p| p.surface_energy > 0.0) {
        return no(
            "DMT cohesion (surface energy γ > 0) has no LIGGGHTS form; use SJKR or no cohesion",
        );
    }
    if m.twisting {
        return no("twisting resistance has no LIGGGHTS pair gran form");
    }
    if !m.tangential {
        return no("a contact model without the tangential spring (LIGGGHTS' hertz needs tangential history)");
    }
    rolling(world).map(|_| ())
}

/// The rolling model of `world` in LIGGGHTS' terms: `None` when no pair has rolling friction,
/// else (`rolling_friction` style, damping ratio ζ_r).
fn rolling(world: &World) -> Result<Option<(&'static str, f64)>, String> {
    if !world.pair_props.iter().any(|p| p.rolling_friction > 0.0) {
        return Ok(None);
    }
    let no = |what: &str| Err(format!("cannot export to LIGGGHTS: {what}"));
    match world.model.rolling {
        RollingLaw::Off => Ok(None),
        RollingLaw::Epsd {
            damping_ratio,
            stiffness: RollingStiffness::Epsd,
        } => Ok(Some(("epsd3", damping_ratio))),
        RollingLaw::Epsd {
            damping_ratio,
            stiffness: RollingStiffness::Epsd2,
        } => {
            if damping_ratio > 0.0 {
                return no("the epsd2 rolling stiffness with a rolling dashpot (LIGGGHTS' epsd2 has none: set rolling_damping_ratio = 0)");
            }
            Ok(Some(("epsd2", 0.0)))
        }
        RollingLaw::Epsd {
            stiffness: RollingStiffness::Torque(_),
            ..
        } => no("a given rolling torque stiffness (LIGGGHTS' EPSD laws take it from the contact)"),
        RollingLaw::Sds { .. } => {
            no("the sds rolling law (a given spring and dashpot) has no LIGGGHTS form")
        }
    }
}

/// The restitution e′ that LIGGGHTS' hertz dashpot turns into the damping constant `c_hat`
/// (√5 |β(e′)| = ĉ): e′ = exp(−π b/√(1 − b²)), b = ĉ/√5.
pub fn restitution_for(c_hat: f64) -> Result<f64, String> {
    if c_hat <= 0.0 {
        return Ok(1.0);
    }
    let b = c_hat / 5f64.sqrt();
    if b >= 1.0 {
        return Err(format!(
            "the damping constant {c_hat:.4} is at or above what LIGGGHTS' hertz dashpot can give (√5, e → 0)"
        ));
    }
    let e = (-std::f64::consts::PI * b / (1.0 - b * b).sqrt()).exp();
    debug_assert!((5f64.sqrt() * beta(e).abs() - c_hat).abs() < 1e-9 * c_hat.max(1.0));
    Ok(e)
}

/// k_c (J/m³) of SJKR for material pair (a, b); 0 without SJKR.
fn sjkr_energy_density(world: &World, a: u16, b: u16) -> f64 {
    let Some(s) = &world.model.extra.sjkr else {
        return 0.0;
    };
    let n = s.n_materials;
    if (a as usize) < n && (b as usize) < n {
        let k = s.table[a as usize * n + b as usize];
        if !k.is_nan() {
            return k;
        }
    }
    s.energy_density_j_per_m3
}

/// The contact model's keywords after `pair_style gran` and in every `fix wall/gran`:
/// `model hertz tangential history`, then cohesion, rolling and the settings.
pub fn model_args(world: &World) -> Result<String, String> {
    refuse_unmapped_contacts(world)?;
    let m = &world.model;
    let mut s = String::from("model hertz tangential history");
    if m.extra.sjkr.is_some() {
        s.push_str(" cohesion sjkr");
    }
    if let Some((style, _)) = rolling(world)? {
        let _ = write!(s, " rolling_friction {style}");
    }
    if m.tangential_damping_ratio == 0.0 {
        s.push_str(" tangential_damping off");
    }
    if m.extra.sjkr.is_some() {
        let nm = world.materials.len() as u16;
        let reduce = (0..nm)
            .flat_map(|a| (0..nm).map(move |b| (a, b)))
            .any(|(a, b)| m.cohesion_limit.of(a, b) == CohesionLimit::Reduce);
        if reduce {
            s.push_str(" tangential_reduce on");
        }
    }
    Ok(s)
}

/// The `fix property/global` lines of the materials of `types`: Young's modulus and Poisson ratio
/// per type, restitution (mapped, see the module doc), sliding and rolling friction, the rolling
/// damping ratio and stiffness factor, and the SJKR energy density per type pair.
pub fn material_fixes(world: &World, types: &Types) -> Result<String, String> {
    let nm = world.materials.len();
    let t = &types.materials;
    let n = t.len();
    let mut f = String::new();
    let per_type = |name: &str, v: &dyn Fn(u16) -> f64| {
        let vals: Vec<String> = t.iter().map(|&k| format!("{:.17e}", v(k))).collect();
        format!(
            "fix m_{name} all property/global {name} peratomtype {}\n",
            vals.join(" ")
        )
    };
    f.push_str(&per_type("youngsModulus", &|k| {
        world.materials[k as usize].sim_youngs_modulus
    }));
    f.push_str(&per_type("poissonsRatio", &|k| {
        world.materials[k as usize].poisson
    }));
    let pair_table = |name: &str, v: &dyn Fn(u16, u16) -> Result<f64, String>| {
        let mut vals = Vec::with_capacity(n * n);
        for &a in t {
            for &b in t {
                vals.push(format!("{:.17e}", v(a, b)?));
            }
        }
        Ok::<String, String>(format!(
            "fix m_{name} all property/global {name} peratomtypepair {n} {}\n",
            vals.join(" ")
        ))
    };
    let props = |a: u16, b: u16| world.pair_props[a as usize * nm + b as usize];
    let mat = |k: u16| &world.materials[k as usize].name;
    f.push_str(&pair_table("coefficientRestitution", &|a, b| {
        restitution_for(damping_constant(
            world.model.damping,
            props(a, b).restitution,
        ))
        .map_err(|e| format!("pair {} / {}: {e}", mat(a), mat(b)))
    })?);
    f.push_str(&pair_table("coefficientFriction", &|a, b| {
        Ok(props(a, b).sliding_friction)
    })?);
    if let Some((style, zeta)) = rolling(world)? {
        f.push_str(&pair_table("coefficientRollingFriction", &|a, b| {
            Ok(props(a, b).rolling_friction)
        })?);
        if style == "epsd3" {
            f.push_str(&pair_table("coefficientRollingViscousDamping", &|_, _| {
                Ok(zeta)
            })?);
            // epsd3: K_r = rollingStiffness k_n μ_r² R*² with LIGGGHTS' k_n = 4/3 E* a, so 3.375
            // gives Ai et al.'s 2.25 μ_r² (2E* a) R*²
            let _ = writeln!(
                f,
                "fix m_rollingStiffness all property/global rollingStiffness scalar 3.375"
            );
        }
    }
    if world.model.extra.sjkr.is_some() {
        f.push_str(&pair_table("cohesionEnergyDensity", &|a, b| {
            Ok(sjkr_energy_density(world, a, b))
        })?);
    }
    Ok(f)
}

/// The head of an input script: units, atom style, boundaries (`bc`: p or f per axis), the
/// lines `before_read` (e.g. `processors`), `read_data particles.data`, the material fixes and
/// `pair_style gran` with its `pair_coeff`.
pub fn script_head(
    world: &World,
    types: &Types,
    bc: [&str; 3],
    before_read: &str,
) -> Result<String, String> {
    let mut f = String::new();
    let _ = writeln!(
        f,
        "units si\natom_style granular\natom_modify map array\nboundary {} {} {}\nnewton off\ncommunicate single vel yes\n{before_read}read_data particles.data",
        bc[0], bc[1], bc[2]
    );
    f.push_str(&material_fixes(world, types)?);
    let _ = writeln!(f, "pair_style gran {}\npair_coeff * *", model_args(world)?);
    Ok(f)
}

/// `fix {id} all wall/gran ... primitive type T xplane|yplane|zplane c` of a plane through
/// `point` with `normal`, of wall material `material`; Err when the normal is not along an axis.
pub fn plane_wall(
    world: &World,
    types: &Types,
    id: &str,
    point: [f64; 3],
    normal: [f64; 3],
    material: u16,
    name: &str,
) -> Result<String, String> {
    let nn = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
    let axis = (0..3).find(|&k| (normal[k].abs() - nn).abs() <= 1e-12 * nn);
    let Some(k) = axis.filter(|_| nn > 0.0) else {
        return Err(format!(
            "cannot export to LIGGGHTS: wall `{name}`: its normal {normal:?} is not along an axis (LIGGGHTS' primitive walls are xplane, yplane, zplane)"
        ));
    };
    Ok(format!(
        "fix {id} all wall/gran {} primitive type {} {}plane {:.17e}\n",
        model_args(world)?,
        types.of_material(material),
        ["x", "y", "z"][k],
        point[k]
    ))
}

/// `fix {id} all wall/gran ... mesh n_meshes 1 meshes {mesh}` (a `fix mesh/surface` of id
/// `mesh`).
pub fn mesh_wall(world: &World, id: &str, mesh: &str) -> Result<String, String> {
    Ok(format!(
        "fix {id} all wall/gran {} mesh n_meshes 1 meshes {mesh}\n",
        model_args(world)?
    ))
}

/// The `read_data` file of `world`'s spheres for LIGGGHTS (`atom_style granular`: `id type
/// diameter density x y z`, then velocities and angular velocities), `types` atom types, in the
/// box `lo`..`hi`.
pub fn data_file(world: &World, types: &Types, lo: [f64; 3], hi: [f64; 3]) -> String {
    dx::data_file_in(
        world,
        &types.materials,
        types.materials.len(),
        (lo, hi),
        "Atoms",
    )
}

/// `run.sh`: runs `in.tribospread` with LIGGGHTS on N MPI ranks (`mpirun -np N`, default 1).
pub fn run_sh() -> String {
    "#!/usr/bin/env bash\n# Runs the exported deck with LIGGGHTS on N MPI ranks (default 1): bash run.sh [N]\nset -euo pipefail\ncd \"$(dirname \"$0\")\"\nN=${1:-1}\nif [ \"$N\" -gt 1 ]; then exec mpirun -np \"$N\" liggghts -in in.tribospread -log log.liggghts; else exec liggghts -in in.tribospread -log log.liggghts; fi\n".to_string()
}

/// `dump {id} all custom 1 {file} {DUMP_COLUMNS}` sorted by id at full precision, written by a
/// `run 0` and removed: the particles at the current step.
pub fn dump_now(id: &str, file: &str, columns: &str) -> String {
    let n = columns.split_whitespace().count();
    format!(
        "dump {id} all custom 1 {file} {columns}\ndump_modify {id} sort id format \"{}\"\nrun 0\nundump {id}\n",
        full_precision(n, 2)
    )
}

/// A `dump_modify format` line of `n` columns: the first `ints` whole numbers, the rest `%.17g`.
pub fn full_precision(n: usize, ints: usize) -> String {
    (0..n)
        .map(|k| if k < ints { "%d" } else { "%.17g" })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Writes the deck for `world` (at its current state) or says what it cannot express.
pub fn liggghts_deck(world: &World, opt: dx::DeckOptions) -> Result<LiggghtsDeck, String> {
    refuse_unmapped_contacts(world)?;
    for w in &world.walls {
        let no = |what: &str| {
            Err(format!(
                "cannot export to LIGGGHTS: wall `{}` {what}",
                w.name
            ))
        };
        match &w.shape {
            WallShape::Blade(_) => {
                return no("is a moving blade (the dem deck writes plane walls)")
            }
            WallShape::Cone(_) => {
                return no("is a cone or cylinder (the deck writes plane walls only)")
            }
            WallShape::Plane(p) if p.velocity != [0.0; 3] => return no("moves"),
            WallShape::Plane(_) => {}
        }
        if w.active[0].is_finite() || w.active[1].is_finite() {
            return no("has an active window");
        }
    }
    let types = Types::of(world, &[]);
    let d = &world.domain;
    let bc = d.periodic.map(|p| if p { "p" } else { "f" });
    let mut f = String::new();
    let _ = writeln!(
        f,
        "# LIGGGHTS input written by tribospread (pair_style gran; units SI). Run: bash run.sh [ranks]"
    );
    f.push_str(&script_head(world, &types, bc, "")?);
    for (k, w) in world.walls.iter().enumerate() {
        let WallShape::Plane(p) = &w.shape else {
            unreachable!("refused above")
        };
        let _ = writeln!(f, "# {}", w.name);
        f.push_str(&plane_wall(
            world,
            &types,
            &format!("w{k}"),
            p.point,
            p.normal,
            w.material,
            &w.name,
        )?);
    }
    f.push_str(&dx::script_dynamics(world));
    if opt.dump_every > 0 {
        let _ = writeln!(
            f,
            "dump particles all custom {} dump.particles {DUMP_COLUMNS}\ndump_modify particles sort id format \"{}\"",
            opt.dump_every,
            full_precision(DUMP_COLUMNS.split_whitespace().count(), 2)
        );
    }
    let _ = writeln!(
        f,
        "thermo_style custom step atoms ke cpu\nthermo {}\nthermo_modify norm no lost ignore\nrun {}",
        opt.thermo_every.max(1),
        opt.steps
    );
    if opt.dump_every > 0 {
        let _ = writeln!(f, "undump particles");
    }
    f.push_str(&dump_now("final", "dump.final", DUMP_COLUMNS));
    Ok(LiggghtsDeck {
        input: f,
        data: data_file(world, &types, d.lo, d.hi),
        run_sh: run_sh(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_restitution_given_to_liggghts_gives_back_the_damping_constant() {
        for e in [0.05, 0.25, 0.5, 0.9] {
            let c = damping_constant(crate::contact::DampingLaw::Paper, e);
            let e2 = restitution_for(c).unwrap();
            assert!((e2 - e).abs() < 1e-12, "paper law: e {e} -> {e2}");
            let c = damping_constant(crate::contact::DampingLaw::Exact, e);
            let e2 = restitution_for(c).unwrap();
            assert!((5f64.sqrt() * beta(e2).abs() - c).abs() < 1e-9, "exact law");
        }
        assert!(restitution_for(3.0).is_err());
        assert_eq!(restitution_for(0.0).unwrap(), 1.0);
    }
}
