//! The state of every run of a sweep, read from the run directories alone: done (`result.json`),
//! running (a live claim), failed (`error.txt`), trained but not tested (the task's finished
//! training without `result.json`), abandoned (a claim whose holder is gone), stopped part-way (a
//! checkpoint), or not started.

use crate::claim::{Found, Standing};
use crate::run::{ERROR_FILE, RESULT_FILE};
use crate::task::{SweepPlan, Task};
use std::path::Path;
use std::time::Duration;

/// The state of one run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunState {
    Done,
    /// A live worker holds the run's claim.
    Running(Found),
    Failed(String),
    /// Training finished ([`Task::is_trained`]) but the tests did not (no `result.json`): a run in its
    /// committed form, or one stopped during its tests. `merge` (or `run`) tests it.
    Trained,
    /// Started but stopped: resumes from the checkpoint at this generation.
    Partial(u32),
    /// Claimed by a worker that is gone (a dead process here, or another host silent past the
    /// lease): the next worker takes it over; `Some(g)` if it stopped at a checkpoint.
    Abandoned(Found, Option<u32>),
    Missing,
}

/// The state of every run of a sweep, in index order; `lease` decides when another host's
/// claim counts as abandoned.
#[allow(clippy::type_complexity)]
pub fn status<T: Task>(
    task: &T,
    dir: &Path,
    lease: Duration,
) -> Result<(SweepPlan<T>, Vec<RunState>), T::Error> {
    let plan = SweepPlan::load(task, dir)?;
    let states = (0..plan.total_runs())
        .map(|i| {
            let job = plan.job(task, dir, i)?;
            let claim = Found::read(&job.dir);
            Ok(if job.dir.join(RESULT_FILE).is_file() {
                RunState::Done
            } else if let Some(found) = claim
                .clone()
                .filter(|f| f.standing(lease) == Standing::Live)
            {
                RunState::Running(found)
            } else if let Ok(message) = std::fs::read_to_string(job.dir.join(ERROR_FILE)) {
                RunState::Failed(message.trim().to_string())
            } else if claim.is_none() && task.is_trained(&job.dir) {
                RunState::Trained
            } else if let Some(found) = claim {
                RunState::Abandoned(found, task.checkpoint_generation(&job.dir))
            } else if let Some(g) = task.checkpoint_generation(&job.dir) {
                RunState::Partial(g)
            } else {
                RunState::Missing
            })
        })
        .collect::<Result<Vec<_>, T::Error>>()?;
    Ok((plan, states))
}
