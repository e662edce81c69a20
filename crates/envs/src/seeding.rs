//! numpy's seeding, reimplemented: what `gymnasium.utils.seeding.np_random(seed)` builds,
//! `np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))`.
//!
//! - [`SeedSequence`]: numpy's `SeedSequence` without spawn keys (Gymnasium never spawns): the
//!   entropy as 32-bit words, lowest first, hashed into a pool of four words
//!   (`bit_generator.pyx`, `mix_entropy`), and `generate_state`, which hashes the pool out into
//!   as many words as asked.
//! - [`Pcg64`]: numpy's `PCG64` (`_pcg64.pyx`, `src/pcg64/pcg64.h`): a 128-bit LCG with the XSL-RR
//!   output, seeded from `generate_state(4, uint64)`: the first two 64-bit words are the initial
//!   state (high word first), the next two the stream, whose increment is `(inc << 1) | 1`.
//! - [`NpRandom`]: the `Generator` methods the environments call: `random()` (`next_double`) and
//!   `uniform(low, high)` (`low + (high - low) * next_double`).
//!
//! Invariants: every function here is a pure function of its arguments and the generator's
//! state; all arithmetic is wrapping integer arithmetic except the two floating-point
//! operations of `uniform`, which are IEEE-exact, so the outputs are the same on every platform
//! and equal numpy's bit for bit (tests/envs/seeding.rs checks them against numpy's own outputs).

/// The size of numpy's entropy pool, in 32-bit words (`DEFAULT_POOL_SIZE`).
const POOL_SIZE: usize = 4;
const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;
/// Half the bits of a word (`XSHIFT`).
const XSHIFT: u32 = 16;

/// numpy's `hashmix`: the multiplier changes with every call, so it is carried in and out.
fn hashmix(value: u32, hash_const: &mut u32) -> u32 {
    let mut value = value ^ *hash_const;
    *hash_const = hash_const.wrapping_mul(MULT_A);
    value = value.wrapping_mul(*hash_const);
    value ^ (value >> XSHIFT)
}

/// numpy's `mix`.
fn mix(x: u32, y: u32) -> u32 {
    let result = MIX_MULT_L
        .wrapping_mul(x)
        .wrapping_sub(MIX_MULT_R.wrapping_mul(y));
    result ^ (result >> XSHIFT)
}

/// The 32-bit words numpy makes of a non-negative integer seed (`_int_to_uint32_array`): lowest
/// word first, as many as the value needs, and one zero word for zero. Returns the words and how
/// many of the four are used.
pub fn seed_words(seed: u128) -> ([u32; 4], usize) {
    let mut words = [0u32; 4];
    if seed == 0 {
        return (words, 1);
    }
    let mut n = seed;
    let mut len = 0;
    while n > 0 {
        words[len] = n as u32; // the low 32 bits, as numpy's `n & MASK32`
        n >>= 32;
        len += 1;
    }
    (words, len)
}

/// numpy's `SeedSequence(entropy)` without a spawn key: the entropy mixed into a pool of four
/// 32-bit words, from which [`generate_state`](Self::generate_state) hashes out seeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeedSequence {
    pool: [u32; POOL_SIZE],
}

impl SeedSequence {
    /// The sequence of an entropy given as 32-bit words, lowest first: what numpy's
    /// `_coerce_to_uint32_array` makes of the entropy (see [`seed_words`] for an integer's).
    /// Any number of words, none included, is accepted, as numpy does.
    pub fn new(entropy: &[u32]) -> Self {
        let mut pool = [0u32; POOL_SIZE];
        let mut hash_const = INIT_A;
        // The entropy, up to the pool's size; past the entropy's end the hash runs on zeros.
        for (i, slot) in pool.iter_mut().enumerate() {
            *slot = hashmix(entropy.get(i).copied().unwrap_or(0), &mut hash_const);
        }
        // Every word mixed into every other, so that late words affect early ones.
        for i_src in 0..POOL_SIZE {
            for i_dst in 0..POOL_SIZE {
                if i_src != i_dst {
                    let hashed = hashmix(pool[i_src], &mut hash_const);
                    pool[i_dst] = mix(pool[i_dst], hashed);
                }
            }
        }
        // Entropy beyond the pool's size, each word mixed into each pool word.
        for &word in entropy.iter().skip(POOL_SIZE) {
            for slot in pool.iter_mut() {
                *slot = mix(*slot, hashmix(word, &mut hash_const));
            }
        }
        SeedSequence { pool }
    }

    /// The sequence of an integer seed, `SeedSequence(seed)` (Gymnasium's seeds are Python ints;
    /// every one below 2^128 is covered).
    pub fn from_int(seed: u128) -> Self {
        let (words, len) = seed_words(seed);
        SeedSequence::new(&words[..len])
    }

    /// The pool after mixing (numpy's `SeedSequence.pool`).
    pub fn pool(&self) -> [u32; POOL_SIZE] {
        self.pool
    }

    /// Fills `out` as numpy's `generate_state(out.len(), np.uint32)` does.
    pub fn generate_state(&self, out: &mut [u32]) {
        let mut hash_const = INIT_B;
        for (i, slot) in out.iter_mut().enumerate() {
            let mut value = self.pool[i % POOL_SIZE] ^ hash_const;
            hash_const = hash_const.wrapping_mul(MULT_B);
            value = value.wrapping_mul(hash_const);
            *slot = value ^ (value >> XSHIFT);
        }
    }

    /// `generate_state(N, np.uint64)`: twice as many 32-bit words, paired little-endian (the
    /// first of each pair is the low half), as numpy's `.astype('<u4').view('<u8')`.
    pub fn generate_state_u64<const N: usize>(&self) -> [u64; N] {
        let mut out = [0u64; N];
        let mut hash_const = INIT_B;
        let mut i = 0;
        let mut next = || {
            let mut value = self.pool[i % POOL_SIZE] ^ hash_const;
            hash_const = hash_const.wrapping_mul(MULT_B);
            value = value.wrapping_mul(hash_const);
            i += 1;
            u64::from(value ^ (value >> XSHIFT))
        };
        for slot in out.iter_mut() {
            let low = next();
            let high = next();
            *slot = low | (high << 32);
        }
        out
    }
}

/// PCG's 128-bit multiplier (`PCG_DEFAULT_MULTIPLIER_128`).
const PCG_MULTIPLIER: u128 = (2_549_297_995_355_413_924u128 << 64) | 4_865_540_595_714_422_341u128;

/// numpy's `PCG64` bit generator: PCG XSL-RR 128/64.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pcg64 {
    state: u128,
    increment: u128,
}

impl Pcg64 {
    /// `PCG64(seed_sequence)`: seeded from four 64-bit words of the sequence, as numpy's
    /// `PCG64.__init__` and `pcg64_set_seed` do.
    pub fn new(seed_sequence: &SeedSequence) -> Self {
        let words: [u64; 4] = seed_sequence.generate_state_u64();
        let initial_state = (u128::from(words[0]) << 64) | u128::from(words[1]);
        let stream = (u128::from(words[2]) << 64) | u128::from(words[3]);
        Pcg64::from_seed(initial_state, stream)
    }

    /// `pcg_setseq_128_srandom_r(initstate, initseq)`: the state and increment a seed and a stream
    /// give.
    pub fn from_seed(initial_state: u128, stream: u128) -> Self {
        let mut pcg = Pcg64 {
            state: 0,
            increment: (stream << 1) | 1,
        };
        pcg.advance();
        pcg.state = pcg.state.wrapping_add(initial_state);
        pcg.advance();
        pcg
    }

    /// The 128-bit state (numpy's `bit_generator.state["state"]["state"]`).
    pub fn state(&self) -> u128 {
        self.state
    }

    /// The increment, always odd (numpy's `bit_generator.state["state"]["inc"]`).
    pub fn increment(&self) -> u128 {
        self.increment
    }

    fn advance(&mut self) {
        self.state = self
            .state
            .wrapping_mul(PCG_MULTIPLIER)
            .wrapping_add(self.increment);
    }

    /// The next 64 random bits (`pcg64_next64`; numpy's `random_raw`): step, then output.
    pub fn next_u64(&mut self) -> u64 {
        self.advance();
        let high = (self.state >> 64) as u64;
        let low = self.state as u64;
        (high ^ low).rotate_right((self.state >> 122) as u32)
    }

    /// The next double in [0, 1): the top 53 bits of [`next_u64`](Self::next_u64) scaled by
    /// 2^-53 (`uint64_to_double`).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

/// numpy's `Generator(PCG64(SeedSequence(seed)))`, the generator Gymnasium keeps as
/// `env.np_random`, with the methods the environments call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NpRandom {
    bit_generator: Pcg64,
}

impl NpRandom {
    /// `gymnasium.utils.seeding.np_random(seed)`'s generator (also `np.random.default_rng(seed)`).
    pub fn from_seed(seed: u64) -> Self {
        NpRandom::from_seed_sequence(&SeedSequence::from_int(u128::from(seed)))
    }

    /// `Generator(PCG64(seed_sequence))`.
    pub fn from_seed_sequence(seed_sequence: &SeedSequence) -> Self {
        NpRandom {
            bit_generator: Pcg64::new(seed_sequence),
        }
    }

    /// The bit generator underneath.
    pub fn bit_generator(&self) -> &Pcg64 {
        &self.bit_generator
    }

    /// `Generator.random()`: a double in [0, 1).
    pub fn random(&mut self) -> f64 {
        self.bit_generator.next_f64()
    }

    /// `Generator.uniform(low, high)`: `low + (high - low) * next_double`, the range computed
    /// first as numpy does (`random_uniform(state, low, high - low)`). `uniform(low, high,
    /// size=n)` is `n` such calls in order, and with array bounds each element takes its own
    /// bounds, in C order. numpy raises `OverflowError` where `high - low` is not finite; here the
    /// arithmetic simply goes on (the environments' bounds are fixed and finite).
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let range = high - low;
        low + range * self.bit_generator.next_f64()
    }
}
