//! Pendulum-v1: Gymnasium's `PendulumEnv` (`gymnasium/envs/classic_control/pendulum.py`, g = 10)
//! under `make`'s `TimeLimit` of 200 steps.
//!
//! The state `[theta, thetadot]` is float64; the observation `[cos theta, sin theta, thetadot]`
//! float32 (libm's cosine and sine of the float64 angle). A reset draws `uniform(low=[-π, -1],
//! high=[π, 1])`, element by element in order.
//!
//! The action is a float32 array of one torque (see [`Action`](crate::Action)), so NumPy 2's
//! promotion rules make part of the step float32: `u = np.clip(u, -2.0, 2.0)[0]` is a float32
//! (the bounds cast to float32), `0.001 * (u**2)` is float32 (`powf`, then a float32 product with
//! 0.001 rounded to float32) and `3.0 * u` is a float32 product; each is widened exactly when it
//! meets a float64. In Gymnasium's order:
//!
//! - `costs = angle_normalize(th)**2 + 0.1 * thdot**2 + 0.001 * (u**2)`, where
//!   `angle_normalize(x) = ((x + π) % (2π)) - π` is numpy's floor remainder and `**2` of a
//!   float64 is libm's `pow`;
//! - `newthdot = thdot + (15.0 * sin(th) + 3.0 * u) * 0.05`, clipped to ±8;
//! - `newth = th + newthdot * 0.05`;
//! - the reward is `-costs` (a numpy float64); never terminated.
//!
//! Invariant: `step` allocates nothing.

use std::f64::consts::PI;

use crate::env::{Episode, Step, continuous_action, float32_action, impl_env};
use crate::error::EnvError;
use crate::numeric::{clip, clip_f32, pow, powf32, remainder};
use crate::seeding::NpRandom;
use crate::space::Space;

const MAX_SPEED: f64 = 8.0;
const MAX_TORQUE: f64 = 2.0;
const DT: f64 = 0.05;
const G: f64 = 10.0;
const M: f64 = 1.0;
const L: f64 = 1.0;
/// `3 * g / (2 * l)`.
const GRAVITY_GAIN: f64 = 3.0 * G / (2.0 * L);
/// `3.0 / (m * l**2)`, a Python float (`l**2` an exact square).
const TORQUE_GAIN: f64 = 3.0 / (M * (L * L));

/// Pendulum-v1, as `gymnasium.make("Pendulum-v1")`.
#[derive(Clone, Debug)]
pub struct Pendulum {
    state: [f64; 2],
    observation: [f32; 3],
    np_random: NpRandom,
    episode: Episode,
}

impl Default for Pendulum {
    fn default() -> Self {
        Pendulum::new()
    }
}

impl Pendulum {
    /// The Gymnasium id.
    pub const ID: &'static str = "Pendulum-v1";
    /// `max_episode_steps` of the id's registration.
    pub const MAX_EPISODE_STEPS: u32 = 200;
    /// The observation's values, as Gymnasium's documentation names them.
    pub const FEATURE_NAMES: [&'static str; 3] =
        ["x = cos(theta)", "y = sin(theta)", "angular velocity"];
    /// The one dimension of the action.
    pub const ACTION_NAMES: [&'static str; 1] = ["torque"];

    /// A new environment, not yet reset (its generator is `np_random(0)`).
    pub fn new() -> Self {
        Pendulum {
            state: [0.0; 2],
            observation: [0.0; 3],
            np_random: NpRandom::from_seed(0),
            episode: Episode::default(),
        }
    }

    /// `Box([-1, -1, -8], [1, 1, 8], float32)`.
    pub fn observation_space() -> Space {
        Space::Box {
            low: vec![-1.0, -1.0, -MAX_SPEED],
            high: vec![1.0, 1.0, MAX_SPEED],
        }
    }

    /// `Box(-2.0, 2.0, (1,), float32)`.
    pub fn action_space() -> Space {
        Space::Box {
            low: vec![-MAX_TORQUE],
            high: vec![MAX_TORQUE],
        }
    }

    /// `reset(seed=seed)`.
    pub fn reset(&mut self, seed: u64) -> &[f32; 3] {
        self.np_random = NpRandom::from_seed(seed);
        self.reset_unseeded()
    }

    /// `reset()`: the next initial state from the current generator.
    pub fn reset_unseeded(&mut self) -> &[f32; 3] {
        // `high = np.array([np.pi, 1.0])`, `low = -high`.
        let theta = self.np_random.uniform(-PI, PI);
        let thetadot = self.np_random.uniform(-1.0, 1.0);
        self.state = [theta, thetadot];
        self.episode.start();
        self.observe();
        &self.observation
    }

    /// One step with a torque (rounded to float32, clipped to ±2 as Gymnasium clips it; NaN is
    /// an error).
    #[inline]
    pub fn step(&mut self, torque: f64) -> Result<Step, EnvError> {
        let torque = float32_action(Self::ID, torque)?;
        self.episode.check_started(Self::ID)?;
        let [th, thdot] = self.state;
        let u = clip_f32(torque, -MAX_TORQUE, MAX_TORQUE);
        let costs = pow(angle_normalize(th), 2.0)
            + 0.1 * pow(thdot, 2.0)
            + f64::from(0.001_f32 * powf32(u, 2.0));
        // `3.0 / (m * l**2) * u` meets a float32, so it is a float32 product.
        let newthdot = thdot + (GRAVITY_GAIN * th.sin() + f64::from(TORQUE_GAIN as f32 * u)) * DT;
        let newthdot = clip(newthdot, -MAX_SPEED, MAX_SPEED);
        let newth = th + newthdot * DT;
        self.state = [newth, newthdot];
        let truncated = self.episode.count_step(Self::MAX_EPISODE_STEPS);
        self.observe();
        Ok(Step {
            reward: -costs,
            terminated: false,
            truncated,
        })
    }

    /// The current observation.
    #[inline]
    pub fn observation(&self) -> &[f32; 3] {
        &self.observation
    }

    /// The state `[theta, thetadot]`.
    pub fn state(&self) -> &[f64; 2] {
        &self.state
    }

    /// `env.unwrapped.state = np.array(state)`; the observation follows, as `_get_obs` would
    /// compute it.
    pub fn set_state(&mut self, state: [f64; 2]) {
        self.state = state;
        self.observe();
    }

    /// The steps since the last reset.
    pub fn elapsed_steps(&self) -> u32 {
        self.episode.elapsed()
    }

    /// `_get_obs`.
    #[inline]
    fn observe(&mut self) {
        let [theta, thetadot] = self.state;
        self.observation = [theta.cos() as f32, theta.sin() as f32, thetadot as f32];
    }
}

/// `angle_normalize(x) = ((x + np.pi) % (2 * np.pi)) - np.pi` on a numpy float64.
#[inline]
fn angle_normalize(x: f64) -> f64 {
    remainder(x + PI, 2.0 * PI) - PI
}

impl_env!(Pendulum, |this, action| {
    let torque = continuous_action(Pendulum::ID, action)?;
    this.step(f64::from(torque))
});
