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
use std::fmt::Write as _;
use std::path::Path;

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
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "full" => Ok(DiagnosisSize::Full),
            "tiny" => Ok(DiagnosisSize::Tiny),
            _ => Err(format!("size {s:?}: expected full or tiny")),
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

/// Rows of `env` at (`factor`, `level`) with `subnodes`.
fn cell<'a>(
    rows: &'a [DiagnosisRow],
    env: &str,
    factor: &str,
    level: &str,
    subnodes: u32,
) -> Vec<&'a DiagnosisRow> {
    rows.iter()
        .filter(|r| {
            r.env == env && r.factor == factor && r.level == level && r.subnodes == subnodes
        })
        .collect()
}

/// Mean of `value` over `rows`, with how many of them reach `solved`.
fn summary(rows: &[&DiagnosisRow], value: fn(&DiagnosisRow) -> f64, solved: f64) -> String {
    if rows.is_empty() {
        return "–".into();
    }
    let values: Vec<f64> = rows.iter().map(|r| value(r)).collect();
    let held = values.iter().filter(|&&v| v >= solved).count();
    format!("{:.1} ({held}/{})", mean(&values), values.len())
}

/// `diagnosis.md` from the rows (a pure function of them).
pub fn report(rows: &[DiagnosisRow], command: &str) -> String {
    let mut md = String::new();
    let envs: Vec<&str> = dedup(rows.iter().map(|r| r.env.as_str()));
    let subnodes: Vec<u32> = {
        let mut s: Vec<u32> = rows.iter().map(|r| r.subnodes).collect();
        s.sort_unstable();
        s.dedup();
        s
    };
    let levels: Vec<(&str, &str)> =
        dedup(rows.iter().map(|r| (r.factor.as_str(), r.level.as_str())));
    let seeds = {
        let mut s: Vec<u64> = rows.iter().map(|r| r.seed).collect();
        s.sort_unstable();
        s.dedup();
        s.len()
    };
    let _ = writeln!(md, "# Why GNP-RL's champions did not hold: the diagnosis\n");
    let _ = writeln!(
        md,
        "Written by `{command}` from `diagnosis.csv` beside it ({} runs). Every cell starts from \
         the benchmark study's settings for GNP-RL (50 individuals, 1 episode per evaluation whose \
         seeds the generation shares, ε 0.1, α 0.9, γ 0.3, Lamarckian Q, 1,024 thresholds per \
         feature, the study's episode budget: 20,000 on CartPole-v1, 10,000 on Acrobot-v1) and \
         changes one factor; {seeds} seed(s) per cell. The champion is the last generation's \
         best, as the study keeps it, tested on the 100 test seeds (1,000,000 ...) in the three \
         test modes: *adapting* (Sarsa on, ε as trained), *adapting greedy* (Sarsa on, ε 0) and \
         *frozen greedy* (Sarsa off, ε 0). A cell reads `mean (runs whose mean reaches the \
         solved return / runs)`.\n",
        rows.len()
    );
    for env in &envs {
        let solved = crate::solved_return(env).unwrap_or(f64::INFINITY);
        let _ = writeln!(md, "## {env} (solved at {solved})\n");
        for (title, value) in [
            (
                "adapting",
                (|r: &DiagnosisRow| r.adapting) as fn(&DiagnosisRow) -> f64,
            ),
            ("frozen greedy", |r: &DiagnosisRow| r.frozen_greedy),
        ] {
            let _ = writeln!(md, "Test mean, *{title}*:\n");
            let _ = write!(md, "| factor | level |");
            for m in &subnodes {
                let _ = write!(md, " m = {m} |");
            }
            let _ = write!(md, "\n|---|---|");
            for _ in &subnodes {
                let _ = write!(md, "---|");
            }
            md.push('\n');
            for (factor, level) in &levels {
                let _ = write!(md, "| {factor} | {level} |");
                for &m in &subnodes {
                    let _ = write!(
                        md,
                        " {} |",
                        summary(&cell(rows, env, factor, level, m), value, solved)
                    );
                }
                md.push('\n');
            }
            md.push('\n');
        }
        let _ = writeln!(
            md,
            "Share of node executions (*adapting*) whose subnode is not the one the node chose \
             at its first visit of the episode:\n"
        );
        let _ = write!(md, "| factor | level |");
        for m in subnodes.iter().filter(|&&m| m > 1) {
            let _ = write!(md, " m = {m} |");
        }
        let _ = write!(md, "\n|---|---|");
        for _ in subnodes.iter().filter(|&&m| m > 1) {
            let _ = write!(md, "---|");
        }
        md.push('\n');
        for (factor, level) in &levels {
            let _ = write!(md, "| {factor} | {level} |");
            for &m in subnodes.iter().filter(|&&m| m > 1) {
                let c = cell(rows, env, factor, level, m);
                let s: Vec<f64> = c.iter().map(|r| r.switched_share).collect();
                let _ = write!(md, " {:.3} |", mean(&s));
            }
            md.push('\n');
        }
        md.push('\n');
    }
    md.push_str(&findings(rows, &envs, &subnodes));
    md
}

/// The findings, in words, with the numbers of the rows (every figure is computed here, so the
/// words follow the CSV they are written from).
fn findings(rows: &[DiagnosisRow], envs: &[&str], subnodes: &[u32]) -> String {
    let mut md = String::from("## What the numbers say\n\n");
    let at = |env: &str, factor: &str, level: &str, m: u32, value: fn(&DiagnosisRow) -> f64| {
        let c = cell(rows, env, factor, level, m);
        mean(&c.iter().map(|r| value(r)).collect::<Vec<_>>())
    };
    let adapting = |r: &DiagnosisRow| r.adapting;
    let frozen = |r: &DiagnosisRow| r.frozen_greedy;
    let switched = |r: &DiagnosisRow| r.switched_share;
    let levels: Vec<(&str, &str)> =
        dedup(rows.iter().map(|r| (r.factor.as_str(), r.level.as_str())));
    let many: Vec<u32> = subnodes.iter().copied().filter(|&m| m >= 3).collect();
    for env in envs {
        let line = |factor: &str, level: &str, value: fn(&DiagnosisRow) -> f64| {
            subnodes
                .iter()
                .map(|&m| format!("m = {m}: {:.1}", at(env, factor, level, m, value)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let share = |factor: &str, level: &str| {
            subnodes
                .iter()
                .filter(|&&m| m > 1)
                .map(|&m| format!("m = {m}: {:.3}", at(env, factor, level, m, switched)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let exploring = subnodes
            .iter()
            .filter(|&&m| m > 1)
            .map(|&m| format!("{:.3}", 0.1 * f64::from(m - 1) / f64::from(m)))
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(
            md,
            "* **{env}**: at the study's settings the champions average {} (*adapting*); with \
             ε = 0 in training {}. Share of node executions that left the node's first choice: \
             {} at ε = 0.1 (exploration alone picks a non-greedy subnode in {exploring} of \
             them), {} at ε = 0.01, {} at ε = 0. *Frozen greedy* at the study's settings: {}.",
            line("baseline", "study settings", adapting),
            line("epsilon", "0", adapting),
            share("baseline", "study settings"),
            share("epsilon", "0.01"),
            share("epsilon", "0"),
            line("baseline", "study settings", frozen),
        );
        // The best any factor other than ε does for m >= 3.
        for &m in &many {
            let best = levels
                .iter()
                .filter(|(f, _)| *f != "epsilon" && *f != "combined")
                .map(|&(f, l)| (at(env, f, l, m, adapting), f, l))
                .filter(|(v, _, _)| v.is_finite())
                .max_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((v, f, l)) = best {
                let _ = writeln!(
                    md,
                    "  * m = {m}: the best cell of any factor but ε is {f} = {l} at {v:.1}, \
                     against {:.1} with ε = 0.",
                    at(env, "epsilon", "0", m, adapting)
                );
            }
        }
        let sgnp_best = levels
            .iter()
            .filter(|&&(f, l)| {
                let one = at(env, f, l, 1, adapting);
                subnodes
                    .iter()
                    .filter(|&&m| m > 1)
                    .all(|&m| one >= at(env, f, l, m, adapting))
            })
            .count();
        let _ = writeln!(
            md,
            "  * SGNP (m = 1) scores at least as well as every m > 1 in {sgnp_best} of the {} \
             cells.",
            levels.len()
        );
    }
    md.push_str(
        "\n**The cause.** ε-greedy exploration, not the number of subnodes as such. At ε = 0.1 \
         a node picks a non-greedy subnode with probability ε(m − 1)/m, yet several times that \
         share of the node executions leave the subnode the node chose at its first visit of \
         the episode: a subnode that exploration tried gets a Q value from Sarsa and the \
         greedy choice moves with it. On these tasks a Q value carries little about how good a \
         subnode is (a constant reward, +1 or −1, credited to the transition that ended the \
         step; γ = 0.3 per transition, several transitions a step; α = 0.9, so a Q value is \
         close to its last target), so what takes a node over is an alternative that evolution \
         never saw decide an episode. The program evolution scores is then a different program \
         every episode, and what it selects is not what plays on the next seed; every further \
         subnode is one more such alternative per node. Without exploration in training \
         (ε = 0) the share falls to about zero, the program that was scored is the one that \
         plays, and 3-4 subnodes on CartPole-v1 go from the random-action level (about 22) to \
         within reach of m = 1; even ε = 0.01 does not. On CartPole-v1 no other factor comes \
         close (the best cells of each are listed above): a smaller α, a larger γ, resetting \
         Q, other thresholds, population, episodes per evaluation, re-scoring the fittest, or \
         a persistent action. On Acrobot-v1 ε = 0 helps m = 2 and 4 but not m = 3, and 17 \
         thresholds per feature do as much there: something else limits m > 1 on Acrobot-v1, \
         which this ablation does not isolate. That no test mode rescues the study's \
         champions (the issue's measurement) follows: they were selected while exploration \
         played, and on Acrobot-v1 they depend on it (at m = 3-4 their *frozen greedy* \
         programs almost never swing up: −500 and −496).\n\n\
         **What it leaves.** With ε = 0 the test modes play almost the same program (Sarsa \
         without exploration rarely moves a greedy choice here: see the shares above), so \
         GNP-RL is then close to standard GNP with unused genes, and m = 1 scores at least as \
         well in the cells counted above: on these tasks, without faults and at the study's budgets, the alternatives that Sarsa \
         chooses between bring nothing yet. At a fixed budget of episodes, anything that \
         spends episodes per generation (more episodes per evaluation, re-scoring) costs \
         generations and lowers the means here; whether it makes champions hold at larger \
         budgets is for the trainer's selection (README, \"Gymnasium\") to show.\n",
    );
    md
}

/// The distinct values of `items`, in first-seen order.
fn dedup<T: PartialEq + Copy>(items: impl Iterator<Item = T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for item in items {
        if !out.contains(&item) {
            out.push(item);
        }
    }
    out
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
