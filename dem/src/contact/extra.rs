//! The extra slot of the contact model: normal forces beside the contact laws, in contact or
//! beyond it (van der Waals, capillary bridges, the contact potential, SJKR cohesion).
//!
//! A new term is one file implementing [`PairTerm`] (and [`super::terms::ContactTerm`]: name,
//! parameters with units, history length, range) plus one row in the [`crate::pair_terms!`]
//! invocation at the bottom of this file (and its [`super::terms::TERMS`] row). The engine then
//! - widens the neighbour list by the largest [`PairTerm::range`] over all material pairs, so
//!   pairs separated by a gap up to that range are visited;
//! - lets the term update its per-contact history first ([`PairTerm::update_history`]: the
//!   capillary bridge's hysteresis);
//! - calls [`PairTerm::normal_force`] for every visited pair (in contact or not) and adds it
//!   along the normal (positive = repulsive), and, for pairs in contact, counts an attractive
//!   term into the Coulomb limit of friction like the DMT pull-off (|F_Hertz + F_cohesive|).
//!
//! Dispatch is static: [`ExtraTerms`] is a struct with one `Option<T>` field per registered
//! term, each checked by a perfectly predicted branch; no vtable in the hot loop. The same
//! macro builds any other table of terms ([`ExtraTable`]), which
//! [`super::evaluate`] accepts: how a term defined outside the crate is tested.

use super::{ContactGeometry, ContactHistory, PairCoeffs};
use serde::{Deserialize, Serialize};

/// Per-particle data a term may read (charge now; more can be added).
#[derive(Debug, Clone, Copy, Default)]
pub struct PairBodies {
    /// Charge of i and of j, C (j = 0 for a wall).
    pub charge: [f64; 2],
    /// Radii of i and j, m (j = ∞ for a plane wall).
    pub radius: [f64; 2],
}

/// One pair force term acting beside the contact laws (the extra slot).
pub trait PairTerm: super::terms::ContactTerm + Send + Sync {
    /// The largest surface gap (m) at which the term acts for this material pair; 0 = contact only.
    fn range(&self, c: &PairCoeffs) -> f64;
    /// Updates the term's per-contact history from the geometry before the force (and tells
    /// the geometry): none by default.
    #[inline(always)]
    fn update_history(&self, _h: &mut ContactHistory, _g: &mut ContactGeometry, _c: &PairCoeffs) {}
    /// Normal force on i, N, positive = repulsive. `g.delta` < 0 is a gap of −δ.
    fn normal_force(&self, g: &ContactGeometry, c: &PairCoeffs, bodies: &PairBodies) -> f64;
}

/// A table of extra terms, as [`crate::pair_terms!`] generates it.
pub trait ExtraTable: Sync {
    /// True when no term is on (the engine then skips the calls entirely).
    fn is_empty(&self) -> bool;
    /// The largest range over the switched-on terms, m.
    fn range(&self, c: &PairCoeffs) -> f64;
    /// Every switched-on term's history update, in row order.
    fn update_history(&self, h: &mut ContactHistory, g: &mut ContactGeometry, c: &PairCoeffs);
    /// Sum of the terms' normal forces, N (positive = repulsive), in row order.
    fn normal_force(&self, g: &ContactGeometry, c: &PairCoeffs, b: &PairBodies) -> f64;
    /// Every switched-on term's parameter check.
    fn validate(&self) -> Result<(), String>;
}

/// Generates a table of extra terms: a struct with one optional slot per row
/// (`field: Type`, Type implementing [`PairTerm`]) and its [`ExtraTable`] impl. Attributes
/// before `struct` (derives, docs) are kept.
#[macro_export]
macro_rules! pair_terms {
    ($(#[$sm:meta])* $vis:vis struct $name:ident { $( $(#[$doc:meta])* $field:ident : $ty:ty ),* $(,)? }) => {
        $(#[$sm])*
        $vis struct $name {
            $( $(#[$doc])* pub $field: Option<$ty>, )*
        }

        impl $crate::contact::extra::ExtraTable for $name {
            #[inline(always)]
            fn is_empty(&self) -> bool {
                true $( && self.$field.is_none() )*
            }
            #[allow(unused_variables)]
            fn range(&self, c: &$crate::contact::PairCoeffs) -> f64 {
                #[allow(unused_mut)]
                let mut r = 0.0f64;
                $( if let Some(t) = &self.$field {
                    r = r.max($crate::contact::extra::PairTerm::range(t, c));
                } )*
                r
            }
            #[inline(always)]
            #[allow(unused_variables)]
            fn update_history(
                &self,
                h: &mut $crate::contact::ContactHistory,
                g: &mut $crate::contact::ContactGeometry,
                c: &$crate::contact::PairCoeffs,
            ) {
                $( if let Some(t) = &self.$field {
                    $crate::contact::extra::PairTerm::update_history(t, h, g, c);
                } )*
            }
            #[inline(always)]
            #[allow(unused_variables)]
            fn normal_force(
                &self,
                g: &$crate::contact::ContactGeometry,
                c: &$crate::contact::PairCoeffs,
                b: &$crate::contact::extra::PairBodies,
            ) -> f64 {
                #[allow(unused_mut)]
                let mut f = 0.0f64;
                $( if let Some(t) = &self.$field {
                    f += $crate::contact::extra::PairTerm::normal_force(t, g, c, b);
                } )*
                f
            }
            fn validate(&self) -> Result<(), String> {
                $( if let Some(t) = &self.$field {
                    $crate::contact::terms::ContactTerm::validate(t)?;
                } )*
                Ok(())
            }
        }
    };
}

impl ExtraTerms {
    /// True when no extra term is on (the engine then skips the calls entirely).
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        ExtraTable::is_empty(self)
    }
    /// The largest range over the switched-on terms, m.
    pub fn range(&self, c: &PairCoeffs) -> f64 {
        ExtraTable::range(self, c)
    }
    /// Sum of the terms' normal forces, N (positive = repulsive).
    #[inline(always)]
    pub fn normal_force(&self, g: &ContactGeometry, c: &PairCoeffs, b: &PairBodies) -> f64 {
        ExtraTable::normal_force(self, g, c, b)
    }
}

// The registry's extra slot: one row per term, `field: Type` (see docs/dem.md, "Adding a force
// term"). Electrostatic forces between charges act over a cutoff of several diameters and live
// in their own stage (`crate::field`), not here.
pair_terms! {
    /// The pair terms switched on in a run (one optional slot per registered term).
    #[derive(Debug, Clone, Default, Serialize, Deserialize)]
    pub struct ExtraTerms {
        /// van der Waals (Hamaker) attraction, `[contact.vdw]`.
        vdw: super::vdw::Vdw,
        /// Liquid bridges from the relative humidity, `[contact.capillary]`.
        capillary: super::capillary::Capillary,
        /// Contact-potential (capacitor) attraction while in contact, `[contact.contact_potential]`.
        contact_potential: super::contact_potential::ContactPotential,
        /// Simplified JKR cohesion per material pair, `cohesion = "sjkr"`.
        sjkr: super::sjkr::Sjkr,
    }
}

pair_terms! {
    /// The empty table: the extra slot of a loop in which no extra term is on. Its calls are
    /// constants, so a loop instantiated with it carries none of the extra terms' code.
    #[derive(Debug, Clone, Copy, Default)]
    pub struct NoExtraTerms {}
}
