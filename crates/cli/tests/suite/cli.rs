//! The binary: exit codes, messages, the small commands.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::run_gnprl as gnprl;

#[test]
fn sense_prints_eight_integers() {
    let (code, out, err) = gnprl(&[
        "sense",
        "--arena",
        "square",
        "--pose",
        "0.5,0.05,0",
        "--noise",
        "off",
    ]);
    assert_eq!(code, 0, "{err}");
    let values: Vec<u16> = out.split_whitespace().map(|v| v.parse().unwrap()).collect();
    assert_eq!(values.len(), 8);
    assert!(
        values[5] > 100,
        "the right side sensor sees the bottom wall: {values:?}"
    );
    assert_eq!(values[0], 0);
}

pub(super) fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn reproduce_help_names_the_presets_sizes_as_the_defaults() {
    // The size flags are shared with `train`, whose defaults are the paper's; in `reproduce`
    // the preset decides (quick: 150 generations of 200), and the help must not say 500.
    let (code, out, err) = gnprl(&["reproduce", "--help"]);
    assert_eq!(code, 0, "{err}");
    for flag in ["--generations", "--population", "--steps"] {
        let line = out.lines().find(|l| l.contains(flag)).expect(flag);
        assert!(line.contains("reproduce: the preset's"), "{line}");
    }
}

#[test]
fn arena_check_accepts_a_shipped_file_and_list_names_them() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../khepera/arenas/maze.toml");
    let (code, out, err) = gnprl(&["arena", "check", path]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("ok:"), "{out}");
    // Regression: `arena check maze` looked for a file named `maze`; one arena argument, names
    // or paths, for every command.
    let (code, by_name, err) = gnprl(&["arena", "check", "maze"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(by_name, out);
    let (code, out, _) = gnprl(&["arena", "list"]);
    assert_eq!(code, 0);
    for name in ["default", "square", "maze"] {
        assert!(out.contains(name));
    }
}

/// `arena generate`: a valid room, the same bytes for the same seed, another for another seed;
/// an option out of range is named.
#[test]
fn generated_arenas_are_valid_and_a_function_of_their_seed() {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    for (name, seed) in [("a.toml", "7"), ("b.toml", "7"), ("c.toml", "8")] {
        let (code, stdout, err) =
            gnprl(&["arena", "generate", "--seed", seed, "--out", &out(name)]);
        assert_eq!(code, 0, "{err}");
        assert!(stdout.contains("wrote"), "{stdout}");
        let (code, checked, err) = gnprl(&["arena", "check", &out(name)]);
        assert_eq!(code, 0, "{err}");
        assert!(checked.starts_with("ok:"), "{checked}");
    }
    let bytes = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
    assert_eq!(bytes("a.toml"), bytes("b.toml"));
    assert_ne!(bytes("a.toml"), bytes("c.toml"));
    let (code, _, err) = gnprl(&[
        "arena",
        "generate",
        "--seed",
        "1",
        "--size",
        "0.1",
        "--out",
        &out("d.toml"),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("size") && err.contains("0.1"), "{err}");
}

/// Flags override the file, so a file is validated together with the flags, not before them: a
/// population of 12 only with the operator counts `--population 12` rescales. An earlier
/// version's adaptive file (`[adaptive] enabled = true`) still reads, the run's config.toml says
/// `subnodes = "adaptive"`, and `gnprl test` calls its program adaptive (not "4 subnodes").
#[test]
fn a_config_file_valid_only_with_the_flags_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let adaptive = file(dir.path(), "a.toml", "[adaptive]\nenabled = true\n");
    let population = file(dir.path(), "p.toml", "[evolution]\npopulation = 12\n");
    for (flags, config) in [
        (["-m", "adaptive"], &adaptive),
        (["--population", "12"], &population),
    ] {
        let run = dir.path().join(format!("run{}", flags[0]));
        let mut args = vec!["train", "--config", config.to_str().unwrap()];
        args.extend(flags);
        args.extend([
            "--generations",
            "1",
            "--steps",
            "20",
            "--out",
            run.to_str().unwrap(),
        ]);
        if flags[0] == "-m" {
            args.extend(["--population", "12"]);
        }
        let (code, _, err) = gnprl(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
        let written = std::fs::read_to_string(run.join("config.toml")).unwrap();
        assert!(written.contains("population = 12"), "{written}");
        if flags[0] == "-m" {
            assert!(written.contains("subnodes = \"adaptive\""), "{written}");
            assert!(
                !written.contains("enabled = true\nbase_subnodes"),
                "{written}"
            );
            let best = run.join("best.json");
            let (code, out, err) = gnprl(&[
                "test",
                "--individual",
                best.to_str().unwrap(),
                "--out",
                run.join("test").to_str().unwrap(),
            ]);
            assert_eq!(code, 0, "{err}");
            assert!(out.contains("with adaptive subnodes, Sarsa on"), "{out}");
        }
    }
    // Without the flag that makes it valid, the same file is still refused, naming its key.
    let (code, _, err) = gnprl(&[
        "train",
        "--config",
        population.to_str().unwrap(),
        "--out",
        dir.path().join("bad").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("= 600"), "{err}");
}

#[test]
fn train_then_test_then_trajectory_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_s = run.to_str().unwrap();
    let (code, out, err) = gnprl(&[
        "train",
        "-m",
        "2",
        "--population",
        "12",
        "--generations",
        "2",
        "--steps",
        "100",
        "--out",
        run_s,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("final best fitness"), "{out}");
    // The run's own config.toml is the base of a resume: no flag needs retyping, and a flag
    // that changes the run is refused.
    let (code, _, err) = gnprl(&["train", "--out", run_s, "--resume"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = gnprl(&["train", "--out", run_s, "--resume", "--steps", "99"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("different configuration"), "{err}");
    let best = run.join("best.json");
    let test_dir = dir.path().join("test");
    let (code, out, err) = gnprl(&[
        "test",
        "--individual",
        best.to_str().unwrap(),
        "--scenario",
        "sim2",
        "--out",
        test_dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("5 faulty sensors"), "{out}");
    // Regression: the header said "with 1 subnodes".
    assert!(out.contains("with 2 subnodes, Sarsa on"), "{out}");
    // Regression: a failure after the episode's end was dropped in silence.
    let (code, _, err) = gnprl(&[
        "test",
        "--individual",
        best.to_str().unwrap(),
        "--faults",
        "1000:2,2000:5",
        "--length",
        "1000",
        "--out",
        test_dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--length 1000: the failure 1000:2 is outside the episode of 1000 steps"),
        "{err}"
    );
    let csv = std::fs::read_to_string(test_dir.join("rewards.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 5 * 1000);
    let picture = dir.path().join("path.svg");
    let (code, _, err) = gnprl(&[
        "trajectory",
        "--individual",
        best.to_str().unwrap(),
        "--faults",
        "200:2+5",
        "--length",
        "400",
        "--out",
        picture.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let svg = std::fs::read_to_string(&picture).unwrap();
    assert!(svg.contains("<svg") && svg.contains("sensor 2+5 fails"));
}

#[test]
fn the_tileworld_command_runs_its_tiny_experiment() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    let (code, stdout, err) = gnprl(&[
        "tileworld",
        "--size",
        "tiny",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("| SGNP (m=1) |") && stdout.contains("| GNP-RL (m=2) |"),
        "{stdout}"
    );
    for f in [
        "table.md",
        "fitness.svg",
        "fitness.png",
        "results.json",
        "generations.csv",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // Its runs are a sweep of the tileworld task, which `gnprl sweep` (the wall task's) names
    // and refuses rather than misreading.
    let plan = out.join("sweep");
    assert!(plan.join("plan.json").is_file());
    let (code, _, err) = gnprl(&["sweep", "status", "--dir", plan.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("a plan of the task tileworld, not of wall"),
        "{err}"
    );
}

#[test]
fn reproduce_with_one_and_two_rayon_threads_writes_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let mut snapshots = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("t{threads}"));
        let status = Command::new(env!("CARGO_BIN_EXE_gnprl"))
            .args([
                "reproduce",
                "--preset",
                "tiny",
                "--subnodes",
                "1,3,adaptive",
                "--out",
            ])
            .arg(&out)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "{}",
            String::from_utf8_lossy(&status.stderr)
        );
        let timing = std::fs::read_to_string(out.join("timing.json")).unwrap();
        assert!(
            timing.contains(&format!("\"threads\": {threads}")),
            "{timing}"
        );
        snapshots.push(super::snapshot(&out, &super::is_timing));
    }
    assert_eq!(snapshots[0].len(), snapshots[1].len());
    for ((name, a), (_, b)) in snapshots[0].iter().zip(&snapshots[1]) {
        assert!(a == b, "{name} differs between RAYON_NUM_THREADS=1 and 2");
    }
}

/// Output into a pipe whose reader has gone (`gnprl sweep status | head -1`) ends the process
/// quietly, as SIGPIPE does other tools, instead of a panic and a backtrace from `println!`.
#[test]
#[cfg(unix)]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::os::unix::process::ExitStatusExt;
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/paper");
    let mut child = Command::new(env!("CARGO_BIN_EXE_gnprl"))
        .args(["sweep", "status", "--dir", committed.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.signal(), Some(13), "{:?}: {err}", out.status);
}
