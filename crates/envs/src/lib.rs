//! Native copies of five of Gymnasium's classic-control environments — CartPole-v1,
//! MountainCar-v0, Acrobot-v1, Pendulum-v1 and MountainCarContinuous-v0 — equal to Gymnasium's
//! own: from the same state and actions, the same observations, rewards, `terminated` and
//! `truncated`, bit for bit, and `reset(seed)` gives the initial state
//! `gymnasium.make(id).reset(seed=seed)` gives.
//!
//! The crate knows nothing of GNP or of the rest of the project: it is an environment library
//! that a task builds on.
//!
//! # Where to start
//! - [`make`] with one of [`IDS`]: an environment behind the [`Env`] trait; [`Env::reset`] with
//!   a seed, then [`Env::step`] with an [`Action`] until [`Step::terminated`] or
//!   [`Step::truncated`], reading [`Env::observation`].
//! - [`Env::observation_space`], [`Env::action_space`] ([`Space`]), [`Env::feature_names`] and
//!   [`Env::action_names`]: what an observation holds and what an action may be.
//! - In a hot loop, the environments' own types ([`CartPole`], [`MountainCar`], [`Acrobot`],
//!   [`Pendulum`], [`MountainCarContinuous`]): the same methods with a typed action (`u64` or
//!   `f64`) and fixed-size arrays, statically dispatched.
//! - [`NpRandom`], [`SeedSequence`], [`Pcg64`]: numpy's seeding, if a caller needs the same
//!   random numbers as numpy for a seed.
//!
//! ```
//! use gnprl_envs::{Action, make};
//!
//! let mut env = make("CartPole-v1")?;
//! env.reset(42); // gymnasium.make("CartPole-v1").reset(seed=42)
//! let mut total = 0.0;
//! loop {
//!     // Push towards the side the pole leans to.
//!     let pole_angle = env.observation()[2];
//!     let step = env.step(Action::Discrete(u64::from(pole_angle > 0.0)))?;
//!     total += step.reward;
//!     if step.terminated || step.truncated {
//!         break;
//!     }
//! }
//! assert!(total >= 1.0);
//! # Ok::<(), gnprl_envs::EnvError>(())
//! ```
//!
//! # Brief overview
//! Each environment is Gymnasium's Python class (version 1.4.0; `tools/reference.py` records the
//! versions the tests' fixture came from) together with the wrappers `gymnasium.make` adds:
//! `OrderEnforcing` (a step before the first reset is an error) and `TimeLimit` (`truncated`
//! from the id's `max_episode_steps`: 500, 200, 500, 200, 999). `PassiveEnvChecker` only checks,
//! so it has no counterpart.
//!
//! Equality with Gymnasium comes from doing the same arithmetic: every step is Gymnasium's code
//! translated operation by operation, in Python's order of evaluation, in the precision numpy
//! uses for each operation. That precision is float64 for Python floats and numpy float64s, and
//! float32 where NumPy 2's promotion rules make it so (a numpy float32 meeting a Python float
//! stays float32): Pendulum's torque terms, and most of MountainCarContinuous, whose state is
//! float32 between steps. Observations are float32, as Gymnasium returns them; [`Env::state`]
//! gives the internal state as f64. Transcendental functions are the C library's: numpy's
//! float64 `sin`/`cos` (scalars and arrays), CPython's `math.cos`/`math.pow` and numpy's `**`
//! all call libm, as Rust's `f64::sin`, `cos` and `powf` do, so on one machine they give the
//! same bits (`x ** 2` is `pow`, not `x * x`: they differ in about 1 case in 1,200). LLVM merges
//! a `sin` and a `cos` of one argument into glibc's `sincos`, which is glibc's `sin` and `cos`
//! (one code): the tests pass with and without the merge (optimised and debug builds). The one
//! exception is numpy's float32 `sin`/`cos`, which Acrobot's reset observation takes: numpy's
//! own SIMD polynomial on CPUs with FMA, reimplemented here (it differs from libm's `sinf`/`cosf`
//! for about 7 arguments in 1,000 of Acrobot's range).
//!
//! Seeding is numpy's: Gymnasium's `np_random(seed)` is `Generator(PCG64(SeedSequence(seed)))`,
//! reimplemented in [`SeedSequence`], [`Pcg64`] and [`NpRandom`].
//!
//! # Invariants that hold throughout
//! - Bit-for-bit equality with Gymnasium 1.4.0 and numpy 2.4 (tests/envs/gymnasium.rs replays the
//!   recorded trajectories of `tools/reference.py` and compares every observation, state,
//!   reward and flag by bits; the measured difference is zero). Conditions: the same C library
//!   as the Python compared with (libms differ in the last bit: glibc's `pow`, for one, is not
//!   correctly rounded), and for Acrobot's reset observation a numpy running its FMA code path
//!   (recorded on x86-64 with AVX2 and FMA3; numpy builds the same path for other CPUs with a
//!   fused multiply-add, and calls libm's `sinf`/`cosf` on x86-64 without AVX2, where that
//!   observation may differ in its last bit or two).
//! - Nothing panics on a caller's input: an action outside the action space, a state of the
//!   wrong length, a step before the first reset and an unknown id are an [`EnvError`]. A NaN
//!   continuous action is refused, where Gymnasium would carry the NaN on (the one place this
//!   crate is stricter). An erroneous call leaves the environment as it was.
//! - A step allocates nothing and has no global state; an environment is a plain value
//!   (`Clone`, `Send`, `Sync`), and its results depend only on its state, its seed and the actions.
//! - Stepping after `terminated` or `truncated` goes on as Gymnasium's does (see [`Env`]).
//! - A continuous action is rounded to float32 first, the dtype of Gymnasium's action spaces
//!   (see [`Action`]).
//! - `reset` without a seed ([`Env::reset_unseeded`]) continues the generator of the last
//!   seeded reset, as Gymnasium's `reset()` does; a never-seeded environment's generator is
//!   `np_random(0)` rather than Gymnasium's operating-system entropy.
//!
//! # Module map
//! - `env`: the [`Env`] trait, [`Step`], the `OrderEnforcing`/`TimeLimit` bookkeeping, the
//!   conversion of an [`Action`] for a typed step.
//! - `space`: [`Space`] and [`Action`].
//! - `registry`: [`IDS`], [`spec`] (an id's episode limit and solved return, from its
//!   registration) and [`make`].
//! - `seeding`: numpy's [`SeedSequence`], [`Pcg64`] and the [`NpRandom`] generator.
//! - `numeric`: the operations whose bits depend on how numpy and CPython compute them: libm's
//!   `pow`, numpy's float32 `sin`/`cos`, numpy's floor remainder, `np.clip`, Python's
//!   `min`/`max`.
//! - `cartpole`, `mountain_car`, `acrobot`, `pendulum`, `continuous_mountain_car`: one
//!   environment each, its module doc saying which of Gymnasium's types its arithmetic follows.
//! - `error`: [`EnvError`].
//!
//! Beyond this crate: `tools/reference.py` writes `tests/fixtures/reference.json` from
//! Gymnasium itself; `benches/cartpole.rs` measures CartPole-v1's steps per second.

mod acrobot;
mod cartpole;
mod continuous_mountain_car;
mod env;
mod error;
mod mountain_car;
mod numeric;
mod pendulum;
mod registry;
mod seeding;
mod space;

pub use acrobot::Acrobot;
pub use cartpole::{CartPole, Integrator};
pub use continuous_mountain_car::MountainCarContinuous;
pub use env::{Env, Step};
pub use error::EnvError;
pub use mountain_car::MountainCar;
pub use pendulum::Pendulum;
pub use registry::{IDS, SPECS, Spec, make, spec};
pub use seeding::{NpRandom, Pcg64, SeedSequence, seed_words};
pub use space::{Action, Space};
