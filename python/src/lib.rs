//! `gnprl._gnprl`, the extension module of the `gnprl` Python package: thin bindings over the
//! `gnprl` and `khepera` libraries. The Python side (`python/gnprl/`) wraps these in a
//! `gymnasium.Env`, a `gymnasium.vector.VectorEnv` and plain functions.
//!
//! * [`env`] — [`env::Simulator`] (one robot) and [`env::VecSimulator`] (many, stepped in one
//!   call): wheel speeds in, readings, Eq. 1's reward and what the environment's `info` carries
//!   out, with fault schedules. The simulation is `khepera::World`'s and the reward
//!   `gnprl::reward`'s; nothing of either is restated here.
//! * [`library`] — loading a program, `gnprl test`'s rows, a training run (the GIL released), and
//!   the reference the tests compare the environment with (`gnprl::WallTask` driven with
//!   the same wheel speeds).
//!
//! * [`gym`] — Gymnasium's environments: training on a native one (`gnprl_gym::train`, the
//!   GIL released), a trained program as a policy ([`gym::GymPolicy`]), fault schedules.
//!
//! * [`stats`] — `gnprl-stats`' Mann-Whitney test, Holm's adjustment and A12 with its interval,
//!   for studies written in Python (`gnprl.study`).
//!
//! * [`progress`] — [`progress::Bridge`], a training run's progress callback and Ctrl-C while
//!   the GIL is released (both `train`s use it).
//!
//! Errors never cross the boundary as panics: bad input is a `ValueError` (or `TypeError`) whose
//! message starts with the argument's name, failures of the machine are `RuntimeError`/`OSError`,
//! an interrupted training run is `KeyboardInterrupt`. The functions validate their input before
//! calling library code that would panic on it (a simulator configuration, a sensor index).

use pyo3::prelude::*;

pub mod env;
pub mod errors;
pub mod gym;
pub mod library;
pub mod progress;
pub mod stats;

/// The module `gnprl._gnprl`.
#[pymodule]
fn _gnprl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("SENSOR_COUNT", khepera::SENSOR_COUNT)?;
    m.add("MAX_READING", khepera::MAX_READING)?;
    m.add("MAX_WHEEL_SPEED", khepera::MAX_WHEEL_SPEED)?;
    m.add(
        "CONTROL_PERIOD",
        khepera::SimConfig::default().control_period,
    )?;
    m.add("PAPER_FAULT_ORDER", gnprl::PAPER_FAULT_ORDER.to_vec())?;
    m.add("MIRROR", gnprl::MIRROR.to_vec())?;
    m.add(
        "BUILTIN_ARENAS",
        khepera::Arena::builtin_names()
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>(),
    )?;
    m.add_class::<env::Simulator>()?;
    m.add_class::<env::VecSimulator>()?;
    m.add_function(wrap_pyfunction!(env::parse_faults, m)?)?;
    m.add_function(wrap_pyfunction!(library::load_program, m)?)?;
    m.add_function(wrap_pyfunction!(library::test, m)?)?;
    m.add_function(wrap_pyfunction!(library::train, m)?)?;
    m.add_function(wrap_pyfunction!(library::wall_task_rewards, m)?)?;
    m.add_function(wrap_pyfunction!(library::speed_term, m)?)?;
    m.add_class::<gym::GymPolicy>()?;
    m.add_class::<gym::GymFaults>()?;
    m.add_function(wrap_pyfunction!(gym::gym_environments, m)?)?;
    m.add_function(wrap_pyfunction!(gym::gym_layout, m)?)?;
    m.add_function(wrap_pyfunction!(gym::gym_schedule, m)?)?;
    m.add_function(wrap_pyfunction!(gym::gym_train, m)?)?;
    m.add_function(wrap_pyfunction!(gym::gym_rollout, m)?)?;
    m.add_function(wrap_pyfunction!(gym::gym_play, m)?)?;
    m.add_function(wrap_pyfunction!(gym::external::gym_train_external, m)?)?;
    m.add_class::<gym::native_env::GymNativeEnv>()?;
    m.add_function(wrap_pyfunction!(stats::mann_whitney_greater, m)?)?;
    m.add_function(wrap_pyfunction!(stats::holm, m)?)?;
    m.add_function(wrap_pyfunction!(stats::a12, m)?)?;
    m.add_function(wrap_pyfunction!(stats::a12_interval, m)?)?;
    m.add_function(wrap_pyfunction!(gym::gym_native_layout, m)?)?;
    m.add_function(wrap_pyfunction!(gym::external::gym_external_layout, m)?)?;
    m.add_function(wrap_pyfunction!(gym::external::gym_check_space, m)?)?;
    m.add_function(wrap_pyfunction!(gym::external::gym_external_config, m)?)?;
    m.add_function(wrap_pyfunction!(gym::external::gym_claim, m)?)?;
    m.add_function(wrap_pyfunction!(gym::external::gym_unbounded, m)?)?;
    m.add_class::<gym::external::GymRangeMeter>()?;
    Ok(())
}
