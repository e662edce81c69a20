//! The crate's integration tests, in one binary (one link on a 2-core machine).
//!
//! Each area has a module with one data-driven `check` helper fed a table of published or
//! independently computed cases (each cited where it appears), plus property tests:
//! `mean_sd` (bit-for-bit against the committed files' implementation), `normal` (the normal
//! survival function against 50-digit values), `mann_whitney` (textbook table, scipy's documented
//! example, a hand-worked tie correction, brute-force enumeration, the Gaussian-binomial generating
//! function), `holm` (Wikipedia's and statsmodels' examples, Holm's step-down procedure), `a12`
//! (hand-computed pairs, U/(n1·n2), the labels' thresholds) and `bootstrap` (the documented
//! procedure re-implemented, determinism, the interval's bounds).
//!
//! Reference values marked "scipy 1.17.1" / "mpmath 1.4.1" were produced with those versions
//! (numpy 2.4.6) in a Python virtualenv; the calls are quoted next to each value.

mod a12;
mod bootstrap;
mod holm;
mod mann_whitney;
mod mean_sd;
mod normal;
mod power;

/// Asserts `|got − want| ≤ rel · |want|`; `rel = 0` demands the same number (and NaN matches NaN).
pub fn assert_close(got: f64, want: f64, rel: f64, what: &str) {
    if want.is_nan() {
        assert!(got.is_nan(), "{what}: got {got:e}, want NaN");
        return;
    }
    let err = (got - want).abs();
    assert!(
        got == want || err <= rel * want.abs(),
        "{what}: got {got:e}, want {want:e} (relative error {:e}, allowed {rel:e})",
        err / want.abs()
    );
}
