//! Expanding a [`SweepSpec`] into a task's [`SweepPlan`]: the task's tests read from the spec's
//! section, the fixed keys and the grid laid over the base configuration point by point, every
//! point's configuration validated and resolved by the task — once, when the plan is made.
//!
//! Invariants: grid points are ordered by key name, the last key varying fastest; a point's
//! directory is `key=value,...` over its axes; an error names the spec's section and key.

use crate::plan::{MAX_NAME, PLAN_FORMAT, PLAN_VERSION, safe_name};
use crate::spec::SweepSpec;
use crate::task::{Axis, KeyError, KeyValue, Point, SweepPlan, Task};
use std::path::Path;
use thiserror::Error;

/// The keys of a spec that the sweep reads itself; the rest are the task's.
const SPEC_KEYS: [&str; 9] = [
    "name", "task", "preset", "base", "seed", "runs", "report", "[set]", "[grid]",
];

/// Why a spec cannot be planned, in the spec's terms (`grid.learning.alpha: ...`). A caller
/// that built the spec itself (the paper's reproduction) matches on the variants to speak in
/// its own (the flags).
#[derive(Debug, Error)]
pub enum PlanError<E: std::error::Error + 'static> {
    #[error("runs = 0: expected at least 1")]
    NoRuns,
    /// A grid axis lists a value twice.
    #[error("grid.{key} lists {label} twice")]
    DuplicateValue { key: String, label: String },
    /// Grid point `point`'s configuration is not valid; `message` is the validation's.
    #[error("{section} ({shown}): {message}")]
    InvalidPoint {
        point: usize,
        section: &'static str,
        shown: String,
        message: String,
    },
    /// Grid point `point`'s configuration does not resolve (its arena does not load); `source`
    /// is the task's error.
    #[error("grid point {name}: {source}")]
    Resolve {
        point: usize,
        name: String,
        source: Box<E>,
    },
    /// Anything else, phrased in the spec's terms.
    #[error("{0}")]
    Spec(String),
}

impl SweepSpec {
    /// Expands the spec over `base` into `task`'s ordered plan, checking every point's
    /// configuration. Relative paths a configuration names are taken relative to `spec_dir` and
    /// stored absolute ([`Task::resolve`]), so that a run does not depend on the directory it is
    /// started from.
    pub fn plan<T: Task>(
        &self,
        task: &T,
        base: &T::Config,
        spec_dir: &Path,
    ) -> Result<SweepPlan<T>, PlanError<T::Error>> {
        if let Some(name) = self.task.as_deref().filter(|&n| n != T::NAME) {
            return Err(PlanError::Spec(format!(
                "task = {name:?}: this is a sweep of the task {:?}",
                T::NAME
            )));
        }
        if self.runs == 0 {
            return Err(PlanError::NoRuns);
        }
        let tests = task.tests(&self.section.to_table()).map_err(|e| {
            let message = e.message;
            // A key the task does not know either may be a misspelt key of the spec's own.
            PlanError::Spec(if message.contains("unknown field") {
                format!(
                    "{message}; or one of the sweep's own keys: {}",
                    SPEC_KEYS.join(", ")
                )
            } else {
                message
            })
        })?;
        let fixed = self.fixed_keys(T::SEED_KEY)?;
        if !fixed.is_empty() {
            // Checked alone first, so that a bad fixed key is named as such.
            let alone = task
                .with_keys(base, &fixed)
                .map_err(|e| PlanError::Spec(in_section(&e, "set", &shown(&fixed))))?;
            task.validate(&alone)
                .map_err(|e| PlanError::Spec(format!("set ({}): {e}", shown(&fixed))))?;
        }
        let (axes, axis_values) = self.axes(T::SEED_KEY)?;
        let count: usize = axes.iter().map(|a| a.labels.len()).product();
        let mut points: Vec<Point> = Vec::with_capacity(count);
        for p in 0..count {
            let point = point(task, p, &axes, &axis_values, &fixed, base, spec_dir)?;
            if let Some(other) = points.iter().position(|q| q.name == point.name) {
                return Err(PlanError::Spec(format!(
                    "grid points {other} and {p} both get the directory name {:?}: make their values differ in letters or digits",
                    point.name
                )));
            }
            points.push(point);
        }
        let plan = SweepPlan {
            format: PLAN_FORMAT.into(),
            version: PLAN_VERSION,
            task: match self.task.as_deref() {
                None if T::UNNAMED_PLANS => None,
                _ => Some(T::NAME.to_string()),
            },
            name: self.name.clone(),
            seed: self.seed,
            runs_per_point: self.runs,
            preset: self.preset.clone(),
            report: self.report.clone(),
            axes,
            tests,
            points,
        };
        plan.check_report(task)
            .map_err(|e| PlanError::Spec(e.message))?;
        plan.check_columns(task)
            .map_err(|e| PlanError::Spec(e.message))?;
        Ok(plan)
    }

    /// `[set]` as dotted keys; the run seed is not a key to set.
    fn fixed_keys<E: std::error::Error>(
        &self,
        seed_key: &str,
    ) -> Result<Vec<KeyValue>, PlanError<E>> {
        let fixed = flatten(&self.set);
        if fixed.iter().any(|(key, _)| key == seed_key) {
            return Err(PlanError::Spec(format!(
                "set.{seed_key}: every run's seed derives from the spec's `seed` (the master seed), its grid point and its run number"
            )));
        }
        Ok(fixed)
    }

    /// The grid's axes, sorted by key, with their values.
    #[allow(clippy::type_complexity)]
    fn axes<E: std::error::Error>(
        &self,
        seed_key: &str,
    ) -> Result<(Vec<Axis>, Vec<Vec<toml::Value>>), PlanError<E>> {
        let spec = |m: String| PlanError::Spec(m);
        let mut flat_grid = flatten(&self.grid);
        flat_grid.sort_by(|a, b| a.0.cmp(&b.0));
        let mut axes = Vec::new();
        let mut axis_values = Vec::new();
        for (key, value) in flat_grid {
            if key == seed_key {
                return Err(spec(format!(
                    "grid.{seed_key}: seeds are not swept; `runs` gives each grid point that many seeds, derived from the spec's `seed`"
                )));
            }
            let toml::Value::Array(values) = value else {
                return Err(spec(format!(
                    "grid.{key}: expected a list of values, e.g. [1, 2]"
                )));
            };
            if values.is_empty() {
                return Err(spec(format!(
                    "grid.{key} = []: expected at least one value"
                )));
            }
            let labels = values
                .iter()
                .map(|v| {
                    label(v).ok_or_else(|| {
                        spec(format!(
                            "grid.{key}: {v} is not a number, string or boolean"
                        ))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            if let Some((_, dup)) = labels
                .iter()
                .enumerate()
                .find(|(i, l)| labels[..*i].contains(l))
            {
                return Err(PlanError::DuplicateValue {
                    key,
                    label: dup.clone(),
                });
            }
            axes.push(Axis { key, labels });
            axis_values.push(values);
        }
        Ok((axes, axis_values))
    }
}

/// Grid point `p`: its coordinates (the last axis varying fastest), name and configuration.
fn point<T: Task>(
    task: &T,
    p: usize,
    axes: &[Axis],
    axis_values: &[Vec<toml::Value>],
    fixed: &[KeyValue],
    base: &T::Config,
    spec_dir: &Path,
) -> Result<Point, PlanError<T::Error>> {
    let mut rest = p;
    let mut coordinates = vec![0; axes.len()];
    for (a, axis) in axes.iter().enumerate().rev() {
        coordinates[a] = rest % axis.labels.len();
        rest /= axis.labels.len();
    }
    // Fixed and swept keys together, so that a pseudo-key cannot silently undo either.
    let keys: Vec<KeyValue> = fixed
        .iter()
        .cloned()
        .chain(
            axes.iter()
                .zip(&coordinates)
                .enumerate()
                .map(|(a, (axis, &c))| (axis.key.clone(), axis_values[a][c].clone())),
        )
        .collect();
    let invalid = |message: String| PlanError::<T::Error>::InvalidPoint {
        point: p,
        section: "grid",
        shown: shown(&keys),
        message,
    };
    let mut config = task.with_keys(base, &keys).map_err(|e| match e {
        KeyError::Overridden(message) => invalid(message),
        other => PlanError::Spec(in_section(&other, "grid", &shown(&keys))),
    })?;
    task.validate(&config).map_err(|e| invalid(e.message))?;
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
        return Err(PlanError::Spec(format!(
            "grid point {name:?}: its directory name is longer than {MAX_NAME} bytes; sweep fewer keys or shorter values"
        )));
    }
    task.resolve(&mut config, spec_dir)
        .map_err(|e| PlanError::Resolve {
            point: p,
            name: name.clone(),
            source: Box::new(e),
        })?;
    Ok(Point {
        name,
        coordinates,
        config: task.config_to_toml(&config),
    })
}

/// A key error as part of the spec's section `section` (`set` or `grid`).
fn in_section(e: &KeyError, section: &str, shown: &str) -> String {
    match e {
        KeyError::Type(message) => format!("{section}: {message}"),
        KeyError::Overridden(message) => format!("{section} ({shown}): {message}"),
        KeyError::Key(message) => format!("{section}.{message}"),
    }
}

/// Why a dotted key could not be laid over a table ([`set_key`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum KeyPathError {
    /// The table has no section of this name on the key's path.
    NoSection(String),
    /// The section has no such key.
    NoKey,
}

/// Sets the dotted `key` of `table`, which must already hold it: a configuration's keys are
/// its own, and a new one is a typo. TOML tells 1 from 1.0; an integer given for a float key
/// means the float.
pub fn set_key(
    table: &mut toml::Table,
    key: &str,
    value: &toml::Value,
) -> Result<(), KeyPathError> {
    let parts: Vec<&str> = key.split('.').collect();
    let (leaf, sections) = parts.split_last().expect("split yields one part");
    let mut node = table;
    for part in sections {
        node = match node.get_mut(*part) {
            Some(toml::Value::Table(t)) => t,
            _ => return Err(KeyPathError::NoSection(part.to_string())),
        };
    }
    let value = match (node.get(*leaf), value) {
        (None, _) => return Err(KeyPathError::NoKey),
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(*i as f64),
        _ => value.clone(),
    };
    node.insert((*leaf).to_string(), value);
    Ok(())
}

/// A table's keys as dotted paths (`learning.alpha`) with their values, in the table's order.
pub fn flatten(table: &toml::Table) -> Vec<KeyValue> {
    fn walk(prefix: &str, table: &toml::Table, out: &mut Vec<KeyValue>) {
        for (key, value) in table {
            let path = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            match value {
                toml::Value::Table(inner) => walk(&path, inner, out),
                other => out.push((path, other.clone())),
            }
        }
    }
    let mut out = Vec::new();
    walk("", table, &mut out);
    out
}

/// `key = value, ...`, for error messages.
fn shown(keys: &[KeyValue]) -> String {
    keys.iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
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
