//! gnprl-envs against Gymnasium itself, bit for bit: the reset observations and states of 107
//! seeds per id, whole recorded episodes (seeded and unseeded resets, stepped past their end),
//! CartPole with the semi-implicit integrator, and single steps from states set by hand. Each
//! comparison is of bit patterns (float32 observations, float64 states, float64 rewards) and
//! flags; the first mismatch fails with its id, episode, seed and step.

use super::common::{f32s, f64s, fixture, text, versions};
use gnprl_envs::{Action, CartPole, Env, IDS, Integrator, make};
use serde_json::Value;

fn is_continuous(id: &str) -> bool {
    matches!(id, "Pendulum-v1" | "MountainCarContinuous-v0")
}

/// The actions of an episode or a crafted case: digits for a discrete space, float32 hex for a
/// box (widened to f64; the environment rounds them back to the same float32).
fn actions(id: &str, encoded: &str) -> Vec<ActionValue> {
    if is_continuous(id) {
        f32s(encoded)
            .into_iter()
            .map(|a| ActionValue::Continuous(f64::from(a)))
            .collect()
    } else {
        encoded
            .bytes()
            .map(|b| ActionValue::Discrete(u64::from(b - b'0')))
            .collect()
    }
}

#[derive(Clone, Copy)]
enum ActionValue {
    Discrete(u64),
    Continuous(f64),
}

impl ActionValue {
    fn step(self, env: &mut dyn Env) -> gnprl_envs::Step {
        match self {
            ActionValue::Discrete(a) => env.step(Action::Discrete(a)),
            ActionValue::Continuous(a) => env.step(Action::Continuous(&[a])),
        }
        .expect("a recorded action is valid")
    }
}

fn same_f32s(ours: &[f32], theirs: &[f32]) -> bool {
    ours.len() == theirs.len()
        && ours
            .iter()
            .zip(theirs)
            .all(|(a, b)| a.to_bits() == b.to_bits())
}

fn same_f64s(ours: &[f64], theirs: &[f64]) -> bool {
    ours.len() == theirs.len()
        && ours
            .iter()
            .zip(theirs)
            .all(|(a, b)| a.to_bits() == b.to_bits())
}

/// Replays the recorded episodes of `episodes` on `env`, in order; returns the steps compared.
fn replay(id: &str, env: &mut dyn Env, episodes: &Value) -> usize {
    let n_obs = env.observation_space().dim();
    let n_state = env.state().len();
    let mut compared = 0;
    for (index, episode) in episodes.as_array().unwrap().iter().enumerate() {
        let seed = episode["seed"].as_u64();
        let place = |step: &str| {
            format!(
                "{id}, episode {index} (seed {seed:?}, policy {}), {step} (fixture from {})",
                episode["policy"],
                versions()
            )
        };
        let observation = match seed {
            Some(seed) => env.reset(seed).to_vec(),
            None => env.reset_unseeded().to_vec(),
        };
        let theirs = f32s(text(episode, "reset_obs"));
        assert!(
            same_f32s(&observation, &theirs),
            "{}: observation {observation:?}, Gymnasium's {theirs:?}",
            place("reset")
        );
        let theirs = f64s(text(episode, "reset_state"));
        assert!(
            same_f64s(env.state(), &theirs),
            "{}: state {:?}, Gymnasium's {theirs:?}",
            place("reset"),
            env.state()
        );

        let actions = actions(id, text(episode, "actions"));
        let observations = f32s(text(episode, "obs"));
        let states = f64s(text(episode, "state"));
        let rewards = f64s(text(episode, "reward"));
        let terminated = text(episode, "terminated").as_bytes();
        let truncated = text(episode, "truncated").as_bytes();
        assert_eq!(actions.len(), rewards.len());
        for (t, action) in actions.iter().enumerate() {
            let step = action.step(env);
            let at = || place(&format!("step {}", t + 1));
            let theirs = &observations[t * n_obs..(t + 1) * n_obs];
            assert!(
                same_f32s(env.observation(), theirs),
                "{}: observation {:?}, Gymnasium's {theirs:?}",
                at(),
                env.observation()
            );
            let theirs = &states[t * n_state..(t + 1) * n_state];
            assert!(
                same_f64s(env.state(), theirs),
                "{}: state {:?}, Gymnasium's {theirs:?}",
                at(),
                env.state()
            );
            assert_eq!(
                step.reward.to_bits(),
                rewards[t].to_bits(),
                "{}: reward {}, Gymnasium's {}",
                at(),
                step.reward,
                rewards[t]
            );
            assert_eq!(
                step.terminated,
                terminated[t] == b'1',
                "{}: terminated",
                at()
            );
            assert_eq!(step.truncated, truncated[t] == b'1', "{}: truncated", at());
            assert_eq!(
                env.elapsed_steps() as usize,
                t + 1,
                "{}: elapsed steps",
                at()
            );
            compared += 1;
        }
    }
    compared
}

fn replay_id(id: &str) {
    let mut env = make(id).unwrap();
    let compared = replay(id, env.as_mut(), &fixture()["episodes"][id]);
    assert!(
        compared > 3000,
        "{id}: only {compared} steps in the fixture"
    );
}

#[test]
fn cartpole_v1_episodes_equal_gymnasiums() {
    replay_id("CartPole-v1");
}

#[test]
fn mountain_car_v0_episodes_equal_gymnasiums() {
    replay_id("MountainCar-v0");
}

#[test]
fn acrobot_v1_episodes_equal_gymnasiums() {
    replay_id("Acrobot-v1");
}

#[test]
fn pendulum_v1_episodes_equal_gymnasiums() {
    replay_id("Pendulum-v1");
}

#[test]
fn mountain_car_continuous_v0_episodes_equal_gymnasiums() {
    replay_id("MountainCarContinuous-v0");
}

#[test]
fn cartpole_semi_implicit_episodes_equal_gymnasiums() {
    let mut env = CartPole::new();
    env.set_integrator(Integrator::SemiImplicitEuler);
    let compared = replay(
        "CartPole-v1",
        &mut env,
        &fixture()["cartpole_semi_implicit"],
    );
    assert!(compared > 500);
}

#[test]
fn resets_equal_gymnasiums_for_every_seed() {
    for id in IDS {
        let resets = &fixture()["resets"][id];
        let mut env = make(id).unwrap();
        let seeds = resets["seeds"].as_array().unwrap();
        assert!(seeds.len() > 100);
        for (i, seed) in seeds.iter().enumerate() {
            let seed = seed.as_u64().unwrap();
            let observation = env.reset(seed).to_vec();
            let theirs = f32s(resets["obs"][i].as_str().unwrap());
            assert!(
                same_f32s(&observation, &theirs),
                "{id}, reset(seed={seed}): observation {observation:?}, Gymnasium's {theirs:?}"
            );
            let theirs = f64s(resets["state"][i].as_str().unwrap());
            assert!(
                same_f64s(env.state(), &theirs),
                "{id}, reset(seed={seed}): state {:?}, Gymnasium's {theirs:?}",
                env.state()
            );
        }
    }
}

#[test]
fn steps_from_states_set_by_hand_equal_gymnasiums() {
    for id in IDS {
        let mut env = make(id).unwrap();
        for (i, case) in fixture()["crafted"][id]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            env.reset(0);
            env.set_state(&f64s(text(case, "from"))).unwrap();
            let action = actions(id, text(case, "action"))[0];
            let step = action.step(env.as_mut());
            let at = format!("{id}, crafted case {i} from {:?}", f64s(text(case, "from")));
            let theirs = f32s(text(case, "obs"));
            assert!(
                same_f32s(env.observation(), &theirs),
                "{at}: observation {:?}, Gymnasium's {theirs:?}",
                env.observation()
            );
            let theirs = f64s(text(case, "state"));
            assert!(
                same_f64s(env.state(), &theirs),
                "{at}: state {:?}, Gymnasium's {theirs:?}",
                env.state()
            );
            let theirs = f64s(text(case, "reward"))[0];
            assert_eq!(
                step.reward.to_bits(),
                theirs.to_bits(),
                "{at}: reward {} vs {theirs}",
                step.reward
            );
            assert_eq!(
                step.terminated,
                case["terminated"].as_bool().unwrap(),
                "{at}: terminated"
            );
            assert!(!step.truncated, "{at}: truncated");
        }
    }
}

/// The fixture exercises what it was made to: termination, truncation, stepping past both, the
/// walls and the speed limits (counted by `tools/reference.py` as it recorded).
#[test]
fn the_fixture_reaches_every_branch() {
    let wanted: &[(&str, &[&str])] = &[
        (
            "CartPole-v1",
            &[
                "episode: terminated",
                "episode: truncated",
                "after end: terminated",
                "after end: truncated",
            ],
        ),
        (
            "MountainCar-v0",
            &[
                "episode: terminated",
                "episode: truncated",
                "episode: left wall",
                "after end: speed limit",
            ],
        ),
        (
            "Acrobot-v1",
            &[
                "episode: terminated",
                "episode: truncated",
                "after end: speed limit",
            ],
        ),
        (
            "Pendulum-v1",
            &[
                "episode: truncated",
                "episode: speed limit",
                "episode: torque clipped",
            ],
        ),
        (
            "MountainCarContinuous-v0",
            &[
                "episode: terminated",
                "episode: truncated",
                "episode: left wall",
                "episode: force clipped",
                "episode: force at bound",
                "after end: speed limit",
            ],
        ),
    ];
    for (id, events) in wanted {
        let coverage = &fixture()["coverage"][*id];
        for event in *events {
            assert!(
                coverage[*event].as_u64().unwrap_or(0) > 0,
                "{id}: no {event:?} in the fixture"
            );
        }
    }
}
