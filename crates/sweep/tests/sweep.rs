//! The sweep with a task of its own, to show that it needs nothing of the wall task: a
//! "counter" whose configuration is a gain and a number of generations, whose training sums
//! numbers drawn from its seed, and whose tests scale what it learned. Planning, running under
//! claims, status, merge and the scheduler environment are tested on it.

use gnprl_sweep::{
    Column, Control, Error, Invalid, Job, KeyError, KeyValue, Metric, Outcome, Report, RunOptions,
    RunResult, RunState, Selection, SweepPlan, SweepSpec, Task,
};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CounterConfig {
    seed: u64,
    gain: f64,
    generations: u32,
}

#[derive(Debug, thiserror::Error)]
enum CounterError {
    #[error(transparent)]
    Sweep(#[from] Error),
    #[error("{0}")]
    Bad(String),
    #[error("stopped")]
    Stopped,
}

/// A test multiplies the trained score by its factor, once per row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Scale {
    name: String,
    factor: f64,
    rows: usize,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Trained {
    history: Vec<f64>,
}

#[derive(Debug, Default)]
struct Counter {
    /// Runs trained by this task, to see what was skipped.
    trained: AtomicUsize,
    /// The run index whose training fails, if any.
    fail: Option<usize>,
}

struct EvenGrid;

impl Report<Counter> for EvenGrid {
    fn name(&self) -> &'static str {
        "even"
    }
    fn check(&self, plan: &SweepPlan<Counter>) -> Result<(), Invalid> {
        if plan.points.len().is_multiple_of(2) {
            Ok(())
        } else {
            Err("report = \"even\" needs an even number of grid points".into())
        }
    }
}

static EVEN: EvenGrid = EvenGrid;
static REPORTS: [&dyn Report<Counter>; 1] = [&EVEN];

impl Task for Counter {
    type Config = CounterConfig;
    type Test = Scale;
    type Row = f64;
    type Trained = Trained;
    type Error = CounterError;
    const NAME: &'static str = "counter";
    const SEED_KEY: &'static str = "seed";

    fn tests(&self, section: &toml::Table) -> Result<Vec<Scale>, Invalid> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Keys {
            #[serde(default)]
            scales: Vec<Scale>,
        }
        let keys: Keys = toml::Value::Table(section.clone())
            .try_into()
            .map_err(|e: toml::de::Error| e.message().to_string())?;
        Ok(keys.scales)
    }

    fn base_config(
        &self,
        _preset: Option<&str>,
        _base: Option<&Path>,
    ) -> Result<CounterConfig, CounterError> {
        Ok(CounterConfig {
            seed: 0,
            gain: 1.0,
            generations: 3,
        })
    }

    fn with_keys(
        &self,
        config: &CounterConfig,
        keys: &[KeyValue],
    ) -> Result<CounterConfig, KeyError> {
        let mut c = config.clone();
        for (key, value) in keys {
            match (key.as_str(), value) {
                ("gain", v) => {
                    c.gain = v
                        .as_float()
                        .or(v.as_integer().map(|i| i as f64))
                        .ok_or_else(|| KeyError::Type(format!("{key}: {v} is not a number")))?
                }
                ("generations", toml::Value::Integer(g)) => c.generations = *g as u32,
                _ => return Err(KeyError::Key(format!("{key}: not a counter key"))),
            }
        }
        Ok(c)
    }

    fn validate(&self, config: &CounterConfig) -> Result<(), Invalid> {
        if config.gain > 0.0 {
            Ok(())
        } else {
            Err(format!("gain = {}: expected more than 0", config.gain).into())
        }
    }

    fn resolve(&self, _config: &mut CounterConfig, _spec_dir: &Path) -> Result<(), CounterError> {
        Ok(())
    }

    fn config_to_toml(&self, config: &CounterConfig) -> String {
        toml::to_string(config).unwrap()
    }

    fn config_from_toml(&self, text: &str, origin: &str) -> Result<CounterConfig, CounterError> {
        toml::from_str(text).map_err(|e| CounterError::Bad(format!("{origin}: {e}")))
    }

    fn set_seed(&self, config: &mut CounterConfig, seed: u64) {
        config.seed = seed;
    }

    fn generations(&self, config: &CounterConfig) -> u64 {
        u64::from(config.generations)
    }

    fn reports(&self) -> &[&dyn Report<Self>] {
        &REPORTS
    }

    fn test_name(&self, test: &Scale) -> String {
        test.name.clone()
    }

    fn rows_of(&self, test: &Scale) -> (usize, &'static str) {
        (test.rows, "r")
    }

    fn row_value(row: &f64) -> f64 {
        *row
    }

    fn execute(
        &self,
        job: &Job<CounterConfig>,
        tests: &[Scale],
        control: &Control,
    ) -> Result<Outcome<Self>, CounterError> {
        if control.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            return Err(CounterError::Stopped);
        }
        if self.fail == Some(job.index) {
            return Err(CounterError::Bad("this run always fails".into()));
        }
        self.trained.fetch_add(1, Ordering::Relaxed);
        let mut score = 0.0;
        let mut history = Vec::new();
        for g in 0..job.config.generations {
            score += job.config.gain * ((job.config.seed >> (g % 60)) & 7) as f64;
            history.push(score);
            (control.on_generation)();
        }
        std::fs::create_dir_all(&job.dir).unwrap();
        std::fs::write(
            job.dir.join("config.toml"),
            self.config_to_toml(&job.config),
        )
        .unwrap();
        std::fs::write(job.dir.join("trained"), "").unwrap();
        let rows = tests
            .iter()
            .map(|t| {
                (0..t.rows)
                    .map(|r| score * t.factor * (r + 1) as f64)
                    .collect()
            })
            .collect();
        Ok(Outcome {
            trained: Trained { history },
            rows,
        })
    }

    fn is_interrupted(error: &CounterError) -> bool {
        matches!(error, CounterError::Stopped)
    }

    fn is_trained(&self, dir: &Path) -> bool {
        dir.join("trained").is_file()
    }

    fn training_metrics(&self) -> Vec<Metric<Self>> {
        vec![Metric {
            name: "train_score".into(),
            read: Box::new(|r: &RunResult<Counter>| *r.trained.history.last().unwrap()),
        }]
    }

    fn run_columns(&self, _results: &[(usize, RunResult<Self>)]) -> Vec<Column<Self>> {
        vec![Column {
            name: "parity".into(),
            read: Box::new(|r: &RunResult<Counter>| {
                if r.seed.is_multiple_of(2) {
                    "even"
                } else {
                    "odd"
                }
                .to_string()
            }),
        }]
    }
}

const SPEC: &str = "name = \"counter\"\nruns = 2\nseed = 7\n[[scales]]\nname = \"double\"\nfactor = 2.0\nrows = 2\n[[scales]]\nname = \"half\"\nfactor = 0.5\nrows = 1\n[grid]\ngain = [1.0, 3]\n";

fn planned(task: &Counter, spec: &str) -> Result<SweepPlan<Counter>, String> {
    let spec = SweepSpec::from_toml_str(spec, "spec.toml").map_err(|e| e.to_string())?;
    let base = task.base_config(None, None).unwrap();
    spec.plan(task, &base, Path::new("."))
        .map_err(|e| e.to_string())
}

#[test]
fn a_plan_is_a_list_of_configuration_and_seed_runs() {
    let task = Counter::default();
    let plan = planned(&task, SPEC).unwrap();
    assert_eq!(plan.total_runs(), 4);
    let names: Vec<&str> = plan.points.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["gain=1", "gain=3"]);
    let d = Path::new("d");
    let jobs: Vec<_> = (0..4).map(|i| plan.job(&task, d, i).unwrap()).collect();
    // Run-major order: every point's run 0 first.
    assert_eq!((jobs[1].point, jobs[1].run), (1, 0));
    assert_eq!((jobs[2].point, jobs[2].run), (0, 1));
    assert_eq!(jobs[3].config.gain, 3.0);
    assert_eq!(jobs[3].dir, d.join("runs/gain=3/run01"));
    // A run's seed is the point's name and run number under the master seed, and is in its
    // configuration.
    assert_eq!(jobs[3].seed, gnprl_sweep::run_seed(7, "gain=3", 1));
    assert_eq!(jobs[3].config.seed, jobs[3].seed);
    let seeds: std::collections::BTreeSet<u64> = jobs.iter().map(|j| j.seed).collect();
    assert_eq!(seeds.len(), 4);
    assert!(plan.job(&task, d, 4).is_err(), "no run 4");
}

#[test]
fn a_bad_spec_is_named_in_its_own_terms() {
    let task = Counter::default();
    for (extra, expected) in [
        ("[grid]\ngain = [1, 1]\n", "grid.gain lists 1 twice"),
        ("[grid]\nspeed = [1]\n", "grid.speed: not a counter key"),
        ("[grid]\ngain = [0]\n", "gain = 0: expected more than 0"),
        ("[grid]\nseed = [1, 2]\n", "grid.seed: seeds are not swept"),
        ("[set]\nseed = 3\n", "set.seed: every run's seed derives"),
        ("bogus = 1\n", "unknown field `bogus`"),
        (
            "rns = 1\n",
            "or one of the sweep's own keys: name, task, preset, base, seed, runs,",
        ),
        (
            "[[scales]]\nname = \"a\"\nfactor = 1.0\nrows = 1\n[[scales]]\nname = \"a\"\nfactor = 2.0\nrows = 1\n",
            "test \"a\": its column a_r0 is also test \"a\"'s",
        ),
        ("report = \"odd\"\n", "report = \"odd\": expected \"even\""),
        (
            "report = \"even\"\n[grid]\ngain = [1]\n",
            "report = \"even\" needs an even number",
        ),
    ] {
        let err = planned(&task, &format!("runs = 1\n{extra}")).unwrap_err();
        assert!(
            err.contains(expected),
            "{extra:?}: {err:?} lacks {expected:?}"
        );
    }
    assert!(planned(&task, "report = \"even\"\n[grid]\ngain = [1, 2]\n").is_ok());
}

#[test]
fn runs_are_trained_once_tested_by_name_and_merged() {
    let task = Counter::default();
    let plan = planned(&task, SPEC).unwrap();
    let dir = tempfile::tempdir().unwrap();
    plan.write(&task, dir.path(), Some(SPEC), false).unwrap();
    let loaded = SweepPlan::load(&task, dir.path()).unwrap();
    assert_eq!(loaded, plan);
    let generations = AtomicUsize::new(0);
    let progress = |p: &gnprl_sweep::Progress| {
        generations.store(p.generations_done as usize, Ordering::Relaxed);
    };
    let options = RunOptions {
        progress: &progress,
        ..RunOptions::default()
    };
    let report = gnprl_sweep::run_plan(&task, &plan, dir.path(), Selection::ALL, &options).unwrap();
    assert_eq!(report.ran, [0, 1, 2, 3]);
    assert_eq!(generations.load(Ordering::Relaxed), 12);
    // Finished runs are skipped.
    let again = gnprl_sweep::run_plan(&task, &plan, dir.path(), Selection::ALL, &options).unwrap();
    assert_eq!(again.skipped_done, [0, 1, 2, 3]);
    assert_eq!(task.trained.load(Ordering::Relaxed), 4);
    // Each test's rows are stored under the test's name.
    let job = plan.job(&task, dir.path(), 3).unwrap();
    let text = std::fs::read_to_string(job.dir.join("result.json")).unwrap();
    let result: RunResult<Counter> = serde_json::from_str(&text).unwrap();
    let score = *result.trained.history.last().unwrap();
    assert_eq!(result.rows("double"), [2.0 * score, 4.0 * score]);
    assert_eq!(result.rows("half"), [0.5 * score]);
    assert!(result.rows("none").is_empty());
    assert_eq!((result.run, result.seed), (1, job.seed));
    let merged = gnprl_sweep::merge(&task, dir.path()).unwrap();
    assert!(merged.complete());
    let runs = std::fs::read_to_string(dir.path().join("runs.csv")).unwrap();
    let header = runs.lines().next().unwrap();
    assert_eq!(
        header,
        "index,point,gain,run,seed,parity,train_score,double_r0,double_r1,double_mean,half_r0,half_mean"
    );
    assert_eq!(runs.lines().count(), 5);
    let summary = std::fs::read_to_string(dir.path().join("summary.md")).unwrap();
    assert!(
        summary.contains("| gain | runs | train_score | double_mean | half_mean |"),
        "{summary}"
    );
    assert!(dir.path().join("plots/train_score-vs-gain.png").is_file());
    let (_, states) = gnprl_sweep::status(&task, dir.path(), gnprl_sweep::DEFAULT_LEASE).unwrap();
    assert!(states.iter().all(|s| *s == RunState::Done));
}

#[test]
fn a_failing_run_is_reported_and_an_interrupt_stops_at_once() {
    let task = Counter {
        fail: Some(1),
        ..Counter::default()
    };
    let plan = planned(&task, SPEC).unwrap();
    let dir = tempfile::tempdir().unwrap();
    plan.write(&task, dir.path(), None, false).unwrap();
    let report = gnprl_sweep::run_plan(
        &task,
        &plan,
        dir.path(),
        Selection::ALL,
        &RunOptions::default(),
    )
    .unwrap();
    assert_eq!(report.ran, [0, 2, 3]);
    assert_eq!(report.failed.len(), 1);
    let (_, states) = gnprl_sweep::status(&task, dir.path(), gnprl_sweep::DEFAULT_LEASE).unwrap();
    assert_eq!(states[1], RunState::Failed("this run always fails".into()));
    let merged = gnprl_sweep::merge(&task, dir.path()).unwrap();
    assert_eq!(merged.missing, [1]);
    let summary = std::fs::read_to_string(dir.path().join("summary.md")).unwrap();
    assert!(summary.contains("Missing runs (indices): 1."), "{summary}");

    let stop = AtomicBool::new(true);
    let other = tempfile::tempdir().unwrap();
    plan.write(&task, other.path(), None, false).unwrap();
    let stopped = gnprl_sweep::run_plan(
        &task,
        &plan,
        other.path(),
        Selection::ALL,
        &RunOptions {
            stop: Some(&stop),
            ..RunOptions::default()
        },
    );
    assert!(matches!(stopped, Err(CounterError::Stopped)));
    let (_, states) = gnprl_sweep::status(&task, other.path(), gnprl_sweep::DEFAULT_LEASE).unwrap();
    assert!(states.iter().all(|s| *s == RunState::Missing), "{states:?}");
    // A run that left a checkpoint is part-way, at the generation the task's default reads from
    // its checkpoint.json (the convention of the workspace's trainers).
    let job = plan.job(&task, other.path(), 0).unwrap();
    std::fs::create_dir_all(&job.dir).unwrap();
    std::fs::write(
        job.dir.join("checkpoint.json"),
        r#"{"format": "any", "generation": 3, "population": []}"#,
    )
    .unwrap();
    let (_, states) = gnprl_sweep::status(&task, other.path(), gnprl_sweep::DEFAULT_LEASE).unwrap();
    assert_eq!(states[0], RunState::Partial(3));
    assert!(
        states[1..].iter().all(|s| *s == RunState::Missing),
        "{states:?}"
    );
}

#[test]
fn a_plan_with_other_runs_under_the_same_names_is_refused() {
    let task = Counter::default();
    let dir = tempfile::tempdir().unwrap();
    planned(&task, SPEC)
        .unwrap()
        .write(&task, dir.path(), None, false)
        .unwrap();
    let other = planned(&task, &SPEC.replace("seed = 7", "seed = 8")).unwrap();
    let err = other.write(&task, dir.path(), None, false).unwrap_err();
    assert!(err.to_string().contains("holds a different sweep"), "{err}");
    // More runs of the same points keep the finished ones.
    let more = planned(&task, &SPEC.replace("runs = 2", "runs = 3")).unwrap();
    assert_eq!(more.write(&task, dir.path(), None, false).unwrap(), 4);
}

/// The scheduler environment contract (Slurm array, Kubernetes Indexed Job) selects the right
/// runs; bad variables are named with their values.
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
            "SLURM_ARRAY_TASK_ID=8: expected an id below the array's size 8",
        ),
        (
            vec![("JOB_COMPLETION_INDEX", "1"), ("GNPRL_SHARDS", "0")],
            "GNPRL_SHARDS=0",
        ),
        (
            vec![("JOB_COMPLETION_INDEX", "4"), ("GNPRL_SHARDS", "4")],
            "JOB_COMPLETION_INDEX=4: expected an index below GNPRL_SHARDS=4",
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

/// `set_key` lays a dotted key over a table that already has it, and nothing else: a missing
/// section or key is named; an integer for a float key is the float.
#[test]
fn set_key_sets_only_keys_the_table_has() {
    use gnprl_sweep::{KeyPathError, set_key};
    let mut table: toml::Table = toml::from_str("[learning]\nalpha = 0.9\nsteps = 3\n").unwrap();
    set_key(&mut table, "learning.alpha", &toml::Value::Integer(1)).unwrap();
    assert_eq!(table["learning"]["alpha"], toml::Value::Float(1.0));
    set_key(&mut table, "learning.steps", &toml::Value::Integer(5)).unwrap();
    assert_eq!(table["learning"]["steps"], toml::Value::Integer(5));
    assert_eq!(
        set_key(&mut table, "learning.alpah", &toml::Value::Integer(1)),
        Err(KeyPathError::NoKey)
    );
    assert_eq!(
        set_key(&mut table, "learnin.alpha", &toml::Value::Integer(1)),
        Err(KeyPathError::NoSection("learnin".into()))
    );
    assert_eq!(table["learning"]["alpha"], toml::Value::Float(1.0));
}
