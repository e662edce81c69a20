//! # tileworld — the classic GNP benchmark as a task for the `gnp` crate
//!
//! Tileworld (Mabu, Hirasawa, Hu, *Evolutionary Computation* 15(3), 2007): on a grid with walls
//! and obstacles, three agents controlled by **one shared program** (each with its own node
//! pointer) push tiles into holes within 60 steps.
//!
//! ## Where to start
//!
//! * [`experiment()`] with an [`ExperimentSize`] — the whole committed experiment into a
//!   directory (`examples/run.rs` calls it); its [`ExperimentSummary`] prints the table.
//! * [`Layout::fixed`] and [`Layout::random`] — the training and test worlds; [`Layout::load`]
//!   and [`Layout::from_map`] for others.
//! * [`TileTask::new`] — the task over some layouts, for [`gnp::evolution::Run`] and
//!   [`gnp::run_episode`]; [`experiment::gnp_config`] is the experiment's configuration.
//! * [`experiment::play`] — a trained program on each of some layouts: fitness and tiles dropped.
//! * [`TileTask::grid`] and [`Grid::render`] — the world during an episode, as an ASCII map.
//!
//! ## Brief overview
//!
//! * [`Layout`] — a starting world, read from a TOML data file (`layouts/*.toml`, three fixed
//!   12 × 12 worlds in [`Layout::fixed`]), drawn from an ASCII map ([`Layout::from_map`]) or
//!   generated from a seed ([`Layout::random`]); always validated.
//! * [`Grid`] — the world during an episode and its rules: pushing, dropping, turning, and the
//!   senses (what is next to an agent, where the nearest tile/hole lies).
//! * [`TileTask`] — the [`gnp::Task`]: 8 five-branch judgments, 4 processings, the reward and the
//!   fitness `100·dropped + 20·(D₀ − D_T) + steps left`.
//! * [`experiment()`] — the committed experiment: SGNP (m = 1) against GNP-RL (m = 2), trained on
//!   the fixed layouts and tested on unseen random ones; writes a table, a plot, JSON and CSV.
//!
//! ## Invariants
//!
//! * The algorithm is `gnp`'s, untouched: this crate only implements [`gnp::Task`] and calls
//!   `gnp::evolution::Run` and `gnp::run_episode`, the same code path as the Khepera task.
//! * A run is a pure function of (size, master seed): no clock, no thread-dependent randomness;
//!   the only IO is writing results, every file atomically ([`experiment()`], its sweep's run
//!   files), and reading a layout file.
//!
//! ## Decisions (where the sources are unclear)
//!
//! Documented where they apply: the relative-direction rule and tie-breaks in [`grid`], the
//! fitness terms in [`task`], the layout format and random generator in [`layout`], the
//! experiment's sizes and parameters in [`mod@experiment`].

mod direction;
pub mod experiment;
pub mod grid;
pub mod layout;
mod setup;
pub mod sweep;
pub mod task;

/// The purposes of this crate's random streams (beside `gnp::seed::purpose`), so that two uses of
/// the same coordinates never share a stream.
pub mod purpose {
    /// The test: random layouts and the test episodes' seeds.
    pub use gnp::seed::purpose::TEST;
    /// The executor's choices (ε-greedy ties and exploration) in a test episode.
    pub const TEST_CHOICES: u64 = 0xe7a1;
    /// Replaying a trained program on its training layouts.
    pub const TRAIN_REPLAY: u64 = 0x7a1;
    /// Where a random layout puts its tiles, holes and obstacles.
    pub const LAYOUT_TILES: u64 = 0x711e;
}

pub use experiment::{
    ConfigurationSummary, ExperimentSize, ExperimentSummary, MeanSd, RunResult, experiment,
};
pub use grid::{Agent, Cell, Grid, Heading, Move, Relative, manhattan};
pub use layout::{AgentStart, Layout, LayoutError};
pub use setup::{TEST_OBSTACLES, TEST_SIDE};
pub use sweep::{SweepError, TileConfig, TileRow, TileSweep, TileTest, TileTrained};
pub use task::{EPISODE_STEPS, TileTask};

use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong in this crate; each message names the file or entry at fault.
#[derive(Debug, Error)]
pub enum Error {
    #[error("{0}")]
    Layout(#[from] LayoutError),
    #[error("a tileworld task needs at least one layout")]
    NoLayouts,
    #[error(
        "layout {layout}: {agents} agents, but the first layout has {expected} (all layouts of a task need the same number)"
    )]
    AgentCount {
        layout: String,
        agents: usize,
        expected: usize,
    },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{0}")]
    Config(#[from] gnp::ConfigError),
    #[error("{0}")]
    Plot(#[from] gnprl_plot::PlotError),
}
