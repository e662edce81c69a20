//! The ids this crate knows and [`make`], which builds an environment from its id.
//!
//! Invariant: [`IDS`] lists exactly the ids [`make`] accepts, in the order of Gymnasium's
//! classic-control registrations that this crate mirrors.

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
