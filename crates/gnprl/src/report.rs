//! The experiment's written results: Table 3, Table 4, the claims of SPEC §6 with verdicts
//! computed from the numbers, `results.json` and the CSVs behind the figures.
//!
//! Invariant: every verdict is a function of the summary's numbers only (tests flip them with
//! synthetic summaries); nothing here reads the clock, so the files are byte-identical for the
//! same results.

use crate::error::Result;
use crate::io;
use crate::reproduce::{Plan, RunResult};
use crate::scenario::faulty_label;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// The paper's Table 3 (Simulation I): rows 0..=5 faulty sensors, columns SGNP, 2..=5 subnodes.
pub const PAPER_TABLE3: [[f64; 5]; 6] = [
    [0.224, 0.198, 0.188, 0.147, 0.111],
    [0.096, 0.143, 0.162, 0.136, 0.111],
    [0.060, 0.111, 0.147, 0.128, 0.109],
    [0.055, 0.086, 0.135, 0.129, 0.098],
    [0.033, 0.063, 0.084, 0.116, 0.071],
    [0.033, 0.058, 0.076, 0.112, 0.067],
];

/// The paper's Table 4 (Simulation II).
pub const PAPER_TABLE4: [[f64; 5]; 6] = [
    [0.212, 0.210, 0.162, 0.137, 0.113],
    [0.131, 0.173, 0.165, 0.121, 0.103],
    [0.097, 0.160, 0.147, 0.125, 0.113],
    [0.099, 0.187, 0.150, 0.142, 0.114],
    [0.067, 0.135, 0.090, 0.126, 0.070],
    [0.064, 0.091, 0.098, 0.123, 0.060],
];

/// A mean and a sample standard deviation over runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeanSd {
    pub mean: f64,
    pub sd: f64,
}

impl MeanSd {
    pub fn of(values: impl IntoIterator<Item = f64>) -> MeanSd {
        let values: Vec<f64> = values.into_iter().collect();
        let n = values.len() as f64;
        if values.is_empty() {
            return MeanSd { mean: 0.0, sd: 0.0 };
        }
        let mean = values.iter().sum::<f64>() / n;
        let sd = if values.len() > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        MeanSd { mean, sd }
    }

    pub fn exact(mean: f64) -> MeanSd {
        MeanSd { mean, sd: 0.0 }
    }
}

/// One configuration's results over its runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConfigSummary {
    pub subnodes: u32,
    pub runs: u32,
    /// Best fitness of the last generation.
    pub final_best: MeanSd,
    pub best_per_generation: Vec<MeanSd>,
    /// Table 3 column: rows 0..=5 faulty sensors.
    pub sim1: Vec<MeanSd>,
    /// Table 4 column.
    pub sim2: Vec<MeanSd>,
    /// Simulation I reward per step, mean over runs.
    pub sim1_curve: Vec<f64>,
    /// Simulation II with five faults, reward per step, mean over runs.
    pub sim2_k5_curve: Vec<f64>,
}

/// The whole experiment's numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExperimentSummary {
    pub preset: String,
    pub runs: u32,
    pub population: u32,
    pub generations: u32,
    pub steps: u32,
    pub arena: String,
    /// Best fitness of a constant-speed controller (441 pairs tried).
    pub open_loop: f64,
    pub open_loop_speeds: (i32, i32),
    pub configs: Vec<ConfigSummary>,
}

impl ExperimentSummary {
    pub fn config(&self, subnodes: u32) -> Option<&ConfigSummary> {
        self.configs.iter().find(|c| c.subnodes == subnodes)
    }
}

/// The column name of a configuration.
pub fn config_name(subnodes: u32) -> String {
    if subnodes == crate::reproduce::ADAPTIVE {
        "GNP-RL adaptive".to_string()
    } else if subnodes == 1 {
        "GNP".to_string()
    } else {
        format!("GNP-RL {subnodes}sub")
    }
}

fn paper_value(table: &[[f64; 5]; 6], row: usize, subnodes: u32) -> Option<f64> {
    let col = subnodes.checked_sub(1)? as usize;
    table.get(row)?.get(col).copied()
}

/// Whether a claim holds in our numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Verdict {
    Agrees,
    Disagrees,
    /// A configuration the claim needs was not run.
    NotTested,
}

impl Verdict {
    fn from_bool(holds: bool) -> Verdict {
        if holds {
            Verdict::Agrees
        } else {
            Verdict::Disagrees
        }
    }

    pub fn word(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Disagrees => "disagrees",
            Verdict::NotTested => "not tested",
        }
    }
}

/// One claim of the paper (SPEC §6), checked against our numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    pub id: String,
    pub statement: String,
    pub ours: String,
    pub paper: String,
    pub verdict: Verdict,
    /// A goal of our own (issue: the adaptive number of subnodes), not a claim of the paper.
    #[serde(default)]
    pub beyond_paper: bool,
}

fn list(values: &[(u32, f64)]) -> String {
    values
        .iter()
        .map(|(m, v)| format!("{} {v:.3}", config_name(*m)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Row `row` of a table for the paper's configurations present: `(subnodes, mean)`.
fn column_means(summary: &ExperimentSummary, sim: Sim, row: usize) -> Vec<(u32, f64)> {
    summary
        .configs
        .iter()
        .filter(|c| (1..=5).contains(&c.subnodes))
        .filter_map(|c| sim.rows(c).get(row).map(|v| (c.subnodes, v.mean)))
        .collect()
}

fn paper_column(table: &[[f64; 5]; 6], row: usize) -> Vec<(u32, f64)> {
    (1..=5).map(|m| (m, table[row][m as usize - 1])).collect()
}

#[derive(Clone, Copy)]
enum Sim {
    One,
    Two,
}

impl Sim {
    fn rows(self, c: &ConfigSummary) -> &[MeanSd] {
        match self {
            Sim::One => &c.sim1,
            Sim::Two => &c.sim2,
        }
    }
    fn table(self) -> &'static [[f64; 5]; 6] {
        match self {
            Sim::One => &PAPER_TABLE3,
            Sim::Two => &PAPER_TABLE4,
        }
    }
    fn name(self) -> &'static str {
        match self {
            Sim::One => "Simulation I",
            Sim::Two => "Simulation II",
        }
    }
}

/// `values` has `subnodes` as its largest entry (strictly above every other).
fn is_max(values: &[(u32, f64)], subnodes: u32) -> Option<bool> {
    let own = values.iter().find(|(m, _)| *m == subnodes)?.1;
    if values.len() < 2 {
        return None;
    }
    Some(values.iter().all(|&(m, v)| m == subnodes || own > v))
}

fn verdict(holds: Option<bool>) -> Verdict {
    holds.map_or(Verdict::NotTested, Verdict::from_bool)
}

fn best_with_no_fault(summary: &ExperimentSummary, sim: Sim) -> Claim {
    let ours = column_means(summary, sim, 0);
    Claim {
        id: format!("sgnp-best-no-fault-{}", sim_id(sim)),
        statement: format!("SGNP is best with no faulty sensor ({})", sim.name()),
        ours: list(&ours),
        paper: list(&paper_column(sim.table(), 0)),
        verdict: verdict(is_max(&ours, 1)),
        beyond_paper: false,
    }
}

fn sim_id(sim: Sim) -> &'static str {
    match sim {
        Sim::One => "sim1",
        Sim::Two => "sim2",
    }
}

/// Relative drop from row 0 to row 1 per configuration.
fn first_fault_drops(rows0: &[(u32, f64)], rows1: &[(u32, f64)]) -> Vec<(u32, f64)> {
    rows0
        .iter()
        .zip(rows1)
        .map(|(&(m, a), &(_, b))| (m, if a > 0.0 { (a - b) / a } else { 0.0 }))
        .collect()
}

fn steep_first_fall(summary: &ExperimentSummary) -> Claim {
    let ours = first_fault_drops(
        &column_means(summary, Sim::One, 0),
        &column_means(summary, Sim::One, 1),
    );
    let paper = first_fault_drops(
        &paper_column(&PAPER_TABLE3, 0),
        &paper_column(&PAPER_TABLE3, 1),
    );
    let pct = |v: &[(u32, f64)]| {
        v.iter()
            .map(|(m, d)| format!("{} {:+.0}%", config_name(*m), -d * 100.0))
            .collect::<Vec<_>>()
            .join(", ")
    };
    Claim {
        id: "sgnp-falls-steeply".into(),
        statement: "SGNP falls steeply after the first fault: its relative drop from 0 to 1 faulty sensor (Simulation I) is the largest".into(),
        ours: pct(&ours),
        paper: pct(&paper),
        verdict: verdict(is_max(&ours, 1)),
        beyond_paper: false,
    }
}

/// Every listed GNP-RL configuration beats SGNP in every row with faults.
fn beats_sgnp_with_faults(summary: &ExperimentSummary, sim: Sim, subnodes: &[u32]) -> Claim {
    let mut wins = 0;
    let mut cells = 0;
    let mut missing = summary.config(1).is_none();
    let mut losses = Vec::new();
    for &m in subnodes {
        if summary.config(m).is_none() {
            missing = true;
        }
        for row in 1..=5 {
            let ours = column_means(summary, sim, row);
            let (Some(&(_, sgnp)), Some(&(_, own))) = (
                ours.iter().find(|(k, _)| *k == 1),
                ours.iter().find(|(k, _)| *k == m),
            ) else {
                continue;
            };
            cells += 1;
            if own > sgnp {
                wins += 1;
            } else {
                losses.push(format!(
                    "{} with {}",
                    config_name(m),
                    faulty_label(row).to_lowercase()
                ));
            }
        }
    }
    let names = subnodes
        .iter()
        .map(|&m| config_name(m))
        .collect::<Vec<_>>()
        .join(", ");
    let paper_wins: usize = subnodes
        .iter()
        .map(|&m| {
            (1..=5)
                .filter(|&row| sim.table()[row][m as usize - 1] > sim.table()[row][0])
                .count()
        })
        .sum();
    Claim {
        id: format!("gnprl-beats-sgnp-{}", sim_id(sim)),
        statement: format!(
            "{names} beat SGNP once sensors fail, 1 to 5 faulty sensors ({})",
            sim.name()
        ),
        ours: if losses.is_empty() {
            format!("{wins} of {cells} cells")
        } else {
            format!("{wins} of {cells} cells; not: {}", losses.join(", "))
        },
        paper: format!("{paper_wins} of {} cells", subnodes.len() * 5),
        verdict: if missing {
            Verdict::NotTested
        } else {
            Verdict::from_bool(wins == cells && cells > 0)
        },
        beyond_paper: false,
    }
}

/// Fraction of the no-fault reward kept with five faulty sensors.
fn retained(rows0: &[(u32, f64)], rows5: &[(u32, f64)]) -> Vec<(u32, f64)> {
    rows0
        .iter()
        .zip(rows5)
        .map(|(&(m, a), &(_, b))| (m, if a > 0.0 { b / a } else { 0.0 }))
        .collect()
}

fn degrades_gracefully(summary: &ExperimentSummary) -> Claim {
    let ours = retained(
        &column_means(summary, Sim::One, 0),
        &column_means(summary, Sim::One, 5),
    );
    let paper = retained(
        &paper_column(&PAPER_TABLE3, 0),
        &paper_column(&PAPER_TABLE3, 5),
    );
    let pct = |v: &[(u32, f64)]| {
        v.iter()
            .map(|(m, d)| format!("{} {:.0}%", config_name(*m), d * 100.0))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let sgnp = ours.iter().find(|(m, _)| *m == 1).map(|&(_, v)| v);
    // (`ours` holds the paper's configurations only: column_means filters them.)
    let holds = sgnp.map(|s| ours.iter().filter(|(m, _)| *m != 1).all(|&(_, v)| v > s));
    Claim {
        id: "gnprl-degrades-gracefully".into(),
        statement: "Every GNP-RL degrades more gracefully than SGNP: it keeps a larger share of its no-fault reward with 5 faulty sensors (Simulation I)".into(),
        ours: pct(&ours),
        paper: pct(&paper),
        verdict: if ours.len() < 2 { Verdict::NotTested } else { verdict(holds) },
        beyond_paper: false,
    }
}

fn training_order(summary: &ExperimentSummary, subnodes: &[u32], above: bool) -> Claim {
    let finals: Vec<(u32, f64)> = summary
        .configs
        .iter()
        .filter(|c| (1..=5).contains(&c.subnodes))
        .map(|c| (c.subnodes, c.final_best.mean))
        .collect();
    let sgnp = summary.config(1).map(|c| c.final_best.mean);
    let holds = sgnp.and_then(|s| {
        subnodes
            .iter()
            .map(|&m| summary.config(m).map(|c| (c.final_best.mean > s) == above))
            .collect::<Option<Vec<bool>>>()
            .map(|v| v.iter().all(|&b| b))
    });
    let names = subnodes
        .iter()
        .map(|&m| config_name(m))
        .collect::<Vec<_>>()
        .join(" and ");
    Claim {
        id: if above {
            "training-2-3-beat-sgnp".into()
        } else {
            "training-4-5-below-sgnp".into()
        },
        statement: if above {
            format!("In training, {names} reach a higher final fitness than SGNP (Fig. 8)")
        } else {
            format!("In training, {names} learn more slowly and end below SGNP (Fig. 8)")
        },
        ours: format!("final best fitness: {}", list(&finals)),
        paper: "stated in §3.4; Fig. 8's values are not in the available text".into(),
        verdict: verdict(holds),
        beyond_paper: false,
    }
}

fn four_holds_up_best(summary: &ExperimentSummary, sim: Sim) -> Claim {
    let ours = column_means(summary, sim, 5);
    Claim {
        id: format!("four-subnodes-best-5-faults-{}", sim_id(sim)),
        statement: format!(
            "GNP-RL with 4 subnodes holds up best with 5 faulty sensors ({})",
            sim.name()
        ),
        ours: list(&ours),
        paper: list(&paper_column(sim.table(), 5)),
        verdict: verdict(is_max(&ours, 4)),
        beyond_paper: false,
    }
}

/// Every claim of SPEC §6, in the order of the report.
/// The adaptive configuration against the best fixed number of subnodes in one table row:
/// with faults it must be at least as good, with none within `tolerance` of it.
fn adaptive_goal(summary: &ExperimentSummary, sim: Sim, row: usize, tolerance: f64) -> Claim {
    let fixed = column_means(summary, sim, row);
    let own = summary
        .config(crate::reproduce::ADAPTIVE)
        .and_then(|c| sim.rows(c).get(row))
        .map(|v| (v.mean, v.sd));
    let best = fixed.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1));
    let (ours, verdict) = match (own, best) {
        (Some((mean, sd)), Some((m, b))) => (
            format!(
                "adaptive {mean:.3} ± {sd:.3}; best fixed {} {b:.3}",
                config_name(m)
            ),
            Verdict::from_bool(mean >= (1.0 - tolerance) * b),
        ),
        _ => ("–".to_string(), Verdict::NotTested),
    };
    let situation = faulty_label(row).to_lowercase();
    Claim {
        id: format!("adaptive-{}-{row}-faults", sim_id(sim)),
        statement: if tolerance > 0.0 {
            format!(
                "GNP-RL adaptive is within {:.0}% of the best fixed number of subnodes with {situation} ({})",
                tolerance * 100.0,
                sim.name()
            )
        } else {
            format!(
                "GNP-RL adaptive is at least as good as the best fixed number of subnodes with {situation} ({})",
                sim.name()
            )
        },
        ours,
        paper: "goal beyond the paper".into(),
        verdict,
        beyond_paper: true,
    }
}

/// Every claim of SPEC §6, in the order of the report, then the adaptive configuration's goals
/// when it was run.
pub fn claims(summary: &ExperimentSummary) -> Vec<Claim> {
    let mut claims = paper_claims(summary);
    if summary.config(crate::reproduce::ADAPTIVE).is_some() {
        for sim in [Sim::One, Sim::Two] {
            claims.push(adaptive_goal(summary, sim, 0, 0.10));
            claims.push(adaptive_goal(summary, sim, 4, 0.0));
            claims.push(adaptive_goal(summary, sim, 5, 0.0));
        }
    }
    claims
}

fn paper_claims(summary: &ExperimentSummary) -> Vec<Claim> {
    vec![
        best_with_no_fault(summary, Sim::One),
        best_with_no_fault(summary, Sim::Two),
        steep_first_fall(summary),
        beats_sgnp_with_faults(summary, Sim::One, &[2, 3, 4, 5]),
        beats_sgnp_with_faults(summary, Sim::Two, &[2, 3]),
        degrades_gracefully(summary),
        training_order(summary, &[2, 3], true),
        training_order(summary, &[4, 5], false),
        four_holds_up_best(summary, Sim::One),
        four_holds_up_best(summary, Sim::Two),
    ]
}

fn table_markdown(summary: &ExperimentSummary, sim: Sim, title: &str, note: &str) -> String {
    let mut s = format!("# {title}\n\n{note}\n\n| Situation |");
    for c in &summary.configs {
        let _ = write!(s, " {} |", config_name(c.subnodes));
    }
    s.push_str("\n|---|");
    for _ in &summary.configs {
        s.push_str("---|");
    }
    s.push('\n');
    for row in 0..6 {
        let _ = write!(s, "| {} |", faulty_label(row));
        for c in &summary.configs {
            let cell = sim.rows(c).get(row).copied();
            let paper = paper_value(sim.table(), row, c.subnodes)
                .map_or("–".to_string(), |v| format!("{v:.3}"));
            match cell {
                Some(v) => {
                    let _ = write!(s, " {:.3} ± {:.3} ({paper}) |", v.mean, v.sd);
                }
                None => {
                    let _ = write!(s, " – ({paper}) |");
                }
            }
        }
        s.push('\n');
    }
    s
}

/// `table3.md`.
pub fn table3(summary: &ExperimentSummary) -> String {
    table_markdown(
        summary,
        Sim::One,
        "Table 3 — average rewards in Simulation I",
        &format!(
            "One episode per run; one more sensor (2, 5, 6, 4, 7) fails every segment. Mean ± standard deviation over {} runs; the paper's value in parentheses.",
            summary.runs
        ),
    )
}

/// `table4.md`.
pub fn table4(summary: &ExperimentSummary) -> String {
    table_markdown(
        summary,
        Sim::Two,
        "Table 4 — average rewards in Simulation II",
        &format!(
            "For k = 1..5, an episode in which the first k sensors of 2, 5, 6, 4, 7 fail half way; the first row is the mean of the first halves. Mean ± standard deviation over {} runs; the paper's value in parentheses.",
            summary.runs
        ),
    )
}

/// `report.md`: the setup, the training result, both tables and every claim with its verdict.
pub fn report_markdown(summary: &ExperimentSummary, claims: &[Claim], command: &str) -> String {
    let mut s = String::from("# Reproduction report\n\n");
    let _ = writeln!(
        s,
        "Command: `{command}`  \nPreset `{}`: {} runs per configuration, population {}, {} generations, {} steps per episode, arena `{}`.\n",
        summary.preset,
        summary.runs,
        summary.population,
        summary.generations,
        summary.steps,
        summary.arena
    );
    let paper: Vec<&Claim> = claims.iter().filter(|c| !c.beyond_paper).collect();
    let agree = paper
        .iter()
        .filter(|c| c.verdict == Verdict::Agrees)
        .count();
    let tested = paper
        .iter()
        .filter(|c| c.verdict != Verdict::NotTested)
        .count();
    let _ = writeln!(
        s,
        "**{agree} of {tested} tested claims agree with the paper.**\n"
    );
    s.push_str(
        "## Training (Fig. 8)\n\n| Configuration | final best fitness (mean ± sd) |\n|---|---|\n",
    );
    for c in &summary.configs {
        let _ = writeln!(
            s,
            "| {} | {:.3} ± {:.3} |",
            config_name(c.subnodes),
            c.final_best.mean,
            c.final_best.sd
        );
    }
    let _ = writeln!(
        s,
        "\nOpen-loop baseline (constant wheel speeds, all 441 pairs, no sensing): best fitness {:.3} at (left, right) = ({}, {}). A program must sense to do better.\n",
        summary.open_loop, summary.open_loop_speeds.0, summary.open_loop_speeds.1
    );
    s.push_str("![Fig. 8](fig8.png)\n\n");
    s.push_str(&table3(summary).replacen("# ", "## ", 1));
    s.push_str("\n![Fig. 9](fig9.png)\n\n");
    s.push_str(&table4(summary).replacen("# ", "## ", 1));
    s.push_str("\n![Fig. 10](fig10.png)\n\n## Claims\n\n| Claim | Ours | Paper | Verdict |\n|---|---|---|---|\n");
    for c in &paper {
        let _ = writeln!(
            s,
            "| {} | {} | {} | **{}** |",
            c.statement,
            c.ours,
            c.paper,
            c.verdict.word()
        );
    }
    let beyond: Vec<&Claim> = claims.iter().filter(|c| c.beyond_paper).collect();
    if !beyond.is_empty() {
        let held = beyond
            .iter()
            .filter(|c| c.verdict == Verdict::Agrees)
            .count();
        let _ = writeln!(
            s,
            "\n## Beyond the paper: the adaptive number of subnodes (docs/ADAPTIVE.md)\n\n{held} of {} goals held.\n\n| Goal | Ours | Verdict |\n|---|---|---|",
            beyond.len()
        );
        for c in beyond {
            let word = match c.verdict {
                Verdict::Agrees => "held",
                Verdict::Disagrees => "did not hold",
                Verdict::NotTested => "not tested",
            };
            let _ = writeln!(s, "| {} | {} | **{word}** |", c.statement, c.ours);
        }
    }
    s.push_str("\nVerdicts compare means over runs; the tables give the spread. A claim is \"not tested\" when a configuration it needs was not run.\n");
    s
}

/// Trailing moving average with window `w` (shorter at the start).
pub fn moving_average(values: &[f64], w: usize) -> Vec<f64> {
    let w = w.max(1);
    let mut out = Vec::with_capacity(values.len());
    let mut sum = 0.0;
    for (i, &v) in values.iter().enumerate() {
        sum += v;
        if i >= w {
            sum -= values[i - w];
        }
        out.push(sum / (i + 1).min(w) as f64);
    }
    out
}

fn fig8_csv(summary: &ExperimentSummary) -> String {
    let mut s = String::from("generation");
    for c in &summary.configs {
        let _ = write!(s, ",m{0}_mean,m{0}_sd", c.subnodes);
    }
    s.push('\n');
    let generations = summary
        .configs
        .iter()
        .map(|c| c.best_per_generation.len())
        .max()
        .unwrap_or(0);
    for g in 0..generations {
        let _ = write!(s, "{g}");
        for c in &summary.configs {
            match c.best_per_generation.get(g) {
                Some(v) => {
                    let _ = write!(s, ",{},{}", v.mean, v.sd);
                }
                None => s.push_str(",,"),
            }
        }
        s.push('\n');
    }
    s
}

fn curve_csv(
    summary: &ExperimentSummary,
    curve: impl Fn(&ConfigSummary) -> &[f64],
    window: usize,
) -> String {
    let mut s = String::from("step");
    for c in &summary.configs {
        let _ = write!(s, ",m{0}_mean,m{0}_moving_average", c.subnodes);
    }
    s.push('\n');
    let averaged: Vec<Vec<f64>> = summary
        .configs
        .iter()
        .map(|c| moving_average(curve(c), window))
        .collect();
    let steps = summary
        .configs
        .iter()
        .map(|c| curve(c).len())
        .max()
        .unwrap_or(0);
    for step in 0..steps {
        let _ = write!(s, "{}", step + 1);
        for (c, avg) in summary.configs.iter().zip(&averaged) {
            match (curve(c).get(step), avg.get(step)) {
                (Some(v), Some(a)) => {
                    let _ = write!(s, ",{v},{a}");
                }
                _ => s.push_str(",,"),
            }
        }
        s.push('\n');
    }
    s
}

/// The moving-average windows of Figs. 9 and 10 (a tenth of a segment / of the fault time).
pub fn windows(plan: &Plan) -> (usize, usize) {
    (
        (plan.config.test.sim1_segment as usize / 10).max(1),
        (plan.config.test.sim2_fault_at as usize / 10).max(1),
    )
}

/// A command that runs `plan` again: the preset and the sizes, then every flag that differs
/// from the preset, and `--config config.toml` (the resolved configuration written beside the
/// report) when a configuration file changed keys that no flag sets.
pub fn command_line(plan: &Plan) -> String {
    let preset = Plan::new(plan.preset);
    let c = &plan.config;
    let mut command = format!(
        "gnprl reproduce --preset {} --runs {} --population {} --generations {}",
        plan.preset.name(),
        plan.runs,
        c.evolution.population,
        c.evolution.generations
    );
    if plan.subnodes != preset.subnodes {
        let list: Vec<String> = plan
            .subnodes
            .iter()
            .map(|&m| match m {
                crate::reproduce::ADAPTIVE => "adaptive".to_string(),
                m => m.to_string(),
            })
            .collect();
        command.push_str(&format!(" --subnodes {}", list.join(",")));
    }
    let mut by_flags = preset.config.clone();
    // Each configuration sets its own number of subnodes (`plan.config` may be any one's).
    by_flags.program.subnodes = c.program.subnodes;
    by_flags.adaptive.enabled = c.adaptive.enabled;
    crate::reproduce::set_population(&mut by_flags, c.evolution.population);
    by_flags.evolution.generations = c.evolution.generations;
    if c.episode.steps != by_flags.episode.steps {
        command.push_str(&format!(" --steps {}", c.episode.steps));
        by_flags.episode.steps = c.episode.steps;
    }
    if c.run.seed != by_flags.run.seed {
        command.push_str(&format!(" --seed {}", c.run.seed));
        by_flags.run.seed = c.run.seed;
    }
    if c.task.arena != by_flags.task.arena {
        command.push_str(&format!(" --arena {}", c.task.arena));
        by_flags.task.arena = c.task.arena.clone();
    }
    if &by_flags != c {
        command.push_str(" --config config.toml");
    }
    command
}

/// Writes every result file of the experiment into `out`.
pub fn write_all(
    out: &Path,
    plan: &Plan,
    summary: &ExperimentSummary,
    _results: &[RunResult],
) -> Result<()> {
    let claims = claims(summary);
    let command = command_line(plan);
    io::write_atomic(&out.join("table3.md"), table3(summary).as_bytes())?;
    io::write_atomic(&out.join("table4.md"), table4(summary).as_bytes())?;
    io::write_atomic(
        &out.join("report.md"),
        report_markdown(summary, &claims, &command).as_bytes(),
    )?;
    #[derive(Serialize)]
    struct Results<'a> {
        summary: &'a ExperimentSummary,
        claims: &'a [Claim],
    }
    io::write_atomic(
        &out.join("results.json"),
        serde_json::to_string_pretty(&Results {
            summary,
            claims: &claims,
        })
        .expect("results serialise")
        .as_bytes(),
    )?;
    let (w9, w10) = windows(plan);
    io::write_atomic(&out.join("fig8.csv"), fig8_csv(summary).as_bytes())?;
    io::write_atomic(
        &out.join("fig9.csv"),
        curve_csv(summary, |c| &c.sim1_curve, w9).as_bytes(),
    )?;
    io::write_atomic(
        &out.join("fig10.csv"),
        curve_csv(summary, |c| &c.sim2_k5_curve, w10).as_bytes(),
    )?;
    crate::figures::write_figures(out, plan, summary)?;
    Ok(())
}
