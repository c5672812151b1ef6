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
//! neighbour-list rebuild, each with the quadratic form of its force in the two charges
//! (½ qᵀ P (∂C/∂s) P q, P = C⁻¹: three numbers, so that a step's force takes no division
//! beyond the centre distance's); the force is computed every step with the current charges and
//! positions. In a step the pair loop adds it in its own visit of the pair: before that loop
//! the field stage ([`super::FieldStage::prepare`]) hands it the force forms per slot of the
//! neighbour list ([`NearSlot`]), so the near pairs take no second pass over the list, and
//! their forces are summed with the contact forces in list order (the result does not depend on
//! the thread count). A force evaluation outside the step ([`crate::world::World::field_forces`])
//! sums them in the field stage's own loop over the near pairs, to the same values. A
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

use crate::laws::conductor_table::pair_table;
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
    /// The induced dipoles' forces are recomputed at every this many evaluations of the field
    /// of the other charges and held in between (default 1: at each; a multiple time step for
    /// the slowest part of the field, whose error is measured in docs/results.md).
    #[serde(default = "default_dipole_every")]
    pub dipole_every: u64,
}

fn default_dipole_every() -> u64 {
    1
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
            dipole_every: default_dipole_every(),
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
        if self.dipole_every == 0 {
            return Err("field.conductors.dipole_every must be >= 1".into());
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

/// What the force of one near pair needs every step: its bodies and the quadratic form of its
/// force at fixed charge, F = m0 q_i² + 2 m1 q_i q_j + m2 q_j² (N/C²; M = ½ P (∂C/∂s) P with
/// P = C⁻¹ the elastance, positive = repulsive), derived from its [`NearPair`] at the refresh.
#[derive(Debug, Clone, Copy)]
struct NearForce {
    i: u32,
    j: u32,
    m: [f64; 3],
    /// R_i + R_j, m: the films touch at centre distances up to it.
    touch: f64,
    /// The materials of i and j (their pair's cohesion factor scales a touching pair).
    mat: [u16; 2],
}

impl NearForce {
    /// The quadratic form of `p`'s force: ½ Vᵀ (∂C/∂s) V with V = P q is ½ qᵀ P (∂C/∂s) P q.
    fn of(p: &NearPair, s: &Spheres) -> NearForce {
        let c = &p.c;
        let det = c[0][0] * c[1][1] - c[0][1] * c[1][0];
        let pm = [
            [c[1][1] / det, -c[0][1] / det],
            [-c[1][0] / det, c[0][0] / det],
        ];
        // D = (∂C/∂s) P, then M = ½ P D (symmetric: P and ∂C/∂s are)
        let mut d = [[0.0; 2]; 2];
        for (r, row) in d.iter_mut().enumerate() {
            for (col, e) in row.iter_mut().enumerate() {
                *e = p.dc[r][0] * pm[0][col] + p.dc[r][1] * pm[1][col];
            }
        }
        let m = |r: usize, col: usize| 0.5 * (pm[r][0] * d[0][col] + pm[r][1] * d[1][col]);
        let (i, j) = (p.i as usize, p.j as usize);
        NearForce {
            i: p.i,
            j: p.j,
            m: [m(0, 0), 0.5 * (m(0, 1) + m(1, 0)), m(1, 1)],
            touch: s.radius[i] + s.radius[j],
            mat: [s.material[i], s.material[j]],
        }
    }
}

/// The force form of one slot of the neighbour list as the pair loop reads it
/// ([`NearSlot::pair_force`]): the quadratic form of a near pair ([`NearForce::m`]) and
/// R_i + R_j; a slot that is no near pair has `touch` = 0.
#[derive(Debug, Clone, Copy, Default)]
pub struct NearSlot {
    m: [f64; 3],
    touch: f64,
}

impl NearSlot {
    /// The conductor force less the point-charge force of the pair of charges `qi`, `qj` at
    /// centre distance `dist` (m; > 0), N, positive = repulsive, with the excess of a touching
    /// pair scaled by `cohesion_factor`; None for a slot that is no near pair, or two neutral
    /// bodies. The same arithmetic as the field stage's own near loop.
    #[inline(always)]
    pub fn pair_force(&self, qi: f64, qj: f64, dist: f64, cohesion_factor: f64) -> Option<f64> {
        if self.touch <= 0.0 || (qi == 0.0 && qj == 0.0) {
            return None;
        }
        let inv = 1.0 / dist;
        let m = &self.m;
        let f_cond = m[0] * qi * qi + 2.0 * m[1] * qi * qj + m[2] * qj * qj;
        let f_point = COULOMB_K * qi * qj * inv * inv;
        let k = if dist <= self.touch {
            cohesion_factor
        } else {
            1.0
        };
        Some(k * (f_cond - f_point))
    }
}

/// The near pairs and their matrices, refreshed with the field (every `update_every` steps)
/// and after a neighbour-list rebuild; part of the state (a resumed run holds the same
/// matrices as the uninterrupted one).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(super) struct NearCache {
    pairs: Vec<NearPair>,
    /// The force form of each of `pairs` (derived from them; rebuilt after a resume).
    #[serde(skip)]
    forces: Vec<NearForce>,
    /// The force forms per slot of the neighbour list (derived from `forces`, for the pair
    /// loop; empty until [`prepare_slots`] fills them).
    #[serde(skip)]
    slots: Vec<NearSlot>,
    /// Neighbour-list builds when `slots` was filled (u64::MAX: not filled).
    #[serde(skip, default = "no_builds")]
    slots_builds: u64,
    /// Particles near the image plane at the refresh, with |∂C/∂s|/(2 C²) of their core against
    /// the plane across the film (1/(F·m)): the attraction at charge q is that times q².
    plate: Vec<(u32, f64)>,
    builds: u64,
    valid: bool,
}

fn no_builds() -> u64 {
    u64::MAX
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
    cache.forces.clear();
    cache
        .forces
        .extend(cache.pairs.iter().map(|p| NearForce::of(p, s)));
    cache.builds = nl.builds;
    cache.valid = true;
    cache.slots_builds = u64::MAX;
}

/// Refreshes the near pairs when `refresh_now`, the list was rebuilt, or none is held (the
/// matrices of [`add_near_forces`]), and derives their force forms.
fn ensure_fresh(
    nc: &NearConductors,
    cache: &mut NearCache,
    env: &Env,
    s: &Spheres,
    refresh_now: bool,
    plane: Option<(Vec3, Vec3)>,
) {
    if refresh_now || !cache.valid || cache.builds != env.nlist.builds {
        refresh(nc, cache, env, s, plane);
    }
    if cache.forces.len() != cache.pairs.len() {
        cache.forces.clear();
        cache
            .forces
            .extend(cache.pairs.iter().map(|p| NearForce::of(p, s)));
        cache.slots_builds = u64::MAX;
    }
}

/// The near pairs' force forms per slot of the neighbour list, for the pair loop to add the
/// conductor force of each near pair in its own visit of the pair (refreshed as
/// [`add_near_forces`] refreshes them). The slot of a near pair (i, j) is the entry of j in
/// row i of the list, where the refresh found it. Returns the table and the number of near
/// pairs in it.
pub(super) fn prepare_slots<'a>(
    nc: &NearConductors,
    cache: &'a mut NearCache,
    env: &Env,
    s: &Spheres,
    refresh_now: bool,
    plane: Option<(Vec3, Vec3)>,
) -> (&'a [NearSlot], u64) {
    ensure_fresh(nc, cache, env, s, refresh_now, plane);
    let nl = env.nlist;
    if cache.slots_builds != nl.builds || cache.slots.len() != nl.j.len() {
        cache.slots.clear();
        cache.slots.resize(nl.j.len(), NearSlot::default());
        for p in &cache.forces {
            let (i, j) = (p.i as usize, p.j);
            let (a, b) = (nl.start[i] as usize, nl.start[i + 1] as usize);
            if let Some(k) = nl.j[a..b].iter().position(|&x| x == j) {
                cache.slots[a + k] = NearSlot {
                    m: p.m,
                    touch: p.touch,
                };
            }
        }
        cache.slots_builds = nl.builds;
    }
    (&cache.slots, cache.forces.len() as u64)
}

/// Adds, for every charged particle touching the image plane, the core's attraction across its
/// film in place of eq 10's image term (the matrices refreshed as in [`add_near_forces`]).
pub(super) fn add_plate_forces(
    nc: &NearConductors,
    cache: &mut NearCache,
    env: &Env,
    s: &mut Spheres,
    refresh_now: bool,
    plate: Option<PlateContact>,
) {
    ensure_fresh(
        nc,
        cache,
        env,
        s,
        refresh_now,
        plate.map(|p| (p.point, p.normal)),
    );
    let Some(pl) = plate else {
        return;
    };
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

/// Adds, for every near pair with a charge, the conductor force less the point-charge force,
/// with the current charges and positions and the matrices of the last refresh (made now when
/// `refresh_now`, the list was rebuilt, or none is held), and the plate's attraction
/// ([`add_plate_forces`]): the field stage's own loop over the near pairs, for a force
/// evaluation outside the step (the step adds the pairs' part in the pair loop,
/// [`prepare_slots`]). Returns the number of pairs corrected.
pub(super) fn add_near_forces(
    nc: &NearConductors,
    cache: &mut NearCache,
    env: &Env,
    s: &mut Spheres,
    refresh_now: bool,
    plate: Option<PlateContact>,
) -> u64 {
    add_plate_forces(nc, cache, env, s, refresh_now, plate);
    let mut count = 0;
    let (x, q) = (&s.x, &s.charge);
    for p in &cache.forces {
        let (i, j) = (p.i as usize, p.j as usize);
        let mut d = sub(x[j], x[i]);
        env.domain.min_image(&mut d);
        let r2 = dot(d, d);
        if r2 == 0.0 {
            continue;
        }
        let dist = r2.sqrt();
        let slot = NearSlot {
            m: p.m,
            touch: p.touch,
        };
        let k = env.coeffs(p.mat[0], p.mat[1]).cohesion_factor;
        let Some(f) = slot.pair_force(q[i], q[j], dist, k) else {
            continue;
        };
        // repulsive positive along i → j: j is pushed along +d, i along −d
        let f = scale(d, f / dist);
        for a in 0..3 {
            s.force[j][a] += f[a];
            s.force[i][a] -= f[a];
        }
        count += 1;
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::conductor_table::force_at_fixed_charge;

    /// The quadratic form of a pair's force equals ½ Vᵀ (∂C/∂s) V at V = C⁻¹ q.
    #[test]
    fn the_force_form_equals_the_force_at_fixed_charge() {
        let table = pair_table();
        let mut sp = Spheres::default();
        for id in 0..2 {
            sp.push(id, 0, [0.0; 3], [0.0; 3], [0.0; 3], 20e-6, 7970.0);
        }
        for &(a, b, gap) in &[
            (20e-6, 20e-6, 3e-9),
            (12e-6, 31e-6, 2e-8),
            (40e-6, 15e-6, 4e-6),
        ] {
            let (c, dc) = table.matrix(a, b, gap);
            let p = NearPair { i: 0, j: 1, c, dc };
            let f = NearForce::of(&p, &sp);
            for q in [[1e-14, 1e-14], [1e-14, 0.0], [0.0, -3e-14], [1e-14, -2e-15]] {
                let want = force_at_fixed_charge(&c, &dc, q);
                let got = f.m[0] * q[0] * q[0] + 2.0 * f.m[1] * q[0] * q[1] + f.m[2] * q[1] * q[1];
                // against the size of its parts (a like-charge force crosses zero)
                let size = f.m[0].abs() * q[0] * q[0]
                    + 2.0 * (f.m[1] * q[0] * q[1]).abs()
                    + f.m[2].abs() * q[1] * q[1];
                assert!(
                    (got - want).abs() <= 1e-12 * size,
                    "{got} vs {want} (parts {size})"
                );
            }
        }
    }
}
