//! Training on environments the caller steps (Python's `gnprl.evolve` on any Gymnasium
//! environment): the caller hands over an [`EnvPool`], `slots()` copies of its environment that
//! it resets and steps when asked, and [`train_external`] runs the one trainer
//! ([`crate::train`]'s loop: the budget, validation, confirmation, the champion, checkpoints,
//! progress, the stop) with every episode played on the pool. The caller only steps
//! environments; everything else is decided here.
//!
//! How the episodes are played ([`Stepped`]): a batch of jobs (a generation's evaluations, the
//! re-scored elite's, a validation's episodes) is dealt to the free slots in order; a slot keeps
//! its job from the job's first episode to its last, and every step of the batch is one call of
//! [`EnvPool::step`] with an action for each busy slot.
//!
//! Invariant: for an environment equal to a native one (the same observations, rewards and
//! ends for the same seeds and actions) with the native layout, a run is the native run bit for
//! bit — the same episode seeds, executor streams, Q values, fitness, offspring, validations
//! and files — whatever the number of slots (each job runs in order on one slot, and its seeds
//! and stream are its own; tests/gym/external.rs checks it against [`crate::train()`]).

use crate::config::GymConfig;
use crate::error::Error;
use crate::play::TestMode;
use crate::policy::{Observed, PolicyAction};
use crate::space::Layout;
use crate::train::{Episodes, TrainOptions, Trained, train_on};
use gnp::evolution::{Evaluation, Evaluator, GenerationReport, Run};
use gnp::seed::{GnpRng, derive};
use gnp::{EpisodeEnd, EpisodeOutcome, ExecParams, GnpConfig, Program, Stepper, Task};
use std::path::Path;

/// What one step of a slot's environment gave.
#[derive(Clone, Debug, PartialEq)]
pub struct StepOutcome {
    pub observation: Vec<f64>,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
}

/// Copies of an environment that the caller steps: the pool a run outside this crate plays its
/// episodes on. An error (the caller's own, e.g. an exception in Python) ends the run; the
/// trainer keeps the checkpoint of the last whole generation.
pub trait EnvPool {
    /// How many copies step side by side (at least 1).
    fn slots(&self) -> usize;
    /// Resets copy `s` with seed `seeds[s]` where it is `Some`; the new observations there
    /// (flattened to numbers), `None` elsewhere.
    fn reset(&mut self, seeds: &[Option<u64>]) -> Result<Vec<Option<Vec<f64>>>, Error>;
    /// Steps copy `s` with `actions[s]` where it is `Some`; each stepped copy's outcome there,
    /// `None` elsewhere.
    fn step(&mut self, actions: &[Option<PolicyAction>])
    -> Result<Vec<Option<StepOutcome>>, Error>;
}

/// Trains the run of `config` (an external run: [`GymConfig::external`]) into `out` over
/// `layout`, its episodes played on `pool`: [`crate::train()`]'s run and files, the
/// environment stepped by the caller.
pub fn train_external(
    config: &GymConfig,
    out: &Path,
    options: &TrainOptions,
    layout: Layout,
    pool: &mut dyn EnvPool,
) -> Result<Trained, Error> {
    config.validate()?;
    layout.validate()?;
    if pool.slots() == 0 {
        return Err(Error::Option {
            key: "slots",
            value: "0".into(),
            expected: "at least 1 environment",
        });
    }
    let mut episodes = Stepped {
        reward_scale: config.task.reward_scale,
        layout,
        pool,
    };
    train_on(config, out, options, &mut episodes)
}

/// Claims `out` for the external run of `config` by the one rule of every trainer
/// (`gnprl_io::run_dir::claim`): whether it holds a run to resume, or an error when it holds
/// one and `resume` is false, or one of another configuration. The caller asks before it
/// measures a layout: a resumed run keeps the one in its `layout.json`.
pub fn claim_external(out: &Path, config: &GymConfig, resume: bool) -> Result<bool, Error> {
    let claim = gnprl_io::run_dir::claim(out, resume, |text| config.same_as_toml(text))?;
    Ok(claim == gnprl_io::run_dir::Claim::Resume)
}

/// A run's episodes played on a caller's pool: an [`Evaluator`] for `gnp`'s generation and the
/// trainer's [`Episodes`].
pub(crate) struct Stepped<'a> {
    layout: Layout,
    reward_scale: f64,
    pool: &'a mut dyn EnvPool,
}

/// One job of a batch: a program (Q values and all), its stream, and its episodes' seeds.
struct Job {
    program: Program,
    rng: GnpRng,
    seeds: Vec<u64>,
}

/// A slot's job under way.
struct Busy {
    job: usize,
    episode: usize,
    stepper: Stepper,
    /// The observation the next act sees.
    observation: Vec<f64>,
    episode_return: f64,
    steps: u32,
    outcome: EpisodeOutcome,
}

impl Stepped<'_> {
    fn misbehaved(&self, slot: usize, seed: u64, steps: u32, problem: String) -> Error {
        Error::Misbehaved {
            env: self.layout.env.clone(),
            problem,
            steps,
            seed,
            slot,
        }
    }

    /// The problem with an observation the program cannot judge, if it has one.
    fn check(&self, observation: &[f64]) -> Option<String> {
        let features = &self.layout.features;
        if observation.len() != features.len() {
            return Some(format!(
                "an observation of {} values, for {} features",
                observation.len(),
                features.len()
            ));
        }
        observation
            .iter()
            .position(|x| !x.is_finite())
            .map(|k| format!("{} is {}", features[k].label(k), observation[k]))
    }

    /// Plays every job to its end on the pool's slots under `params`, each episode at most
    /// `params.steps` steps; the jobs' programs are left as their episodes left them.
    /// `outcomes[k]` sums job `k`'s episodes (its `fitness` the sum of their returns).
    fn play(
        &mut self,
        jobs: &mut [Job],
        params: &ExecParams,
    ) -> Result<Vec<EpisodeOutcome>, Error> {
        let n = self.pool.slots();
        let zero = EpisodeOutcome {
            fitness: 0.0,
            total_reward: 0.0,
            steps: 0,
            transitions: 0,
        };
        let mut outcomes = vec![zero; jobs.len()];
        let mut slots: Vec<Option<Busy>> = (0..n).map(|_| None).collect();
        let mut tasks: Vec<Observed> = (0..n).map(|_| Observed::new(self.layout.clone())).collect();
        let mut next = 0;
        let mut resets: Vec<Option<u64>> = vec![None; n];
        // Deals the next job, if any, to free slot `s`.
        let mut deal =
            |s: usize, slots: &mut [Option<Busy>], resets: &mut [Option<u64>], jobs: &mut [Job]| {
                if next < jobs.len() {
                    let job = &mut jobs[next];
                    slots[s] = Some(Busy {
                        job: next,
                        episode: 0,
                        stepper: Stepper::new(&job.program, params, &mut job.rng),
                        observation: Vec::new(),
                        episode_return: 0.0,
                        steps: 0,
                        outcome: zero,
                    });
                    resets[s] = Some(job.seeds[0]);
                    next += 1;
                }
            };
        for s in 0..n {
            deal(s, &mut slots, &mut resets, jobs);
        }
        loop {
            if resets.iter().any(Option::is_some) {
                let observations = self.pool.reset(&resets)?;
                for s in 0..n {
                    let Some(seed) = resets[s] else { continue };
                    let busy = slots[s].as_mut().expect("a reset slot holds a job");
                    busy.observation = observations.get(s).cloned().flatten().ok_or_else(|| {
                        self.misbehaved(s, seed, 0, "no observation from the reset".into())
                    })?;
                    tasks[s].reset(seed);
                }
                resets.fill(None);
            }
            if slots.iter().all(Option::is_none) {
                return Ok(outcomes);
            }
            let mut actions: Vec<Option<PolicyAction>> = vec![None; n];
            for s in 0..n {
                let Some(busy) = slots[s].as_mut() else {
                    continue;
                };
                let job = &mut jobs[busy.job];
                if let Some(problem) = self.check(&busy.observation) {
                    let seed = job.seeds[busy.episode];
                    return Err(self.misbehaved(s, seed, busy.steps, problem));
                }
                tasks[s].seen.copy_from_slice(&busy.observation);
                let transitions = busy
                    .stepper
                    .act(&mut job.program, &mut tasks[s], &mut job.rng);
                busy.outcome.transitions += u64::from(transitions);
                actions[s] = Some(tasks[s].action());
            }
            let stepped = self.pool.step(&actions)?;
            for s in 0..n {
                let Some(busy) = slots[s].as_mut() else {
                    continue;
                };
                let job = &mut jobs[busy.job];
                let seed = job.seeds[busy.episode];
                let Some(step) = stepped.get(s).cloned().flatten() else {
                    return Err(self.misbehaved(
                        s,
                        seed,
                        busy.steps,
                        "no outcome of the step".into(),
                    ));
                };
                busy.steps += 1;
                if !step.reward.is_finite() {
                    let problem = format!("the reward is {}", step.reward);
                    return Err(self.misbehaved(s, seed, busy.steps, problem));
                }
                let end = EpisodeEnd::of(step.terminated, step.truncated);
                let scaled = step.reward * self.reward_scale;
                busy.stepper.reward(&mut job.program, scaled, end);
                busy.episode_return += step.reward;
                busy.outcome.total_reward += scaled;
                busy.observation = step.observation;
                if end.is_none() && busy.steps < params.steps {
                    continue;
                }
                busy.outcome.fitness += busy.episode_return;
                busy.outcome.steps += busy.steps;
                if busy.episode + 1 < job.seeds.len() {
                    busy.episode += 1;
                    busy.episode_return = 0.0;
                    busy.steps = 0;
                    busy.stepper = Stepper::new(&job.program, params, &mut job.rng);
                    resets[s] = Some(job.seeds[busy.episode]);
                } else {
                    outcomes[busy.job] = busy.outcome;
                    slots[s] = None;
                    deal(s, &mut slots, &mut resets, jobs);
                }
            }
        }
    }
}

impl Evaluator for Stepped<'_> {
    type Error = Error;

    /// [`gnp::evolution::evaluate`]'s evaluations, on the pool: each program's episodes in
    /// order on one slot, its Q values carried from one to the next, the fitness their mean.
    fn evaluate(
        &mut self,
        programs: &mut [Program],
        evaluations: &[Evaluation],
        config: &GnpConfig,
    ) -> Result<Vec<EpisodeOutcome>, Error> {
        let episodes = config.episode.episodes.max(1);
        let mut jobs: Vec<Job> = programs
            .iter()
            .zip(evaluations)
            .map(|(program, e)| {
                let mut program = program.clone();
                if config.learning.reset_q_before_evaluation {
                    program.reset_q();
                }
                Job {
                    program,
                    rng: gnp::seed::rng(e.stream_seed),
                    seeds: (0..episodes).map(|i| e.episode_seed(i)).collect(),
                }
            })
            .collect();
        let mut outcomes = self.play(&mut jobs, &ExecParams::from_config(config))?;
        for ((program, job), outcome) in programs.iter_mut().zip(jobs).zip(&mut outcomes) {
            *program = job.program;
            outcome.fitness /= f64::from(episodes);
        }
        Ok(outcomes)
    }
}

impl Episodes for Stepped<'_> {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn advance(&mut self, run: &mut Run) -> Result<GenerationReport, Error> {
        run.advance_with(self)
    }

    /// [`crate::play()`]'s episodes in *adapting* mode on the pool: each from a copy of
    /// `program`, its stream derived from its seed.
    fn returns(
        &mut self,
        program: &Program,
        config: &GnpConfig,
        seeds: &[u64],
    ) -> Result<Vec<f64>, Error> {
        let mut jobs: Vec<Job> = seeds
            .iter()
            .map(|&seed| Job {
                program: program.clone(),
                rng: gnp::seed::rng(derive(seed, &[crate::purpose::TEST_CHOICES])),
                seeds: vec![seed],
            })
            .collect();
        let outcomes = self.play(&mut jobs, &TestMode::Adapting.params(config))?;
        Ok(outcomes.iter().map(|o| o.fitness).collect())
    }
}
