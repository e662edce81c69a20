//! Testing a trained individual with faulty sensors (SPEC §5, paper §2.5 and §3.5).
//!
//! * Simulation I: one episode of 6 segments; sensors 2, 5, 6, 4, 7 fail one more per segment.
//!   Rows: the mean reward of each segment (Table 3).
//! * Simulation II: for k = 1..=5 an episode in which the first k sensors of that order fail
//!   together half way. Rows: the mean of the first halves ("no faulty sensor") and, for each k,
//!   the mean of episode k's second half (Table 4).
//! * Custom: one episode with a user's [`FaultSchedule`]; rows per interval between changes.
//!
//! Sarsa stays on (unless frozen): every episode starts from the trained individual's Q values.
//! Invariant: a test is a pure function of (individual, configuration, scenario, seed).

use crate::config::ExperimentConfig;
use crate::wall::{FaultSchedule, StepTrace, WallTask};
use gnp::seed::derive;
use gnp::{ExecParams, Program, Task, run_episode, seed};
use khepera::Arena;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Which protocol to run.
#[derive(Clone, Debug, PartialEq)]
pub enum Scenario {
    Sim1,
    Sim2,
    /// A custom schedule over an episode of `steps` steps.
    Custom {
        schedule: FaultSchedule,
        steps: u32,
    },
}

impl Scenario {
    pub fn name(&self) -> &'static str {
        match self {
            Scenario::Sim1 => "sim1",
            Scenario::Sim2 => "sim2",
            Scenario::Custom { .. } => "custom",
        }
    }

    fn id(&self) -> u64 {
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

/// One test episode.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeRecord {
    /// Simulation II's k (sensors failing); 0 for the others.
    pub k: u32,
    pub trace: Vec<StepTrace>,
}

impl EpisodeRecord {
    pub fn rewards(&self) -> impl Iterator<Item = f64> + '_ {
        self.trace.iter().map(|t| t.reward)
    }

    /// Mean reward of 0-based steps `from..to`.
    pub fn mean(&self, from: u32, to: u32) -> f64 {
        let slice = &self.trace[from as usize..to as usize];
        slice.iter().map(|t| t.reward).sum::<f64>() / slice.len().max(1) as f64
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

/// What a test produced.
#[derive(Clone, Debug)]
pub struct ScenarioResult {
    pub scenario: Scenario,
    pub episodes: Vec<EpisodeRecord>,
    pub rows: Vec<Row>,
}

/// Runs one test episode of `steps` steps with `schedule`; returns its trace.
pub fn run_test_episode(
    program: &Program,
    arena: &Arena,
    config: &ExperimentConfig,
    schedule: FaultSchedule,
    steps: u32,
    learning: bool,
    episode_seed: u64,
) -> Vec<StepTrace> {
    let mut program = program.clone();
    let mut task = WallTask::new(arena, &config.sim, &config.task)
        .with_faults(schedule)
        .with_trace();
    task.reset(derive(episode_seed, &[0]));
    let mut params = ExecParams::from_config(&config.gnp());
    params.steps = steps;
    params.learning.enabled = learning;
    let mut rng = seed::rng(derive(episode_seed, &[1]));
    run_episode(&mut program, &mut task, &params, &mut rng, &mut ());
    task.trace().to_vec()
}

/// Runs a scenario. `seed` is the test's seed (each episode derives its own).
pub fn run_scenario(
    program: &Program,
    arena: &Arena,
    config: &ExperimentConfig,
    scenario: &Scenario,
    learning: bool,
    seed: u64,
) -> ScenarioResult {
    let t = &config.test;
    let episode_seed = |k: u64| derive(seed, &[scenario.id(), k]);
    let (episodes, rows) = match scenario {
        Scenario::Sim1 => {
            let segment = t.sim1_segment;
            let trace = run_test_episode(
                program,
                arena,
                config,
                FaultSchedule::simulation_one(segment),
                segment * 6,
                learning,
                episode_seed(0),
            );
            let episode = EpisodeRecord { k: 0, trace };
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
                .map(|k| EpisodeRecord {
                    k,
                    trace: run_test_episode(
                        program,
                        arena,
                        config,
                        FaultSchedule::simulation_two(k as usize, t.sim2_fault_at),
                        t.sim2_steps,
                        learning,
                        episode_seed(u64::from(k)),
                    ),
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
        Scenario::Custom { schedule, steps } => {
            let trace = run_test_episode(
                program,
                arena,
                config,
                schedule.clone(),
                *steps,
                learning,
                episode_seed(0),
            );
            let episode = EpisodeRecord { k: 0, trace };
            let rows = interval_bounds(schedule, *steps)
                .windows(2)
                .map(|w| {
                    let faults = schedule.faults_at(w[0]);
                    Row {
                        label: format!("steps {}-{} (faulty: {faults})", w[0] + 1, w[1]),
                        faulty: faults.len(),
                        mean_reward: episode.mean(w[0], w[1]),
                    }
                })
                .collect();
            (vec![episode], rows)
        }
    };
    ScenarioResult {
        scenario: scenario.clone(),
        episodes,
        rows,
    }
}

/// The 0-based step bounds of a custom test's rows, `0, ..., steps`: a row per interval between
/// changes of the faulty set.
pub fn interval_bounds(schedule: &FaultSchedule, steps: u32) -> Vec<u32> {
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
