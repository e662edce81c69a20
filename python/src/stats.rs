//! `gnprl-stats` for Python: the one-sided Mann-Whitney test, Holm's adjustment and Vargha and
//! Delaney's A12 with its bootstrap interval, so that a study written in Python
//! (`gnprl.study`) decides its claims with the same statistics as the paper's study in Rust.
//!
//! Bad samples (empty, NaN, infinite) are a `ValueError` naming the argument.

use crate::errors::bad;
use gnprl_stats::{Alternative, a12 as a12_of, bootstrap_a12_ci, holm as holm_of, mann_whitney};
use pyo3::prelude::*;

/// The p value of the one-sided Mann-Whitney U test that `x` tends to be greater than `y`
/// (exact for small samples without ties, the normal approximation with a tie correction
/// otherwise: `gnprl_stats::mann_whitney`'s rule).
#[pyfunction]
pub fn mann_whitney_greater(x: Vec<f64>, y: Vec<f64>) -> PyResult<f64> {
    mann_whitney(&x, &y, Alternative::Greater)
        .map(|test| test.p)
        .map_err(|e| bad("x, y", e))
}

/// Holm's step-down adjustment of a family of p values, in their order.
#[pyfunction]
pub fn holm(p_values: Vec<f64>) -> PyResult<Vec<f64>> {
    holm_of(&p_values).map_err(|e| bad("p_values", e))
}

/// `A12 = P(X > Y) + ½ P(X = Y)`.
#[pyfunction]
pub fn a12(x: Vec<f64>, y: Vec<f64>) -> PyResult<f64> {
    a12_of(&x, &y).map_err(|e| bad("x, y", e))
}

/// The bootstrap interval of A12 at `confidence` from `resamples` resamples of each group,
/// deterministic for `seed`.
#[pyfunction]
#[pyo3(signature = (x, y, resamples=10_000, confidence=0.95, seed=1))]
pub fn a12_interval(
    x: Vec<f64>,
    y: Vec<f64>,
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> PyResult<(f64, f64)> {
    bootstrap_a12_ci(&[&x], &[&y], resamples, confidence, seed).map_err(|e| bad("x, y", e))
}
