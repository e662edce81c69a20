//! A run whose environments Python steps (`GymEvolution`, over `gnprl_gym::Evolution`), with
//! what `gnprl/_external.py` asks before it: whether a space's declared sizes can be held
//! (`gym_check_space`), the layout of an environment gnprl does not simulate
//! (`gym_external_layout`) and its resolved configuration (`gym_external_config`).

use super::{EvolveArguments, GymPolicy, action_object, from_gym};
use crate::errors::bad;
use gnprl_gym::{
    ActionSpace, Declared, Evolution, GymConfig, Layout, ObservationSpace, Policy, SlotStatus,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Whether gnprl can hold a space that declares these sizes, before anything is made from it
/// (`gnprl_gym::check_declared`): `kind` is "box" (`size` values in all), "discrete"
/// (`Discrete(size)`) or "multi_discrete" (`size` entries from `smallest` to `largest`
/// values); a ValueError naming the space and the limit otherwise.
#[pyfunction]
#[pyo3(signature = (env, action, kind, size, smallest = 0, largest = 0))]
pub fn gym_check_space(
    env: &str,
    action: bool,
    kind: &str,
    size: u64,
    smallest: u64,
    largest: u64,
) -> PyResult<()> {
    let declared = match kind {
        "box" => Declared::Box { dimensions: size },
        "discrete" => Declared::Discrete { n: size },
        "multi_discrete" => Declared::MultiDiscrete {
            dimensions: size,
            smallest,
            largest,
        },
        other => return Err(bad("env", format!("space kind {other:?}"))),
    };
    gnprl_gym::check_declared(env, action, declared).map_err(|e| from_gym("env", e))
}

/// Which features of a `Box` whose bounds are `low`, `high` are unbounded, so that their
/// ranges are measured on rollouts (`gnprl_gym::is_unbounded`, the native task's rule).
#[pyfunction]
pub fn gym_unbounded(low: Vec<f64>, high: Vec<f64>) -> Vec<bool> {
    low.iter()
        .zip(&high)
        .map(|(&lo, &hi)| gnprl_gym::is_unbounded(lo, hi))
        .collect()
}

/// The native task's measurement of unbounded features' ranges (`gnprl_gym::RangeMeter`), fed
/// the observations of rollouts that Python steps.
#[pyclass(module = "gnprl._gnprl")]
pub struct GymRangeMeter(gnprl_gym::RangeMeter);

#[pymethods]
impl GymRangeMeter {
    #[new]
    fn new(features: usize) -> GymRangeMeter {
        GymRangeMeter(gnprl_gym::RangeMeter::new(features))
    }

    /// Takes in one observation (a flat list of floats).
    fn see(&mut self, observation: Vec<f64>) {
        self.0.see(observation);
    }

    /// Each feature's `(smallest, largest)` seen; `(0, 1)` for one never finite.
    fn ranges(&self) -> Vec<(f64, f64)> {
        self.0.ranges()
    }
}

/// Claims `dir` for the external run of `config_toml` by the one rule of every trainer
/// (`gnprl_gym::claim_external`): True to resume the run it holds, False for a new run; a
/// ValueError when it holds a run and `resume` is False, or a run of another configuration.
#[pyfunction]
pub fn gym_claim(dir: PathBuf, config_toml: &str, resume: bool) -> PyResult<bool> {
    let config = GymConfig::from_toml(config_toml, "config").map_err(|e| from_gym("config", e))?;
    gnprl_gym::claim_external(&dir, &config, resume).map_err(|e| from_gym("checkpoint_dir", e))
}

/// The layout of an environment outside gnprl from its spaces, as JSON: the observation is
/// `("box", names, low, high, measured)` or `("discrete", n)`, the action `("discrete", n)`,
/// `("multi_discrete", nvec)` or `("box", low, high)`.
#[pyfunction]
pub fn gym_external_layout(
    env: &str,
    observation: Bound<'_, PyAny>,
    action: Bound<'_, PyAny>,
    thresholds: u32,
    action_grid: u32,
) -> PyResult<String> {
    let kind: String = observation.get_item(0)?.extract()?;
    let observation = match kind.as_str() {
        "box" => ObservationSpace::Box {
            names: observation.get_item(1)?.extract()?,
            low: observation.get_item(2)?.extract()?,
            high: observation.get_item(3)?.extract()?,
            measured: observation.get_item(4)?.extract()?,
        },
        "discrete" => ObservationSpace::Discrete {
            n: observation.get_item(1)?.extract()?,
        },
        other => return Err(bad("env", format!("observation kind {other:?}"))),
    };
    let kind: String = action.get_item(0)?.extract()?;
    let action = match kind.as_str() {
        "discrete" => ActionSpace::Discrete {
            n: action.get_item(1)?.extract()?,
        },
        "multi_discrete" => ActionSpace::MultiDiscrete {
            nvec: action.get_item(1)?.extract()?,
        },
        "box" => ActionSpace::Box {
            low: action.get_item(1)?.extract()?,
            high: action.get_item(2)?.extract()?,
        },
        other => return Err(bad("env", format!("action kind {other:?}"))),
    };
    let layout = Layout::external(env, observation, action, thresholds, action_grid)
        .map_err(|e| from_gym("env", e))?;
    Ok(serde_json::to_string(&layout).expect("a layout serialises"))
}

/// The configuration of an external run, as TOML: the defaults for an environment of
/// `max_steps` steps named `env`, with the arguments given and the keys of `keys_toml`.
#[pyfunction]
#[pyo3(signature = (env, subnodes, max_steps, solved, population, generations, episodes, seed, stop_at, keys_toml))]
#[allow(clippy::too_many_arguments)]
pub fn gym_external_config(
    env: &str,
    subnodes: &str,
    max_steps: u32,
    solved: Option<f64>,
    population: Option<u32>,
    generations: Option<u32>,
    episodes: Option<u32>,
    seed: u64,
    stop_at: Option<f64>,
    keys_toml: Option<&str>,
) -> PyResult<String> {
    let subnodes: gnp::Subnodes = subnodes.parse().map_err(|e| bad("subnodes", e))?;
    let config = EvolveArguments {
        population,
        generations,
        episodes,
        seed,
        stop_at,
        keys_toml,
    }
    .apply(GymConfig::external(env, subnodes, max_steps, solved))?;
    Ok(config.to_toml())
}

/// A training run whose environments Python steps (`gnprl_gym::Evolution`), with its files.
#[pyclass(module = "gnprl._gnprl")]
pub struct GymEvolution {
    evolution: Evolution,
    config: GymConfig,
}

/// A slot's status after a step, for Python: `("continue", None)`, `("next", seed)` or
/// `("finished", None)`.
fn status(status: SlotStatus) -> (&'static str, Option<u64>) {
    match status {
        SlotStatus::Continue => ("continue", None),
        SlotStatus::NextEpisode(seed) => ("next", Some(seed)),
        SlotStatus::Finished => ("finished", None),
    }
}

#[pymethods]
impl GymEvolution {
    /// A run of `config_toml` (an external run's configuration) over `layout_json` with `slots`
    /// environments; with `resume_dir`, continued from the checkpoint there if it has one.
    #[new]
    #[pyo3(signature = (config_toml, layout_json, slots, resume_dir=None))]
    fn new(
        config_toml: &str,
        layout_json: &str,
        slots: usize,
        resume_dir: Option<PathBuf>,
    ) -> PyResult<GymEvolution> {
        let config =
            GymConfig::from_toml(config_toml, "config").map_err(|e| from_gym("config", e))?;
        let layout: Layout = serde_json::from_str(layout_json).map_err(|e| bad("layout", e))?;
        layout.validate().map_err(|e| from_gym("layout", e))?;
        let scale = config.task.reward_scale;
        if let Some(dir) = resume_dir
            && let Some(evolution) =
                gnprl_gym::resume_external(&dir, &config, layout.clone(), slots)
                    .map_err(|e| from_gym("checkpoint_dir", e))?
        {
            let evolution = evolution.with_reward_scale(scale);
            return Ok(GymEvolution { evolution, config });
        }
        let evolution = Evolution::new(config.gnp.clone(), config.seed, layout, slots)
            .map_err(|e| from_gym("config", e))?
            .with_reward_scale(scale);
        Ok(GymEvolution { evolution, config })
    }

    /// Gives `slot` the next individual; the seed to reset its environment with, or None.
    fn start(&mut self, slot: usize) -> PyResult<Option<u64>> {
        self.evolution.start(slot).map_err(|e| from_gym("slot", e))
    }

    fn act<'py>(
        &mut self,
        py: Python<'py>,
        slot: usize,
        observation: Vec<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let action = self
            .evolution
            .act(slot, &observation)
            .map_err(|e| from_gym("observation", e))?;
        action_object(py, action)
    }

    fn reward(
        &mut self,
        slot: usize,
        reward: f64,
        terminated: bool,
        truncated: bool,
    ) -> PyResult<(&'static str, Option<u64>)> {
        self.evolution
            .reward(slot, reward, terminated, truncated)
            .map(status)
            .map_err(|e| from_gym("reward", e))
    }

    fn generation_done(&self) -> bool {
        self.evolution.generation_done()
    }

    /// Breeds the next generation; the evaluated one's numbers as a dict.
    fn advance<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let row = self
            .evolution
            .advance()
            .map_err(|e| from_gym("generation", e))?;
        let d = PyDict::new(py);
        d.set_item("generation", row.generation)?;
        d.set_item("best", row.best)?;
        d.set_item("mean", row.mean)?;
        d.set_item("median", row.median)?;
        d.set_item("worst", row.worst)?;
        Ok(d)
    }

    fn set_validation(&mut self, validation: f64) {
        self.evolution.set_validation(validation);
    }

    /// The best program of the last generation as a policy (a fresh copy).
    fn best_policy(&self) -> PyResult<GymPolicy> {
        let best = self
            .evolution
            .best()
            .ok_or_else(|| bad("generation", "no generation has been evaluated"))?;
        let policy = Policy::new(
            best.clone(),
            self.evolution.layout().clone(),
            &self.config.gnp,
        )
        .map_err(|e| from_gym("config", e))?
        .with_reward_scale(self.config.task.reward_scale);
        Ok(GymPolicy {
            policy,
            config: self.config.clone(),
        })
    }

    /// Writes the run's files into `dir` (a checkpoint every `run.checkpoint_every`
    /// generations; everything, `summary.json` included, when `finished`).
    fn save(&self, dir: PathBuf, finished: bool) -> PyResult<()> {
        gnprl_gym::save_external(&dir, &self.config, &self.evolution, finished)
            .map_err(|e| from_gym("checkpoint_dir", e))
    }

    #[getter]
    fn generation(&self) -> u32 {
        self.evolution.generation()
    }

    #[getter]
    fn steps(&self) -> u64 {
        self.evolution.steps()
    }

    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.evolution
            .history()
            .iter()
            .map(|row| {
                let d = PyDict::new(py);
                d.set_item("generation", row.generation)?;
                d.set_item("best", row.best)?;
                d.set_item("mean", row.mean)?;
                d.set_item("validation", row.validation)?;
                Ok(d)
            })
            .collect()
    }
}
