//! Gymnasium runs as a task of the sweep ([`gnprl_sweep::Task`]): [`GymSweep`] trains one run
//! with [`crate::train()`] in the run's directory (checkpoints and resume as `gnprl gym train`)
//! and tests its best program on the test seeds ([`crate::test_seeds`]), plainly and under the
//! paper's protocols. A spec names the task `task = "gym"`, the environment with `env` (in
//! `[set]` or swept in `[grid]`) and the tests with its own keys:
//!
//! ```toml
//! task = "gym"
//! runs = 10
//! tests = ["test", "sim1", "sim2"]   # default ["test"]
//! test_episodes = 100                # default 100
//! fault_mode = "zero"                # zero, freeze or noise
//! fault_features = 4                 # features the protocols fail, most read first
//! [set]
//! env = "CartPole-v1"
//! [grid]
//! subnodes = [1, 2, 3]
//! ```
//!
//! The protocols' rows are `0..=fault_features`; an environment with fewer features gives rows
//! up to its number of features, and the columns beyond are empty (NaN) in `runs.csv`.
//!
//! Invariants: a run is a pure function of its configuration and seed; a run's directory holds
//! `gnprl gym train`'s files and the sweep's `result.json`; setting `env` also sets the episode
//! length and the validation target to the environment's, where they were the previous
//! environment's defaults ([`GymConfig::set_env`]).

use crate::config::GymConfig;
use crate::error::Error;
use crate::faults::FaultMode;
use crate::play::{
    PlayOptions, TestMode, mean_sd, play, simulation_one, simulation_two, test_seeds, usage_order,
    validation_seeds,
};
use crate::train::{TrainOptions, task_of, train};
use gnp::Subnodes;
use gnprl_sweep::{Control, Invalid, Job, KeyError, KeyValue, Metric, Outcome, RunResult};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What a test plays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GymTestKind {
    /// The test seeds, no fault: one row.
    Test,
    /// Simulation I: one row per segment (`k` features failed).
    Sim1,
    /// Simulation II: one row per `k`.
    Sim2,
}

/// One test every trained program of a plan gets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GymTest {
    pub kind: GymTestKind,
    pub episodes: u32,
    pub mode: FaultMode,
    /// Features the protocol fails (most read first); rows `0..=features`.
    pub features: u32,
    /// Sarsa while testing.
    pub learning: bool,
    /// ε = 0 while testing (the greedy test modes); written only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub greedy: bool,
}

impl GymTest {
    /// The test mode of `learning` and `greedy`.
    pub fn test_mode(&self) -> TestMode {
        TestMode::of(self.learning, self.greedy)
    }
}

/// One row: the mean return (Simulation I: the segment's) and its sd over the episodes (none
/// for Simulation I's segments, whose means are what the protocol reports).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GymRow {
    pub mean: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sd: Option<f64>,
}

/// What a run's training records beside its tests' rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GymTrained {
    pub env: String,
    pub subnodes: Subnodes,
    /// Best, mean, median and worst mean return per generation.
    pub history: Vec<[f64; 4]>,
    pub episodes: u64,
    pub solved_generation: Option<u32>,
    /// The feature order the protocols used.
    pub order: Vec<usize>,
}

/// The spec's test keys.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TestKeys {
    #[serde(default = "default_tests")]
    tests: Vec<GymTestKind>,
    #[serde(default = "default_episodes")]
    test_episodes: u32,
    #[serde(default)]
    fault_mode: FaultMode,
    #[serde(default = "default_features")]
    fault_features: u32,
    #[serde(default = "default_learning")]
    learning: bool,
    /// The test mode by name (`adapting`, `adapting-greedy`, `frozen-greedy`); overrides
    /// `learning`.
    #[serde(default)]
    test_mode: Option<TestMode>,
}

fn default_tests() -> Vec<GymTestKind> {
    vec![GymTestKind::Test]
}
fn default_episodes() -> u32 {
    100
}
fn default_features() -> u32 {
    4
}
fn default_learning() -> bool {
    true
}

/// Why a gym sweep run stopped or failed.
#[derive(Debug, thiserror::Error)]
pub enum GymSweepError {
    #[error(transparent)]
    Gym(#[from] Error),
    #[error(transparent)]
    Sweep(#[from] gnprl_sweep::Error),
    #[error("{origin}: {message}")]
    Config { origin: String, message: String },
    /// A spec that does not plan.
    #[error("{0}")]
    Plan(Box<gnprl_sweep::PlanError<GymSweepError>>),
}

impl From<gnprl_sweep::PlanError<GymSweepError>> for GymSweepError {
    fn from(e: gnprl_sweep::PlanError<GymSweepError>) -> GymSweepError {
        GymSweepError::Plan(Box::new(e))
    }
}

impl GymSweepError {
    pub fn is_bad_input(&self) -> bool {
        match self {
            GymSweepError::Gym(e) => e.is_bad_input(),
            GymSweepError::Sweep(e) => e.is_bad_input(),
            GymSweepError::Config { .. } | GymSweepError::Plan(_) => true,
        }
    }
}

/// Gymnasium runs as a sweep task.
#[derive(Clone, Copy, Debug, Default)]
pub struct GymSweep;

impl gnprl_sweep::Task for GymSweep {
    type Config = GymConfig;
    type Test = GymTest;
    type Row = GymRow;
    type Trained = GymTrained;
    type Error = GymSweepError;

    const NAME: &'static str = "gym";
    const SEED_KEY: &'static str = "seed";

    fn tests(&self, section: &toml::Table) -> Result<Vec<GymTest>, Invalid> {
        let keys: TestKeys = toml::Value::Table(section.clone())
            .try_into()
            .map_err(|e: toml::de::Error| e.message().to_string())?;
        if keys.test_episodes == 0 {
            return Err("test_episodes = 0: expected at least 1".into());
        }
        if keys.fault_features == 0 || keys.fault_features as usize > crate::MAX_FEATURES {
            return Err(format!(
                "fault_features = {}: expected 1..={}",
                keys.fault_features,
                crate::MAX_FEATURES
            )
            .into());
        }
        let test_mode = keys.test_mode.unwrap_or(TestMode::of(keys.learning, false));
        let mut tests: Vec<GymTest> = Vec::new();
        for kind in keys.tests {
            if tests.iter().any(|t| t.kind == kind) {
                return Err(format!("tests: {kind:?} is named twice").into());
            }
            tests.push(GymTest {
                kind,
                episodes: keys.test_episodes,
                mode: keys.fault_mode,
                features: keys.fault_features,
                learning: test_mode.learning(),
                greedy: test_mode.greedy(),
            });
        }
        Ok(tests)
    }

    fn base_config(
        &self,
        preset: Option<&str>,
        base: Option<&Path>,
    ) -> Result<GymConfig, GymSweepError> {
        if let Some(preset) = preset {
            return Err(GymSweepError::Config {
                origin: format!("preset = {preset:?}"),
                message: "a gym sweep has no presets: name the environment with env in [set] or [grid], or a base file".into(),
            });
        }
        match base {
            Some(path) => {
                let text = gnprl_io::read_text(path).map_err(Error::from)?;
                toml::from_str(&text).map_err(|e: toml::de::Error| GymSweepError::Config {
                    origin: path.display().to_string(),
                    message: e.message().to_string(),
                })
            }
            None => Ok(GymConfig::new("CartPole-v1", Subnodes::Fixed(2))?),
        }
    }

    /// `env`, `subnodes`, `population` (the paper's shares), and dotted keys of the
    /// configuration (`gnp.learning.alpha`, or without the `gnp.`; `task.*`, `run.*`).
    fn with_keys(&self, config: &GymConfig, keys: &[KeyValue]) -> Result<GymConfig, KeyError> {
        let mut config = config.clone();
        for (key, value) in keys {
            match key.as_str() {
                "env" => {
                    let id = value
                        .as_str()
                        .ok_or_else(|| KeyError::Type(format!("env = {value}: expected an id")))?;
                    config
                        .set_env(id)
                        .map_err(|e| KeyError::Key(format!("env: {e}")))?;
                    continue;
                }
                "population" => {
                    let n = value
                        .as_integer()
                        .and_then(|n| u32::try_from(n).ok())
                        .ok_or_else(|| {
                            KeyError::Type(format!("population = {value}: expected a count"))
                        })?;
                    config.set_population(n);
                    continue;
                }
                _ => {}
            }
            let path = match key.as_str() {
                "subnodes" => "gnp.program.subnodes".to_string(),
                k if k.starts_with("gnp.") || k.starts_with("task.") || k.starts_with("run.") => {
                    k.to_string()
                }
                k => format!("gnp.{k}"),
            };
            let mut table = toml::Table::try_from(&config).expect("a gym configuration serialises");
            gnprl_sweep::set_key(&mut table, &path, value)
                .map_err(|_| KeyError::Key(format!("{key}: not a key of a gym run")))?;
            config = toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| KeyError::Type(format!("{key}: {}", e.message())))?;
        }
        Ok(config)
    }

    fn validate(&self, config: &GymConfig) -> Result<(), Invalid> {
        config.validate().map_err(|e| e.to_string().into())
    }

    fn resolve(&self, _config: &mut GymConfig, _spec_dir: &Path) -> Result<(), GymSweepError> {
        Ok(())
    }

    fn config_to_toml(&self, config: &GymConfig) -> String {
        config.to_toml()
    }

    fn config_from_toml(&self, text: &str, origin: &str) -> Result<GymConfig, GymSweepError> {
        Ok(GymConfig::from_toml(text, origin)?)
    }

    fn set_seed(&self, config: &mut GymConfig, seed: u64) {
        config.seed = seed;
    }

    fn generations(&self, config: &GymConfig) -> u64 {
        u64::from(config.gnp.evolution.generations)
    }

    fn test_name(&self, test: &GymTest) -> String {
        match test.kind {
            GymTestKind::Test => "test".into(),
            GymTestKind::Sim1 => "sim1".into(),
            GymTestKind::Sim2 => "sim2".into(),
        }
    }

    fn rows_of(&self, test: &GymTest) -> (usize, &'static str) {
        match test.kind {
            GymTestKind::Test => (1, "r"),
            GymTestKind::Sim1 | GymTestKind::Sim2 => (test.features as usize + 1, "k"),
        }
    }

    fn row_value(row: &GymRow) -> f64 {
        row.mean
    }

    fn execute(
        &self,
        job: &Job<GymConfig>,
        tests: &[GymTest],
        control: &Control,
    ) -> Result<Outcome<Self>, GymSweepError> {
        let config = &job.config;
        let progress = |_: &crate::train::Progress| (control.on_generation)();
        let trained = train(
            config,
            &job.dir,
            &TrainOptions {
                resume: true,
                progress: &progress,
                stop: control.stop,
                deadline: None,
            },
        )?;
        let task = task_of(config)?;
        let best = &trained.best;
        let features = task.layout().features.len();
        let mut order = Vec::new();
        let mut rows = Vec::new();
        for test in tests {
            let seeds = test_seeds(test.episodes);
            let wanted = (test.features as usize).min(features);
            if test.kind != GymTestKind::Test && order.len() < wanted {
                order = usage_order(best, &task, &config.gnp, &validation_seeds(10))?;
            }
            let order = &order[..wanted.min(order.len())];
            let options = PlayOptions {
                test: test.test_mode(),
                ..PlayOptions::default()
            };
            let row = |values: &[f64]| {
                let (mean, sd) = mean_sd(values);
                GymRow { mean, sd: Some(sd) }
            };
            let test_rows = match test.kind {
                GymTestKind::Test => {
                    let played = play(best, &task, &config.gnp, &seeds, &options)?;
                    vec![row(&played.iter().map(|e| e.total).collect::<Vec<_>>())]
                }
                GymTestKind::Sim1 => simulation_one(
                    best,
                    &task,
                    &config.gnp,
                    &seeds,
                    order,
                    test.mode,
                    test.test_mode(),
                )?
                .into_iter()
                .map(|mean| GymRow { mean, sd: None })
                .collect(),
                GymTestKind::Sim2 => simulation_two(
                    best,
                    &task,
                    &config.gnp,
                    &seeds,
                    order,
                    test.mode,
                    test.test_mode(),
                )?
                .iter()
                .map(|r| row(r))
                .collect(),
            };
            rows.push(test_rows);
        }
        let s = &trained.summary;
        Ok(Outcome {
            trained: GymTrained {
                env: config.env.clone(),
                subnodes: config.gnp.program.subnodes,
                history: trained
                    .history
                    .iter()
                    .map(|r| [r.best, r.mean, r.median, r.worst])
                    .collect(),
                episodes: s.episodes,
                solved_generation: s.solved_generation,
                order,
            },
            rows,
        })
    }

    fn is_interrupted(error: &GymSweepError) -> bool {
        matches!(error, GymSweepError::Gym(Error::Interrupted))
    }

    fn is_trained(&self, dir: &Path) -> bool {
        dir.join("summary.json").is_file()
    }

    fn training_metrics(&self) -> Vec<Metric<Self>> {
        let last =
            |r: &RunResult<GymSweep>, i: usize| r.trained.history.last().map_or(0.0, |h| h[i]);
        vec![
            Metric {
                name: "train_best".into(),
                read: Box::new(move |r: &RunResult<GymSweep>| last(r, 0)),
            },
            Metric {
                name: "train_mean".into(),
                read: Box::new(move |r: &RunResult<GymSweep>| last(r, 1)),
            },
            Metric {
                name: "episodes".into(),
                read: Box::new(|r: &RunResult<GymSweep>| r.trained.episodes as f64),
            },
        ]
    }
}
