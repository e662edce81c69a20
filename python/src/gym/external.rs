//! A run whose environments Python steps (`gym_train_external`, over
//! `gnprl_gym::train_external`: Python's copies as its `EnvPool`), with what
//! `gnprl/_external.py` asks before it: whether a space's declared sizes can be held
//! (`gym_check_space`), the layout of an environment gnprl does not simulate
//! (`gym_external_layout`) and its resolved configuration (`gym_external_config`).

use super::{EvolveArguments, action_object, bridged, deadline_of, from_gym, summary_of};
use crate::errors::bad;
use gnprl_gym::{
    ActionSpace, Declared, EnvPool, GymConfig, Layout, ObservationSpace, PolicyAction, StepOutcome,
};
use pyo3::prelude::*;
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

/// The environments of a Python-stepped run as the trainer's pool: `pool` is the Python object
/// (`gnprl._external`'s copies) whose `reset(seeds)` and `step(actions)` step its copies. The
/// first exception it raises (an environment's, or Ctrl-C's `KeyboardInterrupt`) ends the run
/// and is raised again when the run returns, unchanged.
struct PyPool<'py> {
    pool: Bound<'py, PyAny>,
    slots: usize,
    env: String,
    failure: Option<PyErr>,
}

impl PyPool<'_> {
    fn caught<T>(&mut self, result: PyResult<T>) -> Result<T, gnprl_gym::Error> {
        result.map_err(|e| {
            let message = e.to_string();
            self.failure.get_or_insert(e);
            gnprl_gym::Error::Pool {
                env: self.env.clone(),
                message,
            }
        })
    }
}

impl EnvPool for PyPool<'_> {
    fn slots(&self) -> usize {
        self.slots
    }

    fn reset(&mut self, seeds: &[Option<u64>]) -> Result<Vec<Option<Vec<f64>>>, gnprl_gym::Error> {
        let result = self
            .pool
            .call_method1("reset", (seeds.to_vec(),))
            .and_then(|r| r.extract::<Vec<Option<Vec<f64>>>>());
        self.caught(result)
    }

    fn step(
        &mut self,
        actions: &[Option<PolicyAction>],
    ) -> Result<Vec<Option<StepOutcome>>, gnprl_gym::Error> {
        let py = self.pool.py();
        let result = actions
            .iter()
            .map(|a| match a {
                Some(a) => action_object(py, a.clone()),
                None => Ok(py.None().into_bound(py)),
            })
            .collect::<PyResult<Vec<_>>>()
            .and_then(|objects| self.pool.call_method1("step", (objects,)))
            .and_then(|r| r.extract::<Vec<Option<(Vec<f64>, f64, bool, bool)>>>());
        let stepped = self.caught(result)?;
        Ok(stepped
            .into_iter()
            .map(|s| {
                s.map(|(observation, reward, terminated, truncated)| StepOutcome {
                    observation,
                    reward,
                    terminated,
                    truncated,
                })
            })
            .collect())
    }
}

/// One training run of `config_toml` (an external run's configuration) over `layout_json`
/// into `out`, its environments stepped by `pool` (`pool.slots` copies): `gnprl gym train`'s
/// trainer and files (`gnprl_gym::train_external`). Returns `summary.json` as JSON text.
/// Between generations the interpreter's signals are checked and `progress`, if given, is
/// called with the generation's numbers; an exception there stops the run after the
/// generation with a checkpoint. An exception in `pool` ends the run at once, the checkpoint
/// of the generations before kept; either is raised when the run returns.
#[pyfunction]
#[pyo3(signature = (out, config_toml, layout_json, pool, resume, progress, seconds=None))]
pub fn gym_train_external(
    out: PathBuf,
    config_toml: &str,
    layout_json: &str,
    pool: Bound<'_, PyAny>,
    resume: bool,
    progress: Option<Py<PyAny>>,
    seconds: Option<f64>,
) -> PyResult<String> {
    let deadline = deadline_of(seconds)?;
    let config = GymConfig::from_toml(config_toml, "config").map_err(|e| from_gym("config", e))?;
    let layout: Layout = serde_json::from_str(layout_json).map_err(|e| bad("layout", e))?;
    let slots: usize = pool.getattr("slots")?.extract()?;
    let mut pool = PyPool {
        pool,
        slots,
        env: config.env.clone(),
        failure: None,
    };
    let (result, failure) = bridged(resume, progress, deadline, |options| {
        gnprl_gym::train_external(&config, &out, options, layout, &mut pool)
    });
    // The pool's exception came first: the run ended on it.
    summary_of(result, pool.failure.take().or(failure))
}
