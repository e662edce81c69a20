//! Running a sweep's runs: [`execute`] has the task train and test one run ([`Task::execute`])
//! and writes its [`RunResult`] (`result.json`) last; [`run_plan`] works through a selection of
//! the plan's runs, skipping finished ones and ones another live process holds.
//!
//! Invariants: a run with `result.json` is finished and is never run again; a worker trains or
//! tests a run only while it holds the run's claim ([`crate::claim`]), so two workers never start
//! the same run on one host, and a worker never writes into a run it does not hold; a run's files
//! are a pure function of (plan, index); a failing run leaves `error.txt` and the others go on;
//! an interrupt stops at once and keeps the checkpoint.

use crate::claim::{
    Attempt, Claim, DEFAULT_LEASE, Found, HEARTBEAT_EVERY, Holder, Standing, try_claim,
};
use crate::error::Error;
use crate::select::Selection;
use crate::task::{Control, Job, RunResult, SweepPlan, Task, TestRows};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

pub(crate) const ERROR_FILE: &str = "error.txt";
pub(crate) const RESULT_FILE: &str = "result.json";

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
pub(crate) fn finished_result<T: Task>(
    task: &T,
    job: &Job<T::Config>,
    tests: &[T::Test],
) -> Result<Option<RunResult<T>>, T::Error> {
    let result_path = job.dir.join(RESULT_FILE);
    if !result_path.exists() {
        return Ok(None);
    }
    let text = gnprl_io::read_text(&result_path).map_err(Error::from)?;
    let result = task
        .parse_result(&text, job, tests)
        .map_err(|e| Error::in_file(&result_path, format!("not a valid run result: {e}")))?;
    job.check_config_file(task)?;
    Ok(Some(result))
}

/// Trains and tests one run, or loads it if it already finished. Returns the result and
/// whether it was loaded.
pub fn execute<T: Task>(
    task: &T,
    job: &Job<T::Config>,
    tests: &[T::Test],
    control: &Control,
) -> Result<(RunResult<T>, bool), T::Error> {
    if let Some(result) = finished_result(task, job, tests)? {
        return Ok((result, true));
    }
    let outcome = task.execute(job, tests, control)?;
    let result = RunResult {
        run: job.run,
        seed: job.seed,
        trained: outcome.trained,
        tests: tests
            .iter()
            .zip(outcome.rows)
            .map(|(test, rows)| TestRows {
                name: task.test_name(test),
                rows,
            })
            .collect(),
    };
    gnprl_io::write_atomic(
        &job.dir.join(RESULT_FILE),
        serde_json::to_string(&result)
            .expect("a run result serialises")
            .as_bytes(),
    )
    .map_err(Error::from)?;
    Ok((result, false))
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

/// Runs the selected runs of the plan in `dir`, one after another (each run uses every rayon
/// thread), skipping finished ones and ones another live process holds. A failing run leaves
/// `error.txt` and the others go on; an interrupt stops at once (the checkpoint is kept).
pub fn run_plan<T: Task>(
    task: &T,
    plan: &SweepPlan<T>,
    dir: &Path,
    selection: Selection,
    options: &RunOptions,
) -> Result<RunReport, T::Error> {
    let indices = selection.indices(plan.total_runs())?;
    let jobs = indices
        .iter()
        .map(|&i| plan.job(task, dir, i))
        .collect::<Result<Vec<_>, _>>()?;
    let tally = Tally {
        generations_done: AtomicU64::new(0),
        generations_total: jobs.iter().map(|j| task.generations(&j.config)).sum(),
        runs_done: AtomicU64::new(0),
        runs_total: jobs.len() as u64,
        progress: options.progress,
    };
    let me = Holder::this_worker();
    let mut report = RunReport::default();
    for job in &jobs {
        let generations = task.generations(&job.config);
        if job.dir.join(RESULT_FILE).exists() {
            tally.add_generations(generations);
            skip_finished(task, plan, job, options, &mut report);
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
            skip_finished(task, plan, job, options, &mut report);
            tally.finish_run();
            continue;
        }
        let before = tally.generations_done.load(Ordering::Relaxed);
        let outcome = run_claimed(task, job, plan, options, &tally, &claim);
        tally
            .generations_done
            .store(before + generations, Ordering::Relaxed);
        let ours = claim.still_ours();
        match outcome {
            Ok(_) => report.ran.push(job.index),
            Err(e) if T::is_interrupted(&e) => {
                claim.release();
                return Err(e);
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
fn skip_finished<T: Task>(
    task: &T,
    plan: &SweepPlan<T>,
    job: &Job<T::Config>,
    options: &RunOptions,
    report: &mut RunReport,
) {
    match finished_result(task, job, &plan.tests) {
        Ok(_) => report.skipped_done.push(job.index),
        Err(e) => {
            (options.log)(&format!("run {} failed: {e}", job.index));
            report.failed.push((job.index, e.to_string()));
        }
    }
}

/// Claims the run for this worker: `None` (said in the log) when another worker holds it; a
/// dead or stale claim is taken over, and the log says whose it was and how old.
fn claim_run<C>(job: &Job<C>, me: &Holder, options: &RunOptions) -> std::io::Result<Option<Claim>> {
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
fn run_claimed<T: Task>(
    task: &T,
    job: &Job<T::Config>,
    plan: &SweepPlan<T>,
    options: &RunOptions,
    tally: &Tally,
    claim: &Claim,
) -> Result<RunResult<T>, T::Error> {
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
    let control = Control {
        stop: options.stop,
        on_generation: &on_generation,
    };
    execute(task, job, &plan.tests, &control).map(|(result, _)| result)
}
