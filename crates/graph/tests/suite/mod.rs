//! Shared helpers: a scripted toy task, the wall-following task's words, program shapes.

mod dot;
mod draw;
mod usage;

use gnp::{GnpConfig, Library, NodeId, ParamRange, Program, ProgramConfig, Task, seed};
use gnp_graph::Labels;

/// A task for hand-built programs: judgment `f` takes the branch its parameter names, so the
/// program scripts its own path; processing does nothing; every step pays 0.
#[derive(Clone)]
pub struct Script {
    pub library: Library,
}

impl Script {
    pub fn new(branches: usize) -> Script {
        Script {
            library: Library::new(
                vec![ParamRange::new(0, branches as i32 - 1); 2],
                vec![ParamRange::new(-10, 10); 2],
                branches,
            )
            .unwrap(),
        }
    }
}

impl Task for Script {
    fn library(&self) -> &Library {
        &self.library
    }
    fn reset(&mut self, _seed: u64) {}
    fn judge(&mut self, _agent: usize, _function: usize, param: i32) -> usize {
        param as usize
    }
    fn process(&mut self, _agent: usize, _function: usize, _param: i32) {}
    fn end_step(&mut self, _agent: usize) -> f64 {
        0.0
    }
}

/// The wall-following task's words.
pub struct Wall;

impl Labels for Wall {
    fn judgment(&self, function: u32, param: i32) -> String {
        format!("sensor {function} ≥ {param}")
    }
    fn processing(&self, function: u32, param: i32) -> String {
        let wheel = if function == 0 { "right" } else { "left" };
        format!("{wheel} wheel = {param}")
    }
}

/// The wall-following library: 8 sensors in [0, 1023], 2 wheels in [-10, 10], branches A/B.
pub fn wall_library() -> Library {
    Library::new(
        vec![ParamRange::new(0, 1023); 8],
        vec![ParamRange::new(-10, 10); 2],
        2,
    )
    .unwrap()
}

pub fn shape(judgment_nodes: u32, processing_nodes: u32, subnodes: u32) -> ProgramConfig {
    ProgramConfig {
        judgment_nodes,
        processing_nodes,
        subnodes: gnp::Subnodes::Fixed(subnodes),
    }
}

/// The paper's size: 8 judgment and 6 processing nodes (15 with the start node), 5 subnodes.
pub fn random_15x5(seed_value: u64) -> Program {
    let config = GnpConfig::paper(5);
    Program::random(&config.program, &wall_library(), &mut seed::rng(seed_value))
}

/// J1, J2, P3, P4 of two subnodes each and an unreachable P5, for the Script task. Greedy on
/// fixed Q (ε = 0, no learning) chooses the subnode marked *:
///   J1: 0 (Q 0) B -> P4       *1 (Q 1) A -> J2
///   J2: *0 (Q 5) B -> P3       1 (Q 0) A -> P4
///   P3: 0 (Q 0) -> J1         *1 (Q 2) -> P4
///   P4: *0 (Q 1) -> J2         1 (Q 0) -> J1
///   P5: both -> J1, and nothing leads to P5.
/// With delays 1 / 5 and a step threshold of 10, step 0 runs J1 J2 P3 P4 and every later step
/// J2 P3 P4.
pub fn scripted() -> (Script, Program) {
    let task = Script::new(2);
    let mut p = Program::blank(&shape(2, 3, 2), &task.library);
    let (a, b) = (0, 1);
    p.set_subnode(NodeId(1), 0, 0, b, &[NodeId(3), NodeId(4)]);
    p.set_subnode(NodeId(1), 1, 1, a, &[NodeId(2), NodeId(3)]);
    p.set_subnode(NodeId(2), 0, 0, b, &[NodeId(4), NodeId(3)]);
    p.set_subnode(NodeId(2), 1, 1, a, &[NodeId(4), NodeId(3)]);
    p.set_subnode(NodeId(3), 0, 0, 1, &[NodeId(1)]);
    p.set_subnode(NodeId(3), 1, 1, 3, &[NodeId(4)]);
    p.set_subnode(NodeId(4), 0, 0, -4, &[NodeId(2)]);
    p.set_subnode(NodeId(4), 1, 1, 5, &[NodeId(1)]);
    p.set_subnode(NodeId(5), 0, 0, 7, &[NodeId(1)]);
    p.set_subnode(NodeId(5), 1, 1, 8, &[NodeId(1)]);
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
    (task, p)
}

/// Episode parameters: `steps` steps, greedy, no learning, the default delays.
pub fn greedy(steps: u32) -> gnp::ExecParams {
    let mut config = GnpConfig::default();
    config.episode.steps = steps;
    config.learning.epsilon = 0.0;
    config.learning.enabled = false;
    gnp::ExecParams::from_config(&config)
}
