//! The state of every run of a sweep, read from the run directories alone: done (`result.json`),
//! running (a live claim), failed (`error.txt`), trained but not tested (`summary.json` without
//! `result.json`), abandoned (a claim whose holder is gone), stopped part-way (a checkpoint), or
//! not started.

use super::claim::{Found, Standing};
use super::plan::SweepPlan;
use super::run::{ERROR_FILE, RESULT_FILE};
use crate::error::Result;
use serde::Deserialize;
use std::path::Path;
use std::time::Duration;

/// The state of one run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunState {
    Done,
    /// A live worker holds the run's claim.
    Running(Found),
    Failed(String),
    /// Training finished (`summary.json`) but the tests did not (no `result.json`): a run in its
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
pub fn status(dir: &Path, lease: Duration) -> Result<(SweepPlan, Vec<RunState>)> {
    let plan = SweepPlan::load(dir)?;
    let states = (0..plan.total_runs())
        .map(|i| {
            let job = plan.job(dir, i)?;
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
            } else if claim.is_none() && job.dir.join("summary.json").is_file() {
                RunState::Trained
            } else if let Some(found) = claim {
                RunState::Abandoned(found, checkpoint_generation(&job.dir))
            } else if let Some(g) = checkpoint_generation(&job.dir) {
                RunState::Partial(g)
            } else {
                RunState::Missing
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((plan, states))
}

fn checkpoint_generation(dir: &Path) -> Option<u32> {
    #[derive(Deserialize)]
    struct Head {
        generation: u32,
    }
    let text = std::fs::read_to_string(dir.join("checkpoint.json")).ok()?;
    serde_json::from_str::<Head>(&text)
        .ok()
        .map(|h| h.generation)
}
