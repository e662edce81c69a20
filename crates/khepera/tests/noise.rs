//! Sensor noise: a pure function of (seed, step, sensor) — identical for the same seed, different
//! for another, independent of which sensors are read and in what order, with the WEBOTS spread.

use khepera::{Pose, SENSOR_MOUNTS, World};

use crate::{arena, config, wall};

/// A robot in a corridor 5 cm wide on both sides, so that every front and side sensor sees a wall;
/// it turns on the spot so that the readings vary.
fn corridor() -> khepera::Arena {
    arena(
        Pose::from_degrees(0.0, 0.0, 0.0),
        &[
            wall([-1.0, 0.065], [1.0, 0.065]),
            wall([-1.0, -0.065], [1.0, -0.065]),
            wall([0.07, -1.0], [0.07, 1.0]),
        ],
        &[],
    )
}

fn trace(seed: u64, steps: u32) -> Vec<[u16; 8]> {
    let arena = corridor();
    let mut world = World::new(&arena, &config(true), seed);
    world.set_wheel_speeds(-1, 1);
    (0..steps)
        .map(|_| {
            world.step();
            world.true_readings()
        })
        .collect()
}

#[test]
fn the_same_seed_gives_the_same_readings_and_another_seed_other_ones() {
    let a = trace(42, 200);
    assert_eq!(a, trace(42, 200));
    let b = trace(43, 200);
    assert_ne!(a, b);
    let differing = a
        .iter()
        .flatten()
        .zip(b.iter().flatten())
        .filter(|(x, y)| x != y)
        .count();
    assert!(differing > 200, "only {differing} of 1600 readings differ");
}

#[test]
fn reading_order_and_skipped_sensors_do_not_change_values() {
    let arena = corridor();
    let cfg = config(true);
    let mut forward = World::new(&arena, &cfg, 5);
    let mut backward = World::new(&arena, &cfg, 5);
    let mut sparse = World::new(&arena, &cfg, 5);
    for w in [&mut forward, &mut backward, &mut sparse] {
        w.set_wheel_speeds(-2, 2);
    }
    for step in 0..100 {
        let f = forward.true_readings();
        let mut b = [0u16; 8];
        for i in (0..8).rev() {
            b[i] = backward.true_reading(i);
            // Reading twice returns the cached value.
            assert_eq!(backward.true_reading(i), b[i]);
        }
        assert_eq!(f, b, "step {step}");
        // Only sensor 5 on odd steps, only sensor 3 on even ones.
        let i = if step % 2 == 1 { 5 } else { 3 };
        assert_eq!(sparse.true_reading(i), f[i], "step {step} sensor {i}");
        for w in [&mut forward, &mut backward, &mut sparse] {
            w.step();
        }
    }
}

#[test]
fn noise_off_gives_the_same_reading_every_step() {
    let arena = corridor();
    let mut world = World::new(&arena, &config(false), 5);
    let first = world.true_readings();
    for _ in 0..50 {
        world.step();
        assert_eq!(world.true_readings(), first);
    }
}

#[test]
fn noise_spread_matches_the_webots_lookup_table() {
    // Wall 2.5 cm ahead of sensor 2: value 511.5, std = 0.01 * (0.025 / 0.05) * 511.5 = 2.56.
    let o = SENSOR_MOUNTS[2].ray_origin();
    let x = o[0] + 0.025 + 0.005;
    let arena = arena(
        Pose::from_degrees(0.0, 0.0, 0.0),
        &[wall([x, -0.5], [x, 0.5])],
        &[],
    );
    let mut world = World::new(&arena, &config(true), 77);
    let n = 4000;
    let (mut sum, mut sum2) = (0.0, 0.0);
    for _ in 0..n {
        let r = f64::from(world.true_reading(2));
        sum += r;
        sum2 += r * r;
        world.step();
    }
    let mean = sum / f64::from(n);
    let std = (sum2 / f64::from(n) - mean * mean).sqrt();
    assert!((mean - 511.5).abs() < 0.2, "mean {mean}");
    // Rounding to integers adds a uniform error of variance 1/12.
    let expected = (2.5575f64.powi(2) + 1.0 / 12.0).sqrt();
    assert!((std - expected).abs() < 0.15, "std {std} vs {expected}");
}
