//! The reproduction's figures (paper Figs. 8-10), as SVG and PNG.
//!
//! Only turns the summary's numbers ([`super::summary`]) into [`gnprl_plot`] charts.

use super::csv::{moving_average, windows};
use super::reproduce::Reproduction;
use super::study::{Measure, TRAINING};
use super::summary::{ConfigSummary, ExperimentSummary};
use crate::error::Result;
use crate::faults::{FaultOrder, PAPER_FAULT_ORDER};
use crate::scenario::TestMode;
use crate::trajectory::svg_and_png;
use gnprl_plot::{LineChart, Series};
use std::path::Path;

const CHART_SIZE: (u32, u32) = (900, 600);
const PANEL_SIZE: (u32, u32) = (1500, 900);

fn fig8(summary: &ExperimentSummary) -> LineChart {
    let series = summary
        .configs
        .iter()
        .map(|c| Series {
            name: format!("{} ({:.3})", c.subnodes.column_name(), c.final_best.mean),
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
            name: c.subnodes.column_name(),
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
        title: c.subnodes.column_name(),
        x_label: "step".into(),
        y_label: format!("reward (moving average of {window})"),
        series: vec![Series {
            name: c.subnodes.column_name(),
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
pub(super) fn write_figures(
    out: &Path,
    reproduction: &Reproduction,
    summary: &ExperimentSummary,
) -> Result<()> {
    let chart = fig8(summary);
    svg_and_png(out, "fig8", |p| {
        Ok(gnprl_plot::line_chart(p, &chart, CHART_SIZE)?)
    })?;

    let (w9, w10) = windows(reproduction);
    let segment = reproduction.config.test.sim1_segment;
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
    svg_and_png(out, "fig9", |p| {
        Ok(gnprl_plot::panels(p, &title9, &panels9, 3, PANEL_SIZE)?)
    })?;

    let at = reproduction.config.test.sim2_fault_at;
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
    svg_and_png(out, "fig10", |p| {
        Ok(gnprl_plot::panels(p, &title10, &panels10, 3, PANEL_SIZE)?)
    })?;
    Ok(())
}

/// The mechanism (Simulation I, training arena, matched order, Sarsa on): three panels of a
/// share against the faulty sensors, one line per configuration.
fn mechanism_figure(summary: &ExperimentSummary) -> Vec<LineChart> {
    let panel = |title: &str, pick: usize| LineChart {
        title: title.to_string(),
        x_label: "faulty sensors".into(),
        y_label: "share of the segment (%)".into(),
        series: summary
            .configs
            .iter()
            .map(|c| Series {
                name: c.subnodes.column_name(),
                points: summary
                    .mechanism
                    .iter()
                    .filter(|m| {
                        m.subnodes == c.subnodes
                            && m.arena == TRAINING
                            && m.order == FaultOrder::Matched
                            && m.mode == TestMode::Learning
                    })
                    .map(|m| {
                        let v = [m.faulty_reads, m.switched, m.touching][pick];
                        (m.faulty as f64, v.mean * 100.0)
                    })
                    .collect(),
            })
            .collect(),
        y_range: Some((0.0, 100.0)),
        vertical_markers: Vec::new(),
        band: Vec::new(),
    };
    vec![
        panel("judgments reading a failed sensor", 0),
        panel("executions switched to another subnode", 1),
        panel("steps touching a wall", 2),
    ]
}

/// Simulation III: the fault-free reward in the training arena and each unseen arena, one line
/// per configuration.
fn unseen_figure(summary: &ExperimentSummary) -> LineChart {
    let places: Vec<&str> = std::iter::once(TRAINING)
        .chain(summary.unseen.iter().map(String::as_str))
        .collect();
    let names: Vec<&str> = std::iter::once(summary.arena.as_str())
        .chain(summary.unseen.iter().map(String::as_str))
        .collect();
    LineChart {
        title: format!(
            "Simulation III — fault-free reward in arenas no training saw ({} runs)",
            summary.runs
        ),
        x_label: format!("arena ({})", names.join(", ")),
        y_label: "mean reward".into(),
        series: summary
            .configs
            .iter()
            .map(|c| Series {
                name: c.subnodes.column_name(),
                points: places
                    .iter()
                    .enumerate()
                    .filter_map(|(i, place)| {
                        let measure =
                            Measure::new(place, "clean", FaultOrder::Paper, TestMode::Learning, 0);
                        summary
                            .cell(c.subnodes, &measure)
                            .map(|cell| (i as f64, cell.mean))
                    })
                    .collect(),
            })
            .collect(),
        y_range: None,
        vertical_markers: Vec::new(),
        band: Vec::new(),
    }
}

/// Writes the study's figures: `mechanism.{svg,png}` and `unseen.{svg,png}`.
pub(super) fn write_study_figures(out: &Path, summary: &ExperimentSummary) -> Result<()> {
    let panels = mechanism_figure(summary);
    let title = format!(
        "How programs cope — Simulation I, matched order ({} runs)",
        summary.runs
    );
    svg_and_png(out, "mechanism", |p| {
        Ok(gnprl_plot::panels(p, &title, &panels, 3, (1500, 500))?)
    })?;
    if !summary.unseen.is_empty() {
        let chart = unseen_figure(summary);
        svg_and_png(out, "unseen", |p| {
            Ok(gnprl_plot::line_chart(p, &chart, CHART_SIZE)?)
        })?;
    }
    Ok(())
}
