//! The electrostatic field stage: forces between particle charges within a cutoff, with image
//! charges in a grounded plane, and the paper's eq 10 for particles touching that plane.
//!
//! Per force evaluation, for every particle i with charge q_i (Coulomb's law; images by the
//! method of images for a grounded conducting plane through p with normal n):
//!
//! ```text
//! E_i = Σ_{j ≠ i, |x_i − x_j| ≤ r_c} k q_j [ (x_i − x_j)/|x_i − x_j|³ − (x_i − x_j')/|x_i − x_j'|³ ],
//!       x_j' = x_j − 2((x_j − p)·n) n,   k = 1/(4π ε0)
//! ```
//!
//! (a charge and its image are kept or dropped together, so the field left out beyond r_c is
//! dipolar and converges like 1/r_c). Then
//! - a particle off the plane feels F_i = q_i (E_i + E_self), E_self the field of its own image:
//!   the attraction q_i²/(16π ε0 h²) toward the plane at centre height h;
//! - a particle touching the plane (h ≤ r_i + `contact_gap_m`) feels the paper's eq 10 along n,
//!   F_n = −α q²/(16π ε0 r²) + β q E_n − δ π ε0 r² E_n² (Feng & Hays 2003,
//!   doi:10.1016/j.powtec.2003.08.005; [`crate::laws::electrostatic::FengHays`]), with E_n = E_i·n the
//!   field of the other charges, and q_i times the tangential part of E_i.
//!
//! With α = β = 1, δ = 0 the two forms agree at contact (h = r).
//!
//! **Cutoff and cost.** r_c = `cutoff_diameters` × the largest diameter (5 by default), clamped to
//! half of every periodic length (minimum image). `method = "multipole"` (default, module
//! `multipole`): exact sums over the 27 cells of width r_c/3 around the target and quadrupole
//! expansions of the cells beyond (their cutoff applies to the cell centre), 5–7× cheaper than
//! the direct sum on the 10k peer bed, with an expansion error below 1 % median (measured in
//! docs/charge-in-dem.md). `method = "direct"`: every source within r_c one by one, binned in
//! cells of width ≥ r_c/2 (the reference). The multipole method evaluates each pair of charges
//! in the near cells once, for both (Newton's third law, with the pair's images sharing one
//! distance; module `multipole`). Either way the order of every addition is fixed by the
//! particles and the grid, so the result does not depend on the number of threads. One
//! evaluation's cost on the 10k peer bed is in docs/results.md (`bash bench/dem_field_cost.sh`).
//! The field of the other
//! charges is recomputed every `update_every` steps (and whenever particles were re-ordered)
//! and held in between; the own floor image and eq 10 use the current height and charge every
//! step. The error of holding it is measured in docs/charge-in-dem.md.
//!
//! **Grounded blade.** When the blade is grounded (`image_blade`, by default the moving blade
//! named "blade" while its wall is grounded, [`crate::walls::Wall::electric`]), every charge in front of the blade's leading face
//! (the face normal to its motion) and within its extent across that axis gets an image −q
//! mirrored in the plane of that face, and that image its own floor image (+q): the exact
//! images of a charge in the corner of two grounded half-spaces. The approximation: the face is
//! taken as an infinite plane (the blade's edges and the gap under it are ignored) and its images
//! move with the blade only when the field is recomputed. The images act only on particles in
//! front of the face (the half-space where the method of images holds): behind the face plane,
//! in the gap under the blade and behind it, an image can lie next to a real particle, and its
//! nearly singular pull is not a force the blade exerts.
//!
//! **Clumps.** The members of one multi-sphere clump are one rigid body: the Coulomb field of a
//! member's siblings is left out (their images stay), since internal forces do no work on a
//! rigid body and, held for `update_every` steps while the clump turns, they did.
//!
//! **Metal cores** (`[field.conductors]`, module `near`): between near neighbours the
//! two-conductor force across the films replaces the point-charge force (induced charges,
//! like charges that attract at short range, the bipolar enhancement at film gaps).
//!
//! With `[field.conductors]` the cores are also polarised (module `polarise`): each carries the
//! induced dipole 4π ε0 a³ E in the held field E of the other charges and feels the force of
//! that dipole in the gradient of every charge within `dipole_range_diameters`, held like the
//! field; with `dipole_every` = m > 1 recomputed at every m-th evaluation of the field only
//! (and after a re-order), held in between (a longer time step for the slowest part of the
//! stage; its error on the peer bed is in docs/results.md).
//!
//! **In the step**, the part of the stage that needs no force comes before the pair loop
//! ([`FieldStage::prepare`]): the held field recomputed when stale and, with conductors, the
//! near pairs' force forms, which the pair loop adds in its visit of each pair; the rest
//! ([`FieldStage::apply`]) follows the wall loop.
//!
//! Not modelled: dielectric polarisation of the glass walls, the far field beyond r_c,
//! dipole–dipole forces.

mod multipole;
mod near;
mod polarise;
pub use multipole::FieldKernel;
pub use near::{NearConductors, NearSlot};
pub use polarise::dipole_in_charge_field;

use crate::laws::electrostatic::FengHays;
use crate::laws::{COULOMB_K, EPSILON_0};
use crate::neighbor::Domain;
use crate::particles::Spheres;
use crate::state::Env;
use crate::vec3::{add, dot, scale, sub, Vec3};
use crate::walls::{Wall, WallShape};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Scenario `[field]`: the electrostatic field stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FieldSpec {
    /// Cutoff on the centre distance, in largest particle diameters (default 5).
    pub cutoff_diameters: f64,
    /// Recompute the field of the other charges every this many steps (default 50: measured in docs/charge-in-dem.md).
    pub update_every: u64,
    /// Name of the grounded plane wall that holds image charges (default: the first plane
    /// wall named "plate" or "floor"; `""` = no images).
    pub image_plane: Option<String>,
    /// Name of a grounded blade whose leading face holds image charges (default: the blade
    /// wall named "blade" when the charge stage grounds it and it moves; `""` = none).
    pub image_blade: Option<String>,
    /// Coefficients of eq 10 for particles touching the image plane (conducting core: 1, 1, 1.5).
    pub feng_hays: FengHays,
    /// A particle within this surface gap of the image plane counts as touching it, m (default 0).
    pub contact_gap_m: f64,
    /// How the field of the other charges is summed (default `"multipole"`).
    pub method: FieldMethod,
    /// Multipole cells per cutoff length (default 3: cells of width r_c/3).
    pub cells_per_cutoff: f64,
    /// Opening ratio θ of the multipole method: a far cell whose half-diagonal exceeds θ times
    /// its distance from the target is summed source by source (default 0.4).
    pub opening_ratio: f64,
    /// Near-field kernels of the multipole method (default `"auto"`; [`FieldKernel`]): the
    /// same field to round-off, another speed.
    pub kernel: FieldKernel,
    /// The near field of metal cores under films (`[field.conductors]`, module `near`): the
    /// two-conductor force between near neighbours in place of the point-charge force (default
    /// none: point charges).
    pub conductors: Option<NearConductors>,
}

/// How [`FieldStage`] sums the field of the other charges within the cutoff.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FieldMethod {
    /// Exact sums over the 27 neighbouring cells, quadrupole expansions of the cells beyond
    /// (module [`multipole`]); the cutoff of a far cell applies to its centre.
    #[default]
    Multipole,
    /// Every source within the cutoff, one by one (the reference).
    Direct,
}

impl Default for FieldSpec {
    fn default() -> Self {
        FieldSpec {
            cutoff_diameters: 5.0,
            update_every: 50,
            image_plane: None,
            image_blade: None,
            feng_hays: FengHays::conducting_core(),
            contact_gap_m: 0.0,
            method: FieldMethod::Multipole,
            cells_per_cutoff: 3.0,
            opening_ratio: 0.4,
            kernel: FieldKernel::Auto,
            conductors: None,
        }
    }
}

impl FieldSpec {
    /// Checks the ranges once.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.cutoff_diameters.is_finite() && self.cutoff_diameters > 0.0) {
            return Err(format!(
                "field.cutoff_diameters must be > 0, got {}",
                self.cutoff_diameters
            ));
        }
        if self.update_every == 0 {
            return Err("field.update_every must be >= 1".into());
        }
        if !(self.contact_gap_m.is_finite() && self.contact_gap_m >= 0.0) {
            return Err(format!(
                "field.contact_gap_m must be >= 0 m, got {}",
                self.contact_gap_m
            ));
        }
        if !(self.cells_per_cutoff.is_finite()
            && self.cells_per_cutoff >= 1.0
            && self.cells_per_cutoff <= 16.0)
        {
            return Err(format!(
                "field.cells_per_cutoff must be in [1, 16], got {}",
                self.cells_per_cutoff
            ));
        }
        if !(self.opening_ratio.is_finite() && self.opening_ratio > 0.0) {
            return Err(format!(
                "field.opening_ratio must be > 0, got {}",
                self.opening_ratio
            ));
        }
        let f = self.feng_hays;
        if ![f.alpha, f.beta, f.delta].iter().all(|v| v.is_finite()) {
            return Err("field.feng_hays: alpha, beta, delta must be finite".into());
        }
        if let Some(c) = &self.conductors {
            c.validate()?;
        }
        Ok(())
    }
}

/// The field stage of a world: its settings, the held field and counters.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FieldStage {
    /// Settings.
    pub spec: FieldSpec,
    /// The image plane: (point, unit normal into the domain), or none.
    pub plane: Option<(Vec3, Vec3)>,
    /// The image plane wall's material index.
    #[serde(default)]
    plane_material: Option<u16>,
    /// The blade whose leading face can hold images: (wall index, axis, sign of the face
    /// normal). Whether it does is [`FieldStage::image_blade`].
    pub blade: Option<(usize, usize, f64)>,
    /// The blade holds images only while its wall is grounded (the default choice of the
    /// blade; a blade named by `image_blade` holds them whatever its wall's condition).
    blade_if_grounded: bool,
    /// Cutoff actually used, m.
    pub cutoff_m: f64,
    /// Field of the other charges (with their images) at each particle, V/m, as last computed.
    pub e_others: Vec<Vec3>,
    /// Particle ids when `e_others` was computed (re-ordering forces a recomputation).
    ids: Vec<u64>,
    /// Step of the last full field evaluation.
    pub last_update: u64,
    /// Full field evaluations so far.
    pub updates: u64,
    /// Wall-clock time spent in this stage, s (not part of the state).
    #[serde(skip)]
    pub time_s: f64,
    #[serde(skip)]
    cells: Cells,
    #[serde(skip)]
    grid: multipole::MultipoleGrid,
    /// The near pairs' conductor matrices as last refreshed (module `near`).
    near: near::NearCache,
    /// Forces of the induced dipoles of the cores (module `polarise`), N, as last computed
    /// with the field and held with it.
    #[serde(default)]
    dipole_force: Vec<Vec3>,
    /// Dipole–charge pairs summed at the last field evaluation (not part of the state).
    #[serde(skip)]
    pub dipole_pairs: u64,
    #[serde(skip)]
    dipole_cells: Cells,
    /// Near pairs listed for the conductor force in the last step (not part of the state).
    #[serde(skip)]
    pub near_pairs: u64,
    /// Step of the last [`FieldStage::prepare`] whose near forces the pair loop adds (not part
    /// of the state).
    #[serde(skip)]
    near_in_pairs: Option<u64>,
    /// Neighbour-list builds when the particle ids were last compared (particles are
    /// re-ordered only when the list is rebuilt).
    #[serde(skip)]
    builds_seen: u64,
}

/// The per-step part of [`FieldStage::apply`]: the held field of the other charges times the
/// current charge, the own floor image at the current height, eq 10 at the plane.
#[derive(Clone, Copy)]
struct StepPass {
    plane: Option<(Vec3, Vec3)>,
    fh: FengHays,
    gap: f64,
}

impl StepPass {
    /// Adds the forces of particles `x`, `q`, `r` with held fields `e` to `force` (equal lengths).
    fn add(&self, force: &mut [Vec3], x: &[Vec3], q: &[f64], r: &[f64], e: &[Vec3]) {
        let (fh, gap) = (self.fh, self.gap);
        let skip_neutral = fh.delta == 0.0;
        let it = force.iter_mut().zip(x).zip(q).zip(r).zip(e);
        match self.plane {
            None => {
                for ((((f, _), &qi), _), ei) in it {
                    if qi != 0.0 {
                        *f = add(*f, scale(*ei, qi));
                    }
                }
            }
            Some((p, nrm)) => {
                for ((((f, xi), &qi), &ri), &ei) in it {
                    if qi == 0.0 && skip_neutral {
                        continue;
                    }
                    let h = dot(sub(*xi, p), nrm);
                    let df = if h <= ri + gap {
                        let en = dot(ei, nrm);
                        let et = sub(ei, scale(nrm, en));
                        add(scale(et, qi), scale(nrm, fh.normal_force(qi, ri, en)))
                    } else {
                        let self_image = -COULOMB_K * qi * qi / (4.0 * h * h);
                        add(scale(ei, qi), scale(nrm, self_image))
                    };
                    *f = add(*f, df);
                }
            }
        }
    }
}

/// Sources binned by cell, SoA.
#[derive(Debug, Clone, Default)]
struct Cells {
    dims: [usize; 3],
    origin: Vec3,
    width: Vec3,
    reach: [usize; 3],
    start: Vec<u32>,
    x: Vec<Vec3>,
    q: Vec<f64>,
    h: Vec<f64>,
    idx: Vec<u32>,
}

impl FieldStage {
    /// Resolves `spec` against a world (its walls, box and particle sizes).
    pub fn new(spec: FieldSpec, env: &Env, s: &Spheres) -> Result<Self, String> {
        spec.validate()?;
        let find = |name: &str| {
            env.walls
                .iter()
                .find(|w| w.name == name)
                .map(|w| match &w.shape {
                    WallShape::Plane(p) => Ok((p.point, p.normal, w.material)),
                    WallShape::Blade(_) => Err(format!(
                        "field.image_plane: wall `{name}` is a blade, not a plane"
                    )),
                    WallShape::Cone(_) => Err(format!(
                        "field.image_plane: wall `{name}` is a cone, not a plane"
                    )),
                })
        };
        let plane_wall = match spec.image_plane.as_deref() {
            Some("") => None,
            Some(name) => Some(
                find(name)
                    .ok_or_else(|| format!("field.image_plane: no wall named `{name}`"))??,
            ),
            None => match find("plate").or_else(|| find("floor")) {
                Some(r) => Some(r?),
                None => None,
            },
        };
        let plane = plane_wall.map(|(p, n, _)| (p, n));
        let plane_material = plane_wall.map(|(_, _, m)| m);
        if let Some((_, n)) = plane {
            for k in 0..3 {
                if env.domain.periodic[k] && n[k].abs() > 1e-12 {
                    return Err(
                        "field.image_plane: the image plane must be parallel to the periodic axes"
                            .into(),
                    );
                }
            }
            for w in env.walls {
                if let WallShape::Plane(p) = &w.shape {
                    if dot(p.velocity, p.velocity) > 0.0 && plane.map(|(x, _)| x) == Some(p.point) {
                        return Err(format!(
                            "field.image_plane: wall `{}` moves; the image plane must be fixed",
                            w.name
                        ));
                    }
                }
            }
        }
        let blade = resolve_blade(spec.image_blade.as_deref(), env)?;
        let blade_if_grounded = spec.image_blade.is_none();
        let dmax = 2.0 * s.radius.iter().cloned().fold(0.0, f64::max);
        let mut cutoff = spec.cutoff_diameters * dmax;
        for k in 0..3 {
            if env.domain.periodic[k] {
                cutoff = cutoff.min(0.5 * env.domain.length(k));
            }
        }
        Ok(FieldStage {
            spec,
            plane,
            plane_material,
            blade,
            blade_if_grounded,
            cutoff_m: cutoff,
            e_others: Vec::new(),
            ids: Vec::new(),
            last_update: 0,
            updates: 0,
            time_s: 0.0,
            cells: Cells::default(),
            grid: multipole::MultipoleGrid::default(),
            near: near::NearCache::default(),
            dipole_force: Vec::new(),
            dipole_pairs: 0,
            dipole_cells: Cells::default(),
            near_pairs: 0,
            near_in_pairs: None,
            builds_seen: u64::MAX,
        })
    }

    /// Work of the last multipole evaluation: (near-field source visits — a pair of the
    /// symmetric near sum counted once for its two particles —, far-field cell
    /// expansions evaluated), summed over all targets (0, 0 for the direct method).
    pub fn last_work(&self) -> (u64, u64) {
        (self.grid.near_evals, self.grid.far_evals)
    }

    /// The blade whose leading face holds images now, (wall index, axis, sign of the face
    /// normal): the resolved blade, by default only while its wall conducts
    /// ([`crate::walls::Electric::is_conductor`], read from the wall, so the order in which the
    /// charge and field stages are switched on does not matter).
    pub fn image_blade(&self, walls: &[Wall]) -> Option<(usize, usize, f64)> {
        self.blade.filter(|&(w, _, _)| {
            !self.blade_if_grounded || walls.get(w).is_some_and(|w| w.electric.is_conductor())
        })
    }

    /// Whether the held field of the other charges is to be recomputed at this state: none is
    /// held, the particles were re-ordered, or `update_every` steps have passed.
    fn is_stale(&mut self, env: &Env, s: &Spheres) -> bool {
        // re-ordered particles: compared only after a list rebuild (the only place they move)
        let reordered = if self.builds_seen != env.nlist.builds {
            self.builds_seen = env.nlist.builds;
            self.ids != s.id
        } else {
            false
        };
        self.e_others.len() != s.len()
            || reordered
            || env.step >= self.last_update.saturating_add(self.spec.update_every)
            || env.step < self.last_update
    }

    /// The part of a step's field stage that comes before the pair loop: the held field
    /// recomputed when it is stale (as [`FieldStage::apply`] would), and, with
    /// `[field.conductors]`, the near pairs' force forms per slot of the neighbour list, which
    /// the pair loop adds in its own visit of each pair (module `near`; no second pass over
    /// the pairs). None without conductors or without a charge; then `apply` does it all.
    pub(crate) fn prepare(&mut self, env: &Env, s: &Spheres) -> Option<&[NearSlot]> {
        let nc = self.spec.conductors?;
        let t0 = std::time::Instant::now();
        if !s.charge.iter().any(|&q| q != 0.0) {
            self.time_s += t0.elapsed().as_secs_f64();
            return None;
        }
        let stale = self.is_stale(env, s);
        if stale {
            self.update(env, s);
        }
        let (slots, count) = near::prepare_slots(&nc, &mut self.near, env, s, stale, self.plane);
        self.near_pairs = count;
        self.near_in_pairs = Some(env.step);
        self.time_s += t0.elapsed().as_secs_f64();
        Some(slots)
    }

    /// Adds the electrostatic forces of the current state to `s.force`. After
    /// [`FieldStage::prepare`] at this step (`near_in_pairs`), the near pairs' conductor
    /// forces were added by the pair loop and are left out here.
    pub(crate) fn apply(&mut self, env: &Env, s: &mut Spheres, near_in_pairs: bool) {
        let t0 = std::time::Instant::now();
        let n = s.len();
        let any = s.charge.iter().any(|&q| q != 0.0);
        if !any {
            self.time_s += t0.elapsed().as_secs_f64();
            return;
        }
        let near_in_pairs = near_in_pairs && self.near_in_pairs == Some(env.step);
        self.near_in_pairs = None;
        let stale = self.is_stale(env, s);
        if stale {
            self.update(env, s);
        }
        let pass = StepPass {
            plane: self.plane,
            fh: self.spec.feng_hays,
            gap: self.spec.contact_gap_m,
        };
        let e = &self.e_others[..n];
        let (x, q, r) = (&s.x[..n], &s.charge[..n], &s.radius[..n]);
        const CHUNK: usize = 2048;
        if rayon::current_num_threads() > 1 && n > CHUNK {
            s.force[..n]
                .par_chunks_mut(CHUNK)
                .enumerate()
                .for_each(|(c, f)| {
                    let a = c * CHUNK;
                    let b = a + f.len();
                    pass.add(f, &x[a..b], &q[a..b], &r[a..b], &e[a..b]);
                });
        } else {
            pass.add(&mut s.force[..n], x, q, r, e);
        }
        if let Some(nc) = self.spec.conductors {
            let plate = self.plane.map(|(point, normal)| near::PlateContact {
                point,
                normal,
                contact_gap: self.spec.contact_gap_m,
                alpha: self.spec.feng_hays.alpha,
                material: self.plane_material,
            });
            if near_in_pairs {
                near::add_plate_forces(&nc, &mut self.near, env, s, stale, plate);
            } else {
                self.near_pairs = near::add_near_forces(&nc, &mut self.near, env, s, stale, plate);
            }
            if nc.induced_dipoles && self.dipole_force.len() == n {
                for (f, d) in s.force[..n].iter_mut().zip(&self.dipole_force) {
                    *f = add(*f, *d);
                }
            }
        }
        self.time_s += t0.elapsed().as_secs_f64();
    }

    /// Recomputes the field of the other charges at every particle.
    ///
    /// The images in the grounded blade's leading face are summed apart and added only at
    /// particles in front of that face: the method of images holds in the half-space in front of
    /// the conductor, and behind the face plane (under the blade in the gap, and behind it) an
    /// image of a charge further in front can lie next to a real particle and pull on it with
    /// a nearly singular force that the blade does not exert (the 4 m/s particles behind the
    /// blade of the charged spreading runs).
    fn update(&mut self, env: &Env, s: &Spheres) {
        let n = s.len();
        let mut e = std::mem::take(&mut self.e_others);
        self.evaluate(env, s, &s.x, &s.charge, &mut e);
        // the images of the charges in front of the grounded blade, summed as sources of their own
        if let Some((w, axis, sign)) = self.image_blade(env.walls) {
            if let WallShape::Blade(b) = &env.walls[w].shape {
                let (lo, hi) = b.box_at(env.time);
                let face = if sign > 0.0 { hi[axis] } else { lo[axis] };
                let mut xe = s.x.clone();
                let mut qe = vec![0.0; n];
                for i in 0..n {
                    let (xi, qi) = (s.x[i], s.charge[i]);
                    let d = sign * (xi[axis] - face);
                    let beside = (0..3).all(|k| {
                        k == axis || env.domain.periodic[k] || (xi[k] >= lo[k] && xi[k] <= hi[k])
                    });
                    if qi != 0.0 && d > 0.0 && beside {
                        let mut xm = xi;
                        xm[axis] -= 2.0 * sign * d;
                        xe.push(xm);
                        qe.push(-qi);
                    }
                }
                if xe.len() > n {
                    let mut ei = Vec::new();
                    self.evaluate(env, s, &xe, &qe, &mut ei);
                    for i in 0..n {
                        if sign * (s.x[i][axis] - face) > 0.0 {
                            e[i] = add(e[i], ei[i]);
                        }
                    }
                }
            }
        }
        remove_sibling_fields(env, s, &mut e);
        // the dipoles' forces: recomputed at every `dipole_every`-th evaluation (and whenever
        // the particles were re-ordered), held with the field in between
        let dipoles = self.spec.conductors.filter(|c| c.induced_dipoles);
        let held = dipoles.is_some_and(|nc| {
            !self.updates.is_multiple_of(nc.dipole_every)
                && self.dipole_force.len() == n
                && self.ids == s.id
        });
        if !held {
            self.dipole_force.clear();
            self.dipole_pairs = 0;
        }
        if let Some(nc) = dipoles.filter(|_| !held) {
            let dmax = 2.0 * s.radius.iter().cloned().fold(0.0, f64::max);
            let range = (nc.dipole_range_diameters * dmax).min(self.cutoff_m);
            if range > 0.0 {
                self.dipole_cells
                    .fill(env.domain, self.plane, &s.x, &s.charge, range);
                let pol = polarise::Polarise {
                    cells: &self.dipole_cells,
                    domain: env.domain,
                    plane_normal: self.plane.map(|(_, nrm)| nrm),
                    range,
                    film_m: nc.film_thickness_m,
                    near_gap_radii: Some(nc.gap_radii),
                };
                self.dipole_pairs = pol.forces(s, &e, &mut self.dipole_force);
            }
        }
        self.e_others = e;
        self.ids.clone_from(&s.id);
        self.last_update = env.step;
        self.updates += 1;
    }

    /// Field at each of the first `s.len()` points of `xs` of every other source
    /// (`qs` ≠ 0) within the cutoff, with its image in the plate, by the stage's method.
    fn evaluate(&mut self, env: &Env, s: &Spheres, xs: &[Vec3], qs: &[f64], out: &mut Vec<Vec3>) {
        let n = s.len();
        if self.spec.method == FieldMethod::Multipole {
            self.grid.build(
                env.domain,
                xs,
                qs,
                n,
                self.cutoff_m,
                self.spec.cells_per_cutoff,
                self.plane,
            );
            self.grid.fields(
                self.cutoff_m,
                self.spec.opening_ratio,
                self.plane,
                n,
                out,
                self.spec.kernel.kernels(),
            );
            return;
        }
        self.bin(env.domain, xs, qs);
        out.clear();
        out.resize(n, [0.0; 3]);
        let c = &self.cells;
        let rc2 = self.cutoff_m * self.cutoff_m;
        let domain = env.domain;
        let plane = self.plane;
        let x = &s.x;
        let field_at = |(i, e): (usize, &mut Vec3)| {
            *e = field_of_others(c, domain, plane, rc2, i as u32, x[i]);
        };
        if rayon::current_num_threads() > 1 {
            out.par_iter_mut()
                .enumerate()
                .with_min_len(256)
                .for_each(field_at);
        } else {
            out.iter_mut().enumerate().for_each(field_at);
        }
    }

    fn bin(&mut self, domain: &Domain, x: &[Vec3], q: &[f64]) {
        self.cells.fill(domain, self.plane, x, q, self.cutoff_m);
    }
}

impl Cells {
    /// Bins the sources (`q` ≠ 0) of `x` in cells at least half of `range` (m) wide, with
    /// their heights above the image plane.
    pub(super) fn fill(
        &mut self,
        domain: &Domain,
        plane: Option<(Vec3, Vec3)>,
        x: &[Vec3],
        q: &[f64],
        range: f64,
    ) {
        let c = self;
        let w = 0.5 * range;
        let src: Vec<usize> = (0..x.len()).filter(|&i| q[i] != 0.0).collect();
        for k in 0..3 {
            let (lo, hi) = if domain.periodic[k] {
                (domain.lo[k], domain.hi[k])
            } else {
                let lo = src.iter().map(|&i| x[i][k]).fold(f64::INFINITY, f64::min);
                let hi = src
                    .iter()
                    .map(|&i| x[i][k])
                    .fold(f64::NEG_INFINITY, f64::max);
                if lo.is_finite() {
                    (lo, hi + 1e-12)
                } else {
                    (0.0, 1.0)
                }
            };
            let l = (hi - lo).max(w);
            let mut d = ((l / (w * (1.0 + 1e-9))).floor() as usize).clamp(1, 1 << 16);
            // bound the number of cells for sparse or wide systems
            while d > 1 && d as f64 > 4.0 * (src.len() as f64).cbrt() + 8.0 && !domain.periodic[k] {
                d = d.div_ceil(2);
            }
            c.dims[k] = d;
            c.origin[k] = lo;
            c.width[k] = l / d as f64;
            c.reach[k] = ((range / c.width[k]).ceil() as usize).min(2);
        }
        let total = c.dims[0] * c.dims[1] * c.dims[2];
        c.start.clear();
        c.start.resize(total + 1, 0);
        let cell_of: Vec<usize> = src.iter().map(|&i| c.cell(&x[i])).collect();
        for &cc in &cell_of {
            c.start[cc + 1] += 1;
        }
        for k in 0..total {
            c.start[k + 1] += c.start[k];
        }
        let m = src.len();
        c.x.clear();
        c.x.resize(m, [0.0; 3]);
        c.q.clear();
        c.q.resize(m, 0.0);
        c.h.clear();
        c.h.resize(m, 0.0);
        c.idx.clear();
        c.idx.resize(m, 0);
        let mut fill: Vec<u32> = c.start[..total].to_vec();
        for (&i, &cc) in src.iter().zip(&cell_of) {
            let k = fill[cc] as usize;
            fill[cc] += 1;
            c.x[k] = x[i];
            c.q[k] = q[i];
            c.h[k] = match plane {
                Some((p, nrm)) => dot(sub(x[i], p), nrm),
                None => 0.0,
            };
            c.idx[k] = i as u32;
        }
    }

    #[inline]
    fn coord(&self, p: &Vec3, k: usize) -> usize {
        let c = ((p[k] - self.origin[k]) / self.width[k]).floor();
        if c < 0.0 {
            0
        } else {
            (c as usize).min(self.dims[k] - 1)
        }
    }
    #[inline]
    fn cell(&self, p: &Vec3) -> usize {
        (self.coord(p, 2) * self.dims[1] + self.coord(p, 1)) * self.dims[0] + self.coord(p, 0)
    }
    /// The distinct cell indices along axis k within reach of cell `c`, in ascending order
    /// (reach ≤ 2 since cells are at least half the cutoff wide).
    #[inline]
    fn span(&self, k: usize, c: usize, periodic: bool, out: &mut [usize; 5]) -> usize {
        let d = self.dims[k];
        let r = self.reach[k].min(2);
        if 2 * r + 1 >= d {
            for (a, o) in out.iter_mut().enumerate().take(d) {
                *o = a;
            }
            return d;
        }
        if periodic {
            for o in 0..=2 * r {
                out[o] = (c + d + o - r) % d;
            }
            out[..2 * r + 1].sort_unstable();
            2 * r + 1
        } else {
            let lo = c.saturating_sub(r);
            let hi = (c + r).min(d - 1);
            for (m, a) in (lo..=hi).enumerate() {
                out[m] = a;
            }
            hi - lo + 1
        }
    }
}

/// Field at `xi` of every source other than `self_idx` within the cutoff, with its image, V/m.
#[inline]
fn field_of_others(
    c: &Cells,
    domain: &Domain,
    plane: Option<(Vec3, Vec3)>,
    rc2: f64,
    self_idx: u32,
    xi: Vec3,
) -> Vec3 {
    let mut e = [0.0; 3];
    if c.q.is_empty() {
        return e;
    }
    let nrm = plane.map(|(_, n)| n).unwrap_or([0.0; 3]);
    let has_plane = plane.is_some();
    let mut sx = [0usize; 5];
    let mut sy = [0usize; 5];
    let mut sz = [0usize; 5];
    let nx = c.span(0, c.coord(&xi, 0), domain.periodic[0], &mut sx);
    let ny = c.span(1, c.coord(&xi, 1), domain.periodic[1], &mut sy);
    let nz = c.span(2, c.coord(&xi, 2), domain.periodic[2], &mut sz);
    for &cz in &sz[..nz] {
        for &cy in &sy[..ny] {
            let row = (cz * c.dims[1] + cy) * c.dims[0];
            for &cx in &sx[..nx] {
                let cell = row + cx;
                let (a, b) = (c.start[cell] as usize, c.start[cell + 1] as usize);
                for k in a..b {
                    if c.idx[k] == self_idx {
                        continue;
                    }
                    let xj = c.x[k];
                    let mut d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                    domain.min_image(&mut d);
                    let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    if r2 > rc2 || r2 == 0.0 {
                        continue;
                    }
                    let s = COULOMB_K * c.q[k] / (r2 * r2.sqrt());
                    e[0] += s * d[0];
                    e[1] += s * d[1];
                    e[2] += s * d[2];
                    if has_plane {
                        // x_i − x_j' = d + 2 h_j n
                        let t = 2.0 * c.h[k];
                        let m = [d[0] + t * nrm[0], d[1] + t * nrm[1], d[2] + t * nrm[2]];
                        let m2 = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
                        let si = COULOMB_K * c.q[k] / (m2 * m2.sqrt());
                        e[0] -= si * m[0];
                        e[1] -= si * m[1];
                        e[2] -= si * m[2];
                    }
                }
            }
        }
    }
    e
}

/// Takes out of `e` the direct Coulomb field of the other members of the same clump (their
/// images stay: an image is outside the body). The members of a clump are one rigid body, so
/// their mutual forces are internal: exactly, they cancel in the clump's force and torque. Kept,
/// they do not cancel here: the field is held for `update_every` steps while the clump turns,
/// and held central forces between members at fixed lever arms give a torque
/// a f (u0 × u) for members a apart, attracting with force f, turned from u0 to u; for
/// opposite charges it turns the clump further (positive feedback), and members overlapping by
/// a fraction of a radius carry f ≈ k q²/a² ≈ 1e-6 N at q/m = 3e-4 C/kg: the clumps spun up to
/// 1–2 m/s beside the blade. The sibling field also entered eq 10's polarisation term at the
/// plate. The terms subtracted are those the sums added (same positions, minimum image).
fn remove_sibling_fields(env: &Env, s: &Spheres, e: &mut [Vec3]) {
    let c = env.clumps;
    if c.start.len() < 2 {
        return;
    }
    let (x, q) = (&s.x, &s.charge);
    for b in 0..c.start.len() - 1 {
        let m = &c.member[c.start[b] as usize..c.start[b + 1] as usize];
        for &i in m {
            let i = i as usize;
            for &j in m {
                let j = j as usize;
                if i == j || q[j] == 0.0 {
                    continue;
                }
                let mut d = sub(x[i], x[j]);
                env.domain.min_image(&mut d);
                let r2 = dot(d, d);
                if r2 == 0.0 {
                    continue;
                }
                let s = COULOMB_K * q[j] / (r2 * r2.sqrt());
                e[i] = sub(e[i], scale(d, s));
            }
        }
    }
}

/// The blade named by `image_blade` (or, by default, the moving blade wall named "blade"; it
/// holds images while grounded, [`FieldStage::image_blade`]): (wall index, axis of its leading
/// face, sign of the face normal).
fn resolve_blade(name: Option<&str>, env: &Env) -> Result<Option<(usize, usize, f64)>, String> {
    let (name, explicit) = match name {
        Some("") => return Ok(None),
        Some(n) => (n, true),
        None => ("blade", false),
    };
    let Some(w) = env.walls.iter().position(|w| w.name == name) else {
        return if explicit {
            Err(format!("field.image_blade: no wall named `{name}`"))
        } else {
            Ok(None)
        };
    };
    let WallShape::Blade(b) = &env.walls[w].shape else {
        return if explicit {
            Err(format!(
                "field.image_blade: wall `{name}` is a plane, not a blade (planes hold images through image_plane)"
            ))
        } else {
            Ok(None)
        };
    };
    let v = b.velocity;
    let axis = (0..3)
        .max_by(|&a, &c| v[a].abs().total_cmp(&v[c].abs()))
        .unwrap_or(0);
    if v[axis] == 0.0 {
        if !explicit {
            // the default: a blade at rest has no leading face, so no images
            return Ok(None);
        }
        return Err(format!(
            "field.image_blade: blade `{name}` does not move, so it has no leading face to hold images (set image_blade = \"\")"
        ));
    }
    if env.domain.periodic[axis] {
        if !explicit {
            // the default: a face normal to a periodic axis holds no images
            return Ok(None);
        }
        return Err(format!(
            "field.image_blade: blade `{name}` moves along a periodic axis; its image face must be normal to a bounded axis"
        ));
    }
    Ok(Some((w, axis, v[axis].signum())))
}

/// Field of the own image at height `h` above a grounded plane, along its normal, V/m
/// (−q/(4π ε0 (2h)²)); exposed for checks.
pub fn self_image_field_normal(q: f64, h: f64) -> f64 {
    -q / (16.0 * std::f64::consts::PI * EPSILON_0 * h * h)
}
