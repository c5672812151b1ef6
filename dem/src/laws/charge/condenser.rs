//! The condenser model of contact charging (Matsusaka & Masuda 2003): a contact is a
//! capacitor ε0 A/z0 charged towards the contact potential difference.

use crate::laws::EPSILON_0;
use std::f64::consts::PI;

/// Self-capacitance of an isolated conducting sphere, 4π ε0 R, F.
#[inline]
pub fn self_capacitance(radius: f64) -> f64 {
    4.0 * PI * EPSILON_0 * radius
}

/// Capacitance of a contact of area `area` across the effective gap `z0`, ε0 A/z0, F.
#[inline]
pub fn contact_capacitance(area: f64, z0: f64) -> f64 {
    EPSILON_0 * area / z0
}

/// Potential difference V_i − V_j of two isolated charged conductors, V.
#[inline]
pub fn potential_difference(q_i: f64, c_i: f64, q_j: f64, c_j: f64) -> f64 {
    q_i / c_i - q_j / c_j
}

/// Parameters of the condenser model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CondenserModel {
    /// charging efficiency k (0..1).
    pub efficiency: f64,
    /// contact potential difference V_c driving charge onto body i, V.
    pub contact_potential_v: f64,
    /// effective gap z0 of the contact capacitor, m.
    pub gap_m: f64,
}

impl CondenserModel {
    /// Checks k in (0, 1], V_c finite, z0 > 0.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.efficiency > 0.0 && self.efficiency <= 1.0) {
            return Err(format!(
                "charging efficiency must be in (0, 1], got {}",
                self.efficiency
            ));
        }
        if !self.contact_potential_v.is_finite() {
            return Err(format!(
                "contact potential must be finite, got {}",
                self.contact_potential_v
            ));
        }
        if !(self.gap_m.is_finite() && self.gap_m > 0.0) {
            return Err(format!(
                "condenser gap z0 must be finite and > 0, got {}",
                self.gap_m
            ));
        }
        Ok(())
    }

    /// Charge gained by body i in one contact of area `area` (m²) at potential difference
    /// `delta_v` = V_i − V_j (V): k ε0 A/z0 (V_c − ΔV), C.
    #[inline]
    pub fn transfer(&self, area: f64, delta_v: f64) -> f64 {
        self.efficiency
            * contact_capacitance(area, self.gap_m)
            * (self.contact_potential_v - delta_v)
    }

    /// The per-step form: charge gained by body i as the contact area grows from the largest
    /// area reached so far in this contact (`max_area`, the per-contact state, 0 at first
    /// touch) to `area`. Returns (Δq_i, new max area).
    #[inline]
    pub fn incremental_transfer(&self, area: f64, max_area: f64, delta_v: f64) -> (f64, f64) {
        if area > max_area {
            (self.transfer(area - max_area, delta_v), area)
        } else {
            (0.0, max_area)
        }
    }
}
