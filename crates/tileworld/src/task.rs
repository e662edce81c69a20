//! [`TileTask`]: Tileworld as a [`gnp::Task`] — three agents, one shared program.
//!
//! Function library (every parameter range is `[0, 0]`, unused; every judgment has 5 branches):
//!
//! | id | judgment | branches 0..4 |
//! |----|----------|---------------|
//! | J0..J3 | the cell in front / behind / left / right | floor, obstacle (walls too), tile, hole, agent |
//! | J4 | direction of the nearest tile | forward, backward, left, right, nothing |
//! | J5 | direction of the nearest hole | 〃 |
//! | J6 | direction of the nearest hole *from the nearest tile* (offset hole − tile, read in the agent's heading: the way the tile has to travel) | 〃 |
//! | J7 | direction of the second-nearest tile | 〃 |
//!
//! Processing: P0 move forward (pushing), P1 turn left, P2 turn right, P3 stay.
//!
//! Episode: [`EPISODE_STEPS`] steps; a step is every agent acting once, in index order (gnp's
//! executor calls agent 0, 1, 2 each step). [`timing`]: judgment 1, processing 5, step threshold 5,
//! so a step ends with the first processing node (one action) or after five judgments (no action).
//!
//! Reward (Sarsa): 1 for the step of the agent whose push dropped a tile, else 0.
//!
//! Fitness of an episode (overrides [`gnp::Task::fitness`]):
//! `100 · dropped + 20 · (D₀ − D_T) + left`, where `D` is the sum over the tiles still on the grid
//! of the Manhattan distance to the nearest hole still open (a dropped tile counts 0, so dropping
//! is never penalised by the distance term; a drop can still raise `D` when the filled hole was
//! another tile's nearest), `D₀` at the start and `D_T` at the end, and `left` the steps remaining
//! after the step in which the last tile dropped (`T − (s + 1)` for a finish in 0-based step `s`;
//! 0 if a tile is left).
//!
//! Training worlds: [`TileTask::new`] takes a list of layouts; episode `e` of an evaluation
//! (gnp's `episode.episodes`) plays layout `e % n`, so with `episodes = n` every individual plays
//! every layout once and its fitness is their mean. [`gnp::Task::reset`] plays layout 0.

use crate::Error;
use crate::grid::{Grid, Move, Relative};
use crate::layout::Layout;
use gnp::{Library, ParamRange, Task, TimingConfig};
use std::sync::Arc;

/// Steps per episode.
pub const EPISODE_STEPS: u32 = 60;
/// Judgment functions J0..J7.
pub const JUDGMENTS: usize = 8;
/// Processing functions P0..P3.
pub const PROCESSINGS: usize = 4;
/// Outcomes of every judgment.
pub const BRANCHES: usize = 5;

/// Judgment 1, processing 5, a step ends at 5 time units: one action per step.
pub fn timing() -> TimingConfig {
    TimingConfig {
        start_delay: 0,
        judgment_delay: 1,
        processing_delay: 5,
        step_threshold: 5,
    }
}

/// The judgment and processing functions (see the module doc).
pub fn library() -> Library {
    Library::new(
        vec![ParamRange::new(0, 0); JUDGMENTS],
        vec![ParamRange::new(0, 0); PROCESSINGS],
        BRANCHES,
    )
    .expect("a valid library")
}

/// Tileworld for a GNP program. Cheap to clone (the layouts are shared).
#[derive(Clone, Debug)]
pub struct TileTask {
    library: Library,
    layouts: Arc<[Layout]>,
    agents: usize,
    grid: Grid,
    /// `D₀` of the current episode.
    initial_distance: u32,
    /// Completed steps of the current episode.
    step: u32,
    /// 0-based step in which the last tile dropped.
    finished_at: Option<u32>,
    /// Reward earned by each agent in its current step.
    pending: Vec<f64>,
}

impl TileTask {
    /// A task cycling through `layouts` (at least one; all with the same number of agents).
    pub fn new(layouts: Vec<Layout>) -> Result<TileTask, Error> {
        let first = layouts.first().ok_or(Error::NoLayouts)?;
        let agents = first.agents().len();
        if let Some(other) = layouts.iter().find(|l| l.agents().len() != agents) {
            return Err(Error::AgentCount {
                layout: other.name().to_string(),
                agents: other.agents().len(),
                expected: agents,
            });
        }
        let grid = Grid::new(first);
        let mut task = TileTask {
            library: library(),
            layouts: layouts.into(),
            agents,
            initial_distance: 0,
            grid,
            step: 0,
            finished_at: None,
            pending: vec![0.0; agents],
        };
        task.start(0);
        Ok(task)
    }

    /// The layouts, in episode order.
    pub fn layouts(&self) -> &[Layout] {
        &self.layouts
    }

    /// The world as it is now.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Steps completed in this episode.
    pub fn step(&self) -> u32 {
        self.step
    }

    /// Tiles dropped in this episode.
    pub fn dropped(&self) -> u32 {
        self.grid.dropped()
    }

    /// `D₀`: the tile–hole distance sum at the start of this episode.
    pub fn initial_distance(&self) -> u32 {
        self.initial_distance
    }

    /// Starts layout `index % n` afresh.
    fn start(&mut self, index: usize) {
        self.grid = Grid::new(&self.layouts[index % self.layouts.len()]);
        self.initial_distance = self.grid.tile_hole_distance();
        self.step = 0;
        self.finished_at = None;
        self.pending.fill(0.0);
    }

    /// The episode's fitness after `steps` steps (formula in the module doc).
    pub fn score(&self, steps: u32) -> f64 {
        let left = self.finished_at.map_or(0, |s| steps.saturating_sub(s + 1));
        let progress = f64::from(self.initial_distance) - f64::from(self.grid.tile_hole_distance());
        100.0 * f64::from(self.grid.dropped()) + 20.0 * progress + f64::from(left)
    }
}

impl Task for TileTask {
    fn library(&self) -> &Library {
        &self.library
    }

    fn agents(&self) -> usize {
        self.agents
    }

    /// Layout 0 (the world is deterministic; the seed is unused).
    fn reset(&mut self, _seed: u64) {
        self.start(0);
    }

    fn reset_episode(&mut self, _seed: u64, episode: u32) {
        self.start(episode as usize);
    }

    fn judge(&mut self, agent: usize, function: usize, _param: i32) -> usize {
        let g = &self.grid;
        let answer: Relative = match function {
            0..=3 => return g.look(agent, Relative::SIDES[function]) as usize,
            4 => g.direction_to(agent, g.nearest_tile(agent, 0)),
            5 => {
                let a = g.agents()[agent];
                g.direction_to(agent, g.nearest_hole_from((a.x, a.y)))
            }
            6 => match g.nearest_tile(agent, 0) {
                None => Relative::Nothing,
                Some(tile) => match g.nearest_hole_from(tile) {
                    None => Relative::Nothing,
                    Some(hole) => Grid::relative(
                        g.agents()[agent].heading,
                        (hole.0 - tile.0, hole.1 - tile.1),
                    ),
                },
            },
            _ => g.direction_to(agent, g.nearest_tile(agent, 1)),
        };
        answer as usize
    }

    fn process(&mut self, agent: usize, function: usize, _param: i32) {
        match function {
            0 => {
                let outcome = self.grid.forward(agent);
                if outcome == Move::Dropped {
                    self.pending[agent] += 1.0;
                    if self.grid.tiles_left() == 0 && self.finished_at.is_none() {
                        self.finished_at = Some(self.step);
                    }
                }
            }
            1 => self.grid.turn_left(agent),
            2 => self.grid.turn_right(agent),
            _ => {}
        }
    }

    fn end_step(&mut self, agent: usize) -> f64 {
        let reward = std::mem::take(&mut self.pending[agent]);
        if agent + 1 == self.agents {
            self.step += 1;
        }
        reward
    }

    fn fitness(&self, _total_reward: f64, steps: u32) -> f64 {
        self.score(steps)
    }
}

/// What a judgment's branch means, for printing programs: `(judgment, branch)` → label.
pub fn branch_label(judgment: usize, branch: usize) -> &'static str {
    const CELLS: [&str; 5] = ["floor", "obstacle", "tile", "hole", "agent"];
    const DIRS: [&str; 5] = ["forward", "backward", "left", "right", "nothing"];
    if judgment < 4 {
        CELLS[branch % 5]
    } else {
        DIRS[branch % 5]
    }
}
