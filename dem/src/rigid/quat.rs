//! Unit quaternions for the orientation of rigid bodies.
//!
//! `q = w + x·i + y·j + z·k` with `|q| = 1` represents the rotation by angle θ about the unit
//! axis n: `q = (cos θ/2, n sin θ/2)`. A vector of the body frame maps to the world frame by
//! `v_w = q ⊗ (0, v_b) ⊗ q*`, evaluated as `v_w = v + w·t + q_v × t` with `t = 2 q_v × v`.
//! Composition: first `a`, then `b` (both body → world) is `b ⊗ a`; a rotation `r` about a
//! body-frame axis is applied as `q ⊗ r`.
//! Reference: J. B. Kuipers, *Quaternions and Rotation Sequences* (Princeton, 1999).

use super::{cross, Mat3, Vec3};

/// A quaternion `(w, x, y, z)`; orientations are kept at unit norm.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Quat {
    pub w: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Quat::IDENTITY
    }
}

impl Quat {
    /// No rotation.
    pub const IDENTITY: Quat = Quat {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// Rotation by `angle` (rad) about `axis` (need not be unit; a zero axis gives identity).
    pub fn from_axis_angle(axis: Vec3, angle: f64) -> Quat {
        let n = super::norm(axis);
        if n == 0.0 || angle == 0.0 {
            return Quat::IDENTITY;
        }
        let (s, c) = (0.5 * angle).sin_cos();
        let k = s / n;
        Quat {
            w: c,
            x: axis[0] * k,
            y: axis[1] * k,
            z: axis[2] * k,
        }
    }

    /// Rotation by angle `φ` about the body axis `k` (0, 1, 2) — the elementary step of the
    /// rotation splitting.
    #[inline]
    pub fn about_axis(k: usize, angle: f64) -> Quat {
        let (s, c) = super::rotation::half_angle_sin_cos(angle);
        let mut q = Quat {
            w: c,
            x: 0.0,
            y: 0.0,
            z: 0.0,
        };
        match k {
            0 => q.x = s,
            1 => q.y = s,
            _ => q.z = s,
        }
        q
    }

    /// Hamilton product `self ⊗ r`.
    #[inline]
    pub fn mul(self, r: Quat) -> Quat {
        let a = self;
        Quat {
            w: a.w * r.w - a.x * r.x - a.y * r.y - a.z * r.z,
            x: a.w * r.x + a.x * r.w + a.y * r.z - a.z * r.y,
            y: a.w * r.y - a.x * r.z + a.y * r.w + a.z * r.x,
            z: a.w * r.z + a.x * r.y - a.y * r.x + a.z * r.w,
        }
    }

    /// Conjugate (the inverse rotation for a unit quaternion).
    #[inline]
    pub fn conj(self) -> Quat {
        Quat {
            w: self.w,
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }

    /// Norm `|q|`.
    #[inline]
    pub fn norm(self) -> f64 {
        (self.w * self.w + self.x * self.x + self.y * self.y + self.z * self.z).sqrt()
    }

    /// `q/|q|`; the identity for a zero or non-finite quaternion.
    pub fn normalized(self) -> Quat {
        let n = self.norm();
        if !(n.is_finite() && n > 0.0) {
            return Quat::IDENTITY;
        }
        Quat {
            w: self.w / n,
            x: self.x / n,
            y: self.y / n,
            z: self.z / n,
        }
    }

    /// Body → world: `q ⊗ v ⊗ q*` (assumes `|q| = 1`).
    #[inline]
    pub fn rotate(self, v: Vec3) -> Vec3 {
        let u = [self.x, self.y, self.z];
        let t = cross(u, v);
        let t = [2.0 * t[0], 2.0 * t[1], 2.0 * t[2]];
        let c = cross(u, t);
        [
            v[0] + self.w * t[0] + c[0],
            v[1] + self.w * t[1] + c[1],
            v[2] + self.w * t[2] + c[2],
        ]
    }

    /// World → body: `q* ⊗ v ⊗ q`.
    #[inline]
    pub fn rotate_inverse(self, v: Vec3) -> Vec3 {
        self.conj().rotate(v)
    }

    /// The rotation matrix R (body → world, `v_w = R v_b`).
    pub fn to_matrix(self) -> Mat3 {
        let Quat { w, x, y, z } = self;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    /// The unit quaternion of a proper rotation matrix (Shepperd's method, stable for every
    /// angle). The sign is chosen with `w ≥ 0`.
    pub fn from_matrix(m: &Mat3) -> Quat {
        let tr = m[0][0] + m[1][1] + m[2][2];
        let q = if tr > 0.0 {
            let s = 2.0 * (1.0 + tr).sqrt();
            Quat {
                w: 0.25 * s,
                x: (m[2][1] - m[1][2]) / s,
                y: (m[0][2] - m[2][0]) / s,
                z: (m[1][0] - m[0][1]) / s,
            }
        } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
            let s = 2.0 * (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt();
            Quat {
                w: (m[2][1] - m[1][2]) / s,
                x: 0.25 * s,
                y: (m[0][1] + m[1][0]) / s,
                z: (m[0][2] + m[2][0]) / s,
            }
        } else if m[1][1] > m[2][2] {
            let s = 2.0 * (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt();
            Quat {
                w: (m[0][2] - m[2][0]) / s,
                x: (m[0][1] + m[1][0]) / s,
                y: 0.25 * s,
                z: (m[1][2] + m[2][1]) / s,
            }
        } else {
            let s = 2.0 * (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt();
            Quat {
                w: (m[1][0] - m[0][1]) / s,
                x: (m[0][2] + m[2][0]) / s,
                y: (m[1][2] + m[2][1]) / s,
                z: 0.25 * s,
            }
        };
        let q = q.normalized();
        if q.w < 0.0 {
            Quat {
                w: -q.w,
                x: -q.x,
                y: -q.y,
                z: -q.z,
            }
        } else {
            q
        }
    }

    /// A uniformly distributed random orientation from three uniform numbers in [0, 1)
    /// (Shoemake 1992, *Graphics Gems III*, "Uniform random rotations").
    pub fn uniform(u1: f64, u2: f64, u3: f64) -> Quat {
        let a = (1.0 - u1).sqrt();
        let b = u1.sqrt();
        let (s2, c2) = (std::f64::consts::TAU * u2).sin_cos();
        let (s3, c3) = (std::f64::consts::TAU * u3).sin_cos();
        Quat {
            w: b * c3,
            x: a * s2,
            y: a * c2,
            z: b * s3,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn about_axis_small_angle_series_matches_sin_cos() {
        for &a in &[
            1e-9, 1e-6, 1.99e-4, 2.01e-4, 1e-3, 0.01, 0.03, 0.0599, -0.0599, 0.0601, 0.5,
        ] {
            let q = Quat::about_axis(1, a);
            let (s, c) = (0.5f64 * a).sin_cos();
            assert!(
                (q.y - s).abs() <= 2.0 * f64::EPSILON * s.abs(),
                "{a}: {} vs {s}",
                q.y
            );
            assert!((q.w - c).abs() <= 2.0 * f64::EPSILON, "{a}: {} vs {c}", q.w);
        }
    }
    use crate::rigid::{dot, norm, sub};

    fn close(a: Vec3, b: Vec3, tol: f64) -> bool {
        norm(sub(a, b)) <= tol
    }

    #[test]
    fn quarter_turn_about_z_maps_x_to_y() {
        let q = Quat::from_axis_angle([0.0, 0.0, 2.0], std::f64::consts::FRAC_PI_2);
        assert!(close(q.rotate([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], 1e-15));
        assert!(close(
            q.rotate_inverse([0.0, 1.0, 0.0]),
            [1.0, 0.0, 0.0],
            1e-15
        ));
    }

    #[test]
    fn matrix_and_product_agree_with_rotate() {
        let a = Quat::from_axis_angle([1.0, 2.0, -0.5], 0.7);
        let b = Quat::from_axis_angle([-0.3, 0.1, 1.0], 2.9);
        let v = [0.3, -1.2, 2.5];
        // b ⊗ a applies a first.
        let ab = b.mul(a);
        assert!(close(ab.rotate(v), b.rotate(a.rotate(v)), 1e-14));
        let m = ab.to_matrix();
        let mv = [dot(m[0], v), dot(m[1], v), dot(m[2], v)];
        assert!(close(mv, ab.rotate(v), 1e-14));
        let back = Quat::from_matrix(&m);
        assert!(close(back.rotate(v), ab.rotate(v), 1e-13));
        // lengths preserved
        assert!((norm(ab.rotate(v)) - norm(v)).abs() < 1e-14);
    }

    #[test]
    fn from_matrix_handles_half_turns() {
        for axis in [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 0.0],
        ] {
            let q = Quat::from_axis_angle(axis, std::f64::consts::PI);
            let r = Quat::from_matrix(&q.to_matrix());
            let v = [0.2, 0.7, -0.4];
            assert!(close(q.rotate(v), r.rotate(v), 1e-14), "{axis:?}");
        }
    }

    #[test]
    fn uniform_orientations_are_unit_and_isotropic() {
        use rand::RngExt;
        let mut rng = crate::rng::seeded(7);
        let mut mean = [0.0; 3];
        let n = 20_000;
        for _ in 0..n {
            let q = Quat::uniform(rng.random(), rng.random(), rng.random());
            assert!((q.norm() - 1.0).abs() < 1e-14);
            let z = q.rotate([0.0, 0.0, 1.0]);
            for k in 0..3 {
                mean[k] += z[k] * z[k] / n as f64;
            }
        }
        // <z_k²> = 1/3 for an isotropic direction; the standard error is ≈ 0.002.
        for m in mean {
            assert!((m - 1.0 / 3.0).abs() < 0.01, "{mean:?}");
        }
    }
}
