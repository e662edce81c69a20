//! The statistics that decide the verdicts of a reproduction report.
//!
//! Samples are small (5–120 values, one per independent run), so every routine here favours
//! exactness and plain, checkable arithmetic over speed.
//!
//! # Where to start
//! - [`MeanSd::of`]: a configuration's mean ± sd over its runs.
//! - [`mann_whitney`] with an [`Alternative`]: whether one configuration's runs tend to beat
//!   another's ([`MannWhitney::p`]).
//! - [`holm_significant`]: the verdicts of a family of such tests at a level ([`holm`] for the
//!   adjusted p-values).
//! - [`a12`] and [`Magnitude::of`]: how large the difference is.
//! - [`bootstrap_mean_ci`]: a confidence interval of a mean; [`bootstrap_a12_ci`] one of A12.
//! - [`resampled_power`] and [`runs_for_power`]: how often a test would decide with `n` runs, and
//!   how many runs it needs.
//!
//! # Brief overview
//! - [`MeanSd`]: mean and sample standard deviation, bit-for-bit the arithmetic that the committed
//!   result files were written with.
//! - [`mann_whitney`]: the one-sided Mann-Whitney U (Wilcoxon rank-sum) test, exact when there are
//!   no ties and `n1 + n2 ≤` [`EXACT_MAX_TOTAL`], otherwise the normal approximation with the tie
//!   correction and a continuity correction (as scipy's
//!   `mannwhitneyu(method="asymptotic", use_continuity=True)`).
//! - [`holm`], [`holm_significant`]: Holm-Bonferroni adjusted p-values and the rejections at a
//!   level.
//! - [`a12`], [`Magnitude`]: the Vargha-Delaney effect size and its conventional labels.
//! - [`bootstrap_mean_ci`]: a seeded percentile-bootstrap interval of the mean;
//!   [`bootstrap_a12_ci`] of A12 between two groups, each made of [`Strata`] resampled on their
//!   own (a pooled group keeps its make-up).
//! - [`resampled_power`], [`runs_for_power`] with a [`PowerTest`]: the power of a one-sided
//!   Mann-Whitney test at `n` runs per stratum, estimated by resampling the observed runs;
//!   [`resampled_power_each`] of a decision over several tests ([`Combine`]: every one
//!   significant, or any one after Bonferroni).
//! - [`normal_sf`]: the standard normal survival function; [`normal_upper_quantile`] its inverse.
//!
//! # Invariants that hold throughout
//! - No routine panics on any input: empty samples, NaN values and out-of-range arguments are a
//!   [`StatsError`], except in the routines without a `Result`: [`MeanSd::of`], whose behaviour
//!   on an empty input is fixed by the committed result files (it gives `0 ± 0`; NaN propagates),
//!   [`normal_sf`] (NaN for NaN) and [`Magnitude::of`] (`None` for NaN or outside [0, 1]).
//! - Every result is a deterministic function of the arguments (the bootstrap's randomness is a
//!   function of its seed): no threads, no global state. Only IEEE-exact operations (+, −, ×, ÷,
//!   √) are used, so results are the same on every platform, except that the normal
//!   approximation's tail probability calls `f64::exp`, the platform's libm, whose last bit may
//!   differ between platforms (far below any verdict's resolution).
//!
//! # Module map
//! - `summary`: [`MeanSd`].
//! - `mann_whitney`: ranks, U, the exact null distribution of U and the normal approximation.
//! - `normal`: the standard normal survival function that the approximation needs (std has no
//!   stable `erfc`).
//! - `holm`: the step-down adjustment.
//! - `effect`: A12 and its magnitude labels.
//! - `bootstrap`: the resampling and the percentile rule, for a mean and for A12.
//! - `power`: power by resampling, and the runs a wanted power needs.
//! - `error`: [`StatsError`].

mod bootstrap;
mod effect;
mod error;
mod holm;
mod mann_whitney;
mod normal;
mod power;
mod summary;

pub use bootstrap::{Strata, bootstrap_a12_ci, bootstrap_mean_ci};
pub use effect::{Magnitude, a12};
pub use error::StatsError;
pub use holm::{holm, holm_significant};
pub use mann_whitney::{
    Alternative, EXACT_MAX_TOTAL, MannWhitney, Method, MethodChoice, mann_whitney,
    mann_whitney_with,
};
pub use normal::{normal_sf, normal_upper_quantile};
pub use power::{Combine, PowerTest, resampled_power, resampled_power_each, runs_for_power};
pub use summary::MeanSd;
