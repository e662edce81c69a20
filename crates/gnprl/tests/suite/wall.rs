//! The wall-following task: Eq. 1, C, faults, a scripted wall follower.

use gnp::{ExecParams, NodeId, Program, ProgramConfig, Task, run_episode, seed};
use gnprl::{ExperimentConfig, FaultSchedule, TaskConfig, WallTask, reward, speed_term};
use khepera::{Arena, Pose, SensorSet, SimConfig};

fn readings(values: &[(usize, u16)]) -> [u16; 8] {
    let mut r = [0; 8];
    for &(i, v) in values {
        r[i] = v;
    }
    r
}

fn check(right: i32, left: i32, sensors: &[(usize, u16)], expected: f64) {
    let got = reward(right, left, &readings(sensors));
    assert!(
        (got - expected).abs() < 1e-12,
        "reward({right}, {left}, {sensors:?}) = {got}, expected {expected}"
    );
}

#[test]
fn reward_on_hand_computed_cases() {
    check(10, 10, &[(5, 500)], 1.0); // straight at full speed beside a wall
    check(10, -10, &[(5, 500)], 0.0); // spinning in place
    check(-10, -10, &[(5, 500)], -1.0); // backwards
    check(-4, -6, &[(0, 300)], -0.5 * (1.0 - 0.1f64.sqrt()));
    // (10 + 6)/20 × (1 − sqrt(4/20))
    check(10, 6, &[(1, 101)], 0.8 * (1.0 - 0.2f64.sqrt()));
    check(10, 10, &[(2, 100)], 0.0); // exactly 100 is not "more than 100"
    check(10, 10, &[(2, 101)], 1.0);
    check(10, 10, &[(2, 1000), (5, 500)], 0.0); // exactly 1000 is not "less than 1000"
    check(10, 10, &[(2, 999), (5, 500)], 1.0);
    check(10, 10, &[], 0.0); // all zero: nothing near
    assert_eq!(speed_term(0, 0), 0.0);
}

/// The square room with the robot heading +x, 1 cm from the bottom wall's surface.
fn beside_wall() -> Arena {
    let square = Arena::builtin("square").unwrap();
    let surface = square.walls()[0].thickness / 2.0;
    let y = surface + khepera::BODY_RADIUS + 0.01;
    square
        .with_start(Pose {
            x: 0.2,
            y,
            theta: 0.0,
        })
        .expect("a free pose")
}

fn straight_program() -> Program {
    // start -> P(right = 10) -> P(left = 10) -> P(right = 10) ...: both wheels at 10 from step 1.
    let shape = ProgramConfig {
        judgment_nodes: 0,
        processing_nodes: 2,
        subnodes: gnp::Subnodes::Fixed(1),
    };
    let mut p = Program::blank(&shape, gnprl::wall_library());
    p.set_subnode(
        NodeId(1),
        0,
        gnprl::SET_RIGHT_WHEEL as u32,
        10,
        &[NodeId(2)],
    );
    p.set_subnode(NodeId(2), 0, gnprl::SET_LEFT_WHEEL as u32, 10, &[NodeId(1)]);
    p.set_start_next(NodeId(1));
    p.validate(gnprl::wall_library()).unwrap();
    p
}

/// Runs `program` for `steps` steps in `arena` with `schedule`; returns the outcome and the trace.
fn drive(
    arena: &Arena,
    program: &mut Program,
    schedule: FaultSchedule,
    steps: u32,
    noise_seed: u64,
) -> (gnp::EpisodeOutcome, Vec<gnprl::StepTrace>) {
    let config = ExperimentConfig::default();
    let mut task = WallTask::new(arena, &config.sim, &config.task).with_faults(schedule);
    let mut traced = gnprl::Traced::new(&mut task);
    traced.reset(noise_seed);
    let mut params = ExecParams::from_config(&config.gnp());
    params.steps = steps;
    let outcome = run_episode(program, &mut traced, &params, &mut seed::rng(1), &mut ());
    (outcome, traced.into_trace())
}

#[test]
fn a_scripted_program_driving_along_a_wall_earns_what_the_formula_predicts() {
    // 100 × 4.8 mm: stays clear of the far wall.
    let (outcome, trace) = drive(
        &beside_wall(),
        &mut straight_program(),
        FaultSchedule::none(),
        100,
        3,
    );
    // Both wheels at 10 in every step and the right side sensor seeing the wall: 1.0 per step.
    assert_eq!(outcome.fitness, 1.0);
    assert_eq!(trace.len(), 100);
    let travelled = trace[99].pose.x - 0.2;
    assert!(
        (travelled - 100.0 * 0.075 * 0.064).abs() < 1e-9,
        "{travelled}"
    );
}

#[test]
fn wheel_speeds_persist_through_steps_without_processing() {
    // start -> P(right=10) -> P(left=10) -> J1 -> J1' ... ten judgments per step afterwards.
    let shape = ProgramConfig {
        judgment_nodes: 2,
        processing_nodes: 2,
        subnodes: gnp::Subnodes::Fixed(1),
    };
    let mut p = Program::blank(&shape, gnprl::wall_library());
    p.set_subnode(NodeId(3), 0, 0, 10, &[NodeId(4)]);
    p.set_subnode(NodeId(4), 0, 1, 10, &[NodeId(1)]);
    p.set_subnode(NodeId(1), 0, 0, 0, &[NodeId(2), NodeId(2)]);
    p.set_subnode(NodeId(2), 0, 0, 0, &[NodeId(1), NodeId(1)]);
    p.set_start_next(NodeId(3));
    let (_, trace) = drive(&beside_wall(), &mut p, FaultSchedule::none(), 20, 1);
    assert!(trace.iter().all(|t| (t.left, t.right) == (10, 10)));
    assert!(trace.iter().all(|t| t.reward == 1.0));
}

#[test]
fn faulty_sensors_read_zero_to_the_program_but_the_reward_uses_the_truth() {
    let arena = beside_wall();
    let sim = SimConfig {
        sensor_noise: false,
        ..SimConfig::default()
    };
    // Sensors 4 (−45°) and 5 (−85°) are the ones that see the wall on the right.
    let faulty = FaultSchedule::new(vec![(0, SensorSet::from_indices(&[4, 5]).unwrap())]);
    let mut task = WallTask::new(&arena, &sim, &TaskConfig::default()).with_faults(faulty.clone());
    task.reset(1);
    let truth = task.world_mut().true_reading(5);
    assert!(
        truth > 100 && truth < 1000,
        "sensor 5 sees the wall: {truth}"
    );
    assert_eq!(task.world_mut().reading(5), 0);
    // J5 with threshold 1: the faulty sensor reads 0 < 1, so branch B (index 1).
    assert_eq!(task.judge(0, 5, 1), 1);
    task.process(0, gnprl::SET_RIGHT_WHEEL, 10);
    task.process(0, gnprl::SET_LEFT_WHEEL, 10);
    assert_eq!(task.end_step(0), 1.0, "C from the true readings");

    let observed = TaskConfig {
        reward_from_true_sensors: false,
        ..TaskConfig::default()
    };
    let mut task = WallTask::new(&arena, &sim, &observed).with_faults(faulty);
    task.reset(1);
    task.process(0, gnprl::SET_RIGHT_WHEEL, 10);
    task.process(0, gnprl::SET_LEFT_WHEEL, 10);
    assert_eq!(
        task.end_step(0),
        0.0,
        "C from the observed readings sees no wall"
    );
}

#[test]
fn fault_schedules_accumulate_from_their_step() {
    let s = FaultSchedule::simulation_one(1000);
    assert_eq!(s.faults_at(999), SensorSet::empty());
    assert_eq!(s.faults_at(1000), SensorSet::from_indices(&[2]).unwrap());
    assert_eq!(s.faults_at(2999), SensorSet::from_indices(&[2, 5]).unwrap());
    assert_eq!(
        s.faults_at(5000),
        SensorSet::from_indices(&[2, 5, 6, 4, 7]).unwrap()
    );
    let two = FaultSchedule::simulation_two(3, 500);
    assert_eq!(two.faults_at(499), SensorSet::empty());
    assert_eq!(
        two.faults_at(500),
        SensorSet::from_indices(&[2, 5, 6]).unwrap()
    );
    let parsed: FaultSchedule = "2000:5,1000:2+3".parse().unwrap();
    assert_eq!(parsed.to_string(), "1000:2+3,2000:5");
    assert_eq!(
        parsed.faults_at(2000),
        SensorSet::from_indices(&[2, 3, 5]).unwrap()
    );
    for bad in ["1000", "x:2", "1000:9", "1000:a"] {
        assert!(
            bad.parse::<FaultSchedule>().is_err(),
            "{bad} should not parse"
        );
    }
}

#[test]
fn the_schedule_switches_faults_mid_episode() {
    let schedule: FaultSchedule = "10:5".parse().unwrap();
    let (_, trace) = drive(&beside_wall(), &mut straight_program(), schedule, 20, 1);
    assert!(trace[..10].iter().all(|t| t.faults.is_empty()));
    assert!(trace[10..].iter().all(|t| t.faults.contains(5)));
    assert!(
        trace.iter().all(|t| t.reward == 1.0),
        "reward from the truth"
    );
}

#[test]
fn ramming_a_wall_earns_nothing() {
    // docs/MODEL.md, "The simulator": a robot driving head-on into a wall and stuck there earns 0 per step.
    let square = Arena::builtin("square").unwrap();
    let arena = square
        .with_start(Pose {
            x: 0.9,
            y: 0.5,
            theta: 0.0,
        })
        .unwrap();
    let (_, trace) = drive(
        &arena,
        &mut straight_program(),
        FaultSchedule::none(),
        200,
        2,
    );
    let tail = &trace[100..];
    assert!(
        tail.iter().all(|t| t.reward == 0.0),
        "stuck at the wall must earn 0"
    );
}

#[test]
fn the_open_loop_baseline_tries_every_pair() {
    let arena = beside_wall();
    let config = ExperimentConfig::default();
    let (best, speeds) = gnprl::best_open_loop(&arena, &config.sim, &config.task, 100, 1);
    // Straight at full speed along the wall pays 1.0 for 100 steps: nothing beats it.
    assert_eq!((best, speeds), (1.0, (10, 10)));
}

/// The reward takes shortcuts (no readings when the speeds pay nothing, bounds instead of rays,
/// a scan that starts at the sensor that decided `C` the step before); whatever the path, it must
/// equal Eq. 1 applied to all eight readings at the same pose and step.
#[test]
fn the_rewards_shortcuts_agree_with_eq_1_on_all_eight_readings() {
    // Draw `k` of a step, below `n`: the project's counter-based seed mixer is generator enough.
    let draw = |step: u32, k: u64, n: u64| seed::derive(7, &[u64::from(step), k]) % n;
    let config = ExperimentConfig::default();
    for arena_name in ["default", "maze"] {
        let arena = Arena::builtin(arena_name).unwrap();
        for from_truth in [true, false] {
            let task_config = TaskConfig {
                reward_from_true_sensors: from_truth,
                ..config.task.clone()
            };
            let faults = SensorSet::from_bits((1 << 2) | (1 << 5));
            let mut task = WallTask::new(&arena, &config.sim, &task_config)
                .with_faults(FaultSchedule::new(vec![(0, faults)]));
            task.reset(7);
            let (mut paid, mut saturated, mut near) = (0, 0, 0);
            let (mut left, mut right) = (0, 0);
            for step in 0..20_000 {
                if draw(step, 0, 8) == 0 {
                    left = draw(step, 1, 21) as i32 - 10;
                    right = draw(step, 2, 21) as i32 - 10;
                    // Mostly forward, so that the robot reaches the walls and rams them.
                    if step % 3 != 0 {
                        (left, right) = (left.abs(), right.abs());
                    }
                }
                task.process(0, gnprl::SET_LEFT_WHEEL, left);
                task.process(0, gnprl::SET_RIGHT_WHEEL, right);
                let got = task.end_step(0);
                let world = task.world_mut();
                let readings = if from_truth {
                    world.true_readings()
                } else {
                    world.readings()
                };
                let expected = reward(right, left, &readings);
                assert_eq!(
                    got, expected,
                    "{arena_name}, from truth {from_truth}, step {step}: readings {readings:?}"
                );
                paid += usize::from(got != 0.0);
                saturated += usize::from(readings.iter().any(|&x| x >= 1000));
                near += usize::from(readings.iter().any(|&x| x > 100));
            }
            // Every branch of C was taken: paid steps, steps at a wall, steps beside one.
            assert!(
                paid > 100 && saturated > 100 && near > saturated + 100,
                "{arena_name}, from truth {from_truth}: {paid} paid, {saturated} at 1000, {near} > 100"
            );
        }
    }
}

/// Every built-in arena as the chart crate's floor plan: the same walls, obstacles, start and
/// bounds, and a picture of it that names it.
#[test]
fn every_builtin_arena_draws_as_its_floor_plan() {
    let dir = tempfile::tempdir().unwrap();
    for name in Arena::builtin_names() {
        let arena = Arena::builtin(name).unwrap();
        let plan = gnprl::floor_plan(&arena);
        assert_eq!(plan.name, *name);
        assert_eq!(plan.walls.len(), arena.walls().len());
        for (drawn, wall) in plan.walls.iter().zip(arena.walls()) {
            assert_eq!(
                (drawn.a, drawn.b, drawn.thickness),
                (wall.a, wall.b, wall.thickness)
            );
        }
        let discs: Vec<_> = plan
            .obstacles
            .iter()
            .map(|d| (d.center, d.radius))
            .collect();
        let obstacles: Vec<_> = arena
            .obstacles()
            .iter()
            .map(|o| (o.center, o.radius))
            .collect();
        assert_eq!(discs, obstacles);
        let start = arena.start();
        assert_eq!(
            (plan.start.x, plan.start.y, plan.start.theta),
            (start.x, start.y, start.theta)
        );
        assert_eq!(plan.bounds, arena.bounds());
        assert_eq!(plan.body_radius, khepera::BODY_RADIUS);
        let picture = gnprl_plot::ArenaPicture {
            arena: &plan,
            title: String::new(),
            trajectory: vec![],
            markers: vec![],
            robot: Some(plan.start),
            rays: vec![],
        };
        let path = dir.path().join(format!("{name}.svg"));
        gnprl_plot::arena(&path, &picture, (500, 500)).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(
            svg.contains(name),
            "{name}: the picture is titled by the arena's name"
        );
    }
}
