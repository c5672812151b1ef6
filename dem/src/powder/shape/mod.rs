//! Particle shape: projected-silhouette sphericity and roundness of multi-sphere bodies, a
//! generator of 2–5-sphere clumps for a target shape, and shape distributions.
//!
//! ## Definitions (the paper's eqs 1–2, image analysis of > 1000 particles)
//! For the 2-D silhouette of a particle with area A, perimeter P and major axis 2·r_m:
//!
//! - area radius `r_a = √(A/π)`, perimeter radius `r_p = P/(2π)`;
//! - sphericity `ψ_S = (r_a/r_m)²` (eq 1), roundness `φ_R = (r_a/r_p)² = 4πA/P²` (eq 2).
//!
//! The major axis follows the image-analysis convention the paper's metrics come from (ImageJ's
//! "Major", whose `4A/(π·Major²)` is its "Round" and `4πA/P²` its "Circ."): the major axis of
//! the ellipse with the silhouette's area and second moments of area. With central second
//! moments λ1 ≥ λ2 (eigenvalues of `∫ r rᵀ dA / A`) that ellipse has axis ratio √(λ1/λ2), so
//! `ψ_S = √(λ2/λ1)` — for an ellipse, b/a. [`MajorAxis::Feret`] (maximum caliper) is offered too.
//! Elongated particles are those with ψ_S < 0.9 (the paper's §2.1).
//!
//! ## Projection direction
//! A particle photographed on a substrate lies in a stable position, showing its largest
//! silhouette. [`ClumpTemplate::shape`](super::clump::ClumpTemplate::shape) therefore projects
//! along the principal axis of the **largest** moment of inertia (the body's shortest
//! direction: the view perpendicular to a rod, onto the face of a plate). [`orientation_averaged`]
//! averages over many directions instead (a random-orientation view), for comparison.
//!
//! ## Exact silhouette
//! A union of spheres projects to a union of disks of the same radii. Its area, centroid and
//! second moments follow exactly from Green's theorem over the exposed boundary arcs,
//! `A = ½∮(x dy − y dx)`, `∫x dA = ∮ x²/2 dy`, `∫x² dA = ∮ x³/3 dy`, `∫xy dA = ∮ x²y/2 dy`, …,
//! each arc integrated by 10-point Gauss–Legendre on panels of at most π/4 (error below 1e-14
//! for these degree-4 trigonometric integrands); the perimeter is the total exposed arc length.
//! Holes enclosed by a ring of disks count as boundary (they do not occur in the generator's
//! families).
//!
//! | file | concept |
//! |---|---|
//! | `silhouette.rs` | the exact silhouette of a union of disks, its metrics, projections |
//! | `generator.rs` | clump families and the generator of a clump for a target shape |
//! | `distribution.rs` | shape classes and distributions of a powder |

mod distribution;
mod generator;
mod silhouette;
#[cfg(test)]
mod tests;

pub use distribution::*;
pub use generator::*;
pub use silhouette::*;
