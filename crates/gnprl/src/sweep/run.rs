//! Running a sweep's runs: [`execute`] trains and tests one run ([`crate::train`], then every
//! test of the plan) and writes its [`RunResult`] (`result.json`) last; [`run`] works through a
//! selection of the plan's runs, skipping finished ones and ones another live process holds.
//!
//! Invariants: a run with `result.json` is finished and is never run again; a worker trains or
//! tests a run only while it holds the run's claim ([`super::claim`]), so two workers never start
//! the same run on one host, and a worker never writes into a run it does not hold; a run's files
//! are a pure function of (plan, index); a failing run leaves `error.txt` and the others go on;
//! an interrupt stops at once and keeps the checkpoint.

use super::claim::{
    Attempt, Claim, DEFAULT_LEASE, Found, HEARTBEAT_EVERY, Holder, Standing, try_claim,
};
use super::plan::{Job, SweepPlan, Test};
use super::select::Selection;
use crate::config::{Subnodes, load_arena};
use crate::error::{Error, Result};
use crate::scenario::{Row, Scenario, ScenarioResult, rewards_csv, run_scenario};
use crate::seeds;
use crate::train::{GenerationRow, TrainOptions, train};
use gnp::seed::derive;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

pub(super) const ERROR_FILE: &str = "error.txt";
pub(super) const RESULT_FILE: &str = "result.json";

/// Everything one finished run contributes (`result.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    pub subnodes: Subnodes,
    pub run: u32,
    pub seed: u64,
    pub history: Vec<GenerationRow>,
    pub sim1: Vec<Row>,
    pub sim2: Vec<Row>,
    /// Simulation I reward per step.
    pub sim1_rewards: Vec<f64>,
    /// Simulation II with five faulty sensors, reward per step.
    pub sim2_k5_rewards: Vec<f64>,
    /// The rows of the plan's other tests (custom schedules, Simulation I and II in other
    /// orders), in the plan's order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub custom: Vec<CustomRows>,
    /// The fault-free probe, when a test's fault order needed one (`matched`, `usage`): the
    /// program's wall side and its judgments per sensor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probe: Option<crate::scenario::Probe>,
}

/// The rows of one of a sweep's other tests.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CustomRows {
    pub name: String,
    pub rows: Vec<Row>,
}

impl RunResult {
    /// The rows of the test named `name` (`sim1`, `sim2` or a custom test's).
    pub fn rows(&self, name: &str) -> &[Row] {
        match name {
            "sim1" => &self.sim1,
            "sim2" => &self.sim2,
            _ => self
                .custom
                .iter()
                .find(|c| c.name == name)
                .map_or(&[], |c| &c.rows),
        }
    }

    /// Best fitness of the last generation.
    pub fn final_best(&self) -> f64 {
        self.history.last().map_or(0.0, |h| h.best)
    }
}

/// Progress across the runs of a sweep.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub generations_done: u64,
    pub generations_total: u64,
    pub runs_done: u64,
    pub runs_total: u64,
}

/// How a sweep process reports and stops.
pub struct RunOptions<'a> {
    pub progress: &'a (dyn Fn(&Progress) + Sync),
    pub stop: Option<&'a AtomicBool>,
    /// Called with one line per run started, skipped, taken over or failed.
    pub log: &'a (dyn Fn(&str) + Sync),
    /// How long a claim from another host is respected without a heartbeat.
    pub lease: Duration,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        RunOptions {
            progress: &|_| {},
            stop: None,
            log: &|_| {},
            lease: DEFAULT_LEASE,
        }
    }
}

/// What happened to the selected runs.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunReport {
    pub ran: Vec<usize>,
    pub skipped_done: Vec<usize>,
    pub skipped_running: Vec<usize>,
    pub failed: Vec<(usize, String)>,
}

/// Reads a finished run's result, checking it was made with the job's configuration.
pub(super) fn finished_result(job: &Job) -> Result<Option<RunResult>> {
    let result_path = job.dir.join(RESULT_FILE);
    if !result_path.exists() {
        return Ok(None);
    }
    let text = gnprl_io::read_text(&result_path)?;
    let result: RunResult = serde_json::from_str(&text).map_err(|e| Error::InFile {
        path: result_path.display().to_string(),
        message: format!("not a valid run result: {e}"),
    })?;
    job.check_config_file()?;
    Ok(Some(result))
}

/// Trains and tests one run, or loads it if it already finished. Returns the result and
/// whether it was loaded. A run whose training finished (its committed form: `config.toml`,
/// `generations.csv`, `best.json`, `summary.json`) is tested without training again.
pub fn execute(
    job: &Job,
    tests: &[Test],
    stop: Option<&AtomicBool>,
    on_generation: &(dyn Fn() + Sync),
) -> Result<(RunResult, bool)> {
    if let Some(result) = finished_result(job)? {
        return Ok((result, true));
    }
    let config = &job.config;
    let arena = load_arena(&config.task.arena)?;
    let progress = |_: &crate::train::Progress| on_generation();
    let trained = train(
        config,
        &arena,
        &job.dir,
        &TrainOptions {
            resume: true,
            progress: &progress,
            stop,
        },
    )?;
    let test_seed = derive(config.run.seed, &[seeds::TEST]);
    let outcomes: Vec<(&Test, ScenarioResult)> = tests
        .iter()
        .map(|t| {
            let result = run_scenario(
                &trained.best,
                &arena,
                config,
                &t.scenario,
                &t.options(),
                test_seed,
            );
            (t, result)
        })
        .collect();
    let result = result_of(job, trained.history, &outcomes);
    let results: Vec<ScenarioResult> = outcomes.into_iter().map(|(_, r)| r).collect();
    gnprl_io::write_atomic(
        &job.dir.join("rewards.csv"),
        rewards_csv(&results).as_bytes(),
    )?;
    gnprl_io::write_atomic(
        &job.dir.join(RESULT_FILE),
        serde_json::to_string(&result)
            .expect("a run result serialises")
            .as_bytes(),
    )?;
    Ok((result, false))
}

/// A run's result from its training history and its tests' outcomes.
fn result_of(
    job: &Job,
    history: Vec<GenerationRow>,
    outcomes: &[(&Test, ScenarioResult)],
) -> RunResult {
    let outcome_of = |wanted: &Scenario| {
        outcomes
            .iter()
            .find(|(t, _)| t.scenario == *wanted && t.order.is_paper())
            .map(|(_, r)| r)
    };
    let (sim1, sim2) = (outcome_of(&Scenario::Sim1), outcome_of(&Scenario::Sim2));
    RunResult {
        subnodes: job.config.program.subnodes,
        run: job.run,
        seed: job.config.run.seed,
        history,
        sim1: sim1.map(|r| r.rows.clone()).unwrap_or_default(),
        sim2: sim2.map(|r| r.rows.clone()).unwrap_or_default(),
        sim1_rewards: sim1
            .map(|r| r.episodes[0].rewards().collect())
            .unwrap_or_default(),
        sim2_k5_rewards: sim2
            .and_then(|r| r.episodes.iter().find(|e| e.k == 5))
            .map(|e| e.rewards().collect())
            .unwrap_or_default(),
        custom: outcomes
            .iter()
            .filter(|(t, _)| matches!(t.scenario, Scenario::Custom { .. }) || !t.order.is_paper())
            .map(|(t, r)| CustomRows {
                name: t.name.clone(),
                rows: r.rows.clone(),
            })
            .collect(),
        probe: outcomes.iter().find_map(|(_, r)| r.probe.clone()),
    }
}

/// Runs the selected runs of the plan in `dir`, one after another (each run uses every rayon
/// thread), skipping finished ones and ones another live process holds. A failing run leaves
/// `error.txt` and the others go on; an interrupt stops at once (the checkpoint is kept).
pub fn run(dir: &Path, selection: Selection, options: &RunOptions) -> Result<RunReport> {
    let plan = SweepPlan::load(dir)?;
    run_plan(&plan, dir, selection, options)
}

/// Counts generations and runs for the progress display.
struct Tally<'a> {
    generations_done: AtomicU64,
    generations_total: u64,
    runs_done: AtomicU64,
    runs_total: u64,
    progress: &'a (dyn Fn(&Progress) + Sync),
}

impl Tally<'_> {
    fn report(&self) {
        (self.progress)(&Progress {
            generations_done: self.generations_done.load(Ordering::Relaxed),
            generations_total: self.generations_total,
            runs_done: self.runs_done.load(Ordering::Relaxed),
            runs_total: self.runs_total,
        })
    }

    fn add_generations(&self, n: u64) {
        self.generations_done.fetch_add(n, Ordering::Relaxed);
    }

    fn finish_run(&self) {
        self.runs_done.fetch_add(1, Ordering::Relaxed);
        self.report();
    }
}

/// [`run`] over an already loaded plan.
pub fn run_plan(
    plan: &SweepPlan,
    dir: &Path,
    selection: Selection,
    options: &RunOptions,
) -> Result<RunReport> {
    let indices = selection.indices(plan.total_runs())?;
    let jobs = indices
        .iter()
        .map(|&i| plan.job(dir, i))
        .collect::<Result<Vec<_>>>()?;
    let tally = Tally {
        generations_done: AtomicU64::new(0),
        generations_total: jobs
            .iter()
            .map(|j| u64::from(j.config.evolution.generations))
            .sum(),
        runs_done: AtomicU64::new(0),
        runs_total: jobs.len() as u64,
        progress: options.progress,
    };
    let me = Holder::this_worker();
    let mut report = RunReport::default();
    for job in &jobs {
        let generations = u64::from(job.config.evolution.generations);
        if job.dir.join(RESULT_FILE).exists() {
            tally.add_generations(generations);
            skip_finished(job, options, &mut report);
            tally.finish_run();
            continue;
        }
        let claim = match claim_run(job, &me, options) {
            Ok(Some(claim)) => claim,
            Ok(None) => {
                tally.add_generations(generations);
                report.skipped_running.push(job.index);
                tally.finish_run();
                continue;
            }
            Err(e) => {
                let message = format!("cannot claim: {e}");
                (options.log)(&format!("run {} failed: {message}", job.index));
                report.failed.push((job.index, message));
                tally.finish_run();
                continue;
            }
        };
        // Another worker may have finished it between our look and our claim.
        if job.dir.join(RESULT_FILE).exists() {
            claim.release();
            tally.add_generations(generations);
            skip_finished(job, options, &mut report);
            tally.finish_run();
            continue;
        }
        let before = tally.generations_done.load(Ordering::Relaxed);
        let outcome = run_claimed(job, plan, options, &tally, &claim);
        tally
            .generations_done
            .store(before + generations, Ordering::Relaxed);
        let ours = claim.still_ours();
        match outcome {
            Ok(_) => report.ran.push(job.index),
            Err(Error::Interrupted) => {
                claim.release();
                return Err(Error::Interrupted);
            }
            Err(e) if !ours => {
                // The holder that took the run over writes its files; ours are not wanted.
                (options.log)(&format!(
                    "run {}: stopped ({e}) after another worker took the run over; it finishes the run",
                    job.index
                ));
                report.skipped_running.push(job.index);
            }
            Err(e) => {
                let message = e.to_string();
                (options.log)(&format!("run {} failed: {message}", job.index));
                // Best effort: the failure may be that the directory cannot be written.
                let _ = gnprl_io::write_atomic(
                    &job.dir.join(ERROR_FILE),
                    format!("{message}\n").as_bytes(),
                );
                report.failed.push((job.index, message));
            }
        }
        if !claim.release() && ours {
            (options.log)(&format!(
                "run {}: its claim was taken over as the run ended; the other worker writes the same bytes",
                job.index
            ));
        }
        tally.finish_run();
    }
    Ok(report)
}

/// A finished run: skipped, or failed if its files are not this plan's.
fn skip_finished(job: &Job, options: &RunOptions, report: &mut RunReport) {
    match finished_result(job) {
        Ok(_) => report.skipped_done.push(job.index),
        Err(e) => {
            (options.log)(&format!("run {} failed: {e}", job.index));
            report.failed.push((job.index, e.to_string()));
        }
    }
}

/// Claims the run for this worker: `None` (said in the log) when another worker holds it; a
/// dead or stale claim is taken over, and the log says whose it was and how old.
fn claim_run(job: &Job, me: &Holder, options: &RunOptions) -> std::io::Result<Option<Claim>> {
    match try_claim(&job.dir, me, options.lease)? {
        Attempt::Held(found) => {
            (options.log)(&format!(
                "run {} ({}): skipped, claimed by {}",
                job.index,
                job.dir.display(),
                found.describe()
            ));
            Ok(None)
        }
        Attempt::Claimed { claim, took_over } => {
            if let Some(old) = took_over {
                (options.log)(&format!(
                    "run {}: took over the claim of {} ({})",
                    job.index,
                    old.describe(),
                    why_taken(&old, options.lease)
                ));
            }
            Ok(Some(claim))
        }
    }
}

fn why_taken(old: &Found, lease: Duration) -> String {
    match old.standing(lease) {
        Standing::Dead => "its process is gone".to_string(),
        _ => format!("older than the lease of {} s", lease.as_secs()),
    }
}

/// Trains and tests a claimed run, refreshing the claim as a heartbeat; says so once if the
/// claim was lost on the way (the run is finished anyway: the bytes are the same).
fn run_claimed(
    job: &Job,
    plan: &SweepPlan,
    options: &RunOptions,
    tally: &Tally,
    claim: &Claim,
) -> Result<RunResult> {
    (options.log)(&format!("run {}: {}", job.index, job.dir.display()));
    let last_beat = Mutex::new((Instant::now(), false));
    let on_generation = || {
        tally.add_generations(1);
        let mut beat = last_beat.lock().unwrap_or_else(|e| e.into_inner());
        if beat.0.elapsed() >= HEARTBEAT_EVERY {
            beat.0 = Instant::now();
            if !claim.heartbeat() && !beat.1 {
                beat.1 = true;
                (options.log)(&format!(
                    "run {}: another worker took this run over (our heartbeat was late); finishing it anyway, the bytes are the same",
                    job.index
                ));
            }
        }
        drop(beat);
        tally.report();
    };
    let _ = std::fs::remove_file(job.dir.join(ERROR_FILE));
    execute(job, &plan.tests, options.stop, &on_generation).map(|(result, _)| result)
}
