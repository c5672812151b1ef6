//! The exact effective mass of a clump member at a contact.
//!
//! A normal impulse J along n at a member's contact point changes the normal velocity of that
//! point by J (1/M + (r × n)ᵀ I⁻¹ (r × n)), r the lever arm from the clump's centre of mass and
//! I⁻¹ the clump's inverse inertia tensor in the world frame: the contact point has the mass
//! 1/(1/M + (r × n)ᵀ I⁻¹ (r × n)) along n, less than the clump's mass M wherever the impulse
//! turns the body. The contact laws' damping (and every law that reads the effective mass m*)
//! sees this mass with `[contact] clump_mass = "exact"` (the default); `"body"` gives members the
//! clump's mass M, as LIGGGHTS `fix multisphere` does. The lever arm r is taken to the member's
//! centre: the contact point lies on the member along n, so its part along n drops out of
//! r × n.

use super::clumps::Clumps;
use super::{cross, Vec3};
use crate::neighbor::Domain;

/// How clump members show their mass to the contact laws (`[contact] clump_mass`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ClumpMass {
    /// The effective mass of the contact point along the normal (default).
    #[default]
    Exact,
    /// The clump's mass M (LIGGGHTS `fix multisphere`).
    Body,
}

/// A member's lever for the exact effective mass: its arm from the clump's centre of mass and
/// the clump's inverse inertia tensor, both in the world frame (the tensor as its upper
/// triangle xx, xy, xz, yy, yz, zz), refreshed before every force evaluation. Zero for a plain
/// sphere.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MemberArm {
    /// Arm from the clump's centre of mass to the member's centre, m.
    pub arm: Vec3,
    /// The clump's I⁻¹ in the world frame, 1/(kg m²).
    pub inv_inertia: [f64; 6],
}

impl MemberArm {
    /// The rotational part (r × n)ᵀ I⁻¹ (r × n) of the inverse effective mass along `n`, 1/kg.
    #[inline(always)]
    pub fn rotational_inverse_mass(&self, n: Vec3) -> f64 {
        let c = cross(self.arm, n);
        let t = &self.inv_inertia;
        c[0] * (t[0] * c[0] + 2.0 * (t[1] * c[1] + t[2] * c[2]))
            + c[1] * (t[3] * c[1] + 2.0 * t[4] * c[2])
            + t[5] * c[2] * c[2]
    }
}

/// The effective mass of a pair whose bodies show the contact laws masses `m_a` and `m_b` (kg)
/// and levers `a` and `b`, along `n`: 1/(1/m_a + 1/m_b + rotational parts), or `m_eff` (the
/// builder's m_a m_b/(m_a + m_b)) when neither lever turns its body.
#[inline(always)]
pub fn pair_effective_mass(
    a: &MemberArm,
    b: &MemberArm,
    m_a: f64,
    m_b: f64,
    n: Vec3,
    m_eff: f64,
) -> f64 {
    let rot = a.rotational_inverse_mass(n) + b.rotational_inverse_mass(n);
    if rot > 0.0 {
        1.0 / (1.0 / m_a + 1.0 / m_b + rot)
    } else {
        m_eff
    }
}

/// The effective mass of a body of contact mass `m` (kg) and lever `a` against a wall, along
/// `n`: 1/(1/m + rotational part), or `m` when the lever does not turn the body.
#[inline(always)]
pub fn wall_effective_mass(a: &MemberArm, m: f64, n: Vec3) -> f64 {
    let rot = a.rotational_inverse_mass(n);
    if rot > 0.0 {
        1.0 / (1.0 / m + rot)
    } else {
        m
    }
}

/// Fills `out` with every sphere's [`MemberArm`] (zero for plain spheres) from the clumps'
/// present positions and orientations; `x` are the spheres' centres. Allocates only when the
/// number of spheres grows.
pub fn fill_member_arms(out: &mut Vec<MemberArm>, clumps: &Clumps, x: &[Vec3], domain: &Domain) {
    out.clear();
    out.resize(x.len(), MemberArm::default());
    const IDX: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
    for (c, b) in clumps.state.iter().enumerate() {
        // I⁻¹_world = R diag(1/I) Rᵀ, R's columns the body axes in the world frame
        let axes = [
            b.orientation.rotate([1.0, 0.0, 0.0]),
            b.orientation.rotate([0.0, 1.0, 0.0]),
            b.orientation.rotate([0.0, 0.0, 1.0]),
        ];
        let mut t = [0.0; 6];
        for (k, &(i, j)) in IDX.iter().enumerate() {
            t[k] = (0..3).map(|m| axes[m][i] * axes[m][j] / b.inertia[m]).sum();
        }
        for &p in &clumps.member[clumps.members(c)] {
            let Some((slot, &xp)) = out.get_mut(p as usize).zip(x.get(p as usize)) else {
                continue;
            };
            let mut arm = [
                xp[0] - b.position[0],
                xp[1] - b.position[1],
                xp[2] - b.position[2],
            ];
            domain.min_image(&mut arm);
            *slot = MemberArm {
                arm,
                inv_inertia: t,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::body::BodyState;
    use crate::rigid::quat::Quat;

    #[test]
    fn the_world_tensor_gives_the_body_frame_inverse_mass() {
        let q = Quat::from_axis_angle([0.3, -0.5, 0.8], 1.1);
        let b = BodyState::at_rest([1e-4, 2e-4, -3e-4], q, 2e-9, [3e-19, 5e-19, 7e-19]);
        let mut clumps = Clumps::default();
        clumps.state.push(b);
        clumps.start = vec![0, 1];
        clumps.member = vec![0];
        let x = [[1.4e-4, 1.7e-4, -2.6e-4]];
        let domain = Domain {
            lo: [-1e-3; 3],
            hi: [1e-3; 3],
            periodic: [false; 3],
        };
        let mut arms = Vec::new();
        fill_member_arms(&mut arms, &clumps, &x, &domain);
        for n in [[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.48, -0.6, 0.64]] {
            let arm = arms[0].arm;
            let want = b.inverse_mass_along(arm, n) - 1.0 / b.mass;
            let got = arms[0].rotational_inverse_mass(n);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "{got:e} vs {want:e}"
            );
        }
    }
}
