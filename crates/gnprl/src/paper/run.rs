//! Running the paper's experiment: [`reproduce`] trains (or finishes) a planned
//! [`Reproduction`](super::Reproduction) on the sweep machinery into its output directory and
//! writes every result file through the paper's merge.
//!
//! Invariant: the results are a pure function of the plan; wall-clock time goes to
//! `timing.json` only.

use super::reproduce::Planned;
use super::summary::ExperimentSummary;
use crate::error::{Error, Result};
use crate::sweep::{self, RunOptions, Selection, SweepPlan, WallSweep};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// How to run it.
pub struct ReproduceOptions<'a> {
    pub progress: &'a (dyn Fn(&sweep::Progress) + Sync),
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
fn refuse_other_runs(task: &WallSweep, plan: &SweepPlan, out: &Path) -> Result<()> {
    for index in 0..plan.total_runs() {
        let job = plan.job(task, out, index)?;
        if job.config_file().is_file() {
            job.check_config_file(task)?;
        }
    }
    Ok(())
}

/// Runs (or finishes) the planned experiment into `out` and writes every result file.
pub fn reproduce(
    planned: &Planned,
    out: &Path,
    options: &ReproduceOptions,
) -> Result<ExperimentSummary> {
    let Planned {
        reproduction,
        sweep: sweep_plan,
        spec,
    } = planned;
    let task = super::sweep_task();
    refuse_other_runs(&task, sweep_plan, out)?;
    let started = Instant::now();
    gnprl_io::create_dir(out)?;
    gnprl_io::remove_stale_temps(out)?;
    // The written spec names the base configuration beside it, so that `gnprl sweep plan --spec
    // OUT/sweep.toml` plans exactly this experiment, flags and --config included.
    gnprl_io::write_atomic(
        &out.join("config.toml"),
        reproduction.config.to_toml().as_bytes(),
    )?;
    let mut spec = spec.clone();
    spec.base = Some("config.toml".into());
    // The reproduction owns its directory: a different --runs or --subnodes replaces the plan,
    // and the runs both plans share are reused (their seeds and directories do not change).
    sweep_plan.write(&task, out, Some(&spec.to_toml()), true)?;
    let report = gnprl_sweep::run_plan(
        &task,
        sweep_plan,
        out,
        Selection::ALL,
        &RunOptions {
            progress: options.progress,
            stop: options.stop,
            ..RunOptions::default()
        },
    )?;
    if let Some((index, message)) = report.failed.first() {
        return Err(Error::RunsFailed(format!(
            "{} of the runs failed; run {index}: {message}",
            report.failed.len()
        )));
    }
    let (merged, summary) = super::merge(out)?;
    let summary = summary.ok_or_else(|| Error::RunsMissing {
        runs: sweep::ranges(&merged.missing),
    })?;
    gnprl_io::write_atomic(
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
