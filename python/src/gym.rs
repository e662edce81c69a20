//! GNP-RL on Gymnasium's environments for Python: training on a native environment
//! ([`gym_train`], `gnprl_gym::train` with the GIL released), a trained program as a policy
//! ([`GymPolicy`], `gnprl_gym::Policy`), fault schedules in the command line's syntax
//! ([`gym_schedule`]) and what the native task knows of an environment ([`gym_layout`]). The
//! Python side is `gnprl.evolve`, `gnprl.GymProgram` and `gnprl.wrappers`.

use crate::errors::bad;
use gnprl_gym::{Error, GymConfig, Policy, PolicyAction, TrainOptions};
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// A gym error met while handling `argument`, as a Python exception.
fn from_gym(argument: &str, error: Error) -> PyErr {
    match &error {
        Error::Interrupted => PyKeyboardInterrupt::new_err(format!(
            "{argument}: interrupted; a checkpoint was saved (resume=True continues)"
        )),
        e if e.is_bad_input() => bad(argument, e),
        Error::Io(_) => PyOSError::new_err(format!("{argument}: {error}")),
        _ => PyRuntimeError::new_err(format!("{argument}: {error}")),
    }
}

/// The native environments and the return each counts as solved (None for Pendulum-v1).
#[pyfunction]
pub fn gym_environments() -> Vec<(String, Option<f64>)> {
    gnprl_gym::environments()
        .into_iter()
        .map(|(id, solved)| (id.to_string(), solved))
        .collect()
}

/// A native layout as Python sees it: feature names, `(low, high)` per feature, the time limit.
type LayoutTuple = (Vec<String>, Vec<(f64, f64)>, u32);

/// What the native task knows of `env`: `(feature names, [(low, high)], max episode steps)`,
/// the ranges a judgment's thresholds (and a `noise` fault) span.
#[pyfunction]
pub fn gym_layout(env: &str) -> PyResult<LayoutTuple> {
    let config = GymConfig::new(env, gnp::Subnodes::Fixed(2)).map_err(|e| from_gym("env", e))?;
    let task = gnprl_gym::task_of(&config).map_err(|e| from_gym("env", e))?;
    let layout = task.layout();
    Ok((
        layout.features.iter().map(|f| f.name.clone()).collect(),
        layout.features.iter().map(|f| (f.low, f.high)).collect(),
        task.env().max_episode_steps(),
    ))
}

/// A schedule in the command line's syntax (`"100:2,200:0+3"`) for an observation of
/// `features` features, as `[(step, [feature, ...]), ...]`.
#[pyfunction]
pub fn gym_schedule(text: &str, features: usize) -> PyResult<Vec<(u32, Vec<usize>)>> {
    let schedule =
        gnprl_gym::FeatureSchedule::parse(text, features).map_err(|e| from_gym("schedule", e))?;
    Ok(schedule
        .entries()
        .iter()
        .map(|(step, set)| (*step, set.iter().collect()))
        .collect())
}

/// The configuration `gnprl.evolve` trains with: the defaults of `env`, then the arguments
/// given (None: the default), validated.
#[allow(clippy::too_many_arguments)]
fn evolve_config(
    env: &str,
    subnodes: &str,
    population: Option<u32>,
    generations: Option<u32>,
    episodes: Option<u32>,
    seed: u64,
    stop_at: Option<f64>,
    keys_toml: Option<&str>,
) -> PyResult<GymConfig> {
    let subnodes: gnp::Subnodes = subnodes.parse().map_err(|e| bad("subnodes", e))?;
    let mut config = GymConfig::new(env, subnodes).map_err(|e| from_gym("env", e))?;
    if let Some(text) = keys_toml {
        let mut table = toml::Table::try_from(&config).expect("a gym configuration serialises");
        let overlay: toml::Table = toml::from_str(text).map_err(|e| bad("config", e))?;
        merge(&mut table, overlay);
        config = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| bad("config", e.message()))?;
    }
    if let Some(n) = population {
        config.set_population(n);
    }
    if let Some(g) = generations {
        config.gnp.evolution.generations = g;
    }
    if let Some(e) = episodes {
        config.gnp.episode.episodes = e;
    }
    config.seed = seed;
    config.run.stop_at = stop_at;
    config.validate().map_err(|e| from_gym("config", e))?;
    Ok(config)
}

/// Lays `overlay`'s keys over `table`, tables key by key.
fn merge(table: &mut toml::Table, overlay: toml::Table) {
    for (key, value) in overlay {
        match (table.get_mut(&key), value) {
            (Some(toml::Value::Table(inner)), toml::Value::Table(value)) => merge(inner, value),
            (_, value) => {
                table.insert(key, value);
            }
        }
    }
}

/// One training run on a native environment into `out` (`gnprl gym train`). Returns
/// `summary.json` as JSON text. The GIL is released while training; between generations the
/// interpreter's signals are checked (Ctrl-C stops after the generation with a checkpoint,
/// raising `KeyboardInterrupt`) and `progress`, if given, is called with a dict of the
/// generation's numbers (an exception in it stops the run the same way and is raised).
#[pyfunction]
#[pyo3(signature = (out, env, subnodes, population, generations, episodes, seed, stop_at, config, resume, progress))]
#[allow(clippy::too_many_arguments)]
pub fn gym_train(
    py: Python<'_>,
    out: PathBuf,
    env: &str,
    subnodes: &str,
    population: Option<u32>,
    generations: Option<u32>,
    episodes: Option<u32>,
    seed: u64,
    stop_at: Option<f64>,
    config: Option<&str>,
    resume: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let config = evolve_config(
        env,
        subnodes,
        population,
        generations,
        episodes,
        seed,
        stop_at,
        config,
    )?;
    let stop = AtomicBool::new(false);
    let failure: Mutex<Option<PyErr>> = Mutex::new(None);
    let report = |p: &gnprl_gym::Progress| {
        Python::attach(|py| {
            let outcome = py.check_signals().and_then(|()| match &progress {
                Some(callback) => {
                    let d = PyDict::new(py);
                    d.set_item("generation", p.generation)?;
                    d.set_item("generations", p.generations)?;
                    d.set_item("best", p.best)?;
                    d.set_item("mean", p.mean)?;
                    d.set_item("validation", p.validation)?;
                    callback.call1(py, (d,)).map(|_| ())
                }
                None => Ok(()),
            });
            if let Err(e) = outcome {
                stop.store(true, Ordering::SeqCst);
                let mut slot = failure.lock().unwrap_or_else(|p| p.into_inner());
                slot.get_or_insert(e);
            }
        })
    };
    let result = py.detach(|| {
        gnprl_gym::train(
            &config,
            &out,
            &TrainOptions {
                resume,
                progress: &report,
                stop: Some(&stop),
            },
        )
    });
    if let Some(e) = failure.lock().unwrap_or_else(|p| p.into_inner()).take() {
        return Err(e);
    }
    let trained = result.map_err(|e| from_gym("checkpoint_dir", e))?;
    Ok(serde_json::to_string(&trained.summary).expect("a summary serialises"))
}

/// A trained program as a policy: observations in, actions out, rewards back for Sarsa.
#[pyclass(module = "gnprl._gnprl")]
pub struct GymPolicy {
    policy: Policy,
    config: GymConfig,
}

#[pymethods]
impl GymPolicy {
    /// The program `best.json` of a run directory (its `config.toml` beside it says the
    /// environment and the task's options).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<GymPolicy> {
        let config = gnprl_gym::config_beside(&path)
            .map_err(|e| from_gym("path", e))?
            .ok_or_else(|| {
                bad(
                    "path",
                    format!(
                        "{}: no gym run's config.toml beside it (a program of gnprl.evolve or gnprl gym train)",
                        path.display()
                    ),
                )
            })?;
        let task = gnprl_gym::task_of(&config).map_err(|e| from_gym("path", e))?;
        let program =
            gnprl_gym::load_program(&path, task.layout()).map_err(|e| from_gym("path", e))?;
        let policy = Policy::new(program, task.layout().clone(), &config.gnp)
            .map_err(|e| from_gym("path", e))?;
        Ok(GymPolicy { policy, config })
    }

    /// A new episode (the node pointer at the start, the executor's stream of `seed`); the Q
    /// values keep what was learned.
    #[pyo3(signature = (seed=0))]
    fn reset(&mut self, seed: u64) {
        self.policy.reset(seed);
    }

    /// The action for `observation`: an int (Discrete), or a list of floats (Box).
    fn act<'py>(&mut self, py: Python<'py>, observation: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
        let action = self
            .policy
            .act(&observation)
            .map_err(|e| from_gym("observation", e))?;
        Ok(match action {
            PolicyAction::Discrete(a) => a.into_pyobject(py)?.into_any(),
            PolicyAction::Continuous(v) => v.into_pyobject(py)?.into_any(),
            PolicyAction::MultiDiscrete(v) => v.into_pyobject(py)?.into_any(),
        })
    }

    /// The reward of the step the last `act` chose, and how the episode ended.
    #[pyo3(signature = (reward, terminated=false, truncated=false))]
    fn reward(&mut self, reward: f64, terminated: bool, truncated: bool) -> PyResult<()> {
        if !reward.is_finite() {
            return Err(bad("reward", format!("{reward} is not a finite number")));
        }
        self.policy.reward(reward, terminated, truncated);
        Ok(())
    }

    #[getter]
    fn learning(&self) -> bool {
        self.policy.is_learning()
    }

    #[setter]
    fn set_learning(&mut self, enabled: bool) {
        self.policy.set_learning(enabled);
    }

    #[getter]
    fn env(&self) -> String {
        self.config.env.clone()
    }

    #[getter]
    fn step(&self) -> u32 {
        self.policy.step()
    }

    #[getter]
    fn feature_names(&self) -> Vec<String> {
        self.policy
            .layout()
            .features
            .iter()
            .map(|f| f.name.clone())
            .collect()
    }

    /// The program's JSON document, with the Q values learned so far.
    fn to_json(&self) -> String {
        self.policy.program().to_json_string()
    }

    /// The run's configuration (TOML).
    fn config_toml(&self) -> String {
        self.config.to_toml()
    }

    /// Saves the program as a run directory: `dir/best.json` (with the Q values learned so
    /// far) and `dir/config.toml`, which `gnprl.load` and `gnprl gym test` read.
    fn save(&self, dir: PathBuf) -> PyResult<()> {
        let write = |path: &Path, text: &str| {
            gnprl_io::write_atomic(path, text.as_bytes())
                .map_err(|e| PyOSError::new_err(format!("dir: {e}")))
        };
        gnprl_io::create_dir(&dir).map_err(|e| PyOSError::new_err(format!("dir: {e}")))?;
        let config = dir.join("config.toml");
        if config.is_file() {
            let existing = std::fs::read_to_string(&config)
                .map_err(|e| PyOSError::new_err(format!("dir: {}: {e}", config.display())))?;
            if existing != self.config.to_toml() {
                return Err(bad(
                    "dir",
                    format!("{} holds another run's config.toml", dir.display()),
                ));
            }
        }
        write(
            &dir.join("best.json"),
            &self.policy.program().to_json_string(),
        )?;
        write(&config, &self.config.to_toml())
    }
}

/// What one native step returns: `(observation, reward, terminated, truncated)`.
type NativeStep = (Vec<f32>, f64, bool, bool);

/// A native environment's episode from `reset(seed)` under `actions` (ints for a `Discrete`
/// space, lists of floats for a `Box`): the reset's observation, then each step's
/// `(observation, reward, terminated, truncated)`, stopping after the first step that ends
/// the episode. What the tests compare with `gymnasium.make(env)`.
#[pyfunction]
pub fn gym_rollout(
    env: &str,
    seed: u64,
    actions: Vec<Bound<'_, PyAny>>,
) -> PyResult<(Vec<f32>, Vec<NativeStep>)> {
    let mut native = gnprl_envs::make(env).map_err(|e| bad("env", e))?;
    let first = native.reset(seed).to_vec();
    let discrete = native.action_space().is_discrete();
    let mut steps = Vec::new();
    for (t, action) in actions.iter().enumerate() {
        let step = if discrete {
            let a: u64 = action
                .extract()
                .map_err(|e| bad("actions", format!("[{t}]: {e}")))?;
            native.step(gnprl_envs::Action::Discrete(a))
        } else {
            let v: Vec<f64> = action
                .extract()
                .map_err(|e| bad("actions", format!("[{t}]: {e}")))?;
            native.step(gnprl_envs::Action::Continuous(&v))
        }
        .map_err(|e| bad("actions", format!("[{t}]: {e}")))?;
        steps.push((
            native.observation().to_vec(),
            step.reward,
            step.terminated,
            step.truncated,
        ));
        if step.terminated || step.truncated {
            break;
        }
    }
    Ok((first, steps))
}

/// `gnprl gym test`'s episodes of the program `path` on `seeds`, natively: each episode's
/// return, with the fault schedule `faults` (the command line's syntax) read as `mode` says.
#[pyfunction]
#[pyo3(signature = (path, seeds, faults="none", mode="zero", learning=true))]
pub fn gym_play(
    py: Python<'_>,
    path: PathBuf,
    seeds: Vec<u64>,
    faults: &str,
    mode: &str,
    learning: bool,
) -> PyResult<Vec<f64>> {
    let config = gnprl_gym::config_beside(&path)
        .map_err(|e| from_gym("path", e))?
        .ok_or_else(|| {
            bad(
                "path",
                format!("{}: no gym run's config.toml beside it", path.display()),
            )
        })?;
    let task = gnprl_gym::task_of(&config).map_err(|e| from_gym("path", e))?;
    let program = gnprl_gym::load_program(&path, task.layout()).map_err(|e| from_gym("path", e))?;
    let schedule = gnprl_gym::FeatureSchedule::parse(faults, task.layout().features.len())
        .map_err(|e| from_gym("faults", e))?;
    let mode: gnprl_gym::FaultMode = mode.parse().map_err(|e| bad("mode", e))?;
    let options = gnprl_gym::PlayOptions {
        learning,
        schedule,
        mode,
        segment: 0,
    };
    let played = py
        .detach(|| gnprl_gym::play(&program, &task, &config.gnp, &seeds, &options))
        .map_err(|e| from_gym("path", e))?;
    Ok(played.iter().map(|e| e.total).collect())
}
