//! The data model the sweep and its tasks share — [`SweepPlan`] (its points and [`Axis`]es),
//! [`Job`], [`RunResult`] — and the plug: [`Task`], how a task joins the sweep (its
//! configurations read, keyed, checked and written, its tests, training and testing one run, the
//! numbers a merge tabulates), and [`Report`], a report a layer above registers for plans that
//! ask for it by name. The behaviour is elsewhere: planning in [`crate::expand`], reading and
//! writing plans in [`crate::plan`], running in [`crate::run`].
//!
//! Invariants a task keeps, on which the sweep's own rely: a run is a pure function of its job
//! (configuration and seed), so two workers that run it write the same bytes; `config_to_toml`
//! followed by `config_from_toml` gives the same configuration back; a task writes into a run's
//! directory only while [`Task::execute`] runs (the sweep holds the run's claim then).

use gnp::seed::derive;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::fmt::Debug;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// One swept key and its values, as given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub key: String,
    /// The values as written in directory names and tables (`0.1`, `adaptive`, `maze`).
    pub labels: Vec<String>,
}

/// One grid point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Its directory under `runs/`: `key=value` per axis, joined by `,`.
    pub name: String,
    /// Its value index on each axis.
    pub coordinates: Vec<usize>,
    /// The full configuration (TOML) of its runs; the seed is set per run ([`Task::set_seed`]).
    pub config: String,
}

/// The expanded sweep (`plan.json`) of a task `T`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, bound = "")]
pub struct SweepPlan<T: Task> {
    pub format: String,
    pub version: u32,
    /// The task the plan is for ([`Task::NAME`]); none in plans of a task that reads unnamed
    /// plans ([`Task::UNNAMED_PLANS`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task: Option<String>,
    pub name: String,
    pub seed: u64,
    pub runs_per_point: u32,
    /// The named starting configuration the spec gave (the task's preset), if any.
    pub preset: Option<String>,
    /// The report the plan asks for, one the task's layer registered ([`Task::reports`]).
    pub report: Option<String>,
    pub axes: Vec<Axis>,
    pub tests: Vec<T::Test>,
    pub points: Vec<Point>,
}

/// Plans are equal when every field is (a derived `PartialEq` would ask it of the task too).
impl<T: Task> PartialEq for SweepPlan<T> {
    fn eq(&self, other: &Self) -> bool {
        self.format == other.format
            && self.version == other.version
            && self.task == other.task
            && self.name == other.name
            && self.seed == other.seed
            && self.runs_per_point == other.runs_per_point
            && self.preset == other.preset
            && self.report == other.report
            && self.axes == other.axes
            && self.tests == other.tests
            && self.points == other.points
    }
}

/// One run of a plan: everything needed to execute it.
#[derive(Clone, Debug)]
pub struct Job<C> {
    pub index: usize,
    pub point: usize,
    pub run: u32,
    /// The run's seed, already in `config`.
    pub seed: u64,
    pub dir: PathBuf,
    pub config: C,
}

/// Everything one finished run contributes (`result.json`): its run number and seed, the task's
/// record of its training, and each test's rows under the test's name.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct RunResult<T: Task> {
    pub run: u32,
    pub seed: u64,
    #[serde(flatten)]
    pub trained: T::Trained,
    /// The plan's tests, in its order.
    pub tests: Vec<TestRows<T::Row>>,
}

/// The rows of one test of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Serialize + serde::de::DeserializeOwned")]
pub struct TestRows<R> {
    pub name: String,
    pub rows: Vec<R>,
}

impl<T: Task> PartialEq for RunResult<T> {
    fn eq(&self, other: &Self) -> bool {
        self.run == other.run
            && self.seed == other.seed
            && self.trained == other.trained
            && self.tests == other.tests
    }
}

impl<T: Task> RunResult<T> {
    /// The rows of the test named `name`; none if the run has no such test.
    pub fn rows(&self, name: &str) -> &[T::Row] {
        self.tests
            .iter()
            .find(|t| t.name == name)
            .map_or(&[], |t| &t.rows)
    }
}

/// A dotted configuration key and its value, as `[set]` and `[grid]` give them.
pub type KeyValue = (String, toml::Value);

/// Why keys cannot be laid over a configuration, as a task says it; the sweep adds the spec's
/// section (`set`, `grid`) in front.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    /// A key the configuration does not have, or a value it cannot take; the message starts
    /// with the key (`learning.alpah: not a configuration key`).
    #[error("{0}")]
    Key(String),
    /// A value of the wrong type for its key; the message names the key.
    #[error("{0}")]
    Type(String),
    /// Two keys that set the same value differently (a shorthand and the key it sets): the
    /// point's keys together are at fault, not one of them.
    #[error("{0}")]
    Overridden(String),
}

/// How a running task reports and stops.
pub struct Control<'a> {
    /// Set when the run must stop (Ctrl-C): the task returns its interrupted error, keeping its
    /// checkpoint.
    pub stop: Option<&'a AtomicBool>,
    /// Called once per generation trained: progress, and the claim's heartbeat.
    pub on_generation: &'a (dyn Fn() + Sync),
}

/// What a task's [`execute`](Task::execute) returns for one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome<T: Task> {
    /// The task's record of the training (and whatever its tests measured beside their rows).
    pub trained: T::Trained,
    /// Each test's rows, in the order of the tests it was given.
    pub rows: Vec<Vec<T::Row>>,
}

/// A stable 64-bit hash of a point name (FNV-1a), the point's coordinate in its runs' seeds.
fn name_key(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The seed of run `run` of the point named `point`: derived from the master seed, the point's
/// name and the run number, so that growing a grid or adding runs keeps every existing run's.
pub fn run_seed(master: u64, point: &str, run: u32) -> u64 {
    derive(master, &[name_key(point), u64::from(run)])
}

/// How a metric or column reads a finished run.
pub type Read<T, V> = Box<dyn Fn(&RunResult<T>) -> V>;

/// One number per finished run, as `runs.csv` and `summary.csv` hold it.
pub struct Metric<T: Task> {
    pub name: String,
    pub read: Read<T, f64>,
}

/// One text column per finished run in `runs.csv` (after `seed`), empty for a run without it.
pub struct Column<T: Task> {
    pub name: String,
    pub read: Read<T, String>,
}

/// A task the sweep can plan, run and merge.
pub trait Task: Sync + Sized {
    /// One run's configuration.
    type Config: Clone + Debug + PartialEq + Send + Sync;
    /// One test every trained program of a plan gets, as `plan.json` stores it.
    type Test: Clone + Debug + PartialEq + Serialize + DeserializeOwned + Send + Sync;
    /// One row of a test's results (a fault level, a schedule's segment).
    type Row: Clone + Debug + PartialEq + Serialize + DeserializeOwned + Send + Sync;
    /// What a finished run records beside its tests' rows (`result.json`): its kind of program,
    /// its training history, curves its report draws.
    type Trained: Clone + Debug + PartialEq + Serialize + DeserializeOwned + Send + Sync;
    /// The task's errors; the sweep's own convert into them.
    type Error: std::error::Error + From<crate::Error> + Send + Sync + 'static;

    /// The task's name, as a plan's `task` says it.
    const NAME: &'static str;
    /// Whether this task reads plans that name no task (the wall's: plans written before plans
    /// named their task have none).
    const UNNAMED_PLANS: bool = false;

    /// The key of a configuration's run seed (`run.seed`): every run's seed derives from the
    /// spec's master seed, so it is neither set nor swept.
    const SEED_KEY: &'static str;

    // ----- planning -----

    /// The spec's tests, read from its task section (what the spec has beside the sweep's own
    /// keys); the message of an error names the key.
    fn tests(&self, section: &toml::Table) -> Result<Vec<Self::Test>, crate::Invalid>;
    /// The configuration a spec starts from (its `preset`, then its `base` file relative to
    /// `spec_dir`); not validated yet.
    fn base_config(
        &self,
        preset: Option<&str>,
        base: Option<&Path>,
    ) -> Result<Self::Config, Self::Error>;
    /// `config` with `keys` laid over it, in order; not validated.
    fn with_keys(&self, config: &Self::Config, keys: &[KeyValue])
    -> Result<Self::Config, KeyError>;
    /// Checks a configuration; the message names the key and the value.
    fn validate(&self, config: &Self::Config) -> Result<(), crate::Invalid>;
    /// Makes a configuration independent of the directory it was planned from (a relative file
    /// it names becomes absolute) and checks that what it names exists.
    fn resolve(&self, config: &mut Self::Config, spec_dir: &Path) -> Result<(), Self::Error>;
    fn config_to_toml(&self, config: &Self::Config) -> String;
    /// Reads (and validates) a configuration; `origin` names the text in errors.
    fn config_from_toml(&self, text: &str, origin: &str) -> Result<Self::Config, Self::Error>;
    fn set_seed(&self, config: &mut Self::Config, seed: u64);
    /// The seed of run `run` of the point named `point` under the master seed: [`run_seed`]
    /// unless the task's experiment pairs its runs otherwise (the same seed for run `r` of
    /// every point).
    fn run_seed(&self, master: u64, point: &str, run: u32) -> u64 {
        run_seed(master, point, run)
    }
    /// Generations a run of `config` trains, for progress.
    fn generations(&self, config: &Self::Config) -> u64;
    /// The reports plans may ask for by name (`report = "paper"`).
    fn reports(&self) -> &[&dyn Report<Self>] {
        &[]
    }

    // ----- tests -----

    /// The name a test's columns carry (`sim1`, `sim2_matched`, a custom test's name).
    fn test_name(&self, test: &Self::Test) -> String;
    /// Rows the test gives, and the letter their columns carry (`sim1_k0` .. `sim1_k5`).
    fn rows_of(&self, test: &Self::Test) -> (usize, &'static str);
    /// The number a row contributes to the merged tables.
    fn row_value(row: &Self::Row) -> f64;

    // ----- running -----

    /// Trains the job's run (resuming its checkpoint) and tests the trained program with each
    /// of `tests`. Writes the task's files into `job.dir`; the sweep writes `result.json` after.
    fn execute(
        &self,
        job: &Job<Self::Config>,
        tests: &[Self::Test],
        control: &Control,
    ) -> Result<Outcome<Self>, Self::Error>;
    /// Whether an error is the interruption [`Control::stop`] asked for.
    fn is_interrupted(error: &Self::Error) -> bool;
    /// Reads a finished run's `result.json`; a task overrides this to read the forms earlier
    /// versions wrote.
    fn parse_result(
        &self,
        text: &str,
        _job: &Job<Self::Config>,
        _tests: &[Self::Test],
    ) -> Result<RunResult<Self>, crate::Invalid> {
        serde_json::from_str(text).map_err(|e| e.to_string().into())
    }

    // ----- status -----

    /// Whether the run in `dir` finished training (its committed form), tests or not.
    fn is_trained(&self, dir: &Path) -> bool;
    /// The generation a stopped run in `dir` resumes from, if it left a checkpoint: by default
    /// the `generation` of its `checkpoint.json`, where the workspace's trainers keep it.
    fn checkpoint_generation(&self, dir: &Path) -> Option<u32> {
        #[derive(Deserialize)]
        struct Head {
            generation: u32,
        }
        let text = std::fs::read_to_string(dir.join(gnprl_io::run_dir::CHECKPOINT_FILE)).ok()?;
        serde_json::from_str::<Head>(&text)
            .ok()
            .map(|h| h.generation)
    }

    // ----- merging -----

    /// The training's numbers per run, before the tests'; the first is the headline of the
    /// tables and plots (`train_best`).
    fn training_metrics(&self) -> Vec<Metric<Self>>;
    /// Text columns of `runs.csv` for these results (the wall side a probe measured); none by
    /// default.
    fn run_columns(&self, _results: &[(usize, RunResult<Self>)]) -> Vec<Column<Self>> {
        Vec::new()
    }
}

/// A report that a layer above the task registers ([`Task::reports`]) and a plan asks for by
/// name; the sweep checks at planning (and when it reads a plan) that the plan has the shape the
/// report reads. Writing it is the registering layer's, after a merge.
pub trait Report<T: Task>: Sync {
    fn name(&self) -> &'static str;
    /// Whether `plan` is one this report can be written for; the message says what it needs.
    fn check(&self, plan: &SweepPlan<T>) -> Result<(), crate::Invalid>;
}
