//! Evaluation, the first step of a generation (paper §2.4): the seeds of an individual's
//! episodes and ε-greedy stream ([`task_seed`], [`evaluation_seed`]), one individual's episodes
//! ([`evaluate`]), who plays a generation's evaluations ([`Evaluator`]: [`OnCopies`] in parallel
//! on copies of a task, or a caller's), the population's ([`evaluate_population`]) and the
//! re-scoring of its fittest ([`rescore`]). `crate::evolution` re-exports all of it.
//!
//! Invariant: an evaluation depends only on (run seed, generation, index) and the program, never
//! on which thread or caller plays it, so the thread count never changes a result.

use crate::config::GnpConfig;
use crate::exec::{EpisodeOutcome, ExecParams, run_episode};
use crate::program::Program;
use crate::seed::{self, derive, purpose};
use crate::task::Task;
use rayon::prelude::*;

/// The seed a task is reset with when individual `index` is evaluated in `generation`.
pub fn task_seed(run_seed: u64, generation: u32, index: usize) -> u64 {
    derive(
        run_seed,
        &[purpose::TASK, u64::from(generation), index as u64],
    )
}

/// The seed of individual `index`'s ε-greedy stream in `generation`.
pub fn evaluation_seed(run_seed: u64, generation: u32, index: usize) -> u64 {
    derive(
        run_seed,
        &[purpose::EVALUATE, u64::from(generation), index as u64],
    )
}

/// Evaluates one individual on fresh copies of `template` for `config.episode.episodes` episodes
/// (its Q values learn and carry over); the fitness is the episodes' mean. Episode 0 uses
/// `task_seed` itself, episode `e > 0` a seed derived from it.
pub fn evaluate<T: Task + Clone>(
    program: &mut Program,
    template: &T,
    config: &GnpConfig,
    task_seed: u64,
    evaluation_seed: u64,
) -> EpisodeOutcome {
    if config.learning.reset_q_before_evaluation {
        program.reset_q();
    }
    let params = ExecParams::from_config(config);
    let mut rng = seed::rng(evaluation_seed);
    let episodes = config.episode.episodes.max(1);
    let mut total = EpisodeOutcome {
        fitness: 0.0,
        total_reward: 0.0,
        steps: 0,
        transitions: 0,
    };
    for episode in 0..episodes {
        let mut task = template.clone();
        let seed = if episode == 0 {
            task_seed
        } else {
            derive(task_seed, &[u64::from(episode)])
        };
        task.reset_episode(seed, episode);
        let outcome = run_episode(program, &mut task, &params, &mut rng, &mut ());
        total.fitness += outcome.fitness;
        total.total_reward += outcome.total_reward;
        total.steps += outcome.steps;
        total.transitions += outcome.transitions;
    }
    total.fitness /= f64::from(episodes);
    total
}

/// One evaluation a generation asks for: individual `individual`'s episodes, the first reset
/// with `task_seed` (episode `e > 0` with a seed derived from it, as [`evaluate`] derives it),
/// its ε-greedy choices from the stream of `stream_seed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Evaluation {
    pub individual: usize,
    pub task_seed: u64,
    pub stream_seed: u64,
}

impl Evaluation {
    /// The reset seed of episode `episode` (0-based), as [`evaluate`] derives it.
    pub fn episode_seed(&self, episode: u32) -> u64 {
        if episode == 0 {
            self.task_seed
        } else {
            derive(self.task_seed, &[u64::from(episode)])
        }
    }
}

/// Who plays a generation's evaluations. [`Run::advance`] plays them on copies of a task, in
/// parallel ([`OnCopies`]); a caller whose environments run elsewhere (in Python) plays them
/// where its environments are, through [`Run::advance_with`].
///
/// The contract: `programs[k]` plays `evaluations[k]` exactly as [`evaluate`] plays it under
/// `config` (its episodes, its Q reset, Sarsa learning in place, the stream of its seed), and
/// `outcomes[k]` is what `evaluate` returns for it. On an error the programs may be half
/// evaluated; [`Run::advance_with`] then keeps its generation as it was.
pub trait Evaluator {
    type Error;

    fn evaluate(
        &mut self,
        programs: &mut [Program],
        evaluations: &[Evaluation],
        config: &GnpConfig,
    ) -> Result<Vec<EpisodeOutcome>, Self::Error>;
}

/// The evaluations played on fresh copies of a task template, in parallel (rayon): bit-identical
/// for any number of threads, since each evaluation's task seed and stream are its own.
pub struct OnCopies<'a, T>(pub &'a T);

impl<T: Task + Clone + Send + Sync> Evaluator for OnCopies<'_, T> {
    type Error = std::convert::Infallible;

    fn evaluate(
        &mut self,
        programs: &mut [Program],
        evaluations: &[Evaluation],
        config: &GnpConfig,
    ) -> Result<Vec<EpisodeOutcome>, Self::Error> {
        Ok(programs
            .par_iter_mut()
            .zip(evaluations)
            .map(|(program, e)| evaluate(program, self.0, config, e.task_seed, e.stream_seed))
            .collect())
    }
}

/// The evaluations of `generation`'s population, one per individual: individual `i` meets the
/// task seeds of index `i`, or all of them those of index 0 with `episode.shared_seeds`; its
/// ε-greedy stream is its own.
pub fn population_evaluations(
    size: usize,
    config: &GnpConfig,
    run_seed: u64,
    generation: u32,
) -> Vec<Evaluation> {
    (0..size)
        .map(|i| {
            let seeds_of = if config.episode.shared_seeds { 0 } else { i };
            Evaluation {
                individual: i,
                task_seed: task_seed(run_seed, generation, seeds_of),
                stream_seed: evaluation_seed(run_seed, generation, i),
            }
        })
        .collect()
}

/// Evaluates the whole population in parallel (rayon); `outcomes[i]` belongs to `population[i]`.
/// Bit-identical for any number of threads ([`population_evaluations`] gives each its seeds).
pub fn evaluate_population<T: Task + Clone + Send + Sync>(
    population: &mut [Program],
    template: &T,
    config: &GnpConfig,
    run_seed: u64,
    generation: u32,
) -> Vec<EpisodeOutcome> {
    let evaluations = population_evaluations(population.len(), config, run_seed, generation);
    let Ok(outcomes) = OnCopies(template).evaluate(population, &evaluations, config);
    outcomes
}

/// Re-scores the `config.episode.rescore_top` fittest individuals (ties: the lower index) on
/// `config.episode.rescore_episodes` more episodes, the same task seeds for all of them (those
/// of [`task_seed`] at a purpose of their own), each with its own ε-greedy stream, Sarsa learning
/// on as in any evaluation. Their fitness becomes the mean over all their episodes, so that the
/// elite, the generation's best and the tournaments see a mean over `episodes +
/// rescore_episodes` draws where it matters, and one lucky episode no longer wins a generation.
/// `outcomes` gain the steps and transitions played. Off (nothing changes) when `rescore_top`
/// is 0.
pub fn rescore<T: Task + Clone + Send + Sync>(
    population: &mut [Program],
    outcomes: &mut [EpisodeOutcome],
    template: &T,
    config: &GnpConfig,
    run_seed: u64,
    generation: u32,
) {
    let Ok(()) = rescore_with(
        &mut OnCopies(template),
        population,
        outcomes,
        config,
        run_seed,
        generation,
    );
}

/// [`rescore`] with the evaluations played by `evaluator`.
pub fn rescore_with<E: Evaluator>(
    evaluator: &mut E,
    population: &mut [Program],
    outcomes: &mut [EpisodeOutcome],
    config: &GnpConfig,
    run_seed: u64,
    generation: u32,
) -> Result<(), E::Error> {
    let top = config.episode.rescore_top.min(population.len() as u32) as usize;
    if top == 0 || config.episode.rescore_episodes == 0 {
        return Ok(());
    }
    let mut order: Vec<usize> = (0..population.len()).collect();
    // Stable: among equal fitness the lower index ranks first.
    order.sort_by(|&a, &b| outcomes[b].fitness.total_cmp(&outcomes[a].fitness));
    order.truncate(top);
    let mut again = config.clone();
    again.episode.episodes = config.episode.rescore_episodes;
    again.learning.reset_q_before_evaluation = false;
    let task_seed = derive(
        run_seed,
        &[purpose::RESCORE, u64::from(generation), purpose::TASK],
    );
    let evaluations: Vec<Evaluation> = order
        .iter()
        .map(|&i| Evaluation {
            individual: i,
            task_seed,
            stream_seed: derive(
                run_seed,
                &[purpose::RESCORE, u64::from(generation), i as u64],
            ),
        })
        .collect();
    let mut chosen: Vec<Program> = order.iter().map(|&i| population[i].clone()).collect();
    let extra = evaluator.evaluate(&mut chosen, &evaluations, &again)?;
    let first = f64::from(config.episode.episodes.max(1));
    let more = f64::from(config.episode.rescore_episodes);
    for ((&i, program), extra) in order.iter().zip(chosen).zip(extra) {
        population[i] = program;
        let o = &mut outcomes[i];
        o.fitness = (o.fitness * first + extra.fitness * more) / (first + more);
        o.total_reward += extra.total_reward;
        o.steps += extra.steps;
        o.transitions += extra.transitions;
    }
    Ok(())
}
