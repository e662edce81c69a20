//! The experiment's figures (paper Figs. 8-10) and the trajectory picture, as SVG and PNG.
//!
//! Only turns numbers into [`gnprl_plot`] charts; the numbers come from [`crate::report`].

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
