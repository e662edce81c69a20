//! Generated arenas: mazes of any size for benchmarks ([`maze_room`]) and random rooms for testing
//! controllers in rooms they never saw ([`generate`]).
//!
//! # Determinism
//! Both are pure functions of their arguments. A counter-based generator (splitmix64, the mixer of
//! the sensor noise) makes every choice; every coordinate is a whole number of millimetres computed
//! in integers and divided by 1000 once (so files show `0.37`, not `0.37000000000000005`); start
//! headings are multiples of 22.5°; no step calls a transcendental function whose last bit could
//! differ between platforms. The same arguments give the same arena, byte for byte.
//!
//! # Invariants of a generated arena
//! - It passed [`Arena`](crate::Arena) validation (the generators return what validation
//!   returned).
//! - The outer wall is closed: consecutive outer walls share their ends, the last meets the first.
//! - Walls are 1 cm thick. Two shapes either touch by construction (an outer corner, a spur on the
//!   outer wall, the arms of an L) or leave a gap wider than the robot's diameter (0.057 m): for
//!   [`generate`] at least [`GenerateOptions::min_gap`], for [`maze_room`] its 0.19 m corridors.
//!   So the robot fits between any two shapes that do not touch, and its free space is
//!   connected: it can drive from the start to every wall.
//! - The robot at the start pose touches nothing, and the body swept 0.1 m straight ahead keeps at
//!   least 5 cm from every surface.
//!
//! # Files
//! - `mod.rs`: what both generators share: the counter-based random generator, the start
//!   headings and clearances, walls in millimetres.
//! - `maze.rs`: [`maze_room`].
//! - `options.rs`: [`GenerateOptions`] with their limits and validation, and the room's width and
//!   outline cell in millimetres that both `outline.rs` and `room.rs` use.
//! - `room.rs`: [`generate`]: the start, then the clutter placed piece by piece.
//! - `outline.rs`: a random room's outer wall, a rectilinear polygon on a lattice of cells, and
//!   the random positions drawn in it.

use crate::arena::Wall;
use crate::noise::{GAMMA, mix64};

mod maze;
mod options;
mod outline;
mod room;

pub use maze::{MAX_MAZE_WALLS, MAZE_CELL, maze_room};
pub use options::{GENERATED_SIZE, GenerateOptions, MAX_CLUTTER, MIN_GAP_RANGE};
pub use room::generate;

/// Wall thickness of every generated wall, millimetres.
const THICKNESS_MM: i64 = 10;
/// How far ahead of the start the body's sweep is kept clear, metres.
const START_AHEAD: f64 = 0.1;
/// The smallest gap between the swept body at the start and any surface, metres.
const START_CLEARANCE: f64 = 0.05;
/// Separates the generators' random streams for one seed.
const MAZE_STREAM: u64 = 1;
const ROOM_STREAM: u64 = 2;

/// The sixteen start headings (multiples of 22.5°) as unit vectors, written out so that no
/// platform's sine and cosine are involved.
const HEADINGS: [(f64, f64); 16] = {
    const C1: f64 = 0.923_879_532_511_286_7; // cos 22.5°
    const S1: f64 = 0.382_683_432_365_089_8; // sin 22.5°
    const H: f64 = std::f64::consts::FRAC_1_SQRT_2;
    [
        (1.0, 0.0),
        (C1, S1),
        (H, H),
        (S1, C1),
        (0.0, 1.0),
        (-S1, C1),
        (-H, H),
        (-C1, S1),
        (-1.0, 0.0),
        (-C1, -S1),
        (-H, -H),
        (-S1, -C1),
        (0.0, -1.0),
        (S1, -C1),
        (H, -H),
        (C1, -S1),
    ]
};

/// splitmix64 as a sequential generator: a counter stepped by the golden-ratio increment, mixed.
struct Rng {
    state: u64,
}

impl Rng {
    fn new(seed: u64, stream: u64) -> Rng {
        Rng {
            state: mix64(seed ^ stream.wrapping_mul(GAMMA)),
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GAMMA);
        mix64(self.state)
    }

    /// Uniform in `0..n` for `n > 0` (multiply-shift reduction; its bias, below `n / 2^64`, is
    /// invisible here).
    fn below(&mut self, n: u64) -> u64 {
        ((u128::from(self.next_u64()) * u128::from(n)) >> 64) as u64
    }

    /// Uniform in `lo..=hi` for `lo <= hi`.
    fn between(&mut self, lo: i64, hi: i64) -> i64 {
        lo + self.below((hi - lo) as u64 + 1) as i64
    }

    fn coin(&mut self) -> bool {
        self.next_u64() >> 63 == 1
    }
}

/// Millimetres to metres.
fn metres(mm: i64) -> f64 {
    mm as f64 / 1000.0
}

/// A generated wall between two points given in millimetres.
fn wall_mm(a: [i64; 2], b: [i64; 2]) -> Wall {
    Wall {
        a: [metres(a[0]), metres(a[1])],
        b: [metres(b[0]), metres(b[1])],
        thickness: metres(THICKNESS_MM),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_stay_in_range_and_streams_differ() {
        let mut rng = Rng::new(7, ROOM_STREAM);
        for n in [1, 2, 3, 10, 1000] {
            for _ in 0..200 {
                assert!(rng.below(n) < n);
            }
        }
        for _ in 0..200 {
            assert!((-3..=4).contains(&rng.between(-3, 4)));
        }
        let mut a = Rng::new(7, ROOM_STREAM);
        let mut b = Rng::new(7, MAZE_STREAM);
        assert_ne!(a.next_u64(), b.next_u64());
    }
}
