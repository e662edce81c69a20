//! The [`Env`] trait every environment implements, [`Step`], what a step returns besides the
//! observation, and the episode bookkeeping of the wrappers `gymnasium.make` adds.
//!
//! `gymnasium.make(id)` wraps an environment in `PassiveEnvChecker` (checks only, no values
//! changed), `OrderEnforcing` (a step before the first reset is an error: here
//! [`EnvError::ResetNeeded`]) and `TimeLimit` (`truncated` once the steps since the last reset
//! reach the id's `max_episode_steps`). This crate's environments are the made ones: the
//! wrappers' behaviour is part of each, through [`Episode`].
//!
//! Stepping after `terminated` or `truncated` is allowed, as in Gymnasium: the dynamics go on from
//! the state reached, `TimeLimit` keeps counting (so `truncated` stays true past the limit), and
//! each environment's own rules apply (CartPole gives 0.0 for every terminated step after the
//! first, as its `steps_beyond_terminated` says).

use crate::error::EnvError;
use crate::space::{Action, Space};

/// What a step returns besides the observation (which [`Env::observation`] lends).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The reward, the f64 Gymnasium returns (a Python float, or a numpy float64 for Pendulum).
    pub reward: f64,
    /// The environment reached a terminal state (Gymnasium's `terminated`).
    pub terminated: bool,
    /// The time limit was reached: the steps since the last reset are at least the id's
    /// `max_episode_steps` (Gymnasium's `truncated`, from its `TimeLimit` wrapper).
    pub truncated: bool,
}

/// A Gymnasium environment as `gymnasium.make(id)` returns it, behind one interface.
///
/// The environments' own types ([`CartPole`](crate::CartPole), ...) have the same methods with
/// typed arguments and fixed-size arrays, for static dispatch in hot loops.
pub trait Env: Send + Sync {
    /// The Gymnasium id, e.g. `"CartPole-v1"`.
    fn id(&self) -> &'static str;
    /// The observation space (Gymnasium's `observation_space`).
    fn observation_space(&self) -> Space;
    /// The action space (Gymnasium's `action_space`).
    fn action_space(&self) -> Space;
    /// One name per observation value, in order, as Gymnasium's documentation names them.
    fn feature_names(&self) -> &'static [&'static str];
    /// For a discrete action space, one name per action; for a box, one per dimension.
    fn action_names(&self) -> &'static [&'static str];
    /// The id's `max_episode_steps`, where `TimeLimit` truncates.
    fn max_episode_steps(&self) -> u32;
    /// `reset(seed=seed)`: a new generator `np_random(seed)`, the initial state drawn from it,
    /// the time limit's count at zero. Returns the observation.
    fn reset(&mut self, seed: u64) -> &[f32];
    /// `reset()` with no seed: the initial state drawn from the generator the last seeded reset
    /// made, where the previous draws left it. Gymnasium seeds a never-seeded environment from
    /// the operating system's entropy; here a new environment's generator is `np_random(0)`, so
    /// that every run is reproducible.
    fn reset_unseeded(&mut self) -> &[f32];
    /// One step. An action outside the action space (a discrete action `>= n`, a continuous one
    /// of the wrong length or NaN, or one of the wrong kind) and a step before the first reset
    /// are errors, and leave the environment as it was.
    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError>;
    /// The current observation, as float32 (all zeros before the first reset).
    fn observation(&self) -> &[f32];
    /// The internal state, `env.unwrapped.state`, widened to f64 where Gymnasium keeps it as
    /// float32 (Acrobot after a reset, MountainCarContinuous after a step).
    fn state(&self) -> &[f64];
    /// `env.unwrapped.state = np.array(state, dtype=np.float64)`: the next step starts from this
    /// state. The observation is recomputed from it as Gymnasium's next observation would be;
    /// the time limit's count and the environment's other bookkeeping are left alone, as they
    /// are in Gymnasium.
    fn set_state(&mut self, state: &[f64]) -> Result<(), EnvError>;
    /// The steps since the last reset (`TimeLimit`'s `_elapsed_steps`).
    fn elapsed_steps(&self) -> u32;
    /// A copy of this environment, state and generator included, behind a new box (what
    /// `Clone` would give, for a `Box<dyn Env>`).
    fn clone_box(&self) -> Box<dyn Env>;
}

impl Clone for Box<dyn Env> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// The bookkeeping of `OrderEnforcing` and `TimeLimit`: whether a reset has happened, and the
/// steps since the last one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Episode {
    started: bool,
    elapsed: u32,
}

impl Episode {
    /// A reset: the count starts again.
    pub(crate) fn start(&mut self) {
        self.started = true;
        self.elapsed = 0;
    }

    /// `OrderEnforcing`: refuses a step before the first reset.
    #[inline]
    pub(crate) fn check_started(&self, id: &'static str) -> Result<(), EnvError> {
        if self.started {
            Ok(())
        } else {
            Err(EnvError::ResetNeeded { id })
        }
    }

    /// `TimeLimit` after a step: counts it and says whether the episode is truncated. The count
    /// saturates, far past any limit.
    #[inline]
    pub(crate) fn count_step(&mut self, max_episode_steps: u32) -> bool {
        self.elapsed = self.elapsed.saturating_add(1);
        self.elapsed >= max_episode_steps
    }

    pub(crate) fn elapsed(&self) -> u32 {
        self.elapsed
    }
}

/// The discrete action of `action` for an environment with `n` actions.
#[inline]
pub(crate) fn discrete_action(
    id: &'static str,
    n: u64,
    action: Action<'_>,
) -> Result<u64, EnvError> {
    match action {
        Action::Discrete(a) if a < n => Ok(a),
        Action::Discrete(a) => Err(EnvError::ActionOutOfRange { id, action: a, n }),
        Action::Continuous(_) => Err(EnvError::ActionKind {
            id,
            expected: "discrete",
            given: action.kind(),
        }),
    }
}

/// The one value of `action` for an environment with a one-dimensional box, rounded to float32
/// (see [`Action`]).
#[inline]
pub(crate) fn continuous_action(id: &'static str, action: Action<'_>) -> Result<f32, EnvError> {
    match action {
        Action::Continuous(&[value]) => float32_action(id, value),
        Action::Continuous(values) => Err(EnvError::ActionLength {
            id,
            expected: 1,
            given: values.len(),
        }),
        Action::Discrete(_) => Err(EnvError::ActionKind {
            id,
            expected: "continuous",
            given: action.kind(),
        }),
    }
}

/// A continuous action value as Gymnasium's float32 action array holds it; NaN refused.
#[inline]
pub(crate) fn float32_action(id: &'static str, value: f64) -> Result<f32, EnvError> {
    if value.is_nan() {
        return Err(EnvError::NanAction { id });
    }
    Ok(value as f32)
}

/// The state of `values` for an environment whose state has `N` values.
pub(crate) fn state_array<const N: usize>(
    id: &'static str,
    values: &[f64],
) -> Result<[f64; N], EnvError> {
    values.try_into().map_err(|_| EnvError::StateLength {
        id,
        expected: N,
        given: values.len(),
    })
}

/// Implements [`Env`] for an environment type by delegating to its inherent methods of the same
/// names; `step` converts the [`Action`] with the given expression (`$this` is the environment,
/// `$action` the action).
macro_rules! impl_env {
    ($env:ident, |$this:ident, $action:ident| $step:expr) => {
        impl $crate::env::Env for $env {
            fn id(&self) -> &'static str {
                $env::ID
            }
            fn observation_space(&self) -> $crate::space::Space {
                $env::observation_space()
            }
            fn action_space(&self) -> $crate::space::Space {
                $env::action_space()
            }
            fn feature_names(&self) -> &'static [&'static str] {
                &$env::FEATURE_NAMES
            }
            fn action_names(&self) -> &'static [&'static str] {
                &$env::ACTION_NAMES
            }
            fn max_episode_steps(&self) -> u32 {
                $env::MAX_EPISODE_STEPS
            }
            fn reset(&mut self, seed: u64) -> &[f32] {
                $env::reset(self, seed)
            }
            fn reset_unseeded(&mut self) -> &[f32] {
                $env::reset_unseeded(self)
            }
            fn step(
                &mut self,
                action: $crate::space::Action<'_>,
            ) -> Result<$crate::env::Step, $crate::error::EnvError> {
                let $this = self;
                let $action = action;
                $step
            }
            fn observation(&self) -> &[f32] {
                $env::observation(self)
            }
            fn state(&self) -> &[f64] {
                $env::state(self)
            }
            fn set_state(&mut self, state: &[f64]) -> Result<(), $crate::error::EnvError> {
                let state = $crate::env::state_array($env::ID, state)?;
                $env::set_state(self, state);
                Ok(())
            }
            fn elapsed_steps(&self) -> u32 {
                $env::elapsed_steps(self)
            }
            fn clone_box(&self) -> Box<dyn $crate::env::Env> {
                Box::new(self.clone())
            }
        }
    };
}
pub(crate) use impl_env;
