//! The trouble detector's rules on scripted reward sequences, and the adaptive executor.

use super::{Event, Script};
use gnp::{
    AdaptiveConfig, ExecParams, GnpConfig, NodeId, Program, ProgramConfig, Signal, Subnodes,
    TroubleDetector, run_episode, seed,
};
use rand::Rng;

fn config() -> AdaptiveConfig {
    AdaptiveConfig::default()
}

/// The paper's configuration with adaptive subnodes.
fn adaptive_gnp() -> GnpConfig {
    let mut g = GnpConfig::paper(4);
    g.program.subnodes = Subnodes::Adaptive;
    g
}

/// Feeds `rewards` and returns the (1-based) steps at which each signal other than Steady came.
fn signals(rewards: impl IntoIterator<Item = f64>, config: AdaptiveConfig) -> Vec<(usize, Signal)> {
    let mut d = TroubleDetector::new(config);
    rewards
        .into_iter()
        .enumerate()
        .filter_map(|(i, r)| match d.observe(r) {
            Signal::Steady => None,
            s => Some((i + 1, s)),
        })
        .collect()
}

fn repeat(value: f64, n: usize) -> impl Iterator<Item = f64> {
    std::iter::repeat_n(value, n)
}

#[test]
fn steady_rewards_never_signal_trouble() {
    assert_eq!(signals(repeat(0.5, 3000), config()), vec![]);
    let noisy = (0..3000u32).map(|i| if i.is_multiple_of(2) { 0.35 } else { 0.65 });
    assert_eq!(signals(noisy, config()), vec![]);
    // Slow drift is not trouble either: 0.5 down to 0.4 over 3000 steps.
    let drift = (0..3000).map(|i| 0.5 - 0.1 * f64::from(i) / 3000.0);
    assert_eq!(signals(drift, config()), vec![]);
}

#[test]
fn a_sudden_drop_is_trouble_soon_after() {
    let s = signals(repeat(0.5, 500).chain(repeat(0.1, 500)), config());
    assert_eq!(s.len(), 1, "{s:?}");
    let (step, signal) = s[0];
    assert_eq!(signal, Signal::Trouble);
    // The fast average (50 steps) falls below 0.7 × 0.5 within about 50 · ln(0.4/0.25) steps.
    assert!((501..=560).contains(&step), "trouble at step {step}");
}

#[test]
fn recovery_retires_the_alternatives() {
    let rewards = repeat(0.5, 500)
        .chain(repeat(0.0, 200))
        .chain(repeat(0.5, 400));
    let s = signals(rewards, config());
    assert_eq!(s.len(), 2, "{s:?}");
    assert_eq!(s[0].1, Signal::Trouble);
    assert_eq!(s[1].1, Signal::Recovered);
    // Back at 0.5 from step 701: the fast average reaches 0.9 × 0.5 within ~115 steps, then the
    // recovery must hold for 100 steps.
    assert!(
        (800..=950).contains(&s[1].0),
        "recovered at step {}",
        s[1].0
    );
}

#[test]
fn no_trouble_during_warmup_or_below_the_minimum_baseline() {
    // Drop at step 100, before the 200-step warm-up: nothing until the warm-up ends; by then the
    // slow average has come down too, but is still well above the fast one.
    let s = signals(repeat(0.5, 100).chain(repeat(0.0, 900)), config());
    assert!(s.iter().all(|&(step, _)| step > 200), "{s:?}");
    // Nothing to lose: a baseline below min_baseline never signals.
    assert_eq!(
        signals(repeat(0.01, 500).chain(repeat(0.0, 500)), config()),
        vec![]
    );
}

#[test]
fn negative_rewards_are_watched_as_positive_ones_are() {
    // A cost of −1 a step (MountainCar-v0's reward), steady or noisy, is no trouble.
    assert_eq!(signals(repeat(-1.0, 3000), config()), vec![]);
    let noisy = (0..3000u32).map(|i| if i.is_multiple_of(2) { -0.7 } else { -1.3 });
    assert_eq!(signals(noisy, config()), vec![]);
    // The cost doubling is trouble about when losing the whole of a positive reward is, and
    // the cost falling back a recovery about when the reward comes back (not at the same
    // step: the threshold moves with the baseline's size, which shrinks in one case and grows
    // in the other).
    let costs = repeat(-1.0, 500)
        .chain(repeat(-2.0, 200))
        .chain(repeat(-1.0, 400));
    let gains = repeat(1.0, 500)
        .chain(repeat(0.0, 200))
        .chain(repeat(1.0, 400));
    let s = signals(costs, config());
    assert_eq!(
        s.iter().map(|x| x.1).collect::<Vec<_>>(),
        [Signal::Trouble, Signal::Recovered],
        "{s:?}"
    );
    let mirrored = signals(gains, config());
    assert_eq!(s.len(), mirrored.len());
    for (cost, gain) in s.iter().zip(&mirrored) {
        assert!(
            cost.1 == gain.1 && cost.0.abs_diff(gain.0) <= 10,
            "{s:?} {mirrored:?}"
        );
    }
    assert!((501..=560).contains(&s[0].0), "trouble at step {}", s[0].0);
    // A cost that only grows less than the drop allowed (−1 to −1.2) is no trouble either.
    assert_eq!(
        signals(repeat(-1.0, 500).chain(repeat(-1.2, 500)), config()),
        vec![]
    );
}

#[test]
fn a_lasting_drop_becomes_the_new_baseline_after_patience() {
    let c = AdaptiveConfig {
        patience: 300,
        ..config()
    };
    let s = signals(repeat(0.5, 500).chain(repeat(0.2, 1500)), c);
    assert_eq!(
        s.iter().map(|x| x.1).collect::<Vec<_>>(),
        [Signal::Trouble, Signal::Recovered]
    );
    let trouble = s[0].0;
    assert!(
        s[1].0 >= trouble + 300,
        "not before patience runs out: {s:?}"
    );
}

#[test]
fn bad_adaptive_values_are_rejected_naming_the_key() {
    let mut g = adaptive_gnp();
    g.adaptive = AdaptiveConfig {
        base_subnodes: 4,
        ..config()
    };
    assert!(
        g.validate()
            .unwrap_err()
            .to_string()
            .contains("adaptive.base_subnodes = 4")
    );
    g.adaptive = AdaptiveConfig {
        fast_window: 400,
        ..config()
    };
    assert!(
        g.validate()
            .unwrap_err()
            .to_string()
            .contains("adaptive.fast_window = 400")
    );
    g.adaptive = AdaptiveConfig {
        trouble_drop: 1.5,
        ..config()
    };
    assert!(
        g.validate()
            .unwrap_err()
            .to_string()
            .contains("adaptive.trouble_drop = 1.5")
    );
    g.adaptive = config();
    g.validate().unwrap();
    // A fixed number of subnodes does not read the adaptive section.
    g.program.subnodes = Subnodes::Fixed(4);
    g.adaptive.base_subnodes = 4;
    g.validate().unwrap();
}

/// Which subnodes (identified by their function) node 1 ran in each window of `window` steps.
fn subnodes_used(task: &Script, window: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    for chunk in task.steps_log().chunks(window) {
        let mut used: Vec<usize> = chunk
            .iter()
            .filter_map(|step| match step.first() {
                Some(Event::Process { function, .. }) => Some(*function),
                _ => None,
            })
            .collect();
        used.sort_unstable();
        used.dedup();
        out.push(used);
    }
    out
}

/// P1 (4 subnodes, functions 0..3) <-> P2; one step = P1 then P2. Rewards: 1 for 400 steps, 0
/// for 200 (trouble), 1 again for 600 (recovery). The task, the program and an adaptive
/// episode's parameters (ε 0.1, raised to 0.5 in trouble, 1,200 steps).
fn trouble_then_recovery() -> (Script, Program, ExecParams) {
    let mut task = Script::new(1, 4, 2);
    task.rewards = repeat(1.0, 400)
        .chain(repeat(0.0, 200))
        .chain(repeat(1.0, 600))
        .collect();
    let shape = ProgramConfig {
        judgment_nodes: 0,
        processing_nodes: 2,
        subnodes: Subnodes::Fixed(4),
    };
    let mut p = Program::blank(&shape, &task.library);
    for s in 0..4 {
        p.set_subnode(NodeId(1), s, s, 0, &[NodeId(2)]);
        p.set_subnode(NodeId(2), s, 0, 0, &[NodeId(1)]);
    }
    p.set_start_next(NodeId(1));
    let mut gnp = adaptive_gnp();
    gnp.adaptive = AdaptiveConfig {
        epsilon_boost: 0.5,
        ..config()
    };
    gnp.learning.epsilon = 0.1;
    gnp.episode.steps = 1200;
    (task, p, ExecParams::from_config(&gnp))
}

#[test]
fn the_executor_opens_the_alternatives_in_trouble_and_retires_them_after() {
    let (mut task, mut p, params) = trouble_then_recovery();
    run_episode(&mut p, &mut task, &params, &mut seed::rng(3), &mut ());
    let used = subnodes_used(&task, 100);
    // Steps 1-400: only the two selectable subnodes.
    for w in &used[..4] {
        assert!(w.iter().all(|&f| f < 2), "before trouble: {used:?}");
    }
    // In trouble (from about step 430) the other two are tried.
    let tried: Vec<usize> = used[4..7].concat();
    assert!(
        tried.iter().any(|&f| f >= 2),
        "alternatives never tried: {used:?}"
    );
    // After recovery (by step ~950) only two subnodes are selectable again.
    let last: Vec<usize> = used[10..].concat();
    let mut distinct = last.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert!(
        distinct.len() <= 2,
        "retired alternatives still chosen: {used:?}"
    );
}

#[test]
fn an_adaptive_episode_stepped_from_outside_is_the_episode_run_episode_runs() {
    // The program and rewards of `trouble_then_recovery` (trouble, then recovery), run by `run_episode`
    // and stepped from outside by a `Stepper`: the same calls to the task, the same Q values
    // bit for bit, the same draws from the stream.
    let (task, p, params) = trouble_then_recovery();
    for seed in 0..4 {
        let (mut a, mut b) = (p.clone(), p.clone());
        let (mut task_a, mut task_b) = (task.clone(), task.clone());
        let (mut rng_a, mut rng_b) = (seed::rng(seed), seed::rng(seed));
        let outcome = run_episode(&mut a, &mut task_a, &params, &mut rng_a, &mut ());
        let mut stepper = gnp::Stepper::new(&b, &params, &mut rng_b);
        let (mut total, mut troubled) = (0.0, 0);
        for _ in 0..params.steps {
            stepper.act(&mut b, &mut task_b, &mut rng_b);
            let reward = gnp::Task::end_step(&mut task_b, 0);
            stepper.reward(&mut b, reward, None);
            total += reward;
            troubled += u32::from(stepper.in_trouble());
        }
        assert!(troubled > 0, "seed {seed}: the detector never saw trouble");
        assert!(!stepper.in_trouble(), "seed {seed}: never recovered");
        assert_eq!(
            (outcome.total_reward, outcome.steps),
            (total, stepper.step())
        );
        assert_eq!(task_a.log, task_b.log, "seed {seed}");
        let bits = |p: &Program| p.q_values().iter().map(|q| q.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "seed {seed}");
        assert_eq!(a, b, "seed {seed}: the subnodes' order after the recovery");
        assert_eq!(rng_a.next_u64(), rng_b.next_u64(), "seed {seed}");
    }
}
