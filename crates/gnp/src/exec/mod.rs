//! Running a program on a task for one episode: node transitions, ε-greedy and Sarsa.
//!
//! Here: the parameters, the records and the observer of an episode, the step loop and Sarsa's
//! update ([`run_episode`]); the ε-greedy choice of a subnode is in `choice`.
//!
//! The rules (paper §2.1, §2.3, §2.4.1; docs/MODEL.md, "Execution" and "Learning"):
//! * Within a step nodes execute one after another, each adding its delay; the step ends right
//!   after the node that brings the step's time to `step_threshold` or more. The node pointer
//!   carries over to the next step; the time restarts at 0. The start node runs once per episode.
//! * On arriving at a node one subnode is chosen ε-greedy (ties among the largest Q broken
//!   uniformly at random) and that choice is the one executed there (on-policy).
//! * After each transition `i --(p1)--> j` with `p2` chosen at `j`:
//!   `Q[i][p1] += α (r + γ Q[j][p2] − Q[i][p1])`, where `r` is the step's reward when executing `i`
//!   ended the step and 0 otherwise. When the task says the episode terminated after that step
//!   ([`Task::episode_over`], [`EpisodeEnd::Terminated`]) the update has no successor:
//!   `Q[i][p1] += α (r − Q[i][p1])`; the episode then stops at the end of the step, as it does
//!   when the task says it was truncated (whose update bootstraps as usual).
//!
//! Invariants: the hot loop allocates nothing (one small `Vec` of agent pointers per episode), but
//! for the adaptive mode's rare recoveries, which reorder every node's subnodes. An observer sees
//! every node executed only if it implements [`EpisodeObserver::on_node`]; with `()` (and any
//! observer of steps only) the loop compiles to the same instructions as without the call
//! (checked with callgrind on `examples/episodes.rs`).

mod choice;
mod stepper;

pub use stepper::Stepper;

use crate::adaptive::{AdaptiveConfig, Signal, TroubleDetector};
use crate::config::{GnpConfig, LearningConfig, TimingConfig};
use crate::program::{NodeId, Program};
use crate::seed::GnpRng;
use crate::task::{EpisodeEnd, Task};
use choice::{Exploration, choose};

/// What one episode needs from the configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExecParams {
    pub timing: TimingConfig,
    pub learning: LearningConfig,
    /// Steps in the episode (fewer if the task ends it: [`Task::episode_over`]).
    pub steps: u32,
    /// The automatic choice of the number of subnodes (`None`: the paper's fixed number).
    pub adaptive: Option<AdaptiveConfig>,
}

impl ExecParams {
    pub fn from_config(config: &GnpConfig) -> Self {
        ExecParams {
            timing: config.timing,
            learning: config.learning,
            steps: config.episode.steps,
            adaptive: config
                .program
                .subnodes
                .is_adaptive()
                .then_some(config.adaptive),
        }
    }
}

/// One ended step of one agent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    /// 0-based step index.
    pub step: u32,
    pub agent: u32,
    pub reward: f64,
    /// Node transitions executed in this step by this agent.
    pub transitions: u32,
}

/// One execution of a judgment or processing node by one agent.
///
/// The start node executes no function and is never reported, so an episode reports exactly
/// [`EpisodeOutcome::transitions`] of these, and a step as many as its
/// [`StepRecord::transitions`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct NodeRecord {
    /// 0-based step index.
    pub step: u32,
    pub agent: u32,
    /// The node executed (never the start node).
    pub node: NodeId,
    /// The subnode chosen there, `0..m`: its position in the node at that moment (the adaptive
    /// mode's recoveries reorder a node's subnodes by Q between steps).
    pub subnode: u32,
    /// The branch a judgment took; `None` for a processing node.
    pub branch: Option<u32>,
    /// Where the connection taken leads: the node executed next.
    pub next: NodeId,
}

/// Sees the episode as it runs: every executed node ([`on_node`](Self::on_node), by default
/// ignored) and every ended step ([`on_step`](Self::on_step)). For one agent's step the calls
/// come in order: one `on_node` per node executed, the last of them right before the step's
/// `on_step`. Implemented for every `FnMut(&StepRecord)` (steps only); `()` records nothing,
/// and with it the executor does exactly the work it does without an observer.
pub trait EpisodeObserver {
    fn on_step(&mut self, record: &StepRecord);

    /// Called after each judgment or processing node has executed its function (the task has
    /// answered), before the choice at the next node.
    #[inline]
    fn on_node(&mut self, record: &NodeRecord) {
        let _ = record;
    }
}

impl EpisodeObserver for () {
    #[inline]
    fn on_step(&mut self, _: &StepRecord) {}
}

impl<F: FnMut(&StepRecord)> EpisodeObserver for F {
    #[inline]
    fn on_step(&mut self, record: &StepRecord) {
        self(record)
    }
}

/// The result of one episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeOutcome {
    /// The task's fitness of the episode (Eq. 2 by default: mean reward).
    pub fitness: f64,
    pub total_reward: f64,
    /// Steps run: [`ExecParams::steps`], or fewer if the task ended the episode.
    pub steps: u32,
    /// Node transitions executed, all agents together.
    pub transitions: u64,
}

/// Where one agent stands: its current node and the subnode already chosen there.
#[derive(Clone, Copy, Debug)]
struct Pointer {
    node: u32,
    /// Flat subnode index of the choice made on arrival.
    sub: usize,
}

/// Sarsa's update of `Q[sub]` after the transition to `next_sub` with reward `reward`.
#[inline(always)]
fn sarsa(program: &mut Program, sub: usize, next_sub: usize, reward: f64, alpha: f64, gamma: f64) {
    // `reward + ...` also when the reward is 0: `0.0 + x` is not `x` for x = -0.0, and the
    // update must be bit for bit the same whichever branch makes it.
    let target = reward + gamma * program.q[next_sub];
    let q = &mut program.q[sub];
    *q += alpha * (target - *q);
}

/// What the transitions of a step read and do not change (ε may change between steps).
#[derive(Clone, Copy)]
struct StepRules {
    timing: TimingConfig,
    alpha: f64,
    gamma: f64,
    learning: bool,
    judgment_nodes: u32,
    stride: usize,
    exploration: Exploration,
}

/// One step of every agent; returns the step's reward and adds to `totals` (total reward,
/// transitions). `M` is the number of selectable subnodes when it is a paper size (1-5), else 0
/// and `active` gives it.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn one_step<T: Task + ?Sized, O: EpisodeObserver + ?Sized, const M: usize>(
    program: &mut Program,
    task: &mut T,
    pointers: &mut [Pointer],
    rules: StepRules,
    active: usize,
    step: u32,
    rng: &mut GnpRng,
    observer: &mut O,
    totals: &mut (f64, u64),
) -> f64 {
    let m = if M == 0 { active } else { M };
    // Copied out, so that the loop keeps them in registers.
    let StepRules {
        timing,
        alpha,
        gamma,
        learning,
        judgment_nodes,
        stride,
        exploration,
    } = rules;
    let (total_reward, transitions) = totals;
    let mut step_reward = 0.0;
    for (agent, pointer) in pointers.iter_mut().enumerate() {
        let mut time = if step == 0 { timing.start_delay } else { 0 };
        let mut step_transitions = 0u32;
        loop {
            let Pointer { node, sub } = *pointer;
            let function = usize::from(program.functions[sub]);
            let param = program.params[sub];
            let (next, branch) = if node <= judgment_nodes {
                time += timing.judgment_delay;
                let branch = task.judge(agent, function, param);
                debug_assert!(branch < stride, "task returned branch {branch}");
                (program.next[sub * stride + branch], Some(branch as u32))
            } else {
                time += timing.processing_delay;
                task.process(agent, function, param);
                (program.next[sub * stride], None)
            };
            // With `()` the record is never built: the call is inlined to nothing.
            observer.on_node(&NodeRecord {
                step,
                agent: agent as u32,
                node: NodeId(node),
                subnode: (sub - program.flat(node, 0)) as u32,
                branch,
                next: NodeId(next),
            });
            // The choice at `next` comes before the step's end: `end_step` touches neither the
            // program nor `rng`, so the order changes nothing, and the end of the step is then
            // one branch instead of two (the end comes after an irregular number of
            // transitions: each of the two mispredicted about once per step).
            let next_sub = choose(program, next, m, exploration, rng);
            *pointer = Pointer {
                node: next,
                sub: next_sub,
            };
            step_transitions += 1;
            if time < timing.step_threshold {
                if learning {
                    sarsa(program, sub, next_sub, 0.0, alpha, gamma);
                }
            } else {
                let reward = task.end_step(agent);
                if learning {
                    // A terminal state has no successor: `gamma · Q[next]` drops out. For a task
                    // whose episodes never end (`episode_over` is `None`) this folds to `gamma`.
                    let gamma = match task.episode_over() {
                        Some(EpisodeEnd::Terminated) => 0.0,
                        _ => gamma,
                    };
                    sarsa(program, sub, next_sub, reward, alpha, gamma);
                }
                *total_reward += reward;
                step_reward += reward;
                *transitions += u64::from(step_transitions);
                observer.on_step(&StepRecord {
                    step,
                    agent: agent as u32,
                    reward,
                    transitions: step_transitions,
                });
                break;
            }
        }
    }
    step_reward
}

/// Runs `program` on `task` for `params.steps` steps, learning with Sarsa when enabled, and
/// returns the episode's outcome. The task must have been [`reset`](Task::reset) by the caller.
pub fn run_episode<T: Task + ?Sized, O: EpisodeObserver + ?Sized>(
    program: &mut Program,
    task: &mut T,
    params: &ExecParams,
    rng: &mut GnpRng,
    observer: &mut O,
) -> EpisodeOutcome {
    let learning = params.learning;
    let base_exploration = Exploration::new(learning.epsilon);
    // Fixed for the episode but for ε, which the adaptive mode raises for a while.
    let mut rules = StepRules {
        timing: params.timing,
        alpha: learning.alpha,
        gamma: learning.gamma,
        learning: learning.enabled,
        judgment_nodes: program.judgment_nodes,
        stride: program.branches as usize,
        exploration: base_exploration,
    };
    let agents = task.agents().max(1);

    let adaptive = params.adaptive.unwrap_or_default();
    let mut detector = params.adaptive.map(TroubleDetector::new);
    let all = program.subnodes as usize;
    let mut active = if params.adaptive.is_some() {
        (adaptive.base_subnodes as usize).clamp(1, all)
    } else {
        all
    };
    let mut boost_left = 0u32;

    let start = program.start_next;
    let mut pointers: Vec<Pointer> = (0..agents)
        .map(|_| Pointer {
            node: start,
            sub: choose(program, start, active, rules.exploration, rng),
        })
        .collect();

    // (total reward, transitions)
    let mut totals = (0.0, 0u64);
    let mut steps_run = params.steps;
    // One copy of the step per paper size of `m`, so that the choice among the Q values is
    // unrolled and needs no dispatch on every transition.
    macro_rules! step_for {
        ($m:literal, $step:expr) => {
            one_step::<T, O, $m>(
                program,
                task,
                &mut pointers,
                rules,
                active,
                $step,
                rng,
                observer,
                &mut totals,
            )
        };
    }
    let Some(detector) = detector.as_mut() else {
        // `m` never changes: the dispatch on it is made once for the episode, and each copy of
        // the step loop keeps its state in registers from one step to the next.
        macro_rules! steps_for {
            ($m:literal) => {
                for step in 0..params.steps {
                    step_for!($m, step);
                    if task.episode_over().is_some() {
                        steps_run = step + 1;
                        break;
                    }
                }
            };
        }
        match active {
            1 => steps_for!(1),
            2 => steps_for!(2),
            3 => steps_for!(3),
            4 => steps_for!(4),
            5 => steps_for!(5),
            _ => steps_for!(0),
        }
        return outcome(task, steps_run, totals);
    };
    for step in 0..params.steps {
        let step_reward = match active {
            1 => step_for!(1, step),
            2 => step_for!(2, step),
            3 => step_for!(3, step),
            4 => step_for!(4, step),
            5 => step_for!(5, step),
            _ => step_for!(0, step),
        };
        if boost_left > 0 {
            boost_left -= 1;
            if boost_left == 0 {
                rules.exploration = base_exploration;
            }
        }
        match detector.observe(step_reward) {
            Signal::Steady => {}
            Signal::Trouble => {
                program.make_alternatives_selectable(active as u32);
                active = all;
                boost_left = adaptive.boost_steps;
                if boost_left > 0 {
                    rules.exploration = Exploration::new(adaptive.epsilon_boost);
                }
            }
            Signal::Recovered => {
                let moved = program.order_subnodes_by_q();
                for pointer in &mut pointers {
                    pointer.sub = moved[pointer.sub];
                }
                active = (adaptive.base_subnodes as usize).clamp(1, all);
                boost_left = 0;
                rules.exploration = base_exploration;
            }
        }
        if task.episode_over().is_some() {
            steps_run = step + 1;
            break;
        }
    }
    outcome(task, steps_run, totals)
}

/// The episode's outcome from its steps run and (total reward, transitions).
fn outcome<T: Task + ?Sized>(task: &T, steps: u32, totals: (f64, u64)) -> EpisodeOutcome {
    let (total_reward, transitions) = totals;
    EpisodeOutcome {
        fitness: task.fitness(total_reward, steps),
        total_reward,
        steps,
        transitions,
    }
}
