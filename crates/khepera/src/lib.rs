//! A fast, deterministic 2D kinematic simulator of a Khepera I robot, in place of WEBOTS.
//!
//! # Where to start
//! - [`Arena::by_name_or_path`]: a built-in arena ([`Arena::builtin_names`]) or an arena file;
//!   [`generate`] and [`maze_room`] build one from a seed.
//! - [`SimConfig`]: its `Default` is WEBOTS' values; a config read from a file goes through
//!   [`SimConfig::validate`].
//! - [`World::new`]: a robot at the arena's start. Each control period: [`World::set_wheel_speeds`],
//!   [`World::step`], then [`World::readings`] (or [`World::reading`] of one sensor).
//! - [`World::set_faults`] with a [`SensorSet`]: sensors that fail from now on.
//! - [`World::pose`] and [`World::touching`]: where the robot is, whether it touches a shape.
//!
//! # Brief overview
//! - [`Arena`]: walls (segments with a thickness), round obstacles and a start pose, read from a
//!   TOML file and validated ([`arena`] documents the format and its limits); three are built in
//!   ([`Arena::builtin_names`]). Immutable, with a uniform grid for culling that loads in time
//!   proportional to the shapes.
//! - [`World`]: one robot in one arena. Set wheel speeds, [`World::step`] one control period,
//!   read the eight IR sensors ([`World::readings`]; faulty sensors read 0, the true readings stay
//!   available). Cheap to create, `Send`, allocation-free in `step` and the readings.
//! - [`SimConfig`]: control period, sub-steps, sensor range and noise, with units and defaults.
//! - [`SensorSet`]: a set of sensor indices, e.g. the faulty ones.
//! - [`maze_room`] and [`generate`]: arenas built from a seed, mazes of any size for benchmarks
//!   and random rooms ([`GenerateOptions`]) to test controllers in rooms they never saw.
//!
//! The numbers are those of WEBOTS' Khepera1 model (docs/MODEL.md, "The simulator"): metres, seconds, radians (degrees
//! only in files and tables), robot frame x forward, y left.
//!
//! # What this crate never does
//! It knows nothing of controllers, programs or rewards: it moves a disc and casts rays. A run is a
//! pure function of (arena, config, noise seed, the sequence of wheel speeds and fault sets): there
//! is no global or thread-local state, and sensor noise is counter-based (a function of the seed, the
//! step counter and the sensor index), so reading sensors in another order or skipping some does not
//! change any value.
//!
//! # Module map
//! - `geometry`: vectors, capsules (a wall is a capsule, an obstacle a zero-length one), ray casts.
//! - `kinematics`: [`Pose`] and the exact arc motion of the differential drive.
//! - `sensors`: sensor mounts, the response curve, [`SensorSet`].
//! - `noise`: the counter-based Gaussian; `ziggurat` holds its tables.
//! - `grid`: the culling grid.
//! - `arena`: the file format, validation, limits and the built-in arenas.
//! - `generate`: [`maze_room`] and [`generate`], deterministic per seed.
//! - `config`: [`SimConfig`].
//! - `world`: [`World`], collisions and lazy sensing.
//!
//! Beside the library: `arenas/*.toml` (the built-in arenas), `tests/sim.rs` (one test binary),
//! `benches/sim.rs` (steps per second, `cargo bench -p khepera`), `benches/arenas.rs` (load
//! time and steps per second in mazes of 10 to 10,000 walls), `examples/open_loop.rs` (the best
//! constant-speed controller of an arena against a reactive wall follower, the check that an
//! arena needs sensing: `cargo run --release -p khepera --example open_loop -- default`) and
//! `examples/arena_load.rs` (load times and steps per second of arenas with thousands of walls).

pub mod arena;
mod config;
mod generate;
mod geometry;
mod grid;
mod kinematics;
mod noise;
mod sensors;
mod world;
mod ziggurat;

pub use arena::{Arena, ArenaError, MAX_COORDINATE, Obstacle, Wall};
pub use config::{SimConfig, SimConfigError};
pub use generate::{
    GENERATED_SIZE, GenerateOptions, MAX_CLUTTER, MAX_MAZE_WALLS, MAZE_CELL, MIN_GAP_RANGE,
    generate, maze_room,
};
pub use grid::GRID_REACH;
pub use kinematics::{Pose, body_speeds, normalize_angle};
pub use sensors::{SENSOR_MOUNTS, SensorIndexError, SensorMount, SensorSet, SensorSetParseError};
pub use world::{SensorRay, TOUCH_TOLERANCE, World};

/// Number of IR sensors.
pub const SENSOR_COUNT: usize = 8;
/// Largest sensor reading (an obstacle at the ray origin).
pub const MAX_READING: u16 = 1023;
/// Radius of the robot's body disc, metres.
pub const BODY_RADIUS: f64 = 0.0285;
/// Radius of a wheel, metres.
pub const WHEEL_RADIUS: f64 = 0.0075;
/// Distance between the wheels, metres.
pub const AXLE_LENGTH: f64 = 0.052;
/// Largest wheel speed magnitude, speed units (1 unit = 1 rad/s of wheel rotation = 0.0075 m/s).
pub const MAX_WHEEL_SPEED: i32 = 10;
