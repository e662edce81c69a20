//! [`generate`]: random rooms to test controllers in rooms they never saw, built as its
//! [`GenerateOptions`] (in `options.rs`, with their limits) ask.
//!
//! The outline and the start come from `outline.rs`; here the inner walls and the obstacles are
//! placed in random order, each kept clear of every shape placed before by a `Placer`.
//!
//! # Invariants
//! - The options are validated before any draw; one out of range is an error that names it.
//! - A placed piece keeps `min_gap` from every shape it does not touch by construction (a spur
//!   touches the outer wall it stands on, the arms of an L each other) and `START_CLEARANCE` from
//!   the body swept `START_AHEAD` ahead of the start.
//! - The same `(seed, options)` make the same draws in the same order, hence the same arena.

use crate::BODY_RADIUS;
use crate::arena::{Arena, ArenaError, Obstacle, Wall};
use crate::geometry::{Shape, Vec2, segment_segment_distance};

use super::options::GenerateOptions;
use super::outline::Outline;
use super::{HEADINGS, ROOM_STREAM, Rng, START_AHEAD, START_CLEARANCE, metres};

/// Tries per inner wall or obstacle before the room counts as full.
const ATTEMPTS: usize = 400;

fn shape_of(w: &Wall) -> Shape {
    Shape::capsule(
        Vec2::from_array(w.a),
        Vec2::from_array(w.b),
        w.thickness / 2.0,
    )
}

/// Surface-to-surface distance between two shapes (negative when they overlap).
fn gap(a: &Shape, b: &Shape) -> f64 {
    segment_segment_distance(a.a, a.b, b.a, b.b) - a.radius - b.radius
}

/// A random room: an irregular rectilinear outer wall, inner walls, round obstacles and a start
/// pose with room to move, deterministic per `(seed, options)` (same arguments, same
/// [`Arena::to_toml_string`] bytes).
///
/// The outline: the square of `options.size` is cut into `n × n` cells of at least 0.2 m
/// (wider if `min_gap` asks for it); each column of cells keeps a run from a random bottom in
/// about its lowest fifth to a random top in about its highest fifth (a new bottom or top with
/// even odds from one column to the next), and with even odds rows take the columns' place.
/// Every column overlaps its neighbours, so the outline is one simple closed polygon with inside
/// and outside corners and no slot narrower than a cell.
///
/// Then the start pose: the centre of a random cell, facing one of the sixteen multiples of
/// 22.5° along which the body has 0.1 m of free run. Then the inner walls and the obstacles in
/// random order, each tried at random positions (on a 1 cm lattice) until one keeps `min_gap`
/// from every shape it does not touch by construction and 5 cm from the start's sweep, the
/// largest size allowed shrinking with the misses. After 400 misses for one piece the room counts
/// as full for its kind, and fewer than asked are placed (the same number for the same
/// arguments; the description says how many). With the defaults, about nine rooms in ten get
/// all their clutter.
pub fn generate(seed: u64, options: &GenerateOptions) -> Result<Arena, ArenaError> {
    options.validate()?;
    let mut rng = Rng::new(seed, ROOM_STREAM);
    let room = Outline::random(&mut rng, options);
    let outline = room.walls();
    let mut placer = Placer {
        min_gap: options.min_gap,
        shapes: outline.iter().map(shape_of).collect(),
        sweep: (Vec2::default(), Vec2::default()),
    };
    let start = room.start(&mut rng, &placer.shapes);
    let p = Vec2::new(metres(start.0[0]), metres(start.0[1]));
    let (c, s) = HEADINGS[start.1];
    placer.sweep = (p, p + Vec2::new(c, s) * START_AHEAD);

    let mut walls = outline;
    let mut obstacles = Vec::new();
    let (mut walls_left, mut obstacles_left) = (options.inner_walls, options.obstacles);
    while walls_left + obstacles_left > 0 {
        // A wall or an obstacle next, in proportion to what is left, so that neither kind always
        // meets the fuller room.
        let left = walls_left + obstacles_left;
        if (rng.below(left as u64) as usize) < walls_left {
            match place_wall(&mut rng, &room, &mut placer, walls_left >= 2) {
                Some(parts) => {
                    walls_left -= parts.len();
                    walls.extend(parts);
                }
                None => walls_left = 0,
            }
        } else {
            match place_obstacle(&mut rng, &room, &mut placer) {
                Some(o) => {
                    obstacles_left -= 1;
                    obstacles.push(o);
                }
                None => obstacles_left = 0,
            }
        }
    }
    let span = room.width_mm();
    let placed_walls = walls.len() - room.vertices.len();
    let description = format!(
        "A random room (khepera::generate, seed {seed}): an irregular outline in a {} m square \
         ({} x {} cells of {} m), {placed_walls} inner walls and {} round obstacles, every gap \
         between shapes that do not touch at least {} m.",
        metres(span),
        room.n,
        room.n,
        metres(room.cell),
        obstacles.len(),
        options.min_gap,
    );
    Arena::from_parts(
        format!("random-{seed}"),
        description,
        [p.x, p.y, start.1 as f64 * 22.5],
        walls,
        obstacles,
    )
}

/// Places one inner wall piece (two walls if `two` and an L comes up): up to `ATTEMPTS` random
/// candidates, the longest length allowed shrinking as misses accumulate (a short wall fits where a
/// long one does not); the first that fits is placed and returned, `None` if none does.
fn place_wall(rng: &mut Rng, room: &Outline, placer: &mut Placer, two: bool) -> Option<Vec<Wall>> {
    for attempt in 0..ATTEMPTS {
        let shrink = |permille: i64| permille * (ATTEMPTS - attempt) as i64 / ATTEMPTS as i64;
        let piece = match rng.below(if two { 3 } else { 2 }) {
            0 => room.spur(rng, shrink(350)),
            1 => room.free_wall(rng, shrink(300)),
            _ => room.l_shape(rng, shrink(250)),
        };
        let Some((parts, base)) = piece else {
            continue;
        };
        let shapes: Vec<Shape> = parts.iter().map(shape_of).collect();
        if shapes.iter().all(|s| placer.fits(s, base)) {
            placer.shapes.extend(shapes);
            return Some(parts);
        }
    }
    None
}

/// Places one round obstacle like [`place_wall`] a wall, the largest radius allowed shrinking
/// from 6 cm to 3 cm as misses accumulate.
fn place_obstacle(rng: &mut Rng, room: &Outline, placer: &mut Placer) -> Option<Obstacle> {
    for attempt in 0..ATTEMPTS {
        let centre = room.random_point(rng);
        if !room.inside(centre) {
            continue;
        }
        let largest = 30 + 30 * (ATTEMPTS - attempt) as i64 / ATTEMPTS as i64;
        let o = Obstacle {
            center: [metres(centre[0]), metres(centre[1])],
            radius: metres(rng.between(30, largest)),
        };
        let shape = Shape::disc(Vec2::from_array(o.center), o.radius);
        if placer.fits(&shape, None) {
            placer.shapes.push(shape);
            return Some(o);
        }
    }
    None
}

/// What a candidate shape must keep clear of.
struct Placer {
    min_gap: f64,
    /// Every shape placed so far, the outer walls first.
    shapes: Vec<Shape>,
    /// The start position and the point `START_AHEAD` in front of it.
    sweep: (Vec2, Vec2),
}

impl Placer {
    /// Whether `part` keeps `min_gap` from every placed shape but `except` (the outer wall a
    /// spur stands on) and `START_CLEARANCE` from the body swept ahead of the start.
    fn fits(&self, part: &Shape, except: Option<usize>) -> bool {
        let (p, q) = self.sweep;
        if segment_segment_distance(p, q, part.a, part.b) - part.radius - BODY_RADIUS
            < START_CLEARANCE
        {
            return false;
        }
        self.shapes
            .iter()
            .enumerate()
            .all(|(k, s)| Some(k) == except || gap(part, s) >= self.min_gap)
    }
}
