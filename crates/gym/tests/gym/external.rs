//! A run whose environments the caller steps: with the native environment and layout, the
//! native run's generations bit for bit, whatever the number of slots.

use super::small_config;
use gnp::Program;
use gnp::evolution::Run;
use gnprl_envs::{Action, Env};
use gnprl_gym::{
    ActionSpace, Evolution, Layout, MAX_ACTION_DIMENSIONS, MAX_DISCRETE_VALUES, ObservationSpace,
    PolicyAction, SlotStatus, task_of,
};
use proptest::prelude::*;

/// Generations of `Evolution` over `slots` copies of the native environment, stepped round
/// robin: each generation's row and the final population.
fn driven(
    config: &gnprl_gym::GymConfig,
    slots: usize,
    generations: u32,
) -> (Vec<[f64; 4]>, Vec<String>) {
    let layout = task_of(config).unwrap().layout().clone();
    let mut evolution = Evolution::new(config.gnp.clone(), config.seed, layout, slots).unwrap();
    let mut envs: Vec<Box<dyn Env>> = (0..slots)
        .map(|_| gnprl_envs::make(&config.env).unwrap())
        .collect();
    let mut rows = Vec::new();
    for _ in 0..generations {
        let mut busy = vec![false; slots];
        loop {
            for s in 0..slots {
                if !busy[s]
                    && let Some(seed) = evolution.start(s).unwrap()
                {
                    envs[s].reset(seed);
                    busy[s] = true;
                }
            }
            if !busy.iter().any(|&b| b) {
                break;
            }
            for s in 0..slots {
                if !busy[s] {
                    continue;
                }
                let obs: Vec<f64> = envs[s]
                    .observation()
                    .iter()
                    .map(|&x| f64::from(x))
                    .collect();
                let step = match evolution.act(s, &obs).unwrap() {
                    PolicyAction::Discrete(a) => envs[s].step(Action::Discrete(a)),
                    PolicyAction::Continuous(v) => envs[s].step(Action::Continuous(&v)),
                    PolicyAction::MultiDiscrete(_) => unreachable!(),
                }
                .unwrap();
                match evolution
                    .reward(s, step.reward, step.terminated, step.truncated)
                    .unwrap()
                {
                    SlotStatus::Continue => {}
                    SlotStatus::NextEpisode(seed) => {
                        envs[s].reset(seed);
                    }
                    SlotStatus::Finished => busy[s] = false,
                }
            }
        }
        assert!(evolution.generation_done());
        let row = evolution.advance().unwrap();
        rows.push([row.best, row.mean, row.median, row.worst]);
    }
    let population = evolution
        .population()
        .iter()
        .map(Program::to_json_string)
        .collect();
    (rows, population)
}

fn native(config: &gnprl_gym::GymConfig, generations: u32) -> (Vec<[f64; 4]>, Vec<String>) {
    let task = task_of(config).unwrap();
    let mut run = Run::new(config.gnp.clone(), task.layout().library(), config.seed);
    let mut rows = Vec::new();
    for _ in 0..generations {
        let s = run.advance(&task).stats;
        rows.push([s.best, s.mean, s.median, s.worst]);
    }
    (
        rows,
        run.population()
            .iter()
            .map(Program::to_json_string)
            .collect(),
    )
}

#[test]
fn an_externally_stepped_run_is_the_native_run_bit_for_bit() {
    for (id, episodes, shared) in [("CartPole-v1", 2, true), ("Pendulum-v1", 1, false)] {
        let mut config = small_config(id, 24, 3);
        config.gnp.episode.episodes = episodes;
        config.gnp.episode.shared_seeds = shared;
        let expected = native(&config, 3);
        for slots in [1, 5] {
            assert_eq!(driven(&config, slots, 3), expected, "{id}, {slots} slots");
        }
    }
}

#[test]
fn an_externally_stepped_adaptive_run_is_the_native_run_bit_for_bit() {
    // Pendulum-v1 pays costs (negative rewards), which the detector watches too; a short
    // warm-up, so that trouble and recoveries happen within its 200-step episodes.
    let mut config = small_config("Pendulum-v1", 16, 3);
    config.gnp.program.subnodes = gnp::Subnodes::Adaptive;
    config.gnp.adaptive.warmup = 20;
    config.gnp.adaptive.fast_window = 5;
    config.gnp.adaptive.slow_window = 40;
    config.gnp.adaptive.recover_hold = 10;
    let expected = native(&config, 2);
    for slots in [1, 3] {
        assert_eq!(driven(&config, slots, 2), expected, "{slots} slots");
    }
}

#[test]
fn an_external_layout_comes_from_the_spaces_and_bad_spaces_are_refused() {
    let layout = Layout::external(
        "Mine-v0",
        ObservationSpace::Box {
            names: vec!["x".into(), "v".into()],
            low: vec![-1.0, -3.0],
            high: vec![1.0, 3.0],
            measured: vec![false, true],
        },
        ActionSpace::MultiDiscrete { nvec: vec![3, 2] },
        1024,
        21,
    )
    .unwrap();
    let library = layout.library();
    assert_eq!(library.judgments().len(), 2);
    assert_eq!(library.processings().len(), 2);
    assert_eq!(
        (library.processings()[1].min, library.processings()[1].max),
        (0, 1)
    );
    assert_eq!(layout.actions.describe(1, 1), "action[1] = 1");
    let unbounded = Layout::external(
        "Mine-v0",
        ObservationSpace::Box {
            names: vec!["x".into()],
            low: vec![f64::NEG_INFINITY],
            high: vec![1.0],
            measured: vec![false],
        },
        ActionSpace::Discrete { n: 2 },
        1024,
        21,
    )
    .unwrap_err()
    .to_string();
    assert!(
        unbounded.contains("measure an unbounded feature"),
        "{unbounded}"
    );
    let mut evolution =
        Evolution::new(small_config("CartPole-v1", 10, 1).gnp, 1, layout, 2).unwrap();
    let message = evolution.act(1, &[0.0, 0.0]).unwrap_err().to_string();
    assert!(message.contains("start it first"), "{message}");
    let message = evolution.start(5).unwrap_err().to_string();
    assert!(message.contains("slot = 5"), "{message}");
    let seed = evolution.start(0).unwrap().unwrap();
    // A bad value names the environment, the value, the episode's seed and its steps so far.
    let message = evolution.act(0, &[0.0]).unwrap_err().to_string();
    assert_eq!(
        message,
        format!(
            "env Mine-v0: an observation of 1 values, for 2 features, after 0 steps of the episode with seed {seed} (slot 0)"
        )
    );
    let message = evolution.act(0, &[0.0, f64::INFINITY]).unwrap_err();
    assert!(message.is_bad_input());
    assert_eq!(
        message.to_string(),
        format!(
            "env Mine-v0: observation[1] (v) is inf, after 0 steps of the episode with seed {seed} (slot 0)"
        )
    );
    evolution.act(0, &[0.0, 0.0]).unwrap();
    evolution.reward(0, 1.0, false, false).unwrap();
    evolution.act(0, &[0.0, 0.0]).unwrap();
    let message = evolution.reward(0, f64::NAN, false, false).unwrap_err();
    assert_eq!(
        message.to_string(),
        format!(
            "env Mine-v0: the reward is NaN, after 2 steps of the episode with seed {seed} (slot 0)"
        )
    );
    assert!(evolution.advance().is_err());
}

#[test]
fn a_layout_that_could_not_drive_a_program_is_refused_not_a_panic() {
    let huge = Layout::external(
        "Huge-v0",
        ObservationSpace::Discrete { n: 1 << 40 },
        ActionSpace::Discrete { n: 2 },
        1024,
        21,
    )
    .unwrap_err()
    .to_string();
    assert!(
        huge.contains("Discrete(1099511627776) has 1099511627776 values")
            && huge.contains("at most 2147483647"),
        "{huge}"
    );
    let good = task_of(&small_config("Pendulum-v1", 10, 1))
        .unwrap()
        .layout()
        .clone();
    assert!(good.validate().is_ok());
    let mut text = serde_json::to_value(&good).unwrap();
    text["features"][0]["levels"] = 1.into();
    let bad: Layout = serde_json::from_value(text).unwrap();
    let message = bad.validate().unwrap_err().to_string();
    assert!(
        message.contains("feature 0") && message.contains("1 thresholds"),
        "{message}"
    );
    let mut text = serde_json::to_value(&good).unwrap();
    text["actions"]["grid"]["grid"][0] = serde_json::json!([]);
    let bad: Layout = serde_json::from_value(text).unwrap();
    let message = bad.validate().unwrap_err().to_string();
    assert!(
        message.contains("action dimension 0: 0 grid values"),
        "{message}"
    );
    let err = Evolution::new(small_config("Pendulum-v1", 10, 1).gnp, 1, bad, 1).unwrap_err();
    assert!(err.to_string().contains("grid values"), "{err}");
}

/// A discrete size as a space may declare it: anywhere up to 2^63, and often near the limit.
fn declared_size() -> impl Strategy<Value = u64> {
    prop_oneof![
        0u64..=1 << 63,
        (0u32..=63).prop_map(|k| 1u64 << k),
        (0u64..4).prop_map(|d| MAX_DISCRETE_VALUES - 1 + d),
        0u64..5,
    ]
}

/// `Discrete(n)` as the action (`action`) or the observation of an outside environment.
fn discrete_layout(n: u64, action: bool) -> Result<Layout, gnprl_gym::Error> {
    let (observation, action_space) = if action {
        (
            ObservationSpace::Box {
                names: vec!["x".into()],
                low: vec![0.0],
                high: vec![1.0],
                measured: vec![false],
            },
            ActionSpace::Discrete { n },
        )
    } else {
        (
            ObservationSpace::Discrete { n },
            ActionSpace::Discrete { n: 2 },
        )
    };
    Layout::external("Big-v0", observation, action_space, 16, 5)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Any `Discrete(n)` an environment declares, `n` up to 2^63, is either held in memory
    /// that does not grow with `n` (the layout is the same few hundred bytes) or refused with an
    /// error naming the space and the limit; never an allocation of `n` of anything.
    #[test]
    fn any_discrete_size_is_held_in_bounded_memory_or_refused_by_name(
        n in declared_size(),
        action in any::<bool>(),
    ) {
        match discrete_layout(n, action) {
            Ok(layout) => {
                prop_assert!((1..=MAX_DISCRETE_VALUES).contains(&n));
                let bytes = serde_json::to_string(&layout).unwrap().len();
                prop_assert!(bytes < 1000, "Discrete({}): a layout of {} bytes", n, bytes);
                let library = layout.library();
                // An action takes each of the n values; a judgment's threshold splits at least two.
                let (range, values) = if action {
                    (library.processings()[0], n)
                } else {
                    (library.judgments()[0], n.max(2))
                };
                prop_assert_eq!((range.min, range.max as u64), (0, values - 1));
            }
            Err(e) => {
                let message = e.to_string();
                prop_assert!(e.is_bad_input(), "{}", message);
                let role = if action { "action" } else { "observation" };
                let space = format!("env Big-v0: the {role} space Discrete({n})");
                prop_assert!(message.starts_with(&space), "{}", message);
                if n == 0 {
                    prop_assert!(message.ends_with("is empty"), "{}", message);
                } else {
                    prop_assert!(n > MAX_DISCRETE_VALUES, "{}", message);
                    prop_assert!(message.contains("at most 2147483647"), "{}", message);
                }
            }
        }
    }
}

#[test]
fn too_many_dimensions_are_refused_before_anything_is_made_of_them() {
    let wide = MAX_ACTION_DIMENSIONS as usize + 1;
    let message = Layout::external(
        "Wide-v0",
        ObservationSpace::Discrete { n: 3 },
        ActionSpace::MultiDiscrete {
            nvec: vec![2; wide],
        },
        16,
        5,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        message,
        "env Wide-v0: the action space MultiDiscrete of 1025 entries has 1025 dimensions; gnprl takes at most 1024 (each action dimension is a processing function)"
    );
    let message = Layout::external(
        "Wide-v0",
        ObservationSpace::Discrete { n: 3 },
        ActionSpace::MultiDiscrete {
            nvec: vec![3, 1 << 40],
        },
        16,
        5,
    )
    .unwrap_err()
    .to_string();
    assert!(
        message.contains("has an entry of 1099511627776 values; gnprl takes at most 2147483647"),
        "{message}"
    );
    let message = Layout::external(
        "Wide-v0",
        ObservationSpace::Discrete { n: 3 },
        ActionSpace::Box {
            low: vec![0.0],
            high: vec![1.0],
        },
        16,
        u32::MAX,
    )
    .unwrap_err()
    .to_string();
    assert!(
        message.contains("action_grid = 4294967295: expected 2 to 1048576"),
        "{message}"
    );
}
