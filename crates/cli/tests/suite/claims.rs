//! Many workers on one sweep directory: each run is claimed once and executed once, no worker
//! fails because of another, another host's claim is respected within its lease and taken over
//! after it, and a killed worker's run is taken over (at once here, after the lease elsewhere).

use super::sweep::{gnprl, merged_files, plan_into};
use gnprl::RunState;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, SystemTime};

/// A 3 × 3 sweep (9 runs) of runs that take a fraction of a second; `generations` sets their
/// length.
fn nine_runs(root: &Path, name: &str, generations: u32) -> PathBuf {
    let spec = root.join(format!("{name}.toml"));
    std::fs::write(
        &spec,
        format!(
            "preset = \"tiny\"\nruns = 3\ntests = [\"sim1\"]\n[set]\n\"evolution.generations\" = {generations}\n\"episode.steps\" = 100\n[grid]\nsubnodes = [1, 2, 3]\n"
        ),
    )
    .unwrap();
    let dir = root.join(name);
    let (code, out, err) = plan_into(&spec, &dir);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("planned 9 runs"), "{out}");
    dir
}

fn worker(dir: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gnprl"));
    c.args(["sweep", "run", "--dir", dir.to_str().unwrap()])
        .args(extra)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .env_remove("SLURM_CPUS_PER_TASK")
        .env("RAYON_NUM_THREADS", "1");
    c
}

/// The runs a worker's log says it started (`run 3: /path/...`).
fn started(stderr: &str) -> Vec<usize> {
    stderr
        .lines()
        .filter_map(|l| {
            let (head, rest) = l.split_once(": ")?;
            let index = head.strip_prefix("run ")?.parse().ok()?;
            rest.starts_with('/').then_some(index)
        })
        .collect()
}

fn claim_path(dir: &Path, index: usize) -> PathBuf {
    let plan = gnprl::sweep_task().load_plan(dir).unwrap();
    plan.job(&gnprl::sweep_task(), dir, index)
        .unwrap()
        .dir
        .join(gnprl::CLAIM_FILE)
}

/// Writes a claim as a worker on another host would, with a heartbeat `age` old.
fn claim_from_elsewhere(path: &Path, pid: u32, age: Duration) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let holder = gnprl::Holder {
        host: "node-b".into(),
        boot: "boot-b".into(),
        pid,
        token: format!("node-b-{pid}"),
    };
    std::fs::write(path, serde_json::to_string(&holder).unwrap()).unwrap();
    let file = std::fs::File::options().write(true).open(path).unwrap();
    file.set_modified(SystemTime::now() - age).unwrap();
}

/// Regression: two `sweep run` on one directory failed a run in two of three tries
/// (`config.toml: No such file or directory`): the claim was check-then-write, and one worker
/// removed what the other was writing. Now four workers at once, in several rounds.
#[test]
fn many_workers_on_one_directory_run_every_run_exactly_once() {
    let root = tempfile::tempdir().unwrap();
    let single = nine_runs(root.path(), "single", 2);
    let (code, _, err) = gnprl(&["sweep", "run", "--dir", single.to_str().unwrap()], &[]);
    assert_eq!(code, 0, "{err}");
    merge_ok_nine(&single);
    for round in 0..4 {
        let dir = nine_runs(root.path(), &format!("shared{round}"), 2);
        let children: Vec<_> = (0..4)
            .map(|_| {
                worker(&dir, &[])
                    .stdout(Stdio::piped())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        let mut count = BTreeMap::new();
        let mut ran = 0;
        for child in children {
            let out = child.wait_with_output().unwrap();
            let (stdout, stderr) = (
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr),
            );
            assert!(out.status.success(), "round {round}: {stdout}{stderr}");
            for i in started(&stderr) {
                *count.entry(i).or_insert(0) += 1;
            }
            let n: usize = stdout
                .split(" ran,")
                .next()
                .and_then(|head| head.rsplit(' ').next())
                .and_then(|n| n.parse().ok())
                .unwrap_or_else(|| panic!("{stdout}"));
            ran += n;
        }
        assert_eq!(ran, 9, "round {round}: {count:?}");
        assert_eq!(count.len(), 9, "round {round}: {count:?}");
        assert!(count.values().all(|&n| n == 1), "round {round}: {count:?}");
        merge_ok_nine(&dir);
        assert_eq!(merged_files(&single), merged_files(&dir), "round {round}");
    }
}

fn merge_ok_nine(dir: &Path) {
    let (code, out, err) = gnprl(&["sweep", "merge", "--dir", dir.to_str().unwrap()], &[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("merged 9 of 9 runs"), "{out}");
}

#[test]
fn another_hosts_claim_is_skipped_while_fresh_and_taken_over_when_stale() {
    let root = tempfile::tempdir().unwrap();
    let dir = nine_runs(root.path(), "d", 1);
    let claim = claim_path(&dir, 4);
    claim_from_elsewhere(&claim, 4242, Duration::from_secs(5));
    let d = dir.to_str().unwrap();
    let (code, out, err) = gnprl(&["sweep", "status", "--dir", d], &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("running: claimed by pid 4242 on node-b, heartbeat 5 s ago"),
        "{out}"
    );
    let (code, out, err) = gnprl(&["sweep", "run", "--dir", d, "--index", "4"], &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("0 ran") && out.contains("1 held by another process"),
        "{out}"
    );
    assert!(
        err.contains("skipped, claimed by pid 4242 on node-b"),
        "{err}"
    );
    assert!(claim.is_file(), "another host's claim is left alone");

    // Silent for longer than the lease: taken over, and the log says whose and how old.
    claim_from_elsewhere(&claim, 4242, Duration::from_secs(400));
    let (code, out, err) = gnprl(&["sweep", "status", "--dir", d], &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("abandoned: claimed by pid 4242 on node-b, heartbeat 400 s ago"),
        "{out}"
    );
    let (code, out, err) = gnprl(&["sweep", "run", "--dir", d, "--index", "4"], &[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1 ran"), "{out}");
    assert!(
        err.contains("took over the claim of pid 4242 on node-b, heartbeat 400 s ago (older than the lease of 300 s)"),
        "{err}"
    );
    assert!(
        !claim.exists(),
        "the run's own claim is removed when it is done"
    );
    // A shorter lease takes over sooner.
    let other = claim_path(&dir, 5);
    claim_from_elsewhere(&other, 7, Duration::from_secs(5));
    let (code, _, err) = gnprl(
        &["sweep", "run", "--dir", d, "--index", "5", "--lease", "3"],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("older than the lease of 3 s"), "{err}");
}

#[test]
fn a_killed_workers_run_is_taken_over_at_once_here_and_after_the_lease_elsewhere() {
    let root = tempfile::tempdir().unwrap();
    let dir = nine_runs(root.path(), "k", 40);
    let d = dir.to_str().unwrap();
    let kill_while_running = |index: &str| {
        let mut child = worker(&dir, &["--index", index])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let stderr = child.stderr.take().unwrap();
        for line in BufReader::new(stderr).lines() {
            if line.unwrap().starts_with(&format!("run {index}: /")) {
                break;
            }
        }
        // SIGKILL: no handler runs, the claim stays behind.
        child.kill().unwrap();
        child.wait().unwrap();
        child.id()
    };
    // Here: the claim's pid is dead, so the next worker takes over at once.
    let pid = kill_while_running("0");
    let (_, states) = gnprl::sweep_task()
        .status(&dir, gnprl::DEFAULT_LEASE)
        .unwrap();
    assert!(
        matches!(&states[0], RunState::Abandoned(found, _) if found.holder.as_ref().is_some_and(|h| h.pid == pid)),
        "{:?}",
        states[0]
    );
    let (code, out, err) = gnprl(&["sweep", "run", "--dir", d, "--index", "0"], &[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1 ran"), "{out}");
    assert!(
        err.contains(&format!("took over the claim of pid {pid} on"))
            && err.contains("(its process is gone)"),
        "{err}"
    );
    // Elsewhere (the same claim as another host sees it, whose processes it cannot check):
    // respected until the lease runs out.
    let pid = kill_while_running("1");
    let claim = claim_path(&dir, 1);
    let mut holder: gnprl::Holder =
        serde_json::from_str(&std::fs::read_to_string(&claim).unwrap()).unwrap();
    holder.host = "node-b".into();
    std::fs::write(&claim, serde_json::to_string(&holder).unwrap()).unwrap();
    let (code, out, err) = gnprl(
        &["sweep", "run", "--dir", d, "--index", "1", "--lease", "2"],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1 held by another process"), "{out}");
    std::thread::sleep(Duration::from_millis(2100));
    let (code, out, err) = gnprl(
        &["sweep", "run", "--dir", d, "--index", "1", "--lease", "2"],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1 ran"), "{out}");
    assert!(
        err.contains(&format!("took over the claim of pid {pid} on node-b")),
        "{err}"
    );
}
