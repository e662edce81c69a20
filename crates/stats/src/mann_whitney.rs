//! The one-sided Mann-Whitney U test (Wilcoxon rank-sum test) of two independent samples.
//!
//! # Definitions
//! For samples `x` (size `n1`) and `y` (size `n2`), pooled size `N = n1 + n2`:
//! - `U_x = #{(i, j): xᵢ > yⱼ} + ½ #{(i, j): xᵢ = yⱼ}`, which equals `R_x − n1(n1 + 1)/2` where
//!   `R_x` is the sum of the midranks of `x` in the pooled sample (tied values share the mean of
//!   the ranks they occupy). This is scipy's `statistic` for `x`. `U_y = n1·n2 − U_x`.
//! - H0: `x` and `y` come from the same continuous distribution.
//!   [`Alternative::Greater`]: H1 "x tends to be greater than y" (`P(X > Y) > P(X < Y)`), large
//!   `U_x` is evidence, `p = P(U_x ≥ u_x | H0)`. [`Alternative::Less`]: the mirror,
//!   `p = P(U_y ≥ u_y | H0) = P(U_x ≤ u_x | H0)`.
//!
//! # Which p-value ([`MethodChoice::Auto`])
//! - **Exact** when the pooled sample has no ties and `N ≤` [`EXACT_MAX_TOTAL`] (= 50, which covers
//!   every pair of sizes up to 25 + 25): `p` is a count of arrangements over `C(N, n1)`. All
//!   counts are at most `C(50, 25) ≈ 1.3e14 < 2⁵³`, so both convert to `f64` exactly and `p` is
//!   the correctly rounded quotient.
//! - **Normal** otherwise (any tie, or larger samples), with the tie correction and the continuity
//!   correction, exactly scipy's `mannwhitneyu(method="asymptotic", use_continuity=True)`:
//!   `μ = n1·n2/2`,
//!   `σ² = n1·n2/12 · ((N + 1) − Σₖ(tₖ³ − tₖ)/(N(N − 1)))` over the tie groups of sizes `tₖ`
//!   (the standard tie-corrected variance: Wikipedia's "Mann-Whitney U test", section "Normal
//!   approximation and tie correction", which scipy cites), `z = (u − μ − ½)/σ` with `u` the
//!   statistic of the alternative (`u_x` for `Greater`, `u_y` for `Less`), `p = Q(z)`
//!   ([`crate::normal_sf`]).
//!   The continuity correction is always applied: subtracting ½ counts the probability mass at
//!   `u` itself, as the exact `P(U ≥ u)` does, so p is never smaller than without it (the
//!   conservative choice for a verdict). With it, `z_less = −z_greater − 1/σ`, so
//!   `p(Greater) + p(Less) = 1 + Q(z) − Q(z + 1/σ) ≥ 1`, the analogue of the exact identity below.
//!
//! The exact distribution is only that of distinct values; with ties the normal approximation is
//! used instead of a conditional permutation distribution (as scipy's `"auto"` does; unlike it, the
//! exact p is also used when both samples are larger than 8, up to the limit above).
//!
//! # Degenerate inputs
//! - An empty sample: [`StatsError::Empty`] (no rank is defined). A NaN value:
//!   [`StatsError::NaN`]. Infinite values are ordinary values (the test only uses their order).
//! - All `N` pooled values equal (σ = 0, which happens for no other data): every arrangement gives
//!   `U_x = μ`, there is no evidence either way, and `p = 1` for both alternatives, with
//!   [`Method::Normal`]. (scipy gives the same: the corrected numerator is −½, `z = −∞`.)
//! - `n1 = n2 = 1` without a tie: exact, `p ∈ {½, 1}`.
//!
//! # Invariants
//! - `u_x + u_y = n1·n2` exactly (both are half-integers far below 2⁵³).
//! - Exact: `p(Greater) + p(Less) = 1 + P(U_x = u_x)`, `p ∈ (0, 1]`.
//! - `p ∈ [0, 1]` always.

use serde::{Deserialize, Serialize};

use crate::error::StatsError;
use crate::normal::normal_sf;

/// The largest pooled size `n1 + n2` for which the exact p-value is computed (see the module
/// documentation: every count is then below 2⁵³).
pub const EXACT_MAX_TOTAL: usize = 50;

/// The one-sided alternative hypothesis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Alternative {
    /// H1: `x` tends to be greater than `y`.
    Greater,
    /// H1: `x` tends to be less than `y`.
    Less,
}

/// How a p-value was computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Method {
    /// The exact null distribution of U for distinct values.
    Exact,
    /// The normal approximation with the tie and continuity corrections.
    Normal,
}

/// Which method to use: [`MethodChoice::Auto`] is the rule of the module documentation; the
/// others force one (for cross-checks against references).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MethodChoice {
    /// Exact without ties and with `n1 + n2 ≤ EXACT_MAX_TOTAL`, normal otherwise.
    Auto,
    /// Exact, or an error ([`StatsError::ExactWithTies`], [`StatsError::ExactTooLarge`]).
    Exact,
    /// The normal approximation, whatever the data.
    Normal,
}

/// The result of a one-sided Mann-Whitney U test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MannWhitney {
    /// `U_x`: pairs with `x` greater, ties counting one half.
    pub u_x: f64,
    /// `U_y = n1·n2 − U_x`.
    pub u_y: f64,
    /// The one-sided p-value for the alternative asked for.
    pub p: f64,
    /// How `p` was computed.
    pub method: Method,
}

/// The one-sided Mann-Whitney U test of `x` against `y`, with the method chosen by the rule of the
/// module documentation ([`MethodChoice::Auto`]).
pub fn mann_whitney(
    x: &[f64],
    y: &[f64],
    alternative: Alternative,
) -> Result<MannWhitney, StatsError> {
    mann_whitney_with(x, y, alternative, MethodChoice::Auto)
}

/// The one-sided Mann-Whitney U test with the method chosen by `choice`.
pub fn mann_whitney_with(
    x: &[f64],
    y: &[f64],
    alternative: Alternative,
    choice: MethodChoice,
) -> Result<MannWhitney, StatsError> {
    check_sample(x, "x")?;
    check_sample(y, "y")?;
    let (n1, n2) = (x.len(), y.len());
    let n = n1 + n2;

    let twice_u_x = twice_u_x(x, y);
    let twice_u_y = 2 * n1 * n2 - twice_u_x;
    let u_x = twice_u_x as f64 / 2.0;
    let u_y = twice_u_y as f64 / 2.0;

    let ties = tie_group_sizes(x, y);
    let method = match choice {
        MethodChoice::Auto if ties.is_empty() && n <= EXACT_MAX_TOTAL => Method::Exact,
        MethodChoice::Auto | MethodChoice::Normal => Method::Normal,
        MethodChoice::Exact if !ties.is_empty() => return Err(StatsError::ExactWithTies),
        MethodChoice::Exact if n > EXACT_MAX_TOTAL => {
            return Err(StatsError::ExactTooLarge {
                n1,
                n2,
                max: EXACT_MAX_TOTAL,
            });
        }
        MethodChoice::Exact => Method::Exact,
    };

    let p = match method {
        Method::Exact => {
            // No ties, so U_x is an integer.
            let u = twice_u_x / 2;
            let counts = exact_counts(n1, n2);
            let total: u64 = counts.iter().sum();
            let tail: u64 = match alternative {
                Alternative::Greater => counts[u..].iter().sum(),
                Alternative::Less => counts[..=u].iter().sum(),
            };
            // Both below 2^53 (n ≤ EXACT_MAX_TOTAL), so converted exactly: one rounding.
            tail as f64 / total as f64
        }
        Method::Normal => {
            if ties.len() == 1 && ties[0] == n {
                // σ = 0: all values equal, U_x = μ under every arrangement, no evidence.
                1.0
            } else {
                let u = match alternative {
                    Alternative::Greater => u_x,
                    Alternative::Less => u_y,
                };
                let (n1f, n2f, nf) = (n1 as f64, n2 as f64, n as f64);
                // In f64 as scipy does (exact while t³ < 2⁵³), and no usize overflow for any t.
                let tie_term: f64 = ties
                    .iter()
                    .map(|&t| {
                        let t = t as f64;
                        t * t * t - t
                    })
                    .sum();
                // The same operations, in the same order, as scipy's `_get_mwu_z`.
                let mu = n1f * n2f / 2.0;
                let sigma = (n1f * n2f / 12.0 * ((nf + 1.0) - tie_term / (nf * (nf - 1.0)))).sqrt();
                let z = (u - mu - 0.5) / sigma;
                normal_sf(z)
            }
        }
    };
    Ok(MannWhitney {
        u_x,
        u_y,
        p: p.clamp(0.0, 1.0),
        method,
    })
}

/// `2·U_x = 2·#{xᵢ > yⱼ} + #{xᵢ = yⱼ}` over the pairs: doubled so that it stays an integer (exact
/// whatever the ties).
///
/// Counted per x by two binary searches in a sorted copy of `y` (`#{y < a} + #{y ≤ a}` is each
/// pair's 2, 1 or 0), so O((n1 + n2) log n2) instead of the n1·n2 pairs: the same integer. `y`
/// sorted by `total_cmp` is also sorted for `<` and `≤` on numbers (it only orders −0.0 before
/// +0.0, which both predicates treat alike), so both predicates are monotone along it.
pub(crate) fn twice_u_x(x: &[f64], y: &[f64]) -> usize {
    let mut sorted = y.to_vec();
    sorted.sort_by(f64::total_cmp);
    x.iter()
        .map(|&a| sorted.partition_point(|&b| b < a) + sorted.partition_point(|&b| b <= a))
        .sum()
}

/// An empty sample or a NaN is an error; `which` names the sample.
pub(crate) fn check_sample(values: &[f64], which: &'static str) -> Result<(), StatsError> {
    if values.is_empty() {
        return Err(StatsError::Empty { which });
    }
    match values.iter().position(|v| v.is_nan()) {
        Some(index) => Err(StatsError::NaN { which, index }),
        None => Ok(()),
    }
}

/// The sizes of the groups of equal values (two or more) in the pooled sample, in increasing
/// order of value. Empty when all values are distinct.
fn tie_group_sizes(x: &[f64], y: &[f64]) -> Vec<usize> {
    let mut pooled: Vec<f64> = x.iter().chain(y).copied().collect();
    // No NaN here. `total_cmp` orders −0.0 just before +0.0 with nothing in between, so grouping
    // consecutive `==` values still puts −0.0 and +0.0 (equal as numbers) in one group, as the
    // pair count above does.
    pooled.sort_by(f64::total_cmp);
    let mut sizes = Vec::new();
    let mut start = 0;
    for i in 1..=pooled.len() {
        if i == pooled.len() || pooled[i] != pooled[start] {
            if i - start > 1 {
                sizes.push(i - start);
            }
            start = i;
        }
    }
    sizes
}

/// `counts[u]` = the number of arrangements of `m` x's and `n` y's (distinct values, all
/// `C(m + n, m)` equally likely under H0) in which `U_x = u`, for `u = 0..=m·n`.
///
/// The classic recurrence (Mann & Whitney 1947 tabulate the distribution with it, written for the
/// probabilities): look at the largest pooled value. If it
/// is an x it exceeds all `n` y's, which leaves `m − 1` x's to make up `u − n`; if it is a y it
/// adds nothing, leaving `n − 1` y's to make up `u`:
/// `c(m, n, u) = c(m − 1, n, u − n) + c(m, n − 1, u)`, with `c(0, n, u) = c(m, 0, u) = [u = 0]`.
pub(crate) fn exact_counts(m: usize, n: usize) -> Vec<u64> {
    // table[i][j] = counts for i x's and j y's, built in increasing i then j.
    let mut table: Vec<Vec<Vec<u64>>> = vec![vec![Vec::new(); n + 1]; m + 1];
    for i in 0..=m {
        for j in 0..=n {
            table[i][j] = if i == 0 || j == 0 {
                vec![1]
            } else {
                let mut c = vec![0u64; i * j + 1];
                for (u, slot) in c.iter_mut().enumerate() {
                    let x_largest = if u >= j {
                        table[i - 1][j].get(u - j).copied().unwrap_or(0)
                    } else {
                        0
                    };
                    let y_largest = table[i][j - 1].get(u).copied().unwrap_or(0);
                    *slot = x_largest + y_largest;
                }
                c
            };
        }
    }
    std::mem::take(&mut table[m][n])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_sum_to_the_binomial_coefficient_and_are_symmetric() {
        for m in 1..=8usize {
            for n in 1..=8usize {
                let c = exact_counts(m, n);
                assert_eq!(c.len(), m * n + 1);
                let binom = (1..=m as u64).fold(1u64, |acc, k| acc * (n as u64 + k) / k);
                assert_eq!(c.iter().sum::<u64>(), binom, "m={m} n={n}");
                let mut rev = c.clone();
                rev.reverse();
                assert_eq!(c, rev, "U and m·n − U have the same null distribution");
            }
        }
    }

    #[test]
    fn the_largest_exact_case_stays_below_2_pow_53() {
        let c = exact_counts(25, 25);
        let total: u64 = c.iter().sum();
        assert_eq!(total, 126_410_606_437_752); // C(50, 25)
        assert!(total < 1 << 53);
    }

    #[test]
    fn tie_groups() {
        assert_eq!(tie_group_sizes(&[1.0, 2.0], &[3.0]), Vec::<usize>::new());
        assert_eq!(
            tie_group_sizes(&[3.0, 1.0, 3.0], &[1.0, 3.0, 2.0]),
            vec![2, 3]
        );
        assert_eq!(tie_group_sizes(&[-0.0], &[0.0]), vec![2]);
    }
}
