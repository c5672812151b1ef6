//! Hertz contact of elastic spheres (Hertz 1882; Johnson, *Contact Mechanics*, 1985, §4.2 and
//! §11.4), the one home of its closed forms.
//!
//! * effective modulus 1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2, and the Mindlin shear modulus
//!   1/G* = 2(2 − ν1)(1 + ν1)/E1 + 2(2 − ν2)(1 + ν2)/E2;
//! * at an overlap δ: F_n = 4/3 · E* · √R* · δ^{3/2}, contact radius a = √(R* δ), tangent
//!   stiffness dF/dδ = 2 E* a (the per-step forms the contact loop calls);
//! * under a normal load F: a = (3 F R*/(4 E*))^{1/3}, area π a² ([`contact_radius_under_load`],
//!   [`contact_area_under_load`]);
//! * a head-on elastic impact at normal speed v ([`HertzImpact`]): δ_max =
//!   (15 m* v²/(16 E* √R*))^{2/5}, A_max = π R* δ_max, duration t_c = 2·I·δ_max/v with
//!   I = ∫₀¹ dx/√(1 − x^{5/2}) = √π Γ(7/5)/Γ(9/10) ≈ 1.4716 (t_c ≈ 2.868 (m*²/(R* E*² v))^{1/5}).

use std::f64::consts::PI;

/// ∫₀¹ dx/√(1 − x^(5/2)) = √π Γ(7/5)/Γ(9/10) = 1.4716376…, the Hertz impact-duration
/// integral, as the charge stage uses it (to 5e-6 relative; tested against quadrature).
pub const HERTZ_DURATION_INTEGRAL: f64 = 1.471_630;

/// Effective modulus E* of two elastic bodies, Pa: 1/E* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂
/// (E₂ = ∞ stands for a rigid body: its term is 0).
#[inline]
pub fn effective_modulus(e1: f64, nu1: f64, e2: f64, nu2: f64) -> f64 {
    1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2)
}

/// Effective shear modulus G* of two elastic bodies, Pa (Mindlin):
/// 1/G* = 2(2−ν₁)(1+ν₁)/E₁ + 2(2−ν₂)(1+ν₂)/E₂.
#[inline]
pub fn effective_shear_modulus(e1: f64, nu1: f64, e2: f64, nu2: f64) -> f64 {
    1.0 / (2.0 * (2.0 - nu1) * (1.0 + nu1) / e1 + 2.0 * (2.0 - nu2) * (1.0 + nu2) / e2)
}

/// Hertz normal force at the overlap `overlap` (m), N.
#[inline(always)]
pub fn hertz_normal_force(e_star: f64, r_eff: f64, overlap: f64) -> f64 {
    4.0 / 3.0 * e_star * (r_eff * overlap).sqrt() * overlap
}

/// Hertz contact radius at the overlap `overlap`, a = √(R* δ), m.
#[inline(always)]
pub fn hertz_contact_radius(r_eff: f64, overlap: f64) -> f64 {
    (r_eff * overlap).sqrt()
}

/// A Hertz contact pressed by a normal load; its fields name the arguments so that no two
/// `f64` can be swapped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzLoad {
    /// effective modulus E*, Pa — the *physical* one wherever the real area matters.
    pub e_star: f64,
    /// effective radius R*, m.
    pub r_eff: f64,
    /// normal load F, N (a negative load counts as 0).
    pub force: f64,
}

impl HertzLoad {
    /// Contact radius a = (3 F R*/(4 E*))^{1/3}, m.
    #[inline]
    pub fn contact_radius(&self) -> f64 {
        (3.0 * self.force.max(0.0) * self.r_eff / (4.0 * self.e_star)).cbrt()
    }

    /// Contact area π a², m².
    #[inline]
    pub fn contact_area(&self) -> f64 {
        let a = self.contact_radius();
        PI * a * a
    }
}

/// Contact radius under the normal load `force` (N) with the modulus `e_star` (Pa), m
/// ([`HertzLoad::contact_radius`]).
#[inline]
pub fn contact_radius_under_load(force: f64, r_eff: f64, e_star: f64) -> f64 {
    HertzLoad {
        e_star,
        r_eff,
        force,
    }
    .contact_radius()
}

/// Contact area π a² under the normal load `force` (N) with the modulus `e_star` (Pa), m²
/// ([`HertzLoad::contact_area`]).
#[inline]
pub fn contact_area_under_load(force: f64, r_eff: f64, e_star: f64) -> f64 {
    HertzLoad {
        e_star,
        r_eff,
        force,
    }
    .contact_area()
}

/// An undamped head-on Hertz impact; its fields name the arguments so that no two `f64` can be
/// swapped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzImpact {
    /// effective modulus E*, Pa.
    pub e_star: f64,
    /// effective radius R*, m.
    pub r_eff: f64,
    /// effective mass m*, kg.
    pub m_eff: f64,
    /// normal approach speed at first touch, m/s.
    pub speed: f64,
}

impl HertzImpact {
    /// Largest overlap δ_max = (15 m* v²/(16 E* √R*))^{2/5}, m.
    #[inline]
    pub fn max_overlap(&self) -> f64 {
        let v = self.speed;
        (15.0 * self.m_eff * v * v / (16.0 * self.e_star * self.r_eff.sqrt())).powf(0.4)
    }

    /// Largest contact area π R* δ_max, m².
    #[inline]
    pub fn max_area(&self) -> f64 {
        PI * self.r_eff * self.max_overlap()
    }

    /// Duration 2·I·δ_max/v, s.
    #[inline]
    pub fn duration(&self) -> f64 {
        2.0 * HERTZ_DURATION_INTEGRAL * self.max_overlap() / self.speed
    }
}

/// Integrates a head-on Hertz impact (velocity Verlet, no damping) and returns
/// (first-touch speed, peak force, peak overlap, duration): the numerical reference of the
/// closed forms above, shared by the law tests.
#[cfg(test)]
pub(crate) fn simulate_impact(imp: HertzImpact) -> (f64, f64, f64, f64) {
    let HertzImpact {
        e_star,
        r_eff,
        m_eff,
        speed: v0,
    } = imp;
    let dt = imp.duration() / 20000.0;
    let (mut x, mut v) = (0.0f64, v0); // x = overlap, approaching at v0
    let force = |x: f64| {
        if x > 0.0 {
            hertz_normal_force(e_star, r_eff, x)
        } else {
            0.0
        }
    };
    let mut a = -force(x) / m_eff;
    let (mut t, mut fmax, mut xmax) = (0.0, 0.0f64, 0.0f64);
    loop {
        x += v * dt + 0.5 * a * dt * dt;
        let a_new = -force(x) / m_eff;
        v += 0.5 * (a + a_new) * dt;
        a = a_new;
        t += dt;
        fmax = fmax.max(force(x));
        xmax = xmax.max(x);
        if x <= 0.0 {
            break;
        }
    }
    (v0, fmax, xmax, t)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The laws tests' powder particle: a 50 µm-radius SUS304 sphere (7970 kg/m³, E = 193 GPa,
    /// ν = 0.265).
    pub(crate) const R: f64 = 50e-6;
    pub(crate) const RHO: f64 = 7970.0;
    pub(crate) const E: f64 = 193e9;
    pub(crate) const NU: f64 = 0.265;

    /// Mass of a sphere of radius `r` at [`RHO`], kg.
    pub(crate) fn mass(r: f64) -> f64 {
        4.0 / 3.0 * PI * r * r * r * RHO
    }

    fn impact(v: f64) -> HertzImpact {
        HertzImpact {
            e_star: effective_modulus(E, NU, E, NU),
            r_eff: R / 2.0,
            m_eff: mass(R) / 2.0,
            speed: v,
        }
    }

    #[test]
    fn hertz_impact_formulas_match_integration() {
        let imp = impact(0.05);
        let (_, fmax, xmax, t) = simulate_impact(imp);
        let dmax = imp.max_overlap();
        assert!((xmax / dmax - 1.0).abs() < 1e-3, "{xmax} vs {dmax}");
        let tc = imp.duration();
        assert!((t / tc - 1.0).abs() < 1e-3, "{t} vs {tc}");
        // peak force gives the peak area through the load formula
        let a_load = contact_area_under_load(fmax, imp.r_eff, imp.e_star);
        let a_imp = imp.max_area();
        assert!((a_load / a_imp - 1.0).abs() < 2e-3);
        // and the peak force is the Hertz force at the peak overlap
        let f_hertz = hertz_normal_force(imp.e_star, imp.r_eff, dmax);
        assert!((fmax / f_hertz - 1.0).abs() < 2e-3, "{fmax} vs {f_hertz}");
        // a Hertz contact lasts ~0.4-0.8 µs at spreading speeds
        assert!(tc > 0.2e-6 && tc < 1.5e-6, "tc {tc}");
        // closed-form constant 2.868 (m*^2/(R* E*^2 v))^(1/5)
        let (m, r, e, v) = (imp.m_eff, imp.r_eff, imp.e_star, imp.speed);
        let alt = 2.868 * (m * m / (r * e * e * v)).powf(0.2);
        assert!((alt / tc - 1.0).abs() < 1e-3);
    }

    #[test]
    fn duration_integral_matches_quadrature() {
        // I = ∫₀¹ dx/√(1 − x^{5/2}); substitute x = 1 − u² to remove the end singularity:
        // dx = −2u du, 1 − x^{5/2} ≈ (5/2) u² near u = 0, so the integrand is smooth in u.
        let n = 200_000;
        let h = 1.0 / n as f64;
        let f = |u: f64| {
            if u == 0.0 {
                2.0 / (2.5f64).sqrt()
            } else {
                let x = 1.0 - u * u;
                2.0 * u / (1.0 - x.powf(2.5)).sqrt()
            }
        };
        // Simpson's rule over u in [0, 1]
        let mut s = f(0.0) + f(1.0);
        for k in 1..n {
            let w = if k % 2 == 1 { 4.0 } else { 2.0 };
            s += w * f(k as f64 * h);
        }
        let i = s * h / 3.0;
        // the quadrature gives 1.4716376 (√π Γ(7/5)/Γ(9/10)); the constant is stated to
        // 1.47163, 5e-6 relative below it
        assert!((i - 1.471_637_6).abs() < 1e-7, "quadrature {i}");
        assert!(
            (i - HERTZ_DURATION_INTEGRAL).abs() < 1e-5,
            "{i} vs {HERTZ_DURATION_INTEGRAL}"
        );
    }

    #[test]
    fn load_formulas_and_moduli_match_their_closed_forms() {
        let w = mass(R) * 9.81;
        let e_star = effective_modulus(E, NU, 203e9, 0.275);
        let hand_e = 1.0 / ((1.0 - NU * NU) / E + (1.0 - 0.275 * 0.275) / 203e9);
        assert_eq!(e_star, hand_e);
        // a rigid partner drops its term
        let rigid = effective_modulus(E, NU, f64::INFINITY, 0.3);
        assert!((rigid / (E / (1.0 - NU * NU)) - 1.0).abs() < 1e-15);
        let a = contact_area_under_load(w, R, e_star);
        let hand = PI * (3.0 * w * R / (4.0 * e_star)).powf(2.0 / 3.0);
        assert!((a / hand - 1.0).abs() < 1e-12);
        assert_eq!(contact_radius_under_load(-1.0, R, e_star), 0.0);
        // the load radius at the Hertz force of an overlap is the overlap radius
        let d = 1e-8;
        let f = hertz_normal_force(e_star, R, d);
        let a1 = contact_radius_under_load(f, R, e_star);
        assert!((a1 / hertz_contact_radius(R, d) - 1.0).abs() < 1e-12);
        let g = effective_shear_modulus(E, NU, E, NU);
        assert!((g - E / (4.0 * (2.0 - NU) * (1.0 + NU))).abs() < 1e-6 * g);
    }
}
