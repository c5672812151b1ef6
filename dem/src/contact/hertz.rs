//! Hertz normal contact of elastic spheres: the per-step force and contact radius the contact
//! loop calls. The formulas live in [`crate::laws::hertz`] (with the impact and load closed
//! forms); this module names the two the contact terms use.

pub use crate::laws::hertz::{hertz_contact_radius, hertz_normal_force};
