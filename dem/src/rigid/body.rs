//! The state of one rigid body and the glue between it and its member contact spheres.
//!
//! A clump's members feel contact forces `F_i` (and contact torques `τ_i` about their own
//! centres) at positions `x_i`; the body at `X` receives the wrench
//! `F = Σ F_i`, `T = Σ [(x_i − X) × F_i + τ_i]` ([`wrench`]). The body moves by velocity Verlet
//! for translation and the splitting of [`rotation`](super::rotation) for rotation:
//!
//! ```text
//! kick(F, T, h/2) → drift(h) → place members → contact forces → wrench → kick(F, T, h/2)
//! ```
//!
//! and moves its members rigidly: `x_i = X + q b_i`, `v_i = V + ω × (q b_i)`, ω_i = ω, with
//! `b_i` the member's centre in the body (principal) frame.

use super::quat::Quat;
use super::rotation;
use super::{add, cross, Vec3};

/// Position, velocity, orientation and angular momentum of a rigid body, with its mass
/// properties (principal frame).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BodyState {
    /// Centre of mass (m).
    pub position: Vec3,
    /// Velocity of the centre of mass (m/s).
    pub velocity: Vec3,
    /// Orientation, body → world.
    pub orientation: Quat,
    /// Angular momentum about the centre of mass, world frame (kg·m²/s).
    pub angular_momentum: Vec3,
    /// Mass (kg).
    pub mass: f64,
    /// Principal moments of inertia (kg·m²).
    pub inertia: [f64; 3],
}

impl BodyState {
    /// A body at rest.
    pub fn at_rest(position: Vec3, orientation: Quat, mass: f64, inertia: [f64; 3]) -> BodyState {
        BodyState {
            position,
            velocity: [0.0; 3],
            orientation,
            angular_momentum: [0.0; 3],
            mass,
            inertia,
        }
    }

    /// World angular velocity ω (rad/s).
    pub fn angular_velocity(&self) -> Vec3 {
        rotation::angular_velocity(self.orientation, self.angular_momentum, self.inertia)
    }

    /// Sets the angular momentum from a world angular velocity.
    pub fn set_angular_velocity(&mut self, omega: Vec3) {
        self.angular_momentum = rotation::angular_momentum(self.orientation, omega, self.inertia);
    }

    /// World position of a member whose centre is `offset` in the body frame.
    pub fn member_position(&self, offset: Vec3) -> Vec3 {
        add(self.position, self.orientation.rotate(offset))
    }

    /// World velocity of that member's centre, `V + ω × (q b)`.
    pub fn member_velocity(&self, offset: Vec3) -> Vec3 {
        add(
            self.velocity,
            cross(self.angular_velocity(), self.orientation.rotate(offset)),
        )
    }

    /// Inverse effective mass of the body for a normal impulse along the unit vector `n`
    /// through a point at world lever arm `arm` from the centre of mass, 1/kg:
    /// 1/m_eff = 1/M + (r × n)ᵀ I_w⁻¹ (r × n), with I_w⁻¹ = R diag(1/I) Rᵀ. A member sphere's
    /// contact point lies on the line through its centre along n, so `arm` may be the member
    /// centre's lever arm (the part along n drops out of r × n).
    pub fn inverse_mass_along(&self, arm: Vec3, n: Vec3) -> f64 {
        let c = self.orientation.rotate_inverse(cross(arm, n));
        let i = self.inertia;
        1.0 / self.mass + c[0] * c[0] / i[0] + c[1] * c[1] / i[1] + c[2] * c[2] / i[2]
    }

    /// Kinetic energy, translational plus rotational (J).
    pub fn kinetic_energy(&self) -> f64 {
        let v = self.velocity;
        0.5 * self.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            + rotation::kinetic_energy(self.orientation, self.angular_momentum, self.inertia)
    }

    /// Velocity and angular-momentum update under a force and torque (about the centre of mass)
    /// held over `dt` — half a step of velocity Verlet when dt = h/2.
    pub fn kick(&mut self, force: Vec3, torque: Vec3, dt: f64) {
        let k = dt / self.mass;
        for a in 0..3 {
            self.velocity[a] += force[a] * k;
        }
        self.angular_momentum = rotation::kick(self.angular_momentum, torque, dt);
    }

    /// [`Body::kick`] with local (Cundall) damping `d`: each component of the velocity change is
    /// scaled by 1 − d·sgn(Δv·(v + Δv)), each component of the angular-momentum change τ·dt by
    /// 1 − d·sgn(τ·ω) (the body's angular velocity before the kick), as the spheres' kick does.
    pub fn kick_damped(&mut self, force: Vec3, torque: Vec3, dt: f64, d: f64) {
        use crate::pipeline::integrate::{damped, sgn};
        let k = dt / self.mass;
        let w = self.angular_velocity();
        let mut t = torque;
        for a in 0..3 {
            self.velocity[a] += damped(force[a] * k, self.velocity[a], d);
            t[a] *= 1.0 - d * sgn(torque[a] * w[a]);
        }
        self.angular_momentum = rotation::kick(self.angular_momentum, t, dt);
    }

    /// Position and orientation update over `dt` at fixed velocity and angular momentum.
    pub fn drift(&mut self, dt: f64) {
        for a in 0..3 {
            self.position[a] += self.velocity[a] * dt;
        }
        self.orientation =
            rotation::drift(self.orientation, self.angular_momentum, self.inertia, dt);
    }
}

/// The wrench on a body at `centre_of_mass` from its members: each item is a member's centre,
/// the force on it and the torque about its own centre. Returns (force, torque about the centre
/// of mass). Summed in the order given (keep it fixed for bit-identical runs).
pub fn wrench<I: IntoIterator<Item = (Vec3, Vec3, Vec3)>>(
    centre_of_mass: Vec3,
    members: I,
) -> (Vec3, Vec3) {
    let mut f = [0.0; 3];
    let mut t = [0.0; 3];
    for (x, fi, ti) in members {
        let r = [
            x[0] - centre_of_mass[0],
            x[1] - centre_of_mass[1],
            x[2] - centre_of_mass[2],
        ];
        let m = cross(r, fi);
        for a in 0..3 {
            f[a] += fi[a];
            t[a] += m[a] + ti[a];
        }
    }
    (f, t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::{norm, sub};

    #[test]
    fn wrench_of_a_couple_is_a_pure_torque() {
        let (f, t) = wrench(
            [1.0, 1.0, 1.0],
            [
                ([2.0, 1.0, 1.0], [0.0, 3.0, 0.0], [0.0; 3]),
                ([0.0, 1.0, 1.0], [0.0, -3.0, 0.0], [0.0, 0.0, 0.5]),
            ],
        );
        assert_eq!(f, [0.0, 0.0, 0.0]);
        assert_eq!(t, [0.0, 0.0, 6.5]);
    }

    #[test]
    fn member_velocity_is_the_rate_of_its_position() {
        let mut b = BodyState::at_rest(
            [0.0; 3],
            Quat::from_axis_angle([1.0, 2.0, 0.5], 0.4),
            2.0,
            [1.0, 2.0, 3.0],
        );
        b.velocity = [0.1, -0.2, 0.3];
        b.set_angular_velocity([0.5, -1.0, 2.0]);
        let off = [0.3, 0.1, -0.2];
        let (x0, v0) = (b.member_position(off), b.member_velocity(off));
        let h = 1e-7;
        let mut c = b;
        c.drift(h);
        let fd = sub(c.member_position(off), x0).map(|d| d / h);
        assert!(norm(sub(fd, v0)) < 1e-6 * norm(v0), "{fd:?} vs {v0:?}");
    }

    #[test]
    fn constant_force_at_the_centre_gives_the_exact_parabola() {
        let mut b = BodyState::at_rest([0.0; 3], Quat::IDENTITY, 3.0, [1.0, 1.5, 2.0]);
        let g = [0.0, 0.0, -9.81 * 3.0];
        let h = 1e-3;
        for _ in 0..1000 {
            b.kick(g, [0.0; 3], 0.5 * h);
            b.drift(h);
            b.kick(g, [0.0; 3], 0.5 * h);
        }
        assert!((b.position[2] + 0.5 * 9.81).abs() < 1e-12);
        assert!((b.velocity[2] + 9.81).abs() < 1e-12);
        assert_eq!(b.orientation, Quat::IDENTITY);
    }

    /// A two-sphere rod dropped tilted onto a flat (linear spring–dashpot normal contact per
    /// member, frictionless): the member-force wrench, kicks and drifts must bring it to rest
    /// lying flat, at the static sag m g/(2k) per member, without drifting sideways.
    #[test]
    fn tilted_rod_settles_flat_on_a_plane_and_stays_at_rest() {
        use crate::powder::clump::{ClumpTemplate, Sphere};
        let r = 50e-6;
        let rod = ClumpTemplate::new(
            &[
                Sphere {
                    centre: [-40e-6, 0.0, 0.0],
                    radius: r,
                },
                Sphere {
                    centre: [40e-6, 0.0, 0.0],
                    radius: r,
                },
            ],
            7970.0,
        )
        .unwrap();
        let (k, g) = (1e3, 9.81);
        let c = 2.0 * 0.5 * (k * rod.mass / 2.0).sqrt();
        // long axis = body axis 1 (smallest moment); tilt it by 10° about y, lowest point 1 µm up
        let q0 = Quat::from_axis_angle([0.0, 1.0, 0.0], 10f64.to_radians());
        let mut b = BodyState::at_rest([0.0, 0.0, 0.0], q0, rod.mass, rod.inertia);
        let lowest = rod
            .spheres
            .iter()
            .map(|s| b.member_position(s.centre)[2] - s.radius)
            .fold(f64::MAX, f64::min);
        b.position[2] = -lowest + 1e-6;
        let forces = |b: &BodyState| {
            wrench(
                b.position,
                rod.spheres.iter().map(|s| {
                    let x = b.member_position(s.centre);
                    let v = b.member_velocity(s.centre);
                    let overlap = s.radius - x[2];
                    let fz = if overlap > 0.0 {
                        (k * overlap - c * v[2]).max(0.0)
                    } else {
                        0.0
                    };
                    (x, [0.0, 0.0, fz - rod.mass / 2.0 * g], [0.0; 3])
                }),
            )
        };
        let h = 2e-7;
        let (mut f, mut t) = forces(&b);
        for _ in 0..200_000 {
            b.kick(f, t, 0.5 * h);
            b.drift(h);
            (f, t) = forces(&b);
            b.kick(f, t, 0.5 * h);
        }
        let z: Vec<f64> = rod
            .spheres
            .iter()
            .map(|s| b.member_position(s.centre)[2])
            .collect();
        let sag = rod.mass * g / (2.0 * k);
        for zi in &z {
            assert!(
                (zi - (r - sag)).abs() < 1e-3 * sag,
                "member at {zi:e}, expected {:e}",
                r - sag
            );
        }
        assert!(
            norm(b.angular_velocity()) < 1e-6,
            "{:?}",
            b.angular_velocity()
        );
        assert!(norm(b.velocity) < 1e-9);
        assert!(
            b.position[0].abs() < 1e-15 && b.position[1].abs() < 1e-15,
            "drifted sideways: {:?}",
            b.position
        );
        // and it stays: another 50 000 steps change nothing measurable
        let before = b.position;
        for _ in 0..50_000 {
            b.kick(f, t, 0.5 * h);
            b.drift(h);
            (f, t) = forces(&b);
            b.kick(f, t, 0.5 * h);
        }
        assert!(norm(sub(b.position, before)) < 1e-12);
    }
}
