//! The reproduction's written results: `table3.md` and `table4.md` (the paper's fault order, as
//! published) with their `_matched` versions, `report.md` (the setup, training, the tables in each
//! reported fault order, the claims decided by tests, Simulation III, the mechanism, the ablation
//! and the adaptive goals), `results.json`, and the CSVs and figures behind them.
//!
//! Invariant: nothing here reads the clock, so the files are byte-identical for the same
//! results.

mod sections;

use super::claims::{
    A12_RESAMPLES, ALPHA, Claim, NO_EFFECT_BAND, POWER_GRID, POWER_SIMULATIONS, POWER_TARGET,
    Pairwise, Verdict, claims,
};
use super::csv;
use super::published;
use super::reproduce::Reproduction;
use super::study::{Measure, RunStudy};
use super::summary::ExperimentSummary;
use crate::error::Result;
use crate::faults::FaultOrder;
use crate::scenario::{Scenario, faulty_label};
use gnprl_stats::MeanSd;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// The sensors an order fails, for titles.
fn order_words(order: FaultOrder) -> String {
    match order.fixed() {
        Some(s) => format!(
            "{order} order ({})",
            s.map(|x| x.to_string()).join(", ")
        ),
        None => match order {
            FaultOrder::Matched => "matched order (the paper's for a right-hand follower, its mirror image 3, 0, 7, 1, 6 for a left-hand one)".into(),
            _ => "usage order (the five sensors each program's judgments read most, most-read first)".into(),
        },
    }
}

pub(super) fn mean_sd(values: &[f64]) -> MeanSd {
    MeanSd::of(values.iter().copied())
}

/// A table of Simulation I or II in `order`: the paper's order from the runs' results (as
/// published, with the paper's values), another from the study.
fn table_markdown(
    summary: &ExperimentSummary,
    sim: &Scenario,
    order: FaultOrder,
    title: &str,
    note: &str,
) -> String {
    let mut s = format!("# {title}\n\n{note}\n\n| Situation |");
    for c in &summary.configs {
        let _ = write!(s, " {} |", c.subnodes.column_name());
    }
    s.push_str("\n|---|");
    for _ in &summary.configs {
        s.push_str("---|");
    }
    s.push('\n');
    for row in 0..6 {
        let _ = write!(s, "| {} |", faulty_label(row));
        for c in &summary.configs {
            let cell = if order.is_paper() {
                c.rows(sim).get(row).copied()
            } else {
                summary
                    .cell(c.subnodes, &Measure::table(sim.name(), order, row))
                    .map(|x| MeanSd {
                        mean: x.mean,
                        sd: x.sd,
                    })
            };
            let paper = if order.is_paper() {
                let v = published::table(sim).and_then(|t| published::value(t, row, c.subnodes));
                format!(" ({})", v.map_or("–".to_string(), |v| format!("{v:.3}")))
            } else {
                String::new()
            };
            match cell {
                Some(v) => {
                    let _ = write!(s, " {:.3} ± {:.3}{paper} |", v.mean, v.sd);
                }
                None => {
                    let _ = write!(s, " –{paper} |");
                }
            }
        }
        s.push('\n');
    }
    s
}

/// What a table's caption adds when it shows the published values: only the paper's order has
/// them.
fn published_note(order: FaultOrder) -> &'static str {
    if order.is_paper() {
        "; the paper's value in parentheses"
    } else {
        ""
    }
}

/// Table 3 (Simulation I) in `order`.
pub(super) fn table3(summary: &ExperimentSummary, order: FaultOrder) -> String {
    let paper = published_note(order);
    table_markdown(
        summary,
        &Scenario::Sim1,
        order,
        &format!(
            "Table 3 — average rewards in Simulation I, {}",
            order_words(order)
        ),
        &format!(
            "One episode per run; one more sensor of the order fails every segment. Mean ± standard deviation over {} runs{paper}.",
            summary.runs
        ),
    )
}

/// Table 4 (Simulation II) in `order`.
pub(super) fn table4(summary: &ExperimentSummary, order: FaultOrder) -> String {
    let paper = published_note(order);
    table_markdown(
        summary,
        &Scenario::Sim2,
        order,
        &format!(
            "Table 4 — average rewards in Simulation II, {}",
            order_words(order)
        ),
        &format!(
            "For k = 1..5, an episode in which the first k sensors of the order fail half way; the first row is the mean of the first halves. Mean ± standard deviation over {} runs{paper}.",
            summary.runs
        ),
    )
}

/// A family's verdicts in one line: `k of n supported, j contradicted, e no meaningful effect,
/// i inconclusive` (and the claims not tested, if any).
pub fn family_line(claims: &[&Claim]) -> String {
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    let tested = claims.len() - count(Verdict::NotTested);
    let mut line = format!(
        "{} of {tested} supported, {} contradicted, {} no meaningful effect, {} inconclusive",
        count(Verdict::Supported),
        count(Verdict::Contradicted),
        count(Verdict::NoMeaningfulEffect),
        count(Verdict::Inconclusive)
    );
    if count(Verdict::NotTested) > 0 {
        let _ = write!(line, "; {} not tested", count(Verdict::NotTested));
    }
    line
}

/// A p-value for a table: three significant digits, or `< 0.001`.
fn p_text(p: f64) -> String {
    if p < 0.001 {
        "< 0.001".into()
    } else {
        format!("{p:.3}")
    }
}

/// `0.73 [0.58, 0.86]`.
fn a12_text(a12: f64, ci: (f64, f64)) -> String {
    format!("{a12:.2} [{:.2}, {:.2}]", ci.0, ci.1)
}

/// The runs per configuration 80 % power needs, or beyond the grid.
fn runs_needed_text(runs: Option<u32>) -> String {
    match runs {
        Some(n) => n.to_string(),
        None => format!("> {}", POWER_GRID[POWER_GRID.len() - 1]),
    }
}

/// The claims of a family: one row each with its statistic, groups, test and verdict.
pub(super) fn claims_table(s: &mut String, claims: &[&Claim], runs: u32) {
    let _ = writeln!(
        s,
        "| Claim | Statistic per run | Groups (higher > lower) | Means | A12 [95 % CI] | p, Holm: paper's way / against | Verdict | Power at {runs} runs | Runs for 80 % | Cells (exploratory) | Paper |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for c in claims {
        let cells = if c.cells.is_empty() {
            "–".to_string()
        } else {
            format!(
                "{} of {} supported, {} contradicted",
                c.cells_supported(),
                c.cells.len(),
                c.cells_contradicted()
            )
        };
        match &c.test {
            Some(t) => {
                let against = if t.power_along_paper {
                    ""
                } else {
                    " (against)"
                };
                let closest = t
                    .closest
                    .as_ref()
                    .map_or(String::new(), |name| format!(" (closest: {name})"));
                let _ = writeln!(
                    s,
                    "| {} | {} | {} > {} | {:.3} vs {:.3}{closest} | {} | {} / {} | **{}** | {:.0} %{against} | {}{against} | {cells} | {} |",
                    c.statement,
                    c.statistic,
                    c.higher,
                    c.lower,
                    t.mean_higher,
                    t.mean_lower,
                    a12_text(t.a12, t.a12_ci),
                    p_text(t.p_adjusted),
                    p_text(t.p_against_adjusted),
                    c.verdict.word(),
                    t.power * 100.0,
                    runs_needed_text(t.runs_for_power),
                    c.paper
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} > {} | – | – | – | **{}** | – | – | {cells} | {} |",
                    c.statement,
                    c.statistic,
                    c.higher,
                    c.lower,
                    c.verdict.word(),
                    c.paper
                );
            }
        }
    }
}

/// Each pooled group's configurations on their own (exploratory), folded away.
pub(super) fn by_configuration_table(s: &mut String, claims: &[&Claim]) {
    let rows: Vec<(&Claim, &Pairwise)> = claims
        .iter()
        .flat_map(|c| c.by_configuration.iter().map(move |p| (*c, p)))
        .collect();
    if rows.is_empty() {
        return;
    }
    s.push_str("\n<details><summary>Exploratory: each configuration of a pooled group on its own</summary>\n\n| Claim | Comparison | Means | A12 [95 % CI] | p (uncorrected) |\n|---|---|---|---|---|\n");
    for (c, p) in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} vs {:.3} | {} | {} |",
            c.id,
            p.label,
            p.mean_higher,
            p.mean_lower,
            a12_text(p.a12, p.a12_ci),
            p_text(p.p)
        );
    }
    s.push_str("\n</details>\n");
}

/// `report.md`.
pub(super) fn report_markdown(
    summary: &ExperimentSummary,
    claims: &[Claim],
    command: &str,
) -> String {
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
    let family =
        |name: &str| -> Vec<&Claim> { claims.iter().filter(|c| c.family == name).collect() };
    s.push_str("**Verdicts.**\n");
    for order in &summary.orders {
        let _ = writeln!(
            s,
            "* The paper's claims, {}: {}.",
            order_words(*order),
            family_line(&family(order.name()))
        );
    }
    if !summary.unseen.is_empty() {
        let _ = writeln!(
            s,
            "* Unseen arenas (Simulation III): {}.",
            family_line(&family("unseen"))
        );
    }
    let _ = writeln!(
        s,
        "\nEach claim is decided by one test declared before the runs (docs/MODEL.md, \"The claims\"): a per-run statistic, two groups of configurations and the one-sided Mann-Whitney U test of their runs, in the paper's direction and against it. A pooled group's runs are tested together (and resampled configuration by configuration); a claim that one configuration is best, or that SGNP's drop is larger than each GNP-RL's, must hold against each configuration of the other group (an intersection-union test: its p is the largest of the comparisons', its p against the smallest times their number; its A12 and means are those of the closest comparison). Holm-Bonferroni runs over both directions of the distinct claims of a family (the paper order's ten; the six that depend on the order in any other order: the four on fault-free rows and training are the same runs in every order and are decided once, in the paper order's family). Verdicts, in this order: **supported** = the paper's direction significant at {ALPHA} after correction; **contradicted** = the other direction is; **no meaningful effect** = neither, and the 95 % bootstrap interval of A12 ({A12_RESAMPLES} stratified resamples) lies strictly inside ({:.2}, {:.2}), the effects Vargha & Delaney (2000) call negligible or small; **inconclusive** = neither, and the interval reaches beyond that band. Power is the share of {POWER_SIMULATIONS} resampled experiments (the observed runs standing for their populations, so it assumes the effect is the one observed and is as uncertain as the A12 interval) whose decision is significant at {ALPHA}/2m for a family of m claims, in the direction the runs point (\"against\" when that is against the paper: then power and runs are those to contradict it); \"runs for {:.0} %\" is the fewest runs per configuration of {} that reach it. The cell-by-cell tests are exploratory and decide nothing. Every claim's numbers are in `claims.csv` (and each configuration of a pooled or each-of group on its own), the cells' in `claim_cells.csv`, every measure per run with the 95 % bootstrap interval of its mean in `cells.csv`; `claims.png` draws every claim's A12 and interval. With {} runs per configuration the smallest one-sided p-value two single configurations can reach is {:.1e}.\n\n![Every claim's A12](claims.png)\n",
        NO_EFFECT_BAND.0,
        NO_EFFECT_BAND.1,
        POWER_TARGET * 100.0,
        grid_text(),
        summary.runs,
        smallest_p(summary.runs as u64)
    );
    training(&mut s, summary);
    for order in &summary.orders {
        s.push_str(&table3(summary, *order).replacen("# ", "## ", 1));
        if order.is_paper() {
            s.push_str("\n![Fig. 9](fig9.png)\n\nEach configuration's median run (by Simulation I reward) plays in the browser: `replays/subnodes=M.html` (one self-contained page each).\n");
        }
        s.push('\n');
        s.push_str(&table4(summary, *order).replacen("# ", "## ", 1));
        if order.is_paper() {
            s.push_str("\n![Fig. 10](fig10.png)\n");
            sides(&mut s, summary);
        }
        s.push('\n');
    }
    for order in &summary.orders {
        let _ = writeln!(s, "## Claims, {}\n", order_words(*order));
        if !order.is_paper() {
            s.push_str("The claims on fault-free rows and on training do not depend on the order: decided once, in the paper order's family.\n\n");
        }
        claims_table(&mut s, &family(order.name()), summary.runs);
        by_configuration_table(&mut s, &family(order.name()));
        s.push('\n');
    }
    sections::unseen(&mut s, summary, &family("unseen"));
    sections::mechanism(&mut s, summary);
    sections::ablation(&mut s, summary);
    let beyond = family("adaptive");
    if !beyond.is_empty() {
        let _ = writeln!(
            s,
            "## Beyond the paper: the adaptive number of subnodes (docs/ADAPTIVE.md)\n\nThe paper's fault order; tested as the claims are, against the fixed number of subnodes with the best mean in the row. {}.\n",
            family_line(&beyond)
        );
        claims_table(&mut s, &beyond, summary.runs);
        s.push('\n');
    }
    s.push_str("A claim is \"not tested\" when a configuration it needs was not run.\n");
    s
}

/// The runs the power estimate tries: `5, 10, …, 150`.
fn grid_text() -> String {
    POWER_GRID
        .iter()
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// 1 / C(2n, n): the exact one-sided p-value of two samples of n that do not overlap at all.
fn smallest_p(n: u64) -> f64 {
    (0..n).fold(1.0, |p, k| p * (k + 1) as f64 / (n + k + 1) as f64)
}

fn training(s: &mut String, summary: &ExperimentSummary) {
    s.push_str(
        "## Training (Fig. 8)\n\n| Configuration | final best fitness (mean ± sd) |\n|---|---|\n",
    );
    for c in &summary.configs {
        let _ = writeln!(
            s,
            "| {} | {:.3} ± {:.3} |",
            c.subnodes.column_name(),
            c.final_best.mean,
            c.final_best.sd
        );
    }
    let _ = writeln!(
        s,
        "\nOpen-loop baseline (constant wheel speeds, all 441 pairs, no sensing): best fitness {:.3} at (left, right) = ({}, {}). A program must sense to do better.\n\n![Fig. 8](fig8.png)\n",
        summary.open_loop, summary.open_loop_speeds.0, summary.open_loop_speeds.1
    );
}

fn sides(s: &mut String, summary: &ExperimentSummary) {
    s.push_str("\n## Which side each program follows\n\nThe paper's order blinds the right side (sensors 5 and 4) and the front-left sensor 2, and leaves 0, 1 and 3: a program that follows walls on its left hardly notices it. A fault-free probe episode (as long as a Simulation I segment) measures each program's side: in each step near a wall the side whose two sensors read more (0 + 1 left, 4 + 5 right) wins the step, and the side with more steps is the program's. The `matched` order fails a right-hand follower's sensors in the paper's order and a left-hand follower's in its mirror image (3, 0, 7, 1, 6), so that every program loses the side it follows. Each run's side is in `runs.csv` and `study_runs.csv`.\n\n| Configuration | left-hand followers | right-hand followers |\n|---|---|---|\n");
    for c in &summary.configs {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            c.subnodes.column_name(),
            c.left_followers,
            c.right_followers
        );
    }
}

/// A command that runs `reproduction` again: the preset and the sizes, then every flag that differs
/// from the preset, and `--config config.toml` (the resolved configuration written beside the
/// report) when a configuration file changed keys that no flag sets.
pub fn command_line(reproduction: &Reproduction) -> String {
    let preset = Reproduction::new(reproduction.preset);
    let c = &reproduction.config;
    let mut command = format!(
        "gnprl reproduce --preset {} --runs {} --population {} --generations {}",
        reproduction.preset.name(),
        reproduction.runs,
        c.evolution.population,
        c.evolution.generations
    );
    if reproduction.configurations != preset.configurations {
        let list: Vec<String> = reproduction
            .configurations
            .iter()
            .map(|m| m.to_string())
            .collect();
        command.push_str(&format!(" --subnodes {}", list.join(",")));
    }
    let mut by_flags = preset.config.clone();
    // Each configuration sets its own number of subnodes (`reproduction.config` may be any
    // one's).
    by_flags.program.subnodes = c.program.subnodes;
    by_flags.set_population(c.evolution.population);
    by_flags.evolution.generations = c.evolution.generations;
    if c.episode.steps != by_flags.episode.steps {
        command.push_str(&format!(" --steps {}", c.episode.steps));
        by_flags.episode.steps = c.episode.steps;
    }
    if c.run.seed != by_flags.run.seed {
        command.push_str(&format!(" --seed {}", c.run.seed));
        by_flags.run.seed = c.run.seed;
    }
    for order in &reproduction.extra_orders {
        command.push_str(&format!(" --fault-order {order}"));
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
pub(super) fn write_all(
    out: &Path,
    reproduction: &Reproduction,
    summary: &ExperimentSummary,
    studies: &[RunStudy],
) -> Result<()> {
    let claims = claims(summary);
    let command = command_line(reproduction);
    let write = |name: &str, text: &str| gnprl_io::write_atomic(&out.join(name), text.as_bytes());
    for order in &summary.orders {
        let suffix = if order.is_paper() {
            String::new()
        } else {
            format!("_{order}")
        };
        write(&format!("table3{suffix}.md"), &table3(summary, *order))?;
        write(&format!("table4{suffix}.md"), &table4(summary, *order))?;
    }
    write("report.md", &report_markdown(summary, &claims, &command))?;
    #[derive(Serialize)]
    struct Results<'a> {
        summary: &'a ExperimentSummary,
        claims: &'a [Claim],
    }
    write(
        "results.json",
        &serde_json::to_string_pretty(&Results {
            summary,
            claims: &claims,
        })
        .expect("results serialise"),
    )?;
    let (w9, w10) = csv::windows(reproduction);
    write("fig8.csv", &csv::fig8_csv(summary))?;
    write("fig9.csv", &csv::curve_csv(summary, |c| &c.sim1_curve, w9))?;
    write(
        "fig10.csv",
        &csv::curve_csv(summary, |c| &c.sim2_k5_curve, w10),
    )?;
    write("cells.csv", &csv::cells_csv(summary))?;
    write("claims.csv", &csv::claims_csv(&claims))?;
    write("claim_cells.csv", &csv::claim_cells_csv(&claims))?;
    write("mechanism.csv", &csv::mechanism_csv(studies))?;
    write("study_runs.csv", &csv::study_runs_csv(studies))?;
    super::figures::write_figures(out, reproduction, summary)?;
    super::figures::write_study_figures(out, summary, &claims)?;
    Ok(())
}
