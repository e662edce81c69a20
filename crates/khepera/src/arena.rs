//! Arenas: walls, round obstacles and a start pose, read from TOML and validated; the built-in arenas.
//!
//! # File format
//! ```toml
//! name = "square"                 # required, not empty
//! description = "..."             # optional
//! [start]                         # required: the robot's pose at the start of every episode
//! x = 0.1                         # metres
//! y = 0.1                         # metres
//! theta_deg = 0.0                 # degrees counter-clockwise from +x
//! [[walls]]                       # any number (walls and obstacles together at least one)
//! a = [0.0, 0.0]                  # one end of the wall's centre line, metres
//! b = [1.0, 0.0]                  # the other end
//! thickness = 0.01                # metres; the wall is every point within thickness/2 of a-b
//! [[obstacles]]                   # any number
//! center = [0.5, 0.5]             # metres
//! radius = 0.05                   # metres
//! ```
//! Unknown keys are errors. Walls and obstacles are numbered from 0 in file order; error messages
//! name them that way ("wall 3: zero length (a = b = [0.2, 0.5])").
//!
//! # Limits
//! Every coordinate (wall ends, obstacle centres, the start position) lies within
//! ±[`MAX_COORDINATE`] (1 km) of the origin, and every thickness and radius is at most that. Why:
//! the simulator resolves contacts to 1e-12 m, and near 1 km a coordinate's rounding step is
//! already 1.1e-13 m; much farther out, contact and sensing would be rounding noise. Within these
//! limits the culling grid stays bounded whatever the shapes (at most about a million cells and
//! 16 MB plus 512 bytes per shape of lists, see the `grid` module); a very wide arena only gets
//! coarser cells, which slows the simulation without changing it. Loading takes time proportional
//! to the shapes and the cells they cover, so an arena of thousands of walls loads in milliseconds.
//!
//! Invariants of an [`Arena`] (checked at construction, immutable afterwards): every number is
//! finite and within the limits above; every wall has positive length and thickness; every
//! obstacle a positive radius; there is at least one wall or obstacle; the robot disc at the start
//! pose overlaps nothing (touching is allowed); the culling grid matches the shapes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::geometry::{Shape, Vec2};
use crate::grid::{Grid, surface_box};
use crate::{BODY_RADIUS, Pose};

/// The largest magnitude of any coordinate in an arena, and the largest wall thickness or
/// obstacle radius, metres (the module doc says why).
pub const MAX_COORDINATE: f64 = 1000.0;

/// A straight wall: the points within `thickness / 2` of the segment `a`-`b` (metres).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// One end of the centre line, metres.
    pub a: [f64; 2],
    /// The other end of the centre line, metres.
    pub b: [f64; 2],
    /// Full thickness, metres.
    pub thickness: f64,
}

/// A round obstacle (a cylinder seen from above), metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre, metres.
    pub center: [f64; 2],
    /// Radius, metres.
    pub radius: f64,
}

/// The start pose as written in a file (angle in degrees).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StartFile {
    x: f64,
    y: f64,
    theta_deg: f64,
}

/// An arena file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArenaFile {
    name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    description: String,
    start: StartFile,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    walls: Vec<Wall>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    obstacles: Vec<Obstacle>,
}

/// Why an arena could not be built. Messages name the entry and the value.
#[derive(Debug, thiserror::Error)]
pub enum ArenaError {
    /// Not TOML, a missing or unknown key, or a value of the wrong type (the message has the line).
    #[error("invalid arena file: {0}")]
    Toml(#[from] toml::de::Error),
    /// The arena file could not be read.
    #[error("cannot read arena file {}: {source}", path.display())]
    Io {
        /// The path as given.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A spec that names neither a built-in arena nor an existing file (see
    /// [`Arena::by_name_or_path`]).
    #[error(
        "arena \"{spec}\": not a built-in arena ({}) and no file of that name",
        Arena::builtin_names().join(", ")
    )]
    NotFound {
        /// The name or path as given.
        spec: String,
    },
    /// `name` is empty.
    #[error("arena name must not be empty")]
    EmptyName,
    /// A number that is NaN or infinite.
    #[error("{entry}: {field} is not finite ({value:?})")]
    NotFinite {
        /// "wall 0", "obstacle 2" or "start".
        entry: String,
        /// `a[1]`, `thickness`, `theta_deg`, ...
        field: String,
        /// The value.
        value: f64,
    },
    /// A coordinate beyond ±[`MAX_COORDINATE`].
    #[error("{entry}: {field} = {value:?} m lies beyond the arena limit of ±{MAX_COORDINATE} m")]
    TooFar {
        /// "wall 0", "obstacle 2" or "start".
        entry: String,
        /// `a[1]`, `center[0]`, `x`, ...
        field: String,
        /// The value.
        value: f64,
    },
    /// A wall thickness or an obstacle radius above [`MAX_COORDINATE`].
    #[error("{entry}: {field} = {value:?} m exceeds the arena limit of {MAX_COORDINATE} m")]
    TooLarge {
        /// "wall 0" or "obstacle 2".
        entry: String,
        /// `thickness` or `radius`.
        field: String,
        /// The value.
        value: f64,
    },
    /// An option of the random-arena generator out of its range.
    #[error("generator option {field} = {value}: {expected}")]
    GenerateOption {
        /// `size`, `min_gap`, `inner_walls` or `obstacles`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        expected: String,
    },
    /// A wall whose two ends coincide.
    #[error("wall {index}: zero length (a = b = {point:?})")]
    ZeroLengthWall {
        /// Wall number in file order.
        index: usize,
        /// The common end point.
        point: [f64; 2],
    },
    /// A wall thickness <= 0.
    #[error("wall {index}: thickness must be > 0, got {value}")]
    Thickness {
        /// Wall number in file order.
        index: usize,
        /// The thickness.
        value: f64,
    },
    /// An obstacle radius <= 0.
    #[error("obstacle {index}: radius must be > 0, got {value}")]
    Radius {
        /// Obstacle number in file order.
        index: usize,
        /// The radius.
        value: f64,
    },
    /// Neither walls nor obstacles.
    #[error("arena has no walls or obstacles")]
    Empty,
    /// The robot disc at the start pose overlaps a wall or an obstacle.
    #[error(
        "start pose overlaps {entry} (distance {distance:.3} m < {BODY_RADIUS} m + {what} {extra} m)"
    )]
    StartOverlaps {
        /// "wall 2" or "obstacle 0".
        entry: String,
        /// Distance from the robot centre to the wall's centre line or the obstacle's centre, m.
        distance: f64,
        /// "half thickness" or "radius".
        what: &'static str,
        /// Half the wall thickness or the obstacle radius, m.
        extra: f64,
    },
}

/// A validated arena with its culling grid. Immutable; cheap to share by reference across threads.
#[derive(Clone, Debug)]
pub struct Arena {
    file: ArenaFile,
    start: Pose,
    /// Walls first (index = wall number), then obstacles.
    shapes: Vec<Shape>,
    grid: Grid,
    bounds: ([f64; 2], [f64; 2]),
}

impl PartialEq for Arena {
    /// Equal when the data are (the start pose, the shapes and the grid follow from them).
    fn eq(&self, other: &Arena) -> bool {
        self.file == other.file
    }
}

const BUILTINS: [(&str, &str); 3] = [
    ("default", include_str!("../arenas/default.toml")),
    ("square", include_str!("../arenas/square.toml")),
    ("maze", include_str!("../arenas/maze.toml")),
];

const BUILTIN_NAMES: [&str; 3] = [BUILTINS[0].0, BUILTINS[1].0, BUILTINS[2].0];

impl Arena {
    /// Parses and validates an arena file (format in the module doc).
    pub fn from_toml_str(text: &str) -> Result<Arena, ArenaError> {
        Arena::build(toml::from_str(text)?)
    }

    /// An arena from its parts, validated like a file's. The start heading is kept in degrees, as
    /// in a file, so [`Arena::start`] may differ from `start.theta` by a rounding error.
    pub fn new(
        name: &str,
        description: &str,
        start: Pose,
        walls: &[Wall],
        obstacles: &[Obstacle],
    ) -> Result<Arena, ArenaError> {
        let file = ArenaFile {
            name: name.to_string(),
            description: description.to_string(),
            start: StartFile {
                x: start.x,
                y: start.y,
                theta_deg: start.theta.to_degrees(),
            },
            walls: walls.to_vec(),
            obstacles: obstacles.to_vec(),
        };
        Arena::build(file)
    }

    /// An arena from its parts with the start heading in degrees, exactly as a file holds it
    /// (the generators use it so that their files show round angles).
    pub(crate) fn from_parts(
        name: String,
        description: String,
        start: [f64; 3],
        walls: Vec<Wall>,
        obstacles: Vec<Obstacle>,
    ) -> Result<Arena, ArenaError> {
        Arena::build(ArenaFile {
            name,
            description,
            start: StartFile {
                x: start[0],
                y: start[1],
                theta_deg: start[2],
            },
            walls,
            obstacles,
        })
    }

    /// Reads and validates an arena file.
    pub fn load(path: &Path) -> Result<Arena, ArenaError> {
        let text = std::fs::read_to_string(path).map_err(|source| ArenaError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Arena::from_toml_str(&text)
    }

    /// A built-in arena by name if `spec` is one of [`Arena::builtin_names`], else the file at path `spec`.
    ///
    /// A `spec` that is neither (nothing exists at that path) is
    /// [`ArenaError::NotFound`]; a file that exists but cannot be read is [`ArenaError::Io`].
    pub fn by_name_or_path(spec: &str) -> Result<Arena, ArenaError> {
        match Arena::builtin(spec) {
            Some(arena) => Ok(arena),
            None => Arena::load(Path::new(spec)).map_err(|e| match e {
                ArenaError::Io { source, .. } if is_missing(&source) => ArenaError::NotFound {
                    spec: spec.to_string(),
                },
                e => e,
            }),
        }
    }

    /// A built-in arena: `"default"`, `"square"` or `"maze"` (files in `crates/khepera/arenas/`).
    pub fn builtin(name: &str) -> Option<Arena> {
        let (_, text) = BUILTINS.iter().find(|(n, _)| *n == name)?;
        Some(
            Arena::from_toml_str(text)
                .unwrap_or_else(|e| panic!("built-in arena {name:?} is invalid: {e}")),
        )
    }

    /// The names [`Arena::builtin`] accepts.
    pub fn builtin_names() -> &'static [&'static str] {
        &BUILTIN_NAMES
    }

    /// The TOML text of this arena; [`Arena::from_toml_str`] reads it back to an equal arena.
    pub fn to_toml_string(&self) -> String {
        // Serialising plain data with finite numbers cannot fail.
        toml::to_string(&self.file).expect("arena serialises to TOML")
    }

    /// The arena's name.
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// The arena's description (may be empty).
    pub fn description(&self) -> &str {
        &self.file.description
    }

    /// The robot's pose at the start of an episode.
    pub fn start(&self) -> Pose {
        self.start
    }

    /// The walls, in file order.
    pub fn walls(&self) -> &[Wall] {
        &self.file.walls
    }

    /// The round obstacles, in file order.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.file.obstacles
    }

    /// `(min, max)` corners of the box holding every wall, obstacle and the robot at its start, metres.
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        self.bounds
    }

    /// The same arena with another start pose, validated like a file's (used to place the robot
    /// anywhere, e.g. to print the readings at a pose). The heading is kept in degrees, as in
    /// [`Arena::new`].
    pub fn with_start(&self, pose: Pose) -> Result<Arena, ArenaError> {
        let mut file = self.file.clone();
        file.start = StartFile {
            x: pose.x,
            y: pose.y,
            theta_deg: pose.theta.to_degrees(),
        };
        Arena::build(file)
    }

    /// The shapes, walls first then obstacles.
    pub(crate) fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    pub(crate) fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Validates `file` (see the module invariants) and builds the shapes and the grid. The start
    /// pose is derived from the file's fields alone, so that TOML round trips are exact.
    fn build(file: ArenaFile) -> Result<Arena, ArenaError> {
        let start = Pose {
            x: file.start.x,
            y: file.start.y,
            theta: file.start.theta_deg.to_radians(),
        };
        if file.name.trim().is_empty() {
            return Err(ArenaError::EmptyName);
        }
        let mut shapes = Vec::with_capacity(file.walls.len() + file.obstacles.len());
        for (index, w) in file.walls.iter().enumerate() {
            let entry = || format!("wall {index}");
            coordinate(&entry, "a[0]", w.a[0])?;
            coordinate(&entry, "a[1]", w.a[1])?;
            coordinate(&entry, "b[0]", w.b[0])?;
            coordinate(&entry, "b[1]", w.b[1])?;
            finite(&entry, "thickness", w.thickness)?;
            if w.thickness <= 0.0 {
                return Err(ArenaError::Thickness {
                    index,
                    value: w.thickness,
                });
            }
            size(&entry, "thickness", w.thickness)?;
            if w.a == w.b {
                return Err(ArenaError::ZeroLengthWall { index, point: w.a });
            }
            shapes.push(Shape::capsule(
                Vec2::from_array(w.a),
                Vec2::from_array(w.b),
                w.thickness / 2.0,
            ));
        }
        for (index, o) in file.obstacles.iter().enumerate() {
            let entry = || format!("obstacle {index}");
            coordinate(&entry, "center[0]", o.center[0])?;
            coordinate(&entry, "center[1]", o.center[1])?;
            finite(&entry, "radius", o.radius)?;
            if o.radius <= 0.0 {
                return Err(ArenaError::Radius {
                    index,
                    value: o.radius,
                });
            }
            size(&entry, "radius", o.radius)?;
            shapes.push(Shape::disc(Vec2::from_array(o.center), o.radius));
        }
        if shapes.is_empty() {
            return Err(ArenaError::Empty);
        }
        let entry = || "start".to_string();
        coordinate(&entry, "x", start.x)?;
        coordinate(&entry, "y", start.y)?;
        finite(&entry, "theta_deg", file.start.theta_deg)?;
        let p = Vec2::new(start.x, start.y);
        let n_walls = file.walls.len();
        for (k, shape) in shapes.iter().enumerate() {
            let distance = shape.core_distance(p);
            if distance < BODY_RADIUS + shape.radius {
                let (entry, what) = if k < n_walls {
                    (format!("wall {k}"), "half thickness")
                } else {
                    (format!("obstacle {}", k - n_walls), "radius")
                };
                return Err(ArenaError::StartOverlaps {
                    entry,
                    distance,
                    what,
                    extra: shape.radius,
                });
            }
        }
        let (lo, hi) = surface_box(&shapes);
        let grid = Grid::build(&shapes, lo, hi);
        let bounds = (
            [lo.x.min(p.x - BODY_RADIUS), lo.y.min(p.y - BODY_RADIUS)],
            [hi.x.max(p.x + BODY_RADIUS), hi.y.max(p.y + BODY_RADIUS)],
        );
        Ok(Arena {
            file,
            start,
            shapes,
            grid,
            bounds,
        })
    }

    /// A one-line summary: name, counts, the longest grid-cell list and the bounds (for logs).
    pub fn summary(&self) -> String {
        let (lo, hi) = self.bounds;
        let mut s = String::new();
        let _ = write!(
            s,
            "arena {:?}: {} walls, {} obstacles, at most {} per grid cell of {:.3} m, bounds [{:.3}, {:.3}]..[{:.3}, {:.3}] m",
            self.name(),
            self.walls().len(),
            self.obstacles().len(),
            self.grid.max_list_len(),
            self.grid.cell_size(),
            lo[0],
            lo[1],
            hi[0],
            hi[1]
        );
        s
    }
}

/// Whether a read failed because no file exists at the path (nothing there, or a part of the path
/// that is not a directory), rather than because an existing file could not be read.
fn is_missing(error: &std::io::Error) -> bool {
    matches!(
        error.kind(),
        std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
    )
}

/// A finite coordinate within ±[`MAX_COORDINATE`].
fn coordinate(entry: &dyn Fn() -> String, field: &str, value: f64) -> Result<(), ArenaError> {
    finite(entry, field, value)?;
    if value.abs() <= MAX_COORDINATE {
        Ok(())
    } else {
        Err(ArenaError::TooFar {
            entry: entry(),
            field: field.to_string(),
            value,
        })
    }
}

/// A (finite, positive) thickness or radius of at most [`MAX_COORDINATE`].
fn size(entry: &dyn Fn() -> String, field: &str, value: f64) -> Result<(), ArenaError> {
    if value <= MAX_COORDINATE {
        Ok(())
    } else {
        Err(ArenaError::TooLarge {
            entry: entry(),
            field: field.to_string(),
            value,
        })
    }
}

fn finite(entry: &dyn Fn() -> String, field: &str, value: f64) -> Result<(), ArenaError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ArenaError::NotFinite {
            entry: entry(),
            field: field.to_string(),
            value,
        })
    }
}
