//! van der Waals (Hamaker) attraction as a registered pair term (scenario `[contact.vdw]`).
//!
//! F = A R*/(6 s²) with s = max(gap, s0), zero beyond s_max (the paper's eq 8; Hamaker 1937,
//! doi:10.1016/S0031-8914(37)80203-7), optionally reduced by Rabinovich roughness
//! (doi:10.1006/jcis.2000.7167). The formula is [`crate::laws::vdw::VanDerWaals`]; this file
//! only plugs it into the contact loop: the Hamaker constant may differ per material pair
//! (a dense table by material index, filled by name in the scenario), walls use R* = R.
//!
//! **Double counting.** Lumped DMT cohesion (4πγR*, `[contact] cohesion = true` with γ > 0) and
//! explicit van der Waals describe the same attraction. [`check_double_count`] refuses a model
//! that switches both on for a material pair unless `allow_double_count = true` says so.

use super::extra::{PairBodies, PairTerm};
use super::pair_table;
use super::terms::{ContactTerm, Param, Slot};
use super::{ContactGeometry, ContactModel, PairCoeffs};
use crate::laws::vdw::VanDerWaals;
use serde::{Deserialize, Serialize};

/// The van der Waals term: the law (default Hamaker constant, s0, s_max, roughness) and
/// per-material-pair Hamaker constants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vdw {
    /// The law; its `hamaker_j` is used for pairs without an entry in `hamaker_table`.
    pub law: VanDerWaals,
    /// Number of materials of the table (0 = no table).
    pub n_materials: usize,
    /// Hamaker constant per material pair, J, row-major `n × n` (NaN = use `law.hamaker_j`).
    pub hamaker_table: Vec<f64>,
    /// True when the scenario states that DMT γ and vdW are both meant to act.
    pub allow_double_count: bool,
}

impl Vdw {
    /// A term with one Hamaker constant for every pair.
    pub fn new(law: VanDerWaals) -> Self {
        Vdw {
            law,
            n_materials: 0,
            hamaker_table: Vec::new(),
            allow_double_count: false,
        }
    }

    /// Sets the Hamaker constant of material pair (a, b), J (symmetric).
    pub fn set_pair(&mut self, n_materials: usize, a: u16, b: u16, hamaker_j: f64) {
        let t = &mut self.hamaker_table;
        pair_table::set_symmetric(
            &mut self.n_materials,
            t,
            n_materials,
            f64::NAN,
            (a, b),
            hamaker_j,
        );
    }

    /// Hamaker constant for the pair of `c`, J.
    #[inline(always)]
    pub fn hamaker(&self, c: &PairCoeffs) -> f64 {
        match pair_table::entry(self.n_materials, &self.hamaker_table, c) {
            Some(&h) if !h.is_nan() => h,
            _ => self.law.hamaker_j,
        }
    }
}

impl ContactTerm for Vdw {
    const NAME: &'static str = "vdw";
    const SLOT: Slot = Slot::Extra;
    const PARAMS: &'static [Param] = &[
        Param::new(
            "hamaker_j",
            "J",
            "Hamaker constant, > 0 (per material pair in `pairs`)",
        ),
        Param::new("s0_m", "m", "cut-off separation s0, > 0"),
        Param::new("s_max_m", "m", "range s_max beyond which the force is zero"),
    ];
    const HISTORY_LEN: usize = 0;
    const BEYOND_CONTACT: bool = true;
    fn validate(&self) -> Result<(), String> {
        self.law
            .validate()
            .map_err(|e| format!("contact.vdw: {e}"))?;
        match self
            .hamaker_table
            .iter()
            .find(|h| !h.is_nan() && !(**h > 0.0))
        {
            Some(h) => Err(format!("contact.vdw: hamaker_j must be > 0 J, got {h}")),
            None => Ok(()),
        }
    }
}

impl PairTerm for Vdw {
    fn range(&self, _c: &PairCoeffs) -> f64 {
        self.law.range()
    }
    #[inline(always)]
    fn normal_force(&self, g: &ContactGeometry, c: &PairCoeffs, _b: &PairBodies) -> f64 {
        let law = VanDerWaals {
            hamaker_j: self.hamaker(c),
            ..self.law
        };
        -law.pair_attraction(g.r_eff, -g.delta)
    }
}

/// Refuses a model with DMT γ > 0 and van der Waals on for the same material pair, unless the
/// vdW term says `allow_double_count`. `coeffs` are the mixed pairs, `names` the material names.
pub fn check_double_count(
    model: &ContactModel,
    coeffs: &[PairCoeffs],
    names: &[String],
) -> Result<(), String> {
    let Some(v) = &model.extra.vdw else {
        return Ok(());
    };
    if v.allow_double_count || !model.cohesion {
        return Ok(());
    }
    for c in coeffs {
        if c.surface_energy > 0.0 {
            let name = |k: u16| {
                names
                    .get(k as usize)
                    .cloned()
                    .unwrap_or_else(|| k.to_string())
            };
            return Err(format!(
                "contact.vdw: van der Waals and DMT cohesion (surface_energy = {} J/m2) are both on for the pair {} – {}: they describe the same attraction; set [contact] cohesion = false, give the pair surface_energy = 0, or set contact.vdw.allow_double_count = true",
                c.surface_energy,
                name(c.mats[0]),
                name(c.mats[1])
            ));
        }
    }
    Ok(())
}
