//! Merging: gathering a sweep's finished runs into `runs.csv` (one row per run), `summary.csv`
//! and `summary.md` (one row per grid point, mean and sd over its runs) and `plots/`. The
//! columns: the task's training metrics, then each test's rows and their mean.
//!
//! Invariants: the merged files depend only on the finished runs' `result.json`, never on which
//! process, shard or thread count produced them; missing runs are listed, not guessed — the
//! summaries hold the finished runs only. A run whose training finished but whose tests did not
//! (its committed form, [`Task::is_trained`]) is tested first, under its claim, so that a
//! directory of trained programs merges by itself. What a report adds over a sweep (the paper's
//! tables, figures and claims) is written by the layer that registered it, on top of [`merge`].

use crate::claim::{Attempt, DEFAULT_LEASE, Holder, try_claim};
use crate::error::Error;
use crate::plots::{MetricTable, sweep_plots};
use crate::run::{execute, finished_result};
use crate::select::ranges;
use crate::status::{RunState, status};
use crate::task::{Column, Control, Metric, RunResult, SweepPlan, Task};
use gnprl_stats::MeanSd;
use std::fmt::Write as _;
use std::path::Path;

/// The merged sweep.
#[derive(Clone, Debug)]
pub struct Merged<T: Task> {
    pub plan: SweepPlan<T>,
    /// The finished runs' results, by index.
    pub results: Vec<(usize, RunResult<T>)>,
    /// Runs without a result (missing, partial, running or failed), by index.
    pub missing: Vec<usize>,
    pub failed: Vec<(usize, String)>,
}

impl<T: Task> Merged<T> {
    pub fn complete(&self) -> bool {
        self.missing.is_empty()
    }
}

/// Every metric of a plan: the task's training metrics, then each test's rows and their mean.
fn metrics<T: Task>(task: &T, plan: &SweepPlan<T>) -> Vec<Metric<T>> {
    let mut list = task.training_metrics();
    for test in &plan.tests {
        let name = task.test_name(test);
        let (count, letter) = task.rows_of(test);
        let values = {
            let name = name.clone();
            move |r: &RunResult<T>| -> Vec<f64> { r.rows(&name).iter().map(T::row_value).collect() }
        };
        for i in 0..count {
            let values = values.clone();
            list.push(Metric {
                name: format!("{name}_{letter}{i}"),
                read: Box::new(move |r| values(r).get(i).copied().unwrap_or(f64::NAN)),
            });
        }
        list.push(Metric {
            name: format!("{name}_mean"),
            read: Box::new(move |r| mean(&values(r))),
        });
    }
    list
}

/// The mean (`gnprl_stats::MeanSd`), NaN for no value.
fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        f64::NAN
    } else {
        gnprl_stats::MeanSd::of(values.iter().copied()).mean
    }
}

/// The headline metrics of tables and plots: the first training metric, then each test's mean.
fn headline<T: Task>(task: &T, plan: &SweepPlan<T>, metrics: &[Metric<T>]) -> Vec<String> {
    metrics
        .first()
        .map(|m| m.name.clone())
        .into_iter()
        .chain(
            plan.tests
                .iter()
                .map(|t| format!("{}_mean", task.test_name(t))),
        )
        .collect()
}

/// Gathers the finished runs of the sweep in `dir` and writes `runs.csv`, `summary.csv`,
/// `summary.md` and the plots. Missing runs are listed, not guessed.
pub fn merge<T: Task>(task: &T, dir: &Path) -> Result<Merged<T>, T::Error> {
    let (plan, states) = status(task, dir, DEFAULT_LEASE)?;
    let mut results = Vec::new();
    let mut missing = Vec::new();
    let mut failed = Vec::new();
    let me = Holder::this_worker();
    for (i, state) in states.iter().enumerate() {
        match state {
            RunState::Trained => match test_trained(task, &plan, dir, i, &me) {
                Ok(Some(result)) => results.push((i, result)),
                Ok(None) => missing.push(i),
                Err(e) => {
                    failed.push((i, e.to_string()));
                    missing.push(i);
                }
            },
            RunState::Done => match plan
                .job(task, dir, i)
                .and_then(|job| finished_result(task, &job, &plan.tests))
            {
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
    let merged = Merged {
        plan,
        results,
        missing,
        failed,
    };
    write_merged(task, dir, &merged)?;
    Ok(merged)
}

/// Tests a run whose training finished, under its claim (`None` if another worker holds it).
fn test_trained<T: Task>(
    task: &T,
    plan: &SweepPlan<T>,
    dir: &Path,
    index: usize,
    me: &Holder,
) -> Result<Option<RunResult<T>>, T::Error> {
    let job = plan.job(task, dir, index)?;
    let claim = match try_claim(&job.dir, me, DEFAULT_LEASE)
        .map_err(|e| Error::from(gnprl_io::IoError::new(&job.dir, e)))?
    {
        Attempt::Claimed { claim, .. } => claim,
        Attempt::Held(_) => return Ok(None),
    };
    let control = Control {
        stop: None,
        on_generation: &|| {},
    };
    let outcome = execute(task, &job, &plan.tests, &control);
    claim.release();
    outcome.map(|(result, _)| Some(result))
}

/// Per point and metric: (finished runs, mean ± sd over them).
type Stats = Vec<Vec<(usize, MeanSd)>>;

fn write_merged<T: Task>(task: &T, dir: &Path, merged: &Merged<T>) -> Result<(), Error> {
    let plan = &merged.plan;
    let metrics = metrics(task, plan);
    let columns = task.run_columns(&merged.results);
    gnprl_io::write_atomic(
        &dir.join("runs.csv"),
        runs_csv(merged, &columns, &metrics).as_bytes(),
    )?;
    let stats: Stats = (0..plan.points.len())
        .map(|p| {
            let runs: Vec<&RunResult<T>> = merged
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
    gnprl_io::write_atomic(
        &dir.join("summary.csv"),
        summary_csv(plan, &metrics, &stats).as_bytes(),
    )?;
    let headline = headline(task, plan, &metrics);
    gnprl_io::write_atomic(
        &dir.join("summary.md"),
        summary_md(merged, &metrics, &headline, &stats).as_bytes(),
    )?;
    sweep_plots(
        &dir.join("plots"),
        plan,
        &metric_table(&metrics, &headline, &stats),
    )
}

fn axis_header<T: Task>(plan: &SweepPlan<T>) -> String {
    plan.axes.iter().map(|a| format!("{},", a.key)).collect()
}

/// `runs.csv`: a row per finished run; the task's text columns after its seed.
fn runs_csv<T: Task>(merged: &Merged<T>, columns: &[Column<T>], metrics: &[Metric<T>]) -> String {
    let plan = &merged.plan;
    let mut csv = format!("index,point,{}run,seed", axis_header(plan));
    for c in columns {
        let _ = write!(csv, ",{}", c.name);
    }
    for m in metrics {
        let _ = write!(csv, ",{}", m.name);
    }
    csv.push('\n');
    for (index, result) in &merged.results {
        let point = &plan.points[index % plan.points.len()];
        let _ = write!(csv, "{index},{}", csv_field(&point.name));
        for (axis, &c) in plan.axes.iter().zip(&point.coordinates) {
            let _ = write!(csv, ",{}", csv_field(&axis.labels[c]));
        }
        let _ = write!(csv, ",{},{}", result.run, result.seed);
        for c in columns {
            let _ = write!(csv, ",{}", csv_field(&(c.read)(result)));
        }
        for m in metrics {
            let _ = write!(csv, ",{}", (m.read)(result));
        }
        csv.push('\n');
    }
    csv
}

fn summary_csv<T: Task>(plan: &SweepPlan<T>, metrics: &[Metric<T>], stats: &Stats) -> String {
    let mut csv = format!("point,{}runs", axis_header(plan));
    for m in metrics {
        let _ = write!(csv, ",{0}_mean,{0}_sd", m.name);
    }
    csv.push('\n');
    for (p, point) in plan.points.iter().enumerate() {
        let _ = write!(csv, "{}", csv_field(&point.name));
        for (axis, &c) in plan.axes.iter().zip(&point.coordinates) {
            let _ = write!(csv, ",{}", csv_field(&axis.labels[c]));
        }
        let runs = stats[p].first().map_or(0, |s| s.0);
        let _ = write!(csv, ",{runs}");
        for (n, s) in &stats[p] {
            if *n == 0 {
                csv.push_str(",,");
            } else {
                let _ = write!(csv, ",{},{}", s.mean, s.sd);
            }
        }
        csv.push('\n');
    }
    csv
}

fn summary_md<T: Task>(
    merged: &Merged<T>,
    metrics: &[Metric<T>],
    headline: &[String],
    stats: &Stats,
) -> String {
    let plan = &merged.plan;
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
    for name in headline {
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
        for name in headline {
            let (n, s) = &stats[p][metric_index(metrics, name)];
            if *n == 0 {
                line.push_str(" – |");
            } else {
                let _ = write!(line, " {:.3} ± {:.3} |", s.mean, s.sd);
            }
        }
        let _ = writeln!(md, "{line}");
    }
    md.push_str("\nEvery metric of every run: runs.csv; per point with spreads: summary.csv.\n");
    md
}

fn metric_index<T: Task>(metrics: &[Metric<T>], name: &str) -> usize {
    metrics
        .iter()
        .position(|m| m.name == name)
        .expect("a headline metric is a metric")
}

fn metric_table<T: Task>(metrics: &[Metric<T>], headline: &[String], stats: &Stats) -> MetricTable {
    let values = headline
        .iter()
        .map(|name| {
            let m = metric_index(metrics, name);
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
