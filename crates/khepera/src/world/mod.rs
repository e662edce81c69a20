//! [`World`]: one robot in one arena — motion with collisions, lazy culled sensing, faults.
//!
//! # Per step
//! [`World::step`] moves the robot for one control period. If no shape is within reach of the
//! step's motion (the arc length `|v| dt` is below a lower bound of the clearance to the nearest
//! surface), the whole period is one exact arc. Otherwise the period is cut into `substeps` exact
//! arcs (more if one would move the centre over 1 cm), and after each the
//! centre is pushed out of every overlapping shape along the contact normal to exactly the contact
//! distance (frictionless: the tangential part of the motion survives, so a robot driving into a wall
//! at an angle slides along it).
//!
//! # Sensing
//! Readings are computed on first request and cached until the next step or pose change. Rays and
//! collisions test only the shapes of the *near list*: copies of the shapes whose surface is within
//! `near_reach + NEAR_SLACK` of the point `near_at` where the list was collected (from the arena's
//! grid cell), where `near_reach = BODY_RADIUS + max(sensor_range, MIN_MOTION_REACH)` is what a
//! robot needs around its centre. The list therefore stays valid while the centre is within
//! `NEAR_SLACK` of `near_at`, i.e. for a few steps; it is collected again, into the same buffer, on
//! first use after the robot has moved farther.
//!
//! Rays test a shorter list still, the *seen list*: the near shapes whose surface is within
//! `sight` (the farthest point of any ray from the centre) of the current centre, collected on the
//! first reading of a step. A shape outside it cannot be hit before the sensor range, so leaving it
//! out changes no reading; when it is empty every reading is cached as 0 without casting a ray.
//! Both lists are buffers allocated once per world with room for the longest grid-cell list (every
//! shape when unculled), which no near list can exceed, so `step` and the readings never allocate.
//!
//! Bounds answer "can this reading reach t?" without a ray: [`World::true_readings_bound`] for all
//! eight at once (from the clearance), [`World::true_reading_bounds`] per sensor (from the
//! distance between each ray origin and the nearest surface line; cached for the pose and step,
//! and then also used by [`World::reading_below`]).
//!
//! # Invariants
//! - After `step`, the robot overlaps no shape: centre-to-core distance >= contact distance - 1e-12
//!   (provided it did not overlap before the step; a pose set inside a shape is pushed out).
//! - While `near_valid`, `near` holds every shape whose surface is within `near_reach + NEAR_SLACK`
//!   of `near_at`, and `nearest_surface` is the smallest surface distance from `near_at` (capped).
//! - While `seen_valid`, `seen` holds, in near-list order, every near shape whose surface is within
//!   `sight + SEEN_MARGIN` of the current centre.
//! - Noise is a function of `(noise_seed, steps, sensor)` only, so reading order never matters.
//! - While `bounds_valid`, `bounds[i]` is at least the true reading of sensor i at the current
//!   pose and step.
//!
//! # Files
//! - `mod.rs`: the constants, [`SensorRay`], the parameters and state of a [`World`], its
//!   construction and the plain accessors (arena, pose, wheel speeds, step counter, faults).
//! - `contact.rs`: [`World::step`], the arcs of a period and the push-out that ends in contact.
//! - `near.rs`: the near and seen lists and the surface distances they give.
//! - `sensing.rs`: the readings, their per-step cache and the ray casts.
//! - `bounds.rs`: the upper bounds of the readings, the per-sensor ones two sensors per
//!   `wide::f64x2`.

use crate::arena::Arena;
use crate::config::SimConfig;
use crate::geometry::{Shape, Vec2};
use crate::grid::GRID_REACH;
use crate::kinematics::{Motion, Pose, body_speeds};
use crate::noise::{MAX_ABS_NORMAL, seed_key, step_key_of_seed_key};
use crate::sensors::{SENSOR_MOUNTS, SensorSet};
use crate::{BODY_RADIUS, MAX_READING, MAX_WHEEL_SPEED, SENSOR_COUNT};

mod bounds;
mod contact;
mod near;
mod sensing;

/// The near list always reaches at least this far beyond the body (metres), so that it also covers
/// every shape the robot can touch within a step or two even when the sensor range is tiny.
const MIN_MOTION_REACH: f64 = 0.02;

/// How close (metres) the nearest surface must be to the body's edge for [`World::touching`]: far
/// above the rounding of a push-out (which lands within about 1e-16 m of contact), far below any
/// gap the robot can leave in a step.
pub const TOUCH_TOLERANCE: f64 = 1e-9;

/// How far (metres) the centre may move from where the near list was collected before the list is
/// collected again. `near_reach + NEAR_SLACK` must stay within the grid's reach for the default
/// sensor range (0.0285 + 0.05 + 0.015 <= 0.1); a longer range falls back to all shapes.
const NEAR_SLACK: f64 = 0.015;

/// Longest move of the centre in one sub-step, metres: far below the body's diameter, so that no
/// sub-step can carry the body across a shape (long control periods get more sub-steps).
const MAX_SUBSTEP_MOVE: f64 = 0.01;

/// Number of distinct turns per period: `right - left` ranges over `-20..=20`.
const TURNS: usize = 4 * MAX_WHEEL_SPEED as usize + 1;

/// Slack (metres) added to `sight` when collecting the seen list, far above the rounding of a ray
/// cast: a shape whose computed hit lies just inside the sensor range is always seen.
const SEEN_MARGIN: f64 = 1e-9;

/// One sensor's ray in the world frame, for pictures and diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorRay {
    /// Start of the ray, on the body edge, metres.
    pub origin: [f64; 2],
    /// Unit direction.
    pub direction: [f64; 2],
    /// Distance from the origin to the first hit if it is within the sensor range, metres.
    pub hit: Option<f64>,
}

impl SensorRay {
    /// The point `distance` metres along the ray (`ray.point_at(ray.hit.unwrap_or(range))` is
    /// where a picture ends it).
    pub fn point_at(&self, distance: f64) -> [f64; 2] {
        [
            self.origin[0] + self.direction[0] * distance,
            self.origin[1] + self.direction[1] * distance,
        ]
    }
}

/// Simulation parameters a world reads in its hot paths.
#[derive(Clone, Copy, Debug)]
struct Params {
    dt: f64,
    substeps: u32,
    noise: bool,
    range: f64,
    noise_at_range: f64,
    /// `1 / range`, for bounds only (a reading divides by the range).
    inverse_range: f64,
    /// The largest noise a draw can add to a reading, over `min(1 - g, 1/4)` at relative
    /// distance `g` (0 without noise): `MAX_ABS_NORMAL noise_at_range 1023`.
    noise_bound: f64,
    near_reach: f64,
    /// Farthest distance from the centre at which a ray starts, metres (the body radius, up to
    /// rounding).
    ray_start: f64,
    /// Farthest distance from the centre any ray reaches within the sensor range, metres.
    sight: f64,
    /// The near list must be taken from all shapes: `near_reach + NEAR_SLACK` exceeds the grid's
    /// reach.
    unculled: bool,
    /// Longest move per period (m) for which `substeps` sub-steps stay within `MAX_SUBSTEP_MOVE`.
    substeps_reach: f64,
    /// Cosine and sine of the turn over a whole period, by `right - left + 20`.
    turn_period: [(f64, f64); TURNS],
    /// The same over one sub-step.
    turn_substep: [(f64, f64); TURNS],
}

/// One robot in one arena. Cheap to create (two small allocations), `Send`, borrows the arena.
#[derive(Clone, Debug)]
pub struct World<'a> {
    arena: &'a Arena,
    params: Params,
    /// `seed_key(noise_seed)`: the half of the noise key that does not change with the step.
    seed_key: u64,
    motion: Motion,
    left: i32,
    right: i32,
    steps: u64,
    faults: SensorSet,
    /// Ray origin and direction of each sensor, robot frame.
    rays: [(Vec2, Vec2); SENSOR_COUNT],
    /// The rays' origins again as x and y arrays, which [`World::true_reading_bounds`] loads two
    /// sensors at a time.
    origin_x: [f64; SENSOR_COUNT],
    origin_y: [f64; SENSOR_COUNT],
    near: Vec<Shape>,
    near_valid: bool,
    near_at: Vec2,
    /// The near shapes a ray can hit at the current pose (see the module doc).
    seen: Vec<Shape>,
    seen_valid: bool,
    /// Smallest surface distance from `near_at` over all shapes, capped at
    /// `near_reach + NEAR_SLACK`, metres.
    nearest_surface: f64,
    /// `step_key(noise_seed, steps)`, updated by `step` from `seed_key`.
    noise_key: u64,
    /// Bit i set: `readings[i]` holds the true reading of sensor i at the current pose and step.
    cached: u8,
    readings: [u16; SENSOR_COUNT],
    /// `bounds` holds [`World::true_reading_bounds`] at the current pose and step.
    bounds_valid: bool,
    bounds: [f64; SENSOR_COUNT],
}

impl<'a> World<'a> {
    /// A robot at `arena.start()`, wheels stopped, no faults, step counter 0. `noise_seed` fixes
    /// the sensor noise (ignored when noise is off).
    ///
    /// # Panics
    /// If `config` does not pass [`SimConfig::validate`] (validate it where it is read).
    pub fn new(arena: &'a Arena, config: &SimConfig, noise_seed: u64) -> World<'a> {
        if let Err(e) = config.validate() {
            panic!("invalid SimConfig: {e}");
        }
        let near_reach = BODY_RADIUS + config.sensor_range.max(MIN_MOTION_REACH);
        let h = config.control_period / f64::from(config.substeps);
        let turn_table = |dt: f64| -> [(f64, f64); TURNS] {
            let mut table = [(1.0, 0.0); TURNS];
            let mid = 2 * MAX_WHEEL_SPEED as usize;
            for k in 1..=mid {
                let (_, omega) = body_speeds(0, k as i32);
                let (s, c) = (omega * dt).sin_cos();
                // A turn and its mirror image: cos is even, sin odd.
                table[mid + k] = (c, s);
                table[mid - k] = (c, -s);
            }
            table
        };
        let rays = SENSOR_MOUNTS.map(|m| {
            (
                Vec2::from_array(m.ray_origin()),
                Vec2::from_array(m.direction()),
            )
        });
        let ray_start = rays.iter().map(|(o, _)| o.norm()).fold(0.0, f64::max);
        let sight = ray_start + config.sensor_range;
        let params = Params {
            dt: config.control_period,
            substeps: config.substeps,
            noise: config.sensor_noise && config.noise_at_range > 0.0,
            range: config.sensor_range,
            noise_at_range: config.noise_at_range,
            inverse_range: 1.0 / config.sensor_range,
            noise_bound: if config.sensor_noise {
                MAX_ABS_NORMAL * config.noise_at_range * f64::from(MAX_READING)
            } else {
                0.0
            },
            near_reach,
            ray_start,
            sight,
            unculled: near_reach + NEAR_SLACK > GRID_REACH,
            substeps_reach: MAX_SUBSTEP_MOVE * f64::from(config.substeps),
            turn_period: turn_table(config.control_period),
            turn_substep: turn_table(h),
        };
        // The near list is a subset of one cell's list (or of every shape, unculled), the seen
        // list of the near list: with this capacity neither ever reallocates.
        let capacity = if params.unculled {
            arena.shapes().len()
        } else {
            arena.grid().max_list_len()
        };
        World {
            arena,
            params,
            seed_key: seed_key(noise_seed),
            motion: Motion::new(arena.start()),
            left: 0,
            right: 0,
            steps: 0,
            faults: SensorSet::empty(),
            rays,
            origin_x: rays.map(|(o, _)| o.x),
            origin_y: rays.map(|(o, _)| o.y),
            near: Vec::with_capacity(capacity),
            near_valid: false,
            near_at: Vec2::default(),
            seen: Vec::with_capacity(capacity),
            seen_valid: false,
            nearest_surface: 0.0,
            noise_key: step_key_of_seed_key(seed_key(noise_seed), 0),
            cached: 0,
            readings: [0; SENSOR_COUNT],
            bounds_valid: false,
            bounds: [0.0; SENSOR_COUNT],
        }
    }

    /// The arena.
    pub fn arena(&self) -> &'a Arena {
        self.arena
    }

    /// The current pose; the heading is normalised to `(-pi, pi]`.
    pub fn pose(&self) -> Pose {
        self.motion.pose()
    }

    /// Puts the robot at `pose` (heading normalised). Does not check for overlap: a pose inside a
    /// shape is pushed out by the next [`World::step`] that moves into contact.
    pub fn set_pose(&mut self, pose: Pose) {
        self.motion = Motion::new(pose);
        self.invalidate();
    }

    /// Sets the wheel speeds in speed units (rad/s of wheel rotation), each clamped to `[-10, 10]`.
    pub fn set_wheel_speeds(&mut self, left: i32, right: i32) {
        self.left = left.clamp(-MAX_WHEEL_SPEED, MAX_WHEEL_SPEED);
        self.right = right.clamp(-MAX_WHEEL_SPEED, MAX_WHEEL_SPEED);
    }

    /// `(left, right)` wheel speeds, speed units.
    pub fn wheel_speeds(&self) -> (i32, i32) {
        (self.left, self.right)
    }

    /// Number of [`World::step`] calls so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Makes exactly these sensors faulty: they read 0 from now on (their true readings go on).
    pub fn set_faults(&mut self, faults: SensorSet) {
        self.faults = faults;
    }

    /// The faulty sensors.
    pub fn faults(&self) -> SensorSet {
        self.faults
    }

    /// Forgets the cached readings and the seen list (the near list stays: its validity is
    /// geometric).
    fn invalidate(&mut self) {
        self.cached = 0;
        self.seen_valid = false;
        self.bounds_valid = false;
    }

    fn centre(&self) -> Vec2 {
        Vec2::new(self.motion.x, self.motion.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send<T: Send>() {}

    #[test]
    fn world_is_send() {
        assert_send::<World<'static>>();
    }
}
