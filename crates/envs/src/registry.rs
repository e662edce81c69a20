//! The ids this crate knows, what Gymnasium registers for each ([`spec`]: the episode limit and
//! the return it counts as solved), and [`make`], which builds an environment from its id.
//!
//! Invariants: [`IDS`] lists exactly the ids [`make`] accepts and [`SPECS`] describes, in the
//! order of Gymnasium's classic-control registrations that this crate mirrors; a spec's
//! `max_episode_steps` is the one its environment truncates at (a test builds each to check).
//! A spec is known without building its environment.

use crate::acrobot::Acrobot;
use crate::cartpole::CartPole;
use crate::continuous_mountain_car::MountainCarContinuous;
use crate::env::Env;
use crate::error::EnvError;
use crate::mountain_car::MountainCar;
use crate::pendulum::Pendulum;

/// The Gymnasium ids of the environments this crate provides.
pub const IDS: [&str; 5] = [
    CartPole::ID,
    MountainCar::ID,
    Acrobot::ID,
    Pendulum::ID,
    MountainCarContinuous::ID,
];

/// What Gymnasium's registration of an id says (`gymnasium.spec(id)`): `max_episode_steps`,
/// where its `TimeLimit` truncates, and `reward_threshold`, the mean return at which the task
/// counts as solved (none for Pendulum-v1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// The Gymnasium id.
    pub id: &'static str,
    /// The episode limit.
    pub max_episode_steps: u32,
    /// The solved return, if the registration gives one.
    pub reward_threshold: Option<f64>,
}

/// The registrations of [`IDS`], in their order (Gymnasium 1.x's `gymnasium/envs/__init__.py`).
pub const SPECS: [Spec; 5] = [
    Spec {
        id: CartPole::ID,
        max_episode_steps: CartPole::MAX_EPISODE_STEPS,
        reward_threshold: Some(475.0),
    },
    Spec {
        id: MountainCar::ID,
        max_episode_steps: MountainCar::MAX_EPISODE_STEPS,
        reward_threshold: Some(-110.0),
    },
    Spec {
        id: Acrobot::ID,
        max_episode_steps: Acrobot::MAX_EPISODE_STEPS,
        reward_threshold: Some(-100.0),
    },
    Spec {
        id: Pendulum::ID,
        max_episode_steps: Pendulum::MAX_EPISODE_STEPS,
        reward_threshold: None,
    },
    Spec {
        id: MountainCarContinuous::ID,
        max_episode_steps: MountainCarContinuous::MAX_EPISODE_STEPS,
        reward_threshold: Some(90.0),
    },
];

/// `gymnasium.spec(id)` for one of [`IDS`], without building the environment; another id is
/// [`EnvError::UnknownId`], as in [`make`].
pub fn spec(id: &str) -> Result<&'static Spec, EnvError> {
    SPECS
        .iter()
        .find(|s| s.id == id)
        .ok_or_else(|| EnvError::UnknownId {
            id: id.to_string(),
            known: &IDS,
        })
}

/// `gymnasium.make(id)`: a new environment of the id (not yet reset), behind [`Env`]. An id
/// that is not one of [`IDS`] (ids are matched exactly, as Gymnasium matches them) is
/// [`EnvError::UnknownId`], whose message lists the known ids.
pub fn make(id: &str) -> Result<Box<dyn Env>, EnvError> {
    Ok(match id {
        CartPole::ID => Box::new(CartPole::new()),
        MountainCar::ID => Box::new(MountainCar::new()),
        Acrobot::ID => Box::new(Acrobot::new()),
        Pendulum::ID => Box::new(Pendulum::new()),
        MountainCarContinuous::ID => Box::new(MountainCarContinuous::new()),
        _ => {
            return Err(EnvError::UnknownId {
                id: id.to_string(),
                known: &IDS,
            });
        }
    })
}
