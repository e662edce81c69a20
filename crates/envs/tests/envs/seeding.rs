//! numpy's seeding against numpy's own outputs (`tools/reference.py`'s "seeding" section): for
//! seeds 0, 1, 2, 42, 12345, 2^32 - 1, 2^32, 2^32 + 5, 2^63 and 2^64 - 1, the entropy words,
//! `SeedSequence`'s pool and `generate_state(8)`, PCG64's state and increment after seeding, its
//! first raw outputs, `default_rng(seed).random(5)`, and the uniform draws the environments
//! make (`uniform(-0.05, 0.05, size=(4,))`, a scalar `uniform(-0.6, -0.4)`, and Pendulum's
//! array bounds); then a seed wider than 64 bits and an entropy list longer than the pool.

use super::common::{f64s, fixture, text};
use gnprl_envs::{NpRandom, Pcg64, SeedSequence, seed_words};
use serde_json::Value;

fn u32s(value: &Value) -> Vec<u32> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|w| u32::try_from(w.as_u64().unwrap()).unwrap())
        .collect()
}

fn hex_u128(value: &Value) -> u128 {
    u128::from_str_radix(value.as_str().unwrap(), 16).unwrap()
}

fn hex_u64s(value: &Value) -> Vec<u64> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|v| u64::from_str_radix(v.as_str().unwrap(), 16).unwrap())
        .collect()
}

fn integer_seeds() -> impl Iterator<Item = (u64, &'static Value)> {
    fixture()["seeding"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|case| case.get("seed").is_some())
        .map(|case| (case["seed"].as_u64().unwrap(), case))
}

#[test]
fn integer_seeds_split_into_numpys_words() {
    let mut seen = 0;
    for (seed, case) in integer_seeds() {
        let (words, len) = seed_words(u128::from(seed));
        assert_eq!(words[..len], u32s(&case["words"])[..], "seed {seed}");
        seen += 1;
    }
    assert_eq!(seen, 10);
}

#[test]
fn seed_sequence_pool_and_state_equal_numpys() {
    for (seed, case) in integer_seeds() {
        let sequence = SeedSequence::from_int(u128::from(seed));
        assert_eq!(
            sequence.pool().to_vec(),
            u32s(&case["pool"]),
            "seed {seed}: pool"
        );
        let mut state = [0u32; 8];
        sequence.generate_state(&mut state);
        assert_eq!(
            state.to_vec(),
            u32s(&case["generate_state_8"]),
            "seed {seed}: generate_state(8)"
        );
    }
}

#[test]
fn pcg64_state_and_raw_outputs_equal_numpys() {
    for (seed, case) in integer_seeds() {
        let mut pcg = Pcg64::new(&SeedSequence::from_int(u128::from(seed)));
        assert_eq!(
            pcg.state(),
            hex_u128(&case["pcg_state"]),
            "seed {seed}: state"
        );
        assert_eq!(
            pcg.increment(),
            hex_u128(&case["pcg_inc"]),
            "seed {seed}: inc"
        );
        let raw: Vec<u64> = (0..5).map(|_| pcg.next_u64()).collect();
        assert_eq!(raw, hex_u64s(&case["raw"]), "seed {seed}: random_raw(5)");
    }
}

#[test]
fn generator_draws_equal_numpys() {
    for (seed, case) in integer_seeds() {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut rng = NpRandom::from_seed(seed);
        let doubles: Vec<f64> = (0..5).map(|_| rng.random()).collect();
        assert_eq!(
            bits(&doubles),
            bits(&f64s(text(case, "random"))),
            "seed {seed}: random(5)"
        );

        let mut rng = NpRandom::from_seed(seed);
        let four: Vec<f64> = (0..4).map(|_| rng.uniform(-0.05, 0.05)).collect();
        assert_eq!(
            bits(&four),
            bits(&f64s(text(case, "uniform_4"))),
            "seed {seed}: uniform(size=4)"
        );

        let mut rng = NpRandom::from_seed(seed);
        let scalar = rng.uniform(-0.6, -0.4);
        assert_eq!(
            bits(&[scalar]),
            bits(&f64s(text(case, "uniform_scalar"))),
            "seed {seed}: uniform()"
        );

        let mut rng = NpRandom::from_seed(seed);
        let pi = std::f64::consts::PI;
        let arrays = [rng.uniform(-pi, pi), rng.uniform(-1.0, 1.0)];
        assert_eq!(
            bits(&arrays),
            bits(&f64s(text(case, "uniform_arrays"))),
            "seed {seed}: array bounds"
        );
    }
}

#[test]
fn wide_and_long_entropy_equal_numpys() {
    let cases: Vec<&Value> = fixture()["seeding"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|case| case.get("entropy_words").is_some())
        .collect();
    assert_eq!(cases.len(), 2);
    // The first is 2^100 + 7, which `seed_words` splits as numpy does.
    let (words, len) = seed_words((1u128 << 100) + 7);
    assert_eq!(words[..len], u32s(&cases[0]["entropy_words"])[..]);
    for case in cases {
        let sequence = SeedSequence::new(&u32s(&case["entropy_words"]));
        let mut state = [0u32; 8];
        sequence.generate_state(&mut state);
        assert_eq!(state.to_vec(), u32s(&case["generate_state_8"]), "{case}");
        let mut pcg = Pcg64::new(&sequence);
        let raw: Vec<u64> = (0..3).map(|_| pcg.next_u64()).collect();
        assert_eq!(raw, hex_u64s(&case["raw"]), "{case}");
    }
}

#[test]
fn generate_state_u64_pairs_the_u32_words_little_endian() {
    let sequence = SeedSequence::from_int(42);
    let mut words = [0u32; 8];
    sequence.generate_state(&mut words);
    let pairs: [u64; 4] = sequence.generate_state_u64();
    for (i, pair) in pairs.iter().enumerate() {
        assert_eq!(
            *pair,
            u64::from(words[2 * i]) | (u64::from(words[2 * i + 1]) << 32)
        );
    }
}
