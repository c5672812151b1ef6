//! Simplified JKR (SJKR) cohesion as a registered pair term (scenario `cohesion = "sjkr"`, per
//! material pair or in `[contact]`): the LIGGGHTS `cohesion sjkr` law.
//!
//! While the bodies overlap (δ > 0) an attraction F = k_c · A acts along the normal, with k_c the
//! cohesion energy density of the material pair (J/m³) and A the area of the circle in which the
//! two undeformed sphere surfaces intersect (the lens of the overlap, not the Hertz contact area):
//! - sphere–sphere, radii r_i, r_j, centres d = r_i + r_j − δ apart:
//!   A = π a², a² = δ (2r_i − δ)(2r_j − δ)(2r_i + 2r_j − δ) / (4 d²)
//!   (the intersection circle of two spheres, e.g. Weisstein's "Sphere–Sphere Intersection");
//! - sphere–plane (r_j = ∞): a² = δ (2r_i − δ).
//!
//! For δ ≪ R*, a² ≈ 2R*δ, so the attraction grows linearly, F ≈ 2π k_c R* δ, against the Hertz
//! repulsion 4/3 E* √R* δ^{3/2}. Under a pulling force the contact breaks at the largest
//! tensile force of F_Hertz − F_SJKR, δ_c = (π k_c √R* / E*)², with
//! F_max = (2/3) π³ k_c³ R*² / E*² ([`pull_off`]; tested against the engine in `tests/sjkr.rs`).
//! Nothing acts once the bodies separate. Being an extra-slot term, the attraction enters F_n
//! and, as every attractive term, the Coulomb limit F_n,crit the way the pair's
//! [`super::CohesionLimit`] says.
//!
//! k_c is per material pair (a dense table by material index, filled by name in the scenario;
//! 0 = no SJKR for that pair). DMT γ and SJKR on the same pair describe the same adhesion twice:
//! [`check_double_count`] refuses that.

use super::extra::{PairBodies, PairTerm};
use super::pair_table;
use super::terms::{ContactTerm, Param, Slot};
use super::{ContactGeometry, PairCoeffs};
use serde::{Deserialize, Serialize};

/// The SJKR term: the cohesion energy density per material pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sjkr {
    /// k_c of every pair without an entry in `table`, J/m³ (0 = off).
    pub energy_density_j_per_m3: f64,
    /// Number of materials of the table (0 = no table).
    pub n_materials: usize,
    /// k_c per material pair, J/m³, row-major `n × n` (NaN = `energy_density_j_per_m3`).
    pub table: Vec<f64>,
}

impl Sjkr {
    /// A term with one cohesion energy density `k_c` (J/m³) for every pair.
    pub fn new(k_c: f64) -> Self {
        Sjkr {
            energy_density_j_per_m3: k_c,
            n_materials: 0,
            table: Vec::new(),
        }
    }

    /// Sets k_c (J/m³) of material pair (a, b), symmetric; 0 switches SJKR off for the pair.
    pub fn set_pair(&mut self, n_materials: usize, a: u16, b: u16, k_c: f64) {
        let t = &mut self.table;
        pair_table::set_symmetric(&mut self.n_materials, t, n_materials, f64::NAN, (a, b), k_c);
    }

    /// k_c of the pair of `c`, J/m³.
    #[inline(always)]
    pub fn energy_density(&self, c: &PairCoeffs) -> f64 {
        match pair_table::entry(self.n_materials, &self.table, c) {
            Some(&k) if !k.is_nan() => k,
            _ => self.energy_density_j_per_m3,
        }
    }
}

/// Area of the intersection circle of two sphere surfaces of radii `ri`, `rj` (`rj` = ∞: a
/// plane) overlapping by `delta` > 0, m².
#[inline(always)]
pub fn lens_area(ri: f64, rj: f64, delta: f64) -> f64 {
    let a2 = if rj.is_finite() {
        let d = ri + rj - delta;
        delta * (2.0 * ri - delta) * (2.0 * rj - delta) * (2.0 * (ri + rj) - delta) / (4.0 * d * d)
    } else {
        delta * (2.0 * ri - delta)
    };
    std::f64::consts::PI * a2.max(0.0)
}

/// The largest tensile force a Hertz + SJKR contact holds (small-overlap form a² = 2R*δ), N:
/// (2/3) π³ k_c³ R*² / E*².
pub fn pull_off(k_c: f64, r_eff: f64, e_star: f64) -> f64 {
    let pi3 = std::f64::consts::PI.powi(3);
    2.0 / 3.0 * pi3 * k_c.powi(3) * r_eff * r_eff / (e_star * e_star)
}

impl ContactTerm for Sjkr {
    const NAME: &'static str = "sjkr";
    const SLOT: Slot = Slot::Extra;
    const PARAMS: &'static [Param] = &[Param::new(
        "cohesion_energy_density",
        "J/m3",
        "cohesion energy density k_c of the material pair, >= 0 (F = k_c A, A the overlap's lens area)",
    )];
    const HISTORY_LEN: usize = 0;
    const BEYOND_CONTACT: bool = false;
    fn validate(&self) -> Result<(), String> {
        let bad = |k: f64| !(k.is_finite() && k >= 0.0);
        if bad(self.energy_density_j_per_m3) {
            return Err(format!(
                "contact.sjkr: cohesion_energy_density must be >= 0 J/m3, got {}",
                self.energy_density_j_per_m3
            ));
        }
        match self.table.iter().find(|k| !k.is_nan() && bad(**k)) {
            Some(k) => Err(format!(
                "contact.sjkr: cohesion_energy_density must be >= 0 J/m3, got {k}"
            )),
            None => Ok(()),
        }
    }
}

impl PairTerm for Sjkr {
    fn range(&self, _c: &PairCoeffs) -> f64 {
        0.0
    }
    /// −k_c A while the bodies overlap, 0 apart.
    #[inline(always)]
    fn normal_force(&self, g: &ContactGeometry, c: &PairCoeffs, b: &PairBodies) -> f64 {
        if g.delta <= 0.0 {
            return 0.0;
        }
        let k = self.energy_density(c);
        if k == 0.0 {
            return 0.0;
        }
        -k * lens_area(b.radius[0], b.radius[1], g.delta)
    }
}

/// Refuses a model in which a material pair has both DMT γ > 0 and SJKR k_c > 0 (the same
/// adhesion counted twice). `coeffs` are the mixed pairs, `names` the material names.
pub fn check_double_count(
    model: &super::ContactModel,
    coeffs: &[PairCoeffs],
    names: &[String],
) -> Result<(), String> {
    let Some(t) = &model.extra.sjkr else {
        return Ok(());
    };
    for c in coeffs {
        if c.surface_energy > 0.0 && t.energy_density(c) > 0.0 {
            let name = |k: u16| {
                names
                    .get(k as usize)
                    .cloned()
                    .unwrap_or_else(|| k.to_string())
            };
            return Err(format!(
                "contact: DMT (surface_energy = {} J/m2) and SJKR (cohesion_energy_density = {} J/m3) are both on for the pair {} – {}: choose one cohesion law per pair",
                c.surface_energy,
                t.energy_density(c),
                name(c.mats[0]),
                name(c.mats[1])
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lens_area_of_equal_spheres_is_the_cap_circle() {
        // equal spheres: each cap has height δ/2, a² = R² − (R − δ/2)²
        let (r, d) = (40e-6, 1e-6);
        let want = std::f64::consts::PI * (r * r - (r - 0.5 * d) * (r - 0.5 * d));
        let got = lens_area(r, r, d);
        assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
        // a plane: a² = R² − (R − δ)²
        let want = std::f64::consts::PI * (r * r - (r - d) * (r - d));
        let got = lens_area(r, f64::INFINITY, d);
        assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
        // a very large sphere tends to the plane
        let big = lens_area(r, 1e3, d);
        assert!((big - want).abs() <= 1e-6 * want, "{big} vs {want}");
    }
}
