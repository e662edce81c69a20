//! The paper's claims (docs/MODEL.md, "The claims"), each decided by one pre-declared test on
//! the runs; the claim about unseen arenas (Simulation III); and the goals of the adaptive
//! configuration beyond the paper.
//!
//! A claim declares, before any run is looked at, a **per-run statistic** (e.g. a run's mean
//! reward over the 1–5 fault rows of Simulation I) and two **groups** of configurations (e.g.
//! GNP-RL 2–5sub pooled, and SGNP): the paper says the first group's runs score higher. The
//! claim's test is the one-sided Mann-Whitney U test of the two groups' runs, in the paper's
//! direction and against it. A claim that one configuration is *best* (`Draft::each_lower`) must
//! hold against each configuration of the other group: an intersection-union test, its p the
//! largest of the comparisons', its p against the smallest times their number, its A12 that of
//! the closest comparison. The p-values of a **family** are corrected by Holm-Bonferroni over
//! both directions of its claims at once. The families: the paper's ten claims in the paper's
//! fault order; the claims that depend on the order (six) in each further order (the four on
//! fault-free rows and training are the same runs in every order: decided once, in the paper
//! order's family); the unseen-arena claim; the adaptive goals.
//!
//! Each claim gets the Vargha-Delaney A12 of its groups with a 95 % stratified bootstrap
//! interval ([`A12_RESAMPLES`] resamples, each configuration resampled within itself) and one of
//! four verdicts, decided in this order:
//! * **supported**: the paper's direction is significant (adjusted p ≤ [`ALPHA`]);
//! * **contradicted**: the other direction is;
//! * **no meaningful effect**: neither, and the whole A12 interval lies strictly inside
//!   [`NO_EFFECT_BAND`] = (0.36, 0.64), the band of effects Vargha & Delaney (2000) call
//!   negligible or small (0.64 is their threshold of a medium effect, Cohen's d = 0.5);
//! * **inconclusive**: otherwise — the runs can neither decide the claim nor rule out a
//!   medium effect.
//!
//! A statistic that is not a finite number leaves its claim not tested. A claim also gets the
//! power its test has at the experiment's runs per configuration, and the runs per
//! configuration that 80 % power would need ([`POWER_GRID`]), estimated by resampling the
//! observed runs ([`gnprl_stats::resampled_power_each`]) in the direction the runs point, at
//! level `ALPHA / 2m` for a family of `m` claims (the level of Holm's first step, so the estimate
//! is conservative for the others).
//!
//! Beside the claim's test, two exploratory views that decide nothing: the same statistic for
//! each configuration of a pooled group against the other group (A12 with its interval, p
//! uncorrected), and the cell-by-cell tests of every table cell the claim speaks of (one-sided
//! Mann-Whitney, Holm over the cells of the family).
//!
//! Invariant: every verdict is a function of the summary's per-run values only (tests reach
//! each verdict with synthetic values); every random draw comes from a seed derived from the
//! claim's family and id, so the report is the same bytes on every run.

mod decide;
mod goals;
mod paper;

use decide::decide;

pub(super) use goals::kept_in_unseen;

use super::summary::ExperimentSummary;
use crate::config::Subnodes;
use serde::{Deserialize, Serialize};

/// Standard GNP: one subnode per node.
pub(super) const SGNP: Subnodes = Subnodes::Fixed(1);

/// The significance level, after correction.
pub(super) const ALPHA: f64 = 0.05;

/// A12 intervals inside this band rule out a medium or large effect either way: "no meaningful
/// effect" (Vargha & Delaney 2000: 0.64 and 0.36 are the thresholds of a medium effect).
pub(super) const NO_EFFECT_BAND: (f64, f64) = (0.36, 0.64);

/// The confidence of the A12 interval and its bootstrap resamples.
pub(super) const A12_CONFIDENCE: f64 = 0.95;
pub(super) const A12_RESAMPLES: usize = 2000;

/// The power the runs-needed estimate aims for, the runs per configuration it tries (in order),
/// and the resampled experiments per estimate.
pub(super) const POWER_TARGET: f64 = 0.8;
pub(super) const POWER_GRID: [usize; 11] = [5, 10, 15, 20, 30, 40, 50, 60, 80, 100, 150];
pub(super) const POWER_SIMULATIONS: usize = 400;

/// How a claim stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Significant in the paper's direction after correction.
    Supported,
    /// Significant against the paper's direction after correction.
    Contradicted,
    /// Neither, and the A12 interval lies inside [`NO_EFFECT_BAND`].
    NoMeaningfulEffect,
    /// Neither, and the interval reaches beyond the band: more runs could decide.
    Inconclusive,
    /// A configuration the claim needs was not run.
    NotTested,
}

impl Verdict {
    pub const ALL: [Verdict; 5] = [
        Verdict::Supported,
        Verdict::Contradicted,
        Verdict::NoMeaningfulEffect,
        Verdict::Inconclusive,
        Verdict::NotTested,
    ];

    pub fn word(self) -> &'static str {
        match self {
            Verdict::Supported => "supported",
            Verdict::Contradicted => "contradicted",
            Verdict::NoMeaningfulEffect => "no meaningful effect",
            Verdict::Inconclusive => "inconclusive",
            Verdict::NotTested => "not tested",
        }
    }
}

/// How one exploratory cell stands (significance only; cells decide nothing).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CellVerdict {
    Supported,
    NotSignificant,
    Contradicted,
}

impl CellVerdict {
    pub fn word(self) -> &'static str {
        match self {
            CellVerdict::Supported => "supported",
            CellVerdict::NotSignificant => "not significant",
            CellVerdict::Contradicted => "contradicted",
        }
    }
}

/// The test of a claim's statistic between its two groups.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClaimTest {
    /// For a claim over each configuration of the lower group: the one its A12 is smallest
    /// against (the closest competitor), whose runs, mean and A12 the fields below give.
    pub closest: Option<String>,
    /// Runs in each group (pooled over its configurations).
    pub runs_higher: usize,
    pub runs_lower: usize,
    pub mean_higher: f64,
    pub mean_lower: f64,
    /// P(a run of the higher group beats one of the lower) + half the ties, and its 95 %
    /// stratified bootstrap interval.
    pub a12: f64,
    pub a12_ci: (f64, f64),
    /// One-sided p-values: the paper's direction, and the other; then after Holm over both
    /// directions of every claim of the family. For a claim over each configuration, `p` is the
    /// largest of the comparisons' (every one must hold) and `p_against` the smallest times
    /// their number (Bonferroni: any one may break it).
    pub p: f64,
    pub p_against: f64,
    pub p_adjusted: f64,
    pub p_against_adjusted: f64,
    /// The level the power is estimated at (`ALPHA / 2m`), and the direction (`true`: the
    /// paper's).
    pub power_level: f64,
    pub power_along_paper: bool,
    /// The estimated power at the experiment's runs per configuration.
    pub power: f64,
    /// The runs per configuration that reach [`POWER_TARGET`], `None` if none of [`POWER_GRID`]
    /// does.
    pub runs_for_power: Option<u32>,
}

/// One configuration of a pooled group against the other group, on the claim's statistic
/// (exploratory).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pairwise {
    pub label: String,
    pub mean_higher: f64,
    pub mean_lower: f64,
    pub a12: f64,
    pub a12_ci: (f64, f64),
    /// Uncorrected, in the paper's direction.
    pub p: f64,
}

/// One cell of a claim (exploratory): the paper says `higher` beats `lower` in this table cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellTest {
    /// What the cell compares, e.g. `GNP-RL 2sub > GNP, 3 faulty sensors`.
    pub label: String,
    pub higher: Subnodes,
    pub lower: Subnodes,
    pub mean_higher: f64,
    pub mean_lower: f64,
    /// One-sided p-values: the paper's direction, and the other.
    pub p: f64,
    pub p_against: f64,
    /// After Holm-Bonferroni over the family's cells.
    pub p_adjusted: f64,
    pub p_against_adjusted: f64,
    pub a12: f64,
    pub verdict: CellVerdict,
}

/// One claim with its test and verdict.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    pub id: String,
    /// The family its p-values are corrected in: `paper`, `matched`, ..., `unseen`, `adaptive`.
    pub family: String,
    pub statement: String,
    /// The per-run statistic the claim is tested on.
    pub statistic: String,
    /// The groups, as the paper orders them: `higher` should score above `lower`.
    pub higher: String,
    pub lower: String,
    /// The paper's own numbers for the claim.
    pub paper: String,
    pub verdict: Verdict,
    /// `None` when a configuration the claim needs was not run.
    pub test: Option<ClaimTest>,
    /// Each configuration of a pooled group against the other group.
    pub by_configuration: Vec<Pairwise>,
    /// The cell-by-cell tests.
    pub cells: Vec<CellTest>,
    /// A goal of our own (the adaptive number of subnodes), not a claim of the paper.
    #[serde(default)]
    pub beyond_paper: bool,
}

impl Claim {
    /// Exploratory cells significant in the paper's direction, and against it.
    pub fn cells_supported(&self) -> usize {
        self.cells
            .iter()
            .filter(|c| c.verdict == CellVerdict::Supported)
            .count()
    }

    pub fn cells_contradicted(&self) -> usize {
        self.cells
            .iter()
            .filter(|c| c.verdict == CellVerdict::Contradicted)
            .count()
    }
}

/// A group of configurations, each with its runs' values of the statistic.
pub(super) struct Group {
    pub(super) label: String,
    pub(super) members: Vec<(Subnodes, Vec<f64>)>,
}

impl Group {
    /// The group of `configurations` with `label`, or `None` when one was not run.
    pub(super) fn of(
        s: &ExperimentSummary,
        label: impl Into<String>,
        configurations: &[Subnodes],
        values: &dyn Fn(Subnodes) -> Vec<f64>,
    ) -> Option<Group> {
        let members = configurations
            .iter()
            .map(|&m| {
                s.config(m)?;
                let v = values(m);
                (!v.is_empty()).then_some((m, v))
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Group {
            label: label.into(),
            members,
        })
    }

    fn strata(&self) -> Vec<&[f64]> {
        self.members.iter().map(|(_, v)| v.as_slice()).collect()
    }

    fn pooled(&self) -> Vec<f64> {
        self.members.iter().flat_map(|(_, v)| v.clone()).collect()
    }
}

/// A claim before its test.
pub(super) struct Draft {
    pub(super) id: String,
    pub(super) statement: String,
    pub(super) statistic: String,
    pub(super) paper: String,
    /// The higher and the lower group; `None` if a configuration is missing.
    pub(super) groups: Option<(Group, Group)>,
    /// The labels of the groups, for a claim whose groups are missing.
    pub(super) labels: (String, String),
    /// The cells: `None` if a configuration is missing.
    pub(super) cells: Option<Vec<CellValues>>,
    /// The claim says the higher group beats *each* configuration of the lower group ("SGNP is
    /// best"), not the lower group's runs pooled: tested as an intersection-union test.
    pub(super) each_lower: bool,
    pub(super) beyond_paper: bool,
}

/// A cell before its test: `(label, higher, lower, values of higher, values of lower)`.
pub(super) type CellValues = (String, Subnodes, Subnodes, Vec<f64>, Vec<f64>);

/// The name of a group of configurations: `GNP`, `GNP-RL 4sub`, `GNP-RL 2–5sub`, `GNP-RL 2sub,
/// 3sub, 5sub` (pooled when more than one).
pub(super) fn group_label(configurations: &[Subnodes]) -> String {
    match configurations {
        [one] => config_name(*one),
        _ => {
            let fixed: Vec<u32> = configurations
                .iter()
                .filter_map(|m| match m {
                    Subnodes::Fixed(k) => Some(*k),
                    Subnodes::Adaptive => None,
                })
                .collect();
            let consecutive = fixed.len() == configurations.len()
                && fixed.windows(2).all(|w| w[1] == w[0] + 1)
                && !fixed.contains(&1);
            if consecutive {
                format!("GNP-RL {}–{}sub pooled", fixed[0], fixed[fixed.len() - 1])
            } else {
                let names: Vec<String> = configurations.iter().map(|m| m.column_name()).collect();
                format!("{} pooled", names.join(", "))
            }
        }
    }
}

/// A configuration as the claims name it: `SGNP` for one subnode (the tables' `GNP`).
pub(super) fn config_name(m: Subnodes) -> String {
    if m == SGNP {
        "SGNP".into()
    } else {
        m.column_name()
    }
}

/// `each of GNP-RL 2sub, GNP-RL 3sub, ...`: the lower group of a claim over each configuration.
pub(super) fn each_label(configurations: &[Subnodes]) -> String {
    let names: Vec<String> = configurations.iter().map(|&m| config_name(m)).collect();
    format!("each of {}", names.join(", "))
}

/// Every claim of the report: the paper's claims in each reported fault order, the unseen-arena
/// claim, and the adaptive goals when that configuration ran.
pub fn claims(summary: &ExperimentSummary) -> Vec<Claim> {
    let mut out = Vec::new();
    for &order in &summary.orders {
        out.extend(decide(summary, order.name(), paper::claims(summary, order)));
    }
    if !summary.unseen.is_empty() {
        out.extend(decide(
            summary,
            "unseen",
            vec![goals::unseen_claim(summary)],
        ));
    }
    if summary.config(Subnodes::Adaptive).is_some() {
        out.extend(decide(summary, "adaptive", goals::adaptive_goals(summary)));
    }
    out
}
