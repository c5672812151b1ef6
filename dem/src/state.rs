//! The borrowed view of a world's state that the stages read ([`Env`]), so that a stage is
//! handed exactly what it reads and writes — the particles apart, mutably where the stage
//! writes them — instead of the whole [`crate::world::World`]. The charge and field stages
//! ([`crate::charge`], [`crate::field`]) see the world only through it.

use crate::contact::PairCoeffs;
use crate::neighbor::{Domain, NeighborList};
use crate::rigid::clumps::Clumps;
use crate::walls::Wall;

/// The read-only part of the state a stage reads besides the particles.
#[derive(Clone, Copy)]
pub struct Env<'a> {
    /// The box.
    pub domain: &'a Domain,
    /// Neighbour list (pair order, builds counter).
    pub nlist: &'a NeighborList,
    /// Walls, with their motion law and electrical condition.
    pub walls: &'a [Wall],
    /// Rigid clumps.
    pub clumps: &'a Clumps,
    /// Mixed coefficients per material pair, row-major `n_materials × n_materials`.
    pub coeffs: &'a [PairCoeffs],
    /// Number of materials.
    pub n_materials: usize,
    /// Simulated time, s.
    pub time: f64,
    /// Steps done.
    pub step: u64,
}

impl Env<'_> {
    /// The mixed coefficients of material pair (a, b).
    #[inline]
    pub fn coeffs(&self, a: u16, b: u16) -> &PairCoeffs {
        &self.coeffs[a as usize * self.n_materials + b as usize]
    }
}
