//! CartPole-v1: Gymnasium's `CartPoleEnv` (`gymnasium/envs/classic_control/cartpole.py`) under
//! `make`'s `TimeLimit` of 500 steps.
//!
//! The state `[x, x_dot, theta, theta_dot]` is float64 throughout, as Gymnasium's
//! `np.array(..., dtype=np.float64)`; the observation is that state rounded to float32. The
//! step's arithmetic is Gymnasium's, operation by operation in Python's order of evaluation
//! (`np.square(v)` is `v * v`; `np.sin`/`np.cos` of a float64 are libm's, as `f64::sin`/`cos`
//! are), so states, observations and rewards are Gymnasium's bit for bit. A reset draws the four
//! values from `uniform(-0.05, 0.05, size=(4,))`, in order.
//!
//! Termination: `x` outside `[-2.4, 2.4]` or `theta` outside ±12° (compared strictly, as
//! Gymnasium does). Reward 1.0 for every step up to and including the first terminated one; after
//! that, while the state stays terminal, 0.0 (Gymnasium's `steps_beyond_terminated`, which only a
//! reset clears; Gymnasium also logs a warning there). A step that leaves the terminal region
//! again gives 1.0 again, as Gymnasium's does.
//!
//! Invariant: `step` allocates nothing and calls libm twice (one `sin`, one `cos`).

use crate::env::{Episode, Step, discrete_action, impl_env};
use crate::error::EnvError;
use crate::seeding::NpRandom;
use crate::space::Space;

const GRAVITY: f64 = 9.8;
const MASSCART: f64 = 1.0;
const MASSPOLE: f64 = 0.1;
const TOTAL_MASS: f64 = MASSPOLE + MASSCART;
/// Half the pole's length, as Gymnasium's `length`.
const LENGTH: f64 = 0.5;
const POLEMASS_LENGTH: f64 = MASSPOLE * LENGTH;
const FORCE_MAG: f64 = 10.0;
/// Seconds between state updates.
const TAU: f64 = 0.02;
/// `12 * 2 * math.pi / 360`, evaluated left to right as Python does.
const THETA_THRESHOLD_RADIANS: f64 = 12.0 * 2.0 * std::f64::consts::PI / 360.0;
const X_THRESHOLD: f64 = 2.4;
const RESET_LOW: f64 = -0.05;
const RESET_HIGH: f64 = 0.05;

/// How a step integrates the accelerations (Gymnasium's `kinematics_integrator`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Integrator {
    /// `"euler"`, the default: positions move with the old velocities.
    #[default]
    Euler,
    /// Any other value of `kinematics_integrator` in Gymnasium: velocities first, then positions
    /// with the new velocities.
    SemiImplicitEuler,
}

/// CartPole-v1, as `gymnasium.make("CartPole-v1")`.
#[derive(Clone, Debug)]
pub struct CartPole {
    state: [f64; 4],
    observation: [f32; 4],
    np_random: NpRandom,
    episode: Episode,
    /// Gymnasium's `steps_beyond_terminated`: `None` until the first terminated step.
    steps_beyond_terminated: Option<u64>,
    integrator: Integrator,
}

impl Default for CartPole {
    fn default() -> Self {
        CartPole::new()
    }
}

impl CartPole {
    /// The Gymnasium id.
    pub const ID: &'static str = "CartPole-v1";
    /// `max_episode_steps` of the id's registration.
    pub const MAX_EPISODE_STEPS: u32 = 500;
    /// The observation's values, as Gymnasium's documentation names them.
    pub const FEATURE_NAMES: [&'static str; 4] = [
        "cart position",
        "cart velocity",
        "pole angle",
        "pole angular velocity",
    ];
    /// Action 0 pushes the cart to the left, 1 to the right.
    pub const ACTION_NAMES: [&'static str; 2] = ["push left", "push right"];

    /// A new environment, not yet reset (its generator is `np_random(0)`, see
    /// [`Env::reset_unseeded`](crate::Env::reset_unseeded)).
    pub fn new() -> Self {
        CartPole {
            state: [0.0; 4],
            observation: [0.0; 4],
            np_random: NpRandom::from_seed(0),
            episode: Episode::default(),
            steps_beyond_terminated: None,
            integrator: Integrator::Euler,
        }
    }

    /// `Box(-high, high, float32)` with `high = [4.8, inf, 24°, inf]` in float32.
    pub fn observation_space() -> Space {
        let high = [
            f64::from((X_THRESHOLD * 2.0) as f32),
            f64::INFINITY,
            f64::from((THETA_THRESHOLD_RADIANS * 2.0) as f32),
            f64::INFINITY,
        ];
        Space::Box {
            low: high.iter().map(|h| -h).collect(),
            high: high.to_vec(),
        }
    }

    /// `Discrete(2)`.
    pub fn action_space() -> Space {
        Space::Discrete { n: 2 }
    }

    /// The integrator a step uses.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Sets the integrator, as assigning `env.unwrapped.kinematics_integrator` does.
    pub fn set_integrator(&mut self, integrator: Integrator) {
        self.integrator = integrator;
    }

    /// `reset(seed=seed)`.
    pub fn reset(&mut self, seed: u64) -> &[f32; 4] {
        self.np_random = NpRandom::from_seed(seed);
        self.reset_unseeded()
    }

    /// `reset()`: the next initial state from the current generator.
    pub fn reset_unseeded(&mut self) -> &[f32; 4] {
        for value in &mut self.state {
            *value = self.np_random.uniform(RESET_LOW, RESET_HIGH);
        }
        self.steps_beyond_terminated = None;
        self.episode.start();
        self.observe();
        &self.observation
    }

    /// One step with action 0 (push left) or 1 (push right).
    #[inline]
    pub fn step(&mut self, action: u64) -> Result<Step, EnvError> {
        if action >= 2 {
            return Err(EnvError::ActionOutOfRange {
                id: Self::ID,
                action,
                n: 2,
            });
        }
        self.episode.check_started(Self::ID)?;
        let [mut x, mut x_dot, mut theta, mut theta_dot] = self.state;
        let force = if action == 1 { FORCE_MAG } else { -FORCE_MAG };
        let costheta = theta.cos();
        let sintheta = theta.sin();

        let temp = (force + POLEMASS_LENGTH * (theta_dot * theta_dot) * sintheta) / TOTAL_MASS;
        let thetaacc = (GRAVITY * sintheta - costheta * temp)
            / (LENGTH * (4.0 / 3.0 - MASSPOLE * (costheta * costheta) / TOTAL_MASS));
        let xacc = temp - POLEMASS_LENGTH * thetaacc * costheta / TOTAL_MASS;

        match self.integrator {
            Integrator::Euler => {
                x += TAU * x_dot;
                x_dot += TAU * xacc;
                theta += TAU * theta_dot;
                theta_dot += TAU * thetaacc;
            }
            Integrator::SemiImplicitEuler => {
                x_dot += TAU * xacc;
                x += TAU * x_dot;
                theta_dot += TAU * thetaacc;
                theta += TAU * theta_dot;
            }
        }
        self.state = [x, x_dot, theta, theta_dot];

        // Four comparisons, not a range's `contains`: with a NaN state Gymnasium's comparisons
        // are all false, so it is not terminated.
        #[allow(clippy::manual_range_contains)]
        let terminated = x < -X_THRESHOLD
            || x > X_THRESHOLD
            || theta < -THETA_THRESHOLD_RADIANS
            || theta > THETA_THRESHOLD_RADIANS;
        let reward = if !terminated {
            1.0
        } else if let Some(beyond) = &mut self.steps_beyond_terminated {
            *beyond += 1;
            0.0
        } else {
            // The pole has just fallen.
            self.steps_beyond_terminated = Some(0);
            1.0
        };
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
    pub fn observation(&self) -> &[f32; 4] {
        &self.observation
    }

    /// The state `[x, x_dot, theta, theta_dot]`.
    pub fn state(&self) -> &[f64; 4] {
        &self.state
    }

    /// `env.unwrapped.state = np.array(state)`; the observation follows.
    pub fn set_state(&mut self, state: [f64; 4]) {
        self.state = state;
        self.observe();
    }

    /// The steps since the last reset.
    pub fn elapsed_steps(&self) -> u32 {
        self.episode.elapsed()
    }

    /// `np.array(self.state, dtype=np.float32)`.
    #[inline]
    fn observe(&mut self) {
        self.observation = self.state.map(|v| v as f32);
    }
}

impl_env!(CartPole, |this, action| {
    let action = discrete_action(CartPole::ID, 2, action)?;
    this.step(action)
});
