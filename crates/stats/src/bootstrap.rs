//! A percentile-bootstrap confidence interval of the mean, deterministic for a seed.
//!
//! Efron & Tibshirani (1993), *An Introduction to the Bootstrap*, ch. 13 (the percentile
//! interval). The procedure, exactly:
//! 1. `rng = Pcg64Mcg::seed_from_u64(seed)` (rand_pcg; the same generator as the rest of gnprl).
//! 2. For each of `B = resamples` resamples, draw `n` indices one after the other with
//!    `rng.random_range(0..n)` (uniform, with replacement) and take the mean of those values as
//!    [`crate::MeanSd::of`] does: the sum in draw order, divided by `n`.
//! 3. Sort the `B` means; with `α = 1 − confidence`, the interval is
//!    `(q(α/2), q(1 − α/2))`, where `q` is the linear-interpolation quantile (Hyndman & Fan 1996
//!    type 7, numpy's default `percentile` method): `h = (B − 1)·p`,
//!    `q(p) = s[⌊h⌋] + (h − ⌊h⌋)·(s[⌊h⌋ + 1] − s[⌊h⌋])`, clamped to those two order statistics.
//!
//! Invariants: the same arguments give the same interval, bit for bit (the generator and
//! `random_range` are portable: rand samples a `usize` range that fits 32 bits the same way on
//! every platform); `lower ≤ upper`; both lie between the smallest and the largest value; all
//! values equal give `(v, v)` exactly. For a non-degenerate sample the interval contains the
//! sample mean in practice (the mean of a resample is at most the sample mean with probability far
//! above α/2), which the tests check but is not a theorem for every finite `B`.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use crate::error::StatsError;

/// The `confidence` percentile-bootstrap interval `(lower, upper)` of the mean of `values` from
/// `resamples` resamples drawn with `seed` (procedure in the module documentation).
///
/// Errors: no values ([`StatsError::Empty`]), a NaN ([`StatsError::NaN`]) or an infinity
/// ([`StatsError::NonFinite`]) among them, `resamples = 0` ([`StatsError::NoResamples`]), a
/// `confidence` not strictly between 0 and 1 ([`StatsError::InvalidConfidence`]).
pub fn bootstrap_mean_ci(
    values: &[f64],
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Result<(f64, f64), StatsError> {
    let which = "values";
    if values.is_empty() {
        return Err(StatsError::Empty { which });
    }
    for (index, &value) in values.iter().enumerate() {
        if value.is_nan() {
            return Err(StatsError::NaN { which, index });
        }
        if value.is_infinite() {
            return Err(StatsError::NonFinite {
                which,
                index,
                value,
            });
        }
    }
    if resamples == 0 {
        return Err(StatsError::NoResamples);
    }
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(StatsError::InvalidConfidence(confidence));
    }

    let n = values.len();
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..resamples)
        .map(|_| {
            let mut sum = 0.0;
            for _ in 0..n {
                sum += values[rng.random_range(0..n)];
            }
            sum / n as f64
        })
        .collect();
    means.sort_by(f64::total_cmp);
    let alpha = 1.0 - confidence;
    Ok((
        quantile(&means, alpha / 2.0),
        quantile(&means, 1.0 - alpha / 2.0),
    ))
}

/// A group of runs made of strata resampled each on its own: e.g. the runs of GNP-RL pooled over
/// its configurations, whose composition a resample keeps (every configuration's runs are drawn
/// from that configuration's, as many as it has).
pub type Strata<'a> = &'a [&'a [f64]];

/// Checks every stratum of a group: at least one stratum, none empty, no NaN or infinity.
pub(crate) fn check_strata(strata: Strata, which: &'static str) -> Result<(), StatsError> {
    if strata.is_empty() || strata.iter().any(|s| s.is_empty()) {
        return Err(StatsError::Empty { which });
    }
    let mut index = 0;
    for stratum in strata {
        for &value in *stratum {
            if value.is_nan() {
                return Err(StatsError::NaN { which, index });
            }
            if value.is_infinite() {
                return Err(StatsError::NonFinite {
                    which,
                    index,
                    value,
                });
            }
            index += 1;
        }
    }
    Ok(())
}

/// Draws a stratified resample of `strata` into `out`: from each stratum as many values as it
/// has, uniformly with replacement, stratum after stratum.
pub(crate) fn resample_into(
    strata: Strata,
    per_stratum: Option<usize>,
    rng: &mut Pcg64Mcg,
    out: &mut Vec<f64>,
) {
    out.clear();
    for stratum in strata {
        let n = per_stratum.unwrap_or(stratum.len());
        for _ in 0..n {
            out.push(stratum[rng.random_range(0..stratum.len())]);
        }
    }
}

/// The `confidence` percentile-bootstrap interval `(lower, upper)` of the Vargha-Delaney A12 of
/// the group `x` over the group `y` ([`crate::a12`] of the pooled strata), from `resamples`
/// stratified resamples drawn with `seed`.
///
/// Each resample draws every stratum of `x`, then every stratum of `y`, as many values as the
/// stratum has, uniformly with replacement (`rng.random_range(0..len)` in that order, the
/// generator of [`bootstrap_mean_ci`]); its A12 is that of the two pooled resamples; the interval is
/// the type-7 quantiles of the sorted A12s at `(1 − confidence)/2` and `(1 + confidence)/2`.
/// Resampling each stratum on its own keeps a pooled group's make-up: a group of four
/// configurations stays a quarter each.
///
/// Invariants: deterministic for the arguments; `lower ≤ upper`, both in [0, 1]; groups that do
/// not overlap (every x above every y) give `(1, 1)`.
///
/// Errors: a group with no strata or an empty stratum ([`StatsError::Empty`]), a NaN or an
/// infinity ([`StatsError::NaN`], [`StatsError::NonFinite`], the index counted over the group's
/// strata in order), `resamples = 0`, a `confidence` not in (0, 1).
pub fn bootstrap_a12_ci(
    x: Strata,
    y: Strata,
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Result<(f64, f64), StatsError> {
    check_strata(x, "x")?;
    check_strata(y, "y")?;
    if resamples == 0 {
        return Err(StatsError::NoResamples);
    }
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(StatsError::InvalidConfidence(confidence));
    }
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    let mut a12s: Vec<f64> = (0..resamples)
        .map(|_| {
            resample_into(x, None, &mut rng, &mut xs);
            resample_into(y, None, &mut rng, &mut ys);
            crate::mann_whitney::twice_u_x(&xs, &ys) as f64 / (2 * xs.len() * ys.len()) as f64
        })
        .collect();
    a12s.sort_by(f64::total_cmp);
    let alpha = 1.0 - confidence;
    Ok((
        quantile(&a12s, alpha / 2.0),
        quantile(&a12s, 1.0 - alpha / 2.0),
    ))
}

/// The type-7 (linear interpolation) quantile of the sorted, non-empty `sorted` at `p ∈ [0, 1]`.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let i = (h.floor() as usize).min(sorted.len() - 1);
    let (a, b) = (sorted[i], sorted[(i + 1).min(sorted.len() - 1)]);
    // Clamped: `a + t·(b − a)` could round a hair outside [a, b], which would break the
    // monotonicity of q in p (and so lower ≤ upper) that the callers rely on.
    (a + (h - i as f64) * (b - a)).clamp(a, b)
}

#[cfg(test)]
mod tests {
    use super::quantile;

    #[test]
    fn quantile_is_numpys_linear_percentile() {
        // numpy 2.4.6 np.percentile(a, q) with the default method="linear".
        let cases: [(&[f64], f64, f64); 8] = [
            (&[1.0, 2.0, 3.0, 4.0], 0.025, 1.075),
            (&[1.0, 2.0, 3.0, 4.0], 0.975, 3.925),
            (&[10.0, 20.0, 30.0, 40.0, 50.0], 0.025, 11.0),
            (&[10.0, 20.0, 30.0, 40.0, 50.0], 0.975, 49.0),
            (&[10.0, 20.0, 30.0, 40.0, 50.0], 0.5, 30.0),
            (&[3.0], 0.025, 3.0),
            (&[0.25, 0.5], 0.0, 0.25),
            (&[0.25, 0.5], 0.25, 0.3125),
        ];
        for (sorted, p, want) in cases {
            let got = quantile(sorted, p);
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON * want,
                "{sorted:?} at {p}: {got}"
            );
        }
        assert_eq!(quantile(&[0.25, 0.5], 1.0), 0.5);
    }
}
