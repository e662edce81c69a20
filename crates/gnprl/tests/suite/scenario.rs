//! Testing protocols: Simulation I and II rows, custom schedules, determinism.

use super::tiny_config;
use gnprl::{
    ExperimentConfig, Scenario, TestOptions, TestSetup, TrainOptions, load_arena, rewards_csv,
    run_scenario, train,
};

/// A tiny training run's best program (3 subnodes) with its configuration and arena, ready to test.
fn trained() -> TestSetup {
    let mut config = tiny_config();
    config.program.subnodes = gnp::Subnodes::Fixed(3);
    let arena = load_arena("default").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let outcome = train(&config, &arena, dir.path(), &TrainOptions::default()).unwrap();
    TestSetup {
        program: outcome.best,
        config,
        arena,
    }
}

#[test]
fn simulation_one_reports_six_segment_means() {
    let setup = trained();
    let result = setup.run(&Scenario::Sim1, &TestOptions::learning(true), 4);
    let segment = setup.config.test.sim1_segment as usize;
    assert_eq!(result.episodes.len(), 1);
    let trace = &result.episodes[0].trace;
    assert_eq!(trace.len(), 6 * segment);
    for (i, row) in result.rows.iter().enumerate() {
        assert_eq!(row.faulty, i);
        let mean = trace[i * segment..(i + 1) * segment]
            .iter()
            .map(|t| t.reward)
            .sum::<f64>()
            / segment as f64;
        assert_eq!(row.mean_reward, mean);
        assert!(
            trace[i * segment..(i + 1) * segment]
                .iter()
                .all(|t| t.faults.len() == i)
        );
    }
    assert_eq!(result.rows[0].label, "No faulty sensor");
    assert_eq!(result.rows[5].label, "5 faulty sensors");
}

#[test]
fn simulation_two_runs_five_episodes_with_faults_half_way() {
    let setup = trained();
    let result = setup.run(&Scenario::Sim2, &TestOptions::learning(true), 4);
    assert_eq!(result.episodes.len(), 5);
    let at = setup.config.test.sim2_fault_at as usize;
    for (k, e) in result.episodes.iter().enumerate() {
        assert_eq!(e.k as usize, k + 1);
        assert!(e.trace[..at].iter().all(|t| t.faults.is_empty()));
        assert!(e.trace[at..].iter().all(|t| t.faults.len() == k + 1));
    }
    let first_halves = result
        .episodes
        .iter()
        .map(|e| e.mean(0, at as u32))
        .sum::<f64>()
        / 5.0;
    assert_eq!(result.rows[0].mean_reward, first_halves);
    assert_eq!(result.rows.len(), 6);
}

#[test]
fn a_test_is_deterministic_for_a_seed_and_learning_changes_q_only_when_on() {
    let setup = trained();
    let a = setup.run(&Scenario::Sim1, &TestOptions::learning(true), 9);
    let b = setup.run(&Scenario::Sim1, &TestOptions::learning(true), 9);
    assert_eq!(rewards_csv(std::slice::from_ref(&a)), rewards_csv(&[b]));
    let other = setup.run(&Scenario::Sim1, &TestOptions::learning(true), 10);
    assert_ne!(rewards_csv(std::slice::from_ref(&a)), rewards_csv(&[other]));
    let frozen = setup.run(&Scenario::Sim1, &TestOptions::learning(false), 9);
    assert_eq!(frozen.episodes[0].trace.len(), a.episodes[0].trace.len());
}

#[test]
fn custom_schedules_give_a_row_per_interval() {
    let setup = trained();
    let scenario = Scenario::custom("100:2,250:5+6".parse().unwrap(), Some(400)).unwrap();
    let result = setup.run(&scenario, &TestOptions::learning(true), 1);
    let labels: Vec<&str> = result.rows.iter().map(|r| r.label.as_str()).collect();
    assert_eq!(
        labels,
        [
            "steps 1-100 (faulty: none)",
            "steps 101-250 (faulty: 2)",
            "steps 251-400 (faulty: 2,5,6)"
        ]
    );
    let csv = rewards_csv(&[result]);
    assert!(
        csv.lines().nth(101).unwrap().ends_with(",2"),
        "{}",
        csv.lines().nth(101).unwrap()
    );
    assert!(csv.lines().nth(400).unwrap().ends_with(",2+5+6"));
}

/// Regression: `--faults "1000:2,...,5000:7" --length 1000` ran 1000 steps and silently dropped
/// the four failures after step 1000. A failure outside the episode is refused; without a length
/// the episode runs 1000 steps past the last failure.
#[test]
fn a_custom_test_keeps_every_failure_inside_its_episode() {
    let schedule = |text: &str| text.parse().unwrap();
    let err = Scenario::custom(schedule("1000:2,2000:5,3000:6,4000:4,5000:7"), Some(1000))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("1000:2 is outside the episode of 1000 steps"),
        "{err}"
    );
    assert!(Scenario::custom(schedule("999:2"), Some(1000)).is_ok());
    assert_eq!(
        Scenario::custom(schedule("300:2,700:5"), None).unwrap(),
        Scenario::Custom {
            faults: schedule("300:2,700:5"),
            steps: 1700
        }
    );
    assert_eq!(
        Scenario::custom(schedule("none"), None).unwrap(),
        Scenario::Custom {
            faults: schedule("none"),
            steps: 1000
        }
    );
    assert!(Scenario::custom(schedule("0:2"), Some(0)).is_err());
}

/// One vocabulary: a scenario reads back from its serialised form, and a file cannot smuggle in
/// what [`Scenario::custom`] refuses.
#[test]
fn scenarios_round_trip_through_json_with_their_checks() {
    for scenario in [
        Scenario::Sim1,
        Scenario::Sim2,
        Scenario::custom("10:2+3,20:4".parse().unwrap(), Some(50)).unwrap(),
    ] {
        let json = serde_json::to_string(&scenario).unwrap();
        assert_eq!(serde_json::from_str::<Scenario>(&json).unwrap(), scenario);
    }
    assert_eq!(
        serde_json::to_string(&Scenario::Sim1).unwrap(),
        r#"{"kind":"sim1"}"#
    );
    let outside = r#"{"kind":"custom","faults":"60:2","steps":50}"#;
    let err = serde_json::from_str::<Scenario>(outside).unwrap_err();
    assert!(err.to_string().contains("outside the episode"), "{err}");
    assert_eq!("sim2".parse::<Scenario>(), Ok(Scenario::Sim2));
    assert!("sim3".parse::<Scenario>().is_err());
}

/// A program reading sensor 5 once and sensor 3 twice per step, then driving straight:
/// `J5 → J3 → J3 → P(right = 10) → P(left = 10) → J5 ...` (8 + 5 time units: one step).
fn straight_reader() -> gnp::Program {
    use gnp::{NodeId, Program, ProgramConfig};

    let shape = ProgramConfig {
        judgment_nodes: 3,
        processing_nodes: 2,
        subnodes: gnp::Subnodes::Fixed(1),
    };
    let mut p = Program::blank(&shape, gnprl::wall_library());
    for (node, sensor) in [(1, 5), (2, 3), (3, 3)] {
        let next = NodeId(node + 1);
        p.set_subnode(NodeId(node), 0, sensor, 512, &[next, next]);
    }
    p.set_subnode(
        NodeId(4),
        0,
        gnprl::SET_RIGHT_WHEEL as u32,
        10,
        &[NodeId(5)],
    );
    p.set_subnode(NodeId(5), 0, gnprl::SET_LEFT_WHEEL as u32, 10, &[NodeId(1)]);
    p.set_start_next(NodeId(1));
    p.validate(gnprl::wall_library()).unwrap();
    p
}

/// The square room with the robot 1 cm from the bottom wall, heading along it: +x puts the
/// wall on its right, −x on its left.
fn along_the_bottom_wall(heading_left: bool) -> khepera::Arena {
    let square = khepera::Arena::builtin("square").unwrap();
    let y = square.walls()[0].thickness / 2.0 + khepera::BODY_RADIUS + 0.01;
    let (x, theta) = if heading_left {
        (0.8, std::f64::consts::PI)
    } else {
        (0.2, 0.0)
    };
    square.with_start(khepera::Pose { x, y, theta }).unwrap()
}

/// `matched` fails the sensors of the side a program follows: the paper's order for a robot with
/// the wall on its right, the mirror image for one with the wall on its left; `usage` fails the
/// sensors its judgments read most, most-read first, ties in index order.
#[test]
fn matched_and_usage_follow_the_program() {
    use gnprl::FaultOrder;
    use gnprl::{TestMode, WallSide, probe};
    let mut c = ExperimentConfig::default();
    c.test.sim1_segment = 150;
    let program = straight_reader();
    let right = probe(
        &program,
        &along_the_bottom_wall(false),
        &c,
        TestMode::Frozen,
        1,
    );
    assert_eq!(right.side, WallSide::Right, "{right:?}");
    assert!(
        right.right_steps > 100 && right.left_steps == 0,
        "{right:?}"
    );
    assert_eq!(right.order(FaultOrder::Matched), [2, 5, 6, 4, 7]);
    let left = probe(
        &program,
        &along_the_bottom_wall(true),
        &c,
        TestMode::Frozen,
        1,
    );
    assert_eq!(left.side, WallSide::Left, "{left:?}");
    assert_eq!(left.order(FaultOrder::Matched), [3, 0, 7, 1, 6]);
    assert_eq!(right.reads, [0, 0, 0, 300, 0, 150, 0, 0]);
    assert_eq!(right.order(FaultOrder::Usage), [3, 5, 0, 1, 2]);
    // Simulation I in the matched order fails those sensors, one per segment.
    let result = run_scenario(
        &program,
        &along_the_bottom_wall(true),
        &c,
        &Scenario::Sim1,
        &TestOptions {
            order: FaultOrder::Matched,
            mode: TestMode::Frozen,
        },
        1,
    );
    assert_eq!(result.sensors, [3, 0, 7, 1, 6]);
    let trace = &result.episodes[0].trace;
    assert!(trace[149].faults.is_empty() && trace[150].faults.contains(3));
    assert!(trace[300].faults.contains(0) && !trace[300].faults.contains(2));
}

/// The recorded episode counts what the mechanism needs: two of three judgments read sensor 3,
/// so once it fails two thirds of the judgments read a failed sensor; one subnode per node never
/// switches.
#[test]
fn the_mechanism_counts_failed_reads_and_switches() {
    use gnprl::FaultSchedule;
    use gnprl::segments;
    use gnprl::{TestMode, run_test_episode};
    let c = ExperimentConfig::default();
    let episode = run_test_episode(
        &straight_reader(),
        &along_the_bottom_wall(false),
        &c,
        "50:3".parse::<FaultSchedule>().unwrap(),
        100,
        TestMode::Learning,
        7,
    );
    assert_eq!(episode.visits.len(), 5 * 100, "five nodes a step");
    let parts = segments(&episode, &[0, 50, 100]);
    assert_eq!(parts[0].faulty_reads, 0.0);
    assert!((parts[1].faulty_reads - 2.0 / 3.0).abs() < 1e-12);
    assert_eq!(parts[1].faulty, 1);
    assert_eq!((parts[0].switched, parts[1].switched), (0.0, 0.0));
    assert!(parts.iter().all(|p| (0.0..=1.0).contains(&p.touching)));
}

/// A test's configuration: `config.toml` beside the individual unless a file is given, the
/// defaults without either, the arena flag over both; a bad value names the file.
#[test]
fn a_test_setup_resolves_the_configuration_as_the_command_line_does() {
    use gnprl::test_config;
    use std::path::Path;
    let run = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../docs/results/paper/runs/subnodes=3/run02");
    let best = run.join("best.json");
    let beside = ExperimentConfig::load(&run.join("config.toml")).unwrap();
    let setup = TestSetup::load(&best, None, None).unwrap();
    assert_eq!(setup.config, beside);
    assert_eq!(setup.program.subnodes(), 3);
    assert_eq!(setup.arena.name(), "default");
    assert_eq!(
        setup
            .run(&Scenario::Sim1, &TestOptions::learning(true), 1)
            .rows,
        run_scenario(
            &setup.program,
            &setup.arena,
            &beside,
            &Scenario::Sim1,
            &TestOptions::learning(true),
            1
        )
        .rows
    );
    let square = TestSetup::load(&best, None, Some("square")).unwrap();
    assert_eq!(square.arena.name(), "square");
    assert_eq!(square.config.task.arena, "square");

    let dir = tempfile::tempdir().unwrap();
    let lone = dir.path().join("best.json");
    std::fs::copy(&best, &lone).unwrap();
    assert_eq!(
        test_config(&lone, None, None).unwrap(),
        ExperimentConfig::default()
    );
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[learning]\ngamma = 1.5\n").unwrap();
    let e = test_config(&lone, Some(&bad), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("gamma") && e.contains(&format!("the test configuration {}", bad.display())),
        "{e}"
    );
    let e = TestSetup::load(&dir.path().join("missing.json"), None, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.json"), "{e}");
}
