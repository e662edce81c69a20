//! [`bench_generation`]: how long one GNP-RL generation takes on an environment (evaluation of
//! the whole population, then breeding), for `gnprl bench`.
//!
//! Invariant: the measured work is exactly a training generation's ([`gnp::evolution::Run::advance`]);
//! only the clock around it is added.

use crate::config::GymConfig;
use crate::error::Error;
use crate::train::task_of;
use gnp::Subnodes;
use gnp::evolution::Run;
use std::time::Instant;

/// One generation's measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenerationBench {
    pub population: u32,
    /// The median over the repetitions.
    pub seconds: f64,
    /// Environment steps in the measured generation (the population's episodes).
    pub steps: u64,
    pub threads: usize,
}

/// Times `repetitions` generations of `population` individuals × 1 episode of GNP-RL with
/// `subnodes` on `env`, after `warmup` untimed generations (a random population's episodes are
/// short: a CartPole pole falls in about 10 steps), and returns the median generation with its
/// environment steps.
pub fn bench_generation(
    env: &str,
    subnodes: u32,
    population: u32,
    warmup: u32,
    repetitions: u32,
) -> Result<GenerationBench, Error> {
    let mut config = GymConfig::new(env, Subnodes::Fixed(subnodes))?;
    config.set_population(population);
    config.gnp.evolution.generations = warmup + repetitions.max(1);
    config.gnp.episode.episodes = 1;
    // The paper's generation, without the trainer's re-scoring, so that the figure compares
    // with the earlier ones.
    config.gnp.episode.rescore_top = 0;
    config.gnp.episode.rescore_episodes = 0;
    config.run.stop_at = None;
    config.validate()?;
    let task = task_of(&config)?;
    let library = task.layout().library();
    let mut run = Run::new(config.gnp.clone(), library, config.seed);
    for _ in 0..warmup {
        run.advance(&task);
    }
    let mut timed = Vec::new();
    for _ in 0..repetitions.max(1) {
        let started = Instant::now();
        let report = run.advance(&task);
        let seconds = started.elapsed().as_secs_f64();
        let steps: u64 = report.outcomes.iter().map(|o| u64::from(o.steps)).sum();
        timed.push((seconds, steps));
    }
    timed.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (seconds, steps) = timed[timed.len() / 2];
    Ok(GenerationBench {
        population,
        seconds,
        steps,
        threads: rayon::current_num_threads(),
    })
}
