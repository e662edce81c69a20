//! Rewriting a sweep directory that an earlier version wrote in this version's form
//! (`gnprl sweep upgrade`): the points' configurations in `plan.json`, every run's `config.toml`
//! and `summary.json`. Earlier versions marked an adaptive program with `adaptive.enabled = true`
//! beside `program.subnodes = 4`, and wrote its `summary.json` with `"subnodes": 4`; this version
//! writes `subnodes = "adaptive"` in both.
//!
//! Invariants: an upgrade changes the form only — every file it rewrites reads back as the same
//! configuration (checked before writing), so finished runs stay finished and their results do
//! not change; a directory already in this version's form is left byte for byte as it was; every
//! file is written atomically.

use super::WallSweep;
use crate::config::ExperimentConfig;
use crate::error::{Error, Result};
use crate::train::TrainSummary;
use std::path::{Path, PathBuf};

/// What an upgrade rewrote.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Upgraded {
    /// Whether `plan.json` was rewritten.
    pub plan: bool,
    /// Configuration files rewritten: the runs' `config.toml` and the directory's own.
    pub configs: usize,
    /// Runs whose `summary.json` was rewritten.
    pub summaries: usize,
}

impl Upgraded {
    pub fn changed(&self) -> bool {
        self.plan || self.configs > 0 || self.summaries > 0
    }
}

/// Rewrites the sweep in `dir` in this version's form; see the module documentation. Every file
/// is read and checked before the first is written, so a directory that cannot be upgraded is
/// left as it was.
pub fn upgrade(task: &WallSweep, dir: &Path) -> Result<Upgraded> {
    let mut plan = task.load_plan(dir)?;
    let mut upgraded = Upgraded::default();
    for point in &mut plan.points {
        let config = ExperimentConfig::from_toml_str(&point.config, gnprl_sweep::PLAN_FILE)?;
        let current = config.to_toml();
        if current != point.config {
            point.config = current;
            upgraded.plan = true;
        }
    }
    let mut writes: Vec<(PathBuf, String)> = Vec::new();
    if let Some(text) = upgraded_config(&dir.join("config.toml"), None)? {
        writes.push((dir.join("config.toml"), text));
        upgraded.configs += 1;
    }
    for index in 0..plan.total_runs() {
        let job = plan.job(task, dir, index)?;
        if let Some(text) = upgraded_config(&job.config_file(), Some(&job.config))? {
            writes.push((job.config_file(), text));
            upgraded.configs += 1;
        }
        let summary_path = job.dir.join("summary.json");
        if !summary_path.is_file() {
            continue;
        }
        let text = gnprl_io::read_text(&summary_path)?;
        let mut summary: TrainSummary = serde_json::from_str(&text).map_err(|e| Error::InFile {
            path: summary_path.display().to_string(),
            message: format!("not a run summary: {e}"),
        })?;
        summary.subnodes = job.config.program.subnodes;
        let current = serde_json::to_string_pretty(&summary).expect("a summary serialises");
        if current != text {
            writes.push((summary_path, current));
            upgraded.summaries += 1;
        }
    }
    if upgraded.plan {
        plan.write(task, dir, None, true)?;
    }
    for (path, text) in writes {
        gnprl_io::write_atomic(&path, text.as_bytes())?;
    }
    Ok(upgraded)
}

/// The configuration file at `path` in this version's form, if there is one and its form is
/// not this version's; with `expected`, the file must hold that configuration.
fn upgraded_config(path: &Path, expected: Option<&ExperimentConfig>) -> Result<Option<String>> {
    if !path.is_file() {
        return Ok(None);
    }
    let text = gnprl_io::read_text(path)?;
    let config = ExperimentConfig::from_toml_str(&text, &path.display().to_string())?;
    if expected.is_some_and(|e| e != &config) {
        return Err(Error::InFile {
            path: path.display().to_string(),
            message: "this run was made with a different configuration than the plan gives it; nothing was upgraded".into(),
        });
    }
    let current = config.to_toml();
    Ok((current != text).then_some(current))
}
