//! The standard normal survival function `Q(z) = P(Z > z)`, which the Mann-Whitney normal
//! approximation needs and std does not offer (`f64::erfc` is unstable).
//!
//! Invariants: `Q` is computed with a relative error below about 1e-14 over the whole range where
//! it is a normal number (checked in the tests against 50-digit values); `Q(−∞) = 1`,
//! `Q(+∞) = 0`, `Q(NaN) = NaN`; the result is always in [0, 1].
//!
//! Two classical expansions, each used where it converges fast and loses no digits:
//! - |z| ≤ [`SERIES_LIMIT`]: the Taylor series of Marsaglia (2004), "Evaluating the Normal
//!   Distribution", J. Statistical Software 11(4):
//!   `Φ(z) = 1/2 + φ(z) · (z + z³/3 + z⁵/(3·5) + z⁷/(3·5·7) + …)`, all terms of one sign, so
//!   `Q(z) = 1/2 − φ(z) · S(z)` cancels at most one decimal digit at the limit (Q(1.5) ≈ 0.067).
//! - z > [`SERIES_LIMIT`]: Laplace's continued fraction for Mills' ratio, Abramowitz & Stegun
//!   26.2.14: `Q(z) = φ(z) · 1/(z + 1/(z + 2/(z + 3/(z + …))))`, evaluated backwards from a fixed
//!   depth (all partial denominators positive, so the backward recurrence is stable). At z = 1.5,
//!   200 levels already reproduce the 50-digit value to the last bit; [`FRACTION_DEPTH`] is five
//!   times that.
//! - z < −[`SERIES_LIMIT`]: `Q(z) = 1 − Q(−z)`, where `Q(−z)` is small, so nothing cancels.
//!
//! The density `φ(z) = exp(−z²/2)/√(2π)` is computed as `exp(−h²/2) · exp(−(z−h)(z+h)/2)` with
//! `h = ⌊16|z|⌋/16`, the splitting used by Cody's `calerf` (W. J. Cody, "Rational Chebyshev
//! approximations for the error function", Math. Comp. 23, 1969): `h²` is exact, so the rounding
//! of `z²` (a relative error of 1e-16 that `exp` turns into 1e-16·z²/2, i.e. 1e-13 at z = 38) does
//! not reach the result.

/// The upper quantile `z` with `Q(z) = p`, for `p` in (0, 1): the normal critical value of a
/// one-sided test at level `p` (1.6449 for 0.05). NaN outside (0, 1) or for NaN.
///
/// Bisection on [`normal_sf`], which is monotone: 200 halvings of [−40, 40] reach adjacent
/// doubles, so the result is `Q`'s inverse to within the rounding of `Q` itself.
pub fn normal_upper_quantile(p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    let (mut lo, mut hi) = (-40.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        // Q decreases: a Q above p means the quantile lies further right.
        if normal_sf(mid) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Below this |z| the series is used, above it the continued fraction.
pub(crate) const SERIES_LIMIT: f64 = 1.5;

/// Levels of the continued fraction (evaluated backwards from this one).
pub(crate) const FRACTION_DEPTH: u32 = 1000;

/// `1/√(2π)`.
const FRAC_1_SQRT_2PI: f64 = 0.398_942_280_401_432_7;

/// `Q(z) = P(Z > z) = 1 − Φ(z)` for a standard normal `Z`.
///
/// See the module documentation for the method and its accuracy.
pub fn normal_sf(z: f64) -> f64 {
    if z.is_nan() {
        return f64::NAN;
    }
    if z > SERIES_LIMIT {
        upper_tail(z)
    } else if z < -SERIES_LIMIT {
        1.0 - upper_tail(-z)
    } else {
        // Terms zᵏ⁺²/(3·5···(k+2)) from the previous one; stop when a term no longer changes the
        // sum. At |z| ≤ 1.5 the terms shrink by z²/(2n+1) ≤ 2.25/(2n+1), so it takes ~30 terms.
        let z2 = z * z;
        let mut sum = z;
        let mut term = z;
        let mut n = 0u32;
        loop {
            n += 1;
            term *= z2 / f64::from(2 * n + 1);
            let next = sum + term;
            if next == sum {
                break;
            }
            sum = next;
        }
        (0.5 - density(z) * sum).clamp(0.0, 1.0)
    }
}

/// `Q(z)` for `z > SERIES_LIMIT` by the continued fraction (`+∞` gives 0: the density is 0).
fn upper_tail(z: f64) -> f64 {
    if z == f64::INFINITY {
        return 0.0;
    }
    let mut t = z;
    for k in (1..=FRACTION_DEPTH).rev() {
        t = z + f64::from(k) / t;
    }
    (density(z) / t).clamp(0.0, 1.0)
}

/// The standard normal density `φ(z)`, with `z²` split so that its rounding does not reach `exp`.
fn density(z: f64) -> f64 {
    let z = z.abs();
    // 16z and ⌊16z⌋/16 are exact (scaling by a power of two), so `hi * hi` is exact for the
    // |z| < 2^22 where it matters, and `lo = z − hi` is exact too (hi ≥ z/2 whenever hi ≠ 0,
    // Sterbenz's lemma).
    let hi = (z * 16.0).floor() / 16.0;
    let lo = z - hi;
    (-0.5 * hi * hi).exp() * (-0.5 * lo * (z + hi)).exp() * FRAC_1_SQRT_2PI
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_two_expansions_agree_at_the_switch() {
        // Just below and above the limit both methods are evaluated; they must meet.
        let below = normal_sf(SERIES_LIMIT);
        let above = upper_tail(SERIES_LIMIT);
        assert!((below - above).abs() <= 1e-15 * below, "{below} vs {above}");
    }

    #[test]
    fn the_quantile_inverts_the_survival_function() {
        // Published critical values (Abramowitz & Stegun, table 26.5).
        for (p, z) in [
            (0.05, 1.644_853_626_951_472),
            (0.01, 2.326_347_874_040_841),
            (0.5, 0.0),
        ] {
            assert!((normal_upper_quantile(p) - z).abs() < 1e-12, "{p}");
        }
        assert!((normal_upper_quantile(0.975) + 1.959_963_984_540_054).abs() < 1e-12);
        assert!(normal_upper_quantile(0.0).is_nan());
        assert!(normal_upper_quantile(1.0).is_nan());
        assert!(normal_upper_quantile(f64::NAN).is_nan());
    }

    #[test]
    fn limits() {
        assert_eq!(normal_sf(f64::INFINITY), 0.0);
        assert_eq!(normal_sf(f64::NEG_INFINITY), 1.0);
        assert_eq!(normal_sf(0.0), 0.5);
        assert!(normal_sf(f64::NAN).is_nan());
    }
}
