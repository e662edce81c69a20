//! Layouts: where walls, obstacles, tiles, holes and agents start, as TOML data files.
//!
//! A layout file (see `layouts/*.toml`) lists cells as `[x, y]` pairs, `x` the column
//! (`0..width`) and `y` the row (`0..height`), `y` growing to the south:
//!
//! ```toml
//! name = "open"
//! width = 12          # including the outer wall
//! height = 12
//! obstacles = [[4, 4], [7, 7]]
//! tiles = [[3, 3], [8, 3], [5, 8]]
//! holes = [[2, 9], [9, 9], [9, 2]]
//! agents = [{ x = 1, y = 1, heading = "east" }, { x = 10, y = 10, heading = "west" }, { x = 1, y = 10, heading = "north" }]
//! ```
//!
//! Invariant: a [`Layout`] value exists only after `Layout::validate` accepted it (its fields
//! are private): the grid is 3..=64 cells a side, the outer ring of cells is wall, every listed
//! cell lies inside the wall, no two entries share a cell, there are as many tiles as holes (at most
//! 16 each) and 1..=16 agents. Errors name the file and the entry at fault (`tiles[1]`).

use crate::direction::Heading;
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// A layout file or value that cannot become a grid. `entry` is the key at fault (`tiles[2]`,
/// `width`, or `toml` for a syntax error).
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("layout {origin}: {entry}: {message}")]
pub struct LayoutError {
    /// The file or the layout's name.
    pub origin: String,
    pub entry: String,
    pub message: String,
}

/// Where and how an agent starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentStart {
    pub x: i32,
    pub y: i32,
    pub heading: Heading,
}

/// The serialised form, validated into a [`Layout`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LayoutFile {
    name: String,
    width: i32,
    height: i32,
    #[serde(default)]
    obstacles: Vec<[i32; 2]>,
    tiles: Vec<[i32; 2]>,
    holes: Vec<[i32; 2]>,
    agents: Vec<AgentStart>,
}

/// A validated starting world (see the module doc for the invariants).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "LayoutFile", into = "LayoutFile")]
pub struct Layout {
    file: LayoutFile,
}

impl TryFrom<LayoutFile> for Layout {
    type Error = LayoutError;
    fn try_from(file: LayoutFile) -> Result<Self, LayoutError> {
        let origin = file.name.clone();
        Layout::validate(file, &origin)
    }
}

impl From<Layout> for LayoutFile {
    fn from(layout: Layout) -> Self {
        layout.file
    }
}

/// Largest side of a grid, in cells.
pub const MAX_SIDE: i32 = 64;
/// Most tiles (and holes) and most agents of a layout.
pub const MAX_ITEMS: usize = 16;

/// The names of the fixed layouts shipped in `layouts/`, in training order.
pub const FIXED_NAMES: [&str; 3] = ["open", "pillars", "corridors"];

const FIXED_TEXT: [&str; 3] = [
    include_str!("../layouts/open.toml"),
    include_str!("../layouts/pillars.toml"),
    include_str!("../layouts/corridors.toml"),
];

/// A deterministic stream for random layouts: SplitMix64 over a counter (no external RNG).
struct Stream {
    seed: u64,
    counter: u64,
}

impl Stream {
    fn below(&mut self, n: usize) -> usize {
        self.counter += 1;
        (gnp::seed::mix64(self.seed ^ gnp::seed::mix64(self.counter)) % n as u64) as usize
    }
}

impl Layout {
    #[allow(clippy::too_many_arguments)]
    /// A layout from its parts, validated.
    pub fn new(
        name: &str,
        width: i32,
        height: i32,
        obstacles: Vec<[i32; 2]>,
        tiles: Vec<[i32; 2]>,
        holes: Vec<[i32; 2]>,
        agents: Vec<AgentStart>,
    ) -> Result<Layout, LayoutError> {
        Layout::validate(
            LayoutFile {
                name: name.to_string(),
                width,
                height,
                obstacles,
                tiles,
                holes,
                agents,
            },
            name,
        )
    }

    /// Parses and validates a layout's TOML text; `origin` (e.g. the file name) prefixes errors.
    pub fn parse(text: &str, origin: &str) -> Result<Layout, LayoutError> {
        let file: LayoutFile = toml::from_str(text).map_err(|e| LayoutError {
            origin: origin.to_string(),
            entry: "toml".into(),
            message: e.to_string().trim_end().replace('\n', " "),
        })?;
        Layout::validate(file, origin)
    }

    /// Reads and validates a layout file.
    pub fn load(path: &Path) -> Result<Layout, LayoutError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| LayoutError {
            origin: origin.clone(),
            entry: "file".into(),
            message: e.to_string(),
        })?;
        Layout::parse(&text, &origin)
    }

    /// The fixed training layouts shipped with the crate (`layouts/*.toml`, compiled in), in the
    /// order of [`FIXED_NAMES`].
    pub fn fixed() -> Vec<Layout> {
        FIXED_TEXT
            .iter()
            .zip(FIXED_NAMES)
            .map(|(text, name)| {
                Layout::parse(text, &format!("layouts/{name}.toml"))
                    .expect("the shipped layouts are valid (tested)")
            })
            .collect()
    }

    /// A layout from an ASCII map, handy for hand-built worlds: `#` wall or obstacle, `.` floor,
    /// `T` tile, `O` hole, `^ > v <` an agent heading north/east/south/west. Rows are lines
    /// (leading and trailing blank lines and spaces are ignored); tiles, holes and agents are
    /// numbered in reading order.
    pub fn from_map(name: &str, map: &str) -> Result<Layout, LayoutError> {
        let rows: Vec<&str> = map
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        let error = |entry: String, message: String| LayoutError {
            origin: name.to_string(),
            entry,
            message,
        };
        let height = rows.len() as i32;
        let width = rows.first().map_or(0, |r| r.chars().count()) as i32;
        let (mut obstacles, mut tiles, mut holes, mut agents) = (vec![], vec![], vec![], vec![]);
        for (y, row) in rows.iter().enumerate() {
            let y = y as i32;
            if row.chars().count() as i32 != width {
                return Err(error(
                    format!("map row {y}"),
                    format!("{} cells, the first row has {width}", row.chars().count()),
                ));
            }
            let inner = |x: i32| x > 0 && y > 0 && x < width - 1 && y < height - 1;
            for (x, c) in row.chars().enumerate() {
                let x = x as i32;
                let heading = match c {
                    '^' => Some(Heading::North),
                    '>' => Some(Heading::East),
                    'v' => Some(Heading::South),
                    '<' => Some(Heading::West),
                    _ => None,
                };
                match (c, heading) {
                    (_, Some(heading)) => agents.push(AgentStart { x, y, heading }),
                    ('#', _) if inner(x) => obstacles.push([x, y]),
                    ('#', _) => {}
                    ('.', _) => {}
                    ('T', _) => tiles.push([x, y]),
                    ('O', _) => holes.push([x, y]),
                    _ => {
                        return Err(error(
                            format!("map ({x}, {y})"),
                            format!("unknown cell {c:?} (expected one of # . T O ^ > v <)"),
                        ));
                    }
                }
                if !inner(x) && c != '#' {
                    return Err(error(
                        format!("map ({x}, {y})"),
                        format!("{c:?} on the outer wall (the border must be '#')"),
                    ));
                }
            }
        }
        Layout::new(name, width, height, obstacles, tiles, holes, agents)
    }

    /// A random valid layout of `width` × `height` cells (walls included) with `obstacles`
    /// obstacle cells, 3 tiles, 3 holes and 3 agents, a pure function of the arguments. Every
    /// entry gets a distinct free inner cell; tiles never touch the outer wall (decision: a tile
    /// in a corner of the wall could never be moved, one against the wall only along it).
    pub fn random(
        seed: u64,
        width: i32,
        height: i32,
        obstacles: usize,
    ) -> Result<Layout, LayoutError> {
        let name = format!("random-{seed}");
        if !(5..=MAX_SIDE).contains(&width) || !(5..=MAX_SIDE).contains(&height) {
            return Err(LayoutError {
                origin: name,
                entry: "width, height".into(),
                message: format!(
                    "{width} × {height}: a random layout needs 5..={MAX_SIDE} cells a side"
                ),
            });
        }
        let inner: Vec<[i32; 2]> = (1..height - 1)
            .flat_map(|y| (1..width - 1).map(move |x| [x, y]))
            .collect();
        let away_from_wall =
            |c: &[i32; 2]| c[0] > 1 && c[1] > 1 && c[0] < width - 2 && c[1] < height - 2;
        let tile_cells = inner.iter().filter(|c| away_from_wall(c)).count();
        if tile_cells < 3 || obstacles + 9 > inner.len() {
            return Err(LayoutError {
                origin: name,
                entry: "obstacles".into(),
                message: format!(
                    "{obstacles} obstacles and 9 items do not fit into {} inner cells",
                    inner.len()
                ),
            });
        }
        let mut stream = Stream {
            seed: gnp::seed::derive(seed, &[crate::purpose::LAYOUT_TILES]),
            counter: 0,
        };
        let mut free = inner;
        let take = |free: &mut Vec<[i32; 2]>, stream: &mut Stream, tile: bool| {
            let candidates: Vec<usize> = (0..free.len())
                .filter(|&i| !tile || away_from_wall(&free[i]))
                .collect();
            let pick = candidates[stream.below(candidates.len())];
            free.swap_remove(pick)
        };
        // Tiles first, so that obstacles can never take every cell away from the wall.
        let tiles: Vec<[i32; 2]> = (0..3).map(|_| take(&mut free, &mut stream, true)).collect();
        let obstacle_cells: Vec<[i32; 2]> = (0..obstacles)
            .map(|_| take(&mut free, &mut stream, false))
            .collect();
        let holes: Vec<[i32; 2]> = (0..3)
            .map(|_| take(&mut free, &mut stream, false))
            .collect();
        let agents: Vec<AgentStart> = (0..3)
            .map(|_| {
                let [x, y] = take(&mut free, &mut stream, false);
                AgentStart {
                    x,
                    y,
                    heading: Heading::ALL[stream.below(4)],
                }
            })
            .collect();
        Layout::new(&name, width, height, obstacle_cells, tiles, holes, agents)
    }

    fn validate(file: LayoutFile, origin: &str) -> Result<Layout, LayoutError> {
        let error = |entry: &str, message: String| LayoutError {
            origin: origin.to_string(),
            entry: entry.to_string(),
            message,
        };
        for (key, side) in [("width", file.width), ("height", file.height)] {
            if !(3..=MAX_SIDE).contains(&side) {
                return Err(error(
                    key,
                    format!("{side}: expected 3..={MAX_SIDE} cells (the outer wall included)"),
                ));
            }
        }
        if file.tiles.len() != file.holes.len() {
            return Err(error(
                "holes",
                format!(
                    "{} holes for {} tiles: expected as many holes as tiles",
                    file.holes.len(),
                    file.tiles.len()
                ),
            ));
        }
        if file.tiles.len() > MAX_ITEMS {
            return Err(error(
                "tiles",
                format!("{} tiles: expected at most {MAX_ITEMS}", file.tiles.len()),
            ));
        }
        if file.agents.is_empty() || file.agents.len() > MAX_ITEMS {
            return Err(error(
                "agents",
                format!("{} agents: expected 1..={MAX_ITEMS}", file.agents.len()),
            ));
        }
        let mut owner: Vec<Option<String>> = vec![None; (file.width * file.height) as usize];
        let entries = file
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, c)| (format!("obstacles[{i}]"), *c))
            .chain(
                file.tiles
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (format!("tiles[{i}]"), *c)),
            )
            .chain(
                file.holes
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (format!("holes[{i}]"), *c)),
            )
            .chain(
                file.agents
                    .iter()
                    .enumerate()
                    .map(|(i, a)| (format!("agents[{i}]"), [a.x, a.y])),
            );
        for (entry, [x, y]) in entries {
            if x < 1 || y < 1 || x > file.width - 2 || y > file.height - 2 {
                return Err(error(
                    &entry,
                    format!(
                        "({x}, {y}) is not inside the outer wall (expected x in 1..={}, y in 1..={})",
                        file.width - 2,
                        file.height - 2
                    ),
                ));
            }
            let slot = &mut owner[(y * file.width + x) as usize];
            if let Some(other) = slot {
                return Err(error(
                    &entry,
                    format!("({x}, {y}) is already taken by {other}"),
                ));
            }
            *slot = Some(entry);
        }
        Ok(Layout { file })
    }

    pub fn name(&self) -> &str {
        &self.file.name
    }

    pub fn width(&self) -> i32 {
        self.file.width
    }

    pub fn height(&self) -> i32 {
        self.file.height
    }

    /// Obstacle cells inside the wall.
    pub fn obstacles(&self) -> &[[i32; 2]] {
        &self.file.obstacles
    }

    pub fn tiles(&self) -> &[[i32; 2]] {
        &self.file.tiles
    }

    pub fn holes(&self) -> &[[i32; 2]] {
        &self.file.holes
    }

    pub fn agents(&self) -> &[AgentStart] {
        &self.file.agents
    }

    /// The layout as TOML text that [`Layout::parse`] reads back to an equal layout.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.file).expect("a layout serialises")
    }
}
