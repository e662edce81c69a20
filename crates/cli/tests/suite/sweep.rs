//! Sweeps through the binary: shards in separate processes merge to the same bytes as one
//! process, a killed shard's rerun finishes only what is missing, the binary takes its share and
//! its threads from the scheduler's environment, and bad specs exit 2 naming the key.

use super::{is_timing, snapshot};
use gnprl::RunState;
use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const SPEC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/sweep-tiny.toml");

pub(super) fn gnprl(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gnprl"))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .env_remove("SLURM_CPUS_PER_TASK")
        .env_remove("RAYON_NUM_THREADS")
        .envs(env.iter().copied())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `gnprl sweep plan --spec SPEC --out OUT`.
pub(super) fn plan_into(spec: &Path, out: &Path) -> (i32, String, String) {
    gnprl(
        &[
            "sweep",
            "plan",
            "--spec",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    )
}

fn planned(dir: &Path) -> PathBuf {
    let (code, out, err) = plan_into(Path::new(SPEC), dir);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("planned 8 runs (4 grid points × 2 runs)"),
        "{out}"
    );
    dir.to_path_buf()
}

/// The merged files (and the finished runs' results), without wall-clock timings.
pub(super) fn merged_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    snapshot(dir, &|name| {
        is_timing(name) || name.ends_with("running.json") || name.ends_with("checkpoint.json")
    })
}

fn run_ok(dir: &Path, extra: &[&str], env: &[(&str, &str)]) -> String {
    let mut args = vec!["sweep", "run", "--dir", dir.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (code, out, err) = gnprl(&args, env);
    assert_eq!(code, 0, "{args:?}: {err}");
    out
}

pub(super) fn merge_ok(dir: &Path) {
    let (code, out, err) = gnprl(&["sweep", "merge", "--dir", dir.to_str().unwrap()], &[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("merged 8 of 8 runs"), "{out}");
}

#[test]
fn three_shards_in_separate_processes_merge_to_the_bytes_of_one_process() {
    let root = tempfile::tempdir().unwrap();
    let single = planned(&root.path().join("single"));
    run_ok(&single, &["--shard", "0/1"], &[]);
    merge_ok(&single);

    let sharded = planned(&root.path().join("sharded"));
    let children: Vec<_> = (0..3)
        .map(|k| {
            Command::new(env!("CARGO_BIN_EXE_gnprl"))
                .args(["sweep", "run", "--dir", sharded.to_str().unwrap()])
                .args(["--shard", &format!("{k}/3")])
                .env("RAYON_NUM_THREADS", "1")
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    for mut child in children {
        assert!(child.wait().unwrap().success());
    }
    merge_ok(&sharded);

    for name in ["summary.csv", "runs.csv", "summary.md"] {
        let a = std::fs::read(single.join(name)).unwrap();
        let b = std::fs::read(sharded.join(name)).unwrap();
        assert!(
            a == b,
            "{name} differs between one process and three shards"
        );
    }
    assert_eq!(merged_files(&single), merged_files(&sharded));
    for name in ["summary.csv", "runs.csv"] {
        let text = std::fs::read_to_string(single.join(name)).unwrap();
        let fields = |line: &str| csv_fields(line).len();
        let header = text.lines().next().unwrap();
        for line in text.lines() {
            assert_eq!(fields(line), fields(header), "{name}: {line}");
        }
    }
    let summary = std::fs::read_to_string(single.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 5, "a header and four grid points");
    let first = csv_fields(summary.lines().nth(1).unwrap());
    assert_eq!(
        first[..4],
        ["learning.alpha=0.1,subnodes=1", "0.1", "1", "2"]
    );
    assert!(summary.starts_with("point,learning.alpha,subnodes,runs,train_best_mean"));
    assert!(
        summary.contains("left_dead_mean_mean"),
        "the custom test's column"
    );
    assert!(single.join("plots/sim1_mean-vs-subnodes.png").is_file());
}

/// The fields of a CSV line (double-quoted fields may hold commas).
fn csv_fields(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(String::new()),
            c => fields.last_mut().unwrap().push(c),
        }
    }
    fields
}

#[test]
fn a_killed_shard_rerun_finishes_the_missing_runs_only() {
    let root = tempfile::tempdir().unwrap();
    let straight = planned(&root.path().join("straight"));
    run_ok(&straight, &[], &[]);
    merge_ok(&straight);

    let dir = planned(&root.path().join("killed"));
    // Shard 0/2 holds runs 0, 2, 4, 6: kill it as it starts its third run.
    let mut child = Command::new(env!("CARGO_BIN_EXE_gnprl"))
        .args([
            "sweep",
            "run",
            "--dir",
            dir.to_str().unwrap(),
            "--shard",
            "0/2",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    for line in BufReader::new(stderr).lines() {
        if line.unwrap().starts_with("run 4:") {
            child.kill().unwrap();
            break;
        }
    }
    child.wait().unwrap();
    let (_, states) = gnprl::sweep_task()
        .status(&dir, gnprl::DEFAULT_LEASE)
        .unwrap();
    assert_eq!(states[0], RunState::Done);
    assert_eq!(states[2], RunState::Done);
    // Run 4 was starting when the kill came (it may just have finished); run 6 never began.
    assert_eq!(states[6], RunState::Missing);
    let done: Vec<usize> = [0, 2, 4, 6]
        .into_iter()
        .filter(|&i| states[i] == RunState::Done)
        .collect();
    let plan = gnprl::sweep_task().load_plan(&dir).unwrap();
    let finished = |i: usize| {
        plan.job(&gnprl::sweep_task(), &dir, i)
            .unwrap()
            .dir
            .join("result.json")
    };
    let before: HashMap<usize, std::time::SystemTime> = done
        .iter()
        .map(|&i| {
            (
                i,
                std::fs::metadata(finished(i)).unwrap().modified().unwrap(),
            )
        })
        .collect();

    let out = run_ok(&dir, &["--shard", "0/2"], &[]);
    let expected = format!("{} ran, {} already done", 4 - done.len(), done.len());
    assert!(out.contains(&expected), "{out} (expected {expected})");
    for (i, t) in before {
        assert_eq!(
            std::fs::metadata(finished(i)).unwrap().modified().unwrap(),
            t,
            "run {i} was redone"
        );
    }
    run_ok(&dir, &["--shard", "1/2"], &[]);
    merge_ok(&dir);
    assert_eq!(merged_files(&straight), merged_files(&dir));
}

#[test]
fn the_binary_takes_its_run_and_threads_from_the_slurm_environment() {
    let root = tempfile::tempdir().unwrap();
    let dir = planned(&root.path().join("s"));
    let (code, out, err) = gnprl(
        &["sweep", "run", "--dir", dir.to_str().unwrap()],
        &[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
            ("SLURM_CPUS_PER_TASK", "1"),
            ("RAYON_NUM_THREADS", "2"),
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("shard 5/8, 1 of 8 runs, 1 threads"), "{err}");
    assert!(out.contains("1 ran"), "{out}");
    let (_, states) = gnprl::sweep_task()
        .status(&dir, gnprl::DEFAULT_LEASE)
        .unwrap();
    let done: Vec<usize> = (0..8).filter(|&i| states[i] == RunState::Done).collect();
    assert_eq!(done, vec![5]);
    let (code, out, _) = gnprl(&["sweep", "status", "--dir", dir.to_str().unwrap()], &[]);
    assert_eq!(code, 0);
    assert!(
        out.contains("done 1") && out.contains("not started 7"),
        "{out}"
    );
    assert!(out.contains("sbatch --array=0-4,6-7"), "{out}");
    // An incomplete merge says what is missing and fails unless asked not to.
    let (code, _, err) = gnprl(&["sweep", "merge", "--dir", dir.to_str().unwrap()], &[]);
    assert_eq!(code, 1);
    assert!(err.contains("missing runs: 0-4,6-7"), "{err}");
    let (code, _, _) = gnprl(
        &[
            "sweep",
            "merge",
            "--dir",
            dir.to_str().unwrap(),
            "--allow-missing",
        ],
        &[],
    );
    assert_eq!(code, 0);
}

#[test]
fn a_bad_spec_is_refused_with_the_key_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "[grid]\n\"learning.alfa\" = [1]\n",
            "grid.learning.alfa: not a configuration key",
        ),
        (
            "[grid]\n\"learnin.alpha\" = [1]\n",
            "no configuration section \"learnin\"",
        ),
        ("[grid]\nsubnodes = 2\n", "grid.subnodes: expected a list"),
        ("[grid]\nsubnodes = []\n", "grid.subnodes = []"),
        (
            "[grid]\nsubnodes = [0]\n",
            "grid.subnodes: 0 is not a number of subnodes",
        ),
        ("[grid]\nsubnodes = [2, 2]\n", "grid.subnodes lists 2 twice"),
        ("[grid]\n\"learning.alpha\" = [2.0]\n", "learning.alpha = 2"),
        (
            "[grid]\n\"learning.alpha\" = [\"x\"]\n",
            "grid: invalid type",
        ),
        ("[grid]\n\"task.arena\" = [\"nowhere\"]\n", "nowhere"),
        ("runs = 0\n", "runs = 0"),
        ("tests = [\"sim3\"]\n", "\"sim3\" is not a test"),
        (
            "[[custom]]\nname = \"a b\"\nfaults = \"1:2\"\n",
            "custom[0].name",
        ),
        (
            "[[custom]]\nname = \"ab\"\nfaults = \"x\"\n",
            "custom[0].faults",
        ),
        (
            "report = \"paper\"\n[grid]\n\"learning.alpha\" = [0.1]\n",
            "report = \"paper\" needs",
        ),
        ("colour = 3\n", "unknown field `colour`"),
        (
            "[grid]\n\"run.seed\" = [1, 2]\n",
            "grid.run.seed: seeds are not swept",
        ),
        ("[set]\n\"run.seed\" = 3\n", "set.run.seed"),
        (
            "[[custom]]\nname = \"train\"\nfaults = \"1:2\"\n",
            "reserved",
        ),
        (
            "[grid]\npopulation = [3]\n\"evolution.tournament\" = [3, 5]\n",
            "evolution.tournament = 5 is overridden",
        ),
        (
            "[set]\n\"evolution.tournament\" = 6\n[grid]\npopulation = [3]\n",
            "evolution.tournament = 6 is overridden",
        ),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("spec{i}.toml"));
        std::fs::write(&path, format!("preset = \"tiny\"\n{text}")).unwrap();
        let out = dir.path().join(format!("out{i}"));
        let (code, _, err) = plan_into(&path, &out);
        assert_eq!(code, 2, "{text}: {err}");
        assert!(err.contains(expected), "{text}: {err:?} lacks {expected:?}");
        assert!(
            err.contains(&format!("spec{i}.toml")),
            "names the file: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.join("plan.json").exists());
    }
    // A directory holding another sweep is not overwritten.
    let out = dir.path().join("taken");
    let first = dir.path().join("first.toml");
    std::fs::write(&first, "preset = \"tiny\"\n").unwrap();
    let second = dir.path().join("second.toml");
    std::fs::write(&second, "preset = \"tiny\"\nseed = 2\n").unwrap();
    let plan = |spec: &Path| plan_into(spec, &out);
    assert_eq!(plan(&first).0, 0);
    assert_eq!(
        plan(&first).0,
        0,
        "planning the same sweep again is harmless"
    );
    let (code, _, err) = plan(&second);
    assert_eq!(code, 2);
    assert!(err.contains("holds a different sweep"), "{err}");
    let (code, _, err) = gnprl(
        &["sweep", "run", "--dir", dir.path().to_str().unwrap()],
        &[],
    );
    assert_eq!(code, 2);
    assert!(err.contains("no sweep plan here"), "{err}");
    let (code, _, err) = gnprl(
        &[
            "sweep",
            "run",
            "--dir",
            out.to_str().unwrap(),
            "--index",
            "9",
        ],
        &[],
    );
    assert_eq!(code, 2);
    assert!(err.contains("run index 9"), "{err}");
}

#[test]
fn a_failed_run_is_reported_and_retried() {
    let root = tempfile::tempdir().unwrap();
    let dir = planned(&root.path().join("f"));
    let plan = gnprl::sweep_task().load_plan(&dir).unwrap();
    // A directory where run 1's config.toml should go makes that run fail; the others go on.
    let run_dir = plan.job(&gnprl::sweep_task(), &dir, 1).unwrap().dir;
    std::fs::create_dir_all(run_dir.join("config.toml")).unwrap();
    let (code, out, err) = gnprl(
        &[
            "sweep",
            "run",
            "--dir",
            dir.to_str().unwrap(),
            "--shard",
            "1/4",
        ],
        &[],
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("1 ran") && out.contains("1 failed"), "{out}");
    assert!(
        err.contains("run 1 failed") && err.contains("config.toml"),
        "{err}"
    );
    let recorded = std::fs::read_to_string(run_dir.join("error.txt")).unwrap();
    assert!(recorded.contains("config.toml"), "{recorded}");
    let (_, states) = gnprl::sweep_task()
        .status(&dir, gnprl::DEFAULT_LEASE)
        .unwrap();
    assert!(matches!(&states[1], RunState::Failed(m) if m.contains("config.toml")));
    assert_eq!(states[5], RunState::Done);
    let (code, _, err) = gnprl(&["sweep", "merge", "--dir", dir.to_str().unwrap()], &[]);
    assert_eq!(code, 1);
    assert!(err.contains("run 1 failed"), "{err}");

    std::fs::remove_dir(run_dir.join("config.toml")).unwrap();
    let out = run_ok(&dir, &["--shard", "1/4"], &[]);
    assert!(out.contains("1 ran, 1 already done"), "{out}");
    assert!(!run_dir.join("error.txt").exists());
}

#[test]
fn adding_runs_to_a_planned_directory_keeps_the_finished_ones() {
    let root = tempfile::tempdir().unwrap();
    let spec = root.path().join("grow.toml");
    let write = |runs: u32, subnodes: &str| {
        std::fs::write(
            &spec,
            format!("preset = \"tiny\"\nruns = {runs}\n[set]\n\"evolution.generations\" = 1\n[grid]\nsubnodes = {subnodes}\n"),
        )
        .unwrap()
    };
    let dir = root.path().join("g");
    let plan = || plan_into(&spec, &dir);
    write(1, "[1, 2]");
    assert_eq!(plan().0, 0);
    run_ok(&dir, &[], &[]);
    write(2, "[1, 2, 3]");
    let (code, out, err) = plan();
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("planned 6 runs") && out.contains("2 of them were in"),
        "{out}"
    );
    let out = run_ok(&dir, &[], &[]);
    assert!(out.contains("4 ran, 2 already done"), "{out}");
}
