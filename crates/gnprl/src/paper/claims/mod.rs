//! The paper's claims (docs/MODEL.md, "The claims"), each decided by a statistical test on the
//! runs, not by comparing means; the claim about unseen arenas (Simulation III); and the goals
//! of the adaptive configuration beyond the paper.
//!
//! A claim compares configurations in one or more *cells* (a table row, a training result, a
//! derived share). Each cell is a one-sided Mann-Whitney U test between the runs of the two
//! configurations, in the paper's direction and against it; the p-values of a *family* — the
//! claims of one fault order, the unseen-arena claim, the adaptive goals — are corrected with
//! Holm-Bonferroni, each direction on its own. A cell is **supported** when the paper's
//! direction is significant at 0.05 after correction, **contradicted** when the other direction
//! is, and **not significant** otherwise (with the direction of the means). A claim is supported
//! when all its cells are, contradicted when any is, not significant otherwise; its text says
//! "k of n supported, j contradicted". Each cell also carries the Vargha-Delaney A12 effect size.
//!
//! Invariant: every verdict is a function of the summary's per-run values only (tests flip them
//! with synthetic values).

mod goals;
mod paper;

pub(super) use goals::kept_in_unseen;

use super::summary::ExperimentSummary;
use crate::config::Subnodes;
use gnprl_stats::{Alternative, a12, holm, mann_whitney};
use serde::{Deserialize, Serialize};

/// Standard GNP: one subnode per node.
pub(super) const SGNP: Subnodes = Subnodes::Fixed(1);

/// The significance level, after correction.
pub(super) const ALPHA: f64 = 0.05;

/// How a claim, or one of its cells, stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Significant in the paper's direction after correction.
    Supported,
    /// Neither direction significant.
    NotSignificant,
    /// Significant against the paper's direction after correction.
    Contradicted,
    /// A configuration the claim needs was not run.
    NotTested,
}

impl Verdict {
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Supported => "supported",
            Verdict::NotSignificant => "not significant",
            Verdict::Contradicted => "contradicted",
            Verdict::NotTested => "not tested",
        }
    }
}

/// One cell of a claim: the paper says `higher` beats `lower` here.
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
    /// After Holm-Bonferroni over the family.
    pub p_adjusted: f64,
    pub p_against_adjusted: f64,
    /// P(a run of `higher` beats a run of `lower`) + half the ties.
    pub a12: f64,
    pub verdict: Verdict,
}

/// One claim with its verdict.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    pub id: String,
    /// The family its p-values are corrected in: `paper`, `matched`, ..., `unseen`, `adaptive`.
    pub family: String,
    pub statement: String,
    pub ours: String,
    pub paper: String,
    pub verdict: Verdict,
    pub cells: Vec<CellTest>,
    /// A goal of our own (the adaptive number of subnodes), not a claim of the paper.
    #[serde(default)]
    pub beyond_paper: bool,
}

impl Claim {
    pub fn supported(&self) -> usize {
        self.cells
            .iter()
            .filter(|c| c.verdict == Verdict::Supported)
            .count()
    }

    pub fn contradicted(&self) -> usize {
        self.cells
            .iter()
            .filter(|c| c.verdict == Verdict::Contradicted)
            .count()
    }
}

/// A claim before its test: the comparisons it makes.
pub(super) struct Draft {
    id: String,
    statement: String,
    paper: String,
    /// `(label, higher, lower, values of higher, values of lower)`; `None` if a configuration
    /// is missing.
    cells: Option<Vec<CellValues>>,
    beyond_paper: bool,
}

/// A cell before its test: `(label, higher, lower, values of higher, values of lower)`.
pub(super) type CellValues = (String, Subnodes, Subnodes, Vec<f64>, Vec<f64>);

/// Every claim of the report: the paper's claims in each reported fault order, the unseen-arena
/// claim, and the adaptive goals when that configuration ran.
pub fn claims(summary: &ExperimentSummary) -> Vec<Claim> {
    let mut out = Vec::new();
    for &order in &summary.orders {
        out.extend(decide(order.name(), paper::claims(summary, order)));
    }
    if !summary.unseen.is_empty() {
        out.extend(decide("unseen", vec![goals::unseen_claim(summary)]));
    }
    if summary.config(Subnodes::Adaptive).is_some() {
        out.extend(decide("adaptive", goals::adaptive_goals(summary)));
    }
    out
}

/// Tests every cell of a family, corrects its p-values, and decides.
fn decide(family: &str, drafts: Vec<Draft>) -> Vec<Claim> {
    let mut tested: Vec<Vec<CellTest>> = Vec::new();
    for d in &drafts {
        let cells = d.cells.as_deref().unwrap_or(&[]);
        tested.push(
            cells
                .iter()
                .map(|(label, higher, lower, h, l)| test_cell(label, *higher, *lower, h, l))
                .collect(),
        );
    }
    let p: Vec<f64> = tested.iter().flatten().map(|c| c.p).collect();
    let p_against: Vec<f64> = tested.iter().flatten().map(|c| c.p_against).collect();
    let adjusted = holm(&p).unwrap_or_else(|_| vec![1.0; p.len()]);
    let adjusted_against = holm(&p_against).unwrap_or_else(|_| vec![1.0; p.len()]);
    let mut k = 0;
    for cells in &mut tested {
        for c in cells.iter_mut() {
            c.p_adjusted = adjusted[k];
            c.p_against_adjusted = adjusted_against[k];
            c.verdict = if c.p_adjusted < ALPHA {
                Verdict::Supported
            } else if c.p_against_adjusted < ALPHA {
                Verdict::Contradicted
            } else {
                Verdict::NotSignificant
            };
            k += 1;
        }
    }
    drafts
        .into_iter()
        .zip(tested)
        .map(|(d, cells)| {
            let verdict = if d.cells.is_none() || cells.is_empty() {
                Verdict::NotTested
            } else if cells.iter().all(|c| c.verdict == Verdict::Supported) {
                Verdict::Supported
            } else if cells.iter().any(|c| c.verdict == Verdict::Contradicted) {
                Verdict::Contradicted
            } else {
                Verdict::NotSignificant
            };
            let mut claim = Claim {
                id: d.id,
                family: family.to_string(),
                statement: d.statement,
                ours: String::new(),
                paper: d.paper,
                verdict,
                cells,
                beyond_paper: d.beyond_paper,
            };
            claim.ours = ours_text(&claim);
            claim
        })
        .collect()
}

/// A cell's one-sided tests, both directions (degenerate samples give p = 1).
fn test_cell(label: &str, higher: Subnodes, lower: Subnodes, h: &[f64], l: &[f64]) -> CellTest {
    let p_of = |alternative| mann_whitney(h, l, alternative).map(|t| t.p).unwrap_or(1.0);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    CellTest {
        label: label.to_string(),
        higher,
        lower,
        mean_higher: mean(h),
        mean_lower: mean(l),
        p: p_of(Alternative::Greater),
        p_against: p_of(Alternative::Less),
        p_adjusted: 1.0,
        p_against_adjusted: 1.0,
        a12: a12(h, l).unwrap_or(0.5),
        verdict: Verdict::NotSignificant,
    }
}

/// `k of n supported, j contradicted; not significant: a in the paper's direction, b against`.
fn ours_text(claim: &Claim) -> String {
    let n = claim.cells.len();
    if n == 0 {
        return "–".to_string();
    }
    let (k, j) = (claim.supported(), claim.contradicted());
    let open: Vec<&CellTest> = claim
        .cells
        .iter()
        .filter(|c| c.verdict == Verdict::NotSignificant)
        .collect();
    let along = open.iter().filter(|c| c.mean_higher > c.mean_lower).count();
    let mut text = format!("{k} of {n} supported, {j} contradicted");
    if !open.is_empty() {
        text.push_str(&format!(
            "; not significant: {along} in the paper's direction, {} against",
            open.len() - along
        ));
    }
    if n == 1 {
        let c = &claim.cells[0];
        text.push_str(&format!(
            " ({:.3} vs {:.3}, A12 {:.2}, p {:.3})",
            c.mean_higher, c.mean_lower, c.a12, c.p_adjusted
        ));
    }
    text
}
