//! A12's bootstrap interval over stratified groups and the power of the Mann-Whitney test by
//! resampling: their documented procedures written out again, determinism, bounds, and the
//! cases whose answer is known (groups that never overlap, groups that are the same).

use gnprl_stats::{
    Alternative, Combine, PowerTest, StatsError, a12, bootstrap_a12_ci, mann_whitney,
    resampled_power, resampled_power_each, runs_for_power,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};

/// A12 by counting every pair, as its definition reads.
fn a12_by_pairs(x: &[f64], y: &[f64]) -> f64 {
    let mut twice = 0usize;
    for &a in x {
        for &b in y {
            twice += if a > b {
                2
            } else if a == b {
                1
            } else {
                0
            };
        }
    }
    twice as f64 / (2 * x.len() * y.len()) as f64
}

fn draw(strata: &[&[f64]], n: Option<usize>, rng: &mut rand_pcg::Pcg64Mcg) -> Vec<f64> {
    let mut out = Vec::new();
    for s in strata {
        for _ in 0..n.unwrap_or(s.len()) {
            out.push(s[rng.random_range(0..s.len())]);
        }
    }
    out
}

/// The `bootstrap_a12_ci` procedure of its documentation, with A12 counted pair by pair.
fn documented_a12_ci(x: &[&[f64]], y: &[&[f64]], resamples: usize, seed: u64) -> (f64, f64) {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut a: Vec<f64> = (0..resamples)
        .map(|_| {
            let xs = draw(x, None, &mut rng);
            let ys = draw(y, None, &mut rng);
            a12_by_pairs(&xs, &ys)
        })
        .collect();
    a.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let h = (resamples - 1) as f64 * p;
        let i = h.floor() as usize;
        if i + 1 >= resamples {
            return a[resamples - 1];
        }
        a[i] + (h - i as f64) * (a[i + 1] - a[i])
    };
    (q(0.025), q(0.975))
}

proptest! {
    /// A12 from the binary searches equals the pair count, ties and signed zeros included.
    #[test]
    fn a12_equals_the_pair_count(
        x in prop::collection::vec(prop_oneof![Just(0.0), Just(-0.0), Just(1.0), -3.0..3.0f64], 1..40),
        y in prop::collection::vec(prop_oneof![Just(0.0), Just(-0.0), Just(1.0), -3.0..3.0f64], 1..40),
    ) {
        prop_assert_eq!(a12(&x, &y).unwrap(), a12_by_pairs(&x, &y));
    }

    /// The interval follows the documented procedure, is ordered, within [0, 1], and the same on a
    /// second call.
    #[test]
    fn a12_interval_is_the_documented_procedure(
        x1 in prop::collection::vec(0.0..1.0f64, 1..12),
        x2 in prop::collection::vec(0.0..1.0f64, 1..12),
        y in prop::collection::vec(0.0..1.0f64, 1..12),
        seed in any::<u64>(),
    ) {
        let (x, y): (&[&[f64]], &[&[f64]]) = (&[&x1, &x2], &[&y]);
        let got = bootstrap_a12_ci(x, y, 200, 0.95, seed).unwrap();
        prop_assert_eq!(got, bootstrap_a12_ci(x, y, 200, 0.95, seed).unwrap());
        let want = documented_a12_ci(x, y, 200, seed);
        prop_assert!((got.0 - want.0).abs() <= 1e-12 && (got.1 - want.1).abs() <= 1e-12,
            "{:?} vs {:?}", got, want);
        prop_assert!(0.0 <= got.0 && got.0 <= got.1 && got.1 <= 1.0);
    }
}

#[test]
fn groups_that_never_overlap_or_never_differ_have_a_point_interval() {
    let low: &[f64] = &[0.1, 0.2, 0.3];
    let high: &[f64] = &[0.7, 0.8, 0.9];
    assert_eq!(
        bootstrap_a12_ci(&[high, high], &[low], 500, 0.95, 1).unwrap(),
        (1.0, 1.0)
    );
    assert_eq!(
        bootstrap_a12_ci(&[low], &[high], 500, 0.95, 1).unwrap(),
        (0.0, 0.0)
    );
    let same: &[f64] = &[0.5, 0.5, 0.5];
    assert_eq!(
        bootstrap_a12_ci(&[same], &[same], 500, 0.95, 1).unwrap(),
        (0.5, 0.5)
    );
}

/// Strata are resampled each on its own: a stratum of one value always contributes it, so a
/// group of a constant stratum and a higher one never drops below the other group's share.
#[test]
fn a_pooled_group_keeps_its_make_up() {
    let top: &[f64] = &[10.0];
    let low: &[f64] = &[0.0, 0.1, 0.2, 0.3];
    let mid: &[f64] = &[0.15; 4];
    // x = one run at 10 and four low runs; y = four runs at 0.15. A12 is at least 1·4/(5·4) = 0.2
    // from the run at 10 in every resample.
    let (lo, hi) = bootstrap_a12_ci(&[top, low], &[mid], 2000, 0.95, 7).unwrap();
    assert!(lo >= 0.2 && hi <= 1.0 && lo < hi, "({lo}, {hi})");
}

#[test]
fn bad_groups_are_errors_naming_the_group() {
    let ok: &[f64] = &[1.0, 2.0];
    let empty: &[f64] = &[];
    let nan: &[f64] = &[1.0, f64::NAN];
    assert_eq!(
        bootstrap_a12_ci(&[], &[ok], 10, 0.95, 1),
        Err(StatsError::Empty { which: "x" })
    );
    assert_eq!(
        bootstrap_a12_ci(&[ok], &[ok, empty], 10, 0.95, 1),
        Err(StatsError::Empty { which: "y" })
    );
    assert_eq!(
        bootstrap_a12_ci(&[ok], &[ok, nan], 10, 0.95, 1),
        Err(StatsError::NaN {
            which: "y",
            index: 3
        })
    );
    assert_eq!(
        bootstrap_a12_ci(&[ok], &[ok], 0, 0.95, 1),
        Err(StatsError::NoResamples)
    );
    let test = PowerTest {
        alternative: Alternative::Greater,
        level: 1.5,
        simulations: 10,
        seed: 1,
    };
    assert_eq!(
        resampled_power(&[ok], &[ok], 5, &test),
        Err(StatsError::InvalidAlpha(1.5))
    );
}

fn test(level: f64, simulations: usize) -> PowerTest {
    PowerTest {
        alternative: Alternative::Greater,
        level,
        simulations,
        seed: 3,
    }
}

/// The power is the share of resampled experiments (n per stratum) the test finds significant,
/// exactly as documented.
#[test]
fn power_is_the_documented_share_of_significant_resamples() {
    let x1: &[f64] = &[0.5, 0.62, 0.71, 0.4, 0.66];
    let x2: &[f64] = &[0.55, 0.3, 0.8];
    let y: &[f64] = &[0.35, 0.5, 0.42, 0.6, 0.28, 0.45];
    let t = test(0.05, 300);
    for n in [3, 10, 25] {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(t.seed);
        let mut hits = 0;
        for _ in 0..t.simulations {
            let xs = draw(&[x1, x2], Some(n), &mut rng);
            let ys = draw(&[y], Some(n), &mut rng);
            if mann_whitney(&xs, &ys, Alternative::Greater).unwrap().p <= t.level {
                hits += 1;
            }
        }
        let want = hits as f64 / t.simulations as f64;
        assert_eq!(
            resampled_power(&[x1, x2], &[y], n, &t).unwrap(),
            want,
            "n = {n}"
        );
    }
}

#[test]
fn power_grows_with_runs_and_the_grid_finds_the_first_that_suffices() {
    let x: &[f64] = &[0.5, 0.62, 0.71, 0.4, 0.66, 0.58, 0.49, 0.7];
    let y: &[f64] = &[0.35, 0.5, 0.42, 0.6, 0.28, 0.45, 0.52, 0.39];
    let t = test(0.005, 400);
    let small = resampled_power(&[x], &[y], 5, &t).unwrap();
    let large = resampled_power(&[x], &[y], 60, &t).unwrap();
    assert!(small < 0.5 && large > 0.95, "{small} {large}");
    let grid = [5, 10, 20, 30, 40, 60, 80];
    let (n, power) = runs_for_power(&[x], &[&[y]], &grid, 0.8, &t, Combine::Every)
        .unwrap()
        .unwrap();
    assert!(power >= 0.8);
    // Every smaller n of the grid falls short, and each estimate is that n's own.
    for &m in grid.iter().filter(|&&m| m < n) {
        assert!(resampled_power(&[x], &[y], m, &t).unwrap() < 0.8, "n = {m}");
    }
    assert_eq!(resampled_power(&[x], &[y], n, &t).unwrap(), power);
    assert_eq!(
        runs_for_power(&[x], &[&[y]], &[5], 0.8, &t, Combine::Every).unwrap(),
        None
    );
}

/// With no difference between the groups the test is significant about as often as its level.
#[test]
fn without_an_effect_power_is_the_level() {
    let x: &[f64] = &[0.35, 0.5, 0.42, 0.6, 0.28, 0.45, 0.52, 0.39, 0.61, 0.33];
    let power = resampled_power(&[x], &[x], 30, &test(0.05, 2000)).unwrap();
    assert!((0.02..=0.08).contains(&power), "{power}");
    // And the other direction of a clear effect has none.
    let high: Vec<f64> = x.iter().map(|v| v + 0.5).collect();
    assert_eq!(
        resampled_power(&[x], &[&high], 20, &test(0.05, 200)).unwrap(),
        0.0
    );
}

/// Against several groups: "every test significant" is as weak as its weakest comparison, "any
/// test significant after Bonferroni" as strong as its strongest.
#[test]
fn several_groups_combine_every_or_any() {
    let x: &[f64] = &[0.5, 0.62, 0.71, 0.4, 0.66, 0.58, 0.49, 0.7];
    let low: Vec<f64> = x.iter().map(|v| v - 1.0).collect();
    let t = test(0.05, 300);
    let (far, same): (&[&[f64]], &[&[f64]]) = (&[&low], &[x]);
    // Against a group far below and one like x: not every test succeeds, one always does.
    let every = resampled_power_each(&[x], &[far, same], 20, &t, Combine::Every).unwrap();
    let any = resampled_power_each(&[x], &[far, same], 20, &t, Combine::AnyBonferroni).unwrap();
    assert!(every < 0.15 && any == 1.0, "{every} {any}");
    // With one group both are the plain power.
    let one = resampled_power(&[x], far, 5, &t).unwrap();
    for c in [Combine::Every, Combine::AnyBonferroni] {
        assert_eq!(resampled_power_each(&[x], &[far], 5, &t, c).unwrap(), one);
    }
    assert_eq!(
        resampled_power_each(&[x], &[], 5, &t, Combine::Every),
        Err(StatsError::Empty { which: "y" })
    );
}
