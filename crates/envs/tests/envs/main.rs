//! The crate's integration tests, in one binary (one link on a 2-core machine): `api` (the
//! trait, spaces, errors, the time limit), `gymnasium` (Gymnasium's recorded trajectories
//! replayed bit for bit), `seeding` (numpy's SeedSequence, PCG64 and Generator draws), and
//! `common` (the reference fixture's reader).

mod api;
mod common;
mod gymnasium;
mod seeding;
