//! Random streams and how they are derived.
//!
//! Every random decision of a run draws from a [`GnpRng`] created by [`rng`] from a seed that
//! [`derive`](fn@derive) computes from the run seed and the decision's coordinates (generation, individual
//! index, purpose). No stream is shared between individuals, so the order in which threads evaluate
//! them cannot change any number.

use rand::SeedableRng;

/// The generator used throughout: PCG 64-bit MCG (small state, a multiply per draw).
pub type GnpRng = rand_pcg::Pcg64Mcg;

/// Purposes of derived streams, so that two uses of the same coordinates never share a stream.
pub mod purpose {
    pub const INIT: u64 = 1;
    pub const EVALUATE: u64 = 2;
    pub const TASK: u64 = 3;
    pub const BREED: u64 = 4;
    /// The re-scoring of a generation's fittest ([`crate::evolution::rescore`]).
    pub const RESCORE: u64 = 5;
    /// Testing a trained program after its training (the test episodes' streams derive from
    /// the run seed and this purpose).
    pub const TEST: u64 = 0x7e57;
}

/// SplitMix64's finaliser: a bijective mix of 64 bits with full avalanche.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seed derived from a base seed and a list of coordinates (order matters).
pub fn derive(base: u64, coordinates: &[u64]) -> u64 {
    coordinates
        .iter()
        .fold(mix64(base), |acc, &c| mix64(acc ^ mix64(c)))
}

/// A generator seeded from a 64-bit seed (expanded by SplitMix64 inside `seed_from_u64`).
pub fn rng(seed: u64) -> GnpRng {
    GnpRng::seed_from_u64(seed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_seeds_differ_by_every_coordinate() {
        let a = derive(7, &[1, 2, 3]);
        assert_ne!(a, derive(8, &[1, 2, 3]));
        assert_ne!(a, derive(7, &[1, 2, 4]));
        assert_ne!(a, derive(7, &[2, 1, 3]));
        assert_eq!(a, derive(7, &[1, 2, 3]));
    }
}
