//! How programs change: initialisation, evaluation, selection, crossover and mutation (paper §2.4).
//!
//! One generation ([`Run::advance`], the step every task's evolution takes) reads like the
//! paper's procedure:
//! 1. evaluate every individual for one episode (Sarsa learning as it runs) — [`evaluate_population`]
//!    (and, where the configuration asks, re-score the fittest few on more episodes — [`rescore`],
//!    not the paper's); who plays the episodes is an [`Evaluator`]: copies of a task in parallel
//!    ([`OnCopies`]), or a caller whose environments run elsewhere ([`Run::advance_with`]);
//! 2. copy the elite unchanged, with its Q values — [`next_generation`] (after the
//!    generation's statistics and best: [`select_and_breed`], the step every evolution takes);
//! 3. fill the crossover share with pairs of tournament-selected parents exchanging whole nodes
//!    with probability `Pc` each — [`crossover`];
//! 4. fill the mutation share with tournament-selected parents whose every connection, function
//!    and parameter changes with probability `Pm` each — [`mutate`].
//!
//! Invariants: Q values are Lamarckian (offspring copy them with the genes), except that a subnode
//! whose function or parameter mutates starts again from Q = 0. Every random stream is derived from
//! (run seed, generation, index), so the result does not depend on the number of threads.

pub use crate::evaluation::{
    Evaluation, Evaluator, OnCopies, evaluate, evaluate_population, evaluation_seed,
    population_evaluations, rescore, rescore_with, task_seed,
};

use crate::config::GnpConfig;
use crate::exec::EpisodeOutcome;
use crate::program::{NodeId, Program};
use crate::seed::{self, GnpRng, derive, purpose};
use crate::task::{Library, Task};
use rand::RngExt;

/// The initial population of `config.evolution.population` random individuals (paper §2.4).
pub fn initial_population(config: &GnpConfig, library: &Library, run_seed: u64) -> Vec<Program> {
    (0..config.evolution.population)
        .map(|i| {
            let mut rng = seed::rng(derive(run_seed, &[purpose::INIT, u64::from(i)]));
            Program::random(&config.program, library, &mut rng)
        })
        .collect()
}

/// Tournament selection: `size` individuals drawn uniformly with replacement, the fittest wins
/// (the first drawn among equals).
pub fn tournament(fitness: &[f64], size: u32, rng: &mut GnpRng) -> usize {
    let mut winner = rng.random_range(0..fitness.len());
    for _ in 1..size {
        let challenger = rng.random_range(0..fitness.len());
        if fitness[challenger] > fitness[winner] {
            winner = challenger;
        }
    }
    winner
}

/// Node-exchange crossover (paper §2.4.2): every node index, the start node included, is chosen
/// with probability `rate`, and the two offspring swap the whole gene of every chosen node.
pub fn crossover(
    first: &Program,
    second: &Program,
    rate: f64,
    rng: &mut GnpRng,
) -> (Program, Program) {
    let mut a = first.clone();
    let mut b = second.clone();
    debug_assert_eq!(
        (a.node_count(), a.subnodes, a.branches),
        (b.node_count(), b.subnodes, b.branches)
    );
    let m = a.subnodes as usize;
    let stride = a.branches as usize;
    for node in 0..a.node_count() {
        if !rng.random_bool(rate) {
            continue;
        }
        if node == 0 {
            std::mem::swap(&mut a.start_next, &mut b.start_next);
            continue;
        }
        let s = a.flat(node, 0);
        a.functions[s..s + m].swap_with_slice(&mut b.functions[s..s + m]);
        a.params[s..s + m].swap_with_slice(&mut b.params[s..s + m]);
        a.q[s..s + m].swap_with_slice(&mut b.q[s..s + m]);
        a.next[s * stride..(s + m) * stride]
            .swap_with_slice(&mut b.next[s * stride..(s + m) * stride]);
    }
    (a, b)
}

/// A uniformly random value of `0..count` other than `current` (or `current` if there is none).
fn other_index(current: usize, count: usize, rng: &mut GnpRng) -> usize {
    if count < 2 {
        return current;
    }
    let r = rng.random_range(0..count - 1);
    if r >= current { r + 1 } else { r }
}

/// Mutation (paper §2.4.2): with probability `rate` each, independently, every connection is
/// re-pointed to another valid node, every function changes to another of its kind and every
/// parameter to another value of its range. A subnode whose function or parameter changed gets
/// Q = 0; one whose connection changed keeps its Q.
pub fn mutate(parent: &Program, rate: f64, library: &Library, rng: &mut GnpRng) -> Program {
    let mut child = parent.clone();
    if rng.random_bool(rate) {
        child.start_next = child.random_target(0, Some(child.start_next), rng);
    }
    for node in 1..child.node_count() {
        let kind = child.kind(NodeId(node));
        let functions = child.functions_of_kind(library, kind);
        for p in 0..child.subnodes {
            let s = child.flat(node, p);
            for branch in 0..child.connection_count(kind) {
                if rng.random_bool(rate) {
                    let current = child.next[s * child.branches as usize + branch as usize];
                    let target = child.random_target(node, Some(current), rng);
                    child.set_next_raw(s, kind, branch, target);
                }
            }
            let mut changed = false;
            if rng.random_bool(rate) {
                let current = usize::from(child.functions[s]);
                let function = other_index(current, functions, rng);
                if function != current {
                    child.functions[s] = function as u16;
                    // The old parameter may not fit the new function's range.
                    let range = child.range_of(library, node, function);
                    child.params[s] = child.params[s].clamp(range.min, range.max);
                    changed = true;
                }
            }
            if rng.random_bool(rate) {
                let range = child.range_of(library, node, usize::from(child.functions[s]));
                let current = (i64::from(child.params[s]) - i64::from(range.min)) as usize;
                let len = usize::try_from(range.len()).unwrap_or(usize::MAX);
                let value = other_index(current, len, rng);
                if value != current {
                    child.params[s] = (i64::from(range.min) + value as i64) as i32;
                    changed = true;
                }
            }
            if changed {
                child.q[s] = 0.0;
            }
        }
    }
    child
}

/// Indices of the `count` fittest individuals, best first (ties: lower index first).
pub fn elite_indices(fitness: &[f64], count: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..fitness.len()).collect();
    order.sort_by(|&a, &b| fitness[b].total_cmp(&fitness[a]).then(a.cmp(&b)));
    order.truncate(count);
    order
}

/// Breeds the next population from an evaluated one: elite, then crossover offspring, then
/// mutation offspring, in the counts of `config.evolution` (validated to sum to the population).
pub fn next_generation(
    population: &[Program],
    fitness: &[f64],
    config: &GnpConfig,
    library: &Library,
    rng: &mut GnpRng,
) -> Vec<Program> {
    let e = &config.evolution;
    let mut next = Vec::with_capacity(e.population as usize);
    for i in elite_indices(fitness, e.elite as usize) {
        next.push(population[i].clone());
    }
    let mut remaining = e.crossover as usize;
    while remaining > 0 {
        let first = tournament(fitness, e.tournament, rng);
        let second = tournament(fitness, e.tournament, rng);
        let (a, b) = crossover(
            &population[first],
            &population[second],
            e.crossover_rate,
            rng,
        );
        next.push(a);
        remaining -= 1;
        if remaining > 0 {
            next.push(b);
            remaining -= 1;
        }
    }
    for _ in 0..e.mutation {
        let parent = tournament(fitness, e.tournament, rng);
        next.push(mutate(&population[parent], e.mutation_rate, library, rng));
    }
    next
}

/// The step after a generation's evaluation, however its episodes were played (here by
/// [`Run::advance`], or stepped from outside by a caller): its statistics and its best program,
/// then `population` replaced by the next generation bred from `fitness` on the breeding stream
/// of (`run_seed`, `generation`). Every evolution of the workspace breeds through here.
pub fn select_and_breed(
    population: &mut Vec<Program>,
    fitness: &[f64],
    config: &GnpConfig,
    library: &Library,
    run_seed: u64,
    generation: u32,
) -> (FitnessStats, Program) {
    let stats = FitnessStats::of(fitness);
    let best = population[stats.best_index].clone();
    let mut rng = breeding_rng(run_seed, generation);
    *population = next_generation(population, fitness, config, library, &mut rng);
    (stats, best)
}

/// The random stream that breeds generation `generation + 1` from generation `generation`.
pub fn breeding_rng(run_seed: u64, generation: u32) -> GnpRng {
    seed::rng(derive(run_seed, &[purpose::BREED, u64::from(generation)]))
}

/// Summary statistics of one generation's fitness values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitnessStats {
    pub best: f64,
    pub mean: f64,
    pub median: f64,
    pub worst: f64,
    /// Index of the best individual (the lowest among equals).
    pub best_index: usize,
}

impl FitnessStats {
    /// Panics on an empty slice (a population is never empty).
    pub fn of(fitness: &[f64]) -> FitnessStats {
        assert!(!fitness.is_empty(), "no fitness values");
        let best_index = elite_indices(fitness, 1)[0];
        let mut sorted = fitness.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
        };
        FitnessStats {
            best: fitness[best_index],
            mean: fitness.iter().sum::<f64>() / n as f64,
            median,
            worst: sorted[0],
            best_index,
        }
    }
}

/// What one call of [`Run::advance`] did.
#[derive(Clone, Debug)]
pub struct GenerationReport {
    /// The generation that was evaluated (0-based).
    pub generation: u32,
    pub stats: FitnessStats,
    pub outcomes: Vec<EpisodeOutcome>,
    /// The best individual of the evaluated generation, with the Q values it learned.
    pub best: Program,
}

/// A training run: a population and the generation it is at. A pure function of
/// (configuration, task template, seed): stopping after any generation and continuing from
/// [`Run::resume`] gives the same populations as running straight through.
#[derive(Clone, Debug)]
pub struct Run {
    config: GnpConfig,
    library: Library,
    seed: u64,
    generation: u32,
    population: Vec<Program>,
}

impl Run {
    /// A fresh run at generation 0 with a random population. `config` must be validated.
    pub fn new(config: GnpConfig, library: Library, seed: u64) -> Run {
        let population = initial_population(&config, &library, seed);
        Run {
            config,
            library,
            seed,
            generation: 0,
            population,
        }
    }

    /// A run continuing at `generation` with `population` (e.g. from a checkpoint).
    pub fn resume(
        config: GnpConfig,
        library: Library,
        seed: u64,
        generation: u32,
        population: Vec<Program>,
    ) -> Run {
        Run {
            config,
            library,
            seed,
            generation,
            population,
        }
    }

    /// The generation the next [`advance`](Run::advance) evaluates.
    pub fn generation(&self) -> u32 {
        self.generation
    }

    pub fn population(&self) -> &[Program] {
        &self.population
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    pub fn config(&self) -> &GnpConfig {
        &self.config
    }

    /// Whether every configured generation has been evaluated.
    pub fn is_finished(&self) -> bool {
        self.generation >= self.config.evolution.generations
    }

    /// One generation, the paper's procedure (module doc): evaluate the population on copies of
    /// `template` (and re-score its fittest, where the configuration asks), then breed its
    /// successor.
    pub fn advance<T: Task + Clone + Send + Sync>(&mut self, template: &T) -> GenerationReport {
        let Ok(report) = self.advance_in_place(&mut OnCopies(template));
        report
    }

    /// [`advance`](Run::advance) with the evaluations played by `evaluator`, the same generation
    /// bit for bit when it keeps [`Evaluator`]'s contract. On an error the run is where it was:
    /// the generation is not counted and the population is the one before it (so that its
    /// checkpoint can be written and resumed).
    pub fn advance_with<E: Evaluator>(
        &mut self,
        evaluator: &mut E,
    ) -> Result<GenerationReport, E::Error> {
        let before = self.population.clone();
        self.advance_in_place(evaluator).inspect_err(|_| {
            self.population = before;
        })
    }

    fn advance_in_place<E: Evaluator>(
        &mut self,
        evaluator: &mut E,
    ) -> Result<GenerationReport, E::Error> {
        let generation = self.generation;
        let evaluations =
            population_evaluations(self.population.len(), &self.config, self.seed, generation);
        let mut outcomes = evaluator.evaluate(&mut self.population, &evaluations, &self.config)?;
        rescore_with(
            evaluator,
            &mut self.population,
            &mut outcomes,
            &self.config,
            self.seed,
            generation,
        )?;
        let fitness: Vec<f64> = outcomes.iter().map(|o| o.fitness).collect();
        let (stats, best) = select_and_breed(
            &mut self.population,
            &fitness,
            &self.config,
            &self.library,
            self.seed,
            generation,
        );
        self.generation += 1;
        Ok(GenerationReport {
            generation,
            stats,
            outcomes,
            best,
        })
    }
}
