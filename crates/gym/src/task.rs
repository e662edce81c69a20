//! [`GymTask`]: an environment as a [`gnp::Task`]. Judgment `k` asks "observation[k] ≥ a"
//! (branch A yes, B no) of the observation as the program sees it (failed features read what
//! their [`FaultMode`] says); processing `d` sets action dimension `d`; a step ends, by the
//! paper's time units, after the node that brings its time to 10 or more, and then the
//! environment takes one step with the action as it stands (a step without processing repeats the
//! last action). The reward Sarsa learns from is the environment's, times `reward_scale`; the
//! fitness of an episode is its return (the unscaled sum of rewards). `terminated` and
//! `truncated` end the episode ([`gnp::Task::episode_over`]).
//!
//! Invariants: an episode is a pure function of the program, the episode's seed (the
//! environment's `reset(seed)` and the noise of `noise` faults) and the executor's stream; a
//! judgment, a processing and the end of a step allocate nothing; an error of the environment
//! (an action it refuses, a NaN or infinite observation) ends the episode as terminated and is
//! kept ([`GymTask::error`]): [`crate::play`] reports it; in training, where `gnp` evaluates
//! copies of the task, it only ends the episode (the native environments refuse no action the
//! layout allows and give finite observations).

use crate::error::Error;
use crate::faults::{FaultMode, FaultedView, FeatureSchedule, FeatureSet};
use crate::space::{Actions, Layout, to_action};
use gnp::{EpisodeEnd, Library, Task};
use gnprl_envs::Env;

/// An environment, its layout, a fault schedule, and one episode's state.
#[derive(Clone)]
pub struct GymTask {
    env: Box<dyn Env>,
    layout: Layout,
    library: Library,
    reward_scale: f64,
    // ----- one episode -----
    /// The observation as the program sees it (failed features as the fault model says).
    view: FaultedView,
    /// The action's processing parameters, one per dimension.
    params: Vec<i32>,
    /// The continuous action's values (a grid's), reused every step.
    values: Vec<f64>,
    step: u32,
    episode_return: f64,
    over: Option<EpisodeEnd>,
    error: Option<String>,
    /// Judgments per feature this episode, for the usage order.
    reads: Vec<u32>,
    /// Environment steps each program step takes with the same action (1: the paper's one).
    action_repeat: u32,
    /// Steps per segment whose returns are kept (0: none), and those returns.
    segment: u32,
    segment_returns: Vec<f64>,
}

impl std::fmt::Debug for GymTask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GymTask")
            .field("env", &self.env.id())
            .field("schedule", &self.view.schedule().to_string())
            .field("mode", &self.view.mode())
            .finish_non_exhaustive()
    }
}

impl GymTask {
    /// `env` with `layout` (made from it: [`Layout::of`]); no faults, rewards unscaled.
    pub fn new(env: Box<dyn Env>, layout: Layout) -> Result<GymTask, Error> {
        layout.validate()?;
        let dim = env.observation_space().dim();
        if layout.env != env.id() || layout.features.len() != dim {
            return Err(Error::LayoutMismatch {
                env: env.id().to_string(),
                layout: layout.env.clone(),
            });
        }
        if matches!(layout.actions, Actions::MultiDiscrete { .. }) {
            return Err(Error::LayoutMismatch {
                env: env.id().to_string(),
                layout: format!("{} (a MultiDiscrete action)", layout.env),
            });
        }
        let params = layout.actions.initial();
        let values = vec![0.0; params.len()];
        Ok(GymTask {
            library: layout.library(),
            view: FaultedView::new(FeatureSchedule::none(), FaultMode::Zero, ranges(&layout)),
            reads: vec![0; dim],
            env,
            layout,
            reward_scale: 1.0,
            params,
            values,
            step: 0,
            episode_return: 0.0,
            over: None,
            error: None,
            action_repeat: 1,
            segment: 0,
            segment_returns: Vec::new(),
        })
    }

    /// Keeps the return of every `steps` steps of an episode (Simulation I's segments).
    pub fn with_segments(mut self, steps: u32) -> GymTask {
        self.segment = steps;
        self
    }

    /// Each program step takes `repeat` environment steps with the same action (or fewer, when
    /// the episode ends first), and Sarsa's reward is their sum: the persistence of the action,
    /// a factor of the diagnosis ([`crate::diagnose`]). 1 (the default) is one step per action.
    pub fn with_action_repeat(mut self, repeat: u32) -> GymTask {
        self.action_repeat = repeat.max(1);
        self
    }

    /// The return of each segment so far ([`GymTask::with_segments`]).
    pub fn segment_returns(&self) -> &[f64] {
        &self.segment_returns
    }

    pub fn reward_scale(&self) -> f64 {
        self.reward_scale
    }

    /// Sarsa's reward is the environment's times `scale` (the fitness stays the plain return).
    pub fn with_reward_scale(mut self, scale: f64) -> GymTask {
        self.reward_scale = scale;
        self
    }

    /// Features fail by `schedule`, reading what `mode` says.
    pub fn with_faults(
        mut self,
        schedule: FeatureSchedule,
        mode: FaultMode,
    ) -> Result<GymTask, Error> {
        let features = self.layout.features.len();
        if let Some(k) = schedule.largest_feature()
            && k >= features
        {
            return Err(Error::Schedule {
                schedule: schedule.to_string(),
                entry: k.to_string(),
                expected: format!(
                    "feature indices 0..{features} ({} has {features} features)",
                    self.env.id(),
                ),
            });
        }
        self.view = FaultedView::new(schedule, mode, ranges(&self.layout));
        Ok(self)
    }

    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    pub fn env(&self) -> &dyn Env {
        self.env.as_ref()
    }

    /// The return of the episode so far (unscaled).
    pub fn episode_return(&self) -> f64 {
        self.episode_return
    }

    /// Steps the environment has taken this episode.
    pub fn steps(&self) -> u32 {
        self.step
    }

    /// The environment's error that ended the episode, if one did.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Judgments of each feature this episode.
    pub fn reads(&self) -> &[u32] {
        &self.reads
    }

    /// The observation as the program sees it now.
    #[inline]
    pub fn seen(&self) -> &[f64] {
        self.view.seen()
    }

    /// The features failed now.
    pub fn failed(&self) -> FeatureSet {
        self.view.failed()
    }

    /// Keeps the first NaN or infinite value of the environment's observation as the episode's
    /// error, and ends the episode on it.
    fn check_observation(&mut self) {
        if self.error.is_some() {
            return;
        }
        let raw = self.env.observation();
        if let Some(k) = raw.iter().position(|x| !x.is_finite()) {
            self.error = Some(format!(
                "{}: observation[{k}] ({}) is {} at step {}",
                self.env.id(),
                self.layout.features[k].name,
                raw[k],
                self.step
            ));
            self.over = Some(EpisodeEnd::Terminated);
        }
    }

    /// The program's view of the environment's current observation at the current step.
    fn observe(&mut self) {
        self.check_observation();
        let raw = self.env.observation();
        self.view
            .observe(self.step, raw.iter().map(|&x| f64::from(x)));
    }

    /// One environment step with the action as it stands; Sarsa's (scaled) reward.
    fn env_step(&mut self) -> f64 {
        let action = to_action(&self.layout.actions, &self.params, &mut self.values);
        match self.env.step(action) {
            Ok(step) => {
                if let Some(i) = self.step.checked_div(self.segment) {
                    let i = i as usize;
                    if self.segment_returns.len() <= i {
                        self.segment_returns.resize(i + 1, 0.0);
                    }
                    self.segment_returns[i] += step.reward;
                }
                self.step += 1;
                self.episode_return += step.reward;
                self.over = EpisodeEnd::of(step.terminated, step.truncated);
                self.observe();
                step.reward * self.reward_scale
            }
            Err(e) => {
                self.error = Some(format!("{} at step {}: {e}", self.env.id(), self.step));
                self.over = Some(EpisodeEnd::Terminated);
                0.0
            }
        }
    }
}

impl Task for GymTask {
    fn library(&self) -> &Library {
        &self.library
    }

    fn reset(&mut self, seed: u64) {
        self.env.reset(seed);
        self.params = self.layout.actions.initial();
        self.step = 0;
        self.episode_return = 0.0;
        self.over = None;
        self.error = None;
        self.reads.fill(0);
        self.segment_returns.clear();
        self.check_observation();
        let raw = self.env.observation();
        self.view
            .reset(Some(seed), raw.iter().map(|&x| f64::from(x)));
    }

    #[inline]
    fn judge(&mut self, _agent: usize, function: usize, param: i32) -> usize {
        self.reads[function] += 1;
        let threshold = self.layout.features[function].threshold(param);
        usize::from(self.view.seen()[function] < threshold)
    }

    #[inline]
    fn process(&mut self, _agent: usize, function: usize, param: i32) {
        self.params[function] = param;
    }

    fn end_step(&mut self, _agent: usize) -> f64 {
        let mut reward = 0.0;
        for _ in 0..self.action_repeat {
            if self.over.is_some() {
                break;
            }
            reward += self.env_step();
        }
        reward
    }

    #[inline]
    fn episode_over(&self) -> Option<EpisodeEnd> {
        self.over
    }

    /// The episode's return, unscaled.
    fn fitness(&self, _total_reward: f64, _steps: u32) -> f64 {
        self.episode_return
    }
}

/// Each feature's `(low, high)` in `layout`: the range a `noise` fault draws over.
fn ranges(layout: &Layout) -> Vec<(f64, f64)> {
    layout.features.iter().map(|f| (f.low, f.high)).collect()
}
