//! How a family of claims is decided: each claim's one-sided Mann-Whitney test in both
//! directions (an intersection-union test for "best"), Holm over the family, A12 with its
//! stratified bootstrap interval, the verdict, the power and the runs 80 % power would need,
//! and the exploratory per-configuration and per-cell views (the module doc of `claims`).

use super::*;
use gnprl_stats::{
    Alternative, Combine, PowerTest, a12, bootstrap_a12_ci, holm, mann_whitney,
    resampled_power_each, runs_for_power,
};
use rayon::prelude::*;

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
pub(super) fn decide(summary: &ExperimentSummary, family: &str, drafts: Vec<Draft>) -> Vec<Claim> {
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
