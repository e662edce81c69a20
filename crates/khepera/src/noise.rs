//! Counter-based Gaussian noise for the sensors.
//!
//! A noise draw is a pure function of `(seed, step, sensor)`: the three are mixed with splitmix64's
//! finaliser into two 53-bit uniforms, which Box-Muller turns into one standard normal. There is no
//! generator state, so reading sensors in any order, any number of times, or skipping some, never
//! changes another sensor's value (the invariant the tests check), and a run stays a pure function of
//! its seed.

/// splitmix64's output function (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
#[inline]
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// splitmix64's increment (the golden ratio in 64 bits), separating the mixed inputs.
const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// A standard normal draw determined by `(seed, step, sensor)` alone.
#[inline]
pub(crate) fn standard_normal(seed: u64, step: u64, sensor: usize) -> f64 {
    let k = mix64(seed.wrapping_add(GAMMA));
    let k = mix64(k ^ step.wrapping_mul(GAMMA));
    let k1 = mix64(k ^ (sensor as u64 + 1).wrapping_mul(GAMMA));
    let k2 = mix64(k1.wrapping_add(GAMMA));
    // u1 in (0, 1] so that ln(u1) is finite; u2 in [0, 1).
    let u1 = ((k1 >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64);
    let u2 = (k2 >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_are_standard() {
        let n = 200_000u64;
        let (mut s, mut s2) = (0.0, 0.0);
        for step in 0..n {
            let z = standard_normal(7, step, (step % 8) as usize);
            s += z;
            s2 += z * z;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "var {var}");
    }

    #[test]
    fn inputs_are_separated() {
        let z = standard_normal(1, 2, 3);
        assert_eq!(z, standard_normal(1, 2, 3));
        assert_ne!(z, standard_normal(2, 2, 3));
        assert_ne!(z, standard_normal(1, 3, 3));
        assert_ne!(z, standard_normal(1, 2, 4));
    }
}
