//! [`Policy`]: a trained program as a policy for someone else's loop — observation in, action
//! out, the reward handed back for Sarsa — over a layout, without an environment of its own
//! (the Python package's `Program.act`).
//!
//! Invariant: a policy made from a program, driven over an environment with `reset(seed)`, then
//! `act` and `reward` for every step, is [`crate::play`]'s episode of that program on that seed
//! bit for bit (the same judgments, choices and Q values; tests/gym/policy.rs checks it), as long
//! as the observations are the ones the program would see (faults applied outside, e.g. by the
//! Python wrapper) and the reward scale is the run's. `play` starts every episode from the
//! program as given; a policy's later episodes start from what it learned in the earlier ones.

use crate::error::Error;
use crate::play::TestMode;
use crate::space::{Actions, Layout};
use gnp::seed::{GnpRng, derive};
use gnp::{EpisodeEnd, ExecParams, GnpConfig, Library, Program, Stepper, Task};

/// The observation a program judges and the action its processings set: the task of a program
/// stepped from outside ([`Policy`], [`crate::train_external`]).
#[derive(Clone, Debug)]
pub(crate) struct Observed {
    pub(crate) layout: Layout,
    library: Library,
    /// The observation as the program sees it, written by the caller before each step.
    pub(crate) seen: Vec<f64>,
    params: Vec<i32>,
}

impl Observed {
    /// A layout (validated) as a task, the action at its initial value.
    pub(crate) fn new(layout: Layout) -> Observed {
        Observed {
            params: layout.actions.initial(),
            seen: vec![0.0; layout.features.len()],
            library: layout.library(),
            layout,
        }
    }

    /// The action the processings have set.
    pub(crate) fn action(&self) -> PolicyAction {
        let p = &self.params;
        match &self.layout.actions {
            Actions::Discrete { .. } => PolicyAction::Discrete(p[0] as u64),
            Actions::MultiDiscrete { .. } => {
                PolicyAction::MultiDiscrete(p.iter().map(|&a| a as u64).collect())
            }
            Actions::Grid { grid, .. } => {
                PolicyAction::Continuous(grid.iter().zip(p).map(|(g, &a)| g[a as usize]).collect())
            }
        }
    }
}

impl Task for Observed {
    fn library(&self) -> &Library {
        &self.library
    }
    fn reset(&mut self, _seed: u64) {
        self.params = self.layout.actions.initial();
    }
    fn judge(&mut self, _agent: usize, function: usize, param: i32) -> usize {
        let threshold = self.layout.features[function].threshold(param);
        usize::from(self.seen[function] < threshold)
    }
    fn process(&mut self, _agent: usize, function: usize, param: i32) {
        self.params[function] = param;
    }
    fn end_step(&mut self, _agent: usize) -> f64 {
        0.0
    }
}

/// An action as a policy gives it.
#[derive(Clone, Debug, PartialEq)]
pub enum PolicyAction {
    Discrete(u64),
    /// One value per dimension (a grid's).
    Continuous(Vec<f64>),
    /// One value per dimension of a `MultiDiscrete` space.
    MultiDiscrete(Vec<u64>),
}

/// A program with its node pointer, stepped by its caller.
#[derive(Clone, Debug)]
pub struct Policy {
    program: Program,
    observed: Observed,
    params: ExecParams,
    /// The ε the program was trained with (the non-greedy test modes use it).
    trained_epsilon: f64,
    /// ε is 0 (a greedy test mode) instead of the trained one.
    greedy: bool,
    stepper: Stepper,
    rng: GnpRng,
    reward_scale: f64,
}

impl Policy {
    /// Sarsa learns from the rewards given times `scale` (`task.reward_scale`), as in training.
    pub fn with_reward_scale(mut self, scale: f64) -> Policy {
        self.reward_scale = scale;
        self
    }

    /// `program` for `layout` under `config` (its timing and learning), at the start of an
    /// episode with seed 0.
    pub fn new(program: Program, layout: Layout, config: &GnpConfig) -> Result<Policy, Error> {
        layout.validate()?;
        program
            .validate(&layout.library())
            .map_err(|e| Error::Parse {
                origin: "program".into(),
                message: e.to_string(),
            })?;
        let params = ExecParams::from_config(config);
        let mut rng = gnp::seed::rng(0);
        let stepper = Stepper::new(&program, &params, &mut rng);
        let mut policy = Policy {
            observed: Observed::new(layout),
            program,
            trained_epsilon: params.learning.epsilon,
            greedy: false,
            params,
            stepper,
            rng,
            reward_scale: 1.0,
        };
        policy.reset(0);
        Ok(policy)
    }

    /// A new episode: the node pointer back at the start, the action at its initial value, the
    /// executor's stream that of an episode with `seed` (as [`crate::play`] derives it). The Q
    /// values keep what was learned.
    pub fn reset(&mut self, seed: u64) {
        self.rng = gnp::seed::rng(derive(seed, &[crate::purpose::TEST_CHOICES]));
        self.stepper = Stepper::new(&self.program, &self.params, &mut self.rng);
        self.observed.reset(seed);
    }

    /// The action for `observation` (the features as the program sees them). A step whose
    /// reward was not given ([`Policy::reward`]) is not learned from.
    pub fn act(&mut self, observation: &[f64]) -> Result<PolicyAction, Error> {
        let features = &self.observed.layout.features;
        if observation.len() != features.len() {
            return Err(Error::Parse {
                origin: "observation".into(),
                message: format!(
                    "{} values, but {} has {} features",
                    observation.len(),
                    self.observed.layout.env,
                    features.len()
                ),
            });
        }
        if let Some(k) = observation.iter().position(|x| !x.is_finite()) {
            return Err(Error::Parse {
                origin: "observation".into(),
                message: format!(
                    "{} is {} at step {}",
                    features[k].label(k),
                    observation[k],
                    self.stepper.step()
                ),
            });
        }
        self.stepper.skip_reward();
        self.observed.seen.copy_from_slice(observation);
        self.stepper
            .act(&mut self.program, &mut self.observed, &mut self.rng);
        Ok(self.observed.action())
    }

    /// The reward of the step the last [`act`](Policy::act) chose, and how the episode ended
    /// (`terminated` wins over `truncated`).
    pub fn reward(&mut self, reward: f64, terminated: bool, truncated: bool) {
        let end = EpisodeEnd::of(terminated, truncated);
        self.stepper
            .reward(&mut self.program, reward * self.reward_scale, end);
    }

    pub fn set_learning(&mut self, enabled: bool) {
        self.stepper.set_learning(enabled);
        self.params.learning.enabled = enabled;
    }

    /// Plays in `mode` from the next choice on: Sarsa on or off, ε as trained or 0.
    pub fn set_mode(&mut self, mode: TestMode) {
        self.set_learning(mode.learning());
        let epsilon = mode.epsilon(self.trained_epsilon);
        self.greedy = mode.greedy();
        self.params.learning.epsilon = epsilon;
        self.stepper.set_epsilon(epsilon);
    }

    /// The test mode it plays in.
    pub fn mode(&self) -> TestMode {
        TestMode::of(self.is_learning(), self.greedy)
    }

    pub fn is_learning(&self) -> bool {
        self.stepper.is_learning()
    }

    /// The program, with the Q values learned so far.
    pub fn program(&self) -> &Program {
        &self.program
    }

    pub fn layout(&self) -> &Layout {
        &self.observed.layout
    }

    /// The step the next `act` runs.
    pub fn step(&self) -> u32 {
        self.stepper.step()
    }
}
