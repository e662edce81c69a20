//! The study's sections of `report.md`: Simulation III, the mechanism, the ablation.

use super::{claims_table, mean_sd};
use crate::config::Subnodes;
use crate::faults::FaultOrder;
use crate::paper::claims::{Claim, kept_in_unseen};
use crate::paper::study::{Measure, TRAINING};
use crate::paper::summary::ExperimentSummary;
use crate::scenario::TestMode;
use std::fmt::Write as _;

pub(super) fn unseen(s: &mut String, summary: &ExperimentSummary, claims: &[&Claim]) {
    if summary.unseen.is_empty() {
        return;
    }
    let clean =
        |arena: &str| Measure::new(arena, "clean", FaultOrder::Paper, TestMode::Learning, 0);
    let _ = writeln!(
        s,
        "## Simulation III: arenas no training saw\n\nEvery run's best program, Sarsa on, in the built-in and generated arenas below (their files and pictures in `arenas/`): a fault-free episode of the training length, and Simulation I in the paper's and the matched order. Mean ± sd over runs; \"kept\" is the fault-free reward in the unseen arenas (their mean) as a share of the training arena's, per run.\n"
    );
    let _ = write!(s, "| Configuration | {} |", summary.arena);
    for a in &summary.unseen {
        let _ = write!(s, " {a} |");
    }
    s.push_str(" kept | Sim I, 5 faults, paper | Sim I, 5 faults, matched |\n|---|---|");
    for _ in &summary.unseen {
        s.push_str("---|");
    }
    s.push_str("---|---|---|\n");
    for c in &summary.configs {
        let m = c.subnodes;
        let _ = write!(s, "| {} |", m.column_name());
        for a in std::iter::once(TRAINING).chain(summary.unseen.iter().map(String::as_str)) {
            let v = mean_sd(summary.values(m, &clean(a)));
            let _ = write!(s, " {:.3} ± {:.3} |", v.mean, v.sd);
        }
        let kept = mean_sd(&kept_in_unseen(summary, m));
        let _ = write!(s, " {:.0}% ± {:.0}% |", kept.mean * 100.0, kept.sd * 100.0);
        for order in [FaultOrder::Paper, FaultOrder::Matched] {
            let v = mean_sd(&summary.unseen_mean(
                m,
                &Measure::new(TRAINING, "sim1", order, TestMode::Learning, 5),
            ));
            let _ = write!(s, " {:.3} ± {:.3} |", v.mean, v.sd);
        }
        s.push('\n');
    }
    s.push('\n');
    claims_table(s, claims, summary.runs);
    s.push_str("\n![Simulation III](unseen.png)\n\n");
}

pub(super) fn mechanism(s: &mut String, summary: &ExperimentSummary) {
    let _ = writeln!(
        s,
        "## The mechanism: how a program copes (the paper's Fig. 5)\n\nSimulation I in the training arena, matched order, Sarsa on; per segment (0 to 5 faulty sensors), mean over runs of: the share of judgments that read a failed sensor; the share of node executions whose chosen subnode differs from the subnode that node chose most in the fault-free segment (recovery through alternatives: 0 for SGNP by construction); the share of steps ending with the body touching a wall. Per run and segment, in every order and mode: `mechanism.csv`.\n"
    );
    s.push_str(
        "| Configuration | measure | 0 | 1 | 2 | 3 | 4 | 5 |\n|---|---|---|---|---|---|---|---|\n",
    );
    for c in &summary.configs {
        for (name, pick) in [
            ("judgments on a failed sensor", 0),
            ("executions switched to another subnode", 1),
            ("steps touching a wall", 2),
        ] {
            let _ = write!(s, "| {} | {name} |", c.subnodes.column_name());
            for k in 0..6 {
                let cell = summary.mechanism.iter().find(|m| {
                    m.subnodes == c.subnodes
                        && m.arena == TRAINING
                        && m.order == FaultOrder::Matched
                        && m.mode == TestMode::Learning
                        && m.faulty == k
                });
                match cell {
                    Some(m) => {
                        let v = [m.faulty_reads, m.switched, m.touching][pick];
                        let _ = write!(s, " {:.0}% |", v.mean * 100.0);
                    }
                    None => s.push_str(" – |"),
                }
            }
            s.push('\n');
        }
    }
    s.push_str("\n![The mechanism](mechanism.png)\n\n");
}

/// Per run, the mean over Simulation I's rows 1-5 of a measure (faults only).
fn with_faults(
    summary: &ExperimentSummary,
    m: Subnodes,
    arena: Option<&str>,
    order: FaultOrder,
    mode: TestMode,
) -> Vec<f64> {
    let rows: Vec<Vec<f64>> = (1..=5)
        .map(|row| {
            let measure = Measure::new(arena.unwrap_or(TRAINING), "sim1", order, mode, row);
            match arena {
                Some(a) => summary
                    .values(
                        m,
                        &Measure {
                            arena: a.to_string(),
                            ..measure
                        },
                    )
                    .to_vec(),
                None => summary.unseen_mean(m, &measure),
            }
        })
        .collect();
    let runs = rows.iter().map(|r| r.len()).min().unwrap_or(0);
    (0..runs)
        .map(|r| rows.iter().map(|v| v[r]).sum::<f64>() / 5.0)
        .collect()
}

pub(super) fn ablation(s: &mut String, summary: &ExperimentSummary) {
    let _ = writeln!(
        s,
        "## What does the adapting: an ablation\n\nThe same tests with Sarsa on (as the paper), with Q frozen, and with Q frozen and ε = 0 (always the subnode of largest Q). Learning during the test is worth the first column minus the second, ε-exploration the second minus the third; the third is what the evolved alternatives do alone. Mean reward over Simulation I's faulty segments (1-5 faulty sensors), matched order, mean ± sd over runs.\n"
    );
    s.push_str("| Configuration | training arena: learning | frozen | greedy | unseen arenas: learning | frozen | greedy |\n|---|---|---|---|---|---|---|\n");
    for c in &summary.configs {
        let m = c.subnodes;
        let _ = write!(s, "| {} |", m.column_name());
        for arena in [Some(TRAINING), None] {
            if arena.is_none() && summary.unseen.is_empty() {
                s.push_str(" – | – | – |");
                continue;
            }
            for mode in TestMode::ALL {
                let v = mean_sd(&with_faults(summary, m, arena, FaultOrder::Matched, mode));
                let _ = write!(s, " {:.3} ± {:.3} |", v.mean, v.sd);
            }
        }
        s.push('\n');
    }
    s.push('\n');
}
