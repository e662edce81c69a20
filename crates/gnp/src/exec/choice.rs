//! The choice of a subnode on arrival at a node: ε-greedy ([`Exploration`], [`choose`]), the
//! greedy pick among the largest Q values with ties broken uniformly at random.
//!
//! Invariants: [`choose`] returns the flat index of one of the node's first `m` subnodes. It draws
//! nothing when `m` is 1; otherwise one `u64` for ε unless ε is 0 or 1, then one number for the
//! explored subnode, or for the greedy pick only when the largest Q value is tied. The packed
//! maxima mask of the paper's sizes (m = 2-5) is the scalar mask bit for bit (the tests below);
//! every function on the path is `#[inline(always)]`: it runs on every node transition.

use crate::program::Program;
use crate::seed::GnpRng;
use rand::{Rng, RngExt};
use wide::f64x2;

/// ε as a threshold on a uniform `u64`: `draw < threshold` has probability ε. ε = 0 and ε = 1
/// draw nothing (`fixed` gives the answer); every other ε draws once per choice.
#[derive(Clone, Copy, Debug)]
pub(super) struct Exploration {
    threshold: u64,
    /// `Some(explore)` when ε decides without a draw: one test on the common path.
    fixed: Option<bool>,
}

impl Exploration {
    pub(super) fn new(epsilon: f64) -> Self {
        if epsilon >= 1.0 {
            Exploration {
                threshold: u64::MAX,
                fixed: Some(true),
            }
        } else if epsilon > 0.0 {
            // 2^64 · ε, exact to within one part in 2^53, the resolution of ε itself.
            Exploration {
                threshold: (epsilon * 18_446_744_073_709_551_616.0) as u64,
                fixed: None,
            }
        } else {
            Exploration {
                threshold: 0,
                fixed: Some(false),
            }
        }
    }

    #[inline]
    fn explore(self, rng: &mut GnpRng) -> bool {
        match self.fixed {
            None => rng.next_u64() < self.threshold,
            Some(explore) => explore,
        }
    }
}

/// Chooses one of the first `m` (the selectable) subnodes of `node` ε-greedy and returns its
/// flat index.
#[inline(always)]
pub(super) fn choose(
    program: &Program,
    node: u32,
    m: usize,
    exploration: Exploration,
    rng: &mut GnpRng,
) -> usize {
    let base = program.flat(node, 0);
    if m == 1 {
        return base;
    }
    if exploration.explore(rng) {
        return base + rng.random_range(0..m);
    }
    let qs = &program.q[base..base + m];
    // The paper's sizes get a copy of `greedy` for their `m`, unrolled by the compiler: the
    // choice is made on every node transition, and the loops over a run-time `m` cost about
    // twice the instructions.
    base + match m {
        2 => greedy::<2>(qs, rng),
        3 => greedy::<3>(qs, rng),
        4 => greedy::<4>(qs, rng),
        5 => greedy::<5>(qs, rng),
        _ => greedy_among(qs, rng),
    }
}

/// [`greedy_among`] for `qs.len() == M`, with the mask of the maxima from
/// [`maxima_mask_packed`].
#[inline(always)]
fn greedy<const M: usize>(qs: &[f64], rng: &mut GnpRng) -> usize {
    let qs: &[f64; M] = qs.try_into().expect("M Q values");
    pick_among_maxima(maxima_mask_packed(qs), rng)
}

/// The position of a largest of `qs` (at most 64), ties broken uniformly at random with one
/// draw when there are any.
#[inline(always)]
fn greedy_among(qs: &[f64], rng: &mut GnpRng) -> usize {
    pick_among_maxima(maxima_mask(qs), rng)
}

/// Bit `p` set when `qs[p]` is a largest of `qs` (at most 64 values, none NaN: Q values are
/// finite). Branch-light: the maximum, then one comparison per value. `if q > best` is one
/// `maxsd`.
#[inline(always)]
fn maxima_mask(qs: &[f64]) -> u64 {
    let mut best = f64::NEG_INFINITY;
    for &q in qs {
        if q > best {
            best = q;
        }
    }
    let mut maxima = 0u64;
    for (p, &q) in qs.iter().enumerate() {
        maxima |= u64::from(q == best) << p;
    }
    maxima
}

/// [`maxima_mask`] for the paper's sizes 2-5, two Q values per instruction (SSE2's `maxpd`,
/// `cmpeqpd` and `movmskpd` on x86-64): under half the scalar code's instructions, and the same
/// mask. The maximum is exact in any order (`fast_max` differs from `f64::max` only for NaN),
/// and `==` does not tell -0 from +0, so which zero the maximum is does not matter.
#[inline(always)]
fn maxima_mask_packed<const M: usize>(qs: &[f64; M]) -> u64 {
    let pair = |i: usize| f64x2::from_array([qs[i], qs[i + 1]]);
    // Both lanes the larger of the two.
    let spread = |m: f64x2| {
        let [x, y] = m.to_array();
        m.fast_max(f64x2::from_array([y, x]))
    };
    let mask = |v: f64x2, best: f64x2| v.simd_eq(best).to_bitmask() as u64;
    match M {
        2 => {
            let a = pair(0);
            mask(a, spread(a))
        }
        3 => {
            let (a, c) = (pair(0), f64x2::splat(qs[2]));
            let best = spread(a.fast_max(c));
            mask(a, best) | (mask(c, best) & 1) << 2
        }
        4 => {
            let (a, b) = (pair(0), pair(2));
            let best = spread(a.fast_max(b));
            mask(a, best) | mask(b, best) << 2
        }
        5 => {
            let (a, b, c) = (pair(0), pair(2), f64x2::splat(qs[4]));
            let best = spread(a.fast_max(b).fast_max(c));
            mask(a, best) | mask(b, best) << 2 | (mask(c, best) & 1) << 4
        }
        _ => maxima_mask(qs),
    }
}

/// One position among the set bits of `maxima` (not 0): the only one, or a uniformly random
/// one with one draw.
#[inline(always)]
fn pick_among_maxima(mut maxima: u64, rng: &mut GnpRng) -> usize {
    // There is more than one maximum when clearing the lowest bit leaves a bit set. The ties
    // are counted only then: `count_ones` is a dozen instructions on baseline x86-64, which has
    // no `popcnt`.
    if maxima & maxima.wrapping_sub(1) != 0 {
        let ties = maxima.count_ones();
        // Drop a uniformly random number of the lowest maxima: the next one is the pick.
        for _ in 0..rng.random_range(0..ties) {
            maxima &= maxima - 1;
        }
    }
    maxima.trailing_zeros() as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Q values drawn from a few, so that ties (and -0 against +0) are common, or from any
    /// finite value.
    fn q_value() -> impl Strategy<Value = f64> {
        prop_oneof![
            prop::sample::select(vec![-1.0, -0.0, 0.0, 0.25, 1.0]),
            -1e6..1e6f64,
        ]
    }

    fn packed_matches_scalar<const M: usize>(qs: [f64; M]) -> Result<(), TestCaseError> {
        let packed = maxima_mask_packed(&qs);
        prop_assert_eq!(packed, maxima_mask(&qs), "Q values {:?}", qs);
        // And the scalar mask is what it says: the positions of the largest values.
        let best = qs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for (p, &q) in qs.iter().enumerate() {
            prop_assert_eq!(
                packed >> p & 1 == 1,
                q == best,
                "position {} of {:?}",
                p,
                qs
            );
        }
        Ok(())
    }

    proptest! {
        #[test]
        fn packed_maxima_mask_matches_the_scalar_one(
            two in prop::array::uniform2(q_value()),
            three in prop::array::uniform3(q_value()),
            four in prop::array::uniform4(q_value()),
            five in prop::array::uniform5(q_value()),
        ) {
            packed_matches_scalar(two)?;
            packed_matches_scalar(three)?;
            packed_matches_scalar(four)?;
            packed_matches_scalar(five)?;
        }
    }

    #[test]
    fn packed_maxima_mask_finds_every_tie() {
        assert_eq!(maxima_mask_packed(&[0.0, 0.0]), 0b11);
        assert_eq!(maxima_mask_packed(&[-0.0, 0.0, -1.0]), 0b011);
        assert_eq!(maxima_mask_packed(&[0.5, 1.0, 1.0, 0.5]), 0b0110);
        assert_eq!(maxima_mask_packed(&[2.0, 1.0, 2.0, 1.0, 2.0]), 0b10101);
        assert_eq!(maxima_mask_packed(&[-3.0, -2.0, -5.0, -4.0, -1.0]), 0b10000);
        assert_eq!(
            maxima_mask_packed(&[7.0, 1.0, 2.0, 3.0, 4.0, 5.0]),
            0b000001
        );
    }
}
