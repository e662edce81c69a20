//! The step rule, ε-greedy and Sarsa on hand-built programs (docs/MODEL.md, "Execution" and "Learning").

use super::{Event, Script};
use gnp::{
    EpisodeObserver, ExecParams, GnpConfig, GnpRng, NodeId, NodeRecord, Program, ProgramConfig,
    StepRecord, run_episode, seed,
};
use rand::{Rng, RngExt};

fn shape(judgment_nodes: u32, processing_nodes: u32, subnodes: u32) -> ProgramConfig {
    ProgramConfig {
        judgment_nodes,
        processing_nodes,
        subnodes: gnp::Subnodes::Fixed(subnodes),
    }
}

fn params(steps: u32, alpha: f64, gamma: f64, epsilon: f64, learning: bool) -> ExecParams {
    let mut config = GnpConfig::default();
    config.episode.steps = steps;
    config.learning.alpha = alpha;
    config.learning.gamma = gamma;
    config.learning.epsilon = epsilon;
    config.learning.enabled = learning;
    ExecParams::from_config(&config)
}

/// Runs and returns the task (with its log) and the step records.
fn run(program: &mut Program, task: &mut Script, params: &ExecParams) -> Vec<StepRecord> {
    let mut records = Vec::new();
    let mut rng = seed::rng(1);
    run_episode(program, task, params, &mut rng, &mut |r: &StepRecord| {
        records.push(*r)
    });
    records
}

#[test]
fn seven_judgments_and_one_processing_make_one_step() {
    // start -> J1 -> ... -> J7 -> P8 -> J1: 7 + 5 = 12 units, one step each time round.
    let mut task = Script::new(1, 1, 2);
    let mut p = Program::blank(&shape(7, 1, 1), &task.library);
    for j in 1..=7 {
        p.set_subnode(NodeId(j), 0, 0, 0, &[NodeId(j + 1), NodeId(j + 1)]);
    }
    p.set_subnode(NodeId(8), 0, 0, 4, &[NodeId(1)]);
    p.set_start_next(NodeId(1));
    p.validate(&task.library).unwrap();
    let records = run(&mut p, &mut task, &params(3, 0.9, 0.3, 0.0, true));
    let steps = task.steps_log();
    assert_eq!(steps.len(), 3);
    for step in &steps {
        let judges = step
            .iter()
            .filter(|e| matches!(e, Event::Judge { .. }))
            .count();
        assert_eq!(judges, 7);
        assert_eq!(
            step[7],
            Event::Process {
                function: 0,
                param: 4
            }
        );
        assert_eq!(
            step.len(),
            9,
            "7 judgments, 1 processing, end of step: {step:?}"
        );
    }
    assert!(records.iter().all(|r| r.transitions == 8));
}

#[test]
fn two_processings_make_one_step_and_the_pointer_carries_over() {
    // start -> P1 -> P2 -> P3 -> P1 ...; two processings (10 units) per step, so step 2 starts
    // at P3 where step 1 stopped — not at P1, where the start node points.
    let mut task = Script::new(1, 1, 2);
    let mut p = Program::blank(&shape(0, 3, 1), &task.library);
    for (node, speed, next) in [(1, 1, 2), (2, 2, 3), (3, 3, 1)] {
        p.set_subnode(NodeId(node), 0, 0, speed, &[NodeId(next)]);
    }
    p.set_start_next(NodeId(1));
    p.validate(&task.library).unwrap();
    run(&mut p, &mut task, &params(3, 0.9, 0.3, 0.0, true));
    let speeds: Vec<Vec<i32>> = task
        .steps_log()
        .iter()
        .map(|s| {
            s.iter()
                .filter_map(|e| match e {
                    Event::Process { param, .. } => Some(*param),
                    _ => None,
                })
                .collect()
        })
        .collect();
    assert_eq!(speeds, vec![vec![1, 2], vec![3, 1], vec![2, 3]]);
}

#[test]
fn task_state_persists_across_a_step_without_processing() {
    // start -> P11 (speed 7) -> J1 .. J10 -> J1 ...: step 1 is P11 + J1..J5, step 2 is J6..J10 and
    // J1..J5 with no processing at all; the speed set in step 1 is still the task's in step 2.
    let mut task = Script::new(1, 1, 2);
    let mut p = Program::blank(&shape(10, 1, 1), &task.library);
    for j in 1..=10 {
        let next = if j == 10 { 1 } else { j + 1 };
        p.set_subnode(NodeId(j), 0, 0, 0, &[NodeId(next), NodeId(next)]);
    }
    p.set_subnode(NodeId(11), 0, 0, 7, &[NodeId(1)]);
    p.set_start_next(NodeId(11));
    p.validate(&task.library).unwrap();
    run(&mut p, &mut task, &params(3, 0.9, 0.3, 0.0, true));
    let steps = task.steps_log();
    assert_eq!(steps[0].len(), 1 + 5 + 1);
    assert_eq!(steps[1].len(), 10 + 1);
    assert!(steps[1].iter().all(|e| !matches!(e, Event::Process { .. })));
    assert_eq!(steps[1].last(), Some(&Event::EndStep { speed: 7 }));
}

#[test]
fn judgment_branch_selects_the_connection() {
    // J1 with param 1 returns branch B (index 1) -> P3; branch A would go to P2.
    let mut task = Script::new(1, 1, 2);
    let mut p = Program::blank(&shape(1, 2, 1), &task.library);
    p.set_subnode(NodeId(1), 0, 0, 1, &[NodeId(2), NodeId(3)]);
    p.set_subnode(NodeId(2), 0, 0, -2, &[NodeId(1)]);
    p.set_subnode(NodeId(3), 0, 0, 3, &[NodeId(1)]);
    p.set_start_next(NodeId(1));
    run(&mut p, &mut task, &params(2, 0.9, 0.3, 0.0, true));
    assert!(task.log.contains(&Event::Process {
        function: 0,
        param: 3
    }));
    assert!(!task.log.contains(&Event::Process {
        function: 0,
        param: -2
    }));
}

/// P1 <-> P2 with four subnodes each; subnode `s` of P1 runs function `s` and has Q `q[s]`, every
/// subnode of P2 runs function 0 with Q 0.
fn four_choices(q: [f64; 4]) -> (Script, Program) {
    let task = Script::new(1, 4, 2);
    let mut p = Program::blank(&shape(0, 2, 4), &task.library);
    for s in 0..4 {
        p.set_subnode(NodeId(1), s, s, 0, &[NodeId(2)]);
        p.set_subnode(NodeId(2), s, 0, 0, &[NodeId(1)]);
        p.set_q(NodeId(1), s, q[s as usize]);
    }
    p.set_start_next(NodeId(1));
    (task, p)
}

/// The subnode of P1 each step ran: every step runs P1 then P2, so its first processing is P1's.
fn p1_choices(task: &Script) -> Vec<usize> {
    task.steps_log()
        .iter()
        .filter(|step| !step.is_empty())
        .map(|step| match step.first() {
            Some(Event::Process { function, .. }) => *function,
            other => panic!("a step began with {other:?}"),
        })
        .collect()
}

/// Counts how often each subnode of node 1 runs, over `steps` steps of P1 <-> P2 with frozen Q.
fn choice_counts(q: [f64; 4], epsilon: f64, steps: u32) -> [usize; 4] {
    let (mut task, mut p) = four_choices(q);
    run(&mut p, &mut task, &params(steps, 0.9, 0.3, epsilon, false));
    let mut counts = [0; 4];
    for s in p1_choices(&task) {
        counts[s] += 1;
    }
    counts
}

/// The generator seeded 7 after a 50-step episode of `program` at ε = `epsilon`, without learning.
fn generator_after(program: &mut Program, task: &mut Script, epsilon: f64) -> GnpRng {
    let mut rng = seed::rng(7);
    let params = params(50, 0.9, 0.3, epsilon, false);
    run_episode(program, task, &params, &mut rng, &mut ());
    rng
}

#[test]
fn epsilon_zero_and_one_make_no_exploration_draw() {
    // ε = 0 without ties draws nothing at all: the generator is untouched after the episode.
    let (mut task, mut p) = four_choices([1.0, 3.0, 2.0, 0.0]);
    for s in 0..4 {
        p.set_q(NodeId(2), s, f64::from(s));
    }
    let mut rng = generator_after(&mut p, &mut task, 0.0);
    assert_eq!(rng.next_u64(), seed::rng(7).next_u64());
    // ε = 1 draws only the uniform pick: P1's choices are every other draw of the stream (the
    // draws in between choose at P2), with no ε draw between them.
    let (mut task, mut p) = four_choices([1.0, 3.0, 2.0, 0.0]);
    generator_after(&mut p, &mut task, 1.0);
    let mut stream = seed::rng(7);
    let expected: Vec<usize> = (0..50)
        .map(|_| {
            let at_p1 = stream.random_range(0..4);
            let _at_p2: usize = stream.random_range(0..4);
            at_p1
        })
        .collect();
    assert_eq!(p1_choices(&task), expected);
}

#[test]
fn greedy_choice_picks_the_largest_q() {
    assert_eq!(
        choice_counts([1.0, 3.0, 2.0, 0.0], 0.0, 1000),
        [0, 1000, 0, 0]
    );
}

#[test]
fn greedy_ties_are_broken_uniformly_among_all_maxima() {
    let counts = choice_counts([1.0, 3.0, 3.0, 2.0], 0.0, 4000);
    assert_eq!(counts[0] + counts[3], 0, "{counts:?}");
    for &c in &counts[1..3] {
        assert!((1800..=2200).contains(&c), "tie not uniform: {counts:?}");
    }
}

#[test]
fn epsilon_one_is_uniform() {
    let counts = choice_counts([1.0, 3.0, 2.0, 0.0], 1.0, 4000);
    for c in counts {
        assert!((850..=1150).contains(&c), "not uniform: {counts:?}");
    }
}

#[test]
fn epsilon_explores_at_its_rate() {
    // ε = 0.2: the greedy subnode with probability 0.8 + 0.2/4 = 0.85.
    let counts = choice_counts([1.0, 3.0, 2.0, 0.0], 0.2, 10_000);
    assert!((8300..=8700).contains(&counts[1]), "{counts:?}");
}

#[test]
fn sarsa_matches_a_hand_computed_sequence() {
    // P1 <-> P2, one step = P1 then P2, so P1 -> P2 carries r = 0 and P2 -> P1 ends the step and
    // carries its reward. α = 0.5, γ = 0.5, Q1 = 1, Q2 = 2 at the start; rewards 1.0, 0.5, 0.25.
    //  t1 P1->P2 r=0   : Q1 = 1    + 0.5 (0    + 0.5·2      − 1)    = 1
    //  t2 P2->P1 r=1   : Q2 = 2    + 0.5 (1    + 0.5·1      − 2)    = 1.75
    //  t3 P1->P2 r=0   : Q1 = 1    + 0.5 (0    + 0.5·1.75   − 1)    = 0.9375
    //  t4 P2->P1 r=0.5 : Q2 = 1.75 + 0.5 (0.5  + 0.5·0.9375 − 1.75) = 1.359375
    //  t5 P1->P2 r=0   : Q1 = 0.9375 + 0.5 (0  + 0.5·1.359375 − 0.9375) = 0.80859375
    //  t6 P2->P1 r=0.25: Q2 = 1.359375 + 0.5 (0.25 + 0.5·0.80859375 − 1.359375) = 1.0068359375
    let mut task = Script::new(1, 1, 2);
    task.rewards = vec![1.0, 0.5, 0.25];
    let mut p = Program::blank(&shape(0, 2, 1), &task.library);
    p.set_subnode(NodeId(1), 0, 0, 1, &[NodeId(2)]);
    p.set_subnode(NodeId(2), 0, 0, 2, &[NodeId(1)]);
    p.set_q(NodeId(1), 0, 1.0);
    p.set_q(NodeId(2), 0, 2.0);
    p.set_start_next(NodeId(1));
    let mut trace = Vec::new();
    for steps in 1..=3 {
        let mut q = p.clone();
        let mut t = task.clone();
        run(&mut q, &mut t, &params(steps, 0.5, 0.5, 0.0, true));
        trace.push((q.q(NodeId(1), 0), q.q(NodeId(2), 0)));
    }
    let expected = [(1.0, 1.75), (0.9375, 1.359375), (0.80859375, 1.0068359375)];
    for ((q1, q2), (e1, e2)) in trace.iter().zip(expected) {
        assert!(
            (q1 - e1).abs() < 1e-12 && (q2 - e2).abs() < 1e-12,
            "{trace:?}"
        );
    }
}

#[test]
fn sarsa_uses_the_q_of_the_subnode_chosen_next() {
    // P2 has Q = [0.3, 0.8]; greedy chooses subnode 1, so the update of P1 uses 0.8:
    // Q1 = 0 + 1.0 (0 + 0.5·0.8 − 0) = 0.4 after the first transition (α = 1, γ = 0.5).
    let mut task = Script::new(1, 1, 2);
    let mut p = Program::blank(&shape(0, 2, 2), &task.library);
    for s in 0..2 {
        p.set_subnode(NodeId(1), s, 0, 1, &[NodeId(2)]);
        p.set_subnode(NodeId(2), s, 0, 2, &[NodeId(1)]);
    }
    p.set_q(NodeId(1), 0, 0.0);
    p.set_q(NodeId(1), 1, -1.0);
    p.set_q(NodeId(2), 0, 0.3);
    p.set_q(NodeId(2), 1, 0.8);
    p.set_start_next(NodeId(1));
    // Threshold 5: P1 alone ends a step with reward 0, so exactly one update of Q1 happens in step 1.
    let mut ep = params(1, 1.0, 0.5, 0.0, true);
    ep.timing.step_threshold = 5;
    run(&mut p, &mut task, &ep);
    assert!((p.q(NodeId(1), 0) - 0.4).abs() < 1e-12);
    assert_eq!(p.q(NodeId(2), 1), 0.8, "node 2 has not been left yet");
}

#[test]
fn frozen_learning_leaves_q_unchanged() {
    let mut task = Script::new(1, 1, 2);
    task.rewards = vec![1.0; 10];
    let mut p = Program::blank(&shape(0, 2, 1), &task.library);
    p.set_start_next(NodeId(1));
    let before = p.clone();
    run(&mut p, &mut task, &params(10, 0.9, 0.3, 0.1, false));
    assert_eq!(p, before);
}

#[test]
fn fitness_is_the_mean_reward() {
    let mut task = Script::new(1, 1, 2);
    task.rewards = vec![1.0, 0.0, 0.5, 0.5];
    let mut p = Program::blank(&shape(0, 2, 1), &task.library);
    p.set_start_next(NodeId(1));
    let mut rng = seed::rng(3);
    let outcome = run_episode(
        &mut p,
        &mut task,
        &params(4, 0.9, 0.3, 0.1, true),
        &mut rng,
        &mut (),
    );
    assert_eq!(outcome.total_reward, 2.0);
    assert_eq!(outcome.fitness, 0.5);
}

/// What an observer saw, in order.
#[derive(Debug, PartialEq)]
enum Seen {
    Node(NodeRecord),
    Step(StepRecord),
}

/// Collects every node and step record.
#[derive(Default)]
struct Recorder(Vec<Seen>);

impl EpisodeObserver for Recorder {
    fn on_step(&mut self, record: &StepRecord) {
        self.0.push(Seen::Step(*record));
    }
    fn on_node(&mut self, record: &NodeRecord) {
        self.0.push(Seen::Node(*record));
    }
}

#[test]
fn every_node_execution_is_reported_in_order() {
    // J1, J2, P3, P4 with two subnodes each; greedy (ε = 0) on fixed Q (no learning) picks the
    // subnode marked *, and the Script's judgments take the branch their parameter names:
    //   J1: 0 (Q 0) B -> P4       *1 (Q 1) A -> J2
    //   J2: *0 (Q 5) B -> P3       1 (Q 0) A -> P4
    //   P3: 0 (Q 0) -> J1         *1 (Q 2) -> P4
    //   P4: *0 (Q 1) -> J2         1 (Q 0) -> J1
    // Delays 1 (judgment) and 5 (processing), a step ends at 10 units or more:
    //   step 0: start -> J1 (1) -> J2 (2) -> P3 (7) -> P4 (12), end
    //   step 1: J2 (1) -> P3 (6) -> P4 (11), end; step 2 the same.
    let mut task = Script::new(1, 1, 2);
    let mut p = Program::blank(&shape(2, 2, 2), &task.library);
    let (a, b) = (0, 1);
    p.set_subnode(NodeId(1), 0, 0, b, &[NodeId(3), NodeId(4)]);
    p.set_subnode(NodeId(1), 1, 0, a, &[NodeId(2), NodeId(3)]);
    p.set_subnode(NodeId(2), 0, 0, b, &[NodeId(4), NodeId(3)]);
    p.set_subnode(NodeId(2), 1, 0, a, &[NodeId(4), NodeId(3)]);
    p.set_subnode(NodeId(3), 0, 0, 1, &[NodeId(1)]);
    p.set_subnode(NodeId(3), 1, 0, 3, &[NodeId(4)]);
    p.set_subnode(NodeId(4), 0, 0, -4, &[NodeId(2)]);
    p.set_subnode(NodeId(4), 1, 0, 5, &[NodeId(1)]);
    for (node, q) in [
        (1, [0.0, 1.0]),
        (2, [5.0, 0.0]),
        (3, [0.0, 2.0]),
        (4, [1.0, 0.0]),
    ] {
        for (s, q) in q.into_iter().enumerate() {
            p.set_q(NodeId(node), s as u32, q);
        }
    }
    p.set_start_next(NodeId(1));
    p.validate(&task.library).unwrap();

    let mut seen = Recorder::default();
    let outcome = run_episode(
        &mut p,
        &mut task,
        &params(3, 0.9, 0.3, 0.0, false),
        &mut seed::rng(1),
        &mut seen,
    );
    let node = |step, node, subnode, branch, next| {
        Seen::Node(NodeRecord {
            step,
            agent: 0,
            node: NodeId(node),
            subnode,
            branch,
            next: NodeId(next),
        })
    };
    let end = |step, transitions| {
        Seen::Step(StepRecord {
            step,
            agent: 0,
            reward: 0.0,
            transitions,
        })
    };
    let mut expected = vec![
        node(0, 1, 1, Some(0), 2),
        node(0, 2, 0, Some(1), 3),
        node(0, 3, 1, None, 4),
        node(0, 4, 0, None, 2),
        end(0, 4),
    ];
    for step in 1..3 {
        expected.extend([
            node(step, 2, 0, Some(1), 3),
            node(step, 3, 1, None, 4),
            node(step, 4, 0, None, 2),
            end(step, 3),
        ]);
    }
    assert_eq!(seen.0, expected);
    assert_eq!(outcome.transitions, 10);
}

#[test]
fn node_records_chain_and_add_up_to_the_transitions() {
    // A random program, exploring and learning: each record's `next` is the connection its
    // subnode and branch name, the next record of the agent starts there, and there are as many
    // records as transitions.
    let task = Script::new(3, 2, 3);
    let p = Program::random(&shape(6, 4, 3), &task.library, &mut seed::rng(11));
    let mut seen = Recorder::default();
    let outcome = run_episode(
        &mut p.clone(),
        &mut task.clone(),
        &params(200, 0.9, 0.3, 0.3, true),
        &mut seed::rng(5),
        &mut seen,
    );
    let nodes: Vec<NodeRecord> = seen
        .0
        .iter()
        .filter_map(|s| match s {
            Seen::Node(r) => Some(*r),
            Seen::Step(_) => None,
        })
        .collect();
    assert_eq!(nodes.len() as u64, outcome.transitions);
    assert_eq!(nodes[0].node, p.start_next());
    for pair in nodes.windows(2) {
        assert_eq!(pair[0].next, pair[1].node, "{pair:?}");
    }
    // Connections do not change within an episode (only Q does, and `p` ran on a copy).
    for r in &nodes {
        assert_eq!(
            p.next(r.node, r.subnode, r.branch.unwrap_or(0)),
            r.next,
            "{r:?}"
        );
        let judgment = p.kind(r.node) == gnp::NodeKind::Judgment;
        assert_eq!(r.branch.is_some(), judgment, "{r:?}");
    }
    // Each step's records sum to its transitions.
    let mut per_step = 0u32;
    for s in &seen.0 {
        match s {
            Seen::Node(_) => per_step += 1,
            Seen::Step(step) => {
                assert_eq!(step.transitions, per_step, "step {}", step.step);
                per_step = 0;
            }
        }
    }
}

/// P1 → P2 → P1 …, one subnode each: every step is P1 (5 units) then P2 (5), and P2's transition
/// ends it. Step rewards 1, 2, 3, …; the task ends the episode after 2 steps as `end` says.
fn ended_after_two_steps(end: gnp::EpisodeEnd) -> (Program, Script, gnp::EpisodeOutcome) {
    let mut task = Script::new(1, 1, 2);
    task.rewards = vec![1.0, 2.0, 3.0, 4.0, 5.0];
    task.end = Some((2, end));
    let mut p = Program::blank(&shape(0, 2, 1), &task.library);
    p.set_subnode(NodeId(1), 0, 0, 1, &[NodeId(2)]);
    p.set_subnode(NodeId(2), 0, 0, 2, &[NodeId(1)]);
    p.set_start_next(NodeId(1));
    p.validate(&task.library).unwrap();
    let mut rng = seed::rng(1);
    let outcome = run_episode(
        &mut p,
        &mut task,
        &params(5, 0.5, 0.5, 0.0, true),
        &mut rng,
        &mut (),
    );
    (p, task, outcome)
}

#[test]
fn a_task_that_ends_its_episode_stops_it_after_that_step() {
    for end in [gnp::EpisodeEnd::Terminated, gnp::EpisodeEnd::Truncated] {
        let (_, task, outcome) = ended_after_two_steps(end);
        assert_eq!(task.steps_log().len(), 2, "{end:?}");
        assert_eq!(outcome.steps, 2, "{end:?}");
        assert_eq!(outcome.total_reward, 3.0, "{end:?}");
        assert_eq!(outcome.transitions, 4, "{end:?}");
        // Eq. 2 over the steps run, not the steps configured.
        assert_eq!(outcome.fitness, 1.5, "{end:?}");
    }
}

#[test]
fn a_terminated_episode_s_last_update_has_no_successor_and_a_truncated_one_bootstraps() {
    // α = γ = 0.5. Step 0: Q1 = 0 + 0.5 (0 + 0.5·0 − 0) = 0; Q2 = 0.5 (1 + 0.5·0 − 0) = 0.5.
    // Step 1: Q1 = 0.5 (0 + 0.5·0.5) = 0.125; then P2's update with reward 2:
    //   terminated: Q2 = 0.5 + 0.5 (2 − 0.5) = 1.25;
    //   truncated:  Q2 = 0.5 + 0.5 (2 + 0.5·0.125 − 0.5) = 1.28125.
    let (p, _, _) = ended_after_two_steps(gnp::EpisodeEnd::Terminated);
    assert_eq!((p.q(NodeId(1), 0), p.q(NodeId(2), 0)), (0.125, 1.25));
    let (p, _, _) = ended_after_two_steps(gnp::EpisodeEnd::Truncated);
    assert_eq!((p.q(NodeId(1), 0), p.q(NodeId(2), 0)), (0.125, 1.28125));
}

/// Runs `program` on `task` with a [`gnp::Stepper`], making each step's end as `run_episode`
/// would: `end_step`'s reward and `episode_over`'s end. Returns the total reward and steps.
fn stepped<T: gnp::Task>(
    program: &mut Program,
    task: &mut T,
    params: &ExecParams,
    rng: &mut GnpRng,
) -> (f64, u32) {
    let mut stepper = gnp::Stepper::new(program, params, rng);
    let mut total = 0.0;
    for _ in 0..params.steps {
        stepper.act(program, task, rng);
        let reward = task.end_step(0);
        let end = task.episode_over();
        stepper.reward(program, reward, end);
        total += reward;
        if end.is_some() {
            break;
        }
    }
    (total, stepper.step())
}

#[test]
fn an_episode_stepped_from_outside_is_the_episode_run_episode_runs() {
    let ring = super::Ring::new();
    let mut config = GnpConfig {
        program: shape(5, 4, 3),
        ..GnpConfig::default()
    };
    config.episode.steps = 200;
    let params = ExecParams::from_config(&config);
    for seed in 0..5 {
        let mut rng = seed::rng(seed);
        let program = Program::random(&config.program, &ring.library, &mut rng);
        let (mut a, mut b) = (program.clone(), program);
        let (mut task_a, mut task_b) = (ring.clone(), ring.clone());
        gnp::Task::reset(&mut task_a, seed);
        gnp::Task::reset(&mut task_b, seed);
        let (mut rng_a, mut rng_b) = (seed::rng(100 + seed), seed::rng(100 + seed));
        let outcome = run_episode(&mut a, &mut task_a, &params, &mut rng_a, &mut ());
        let (total, steps) = stepped(&mut b, &mut task_b, &params, &mut rng_b);
        assert_eq!((outcome.total_reward, outcome.steps), (total, steps));
        let bits = |p: &Program| p.q_values().iter().map(|q| q.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "seed {seed}");
        assert_eq!(task_a.position, task_b.position);
        assert_eq!(rng_a.next_u64(), rng_b.next_u64());
    }
}

#[test]
fn a_stepped_episode_ends_as_the_task_says() {
    for end in [gnp::EpisodeEnd::Terminated, gnp::EpisodeEnd::Truncated] {
        let (expected, _, _) = ended_after_two_steps(end);
        let mut task = Script::new(1, 1, 2);
        task.rewards = vec![1.0, 2.0, 3.0, 4.0, 5.0];
        task.end = Some((2, end));
        let mut p = Program::blank(&shape(0, 2, 1), &task.library);
        p.set_subnode(NodeId(1), 0, 0, 1, &[NodeId(2)]);
        p.set_subnode(NodeId(2), 0, 0, 2, &[NodeId(1)]);
        p.set_start_next(NodeId(1));
        let mut rng = seed::rng(1);
        let (total, steps) = stepped(&mut p, &mut task, &params(5, 0.5, 0.5, 0.0, true), &mut rng);
        assert_eq!((total, steps), (3.0, 2));
        assert_eq!(p.q_values(), expected.q_values(), "{end:?}");
    }
}
