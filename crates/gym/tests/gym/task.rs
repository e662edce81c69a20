//! The task against the environment stepped by hand: the same episode, its early end, the
//! return as fitness, a step without processing keeping the action, an action repeated.

use super::{constant_program, task};
use gnp::{ExecParams, GnpConfig, NodeId, Program, ProgramConfig, Subnodes, Task, run_episode};
use gnprl_envs::Action;

fn params(steps: u32) -> ExecParams {
    let mut config = GnpConfig::default();
    config.episode.steps = steps;
    ExecParams::from_config(&config)
}

/// The return and steps of `id` from reset seed `seed` under a constant action.
fn by_hand(id: &str, seed: u64, action: Action) -> (f64, u32) {
    let mut env = gnprl_envs::make(id).unwrap();
    env.reset(seed);
    let (mut total, mut steps) = (0.0, 0);
    loop {
        let step = env.step(action).unwrap();
        total += step.reward;
        steps += 1;
        if step.terminated || step.truncated {
            return (total, steps);
        }
    }
}

#[test]
fn a_program_that_always_pushes_right_plays_the_episode_the_environment_plays_by_hand() {
    let mut task = task("CartPole-v1");
    let mut program = constant_program(&task, 1);
    for seed in [0, 7, 123_456] {
        task.reset(seed);
        let mut rng = gnp::seed::rng(1);
        let outcome = run_episode(&mut program, &mut task, &params(500), &mut rng, &mut ());
        let (total, steps) = by_hand("CartPole-v1", seed, Action::Discrete(1));
        // The pole falls long before the time limit: the episode ends at `terminated`.
        assert!(steps < 100, "{steps}");
        assert_eq!(
            (outcome.steps, outcome.fitness),
            (steps, total),
            "seed {seed}"
        );
        assert_eq!(task.steps(), steps);
    }
}

#[test]
fn with_an_action_repeat_each_program_step_takes_that_many_environment_steps() {
    // Pushing right, the pole falls after the same environment steps whatever the repeat; the
    // program takes a third of them (rounded up: the last program step stops at the end).
    let (total, steps) = by_hand("CartPole-v1", 7, Action::Discrete(1));
    let mut task = task("CartPole-v1").with_action_repeat(3);
    let mut program = constant_program(&task, 1);
    task.reset(7);
    let mut rng = gnp::seed::rng(1);
    let outcome = run_episode(&mut program, &mut task, &params(500), &mut rng, &mut ());
    assert_eq!((task.steps(), outcome.fitness), (steps, total));
    assert_eq!(outcome.steps, steps.div_ceil(3));
}

#[test]
fn a_truncated_episode_ends_at_the_time_limit() {
    // MountainCar never reaches the flag without pushing back and forth: 200 steps of −1.
    let mut task = task("MountainCar-v0");
    let mut program = constant_program(&task, 2);
    task.reset(3);
    let mut rng = gnp::seed::rng(1);
    let outcome = run_episode(&mut program, &mut task, &params(1000), &mut rng, &mut ());
    assert_eq!((outcome.steps, outcome.fitness), (200, -200.0));
    assert_eq!(
        by_hand("MountainCar-v0", 3, Action::Discrete(2)),
        (-200.0, 200)
    );
}

#[test]
fn a_continuous_action_is_the_grid_s_value() {
    let mut task = task("Pendulum-v1");
    // Parameter 15 of the 21 values from −2 to 2 is a torque of 1.
    let mut program = constant_program(&task, 15);
    task.reset(11);
    let mut rng = gnp::seed::rng(1);
    let outcome = run_episode(&mut program, &mut task, &params(200), &mut rng, &mut ());
    let torque = [-2.0 + 4.0 * (15.0 / 20.0)];
    assert_eq!(torque, [1.0]);
    let (total, steps) = by_hand("Pendulum-v1", 11, Action::Continuous(&torque));
    assert_eq!((outcome.steps, outcome.fitness), (steps, total));
}

#[test]
fn a_step_without_processing_repeats_the_last_action() {
    // start → P1 (push right) → J2 → J3 → J2 …: after the first step only judgments run (10 a
    // step), so every later step keeps pushing right.
    let mut task = task("CartPole-v1");
    let library = task.layout().library();
    let shape = ProgramConfig {
        judgment_nodes: 2,
        processing_nodes: 1,
        subnodes: Subnodes::Fixed(1),
    };
    let mut program = Program::blank(&shape, &library);
    program.set_subnode(NodeId(1), 0, 0, 0, &[NodeId(2), NodeId(2)]);
    program.set_subnode(NodeId(2), 0, 0, 0, &[NodeId(1), NodeId(1)]);
    program.set_subnode(NodeId(3), 0, 0, 1, &[NodeId(1)]);
    program.set_start_next(NodeId(3));
    program.validate(&library).unwrap();
    task.reset(5);
    let mut rng = gnp::seed::rng(1);
    let outcome = run_episode(&mut program, &mut task, &params(500), &mut rng, &mut ());
    assert_eq!((outcome.steps, outcome.fitness), {
        let (total, steps) = by_hand("CartPole-v1", 5, Action::Discrete(1));
        (steps, total)
    });
}

#[test]
fn judgments_compare_the_feature_with_the_threshold() {
    let mut task = task("CartPole-v1");
    task.reset(0);
    let angle = task.seen()[2];
    let layout = task.layout().clone();
    for a in [0, 300, 511, 512, 700, 1023] {
        let threshold = layout.features[2].threshold(a);
        let branch = task.judge(0, 2, a);
        assert_eq!(branch, usize::from(angle < threshold), "a = {a}");
    }
    assert_eq!(task.reads()[2], 6);
}

#[test]
fn sarsa_learns_from_the_scaled_reward_and_the_fitness_stays_the_return() {
    let base = task("CartPole-v1");
    let scaled = base.clone().with_reward_scale(0.01);
    let run = |mut t: gnprl_gym::GymTask| {
        let mut program = constant_program(&t, 1);
        t.reset(2);
        let mut rng = gnp::seed::rng(1);
        let outcome = run_episode(&mut program, &mut t, &params(500), &mut rng, &mut ());
        (outcome, program.q(NodeId(2), 0))
    };
    let (plain, q_plain) = run(base);
    let (small, q_small) = run(scaled);
    assert_eq!(plain.fitness, small.fitness);
    assert!((plain.total_reward * 0.01 - small.total_reward).abs() < 1e-9);
    assert!(
        q_small > 0.0 && q_small < q_plain / 10.0,
        "{q_small} {q_plain}"
    );
}
