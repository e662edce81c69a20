//! A program as a policy in someone else's loop: the same episode as `play`, bit for bit.

use super::small_config;
use gnprl_envs::Action;
use gnprl_gym::{PlayOptions, Policy, PolicyAction, TestMode, TrainOptions, play, task_of, train};

#[test]
fn a_policy_driven_over_the_environment_plays_the_episode_play_plays() {
    for id in ["CartPole-v1", "Pendulum-v1"] {
        let config = small_config(id, 30, 4);
        let dir = tempfile::tempdir().unwrap();
        let trained = train(
            &config,
            dir.path(),
            &TrainOptions {
                resume: false,
                progress: &|_| {},
                stop: None,
                deadline: None,
            },
        )
        .unwrap();
        let task = task_of(&config).unwrap();
        for (seed, mode) in [1_000_000, 1_000_001, 77]
            .into_iter()
            .flat_map(|seed| TestMode::ALL.map(|mode| (seed, mode)))
        {
            let expected = play(
                &trained.best,
                &task,
                &config.gnp,
                &[seed],
                &PlayOptions {
                    test: mode,
                    ..PlayOptions::default()
                },
            )
            .unwrap()
            .remove(0);
            let mut policy =
                Policy::new(trained.best.clone(), task.layout().clone(), &config.gnp).unwrap();
            policy.set_mode(mode);
            assert_eq!(policy.mode(), mode);
            policy.reset(seed);
            let mut env = gnprl_envs::make(id).unwrap();
            env.reset(seed);
            let (mut total, mut steps) = (0.0, 0);
            loop {
                let obs: Vec<f64> = env.observation().iter().map(|&x| f64::from(x)).collect();
                let action = policy.act(&obs).unwrap();
                let step = match &action {
                    PolicyAction::Discrete(a) => env.step(Action::Discrete(*a)),
                    PolicyAction::Continuous(v) => env.step(Action::Continuous(v)),
                    PolicyAction::MultiDiscrete(_) => unreachable!("no native MultiDiscrete"),
                }
                .unwrap();
                policy.reward(step.reward, step.terminated, step.truncated);
                total += step.reward;
                steps += 1;
                if step.terminated || step.truncated {
                    break;
                }
            }
            assert_eq!(
                (total, steps),
                (expected.total, expected.steps),
                "{id} seed {seed} mode {mode}"
            );
            if !mode.learning() {
                assert_eq!(
                    policy.program().q_values(),
                    trained.best.q_values(),
                    "{mode} learned"
                );
            }
        }
    }
}

#[test]
fn a_policy_refuses_an_observation_of_the_wrong_length_or_not_finite() {
    let config = small_config("CartPole-v1", 10, 1);
    let task = task_of(&config).unwrap();
    let program = super::constant_program(&task, 1);
    let mut policy = Policy::new(program, task.layout().clone(), &config.gnp).unwrap();
    let message = policy.act(&[0.0; 3]).unwrap_err().to_string();
    assert!(
        message.contains("3 values") && message.contains("4 features"),
        "{message}"
    );
    let message = policy
        .act(&[0.0, f64::NAN, 0.0, 0.0])
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("cart velocity") && message.contains("NaN"),
        "{message}"
    );
    assert_eq!(policy.act(&[0.0; 4]).unwrap(), PolicyAction::Discrete(1));
}

#[test]
fn test_modes_have_the_names_the_cli_and_python_use() {
    for mode in TestMode::ALL {
        assert_eq!(mode.name().parse::<TestMode>(), Ok(mode));
        assert_eq!(TestMode::of(mode.learning(), mode.greedy()), mode);
    }
    let names: Vec<&str> = TestMode::NAMED.iter().map(|m| m.name()).collect();
    assert_eq!(names, ["adapting", "adapting-greedy", "frozen-greedy"]);
    let error = "greedy".parse::<TestMode>().unwrap_err().to_string();
    assert!(
        error.contains("\"greedy\"") && error.contains("frozen-greedy"),
        "{error}"
    );
    let config = gnprl_gym::GymConfig::new("CartPole-v1", gnp::Subnodes::Fixed(2)).unwrap();
    let greedy = TestMode::AdaptingGreedy.params(&config.gnp);
    assert_eq!(
        (greedy.learning.epsilon, greedy.learning.enabled),
        (0.0, true)
    );
    let adapting = TestMode::Adapting.params(&config.gnp);
    assert_eq!(adapting.learning.epsilon, config.gnp.learning.epsilon);
}
