//! A run whose environments the caller steps: with the native environment and layout, the
//! native run's generations bit for bit, whatever the number of slots.

use super::small_config;
use gnp::Program;
use gnp::evolution::Run;
use gnprl_envs::{Action, Env};
use gnprl_gym::{
    ActionSpace, Evolution, Layout, ObservationSpace, PolicyAction, SlotStatus, task_of,
};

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
    evolution.start(0).unwrap().unwrap();
    let message = evolution.act(0, &[0.0]).unwrap_err().to_string();
    assert!(
        message.contains("1 values, but Mine-v0 has 2 features"),
        "{message}"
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
    assert!(huge.contains("thresholds, expected 2 to 1048576"), "{huge}");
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
