//! Interruptions: SIGKILL at many moments, then resume, gives the uninterrupted run's bytes and
//! never leaves a partial result file; SIGINT and SIGTERM stop cleanly after a checkpoint. For
//! the wall task (`train`, `reproduce`) and a native Gymnasium environment (`gym train`).

use super::{is_timing, snapshot};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};

const TRAIN: &[&str] = &[
    "train",
    "-m",
    "3",
    "--population",
    "40",
    "--generations",
    "24",
    "--steps",
    "400",
    "--checkpoint-every",
    "2",
    "--seed",
    "7",
];
const REPRODUCE: &[&str] = &[
    "reproduce",
    "--preset",
    "tiny",
    "--runs",
    "2",
    "--subnodes",
    "1,2,4",
    "--generations",
    "8",
    "--population",
    "20",
];

/// A native Gymnasium environment's run: Acrobot-v1's episodes last up to 500 steps, so that a
/// generation takes long enough for a signal to land inside the run.
const GYM_TRAIN: &[&str] = &[
    "gym",
    "train",
    "--env",
    "Acrobot-v1",
    "--population",
    "60",
    "--generations",
    "30",
    "--episodes",
    "2",
    "--stop-at",
    "none",
    "--checkpoint-every",
    "2",
    "--seed",
    "7",
];

fn command(args: &[&str], out: &Path, resume: bool) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gnprl"));
    c.args(args).arg("--out").arg(out);
    if resume && (args[0] == "train" || args.starts_with(&["gym", "train"])) {
        c.arg("--resume");
    }
    c.stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

/// The generations done according to one progress line of either command.
fn generations_in(line: &str) -> Option<u64> {
    if let Some(rest) = line.strip_prefix("generation ") {
        return rest.split('/').next()?.parse().ok();
    }
    let after = line.split("generations ").nth(1)?;
    after.split('/').next()?.parse().ok()
}

/// Runs until `target` generations are reported, then sends `signal`; returns the exit code.
fn run_until(args: &[&str], out: &Path, resume: bool, target: u64, signal: &str) -> Option<i32> {
    let mut child = command(args, out, resume).spawn().unwrap();
    let stderr = child.stderr.take().unwrap();
    let mut signalled = false;
    for line in BufReader::new(stderr).lines() {
        let line = line.unwrap();
        if !signalled && generations_in(&line).is_some_and(|g| g >= target) {
            Command::new("kill")
                .args([signal, &child.id().to_string()])
                .status()
                .unwrap();
            signalled = true;
        }
    }
    child.wait().unwrap().code()
}

/// Every result file present is complete: JSON parses, CSV ends with a full line.
fn assert_no_partial_files(dir: &Path) {
    for (name, bytes) in snapshot(dir, &|n: &str| n.ends_with(".tmp")) {
        if name.ends_with(".json") {
            serde_json::from_slice::<serde_json::Value>(&bytes)
                .unwrap_or_else(|e| panic!("{name} is corrupt: {e}"));
        }
        if name.ends_with(".csv") || name.ends_with(".md") || name.ends_with(".toml") {
            assert!(bytes.ends_with(b"\n"), "{name} is cut short");
        }
    }
}

fn killed_and_resumed_equals_straight(args: &[&str], targets: &[u64]) {
    let straight = tempfile::tempdir().unwrap();
    let status = command(args, straight.path(), false).status().unwrap();
    assert!(status.success());
    let expected = snapshot(straight.path(), &is_timing);

    let dir = tempfile::tempdir().unwrap();
    for (i, &target) in targets.iter().enumerate() {
        let code = run_until(args, dir.path(), i > 0, target, "-KILL");
        assert_eq!(code, None, "killed by a signal at generation {target}");
        assert_no_partial_files(dir.path());
    }
    let status = command(args, dir.path(), true).status().unwrap();
    assert!(status.success());
    let resumed = snapshot(dir.path(), &is_timing);
    assert_eq!(
        expected.iter().map(|(n, _)| n).collect::<Vec<_>>(),
        resumed.iter().map(|(n, _)| n).collect::<Vec<_>>(),
        "the same files, no temporary file left"
    );
    for ((name, a), (_, b)) in expected.iter().zip(&resumed) {
        assert!(a == b, "{name} differs after SIGKILL and resume");
    }
}

#[test]
fn train_killed_at_five_moments_resumes_to_identical_files() {
    killed_and_resumed_equals_straight(TRAIN, &[2, 5, 9, 14, 20]);
}

#[test]
fn reproduce_killed_at_five_moments_resumes_to_identical_files() {
    // Tiny runs: the kill lands between runs as well as inside one.
    killed_and_resumed_equals_straight(REPRODUCE, &[1, 10, 20, 30, 40]);
}

#[test]
fn gym_train_killed_at_five_moments_resumes_to_identical_files() {
    killed_and_resumed_equals_straight(GYM_TRAIN, &[2, 5, 9, 14, 20]);
}

#[test]
fn gym_train_stopped_by_ctrl_c_resumes_to_identical_files() {
    let straight = tempfile::tempdir().unwrap();
    assert!(
        command(GYM_TRAIN, straight.path(), false)
            .status()
            .unwrap()
            .success()
    );
    let dir = tempfile::tempdir().unwrap();
    for (i, target) in [3, 11].into_iter().enumerate() {
        let code = run_until(GYM_TRAIN, dir.path(), i > 0, target, "-INT");
        assert_eq!(code, Some(130), "stopped by Ctrl-C at generation {target}");
        assert_no_partial_files(dir.path());
        assert!(dir.path().join("checkpoint.json").is_file());
    }
    assert!(
        command(GYM_TRAIN, dir.path(), true)
            .status()
            .unwrap()
            .success()
    );
    let expected = snapshot(straight.path(), &is_timing);
    let resumed = snapshot(dir.path(), &is_timing);
    assert_eq!(
        expected.iter().map(|(n, _)| n).collect::<Vec<_>>(),
        resumed.iter().map(|(n, _)| n).collect::<Vec<_>>()
    );
    for ((name, a), (_, b)) in expected.iter().zip(&resumed) {
        assert!(a == b, "{name} differs after Ctrl-C and resume");
    }
}

#[test]
fn ctrl_c_saves_a_checkpoint_and_says_how_to_resume() {
    interrupted_by("-INT");
}

/// What a scheduler sends: Slurm's scancel and time limit, Kubernetes' pod termination.
#[test]
fn sigterm_saves_a_checkpoint_like_ctrl_c() {
    interrupted_by("-TERM");
}

fn interrupted_by(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let mut child = command(TRAIN, dir.path(), false).spawn().unwrap();
    let stderr = child.stderr.take().unwrap();
    let mut lines = Vec::new();
    let mut signalled = false;
    for line in BufReader::new(stderr).lines() {
        let line = line.unwrap();
        if !signalled && generations_in(&line).is_some_and(|g| g >= 3) {
            Command::new("kill")
                .args([signal, &child.id().to_string()])
                .status()
                .unwrap();
            signalled = true;
        }
        lines.push(line);
    }
    let code = child.wait().unwrap().code();
    let text = lines.join("\n");
    assert!(signalled);
    // 24 generations, interrupted at the third: the run stops well before its end.
    assert_eq!(code, Some(130), "{text}");
    assert!(
        text.contains("checkpoint saved") && text.contains("--resume"),
        "{text}"
    );
    assert!(dir.path().join("checkpoint.json").is_file());
    assert!(
        !dir.path().join("best.json").exists(),
        "an interrupted run has no final result yet"
    );
    let status = command(TRAIN, dir.path(), true).status().unwrap();
    assert!(status.success());
}

/// A command that keeps no checkpoint (`bench` measures for a while) must not promise one: an
/// interrupt stops it at once, by the signal, rather than being caught and ignored until the work
/// is done. SIGTERM rather than SIGINT, because a test run started in the background by a
/// non-interactive shell inherits SIGINT ignored, and the signal's default action is the point.
#[test]
fn an_interrupt_stops_a_command_without_checkpoints_at_once() {
    use std::os::unix::process::ExitStatusExt;
    let mut child = Command::new(env!("CARGO_BIN_EXE_gnprl"))
        .arg("bench")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Long enough for the process to be past its start-up, where a handler would be installed.
    std::thread::sleep(std::time::Duration::from_millis(500));
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let mut status = None;
    for _ in 0..200 {
        status = child.try_wait().unwrap();
        if status.is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let Some(status) = status else {
        child.kill().unwrap();
        child.wait().unwrap();
        panic!("bench went on for 20 s after SIGTERM");
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.signal(), Some(15), "{status:?}: {stderr}");
    assert!(!stderr.contains("checkpoint"), "{stderr}");
}
