//! One of the native environments stepped from Python (`GymNativeEnv`), for the study's peers.

use crate::errors::bad;
use pyo3::prelude::*;

/// One of the native environments (`gnprl_envs`), stepped from Python: what `gnprl.study`
/// trains the peers on, so that every method meets the same dynamics at the native copy's cost
/// (each equal to `gymnasium.make(id)`'s bit for bit). Observations are float32 numpy arrays,
/// as Gymnasium's.
#[pyclass(module = "gnprl._gnprl")]
pub struct GymNativeEnv {
    env: Box<dyn gnprl_envs::Env>,
    discrete: bool,
    scratch: Vec<f64>,
}

#[pymethods]
impl GymNativeEnv {
    #[new]
    fn new(env: &str) -> PyResult<Self> {
        let env = gnprl_envs::make(env).map_err(|e| bad("env", e))?;
        let discrete = env.action_space().is_discrete();
        Ok(GymNativeEnv {
            env,
            discrete,
            scratch: Vec::new(),
        })
    }

    /// `gymnasium.make(id).reset(seed=seed)`'s observation.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> Bound<'py, numpy::PyArray1<f32>> {
        numpy::PyArray1::from_slice(py, self.env.reset(seed))
    }

    /// One step: `(observation, reward, terminated, truncated)`; an action outside the action
    /// space or a step before the first reset is a `ValueError`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, numpy::PyArray1<f32>>, f64, bool, bool)> {
        let step = if self.discrete {
            let a: u64 = action.extract().map_err(|e| bad("action", e))?;
            self.env.step(gnprl_envs::Action::Discrete(a))
        } else {
            self.scratch = action.extract().map_err(|e| bad("action", e))?;
            self.env.step(gnprl_envs::Action::Continuous(&self.scratch))
        }
        .map_err(|e| bad("action", e))?;
        Ok((
            numpy::PyArray1::from_slice(py, self.env.observation()),
            step.reward,
            step.terminated,
            step.truncated,
        ))
    }
}
