//! Contact-potential (capacitor) attraction between touching conductors as a registered pair
//! term (scenario `[contact.contact_potential]`): F = π ε0 R* U²/z while the bodies overlap,
//! the Derjaguin limit of ½U² dC/dz for two conductors at potential difference U across an
//! effective gap z (for an oxide film of permittivity εr use z = d_ox/εr). Like DMT's
//! pull-off it is constant over the overlap, so a softened contact scales it by the pair's
//! [`PairCoeffs::cohesion_factor`] (the cohesion scaling) to keep its separation work.
//! See [`crate::laws::electrostatic::contact_potential_attraction`].

use super::extra::{PairBodies, PairTerm};
use super::terms::{ContactTerm, Param, Slot};
use super::{ContactGeometry, PairCoeffs};
use crate::laws::electrostatic::contact_potential_attraction;
use serde::{Deserialize, Serialize};

/// Constant potential difference U across a fixed gap z.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactPotential {
    /// Potential difference U, V.
    pub u_v: f64,
    /// Effective gap z, m.
    pub gap_m: f64,
}

impl ContactTerm for ContactPotential {
    const NAME: &'static str = "contact_potential";
    const SLOT: Slot = Slot::Extra;
    const PARAMS: &'static [Param] = &[
        Param::new("u_v", "V", "potential difference U, finite"),
        Param::new("gap_m", "m", "effective gap z, > 0"),
    ];
    const HISTORY_LEN: usize = 0;
    const BEYOND_CONTACT: bool = false;
    fn validate(&self) -> Result<(), String> {
        if self.gap_m > 0.0 && self.u_v.is_finite() {
            Ok(())
        } else {
            Err("contact.contact_potential: need u_v finite and gap_m > 0".into())
        }
    }
}

impl PairTerm for ContactPotential {
    fn range(&self, _c: &PairCoeffs) -> f64 {
        0.0
    }
    #[inline(always)]
    fn normal_force(&self, g: &ContactGeometry, c: &PairCoeffs, _b: &PairBodies) -> f64 {
        if g.delta > 0.0 {
            -c.cohesion_factor * contact_potential_attraction(g.r_eff, self.u_v, self.gap_m)
        } else {
            0.0
        }
    }
}
