//! Checkpoint and restart: the whole [`World`] serialised with serde + postcard, behind a short
//! header (magic, format version). A run resumed from a checkpoint continues bit-identically,
//! because the checkpoint holds every piece of state the step reads — positions, velocities,
//! forces of the last step, the neighbour list in its order and every contact history, and,
//! since format version 2, the charge stage (model, per-contact and per-particle charge
//! history, totals) and the field stage (settings, the held field and its age).

use crate::world::World;
use std::io::{Read, Write};
use std::path::Path;

const MAGIC: &[u8; 8] = b"TRIBODEM";
/// Format version: 2 since the charge and field stages are part of the state (charges, their
/// per-contact and per-particle history, the held field); 3 since each contact history holds
/// its liquid-bridge flag (capillary hysteresis); 4 since the charge stage holds its solver
/// state (the relaxation's warm start, the ∫G dt of a `relax_every` window); 5 since the charge
/// model names its relaxation solver (`[charge] solver`); 6 since a contact's charge state is 32
/// bytes, its in-contact flag and ∫G dt kept beside it; 7 since each wall carries its electrical
/// condition (grounded or insulating) and the charge stage no longer keeps a grounded flag per
/// wall; 8 since a blade's motion law has a start time; 9 since the charge model holds the
/// conductor model, per-wall contact potentials, wall potentials and floating walls, and the
/// stage the charge each wall holds; 10 since the contact model holds the SJKR term, the
/// per-pair cohesion limit and the EPSD rolling stiffness convention; 11 since the field stage holds the
/// induced-dipole forces of metal cores; 12 since the contact model holds the cohesion scaling
/// of a softened modulus; 13 since clump members carry the exact contact mass; 14 since the
/// capillary term holds its per-material-pair bridges (and the cohesion pairs their pull-off
/// factor in the limits); 15 since the charge stage holds a third warm-start correction (the
/// conductor model's quadratic extrapolation); 16 since the field stage's conductors hold the
/// refresh interval of the induced dipoles; 17 since the world holds its local damping.
const VERSION: u32 = 17;

/// Encodes a world into bytes.
pub fn to_bytes(world: &World) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(1 << 20);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    let body = postcard::to_stdvec(world).map_err(|e| format!("cannot encode checkpoint: {e}"))?;
    out.extend_from_slice(&body);
    Ok(out)
}

/// Decodes a world from bytes (and re-derives its coefficients).
pub fn from_bytes(bytes: &[u8]) -> Result<World, String> {
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        return Err("not a tribospread DEM checkpoint (bad header)".into());
    }
    let v = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
    if v != VERSION {
        return Err(if v < VERSION {
            format!(
                "checkpoint format version {v} is older than the version {VERSION} this binary reads (version 2 added the charge and field stages, version 3 the liquid bridge of each contact, version 4 the charge relaxation's solver state, version 5 the choice of relaxation solver, version 6 the slimmer per-contact charge state, version 7 the electrical condition of each wall, version 8 the start time of a blade's motion, version 9 the conductor charge model, wall potentials and the charge of floating walls, version 10 the SJKR term, the per-pair cohesion limit and the rolling stiffness convention, version 11 the induced dipoles of metal cores in the field stage, version 12 the cohesion scaling of a softened modulus, version 13 the exact contact mass of clump members, version 14 the capillary bridges per material pair and the pull-off factor of the friction limits, version 15 the third warm-start correction of the charge relaxation, version 16 the refresh interval of the induced dipoles, version 17 the local damping); rerun the scenario from the start"
            )
        } else {
            format!(
                "checkpoint format version {v} is newer than the version {VERSION} this binary reads; use the binary that wrote it"
            )
        });
    }
    let mut w: World =
        postcard::from_bytes(&bytes[12..]).map_err(|e| format!("corrupt checkpoint: {e}"))?;
    w.prepare()?;
    Ok(w)
}

/// Writes a checkpoint file (atomically: to a temporary name, then renamed).
pub fn save(world: &World, path: &Path) -> Result<(), String> {
    let bytes = to_bytes(world)?;
    let tmp = path.with_extension("tmp");
    let mut f = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    f.write_all(&bytes)
        .map_err(|e| format!("{}: {e}", tmp.display()))?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads a checkpoint file.
pub fn load(path: &Path) -> Result<World, String> {
    let mut f = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    from_bytes(&bytes).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_old_or_foreign_checkpoint_is_refused_with_its_version() {
        let mut b = MAGIC.to_vec();
        b.extend_from_slice(&1u32.to_le_bytes());
        b.extend_from_slice(&[0u8; 16]);
        let e = from_bytes(&b).unwrap_err();
        assert!(
            e.contains("version 1 is older") && e.contains("version 2"),
            "{e}"
        );
        let e = from_bytes(b"NOTADEMFILE!").unwrap_err();
        assert!(e.contains("bad header"), "{e}");
    }
}
