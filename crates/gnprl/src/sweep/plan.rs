//! The plan of a sweep (`plan.json`): the fixed, numbered run list every process of a sweep
//! works from ([`SweepPlan`]), and [`Job`], one run of it. Plans are made by
//! [`SweepSpec::plan`](crate::sweep::SweepSpec::plan) ([`super::expand`]).
//!
//! Invariants:
//! * Run `i` is a pure function of (plan, i). Runs are in run-major order: index
//!   `i = run × points + point`, so every point's run 0 comes first.
//! * A run's seed is derived from the master seed, its point's directory name and its run
//!   number — not from `i` — so growing a grid or adding runs keeps every existing run's seed,
//!   directory and finished result.
//! * Every point's configuration was validated when the plan was made; a plan read from a file
//!   is checked again ([`SweepPlan::load`]).

use crate::config::{ExperimentConfig, Preset};
use crate::error::{Error, Result};
use crate::faults::{FaultOrder, FaultSchedule};
use crate::scenario::Scenario;
use gnp::seed::derive;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub const PLAN_FILE: &str = "plan.json";
pub const SPEC_FILE: &str = "sweep.toml";
pub const PLAN_FORMAT: &str = "gnprl-sweep-plan";
pub const PLAN_VERSION: u32 = 1;

/// Longest directory name of a grid point (file systems allow 255 bytes).
pub(super) const MAX_NAME: usize = 200;

/// One test of the plan: a scenario, the fault order Simulation I and II run in, and the name
/// its columns carry (`sim1`, `sim2`, `sim1_matched`, or a custom test's name).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "TestFile", into = "TestFile")]
pub struct Test {
    pub name: String,
    pub scenario: Scenario,
    pub order: FaultOrder,
}

/// A [`Test`] as `plan.json` holds it: `{"kind": "sim1"}` (the paper's order),
/// `{"kind": "sim1", "order": "matched"}` or
/// `{"kind": "custom", "name": ..., "faults": ..., "steps": ...}`.
#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum TestFile {
    Sim1 {
        #[serde(default, skip_serializing_if = "FaultOrder::is_paper")]
        order: FaultOrder,
    },
    Sim2 {
        #[serde(default, skip_serializing_if = "FaultOrder::is_paper")]
        order: FaultOrder,
    },
    Custom {
        name: String,
        faults: String,
        steps: u32,
    },
}

impl TryFrom<TestFile> for Test {
    type Error = String;

    fn try_from(file: TestFile) -> Result<Test, String> {
        Ok(match file {
            TestFile::Sim1 { order } => Test::builtin(Scenario::Sim1, order),
            TestFile::Sim2 { order } => Test::builtin(Scenario::Sim2, order),
            TestFile::Custom {
                name,
                faults,
                steps,
            } => {
                let faults: FaultSchedule = faults
                    .parse()
                    .map_err(|e: String| format!("custom test {name}: {e}"))?;
                let scenario = Scenario::custom(faults, Some(steps))
                    .map_err(|e| format!("custom test {name}: {e}"))?;
                Test {
                    name,
                    scenario,
                    order: FaultOrder::Paper,
                }
            }
        })
    }
}

impl From<Test> for TestFile {
    fn from(test: Test) -> TestFile {
        match test.scenario {
            Scenario::Sim1 => TestFile::Sim1 { order: test.order },
            Scenario::Sim2 => TestFile::Sim2 { order: test.order },
            Scenario::Custom { faults, steps } => TestFile::Custom {
                name: test.name,
                faults: faults.to_string(),
                steps,
            },
        }
    }
}

impl Test {
    /// Simulation I or II in `order`, named `sim1` (the paper's order) or `sim1_<order>`.
    pub fn builtin(scenario: Scenario, order: FaultOrder) -> Test {
        let name = if order.is_paper() {
            scenario.name().to_string()
        } else {
            format!("{}_{order}", scenario.name())
        };
        Test {
            name,
            scenario,
            order,
        }
    }

    /// How the test runs its scenario (Sarsa on, as the paper's tests).
    pub fn options(&self) -> crate::scenario::TestOptions {
        crate::scenario::TestOptions {
            order: self.order,
            mode: crate::scenario::TestMode::Learning,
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
    pub tests: Vec<Test>,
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

/// A directory name: characters other than letters, digits and `.,=+-_` become `_`.
pub(super) fn safe_name(name: &str) -> String {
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

    /// The plan's preset, if it names one (checked when the plan was made or loaded).
    pub fn preset(&self) -> Option<Preset> {
        self.preset.as_deref().and_then(Preset::parse)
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
        let in_file = |message: String| Error::InFile {
            path: path.display().to_string(),
            message,
        };
        if !path.is_file() {
            return Err(in_file(
                "no sweep plan here; make one with `gnprl sweep plan --spec SWEEP.toml --out DIR`"
                    .into(),
            ));
        }
        let text = gnprl_io::read_text(&path)?;
        let plan: SweepPlan =
            serde_json::from_str(&text).map_err(|e| in_file(format!("not a sweep plan: {e}")))?;
        if plan.format != PLAN_FORMAT || plan.version != PLAN_VERSION {
            return Err(in_file(format!(
                "format {} version {}: this gnprl reads {PLAN_FORMAT} version {PLAN_VERSION}",
                plan.format, plan.version
            )));
        }
        plan.check().map_err(in_file)?;
        Ok(plan)
    }

    /// The invariants `plan` establishes, checked again on a plan read from a file (it may have
    /// been edited, or written by another version). The tests were checked as they were read.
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
        if self.report.is_some()
            && (self.axes.len() != 1 || self.axes[0].key != "subnodes" || self.preset().is_none())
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
        gnprl_io::create_dir(dir)?;
        let path = dir.join(PLAN_FILE);
        let mut kept = 0;
        if !replace && path.is_file() {
            let old = SweepPlan::load(dir)?;
            // Configurations compared as values: an earlier version's plan may write the same
            // configuration in another form.
            let same = |a: &str, b: &str| {
                a == b
                    || ExperimentConfig::from_toml_str(a, PLAN_FILE)
                        .is_ok_and(|a| a.same_as_toml(b))
            };
            let conflict = old.tests != self.tests
                || old.seed != self.seed
                || old.points.iter().any(|o| {
                    self.points
                        .iter()
                        .any(|n| n.name == o.name && !same(&n.config, &o.config))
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
            gnprl_io::write_atomic(&dir.join(SPEC_FILE), text.as_bytes())?;
        }
        gnprl_io::write_atomic(&path, self.to_json().as_bytes())?;
        Ok(kept)
    }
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
        if !self.config.same_as_toml(&gnprl_io::read_text(&path)?) {
            return Err(Error::InFile {
                path: path.display().to_string(),
                message: "this run was made with a different configuration; rerun with the same arguments or choose another output directory".into(),
            });
        }
        Ok(())
    }
}
