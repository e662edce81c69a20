//! The task interface: what a GNP program controls.
//!
//! A task declares its function [`Library`] once; the program only stores function *indices* and
//! integer parameters and asks the task to execute them. Invariant: every function index a program
//! hands to [`Task::judge`] or [`Task::process`] is `< ` the library's count for that kind, and every
//! parameter lies in that function's [`ParamRange`] (guaranteed by [`crate::Program::validate`]).

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// An inclusive integer range of a function's parameter `a`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ParamRange {
    pub min: i32,
    pub max: i32,
}

impl ParamRange {
    pub const fn new(min: i32, max: i32) -> Self {
        ParamRange { min, max }
    }

    pub fn contains(&self, value: i32) -> bool {
        (self.min..=self.max).contains(&value)
    }

    /// Number of distinct values, as u64 so that `[i32::MIN, i32::MAX]` does not overflow.
    pub fn len(&self) -> u64 {
        (i64::from(self.max) - i64::from(self.min) + 1) as u64
    }

    pub fn is_empty(&self) -> bool {
        self.max < self.min
    }
}

/// The functions a task offers to judgment and processing nodes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Library {
    judgments: Vec<ParamRange>,
    processings: Vec<ParamRange>,
    branches: usize,
}

/// A function library that cannot drive a program.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum LibraryError {
    #[error("a judgment needs at least 2 branches, the library declares {0}")]
    TooFewBranches(usize),
    #[error("a judgment may have at most 255 branches, the library declares {0}")]
    TooManyBranches(usize),
    #[error("the library has no {0} functions")]
    NoFunctions(&'static str),
    #[error("the library may have at most 65535 {0} functions")]
    TooManyFunctions(&'static str),
    #[error("{kind} function {index}: empty parameter range [{min}, {max}]")]
    EmptyRange {
        kind: &'static str,
        index: usize,
        min: i32,
        max: i32,
    },
}

impl Library {
    /// `judgments[i]` is the parameter range of judgment function `i`, likewise `processings`;
    /// every judgment has `branches` outcomes (2 for "x >= a", 5 for a tileworld direction).
    pub fn new(
        judgments: Vec<ParamRange>,
        processings: Vec<ParamRange>,
        branches: usize,
    ) -> Result<Self, LibraryError> {
        if branches < 2 {
            return Err(LibraryError::TooFewBranches(branches));
        }
        if branches > 255 {
            return Err(LibraryError::TooManyBranches(branches));
        }
        for (kind, list) in [("judgment", &judgments), ("processing", &processings)] {
            if list.is_empty() {
                return Err(LibraryError::NoFunctions(kind));
            }
            if list.len() > usize::from(u16::MAX) {
                return Err(LibraryError::TooManyFunctions(kind));
            }
            if let Some((index, r)) = list.iter().enumerate().find(|(_, r)| r.is_empty()) {
                return Err(LibraryError::EmptyRange {
                    kind,
                    index,
                    min: r.min,
                    max: r.max,
                });
            }
        }
        Ok(Library {
            judgments,
            processings,
            branches,
        })
    }

    pub fn judgments(&self) -> &[ParamRange] {
        &self.judgments
    }

    pub fn processings(&self) -> &[ParamRange] {
        &self.processings
    }

    /// Outcomes of every judgment function.
    pub fn branches(&self) -> usize {
        self.branches
    }
}

/// Why an episode ended before its configured number of steps ([`Task::episode_over`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EpisodeEnd {
    /// The task reached a terminal state (a pole fell, a goal was reached): nothing follows, so
    /// Sarsa's last update has no successor, `Q += α (r − Q)`.
    Terminated,
    /// The task was cut off (a time limit) in a state that has a future: the last update
    /// bootstraps from the next subnode's Q as every other update does.
    Truncated,
}

impl EpisodeEnd {
    /// Gymnasium's pair of flags as an end: `terminated` wins over `truncated`; neither is none.
    pub fn of(terminated: bool, truncated: bool) -> Option<EpisodeEnd> {
        if terminated {
            Some(EpisodeEnd::Terminated)
        } else if truncated {
            Some(EpisodeEnd::Truncated)
        } else {
            None
        }
    }
}

/// A task a GNP program controls.
///
/// The executor calls, for each step and each agent in order: any number of [`judge`](Task::judge)
/// and [`process`](Task::process) calls, then exactly one [`end_step`](Task::end_step), whose return
/// value is the step's reward. `Clone` lets the evaluator give each individual a fresh copy of a
/// template task; [`reset`](Task::reset) then prepares it for a new episode.
pub trait Task {
    /// The functions this task offers. Must be the same for every episode.
    fn library(&self) -> &Library;

    /// Number of agents sharing the one program, each with its own node pointer (1 for a robot).
    fn agents(&self) -> usize {
        1
    }

    /// Prepares a new episode. `seed` is the episode's own seed for any randomness of the task
    /// (sensor noise, random layouts), derived by the caller so that results do not depend on threads.
    fn reset(&mut self, seed: u64);

    /// Prepares episode `episode` (0-based) of an evaluation of several episodes
    /// (`episode.episodes` in the configuration), e.g. to cycle through training worlds. The
    /// default ignores the index.
    fn reset_episode(&mut self, seed: u64, episode: u32) {
        let _ = episode;
        self.reset(seed);
    }

    /// Executes judgment `function` with parameter `param` for `agent`; returns the branch taken,
    /// which must be `< library().branches()`.
    fn judge(&mut self, agent: usize, function: usize, param: i32) -> usize;

    /// Executes processing `function` with parameter `param` for `agent`.
    fn process(&mut self, agent: usize, function: usize, param: i32);

    /// Ends `agent`'s current step (e.g. moves the robot for one control period) and returns the
    /// step's reward.
    fn end_step(&mut self, agent: usize) -> f64;

    /// Whether the episode is over after the step that [`end_step`](Task::end_step) just ended:
    /// `None` goes on. The executor asks after every ended step and stops the episode at the end
    /// of a step in which the answer was `Some`, reporting the steps it ran. The default, `None`
    /// always, is the paper's fixed-length episode (the wall task, Tileworld); with it the step
    /// loop is the same code as without the question.
    #[inline]
    fn episode_over(&self) -> Option<EpisodeEnd> {
        None
    }

    /// The episode's fitness from its summed rewards over `steps` steps. The paper's Eq. 2 (the
    /// default): the mean reward per step.
    fn fitness(&self, total_reward: f64, steps: u32) -> f64 {
        if steps == 0 {
            0.0
        } else {
            total_reward / f64::from(steps)
        }
    }
}
