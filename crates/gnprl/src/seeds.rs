//! The purposes of this crate's random streams (beside `gnp::seed::purpose`), so that two uses
//! of the same coordinates never share a stream. Every seed the crate derives names one of these
//! (or a `gnp` purpose) as its first coordinate.
//!
//! Invariant: the values never change — they are part of every committed result.

/// The tests of a trained program: `derive(run seed, [TEST])` seeds them (`gnp`'s purpose).
pub(crate) use gnp::seed::purpose::TEST;

/// The open-loop baseline of the paper's report: `derive(master seed, [OPEN_LOOP])`.
pub(crate) const OPEN_LOOP: u64 = 0x0e1;

/// Within one test episode: the simulator's noise (`derive(episode seed, [EPISODE_WORLD])`).
pub(crate) const EPISODE_WORLD: u64 = 0;

/// Within one test episode: the executor's choices, ε-greedy ties and exploration.
pub(crate) const EPISODE_CHOICES: u64 = 1;

/// The arenas of Simulation III that no training saw: `derive(master seed, [UNSEEN_ARENA, k])`
/// seeds the `k`th generated room.
pub(crate) const UNSEEN_ARENA: u64 = 0x5ee;

/// The bootstrap intervals of the report's CSV: `derive(master seed, [BOOTSTRAP, cell])`.
pub(crate) const BOOTSTRAP: u64 = 0xb007;
