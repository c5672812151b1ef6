//! Liquid-bridge (capillary) attraction as a registered pair term (scenario `[contact.capillary]`).
//!
//! **Force**: the Willett et al. (2000, doi:10.1021/la000657y) closed form of
//! [`crate::laws::capillary::CapillaryBridge`], F = 2π R γ cos θ/(1 + 2.1 S⁺ + 10 S⁺²),
//! S⁺ = (s/2)√(R/V), R = 2R*, with the bridge volume condensed from the relative humidity
//! (Kelvin equation, V = 4π R* r_K² cos²θ, computed per pair from its R*).
//!
//! **Gap**: s = max(−δ, 0) + s_a, the surface separation plus the asperity gap s_a
//! (`asperity_m`, rough particles: the bridge forms across the asperities). While the bodies
//! overlap the asperities touch and s = s_a: the force of a bridge in contact is its contact
//! value F(s_a), whatever the overlap. This matters with softened contacts: the simulated
//! overlap is (E/E_sim)^(2/3) times the physical one (≈ 1000× at 5 MPa for steel), so a gap that
//! shrank with the overlap would hand a rough contact the smooth-sphere force F(0) (57× F(5 nm)
//! for PREP at RH 0.4) as soon as the softened overlap passed s_a, and the overlap guard would stop the run
//! (docs/charge-in-dem.md, "Capillary bridges").
//!
//! **Hysteresis** (Lian, Thornton & Adams 1993; Willett et al.
//! 2000): a bridge forms when the bodies touch, acts on separation out to the rupture distance
//! s_rup = (1 + θ/2)(V^(1/3) + 0.1 V^(2/3)/R) (Willett's criterion; its leading term is Lian's
//! (1 + θ/2) V^(1/3)), ruptures beyond it, and is not re-formed until the next contact: no force
//! on approach. The state is the per-pair flag [`super::ContactHistory::liquid_bridge`], set by
//! the pair loop through [`Capillary::bridge_state`] and read here through
//! [`ContactGeometry::liquid_bridge`]. The liquid of a ruptured bridge is not tracked (it returns
//! to the films; the next contact condenses the Kelvin volume again).
//!
//! **Per material pair**: [`Capillary::set_pair`] gives one material pair its own contact angle
//! (the liquid's angle on the pair's two surfaces, e.g. the powder's oxide against a glass wall)
//! or no bridges at all ([`PairBridge::Off`]: a dry or hydrophobic surface); every other pair
//! uses `contact_angle_rad`. A pair without bridges has range 0 and no force.
//!
//! References: Lian G., Thornton C., Adams M.J. (1993) J. Colloid Interface Sci. 161, 138–147;
//! Willett C.D., Adams M.J., Johnson S.A., Seville J.P.K. (2000) Langmuir 16, 9396–9405.

use super::extra::{PairBodies, PairTerm};
use super::pair_table;
use super::terms::{ContactTerm, Param, Slot};
use super::{ContactGeometry, ContactHistory, PairCoeffs};
use crate::laws::capillary::{
    condensed_volume, CapillaryBridge, WATER_KELVIN_LENGTH_M, WATER_SURFACE_TENSION,
};
use serde::{Deserialize, Serialize};

/// The bridges of one material pair ([`Capillary::set_pair`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PairBridge {
    /// The term's own contact angle.
    #[default]
    Default,
    /// Bridges with this contact angle, rad.
    Angle(f64),
    /// No bridges between these materials.
    Off,
}

/// The capillary term (water by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Capillary {
    /// Relative humidity, fraction in (0, 1).
    pub relative_humidity: f64,
    /// Contact angle θ, rad.
    pub contact_angle_rad: f64,
    /// Surface tension γ, N/m.
    pub surface_tension_n_per_m: f64,
    /// Kelvin length γ V_m/(R_g T), m.
    pub kelvin_length_m: f64,
    /// Asperity gap added to the surface gap, m (0 = smooth).
    pub asperity_m: f64,
    /// Number of materials of `pairs` (0 = no per-pair table).
    pub n_materials: usize,
    /// The bridges per material pair, row-major `n × n` ([`Capillary::set_pair`]).
    pub pairs: Vec<PairBridge>,
}

impl Default for Capillary {
    fn default() -> Self {
        Capillary {
            relative_humidity: 0.4,
            contact_angle_rad: 0.0,
            surface_tension_n_per_m: WATER_SURFACE_TENSION,
            kelvin_length_m: WATER_KELVIN_LENGTH_M,
            asperity_m: 0.0,
            n_materials: 0,
            pairs: Vec::new(),
        }
    }
}

impl Capillary {
    /// Checks the humidity (0, 1), the angle [0, π/2) and positive constants.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.relative_humidity > 0.0 && self.relative_humidity < 1.0) {
            return Err(format!(
                "relative_humidity must be a fraction in (0, 1) (below 100 %), got {}",
                self.relative_humidity
            ));
        }
        if !(self.contact_angle_rad >= 0.0 && self.contact_angle_rad < std::f64::consts::FRAC_PI_2)
        {
            return Err(format!(
                "contact_angle_rad must be in [0, pi/2), got {}",
                self.contact_angle_rad
            ));
        }
        if self.pairs.len() != self.n_materials * self.n_materials {
            return Err(format!(
                "pairs must hold n_materials^2 = {} entries, got {}",
                self.n_materials * self.n_materials,
                self.pairs.len()
            ));
        }
        if let Some(PairBridge::Angle(t)) = self.pairs.iter().find(
            |p| matches!(p, PairBridge::Angle(t) if !(*t >= 0.0 && *t < std::f64::consts::FRAC_PI_2)),
        ) {
            return Err(format!(
                "a pair's contact angle must be in [0, pi/2) rad, got {t}"
            ));
        }
        if !(self.surface_tension_n_per_m > 0.0
            && self.kelvin_length_m > 0.0
            && self.asperity_m >= 0.0)
        {
            return Err(
                "surface_tension_n_per_m and kelvin_length_m must be > 0, asperity_m >= 0".into(),
            );
        }
        Ok(())
    }

    /// Gives material pair (a, b) its own bridges (symmetric): an angle or none.
    pub fn set_pair(&mut self, n_materials: usize, a: u16, b: u16, bridge: PairBridge) {
        let fill = PairBridge::Default;
        pair_table::set_symmetric(
            &mut self.n_materials,
            &mut self.pairs,
            n_materials,
            fill,
            (a, b),
            bridge,
        );
    }

    /// The contact angle of the pair of `c`, rad, or None when the pair forms no bridges.
    #[inline(always)]
    pub fn angle(&self, c: &PairCoeffs) -> Option<f64> {
        match pair_table::entry(self.n_materials, &self.pairs, c) {
            None | Some(PairBridge::Default) => Some(self.contact_angle_rad),
            Some(&PairBridge::Angle(t)) => Some(t),
            Some(PairBridge::Off) => None,
        }
    }

    /// The gap the bridge spans at overlap `delta` (negative: a separation), m:
    /// max(−δ, 0) + asperity gap — held at the asperity gap while the bodies overlap.
    #[inline(always)]
    pub fn bridge_gap(&self, delta: f64) -> f64 {
        (-delta).max(0.0) + self.asperity_m
    }

    /// The bridge state after this step, from the state before (`bridged`) and the geometry:
    /// formed on contact (δ > 0); kept while the gap stays within the rupture distance;
    /// ruptured beyond it (false), and not re-formed on approach. Uses the term's own angle.
    #[inline]
    pub fn bridge_state(&self, bridged: bool, g: &ContactGeometry) -> bool {
        self.bridge_state_at(self.contact_angle_rad, bridged, g)
    }

    /// [`Capillary::bridge_state`] for a pair of contact angle `theta` (rad).
    #[inline]
    pub fn bridge_state_at(&self, theta: f64, bridged: bool, g: &ContactGeometry) -> bool {
        if g.delta > 0.0 {
            return true;
        }
        bridged && self.bridge_gap(g.delta) <= self.bridge_at(theta, g.r_eff).rupture_gap(g.r_eff)
    }

    /// The bridge of a pair of effective radius `r_eff` at the term's own angle.
    #[inline]
    pub fn bridge(&self, r_eff: f64) -> CapillaryBridge {
        self.bridge_at(self.contact_angle_rad, r_eff)
    }

    /// The bridge of a pair of contact angle `theta` (rad) and effective radius `r_eff`.
    #[inline]
    pub fn bridge_at(&self, theta: f64, r_eff: f64) -> CapillaryBridge {
        let volume = condensed_volume(self.relative_humidity, r_eff, theta, self.kelvin_length_m)
            .unwrap_or(0.0);
        CapillaryBridge {
            surface_tension: self.surface_tension_n_per_m,
            contact_angle: theta,
            volume,
        }
    }
}

impl ContactTerm for Capillary {
    const NAME: &'static str = "capillary";
    const SLOT: Slot = Slot::Extra;
    const PARAMS: &'static [Param] = &[
        Param::new("relative_humidity", "1", "relative humidity, in (0, 1)"),
        Param::new("contact_angle_rad", "rad", "contact angle θ, in [0, π/2)"),
        Param::new(
            "surface_tension_n_per_m",
            "N/m",
            "surface tension γ of the liquid, > 0",
        ),
        Param::new("kelvin_length_m", "m", "Kelvin length γ V_m/(R_g T), > 0"),
        Param::new(
            "asperity_m",
            "m",
            "asperity gap added to the surface gap, >= 0",
        ),
    ];
    /// The bridge flag [`ContactHistory::liquid_bridge`].
    const HISTORY_LEN: usize = 1;
    const BEYOND_CONTACT: bool = true;
    fn validate(&self) -> Result<(), String> {
        Capillary::validate(self).map_err(|e| format!("contact.capillary: {e}"))
    }
}

impl PairTerm for Capillary {
    /// The rupture gap grows with R*; bounded here by that of a 1 mm sphere pair so the
    /// neighbour list reaches every bridge of ordinary powders.
    /// 0 for a pair without bridges.
    fn range(&self, c: &PairCoeffs) -> f64 {
        match self.angle(c) {
            Some(t) => self.bridge_at(t, 1e-3).rupture_gap(1e-3) + self.asperity_m,
            None => 0.0,
        }
    }
    /// The hysteresis: the bridge state after this step ([`Capillary::bridge_state_at`] at the
    /// pair's angle) into the contact's history and the geometry; never a bridge for a pair
    /// without bridges.
    #[inline(always)]
    fn update_history(&self, h: &mut ContactHistory, g: &mut ContactGeometry, c: &PairCoeffs) {
        h.liquid_bridge = match self.angle(c) {
            Some(t) => self.bridge_state_at(t, h.liquid_bridge, g),
            None => false,
        };
        g.liquid_bridge = h.liquid_bridge;
    }
    /// The bridge's attraction when a bridge joins the pair ([`ContactGeometry::liquid_bridge`]),
    /// at the gap [`Capillary::bridge_gap`] and the pair's angle; 0 otherwise.
    #[inline(always)]
    fn normal_force(&self, g: &ContactGeometry, c: &PairCoeffs, _b: &PairBodies) -> f64 {
        if !g.liquid_bridge {
            return 0.0;
        }
        let theta = self.angle(c).unwrap_or(self.contact_angle_rad);
        -self
            .bridge_at(theta, g.r_eff)
            .attraction(g.r_eff, self.bridge_gap(g.delta))
    }
}
