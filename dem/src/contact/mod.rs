//! The contact model: composable terms evaluated in one fixed order per pair,
//! normal (Hertz) → damping → cohesion (DMT) → F_n,crit → tangential (Mindlin) → rolling →
//! twisting, plus the registered [`extra`] terms (van der Waals, capillary, contact potential,
//! SJKR cohesion), some of which act beyond contact.
//!
//! The pair loop (in [`crate::world`]) builds a [`ContactGeometry`] once per pair, looks up the
//! pair's precomputed [`PairCoeffs`] (mixed moduli, damping constant, friction, ... per material
//! pair, checked once), and calls [`resolve`], which returns the force on i and the torques on
//! i and j. Hand-offs are explicit: the elastic normal force and the pull-off give F_n,crit,
//! which bounds the tangential, rolling and twisting springs; how cohesion enters that limit is
//! the material pair's [`CohesionLimit`].
//!
//! The formulas live as pure functions in one file per term: [`hertz`], [`damping`], [`dmt`],
//! [`mindlin`], [`rolling`], [`twisting`].

pub mod capillary;
pub mod contact_potential;
pub mod damping;
pub mod dmt;
pub mod extra;
pub mod hertz;
pub mod hook;
pub mod mindlin;
mod pair_table;
pub mod rolling;
pub mod sjkr;
pub mod terms;
pub mod twisting;
pub mod vdw;

use crate::material::{effective_modulus, effective_shear_modulus, Material, PairProps};
use crate::vec3::{add, cross, dot, scale, sub, Vec3};
use serde::{Deserialize, Serialize};

pub use damping::DampingLaw;
pub use extra::{ExtraTable, ExtraTerms};
pub use rolling::{RollingLaw, RollingStiffness};

/// Which contact terms are on, and their model constants (the scenario's `[contact]` table).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ContactModel {
    /// Restitution → damping mapping.
    #[serde(default)]
    pub damping: DampingLaw,
    /// Tangential damping as a multiple of the normal damping η_n (LAMMPS `x_gammat`).
    #[serde(default = "one")]
    pub tangential_damping_ratio: f64,
    /// Mindlin tangential spring with history on/off.
    #[serde(default = "yes")]
    pub tangential: bool,
    /// Rolling resistance law.
    #[serde(default)]
    pub rolling: RollingLaw,
    /// Marshall twisting resistance on/off.
    #[serde(default)]
    pub twisting: bool,
    /// DMT cohesion on/off (γ per pair from the materials).
    #[serde(default = "yes")]
    pub cohesion: bool,
    /// How γ follows a softened modulus ([`dmt::CohesionScaling`]).
    #[serde(default)]
    pub cohesion_scaling: dmt::CohesionScaling,
    /// Extra registered terms (van der Waals, capillary, contact potential, SJKR).
    #[serde(default)]
    pub extra: ExtraTerms,
    /// How cohesion enters the Coulomb limit, per material pair.
    #[serde(default)]
    pub cohesion_limit: CohesionLimits,
    /// The mass a clump member shows the contact laws ([`crate::rigid::contact_mass`]).
    #[serde(default)]
    pub clump_mass: crate::rigid::contact_mass::ClumpMass,
}

/// How the cohesive forces of a contact — the DMT pull-off F_pull and the attraction of the
/// extra terms (SJKR, van der Waals, capillary, contact potential) — enter the Coulomb limit
/// F_n,crit of the tangential, rolling and twisting springs, with F_coh = F_pull + max(−F_extra, 0):
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CohesionLimit {
    /// F_n,crit = |F_Hertz + F_coh|: cohesion raises the limit (Thornton 1991; Marshall 2009,
    /// eq 43; LAMMPS `pair granular` with `dmt`). The default.
    #[default]
    Raise,
    /// F_n,crit = |F_Hertz|: cohesion does not enter the limit (LIGGGHTS' cohesion models with
    /// `tangential_reduce off`, their default).
    Ignore,
    /// F_n,crit = |F_Hertz − F_coh|: cohesion lowers the limit (LIGGGHTS `tangential_reduce on`).
    Reduce,
}

impl CohesionLimit {
    /// The factor s of F_coh in F_n,crit = |F_Hertz + s F_coh|: 1, 0 or −1.
    pub fn factor(self) -> f64 {
        match self {
            CohesionLimit::Raise => 1.0,
            CohesionLimit::Ignore => 0.0,
            CohesionLimit::Reduce => -1.0,
        }
    }
}

/// The [`CohesionLimit`] of every material pair: one for all, and per-pair exceptions by
/// material index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct CohesionLimits {
    /// The limit of every pair not listed in `pairs`.
    pub default: CohesionLimit,
    /// Per material pair (a, b), either order.
    pub pairs: Vec<(u16, u16, CohesionLimit)>,
}

impl CohesionLimits {
    /// The limit of material pair (a, b).
    pub fn of(&self, a: u16, b: u16) -> CohesionLimit {
        self.pairs
            .iter()
            .rev()
            .find(|p| (p.0, p.1) == (a, b) || (p.0, p.1) == (b, a))
            .map(|p| p.2)
            .unwrap_or(self.default)
    }
}

fn one() -> f64 {
    1.0
}
fn yes() -> bool {
    true
}

impl ContactModel {
    /// The model's extra terms for [`evaluate`], None when none is on.
    #[inline(always)]
    pub fn extra_terms(&self) -> Option<&ExtraTerms> {
        (!self.extra.is_empty()).then_some(&self.extra)
    }
}

impl Default for ContactModel {
    fn default() -> Self {
        ContactModel {
            damping: DampingLaw::Paper,
            tangential_damping_ratio: 1.0,
            tangential: true,
            rolling: RollingLaw::default(),
            twisting: false,
            cohesion: true,
            cohesion_scaling: dmt::CohesionScaling::default(),
            extra: ExtraTerms::default(),
            cohesion_limit: CohesionLimits::default(),
            clump_mass: Default::default(),
        }
    }
}

/// Coefficients of one material pair, mixed and checked once before the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairCoeffs {
    /// Effective modulus E* from the simulated moduli, Pa.
    pub e_star: f64,
    /// Effective modulus E* from the physical moduli, Pa (for contact areas, charging).
    pub e_star_physical: f64,
    /// Effective shear modulus G* (simulated), Pa.
    pub g_star: f64,
    /// Dimensionless damping constant ĉ (see [`damping`]).
    pub c_hat: f64,
    /// Tangential/normal damping ratio.
    pub t_damp_ratio: f64,
    /// Sliding friction μ_s.
    pub mu_s: f64,
    /// Rolling friction μ_r.
    pub mu_r: f64,
    /// Surface energy γ the DMT term uses, J/m²: the pair's γ scaled for the softened modulus
    /// ([`dmt::CohesionScaling`]); 0 when cohesion is off.
    pub surface_energy: f64,
    /// The pair's input properties.
    pub props: PairProps,
    /// Material indices (a, b) of the pair (set by the world; per-pair tables of extra terms).
    #[serde(default)]
    pub mats: [u16; 2],
    /// The factor s of the cohesive forces in F_n,crit = |F_Hertz + s F_coh|
    /// ([`CohesionLimit::factor`]; 1 by default).
    #[serde(default = "one")]
    pub cohesion_limit: f64,
    /// The cohesion scaling's factor for this pair, (E*_sim/E*)^(2/5) or 1
    /// ([`dmt::CohesionScaling::factor`]), whether or not DMT is on. It also scales the
    /// attractions that, like DMT's, act while the films touch and keep their value over the
    /// overlap: the contact-potential term and the conductor near field of touching cores
    /// ([`crate::field::NearConductors`]). Left unscaled: van der Waals, SJKR and capillary
    /// bridges.
    #[serde(default = "one")]
    pub cohesion_factor: f64,
    /// The factor of the DMT pull-off in the Coulomb and rolling limits
    /// ([`dmt::CohesionScaling::limit_factor`]: 1, or 1/`cohesion_factor` to count the physical
    /// pull-off there).
    #[serde(default = "one")]
    pub pull_off_limit: f64,
}

impl PairCoeffs {
    /// Mixes two materials and a pair's properties under `model`.
    pub fn mix(a: &Material, b: &Material, props: PairProps, model: &ContactModel) -> Self {
        let e_star = effective_modulus(
            a.sim_youngs_modulus,
            a.poisson,
            b.sim_youngs_modulus,
            b.poisson,
        );
        let e_star_physical =
            effective_modulus(a.youngs_modulus, a.poisson, b.youngs_modulus, b.poisson);
        PairCoeffs {
            e_star,
            e_star_physical,
            g_star: effective_shear_modulus(
                a.sim_youngs_modulus,
                a.poisson,
                b.sim_youngs_modulus,
                b.poisson,
            ),
            c_hat: damping::damping_constant(model.damping, props.restitution),
            t_damp_ratio: model.tangential_damping_ratio,
            mu_s: if model.tangential {
                props.sliding_friction
            } else {
                0.0
            },
            mu_r: props.rolling_friction,
            surface_energy: if model.cohesion {
                props.surface_energy * model.cohesion_scaling.factor(e_star, e_star_physical)
            } else {
                0.0
            },
            cohesion_factor: model.cohesion_scaling.factor(e_star, e_star_physical),
            pull_off_limit: model.cohesion_scaling.limit_factor(e_star, e_star_physical),
            props,
            mats: [0, 0],
            cohesion_limit: model.cohesion_limit.default.factor(),
        }
    }

    /// The same coefficients tagged with their material indices.
    pub fn with_materials(mut self, a: usize, b: usize) -> Self {
        self.mats = [a as u16, b as u16];
        self
    }

    /// The same coefficients with the per-material-pair choices of `model` for the pair's
    /// materials ([`PairCoeffs::mats`]): its [`CohesionLimit`].
    pub fn with_pair_laws(mut self, model: &ContactModel) -> Self {
        self.cohesion_limit = model.cohesion_limit.of(self.mats[0], self.mats[1]).factor();
        self
    }
}

/// Geometry and kinematics of one pair, built once by the pair loop.
/// j is the other particle or a wall (infinite mass and radius; its velocity at the contact).
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactGeometry {
    /// Unit normal pointing from j to i.
    pub n: Vec3,
    /// Overlap δ = r_i + r_j − distance, m (negative: a gap).
    pub delta: f64,
    /// Effective radius R*, m.
    pub r_eff: f64,
    /// Effective mass m*, kg.
    pub m_eff: f64,
    /// Distance from the centre of i to the contact point, m.
    pub lever_i: f64,
    /// Distance from the centre of j to the contact point, m (0 for a wall).
    pub lever_j: f64,
    /// v_i − v_j (centre velocities; for a wall, its velocity), m/s.
    pub vr: Vec3,
    /// r_i ω_i + r_j ω_j, m/s (the rotational part of the contact-point velocity is −wr × n).
    pub wr: Vec3,
    /// ω_i − ω_j, rad/s.
    pub relrot: Vec3,
    /// A liquid bridge joins the pair: formed at its last contact and not yet ruptured
    /// (the pair loop sets it from [`ContactHistory::liquid_bridge`]; see [`capillary`]).
    pub liquid_bridge: bool,
}

/// One body of a contact as the geometry builder reads it: radius, the mass the contact laws
/// see ([`crate::world::World::contact_mass`]), centre velocity and angular velocity.
#[derive(Debug, Clone, Copy)]
pub struct Side {
    /// Radius, m.
    pub radius: f64,
    /// Contact mass, kg.
    pub mass: f64,
    /// Centre velocity, m/s.
    pub v: Vec3,
    /// Angular velocity, rad/s.
    pub omega: Vec3,
}

impl ContactGeometry {
    /// The geometry of the pair (i, j) whose centres are `r` > 0 apart along the minimum-image
    /// separation `d` = x_i − x_j: the one builder of every particle–particle consumer (the pair
    /// loop, [`crate::world::World::for_each_contact`], `for_each_contact_force`). The
    /// liquid-bridge flag starts false; [`evaluate`] sets it from the contact's history.
    #[inline(always)]
    pub fn pair(d: Vec3, r: f64, i: Side, j: Side) -> Self {
        let rinv = 1.0 / r;
        let n = [d[0] * rinv, d[1] * rinv, d[2] * rinv];
        let (ri, rj) = (i.radius, j.radius);
        let delta = ri + rj - r;
        let (wi, wj) = (i.omega, j.omega);
        ContactGeometry {
            n,
            delta,
            r_eff: ri * rj / (ri + rj),
            m_eff: i.mass * j.mass / (i.mass + j.mass),
            lever_i: ri - 0.5 * delta,
            lever_j: rj - 0.5 * delta,
            vr: sub(i.v, j.v),
            wr: [
                ri * wi[0] + rj * wj[0],
                ri * wi[1] + rj * wj[1],
                ri * wi[2] + rj * wj[2],
            ],
            relrot: sub(wi, wj),
            liquid_bridge: false,
        }
    }

    /// The geometry of a particle against a wall (infinite mass and radius: R* = r, m* = m;
    /// the wall's velocity at the contact): the one builder of the wall loop and
    /// [`crate::world::World::for_each_wall_contact_force`].
    #[inline(always)]
    pub fn wall(c: &crate::walls::WallContact, i: Side) -> Self {
        ContactGeometry {
            n: c.n,
            delta: c.delta,
            r_eff: i.radius,
            m_eff: i.mass,
            lever_i: i.radius - 0.5 * c.delta,
            lever_j: 0.0,
            vr: sub(i.v, c.velocity),
            wr: scale(i.omega, i.radius),
            relrot: i.omega,
            liquid_bridge: false,
        }
    }
}

/// Per-contact history: springs and the contact's age, cleared when the pair separates, and
/// the pair's liquid bridge, which outlives the contact until it ruptures.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct ContactHistory {
    /// Tangential spring ξ_t, m.
    pub tangential: Vec3,
    /// Rolling spring ξ_r, m.
    pub rolling: Vec3,
    /// Twisting angle θ, rad.
    pub twist: f64,
    /// Time in contact, s (0 = not in contact).
    pub age: f64,
    /// A liquid bridge joins the pair: set on contact, kept after separation, cleared when the
    /// gap exceeds the rupture distance ([`capillary::Capillary::bridge_state`]); a bridge is
    /// not re-formed on approach, only at the next contact.
    pub liquid_bridge: bool,
}

impl ContactHistory {
    /// True while the pair carries state: in contact, or joined by a liquid bridge.
    #[inline(always)]
    pub fn is_active(&self) -> bool {
        self.age > 0.0 || self.liquid_bridge
    }

    /// The pair has separated: springs and age cleared, a liquid bridge kept.
    #[inline(always)]
    pub fn separate(&mut self) {
        *self = ContactHistory {
            liquid_bridge: self.liquid_bridge,
            ..ContactHistory::default()
        };
    }
}

/// Result of one pair.
#[derive(Debug, Clone, Copy, Default)]
pub struct PairOut {
    /// Force on i, N (j gets −force).
    pub force: Vec3,
    /// Torque on i, N·m.
    pub torque_i: Vec3,
    /// Torque on j, N·m.
    pub torque_j: Vec3,
    /// Total normal force along n, N (positive = repulsive).
    pub normal: f64,
}

/// Everything the step does to one visited pair or particle–wall slot at geometry `g`, in the
/// one order every consumer shares (the pair loop, the wall loop and the force visitors):
/// 1. the liquid bridge's state from the contact's history (capillary hysteresis), into `h`
///    and `g`;
/// 2. the extra terms' normal force ([`ExtraTerms::normal_force`], `bodies` read only when a
///    term is on);
/// 3. apart (δ ≤ 0): the springs are cleared ([`ContactHistory::separate`]) and only the extra
///    force acts, along n (None when it is zero);
/// 4. in contact: the contact laws of [`resolve`], with the extra force handed to F_n and to
///    F_n,crit.
///
/// The visitors call it with `dt` = 0 on a copy of the history, so that they report the force
/// the step applies without advancing a spring.
///
/// The extra slot's terms are `extra`: the model's own, [`ContactModel::extra_terms`] (None
/// when no extra term is on; a loop decides that once, not per pair), or a table of terms
/// built outside the crate with [`crate::pair_terms!`] (how such a term is tested).
#[inline(always)]
pub fn evaluate<X: ExtraTable>(
    model: &ContactModel,
    extra: Option<&X>,
    c: &PairCoeffs,
    g: &mut ContactGeometry,
    h: &mut ContactHistory,
    dt: f64,
    bodies: impl FnOnce() -> extra::PairBodies,
) -> Option<PairOut> {
    // the extra terms' history first (the capillary bridge's hysteresis), then their force
    let extra = match extra {
        Some(x) => {
            x.update_history(h, g, c);
            x.normal_force(g, c, &bodies())
        }
        None => 0.0,
    };
    if g.delta <= 0.0 {
        if h.age > 0.0 {
            h.separate();
        }
        if extra == 0.0 {
            return None;
        }
        return Some(PairOut {
            force: scale(g.n, extra),
            normal: extra,
            ..Default::default()
        });
    }
    Some(resolve(model, c, g, h, dt, extra))
}

/// Evaluates the contact terms for a pair in contact (δ > 0) and updates its history: the
/// slots of [`terms`] in their fixed order, the hand-offs explicit.
/// `extra_fn` is the normal force of the extra terms (already evaluated by the caller).
#[inline(always)]
pub fn resolve(
    model: &ContactModel,
    c: &PairCoeffs,
    g: &ContactGeometry,
    h: &mut ContactHistory,
    dt: f64,
    extra_fn: f64,
) -> PairOut {
    let n = g.n;
    // normal: Hertz → a, k_n, F_Hertz
    let normal = terms::Hertz::normal(c, g);
    let a = normal.a;
    let f_hertz = normal.force;
    // damping: η_n at k_n
    let vn = dot(g.vr, n);
    let eta_n = terms::Viscoelastic::eta(c, g, normal.kn);
    let f_damp = -eta_n * vn;
    // cohesion: DMT pull-off
    let f_pull = terms::Dmt::pull_off(c, g);
    let f_n = f_hertz - f_pull + f_damp + extra_fn;
    // hand-off: the Coulomb limit of every spring, cohesion counted by the pair's factor (the
    // pull-off at the scaling's weight in the limits)
    let f_cohesive = c.pull_off_limit * f_pull + (-extra_fn).max(0.0);
    let fn_crit = (f_hertz + c.cohesion_limit * f_cohesive).abs();
    h.age += dt;

    let mut force = scale(n, f_n);
    let mut torque_i = [0.0; 3];
    let mut torque_j = [0.0; 3];

    if model.tangential {
        // tangential: Mindlin, bounded by μ_s F_n,crit; hands k_t, η_t to twisting
        let t = terms::Mindlin::force(c, g, &mut h.tangential, a, vn, eta_n, fn_crit, dt);
        force = add(force, t.force);
        let tor = cross(n, t.force);
        torque_i = scale(tor, -g.lever_i);
        torque_j = scale(tor, -g.lever_j);
        if model.twisting {
            let m = terms::Marshall::moment(c, g, &mut h.twist, &t, a, fn_crit, dt);
            torque_i = add(torque_i, scale(n, m));
            torque_j = sub(torque_j, scale(n, m));
        }
    }

    // rolling: bounded by μ_r F_n,crit
    if let Some(tr) = model.rolling.torque(c, g, &mut h.rolling, a, fn_crit, dt) {
        torque_i = add(torque_i, tr);
        torque_j = sub(torque_j, tr);
    }

    PairOut {
        force,
        torque_i,
        torque_j,
        normal: f_n,
    }
}
