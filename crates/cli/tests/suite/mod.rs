//! Shared helpers.

mod claims;
mod cli;
mod errors;
mod gym;
mod interrupt;
mod replay;
mod show;
mod sweep;

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs the binary: (exit code, stdout, stderr).
pub fn run_gnprl(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gnprl"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The workspace's root directory.
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A committed trained program: the paper-scale results' 3-subnode run 2 (with its
/// `config.toml` beside it, which the commands read).
pub fn committed_individual() -> PathBuf {
    workspace().join("docs/results/paper/runs/subnodes=3/run02/best.json")
}

/// `gnprl COMMAND --individual <the committed individual> --out OUT EXTRA...`.
pub fn run_on_committed(command: &str, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let individual = committed_individual();
    let mut args = vec![
        command,
        "--individual",
        individual.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    run_gnprl(&args)
}

/// The episode the commands show for `scenario` on the committed program, computed by the
/// library as `gnprl test`, `trajectory`, `show` and `replay` run it by default: the
/// configuration beside the individual, the paper's fault order, Sarsa on, seed 1.
pub fn committed_episode(scenario: gnprl::Scenario) -> (gnp::Program, gnprl::EpisodeRecord) {
    use gnprl::{TestOptions, run_scenario};
    let individual = committed_individual();
    let program = gnprl::load_individual(&individual).unwrap();
    let config = gnprl::ExperimentConfig::default()
        .overlaid_with_file(&individual.with_file_name("config.toml"))
        .unwrap();
    let arena = gnprl::load_arena(&config.task.arena).unwrap();
    let result = run_scenario(
        &program,
        &arena,
        &config,
        &scenario,
        &TestOptions::default(),
        1,
    );
    let episode = gnprl::shown_episode(&result).unwrap().clone();
    (program, episode)
}

/// Whether an external tool the test needs is there: `true` if `probe` runs; otherwise a
/// failure when the environment variable `require` is `1` (CI sets it), else a "skipped" line
/// and `false`.
pub fn tool_available(name: &str, require: &str, probe: &mut Command) -> bool {
    let found = probe
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !found {
        assert!(
            std::env::var(require).as_deref() != Ok("1"),
            "{require}=1 but {name} cannot be run ({probe:?})"
        );
        println!("skipped: no {name} ({probe:?} failed; set {require}=1 to make this a failure)");
    }
    found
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
