//! GNP-RL on Gymnasium's environments for Python: training on a native environment
//! ([`gym_train`], `gnprl_gym::train` with the GIL released), a trained program as a policy
//! ([`GymPolicy`], `gnprl_gym::Policy`), fault schedules in the command line's syntax
//! ([`gym_schedule`]) and what the native task knows of an environment ([`gym_layout`]). The
//! Python side is `gnprl.evolve`, `gnprl.GymProgram` and `gnprl.wrappers`.
//!
//! [`external`]: a run whose environments Python steps (`gym_train_external`, the layout and the
//! configuration of an environment gnprl does not simulate, the space-size check);
//! [`native_env`]: a native environment stepped from Python (`GymNativeEnv`).

pub mod external;
pub mod native_env;

use crate::errors::bad;
use crate::progress::Bridge;
use gnprl_gym::{Error, GymConfig, Policy, PolicyAction, TrainOptions};
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

/// A gym error met while handling `argument`, as a Python exception.
fn from_gym(argument: &str, error: Error) -> PyErr {
    match &error {
        Error::Interrupted => PyKeyboardInterrupt::new_err(format!(
            "{argument}: interrupted; a checkpoint was saved (resume=True continues)"
        )),
        // An environment's bad value names the environment and the episode itself.
        Error::Misbehaved { .. } => PyValueError::new_err(error.to_string()),
        // An error that already starts with the argument ("observation: ...") keeps one prefix.
        e if e.is_bad_input() && e.to_string().starts_with(&format!("{argument}: ")) => {
            PyValueError::new_err(e.to_string())
        }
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

/// What `gnprl.evolve`'s arguments set in a configuration (None: the default stays).
struct EvolveArguments<'a> {
    population: Option<u32>,
    generations: Option<u32>,
    episodes: Option<u32>,
    seed: u64,
    stop_at: Option<f64>,
    keys_toml: Option<&'a str>,
}

impl EvolveArguments<'_> {
    /// `config` with the keys of `keys_toml` laid over it, then the arguments (the command
    /// line's overlay, `gnprl_gym::Overrides`), validated.
    fn apply(&self, mut config: GymConfig) -> PyResult<GymConfig> {
        if let Some(text) = self.keys_toml {
            config = config
                .overlaid(text, "config")
                .map_err(|e| from_gym("config", e))?;
        }
        gnprl_gym::Overrides {
            population: self.population,
            generations: self.generations,
            episodes: self.episodes,
            seed: Some(self.seed),
            stop_at: Some(self.stop_at),
            ..Default::default()
        }
        .apply(&mut config);
        config.validate().map_err(|e| from_gym("config", e))?;
        Ok(config)
    }
}

/// A wall-clock budget of `seconds` from now, if given (`gnprl gym train --max-seconds`).
fn deadline_of(seconds: Option<f64>) -> PyResult<Option<std::time::Instant>> {
    match seconds {
        None => Ok(None),
        Some(s) if s.is_finite() && s > 0.0 => Ok(Some(
            std::time::Instant::now() + std::time::Duration::from_secs_f64(s),
        )),
        Some(s) => Err(bad(
            "seconds",
            format!("{s} is not a number of seconds > 0"),
        )),
    }
}

/// Runs `train` with a run's options from Python: `progress` called after each generation
/// through a [`Bridge`] (an exception there, or Ctrl-C, stops the run after the generation),
/// and `deadline`. Returns what `train` returned and the exception that stopped it, if one did.
fn bridged<T>(
    resume: bool,
    progress: Option<Py<PyAny>>,
    deadline: Option<std::time::Instant>,
    train: impl FnOnce(&TrainOptions) -> T,
) -> (T, Option<PyErr>) {
    let bridge = Bridge::new(progress);
    let report = |p: &gnprl_gym::Progress| bridge.report(|d| progress_dict(d, p));
    let result = train(&TrainOptions {
        resume,
        progress: &report,
        stop: Some(bridge.stop()),
        deadline,
    });
    (result, bridge.failure())
}

/// A finished run's `summary.json` as JSON text, or the exception that stopped it (raised
/// unchanged), or its error.
fn summary_of(
    result: Result<gnprl_gym::Trained, Error>,
    failure: Option<PyErr>,
) -> PyResult<String> {
    if let Some(e) = failure {
        return Err(e);
    }
    let trained = result.map_err(|e| from_gym("checkpoint_dir", e))?;
    Ok(serde_json::to_string(&trained.summary).expect("a summary serialises"))
}

/// A generation's progress as the dict a `progress` callback gets.
fn progress_dict(d: &Bound<'_, PyDict>, p: &gnprl_gym::Progress) -> PyResult<()> {
    d.set_item("generation", p.generation)?;
    d.set_item("generations", p.generations)?;
    d.set_item("best", p.best)?;
    d.set_item("mean", p.mean)?;
    d.set_item("validation", p.validation)?;
    Ok(())
}

/// One training run on a native environment into `out` (`gnprl gym train`). Returns
/// `summary.json` as JSON text. The GIL is released while training; between generations the
/// interpreter's signals are checked (Ctrl-C stops after the generation with a checkpoint,
/// raising `KeyboardInterrupt`) and `progress`, if given, is called with a dict of the
/// generation's numbers (an exception in it stops the run the same way and is raised).
/// `seconds`, if given, is a wall-clock budget: the first generation to end after it is the
/// run's last (`gnprl gym train --max-seconds`).
#[pyfunction]
#[pyo3(signature = (out, env, subnodes, population, generations, episodes, seed, stop_at, config, resume, progress, seconds=None))]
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
    seconds: Option<f64>,
) -> PyResult<String> {
    let subnodes: gnp::Subnodes = subnodes.parse().map_err(|e| bad("subnodes", e))?;
    let deadline = deadline_of(seconds)?;
    let config = EvolveArguments {
        population,
        generations,
        episodes,
        seed,
        stop_at,
        keys_toml: config,
    }
    .apply(GymConfig::new(env, subnodes).map_err(|e| from_gym("env", e))?)?;
    let (result, failure) = bridged(resume, progress, deadline, |options| {
        py.detach(|| gnprl_gym::train(&config, &out, options))
    });
    summary_of(result, failure)
}

/// The native task's fault model (`gnprl_gym::FaultedView`) for `ObservationFaults`: what a
/// program sees of each observation of `len(ranges)` features under `schedule` (the command
/// line's syntax) and `mode` (zero, freeze, noise over each feature's `(low, high)`).
#[pyclass(module = "gnprl._gnprl")]
pub struct GymFaults(gnprl_gym::FaultedView);

#[pymethods]
impl GymFaults {
    #[new]
    fn new(schedule: &str, mode: &str, ranges: Vec<(f64, f64)>) -> PyResult<GymFaults> {
        let schedule = gnprl_gym::FeatureSchedule::parse(schedule, ranges.len())
            .map_err(|e| from_gym("schedule", e))?;
        let mode: gnprl_gym::FaultMode = mode.parse().map_err(|e| bad("mode", e))?;
        Ok(GymFaults(gnprl_gym::FaultedView::new(
            schedule, mode, ranges,
        )))
    }

    /// The view of an episode's first observation (reset seed `seed`; None goes on with the
    /// noise stream as it is).
    fn reset(&mut self, seed: Option<u64>, observation: Vec<f64>) -> PyResult<Vec<f64>> {
        self.check(&observation)?;
        Ok(self.0.reset(seed, observation).to_vec())
    }

    /// The view of the observation after `step` steps of the episode.
    fn observe(&mut self, step: u32, observation: Vec<f64>) -> PyResult<Vec<f64>> {
        self.check(&observation)?;
        Ok(self.0.observe(step, observation).to_vec())
    }

    /// The features failed now.
    fn failed(&self) -> Vec<usize> {
        self.0.failed().iter().collect()
    }
}

impl GymFaults {
    fn check(&self, observation: &[f64]) -> PyResult<()> {
        let features = self.0.seen().len();
        if observation.len() != features {
            return Err(bad(
                "observation",
                format!("{} values, for {features} features", observation.len()),
            ));
        }
        Ok(())
    }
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
        let layout = gnprl_gym::layout_beside(&path, &config).map_err(|e| from_gym("path", e))?;
        let program = gnprl_gym::load_program(&path, &layout).map_err(|e| from_gym("path", e))?;
        let policy = Policy::new(program, layout, &config.gnp)
            .map_err(|e| from_gym("path", e))?
            .with_reward_scale(config.task.reward_scale);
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
        action_object(py, action)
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

    /// The test mode by name: "adapting" (Sarsa on, ε as trained), "adapting-greedy" (Sarsa
    /// on, ε 0), "frozen" (Sarsa off, ε as trained) or "frozen-greedy" (Sarsa off, ε 0).
    #[getter]
    fn mode(&self) -> &'static str {
        self.policy.mode().name()
    }

    #[setter]
    fn set_mode(&mut self, mode: &str) -> PyResult<()> {
        let mode: gnprl_gym::TestMode = mode.parse().map_err(|e| bad("mode", e))?;
        self.policy.set_mode(mode);
        Ok(())
    }

    #[getter]
    fn env(&self) -> String {
        self.config.env.clone()
    }

    /// What `act` returns: "discrete" (an int), "multi_discrete" (a list of ints) or "box" (a
    /// list of floats).
    #[getter]
    fn action_kind(&self) -> &'static str {
        match self.policy.layout().actions {
            gnprl_gym::Actions::Discrete { .. } => "discrete",
            gnprl_gym::Actions::MultiDiscrete { .. } => "multi_discrete",
            gnprl_gym::Actions::Grid { .. } => "box",
        }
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
    /// far), `dir/layout.json` and `dir/config.toml`, which `gnprl.load` and (for a native
    /// environment) `gnprl gym test` read.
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
        let layout =
            serde_json::to_string_pretty(self.policy.layout()).expect("a layout serialises");
        write(&dir.join("layout.json"), &format!("{layout}\n"))?;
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
/// return, with the fault schedule `faults` (the command line's syntax) read as `mode` says;
/// `learning` and `greedy` give the test mode (Sarsa on or off, ε as trained or 0).
#[pyfunction]
#[pyo3(signature = (path, seeds, faults="none", mode="zero", learning=true, greedy=false))]
pub fn gym_play(
    py: Python<'_>,
    path: PathBuf,
    seeds: Vec<u64>,
    faults: &str,
    mode: &str,
    learning: bool,
    greedy: bool,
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
        test: gnprl_gym::TestMode::of(learning, greedy),
        schedule,
        mode,
        segment: 0,
    };
    let played = py
        .detach(|| gnprl_gym::play(&program, &task, &config.gnp, &seeds, &options))
        .map_err(|e| from_gym("path", e))?;
    Ok(played.iter().map(|e| e.total).collect())
}

/// An action of a policy as a Python object: an int, or a list of floats or ints.
fn action_object<'py>(py: Python<'py>, action: PolicyAction) -> PyResult<Bound<'py, PyAny>> {
    Ok(match action {
        PolicyAction::Discrete(a) => a.into_pyobject(py)?.into_any(),
        PolicyAction::Continuous(v) => v.into_pyobject(py)?.into_any(),
        PolicyAction::MultiDiscrete(v) => v.into_pyobject(py)?.into_any(),
    })
}

/// The native layout of `env` as JSON (what a gym run's `layout.json` holds), under the task
/// options of `config_toml` (thresholds, action grid, range rollouts).
#[pyfunction]
pub fn gym_native_layout(env: &str, config_toml: &str) -> PyResult<String> {
    let given = GymConfig::from_toml(config_toml, "config").map_err(|e| from_gym("config", e))?;
    let mut config =
        GymConfig::new(env, gnp::Subnodes::Fixed(2)).map_err(|e| from_gym("env", e))?;
    config.task = given.task;
    let task = gnprl_gym::task_of(&config).map_err(|e| from_gym("env", e))?;
    Ok(serde_json::to_string(task.layout()).expect("a layout serialises"))
}
