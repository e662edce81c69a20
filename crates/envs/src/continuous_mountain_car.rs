//! MountainCarContinuous-v0: Gymnasium's `Continuous_MountainCarEnv`
//! (`gymnasium/envs/classic_control/continuous_mountain_car.py`) under `make`'s `TimeLimit` of
//! 999 steps.
//!
//! This is the environment where numpy's types decide the values. The state is float64 after a
//! reset (`np.array([uniform(-0.6, -0.4), 0])`) and float32 after every step
//! (`np.array([position, velocity], dtype=np.float32)`); the action is a float32 array (see
//! [`Action`](crate::Action)). Under NumPy 2's promotion rules, a Python float meeting a numpy
//! float32 is cast to float32 and the operation is done in float32 (comparisons too), while a
//! numpy float64 meeting a float32 widens it. So, in Gymnasium's order:
//!
//! - `force = min(max(a, -1.0), 1.0)` (Python's builtins): the float32 action, or the Python
//!   float ±1.0 when it is outside;
//! - `velocity += force * 0.0015 - 0.0025 * math.cos(3 * position)`: `force * 0.0015` is float32
//!   for a float32 force, and so is the difference then; `3 * position` is float32 for a float32
//!   position;
//! - the velocity is limited to ±0.07 and the position to [-1.2, 0.6] by comparisons in the
//!   value's own type, the limits assigned as Python floats; the velocity is zeroed at the left
//!   wall when still moving left;
//! - terminated when `position >= 0.45` and `velocity >= 0`; the reward is
//!   `(100.0 if terminated else 0) - math.pow(a, 2) * 0.1`, of the unclipped action;
//! - the state stored as float32.
//!
//! [`Num`] carries each value with its Python/numpy type through these rules; the step applies
//! them as Gymnasium's operations meet them.
//!
//! Invariant: `step` allocates nothing.

use crate::env::{Episode, Step, continuous_action, float32_action, impl_env};
use crate::error::EnvError;
use crate::numeric::pow;
use crate::seeding::NpRandom;
use crate::space::Space;

const MIN_ACTION: f64 = -1.0;
const MAX_ACTION: f64 = 1.0;
const MIN_POSITION: f64 = -1.2;
const MAX_POSITION: f64 = 0.6;
const MAX_SPEED: f64 = 0.07;
/// 0.45 here (0.5 in MountainCar-v0).
const GOAL_POSITION: f64 = 0.45;
const GOAL_VELOCITY: f64 = 0.0;
const POWER: f64 = 0.0015;

/// A number with the type Python and numpy give it, which decides how it combines.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Num {
    /// A numpy float32 scalar.
    F32(f32),
    /// A numpy float64 scalar.
    F64(f64),
    /// A Python float (or int): "weak" in NumPy 2, it takes the other operand's type.
    Py(f64),
}

impl Num {
    fn value(self) -> f64 {
        match self {
            Num::F32(v) => f64::from(v),
            Num::F64(v) | Num::Py(v) => v,
        }
    }

    /// `self + other` by NumPy 2's rules.
    fn add(self, other: Num) -> Num {
        match (self, other) {
            (Num::F32(a), Num::F32(b)) => Num::F32(a + b),
            (Num::F32(a), Num::Py(b)) | (Num::Py(b), Num::F32(a)) => Num::F32(a + b as f32),
            (Num::Py(a), Num::Py(b)) => Num::Py(a + b),
            (a, b) => Num::F64(a.value() + b.value()),
        }
    }

    /// `self - other` by NumPy 2's rules.
    fn sub(self, other: Num) -> Num {
        match (self, other) {
            (Num::F32(a), Num::F32(b)) => Num::F32(a - b),
            (Num::F32(a), Num::Py(b)) => Num::F32(a - b as f32),
            (Num::Py(a), Num::F32(b)) => Num::F32(a as f32 - b),
            (Num::Py(a), Num::Py(b)) => Num::Py(a - b),
            (a, b) => Num::F64(a.value() - b.value()),
        }
    }

    /// `self * c` for a Python float `c`.
    fn mul_py(self, c: f64) -> Num {
        match self {
            Num::F32(a) => Num::F32(a * c as f32),
            Num::F64(a) => Num::F64(a * c),
            Num::Py(a) => Num::Py(a * c),
        }
    }

    /// `self > c` for a Python float `c`, compared in `self`'s type.
    fn gt(self, c: f64) -> bool {
        match self {
            Num::F32(a) => a > c as f32,
            Num::F64(a) | Num::Py(a) => a > c,
        }
    }

    /// `self < c` for a Python float `c`.
    fn lt(self, c: f64) -> bool {
        match self {
            Num::F32(a) => a < c as f32,
            Num::F64(a) | Num::Py(a) => a < c,
        }
    }

    /// `self >= c` for a Python float `c`.
    fn ge(self, c: f64) -> bool {
        match self {
            Num::F32(a) => a >= c as f32,
            Num::F64(a) | Num::Py(a) => a >= c,
        }
    }

    /// `self == c` for a Python float `c`.
    fn eq(self, c: f64) -> bool {
        match self {
            Num::F32(a) => a == c as f32,
            Num::F64(a) | Num::Py(a) => a == c,
        }
    }
}

/// MountainCarContinuous-v0, as `gymnasium.make("MountainCarContinuous-v0")`.
#[derive(Clone, Debug)]
pub struct MountainCarContinuous {
    /// The state's values, widened to f64 when float32 (see `state_is_float32`).
    state: [f64; 2],
    /// Whether Gymnasium holds the state as float32 (after a step) rather than float64 (after a
    /// reset or `set_state`).
    state_is_float32: bool,
    observation: [f32; 2],
    np_random: NpRandom,
    episode: Episode,
}

impl Default for MountainCarContinuous {
    fn default() -> Self {
        MountainCarContinuous::new()
    }
}

impl MountainCarContinuous {
    /// The Gymnasium id.
    pub const ID: &'static str = "MountainCarContinuous-v0";
    /// `max_episode_steps` of the id's registration.
    pub const MAX_EPISODE_STEPS: u32 = 999;
    /// The observation's values, as Gymnasium's documentation names them.
    pub const FEATURE_NAMES: [&'static str; 2] = ["position", "velocity"];
    /// The one dimension of the action.
    pub const ACTION_NAMES: [&'static str; 1] = ["force"];

    /// A new environment, not yet reset (its generator is `np_random(0)`).
    pub fn new() -> Self {
        MountainCarContinuous {
            state: [0.0; 2],
            state_is_float32: false,
            observation: [0.0; 2],
            np_random: NpRandom::from_seed(0),
            episode: Episode::default(),
        }
    }

    /// `Box([-1.2, -0.07], [0.6, 0.07], float32)`.
    pub fn observation_space() -> Space {
        Space::Box {
            low: vec![f64::from(MIN_POSITION as f32), f64::from(-MAX_SPEED as f32)],
            high: vec![f64::from(MAX_POSITION as f32), f64::from(MAX_SPEED as f32)],
        }
    }

    /// `Box(-1.0, 1.0, (1,), float32)`.
    pub fn action_space() -> Space {
        Space::Box {
            low: vec![MIN_ACTION],
            high: vec![MAX_ACTION],
        }
    }

    /// `reset(seed=seed)`.
    pub fn reset(&mut self, seed: u64) -> &[f32; 2] {
        self.np_random = NpRandom::from_seed(seed);
        self.reset_unseeded()
    }

    /// `reset()`: the next initial state from the current generator.
    pub fn reset_unseeded(&mut self) -> &[f32; 2] {
        self.state = [self.np_random.uniform(-0.6, -0.4), 0.0];
        self.state_is_float32 = false;
        self.episode.start();
        self.observe();
        &self.observation
    }

    /// One step with a force (rounded to float32, clipped to ±1 as Gymnasium clips it; NaN is an
    /// error).
    #[inline]
    pub fn step(&mut self, force: f64) -> Result<Step, EnvError> {
        let a = float32_action(Self::ID, force)?;
        self.episode.check_started(Self::ID)?;
        let [position, velocity] = if self.state_is_float32 {
            [
                Num::F32(self.state[0] as f32),
                Num::F32(self.state[1] as f32),
            ]
        } else {
            [Num::F64(self.state[0]), Num::F64(self.state[1])]
        };
        // `min(max(a, -1.0), 1.0)`: Python's builtins keep the float32 unless it is outside.
        let force = if f64::from(a) < MIN_ACTION {
            Num::Py(MIN_ACTION)
        } else if f64::from(a) > MAX_ACTION {
            Num::Py(MAX_ACTION)
        } else {
            Num::F32(a)
        };
        // `3 * position`: an int times the position, in the position's type.
        let three_position = match position {
            Num::F32(p) => f64::from(3.0_f32 * p),
            Num::F64(p) | Num::Py(p) => 3.0 * p,
        };
        let gravity = Num::Py(0.0025 * three_position.cos());
        let mut velocity = velocity.add(force.mul_py(POWER).sub(gravity));
        if velocity.gt(MAX_SPEED) {
            velocity = Num::Py(MAX_SPEED);
        }
        if velocity.lt(-MAX_SPEED) {
            velocity = Num::Py(-MAX_SPEED);
        }
        let mut position = position.add(velocity);
        if position.gt(MAX_POSITION) {
            position = Num::Py(MAX_POSITION);
        }
        if position.lt(MIN_POSITION) {
            position = Num::Py(MIN_POSITION);
        }
        if position.eq(MIN_POSITION) && velocity.lt(0.0) {
            velocity = Num::Py(0.0);
        }
        let terminated = position.ge(GOAL_POSITION) && velocity.ge(GOAL_VELOCITY);
        // `reward = 0` (an int) or 100.0, then `reward -= math.pow(action[0], 2) * 0.1`.
        let base = if terminated { 100.0 } else { 0.0 };
        let reward = base - pow(f64::from(a), 2.0) * 0.1;

        self.state = [
            f64::from(position.value() as f32),
            f64::from(velocity.value() as f32),
        ];
        self.state_is_float32 = true;
        let truncated = self.episode.count_step(Self::MAX_EPISODE_STEPS);
        self.observe();
        Ok(Step {
            reward,
            terminated,
            truncated,
        })
    }

    /// The current observation: the state rounded to float32.
    #[inline]
    pub fn observation(&self) -> &[f32; 2] {
        &self.observation
    }

    /// The state `[position, velocity]` (float32 values widened, after a step).
    pub fn state(&self) -> &[f64; 2] {
        &self.state
    }

    /// `env.unwrapped.state = np.array(state)`: a float64 state, as after a reset; the
    /// observation follows.
    pub fn set_state(&mut self, state: [f64; 2]) {
        self.state = state;
        self.state_is_float32 = false;
        self.observe();
    }

    /// The steps since the last reset.
    pub fn elapsed_steps(&self) -> u32 {
        self.episode.elapsed()
    }

    #[inline]
    fn observe(&mut self) {
        self.observation = self.state.map(|v| v as f32);
    }
}

impl_env!(MountainCarContinuous, |this, action| {
    let force = continuous_action(MountainCarContinuous::ID, action)?;
    this.step(f64::from(force))
});

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_python_float_takes_the_float32s_type() {
        let a = Num::F32(0.1);
        assert_eq!(a.sub(Num::Py(0.3)), Num::F32(0.1_f32 - 0.3_f32));
        assert_eq!(
            Num::F64(0.1).add(Num::F32(0.2)),
            Num::F64(0.1 + f64::from(0.2_f32))
        );
        assert!(Num::F32(0.45_f32).ge(0.45));
        assert!(!Num::F64(f64::from(0.45_f32)).ge(0.45));
    }
}
