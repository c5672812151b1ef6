//! DMT cohesion (Derjaguin, Muller & Toporov, J. Colloid Interface Sci. 53 (1975) 314,
//! doi:10.1016/0021-9797(75)90018-1), in the LAMMPS `pair granular dmt` convention:
//! a constant attraction equal to the pull-off force F_po = 4πγR* while the spheres overlap
//! (δ > 0), nothing once they separate. (The paper writes −4π d_p γ; with d_p the diameter of
//! identical spheres that is 8× this value, we keep the R* convention of LAMMPS and say so.)
//! The Coulomb limit of the tangential and rolling springs uses |F_ne + 2F_po| = |F_Hertz + F_po|
//! (Marshall 2009, eq 43; Thornton 1991).

/// DMT pull-off force 4πγR*, N.
#[inline(always)]
pub fn dmt_pull_off(surface_energy: f64, r_eff: f64) -> f64 {
    4.0 * std::f64::consts::PI * surface_energy * r_eff
}

/// How the surface energy follows a softened modulus (the scenario's `[contact]`
/// `cohesion_scaling` key; the spread scenario's `[domain] cohesion_scaling`).
///
/// A softened contact (E*_sim < E*) with the physical γ is far more cohesive than the real one:
/// under this law the zero-load overlap is δ_eq = (F_po / (4/3 E* √R*))^(2/3) ∝ E*^(−2/3), and
/// the work to separate a bond from it, W = ∫₀^δeq (F_po − F_Hertz) dδ = 3/5 F_po δ_eq
/// ∝ γ^(5/3) R*^(4/3) E*^(−2/3), grows ≈ 1000× at 5 MPa against 193 GPa.
///
/// [`CohesionScaling::Washino`] keeps W invariant: γ_sim = γ (E*_sim/E*)^(2/5), the exponent of
/// Washino, Chan & Tanaka (Powder Technol. 325 (2018) 202)
/// for attraction with Hertz contacts, which this law reproduces. It keeps more than W: in units
/// of δ_eq, F_po and t₀ = √(m* δ_eq / F_po) the normal equation of motion of a pair,
/// x'' = 1 − x^(3/2) − ĉ x^(1/4) x' (damping of [`super::damping`]), has no parameter but ĉ,
/// so with u₀ = δ_eq/t₀ = √(F_po δ_eq / m*) invariant every normal two-body outcome in
/// velocity — the capture (sticking) speed, the rebound speed, the speed a bond needs to
/// break — is the physical modulus's, exactly; only lengths (δ_eq) and times (t₀) shrink. What it
/// does not keep is the pull-off force itself, lower by the same factor (0.0147 at 5 MPa against
/// 193 GPa): quasi-static balances of cohesion against weight see a weaker bond.
///
/// [`CohesionScaling::WashinoLimits`] keeps both where each acts: the normal attraction is
/// Washino's (the same separation work and two-body velocities), while the Coulomb limit of the
/// tangential, twisting and rolling springs counts the physical pull-off force,
/// F_n,crit = |F_Hertz + F_po(γ)| instead of |F_Hertz + F_po(γ_sim)|. At a resting contact F_Hertz
/// balances the load whatever the modulus, so the sliding and rolling resistance a heap's
/// stability rests on is the physical one; the bond's normal strength stays Washino's. Only the
/// DMT term is restored in the limits (the other attractions enter them as they act).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CohesionScaling {
    /// γ_sim = γ (E*_sim/E*)^(2/5) (default; 1 when the modulus is not softened).
    #[default]
    Washino,
    /// Washino's γ_sim in the normal force, the physical pull-off in the Coulomb and rolling
    /// limits.
    #[serde(rename = "washino_limits")]
    WashinoLimits,
    /// The physical γ at any modulus.
    Off,
}

impl CohesionScaling {
    /// The factor γ_sim/γ for a pair whose effective modulus is `e_star_sim` in the simulation
    /// and `e_star` physically (Pa); 1 when not softened or when off.
    pub fn factor(self, e_star_sim: f64, e_star: f64) -> f64 {
        match self {
            CohesionScaling::Washino | CohesionScaling::WashinoLimits
                if e_star_sim < e_star && e_star > 0.0 =>
            {
                (e_star_sim / e_star).powf(0.4)
            }
            _ => 1.0,
        }
    }

    /// The factor of the simulated DMT pull-off in the Coulomb and rolling limits: 1 /
    /// [`CohesionScaling::factor`] under [`CohesionScaling::WashinoLimits`] (the physical
    /// pull-off), 1 otherwise.
    pub fn limit_factor(self, e_star_sim: f64, e_star: f64) -> f64 {
        match self {
            CohesionScaling::WashinoLimits => 1.0 / self.factor(e_star_sim, e_star),
            _ => 1.0,
        }
    }

    /// Parses the keyword of scenario files.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "washino" => Ok(CohesionScaling::Washino),
            "washino_limits" => Ok(CohesionScaling::WashinoLimits),
            "off" => Ok(CohesionScaling::Off),
            _ => Err(format!(
                "unknown cohesion scaling '{s}' (use washino, washino_limits or off)"
            )),
        }
    }

    /// The keyword as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            CohesionScaling::Washino => "washino",
            CohesionScaling::WashinoLimits => "washino_limits",
            CohesionScaling::Off => "off",
        }
    }
}

/// Work to separate a DMT bond from its zero-load overlap to δ = 0 (J), under this law:
/// W = 3/5 F_po δ_eq with δ_eq = (3 F_po / (4 E* √R*))^(2/3).
pub fn separation_work(surface_energy: f64, r_eff: f64, e_star: f64) -> f64 {
    let f = dmt_pull_off(surface_energy, r_eff);
    let d_eq = (3.0 * f / (4.0 * e_star * r_eff.sqrt())).powf(2.0 / 3.0);
    0.6 * f * d_eq
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn washino_scaling_keeps_the_separation_work() {
        let (g, r, e) = (0.013, 25e-6, 104e9);
        let w = separation_work(g, r, e);
        for e_sim in [2.7e6, 1e7, 1e8] {
            let s = CohesionScaling::Washino.factor(e_sim, e);
            let ws = separation_work(g * s, r, e_sim);
            assert!((ws / w - 1.0).abs() < 1e-12, "{e_sim}: {ws} vs {w}");
            let off = separation_work(g, r, e_sim);
            assert!(off / w > 10.0, "{e_sim}: unscaled work only {}x", off / w);
        }
        assert_eq!(CohesionScaling::Washino.factor(e, e), 1.0);
        // the limits' variant: the same normal factor, its inverse in the limits
        let s = CohesionScaling::WashinoLimits.factor(5e6, e);
        assert_eq!(s, CohesionScaling::Washino.factor(5e6, e));
        assert!((CohesionScaling::WashinoLimits.limit_factor(5e6, e) * s - 1.0).abs() < 1e-15);
        assert_eq!(CohesionScaling::Washino.limit_factor(5e6, e), 1.0);
        for k in ["washino", "washino_limits", "off"] {
            assert_eq!(CohesionScaling::parse(k).unwrap().name(), k);
        }
        assert!(CohesionScaling::parse("wash").is_err());
        assert_eq!(CohesionScaling::Off.factor(1e6, e), 1.0);
    }
}
