//! The diagnosis of GNP-RL on Gymnasium's benchmarks (`gnprl gym diagnose`): an ablation, one
//! factor at a time from the benchmark study's settings, of what decides whether a champion holds
//! on unseen seeds — subnodes 1-4 × episodes per evaluation (shared or new seeds) × population ×
//! ε, α, γ × resetting Q before an evaluation × thresholds per feature × persistence of the
//! action (environment steps per program step) — on CartPole-v1 and
//! Acrobot-v1 at the study's episode budgets, several seeds per cell. Each run's champion (the
//! last generation's best, as the study keeps it) plays the 100 test seeds in the three test
//! modes, and in *adapting* mode the share of node executions whose subnode is not the one that
//! node chose at its first visit of the episode is counted: how much of a champion's behaviour
//! is decided by Sarsa's choices during the episode rather than by the program evolution kept.
//!
//! Files ([`write_report`]): `diagnosis.csv` (one row per run) and `diagnosis.md` (the tables
//! and what they show), written atomically; the report is a pure function of the CSV, so the
//! committed report can be checked against the committed CSV without training.
//!
//! Invariants: a run is a pure function of its cell and seed (the training is
//! `gnp::evolution::Run`, the tests [`crate::play`]'s seeds and streams), so the CSV is the same
//! bytes on any number of threads; no wall-clock time is written.

use crate::config::GymConfig;
use crate::error::Error;
use crate::play::{TestMode, mean_sd, test_episode, test_seeds};
use crate::task::GymTask;
use crate::train::task_of;
use gnp::evolution::Run;
use gnp::{EpisodeObserver, NodeRecord, Program, StepRecord, Subnodes, Task};
use rayon::prelude::*;
use std::path::Path;

mod report;
pub use report::report;

/// How large a diagnosis is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiagnosisSize {
    /// 5 seeds per cell, the study's budgets (20,000 episodes on CartPole-v1, 10,000 on
    /// Acrobot-v1), 100 test episodes.
    Full,
    /// 1 seed per cell, 500 episodes, 5 test episodes, subnodes 1 and 3: for the tests.
    Tiny,
}

impl std::str::FromStr for DiagnosisSize {
    type Err = gnprl_sweep::UnknownName;
    fn from_str(s: &str) -> Result<Self, gnprl_sweep::UnknownName> {
        match s {
            "full" => Ok(DiagnosisSize::Full),
            "tiny" => Ok(DiagnosisSize::Tiny),
            _ => Err(gnprl_sweep::UnknownName {
                what: "size",
                value: s.to_string(),
                expected: "full or tiny",
            }),
        }
    }
}

/// The study's settings every cell starts from (python/gnprl/study/gnprl_method.py): 50
/// individuals, 1 episode per evaluation whose seeds the generation shares, the paper's
/// learning (ε 0.1, α 0.9, γ 0.3, Lamarckian Q), 1024 thresholds per feature.
const POPULATION: u32 = 50;

/// The environments and their budgets of training episodes (the study's).
const ENVIRONMENTS: [(&str, u64); 2] = [("CartPole-v1", 20_000), ("Acrobot-v1", 10_000)];

/// One level of one factor: its name and how it changes the study's settings.
struct Level {
    factor: &'static str,
    level: &'static str,
    apply: fn(&mut GymConfig),
    /// Environment steps per program step ([`GymTask::with_action_repeat`]).
    action_repeat: u32,
}

/// The ablation: the baseline, then one factor changed at a time.
const LEVELS: &[Level] = &[
    Level {
        action_repeat: 1,
        factor: "baseline",
        level: "study settings",
        apply: |_| {},
    },
    Level {
        action_repeat: 1,
        factor: "episodes",
        level: "3 shared",
        apply: |c| c.gnp.episode.episodes = 3,
    },
    Level {
        action_repeat: 1,
        factor: "episodes",
        level: "3 new",
        apply: |c| {
            c.gnp.episode.episodes = 3;
            c.gnp.episode.shared_seeds = false;
        },
    },
    Level {
        action_repeat: 1,
        factor: "episodes",
        level: "5 new",
        apply: |c| {
            c.gnp.episode.episodes = 5;
            c.gnp.episode.shared_seeds = false;
        },
    },
    Level {
        action_repeat: 1,
        factor: "population",
        level: "20",
        apply: |c| c.set_population(20),
    },
    Level {
        action_repeat: 1,
        factor: "population",
        level: "200",
        apply: |c| c.set_population(200),
    },
    Level {
        action_repeat: 1,
        factor: "epsilon",
        level: "0",
        apply: |c| c.gnp.learning.epsilon = 0.0,
    },
    Level {
        action_repeat: 1,
        factor: "epsilon",
        level: "0.01",
        apply: |c| c.gnp.learning.epsilon = 0.01,
    },
    Level {
        action_repeat: 1,
        factor: "alpha",
        level: "0.1",
        apply: |c| c.gnp.learning.alpha = 0.1,
    },
    Level {
        action_repeat: 1,
        factor: "gamma",
        level: "0.9",
        apply: |c| c.gnp.learning.gamma = 0.9,
    },
    Level {
        action_repeat: 1,
        factor: "reset Q",
        level: "before each evaluation",
        apply: |c| c.gnp.learning.reset_q_before_evaluation = true,
    },
    Level {
        action_repeat: 1,
        factor: "thresholds",
        level: "17",
        apply: |c| c.task.thresholds = 17,
    },
    Level {
        action_repeat: 1,
        factor: "thresholds",
        level: "65",
        apply: |c| c.task.thresholds = 65,
    },
    Level {
        action_repeat: 2,
        factor: "persistence",
        level: "2 steps per action",
        apply: |_| {},
    },
    Level {
        action_repeat: 4,
        factor: "persistence",
        level: "4 steps per action",
        apply: |_| {},
    },
    Level {
        action_repeat: 1,
        factor: "selection",
        level: "re-score top 5 on 10",
        apply: |c| {
            c.gnp.episode.rescore_top = 5;
            c.gnp.episode.rescore_episodes = 10;
        },
    },
    Level {
        action_repeat: 1,
        factor: "combined",
        level: "ε 0 and 3 new",
        apply: |c| {
            c.gnp.learning.epsilon = 0.0;
            c.gnp.episode.episodes = 3;
            c.gnp.episode.shared_seeds = false;
        },
    },
];

/// One run of the diagnosis and what its champion did.
#[derive(Clone, Debug, PartialEq)]
pub struct DiagnosisRow {
    pub env: String,
    pub factor: String,
    pub level: String,
    pub subnodes: u32,
    pub seed: u64,
    pub generations: u32,
    /// The last generation's best training fitness (the champion's).
    pub train_best: f64,
    /// Mean return over the test seeds in each mode.
    pub adapting: f64,
    pub adapting_greedy: f64,
    pub frozen_greedy: f64,
    /// Test episodes (adapting) at or above the environment's solved return.
    pub adapting_solved_share: f64,
    /// In adapting mode, the share of node executions whose subnode is not the one the node
    /// chose at its first visit of the episode.
    pub switched_share: f64,
}

const HEADER: &str = "env,factor,level,subnodes,seed,generations,train_best,adapting,adapting_greedy,frozen_greedy,adapting_solved_share,switched_share";

impl DiagnosisRow {
    fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4}",
            self.env,
            self.factor,
            self.level,
            self.subnodes,
            self.seed,
            self.generations,
            self.train_best,
            self.adapting,
            self.adapting_greedy,
            self.frozen_greedy,
            self.adapting_solved_share,
            self.switched_share
        )
    }

    fn parse(line: &str) -> Option<DiagnosisRow> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 12 {
            return None;
        }
        Some(DiagnosisRow {
            env: f[0].into(),
            factor: f[1].into(),
            level: f[2].into(),
            subnodes: f[3].parse().ok()?,
            seed: f[4].parse().ok()?,
            generations: f[5].parse().ok()?,
            train_best: f[6].parse().ok()?,
            adapting: f[7].parse().ok()?,
            adapting_greedy: f[8].parse().ok()?,
            frozen_greedy: f[9].parse().ok()?,
            adapting_solved_share: f[10].parse().ok()?,
            switched_share: f[11].parse().ok()?,
        })
    }
}

/// Counts, per episode, the node executions whose subnode differs from the node's first choice.
struct Switches {
    first: Vec<u32>,
    executions: u64,
    switched: u64,
}

impl EpisodeObserver for Switches {
    fn on_step(&mut self, _: &StepRecord) {}

    fn on_node(&mut self, record: &NodeRecord) {
        let node = record.node.0 as usize;
        self.executions += 1;
        if self.first[node] == u32::MAX {
            self.first[node] = record.subnode;
        } else if self.first[node] != record.subnode {
            self.switched += 1;
        }
    }
}

/// The configuration of one cell: the study's settings, the level applied, generations as the
/// budget buys.
fn cell_config(env: &str, budget: u64, subnodes: u32, level: &Level, seed: u64) -> GymConfig {
    let mut config = GymConfig::new(env, Subnodes::Fixed(subnodes)).expect("a native id");
    config.seed = seed;
    config.run.stop_at = None;
    config.set_population(POPULATION);
    config.gnp.episode.episodes = 1;
    config.gnp.episode.shared_seeds = true;
    // The study's selection and learning, not the trainer's defaults for Gymnasium tasks.
    config.gnp.episode.rescore_top = 0;
    config.gnp.episode.rescore_episodes = 0;
    config.gnp.learning = gnp::GnpConfig::default().learning;
    (level.apply)(&mut config);
    let per_generation = config
        .gnp
        .episode
        .per_generation(config.gnp.evolution.population);
    config.gnp.evolution.generations = (budget / per_generation).max(1) as u32;
    config
}

/// Mean return of `program` over `seeds` in `mode`, with the switched share (adapting only).
fn test(
    program: &Program,
    task: &GymTask,
    config: &GymConfig,
    seeds: &[u64],
    mode: TestMode,
) -> (Vec<f64>, f64) {
    let params = mode.params(&config.gnp);
    let results: Vec<(f64, u64, u64)> = seeds
        .par_iter()
        .map(|&seed| {
            let mut switches = Switches {
                first: vec![u32::MAX; program.node_count() as usize],
                executions: 0,
                switched: 0,
            };
            let task = test_episode(program, task, &params, seed, &mut switches);
            (
                task.episode_return(),
                switches.executions,
                switches.switched,
            )
        })
        .collect();
    let executions: u64 = results.iter().map(|r| r.1).sum();
    let switched: u64 = results.iter().map(|r| r.2).sum();
    (
        results.iter().map(|r| r.0).collect(),
        switched as f64 / executions.max(1) as f64,
    )
}

fn mean(values: &[f64]) -> f64 {
    mean_sd(values).0
}

/// One run: trains the cell's configuration and tests its champion.
fn run_one(
    env: &str,
    budget: u64,
    subnodes: u32,
    level: &Level,
    seed: u64,
    test_episodes: u32,
) -> Result<DiagnosisRow, Error> {
    let config = cell_config(env, budget, subnodes, level, seed);
    config.validate()?;
    let task = task_of(&config)?.with_action_repeat(level.action_repeat);
    let mut run = Run::new(config.gnp.clone(), task.library().clone(), config.seed);
    let mut last = None;
    while !run.is_finished() {
        last = Some(run.advance(&task));
    }
    let last = last.expect("at least one generation");
    let champion = &last.best;
    let seeds = test_seeds(test_episodes);
    let (adapting, switched_share) = test(champion, &task, &config, &seeds, TestMode::Adapting);
    let (greedy, _) = test(champion, &task, &config, &seeds, TestMode::AdaptingGreedy);
    let (frozen, _) = test(champion, &task, &config, &seeds, TestMode::FrozenGreedy);
    let solved = crate::solved_return(env).unwrap_or(f64::INFINITY);
    Ok(DiagnosisRow {
        env: env.to_string(),
        factor: level.factor.to_string(),
        level: level.level.to_string(),
        subnodes,
        seed,
        generations: config.gnp.evolution.generations,
        train_best: last.stats.best,
        adapting: mean(&adapting),
        adapting_greedy: mean(&greedy),
        frozen_greedy: mean(&frozen),
        adapting_solved_share: adapting.iter().filter(|&&r| r >= solved).count() as f64
            / adapting.len().max(1) as f64,
        switched_share,
    })
}

/// Every run of the diagnosis of `size`, in a fixed order; `progress` hears each finished run
/// (from worker threads, in any order).
pub fn diagnose(
    size: DiagnosisSize,
    progress: &(dyn Fn(&DiagnosisRow, usize, usize) + Sync),
) -> Result<Vec<DiagnosisRow>, Error> {
    let (seeds, subnodes, test_episodes): (u64, &[u32], u32) = match size {
        DiagnosisSize::Full => (5, &[1, 2, 3, 4], 100),
        DiagnosisSize::Tiny => (1, &[1, 3], 5),
    };
    let budget_of = |budget: u64| match size {
        DiagnosisSize::Full => budget,
        DiagnosisSize::Tiny => 500,
    };
    let mut jobs = Vec::new();
    for (env, budget) in ENVIRONMENTS {
        for level in LEVELS {
            for &m in subnodes {
                for seed in 1..=seeds {
                    jobs.push((env, budget_of(budget), m, level, seed));
                }
            }
        }
    }
    let total = jobs.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    jobs.par_iter()
        .map(|&(env, budget, m, level, seed)| {
            let row = run_one(env, budget, m, level, seed, test_episodes)?;
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(&row, n, total);
            Ok(row)
        })
        .collect()
}

/// The rows as `diagnosis.csv`.
pub fn to_csv(rows: &[DiagnosisRow]) -> String {
    let mut out = String::from(HEADER);
    out.push('\n');
    for row in rows {
        out.push_str(&row.csv());
        out.push('\n');
    }
    out
}

/// Reads `diagnosis.csv`; `origin` names it in errors.
pub fn from_csv(text: &str, origin: &str) -> Result<Vec<DiagnosisRow>, Error> {
    let mut lines = text.lines();
    if lines.next() != Some(HEADER) {
        return Err(Error::Parse {
            origin: origin.to_string(),
            message: format!("the first line is not the header {HEADER:?}"),
        });
    }
    lines
        .enumerate()
        .map(|(i, line)| {
            DiagnosisRow::parse(line).ok_or_else(|| Error::Parse {
                origin: origin.to_string(),
                message: format!("line {}: {line:?} is not a diagnosis row", i + 2),
            })
        })
        .collect()
}

/// Writes `diagnosis.csv` and `diagnosis.md` into `dir` (atomically).
pub fn write_report(dir: &Path, rows: &[DiagnosisRow], command: &str) -> Result<(), Error> {
    gnprl_io::create_dir(dir)?;
    let csv = to_csv(rows);
    // The report from the rows as the CSV holds them (rounded), so that it is what the
    // committed CSV gives.
    let rows = from_csv(&csv, "diagnosis.csv")?;
    gnprl_io::write_atomic(&dir.join("diagnosis.csv"), csv.as_bytes())?;
    gnprl_io::write_atomic(&dir.join("diagnosis.md"), report(&rows, command).as_bytes())?;
    Ok(())
}
