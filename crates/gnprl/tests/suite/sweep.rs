//! Wall sweeps, at the library level: the plan is a pure function of the spec and keeps every
//! existing run's seed when it grows; grid values reach the configuration; a directory of trained
//! programs merges by itself. The scheduler environment contract is the sweep crate's
//! (crates/sweep/tests); the binary-level tests (several processes on one directory, kills,
//! exit codes) are in crates/cli/tests.

use gnprl::{Subnodes, SweepPlan, SweepSpec, WallSweep};
use std::path::Path;

fn task() -> WallSweep {
    gnprl::sweep_task()
}

fn plan(spec: &SweepSpec) -> SweepPlan {
    task().plan_spec(spec, Path::new(".")).unwrap()
}

fn spec(extra: &str) -> SweepSpec {
    SweepSpec::from_toml_str(
        &format!("preset = \"tiny\"\nruns = 2\n{extra}"),
        "test.toml",
    )
    .unwrap()
}

#[test]
fn growing_the_grid_keeps_every_existing_runs_seed_and_directory() {
    let small = spec("[grid]\n\"learning.alpha\" = [0.1]\n");
    let large = spec("[grid]\n\"learning.alpha\" = [0.5, 0.1]\nsubnodes = [2]\n");
    let t = task();
    let a = plan(&small);
    let b = plan(&large);
    assert_eq!(a, plan(&small), "the plan is a pure function of the spec");
    let out = Path::new("/sweep");
    let job_a = a.job(&t, out, 1).unwrap();
    let job_b = b
        .points
        .iter()
        .position(|p| p.name == "learning.alpha=0.1,subnodes=2")
        .map(|p| b.job(&t, out, b.points.len() + p).unwrap())
        .unwrap();
    assert_eq!(job_a.run, 1);
    assert_eq!(job_b.run, 1);
    assert_ne!(
        job_a.config.run.seed, job_b.config.run.seed,
        "different points"
    );
    // The same point in a grown grid keeps its seed.
    let c = plan(&spec("[grid]\n\"learning.alpha\" = [0.1, 0.3]\n"));
    let job_c = c.job(&t, out, c.points.len()).unwrap();
    assert_eq!(job_c.dir, job_a.dir);
    assert_eq!(job_c.config.run.seed, job_a.config.run.seed);
    assert_eq!(job_c.config.learning.alpha, 0.1);
    // Runs are run-major: every point's run 0 first.
    assert_eq!(b.job(&t, out, 0).unwrap().run, 0);
    assert_eq!(b.job(&t, out, 1).unwrap().run, 0);
    assert_eq!(b.job(&t, out, 2).unwrap().run, 1);
}

/// Fixing a key is what `[set]` is for, pseudo-keys included (they were refused once).
#[test]
fn set_fixes_pseudo_keys_too() {
    let s = spec(
        "[set]\npopulation = 30\nsubnodes = \"adaptive\"\n[grid]\n\"learning.alpha\" = [0.1, 0.2]\n",
    );
    let t = task();
    let plan = plan(&s);
    assert_eq!(plan.points.len(), 2);
    for i in 0..plan.total_runs() {
        let config = plan.job(&t, Path::new("d"), i).unwrap().config;
        assert_eq!(config.evolution.population, 30);
        assert_eq!(config.evolution.crossover, 12, "the paper's split kept");
        assert_eq!(config.program.subnodes, Subnodes::Adaptive);
    }
}

#[test]
fn a_grid_value_reaches_the_configuration() {
    let s = spec(
        "[set.evolution]\ngenerations = 4\n[grid]\nsubnodes = [\"adaptive\", 3]\npopulation = [30]\n\"learning.gamma\" = [0]\n\"task.arena\" = [\"maze\"]\n",
    );
    let t = task();
    let plan = plan(&s);
    let first = plan.job(&t, Path::new("d"), 0).unwrap().config;
    assert_eq!(first.program.subnodes, Subnodes::Adaptive);
    assert_eq!(first.evolution.population, 30);
    assert_eq!(
        first.evolution.elite + first.evolution.crossover + first.evolution.mutation,
        30
    );
    assert_eq!(first.evolution.generations, 4);
    assert_eq!(first.learning.gamma, 0.0, "an integer for a float key");
    assert_eq!(first.task.arena, "maze");
    let second = plan.job(&t, Path::new("d"), 1).unwrap().config;
    assert_eq!(second.program.subnodes, Subnodes::Fixed(3));
}

#[test]
fn the_shipped_paper_sweep_is_the_reproduction() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../sweeps/");
    let t = task();
    let load = |name: &str| {
        let path = format!("{root}{name}");
        let spec =
            SweepSpec::from_toml_str(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
        plan(&spec)
    };
    let shipped = load("paper.toml");
    let built = gnprl::Reproduction::new(gnprl::Preset::Paper)
        .plan()
        .unwrap()
        .sweep;
    assert_eq!(shipped.points, built.points);
    assert_eq!(shipped.tests, built.tests);
    assert_eq!(shipped.total_runs(), 180);
    let d = Path::new("d");
    for i in [0, 17, 59, 179] {
        assert_eq!(
            shipped.job(&t, d, i).unwrap().config,
            built.job(&t, d, i).unwrap().config
        );
    }
    // The commented example plans too.
    assert_eq!(load("subnodes-epsilon.toml").total_runs(), 45);
}

/// The merged files of a sweep directory.
fn merged(dir: &Path) -> [Vec<u8>; 3] {
    ["runs.csv", "summary.csv", "summary.md"].map(|f| std::fs::read(dir.join(f)).unwrap())
}

/// Merging the sweep in `dir` finds every run finished and writes the merged files `expected`.
fn merges_to(t: &WallSweep, dir: &Path, expected: &[Vec<u8>; 3]) {
    let again = t.merge(dir).unwrap();
    assert!(
        again.complete() && again.failed.is_empty(),
        "{:?}",
        again.failed
    );
    assert_eq!(&merged(dir), expected);
}

/// A tiny sweep over `subnodes` (2 runs each, Simulation I and II and a custom test), run and
/// merged in a new directory; with its merged files.
fn merged_tiny_sweep(subnodes: &str) -> (WallSweep, SweepPlan, tempfile::TempDir, [Vec<u8>; 3]) {
    use gnprl::{RunOptions, Selection};
    let s = spec(&format!(
        "[set]\n\"evolution.generations\" = 2\n[grid]\nsubnodes = {subnodes}\n[[custom]]\nname = \"late\"\nfaults = \"50:3\"\nsteps = 100\n"
    ));
    let t = task();
    let plan = plan(&s);
    let dir = tempfile::tempdir().unwrap();
    plan.write(&t, dir.path(), None, false).unwrap();
    t.run(dir.path(), Selection::ALL, &RunOptions::default())
        .unwrap();
    t.merge(dir.path()).unwrap();
    let files = merged(dir.path());
    (t, plan, dir, files)
}

/// A sweep directory of trained programs in their committed form (no checkpoint, no
/// `result.json`) merges by itself: `status` calls its runs trained, `merge` tests them and
/// writes the same files as the merge of the runs that were tested when they were trained.
#[test]
fn a_directory_of_trained_programs_is_tested_by_merge() {
    use gnprl::RunState;
    let (t, plan, dir, first) = merged_tiny_sweep("[1, 2]");
    for i in 0..plan.total_runs() {
        let job = plan.job(&t, dir.path(), i).unwrap();
        for f in [
            "result.json",
            "rewards.csv",
            "checkpoint.json",
            "timing.csv",
            "runs.csv",
        ] {
            let _ = std::fs::remove_file(job.dir.join(f));
        }
    }
    for f in ["runs.csv", "summary.csv", "summary.md"] {
        std::fs::remove_file(dir.path().join(f)).unwrap();
    }
    let (_, states) = t.status(dir.path(), gnprl::DEFAULT_LEASE).unwrap();
    assert!(states.iter().all(|s| *s == RunState::Trained), "{states:?}");
    let again = t.merge(dir.path()).unwrap();
    assert!(again.complete() && again.failed.is_empty());
    assert_eq!(merged(dir.path()), first);
    let (_, states) = t.status(dir.path(), gnprl::DEFAULT_LEASE).unwrap();
    assert!(states.iter().all(|s| *s == RunState::Done));
}

/// A `result.json` written by an earlier version (the paper's tests as fields of their own, the
/// others in `custom`, the kind of program as a number with 0 for adaptive) still reads: the
/// merge of a directory of such files writes what the merge of this version's files writes.
#[test]
fn an_earlier_versions_result_files_still_merge() {
    let (t, plan, dir, first) = merged_tiny_sweep("[1, \"adaptive\"]");
    for i in 0..plan.total_runs() {
        let path = plan.job(&t, dir.path(), i).unwrap().dir.join("result.json");
        let new: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let rows = |name: &str| {
            new["tests"]
                .as_array()
                .unwrap()
                .iter()
                .find(|t| t["name"] == name)
                .unwrap()["rows"]
                .clone()
        };
        let code = match &new["subnodes"] {
            serde_json::Value::String(_) => serde_json::json!(0),
            m => m.clone(),
        };
        let old = serde_json::json!({
            "subnodes": code,
            "run": new["run"],
            "seed": new["seed"],
            "history": new["history"],
            "sim1": rows("sim1"),
            "sim2": rows("sim2"),
            "sim1_rewards": new["sim1_rewards"],
            "sim2_k5_rewards": new["sim2_k5_rewards"],
            "custom": [{"name": "late", "rows": rows("late")}],
        });
        std::fs::write(&path, old.to_string()).unwrap();
    }
    merges_to(&t, dir.path(), &first);
}

/// A sweep directory in an earlier version's form (an adaptive program as `enabled = true`
/// beside `subnodes = 4` in plan.json and config.toml, `"subnodes": 4` in summary.json) reads
/// as it is, and `upgrade` rewrites it into exactly the files this version writes; a second
/// upgrade changes nothing.
#[test]
fn an_earlier_versions_directory_reads_and_upgrades_to_this_versions_bytes() {
    let (t, plan, dir, first) = merged_tiny_sweep("[2, \"adaptive\"]");
    let files = |d: &Path| {
        let mut paths = vec![d.join("plan.json")];
        for i in 0..plan.total_runs() {
            let job = plan.job(&t, d, i).unwrap();
            paths.push(job.config_file());
            paths.push(job.dir.join("summary.json"));
        }
        paths
    };
    let now: Vec<Vec<u8>> = files(dir.path())
        .iter()
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    let old_form = |text: &str| {
        text.replace("subnodes = \\\"adaptive\\\"", "subnodes = 4")
            .replace("[adaptive]\\n", "[adaptive]\\nenabled = false\\n")
            .replace("subnodes = \"adaptive\"", "subnodes = 4")
            .replace("[adaptive]\n", "[adaptive]\nenabled = false\n")
            .replace("\"subnodes\": \"adaptive\"", "\"subnodes\": 4")
    };
    for path in files(dir.path()) {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut old = old_form(&text);
        if text.contains("subnodes = \"adaptive\"") {
            old = old.replace("enabled = false", "enabled = true");
        }
        std::fs::write(&path, old).unwrap();
    }
    // The adaptive point's configuration in plan.json says enabled = true too.
    let plan_path = dir.path().join("plan.json");
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan_path).unwrap()).unwrap();
    let point = &mut value["points"][1]["config"];
    *point = serde_json::Value::String(
        point
            .as_str()
            .unwrap()
            .replace("enabled = false", "enabled = true"),
    );
    std::fs::write(
        &plan_path,
        serde_json::to_string_pretty(&value).unwrap() + "\n",
    )
    .unwrap();
    // It reads as it is: every run done, and the merge writes the same files.
    merges_to(&t, dir.path(), &first);
    let upgraded = gnprl::upgrade(&t, dir.path()).unwrap();
    assert!(upgraded.plan);
    assert_eq!(upgraded.configs, plan.total_runs());
    assert_eq!(upgraded.summaries, plan.runs_per_point as usize);
    let after: Vec<Vec<u8>> = files(dir.path())
        .iter()
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    assert!(after == now, "the upgrade writes this version's bytes");
    assert!(!gnprl::upgrade(&t, dir.path()).unwrap().changed());
}
