//! The project's one seeded random source.
//!
//! * **Streams**: [`SeededRng`] is rand's Xoshiro256++ (Blackman & Vigna 2021,
//!   doi:10.1145/3460772), one of its *named portable* generators: the same seed gives the same
//!   numbers on every platform and in every rand release. [`seeded`] expands a `u64` seed into
//!   its state ([`rand::SeedableRng::seed_from_u64`]); [`stream`] gives an independent stream
//!   per label (an observable's index, a purpose) of one seed. Draw with rand's methods
//!   (`rng.random::<f64>()` uniform in [0, 1), `rng.random_range(a..b)`) and rand_distr's
//!   distributions (`StandardNormal`).
//! * **Counter-based values**: [`hash`] maps (seed, key) to 64 random bits with the SplitMix64
//!   finaliser (Steele, Lea & Flood 2014, doi:10.1145/2714064.2660195), for per-body draws that
//!   must not depend on the order in which bodies are visited (array order, thread count).

use rand::SeedableRng;

/// The seeded generator of every random draw in the project (Xoshiro256++).
pub type SeededRng = rand::rngs::Xoshiro256PlusPlus;

/// A generator seeded with `seed`.
pub fn seeded(seed: u64) -> SeededRng {
    SeededRng::seed_from_u64(seed)
}

/// An independent stream of `seed` for the purpose `label`: [`seeded`] at [`hash`]`(seed, label)`.
pub fn stream(seed: u64, label: u64) -> SeededRng {
    seeded(hash(seed, label))
}

/// 64 random bits for the key `key` of the seed `seed` (SplitMix64 finaliser of
/// seed·φ ⊕ (key + φ), φ = 2⁶⁴/golden ratio): a function of (seed, key) only.
#[inline]
pub fn hash(seed: u64, key: u64) -> u64 {
    const PHI: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut z = seed.wrapping_mul(PHI) ^ key.wrapping_add(PHI);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, RngExt};

    #[test]
    fn streams_repeat_per_seed_and_differ_per_label() {
        let (mut a, mut b) = (seeded(7), seeded(7));
        let (xa, xb): (Vec<u64>, Vec<u64>) = (0..4).map(|_| (a.next_u64(), b.next_u64())).unzip();
        assert_eq!(xa, xb);
        assert_ne!(xa[0], seeded(8).next_u64());
        assert_ne!(stream(3, 1).next_u64(), stream(3, 2).next_u64());
        assert_eq!(stream(3, 1).next_u64(), stream(3, 1).next_u64());
        assert_ne!(hash(1, 2), hash(2, 1));
    }

    /// The generator is rand's portable Xoshiro256++: its first outputs from a fixed state are
    /// the reference implementation's (Blackman & Vigna's `xoshiro256plusplus.c`, state
    /// s = [1, 2, 3, 4]).
    #[test]
    fn generator_is_the_portable_xoshiro256_plus_plus() {
        let mut seed = [0u8; 32];
        for (k, w) in [1u64, 2, 3, 4].iter().enumerate() {
            seed[8 * k..8 * k + 8].copy_from_slice(&w.to_le_bytes());
        }
        let mut r = SeededRng::from_seed(seed);
        assert_eq!(r.next_u64(), 41943041);
        assert_eq!(r.next_u64(), 58720359);
        assert_eq!(r.next_u64(), 3588806011781223);
    }

    #[test]
    fn uniform_draws_fill_the_unit_interval() {
        let mut r = seeded(11);
        let xs: Vec<f64> = (0..20000).map(|_| r.random::<f64>()).collect();
        let m = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((m - 0.5).abs() < 0.01, "{m}");
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        // the counter-based bits are balanced too
        let ones: u32 = (0..2000u64).map(|k| (hash(5, k) & 1) as u32).sum();
        assert!((900..1100).contains(&ones), "{ones}");
    }
}
