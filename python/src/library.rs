//! The library's calls for Python: a program's document ([`load_program`]), `gnprl test`'s rows
//! ([`test`], the same `gnprl::TestSetup` the command line uses), a training run
//! ([`train`], `gnprl::train` with the GIL released), and the reference the environment is
//! tested against ([`wall_task_rewards`]: `gnprl::WallTask`, the task programs are trained
//! in, driven with given wheel speeds).

use crate::errors::{bad, from_library};
use crate::progress::Bridge;
use gnp::Task;
use gnprl::{
    ExperimentConfig, FaultOrder, FaultSchedule, Preset, Scenario, TestSetup, TrainOptions,
    TrainProgress as Progress, WallTask, flatten_keys, load_individual, train as train_run,
};
use khepera::SimConfig;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

/// The program in the file `path` (a `best.json`), checked against the wall-following task's
/// library, as its JSON document.
#[pyfunction]
pub fn load_program(path: PathBuf) -> PyResult<String> {
    load_individual(&path)
        .map(|p| p.to_json_string())
        .map_err(|e| from_library("path", e))
}

/// A test's rows and its episodes' per-step rewards, by Simulation II's `k` (0 for the others).
type TestOutput<'py> = (
    Vec<Bound<'py, PyDict>>,
    Vec<(u32, Bound<'py, PyArray1<f64>>)>,
);

/// `gnprl test --individual PATH` with the same options: returns the rows (`rows.json`'s list of
/// `{label, faulty, mean_reward}`) and each episode's per-step rewards (`rewards.csv`), as
/// `(rows, [(k, rewards), ...])`.
#[pyfunction]
#[pyo3(signature = (path, scenario, faults, length, learning, config, arena, seed, fault_order))]
#[allow(clippy::too_many_arguments)]
pub fn test<'py>(
    py: Python<'py>,
    path: PathBuf,
    scenario: &str,
    faults: Option<&str>,
    length: Option<u32>,
    learning: bool,
    config: Option<PathBuf>,
    arena: Option<&str>,
    seed: u64,
    fault_order: &str,
) -> PyResult<TestOutput<'py>> {
    let order: FaultOrder = fault_order.parse().map_err(|e| bad("fault_order", e))?;
    let scenario = match faults {
        Some(text) => {
            let schedule: FaultSchedule = text.parse().map_err(|e| bad("faults", e))?;
            Scenario::custom(schedule, length).map_err(|e| match length {
                Some(n) => bad("faults", format!("{text:?} with length = {n}: {e}")),
                None => bad("faults", format!("{text:?}: {e}")),
            })?
        }
        None => {
            if length.is_some() {
                return Err(bad(
                    "length",
                    "a length is for a custom schedule: give faults too",
                ));
            }
            scenario.parse().map_err(|e| bad("scenario", e))?
        }
    };
    let setup = TestSetup::load(&path, config.as_deref(), arena)
        .map_err(|e| from_library(blame(&e, config.as_deref(), arena.is_some()), e))?;
    let options = gnprl::TestOptions {
        order,
        ..gnprl::TestOptions::learning(learning)
    };
    let result = py.detach(|| setup.run(&scenario, &options, seed));
    let rows = result
        .rows
        .iter()
        .map(|row| {
            let d = PyDict::new(py);
            d.set_item("label", &row.label)?;
            d.set_item("faulty", row.faulty)?;
            d.set_item("mean_reward", row.mean_reward)?;
            Ok(d)
        })
        .collect::<PyResult<Vec<_>>>()?;
    let episodes = result
        .episodes
        .iter()
        .map(|e| (e.k, e.rewards().collect::<Vec<f64>>().into_pyarray(py)))
        .collect();
    Ok((rows, episodes))
}

/// Which argument a test's setup error came through: the arena's errors are the arena's (when
/// one was given), a configuration file's the config's, the rest the individual path's (a
/// `config.toml` beside it included).
fn blame(error: &gnprl::Error, config: Option<&Path>, arena: bool) -> &'static str {
    match error {
        gnprl::Error::Arena { .. } if arena => "arena",
        gnprl::Error::Io { path, .. } if Some(path.as_path()) == config => "config",
        gnprl::Error::Io { .. } | gnprl::Error::Program { .. } => "path",
        _ if config.is_some() => "config",
        _ => "path",
    }
}

/// One training run into `out` (`gnprl train`): the configuration is the preset's or the
/// defaults, then the TOML file `config_file`, then the keys of `keys_json` (a JSON object of
/// sections or dotted keys, with `subnodes` and `population` as on the command line). Returns the
/// run as JSON: `{"summary": summary.json, "history": generations.csv's rows}`.
///
/// The GIL is released while training; between generations the interpreter's signals are
/// checked (Ctrl-C stops after the generation with a checkpoint, raising `KeyboardInterrupt`)
/// and `progress`, if given, is called with a dict of the generation's numbers (an exception in
/// it stops the run the same way and is raised).
#[pyfunction]
#[pyo3(signature = (out, preset, config_file, keys_json, resume, progress))]
pub fn train(
    py: Python<'_>,
    out: PathBuf,
    preset: Option<&str>,
    config_file: Option<PathBuf>,
    keys_json: Option<&str>,
    resume: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let config = training_config(preset, config_file.as_deref(), keys_json)?;
    let mut config = config;
    let arena = config
        .resolve_arena(Path::new("."))
        .map_err(|e| from_library("config", e))?;
    let bridge = Bridge::new(progress);
    let report = |p: &Progress| {
        bridge.report(|d| {
            d.set_item("generation", p.generation)?;
            d.set_item("generations", p.generations)?;
            d.set_item("best", p.best)?;
            d.set_item("mean", p.mean)?;
            Ok(())
        })
    };
    let result = py.detach(|| {
        train_run(
            &config,
            &arena,
            &out,
            &TrainOptions {
                resume,
                progress: &report,
                stop: Some(bridge.stop()),
            },
        )
    });
    if let Some(e) = bridge.failure() {
        return Err(e);
    }
    let outcome = result.map_err(|e| match &e {
        gnprl::Error::Io { .. } | gnprl::Error::InFile { .. } => from_library("out", e),
        gnprl::Error::RunExists { .. } => from_library("out", e),
        _ => from_library("config", e),
    })?;
    let json = serde_json::json!({
        "summary": outcome.summary,
        "history": outcome.history,
    });
    Ok(json.to_string())
}

/// The configuration of a training run (see [`train`]), validated.
fn training_config(
    preset: Option<&str>,
    config_file: Option<&Path>,
    keys_json: Option<&str>,
) -> PyResult<ExperimentConfig> {
    let mut config = match preset {
        Some(name) => name
            .parse::<Preset>()
            .map_err(|e| bad("preset", e))?
            .config(),
        None => ExperimentConfig::default(),
    };
    if let Some(path) = config_file {
        config = config
            .overlaid_with_file_unvalidated(path)
            .map_err(|e| from_library("config", e))?;
    }
    if let Some(text) = keys_json {
        let table: toml::Table = serde_json::from_str(text).map_err(|e| {
            bad(
                "config",
                format!("{e} (a dict of sections or dotted keys with numbers, strings, booleans or lists; no None)"),
            )
        })?;
        config = config
            .with_keys(&flatten_keys(&table))
            .map_err(|e| bad("config", e))?;
    }
    config.validate().map_err(|e| bad("config", e))?;
    Ok(config)
}

/// The rewards and observations of `gnprl::WallTask` — the task programs are trained and
/// tested in — driven with the wheel speeds `actions[t] = (left, right)` through its processing
/// functions, from the world noise seed `noise_seed`, with the fault schedule `faults` (the
/// command line's syntax). Returns `(rewards, observations)`, the observation of step `t` being
/// the readings a program would judge after it (faulty sensors at 0). The environment must give
/// the same numbers (python/tests).
#[pyfunction]
#[pyo3(signature = (arena, actions, noise_seed, faults=None, noise=true))]
pub fn wall_task_rewards(
    arena: &str,
    actions: Vec<(i32, i32)>,
    noise_seed: u64,
    faults: Option<&str>,
    noise: bool,
) -> PyResult<(Vec<f64>, Vec<Vec<u16>>)> {
    let arena = gnprl::load_arena(arena).map_err(|e| bad("arena", e))?;
    let schedule: FaultSchedule = faults
        .unwrap_or("none")
        .parse()
        .map_err(|e| bad("faults", e))?;
    let max = khepera::MAX_WHEEL_SPEED;
    if let Some(t) = actions
        .iter()
        .position(|&(l, r)| l.abs() > max || r.abs() > max)
    {
        return Err(bad(
            "actions",
            format!("step {t}: {:?} is outside -{max}..={max}", actions[t]),
        ));
    }
    let sim = SimConfig {
        sensor_noise: noise,
        ..SimConfig::default()
    };
    let config = ExperimentConfig::default();
    let mut task = WallTask::new(&arena, &sim, &config.task).with_faults(schedule);
    task.reset(noise_seed);
    let mut rewards = Vec::with_capacity(actions.len());
    let mut observations = Vec::with_capacity(actions.len());
    for &(left, right) in &actions {
        task.process(0, gnprl::SET_LEFT_WHEEL, left);
        task.process(0, gnprl::SET_RIGHT_WHEEL, right);
        rewards.push(task.end_step(0));
        observations.push(task.world_mut().readings().to_vec());
    }
    Ok((rewards, observations))
}

/// Eq. 1's speed term for wheel speeds `(right, left)` (`gnprl::speed_term`).
#[pyfunction]
pub fn speed_term(right: i32, left: i32) -> f64 {
    gnprl::speed_term(right, left)
}
