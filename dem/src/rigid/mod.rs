//! Rigid bodies: quaternions, inertia tensors and the rotation integrator for non-spherical bodies.
//!
//! Everything here is a pure function on plain `[f64; 3]` vectors and `[[f64; 3]; 3]` matrices
//! (row-major), so the DEM engine can keep its own struct-of-arrays state and call in:
//!
//! - [`quat`]: unit quaternions `q = (w, x, y, z)` for orientation; body → world rotation
//!   `v_world = q ⊗ v_body ⊗ q*`.
//! - [`inertia`]: symmetric 3×3 tensors — parallel-axis shift, rotation between frames,
//!   principal moments and axes (cyclic Jacobi).
//! - [`rotation`]: the free rotation of an asymmetric body under torque, by the symplectic
//!   splitting of Dullweber, Leimkuhler & McLachlan (1997), the scheme NO_SQUISH
//!   (Miller et al. 2002) writes in quaternion–momentum variables.
//! - [`body`]: a rigid body's state, velocity-Verlet kick/drift, its members' positions and
//!   velocities, and the wrench of the members' contact forces on the body.
//! - [`clumps`]: the world's table of multi-sphere clumps (members are contact spheres).
//! - [`contact_mass`]: the exact effective mass of a member at a contact.
//!
//! Conventions: the body frame of a clump is its principal frame with the origin at the centre
//! of mass, so its inertia tensor is `diag(I1, I2, I3)`; angular momentum is carried in the
//! world frame, where torques are summed.

pub mod body;
pub mod clumps;
pub mod contact_mass;
pub mod inertia;
pub mod quat;
pub mod rotation;

/// A 3-vector.
pub type Vec3 = [f64; 3];
/// A 3×3 matrix, row-major: `m[row][col]`.
pub type Mat3 = [[f64; 3]; 3];

/// Dot product.
#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product `a × b`.
#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm.
#[inline]
pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// `a + s·b`.
#[inline]
pub fn axpy(a: Vec3, s: f64, b: Vec3) -> Vec3 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

/// `s·a`.
#[inline]
pub fn scale(a: Vec3, s: f64) -> Vec3 {
    [s * a[0], s * a[1], s * a[2]]
}

/// `a − b`.
#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
