//! The particles at the end of each phase of a spreading run as LAMMPS/LIGGGHTS `read_data`
//! files (`atom_style sphere`: `id type diameter density x y z`, with a `Velocities` section of
//! velocities and angular velocities), written into the run's output folder:
//!
//! | file | state |
//! |---|---|
//! | `settled.data` | the end of the settle phase (the pile at rest, the gap closed) |
//! | `spread.data` | the end of the blade's travel |
//! | `final.data` | the end of the relax phase (the measured state) |
//!
//! Positions are in the machine frame of the set-up (x along the travel, y across, z up from
//! the plate), so a file is a `powder.particles` of another scenario of the same set-up or the
//! `read_data` of a LAMMPS or LIGGGHTS deck. Values are written in the shortest form that reads
//! back to the same f64. A clump is written as its member spheres (the format has no rigid
//! bodies).

use std::path::Path;

use dem::world::World;

/// The state at the end of the settle phase.
pub const SETTLED: &str = "settled.data";
/// The state at the end of the blade's travel.
pub const SPREAD: &str = "spread.data";
/// The state at the end of the relax phase.
pub const FINAL: &str = "final.data";

/// Writes the spheres of `world` to `dir/name`.
pub fn write(dir: &Path, name: &str, world: &World) -> Result<(), String> {
    let d = dem::lammps_data::from_world(world);
    dem::lammps_data::write(&dir.join(name), d.lo, d.hi, &d.atoms)
}

/// Removes the data files of `dir` (a run starting over).
pub fn clear(dir: &Path) -> Result<(), String> {
    for name in [SETTLED, SPREAD, FINAL] {
        let p = dir.join(name);
        if p.exists() {
            std::fs::remove_file(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        }
    }
    Ok(())
}
