//! Parameter sweeps: a grid over configuration keys × runs per grid point, expanded into a stable,
//! ordered run list that an existing scheduler spreads (Slurm job arrays, Kubernetes Indexed Jobs,
//! GNU parallel). There is no cluster protocol: runs are independent, and a run's directory is
//! its only state.
//!
//! Layout of a sweep directory:
//! * `sweep.toml` — the spec as given (for the record) and `plan.json` — the resolved plan: every
//!   grid point's full configuration, the tests, the master seed. `run` reads only `plan.json`, so
//!   a cluster node needs neither the spec nor its base file.
//! * `runs/<point>/run<R>/` — one run: the training files of [`crate::train`], `rewards.csv`, and
//!   `result.json`, written last (a run with `result.json` is finished and is skipped). While a
//!   process works on a run it keeps `running.json` there; a run that failed leaves `error.txt`.
//! * after `merge`: `runs.csv` (one row per finished run), `summary.csv` and `summary.md` (one row
//!   per grid point, mean and sd over its runs), `plots/<metric>-vs-<axis>.{svg,png}`, and — for a
//!   spec with `report = "paper"` — the paper's tables, figures and claims ([`crate::report`]).
//!
//! Invariants:
//! * Run `i` is a pure function of (plan, i). Runs are in run-major order: index
//!   `i = run × points + point`. Shard K/N holds the runs with `i mod N = K`.
//! * A run's seed is derived from the master seed, its point's directory name and its run
//!   number — not from `i` — so growing a grid or adding runs keeps every existing run's seed and
//!   directory, and its finished result.
//! * Merged files depend only on the finished runs' `result.json`, never on which process, shard
//!   or thread count produced them.

use crate::config::ExperimentConfig;
use crate::error::{Error, Result};
use crate::io;
use crate::report::MeanSd;
use crate::reproduce::{self, ADAPTIVE, ExperimentProgress, Plan, Preset, RunResult};
use crate::scenario::{Row, Scenario, run_scenario};
use crate::train::{TrainOptions, train};
use crate::wall::FaultSchedule;
use gnp::seed::derive;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant, SystemTime};

pub const PLAN_FILE: &str = "plan.json";
pub const SPEC_FILE: &str = "sweep.toml";
pub const PLAN_FORMAT: &str = "gnprl-sweep-plan";
pub const PLAN_VERSION: u32 = 1;

/// Grid keys that are not configuration paths: `subnodes` takes a number or `"adaptive"` (as
/// `gnprl train -m`), `population` keeps the paper's split of the population (as `--population`).
pub const PSEUDO_KEYS: [&str; 2] = ["subnodes", "population"];

/// A sweep as the user writes it (`SWEEP.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// A name for the report. Default "sweep".
    #[serde(default = "default_name")]
    pub name: String,
    /// Start from a preset's configuration (`tiny`, `quick`, `paper`) instead of the paper's
    /// defaults.
    #[serde(default)]
    pub preset: Option<String>,
    /// A configuration file (relative to the spec) laid over the preset.
    #[serde(default)]
    pub base: Option<String>,
    /// The master seed every run's seed derives from. Default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Runs per grid point. Default 1.
    #[serde(default = "default_runs")]
    pub runs: u32,
    /// Which tests each trained program gets: `sim1`, `sim2`. Default both.
    #[serde(default = "default_tests")]
    pub tests: Vec<String>,
    /// Custom fault schedules, tested after `tests`.
    #[serde(default)]
    pub custom: Vec<CustomTest>,
    /// Fixed configuration keys (`"evolution.generations" = 50` or `[set.evolution]` tables).
    #[serde(default)]
    pub set: toml::Table,
    /// The grid: configuration key → list of values. Keys are dotted configuration paths
    /// (`"learning.alpha"`) or one of [`PSEUDO_KEYS`].
    #[serde(default)]
    pub grid: toml::Table,
    /// `"paper"`: `merge` also writes the paper's tables, figures and claims (the grid may then
    /// only sweep `subnodes`, and `preset` must be given).
    #[serde(default)]
    pub report: Option<String>,
}

fn default_name() -> String {
    "sweep".into()
}
fn default_seed() -> u64 {
    1
}
fn default_runs() -> u32 {
    1
}
fn default_tests() -> Vec<String> {
    vec!["sim1".into(), "sim2".into()]
}

/// A custom fault schedule test (`[[custom]]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomTest {
    /// Column prefix in the summaries: letters, digits and `_`.
    pub name: String,
    /// The schedule, as `gnprl test --faults`: `"1000:2,2000:5+6"`.
    pub faults: String,
    /// Episode length. Default: the last failure + 1000 steps.
    #[serde(default)]
    pub steps: Option<u32>,
}

/// One test of the resolved plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum TestSpec {
    Sim1,
    Sim2,
    Custom {
        name: String,
        faults: String,
        steps: u32,
    },
}

impl TestSpec {
    fn scenario(&self) -> Scenario {
        match self {
            TestSpec::Sim1 => Scenario::Sim1,
            TestSpec::Sim2 => Scenario::Sim2,
            TestSpec::Custom { faults, steps, .. } => Scenario::Custom {
                schedule: faults.parse().expect("the plan checked the schedule"),
                steps: *steps,
            },
        }
    }
}

/// One swept key and its values, as given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub key: String,
    /// The values as written in directory names and tables (`0.1`, `adaptive`, `maze`).
    pub labels: Vec<String>,
}

/// One grid point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Its directory under `runs/`: `key=value` per axis, joined by `,`.
    pub name: String,
    /// Its value index on each axis.
    pub coordinates: Vec<usize>,
    /// The full configuration (TOML) of its runs; `run.seed` is replaced per run.
    pub config: String,
}

/// The expanded sweep (`plan.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPlan {
    pub format: String,
    pub version: u32,
    pub name: String,
    pub seed: u64,
    pub runs_per_point: u32,
    pub preset: Option<String>,
    pub report: Option<String>,
    pub axes: Vec<Axis>,
    pub tests: Vec<TestSpec>,
    pub points: Vec<Point>,
}

/// One run of a plan: everything needed to execute it.
#[derive(Clone, Debug)]
pub struct Job {
    pub index: usize,
    pub point: usize,
    pub run: u32,
    pub dir: PathBuf,
    pub config: ExperimentConfig,
}

/// Which runs of a plan a process takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// The run with this index.
    Index(usize),
    /// Runs `i` with `i mod count = shard`.
    Shard { shard: usize, count: usize },
}

impl Selection {
    pub const ALL: Selection = Selection::Shard { shard: 0, count: 1 };

    /// Parses `K/N` (`--shard`).
    pub fn parse_shard(text: &str) -> Result<Selection, String> {
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| format!("{text:?}: expected K/N, e.g. 0/4"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| format!("{text:?}: K is not a number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("{text:?}: N is not a number"))?;
        if n == 0 || k >= n {
            return Err(format!("{text:?}: expected 0 <= K < N"));
        }
        Ok(Selection::Shard { shard: k, count: n })
    }

    /// The selection a scheduler hands this process through its environment, if any:
    /// * Slurm job array: task `SLURM_ARRAY_TASK_ID` is shard K/N with K the task id and
    ///   N = `SLURM_ARRAY_TASK_MAX` + 1 (else `SLURM_ARRAY_TASK_COUNT`), so `--array=0-(R-1)`
    ///   runs run i as task i, a smaller array spreads the runs round-robin, and resubmitting
    ///   the unfinished indices `status` lists (`--array=3,7`) covers exactly them: each is at
    ///   most the array's max, so it is the first run of its shard, and the shard's later runs
    ///   are finished (and skipped);
    /// * Kubernetes Indexed Job: `JOB_COMPLETION_INDEX` is shard K of `GNPRL_SHARDS`, or the run
    ///   index when `GNPRL_SHARDS` is unset.
    ///
    /// `var` reads a variable (a parameter so tests need not touch the process environment).
    pub fn from_env(var: impl Fn(&str) -> Option<String>) -> Result<Option<Selection>> {
        let number = |name: &str| -> Result<Option<usize>> {
            match var(name) {
                None => Ok(None),
                Some(text) => text.trim().parse().map(Some).map_err(|_| {
                    Error::Invalid(format!(
                        "environment variable {name}={text:?}: expected a number"
                    ))
                }),
            }
        };
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let count = match number("SLURM_ARRAY_TASK_MAX")? {
                Some(max) => Some(max + 1),
                None => number("SLURM_ARRAY_TASK_COUNT")?,
            };
            return Ok(Some(match count {
                Some(count) if id < count => Selection::Shard { shard: id, count },
                Some(count) => {
                    return Err(Error::Invalid(format!(
                        "SLURM_ARRAY_TASK_ID={id} is not below the array's size {count}"
                    )));
                }
                None => Selection::Index(id),
            }));
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            return Ok(Some(match number("GNPRL_SHARDS")? {
                Some(0) => {
                    return Err(Error::Invalid(
                        "environment variable GNPRL_SHARDS=0: expected at least 1".into(),
                    ));
                }
                Some(count) if index < count => Selection::Shard {
                    shard: index,
                    count,
                },
                Some(count) => {
                    return Err(Error::Invalid(format!(
                        "JOB_COMPLETION_INDEX={index} is not below GNPRL_SHARDS={count}"
                    )));
                }
                None => Selection::Index(index),
            }));
        }
        Ok(None)
    }

    /// The indices of a plan of `total` runs this selection takes, in order.
    pub fn indices(self, total: usize) -> Result<Vec<usize>> {
        match self {
            Selection::Index(i) if i < total => Ok(vec![i]),
            Selection::Index(i) => Err(Error::Invalid(format!(
                "run index {i}: the sweep has runs 0..={}",
                total.saturating_sub(1)
            ))),
            Selection::Shard { shard, count } => Ok((shard..total).step_by(count).collect()),
        }
    }
}

impl std::fmt::Display for Selection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Selection::Index(i) => write!(f, "run {i}"),
            Selection::Shard { shard, count } => write!(f, "shard {shard}/{count}"),
        }
    }
}

// ----- planning -----

impl SweepSpec {
    /// Parses a spec; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<SweepSpec> {
        toml::from_str(text).map_err(|e| Error::Toml {
            path: origin.to_string(),
            message: e.to_string(),
        })
    }

    /// The paper's experiment as a sweep: `subnodes` over `codes` (1..=5 and [`ADAPTIVE`]),
    /// Simulation I and II, and the paper's report.
    pub fn paper(preset: Preset, runs: u32, seed: u64, codes: &[u32]) -> SweepSpec {
        let values = codes
            .iter()
            .map(|&m| match m {
                ADAPTIVE => toml::Value::String("adaptive".into()),
                m => toml::Value::Integer(i64::from(m)),
            })
            .collect();
        let mut grid = toml::Table::new();
        grid.insert("subnodes".into(), toml::Value::Array(values));
        SweepSpec {
            name: format!("paper reproduction ({} preset)", preset.name()),
            preset: Some(preset.name().into()),
            base: None,
            seed,
            runs,
            tests: default_tests(),
            custom: Vec::new(),
            set: toml::Table::new(),
            grid,
            report: Some("paper".into()),
        }
    }

    /// The base configuration: the preset's (or the paper's defaults), then the `base` file
    /// (relative to `spec_dir`).
    pub fn base_config(&self, spec_dir: &Path) -> Result<ExperimentConfig> {
        let mut config = match &self.preset {
            None => ExperimentConfig::default(),
            Some(name) => Preset::parse(name)
                .ok_or_else(|| {
                    Error::Invalid(format!(
                        "preset = {name:?}: expected \"tiny\", \"quick\" or \"paper\""
                    ))
                })?
                .config(),
        };
        if let Some(base) = &self.base {
            config = config.overlaid_with_file(&spec_dir.join(base))?;
        }
        Ok(config)
    }

    /// Expands the spec over `base` into the ordered plan, checking every point's configuration.
    /// Relative arena paths are taken relative to `spec_dir` and stored absolute, so that a run
    /// does not depend on the directory it is started from.
    pub fn plan(&self, base: &ExperimentConfig, spec_dir: &Path) -> Result<SweepPlan> {
        if self.runs == 0 {
            return Err(Error::Invalid("runs = 0: expected at least 1".into()));
        }
        let tests = self.resolved_tests()?;
        let mut fixed = Vec::new();
        flatten("", &self.set, &mut fixed);
        for (key, _) in &fixed {
            if key == "run.seed" {
                return Err(Error::Invalid(
                    "set.run.seed: every run's seed derives from the spec's `seed` (the master seed), its grid point and its run number".into(),
                ));
            }
            if PSEUDO_KEYS.contains(&key.as_str()) {
                return Err(Error::Invalid(format!(
                    "set.{key}: sweep it in [grid], or set the configuration keys themselves"
                )));
            }
        }
        // Checked alone first, so that a bad fixed key is named as such.
        apply_keys(base, &fixed, "set")?;

        let mut flat_grid = Vec::new();
        flatten("", &self.grid, &mut flat_grid);
        flat_grid.sort_by(|a, b| a.0.cmp(&b.0));
        let mut axes = Vec::new();
        let mut axis_values = Vec::new();
        for (key, value) in flat_grid {
            if key == "run.seed" {
                return Err(Error::Invalid(
                    "grid.run.seed: seeds are not swept; `runs` gives each grid point that many seeds, derived from the spec's `seed`".into(),
                ));
            }
            let toml::Value::Array(values) = value else {
                return Err(Error::Invalid(format!(
                    "grid.{key}: expected a list of values, e.g. [1, 2]"
                )));
            };
            if values.is_empty() {
                return Err(Error::Invalid(format!(
                    "grid.{key} = []: expected at least one value"
                )));
            }
            let labels = values
                .iter()
                .map(|v| {
                    label(v).ok_or_else(|| {
                        Error::Invalid(format!(
                            "grid.{key}: {v} is not a number, string or boolean"
                        ))
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            if let Some(dup) = labels
                .iter()
                .enumerate()
                .find(|(i, l)| labels[..*i].contains(l))
            {
                return Err(Error::Invalid(format!("grid.{key} lists {} twice", dup.1)));
            }
            axes.push(Axis {
                key: key.clone(),
                labels,
            });
            axis_values.push(values);
        }
        if let Some(report) = &self.report {
            if report != "paper" {
                return Err(Error::Invalid(format!(
                    "report = {report:?}: expected \"paper\" (or no report key)"
                )));
            }
            if self.preset.is_none()
                || axes.len() != 1
                || axes[0].key != "subnodes"
                || !tests.contains(&TestSpec::Sim1)
                || !tests.contains(&TestSpec::Sim2)
            {
                return Err(Error::Invalid(
                    "report = \"paper\" needs a preset, a grid over subnodes only, and the tests sim1 and sim2".into(),
                ));
            }
        }

        let count: usize = axes.iter().map(|a| a.labels.len()).product();
        let mut points: Vec<Point> = Vec::with_capacity(count);
        for p in 0..count {
            // The last axis varies fastest.
            let mut rest = p;
            let mut coordinates = vec![0; axes.len()];
            for (a, axis) in axes.iter().enumerate().rev() {
                coordinates[a] = rest % axis.labels.len();
                rest /= axis.labels.len();
            }
            let assignments: Vec<(String, toml::Value)> = axes
                .iter()
                .zip(&coordinates)
                .enumerate()
                .map(|(a, (axis, &c))| (axis.key.clone(), axis_values[a][c].clone()))
                .collect();
            // Fixed and swept keys together, so that a pseudo-key cannot silently undo either.
            let all: Vec<(String, toml::Value)> =
                fixed.iter().cloned().chain(assignments).collect();
            let mut config = apply_keys(base, &all, "grid")?;
            let name = if axes.is_empty() {
                "base".to_string()
            } else {
                axes.iter()
                    .zip(&coordinates)
                    .map(|(axis, &c)| format!("{}={}", axis.key, axis.labels[c]))
                    .collect::<Vec<_>>()
                    .join(",")
            };
            let name = safe_name(&name);
            if name.len() > MAX_NAME {
                return Err(Error::Invalid(format!(
                    "grid point {name:?}: its directory name is longer than {MAX_NAME} bytes; sweep fewer keys or shorter values"
                )));
            }
            if let Some(other) = points.iter().find(|q| q.name == name) {
                return Err(Error::Invalid(format!(
                    "grid points {} and {p} both get the directory name {name:?}: make their values differ in letters or digits",
                    points
                        .iter()
                        .position(|q| q.name == other.name)
                        .unwrap_or(0)
                )));
            }
            crate::resolve_arena(&mut config, spec_dir)
                .map_err(|e| Error::Invalid(format!("grid point {name}: {e}")))?;
            points.push(Point {
                name,
                coordinates,
                config: config.to_toml(),
            });
        }
        Ok(SweepPlan {
            format: PLAN_FORMAT.into(),
            version: PLAN_VERSION,
            name: self.name.clone(),
            seed: self.seed,
            runs_per_point: self.runs,
            preset: self.preset.clone(),
            report: self.report.clone(),
            axes,
            tests,
            points,
        })
    }

    fn resolved_tests(&self) -> Result<Vec<TestSpec>> {
        let mut tests = Vec::new();
        for name in &self.tests {
            let test = match name.as_str() {
                "sim1" => TestSpec::Sim1,
                "sim2" => TestSpec::Sim2,
                other => {
                    return Err(Error::Invalid(format!(
                        "tests: {other:?} is not a test; expected \"sim1\" or \"sim2\" (custom schedules go in [[custom]])"
                    )));
                }
            };
            if tests.contains(&test) {
                return Err(Error::Invalid(format!("tests lists {name:?} twice")));
            }
            tests.push(test);
        }
        for (i, c) in self.custom.iter().enumerate() {
            if c.name.is_empty()
                || !c
                    .name
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
            {
                return Err(Error::Invalid(format!(
                    "custom[{i}].name = {:?}: expected letters, digits and _",
                    c.name
                )));
            }
            if ["train", "sim1", "sim2"].contains(&c.name.as_str()) {
                return Err(Error::Invalid(format!(
                    "custom[{i}].name = {:?}: reserved for the built-in columns; choose another name",
                    c.name
                )));
            }
            if self.custom[..i].iter().any(|o| o.name == c.name) {
                return Err(Error::Invalid(format!(
                    "custom[{i}].name = {:?}: used twice",
                    c.name
                )));
            }
            let schedule: FaultSchedule = c
                .faults
                .parse()
                .map_err(|e: String| Error::Invalid(format!("custom[{i}].faults: {e}")))?;
            let last = schedule.entries().last().map_or(0, |&(s, _)| s);
            let steps = c.steps.unwrap_or(last.saturating_add(1000));
            if steps == 0 {
                return Err(Error::Invalid(format!(
                    "custom[{i}].steps = 0: expected at least 1"
                )));
            }
            tests.push(TestSpec::Custom {
                name: c.name.clone(),
                faults: schedule.to_string(),
                steps,
            });
        }
        Ok(tests)
    }
}

/// Longest directory name of a grid point (file systems allow 255 bytes).
const MAX_NAME: usize = 200;

/// `(dotted key, value)` for every leaf of `table` that is not itself a table.
fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(inner) => flatten(&path, inner, out),
            other => out.push((path, other.clone())),
        }
    }
}

/// How a grid value is written in names and tables.
fn label(value: &toml::Value) -> Option<String> {
    match value {
        toml::Value::String(s) => Some(s.clone()),
        toml::Value::Integer(i) => Some(i.to_string()),
        toml::Value::Float(f) => Some(f.to_string()),
        toml::Value::Boolean(b) => Some(b.to_string()),
        _ => None,
    }
}

/// A directory name: characters other than letters, digits and `.,=+-_` become `_`.
fn safe_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || ".,=+-_".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// `base` with `keys` applied; `section` (`set` or `grid`) names them in errors.
fn apply_keys(
    base: &ExperimentConfig,
    keys: &[(String, toml::Value)],
    section: &str,
) -> Result<ExperimentConfig> {
    let mut table: toml::Table =
        toml::from_str(&base.to_toml()).expect("a configuration reads back");
    let mut pseudo = Vec::new();
    for (key, value) in keys {
        if PSEUDO_KEYS.contains(&key.as_str()) {
            pseudo.push((key, value));
            continue;
        }
        let parts: Vec<&str> = key.split('.').collect();
        let (leaf, sections) = parts.split_last().expect("split yields one part");
        let mut node = &mut table;
        for part in sections {
            node = match node.get_mut(*part) {
                Some(toml::Value::Table(t)) => t,
                _ => {
                    return Err(Error::Invalid(format!(
                        "{section}.{key}: no configuration section {part:?} (sections: run, task, program, timing, learning, evolution, episode, sim, test, adaptive; or {})",
                        PSEUDO_KEYS.join(", ")
                    )));
                }
            };
        }
        if sections.is_empty() || !node.contains_key(*leaf) {
            return Err(Error::Invalid(format!(
                "{section}.{key}: not a configuration key (see config.toml in a run directory for them all, or use {})",
                PSEUDO_KEYS.join(", ")
            )));
        }
        // TOML tells 1 from 1.0; a float key given an integer means the float.
        let value = match (&node[*leaf], value) {
            (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(*i as f64),
            _ => value.clone(),
        };
        node.insert((*leaf).to_string(), value);
    }
    let mut config: ExperimentConfig = table
        .try_into()
        .map_err(|e: toml::de::Error| Error::Invalid(format!("{section}: {}", e.message())))?;
    for (key, value) in pseudo {
        match (key.as_str(), value) {
            ("subnodes", toml::Value::String(s)) if s == "adaptive" => {
                reproduce::set_subnodes(&mut config, ADAPTIVE)
            }
            ("subnodes", toml::Value::Integer(m)) if (1..=i64::from(u16::MAX)).contains(m) => {
                reproduce::set_subnodes(&mut config, *m as u32)
            }
            ("population", toml::Value::Integer(n)) if (1..=i64::from(u32::MAX)).contains(n) => {
                reproduce::set_population(&mut config, *n as u32)
            }
            (key, value) => {
                return Err(Error::Invalid(format!(
                    "{section}.{key}: {value} is not {}",
                    if key == "subnodes" {
                        "a number of subnodes (1, 2, ...) or \"adaptive\""
                    } else {
                        "a population size (1, 2, ...)"
                    }
                )));
            }
        }
    }
    let shown = keys
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ");
    // `subnodes` and `population` set several keys; one given explicitly beside them must keep
    // its value, or two grid points would differ in name only.
    let result: toml::Table =
        toml::from_str(&config.to_toml()).expect("a configuration reads back");
    for (key, value) in keys {
        if PSEUDO_KEYS.contains(&key.as_str()) {
            continue;
        }
        let mut node = Some(&result);
        let parts: Vec<&str> = key.split('.').collect();
        let (leaf, sections) = parts.split_last().expect("split yields one part");
        for part in sections {
            node = node.and_then(|t| t.get(*part)).and_then(|v| v.as_table());
        }
        let now = node.and_then(|t| t.get(*leaf));
        let same = match (now, value) {
            (Some(toml::Value::Float(a)), toml::Value::Integer(b)) => *a == *b as f64,
            (Some(a), b) => a == b,
            (None, _) => false,
        };
        if !same {
            return Err(Error::Invalid(format!(
                "{section} ({shown}): {key} = {value} is overridden by {} (they set {key} themselves); sweep one or the other",
                PSEUDO_KEYS.join(" / ")
            )));
        }
    }
    config
        .validate()
        .map_err(|e| Error::Invalid(format!("{section} ({shown}): {e}")))?;
    Ok(config)
}

/// A stable 64-bit hash of a point name (FNV-1a), the point's coordinate in its runs' seeds.
fn name_key(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

impl SweepPlan {
    pub fn total_runs(&self) -> usize {
        self.points.len() * self.runs_per_point as usize
    }

    /// Run `index`: its point, run number, directory (under `dir`) and configuration.
    pub fn job(&self, dir: &Path, index: usize) -> Result<Job> {
        let points = self.points.len();
        let (point, run) = (index % points, (index / points) as u32);
        let p = &self.points[point];
        let mut config = ExperimentConfig::from_toml_str(&p.config, PLAN_FILE)?;
        config.run.seed = derive(self.seed, &[name_key(&p.name), u64::from(run)]);
        Ok(Job {
            index,
            point,
            run,
            dir: dir.join("runs").join(&p.name).join(format!("run{run:02}")),
            config,
        })
    }

    /// Reads `plan.json` of a sweep directory.
    pub fn load(dir: &Path) -> Result<SweepPlan> {
        let path = dir.join(PLAN_FILE);
        if !path.is_file() {
            return Err(Error::InFile {
                path: path.display().to_string(),
                message: "no sweep plan here; make one with `gnprl sweep plan --spec SWEEP.toml --out DIR`".into(),
            });
        }
        let text = io::read_text(&path)?;
        let plan: SweepPlan = serde_json::from_str(&text).map_err(|e| Error::InFile {
            path: path.display().to_string(),
            message: format!("not a sweep plan: {e}"),
        })?;
        if plan.format != PLAN_FORMAT || plan.version != PLAN_VERSION {
            return Err(Error::InFile {
                path: path.display().to_string(),
                message: format!(
                    "format {} version {}: this gnprl reads {PLAN_FORMAT} version {PLAN_VERSION}",
                    plan.format, plan.version
                ),
            });
        }
        plan.check().map_err(|message| Error::InFile {
            path: path.display().to_string(),
            message,
        })?;
        Ok(plan)
    }

    /// The invariants `plan` establishes, checked again on a plan read from a file (it may have
    /// been edited, or written by another version).
    fn check(&self) -> std::result::Result<(), String> {
        if self.points.is_empty() || self.runs_per_point == 0 {
            return Err("the plan has no runs".into());
        }
        let expected: usize = self.axes.iter().map(|a| a.labels.len()).product();
        if expected != self.points.len() {
            return Err(format!(
                "{} points for axes of {expected} combinations",
                self.points.len()
            ));
        }
        for (p, point) in self.points.iter().enumerate() {
            if point.coordinates.len() != self.axes.len()
                || point
                    .coordinates
                    .iter()
                    .zip(&self.axes)
                    .any(|(&c, a)| c >= a.labels.len())
            {
                return Err(format!("point {p} ({}): bad coordinates", point.name));
            }
            if point.name.is_empty()
                || point.name.len() > MAX_NAME
                || point.name != safe_name(&point.name)
                || point.name.starts_with('.')
                || self.points[..p].iter().any(|q| q.name == point.name)
            {
                return Err(format!("point {p}: bad or repeated name {:?}", point.name));
            }
        }
        for test in &self.tests {
            if let TestSpec::Custom { name, faults, .. } = test {
                faults
                    .parse::<FaultSchedule>()
                    .map_err(|e| format!("custom test {name}: {e}"))?;
            }
        }
        if self.report.is_some()
            && (self.axes.len() != 1
                || self.axes[0].key != "subnodes"
                || self.preset.as_deref().and_then(Preset::parse).is_none())
        {
            return Err("a paper report needs a preset and a grid over subnodes only".into());
        }
        Ok(())
    }

    fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a plan serialises") + "\n"
    }

    /// Writes `plan.json` (and the spec text, if given) into `dir`. An existing plan may only be
    /// replaced by one that keeps what its runs mean (every grid point the two share has the same
    /// configuration, and the tests are the same), unless `replace`: shards may be running
    /// against it, and finished runs must stay valid. Returns how many of the new plan's runs the
    /// old one already had.
    pub fn write(&self, dir: &Path, spec_text: Option<&str>, replace: bool) -> Result<usize> {
        io::create_dir(dir)?;
        let path = dir.join(PLAN_FILE);
        let mut kept = 0;
        if !replace && path.is_file() {
            let old = SweepPlan::load(dir)?;
            let conflict = old.tests != self.tests
                || old.seed != self.seed
                || old.points.iter().any(|o| {
                    self.points
                        .iter()
                        .any(|n| n.name == o.name && n.config != o.config)
                });
            if conflict {
                return Err(Error::InFile {
                    path: path.display().to_string(),
                    message: "this directory holds a different sweep (other tests, master seed, or configurations under the same point names); choose another --out".into(),
                });
            }
            let shared = self
                .points
                .iter()
                .filter(|n| old.points.iter().any(|o| o.name == n.name))
                .count();
            kept = shared * self.runs_per_point.min(old.runs_per_point) as usize;
        }
        if let Some(text) = spec_text {
            io::write_atomic(&dir.join(SPEC_FILE), text.as_bytes())?;
        }
        io::write_atomic(&path, self.to_json().as_bytes())?;
        Ok(kept)
    }

    /// The reproduction's [`Plan`] for a `report = "paper"` sweep.
    fn paper_plan(&self, dir: &Path) -> Result<Plan> {
        let preset = self
            .preset
            .as_deref()
            .and_then(Preset::parse)
            .ok_or_else(|| Error::Invalid("the paper report needs a preset".into()))?;
        let mut config = self.job(dir, 0)?.config;
        config.run.seed = self.seed;
        Ok(Plan {
            preset,
            config,
            runs: self.runs_per_point,
            subnodes: self.axes[0]
                .labels
                .iter()
                .map(|l| reproduce::parse_subnodes(l).map_err(Error::Invalid))
                .collect::<Result<_>>()?,
        })
    }
}

// ----- running -----

/// The marker a process keeps in a run directory while it works on the run.
#[derive(Debug, Serialize, Deserialize)]
struct Running {
    host: String,
    /// The kernel's boot id: a pid from before a reboot names no process.
    #[serde(default)]
    boot: String,
    pid: u32,
}

const RUNNING_FILE: &str = "running.json";
const ERROR_FILE: &str = "error.txt";
const RESULT_FILE: &str = "result.json";
/// `status` shows a marker from another host as running while it is younger than this (it is
/// refreshed every [`HEARTBEAT_EVERY`] of training).
const STALE_AFTER: Duration = Duration::from_secs(15 * 60);
const HEARTBEAT_EVERY: Duration = Duration::from_secs(60);

fn boot_id() -> String {
    std::fs::read_to_string("/proc/sys/kernel/random/boot_id")
        .map(|b| b.trim().to_string())
        .unwrap_or_default()
}

fn this_process() -> Running {
    Running {
        host: io::host_name(),
        boot: boot_id(),
        pid: std::process::id(),
    }
}

fn read_marker(dir: &Path) -> Option<(Running, Option<Duration>)> {
    let path = dir.join(RUNNING_FILE);
    let running: Running = serde_json::from_str(&std::fs::read_to_string(&path).ok()?).ok()?;
    // A marker from the future (clock skew between hosts) counts as fresh.
    let age = std::fs::metadata(&path)
        .and_then(|m| m.modified())
        .ok()
        .map(|t| SystemTime::now().duration_since(t).unwrap_or_default());
    Some((running, age))
}

/// Whether a live gnprl process on this machine (not this one) works on the run in `dir`.
/// Only this machine's processes can be checked; a marker from another host never blocks a
/// run, because a killed pod or a requeued Slurm task leaves its marker behind and its
/// replacement must take over. Should two processes ever run one run, they write the same
/// bytes (a run is deterministic) through distinct temporary files.
fn held_on_this_host(marker: &Running) -> bool {
    let me = this_process();
    if marker.host != me.host || marker.boot != me.boot || marker.pid == me.pid {
        return false;
    }
    let comm = |pid: &str| std::fs::read_to_string(format!("/proc/{pid}/comm")).ok();
    match (comm(&marker.pid.to_string()), comm("self")) {
        (Some(theirs), Some(ours)) => theirs == ours,
        _ => false,
    }
}

/// How a sweep process reports and stops.
pub struct RunOptions<'a> {
    pub progress: &'a (dyn Fn(&ExperimentProgress) + Sync),
    pub stop: Option<&'a AtomicBool>,
    /// Called with one line per run started, skipped or failed.
    pub log: &'a (dyn Fn(&str) + Sync),
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        RunOptions {
            progress: &|_| {},
            stop: None,
            log: &|_| {},
        }
    }
}

/// What happened to the selected runs.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunReport {
    pub ran: Vec<usize>,
    pub skipped_done: Vec<usize>,
    pub skipped_running: Vec<usize>,
    pub failed: Vec<(usize, String)>,
}

/// Reads a finished run's result, checking it was made with the job's configuration.
fn finished_result(job: &Job) -> Result<Option<RunResult>> {
    let result_path = job.dir.join(RESULT_FILE);
    if !result_path.exists() {
        return Ok(None);
    }
    let text = io::read_text(&result_path)?;
    let result: RunResult = serde_json::from_str(&text).map_err(|e| Error::InFile {
        path: result_path.display().to_string(),
        message: format!("not a valid run result: {e}"),
    })?;
    job.check_config_file()?;
    Ok(Some(result))
}

impl Job {
    /// `config.toml` in the run directory.
    pub fn config_file(&self) -> PathBuf {
        self.dir.join("config.toml")
    }

    /// Refuses a run directory whose `config.toml` holds another configuration than this job's
    /// (its files belong to another experiment), or has none.
    pub fn check_config_file(&self) -> Result<()> {
        let path = self.config_file();
        if !self.config.same_as_toml(&io::read_text(&path)?) {
            return Err(Error::InFile {
                path: path.display().to_string(),
                message: "this run was made with a different configuration; rerun with the same arguments or choose another output directory".into(),
            });
        }
        Ok(())
    }
}

/// Trains and tests one run, or loads it if it already finished. Returns the result and
/// whether it was loaded.
pub fn execute(
    job: &Job,
    tests: &[TestSpec],
    stop: Option<&AtomicBool>,
    on_generation: &(dyn Fn() + Sync),
) -> Result<(RunResult, bool)> {
    if let Some(result) = finished_result(job)? {
        return Ok((result, true));
    }
    let config = &job.config;
    let arena = crate::load_arena(&config.task.arena)?;
    let progress = |_: &crate::train::Progress| on_generation();
    let trained = train(
        config,
        &arena,
        &job.dir,
        &TrainOptions {
            resume: true,
            progress: &progress,
            stop,
        },
    )?;
    let test_seed = derive(config.run.seed, &[0x7e57]);
    let outcomes: Vec<_> = tests
        .iter()
        .map(|t| {
            (
                t,
                run_scenario(
                    &trained.best,
                    &arena,
                    config,
                    &t.scenario(),
                    true,
                    test_seed,
                ),
            )
        })
        .collect();
    let outcome_of =
        |wanted: &TestSpec| outcomes.iter().find(|(t, _)| *t == wanted).map(|(_, r)| r);
    let (sim1, sim2) = (outcome_of(&TestSpec::Sim1), outcome_of(&TestSpec::Sim2));
    let result = RunResult {
        subnodes: if config.adaptive.enabled {
            ADAPTIVE
        } else {
            config.program.subnodes
        },
        run: job.run,
        seed: config.run.seed,
        history: trained.history,
        sim1: sim1.map(|r| r.rows.clone()).unwrap_or_default(),
        sim2: sim2.map(|r| r.rows.clone()).unwrap_or_default(),
        sim1_rewards: sim1
            .map(|r| r.episodes[0].rewards().collect())
            .unwrap_or_default(),
        sim2_k5_rewards: sim2
            .and_then(|r| r.episodes.iter().find(|e| e.k == 5))
            .map(|e| e.rewards().collect())
            .unwrap_or_default(),
        custom: outcomes
            .iter()
            .filter_map(|(t, r)| match t {
                TestSpec::Custom { name, .. } => Some(reproduce::CustomRows {
                    name: name.clone(),
                    rows: r.rows.clone(),
                }),
                _ => None,
            })
            .collect(),
    };
    let results: Vec<_> = outcomes.into_iter().map(|(_, r)| r).collect();
    io::write_atomic(
        &job.dir.join("rewards.csv"),
        crate::scenario::rewards_csv(&results).as_bytes(),
    )?;
    io::write_atomic(
        &job.dir.join(RESULT_FILE),
        serde_json::to_string(&result)
            .expect("a run result serialises")
            .as_bytes(),
    )?;
    Ok((result, false))
}

/// Runs the selected runs of the plan in `dir`, one after another (each run uses every rayon
/// thread), skipping finished ones and ones another live process holds. A failing run leaves
/// `error.txt` and the others go on; an interrupt stops at once (the checkpoint is kept).
pub fn run(dir: &Path, selection: Selection, options: &RunOptions) -> Result<RunReport> {
    let plan = SweepPlan::load(dir)?;
    run_plan(&plan, dir, selection, options)
}

fn run_plan(
    plan: &SweepPlan,
    dir: &Path,
    selection: Selection,
    options: &RunOptions,
) -> Result<RunReport> {
    let indices = selection.indices(plan.total_runs())?;
    let jobs = indices
        .iter()
        .map(|&i| plan.job(dir, i))
        .collect::<Result<Vec<_>>>()?;
    let generations_total: u64 = jobs
        .iter()
        .map(|j| u64::from(j.config.evolution.generations))
        .sum();
    let generations_done = AtomicU64::new(0);
    let runs_done = AtomicU64::new(0);
    let report_progress = || {
        (options.progress)(&ExperimentProgress {
            generations_done: generations_done.load(Ordering::Relaxed),
            generations_total,
            runs_done: runs_done.load(Ordering::Relaxed),
            runs_total: jobs.len() as u64,
        })
    };
    let finish = || {
        runs_done.fetch_add(1, Ordering::Relaxed);
        report_progress();
    };
    let mut report = RunReport::default();
    for job in &jobs {
        let generations = u64::from(job.config.evolution.generations);
        if job.dir.join(RESULT_FILE).exists() {
            generations_done.fetch_add(generations, Ordering::Relaxed);
            match finished_result(job) {
                Ok(_) => report.skipped_done.push(job.index),
                Err(e) => {
                    (options.log)(&format!("run {} failed: {e}", job.index));
                    report.failed.push((job.index, e.to_string()));
                }
            }
            finish();
            continue;
        }
        if let Some((marker, _)) = read_marker(&job.dir) {
            if held_on_this_host(&marker) {
                (options.log)(&format!(
                    "run {} ({}): skipped, pid {} on this host is running it",
                    job.index,
                    job.dir.display(),
                    marker.pid
                ));
                generations_done.fetch_add(generations, Ordering::Relaxed);
                report.skipped_running.push(job.index);
                finish();
                continue;
            }
            if marker.host != io::host_name() {
                (options.log)(&format!(
                    "run {}: taking over from pid {} on {} (its marker was left behind, or it runs the same run: the results are the same)",
                    job.index, marker.pid, marker.host
                ));
            }
        }
        (options.log)(&format!("run {}: {}", job.index, job.dir.display()));
        let marker = job.dir.join(RUNNING_FILE);
        let marker_text = serde_json::to_string(&this_process()).expect("a marker serialises");
        let before = generations_done.load(Ordering::Relaxed);
        let last_beat = Mutex::new(Instant::now());
        let on_generation = || {
            generations_done.fetch_add(1, Ordering::Relaxed);
            let mut last = last_beat.lock().unwrap_or_else(|e| e.into_inner());
            if last.elapsed() >= HEARTBEAT_EVERY {
                *last = Instant::now();
                // The marker's mtime is the heartbeat other hosts read; a lost beat is harmless.
                let _ = io::write_atomic(&marker, marker_text.as_bytes());
            }
            drop(last);
            report_progress();
        };
        let outcome = io::write_atomic(&marker, marker_text.as_bytes()).and_then(|()| {
            let _ = std::fs::remove_file(job.dir.join(ERROR_FILE));
            execute(job, &plan.tests, options.stop, &on_generation)
        });
        let _ = std::fs::remove_file(&marker);
        generations_done.store(before + generations, Ordering::Relaxed);
        match outcome {
            Ok(_) => report.ran.push(job.index),
            Err(Error::Interrupted) => return Err(Error::Interrupted),
            Err(e) => {
                let message = e.to_string();
                (options.log)(&format!("run {} failed: {message}", job.index));
                // Best effort: the failure may be that the directory cannot be written.
                let _ =
                    io::write_atomic(&job.dir.join(ERROR_FILE), format!("{message}\n").as_bytes());
                report.failed.push((job.index, message));
            }
        }
        finish();
    }
    Ok(report)
}

// ----- status -----

/// The state of one run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunState {
    Done,
    Running(String),
    Failed(String),
    /// Started but stopped: resumes from the checkpoint at this generation.
    Partial(u32),
    Missing,
}

/// The state of every run of a sweep, in index order.
pub fn status(dir: &Path) -> Result<(SweepPlan, Vec<RunState>)> {
    let plan = SweepPlan::load(dir)?;
    let states = (0..plan.total_runs())
        .map(|i| {
            let job = plan.job(dir, i)?;
            Ok(if job.dir.join(RESULT_FILE).is_file() {
                RunState::Done
            } else if let Some(holder) = running_state(&job.dir) {
                RunState::Running(holder)
            } else if let Ok(message) = std::fs::read_to_string(job.dir.join(ERROR_FILE)) {
                RunState::Failed(message.trim().to_string())
            } else if let Some(g) = checkpoint_generation(&job.dir) {
                RunState::Partial(g)
            } else {
                RunState::Missing
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((plan, states))
}

/// Who runs the run in `dir`, as far as can be told: a live process here, or a fresh marker
/// from another host.
fn running_state(dir: &Path) -> Option<String> {
    let (marker, age) = read_marker(dir)?;
    if held_on_this_host(&marker) {
        return Some(format!("pid {} on this host", marker.pid));
    }
    let age = age?;
    (marker.host != io::host_name() && age < STALE_AFTER).then(|| {
        format!(
            "pid {} on {}, heard from {} s ago",
            marker.pid,
            marker.host,
            age.as_secs()
        )
    })
}

fn checkpoint_generation(dir: &Path) -> Option<u32> {
    #[derive(Deserialize)]
    struct Head {
        generation: u32,
    }
    let text = std::fs::read_to_string(dir.join("checkpoint.json")).ok()?;
    serde_json::from_str::<Head>(&text)
        .ok()
        .map(|h| h.generation)
}

/// `3-5,9`: indices as ranges, the form `sbatch --array` takes.
pub fn ranges(indices: &[usize]) -> String {
    let mut out = String::new();
    let mut i = 0;
    while i < indices.len() {
        let mut j = i;
        while j + 1 < indices.len() && indices[j + 1] == indices[j] + 1 {
            j += 1;
        }
        if !out.is_empty() {
            out.push(',');
        }
        if j > i {
            let _ = write!(out, "{}-{}", indices[i], indices[j]);
        } else {
            let _ = write!(out, "{}", indices[i]);
        }
        i = j + 1;
    }
    out
}

// ----- merging -----

/// The merged sweep.
#[derive(Clone, Debug)]
pub struct Merged {
    pub plan: SweepPlan,
    /// The finished runs' results, by index.
    pub results: Vec<(usize, RunResult)>,
    /// Runs without a result (missing, partial, running or failed), by index.
    pub missing: Vec<usize>,
    pub failed: Vec<(usize, String)>,
    /// The paper's summary, for a complete `report = "paper"` sweep.
    pub paper: Option<crate::report::ExperimentSummary>,
}

impl Merged {
    pub fn complete(&self) -> bool {
        self.missing.is_empty()
    }
}

/// One number per run: its name and how to read it from a result.
struct Metric {
    name: String,
    read: Box<dyn Fn(&RunResult) -> f64>,
}

fn metrics(plan: &SweepPlan) -> Vec<Metric> {
    let mut list: Vec<Metric> = vec![
        Metric {
            name: "train_best".into(),
            read: Box::new(|r| r.history.last().map_or(0.0, |h| h.best)),
        },
        Metric {
            name: "train_mean".into(),
            read: Box::new(|r| r.history.last().map_or(0.0, |h| h.mean)),
        },
    ];
    for test in &plan.tests {
        match test {
            TestSpec::Sim1 | TestSpec::Sim2 => {
                let sim1 = *test == TestSpec::Sim1;
                let prefix = if sim1 { "sim1" } else { "sim2" };
                let rows = move |r: &RunResult| -> Vec<f64> {
                    let rows = if sim1 { &r.sim1 } else { &r.sim2 };
                    rows.iter().map(|row| row.mean_reward).collect()
                };
                for k in 0..6 {
                    list.push(Metric {
                        name: format!("{prefix}_k{k}"),
                        read: Box::new(move |r| rows(r).get(k).copied().unwrap_or(f64::NAN)),
                    });
                }
                list.push(Metric {
                    name: format!("{prefix}_mean"),
                    read: Box::new(move |r| mean(&rows(r))),
                });
            }
            TestSpec::Custom { name, .. } => {
                let owned = name.clone();
                let rows = move |r: &RunResult| -> Vec<f64> {
                    r.custom
                        .iter()
                        .find(|c| c.name == owned)
                        .map(|c| c.rows.iter().map(|row: &Row| row.mean_reward).collect())
                        .unwrap_or_default()
                };
                let count = custom_row_count(test);
                for i in 0..count {
                    let rows = rows.clone();
                    list.push(Metric {
                        name: format!("{name}_r{i}"),
                        read: Box::new(move |r| rows(r).get(i).copied().unwrap_or(f64::NAN)),
                    });
                }
                list.push(Metric {
                    name: format!("{name}_mean"),
                    read: Box::new(move |r| mean(&rows(r))),
                });
            }
        }
    }
    list
}

/// Rows a custom test produces: one per interval between fault changes.
fn custom_row_count(test: &TestSpec) -> usize {
    match test.scenario() {
        Scenario::Custom { schedule, steps } => {
            crate::scenario::interval_bounds(&schedule, steps).len() - 1
        }
        _ => 0,
    }
}

fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        f64::NAN
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}

/// The headline metrics of tables and plots.
fn headline(plan: &SweepPlan) -> Vec<String> {
    let mut names = vec!["train_best".to_string()];
    for test in &plan.tests {
        names.push(match test {
            TestSpec::Sim1 => "sim1_mean".into(),
            TestSpec::Sim2 => "sim2_mean".into(),
            TestSpec::Custom { name, .. } => format!("{name}_mean"),
        });
    }
    names
}

/// Gathers the finished runs of the sweep in `dir` and writes `runs.csv`, `summary.csv`,
/// `summary.md` and the plots (and the paper's files for `report = "paper"`). Missing runs are
/// listed, not guessed: the summaries hold the finished runs only.
pub fn merge(dir: &Path) -> Result<Merged> {
    let (plan, states) = status(dir)?;
    let mut results = Vec::new();
    let mut missing = Vec::new();
    let mut failed = Vec::new();
    for (i, state) in states.iter().enumerate() {
        match state {
            RunState::Done => match plan.job(dir, i).and_then(|job| finished_result(&job)) {
                Ok(Some(result)) => results.push((i, result)),
                Ok(None) => missing.push(i),
                Err(e) => {
                    failed.push((i, e.to_string()));
                    missing.push(i);
                }
            },
            RunState::Failed(message) => {
                failed.push((i, message.clone()));
                missing.push(i);
            }
            _ => missing.push(i),
        }
    }
    let mut merged = Merged {
        plan,
        results,
        missing,
        failed,
        paper: None,
    };
    merged.paper = write_merged(dir, &merged)?;
    Ok(merged)
}

fn write_merged(dir: &Path, merged: &Merged) -> Result<Option<crate::report::ExperimentSummary>> {
    let plan = &merged.plan;
    let metrics = metrics(plan);
    let axis_header: String = plan.axes.iter().map(|a| format!("{},", a.key)).collect();

    let mut runs_csv = format!("index,point,{axis_header}run,seed");
    for m in &metrics {
        let _ = write!(runs_csv, ",{}", m.name);
    }
    runs_csv.push('\n');
    for (index, result) in &merged.results {
        let point = &plan.points[index % plan.points.len()];
        let _ = write!(runs_csv, "{index},{}", csv_field(&point.name));
        for (axis, &c) in plan.axes.iter().zip(&point.coordinates) {
            let _ = write!(runs_csv, ",{}", csv_field(&axis.labels[c]));
        }
        let _ = write!(runs_csv, ",{},{}", result.run, result.seed);
        for m in &metrics {
            let _ = write!(runs_csv, ",{}", (m.read)(result));
        }
        runs_csv.push('\n');
    }
    io::write_atomic(&dir.join("runs.csv"), runs_csv.as_bytes())?;

    // Per point: mean and sd over its finished runs.
    let stats: Vec<Vec<(usize, MeanSd)>> = (0..plan.points.len())
        .map(|p| {
            let runs: Vec<&RunResult> = merged
                .results
                .iter()
                .filter(|(i, _)| i % plan.points.len() == p)
                .map(|(_, r)| r)
                .collect();
            metrics
                .iter()
                .map(|m| (runs.len(), MeanSd::of(runs.iter().map(|r| (m.read)(r)))))
                .collect()
        })
        .collect();
    let mut summary_csv = format!("point,{axis_header}runs");
    for m in &metrics {
        let _ = write!(summary_csv, ",{0}_mean,{0}_sd", m.name);
    }
    summary_csv.push('\n');
    for (p, point) in plan.points.iter().enumerate() {
        let _ = write!(summary_csv, "{}", csv_field(&point.name));
        for (axis, &c) in plan.axes.iter().zip(&point.coordinates) {
            let _ = write!(summary_csv, ",{}", csv_field(&axis.labels[c]));
        }
        let runs = stats[p].first().map_or(0, |s| s.0);
        let _ = write!(summary_csv, ",{runs}");
        for (n, s) in &stats[p] {
            if *n == 0 {
                summary_csv.push_str(",,");
            } else {
                let _ = write!(summary_csv, ",{},{}", s.mean, s.sd);
            }
        }
        summary_csv.push('\n');
    }
    io::write_atomic(&dir.join("summary.csv"), summary_csv.as_bytes())?;

    let headline = headline(plan);
    let mut md = format!(
        "# {}\n\n{} grid points × {} runs; {} of {} runs finished.\n\n",
        plan.name,
        plan.points.len(),
        plan.runs_per_point,
        merged.results.len(),
        plan.total_runs()
    );
    if !merged.missing.is_empty() {
        let _ = writeln!(
            md,
            "Missing runs (indices): {}. Rerun `gnprl sweep run` for them; the table holds the finished runs only.\n",
            ranges(&merged.missing)
        );
    }
    let mut header = String::from("|");
    let mut rule = String::from("|");
    for axis in &plan.axes {
        let _ = write!(header, " {} |", axis.key);
        rule.push_str("---|");
    }
    header.push_str(" runs |");
    rule.push_str("---:|");
    for name in &headline {
        let _ = write!(header, " {name} |");
        rule.push_str("---:|");
    }
    let _ = writeln!(md, "Mean ± sd over runs.\n\n{header}\n{rule}");
    for (p, point) in plan.points.iter().enumerate() {
        let mut line = String::from("|");
        for (axis, &c) in plan.axes.iter().zip(&point.coordinates) {
            let _ = write!(line, " {} |", axis.labels[c].replace('|', "\\|"));
        }
        let runs = stats[p].first().map_or(0, |s| s.0);
        let _ = write!(line, " {runs} |");
        for name in &headline {
            let m = metrics
                .iter()
                .position(|m| &m.name == name)
                .expect("a metric");
            let (n, s) = &stats[p][m];
            if *n == 0 {
                line.push_str(" – |");
            } else {
                let _ = write!(line, " {:.3} ± {:.3} |", s.mean, s.sd);
            }
        }
        let _ = writeln!(md, "{line}");
    }
    md.push_str("\nEvery metric of every run: runs.csv; per point with spreads: summary.csv.\n");
    io::write_atomic(&dir.join("summary.md"), md.as_bytes())?;

    crate::figures::sweep_plots(
        &dir.join("plots"),
        plan,
        &metrics_view(&metrics, &headline, &stats),
    )?;

    if plan.report.as_deref() == Some("paper") && merged.complete() {
        let paper = plan.paper_plan(dir)?;
        let mut results: Vec<RunResult> = merged.results.iter().map(|(_, r)| r.clone()).collect();
        results.sort_by_key(|r| (r.subnodes, r.run));
        let arena = crate::load_arena(&paper.config.task.arena)?;
        let (open_loop, open_loop_speeds) = crate::wall::best_open_loop(
            &arena,
            &paper.config.sim,
            &paper.config.task,
            paper.config.episode.steps,
            derive(paper.config.run.seed, &[0x0e1]),
        );
        let summary = reproduce::summarize(&paper, &results, open_loop, open_loop_speeds);
        crate::report::write_all(dir, &paper, &summary, &results)?;
        return Ok(Some(summary));
    }
    Ok(None)
}

/// The headline metrics per point, for the plots: `[metric][point] = (runs, mean ± sd)`.
pub struct MetricTable {
    pub names: Vec<String>,
    pub values: Vec<Vec<(usize, MeanSd)>>,
}

fn metrics_view(
    metrics: &[Metric],
    headline: &[String],
    stats: &[Vec<(usize, MeanSd)>],
) -> MetricTable {
    let values = headline
        .iter()
        .map(|name| {
            let m = metrics
                .iter()
                .position(|m| &m.name == name)
                .expect("a metric");
            stats.iter().map(|point| point[m]).collect()
        })
        .collect();
    MetricTable {
        names: headline.to_vec(),
        values,
    }
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}
