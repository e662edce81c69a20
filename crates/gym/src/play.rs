//! Playing a trained program: episodes on given seeds ([`play`]), the seeds no training uses
//! ([`test_seeds`], [`validation_seeds`]), the feature order by usage ([`usage_order`]) and the
//! paper's two fault protocols on any environment ([`simulation_one`], [`simulation_two`]).
//!
//! Invariants: every episode starts from the same copy of the program (what it learns in one
//! episode does not carry into the next), so episodes are independent and run in parallel; an
//! episode is a pure function of the program, its seed and the options: its executor stream is
//! derived from its seed, so the results do not depend on the number of threads.

use crate::error::Error;
use crate::faults::{FaultMode, FeatureSchedule, Protocol};
use crate::task::GymTask;
use gnp::seed::derive;
use gnp::{ExecParams, GnpConfig, Program, Task, run_episode};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Test episode `i` resets the environment with seed `TEST_SEEDS + i`: seeds no training uses
/// (training's are 64-bit derived seeds), the same for every program and method, and easy to
/// give to `gymnasium.make(id).reset(seed=...)`.
pub const TEST_SEEDS: u64 = 1_000_000;
/// Validation episode `i` (`run.stop_at`) uses seed `VALIDATION_SEEDS + i`.
pub const VALIDATION_SEEDS: u64 = 2_000_000;

/// `n` test seeds.
pub fn test_seeds(n: u32) -> Vec<u64> {
    (0..u64::from(n)).map(|i| TEST_SEEDS + i).collect()
}

/// Validation and confirmation sets hold at most this many episodes.
pub const VALIDATION_SPAN: u64 = 100_000;
/// Confirmation `c` of a run (`run.confirmation_episodes` = `n`) uses seeds
/// `CONFIRMATION_SEEDS + c·n ..`: new seeds for every confirmation, above the validation seeds.
pub const CONFIRMATION_SEEDS: u64 = 3_000_000;

/// `n` validation seeds.
pub fn validation_seeds(n: u32) -> Vec<u64> {
    (0..u64::from(n)).map(|i| VALIDATION_SEEDS + i).collect()
}

/// The `n` seeds of a run's confirmation number `c` (0-based).
pub fn confirmation_seeds(c: u32, n: u32) -> Vec<u64> {
    let first = CONFIRMATION_SEEDS + u64::from(c) * u64::from(n);
    (0..u64::from(n)).map(|i| first + i).collect()
}

/// How a trained program behaves in a test, by name (docs/MODEL.md, "Gymnasium environments":
/// test modes): whether Sarsa learns during the episode and whether the choice of a subnode
/// explores with the ε it was trained with or is greedy (ε = 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TestMode {
    /// Sarsa on, ε as trained: the paper's tests, and what its adaptation claim is about.
    #[default]
    Adapting,
    /// Sarsa on, ε = 0: learning re-ranks the subnodes, but nothing is explored.
    AdaptingGreedy,
    /// Sarsa off, ε as trained: the Q values the program was trained to, still exploring.
    Frozen,
    /// Sarsa off, ε = 0: always the subnode of largest Q, a fixed policy.
    FrozenGreedy,
}

impl TestMode {
    /// The modes the study and `gnprl gym test` report side by side.
    pub const NAMED: [TestMode; 3] = [
        TestMode::Adapting,
        TestMode::AdaptingGreedy,
        TestMode::FrozenGreedy,
    ];
    pub const ALL: [TestMode; 4] = [
        TestMode::Adapting,
        TestMode::AdaptingGreedy,
        TestMode::Frozen,
        TestMode::FrozenGreedy,
    ];

    pub fn name(self) -> &'static str {
        match self {
            TestMode::Adapting => "adapting",
            TestMode::AdaptingGreedy => "adapting-greedy",
            TestMode::Frozen => "frozen",
            TestMode::FrozenGreedy => "frozen-greedy",
        }
    }

    /// Whether Sarsa updates the Q values during the episode.
    pub fn learning(self) -> bool {
        matches!(self, TestMode::Adapting | TestMode::AdaptingGreedy)
    }

    /// Whether the choice is greedy (ε = 0) instead of ε as trained.
    pub fn greedy(self) -> bool {
        matches!(self, TestMode::AdaptingGreedy | TestMode::FrozenGreedy)
    }

    /// The mode of Sarsa on or off and ε as trained or 0.
    pub fn of(learning: bool, greedy: bool) -> TestMode {
        match (learning, greedy) {
            (true, false) => TestMode::Adapting,
            (true, true) => TestMode::AdaptingGreedy,
            (false, false) => TestMode::Frozen,
            (false, true) => TestMode::FrozenGreedy,
        }
    }

    /// The ε of the choices in this mode for a program trained with `trained`.
    pub fn epsilon(self, trained: f64) -> f64 {
        if self.greedy() { 0.0 } else { trained }
    }

    /// The execution parameters of `config` in this mode.
    pub fn params(self, config: &GnpConfig) -> ExecParams {
        let mut params = ExecParams::from_config(config);
        params.learning.enabled = self.learning();
        params.learning.epsilon = self.epsilon(config.learning.epsilon);
        params
    }
}

impl std::fmt::Display for TestMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for TestMode {
    type Err = gnprl_sweep::UnknownName;
    fn from_str(s: &str) -> Result<Self, gnprl_sweep::UnknownName> {
        TestMode::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| gnprl_sweep::UnknownName {
                what: "test mode",
                value: s.to_string(),
                expected: "adapting, adapting-greedy, frozen or frozen-greedy",
            })
    }
}

/// One test episode of (a copy of) `program` on a copy of `task` reset with `seed`, the
/// executor's stream the seed's own: the task as the episode left it (its return, steps,
/// error). `observer` hears every step and node.
pub(crate) fn test_episode<O: gnp::EpisodeObserver>(
    program: &Program,
    task: &GymTask,
    params: &ExecParams,
    seed: u64,
    observer: &mut O,
) -> GymTask {
    let mut program = program.clone();
    let mut task = task.clone();
    task.reset(seed);
    let mut rng = gnp::seed::rng(derive(seed, &[crate::purpose::TEST_CHOICES]));
    run_episode(&mut program, &mut task, params, &mut rng, observer);
    task
}

/// How the episodes are played.
#[derive(Clone, Debug, PartialEq)]
pub struct PlayOptions {
    /// Sarsa and ε during the episode ([`TestMode`]).
    pub test: TestMode,
    pub schedule: FeatureSchedule,
    pub mode: FaultMode,
    /// Report the return of every segment of this many steps (Simulation I), 0 for none.
    pub segment: u32,
}

impl Default for PlayOptions {
    fn default() -> Self {
        PlayOptions {
            test: TestMode::Adapting,
            schedule: FeatureSchedule::none(),
            mode: FaultMode::Zero,
            segment: 0,
        }
    }
}

/// One played episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    pub seed: u64,
    /// The episode's return.
    pub total: f64,
    pub steps: u32,
    /// The return of each segment (`PlayOptions::segment`), 0 for a segment after the end.
    pub segments: Vec<f64>,
    /// Judgments per feature.
    pub reads: Vec<u32>,
}

/// Plays `program` once per seed, each episode from the same copy of it, in parallel; an
/// episode that ended on an error of the environment is an error naming its seed and step.
pub fn play(
    program: &Program,
    template: &GymTask,
    config: &GnpConfig,
    seeds: &[u64],
    options: &PlayOptions,
) -> Result<Vec<EpisodeResult>, Error> {
    let params = options.test.params(config);
    let task = template
        .clone()
        .with_segments(options.segment)
        .with_faults(options.schedule.clone(), options.mode)?;
    seeds
        .par_iter()
        .map(|&seed| {
            let task = test_episode(program, &task, &params, seed, &mut ());
            if let Some(message) = task.error() {
                return Err(Error::Episode {
                    seed,
                    message: message.to_string(),
                });
            }
            let mut segments = task.segment_returns().to_vec();
            if options.segment > 0 {
                segments.resize(params.steps.div_ceil(options.segment) as usize, 0.0);
            }
            Ok(EpisodeResult {
                seed,
                total: task.episode_return(),
                steps: task.steps(),
                segments,
                reads: task.reads().to_vec(),
            })
        })
        .collect()
}

/// The mean and (sample) standard deviation of the episodes' returns (`gnprl_stats::MeanSd`);
/// NaN for no episode.
pub fn mean_sd(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = gnprl_stats::MeanSd::of(values.iter().copied());
    (m.mean, m.sd)
}

/// The features most read first, by the judgments of fault-free episodes on `seeds` (Sarsa on);
/// features read equally often in index order.
pub fn usage_order(
    program: &Program,
    template: &GymTask,
    config: &GnpConfig,
    seeds: &[u64],
) -> Result<Vec<usize>, Error> {
    let played = play(program, template, config, seeds, &PlayOptions::default())?;
    let features = template.layout().features.len();
    let mut reads = vec![0u64; features];
    for episode in &played {
        for (total, &r) in reads.iter_mut().zip(&episode.reads) {
            *total += u64::from(r);
        }
    }
    let mut order: Vec<usize> = (0..features).collect();
    order.sort_by(|&a, &b| reads[b].cmp(&reads[a]).then(a.cmp(&b)));
    Ok(order)
}

/// Simulation I over `order`: the mean return (over the seeds) of each of the episode's
/// `order.len() + 1` segments, segment `i` with `i` features failed (the last segment also
/// holds the steps the division leaves over).
pub fn simulation_one(
    program: &Program,
    template: &GymTask,
    config: &GnpConfig,
    seeds: &[u64],
    order: &[usize],
    mode: FaultMode,
    test: TestMode,
) -> Result<Vec<f64>, Error> {
    let steps = config.episode.steps;
    let segment = Protocol::segment(steps, order.len());
    let played = play(
        program,
        template,
        config,
        seeds,
        &PlayOptions {
            test,
            schedule: Protocol::sim1(order, steps),
            mode,
            segment,
        },
    )?;
    let mut means = vec![0.0; order.len() + 1];
    for episode in &played {
        // Steps left over by the division belong to the last segment.
        let last = order.len();
        for (i, s) in episode.segments.iter().enumerate() {
            means[i.min(last)] += s;
        }
    }
    for m in &mut means {
        *m /= played.len().max(1) as f64;
    }
    Ok(means)
}

/// Simulation II over `order`: for `k = 0..=order.len()`, the episodes' returns with the first
/// `k` features failed from half way.
pub fn simulation_two(
    program: &Program,
    template: &GymTask,
    config: &GnpConfig,
    seeds: &[u64],
    order: &[usize],
    mode: FaultMode,
    test: TestMode,
) -> Result<Vec<Vec<f64>>, Error> {
    (0..=order.len())
        .map(|k| {
            let played = play(
                program,
                template,
                config,
                seeds,
                &PlayOptions {
                    test,
                    schedule: Protocol::sim2(order, k, config.episode.steps),
                    mode,
                    segment: 0,
                },
            )?;
            Ok(played.iter().map(|e| e.total).collect())
        })
        .collect()
}
