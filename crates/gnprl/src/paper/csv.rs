//! The CSV files behind the figures and the claims: `fig8|fig9|fig10.csv`, `cells.csv` (every
//! measure of every configuration: mean, sd, the 95 % bootstrap interval and the values per run),
//! `claims.csv` (every claim's test and verdict), `claim_cells.csv` (every cell of every claim
//! with its exploratory test), `mechanism.csv` (per run and segment) and `study_runs.csv` (per run: the wall side and the sensors `matched` and `usage` failed).
//!
//! Invariant: numbers are written as Rust prints them, so they read back to the same bits.

use super::claims::Claim;
use super::reproduce::Reproduction;
use super::study::RunStudy;
use super::summary::{ConfigSummary, ExperimentSummary};
use std::fmt::Write as _;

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

pub(super) fn fig8_csv(summary: &ExperimentSummary) -> String {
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

pub(super) fn curve_csv(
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
pub(super) fn windows(reproduction: &Reproduction) -> (usize, usize) {
    let test = &reproduction.config.test;
    (
        (test.sim1_segment as usize / 10).max(1),
        (test.sim2_fault_at as usize / 10).max(1),
    )
}

/// `cells.csv`.
pub(super) fn cells_csv(summary: &ExperimentSummary) -> String {
    let mut s =
        String::from("subnodes,arena,test,order,mode,row,runs,mean,sd,ci_low,ci_high,values\n");
    for c in &summary.cells {
        let m = &c.measure;
        let values: Vec<String> = c.values.iter().map(|v| v.to_string()).collect();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            c.subnodes,
            m.arena,
            m.test,
            m.order,
            m.mode.name(),
            m.row,
            c.values.len(),
            c.mean,
            c.sd,
            c.ci.0,
            c.ci.1,
            values.join(" ")
        );
    }
    s
}

/// `claims.csv`: a row per claim (its test and verdict), then a row per configuration of a
/// pooled group against the other group (`scope = configuration`: exploratory, no correction,
/// no verdict).
pub(super) fn claims_csv(claims: &[Claim]) -> String {
    let mut s = String::from(
        "family,claim,scope,comparison,closest,statistic,runs_higher,runs_lower,mean_higher,mean_lower,a12,a12_low,a12_high,p,p_holm,p_against,p_against_holm,verdict,power,power_level,runs_for_80\n",
    );
    for claim in claims {
        let comparison = format!("{} > {}", claim.higher, claim.lower);
        match &claim.test {
            Some(t) => {
                let _ = writeln!(
                    s,
                    "{},{},claim,\"{comparison}\",{},\"{}\",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    claim.family,
                    claim.id,
                    t.closest.as_deref().unwrap_or(""),
                    claim.statistic,
                    t.runs_higher,
                    t.runs_lower,
                    t.mean_higher,
                    t.mean_lower,
                    t.a12,
                    t.a12_ci.0,
                    t.a12_ci.1,
                    t.p,
                    t.p_adjusted,
                    t.p_against,
                    t.p_against_adjusted,
                    claim.verdict.word(),
                    t.power,
                    t.power_level,
                    t.runs_for_power.map_or(String::new(), |n| n.to_string())
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "{},{},claim,\"{comparison}\",,\"{}\",,,,,,,,,,,,{},,,",
                    claim.family,
                    claim.id,
                    claim.statistic,
                    claim.verdict.word()
                );
            }
        }
        for p in &claim.by_configuration {
            let _ = writeln!(
                s,
                "{},{},configuration,\"{}\",,\"{}\",,,{},{},{},{},{},{},,,,,,,",
                claim.family,
                claim.id,
                p.label,
                claim.statistic,
                p.mean_higher,
                p.mean_lower,
                p.a12,
                p.a12_ci.0,
                p.a12_ci.1,
                p.p
            );
        }
    }
    s
}

/// `claim_cells.csv`: every table cell a claim speaks of, with its exploratory test (Holm over
/// the family's cells).
pub(super) fn claim_cells_csv(claims: &[Claim]) -> String {
    let mut s = String::from(
        "family,claim,cell,higher,lower,mean_higher,mean_lower,p,p_holm,p_against,p_against_holm,a12,cell_verdict\n",
    );
    for claim in claims {
        for c in &claim.cells {
            let _ = writeln!(
                s,
                "{},{},\"{}\",{},{},{},{},{},{},{},{},{},{}",
                claim.family,
                claim.id,
                c.label,
                c.higher,
                c.lower,
                c.mean_higher,
                c.mean_lower,
                c.p,
                c.p_adjusted,
                c.p_against,
                c.p_against_adjusted,
                c.a12,
                c.verdict.word()
            );
        }
    }
    s
}

/// `mechanism.csv`: a row per run, place, order, mode and Simulation I segment.
pub(super) fn mechanism_csv(studies: &[RunStudy]) -> String {
    let mut s = String::from(
        "subnodes,run,arena,order,mode,from,to,faulty,reward,faulty_reads,switched,touching\n",
    );
    for study in studies {
        for row in &study.mechanism {
            let g = &row.segment;
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                study.subnodes,
                study.run,
                row.arena,
                row.order,
                row.mode.name(),
                g.from + 1,
                g.to,
                g.faulty,
                g.reward,
                g.faulty_reads,
                g.switched,
                g.touching
            );
        }
    }
    s
}

/// `study_runs.csv`: each run's wall side and the orders resolved for it.
pub(super) fn study_runs_csv(studies: &[RunStudy]) -> String {
    let mut s = String::from("subnodes,run,side,left_steps,right_steps,matched,usage\n");
    let list = |o: &[usize; 5]| {
        o.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join("+")
    };
    for st in studies {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{}",
            st.subnodes,
            st.run,
            st.side.name(),
            st.left_steps,
            st.right_steps,
            list(&st.matched),
            list(&st.usage)
        );
    }
    s
}
