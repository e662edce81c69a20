//! The power of a one-sided Mann-Whitney test, estimated by resampling observed runs, and the
//! number of runs a wanted power needs.
//!
//! The question it answers: "had each configuration had `n` runs like the ones observed, how
//! often would the test reach significance?" — the observed runs stand for their populations
//! (a bootstrap power estimate, as in Efron & Tibshirani 1993, ch. 13, applied to sample-size
//! planning). The procedure, exactly:
//! 1. `rng = Pcg64Mcg::seed_from_u64(seed)`.
//! 2. For each of `simulations` simulations: draw `n` values from each stratum of `x`, stratum
//!    after stratum, then `n` from each stratum of `y`, uniformly with replacement
//!    (`rng.random_range(0..len)`), and run [`crate::mann_whitney`] on the two pooled draws with
//!    the `alternative` (draws repeat values, so the p-value is nearly always the normal
//!    approximation's, tie-corrected).
//! 3. The power is the share of simulations whose p-value is at most `level` (significant as
//!    [`crate::holm_significant`] counts it).
//!
//! [`resampled_power_each`] tests `x` against several groups in each simulation and combines
//! the tests into one decision ([`Combine`]).
//!
//! [`runs_for_power`] runs this for each `n` of a grid in increasing order and returns the first
//! that reaches the wanted power. Every `n` restarts the generator from `seed`, so each estimate
//! is a function of its own `n` alone and stays the same when the grid changes.
//!
//! Invariants: deterministic for the arguments; the power is in [0, 1]; a stratum's weight in a
//! pooled group is `n` runs whatever its observed size (each configuration gets `n` runs, as a
//! planned experiment would give it).

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use crate::bootstrap::{Strata, check_strata, resample_into};
use crate::error::StatsError;
use crate::mann_whitney::{Alternative, mann_whitney};

/// The test whose power is estimated, and how.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerTest {
    /// The one-sided alternative of the Mann-Whitney test (`x` against `y`).
    pub alternative: Alternative,
    /// Significant means a p-value at most this.
    pub level: f64,
    /// Resampled experiments per estimate.
    pub simulations: usize,
    /// The generator's seed.
    pub seed: u64,
}

/// The estimated power of `test` of `x` against `y` with `n` runs in every stratum of each group
/// (procedure in the module documentation).
///
/// Errors: the strata's ([`crate::bootstrap_a12_ci`]'s), `n = 0` or `simulations = 0`
/// ([`StatsError::NoResamples`]), a `level` outside [0, 1] ([`StatsError::InvalidAlpha`]).
pub fn resampled_power(
    x: Strata,
    y: Strata,
    n: usize,
    test: &PowerTest,
) -> Result<f64, StatsError> {
    resampled_power_each(x, &[y], n, test, Combine::Every)
}

/// How the tests of `x` against several groups make one decision.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Combine {
    /// Significant when every test is (an intersection-union test: "x beats each of them").
    Every,
    /// Significant when any test is at `level / k` for `k` groups (Bonferroni: "one of them
    /// beats x", with `test.alternative` pointing that way).
    AnyBonferroni,
}

/// The estimated power of the decision that `combine` makes from `test` of `x` against each of
/// `ys`, with `n` runs in every stratum: each simulation draws `x`, then each group of `ys` in
/// order, runs one test per group and decides as `combine` says. With one group both ways of
/// combining are [`resampled_power`].
///
/// Errors: those of [`resampled_power`], and no groups in `ys` ([`StatsError::Empty`]).
pub fn resampled_power_each(
    x: Strata,
    ys: &[Strata],
    n: usize,
    test: &PowerTest,
    combine: Combine,
) -> Result<f64, StatsError> {
    let &PowerTest {
        alternative,
        level,
        simulations,
        seed,
    } = test;
    check_strata(x, "x")?;
    if ys.is_empty() {
        return Err(StatsError::Empty { which: "y" });
    }
    for y in ys {
        check_strata(y, "y")?;
    }
    if n == 0 || simulations == 0 {
        return Err(StatsError::NoResamples);
    }
    if !(0.0..=1.0).contains(&level) {
        return Err(StatsError::InvalidAlpha(level));
    }
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let (mut xs, mut drawn) = (Vec::new(), Vec::new());
    let mut significant = 0usize;
    for _ in 0..simulations {
        resample_into(x, Some(n), &mut rng, &mut xs);
        let mut every = true;
        let mut any = false;
        for y in ys {
            resample_into(y, Some(n), &mut rng, &mut drawn);
            let p = mann_whitney(&xs, &drawn, alternative)?.p;
            every &= p <= level;
            any |= p <= level / ys.len() as f64;
        }
        if match combine {
            Combine::Every => every,
            Combine::AnyBonferroni => any,
        } {
            significant += 1;
        }
    }
    Ok(significant as f64 / simulations as f64)
}

/// The smallest `n` of `grid` (tried in increasing order) at which [`resampled_power_each`] reaches
/// `target`, with that power; `None` if no `n` of the grid does.
pub fn runs_for_power(
    x: Strata,
    ys: &[Strata],
    grid: &[usize],
    target: f64,
    test: &PowerTest,
    combine: Combine,
) -> Result<Option<(usize, f64)>, StatsError> {
    let mut sorted = grid.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    for n in sorted {
        let power = resampled_power_each(x, ys, n, test, combine)?;
        if power >= target {
            return Ok(Some((n, power)));
        }
    }
    Ok(None)
}
