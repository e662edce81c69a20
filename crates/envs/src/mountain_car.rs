//! MountainCar-v0: Gymnasium's `MountainCarEnv` (`gymnasium/envs/classic_control/mountain_car.py`)
//! under `make`'s `TimeLimit` of 200 steps.
//!
//! The state `[position, velocity]` is float64 (numpy float64 scalars, `np.clip`'s results, and
//! the Python int 0 after the left wall, all the same values as f64); the observation is the
//! state rounded to float32. A reset draws the position from `uniform(-0.6, -0.4)`, velocity 0.
//!
//! A step, in Gymnasium's order: `velocity += (action - 1) * 0.001 + cos(3 * position) *
//! (-0.0025)` (the right-hand side summed first; `math.cos` is libm's), velocity clipped to
//! ±0.07, `position += velocity` clipped to [-1.2, 0.6], and the velocity zeroed when the car
//! stands at the left wall still moving left (the right end has no such rule). Terminated when
//! `position >= 0.5` and `velocity >= 0`; the reward is always -1.0.
//!
//! Invariant: `step` allocates nothing and calls libm once (`cos`).

use crate::env::{Episode, Step, discrete_action, impl_env};
use crate::error::EnvError;
use crate::numeric::clip;
use crate::seeding::NpRandom;
use crate::space::Space;

const MIN_POSITION: f64 = -1.2;
const MAX_POSITION: f64 = 0.6;
const MAX_SPEED: f64 = 0.07;
const GOAL_POSITION: f64 = 0.5;
const GOAL_VELOCITY: f64 = 0.0;
const FORCE: f64 = 0.001;
const GRAVITY: f64 = 0.0025;

/// MountainCar-v0, as `gymnasium.make("MountainCar-v0")`.
#[derive(Clone, Debug)]
pub struct MountainCar {
    state: [f64; 2],
    observation: [f32; 2],
    np_random: NpRandom,
    episode: Episode,
}

impl Default for MountainCar {
    fn default() -> Self {
        MountainCar::new()
    }
}

impl MountainCar {
    /// The Gymnasium id.
    pub const ID: &'static str = "MountainCar-v0";
    /// `max_episode_steps` of the id's registration.
    pub const MAX_EPISODE_STEPS: u32 = 200;
    /// The observation's values, as Gymnasium's documentation names them.
    pub const FEATURE_NAMES: [&'static str; 2] = ["position", "velocity"];
    /// Actions 0, 1, 2.
    pub const ACTION_NAMES: [&'static str; 3] =
        ["accelerate left", "don't accelerate", "accelerate right"];

    /// A new environment, not yet reset (its generator is `np_random(0)`).
    pub fn new() -> Self {
        MountainCar {
            state: [0.0; 2],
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

    /// `Discrete(3)`.
    pub fn action_space() -> Space {
        Space::Discrete { n: 3 }
    }

    /// `reset(seed=seed)`.
    pub fn reset(&mut self, seed: u64) -> &[f32; 2] {
        self.np_random = NpRandom::from_seed(seed);
        self.reset_unseeded()
    }

    /// `reset()`: the next initial state from the current generator.
    pub fn reset_unseeded(&mut self) -> &[f32; 2] {
        self.state = [self.np_random.uniform(-0.6, -0.4), 0.0];
        self.episode.start();
        self.observe();
        &self.observation
    }

    /// One step with action 0 (left), 1 (none) or 2 (right).
    #[inline]
    pub fn step(&mut self, action: u64) -> Result<Step, EnvError> {
        if action >= 3 {
            return Err(EnvError::ActionOutOfRange {
                id: Self::ID,
                action,
                n: 3,
            });
        }
        self.episode.check_started(Self::ID)?;
        let [position, velocity] = self.state;
        // `(action - 1)` is a Python int, exact as an f64.
        let push = (action as f64 - 1.0) * FORCE;
        let mut velocity = velocity + (push + (3.0 * position).cos() * (-GRAVITY));
        velocity = clip(velocity, -MAX_SPEED, MAX_SPEED);
        let position = clip(position + velocity, MIN_POSITION, MAX_POSITION);
        if position == MIN_POSITION && velocity < 0.0 {
            velocity = 0.0;
        }
        let terminated = position >= GOAL_POSITION && velocity >= GOAL_VELOCITY;
        self.state = [position, velocity];
        let truncated = self.episode.count_step(Self::MAX_EPISODE_STEPS);
        self.observe();
        Ok(Step {
            reward: -1.0,
            terminated,
            truncated,
        })
    }

    /// The current observation: the state rounded to float32.
    #[inline]
    pub fn observation(&self) -> &[f32; 2] {
        &self.observation
    }

    /// The state `[position, velocity]`.
    pub fn state(&self) -> &[f64; 2] {
        &self.state
    }

    /// `env.unwrapped.state = np.array(state)`; the observation follows.
    pub fn set_state(&mut self, state: [f64; 2]) {
        self.state = state;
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

impl_env!(MountainCar, |this, action| {
    let action = discrete_action(MountainCar::ID, 3, action)?;
    this.step(action)
});
