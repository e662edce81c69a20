//! The claims beyond the paper: that GNP-RL keeps more of its reward than SGNP in arenas no
//! training saw (Simulation III), and the adaptive configuration's goals.

use super::paper::{Spec, draft, kept_share, others, pairs, row_values};
use super::{Draft, Group, SGNP};
use crate::config::Subnodes;
use crate::faults::FaultOrder;
use crate::paper::study::{Measure, TRAINING};
use crate::paper::summary::ExperimentSummary;
use crate::scenario::{Scenario, TestMode, faulty_label};

/// Per run, the mean fault-free reward over the unseen arenas as a share of the training
/// arena's (Sarsa on).
pub(crate) fn kept_in_unseen(s: &ExperimentSummary, m: Subnodes) -> Vec<f64> {
    let clean = Measure::new(TRAINING, "clean", FaultOrder::Paper, TestMode::Learning, 0);
    let home = s.values(m, &clean).to_vec();
    let away = s.unseen_mean(m, &clean);
    home.iter()
        .zip(&away)
        .map(|(&h, &a)| kept_share(h, a))
        .collect()
}

pub(super) fn unseen_claim(s: &ExperimentSummary) -> Draft {
    draft(
        s,
        Spec {
            id: "unseen-arenas-keep-reward".into(),
            statement: format!(
                "GNP-RL (2-5 subnodes, pooled) keeps more of its training-arena reward in unseen arenas than SGNP (no fault; {})",
                s.unseen.join(", ")
            ),
            statistic:
                "fault-free reward in the unseen arenas (their mean) / in the training arena".into(),
            paper: "beyond the paper (its subject, environment change, is not tested there)".into(),
            higher: &Subnodes::PAPER[1..],
            lower: &[SGNP],
            values: &|m| kept_in_unseen(s, m),
            cells: pairs(
                s,
                &others(SGNP)
                    .into_iter()
                    .map(|m| (m, SGNP, ", share kept".to_string()))
                    .collect::<Vec<_>>(),
                &|m| kept_in_unseen(s, m),
            ),
            each_lower: false,
        },
    )
}

/// The adaptive configuration against the best fixed one (by mean) in a table row: with faults
/// it must beat it, with none come within `tolerance` of it (its runs scaled by `1 − tolerance`).
fn adaptive_goal(
    s: &ExperimentSummary,
    test: &str,
    sim: &Scenario,
    row: usize,
    tolerance: f64,
) -> Draft {
    let best = Subnodes::PAPER
        .into_iter()
        .filter(|&m| s.config(m).is_some())
        .max_by(|&a, &b| {
            let mean = |m| {
                let v = row_values(s, m, test, FaultOrder::Paper, row);
                v.iter().sum::<f64>() / v.len().max(1) as f64
            };
            mean(a).total_cmp(&mean(b))
        });
    let situation = faulty_label(row).to_lowercase();
    let lower_label = match best {
        Some(b) if tolerance > 0.0 => {
            format!("{:.0}% of {}", (1.0 - tolerance) * 100.0, b.column_name())
        }
        Some(b) => b.column_name(),
        None => "the best fixed number of subnodes".into(),
    };
    let adaptive = row_values(s, Subnodes::Adaptive, test, FaultOrder::Paper, row);
    let groups = best.filter(|_| !adaptive.is_empty()).map(|b| {
        let lower: Vec<f64> = row_values(s, b, test, FaultOrder::Paper, row)
            .iter()
            .map(|v| v * (1.0 - tolerance))
            .collect();
        (
            Group {
                label: Subnodes::Adaptive.column_name(),
                members: vec![(Subnodes::Adaptive, adaptive.clone())],
            },
            Group {
                label: lower_label.clone(),
                members: vec![(b, lower)],
            },
        )
    });
    let cells = groups.as_ref().map(|(h, l)| {
        vec![(
            format!("{} > {}, {situation}", h.label, l.label),
            Subnodes::Adaptive,
            l.members[0].0,
            h.members[0].1.clone(),
            l.members[0].1.clone(),
        )]
    });
    Draft {
        id: format!("adaptive-{test}-{row}-faults"),
        statement: if tolerance > 0.0 {
            format!(
                "GNP-RL adaptive is within {:.0}% of the best fixed number of subnodes with {situation} ({})",
                tolerance * 100.0,
                sim.title()
            )
        } else {
            format!(
                "GNP-RL adaptive beats the best fixed number of subnodes with {situation} ({})",
                sim.title()
            )
        },
        statistic: format!("reward with {situation} (row {row})"),
        paper: "goal beyond the paper".into(),
        groups,
        labels: (Subnodes::Adaptive.column_name(), lower_label),
        cells,
        each_lower: false,
        beyond_paper: true,
    }
}

pub(super) fn adaptive_goals(s: &ExperimentSummary) -> Vec<Draft> {
    let mut out = Vec::new();
    for (test, sim) in [("sim1", Scenario::Sim1), ("sim2", Scenario::Sim2)] {
        out.push(adaptive_goal(s, test, &sim, 0, 0.10));
        out.push(adaptive_goal(s, test, &sim, 4, 0.0));
        out.push(adaptive_goal(s, test, &sim, 5, 0.0));
    }
    out
}
