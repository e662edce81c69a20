//! The few operations whose exact result depends on how numpy and CPython compute them, written
//! once so that every environment computes them alike.
//!
//! - [`pow`], [`powf32`]: numpy's `x ** 2` on a float64 or float32 scalar and CPython's
//!   `math.pow` call the C library's `pow`/`powf`, which is not always `x * x` (on glibc 2.36,
//!   `pow(x, 2.0) != x * x` for about 1 argument in 1,200). Rust's `powf` calls the same
//!   functions, but LLVM rewrites `pow(x, 2.0)` with a constant exponent to `x * x`; the exponent
//!   is passed through [`black_box`] so that the library is called.
//! - `sin`, `cos` of f64 (used directly as `f64::sin`/`f64::cos` in the environments): numpy's
//!   float64 `np.sin`/`np.cos`, scalars and arrays alike, call the C library (numpy reverted its
//!   SIMD float64 versions to libm, `loops_trigonometric.dispatch.cpp`), as do CPython's
//!   `math.sin`/`math.cos` and Rust's `f64::sin`/`f64::cos`: the same function on the same
//!   machine, so the same bits. (Checked with numpy 2.4.6 on glibc 2.36: `np.sin`/`np.cos` of
//!   300,000 float64s in [-10, 10], as one array and as scalars, equal `math.sin`/`math.cos`
//!   everywhere; over every recorded trajectory the largest difference from Gymnasium is 0.)
//! - [`numpy_sin_f32`], [`numpy_cos_f32`]: numpy's float32 `np.sin`/`np.cos`, which on CPUs with
//!   FMA (x86-64 with AVX2 and FMA3, AArch64) are numpy's own: a Cody-Waite range reduction and
//!   two polynomials evaluated with fused multiply-adds, exact to reproduce with `mul_add`; past
//!   the reduction's range they call libm's `sinf`/`cosf`, as here.
//! - [`remainder`]: numpy's float64 `%` (`npy_remainder`): `fmod`, moved to the sign of the
//!   divisor (the sum rounded), a zero given the divisor's sign.
//! - [`clip`], [`clip_f32`]: `np.clip` on a scalar; [`py_max`], [`py_min`]: Python's builtin
//!   `max`/`min` of two numbers, which keep the first argument unless the second is strictly
//!   greater (smaller).
//!
//! Invariant: nothing here is approximated; each function performs exactly the operations, in the
//! order, of the code it mirrors (the module docs of the environments name where each is used).

use std::hint::black_box;

/// numpy's float64 `x ** y` (`npy_pow`) and CPython's `math.pow(x, y)`: the C library's `pow`.
#[inline]
pub(crate) fn pow(x: f64, y: f64) -> f64 {
    x.powf(black_box(y))
}

/// numpy's float32 `x ** y` (`npy_powf`): the C library's `powf`.
#[inline]
pub(crate) fn powf32(x: f32, y: f32) -> f32 {
    x.powf(black_box(y))
}

/// numpy's floor-division remainder of float64 scalars, `a % b` (`npy_remainder` through
/// `npy_divmod`): the result has the divisor's sign.
#[inline]
pub(crate) fn remainder(a: f64, b: f64) -> f64 {
    // `%` on f64 is C's fmod, which is exact.
    let mut modulus = a % b;
    if b == 0.0 {
        return modulus;
    }
    if modulus != 0.0 {
        if (b < 0.0) != (modulus < 0.0) {
            modulus += b;
        }
    } else {
        modulus = 0.0_f64.copysign(b);
    }
    modulus
}

/// `np.clip(x, low, high)` of a float64 scalar: `min(max(x, low), high)` with numpy's NaN-keeping
/// `max`/`min` (`a > b ? a : b`, `a < b ? a : b`).
#[inline]
pub(crate) fn clip(x: f64, low: f64, high: f64) -> f64 {
    let at_least_low = if x.is_nan() || x > low { x } else { low };
    if at_least_low.is_nan() || at_least_low < high {
        at_least_low
    } else {
        high
    }
}

/// `np.clip` of a float32 value with Python-float bounds: NumPy 2 casts the bounds to float32
/// (they are "weak" scalars) and compares in float32.
#[inline]
pub(crate) fn clip_f32(x: f32, low: f64, high: f64) -> f32 {
    let (low, high) = (low as f32, high as f32);
    let at_least_low = if x.is_nan() || x > low { x } else { low };
    if at_least_low.is_nan() || at_least_low < high {
        at_least_low
    } else {
        high
    }
}

/// Python's `max(a, b)` of two numbers: `a` unless `b > a`.
#[inline]
pub(crate) fn py_max(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// Python's `min(a, b)` of two numbers: `a` unless `b < a`.
#[inline]
pub(crate) fn py_min(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

/// numpy's float32 sine (`simd_sincos_f32` in `loops_trigonometric.dispatch.cpp`).
pub(crate) fn numpy_sin_f32(x: f32) -> f32 {
    sincos_f32(x, Trig::Sin)
}

/// numpy's float32 cosine (`simd_sincos_f32` in `loops_trigonometric.dispatch.cpp`).
pub(crate) fn numpy_cos_f32(x: f32) -> f32 {
    sincos_f32(x, Trig::Cos)
}

#[derive(Clone, Copy, PartialEq)]
enum Trig {
    Sin,
    Cos,
}

/// numpy's float32 NaN (`NPY_NANF`), which its SIMD loop writes for a NaN input.
const NUMPY_NAN_F32: u32 = 0x7fc0_0000;

// numpy's constants, as its source spells them in C hex floats (the tests check each spelling).
/// 2/π (`0x1.45f306p-1`).
const TWO_OVER_PI: f32 = f32::from_bits(0x3f22_f983);
/// −π/2 in three parts for Cody-Waite's reduction (`-0x1.921fb0p+00`, `-0x1.5110b4p-22`,
/// `-0x1.846988p-48`).
const MINUS_PI_OVER_2: [f32; 3] = [
    f32::from_bits(0xbfc9_0fd8),
    f32::from_bits(0xb4a8_885a),
    f32::from_bits(0xa7c2_34c4),
];
/// 1.5 · 2^23 (`0x1.800000p+23`): adding and subtracting it rounds a float32 to an integer.
const RINT_MAGIC: f32 = f32::from_bits(0x4b40_0000);
/// The cosine polynomial's coefficients in x², highest first (`0x1.98e616p-16`,
/// `-0x1.6c06dcp-10`, `0x1.55553cp-05`, `-0x1.000000p-01`, `0x1.000000p+00`).
const COS_POLY: [f32; 5] = [
    f32::from_bits(0x37cc_730b),
    f32::from_bits(0xbab6_036e),
    f32::from_bits(0x3d2a_aa9e),
    -0.5,
    1.0,
];
/// The sine polynomial's coefficients in x², highest first (`0x1.7d3bbcp-19`,
/// `-0x1.a06bbap-13`, `0x1.11119ap-07`, `-0x1.555556p-03`).
const SIN_POLY: [f32; 4] = [
    f32::from_bits(0x363e_9dde),
    f32::from_bits(0xb950_35dd),
    f32::from_bits(0x3c08_88cd),
    f32::from_bits(0xbe2a_aaab),
];

/// One lane of numpy's vectorised float32 sine/cosine (the lanes are independent, so a scalar
/// and an array element give the same result).
fn sincos_f32(x: f32, op: Trig) -> f32 {
    if x.is_nan() {
        return f32::from_bits(NUMPY_NAN_F32);
    }
    // Beyond these, Cody-Waite's reduction loses accuracy and numpy calls libm instead.
    let max_cody = match op {
        Trig::Sin => f32::from_bits(0x47e5_5dff), // numpy's 117435.992f
        Trig::Cos => f32::from_bits(0x478b_9a08), // numpy's 71476.0625f
    };
    if x.abs() > max_cody {
        return match op {
            Trig::Sin => x.sin(),
            Trig::Cos => x.cos(),
        };
    }
    // Each step is one numpy vector operation: a rounded product or sum, or a fused
    // multiply-add (`hn::MulAdd(a, b, c)` = `a.mul_add(b, c)`, exact in Rust on every target).
    let quadrant = x * TWO_OVER_PI + RINT_MAGIC - RINT_MAGIC;
    let mut reduced = quadrant.mul_add(MINUS_PI_OVER_2[0], x);
    reduced = quadrant.mul_add(MINUS_PI_OVER_2[1], reduced);
    reduced = quadrant.mul_add(MINUS_PI_OVER_2[2], reduced);
    let reduced2 = reduced * reduced;

    let mut cos = COS_POLY[0].mul_add(reduced2, COS_POLY[1]);
    cos = cos.mul_add(reduced2, COS_POLY[2]);
    cos = cos.mul_add(reduced2, COS_POLY[3]);
    cos = cos.mul_add(reduced2, COS_POLY[4]);

    let mut sin = SIN_POLY[0].mul_add(reduced2, SIN_POLY[1]);
    sin = sin.mul_add(reduced2, SIN_POLY[2]);
    sin = sin.mul_add(reduced2, SIN_POLY[3]);
    sin = sin.mul_add(reduced2, 0.0);
    sin = sin.mul_add(reduced, reduced);

    // `quadrant` is already an integer, so the conversion is exact.
    let mut iquadrant = quadrant as i32;
    if op == Trig::Cos {
        iquadrant = iquadrant.wrapping_add(1);
    }
    let value = if iquadrant & 1 == 0 { sin } else { cos };
    // numpy negates by subtracting from zero (`MaskedSubOr(..., zero, value)`), so a zero
    // result stays +0.
    if iquadrant & 2 == 2 {
        0.0 - value
    } else {
        value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A C hex-float literal of the form `[-]0x1.HHHHHHp[+-]E`, as numpy's source spells them.
    fn hex_float(text: &str) -> f32 {
        let (sign, rest) = match text.strip_prefix('-') {
            Some(rest) => (-1.0, rest),
            None => (1.0, text),
        };
        let rest = rest.strip_prefix("0x1.").unwrap();
        let (digits, exponent) = rest.split_once('p').unwrap();
        let fraction = u64::from_str_radix(digits, 16).unwrap() as f64;
        let exponent: i32 = exponent.parse().unwrap();
        let value = sign * (1.0 + fraction / 16f64.powi(digits.len() as i32)) * 2f64.powi(exponent);
        let single = value as f32;
        assert_eq!(f64::from(single), value, "{text} is a float32");
        single
    }

    #[test]
    fn the_constants_are_numpys_hex_floats() {
        let texts_and_constants = [
            ("0x1.45f306p-1", TWO_OVER_PI),
            ("-0x1.921fb0p+00", MINUS_PI_OVER_2[0]),
            ("-0x1.5110b4p-22", MINUS_PI_OVER_2[1]),
            ("-0x1.846988p-48", MINUS_PI_OVER_2[2]),
            ("0x1.800000p+23", RINT_MAGIC),
            ("0x1.98e616p-16", COS_POLY[0]),
            ("-0x1.6c06dcp-10", COS_POLY[1]),
            ("0x1.55553cp-05", COS_POLY[2]),
            ("-0x1.000000p-01", COS_POLY[3]),
            ("0x1.000000p+00", COS_POLY[4]),
            ("0x1.7d3bbcp-19", SIN_POLY[0]),
            ("-0x1.a06bbap-13", SIN_POLY[1]),
            ("0x1.11119ap-07", SIN_POLY[2]),
            ("-0x1.555556p-03", SIN_POLY[3]),
        ];
        for (text, constant) in texts_and_constants {
            assert_eq!(hex_float(text).to_bits(), constant.to_bits(), "{text}");
        }
    }

    /// numpy's own float32 `np.sin`/`np.cos` (recorded by `tools/reference.py` on a CPU with
    /// AVX2 and FMA3) over [-0.1, 0.1] (Acrobot's reset), [-10, 10], past Cody-Waite's range
    /// (libm's `sinf`/`cosf`) and special values: bit for bit. Also counts where libm's float32
    /// functions would differ, to show the polynomial is not libm's.
    #[test]
    fn float32_sin_and_cos_are_numpys() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/reference.json");
        let fixture: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let f32s = |key: &str| -> Vec<f32> {
            let hex = fixture["trig_f32"][key].as_str().unwrap();
            (0..hex.len() / 8)
                .map(|i| f32::from_bits(u32::from_str_radix(&hex[i * 8..i * 8 + 8], 16).unwrap()))
                .collect()
        };
        let (xs, sins, coss) = (f32s("x"), f32s("sin"), f32s("cos"));
        assert!(xs.len() > 2000);
        let mut libm_differs = 0;
        for ((&x, &sin), &cos) in xs.iter().zip(&sins).zip(&coss) {
            assert_eq!(
                numpy_sin_f32(x).to_bits(),
                sin.to_bits(),
                "sin({x:e}): ours {}, numpy's {sin}",
                numpy_sin_f32(x)
            );
            assert_eq!(
                numpy_cos_f32(x).to_bits(),
                cos.to_bits(),
                "cos({x:e}): ours {}, numpy's {cos}",
                numpy_cos_f32(x)
            );
            libm_differs += usize::from(x.sin().to_bits() != sin.to_bits() && !x.is_nan());
            libm_differs += usize::from(x.cos().to_bits() != cos.to_bits() && !x.is_nan());
        }
        assert!(
            libm_differs > 0,
            "numpy's polynomial agreed with libm everywhere"
        );
    }

    #[test]
    fn remainder_takes_the_divisors_sign() {
        let two_pi = 2.0 * std::f64::consts::PI;
        assert_eq!(remainder(-1.0, two_pi), -1.0 + two_pi);
        assert_eq!(remainder(1.0, two_pi), 1.0);
        assert_eq!(remainder(two_pi, two_pi).to_bits(), 0.0_f64.to_bits());
        assert_eq!(remainder(-two_pi, two_pi).to_bits(), 0.0_f64.to_bits());
    }

    /// Arguments where glibc 2.36's `pow(x, 2.0)` and `powf(x, 2.0f)` are not the rounded square
    /// (found with CPython's `math.pow` and numpy's float32 `**`): had LLVM rewritten the call as
    /// `x * x`, these would agree with the product.
    #[test]
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    fn pow_calls_the_library_not_a_multiplication() {
        let x = f64::from_bits(0x401c_e64d_ce37_5c0c);
        assert_eq!(pow(x, 2.0).to_bits(), 0x404a_1981_a812_6a7b);
        assert_eq!((x * x).to_bits(), 0x404a_1981_a812_6a7c);
        let y = f32::from_bits(0x4103_4827);
        assert_eq!(powf32(y, 2.0).to_bits(), 1_116_120_537);
        assert_eq!((y * y).to_bits(), 1_116_120_536);
    }

    #[test]
    fn clip_keeps_values_inside_and_bounds_outside() {
        assert_eq!(clip(0.5, -1.0, 1.0), 0.5);
        assert_eq!(clip(2.0, -1.0, 1.0), 1.0);
        assert_eq!(clip(-2.0, -1.0, 1.0), -1.0);
        assert_eq!(clip_f32(2.5, -2.0, 2.0), 2.0);
        assert!(clip(f64::NAN, -1.0, 1.0).is_nan());
    }
}
