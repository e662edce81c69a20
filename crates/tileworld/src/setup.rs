//! What one run of the committed experiment is made of, whichever way it is run: the sizes
//! ([`ExperimentSize`]), the algorithm's configuration of a size ([`gnp_config`]), the seeds of
//! the random test layouts, and [`play`], a trained program on a set of layouts.
//!
//! Invariant: every number here is a pure function of the size and the seeds (thread count and
//! clock never enter).

use crate::layout::Layout;
use crate::task::{self, EPISODE_STEPS, TileTask};
use crate::{Error, purpose};
use gnp::seed::derive;
use gnp::{ExecParams, GnpConfig, Program, Task, run_episode};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;
use std::str::FromStr;

/// The master seed every run and test layout derives from.
pub const MASTER_SEED: u64 = 2007;
/// Judgment nodes per program (decision: 4 per judgment function).
pub const JUDGMENT_NODES: u32 = 32;
/// Processing nodes per program (decision: 4 per processing function).
pub const PROCESSING_NODES: u32 = 16;
/// Obstacle cells of a random test layout (the fixed layouts have 6-14).
pub const TEST_OBSTACLES: usize = 10;
/// Side of the random test layouts, walls included (like the fixed ones).
pub const TEST_SIDE: i32 = 12;

/// How much to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExperimentSize {
    /// About a second: for tests.
    Tiny,
    /// About a minute or two on 2 cores.
    Quick,
    /// About ten minutes on 2 cores: the committed result.
    Full,
}

/// The numbers behind an [`ExperimentSize`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SizeParams {
    pub population: u32,
    pub generations: u32,
    pub runs: u32,
    pub test_layouts: u32,
}

impl ExperimentSize {
    pub fn params(self) -> SizeParams {
        let (population, generations, runs, test_layouts) = match self {
            ExperimentSize::Tiny => (20, 3, 2, 3),
            ExperimentSize::Quick => (300, 300, 3, 100),
            ExperimentSize::Full => (600, 500, 8, 200),
        };
        SizeParams {
            population,
            generations,
            runs,
            test_layouts,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ExperimentSize::Tiny => "tiny",
            ExperimentSize::Quick => "quick",
            ExperimentSize::Full => "full",
        }
    }
}

impl FromStr for ExperimentSize {
    type Err = gnprl_sweep::UnknownName;
    fn from_str(s: &str) -> Result<Self, gnprl_sweep::UnknownName> {
        match s {
            "tiny" => Ok(ExperimentSize::Tiny),
            "quick" => Ok(ExperimentSize::Quick),
            "full" => Ok(ExperimentSize::Full),
            other => Err(gnprl_sweep::UnknownName {
                what: "size",
                value: other.to_string(),
                expected: "one of tiny, quick, full",
            }),
        }
    }
}

impl fmt::Display for ExperimentSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The gnp configuration of one configuration of the experiment.
pub fn gnp_config(params: &SizeParams, subnodes: u32, training_layouts: u32) -> GnpConfig {
    let mut config = GnpConfig::paper(subnodes);
    config.program.judgment_nodes = JUDGMENT_NODES;
    config.program.processing_nodes = PROCESSING_NODES;
    config.timing = task::timing();
    config.episode.steps = EPISODE_STEPS;
    config.episode.episodes = training_layouts;
    let e = &mut config.evolution;
    e.population = params.population;
    e.elite = 1;
    e.crossover = params.population * 2 / 5;
    e.mutation = params.population - 1 - e.crossover;
    e.tournament = e.tournament.min(params.population);
    e.generations = params.generations;
    config
}

/// The seeds of the random test layouts.
pub fn test_layout_seeds(count: u32) -> Vec<u64> {
    (0..count)
        .map(|i| derive(MASTER_SEED, &[purpose::TEST, u64::from(i)]))
        .collect()
}

/// Plays `program` once on each layout from a fresh copy (Sarsa as configured); returns
/// `(fitness, tiles dropped)` per layout. Deterministic: the ε-greedy stream of layout `i`
/// is derived from `seed` and `i`.
pub fn play(
    program: &Program,
    layouts: &[Layout],
    config: &GnpConfig,
    seed: u64,
) -> Result<Vec<(f64, u32)>, Error> {
    let params = ExecParams::from_config(config);
    layouts
        .par_iter()
        .enumerate()
        .map(|(i, layout)| {
            let mut task = TileTask::new(vec![layout.clone()])?;
            let mut program = program.clone();
            task.reset_episode(derive(seed, &[i as u64]), 0);
            let mut rng = gnp::seed::rng(derive(seed, &[purpose::TEST_CHOICES, i as u64]));
            let outcome = run_episode(&mut program, &mut task, &params, &mut rng, &mut ());
            Ok((outcome.fitness, task.dropped()))
        })
        .collect()
}

/// Writes `bytes` to `path` through the workspace's one atomic writer ([`gnprl_io::write_atomic`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    gnprl_io::write_atomic(path, bytes).map_err(|e| Error::Io {
        path: e.path,
        source: e.source,
    })
}
