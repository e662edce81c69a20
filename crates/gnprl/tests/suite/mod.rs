//! Shared helpers.

mod architecture;
mod layers;
mod loaders;
mod reproduce;
mod scenario;
mod sweep;
mod train;
mod verdicts;
mod wall;

use gnprl::{ExperimentConfig, Preset};
use std::path::Path;

/// The tiny preset's configuration: seconds per run.
pub fn tiny_config() -> ExperimentConfig {
    Preset::Tiny.config()
}

/// Every file under `dir` (relative path, bytes), sorted, skipping names for which `skip` holds.
pub fn snapshot(dir: &Path, skip: &dyn Fn(&str) -> bool) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let rel = path.strip_prefix(dir).unwrap().display().to_string();
                if !skip(&rel) {
                    out.push((rel, std::fs::read(&path).unwrap()));
                }
            }
        }
    }
    out.sort();
    out
}

/// Names of files that may legitimately differ between two identical runs (wall-clock time).
pub fn is_timing(name: &str) -> bool {
    name.ends_with("timing.csv") || name.ends_with("timing.json")
}
