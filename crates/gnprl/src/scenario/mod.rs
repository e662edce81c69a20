//! Testing a trained individual with faulty sensors (docs/MODEL.md, "Tests"; paper §2.5, §3.5).
//!
//! * Simulation I: one episode of 6 segments; sensors 2, 5, 6, 4, 7 fail one more per segment.
//!   Rows: the mean reward of each segment (Table 3).
//! * Simulation II: for k = 1..=5 an episode in which the first k sensors of that order fail
//!   together half way. Rows: the mean of the first halves ("no faulty sensor") and, for each k,
//!   the mean of episode k's second half (Table 4).
//! * Custom: one episode with a user's [`FaultSchedule`]; rows per interval between changes.
//!
//! [`TestSetup`] is what a test of a stored individual runs with — the program, the configuration
//! the command line resolves for it (`--config`, else `config.toml` beside it, else the defaults;
//! then `--arena`) and the arena — so that `gnprl test` and the Python package's `gnprl.test`
//! resolve it the same way.
//!
//! [`Scenario`] is the one name of these protocols: the command line, sweep plans and the
//! paper's report all use it. How a scenario runs is [`TestOptions`]: the order in which
//! Simulation I and II fail their sensors ([`FaultOrder`]; `matched` and `usage` are measured on
//! the program in a fault-free episode first, [`probe`]), and the [`TestMode`] — Sarsa on (the
//! paper's), frozen, or frozen and greedy. Every episode starts from the trained individual's Q
//! values. [`episode`] records what happens in an episode, [`mechanism`] summarises how a
//! program copes with its faults.
//!
//! Invariant: a test is a pure function of (individual, configuration, scenario, options,
//! seed); the fault order does not change an episode's seed, so orders compare on the same noise.

mod episode;
pub(crate) mod mechanism;
mod probe;

pub use episode::{EpisodeRecord, Visit, run_test_episode};
pub use mechanism::{Segment, segments};
pub use probe::{Probe, WallSide, probe};

use crate::config::{ExperimentConfig, load_arena};
use crate::error::{Error, Result};
use crate::faults::{FaultOrder, FaultSchedule};
use crate::wall::load_individual;
use gnp::Program;
use gnp::seed::derive;
use khepera::Arena;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// Which protocol to run. Serialised as `{"kind": "sim1"}` or
/// `{"kind": "custom", "faults": "1000:2", "steps": 2000}`; reading one back applies the checks
/// of [`Scenario::custom`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", try_from = "ScenarioFile")]
pub enum Scenario {
    /// Simulation I (Table 3).
    Sim1,
    /// Simulation II (Table 4).
    Sim2,
    /// A custom schedule over an episode of `steps` steps; build it with [`Scenario::custom`].
    Custom { faults: FaultSchedule, steps: u32 },
}

/// [`Scenario`] as read from a file, before its checks.
#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum ScenarioFile {
    Sim1,
    Sim2,
    Custom { faults: FaultSchedule, steps: u32 },
}

impl TryFrom<ScenarioFile> for Scenario {
    type Error = ScenarioError;

    fn try_from(file: ScenarioFile) -> Result<Scenario, ScenarioError> {
        match file {
            ScenarioFile::Sim1 => Ok(Scenario::Sim1),
            ScenarioFile::Sim2 => Ok(Scenario::Sim2),
            ScenarioFile::Custom { faults, steps } => Scenario::custom(faults, Some(steps)),
        }
    }
}

/// Steps a custom test runs after its last failure when no length is given.
pub const STEPS_AFTER_LAST_FAULT: u32 = 1000;

impl Scenario {
    /// A custom test, with its length rule: `steps`, or [`STEPS_AFTER_LAST_FAULT`] after the
    /// last failure. Refused: an empty episode, and a failure at or after its end (it would
    /// never happen, so the test would silently not be the one asked for).
    pub fn custom(faults: FaultSchedule, steps: Option<u32>) -> Result<Scenario, ScenarioError> {
        let last = faults.last_step().unwrap_or(0);
        let steps = steps.unwrap_or(last.saturating_add(STEPS_AFTER_LAST_FAULT));
        if steps == 0 {
            return Err(ScenarioError::Empty);
        }
        if let Some(&(step, sensors)) = faults.entries().iter().find(|&&(s, _)| s >= steps) {
            return Err(ScenarioError::AfterTheEnd {
                failure: format!(
                    "{step}:{}",
                    sensors
                        .iter()
                        .map(|s| s.to_string())
                        .collect::<Vec<_>>()
                        .join("+")
                ),
                steps,
            });
        }
        Ok(Scenario::Custom { faults, steps })
    }

    /// `sim1`, `sim2` or `custom`.
    pub fn name(&self) -> &'static str {
        match self {
            Scenario::Sim1 => "sim1",
            Scenario::Sim2 => "sim2",
            Scenario::Custom { .. } => "custom",
        }
    }

    /// The title of the protocol: `Simulation I`, `Simulation II`, `faults 1000:2 over 2000 steps`.
    pub fn title(&self) -> String {
        match self {
            Scenario::Sim1 => "Simulation I".into(),
            Scenario::Sim2 => "Simulation II".into(),
            Scenario::Custom { faults, steps } => format!("faults {faults} over {steps} steps"),
        }
    }

    /// The scenario's coordinate in its episodes' seeds.
    fn seed_coordinate(&self) -> u64 {
        match self {
            Scenario::Sim1 => 1,
            Scenario::Sim2 => 2,
            Scenario::Custom { .. } => 3,
        }
    }
}

impl fmt::Display for Scenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a test cannot be made as asked; the message names the value at fault.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ScenarioError {
    #[error("{0:?} is not a test; expected \"sim1\" or \"sim2\" (or a fault schedule)")]
    NotATest(String),
    #[error("length 0: expected at least 1 step")]
    Empty,
    #[error(
        "the failure {failure} is outside the episode of {steps} steps (a failure at step s needs a length above s)"
    )]
    AfterTheEnd { failure: String, steps: u32 },
}

/// `sim1` or `sim2` (a custom test needs its schedule: [`Scenario::custom`]).
impl std::str::FromStr for Scenario {
    type Err = ScenarioError;

    fn from_str(text: &str) -> Result<Scenario, ScenarioError> {
        match text.trim() {
            "sim1" => Ok(Scenario::Sim1),
            "sim2" => Ok(Scenario::Sim2),
            other => Err(ScenarioError::NotATest(other.to_string())),
        }
    }
}

/// One row of a result table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub label: String,
    /// Number of faulty sensors in the row (Tables 3 and 4: 0..=5).
    pub faulty: usize,
    pub mean_reward: f64,
}

/// How a test runs its program: the ablation of docs/MODEL.md, "Tests".
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum TestMode {
    /// Sarsa on and ε as trained: the paper's tests.
    #[default]
    Learning,
    /// Q frozen (no Sarsa); ε-greedy choices as trained.
    Frozen,
    /// Q frozen and ε = 0: always the subnode of largest Q.
    Greedy,
}

impl TestMode {
    pub const ALL: [TestMode; 3] = [TestMode::Learning, TestMode::Frozen, TestMode::Greedy];

    pub fn name(self) -> &'static str {
        match self {
            TestMode::Learning => "learning",
            TestMode::Frozen => "frozen",
            TestMode::Greedy => "greedy",
        }
    }

    /// The executor's parameters for this mode.
    pub fn apply(self, params: &mut gnp::ExecParams) {
        params.learning.enabled = self == TestMode::Learning;
        if self == TestMode::Greedy {
            params.learning.epsilon = 0.0;
        }
    }
}

/// How to run a scenario.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TestOptions {
    /// The order in which Simulation I and II fail their sensors (a custom test has its own).
    pub order: FaultOrder,
    pub mode: TestMode,
}

impl TestOptions {
    /// The paper's tests, or with Sarsa frozen (`gnprl test --no-learning`).
    pub fn learning(learning: bool) -> TestOptions {
        TestOptions {
            order: FaultOrder::Paper,
            mode: if learning {
                TestMode::Learning
            } else {
                TestMode::Frozen
            },
        }
    }
}

/// What a test produced.
#[derive(Clone, Debug)]
pub struct ScenarioResult {
    pub scenario: Scenario,
    /// The sensors Simulation I and II failed, in order (the paper's for a custom test).
    pub sensors: [usize; 5],
    /// The fault-free measurement a program-dependent order was resolved from.
    pub probe: Option<Probe>,
    pub episodes: Vec<EpisodeRecord>,
    pub rows: Vec<Row>,
}

/// Runs a scenario. `seed` is the test's seed (each episode derives its own).
pub fn run_scenario(
    program: &Program,
    arena: &Arena,
    config: &ExperimentConfig,
    scenario: &Scenario,
    options: &TestOptions,
    seed: u64,
) -> ScenarioResult {
    let t = &config.test;
    let mode = options.mode;
    let episode_seed = |k: u64| derive(seed, &[scenario.seed_coordinate(), k]);
    let (sensors, probe) = match (scenario, options.order.fixed()) {
        (Scenario::Custom { .. }, _) => (crate::faults::PAPER_FAULT_ORDER, None),
        (_, Some(sensors)) => (sensors, None),
        (_, None) => {
            let probe = probe(program, arena, config, mode, seed);
            (probe.order(options.order), Some(probe))
        }
    };
    let (episodes, rows) = match scenario {
        Scenario::Sim1 => {
            let segment = t.sim1_segment;
            let episode = run_test_episode(
                program,
                arena,
                config,
                FaultSchedule::simulation_one_in(&sensors, segment),
                segment * 6,
                mode,
                episode_seed(0),
            )
            .with_k(0);
            let rows = (0..6)
                .map(|i| Row {
                    label: faulty_label(i as usize),
                    faulty: i as usize,
                    mean_reward: episode.mean(i * segment, (i + 1) * segment),
                })
                .collect();
            (vec![episode], rows)
        }
        Scenario::Sim2 => {
            let episodes: Vec<EpisodeRecord> = (1..=5u32)
                .map(|k| {
                    run_test_episode(
                        program,
                        arena,
                        config,
                        FaultSchedule::simulation_two_in(&sensors, k as usize, t.sim2_fault_at),
                        t.sim2_steps,
                        mode,
                        episode_seed(u64::from(k)),
                    )
                    .with_k(k)
                })
                .collect();
            let before = episodes
                .iter()
                .map(|e| e.mean(0, t.sim2_fault_at))
                .sum::<f64>()
                / episodes.len() as f64;
            let mut rows = vec![Row {
                label: faulty_label(0),
                faulty: 0,
                mean_reward: before,
            }];
            rows.extend(episodes.iter().map(|e| Row {
                label: faulty_label(e.k as usize),
                faulty: e.k as usize,
                mean_reward: e.mean(t.sim2_fault_at, t.sim2_steps),
            }));
            (episodes, rows)
        }
        Scenario::Custom { faults, steps } => {
            let episode = run_test_episode(
                program,
                arena,
                config,
                faults.clone(),
                *steps,
                mode,
                episode_seed(0),
            )
            .with_k(0);
            let rows = interval_bounds(faults, *steps)
                .windows(2)
                .map(|w| {
                    let now = faults.faults_at(w[0]);
                    Row {
                        label: format!("steps {}-{} (faulty: {now})", w[0] + 1, w[1]),
                        faulty: now.len(),
                        mean_reward: episode.mean(w[0], w[1]),
                    }
                })
                .collect();
            (vec![episode], rows)
        }
    };
    ScenarioResult {
        scenario: scenario.clone(),
        sensors,
        probe,
        episodes,
        rows,
    }
}

/// The 0-based step bounds of a custom test's rows, `0, ..., steps`: a row per interval between
/// changes of the faulty set.
pub(crate) fn interval_bounds(schedule: &FaultSchedule, steps: u32) -> Vec<u32> {
    let mut bounds: Vec<u32> = std::iter::once(0)
        .chain(
            schedule
                .entries()
                .iter()
                .map(|&(s, _)| s)
                .filter(|&s| s > 0 && s < steps),
        )
        .collect();
    bounds.push(steps);
    bounds.dedup();
    bounds
}

impl Scenario {
    /// The rows the test gives: 6 for Simulation I and II (0..=5 faulty sensors), one per
    /// interval between changes of the faulty set for a custom test.
    pub fn row_count(&self) -> usize {
        match self {
            Scenario::Sim1 | Scenario::Sim2 => 6,
            Scenario::Custom { faults, steps } => interval_bounds(faults, *steps).len() - 1,
        }
    }
}

/// A stored individual ready to be tested: the program, the configuration and the arena a test
/// of it uses.
#[derive(Clone, Debug)]
pub struct TestSetup {
    pub program: Program,
    pub config: ExperimentConfig,
    pub arena: Arena,
}

impl TestSetup {
    /// Loads the individual file `individual` (`best.json`) and what a test of it runs with (see
    /// [`test_config`]). Refused: an individual that the configuration cannot run (an adaptive
    /// configuration keeping as many subnodes selectable as the individual has).
    pub fn load(individual: &Path, config: Option<&Path>, arena: Option<&str>) -> Result<Self> {
        let program = load_individual(individual)?;
        let config = test_config(individual, config, arena)?;
        if config.program.subnodes.is_adaptive()
            && program.subnodes() <= config.adaptive.base_subnodes
        {
            return Err(Error::InFile {
                path: individual.display().to_string(),
                message: format!(
                    "the individual has {} subnodes per node, but the adaptive configuration keeps {} selectable (adaptive.base_subnodes); test it with the config.toml of its own run",
                    program.subnodes(),
                    config.adaptive.base_subnodes
                ),
            });
        }
        let arena = load_arena(&config.task.arena)?;
        Ok(TestSetup {
            program,
            config,
            arena,
        })
    }

    /// Runs `scenario` on the individual ([`run_scenario`]).
    pub fn run(&self, scenario: &Scenario, options: &TestOptions, seed: u64) -> ScenarioResult {
        run_scenario(
            &self.program,
            &self.arena,
            &self.config,
            scenario,
            options,
            seed,
        )
    }
}

/// The configuration a test of the individual file `individual` uses: the file `config`, else
/// `config.toml` beside the individual if there is one, else the defaults; then `arena` in place
/// of the configuration's arena. Validated; an error names the file the values came from.
pub fn test_config(
    individual: &Path,
    config: Option<&Path>,
    arena: Option<&str>,
) -> Result<ExperimentConfig> {
    let beside = individual.parent().map(|d| d.join("config.toml"));
    let file = match config {
        Some(p) => Some(p.to_path_buf()),
        None => beside.filter(|p| p.is_file()),
    };
    let defaults = ExperimentConfig::default();
    let mut c = match &file {
        Some(path) => defaults.overlaid_with_file_unvalidated(path)?,
        None => defaults,
    };
    if let Some(a) = arena {
        c.task.arena = a.to_string();
    }
    c.validate().map_err(|e| Error::Layered {
        error: Box::new(e),
        origin: match &file {
            Some(path) => format!("the test configuration {}", path.display()),
            None => "the test configuration".to_string(),
        },
    })?;
    Ok(c)
}

/// The paper's row labels.
pub fn faulty_label(faulty: usize) -> String {
    match faulty {
        0 => "No faulty sensor".to_string(),
        1 => "1 faulty sensor".to_string(),
        n => format!("{n} faulty sensors"),
    }
}

/// `rewards.csv`: `scenario,k,step,reward,faulty` with 1-based steps and faulty sensors as `2+5`.
pub fn rewards_csv(results: &[ScenarioResult]) -> String {
    let mut s = String::from("scenario,k,step,reward,faulty\n");
    for result in results {
        for episode in &result.episodes {
            for t in &episode.trace {
                let faulty = if t.faults.is_empty() {
                    "none".to_string()
                } else {
                    t.faults
                        .iter()
                        .map(|i| i.to_string())
                        .collect::<Vec<_>>()
                        .join("+")
                };
                s.push_str(&format!(
                    "{},{},{},{},{}\n",
                    result.scenario.name(),
                    episode.k,
                    t.step + 1,
                    t.reward,
                    faulty
                ));
            }
        }
    }
    s
}
