//! The wall-following task in a sweep: [`WallSweep`], the [`gnprl_sweep::Task`] that trains a
//! run with [`crate::train`] and tests its program with the plan's [`Test`]s (Simulation I and
//! II in each fault order, custom schedules). The sweep itself — plans, claims, leases, status,
//! merge — is the `gnprl_sweep` crate's and knows nothing of walls; the paper's report is
//! registered on top ([`crate::paper::PaperReport`]).
//!
//! What a wall run leaves in its directory: the training files of [`crate::train`] (`config.toml`,
//! `generations.csv`, `best.json`, `summary.json`, `checkpoint.json`), `rewards.csv` (every
//! test's per-step rewards) and the sweep's `result.json` ([`WallRun`] beside the tests' rows).
//!
//! Invariants: a wall run is a pure function of its job (configuration and seed); a run whose
//! training finished (its committed form) is tested without training again; `result.json` files
//! written by earlier versions (with `sim1`, `sim2` and `custom` fields) still read.

mod protocol;
mod upgrade;

pub use gnprl_sweep::claim::CLAIM_FILE;
pub use gnprl_sweep::{
    DEFAULT_LEASE, Found, Holder, PlanError, Progress, RunOptions, RunReport, RunState, Selection,
    SweepSpec, ranges,
};
pub use protocol::{CustomTest, Test, WallTests};
pub use upgrade::{Upgraded, upgrade};

use crate::config::{ExperimentConfig, Preset, Subnodes, load_arena};
use crate::error::{Error, Result};
use crate::scenario::{Probe, Row, Scenario, ScenarioResult, rewards_csv, run_scenario};
use crate::seeds;
use crate::train::{GenerationRow, TrainOptions, train};
use gnp::seed::derive;
use gnprl_sweep::{Column, Control, Invalid, KeyError, KeyValue, Metric, Outcome, Report};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A sweep plan of the wall task (`plan.json`).
pub type SweepPlan = gnprl_sweep::SweepPlan<WallSweep>;
/// One run of a wall plan.
pub type Job = gnprl_sweep::Job<ExperimentConfig>;
/// A finished wall run (`result.json`).
pub type RunResult = gnprl_sweep::RunResult<WallSweep>;
/// A merged wall sweep.
pub type Merged = gnprl_sweep::Merged<WallSweep>;

/// What a finished wall run records beside its tests' rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallRun {
    pub subnodes: Subnodes,
    pub history: Vec<GenerationRow>,
    /// Simulation I (the paper's order) reward per step.
    pub sim1_rewards: Vec<f64>,
    /// Simulation II (the paper's order) with five faulty sensors, reward per step.
    pub sim2_k5_rewards: Vec<f64>,
    /// The fault-free probe, when a test's fault order needed one (`matched`, `usage`): the
    /// program's wall side and its judgments per sensor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probe: Option<Probe>,
}

/// The wall-following task as a sweep task, with the reports a layer above registered.
#[derive(Clone, Default)]
pub struct WallSweep {
    reports: Vec<&'static dyn Report<WallSweep>>,
}

impl std::fmt::Debug for WallSweep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = self.reports.iter().map(|r| r.name()).collect();
        f.debug_struct("WallSweep")
            .field("reports", &names)
            .finish()
    }
}

impl WallSweep {
    /// The task with these reports registered (the paper's: [`crate::paper::sweep_task`]).
    pub fn with_reports(reports: Vec<&'static dyn Report<WallSweep>>) -> WallSweep {
        WallSweep { reports }
    }

    /// Reads `plan.json` of a sweep directory.
    pub fn load_plan(&self, dir: &Path) -> Result<SweepPlan> {
        SweepPlan::load(self, dir)
    }

    /// Plans `spec` (read from `spec_dir`): its base configuration, then every grid point.
    pub fn plan_spec(&self, spec: &SweepSpec, spec_dir: &Path) -> Result<SweepPlan> {
        let base = gnprl_sweep::Task::base_config(
            self,
            spec.preset.as_deref(),
            spec.base_path(spec_dir).as_deref(),
        )?;
        spec.plan(self, &base, spec_dir).map_err(Error::from)
    }

    /// Runs the selected runs of the sweep in `dir` ([`gnprl_sweep::run_plan`]).
    pub fn run(&self, dir: &Path, selection: Selection, options: &RunOptions) -> Result<RunReport> {
        let plan = self.load_plan(dir)?;
        gnprl_sweep::run_plan(self, &plan, dir, selection, options)
    }

    /// Merges the sweep in `dir` ([`gnprl_sweep::merge`]).
    pub fn merge(&self, dir: &Path) -> Result<Merged> {
        gnprl_sweep::merge(self, dir)
    }

    /// The state of every run of the sweep in `dir`.
    pub fn status(
        &self,
        dir: &Path,
        lease: std::time::Duration,
    ) -> Result<(SweepPlan, Vec<RunState>)> {
        gnprl_sweep::status(self, dir, lease)
    }
}

impl gnprl_sweep::Task for WallSweep {
    type Config = ExperimentConfig;
    type Test = Test;
    type Row = Row;
    type Trained = WallRun;
    type Error = Error;

    const NAME: &'static str = "wall";
    const UNNAMED_PLANS: bool = true;
    const SEED_KEY: &'static str = "run.seed";

    fn tests(&self, section: &toml::Table) -> std::result::Result<Vec<Test>, Invalid> {
        let keys: WallTests = toml::Value::Table(section.clone())
            .try_into()
            .map_err(|e: toml::de::Error| e.message().to_string())?;
        keys.resolve()
    }

    fn base_config(&self, preset: Option<&str>, base: Option<&Path>) -> Result<ExperimentConfig> {
        let preset = preset.map(|name| name.parse::<Preset>()).transpose()?;
        let config = preset.map_or_else(ExperimentConfig::default, Preset::config);
        match base {
            Some(path) => config.overlaid_with_file_unvalidated(path),
            None => Ok(config),
        }
    }

    fn with_keys(
        &self,
        config: &ExperimentConfig,
        keys: &[KeyValue],
    ) -> std::result::Result<ExperimentConfig, KeyError> {
        use crate::config::KeyError as K;
        config.with_keys(keys).map_err(|e| match e {
            K::Type(message) => KeyError::Type(message),
            e @ K::Overridden { .. } => KeyError::Overridden(e.to_string()),
            e => KeyError::Key(e.to_string()),
        })
    }

    fn validate(&self, config: &ExperimentConfig) -> std::result::Result<(), Invalid> {
        config.validate().map_err(|e| e.to_string().into())
    }

    fn resolve(&self, config: &mut ExperimentConfig, spec_dir: &Path) -> Result<()> {
        config.resolve_arena(spec_dir).map(|_| ())
    }

    fn config_to_toml(&self, config: &ExperimentConfig) -> String {
        config.to_toml()
    }

    fn config_from_toml(&self, text: &str, origin: &str) -> Result<ExperimentConfig> {
        ExperimentConfig::from_toml_str(text, origin)
    }

    fn set_seed(&self, config: &mut ExperimentConfig, seed: u64) {
        config.run.seed = seed;
    }

    fn generations(&self, config: &ExperimentConfig) -> u64 {
        u64::from(config.evolution.generations)
    }

    fn reports(&self) -> &[&dyn Report<Self>] {
        &self.reports
    }

    fn test_name(&self, test: &Test) -> String {
        test.name.clone()
    }

    fn rows_of(&self, test: &Test) -> (usize, &'static str) {
        // Simulation I and II rows are named by their faulty sensors, a custom test's by order.
        let letter = match test.scenario {
            Scenario::Sim1 | Scenario::Sim2 => "k",
            Scenario::Custom { .. } => "r",
        };
        (test.scenario.row_count(), letter)
    }

    fn row_value(row: &Row) -> f64 {
        row.mean_reward
    }

    fn execute(&self, job: &Job, tests: &[Test], control: &Control) -> Result<Outcome<Self>> {
        let config = &job.config;
        let arena = load_arena(&config.task.arena)?;
        let progress = |_: &crate::train::Progress| (control.on_generation)();
        let trained = train(
            config,
            &arena,
            &job.dir,
            &TrainOptions {
                resume: true,
                progress: &progress,
                stop: control.stop,
            },
        )?;
        let test_seed = derive(config.run.seed, &[seeds::TEST]);
        let outcomes: Vec<ScenarioResult> = tests
            .iter()
            .map(|t| {
                run_scenario(
                    &trained.best,
                    &arena,
                    config,
                    &t.scenario,
                    &t.options(),
                    test_seed,
                )
            })
            .collect();
        gnprl_io::write_atomic(
            &job.dir.join("rewards.csv"),
            rewards_csv(&outcomes).as_bytes(),
        )?;
        let paper_outcome = |wanted: &Scenario| {
            tests
                .iter()
                .zip(&outcomes)
                .find(|(t, _)| t.scenario == *wanted && t.order.is_paper())
                .map(|(_, r)| r)
        };
        let (sim1, sim2) = (
            paper_outcome(&Scenario::Sim1),
            paper_outcome(&Scenario::Sim2),
        );
        let trained = WallRun {
            subnodes: config.program.subnodes,
            history: trained.history,
            sim1_rewards: sim1
                .map(|r| r.episodes[0].rewards().collect())
                .unwrap_or_default(),
            sim2_k5_rewards: sim2
                .and_then(|r| r.episodes.iter().find(|e| e.k == 5))
                .map(|e| e.rewards().collect())
                .unwrap_or_default(),
            probe: outcomes.iter().find_map(|r| r.probe.clone()),
        };
        Ok(Outcome {
            trained,
            rows: outcomes.into_iter().map(|r| r.rows).collect(),
        })
    }

    fn is_interrupted(error: &Error) -> bool {
        matches!(error, Error::Interrupted)
    }

    fn parse_result(
        &self,
        text: &str,
        job: &Job,
        tests: &[Test],
    ) -> std::result::Result<RunResult, Invalid> {
        match serde_json::from_str::<RunResult>(text) {
            Ok(result) => Ok(result),
            Err(e) => match serde_json::from_str::<LegacyResult>(text) {
                Ok(legacy) => Ok(legacy.upgraded(job, tests)),
                Err(_) => Err(e.to_string().into()),
            },
        }
    }

    fn is_trained(&self, dir: &Path) -> bool {
        dir.join("summary.json").is_file()
    }

    fn training_metrics(&self) -> Vec<Metric<Self>> {
        vec![
            Metric {
                name: "train_best".into(),
                read: Box::new(|r: &RunResult| r.trained.final_best()),
            },
            Metric {
                name: "train_mean".into(),
                read: Box::new(|r: &RunResult| r.trained.history.last().map_or(0.0, |h| h.mean)),
            },
        ]
    }

    /// The wall side the probe measured (left or right), when a test's fault order needed one.
    fn run_columns(&self, results: &[(usize, RunResult)]) -> Vec<Column<Self>> {
        if !results.iter().any(|(_, r)| r.trained.probe.is_some()) {
            return Vec::new();
        }
        vec![Column {
            name: "side".into(),
            read: Box::new(|r: &RunResult| {
                r.trained
                    .probe
                    .as_ref()
                    .map_or(String::new(), |p| p.side.name().to_string())
            }),
        }]
    }
}

impl WallRun {
    /// Best fitness of the last generation.
    pub fn final_best(&self) -> f64 {
        self.history.last().map_or(0.0, |h| h.best)
    }
}

/// `result.json` as earlier versions wrote it: the paper's two tests as fields of their own, the
/// others in `custom`, and the kind of program as a number (0 for adaptive).
#[derive(Deserialize)]
struct LegacyResult {
    run: u32,
    seed: u64,
    history: Vec<GenerationRow>,
    sim1: Vec<Row>,
    sim2: Vec<Row>,
    sim1_rewards: Vec<f64>,
    sim2_k5_rewards: Vec<f64>,
    #[serde(default)]
    custom: Vec<gnprl_sweep::TestRows<Row>>,
    #[serde(default)]
    probe: Option<Probe>,
}

impl LegacyResult {
    fn upgraded(self, job: &Job, tests: &[Test]) -> RunResult {
        let rows = |name: &str| match name {
            "sim1" => self.sim1.clone(),
            "sim2" => self.sim2.clone(),
            _ => self
                .custom
                .iter()
                .find(|c| c.name == name)
                .map(|c| c.rows.clone())
                .unwrap_or_default(),
        };
        RunResult {
            run: self.run,
            seed: self.seed,
            tests: tests
                .iter()
                .map(|t| gnprl_sweep::TestRows {
                    name: t.name.clone(),
                    rows: rows(&t.name),
                })
                .collect(),
            trained: WallRun {
                subnodes: job.config.program.subnodes,
                history: self.history,
                sim1_rewards: self.sim1_rewards,
                sim2_k5_rewards: self.sim2_k5_rewards,
                probe: self.probe,
            },
        }
    }
}
