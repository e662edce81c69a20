//! The plan of a sweep (`plan.json`): the fixed, numbered run list every process of a sweep
//! works from ([`SweepPlan`]), and [`Job`], one run of it. Plans are made by
//! [`SweepSpec::plan`](crate::SweepSpec::plan) ([`crate::expand`]).
//!
//! Invariants:
//! * Run `i` is a pure function of (plan, i). Runs are in run-major order: index
//!   `i = run × points + point`, so every point's run 0 comes first.
//! * A run's seed is derived from the master seed, its point's directory name and its run
//!   number — not from `i` — so growing a grid or adding runs keeps every existing run's seed,
//!   directory and finished result.
//! * Every point's configuration was validated when the plan was made; a plan read from a file
//!   is checked again ([`SweepPlan::load`]).

use crate::error::{Error, Invalid};
use crate::task::{Job, SweepPlan, Task};
use std::path::{Path, PathBuf};

pub const PLAN_FILE: &str = "plan.json";
pub const SPEC_FILE: &str = "sweep.toml";
pub const PLAN_FORMAT: &str = "gnprl-sweep-plan";
pub const PLAN_VERSION: u32 = 1;

/// Longest directory name of a grid point (file systems allow 255 bytes).
pub(crate) const MAX_NAME: usize = 200;

/// A directory name: characters other than letters, digits and `.,=+-_` become `_`.
pub(crate) fn safe_name(name: &str) -> String {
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

impl<T: Task> SweepPlan<T> {
    pub fn total_runs(&self) -> usize {
        self.points.len() * self.runs_per_point as usize
    }

    /// Run `index`: its point, run number, seed, directory (under `dir`) and configuration.
    pub fn job(&self, task: &T, dir: &Path, index: usize) -> Result<Job<T::Config>, T::Error> {
        let points = self.points.len();
        let total = self.total_runs();
        if index >= total {
            return Err(Error::NoSuchRun { index, total }.into());
        }
        let (point, run) = (index % points, (index / points) as u32);
        let p = &self.points[point];
        let mut config = task.config_from_toml(&p.config, PLAN_FILE)?;
        let seed = task.run_seed(self.seed, &p.name, run);
        task.set_seed(&mut config, seed);
        Ok(Job {
            index,
            point,
            run,
            seed,
            dir: dir.join("runs").join(&p.name).join(format!("run{run:02}")),
            config,
        })
    }

    /// Reads `plan.json` of a sweep directory.
    pub fn load(task: &T, dir: &Path) -> Result<SweepPlan<T>, T::Error> {
        let path = dir.join(PLAN_FILE);
        let in_file = |message: String| Error::InFile {
            path: path.display().to_string(),
            message,
        };
        if !path.is_file() {
            return Err(in_file(
                "no sweep plan here; make one with `gnprl sweep plan --spec SWEEP.toml --out DIR`"
                    .into(),
            )
            .into());
        }
        let text = gnprl_io::read_text(&path).map_err(Error::from)?;
        #[derive(serde::Deserialize)]
        struct Head {
            #[serde(default)]
            task: Option<String>,
        }
        let head: Head =
            serde_json::from_str(&text).map_err(|e| in_file(format!("not a sweep plan: {e}")))?;
        let ours = match head.task.as_deref() {
            None => T::UNNAMED_PLANS,
            Some(name) => name == T::NAME,
        };
        if !ours {
            return Err(in_file(format!(
                "a plan of the task {}, not of {}",
                head.task.as_deref().unwrap_or("(none named)"),
                T::NAME
            ))
            .into());
        }
        let plan: SweepPlan<T> =
            serde_json::from_str(&text).map_err(|e| in_file(format!("not a sweep plan: {e}")))?;
        if plan.format != PLAN_FORMAT || plan.version != PLAN_VERSION {
            return Err(in_file(format!(
                "format {} version {}: this gnprl reads {PLAN_FORMAT} version {PLAN_VERSION}",
                plan.format, plan.version
            ))
            .into());
        }
        plan.check(task)
            .map_err(|e| T::Error::from(in_file(e.message)))?;
        Ok(plan)
    }

    /// The invariants `plan` establishes, checked again on a plan read from a file (it may have
    /// been edited, or written by another version). The tests were checked as they were read.
    fn check(&self, task: &T) -> Result<(), Invalid> {
        if self.points.is_empty() || self.runs_per_point == 0 {
            return Err("the plan has no runs".into());
        }
        let expected: usize = self.axes.iter().map(|a| a.labels.len()).product();
        if expected != self.points.len() {
            return Err(format!(
                "{} points for axes of {expected} combinations",
                self.points.len()
            )
            .into());
        }
        for (p, point) in self.points.iter().enumerate() {
            if point.coordinates.len() != self.axes.len()
                || point
                    .coordinates
                    .iter()
                    .zip(&self.axes)
                    .any(|(&c, a)| c >= a.labels.len())
            {
                return Err(format!("point {p} ({}): bad coordinates", point.name).into());
            }
            if point.name.is_empty()
                || point.name.len() > MAX_NAME
                || point.name != safe_name(&point.name)
                || point.name.starts_with('.')
                || self.points[..p].iter().any(|q| q.name == point.name)
            {
                return Err(format!("point {p}: bad or repeated name {:?}", point.name).into());
            }
        }
        self.check_report(task)?;
        self.check_columns(task)
    }

    /// No two of the merged files' columns share a name: the training metrics' and each test's
    /// (`{test}_{letter}{i}`, `{test}_mean`).
    pub(crate) fn check_columns(&self, task: &T) -> Result<(), Invalid> {
        let mut seen: Vec<(String, String)> = task
            .training_metrics()
            .into_iter()
            .map(|m| (m.name, "the training".to_string()))
            .collect();
        for test in &self.tests {
            let name = task.test_name(test);
            let (rows, letter) = task.rows_of(test);
            let columns = (0..rows)
                .map(|i| format!("{name}_{letter}{i}"))
                .chain([format!("{name}_mean")]);
            for column in columns {
                if let Some((_, owner)) = seen.iter().find(|(c, _)| *c == column) {
                    return Err(format!(
                        "test {name:?}: its column {column} is also {owner}'s; name the test otherwise"
                    )
                    .into());
                }
                seen.push((column, format!("test {name:?}")));
            }
        }
        Ok(())
    }

    /// The plan's report is one the task's layer registered, and the plan has the shape it
    /// reads.
    pub(crate) fn check_report(&self, task: &T) -> Result<(), Invalid> {
        let Some(name) = &self.report else {
            return Ok(());
        };
        let reports = task.reports();
        let Some(report) = reports.iter().find(|r| r.name() == name) else {
            let known: Vec<String> = reports.iter().map(|r| format!("{:?}", r.name())).collect();
            return Err(format!(
                "report = {name:?}: expected {} (or no report key)",
                if known.is_empty() {
                    "no report: this task has none".to_string()
                } else {
                    known.join(" or ")
                }
            )
            .into());
        };
        report.check(self)
    }

    fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a plan serialises") + "\n"
    }

    /// Writes `plan.json` (and the spec text, if given) into `dir`. An existing plan may only be
    /// replaced by one that keeps what its runs mean (every grid point the two share has the same
    /// configuration, and the tests are the same), unless `replace`: shards may be running
    /// against it, and finished runs must stay valid. Returns how many of the new plan's runs the
    /// old one already had.
    pub fn write(
        &self,
        task: &T,
        dir: &Path,
        spec_text: Option<&str>,
        replace: bool,
    ) -> Result<usize, T::Error> {
        gnprl_io::create_dir(dir).map_err(Error::from)?;
        let path = dir.join(PLAN_FILE);
        let mut kept = 0;
        if !replace && path.is_file() {
            let old = SweepPlan::load(task, dir)?;
            // Configurations compared as values: an earlier version's plan may write the same
            // configuration in another form.
            let same = |a: &str, b: &str| {
                a == b
                    || task
                        .config_from_toml(a, PLAN_FILE)
                        .is_ok_and(|a| task.config_from_toml(b, PLAN_FILE).is_ok_and(|b| a == b))
            };
            let conflict = old.tests != self.tests
                || old.seed != self.seed
                || old.points.iter().any(|o| {
                    self.points
                        .iter()
                        .any(|n| n.name == o.name && !same(&n.config, &o.config))
                });
            if conflict {
                return Err(Error::in_file(&path, "this directory holds a different sweep (other tests, master seed, or configurations under the same point names); choose another --out").into());
            }
            let shared = self
                .points
                .iter()
                .filter(|n| old.points.iter().any(|o| o.name == n.name))
                .count();
            kept = shared * self.runs_per_point.min(old.runs_per_point) as usize;
        }
        if let Some(text) = spec_text {
            gnprl_io::write_atomic(&dir.join(SPEC_FILE), text.as_bytes()).map_err(Error::from)?;
        }
        gnprl_io::write_atomic(&path, self.to_json().as_bytes()).map_err(Error::from)?;
        Ok(kept)
    }
}

impl<C> Job<C> {
    /// `config.toml` in the run directory.
    pub fn config_file(&self) -> PathBuf {
        self.dir.join("config.toml")
    }
}

impl<C: PartialEq> Job<C> {
    /// Refuses a run directory whose `config.toml` holds another configuration than this job's
    /// (its files belong to another experiment), or has none.
    pub fn check_config_file<T: Task<Config = C>>(&self, task: &T) -> Result<(), T::Error> {
        let path = self.config_file();
        let text = gnprl_io::read_text(&path).map_err(Error::from)?;
        let shown = path.display().to_string();
        if !task
            .config_from_toml(&text, &shown)
            .is_ok_and(|c| c == self.config)
        {
            return Err(Error::in_file(&path, "this run was made with a different configuration; rerun with the same arguments or choose another output directory").into());
        }
        Ok(())
    }
}
