//! GNP-RL on Gymnasium's environments for Python: training on a native environment
//! ([`gym_train`], `gnprl_gym::train` with the GIL released), a trained program as a policy
//! ([`GymPolicy`], `gnprl_gym::Policy`), fault schedules in the command line's syntax
//! ([`gym_schedule`]) and what the native task knows of an environment ([`gym_layout`]). The
//! Python side is `gnprl.evolve`, `gnprl.GymProgram` and `gnprl.wrappers`.

use crate::errors::bad;
use crate::progress::Bridge;
use gnprl_gym::{
    ActionSpace, Declared, Error, Evolution, GymConfig, Layout, ObservationSpace, Policy,
    PolicyAction, SlotStatus, TrainOptions,
};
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
    /// `config` with the keys of `keys_toml` laid over it, then the arguments, validated.
    fn apply(&self, mut config: GymConfig) -> PyResult<GymConfig> {
        if let Some(text) = self.keys_toml {
            let mut table = toml::Table::try_from(&config).expect("a gym configuration serialises");
            let overlay: toml::Table = toml::from_str(text).map_err(|e| bad("config", e))?;
            merge(&mut table, overlay);
            config = toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| bad("config", e.message()))?;
        }
        if let Some(n) = self.population {
            config.set_population(n);
        }
        if let Some(g) = self.generations {
            config.gnp.evolution.generations = g;
        }
        if let Some(e) = self.episodes {
            config.gnp.episode.episodes = e;
        }
        config.seed = self.seed;
        config.run.stop_at = self.stop_at;
        config.validate().map_err(|e| from_gym("config", e))?;
        Ok(config)
    }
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
    let deadline = match seconds {
        None => None,
        Some(s) if s.is_finite() && s > 0.0 => {
            Some(std::time::Instant::now() + std::time::Duration::from_secs_f64(s))
        }
        Some(s) => {
            return Err(bad(
                "seconds",
                format!("{s} is not a number of seconds > 0"),
            ));
        }
    };
    let config = EvolveArguments {
        population,
        generations,
        episodes,
        seed,
        stop_at,
        keys_toml: config,
    }
    .apply(GymConfig::new(env, subnodes).map_err(|e| from_gym("env", e))?)?;
    let bridge = Bridge::new(progress);
    let report = |p: &gnprl_gym::Progress| {
        bridge.report(|d| {
            d.set_item("generation", p.generation)?;
            d.set_item("generations", p.generations)?;
            d.set_item("best", p.best)?;
            d.set_item("mean", p.mean)?;
            d.set_item("validation", p.validation)?;
            Ok(())
        })
    };
    let result = py.detach(|| {
        gnprl_gym::train(
            &config,
            &out,
            &TrainOptions {
                resume,
                progress: &report,
                stop: Some(bridge.stop()),
                deadline,
            },
        )
    });
    if let Some(e) = bridge.failure() {
        return Err(e);
    }
    let trained = result.map_err(|e| from_gym("checkpoint_dir", e))?;
    Ok(serde_json::to_string(&trained.summary).expect("a summary serialises"))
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
