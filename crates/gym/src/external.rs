//! Evolution for an environment that runs outside this crate (in Python): the caller steps the
//! environments, [`Evolution`] runs the programs (the environment's layout is `outside.rs`'s
//! [`Layout::external`]); [`save_external`] and [`resume_external`] its run directory.
//!
//! The protocol, one generation: the caller hands each free slot (one per environment copy it
//! steps) an individual with [`Evolution::start`], resets that slot's environment with the seed
//! it returns, then for every step asks [`Evolution::act`] for the action and gives
//! [`Evolution::reward`] the outcome, which says whether the slot goes on, resets its
//! environment for the individual's next episode (with the seed it gives), or is free again.
//! Once every individual finished, [`Evolution::advance`] breeds the next generation.
//!
//! Invariant: for an environment equal to a native one (the same observations, rewards and
//! ends for the same seeds and actions) with the native layout, a generation is
//! [`gnp::evolution::Run::advance`]'s generation bit for bit — the same episode seeds, the same
//! executor streams, the same Q values, fitness and offspring — whatever the number of slots
//! and the order in which their steps arrive (each individual's episodes run in order on one
//! slot; tests/gym/external.rs checks it against the native run).

use crate::config::GymConfig;
use crate::error::Error;
use crate::policy::{Observed, PolicyAction};
use crate::run_dir::{
    GenerationRow, generations_csv, json, read_checkpoint, write, write_checkpoint,
};
use crate::space::Layout;
use crate::train::GymSummary;
use gnp::evolution::{evaluation_seed, initial_population, select_and_breed, task_seed};
use gnp::seed::{GnpRng, derive};
use gnp::{EpisodeEnd, ExecParams, GnpConfig, Library, Program, Stepper, Task};
use std::path::Path;

/// One individual's evaluation in progress on one slot.
#[derive(Clone, Debug)]
struct Slot {
    individual: usize,
    episode: u32,
    program: Program,
    rng: GnpRng,
    stepper: Stepper,
    observed: Observed,
    episode_return: f64,
    steps: u32,
    fitness_sum: f64,
}

/// What a slot does after a step ([`Evolution::reward`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlotStatus {
    /// The episode goes on: ask for the next action.
    Continue,
    /// The individual's next episode: reset the slot's environment with this seed.
    NextEpisode(u64),
    /// The individual is evaluated; the slot is free.
    Finished,
}

/// A training run whose environments the caller steps.
#[derive(Clone, Debug)]
pub struct Evolution {
    gnp: GnpConfig,
    seed: u64,
    layout: Layout,
    library: Library,
    params: ExecParams,
    generation: u32,
    population: Vec<Program>,
    fitness: Vec<Option<f64>>,
    next: usize,
    slots: Vec<Option<Slot>>,
    history: Vec<GenerationRow>,
    best: Option<Program>,
    steps: u64,
    reward_scale: f64,
}

impl Evolution {
    /// Sarsa learns from the environment's reward times `scale` (`task.reward_scale`); the
    /// fitness stays the plain return.
    pub fn with_reward_scale(mut self, scale: f64) -> Evolution {
        self.reward_scale = scale;
        self
    }

    /// A run of `gnp` (validated here; fixed or adaptive subnodes) from `seed` over `layout`, with `slots`
    /// environments stepped side by side.
    pub fn new(
        gnp: GnpConfig,
        seed: u64,
        layout: Layout,
        slots: usize,
    ) -> Result<Evolution, Error> {
        gnp.validate().map_err(Error::Config)?;
        layout.validate()?;
        if slots == 0 {
            return Err(Error::Option {
                key: "slots",
                value: "0".into(),
                expected: "at least 1 environment",
            });
        }
        let library = layout.library();
        let population = initial_population(&gnp, &library, seed);
        let n = population.len();
        Ok(Evolution {
            params: ExecParams::from_config(&gnp),
            gnp,
            seed,
            layout,
            library,
            generation: 0,
            population,
            fitness: vec![None; n],
            next: 0,
            slots: vec![None; slots],
            history: Vec::new(),
            best: None,
            steps: 0,
            reward_scale: 1.0,
        })
    }

    /// A run continued at `generation` with `population` (from a checkpoint).
    #[allow(clippy::too_many_arguments)]
    pub fn resume(
        gnp: GnpConfig,
        seed: u64,
        layout: Layout,
        slots: usize,
        generation: u32,
        population: Vec<Program>,
        history: Vec<GenerationRow>,
        best: Option<Program>,
        steps: u64,
    ) -> Result<Evolution, Error> {
        let mut evolution = Evolution::new(gnp, seed, layout, slots)?;
        if population.len() != evolution.population.len() {
            return Err(Error::Parse {
                origin: "checkpoint".into(),
                message: format!(
                    "{} programs, but the population has {}",
                    population.len(),
                    evolution.population.len()
                ),
            });
        }
        evolution.generation = generation;
        evolution.population = population;
        evolution.history = history;
        evolution.best = best;
        evolution.steps = steps;
        Ok(evolution)
    }

    fn slot(&mut self, slot: usize) -> Result<&mut Slot, Error> {
        let count = self.slots.len();
        self.slots
            .get_mut(slot)
            .ok_or(Error::Option {
                key: "slot",
                value: slot.to_string(),
                expected: "a slot index below the number of slots",
            })?
            .as_mut()
            .ok_or_else(|| Error::Parse {
                origin: format!("slot {slot} of {count}"),
                message: "no individual is being evaluated there (start it first)".into(),
            })
    }

    /// The seed of episode `episode` of individual `individual` this generation, as
    /// [`gnp::evolution::evaluate`] derives it.
    /// The error for a value `slot`'s environment gave after `steps` steps of its episode.
    fn misbehaved(&self, slot: usize, problem: String, steps: u32) -> Error {
        let seed = self.slots[slot]
            .as_ref()
            .map_or(0, |s| self.episode_seed(s.individual, s.episode));
        Error::Misbehaved {
            env: self.layout.env.clone(),
            problem,
            steps,
            seed,
            slot,
        }
    }

    fn episode_seed(&self, individual: usize, episode: u32) -> u64 {
        let index = if self.gnp.episode.shared_seeds {
            0
        } else {
            individual
        };
        let first = task_seed(self.seed, self.generation, index);
        if episode == 0 {
            first
        } else {
            derive(first, &[u64::from(episode)])
        }
    }

    /// Gives `slot` the next individual of the generation to evaluate and returns the seed to
    /// reset its environment with; `None` when every individual has been handed out (or the
    /// slot is busy).
    pub fn start(&mut self, slot: usize) -> Result<Option<u64>, Error> {
        if slot >= self.slots.len() {
            return Err(Error::Option {
                key: "slot",
                value: slot.to_string(),
                expected: "a slot index below the number of slots",
            });
        }
        if self.slots[slot].is_some() || self.next >= self.population.len() {
            return Ok(None);
        }
        let individual = self.next;
        self.next += 1;
        let mut program = self.population[individual].clone();
        if self.gnp.learning.reset_q_before_evaluation {
            program.reset_q();
        }
        let mut rng = gnp::seed::rng(evaluation_seed(self.seed, self.generation, individual));
        let stepper = Stepper::new(&program, &self.params, &mut rng);
        let observed = Observed::new(self.layout.clone());
        self.slots[slot] = Some(Slot {
            individual,
            episode: 0,
            program,
            rng,
            stepper,
            observed,
            episode_return: 0.0,
            steps: 0,
            fitness_sum: 0.0,
        });
        Ok(Some(self.episode_seed(individual, 0)))
    }

    /// The action of `slot`'s program for `observation`.
    pub fn act(&mut self, slot: usize, observation: &[f64]) -> Result<PolicyAction, Error> {
        let s = self.slot(slot)?;
        let problem = if observation.len() != s.observed.seen.len() {
            Some(format!(
                "an observation of {} values, for {} features",
                observation.len(),
                s.observed.seen.len()
            ))
        } else {
            observation.iter().position(|x| !x.is_finite()).map(|k| {
                format!(
                    "{} is {}",
                    s.observed.layout.features[k].label(k),
                    observation[k]
                )
            })
        };
        if let Some(problem) = problem {
            let steps = s.steps;
            return Err(self.misbehaved(slot, problem, steps));
        }
        let s = self.slot(slot)?;
        s.observed.seen.copy_from_slice(observation);
        s.stepper.act(&mut s.program, &mut s.observed, &mut s.rng);
        Ok(s.observed.action())
    }

    /// The outcome of the step `slot`'s last action took. The episode also ends at the
    /// configured number of steps (as truncated).
    pub fn reward(
        &mut self,
        slot: usize,
        reward: f64,
        terminated: bool,
        truncated: bool,
    ) -> Result<SlotStatus, Error> {
        if !reward.is_finite() {
            let steps = self.slot(slot)?.steps + 1;
            return Err(self.misbehaved(slot, format!("the reward is {reward}"), steps));
        }
        let max_steps = self.params.steps;
        let episodes = self.gnp.episode.episodes.max(1);
        let scale = self.reward_scale;
        let s = self.slot(slot)?;
        let end = EpisodeEnd::of(terminated, truncated);
        s.stepper.reward(&mut s.program, reward * scale, end);
        s.episode_return += reward;
        s.steps += 1;
        if end.is_none() && s.steps < max_steps {
            return Ok(SlotStatus::Continue);
        }
        s.fitness_sum += s.episode_return;
        let steps = s.steps;
        self.steps += u64::from(steps);
        let params = self.params;
        let s = self.slot(slot)?;
        if s.episode + 1 < episodes {
            s.episode += 1;
            s.episode_return = 0.0;
            s.steps = 0;
            s.stepper = Stepper::new(&s.program, &params, &mut s.rng);
            s.observed.reset(0);
            let (individual, episode) = (s.individual, s.episode);
            return Ok(SlotStatus::NextEpisode(
                self.episode_seed(individual, episode),
            ));
        }
        let s = self.slots[slot].take().expect("the slot was checked");
        self.fitness[s.individual] = Some(s.fitness_sum / f64::from(episodes));
        self.population[s.individual] = s.program;
        Ok(SlotStatus::Finished)
    }

    /// Whether every individual of the generation has been evaluated.
    pub fn generation_done(&self) -> bool {
        self.fitness.iter().all(Option::is_some)
    }

    /// Breeds the next generation from the evaluated one and returns the evaluated one's row.
    pub fn advance(&mut self) -> Result<GenerationRow, Error> {
        if !self.generation_done() {
            let left = self.fitness.iter().filter(|f| f.is_none()).count();
            return Err(Error::Parse {
                origin: format!("generation {}", self.generation),
                message: format!("{left} individuals are not evaluated yet"),
            });
        }
        let fitness: Vec<f64> = self.fitness.iter().map(|f| f.expect("checked")).collect();
        let (stats, best) = select_and_breed(
            &mut self.population,
            &fitness,
            &self.gnp,
            &self.library,
            self.seed,
            self.generation,
        );
        self.best = Some(best);
        let row = GenerationRow {
            generation: self.generation,
            best: stats.best,
            mean: stats.mean,
            median: stats.median,
            worst: stats.worst,
            validation: None,
            confirmation: None,
            confirmation_lower: None,
        };
        self.history.push(row);
        self.generation += 1;
        self.fitness = vec![None; self.population.len()];
        self.next = 0;
        Ok(row)
    }

    /// The best program of the last evaluated generation, with its Q values.
    pub fn best(&self) -> Option<&Program> {
        self.best.as_ref()
    }

    pub fn generation(&self) -> u32 {
        self.generation
    }

    pub fn population(&self) -> &[Program] {
        &self.population
    }

    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Environment steps played so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Sets the last row's validation (the caller's validation episodes of [`best`]).
    ///
    /// [`best`]: Evolution::best
    pub fn set_validation(&mut self, validation: f64) {
        if let Some(row) = self.history.last_mut() {
            row.validation = Some(validation);
        }
    }

    pub fn history(&self) -> &[GenerationRow] {
        &self.history
    }
}

/// Writes an external run's files into `out` after a generation: `config.toml`, `layout.json`,
/// `generations.csv`, `best.json` and, every `run.checkpoint_every` generations or when
/// `finished`, `checkpoint.json` (then also `summary.json` when finished).
pub fn save_external(
    out: &Path,
    config: &GymConfig,
    evolution: &Evolution,
    finished: bool,
) -> Result<(), Error> {
    gnprl_io::create_dir(out)?;
    let config_toml = config.to_toml();
    let config_path = out.join("config.toml");
    if config_path.is_file() && !config.same_as_toml(&gnprl_io::read_text(&config_path)?) {
        return Err(Error::OtherRun {
            dir: out.to_path_buf(),
        });
    }
    write(config_path, &config_toml)?;
    write(out.join("layout.json"), &json(evolution.layout()))?;
    let history = evolution.history();
    write(
        out.join("generations.csv"),
        &generations_csv(history, false),
    )?;
    let best = evolution.best();
    if let Some(best) = best {
        write(out.join("best.json"), &best.to_json_string())?;
    }
    if finished
        || evolution
            .generation()
            .is_multiple_of(config.run.checkpoint_every)
    {
        write_checkpoint(
            out,
            &config_toml,
            evolution.generation(),
            history,
            evolution.steps(),
            best.map(|b| (b, &[][..])),
            evolution.population(),
            None,
        )?;
    }
    if finished {
        let summary = GymSummary::of(config, history, evolution.steps(), None);
        write(out.join("summary.json"), &json(&summary))?;
    }
    Ok(())
}

/// Claims `out` for the external run of `config` by the one rule of every trainer
/// (`gnprl_io::run_dir::claim`): whether to resume the run it holds ([`resume_external`]),
/// or an error when it holds one and `resume` is false, or one of another configuration.
pub fn claim_external(out: &Path, config: &GymConfig, resume: bool) -> Result<bool, Error> {
    let claim = gnprl_io::run_dir::claim(out, resume, |text| config.same_as_toml(text))?;
    Ok(claim == gnprl_io::run_dir::Claim::Resume)
}

/// An external run continued from the checkpoint in `out`, if there is one for `config`.
pub fn resume_external(
    out: &Path,
    config: &GymConfig,
    layout: Layout,
    slots: usize,
) -> Result<Option<Evolution>, Error> {
    gnprl_io::remove_stale_temps(out)?;
    let path = out.join(gnprl_io::run_dir::CHECKPOINT_FILE);
    if !path.is_file() {
        return Ok(None);
    }
    layout.validate()?;
    let restored = read_checkpoint(out, config, &layout.library())?;
    Evolution::resume(
        config.gnp.clone(),
        config.seed,
        layout,
        slots,
        restored.generation,
        restored.population,
        restored.history,
        restored.last_best,
        restored.steps,
    )
    .map(Some)
}
