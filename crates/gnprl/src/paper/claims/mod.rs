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

mod goals;
mod paper;

pub(super) use goals::kept_in_unseen;

use super::summary::ExperimentSummary;
use crate::config::Subnodes;
use gnprl_stats::{
    Alternative, Combine, PowerTest, a12, bootstrap_a12_ci, holm, mann_whitney,
    resampled_power_each, runs_for_power,
};
use rayon::prelude::*;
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

/// A stable seed for a claim's random draws: FNV-1a of `family/id`, then `stream`.
fn claim_seed(family: &str, id: &str, stream: u64) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in family.bytes().chain([b'/']).chain(id.bytes()) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    gnp::seed::derive(h, &[stream])
}

/// Tests every claim and cell of a family, corrects the p-values, and decides.
fn decide(summary: &ExperimentSummary, family: &str, drafts: Vec<Draft>) -> Vec<Claim> {
    let runs = summary.runs as usize;
    let tested_claims = drafts.iter().filter(|d| d.groups.is_some()).count();
    // Holm's first step over both directions of every claim: the level the power aims at.
    let power_level = ALPHA / (2 * tested_claims.max(1)) as f64;
    // Claim by claim in parallel (each draws from its own seed, so the order of work does not
    // matter): the power estimates are most of the report's arithmetic.
    let mut claims: Vec<Claim> = drafts
        .par_iter()
        .map(|d| {
            let test = d.groups.as_ref().and_then(|(h, l)| {
                test_claim(h, l, d.each_lower, runs, power_level, family, &d.id)
            });
            Claim {
                id: d.id.clone(),
                family: family.to_string(),
                statement: d.statement.clone(),
                statistic: d.statistic.clone(),
                higher: d.labels.0.clone(),
                lower: d.labels.1.clone(),
                paper: d.paper.clone(),
                verdict: Verdict::NotTested,
                by_configuration: match (&test, &d.groups) {
                    (Some(_), Some((h, l))) => by_configuration(h, l, family, &d.id),
                    _ => Vec::new(),
                },
                test,
                cells: d
                    .cells
                    .as_deref()
                    .unwrap_or(&[])
                    .iter()
                    .map(|(label, higher, lower, h, l)| test_cell(label, *higher, *lower, h, l))
                    .collect(),
                beyond_paper: d.beyond_paper,
            }
        })
        .collect();
    // Holm over both directions of every tested claim at once, so that the chance of any wrong
    // "supported" or "contradicted" in the family is at most ALPHA.
    let tests: Vec<&ClaimTest> = claims.iter().filter_map(|c| c.test.as_ref()).collect();
    let both: Vec<f64> = tests
        .iter()
        .map(|t| t.p)
        .chain(tests.iter().map(|t| t.p_against))
        .collect();
    let adjusted = holm(&both).unwrap_or_else(|_| vec![1.0; both.len()]);
    let m = tests.len();
    let mut k = 0;
    for claim in &mut claims {
        if let Some(t) = claim.test.as_mut() {
            t.p_adjusted = adjusted[k];
            t.p_against_adjusted = adjusted[m + k];
            k += 1;
            claim.verdict = verdict(t);
        }
    }
    // Holm over the exploratory cells of the family, each direction on its own (they decide
    // nothing).
    let cp: Vec<f64> = claims.iter().flat_map(|c| &c.cells).map(|c| c.p).collect();
    let cp_against: Vec<f64> = claims
        .iter()
        .flat_map(|c| &c.cells)
        .map(|c| c.p_against)
        .collect();
    let cadjusted = holm(&cp).unwrap_or_else(|_| vec![1.0; cp.len()]);
    let cadjusted_against = holm(&cp_against).unwrap_or_else(|_| vec![1.0; cp.len()]);
    for (k, c) in claims.iter_mut().flat_map(|c| &mut c.cells).enumerate() {
        c.p_adjusted = cadjusted[k];
        c.p_against_adjusted = cadjusted_against[k];
        c.verdict = if c.p_adjusted <= ALPHA {
            CellVerdict::Supported
        } else if c.p_against_adjusted <= ALPHA {
            CellVerdict::Contradicted
        } else {
            CellVerdict::NotSignificant
        };
    }
    claims
}

/// The four verdicts, in their order of precedence (module documentation). Significant means
/// an adjusted p-value of at most ALPHA ([`gnprl_stats::holm_significant`]'s rule); the band is
/// open, since its ends are the smallest medium effects.
fn verdict(t: &ClaimTest) -> Verdict {
    if t.p_adjusted <= ALPHA {
        Verdict::Supported
    } else if t.p_against_adjusted <= ALPHA {
        Verdict::Contradicted
    } else if NO_EFFECT_BAND.0 < t.a12_ci.0 && t.a12_ci.1 < NO_EFFECT_BAND.1 {
        Verdict::NoMeaningfulEffect
    } else {
        Verdict::Inconclusive
    }
}

/// The mean (`gnprl_stats::MeanSd`; 0 for no value).
fn mean(v: &[f64]) -> f64 {
    gnprl_stats::MeanSd::of(v.iter().copied()).mean
}

/// One-sided p-values of `h` over `l` and the other way.
fn p_both(h: &[f64], l: &[f64]) -> Option<(f64, f64)> {
    let p_of = |alternative| mann_whitney(h, l, alternative).ok().map(|t| t.p);
    Some((p_of(Alternative::Greater)?, p_of(Alternative::Less)?))
}

fn a12_interval(h: &[&[f64]], l: &[&[f64]], seed: u64) -> Option<(f64, f64)> {
    bootstrap_a12_ci(h, l, A12_RESAMPLES, A12_CONFIDENCE, seed).ok()
}

/// The claim's test (its Holm-adjusted p-values are filled in by [`decide`]); `None` when a
/// value is not a finite number (nothing can be decided from it: the claim is not tested).
fn test_claim(
    higher: &Group,
    lower: &Group,
    each_lower: bool,
    runs: usize,
    power_level: f64,
    family: &str,
    id: &str,
) -> Option<ClaimTest> {
    let finite = |g: &Group| {
        g.members
            .iter()
            .all(|(_, v)| v.iter().all(|x| x.is_finite()))
    };
    if !finite(higher) || !finite(lower) {
        return None;
    }
    let hs = higher.strata();
    let h = higher.pooled();
    // The comparisons: the pooled lower group, or each of its configurations.
    let rivals: Vec<Vec<&[f64]>> = if each_lower {
        lower
            .members
            .iter()
            .map(|(_, v)| vec![v.as_slice()])
            .collect()
    } else {
        vec![lower.strata()]
    };
    let mut tested = Vec::new();
    for (k, rival) in rivals.iter().enumerate() {
        let l: Vec<f64> = rival.concat();
        let (p, p_against) = p_both(&h, &l)?;
        let a12 = a12(&h, &l).ok()?;
        tested.push((k, l, p, p_against, a12));
    }
    let count = tested.len() as f64;
    let p = tested.iter().map(|t| t.2).fold(0.0, f64::max);
    let p_against = (tested.iter().map(|t| t.3).fold(1.0, f64::min) * count).min(1.0);
    let (k, l, _, _, a12) = tested
        .iter()
        .min_by(|a, b| a.4.total_cmp(&b.4))
        .cloned()
        .expect("a group has a configuration");
    let along = a12 >= 0.5;
    let power_test = PowerTest {
        alternative: if along {
            Alternative::Greater
        } else {
            Alternative::Less
        },
        level: power_level,
        simulations: POWER_SIMULATIONS,
        seed: claim_seed(family, id, 2),
    };
    // Along the paper every comparison must hold; against it, one is enough.
    let combine = if along {
        Combine::Every
    } else {
        Combine::AnyBonferroni
    };
    let rival_strata: Vec<&[&[f64]]> = rivals.iter().map(Vec::as_slice).collect();
    let power = resampled_power_each(&hs, &rival_strata, runs.max(1), &power_test, combine).ok()?;
    let runs_for_power = runs_for_power(
        &hs,
        &rival_strata,
        &POWER_GRID,
        POWER_TARGET,
        &power_test,
        combine,
    )
    .ok()?
    .map(|(n, _)| n as u32);
    Some(ClaimTest {
        closest: each_lower.then(|| config_name(lower.members[k].0)),
        runs_higher: h.len(),
        runs_lower: l.len(),
        mean_higher: mean(&h),
        mean_lower: mean(&l),
        a12,
        // A claim over each configuration shares its closest comparison's interval with the
        // exploratory row of that configuration (the same seed).
        a12_ci: a12_interval(
            &hs,
            &rivals[k],
            claim_seed(family, id, if each_lower { 150 + k as u64 } else { 1 }),
        )?,
        p,
        p_against,
        p_adjusted: 1.0,
        p_against_adjusted: 1.0,
        power_level,
        power_along_paper: along,
        power,
        runs_for_power,
    })
}

/// Each configuration of a pooled group against the other group (nothing when neither group is
/// pooled: the claim's own test is that comparison).
fn by_configuration(higher: &Group, lower: &Group, family: &str, id: &str) -> Vec<Pairwise> {
    let mut out = Vec::new();
    let mut push = |label: String, h: &[&[f64]], l: &[&[f64]], k: u64| {
        let (hp, lp): (Vec<f64>, Vec<f64>) = (h.concat(), l.concat());
        out.push(Pairwise {
            label,
            mean_higher: mean(&hp),
            mean_lower: mean(&lp),
            a12: a12(&hp, &lp).unwrap_or(0.5),
            a12_ci: a12_interval(h, l, claim_seed(family, id, 100 + k)).unwrap_or((0.0, 1.0)),
            p: p_both(&hp, &lp).map_or(1.0, |p| p.0),
        });
    };
    if higher.members.len() > 1 {
        for (k, (m, v)) in higher.members.iter().enumerate() {
            push(
                format!("{} > {}", config_name(*m), lower.label),
                &[v.as_slice()],
                &lower.strata(),
                k as u64,
            );
        }
    }
    if lower.members.len() > 1 {
        for (k, (m, v)) in lower.members.iter().enumerate() {
            push(
                format!("{} > {}", higher.label, config_name(*m)),
                &higher.strata(),
                &[v.as_slice()],
                50 + k as u64,
            );
        }
    }
    out
}

/// A cell's one-sided tests, both directions.
fn test_cell(label: &str, higher: Subnodes, lower: Subnodes, h: &[f64], l: &[f64]) -> CellTest {
    let (p, p_against) = p_both(h, l).unwrap_or((1.0, 1.0));
    CellTest {
        label: label.to_string(),
        higher,
        lower,
        mean_higher: mean(h),
        mean_lower: mean(l),
        p,
        p_against,
        p_adjusted: 1.0,
        p_against_adjusted: 1.0,
        a12: a12(h, l).unwrap_or(0.5),
        verdict: CellVerdict::NotSignificant,
    }
}
