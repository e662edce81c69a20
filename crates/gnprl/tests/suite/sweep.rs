//! Sweeps, at the library level: the plan is a pure function of the spec and keeps every
//! existing run's seed when it grows; grid values reach the configuration; the scheduler
//! environment contract (Slurm array, Kubernetes Indexed Job) selects the right runs. The
//! binary-level tests (several processes on one directory, kills, exit codes) are in
//! crates/cli/tests.

use gnprl::Subnodes;
use gnprl::sweep::{Selection, SweepSpec};
use std::collections::HashMap;
use std::path::Path;

fn spec(extra: &str) -> SweepSpec {
    SweepSpec::from_toml_str(
        &format!("preset = \"tiny\"\nruns = 2\n{extra}"),
        "test.toml",
    )
    .unwrap()
}

#[test]
fn slurm_and_kubernetes_environments_select_the_runs() {
    let env = |pairs: &[(&str, &str)]| {
        let map: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        Selection::from_env(move |name| map.get(name).cloned())
    };
    assert_eq!(env(&[]).unwrap(), None);
    // --array=0-7: task 3 of 8 is shard 3/8, which for an 8-run sweep is run 3.
    let slurm = env(&[
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_COUNT", "8"),
        ("SLURM_ARRAY_TASK_MAX", "7"),
    ])
    .unwrap()
    .unwrap();
    assert_eq!(slurm, Selection::Shard { shard: 3, count: 8 });
    assert_eq!(slurm.indices(8).unwrap(), vec![3]);
    // --array=0-2 over 8 runs: round-robin shards.
    let small = env(&[
        ("SLURM_ARRAY_TASK_ID", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
    ])
    .unwrap()
    .unwrap();
    assert_eq!(small.indices(8).unwrap(), vec![1, 4, 7]);
    // Resubmitting the missing ids of a 0-7 array (`--array=1,5,7`) reruns exactly them.
    for id in ["1", "5", "7"] {
        let s = env(&[
            ("SLURM_ARRAY_TASK_ID", id),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
        ])
        .unwrap()
        .unwrap();
        assert_eq!(s.indices(8).unwrap(), vec![id.parse::<usize>().unwrap()]);
    }
    // A lone task id is a run index.
    assert_eq!(
        env(&[("SLURM_ARRAY_TASK_ID", "5")]).unwrap(),
        Some(Selection::Index(5))
    );
    // Kubernetes Indexed Job: the completion index, of GNPRL_SHARDS if given.
    assert_eq!(
        env(&[("JOB_COMPLETION_INDEX", "2")]).unwrap(),
        Some(Selection::Index(2))
    );
    assert_eq!(
        env(&[("JOB_COMPLETION_INDEX", "2"), ("GNPRL_SHARDS", "4")])
            .unwrap()
            .unwrap()
            .indices(10)
            .unwrap(),
        vec![2, 6]
    );
    for (bad, expected) in [
        (
            vec![("SLURM_ARRAY_TASK_ID", "x")],
            "SLURM_ARRAY_TASK_ID=\"x\": expected a number",
        ),
        (
            vec![
                ("SLURM_ARRAY_TASK_ID", "8"),
                ("SLURM_ARRAY_TASK_COUNT", "8"),
            ],
            "SLURM_ARRAY_TASK_ID=8 is not below the array's size 8",
        ),
        (
            vec![("JOB_COMPLETION_INDEX", "1"), ("GNPRL_SHARDS", "0")],
            "GNPRL_SHARDS=0",
        ),
        (
            vec![("JOB_COMPLETION_INDEX", "4"), ("GNPRL_SHARDS", "4")],
            "JOB_COMPLETION_INDEX=4 is not below GNPRL_SHARDS=4",
        ),
        // Regression: the largest array maximum wrapped to "the array's size 0".
        (
            vec![
                ("SLURM_ARRAY_TASK_ID", "1"),
                ("SLURM_ARRAY_TASK_MAX", "18446744073709551615"),
            ],
            "SLURM_ARRAY_TASK_MAX=18446744073709551615: too large",
        ),
    ] {
        let err = env(&bad).unwrap_err().to_string();
        assert!(err.contains(expected), "{err:?} lacks {expected:?}");
    }
    assert!(Selection::Index(8).indices(8).is_err());
    assert_eq!(
        Selection::parse_shard("1/4"),
        Ok(Selection::Shard { shard: 1, count: 4 })
    );
    for bad in ["4/4", "1", "a/2", "0/0"] {
        assert!(Selection::parse_shard(bad).is_err(), "{bad}");
    }
}

#[test]
fn growing_the_grid_keeps_every_existing_runs_seed_and_directory() {
    let small = spec("[grid]\n\"learning.alpha\" = [0.1]\n");
    let large = spec("[grid]\n\"learning.alpha\" = [0.5, 0.1]\nsubnodes = [2]\n");
    let base = small.base_config(Path::new(".")).unwrap();
    let a = small.plan(&base, Path::new(".")).unwrap();
    let b = large.plan(&base, Path::new(".")).unwrap();
    assert_eq!(
        a,
        small.plan(&base, Path::new(".")).unwrap(),
        "the plan is a pure function of the spec"
    );
    let out = Path::new("/sweep");
    let job_a = a.job(out, 1).unwrap();
    let job_b = b
        .points
        .iter()
        .position(|p| p.name == "learning.alpha=0.1,subnodes=2")
        .map(|p| b.job(out, b.points.len() + p).unwrap())
        .unwrap();
    assert_eq!(job_a.run, 1);
    assert_eq!(job_b.run, 1);
    assert_ne!(
        job_a.config.run.seed, job_b.config.run.seed,
        "different points"
    );
    // The same point in a grown grid keeps its seed.
    let c = spec("[grid]\n\"learning.alpha\" = [0.1, 0.3]\n")
        .plan(&base, Path::new("."))
        .unwrap();
    let job_c = c.job(out, c.points.len()).unwrap();
    assert_eq!(job_c.dir, job_a.dir);
    assert_eq!(job_c.config.run.seed, job_a.config.run.seed);
    assert_eq!(job_c.config.learning.alpha, 0.1);
    // Runs are run-major: every point's run 0 first.
    assert_eq!(b.job(out, 0).unwrap().run, 0);
    assert_eq!(b.job(out, 1).unwrap().run, 0);
    assert_eq!(b.job(out, 2).unwrap().run, 1);
}

/// Fixing a key is what `[set]` is for, pseudo-keys included (they were refused once).
#[test]
fn set_fixes_pseudo_keys_too() {
    let s = spec(
        "[set]\npopulation = 30\nsubnodes = \"adaptive\"\n[grid]\n\"learning.alpha\" = [0.1, 0.2]\n",
    );
    let plan = s
        .plan(&s.base_config(Path::new(".")).unwrap(), Path::new("."))
        .unwrap();
    assert_eq!(plan.points.len(), 2);
    for i in 0..plan.total_runs() {
        let config = plan.job(Path::new("d"), i).unwrap().config;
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
    let plan = s
        .plan(&s.base_config(Path::new(".")).unwrap(), Path::new("."))
        .unwrap();
    let first = plan.job(Path::new("d"), 0).unwrap().config;
    assert_eq!(first.program.subnodes, Subnodes::Adaptive);
    assert_eq!(first.evolution.population, 30);
    assert_eq!(
        first.evolution.elite + first.evolution.crossover + first.evolution.mutation,
        30
    );
    assert_eq!(first.evolution.generations, 4);
    assert_eq!(first.learning.gamma, 0.0, "an integer for a float key");
    assert_eq!(first.task.arena, "maze");
    let second = plan.job(Path::new("d"), 1).unwrap().config;
    assert_eq!(second.program.subnodes, Subnodes::Fixed(3));
}

#[test]
fn the_shipped_paper_sweep_is_the_reproduction() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../sweeps/");
    let load = |name: &str| {
        let path = format!("{root}{name}");
        let spec =
            SweepSpec::from_toml_str(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
        spec.plan(&spec.base_config(Path::new(".")).unwrap(), Path::new("."))
            .unwrap()
    };
    let shipped = load("paper.toml");
    let built = gnprl::paper::Reproduction::new(gnprl::Preset::Paper)
        .plan()
        .unwrap()
        .sweep;
    assert_eq!(shipped.points, built.points);
    assert_eq!(shipped.tests, built.tests);
    assert_eq!(shipped.total_runs(), 60);
    let d = Path::new("d");
    for i in [0, 17, 59] {
        assert_eq!(
            shipped.job(d, i).unwrap().config,
            built.job(d, i).unwrap().config
        );
    }
    // The commented example plans too.
    assert_eq!(load("subnodes-epsilon.toml").total_runs(), 45);
}

/// A sweep directory of trained programs in their committed form (no checkpoint, no
/// `result.json`) merges by itself: `status` calls its runs trained, `merge` tests them and
/// writes the same files as the merge of the runs that were tested when they were trained.
#[test]
fn a_directory_of_trained_programs_is_tested_by_merge() {
    use gnprl::sweep::{RunOptions, RunState, Selection, merge, run, status};
    let s = spec(
        "[set]\n\"evolution.generations\" = 2\n[grid]\nsubnodes = [1, 2]\n[[custom]]\nname = \"late\"\nfaults = \"50:3\"\nsteps = 100\n",
    );
    let plan = s
        .plan(&s.base_config(Path::new(".")).unwrap(), Path::new("."))
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    plan.write(dir.path(), None, false).unwrap();
    run(dir.path(), Selection::ALL, &RunOptions::default()).unwrap();
    merge(dir.path()).unwrap();
    let merged = |d: &Path| {
        ["runs.csv", "summary.csv", "summary.md"].map(|f| std::fs::read(d.join(f)).unwrap())
    };
    let first = merged(dir.path());
    for i in 0..plan.total_runs() {
        let job = plan.job(dir.path(), i).unwrap();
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
    let (_, states) = status(dir.path(), gnprl::sweep::DEFAULT_LEASE).unwrap();
    assert!(states.iter().all(|s| *s == RunState::Trained), "{states:?}");
    let again = merge(dir.path()).unwrap();
    assert!(again.complete() && again.failed.is_empty());
    assert_eq!(merged(dir.path()), first);
    let (_, states) = status(dir.path(), gnprl::sweep::DEFAULT_LEASE).unwrap();
    assert!(states.iter().all(|s| *s == RunState::Done));
}
