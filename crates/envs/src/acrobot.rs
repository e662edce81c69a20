//! Acrobot-v1: Gymnasium's `AcrobotEnv` (`gymnasium/envs/classic_control/acrobot.py`, the "book"
//! dynamics, no torque noise) under `make`'s `TimeLimit` of 500 steps.
//!
//! The state `[theta1, theta2, dtheta1, dtheta2]`: after a reset it is float32 (Gymnasium draws
//! `uniform(-0.1, 0.1, size=(4,))` and casts it with `.astype(np.float32)`), after a step float64
//! (the output of `rk4`). [`Acrobot::state`] widens the float32 values exactly. The observation
//! is `[cos theta1, sin theta1, cos theta2, sin theta2, dtheta1, dtheta2]` in float32; its
//! cosines and sines are numpy's of the state's dtype: after a step, of float64 (libm's, as
//! `f64::cos`/`sin`), after a reset, of float32, which numpy computes with its own SIMD polynomial
//! on CPUs with FMA ([`numpy_cos_f32`]).
//!
//! A step appends the torque (-1.0, 0.0 or +1) to the state (as float64), integrates
//! `_dsdt` over `[0, 0.2]` with one classic Runge-Kutta step (`rk4`, numpy's elementwise array
//! arithmetic, which is the scalar arithmetic element by element), wraps both angles into
//! [-π, π] by whole turns (`wrap`, a loop: a state far outside takes several turns) and bounds
//! the velocities to ±4π and ±9π (`bound`, Python's `min(max(x, m), M)`). Terminated when the tip
//! is above the bar, `-cos(theta1) - cos(theta2 + theta1) > 1.0`; the reward is -1.0, or 0.0 on a
//! terminated step. `x ** 2` of a numpy float64 is libm's `pow` ([`pow`]), not `x * x`.
//!
//! Invariant: `step` allocates nothing.

use std::f64::consts::PI;

use crate::env::{Episode, Step, discrete_action, impl_env};
use crate::error::EnvError;
use crate::numeric::{numpy_cos_f32, numpy_sin_f32, pow, py_max, py_min};
use crate::seeding::NpRandom;
use crate::space::Space;

const DT: f64 = 0.2;
const LINK_LENGTH_1: f64 = 1.0;
const LINK_MASS_1: f64 = 1.0;
const LINK_MASS_2: f64 = 1.0;
const LINK_COM_POS_1: f64 = 0.5;
const LINK_COM_POS_2: f64 = 0.5;
const LINK_MOI: f64 = 1.0;
/// `LINK_COM_POS_1**2`, `LINK_COM_POS_2**2`, `LINK_LENGTH_1**2`: exact squares.
const LINK_COM_POS_1_SQ: f64 = 0.25;
const LINK_COM_POS_2_SQ: f64 = 0.25;
const LINK_LENGTH_1_SQ: f64 = 1.0;
const MAX_VEL_1: f64 = 4.0 * PI;
const MAX_VEL_2: f64 = 9.0 * PI;
/// Gymnasium's `AVAIL_TORQUE = [-1.0, 0.0, +1]` (the last a Python int; the same value once
/// appended to the float64 state).
const AVAIL_TORQUE: [f64; 3] = [-1.0, 0.0, 1.0];

/// Acrobot-v1, as `gymnasium.make("Acrobot-v1")`.
#[derive(Clone, Debug)]
pub struct Acrobot {
    state: [f64; 4],
    observation: [f32; 6],
    np_random: NpRandom,
    episode: Episode,
}

impl Default for Acrobot {
    fn default() -> Self {
        Acrobot::new()
    }
}

impl Acrobot {
    /// The Gymnasium id.
    pub const ID: &'static str = "Acrobot-v1";
    /// `max_episode_steps` of the id's registration.
    pub const MAX_EPISODE_STEPS: u32 = 500;
    /// The observation's values, as Gymnasium's documentation names them.
    pub const FEATURE_NAMES: [&'static str; 6] = [
        "cosine of theta1",
        "sine of theta1",
        "cosine of theta2",
        "sine of theta2",
        "angular velocity of theta1",
        "angular velocity of theta2",
    ];
    /// Actions 0, 1, 2: the torque on the actuated joint.
    pub const ACTION_NAMES: [&'static str; 3] = ["torque -1", "torque 0", "torque +1"];

    /// A new environment, not yet reset (its generator is `np_random(0)`).
    pub fn new() -> Self {
        Acrobot {
            state: [0.0; 4],
            observation: [0.0; 6],
            np_random: NpRandom::from_seed(0),
            episode: Episode::default(),
        }
    }

    /// `Box(-high, high, float32)` with `high = [1, 1, 1, 1, 4π, 9π]` in float32.
    pub fn observation_space() -> Space {
        let high = [
            1.0,
            1.0,
            1.0,
            1.0,
            f64::from(MAX_VEL_1 as f32),
            f64::from(MAX_VEL_2 as f32),
        ];
        Space::Box {
            low: high.iter().map(|h| -h).collect(),
            high: high.to_vec(),
        }
    }

    /// `Discrete(3)`.
    pub fn action_space() -> Space {
        Space::Discrete { n: 3 }
    }

    /// `reset(seed=seed)`.
    pub fn reset(&mut self, seed: u64) -> &[f32; 6] {
        self.np_random = NpRandom::from_seed(seed);
        self.reset_unseeded()
    }

    /// `reset()`: the next initial state from the current generator.
    pub fn reset_unseeded(&mut self) -> &[f32; 6] {
        let mut state = [0.0f32; 4];
        for value in &mut state {
            *value = self.np_random.uniform(-0.1, 0.1) as f32;
        }
        self.state = state.map(f64::from);
        // The state is float32 here, so numpy's float32 cosine and sine.
        self.observation = [
            numpy_cos_f32(state[0]),
            numpy_sin_f32(state[0]),
            numpy_cos_f32(state[1]),
            numpy_sin_f32(state[1]),
            state[2],
            state[3],
        ];
        self.episode.start();
        &self.observation
    }

    /// One step with action 0, 1 or 2 (torque -1, 0, +1).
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
        let torque = AVAIL_TORQUE[action as usize];
        let [theta1, theta2, dtheta1, dtheta2] = rk4(self.state, torque);
        self.state = [
            wrap(theta1, -PI, PI),
            wrap(theta2, -PI, PI),
            bound(dtheta1, -MAX_VEL_1, MAX_VEL_1),
            bound(dtheta2, -MAX_VEL_2, MAX_VEL_2),
        ];
        let terminated = self.terminal();
        let reward = if terminated { 0.0 } else { -1.0 };
        let truncated = self.episode.count_step(Self::MAX_EPISODE_STEPS);
        self.observe();
        Ok(Step {
            reward,
            terminated,
            truncated,
        })
    }

    /// The current observation.
    #[inline]
    pub fn observation(&self) -> &[f32; 6] {
        &self.observation
    }

    /// The state `[theta1, theta2, dtheta1, dtheta2]`.
    pub fn state(&self) -> &[f64; 4] {
        &self.state
    }

    /// `env.unwrapped.state = np.array(state)`: a float64 state; the observation follows, as
    /// `_get_ob` would compute it.
    pub fn set_state(&mut self, state: [f64; 4]) {
        self.state = state;
        self.observe();
    }

    /// The steps since the last reset.
    pub fn elapsed_steps(&self) -> u32 {
        self.episode.elapsed()
    }

    /// `_terminal`: `-cos(s[0]) - cos(s[1] + s[0]) > 1.0`.
    fn terminal(&self) -> bool {
        let s = &self.state;
        -s[0].cos() - (s[1] + s[0]).cos() > 1.0
    }

    /// `_get_ob` of a float64 state.
    #[inline]
    fn observe(&mut self) {
        let s = &self.state;
        self.observation = [
            s[0].cos() as f32,
            s[0].sin() as f32,
            s[1].cos() as f32,
            s[1].sin() as f32,
            s[2] as f32,
            s[3] as f32,
        ];
    }
}

/// `_dsdt` of the augmented state `[theta1, theta2, dtheta1, dtheta2, torque]` ("book"
/// dynamics), operation by operation in Python's order; the torque's derivative is 0.
#[inline]
fn dsdt(s: [f64; 5]) -> [f64; 5] {
    let m1 = LINK_MASS_1;
    let m2 = LINK_MASS_2;
    let l1 = LINK_LENGTH_1;
    let lc1 = LINK_COM_POS_1;
    let lc2 = LINK_COM_POS_2;
    let i1 = LINK_MOI;
    let i2 = LINK_MOI;
    let g = 9.8;
    let [theta1, theta2, dtheta1, dtheta2, a] = s;
    // `lc1**2` and the like: Python floats squared exactly (the tests check libm agrees).
    let (lc1_sq, lc2_sq, l1_sq) = (LINK_COM_POS_1_SQ, LINK_COM_POS_2_SQ, LINK_LENGTH_1_SQ);
    let cos_theta2 = theta2.cos();
    let sin_theta2 = theta2.sin();
    let d1 = m1 * lc1_sq + m2 * (l1_sq + lc2_sq + 2.0 * l1 * lc2 * cos_theta2) + i1 + i2;
    let d2 = m2 * (lc2_sq + l1 * lc2 * cos_theta2) + i2;
    let phi2 = m2 * lc2 * g * (theta1 + theta2 - PI / 2.0).cos();
    let phi1 = -m2 * l1 * lc2 * pow(dtheta2, 2.0) * sin_theta2
        - 2.0 * m2 * l1 * lc2 * dtheta2 * dtheta1 * sin_theta2
        + (m1 * lc1 + m2 * l1) * g * (theta1 - PI / 2.0).cos()
        + phi2;
    let ddtheta2 = (a + d2 / d1 * phi1 - m2 * l1 * lc2 * pow(dtheta1, 2.0) * sin_theta2 - phi2)
        / (m2 * lc2_sq + i2 - pow(d2, 2.0) / d1);
    let ddtheta1 = -(d2 * ddtheta2 + phi1) / d1;
    [dtheta1, dtheta2, ddtheta1, ddtheta2, 0.0]
}

/// `rk4(self._dsdt, np.append(state, torque), [0, dt])[:4]`: one classic Runge-Kutta step of
/// length `dt`, each array operation of Gymnasium's done element by element in the same order.
#[inline]
fn rk4(state: [f64; 4], torque: f64) -> [f64; 4] {
    let y0 = [state[0], state[1], state[2], state[3], torque];
    // `dt = t[1] - t[0]` with `t = [0, self.dt]`.
    let dt = DT - 0.0;
    let dt2 = dt / 2.0;
    let along = |k: &[f64; 5], h: f64| -> [f64; 5] { std::array::from_fn(|j| y0[j] + h * k[j]) };
    let k1 = dsdt(y0);
    let k2 = dsdt(along(&k1, dt2));
    let k3 = dsdt(along(&k2, dt2));
    let k4 = dsdt(along(&k3, dt));
    let sixth = dt / 6.0;
    // `y0 + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)`.
    std::array::from_fn(|j| y0[j] + sixth * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]))
}

/// Gymnasium's `wrap(x, m, M)`: whole turns of `M - m` added or taken until `m <= x <= M`.
///
/// A turn at a time, as Gymnasium's loop, so that the rounding is the same. Where a turn no
/// longer changes `x` (|x| beyond about 2^53, or infinite: only a state set by hand gets there),
/// Gymnasium's loop never ends; this one stops and returns `x`.
#[inline]
fn wrap(mut x: f64, m: f64, big_m: f64) -> f64 {
    let diff = big_m - m;
    while x > big_m {
        let turned = x - diff;
        if turned == x {
            return x;
        }
        x = turned;
    }
    while x < m {
        let turned = x + diff;
        if turned == x {
            return x;
        }
        x = turned;
    }
    x
}

/// Gymnasium's `bound(x, m, M)`: `min(max(x, m), M)` with Python's builtins.
#[inline]
fn bound(x: f64, m: f64, big_m: f64) -> f64 {
    py_min(py_max(x, m), big_m)
}

impl_env!(Acrobot, |this, action| {
    let action = discrete_action(Acrobot::ID, 3, action)?;
    this.step(action)
});

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_squared_constants_are_pythons_squares() {
        assert_eq!(pow(LINK_COM_POS_1, 2.0), LINK_COM_POS_1_SQ);
        assert_eq!(pow(LINK_COM_POS_2, 2.0), LINK_COM_POS_2_SQ);
        assert_eq!(pow(LINK_LENGTH_1, 2.0), LINK_LENGTH_1_SQ);
    }

    #[test]
    fn wrap_turns_until_inside_and_never_hangs() {
        assert_eq!(wrap(3.0 * PI, -PI, PI), 3.0 * PI - 2.0 * PI);
        assert_eq!(wrap(-7.0, -PI, PI), -7.0 + 2.0 * PI);
        assert_eq!(wrap(-10.0, -PI, PI), -10.0 + 2.0 * PI + 2.0 * PI);
        assert_eq!(wrap(f64::INFINITY, -PI, PI), f64::INFINITY);
        assert_eq!(wrap(-1e300, -PI, PI), -1e300);
        assert!(wrap(f64::NAN, -PI, PI).is_nan());
    }
}
