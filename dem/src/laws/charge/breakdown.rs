//! Air breakdown caps a particle's surface field at E_b: σ_max = ε0 E_b, q_max = 4π R² ε0 E_b.

use crate::laws::{AIR_BREAKDOWN_FIELD, EPSILON_0};
use std::f64::consts::PI;

/// Largest charge a sphere of radius `radius` holds before its surface field reaches air
/// breakdown, 4π R² ε0 E_b, C.
#[inline]
pub fn breakdown_charge(radius: f64) -> f64 {
    4.0 * PI * radius * radius * EPSILON_0 * AIR_BREAKDOWN_FIELD
}

/// Breakdown-limited charge-to-mass ratio 3 ε0 E_b/(ρ R), C/kg.
#[inline]
pub fn breakdown_q_per_m(radius: f64, density: f64) -> f64 {
    3.0 * EPSILON_0 * AIR_BREAKDOWN_FIELD / (density * radius)
}

/// `q` clamped to ±[`breakdown_charge`] (the excess is lost to the gas discharge).
#[inline]
pub fn clamp_to_breakdown(q: f64, radius: f64) -> f64 {
    let m = breakdown_charge(radius);
    q.clamp(-m, m)
}
