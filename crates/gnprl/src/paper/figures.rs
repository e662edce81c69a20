//! The reproduction's figures (paper Figs. 8-10), the study's (the mechanism, the unseen arenas)
//! and every claim's effect size with its interval (`claims`), as SVG and PNG.
//!
//! Only turns the summary's numbers ([`super::summary`]) into [`gnprl_plot`] charts.

use super::claims::{Claim, NO_EFFECT_BAND, Verdict};
use super::csv::{moving_average, windows};
use super::reproduce::Reproduction;
use super::study::{Measure, TRAINING};
use super::summary::{ConfigSummary, ExperimentSummary};
use crate::error::Result;
use crate::faults::{FaultOrder, PAPER_FAULT_ORDER};
use crate::scenario::TestMode;
use crate::trajectory::svg_and_png;
use gnprl_plot::{Interval, IntervalChart, IntervalSeries, LineChart, Series};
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

/// Simulation III: the fault-free reward in the training arena and each unseen arena, per
/// configuration, with the 95 % bootstrap interval of its mean (arenas are categories, not an
/// axis: nothing joins them).
fn unseen_figure(summary: &ExperimentSummary) -> IntervalChart {
    let places: Vec<&str> = std::iter::once(TRAINING)
        .chain(summary.unseen.iter().map(String::as_str))
        .collect();
    let names: Vec<String> = std::iter::once(format!("{} (training)", summary.arena))
        .chain(summary.unseen.iter().cloned())
        .collect();
    IntervalChart {
        title: format!(
            "Simulation III — fault-free reward per arena ({} runs, 95 % intervals)",
            summary.runs
        ),
        x_label: "mean reward".into(),
        categories: names,
        series: summary
            .configs
            .iter()
            .map(|c| IntervalSeries {
                name: c.subnodes.column_name(),
                points: places
                    .iter()
                    .map(|place| {
                        let measure =
                            Measure::new(place, "clean", FaultOrder::Paper, TestMode::Learning, 0);
                        summary.cell(c.subnodes, &measure).map(|cell| Interval {
                            value: cell.mean,
                            low: cell.ci.0,
                            high: cell.ci.1,
                        })
                    })
                    .collect(),
            })
            .collect(),
        x_range: None,
        reference_lines: Vec::new(),
        band: None,
        dodge: true,
    }
}

/// Every tested claim's A12 with its 95 % interval, one colour per verdict, over the band of
/// no meaningful effect.
fn claims_figure(claims: &[Claim], runs: u32) -> IntervalChart {
    let shown: Vec<&Claim> = claims.iter().filter(|c| c.test.is_some()).collect();
    let verdicts = [
        Verdict::Supported,
        Verdict::Contradicted,
        Verdict::NoMeaningfulEffect,
        Verdict::Inconclusive,
    ];
    IntervalChart {
        title: format!(
            "The claims: A12 of the paper's direction, 95 % bootstrap interval ({runs} runs per configuration)"
        ),
        x_label: "A12 (> 0.5: the runs point the paper's way)".into(),
        categories: shown
            .iter()
            .map(|c| format!("{}: {}", c.family, c.statement))
            .collect(),
        series: verdicts
            .iter()
            .map(|&v| IntervalSeries {
                name: v.word().to_string(),
                points: shown
                    .iter()
                    .map(|c| {
                        let t = c.test.as_ref().filter(|_| c.verdict == v)?;
                        Some(Interval {
                            value: t.a12,
                            low: t.a12_ci.0,
                            high: t.a12_ci.1,
                        })
                    })
                    .collect(),
            })
            .collect(),
        x_range: Some((0.0, 1.0)),
        reference_lines: vec![(0.5, "no difference".into())],
        band: Some((
            NO_EFFECT_BAND.0,
            NO_EFFECT_BAND.1,
            format!(
                "no meaningful effect ({:.2} to {:.2})",
                NO_EFFECT_BAND.0, NO_EFFECT_BAND.1
            ),
        )),
        dodge: false,
    }
}

/// Writes the study's figures: `mechanism.{svg,png}`, `unseen.{svg,png}` (when there are unseen
/// arenas) and `claims.{svg,png}` (when a claim was tested).
pub(super) fn write_study_figures(
    out: &Path,
    summary: &ExperimentSummary,
    claims: &[Claim],
) -> Result<()> {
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
            Ok(gnprl_plot::interval_chart(p, &chart, (1000, 800))?)
        })?;
    }
    // Drawn when a claim was tested (with some configurations left out, none may be).
    let chart = claims_figure(claims, summary.runs);
    if !chart.categories.is_empty() {
        let height = 120 + 34 * chart.categories.len() as u32;
        svg_and_png(out, "claims", |p| {
            Ok(gnprl_plot::interval_chart(p, &chart, (1400, height))?)
        })?;
    }
    Ok(())
}
