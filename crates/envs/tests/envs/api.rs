//! The interface around the arithmetic: `make` and its errors, the spaces and names each
//! environment declares, the errors of invalid actions and calls (never a panic, the environment
//! left as it was), reproducibility, and Gymnasium's episode bookkeeping (time limit, steps
//! after the end, unseeded resets).

use gnprl_envs::{
    Acrobot, Action, CartPole, EnvError, IDS, MountainCar, MountainCarContinuous, Pendulum, SPECS,
    Space, make, spec,
};

/// The registry describes exactly the ids `make` builds, in order, each with the episode limit
/// its environment truncates at; an unknown id is refused as `make` refuses it.
#[test]
fn every_spec_is_its_environment_s_registration() {
    let ids: Vec<&str> = SPECS.iter().map(|s| s.id).collect();
    assert_eq!(ids, IDS);
    for id in IDS {
        let spec = spec(id).unwrap();
        assert_eq!(spec.id, id);
        assert_eq!(
            spec.max_episode_steps,
            make(id).unwrap().max_episode_steps()
        );
    }
    assert_eq!(spec("CartPole-v1").unwrap().reward_threshold, Some(475.0));
    assert_eq!(spec("Pendulum-v1").unwrap().reward_threshold, None);
    assert_eq!(
        spec("CartPole-v0").unwrap_err(),
        make("CartPole-v0").err().unwrap()
    );
}

#[test]
fn make_builds_every_id_and_names_an_unknown_one() {
    for id in IDS {
        assert_eq!(make(id).unwrap().id(), id);
    }
    let Err(error) = make("CartPole-v0") else {
        panic!("CartPole-v0 is not provided");
    };
    assert_eq!(
        error,
        EnvError::UnknownId {
            id: "CartPole-v0".into(),
            known: &IDS,
        }
    );
    let message = error.to_string();
    assert!(message.contains("\"CartPole-v0\""), "{message}");
    for id in IDS {
        assert!(message.contains(id), "{message} lists {id}");
    }
    assert!(make("cartpole-v1").is_err(), "ids match exactly");
}

#[test]
fn spaces_and_names_agree_with_the_observations() {
    let expected: [(&str, usize, Space); 5] = [
        ("CartPole-v1", 4, Space::Discrete { n: 2 }),
        ("MountainCar-v0", 2, Space::Discrete { n: 3 }),
        ("Acrobot-v1", 6, Space::Discrete { n: 3 }),
        (
            "Pendulum-v1",
            3,
            Space::Box {
                low: vec![-2.0],
                high: vec![2.0],
            },
        ),
        (
            "MountainCarContinuous-v0",
            2,
            Space::Box {
                low: vec![-1.0],
                high: vec![1.0],
            },
        ),
    ];
    for (id, n_obs, action_space) in expected {
        let mut env = make(id).unwrap();
        assert_eq!(env.observation_space().dim(), n_obs, "{id}");
        assert_eq!(env.feature_names().len(), n_obs, "{id}");
        assert_eq!(env.observation().len(), n_obs, "{id}");
        assert_eq!(env.reset(3).len(), n_obs, "{id}");
        let Space::Box { low, high } = env.observation_space() else {
            panic!("{id}: observations are a box");
        };
        for (i, &value) in env.observation().iter().enumerate() {
            let value = f64::from(value);
            assert!(
                low[i] <= value && value <= high[i],
                "{id}: reset observation {i} in its bounds"
            );
            // The bounds are float32 values.
            assert!(low[i].is_infinite() || f64::from(low[i] as f32) == low[i]);
        }
        let names = env.action_names().len();
        match &action_space {
            Space::Discrete { n } => assert_eq!(names as u64, *n, "{id}"),
            Space::Box { low, .. } => assert_eq!(names, low.len(), "{id}"),
        }
        assert_eq!(env.action_space(), action_space, "{id}");
    }
    assert_eq!(
        CartPole::FEATURE_NAMES,
        [
            "cart position",
            "cart velocity",
            "pole angle",
            "pole angular velocity"
        ]
    );
    assert_eq!(CartPole::ACTION_NAMES, ["push left", "push right"]);
    let Space::Box { high, .. } = CartPole::observation_space() else {
        unreachable!()
    };
    assert_eq!(high[0], f64::from(4.8_f32));
    assert_eq!(high[1], f64::INFINITY);
}

/// An action of one kind for each id: valid, out of range, of the other kind, of the wrong
/// length, NaN.
fn invalid_actions(id: &str) -> Vec<(Action<'static>, EnvError)> {
    let id: &'static str = IDS.into_iter().find(|i| *i == id).unwrap();
    let discrete = matches!(id, "CartPole-v1" | "MountainCar-v0" | "Acrobot-v1");
    if discrete {
        let n = if id == "CartPole-v1" { 2 } else { 3 };
        vec![
            (
                Action::Discrete(n),
                EnvError::ActionOutOfRange { id, action: n, n },
            ),
            (
                Action::Discrete(u64::MAX),
                EnvError::ActionOutOfRange {
                    id,
                    action: u64::MAX,
                    n,
                },
            ),
            (
                Action::Continuous(&[0.0]),
                EnvError::ActionKind {
                    id,
                    expected: "discrete",
                    given: "continuous",
                },
            ),
        ]
    } else {
        vec![
            (
                Action::Discrete(0),
                EnvError::ActionKind {
                    id,
                    expected: "continuous",
                    given: "discrete",
                },
            ),
            (
                Action::Continuous(&[]),
                EnvError::ActionLength {
                    id,
                    expected: 1,
                    given: 0,
                },
            ),
            (
                Action::Continuous(&[0.1, 0.2]),
                EnvError::ActionLength {
                    id,
                    expected: 1,
                    given: 2,
                },
            ),
            (Action::Continuous(&[f64::NAN]), EnvError::NanAction { id }),
        ]
    }
}

#[test]
fn invalid_actions_are_errors_that_change_nothing() {
    for id in IDS {
        let mut env = make(id).unwrap();
        env.reset(7);
        let observation = env.observation().to_vec();
        let state = env.state().to_vec();
        for (action, expected) in invalid_actions(id) {
            let error = env.step(action).unwrap_err();
            assert_eq!(error, expected, "{id}: {action:?}");
            assert!(error.to_string().contains(id), "{error}");
            assert_eq!(
                env.observation(),
                &observation[..],
                "{id}: {action:?} left the observation"
            );
            assert_eq!(env.state(), &state[..], "{id}: {action:?} left the state");
            assert_eq!(env.elapsed_steps(), 0, "{id}: {action:?} counted no step");
        }
    }
    // The typed steps check too.
    assert!(matches!(
        CartPole::new().step(2),
        Err(EnvError::ActionOutOfRange { .. })
    ));
    assert!(matches!(
        MountainCar::new().step(3),
        Err(EnvError::ActionOutOfRange { .. })
    ));
    assert!(matches!(
        Acrobot::new().step(9),
        Err(EnvError::ActionOutOfRange { .. })
    ));
    assert!(matches!(
        Pendulum::new().step(f64::NAN),
        Err(EnvError::NanAction { .. })
    ));
    assert!(matches!(
        MountainCarContinuous::new().step(f64::NAN),
        Err(EnvError::NanAction { .. })
    ));
}

#[test]
fn a_step_before_the_first_reset_is_refused() {
    for id in IDS {
        let mut env = make(id).unwrap();
        let action = if env.action_space().is_discrete() {
            Action::Discrete(0)
        } else {
            Action::Continuous(&[0.0])
        };
        assert_eq!(
            env.step(action),
            Err(EnvError::ResetNeeded { id: env.id() }),
            "{id}"
        );
        assert!(
            env.observation().iter().all(|&v| v == 0.0),
            "{id}: zeros before a reset"
        );
        env.reset(0);
        assert!(env.step(action).is_ok(), "{id}");
    }
}

#[test]
fn set_state_checks_the_length() {
    for id in IDS {
        let mut env = make(id).unwrap();
        let n = env.state().len();
        assert_eq!(
            env.set_state(&vec![0.0; n + 1]),
            Err(EnvError::StateLength {
                id: env.id(),
                expected: n,
                given: n + 1
            })
        );
        assert!(env.set_state(&vec![0.1; n]).is_ok());
        assert_eq!(env.state(), &vec![0.1; n][..], "{id}");
    }
}

/// Plays one seeded episode with a fixed action pattern; returns every observation's bytes,
/// reward and flag.
fn episode_bytes(id: &str, seed: u64) -> Vec<u8> {
    let mut env = make(id).unwrap();
    let mut bytes: Vec<u8> = env
        .reset(seed)
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    for t in 0..env.max_episode_steps() {
        let step = if env.action_space().is_discrete() {
            env.step(Action::Discrete(u64::from(t % 3 == 0)))
        } else {
            env.step(Action::Continuous(&[f64::from(t % 5) - 2.0]))
        }
        .unwrap();
        bytes.extend(env.observation().iter().flat_map(|v| v.to_le_bytes()));
        bytes.extend(step.reward.to_le_bytes());
        bytes.extend([u8::from(step.terminated), u8::from(step.truncated)]);
        if step.terminated || step.truncated {
            break;
        }
    }
    bytes
}

#[test]
fn the_same_seed_gives_the_same_bytes() {
    for id in IDS {
        assert_eq!(episode_bytes(id, 11), episode_bytes(id, 11), "{id}");
        assert_ne!(episode_bytes(id, 11), episode_bytes(id, 12), "{id}");
    }
}

#[test]
fn an_unseeded_reset_continues_the_generator() {
    for id in IDS {
        // A fresh environment's generator is np_random(0).
        let mut fresh = make(id).unwrap();
        let mut seeded = make(id).unwrap();
        assert_eq!(
            fresh.reset_unseeded().to_vec(),
            seeded.reset(0).to_vec(),
            "{id}"
        );
        // The second unseeded reset draws on from where the first left the generator.
        let second = fresh.reset_unseeded().to_vec();
        assert_ne!(second, seeded.reset(0).to_vec(), "{id}");
        seeded.reset(0);
        assert_eq!(seeded.reset_unseeded().to_vec(), second, "{id}");
    }
}

#[test]
fn the_time_limit_truncates_and_stepping_on_keeps_counting() {
    for id in IDS {
        let mut env = make(id).unwrap();
        env.reset(1);
        let limit = env.max_episode_steps();
        // Pendulum never terminates; the others are held near rest by a set state each step,
        // so the count alone decides truncation.
        let action = if env.action_space().is_discrete() {
            Action::Discrete(1)
        } else {
            Action::Continuous(&[0.0])
        };
        let rest = env.state().to_vec();
        for t in 1..=limit + 3 {
            env.set_state(&rest).unwrap();
            let step = env.step(action).unwrap();
            assert_eq!(env.elapsed_steps(), t, "{id}");
            assert_eq!(step.truncated, t >= limit, "{id}: step {t}");
        }
        env.reset(1);
        assert_eq!(env.elapsed_steps(), 0, "{id}: a reset restarts the count");
    }
    assert_eq!(
        IDS.map(|id| make(id).unwrap().max_episode_steps()),
        [500, 200, 500, 200, 999]
    );
}

#[test]
fn cartpole_gives_nothing_for_steps_after_termination() {
    let mut env = CartPole::new();
    env.reset(0);
    let mut rewards = Vec::new();
    for _ in 0..200 {
        let step = env.step(1).unwrap();
        rewards.push((step.reward, step.terminated));
        if rewards.iter().filter(|(_, t)| *t).count() == 3 {
            break;
        }
    }
    let terminated: Vec<f64> = rewards
        .iter()
        .filter(|(_, t)| *t)
        .map(|(r, _)| *r)
        .collect();
    assert_eq!(
        terminated,
        [1.0, 0.0, 0.0],
        "1.0 for the first terminated step, then 0.0"
    );
    // A reset clears it.
    env.reset(0);
    assert_eq!(env.step(1).unwrap().reward, 1.0);
}

#[test]
fn environments_are_send_and_clone() {
    fn send<T: Send>(_: &T) {}
    let mut env = Acrobot::new();
    env.reset(5);
    let copy = env.clone();
    env.step(2).unwrap();
    let mut copy = copy;
    copy.step(2).unwrap();
    assert_eq!(env.observation(), copy.observation());
    send(&make("Pendulum-v1").unwrap());
}
