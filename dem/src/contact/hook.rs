//! What a stage adds to the contact loops without the loops knowing its types.
//!
//! The pair loop is generic over a [`PairHook`]: for every listed pair it calls
//! [`PairHook::contact`] when the pair touches (δ > 0, with the geometry the loop built once)
//! and [`PairHook::apart`] otherwise. The hook's mutable state is split into one
//! [`PairHook::Local`] per chunk of the pair list (one for the serial loop), so the parallel
//! loop hands each chunk its own. [`NoHook`] is zero-sized and its calls are empty: a loop
//! instantiated with it compiles to the loop without a hook (no test per pair).
//!
//! The wall loop writes, per (particle, wall) slot, what it saw ([`WallTouch`]: overlap and
//! approach speed) into a slice the caller hands it, for a stage that reads the wall contacts
//! after the loop (the charge stage).

use super::{ContactGeometry, PairCoeffs};

/// Where the pair loop is: pair k = (i, j) of the list, the `kk`-th of its chunk, material
/// pair index `ck` (= material_i × n_materials + material_j).
#[derive(Debug, Clone, Copy)]
pub struct PairAt {
    /// First particle.
    pub i: usize,
    /// Second particle.
    pub j: usize,
    /// Index of the pair in the neighbour list.
    pub k: usize,
    /// Index of the pair in its chunk (`k` for the serial loop).
    pub kk: usize,
    /// Material pair index.
    pub ck: usize,
}

/// A stage's per-pair pass inside the pair loop.
pub trait PairHook: Sync {
    /// The hook's mutable state over one chunk of the pair list.
    type Local: Send;
    /// Pair `at` touches (δ > 0): geometry `g`, coefficients `c`.
    fn contact(&self, local: &mut Self::Local, at: PairAt, c: &PairCoeffs, g: &ContactGeometry);
    /// Pair `kk` of the chunk does not touch (apart, or only within reach of a beyond-contact
    /// term).
    fn apart(&self, local: &mut Self::Local, kk: usize);
}

/// The hook of a step without a per-pair stage.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHook;

impl PairHook for NoHook {
    type Local = ();
    #[inline(always)]
    fn contact(&self, _: &mut (), _: PairAt, _: &PairCoeffs, _: &ContactGeometry) {}
    #[inline(always)]
    fn apart(&self, _: &mut (), _: usize) {}
}

/// What the wall loop saw on one (particle, wall) slot in one force evaluation: the overlap δ
/// (m; ≤ 0: not touching) and the normal approach speed −(v − v_wall)·n (m/s).
#[derive(Debug, Clone, Copy, Default)]
pub struct WallTouch {
    /// Overlap, m.
    pub delta: f64,
    /// Normal approach speed, m/s.
    pub vn: f64,
}
