//! A sweep's plots: each headline metric against each swept key, drawn from the merged means.

use crate::error::Error;
use crate::task::{SweepPlan, Task};
use gnprl_plot::{LineChart, Series};
use gnprl_stats::MeanSd;
use std::path::Path;

/// The headline metrics per point, for the plots: `[metric][point] = (runs, mean ± sd)`.
pub(crate) struct MetricTable {
    pub names: Vec<String>,
    pub values: Vec<Vec<(usize, MeanSd)>>,
}

const CHART_SIZE: (u32, u32) = (900, 600);

/// A sweep's plots: each headline metric against each swept key, one line per combination of the
/// other keys' values, shaded ± sd over runs. Numeric values are placed by value, others (like
/// `adaptive` or arena names) evenly in the plan's order. Written as `<metric>-vs-<key>.{svg,png}`.
pub fn sweep_plots<T: Task>(
    out: &Path,
    plan: &SweepPlan<T>,
    table: &MetricTable,
) -> Result<(), Error> {
    for (axis_index, axis) in plan.axes.iter().enumerate() {
        let numeric: Option<Vec<f64>> = axis.labels.iter().map(|l| l.parse().ok()).collect();
        let categorical = numeric.is_none();
        let xs = numeric.unwrap_or_else(|| (0..axis.labels.len()).map(|i| i as f64).collect());
        // Points that differ only on this axis form one line.
        let mut lines: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
        for (p, point) in plan.points.iter().enumerate() {
            let others: Vec<usize> = point
                .coordinates
                .iter()
                .enumerate()
                .filter(|&(a, _)| a != axis_index)
                .map(|(_, &c)| c)
                .collect();
            match lines.iter_mut().find(|(key, _)| *key == others) {
                Some((_, members)) => members.push(p),
                None => lines.push((others, vec![p])),
            }
        }
        for (metric_index, metric) in table.names.iter().enumerate() {
            let values = &table.values[metric_index];
            let mut series = Vec::new();
            let mut band = Vec::new();
            for (others, members) in &lines {
                let name = plan
                    .axes
                    .iter()
                    .enumerate()
                    .filter(|&(a, _)| a != axis_index)
                    .zip(others)
                    .map(|((_, other), &c)| format!("{}={}", other.key, other.labels[c]))
                    .collect::<Vec<_>>()
                    .join(", ");
                let mut points: Vec<(f64, f64, f64)> = members
                    .iter()
                    .filter(|&&p| values[p].0 > 0)
                    .map(|&p| {
                        let x = xs[plan.points[p].coordinates[axis_index]];
                        (x, values[p].1.mean, values[p].1.sd)
                    })
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                series.push(Series {
                    name: if name.is_empty() {
                        metric.clone()
                    } else {
                        name
                    },
                    points: points.iter().map(|&(x, y, _)| (x, y)).collect(),
                });
                band.push(Series {
                    name: String::new(),
                    points: points.iter().map(|&(x, _, sd)| (x, sd)).collect(),
                });
            }
            let x_label = if categorical {
                format!("{} ({})", axis.key, axis.labels.join(", "))
            } else {
                axis.key.clone()
            };
            // A partial merge has fewer runs at some points than the plan asks for.
            let counts = values.iter().map(|v| v.0).filter(|&n| n > 0);
            let (low, high) = counts.fold((usize::MAX, 0), |(l, h), n| (l.min(n), h.max(n)));
            let runs = if low >= high {
                high.to_string()
            } else {
                format!("{low}-{high}")
            };
            let chart = LineChart {
                title: format!("{metric} against {} (mean ± sd over {runs} runs)", axis.key),
                x_label,
                y_label: metric.clone(),
                series,
                y_range: None,
                vertical_markers: Vec::new(),
                band,
            };
            let stem = format!("{metric}-vs-{}", axis.key.replace(['/', '\\'], "_"));
            for ext in ["svg", "png"] {
                gnprl_plot::line_chart(&out.join(format!("{stem}.{ext}")), &chart, CHART_SIZE)?;
            }
        }
    }
    Ok(())
}
