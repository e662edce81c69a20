//! The world and its rules: a [`Grid`] of walls and obstacles with tiles, holes and agents.
//!
//! Rules (one action of one agent at a time; agents act in a fixed order):
//! * **Move forward**: into free floor the agent moves. Into a tile the agent pushes it one cell
//!   if the cell behind the tile is free floor (the tile moves, the agent follows) or a hole (tile
//!   and hole both vanish, the hole's cell becomes floor, the agent moves into the tile's old
//!   cell). Otherwise — wall, obstacle, hole, another agent, a tile behind the tile, or an agent
//!   behind the tile — nothing moves.
//! * **Turn left / right** changes the heading by 90°; **stay** does nothing.
//!
//! Senses (the judgments of [`crate::TileTask`]):
//! * [`Grid::look`]: what is in the cell in front, behind, left or right — [`Cell`], five outcomes.
//!   Walls and obstacles are the same outcome; outside the grid counts as obstacle.
//! * [`Grid::direction_to`]: where a cell lies relative to the agent's heading — [`Relative`].
//!   With `f` the offset's component along the heading and `s` the one to the agent's right: if
//!   `|f| >= |s|` the answer is forward (`f > 0`) or backward (`f < 0`), else right (`s > 0`) or
//!   left (`s < 0`); a zero offset is `Nothing`. So an exact diagonal counts as forward/backward
//!   (decision: the axis the agent can act on without turning wins the tie).
//! * "Nearest" is Manhattan distance ignoring obstacles; ties go to the lower index in the layout's
//!   list (tiles and holes keep their index for the whole episode; vanished ones are skipped).
//!
//! Invariants: no two of {tile, hole, agent, wall/obstacle} share a cell; the number of tiles left
//! equals the number of holes left (each drop removes one of each).
//!
//! [`Heading`] and [`Relative`] live in `direction.rs`, which the layouts use too; they are
//! re-exported here.

pub use crate::direction::{Heading, Relative};
use crate::layout::Layout;
use serde::{Deserialize, Serialize};

/// What a cell holds, as a judgment sees it. The discriminant is the judgment's branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Cell {
    Floor = 0,
    /// A wall, an inner obstacle, or outside the grid.
    Obstacle = 1,
    Tile = 2,
    Hole = 3,
    Agent = 4,
}

/// An agent's place and heading.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Agent {
    pub x: i32,
    pub y: i32,
    pub heading: Heading,
}

/// What a "move forward" did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Move {
    /// The agent stepped onto free floor.
    Moved,
    /// The agent pushed a tile one cell onto floor and followed it.
    Pushed,
    /// The agent pushed a tile into a hole: both vanished.
    Dropped,
    /// Nothing moved.
    Blocked,
}

/// The world during an episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    width: i32,
    height: i32,
    /// Walls and obstacles, row-major.
    blocked: Vec<bool>,
    /// Tile `i`'s cell, `None` once it dropped.
    tiles: Vec<Option<(i32, i32)>>,
    /// Hole `i`'s cell, `None` once filled.
    holes: Vec<Option<(i32, i32)>>,
    agents: Vec<Agent>,
    dropped: u32,
}

/// Manhattan distance.
pub fn manhattan(a: (i32, i32), b: (i32, i32)) -> u32 {
    a.0.abs_diff(b.0) + a.1.abs_diff(b.1)
}

impl Grid {
    /// The starting world of a (validated) layout.
    pub fn new(layout: &Layout) -> Grid {
        let (width, height) = (layout.width(), layout.height());
        let mut blocked = vec![false; (width * height) as usize];
        for y in 0..height {
            for x in 0..width {
                if x == 0 || y == 0 || x == width - 1 || y == height - 1 {
                    blocked[(y * width + x) as usize] = true;
                }
            }
        }
        for &[x, y] in layout.obstacles() {
            blocked[(y * width + x) as usize] = true;
        }
        Grid {
            width,
            height,
            blocked,
            tiles: layout.tiles().iter().map(|&[x, y]| Some((x, y))).collect(),
            holes: layout.holes().iter().map(|&[x, y]| Some((x, y))).collect(),
            agents: layout
                .agents()
                .iter()
                .map(|a| Agent {
                    x: a.x,
                    y: a.y,
                    heading: a.heading,
                })
                .collect(),
            dropped: 0,
        }
    }

    pub fn width(&self) -> i32 {
        self.width
    }

    pub fn height(&self) -> i32 {
        self.height
    }

    pub fn agents(&self) -> &[Agent] {
        &self.agents
    }

    /// Tile `i`'s cell, `None` once dropped.
    pub fn tiles(&self) -> &[Option<(i32, i32)>] {
        &self.tiles
    }

    /// Hole `i`'s cell, `None` once filled.
    pub fn holes(&self) -> &[Option<(i32, i32)>] {
        &self.holes
    }

    /// Tiles dropped into holes so far.
    pub fn dropped(&self) -> u32 {
        self.dropped
    }

    /// Tiles not yet dropped.
    pub fn tiles_left(&self) -> usize {
        self.tiles.iter().flatten().count()
    }

    /// Sets an agent's heading (for hand-built test positions).
    pub fn set_heading(&mut self, agent: usize, heading: Heading) {
        self.agents[agent].heading = heading;
    }

    /// What `(x, y)` holds.
    pub fn cell(&self, x: i32, y: i32) -> Cell {
        if x < 0 || y < 0 || x >= self.width || y >= self.height {
            return Cell::Obstacle;
        }
        if self.blocked[(y * self.width + x) as usize] {
            Cell::Obstacle
        } else if self.tiles.contains(&Some((x, y))) {
            Cell::Tile
        } else if self.holes.contains(&Some((x, y))) {
            Cell::Hole
        } else if self.agents.iter().any(|a| (a.x, a.y) == (x, y)) {
            Cell::Agent
        } else {
            Cell::Floor
        }
    }

    /// What is in the cell next to `agent` on its `side` (`Nothing` is read as forward).
    pub fn look(&self, agent: usize, side: Relative) -> Cell {
        let a = self.agents[agent];
        let (dx, dy) = a.heading.turn(side).offset();
        self.cell(a.x + dx, a.y + dy)
    }

    /// The direction of the offset `(dx, dy)` relative to `heading` (rule in the module doc).
    pub fn relative(heading: Heading, (dx, dy): (i32, i32)) -> Relative {
        let (fx, fy) = heading.offset();
        let (rx, ry) = heading.right().offset();
        let forward = dx * fx + dy * fy;
        let side = dx * rx + dy * ry;
        if forward == 0 && side == 0 {
            Relative::Nothing
        } else if forward.abs() >= side.abs() {
            if forward > 0 {
                Relative::Forward
            } else {
                Relative::Backward
            }
        } else if side > 0 {
            Relative::Right
        } else {
            Relative::Left
        }
    }

    /// Where `target` lies relative to `agent`'s position and heading.
    pub fn direction_to(&self, agent: usize, target: Option<(i32, i32)>) -> Relative {
        let a = self.agents[agent];
        match target {
            None => Relative::Nothing,
            Some((x, y)) => Grid::relative(a.heading, (x - a.x, y - a.y)),
        }
    }

    /// The `rank`-th nearest (0 = nearest) remaining cell of `cells` from `from`; ties by index.
    fn ranked(cells: &[Option<(i32, i32)>], from: (i32, i32), rank: usize) -> Option<(i32, i32)> {
        let mut order: Vec<(u32, usize, (i32, i32))> = cells
            .iter()
            .enumerate()
            .filter_map(|(i, c)| c.map(|c| (manhattan(from, c), i, c)))
            .collect();
        order.sort_unstable();
        order.get(rank).map(|&(_, _, c)| c)
    }

    /// The cell of the tile nearest to `agent` (`rank` 1: the second nearest).
    pub fn nearest_tile(&self, agent: usize, rank: usize) -> Option<(i32, i32)> {
        let a = self.agents[agent];
        Grid::ranked(&self.tiles, (a.x, a.y), rank)
    }

    /// The cell of the hole nearest to `from`.
    pub fn nearest_hole_from(&self, from: (i32, i32)) -> Option<(i32, i32)> {
        Grid::ranked(&self.holes, from, 0)
    }

    /// Sum over the remaining tiles of the Manhattan distance to the nearest remaining hole
    /// (dropped tiles count 0; with no tile left the sum is 0).
    pub fn tile_hole_distance(&self) -> u32 {
        self.tiles
            .iter()
            .flatten()
            .map(|&t| self.nearest_hole_from(t).map_or(0, |h| manhattan(t, h)))
            .sum()
    }

    /// Moves `agent` one cell forward, pushing a tile if there is one (rules in the module doc).
    pub fn forward(&mut self, agent: usize) -> Move {
        let a = self.agents[agent];
        let (dx, dy) = a.heading.offset();
        let ahead = (a.x + dx, a.y + dy);
        match self.cell(ahead.0, ahead.1) {
            Cell::Floor => {
                self.agents[agent].x = ahead.0;
                self.agents[agent].y = ahead.1;
                Move::Moved
            }
            Cell::Tile => {
                let beyond = (ahead.0 + dx, ahead.1 + dy);
                let tile = self
                    .tiles
                    .iter()
                    .position(|&t| t == Some(ahead))
                    .expect("a tile cell holds a tile");
                let outcome = match self.cell(beyond.0, beyond.1) {
                    Cell::Floor => {
                        self.tiles[tile] = Some(beyond);
                        Move::Pushed
                    }
                    Cell::Hole => {
                        let hole = self
                            .holes
                            .iter()
                            .position(|&h| h == Some(beyond))
                            .expect("a hole cell holds a hole");
                        self.tiles[tile] = None;
                        self.holes[hole] = None;
                        self.dropped += 1;
                        Move::Dropped
                    }
                    _ => return Move::Blocked,
                };
                self.agents[agent].x = ahead.0;
                self.agents[agent].y = ahead.1;
                outcome
            }
            Cell::Obstacle | Cell::Hole | Cell::Agent => Move::Blocked,
        }
    }

    pub fn turn_left(&mut self, agent: usize) {
        let a = &mut self.agents[agent];
        a.heading = a.heading.left();
    }

    pub fn turn_right(&mut self, agent: usize) {
        let a = &mut self.agents[agent];
        a.heading = a.heading.right();
    }

    /// The world as an ASCII map in the notation of [`Layout::from_map`].
    pub fn render(&self) -> String {
        let mut out = String::new();
        for y in 0..self.height {
            for x in 0..self.width {
                let c = match self.cell(x, y) {
                    Cell::Floor => '.',
                    Cell::Obstacle => '#',
                    Cell::Tile => 'T',
                    Cell::Hole => 'O',
                    Cell::Agent => {
                        let a = self.agents.iter().find(|a| (a.x, a.y) == (x, y));
                        match a.map(|a| a.heading) {
                            Some(Heading::North) => '^',
                            Some(Heading::East) => '>',
                            Some(Heading::South) => 'v',
                            _ => '<',
                        }
                    }
                };
                out.push(c);
            }
            out.push('\n');
        }
        out
    }
}
