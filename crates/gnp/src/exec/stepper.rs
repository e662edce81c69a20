//! [`Stepper`]: one agent's episode driven from outside, one step at a time, for a task whose
//! steps the caller makes (an environment in another language, a policy in someone's loop):
//! [`Stepper::act`] runs the program's nodes for one step (the task's judgments and processings)
//! and stops where [`run_episode`](super::run_episode) would call [`Task::end_step`]; the caller
//! then steps its environment and hands the reward to [`Stepper::reward`], which makes Sarsa's
//! update of the transition that ended the step.
//!
//! Invariant: `act` then `reward` for every step, with the rewards and ends `end_step` and
//! `episode_over` would give, is the same episode as `run_episode` — the same calls to the task,
//! the same draws from the stream, the same Q values bit for bit (tests/suite/exec.rs checks it).
//! The adaptive mode too: the detector sees each step's reward as it is given, and its trouble
//! and recoveries change the selectable subnodes and ε exactly where `run_episode` changes them.

use super::choice::{Exploration, choose};
use super::{ExecParams, Pointer, sarsa};
use crate::adaptive::{AdaptiveConfig, Signal, TroubleDetector};
use crate::program::Program;
use crate::seed::GnpRng;
use crate::task::{EpisodeEnd, Task};

/// One agent's episode, paused between steps.
#[derive(Clone, Debug)]
pub struct Stepper {
    params: ExecParams,
    exploration: Exploration,
    pointer: Pointer,
    step: u32,
    /// The transition that ended the last step, waiting for its reward: (subnode, next subnode).
    pending: Option<(usize, usize)>,
    /// The adaptive mode's state; `None` for a fixed number of subnodes.
    adaptive: Option<Adaptive>,
}

/// What the adaptive mode keeps between steps, as `run_episode` keeps it in its step loop.
#[derive(Clone, Debug)]
struct Adaptive {
    config: AdaptiveConfig,
    detector: TroubleDetector,
    /// The subnodes selectable now: the first `active` of each node.
    active: usize,
    /// Steps of raised ε still to go.
    boost_left: u32,
}

impl Stepper {
    /// A new episode of `program`: the start node's choice is made now, from `rng`, as
    /// `run_episode` makes it (in the adaptive mode, among the base subnodes).
    pub fn new(program: &Program, params: &ExecParams, rng: &mut GnpRng) -> Stepper {
        let exploration = Exploration::new(params.learning.epsilon);
        let all = program.subnodes as usize;
        let adaptive = params.adaptive.map(|config| Adaptive {
            config,
            detector: TroubleDetector::new(config),
            active: (config.base_subnodes as usize).clamp(1, all),
            boost_left: 0,
        });
        let start = program.start_next;
        let m = adaptive.as_ref().map_or(all, |a| a.active);
        let sub = choose(program, start, m, exploration, rng);
        Stepper {
            params: *params,
            exploration,
            pointer: Pointer { node: start, sub },
            step: 0,
            pending: None,
            adaptive,
        }
    }

    /// Whether the adaptive mode's detector is in trouble now (all subnodes selectable).
    pub fn in_trouble(&self) -> bool {
        self.adaptive
            .as_ref()
            .is_some_and(|a| a.detector.in_trouble())
    }

    /// Sarsa on or off from now on (the paper's tests learn; off freezes the Q values).
    pub fn set_learning(&mut self, enabled: bool) {
        self.params.learning.enabled = enabled;
    }

    /// The ε of the choices from now on (a test mode's greedy ε = 0, or ε as trained).
    pub fn set_epsilon(&mut self, epsilon: f64) {
        self.params.learning.epsilon = epsilon;
        // A boost of the adaptive mode under way keeps its ε until it ends.
        if self.adaptive.as_ref().is_none_or(|a| a.boost_left == 0) {
            self.exploration = Exploration::new(epsilon);
        }
    }

    /// Whether Sarsa updates the Q values.
    pub fn is_learning(&self) -> bool {
        self.params.learning.enabled
    }

    /// Drops the reward a step waits for: that step's last transition is not learned from (nor
    /// does the adaptive mode's detector see the step).
    pub fn skip_reward(&mut self) {
        if self.pending.take().is_some() {
            self.step += 1;
        }
    }

    /// The 0-based step the next [`act`](Stepper::act) runs.
    pub fn step(&self) -> u32 {
        self.step
    }

    /// Whether a step has been acted and waits for its reward.
    pub fn is_waiting(&self) -> bool {
        self.pending.is_some()
    }

    /// Runs the nodes of one step on `task` (agent 0), up to and including the node that brings
    /// the step's time to the threshold; its transition's update waits for [`reward`]. Returns
    /// the transitions executed. A pending reward not yet given counts as 0.
    ///
    /// [`reward`]: Stepper::reward
    pub fn act<T: Task + ?Sized>(
        &mut self,
        program: &mut Program,
        task: &mut T,
        rng: &mut GnpRng,
    ) -> u32 {
        if self.pending.is_some() {
            self.reward(program, 0.0, None);
        }
        let timing = self.params.timing;
        let learning = self.params.learning;
        let m = self
            .adaptive
            .as_ref()
            .map_or(program.subnodes as usize, |a| a.active);
        let stride = program.branches as usize;
        let mut time = if self.step == 0 {
            timing.start_delay
        } else {
            0
        };
        let mut transitions = 0;
        loop {
            let Pointer { node, sub } = self.pointer;
            let function = usize::from(program.functions[sub]);
            let param = program.params[sub];
            let next = if node <= program.judgment_nodes {
                time += timing.judgment_delay;
                let branch = task.judge(0, function, param);
                program.next[sub * stride + branch]
            } else {
                time += timing.processing_delay;
                task.process(0, function, param);
                program.next[sub * stride]
            };
            let next_sub = choose(program, next, m, self.exploration, rng);
            self.pointer = Pointer {
                node: next,
                sub: next_sub,
            };
            transitions += 1;
            if time < timing.step_threshold {
                if learning.enabled {
                    sarsa(program, sub, next_sub, 0.0, learning.alpha, learning.gamma);
                }
            } else {
                self.pending = Some((sub, next_sub));
                return transitions;
            }
        }
    }

    /// The reward of the step [`act`](Stepper::act) ran, and whether the episode ended with it
    /// (`Terminated`: the update has no successor). Does nothing if no step waits.
    pub fn reward(&mut self, program: &mut Program, reward: f64, end: Option<EpisodeEnd>) {
        let Some((sub, next_sub)) = self.pending.take() else {
            return;
        };
        let learning = self.params.learning;
        if learning.enabled {
            let gamma = match end {
                Some(EpisodeEnd::Terminated) => 0.0,
                _ => learning.gamma,
            };
            sarsa(program, sub, next_sub, reward, learning.alpha, gamma);
        }
        self.step += 1;
        if self.adaptive.is_some() {
            self.adapt(program, reward);
        }
    }

    /// The adaptive mode after a step's reward, in `run_episode`'s order: the boost counts
    /// down, then the detector sees the reward and its signal changes the selectable subnodes.
    fn adapt(&mut self, program: &mut Program, reward: f64) {
        let Some(a) = self.adaptive.as_mut() else {
            return;
        };
        let base = Exploration::new(self.params.learning.epsilon);
        if a.boost_left > 0 {
            a.boost_left -= 1;
            if a.boost_left == 0 {
                self.exploration = base;
            }
        }
        let all = program.subnodes as usize;
        match a.detector.observe(reward) {
            Signal::Steady => {}
            Signal::Trouble => {
                program.make_alternatives_selectable(a.active as u32);
                a.active = all;
                a.boost_left = a.config.boost_steps;
                if a.boost_left > 0 {
                    self.exploration = Exploration::new(a.config.epsilon_boost);
                }
            }
            Signal::Recovered => {
                let moved = program.order_subnodes_by_q();
                self.pointer.sub = moved[self.pointer.sub];
                a.active = (a.config.base_subnodes as usize).clamp(1, all);
                a.boost_left = 0;
                self.exploration = base;
            }
        }
    }
}
