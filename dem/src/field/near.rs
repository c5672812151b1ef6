//! The near field of metal cores: between two particles of the neighbour list whose surfaces
//! are within `gap_radii` × the smaller radius, the force of the two-conductor capacitance
//! model ([`crate::laws::conductors`], films in series) replaces the point-charge Coulomb force
//! the field stage sums. The difference is what conductors add: the attraction of a charged
//! core to a neutral one (its induced charge), the attraction of like charges at short range,
//! and the enhancement of the bipolar attraction across the films, 10–100× the point-charge
//! value at film gaps (`tribospread electrostatics pair`).
//!
//! The near pairs and their matrices (tabulated, [`crate::laws::conductor_table`]) are
//! refreshed with the field of the other charges, every `update_every` steps, and after a
//! neighbour-list rebuild; the force is computed every step with the current charges and
//! positions, serially in list order (the result does not depend on the thread count). A
//! touching pair (overlap ≥ 0: the films in contact) sits at the film gap whatever its overlap,
//! so its matrix is exact while it stays in contact; a pair apart keeps the matrix of its gap at
//! the refresh (the error of holding it is that of the held far field), and a pair that comes
//! within range between refreshes is corrected from the next one.
//!
//! **Softened contacts.** While the films touch, the conductor force keeps the value of the
//! film gap over the whole overlap, like DMT's pull-off, so in a softened contact it would do
//! (E*/E*_sim)^(2/5)-fold its work over the larger overlap. For touching pairs (and a particle
//! touching the plate) the conductor force's excess over the point-charge force is scaled by
//! the pair's cohesion factor ([`crate::contact::PairCoeffs::cohesion_factor`], the cohesion
//! scaling's (E*_sim/E*)^(2/5); 1 at the physical modulus or with the scaling off); beyond
//! contact it is the physical force. The point-charge part, long-ranged, is never scaled.
//!
//! **At the image plane**: a charged particle touching the plane (eq 10's regime) is a core
//! across its film from a conductor; eq 10's image term α q²/(16π ε0 r²) is replaced by the
//! sphere–plane attraction q² |∂C/∂s|/(2 C²) of the core at the film's equivalent gap t/ε_r
//! ([`crate::laws::conductors::sphere_plane_attraction`]; eq 10's field and polarisation terms
//! stay). The polarisation of the cores by the field of the other charges beyond these pairs
//! is module `polarise` (induced dipoles).

use crate::laws::conductor_table::{force_at_fixed_charge, pair_table};
use crate::laws::conductors::sphere_plane_attraction;
use crate::laws::conductors::Film;
use crate::laws::COULOMB_K;
use crate::particles::Spheres;
use crate::state::Env;
use crate::vec3::{dot, scale, sub, Vec3};

/// The image plane as the field stage's step pass sees it: a point, the unit normal into the
/// domain, the gap within which a particle counts as touching, eq 10's image coefficient α.
#[derive(Debug, Clone, Copy)]
pub(super) struct PlateContact {
    pub(super) point: Vec3,
    pub(super) normal: Vec3,
    pub(super) contact_gap: f64,
    pub(super) alpha: f64,
    /// The plate wall's material (its pair's cohesion factor scales the touching attraction).
    pub(super) material: Option<u16>,
}
use serde::{Deserialize, Serialize};

/// Scenario `[field.conductors]`: the near field of metal cores under films.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NearConductors {
    /// Film thickness on every particle, m (inside the radius).
    pub film_thickness_m: f64,
    /// Relative permittivity of the film.
    pub film_permittivity: f64,
    /// Pairs whose surface gap is below this many times the smaller radius get the conductor
    /// force (default 0.5; the neighbour list's skin bounds it from above).
    #[serde(default = "default_gap_radii")]
    pub gap_radii: f64,
    /// Induced dipoles of the cores in the held field of the other charges (module
    /// `polarise`; default on).
    #[serde(default = "default_true")]
    pub induced_dipoles: bool,
    /// Range of the dipole–charge forces on the centre distance, in largest particle diameters
    /// (default 2; at most the field's cutoff).
    #[serde(default = "default_dipole_range")]
    pub dipole_range_diameters: f64,
}

fn default_gap_radii() -> f64 {
    0.5
}

fn default_true() -> bool {
    true
}

fn default_dipole_range() -> f64 {
    2.0
}

impl NearConductors {
    /// Metal cores under a film of `film_thickness_m` (m) and relative permittivity
    /// `film_permittivity`, with the default gap range and induced dipoles.
    pub fn new(film_thickness_m: f64, film_permittivity: f64) -> Self {
        NearConductors {
            film_thickness_m,
            film_permittivity,
            gap_radii: default_gap_radii(),
            induced_dipoles: true,
            dipole_range_diameters: default_dipole_range(),
        }
    }

    /// Checks the ranges once.
    pub fn validate(&self) -> Result<(), String> {
        self.film().validate("field.conductors.")?;
        if !(self.gap_radii.is_finite() && self.gap_radii >= 0.0) {
            return Err(format!(
                "field.conductors.gap_radii must be finite and >= 0, got {}",
                self.gap_radii
            ));
        }
        if !(self.dipole_range_diameters.is_finite() && self.dipole_range_diameters >= 0.0) {
            return Err(format!(
                "field.conductors.dipole_range_diameters must be finite and >= 0, got {}",
                self.dipole_range_diameters
            ));
        }
        Ok(())
    }

    fn film(&self) -> Film {
        Film {
            thickness: self.film_thickness_m,
            permittivity: self.film_permittivity,
        }
    }
}

/// One near pair as the last refresh found it: its bodies and its capacitance matrix C (F) and
/// ∂C/∂s (F/m) at that refresh's gap.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct NearPair {
    i: u32,
    j: u32,
    c: [[f64; 2]; 2],
    dc: [[f64; 2]; 2],
}

/// The near pairs and their matrices, refreshed with the field (every `update_every` steps)
/// and after a neighbour-list rebuild; part of the state (a resumed run holds the same
/// matrices as the uninterrupted one).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(super) struct NearCache {
    pairs: Vec<NearPair>,
    /// Particles near the image plane at the refresh, with |∂C/∂s|/(2 C²) of their core against
    /// the plane across the film (1/(F·m)): the attraction at charge q is that times q².
    plate: Vec<(u32, f64)>,
    builds: u64,
    valid: bool,
}

/// Lists the near pairs of the neighbour list (surface gap below `gap_radii` × the smaller
/// radius, not of one rigid body) with their matrices from the tabulated two-conductor model
/// ([`crate::laws::conductor_table`]): metal cores of radii R − t at the equivalent gap
/// s + 2t/ε_r (s = 0 for touching films).
fn refresh(
    nc: &NearConductors,
    cache: &mut NearCache,
    env: &Env,
    s: &Spheres,
    plane: Option<(Vec3, Vec3)>,
) {
    let nl = env.nlist;
    let table = pair_table();
    let film = nc.film();
    let (t, s_film) = (film.thickness, 2.0 * film.thickness / film.permittivity);
    cache.pairs.clear();
    let n = s.len().min(nl.start.len().saturating_sub(1));
    for i in 0..n {
        for k in nl.start[i] as usize..nl.start[i + 1] as usize {
            let j = nl.j[k] as usize;
            if s.body[i] == s.body[j] {
                continue;
            }
            let (ri, rj) = (s.radius[i], s.radius[j]);
            let mut d = sub(s.x[j], s.x[i]);
            env.domain.min_image(&mut d);
            let gap = dot(d, d).sqrt() - ri - rj;
            if gap > nc.gap_radii * ri.min(rj) {
                continue;
            }
            let (c, dc) = table.matrix(ri - t, rj - t, gap.max(0.0) + s_film);
            cache.pairs.push(NearPair {
                i: i as u32,
                j: j as u32,
                c,
                dc,
            });
        }
    }
    cache.plate.clear();
    if let Some((p, nrm)) = plane {
        for i in 0..s.len() {
            let r = s.radius[i];
            if dot(sub(s.x[i], p), nrm) - r <= nc.gap_radii * r {
                cache.plate.push((
                    i as u32,
                    sphere_plane_attraction(1.0, r - t, t / film.permittivity),
                ));
            }
        }
    }
    cache.builds = nl.builds;
    cache.valid = true;
}

/// Adds, for every near pair with a charge, the conductor force less the point-charge force,
/// with the current charges and positions and the matrices of the last refresh (made now when
/// `refresh_now`, the list was rebuilt, or none is held). Returns the number of pairs corrected.
pub(super) fn add_near_forces(
    nc: &NearConductors,
    cache: &mut NearCache,
    env: &Env,
    s: &mut Spheres,
    refresh_now: bool,
    plate: Option<PlateContact>,
) -> u64 {
    if refresh_now || !cache.valid || cache.builds != env.nlist.builds {
        refresh(nc, cache, env, s, plate.map(|p| (p.point, p.normal)));
    }
    if let Some(pl) = plate {
        for &(i, a) in &cache.plate {
            let i = i as usize;
            let (q, r) = (s.charge[i], s.radius[i]);
            if q == 0.0 || dot(sub(s.x[i], pl.point), pl.normal) > r + pl.contact_gap {
                continue;
            }
            // eq 10's image term q²/(16π ε0 r²) out, the core's attraction across its film in
            let image = pl.alpha * COULOMB_K * q * q / (4.0 * r * r);
            let k = pl
                .material
                .map_or(1.0, |m| env.coeffs(s.material[i], m).cohesion_factor);
            let f = scale(pl.normal, k * (image - a * q * q));
            for k in 0..3 {
                s.force[i][k] += f[k];
            }
        }
    }
    let mut count = 0;
    for p in &cache.pairs {
        let (i, j) = (p.i as usize, p.j as usize);
        let (qi, qj) = (s.charge[i], s.charge[j]);
        if qi == 0.0 && qj == 0.0 {
            continue;
        }
        let mut d = sub(s.x[j], s.x[i]);
        env.domain.min_image(&mut d);
        let dist = dot(d, d).sqrt();
        if dist == 0.0 {
            continue;
        }
        let f_cond = force_at_fixed_charge(&p.c, &p.dc, [qi, qj]);
        let f_point = COULOMB_K * qi * qj / (dist * dist);
        // touching films: the excess scaled like DMT's pull-off for a softened contact
        let k = if dist <= s.radius[i] + s.radius[j] {
            env.coeffs(s.material[i], s.material[j]).cohesion_factor
        } else {
            1.0
        };
        // repulsive positive along i → j: j is pushed along +d, i along −d
        let f = scale(d, k * (f_cond - f_point) / dist);
        for a in 0..3 {
            s.force[j][a] += f[a];
            s.force[i][a] -= f[a];
        }
        count += 1;
    }
    count
}
