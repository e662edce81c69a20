//! The paper's experiment in one call: SGNP and GNP-RL with 2..=5 subnodes, and beyond the paper
//! GNP-RL with an adaptive number of subnodes, R runs each, trained and then tested in Simulation
//! I and II; tables, figures and a claim-by-claim report.
//!
//! The experiment is one predefined sweep ([`SweepSpec::paper`]) run on the machinery of
//! [`crate::sweep`], so the output directory is a sweep directory (`gnprl sweep status|merge`
//! work on it, and `gnprl sweep run --shard` can spread it over machines):
//! * `plan.json`, `sweep.toml`, `config.toml` (the base configuration);
//! * `runs/subnodes={M}/run{R}/` — one training run (see [`crate::train`]) plus `result.json`,
//!   written last: a run with `result.json` is finished and is skipped when the experiment is
//!   rerun; a run without it resumes from its checkpoint;
//! * the sweep's `runs.csv`, `summary.csv`, `summary.md`, `plots/`, and the paper's `table3.md`,
//!   `table4.md`, `report.md`, `results.json`, `fig8|fig9|fig10.{svg,png,csv}`;
//! * `timing.json` — wall-clock seconds (kept out of every other file, so that results are
//!   byte-identical across machines and thread counts).
//!
//! Invariant: the results are a pure function of (configuration, preset, runs); a run's seed is
//! derived from the master seed, its configuration's directory name and the run index.

use crate::config::ExperimentConfig;
use crate::error::{Error, Result};
use crate::io;
use crate::report::{ConfigSummary, ExperimentSummary, MeanSd};
use crate::scenario::Row;
use crate::sweep::{self, RunOptions, Selection, SweepSpec};
use crate::train::GenerationRow;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// The configurations of the paper: SGNP (1 subnode) and GNP-RL with 2, 3, 4, 5 subnodes.
pub const PAPER_SUBNODES: [u32; 5] = [1, 2, 3, 4, 5];

/// The configuration list's code for GNP-RL with the adaptive number of subnodes (beyond the
/// paper): nodes carry [`ADAPTIVE_MAX_SUBNODES`] subnodes, of which 2 are selectable until the
/// trouble detector makes the rest selectable (docs/ADAPTIVE.md).
pub const ADAPTIVE: u32 = 0;

/// Subnodes per node of the adaptive configuration (the paper's best with five faults).
pub const ADAPTIVE_MAX_SUBNODES: u32 = 4;

/// Applies a configuration code (1..=5 subnodes, or [`ADAPTIVE`]) to a configuration.
pub fn set_subnodes(config: &mut ExperimentConfig, code: u32) {
    if code == ADAPTIVE {
        config.program.subnodes = ADAPTIVE_MAX_SUBNODES.max(config.adaptive.base_subnodes + 1);
        config.adaptive.enabled = true;
    } else {
        config.program.subnodes = code;
        config.adaptive.enabled = false;
    }
}

/// Parses a configuration code: a number of subnodes or `adaptive`.
pub fn parse_subnodes(text: &str) -> Result<u32, String> {
    match text.trim() {
        "adaptive" => Ok(ADAPTIVE),
        t => match t.parse::<u32>() {
            Ok(0) | Err(_) => Err(format!(
                "{t:?} is not a number of subnodes (1, 2, ...) or \"adaptive\""
            )),
            Ok(m) => Ok(m),
        },
    }
}

/// A named size of the experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// Seconds: for the test suite.
    Tiny,
    /// The README's main command: the shape of the results in minutes.
    Quick,
    /// The paper's scale: N = 600, 500 generations, 10 runs, T = 1000.
    Paper,
}

impl Preset {
    pub fn parse(name: &str) -> Option<Preset> {
        match name {
            "tiny" => Some(Preset::Tiny),
            "quick" => Some(Preset::Quick),
            "paper" => Some(Preset::Paper),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Preset::Tiny => "tiny",
            Preset::Quick => "quick",
            Preset::Paper => "paper",
        }
    }

    /// Runs per configuration.
    pub fn runs(self) -> u32 {
        match self {
            Preset::Tiny => 2,
            Preset::Quick => 5,
            Preset::Paper => 10,
        }
    }

    /// The preset's base configuration (the paper's values, resized).
    pub fn config(self) -> ExperimentConfig {
        let mut c = ExperimentConfig::default();
        match self {
            Preset::Tiny => {
                set_population(&mut c, 12);
                c.evolution.generations = 3;
                c.evolution.tournament = 3;
                c.episode.steps = 150;
                c.test.sim1_segment = 100;
                c.test.sim2_steps = 200;
                c.test.sim2_fault_at = 100;
            }
            Preset::Quick => {
                set_population(&mut c, 200);
                c.evolution.generations = 150;
            }
            Preset::Paper => {}
        }
        c.run.checkpoint_every = match self {
            Preset::Paper => 25,
            _ => 10,
        };
        c
    }
}

/// Resizes the population keeping the paper's split: 1 elite, 40 % crossover, the rest mutation.
pub fn set_population(config: &mut ExperimentConfig, population: u32) {
    let e = &mut config.evolution;
    e.population = population;
    e.elite = population.min(1);
    e.crossover = (u64::from(population) * 240 / 600) as u32;
    e.mutation = population - e.elite - e.crossover;
    e.tournament = e.tournament.min(population.max(1));
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Plan {
    pub preset: Preset,
    /// The base configuration; `program.subnodes` is replaced by each configuration's.
    /// (The default list: the paper's five and the adaptive one.)
    pub config: ExperimentConfig,
    pub runs: u32,
    pub subnodes: Vec<u32>,
}

impl Plan {
    pub fn new(preset: Preset) -> Plan {
        Plan {
            preset,
            config: preset.config(),
            runs: preset.runs(),
            subnodes: PAPER_SUBNODES.iter().copied().chain([ADAPTIVE]).collect(),
        }
    }

    pub fn validate(&self) -> Result<()> {
        if self.runs == 0 {
            return Err(Error::Invalid("--runs 0: expected at least 1".into()));
        }
        if self.subnodes.is_empty() {
            return Err(Error::Invalid("no configurations to run".into()));
        }
        let mut seen = std::collections::HashSet::new();
        if let Some(&dup) = self.subnodes.iter().find(|&&m| !seen.insert(m)) {
            return Err(Error::Invalid(format!(
                "--subnodes lists {} twice: each configuration may appear once",
                crate::report::config_name(dup)
            )));
        }
        // Each configuration checked here first, so that an error names what the user set
        // (a flag, or a key of --config) rather than the sweep that runs it.
        let mut arena_checked = self.config.clone();
        crate::resolve_arena(&mut arena_checked, Path::new("."))?;
        for &m in &self.subnodes {
            let mut config = self.config.clone();
            set_subnodes(&mut config, m);
            config.validate().map_err(|e| {
                Error::Invalid(format!(
                    "{e} (configuration {}, from the preset, --config and the flags)",
                    crate::report::config_name(m)
                ))
            })?;
        }
        self.sweep().plan(&self.config, Path::new(".")).map(|_| ())
    }

    /// The experiment as a sweep.
    pub fn sweep(&self) -> SweepSpec {
        SweepSpec::paper(self.preset, self.runs, self.config.run.seed, &self.subnodes)
    }
}

/// Everything one finished run contributes (`result.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    pub subnodes: u32,
    pub run: u32,
    pub seed: u64,
    pub history: Vec<GenerationRow>,
    pub sim1: Vec<Row>,
    pub sim2: Vec<Row>,
    /// Simulation I reward per step.
    pub sim1_rewards: Vec<f64>,
    /// Simulation II with five faulty sensors, reward per step.
    pub sim2_k5_rewards: Vec<f64>,
    /// The rows of a sweep's custom fault schedules, in the plan's order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub custom: Vec<CustomRows>,
}

/// The rows of one custom fault schedule test of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CustomRows {
    pub name: String,
    pub rows: Vec<Row>,
}

/// Progress across the whole experiment.
#[derive(Clone, Copy, Debug)]
pub struct ExperimentProgress {
    pub generations_done: u64,
    pub generations_total: u64,
    pub runs_done: u64,
    pub runs_total: u64,
}

/// How to run it.
pub struct ReproduceOptions<'a> {
    pub progress: &'a (dyn Fn(&ExperimentProgress) + Sync),
    pub stop: Option<&'a AtomicBool>,
}

impl Default for ReproduceOptions<'_> {
    fn default() -> Self {
        ReproduceOptions {
            progress: &|_| {},
            stop: None,
        }
    }
}

/// Refuses, before anything is written, an `out` that holds a run of this plan made with another
/// configuration (say a different `--population`): replacing the plan would leave every such
/// run failing until the original command is given again. Runs the plans share are reused.
fn refuse_other_runs(plan: &sweep::SweepPlan, out: &Path) -> Result<()> {
    for index in 0..plan.total_runs() {
        let job = plan.job(out, index)?;
        if job.config_file().is_file() {
            job.check_config_file()?;
        }
    }
    Ok(())
}

/// Runs (or finishes) the experiment into `out` and writes every result file.
pub fn reproduce(plan: &Plan, out: &Path, options: &ReproduceOptions) -> Result<ExperimentSummary> {
    plan.validate()?;
    let mut spec = plan.sweep();
    let sweep_plan = spec.plan(&plan.config, Path::new("."))?;
    refuse_other_runs(&sweep_plan, out)?;
    let started = Instant::now();
    io::create_dir(out)?;
    io::remove_stale_temps(out)?;
    // The written spec names the base configuration beside it, so that `gnprl sweep plan --spec
    // OUT/sweep.toml` plans exactly this experiment, flags and --config included.
    io::write_atomic(&out.join("config.toml"), plan.config.to_toml().as_bytes())?;
    spec.base = Some("config.toml".into());
    // The reproduction owns its directory: a different --runs or --subnodes replaces the plan,
    // and the runs both plans share are reused (their seeds and directories do not change).
    sweep_plan.write(
        out,
        Some(&toml::to_string(&spec).expect("a sweep spec serialises")),
        true,
    )?;
    let report = sweep::run(
        out,
        Selection::ALL,
        &RunOptions {
            progress: options.progress,
            stop: options.stop,
            log: &|_| {},
        },
    )?;
    if let Some((index, message)) = report.failed.first() {
        return Err(Error::RunsFailed(format!(
            "{} of the runs failed; run {index}: {message}",
            report.failed.len()
        )));
    }
    let merged = sweep::merge(out)?;
    let summary = merged.paper.ok_or_else(|| {
        Error::Invalid(format!(
            "runs {} did not finish",
            sweep::ranges(&merged.missing)
        ))
    })?;
    io::write_atomic(
        &out.join("timing.json"),
        format!(
            "{{\"seconds\": {:.1}, \"threads\": {}}}\n",
            started.elapsed().as_secs_f64(),
            rayon::current_num_threads()
        )
        .as_bytes(),
    )?;
    Ok(summary)
}

fn rows_stats(results: &[&RunResult], pick: impl Fn(&RunResult) -> &[Row]) -> Vec<MeanSd> {
    let rows = pick(results[0]).len();
    (0..rows)
        .map(|i| MeanSd::of(results.iter().map(|r| pick(r)[i].mean_reward)))
        .collect()
}

/// Means and spreads over runs, per configuration.
pub fn summarize(
    plan: &Plan,
    results: &[RunResult],
    open_loop: f64,
    open_loop_speeds: (i32, i32),
) -> ExperimentSummary {
    let configs = plan
        .subnodes
        .iter()
        .map(|&m| {
            let runs: Vec<&RunResult> = results.iter().filter(|r| r.subnodes == m).collect();
            let generations = runs[0].history.len();
            let best_per_generation = (0..generations)
                .map(|g| MeanSd::of(runs.iter().map(|r| r.history[g].best)))
                .collect();
            let steps = runs[0].sim1_rewards.len();
            let sim1_curve = (0..steps)
                .map(|s| runs.iter().map(|r| r.sim1_rewards[s]).sum::<f64>() / runs.len() as f64)
                .collect();
            let steps2 = runs[0].sim2_k5_rewards.len();
            let sim2_k5_curve = (0..steps2)
                .map(|s| runs.iter().map(|r| r.sim2_k5_rewards[s]).sum::<f64>() / runs.len() as f64)
                .collect();
            ConfigSummary {
                subnodes: m,
                runs: runs.len() as u32,
                final_best: MeanSd::of(
                    runs.iter()
                        .map(|r| r.history.last().map_or(0.0, |h| h.best)),
                ),
                best_per_generation,
                sim1: rows_stats(&runs, |r| &r.sim1),
                sim2: rows_stats(&runs, |r| &r.sim2),
                sim1_curve,
                sim2_k5_curve,
            }
        })
        .collect();
    ExperimentSummary {
        preset: plan.preset.name().to_string(),
        runs: plan.runs,
        population: plan.config.evolution.population,
        generations: plan.config.evolution.generations,
        steps: plan.config.episode.steps,
        arena: plan.config.task.arena.clone(),
        open_loop,
        open_loop_speeds,
        configs,
    }
}
