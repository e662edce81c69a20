//! The culling grid changes nothing: grid-culled readings equal readings against every shape, at
//! many random poses of the built-in arenas and with a sensor range beyond the grid's reach.

use std::sync::LazyLock;

use khepera::{Arena, BODY_RADIUS, Pose, SimConfig, World};
use proptest::prelude::*;

/// The built-in arenas, parsed once for all cases.
static ARENAS: LazyLock<Vec<Arena>> = LazyLock::new(|| {
    Arena::builtin_names()
        .iter()
        .map(|n| Arena::builtin(n).unwrap())
        .collect()
});

use crate::min_gap;

/// Culled and unculled readings agree at `pose` (skipped if the pose overlaps a shape).
fn agree(arena: &Arena, config: &SimConfig, pose: Pose, seed: u64) -> Result<(), TestCaseError> {
    if min_gap(arena, [pose.x, pose.y]) < 0.0 {
        return Ok(());
    }
    let mut world = World::new(arena, config, seed);
    world.set_pose(pose);
    let reference = world.true_readings_unculled();
    prop_assert_eq!(world.true_readings(), reference, "pose {:?}", pose);
    if !world.any_wall_in_sensor_range() {
        prop_assert_eq!(reference, [0; 8]);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn culled_readings_equal_brute_force_readings(
        arena_index in 0usize..3,
        fx in -0.05f64..1.05,
        fy in -0.05f64..1.05,
        theta in -std::f64::consts::PI..std::f64::consts::PI,
        seed in any::<u64>(),
    ) {
        let arena = &ARENAS[arena_index];
        let (lo, hi) = arena.bounds();
        let pose = Pose { x: lo[0] + fx * (hi[0] - lo[0]), y: lo[1] + fy * (hi[1] - lo[1]), theta };
        agree(arena, &SimConfig::default(), pose, seed)?;
    }
}

#[test]
fn poses_hugging_walls_agree_too() {
    // Poses at small gaps from each wall, where culling mistakes would show first.
    let config = SimConfig {
        sensor_noise: false,
        ..SimConfig::default()
    };
    for name in Arena::builtin_names() {
        let arena = Arena::builtin(name).unwrap();
        for (k, w) in arena.walls().iter().enumerate() {
            let (dx, dy) = (w.b[0] - w.a[0], w.b[1] - w.a[1]);
            let len = dx.hypot(dy);
            let n = [-dy / len, dx / len];
            for (j, f) in [0.0, 0.3, 0.5, 0.9, 1.0].iter().enumerate() {
                for side in [-1.0, 1.0] {
                    let gap = 0.002 * (j + 1) as f64;
                    let off = side * (BODY_RADIUS + w.thickness / 2.0 + gap);
                    let pose = Pose {
                        x: w.a[0] + f * dx + off * n[0],
                        y: w.a[1] + f * dy + off * n[1],
                        theta: (k * 7 + j) as f64,
                    };
                    agree(&arena, &config, pose, 0).unwrap();
                }
            }
        }
    }
}

#[test]
fn sensor_ranges_up_to_and_beyond_the_grid_reach_agree() {
    // 0.056 m is the longest range the grid still culls for; 0.09 m falls back to all shapes.
    for range in [0.02, 0.056, 0.09] {
        let config = SimConfig {
            sensor_range: range,
            ..SimConfig::default()
        };
        for arena in ARENAS.iter() {
            let mut world = World::new(arena, &config, 3);
            world.set_wheel_speeds(10, 8);
            for _ in 0..500 {
                world.step();
                assert_eq!(
                    world.true_readings(),
                    world.true_readings_unculled(),
                    "range {range}"
                );
            }
        }
    }
}
