//! The experiment's figures (paper Figs. 8-10) and the trajectory picture, as SVG and PNG.
//!
//! Only turns numbers into [`gnprl_plot`] charts; the numbers come from [`crate::report`] (the
//! experiment's figures) and [`crate::sweep`] (a sweep's plots).

use crate::error::Result;
use crate::report::{ConfigSummary, ExperimentSummary, config_name, moving_average, windows};
use crate::reproduce::Plan;
use crate::scenario::EpisodeRecord;
use crate::wall::PAPER_FAULT_ORDER;
use gnprl_plot::{ArenaPicture, LineChart, Series};
use khepera::Arena;
use std::path::Path;

const CHART_SIZE: (u32, u32) = (900, 600);
const PANEL_SIZE: (u32, u32) = (1500, 900);

fn both(out: &Path, stem: &str, draw: impl Fn(&Path) -> Result<()>) -> Result<()> {
    for ext in ["svg", "png"] {
        draw(&out.join(format!("{stem}.{ext}")))?;
    }
    Ok(())
}

fn fig8(summary: &ExperimentSummary) -> LineChart {
    let series = summary
        .configs
        .iter()
        .map(|c| Series {
            name: format!("{} ({:.3})", config_name(c.subnodes), c.final_best.mean),
            points: c
                .best_per_generation
                .iter()
                .enumerate()
                .map(|(g, v)| (g as f64, v.mean))
                .collect(),
        })
        .collect();
    let band = summary
        .configs
        .iter()
        .map(|c| Series {
            name: config_name(c.subnodes),
            points: c
                .best_per_generation
                .iter()
                .enumerate()
                .map(|(g, v)| (g as f64, v.sd))
                .collect(),
        })
        .collect();
    LineChart {
        title: format!("Fig. 8 — best fitness in training ({} runs)", summary.runs),
        x_label: "generation".into(),
        y_label: "best fitness".into(),
        series,
        y_range: None,
        vertical_markers: Vec::new(),
        band,
    }
}

fn reward_panel(
    c: &ConfigSummary,
    curve: &[f64],
    window: usize,
    markers: Vec<(f64, String)>,
) -> LineChart {
    LineChart {
        title: config_name(c.subnodes),
        x_label: "step".into(),
        y_label: format!("reward (moving average of {window})"),
        series: vec![Series {
            name: config_name(c.subnodes),
            points: moving_average(curve, window)
                .into_iter()
                .enumerate()
                .map(|(s, v)| ((s + 1) as f64, v))
                .collect(),
        }],
        y_range: None,
        vertical_markers: markers,
        band: Vec::new(),
    }
}

/// Writes fig8, fig9 and fig10 as SVG and PNG.
pub fn write_figures(out: &Path, plan: &Plan, summary: &ExperimentSummary) -> Result<()> {
    let chart = fig8(summary);
    both(out, "fig8", |p| {
        Ok(gnprl_plot::line_chart(p, &chart, CHART_SIZE)?)
    })?;

    let (w9, w10) = windows(plan);
    let segment = plan.config.test.sim1_segment;
    let sim1_markers: Vec<(f64, String)> = PAPER_FAULT_ORDER
        .iter()
        .enumerate()
        .map(|(i, s)| (f64::from(segment * (i as u32 + 1)), format!("sensor {s}")))
        .collect();
    let panels9: Vec<LineChart> = summary
        .configs
        .iter()
        .map(|c| reward_panel(c, &c.sim1_curve, w9, sim1_markers.clone()))
        .collect();
    let title9 = format!(
        "Fig. 9 — Simulation I, a sensor fails every {segment} steps ({} runs)",
        summary.runs
    );
    both(out, "fig9", |p| {
        Ok(gnprl_plot::panels(p, &title9, &panels9, 3, PANEL_SIZE)?)
    })?;

    let at = plan.config.test.sim2_fault_at;
    let panels10: Vec<LineChart> = summary
        .configs
        .iter()
        .map(|c| {
            reward_panel(
                c,
                &c.sim2_k5_curve,
                w10,
                vec![(f64::from(at), "5 sensors fail".into())],
            )
        })
        .collect();
    let title10 = format!(
        "Fig. 10 — Simulation II, 5 sensors fail at step {} ({} runs)",
        at + 1,
        summary.runs
    );
    both(out, "fig10", |p| {
        Ok(gnprl_plot::panels(p, &title10, &panels10, 3, PANEL_SIZE)?)
    })?;
    Ok(())
}

/// The path of an episode in its arena, with the points where sensors failed marked.
pub fn trajectory(path: &Path, arena: &Arena, episode: &EpisodeRecord, title: &str) -> Result<()> {
    let trajectory: Vec<[f64; 2]> = std::iter::once([arena.start().x, arena.start().y])
        .chain(episode.trace.iter().map(|t| [t.pose.x, t.pose.y]))
        .collect();
    let mut markers = Vec::new();
    for pair in episode.trace.windows(2) {
        if pair[1].faults != pair[0].faults {
            let new = pair[1].faults.bits() & !pair[0].faults.bits();
            let names: Vec<String> = khepera::SensorSet::from_bits(new)
                .iter()
                .map(|s| s.to_string())
                .collect();
            markers.push((
                [pair[1].pose.x, pair[1].pose.y],
                format!(
                    "step {}: sensor {} fails",
                    pair[1].step + 1,
                    names.join("+")
                ),
            ));
        }
    }
    if let Some(first) = episode.trace.first().filter(|t| !t.faults.is_empty()) {
        markers.insert(
            0,
            (
                [arena.start().x, arena.start().y],
                format!("faulty from the start: {}", first.faults),
            ),
        );
    }
    let picture = ArenaPicture {
        arena,
        title: title.to_string(),
        trajectory,
        markers,
        robot: episode.trace.last().map(|t| t.pose),
        rays: Vec::new(),
    };
    Ok(gnprl_plot::arena(path, &picture, (800, 800))?)
}

/// A sweep's plots: each headline metric against each swept key, one line per combination of the
/// other keys' values, shaded ± sd over runs. Numeric values are placed by value, others (like
/// `adaptive` or arena names) evenly in the plan's order. Written as `<metric>-vs-<key>.{svg,png}`.
pub fn sweep_plots(
    out: &Path,
    plan: &crate::sweep::SweepPlan,
    table: &crate::sweep::MetricTable,
) -> Result<()> {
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
            both(out, &stem, |path| {
                Ok(gnprl_plot::line_chart(path, &chart, CHART_SIZE)?)
            })?;
        }
    }
    Ok(())
}
