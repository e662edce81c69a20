use super::*;
use crate::wall::{self, SET_RIGHT_WHEEL};
use gnp::{NodeId, NodeKind, Program, ProgramConfig};
use khepera::World;

/// A hand-built left-wall follower with three alternative subnodes per node, 8 judgment and 8
/// processing nodes: J1 front blocked → turn right (P9, P10); J2 too close on the left →
/// veer right (P11, P12); J3 wall on the left → straight (P13, P14); else seek the wall
/// (P15, P16). Each step ends after two processing nodes, as with the paper's delays.
fn sample_program() -> Program {
    let config = ProgramConfig {
        judgment_nodes: 8,
        processing_nodes: 8,
        subnodes: gnp::Subnodes::Fixed(3),
    };
    let mut p = Program::blank(&config, wall::library());
    let n = NodeId;
    // (node, its subnodes as (sensor, threshold, Q), branch A's target, branch B's target)
    type Judgment = (u32, [(u32, i32, f64); 3], u32, u32);
    let judgments: [Judgment; 8] = [
        (1, [(2, 350, 0.62), (3, 350, 0.55), (1, 800, 0.31)], 9, 2),
        (2, [(0, 700, 0.58), (1, 600, 0.47), (7, 700, 0.12)], 11, 3),
        (3, [(0, 120, 0.71), (1, 200, 0.52), (7, 120, 0.22)], 13, 4),
        (4, [(7, 60, 0.40), (6, 60, 0.18), (0, 40, 0.33)], 15, 15),
        (5, [(5, 500, 0.05), (4, 500, 0.02), (3, 900, 0.01)], 9, 6),
        (6, [(4, 300, 0.03), (5, 100, 0.04), (2, 100, 0.02)], 11, 7),
        (7, [(6, 200, 0.01), (7, 300, 0.02), (0, 900, 0.03)], 13, 8),
        (8, [(1, 50, 0.02), (2, 50, 0.01), (3, 50, 0.04)], 15, 1),
    ];
    for (node, subs, a, b) in judgments {
        for (k, (sensor, threshold, q)) in subs.into_iter().enumerate() {
            p.set_subnode(n(node), k as u32, sensor, threshold, &[n(a), n(b)]);
            p.set_q(n(node), k as u32, q);
        }
    }
    // (node, wheel, speeds of the three subnodes, next)
    let processing = [
        (9, wall::SET_LEFT_WHEEL, [5, 6, 4], 10),
        (10, SET_RIGHT_WHEEL, [-5, -4, -6], 1),
        (11, wall::SET_LEFT_WHEEL, [8, 7, 9], 12),
        (12, SET_RIGHT_WHEEL, [4, 5, 3], 1),
        (13, wall::SET_LEFT_WHEEL, [8, 9, 7], 14),
        (14, SET_RIGHT_WHEEL, [8, 9, 7], 1),
        (15, wall::SET_LEFT_WHEEL, [3, 2, 4], 16),
        (16, SET_RIGHT_WHEEL, [8, 7, 9], 1),
    ];
    for (node, wheel, speeds, next) in processing {
        for (k, speed) in speeds.into_iter().enumerate() {
            p.set_subnode(n(node), k as u32, wheel as u32, speed, &[n(next)]);
            p.set_q(n(node), k as u32, 0.5 - 0.1 * k as f64);
        }
    }
    p.set_start_next(n(1));
    p.validate(wall::library())
        .expect("the sample program is valid");
    p
}

/// A Simulation I-like replay of `steps` steps in the default arena: the sample program run
/// greedily on Q (with a little exploration), sensors 2, 5, 6, 4, 7 failing at steps 1000,
/// 2000, ...; a subnode judging a failed sensor loses Q each time it runs, so the program
/// switches to an alternative.
fn sample_replay(steps: u32) -> ReplayData {
    let arena = Arena::builtin("default").expect("built-in arena");
    let sim = SimConfig::default();
    let mut program = sample_program();
    let mut data = ReplayData::new(
        "Sample left-wall follower, 3 subnodes",
        &arena,
        &sim,
        nodes_from_program(&program),
    );
    data.subtitle =
        "Simulation I-like faults (2, 5, 6, 4, 7 every 1000 steps), default arena".to_string();
    data.graph_svg = Some(program_graph_svg(&program).expect("a valid program"));
    let mut world = World::new(&arena, &sim, 7);
    let (mut left, mut right) = (0, 0);
    let mut faults = SensorSet::empty();
    let mut lcg: u64 = 0x2545_f491_4f6c_dd1d;
    let mut draw = move || {
        lcg = lcg
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (lcg >> 33) as f64 / f64::from(1u32 << 31)
    };
    let choose = |program: &Program, node: u32, u: f64, pick: f64| -> u32 {
        if u < 0.03 {
            return (pick * f64::from(program.subnodes())) as u32 % program.subnodes();
        }
        (0..program.subnodes())
            .max_by(|&a, &b| {
                program
                    .q(NodeId(node), a)
                    .total_cmp(&program.q(NodeId(node), b))
            })
            .unwrap_or(0)
    };
    let mut node = program.start_next().0;
    let mut sub = choose(&program, node, draw(), draw());
    for step in 0..steps {
        if step > 0
            && step % 1000 == 0
            && let Some(&s) = crate::faults::PAPER_FAULT_ORDER.get((step / 1000 - 1) as usize)
        {
            faults.insert(s);
            world.set_faults(faults);
        }
        let readings = world.readings();
        let mut executed = Vec::new();
        let mut time = 0;
        loop {
            let id = NodeId(node);
            let branch = if program.kind(id) == NodeKind::Judgment {
                time += 1;
                let sensor = program.function(id, sub) as usize;
                if faults.contains(sensor) {
                    let q = program.q(id, sub);
                    program.set_q(id, sub, q * 0.97 - 0.001);
                }
                u32::from(i32::from(readings[sensor]) < program.param(id, sub))
            } else {
                time += 5;
                let a = program.param(id, sub);
                if program.function(id, sub) as usize == SET_RIGHT_WHEEL {
                    right = a;
                } else {
                    left = a;
                }
                0
            };
            executed.push(Executed {
                node,
                subnode: sub,
                branch,
            });
            node = program.next(id, sub, branch).0;
            sub = choose(&program, node, draw(), draw());
            if time >= 10 {
                break;
            }
        }
        world.set_wheel_speeds(left, right);
        world.step();
        let reward = wall::reward(right, left, &world.true_readings());
        data.push_step(&ReplayStep {
            pose: world.pose(),
            readings,
            left,
            right,
            reward,
            faults,
            executed: &executed,
        });
    }
    data
}

/// A worst case for size: `steps` steps of eight executed nodes each with two-digit node
/// numbers, poses and rewards with every decimal, readings of four digits.
fn dense_replay(steps: u32) -> ReplayData {
    let arena = Arena::builtin("default").expect("built-in arena");
    let sim = SimConfig::default();
    let nodes = nodes_from_program(&sample_program());
    let mut data = ReplayData::new("dense", &arena, &sim, nodes);
    let executed: Vec<Executed> = (0..8)
        .map(|i| Executed {
            node: 10 + i,
            subnode: 2,
            branch: 1,
        })
        .collect();
    for k in 0..steps {
        let f = f64::from(k);
        let faults = SensorSet::from_indices(
            &crate::faults::PAPER_FAULT_ORDER[..(k as usize / 1000).min(5)],
        )
        .expect("valid sensors");
        data.push_step(&ReplayStep {
            pose: Pose {
                x: 0.123_456_789 + f * 1.3e-4,
                y: 0.876_543_21 - f * 1.1e-4,
                theta: -3.051_234_5 + f * 1e-3,
            },
            readings: [1012, 1023, 1001, 1009, 1017, 1000, 1022, 1011],
            left: -10,
            right: -10,
            reward: -0.123_456_7,
            faults,
            executed: &executed,
        });
    }
    data
}

#[test]
fn the_page_loads_nothing_from_outside() {
    let html = replay_html(&sample_replay(50));
    assert!(html.contains("graph_svg"), "the sample has a graph");
    for bad in [
        "http://", "https://", "src=", "@import", "url(http", "//cdn",
    ] {
        assert!(!html.contains(bad), "the page contains {bad:?}");
    }
    assert!(!TEMPLATE.contains("http"), "the template names a URL");
    assert!(!TEMPLATE.contains("src="), "the template loads a resource");
}

#[test]
fn the_placeholder_is_replaced_once() {
    assert_eq!(TEMPLATE.matches(PLACEHOLDER).count(), 1);
    let html = replay_html(&sample_replay(3));
    assert!(!html.contains(PLACEHOLDER));
    assert!(html.contains("\"format\":\"gnprl-replay\",\"version\":1"));
}

#[test]
fn the_template_keeps_the_test_contract() {
    for needle in [
        "window.onerror",
        "unhandledrejection",
        "'data-ready'",
        "'data-step'",
        "'data-steps'",
        "'data-pose'",
        "'data-drawn'",
        "'data-done'",
        "'data-error'",
        "params.has('seek')",
        "params.get('play') === 'end'",
        "<script id=\"replay-data\" type=\"application/json\">__REPLAY_DATA__</script>",
    ] {
        assert!(TEMPLATE.contains(needle), "the template lost {needle:?}");
    }
    // The error handlers come before any other script.
    let first_script = TEMPLATE.find("<script").expect("a script");
    assert!(
        TEMPLATE[first_script..].find("window.onerror")
            < TEMPLATE[first_script..].find("</script>")
    );
}

#[test]
fn no_string_can_close_the_script_element() {
    let mut data = sample_replay(3);
    data.title = "</script><script>alert(1)</script><!--".to_string();
    let html = replay_html(&data);
    let start = html
        .find("<script id=\"replay-data\" type=\"application/json\">")
        .expect("the data element");
    let end = start + html[start..].find("</script>").expect("its end");
    let json_start = start + html[start..].find('>').expect("tag end") + 1;
    let json = &html[json_start..end];
    assert!(!json.contains('<'), "a raw < in the inlined JSON");
    let back: ReplayData = serde_json::from_str(json).expect("the inlined JSON parses");
    assert_eq!(back.title, data.title);
    assert_eq!(back, data);
}

#[test]
fn a_6000_step_episode_stays_under_2_mb() {
    let dense = replay_html(&dense_replay(6000)).len();
    assert!(dense < 2_000_000, "{dense} bytes for 6000 dense steps");
    let sample = replay_html(&sample_replay(6000));
    assert!(sample.len() < 2_000_000, "{} bytes", sample.len());
    // GNPRL_REPLAY_SAMPLE=/tmp/x.html writes the sample page (for the browser scripts).
    if let Some(path) = std::env::var_os("GNPRL_REPLAY_SAMPLE") {
        std::fs::write(&path, &sample).expect("write the sample replay");
        eprintln!("{} bytes (dense: {dense})", sample.len());
    }
}

#[test]
fn steps_fill_the_flat_arrays_and_fault_events() {
    let data = sample_replay(2500);
    assert_eq!(data.steps, 2500);
    assert_eq!(data.poses.len(), 3 * 2500);
    assert_eq!(data.readings.len(), 8 * 2500);
    assert_eq!(data.wheels.len(), 2 * 2500);
    assert_eq!(data.rewards.len(), 2500);
    assert_eq!(data.exec_counts.len(), 2500);
    let executed: u32 = data.exec_counts.iter().sum();
    assert_eq!(data.exec.len(), 3 * executed as usize);
    assert_eq!(
        data.faults,
        vec![
            FaultEvent {
                step: 1000,
                sensors: vec![2]
            },
            FaultEvent {
                step: 2000,
                sensors: vec![5]
            }
        ]
    );
    // Failed sensors read 0 from their step on.
    assert!((1000..2500).all(|k| data.readings[8 * k + 2] == 0));
    assert!(data.readings[..8000].iter().any(|&r| r > 0));
    assert_eq!(data.nodes.len(), 17);
    assert_eq!(data.nodes[1].subnodes[0].label, "sensor 2 ≥ 350");
    assert_eq!(data.nodes[10].subnodes[0].label, "right wheel = -5");
}

#[test]
fn pose_text_is_the_json_text_of_the_rounded_pose() {
    let pose = Pose {
        x: 0.612_344_9,
        y: 0.5,
        theta: -0.000_001,
    };
    assert_eq!(pose_text(pose), "0.61234,0.5,0.0");
    // The smallest magnitudes and whole numbers, written as the page writes them back.
    let small = Pose {
        x: 0.000_01,
        y: -0.000_014,
        theta: -3.0,
    };
    assert_eq!(pose_text(small), "0.00001,-0.00001,-3.0");
    let mut data = dense_replay(1);
    data.poses = vec![0.61234, 0.5, 0.0];
    let json = serde_json::to_string(&data).expect("serialises");
    assert!(json.contains("\"poses\":[0.61234,0.5,0.0]"));
}

#[test]
#[should_panic(expected = "sensors never recover")]
fn a_recovering_sensor_is_refused() {
    let mut data = dense_replay(1001);
    let step = ReplayStep {
        pose: Pose {
            x: 0.5,
            y: 0.5,
            theta: 0.0,
        },
        readings: [0; SENSOR_COUNT],
        left: 0,
        right: 0,
        reward: 0.0,
        faults: SensorSet::empty(),
        executed: &[],
    };
    data.push_step(&step);
}

/// The committed 3-subnode program of the paper-scale results.
fn committed() -> Program {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../docs/results/paper/runs/subnodes=3/run02/best.json");
    crate::train::load_individual(&path).expect("the committed program loads")
}

#[test]
fn a_recorded_episode_becomes_replay_data_step_by_step() {
    use crate::config::ExperimentConfig;
    use crate::scenario::{TestMode, run_test_episode};
    let program = committed();
    let arena = Arena::builtin("default").expect("built-in arena");
    let config = ExperimentConfig::default();
    let schedule = "100:2,200:5+6".parse().expect("a schedule");
    let episode = run_test_episode(
        &program,
        &arena,
        &config,
        schedule,
        300,
        TestMode::Learning,
        5,
    );
    let data = replay_of(&program, &arena, &config, &episode, "t");
    assert_eq!(data.steps, 300);
    assert_eq!(data.title, "t");
    assert_eq!(data.nodes, nodes_from_program(&program));
    assert!(data.graph_svg.is_none());
    let mut exec = Vec::new();
    for (k, t) in episode.trace.iter().enumerate() {
        let shown = [0, 1, 2]
            .map(|i| serde_json::to_string(&data.poses[3 * k + i]).expect("a number"))
            .join(",");
        assert_eq!(shown, pose_text(t.pose), "step {k}");
        assert_eq!(data.readings[8 * k..8 * k + 8], t.readings);
        assert_eq!(data.wheels[2 * k..2 * k + 2], [t.left, t.right]);
        assert_eq!(data.rewards[k], rounded(t.reward, REWARD_DECIMALS));
        assert_eq!(data.exec_counts[k] as usize, episode.visits_of(k).len());
        for v in episode.visits_of(k) {
            exec.extend([v.node, v.subnode, v.branch.unwrap_or(0)]);
        }
    }
    assert_eq!(data.exec, exec);
    assert_eq!(
        data.faults,
        [
            FaultEvent {
                step: 100,
                sensors: vec![2]
            },
            FaultEvent {
                step: 200,
                sensors: vec![5, 6]
            }
        ]
    );
}

#[test]
fn a_runs_replay_is_written_with_its_graph_and_a_bad_name_is_refused() {
    use crate::config::ExperimentConfig;
    use crate::scenario::Scenario;
    let program = committed();
    let arena = Arena::builtin("default").expect("built-in arena");
    let config = ExperimentConfig::default();
    let scenario =
        Scenario::custom("50:2".parse().expect("a schedule"), Some(120)).expect("a custom test");
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("runs/a/replay.html");
    write_run_replay(&path, &program, &arena, &config, &scenario, 7, "run a").expect("written");
    let html = std::fs::read_to_string(&path).expect("read back");
    let start = html
        .find("<script id=\"replay-data\" type=\"application/json\">")
        .expect("the data element");
    let json_start = start + html[start..].find('>').expect("tag end") + 1;
    let json_end = json_start + html[json_start..].find("</script>").expect("its end");
    let data: ReplayData = serde_json::from_str(&html[json_start..json_end]).expect("parses");
    assert_eq!(data.steps, 120);
    assert_eq!(data.title, "run a");
    assert!(data.subtitle.contains("faults 50:2") && data.subtitle.contains("seed 7"));
    let graph = data.graph_svg.expect("the graph inline");
    for k in 0..program.node_count() {
        assert!(graph.contains(&format!("id=\"node-{k}\"")), "node {k}");
    }
    assert!(!html.contains("http"), "the page names no URL");
    // The same seed gives the same page.
    let again = dir.path().join("again.html");
    write_run_replay(&again, &program, &arena, &config, &scenario, 7, "run a").expect("written");
    assert_eq!(std::fs::read(&again).expect("read"), html.as_bytes());

    let bad = dir.path().join("replay.svg");
    let err = write_run_replay(&bad, &program, &arena, &config, &scenario, 7, "x")
        .expect_err("not .html");
    assert!(
        err.to_string().contains("replay.svg") && err.is_bad_input(),
        "{err}"
    );
    assert!(!bad.exists());
    assert!(check_replay_path(std::path::Path::new("a/B.HTM")).is_ok());
    assert!(write_replay(&bad, &dense_replay(1)).is_err());
}
