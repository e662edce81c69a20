//! The reading bounds are sound: no true reading ever exceeds its [`World::true_reading_bounds`]
//! or [`World::true_readings_bound`], [`World::true_readings_below`] never promises what a reading
//! breaks, and [`World::reading_below`] answers as the reading does. The per-sensor bounds must
//! also be tight enough to spare rays beside a wall, which is what they are for.

use khepera::{Arena, BODY_RADIUS, Pose, SimConfig, World};
use proptest::prelude::*;

use crate::{arena, config, min_gap, wall};

/// Checks both bounds against the true readings at the world's current pose and step.
fn check_bounds(world: &mut World, context: &str) -> Result<(), TestCaseError> {
    let bounds = world.true_reading_bounds();
    let all = world.true_readings_bound();
    let below = [1, 101, 500, 1000, 1023].map(|t| (t, world.true_readings_below(t)));
    let readings = world.true_readings();
    for (i, (&reading, &bound)) in readings.iter().zip(&bounds).enumerate() {
        prop_assert!(
            f64::from(reading) <= bound,
            "{context}: sensor {i} reads {reading} above its bound {bound}"
        );
        prop_assert!(
            f64::from(reading) <= all,
            "{context}: sensor {i} reads {reading} above the bound of all, {all}"
        );
    }
    for (threshold, promised) in below {
        prop_assert!(
            !promised || readings.iter().all(|&x| x < threshold),
            "{context}: readings {readings:?} not all below {threshold}"
        );
    }
    Ok(())
}

#[test]
fn no_reading_exceeds_its_bound_on_drives_through_the_builtin_arenas() {
    // Driving keeps the near list collected away from the centre, where the bounds are loosest;
    // noise at ten times the default widens what a draw can add.
    let noisy = SimConfig {
        noise_at_range: 0.1,
        ..SimConfig::default()
    };
    for config in [SimConfig::default(), config(false), noisy] {
        for name in Arena::builtin_names() {
            let arena = Arena::builtin(name).unwrap();
            let mut world = World::new(&arena, &config, 5);
            for step in 0..4000u32 {
                // Forward with a slow weave, so that the robot meets walls at every angle.
                let turn = ((step / 40) % 7) as i32 - 3;
                world.set_wheel_speeds(8 + turn, 8 - turn);
                world.step();
                check_bounds(&mut world, &format!("{name}, step {step}")).unwrap();
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn no_reading_exceeds_its_bound_beside_a_wall_or_a_post(
        gap in 0.0f64..0.06,
        along in -0.05f64..0.25,
        theta in -std::f64::consts::PI..std::f64::consts::PI,
        post in any::<bool>(),
        seed in any::<u64>(),
    ) {
        // A wall along y = 0 (1 cm thick) from x = 0 to 0.2, or a post of radius 1 cm at the
        // origin; the robot `gap` metres clear of it, near the wall's ends as well.
        let obstacles = [khepera::Obstacle { center: [0.0, 0.0], radius: 0.01 }];
        let walls = [wall([0.0, 0.0], [0.2, 0.0])];
        let arena = if post {
            arena(Pose::from_degrees(0.5, 0.5, 0.0), &[], &obstacles)
        } else {
            arena(Pose::from_degrees(0.5, 0.5, 0.0), &walls, &[])
        };
        let centre = if post {
            let a = along * 30.0;
            let r = 0.01 + BODY_RADIUS + gap;
            [r * a.cos(), r * a.sin()]
        } else {
            [along, 0.005 + BODY_RADIUS + gap]
        };
        prop_assume!(min_gap(&arena, centre) >= 0.0);
        let mut world = World::new(&arena, &SimConfig::default(), seed);
        // A step first, so that the noise is not that of step 0 only.
        world.step();
        world.set_pose(Pose { x: centre[0], y: centre[1], theta });
        check_bounds(&mut world, &format!("centre {centre:?}, heading {theta}"))?;
    }
}

#[test]
fn beside_a_wall_the_sensors_facing_away_are_bounded_below_what_the_reward_tests() {
    // The left side touching a long wall: the sensor facing it may read 1000; those facing away
    // on the right cannot read even 101, so the reward casts no ray for them.
    let arena = arena(
        Pose::from_degrees(0.0, 0.0, 0.0),
        &[wall([-1.0, 0.05], [1.0, 0.05])],
        &[],
    );
    let mut world = World::new(&arena, &SimConfig::default(), 1);
    world.set_pose(Pose {
        x: 0.0,
        y: 0.045 - BODY_RADIUS,
        theta: 0.0,
    });
    let bounds = world.true_reading_bounds();
    assert!(bounds[0] >= 1000.0, "sensor 0 faces the wall: {bounds:?}");
    for i in [4, 5] {
        assert!(bounds[i] < 101.0, "sensor {i} faces away: {bounds:?}");
    }
    // Where nothing is in range, every bound is 0.
    world.set_pose(Pose::from_degrees(0.0, -0.5, 0.0));
    assert_eq!(world.true_reading_bounds(), [0.0; 8]);
}

#[test]
fn reading_below_answers_as_the_reading_does_whatever_is_cached() {
    // Along a drive with two faulty sensors, at every step: once before anything is cached, once
    // after the bounds alone, and once with every reading cached, for thresholds around each
    // reading and its bound.
    let arena = Arena::builtin("default").unwrap();
    let mut world = World::new(&arena, &SimConfig::default(), 9);
    world.set_faults(khepera::SensorSet::from_bits(0b0010_0100));
    for step in 0..3000u32 {
        let turn = ((step / 50) % 5) as i32 - 2;
        world.set_wheel_speeds(9 + turn, 9 - turn);
        world.step();
        let mut reference = world.clone();
        let readings = reference.readings();
        let bounds = reference.true_reading_bounds();
        for stage in 0..3 {
            let mut probe = world.clone();
            if stage >= 1 {
                probe.true_reading_bounds();
            }
            if stage == 2 {
                probe.readings();
            }
            for sensor in 0..8 {
                let (x, b) = (i32::from(readings[sensor]), bounds[sensor] as i32);
                for threshold in [-1, 0, 1, x, x + 1, b, b + 1, 1023, 1024, i32::MAX] {
                    let mut fresh = probe.clone();
                    assert_eq!(
                        fresh.reading_below(sensor, threshold),
                        x < threshold,
                        "step {step}, stage {stage}, sensor {sensor} reads {x}, threshold {threshold}"
                    );
                }
            }
        }
    }
}
