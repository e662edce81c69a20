//! [`GenerateOptions`], what a random room asks for, with their limits and their validation;
//! and the two quantities of an options value that both the outline and the room are built on:
//! the room's width in millimetres (`size_mm`) and the smallest outline cell (`outline_cell_mm`).
//!
//! `outline.rs` cuts its lattice with these; `room.rs` validates the options before any draw.
//! Nothing here draws a random number.
//!
//! # Invariants
//! - [`GenerateOptions::validate`] checks every option before [`generate`](super::generate)
//!   makes a draw; the error names the first one out of range and its value.
//! - Options that pass leave room for at least two outline cells a side: `size_mm(size)` is at
//!   least `2 * outline_cell_mm(min_gap)`.
//! - `outline_cell_mm(min_gap)` is at least `OUTLINE_CELL_MM` (0.2 m) and leaves `min_gap`
//!   between the walls of a slot one cell wide.

use serde::{Deserialize, Serialize};

use crate::BODY_RADIUS;
use crate::arena::ArenaError;

use super::{THICKNESS_MM, metres};

/// The most inner walls, and the most obstacles, [`generate`](super::generate) accepts: placement
/// tries each against all shapes placed before, so the time grows with the square of the counts.
pub const MAX_CLUTTER: usize = 256;

/// The smallest and largest room [`generate`](super::generate) builds, metres across.
pub const GENERATED_SIZE: (f64, f64) = (0.5, 100.0);

/// The range of [`GenerateOptions::min_gap`], metres: just over the robot's diameter, and a
/// gap beyond which hardly anything fits into a room.
pub const MIN_GAP_RANGE: (f64, f64) = (0.06, 0.5);

/// The smallest cell of a random room's outline lattice, millimetres: a slot one cell wide is at
/// least as wide as the built-in maze's corridors.
const OUTLINE_CELL_MM: i64 = 200;

/// What [`generate`](super::generate) builds. The defaults give rooms like the default arena:
/// about 1 m across, four inner walls, three round obstacles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GenerateOptions {
    /// Width of the square the room is cut from, metres, in [`GENERATED_SIZE`] (default 1).
    pub size: f64,
    /// Inner walls to place, at most [`MAX_CLUTTER`] (default 4): spurs reaching in from the
    /// outer wall, free-standing walls (straight or at 45°) and L shapes (two walls each).
    pub inner_walls: usize,
    /// Round obstacles to place (radius 3 to 6 cm), at most [`MAX_CLUTTER`] (default 3).
    pub obstacles: usize,
    /// The narrowest gap between two shapes that do not touch, i.e. the narrowest corridor,
    /// metres, in [`MIN_GAP_RANGE`] (default 0.12, about twice the robot's diameter).
    pub min_gap: f64,
}

impl Default for GenerateOptions {
    fn default() -> GenerateOptions {
        GenerateOptions {
            size: 1.0,
            inner_walls: 4,
            obstacles: 3,
            min_gap: 0.12,
        }
    }
}

impl GenerateOptions {
    /// Checks every option; the error names the first one out of range and its value.
    pub fn validate(&self) -> Result<(), ArenaError> {
        let bad = |field, value: f64, expected: String| {
            Err(ArenaError::GenerateOption {
                field,
                value,
                expected,
            })
        };
        let (lo, hi) = GENERATED_SIZE;
        if !(self.size >= lo && self.size <= hi) {
            return bad(
                "size",
                self.size,
                format!("must be between {lo} and {hi} m"),
            );
        }
        let (lo, hi) = MIN_GAP_RANGE;
        if !(self.min_gap >= lo && self.min_gap <= hi) {
            return bad(
                "min_gap",
                self.min_gap,
                format!(
                    "must be between {lo} and {hi} m (wider than the robot's {} m diameter)",
                    2.0 * BODY_RADIUS
                ),
            );
        }
        let cell = outline_cell_mm(self.min_gap);
        if size_mm(self.size) < 2 * cell {
            return bad(
                "size",
                self.size,
                format!(
                    "must be at least {} m for min_gap = {} m (two outline cells of {} m)",
                    metres(2 * cell),
                    self.min_gap,
                    metres(cell)
                ),
            );
        }
        for (field, value) in [
            ("inner_walls", self.inner_walls),
            ("obstacles", self.obstacles),
        ] {
            if value > MAX_CLUTTER {
                return bad(
                    field,
                    value as f64,
                    format!("must be at most {MAX_CLUTTER}"),
                );
            }
        }
        Ok(())
    }
}

/// The room's width in whole millimetres.
pub(super) fn size_mm(size: f64) -> i64 {
    (size * 1000.0).round() as i64
}

/// The smallest outline cell for `min_gap`, millimetres: a slot one cell wide between walls
/// 1 cm thick must leave `min_gap`.
pub(super) fn outline_cell_mm(min_gap: f64) -> i64 {
    OUTLINE_CELL_MM.max(((min_gap * 1000.0).ceil() as i64) + THICKNESS_MM)
}
