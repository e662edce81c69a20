//! The paper's claims in one fault order, each with its per-run statistic and groups, and the
//! table cells it speaks of (docs/MODEL.md, "The claims").
//!
//! The four claims on fault-free rows and on training read the same runs in every order; they
//! are claims of the paper order only (a claim shared by the orders is decided once).

use super::{CellValues, Draft, Group, SGNP, each_label, group_label};
use crate::config::Subnodes;
use crate::faults::FaultOrder;
use crate::paper::published::{self, PAPER_TABLE3};
use crate::paper::study::{Measure, TRAINING};
use crate::paper::summary::ExperimentSummary;
use crate::scenario::{Scenario, TestMode, faulty_label};

fn paper_list(table: &[[f64; 5]; 6], row: usize) -> String {
    Subnodes::PAPER
        .iter()
        .enumerate()
        .map(|(i, m)| format!("{} {:.3}", m.column_name(), table[row][i]))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The per-run values of a training-arena table cell.
pub(super) fn row_values(
    s: &ExperimentSummary,
    m: Subnodes,
    test: &str,
    order: FaultOrder,
    row: usize,
) -> Vec<f64> {
    s.values(m, &Measure::table(test, order, row)).to_vec()
}

pub(super) fn final_best(s: &ExperimentSummary, m: Subnodes) -> Vec<f64> {
    s.values(
        m,
        &Measure::new(TRAINING, "train", FaultOrder::Paper, TestMode::Learning, 0),
    )
    .to_vec()
}

/// Per run, `f(row 0, row k)` of Simulation I.
fn derived(
    s: &ExperimentSummary,
    m: Subnodes,
    order: FaultOrder,
    k: usize,
    f: fn(f64, f64) -> f64,
) -> Vec<f64> {
    let base = row_values(s, m, "sim1", order, 0);
    let other = row_values(s, m, "sim1", order, k);
    base.iter().zip(&other).map(|(&a, &b)| f(a, b)).collect()
}

fn drop_share(a: f64, b: f64) -> f64 {
    if a > 0.0 { (a - b) / a } else { 0.0 }
}

pub(super) fn kept_share(a: f64, b: f64) -> f64 {
    if a > 0.0 { b / a } else { 0.0 }
}

/// The cells `higher > lower` for each pair, or `None` when a configuration is missing.
pub(super) fn pairs(
    s: &ExperimentSummary,
    pairs: &[(Subnodes, Subnodes, String)],
    values: &dyn Fn(Subnodes) -> Vec<f64>,
) -> Option<Vec<CellValues>> {
    pairs
        .iter()
        .map(|(h, l, what)| {
            s.config(*h)?;
            s.config(*l)?;
            Some((
                format!("{} > {}{what}", h.column_name(), l.column_name()),
                *h,
                *l,
                values(*h),
                values(*l),
            ))
        })
        .collect()
}

pub(super) fn others(of: Subnodes) -> Vec<Subnodes> {
    Subnodes::PAPER.into_iter().filter(|&m| m != of).collect()
}

/// The mean over rows `from..=to` of a test's table, per run.
fn rows_mean(
    s: &ExperimentSummary,
    m: Subnodes,
    test: &str,
    order: FaultOrder,
    rows: std::ops::RangeInclusive<usize>,
) -> Vec<f64> {
    let columns: Vec<Vec<f64>> = rows.map(|r| row_values(s, m, test, order, r)).collect();
    let runs = columns.iter().map(Vec::len).min().unwrap_or(0);
    (0..runs)
        .map(|r| columns.iter().map(|c| c[r]).sum::<f64>() / columns.len() as f64)
        .collect()
}

/// A claim over two groups, with its statistic and cells.
pub(super) struct Spec<'a> {
    pub(super) id: String,
    pub(super) statement: String,
    pub(super) statistic: String,
    pub(super) paper: String,
    pub(super) higher: &'a [Subnodes],
    pub(super) lower: &'a [Subnodes],
    pub(super) values: &'a dyn Fn(Subnodes) -> Vec<f64>,
    pub(super) cells: Option<Vec<CellValues>>,
    /// The higher group must beat each configuration of the lower one (see [`Draft`]).
    pub(super) each_lower: bool,
}

pub(super) fn draft(s: &ExperimentSummary, spec: Spec) -> Draft {
    let labels = (
        group_label(spec.higher),
        if spec.each_lower {
            each_label(spec.lower)
        } else {
            group_label(spec.lower)
        },
    );
    let groups = Group::of(s, labels.0.clone(), spec.higher, spec.values).zip(Group::of(
        s,
        labels.1.clone(),
        spec.lower,
        spec.values,
    ));
    Draft {
        id: spec.id,
        statement: spec.statement,
        statistic: spec.statistic,
        paper: spec.paper,
        groups,
        labels,
        cells: spec.cells,
        each_lower: spec.each_lower,
        beyond_paper: false,
    }
}

/// The paper's claims in one fault order: all ten in the paper's, the six that depend on the
/// order in any other.
pub(super) fn claims(s: &ExperimentSummary, order: FaultOrder) -> Vec<Draft> {
    let o = order;
    let suffix = if o.is_paper() {
        String::new()
    } else {
        format!(", fault order {o}")
    };
    let gnprl = &Subnodes::PAPER[1..];
    let sgnp = &[SGNP][..];
    let fixed = |m: u32| Subnodes::Fixed(m);
    let mut drafts = Vec::new();
    if o.is_paper() {
        for (sim, test, table) in [
            (&Scenario::Sim1, "sim1", published::table(&Scenario::Sim1)),
            (&Scenario::Sim2, "sim2", published::table(&Scenario::Sim2)),
        ] {
            let table = table.expect("Simulation I and II are published");
            let cells = pairs(
                s,
                &others(SGNP)
                    .into_iter()
                    .map(|m| (SGNP, m, String::new()))
                    .collect::<Vec<_>>(),
                &|m| row_values(s, m, test, o, 0),
            );
            drafts.push(draft(
                s,
                Spec {
                    id: format!("sgnp-best-no-fault-{test}"),
                    statement: format!(
                        "SGNP is best with no faulty sensor: it beats each GNP-RL ({})",
                        sim.title()
                    ),
                    statistic: if test == "sim1" {
                        "reward with no faulty sensor (row 0)".into()
                    } else {
                        "reward of the fault-free first half (row 0)".into()
                    },
                    paper: paper_list(table, 0),
                    higher: sgnp,
                    lower: gnprl,
                    values: &|m| row_values(s, m, test, o, 0),
                    cells,
                    each_lower: true,
                },
            ));
        }
    }
    let pct = |table: &[[f64; 5]; 6], k: usize, f: fn(f64, f64) -> f64| {
        Subnodes::PAPER
            .iter()
            .enumerate()
            .map(|(i, m)| {
                format!(
                    "{} {:.0}%",
                    m.column_name(),
                    100.0 * f(table[0][i], table[k][i])
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    drafts.push(draft(
        s,
        Spec {
            id: "sgnp-falls-steeply".into(),
            statement: format!(
                "SGNP falls steeply after the first fault: its relative drop from 0 to 1 faulty sensor is larger than each GNP-RL's (Simulation I{suffix})"
            ),
            statistic: "relative drop from 0 to 1 faulty sensor, (row 0 − row 1) / row 0".into(),
            paper: format!("drop {}", pct(&PAPER_TABLE3, 1, drop_share)),
            higher: sgnp,
            lower: gnprl,
            values: &|m| derived(s, m, o, 1, drop_share),
            cells: pairs(
                s,
                &others(SGNP)
                    .into_iter()
                    .map(|m| (SGNP, m, ", drop".to_string()))
                    .collect::<Vec<_>>(),
                &|m| derived(s, m, o, 1, drop_share),
            ),
            each_lower: true,
        },
    ));
    for (test, sim, with) in [
        ("sim1", Scenario::Sim1, &Subnodes::PAPER[1..]),
        ("sim2", Scenario::Sim2, &Subnodes::PAPER[1..3]),
    ] {
        let table = published::table(&sim).expect("published");
        let mut list = Vec::new();
        for &m in with {
            for row in 1..=5 {
                list.push((m, SGNP, row));
            }
        }
        let cells: Option<Vec<_>> = list
            .iter()
            .map(|&(h, l, row)| {
                s.config(h)?;
                s.config(l)?;
                Some((
                    format!(
                        "{} > {}, {}",
                        h.column_name(),
                        l.column_name(),
                        faulty_label(row).to_lowercase()
                    ),
                    h,
                    l,
                    row_values(s, h, test, o, row),
                    row_values(s, l, test, o, row),
                ))
            })
            .collect();
        let names = format!("{}-{}", with[0], with[with.len() - 1]);
        let paper_wins = list
            .iter()
            .filter(|&&(h, l, row)| {
                published::value(table, row, h) > published::value(table, row, l)
            })
            .count();
        drafts.push(draft(
            s,
            Spec {
                id: format!("gnprl-beats-sgnp-{test}"),
                statement: format!(
                    "GNP-RL ({names} subnodes, pooled) beats SGNP once sensors fail, 1 to 5 faulty sensors ({}{suffix})",
                    sim.title()
                ),
                statistic: "mean reward over the rows of 1 to 5 faulty sensors".into(),
                paper: format!("higher in {paper_wins} of {} cells", list.len()),
                higher: with,
                lower: sgnp,
                values: &|m| rows_mean(s, m, test, o, 1..=5),
                cells,
                each_lower: false,
            },
        ));
    }
    drafts.push(draft(
        s,
        Spec {
            id: "gnprl-degrades-gracefully".into(),
            statement: format!(
                "GNP-RL (2-5 subnodes, pooled) degrades more gracefully than SGNP: it keeps a larger share of its no-fault reward with 5 faulty sensors (Simulation I{suffix})"
            ),
            statistic: "share kept at 5 faulty sensors, row 5 / row 0".into(),
            paper: format!("kept {}", pct(&PAPER_TABLE3, 5, kept_share)),
            higher: gnprl,
            lower: sgnp,
            values: &|m| derived(s, m, o, 5, kept_share),
            cells: pairs(
                s,
                &others(SGNP)
                    .into_iter()
                    .map(|m| (m, SGNP, ", share kept".to_string()))
                    .collect::<Vec<_>>(),
                &|m| derived(s, m, o, 5, kept_share),
            ),
            each_lower: false,
        },
    ));
    if o.is_paper() {
        let two_three = [fixed(2), fixed(3)];
        let four_five = [fixed(4), fixed(5)];
        drafts.push(draft(
            s,
            Spec {
                id: "training-2-3-beat-sgnp".into(),
                statement: "In training, GNP-RL with 2 and 3 subnodes (pooled) reaches a higher final fitness than SGNP (Fig. 8)".into(),
                statistic: "best fitness of the last generation".into(),
                paper: "stated in §3.4; Fig. 8's values are not in the available text".into(),
                higher: &two_three,
                lower: sgnp,
                values: &|m| final_best(s, m),
                cells: pairs(
                    s,
                    &[(fixed(2), SGNP, ", final fitness".into()), (fixed(3), SGNP, ", final fitness".into())],
                    &|m| final_best(s, m),
                ),
                each_lower: false,
            },
        ));
        drafts.push(draft(
            s,
            Spec {
                id: "training-4-5-below-sgnp".into(),
                statement:
                    "In training, GNP-RL with 4 and 5 subnodes (pooled) learns more slowly and ends below SGNP (Fig. 8)"
                        .into(),
                statistic: "best fitness of the last generation".into(),
                paper: "stated in §3.4; Fig. 8's values are not in the available text".into(),
                higher: sgnp,
                lower: &four_five,
                values: &|m| final_best(s, m),
                cells: pairs(
                    s,
                    &[
                        (SGNP, fixed(4), ", final fitness".into()),
                        (SGNP, fixed(5), ", final fitness".into()),
                    ],
                    &|m| final_best(s, m),
                ),
                each_lower: false,
            },
        ));
    }
    let rest = others(fixed(4));
    for (test, sim) in [("sim1", Scenario::Sim1), ("sim2", Scenario::Sim2)] {
        let table = published::table(&sim).expect("published");
        drafts.push(draft(
            s,
            Spec {
                id: format!("four-subnodes-best-5-faults-{test}"),
                statement: format!(
                    "GNP-RL with 4 subnodes holds up best with 5 faulty sensors: it beats each other configuration ({}{suffix})",
                    sim.title()
                ),
                statistic: "reward with 5 faulty sensors (row 5)".into(),
                paper: paper_list(table, 5),
                higher: &[fixed(4)],
                lower: &rest,
                values: &|m| row_values(s, m, test, o, 5),
                cells: pairs(
                    s,
                    &others(fixed(4))
                        .into_iter()
                        .map(|m| (fixed(4), m, String::new()))
                        .collect::<Vec<_>>(),
                    &|m| row_values(s, m, test, o, 5),
                ),
                each_lower: true,
            },
        ));
    }
    drafts
}
