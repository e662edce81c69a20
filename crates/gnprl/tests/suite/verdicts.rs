//! The paper's claims decided from numbers: synthetic reproductions in which a claim holds by
//! a wide margin, breaks, is untested or alike, and the verdict each gets.

use gnprl::{
    Cell, Claim, ConfigSummary, ExperimentSummary, FaultOrder, Measure, Subnodes, TRAINING,
    TestMode, Verdict, claims, moving_average,
};

const F: fn(u32) -> Subnodes = Subnodes::Fixed;

/// A synthetic reproduction of `runs` runs per configuration in which every claim of the paper
/// holds by a wide margin: each measure is a level per configuration plus a small per-run
/// jitter (the same for every configuration), the levels far enough apart that the runs of two
/// configurations never overlap.
fn synthetic(runs: u32) -> ExperimentSummary {
    let configs: Vec<Subnodes> = Subnodes::PAPER.to_vec();
    let mut cells = Vec::new();
    let mut push = |m: Subnodes, measure: Measure, level: f64| {
        let values = jittered(level, runs);
        let stats = gnprl_stats::MeanSd::of(values.iter().copied());
        cells.push(Cell {
            subnodes: m,
            measure,
            values,
            mean: stats.mean,
            sd: stats.sd,
            ci: (stats.mean, stats.mean),
        });
    };
    for &m in &configs {
        let k = match m {
            Subnodes::Fixed(k) => k,
            Subnodes::Adaptive => 6,
        };
        let sgnp = k == 1;
        for order in [FaultOrder::Paper, FaultOrder::Matched] {
            for test in ["sim1", "sim2"] {
                for row in 0..6 {
                    let level = match (sgnp, row) {
                        (true, 0) => 0.9,
                        (true, _) => 0.1,
                        (false, 0) => 0.5,
                        (false, 5) if k == 4 => 0.8,
                        (false, _) => 0.43 + 0.01 * k as f64,
                    };
                    push(m, Measure::table(test, order, row), level);
                }
            }
        }
        let train = match k {
            1 => 0.8,
            2 | 3 => 0.9,
            _ => 0.7,
        };
        push(
            m,
            Measure::new(TRAINING, "train", FaultOrder::Paper, TestMode::Learning, 0),
            train,
        );
        for (arena, level) in [(TRAINING, 0.8), ("u", if sgnp { 0.1 } else { 0.6 })] {
            push(
                m,
                Measure::new(arena, "clean", FaultOrder::Paper, TestMode::Learning, 0),
                level,
            );
        }
    }
    ExperimentSummary {
        preset: "synthetic".into(),
        runs,
        population: 600,
        generations: 500,
        steps: 1000,
        arena: "default".into(),
        open_loop: 0.05,
        open_loop_speeds: (10, 9),
        configs: configs
            .iter()
            .map(|&m| ConfigSummary {
                subnodes: m,
                runs,
                final_best: gnprl_stats::MeanSd::exact(0.8),
                best_per_generation: vec![gnprl_stats::MeanSd::exact(0.8)],
                sim1: Vec::new(),
                sim2: Vec::new(),
                sim1_curve: vec![0.1; 6],
                sim2_k5_curve: vec![0.1; 2],
                left_followers: 5,
                right_followers: 5,
            })
            .collect(),
        orders: vec![FaultOrder::Paper, FaultOrder::Matched],
        unseen: vec!["u".into()],
        cells,
        mechanism: Vec::new(),
    }
}

/// `runs` values spread evenly over [level, level + 0.005), in run order.
fn jittered(level: f64, runs: u32) -> Vec<f64> {
    (0..runs)
        .map(|r| level + 0.005 * f64::from(r) / f64::from(runs))
        .collect()
}

fn claim_of(summary: &ExperimentSummary, family: &str, id: &str) -> Claim {
    claims(summary)
        .into_iter()
        .find(|c| c.id == id && c.family == family)
        .unwrap_or_else(|| panic!("no claim {family}/{id}"))
}

fn verdict_of(summary: &ExperimentSummary, family: &str, id: &str) -> Verdict {
    claim_of(summary, family, id).verdict
}

/// Sets the per-run values of one measure of the configurations `ms` to `level` + the jitter.
fn set(s: &mut ExperimentSummary, ms: &[u32], measure: &Measure, level: f64) {
    let runs = s.runs;
    for &m in ms {
        let cell = s
            .cells
            .iter_mut()
            .find(|c| c.subnodes == F(m) && &c.measure == measure)
            .unwrap();
        cell.values = jittered(level, runs);
    }
}

#[test]
fn runs_that_bear_a_claim_out_by_a_wide_margin_support_it() {
    let summary = synthetic(10);
    let all = claims(&summary);
    let count = |family: &str| all.iter().filter(|c| c.family == family).count();
    // The four claims on fault-free rows and training are the paper order's only.
    assert_eq!(
        (count("paper"), count("matched"), count("unseen")),
        (10, 6, 1)
    );
    for claim in &all {
        let t = claim.test.as_ref().expect("every configuration ran");
        assert_eq!(
            claim.verdict,
            Verdict::Supported,
            "{}/{}: {t:?}",
            claim.family,
            claim.id
        );
        assert_eq!((t.a12, t.a12_ci), (1.0, (1.0, 1.0)), "{}", claim.id);
        assert_eq!(t.power, 1.0, "{}", claim.id);
        assert!(t.runs_for_power.is_some_and(|n| n <= 10), "{}", claim.id);
        // Holm's first step over both directions of the family's claims is the power's level.
        let m = if claim.family == "paper" {
            10.0
        } else {
            count(&claim.family) as f64
        };
        assert_eq!(t.power_level, 0.05 / (2.0 * m), "{}", claim.id);
        assert!(claim.cells.iter().all(|c| c.a12 == 1.0), "{}", claim.id);
        assert!(claim.by_configuration.iter().all(|c| c.a12 == 1.0));
    }
    // A pooled group is compared configuration by configuration too.
    let pooled = claim_of(&summary, "paper", "gnprl-beats-sgnp-sim1");
    assert_eq!(pooled.higher, "GNP-RL 2–5sub pooled");
    assert_eq!(pooled.test.as_ref().unwrap().runs_higher, 40);
    assert_eq!(pooled.by_configuration.len(), 4);
    assert_eq!(pooled.test.as_ref().unwrap().closest, None);
    // "Best" must hold against each configuration: the closest one is named.
    let best = claim_of(&summary, "paper", "four-subnodes-best-5-faults-sim1");
    assert_eq!(
        best.lower,
        "each of SGNP, GNP-RL 2sub, GNP-RL 3sub, GNP-RL 5sub"
    );
    let t = best.test.as_ref().unwrap();
    // Every comparison has A12 = 1: the first of them is the closest.
    assert_eq!(t.closest.as_deref(), Some("SGNP"));
    assert_eq!((t.runs_higher, t.runs_lower), (10, 10));
}

/// A claim over each configuration fails when one of them breaks it, however far the others
/// are behind; pooled, the same runs would support it.
#[test]
fn a_best_claim_needs_every_comparison() {
    let row5 = Measure::table("sim1", FaultOrder::Paper, 5);
    let mut s = synthetic(10);
    // 5 subnodes just above 4 subnodes' 0.8 at five faults; the others far below.
    set(&mut s, &[5], &row5, 0.81);
    let claim = claim_of(&s, "paper", "four-subnodes-best-5-faults-sim1");
    let t = claim.test.as_ref().unwrap();
    assert_eq!(claim.verdict, Verdict::Contradicted, "{t:?}");
    assert_eq!((t.closest.as_deref(), t.a12), (Some("GNP-RL 5sub"), 0.0));
    let pooled = claim
        .by_configuration
        .iter()
        .filter(|p| p.a12 == 1.0)
        .count();
    assert_eq!(pooled, 3, "{:?}", claim.by_configuration);
}

/// A run whose statistic is not a number leaves the claim untested, not decided.
#[test]
fn a_value_that_is_not_a_number_leaves_the_claim_untested() {
    let row0 = Measure::table("sim1", FaultOrder::Paper, 0);
    let mut s = synthetic(10);
    s.cells
        .iter_mut()
        .find(|c| c.subnodes == F(2) && c.measure == row0)
        .unwrap()
        .values[3] = f64::NAN;
    let claim = claim_of(&s, "paper", "sgnp-best-no-fault-sim1");
    assert_eq!(
        (claim.verdict, claim.test.is_none()),
        (Verdict::NotTested, true)
    );
    // The other claims of the family are still decided.
    assert_eq!(
        verdict_of(&s, "paper", "gnprl-beats-sgnp-sim1"),
        Verdict::Supported
    );
}

type Edit = Box<dyn Fn(&mut ExperimentSummary)>;

/// `(family, claim, the edit that makes its groups alike, the edit that reverses it)`.
fn verdict_cases() -> Vec<(&'static str, &'static str, Edit, Edit)> {
    let table = |test, row| Measure::table(test, FaultOrder::Paper, row);
    let matched = |row| Measure::table("sim1", FaultOrder::Matched, row);
    let train = || Measure::new(TRAINING, "train", FaultOrder::Paper, TestMode::Learning, 0);
    let unseen = || Measure::new("u", "clean", FaultOrder::Paper, TestMode::Learning, 0);
    vec![
        (
            "paper",
            "sgnp-best-no-fault-sim1",
            Box::new(move |s| set(s, &[1, 2, 3, 4, 5], &table("sim1", 0), 0.5)),
            Box::new(move |s| set(s, &[1], &table("sim1", 0), 0.2)),
        ),
        (
            "paper",
            "training-2-3-beat-sgnp",
            Box::new(move |s| set(s, &[1, 2, 3], &train(), 0.8)),
            Box::new(move |s| set(s, &[1], &train(), 0.95)),
        ),
        (
            "paper",
            "four-subnodes-best-5-faults-sim1",
            Box::new(move |s| set(s, &[1, 2, 3, 4, 5], &table("sim1", 5), 0.46)),
            Box::new(move |s| set(s, &[4], &table("sim1", 5), 0.05)),
        ),
        (
            "paper",
            "gnprl-beats-sgnp-sim2",
            Box::new(move |s| {
                for r in 1..6 {
                    set(s, &[1, 2, 3], &table("sim2", r), 0.45)
                }
            }),
            Box::new(move |s| {
                for r in 1..6 {
                    set(s, &[1], &table("sim2", r), 0.95)
                }
            }),
        ),
        (
            "matched",
            "gnprl-degrades-gracefully",
            Box::new(move |s| {
                set(s, &[1, 2, 3, 4, 5], &matched(0), 0.5);
                set(s, &[1, 2, 3, 4, 5], &matched(5), 0.4);
            }),
            Box::new(move |s| set(s, &[1], &matched(5), 1.9)),
        ),
        (
            "unseen",
            "unseen-arenas-keep-reward",
            Box::new(move |s| set(s, &[1], &unseen(), 0.6)),
            Box::new(move |s| set(s, &[1], &unseen(), 0.79)),
        ),
    ]
}

/// Alike groups are *inconclusive* with 10 runs (the A12 interval is wide) and *no meaningful
/// effect* with 80 (it is narrow, around 0.5); reversed groups are *contradicted*. The other
/// families' verdicts do not move.
#[test]
fn synthetic_runs_reach_each_of_the_four_verdicts() {
    for (family, id, alike, reverse) in verdict_cases() {
        let mut s = synthetic(10);
        alike(&mut s);
        let claim = claim_of(&s, family, id);
        let t = claim.test.as_ref().unwrap();
        assert_eq!(claim.verdict, Verdict::Inconclusive, "{id} alike: {t:?}");
        assert!(t.a12_ci.0 < 0.36 || t.a12_ci.1 > 0.64, "{id}: {t:?}");
        assert!(t.power < 0.5, "{id}: {t:?}");
        if family == "paper" && !id.starts_with("training") && !id.contains("no-fault") {
            assert_eq!(
                verdict_of(&s, "matched", id),
                Verdict::Supported,
                "{id} in matched"
            );
        }
        let mut s = synthetic(150);
        alike(&mut s);
        let claim = claim_of(&s, family, id);
        let t = claim.test.as_ref().unwrap();
        assert_eq!(
            claim.verdict,
            Verdict::NoMeaningfulEffect,
            "{id} alike, 150 runs: {t:?}"
        );
        assert!(0.36 <= t.a12_ci.0 && t.a12_ci.1 <= 0.64, "{id}: {t:?}");
        let mut s = synthetic(10);
        reverse(&mut s);
        let claim = claim_of(&s, family, id);
        assert_eq!(claim.verdict, Verdict::Contradicted, "{id} reversed");
        let t = claim.test.as_ref().unwrap();
        assert!(t.a12 < 0.5 && !t.power_along_paper, "{id}: {t:?}");
    }
}

/// An effect too small for the runs at hand: significant at 40 runs, not at 10, and the power
/// estimate of the 10 says how many would do.
#[test]
fn the_runs_for_80_percent_power_find_a_small_effect() {
    let row5 = Measure::table("sim1", FaultOrder::Paper, 5);
    // GNP-RL 4sub's runs at row 5 spread as the others', a third of them a little higher
    // (A12 about 0.65).
    let shift = |s: &mut ExperimentSummary| {
        let runs = s.runs as usize;
        set(s, &[1, 2, 3, 5], &row5, 0.46);
        let cell = s
            .cells
            .iter_mut()
            .find(|c| c.subnodes == F(4) && c.measure == row5)
            .unwrap();
        cell.values = (0..runs)
            .map(|r| {
                0.46 + 0.005 * ((r * 7919) % runs) as f64 / runs as f64
                    + if r % 3 == 0 { 0.002 } else { 0.0 }
            })
            .collect();
    };
    let mut few = synthetic(10);
    shift(&mut few);
    let small = claim_of(&few, "paper", "four-subnodes-best-5-faults-sim1");
    let t = small.test.as_ref().unwrap();
    assert_eq!(small.verdict, Verdict::Inconclusive, "{t:?}");
    let needed = t.runs_for_power.expect("within the grid");
    assert!(needed > 10, "{t:?}");
    let mut many = synthetic(needed);
    shift(&mut many);
    let claim = claim_of(&many, "paper", "four-subnodes-best-5-faults-sim1");
    assert_eq!(claim.verdict, Verdict::Supported, "{:?}", claim.test);
}

#[test]
fn claims_needing_a_missing_configuration_are_not_tested() {
    let mut summary = synthetic(10);
    summary.configs.retain(|c| c.subnodes != F(4));
    summary.cells.retain(|c| c.subnodes != F(4));
    for id in [
        "four-subnodes-best-5-faults-sim1",
        "gnprl-beats-sgnp-sim1",
        "sgnp-best-no-fault-sim1",
    ] {
        let claim = claim_of(&summary, "paper", id);
        assert_eq!(claim.verdict, Verdict::NotTested, "{id}");
        assert!(claim.test.is_none());
    }
    assert_eq!(
        verdict_of(&summary, "paper", "training-2-3-beat-sgnp"),
        Verdict::Supported
    );
}

#[test]
fn moving_average_is_trailing() {
    assert_eq!(
        moving_average(&[1.0, 3.0, 5.0, 7.0], 2),
        vec![1.0, 2.0, 4.0, 6.0]
    );
}
