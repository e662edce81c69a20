//! The sensor response: a wall at distance d ahead of a sensor reads round(1023 (1 - d / 0.05)),
//! nothing within range reads 0, faulty sensors read 0 while their true readings go on.

use khepera::{Obstacle, Pose, SENSOR_MOUNTS, SensorSet, World};

use crate::{arena, config, open_space, wall};

/// A wall perpendicular to sensor 2's axis with its surface `d` metres ahead of the ray origin:
/// sensor 2 must read `expected` with noise off (and, by symmetry, so must sensor 3).
fn check(d: f64, expected: u16) {
    let o = SENSOR_MOUNTS[2].ray_origin();
    let x = o[0] + d + 0.005;
    // Start well clear (small d puts the body into the wall), then place the robot.
    let arena = arena(
        Pose::from_degrees(-0.3, 0.0, 0.0),
        &[wall([x, -0.5], [x, 0.5])],
        &[],
    );
    let mut world = World::new(&arena, &config(false), 1);
    world.set_pose(Pose::from_degrees(0.0, 0.0, 0.0));
    assert_eq!(world.true_reading(2), expected, "d = {d}");
    assert_eq!(world.reading(3), expected, "d = {d} (sensor 3)");
    // The formula the table was written from.
    let formula = if d < 0.05 {
        (1023.0 * (1.0 - d / 0.05)).round() as u16
    } else {
        0
    };
    assert_eq!(formula, expected, "table entry for d = {d}");
}

#[test]
fn a_wall_at_distance_d_reads_the_webots_response() {
    check(0.0, 1023);
    check(0.001, 1003);
    check(0.005, 921);
    check(0.0123, 771);
    check(0.02, 614);
    check(0.03, 409);
    check(0.04, 205);
    check(0.049, 20);
    check(0.0499, 2);
    check(0.0501, 0);
    check(0.06, 0);
}

#[test]
fn the_response_holds_for_any_robot_pose() {
    // The same geometry as `check(0.02, 614)`, rotated by theta and shifted.
    for theta_deg in [0.0f64, 33.0, 90.0, 181.0, -77.0] {
        let th = theta_deg.to_radians();
        let (s, c) = th.sin_cos();
        let (px, py) = (0.4, -0.3);
        let o = SENSOR_MOUNTS[2].ray_origin();
        let ahead = o[0] + 0.02 + 0.005;
        let centre = [px + ahead * c - o[1] * s, py + ahead * s + o[1] * c];
        let a = [centre[0] - 0.5 * s, centre[1] + 0.5 * c];
        let b = [centre[0] + 0.5 * s, centre[1] - 0.5 * c];
        let arena = arena(
            Pose {
                x: px,
                y: py,
                theta: th,
            },
            &[wall(a, b)],
            &[],
        );
        let mut world = World::new(&arena, &config(false), 1);
        assert_eq!(world.true_reading(2), 614, "theta {theta_deg}");
    }
}

#[test]
fn each_sensor_sees_along_its_own_axis() {
    // An obstacle placed on each sensor's axis, 2 cm beyond the ray origin surface-to-origin:
    // that sensor reads 614, and the rear sensors see nothing in front.
    for (i, m) in SENSOR_MOUNTS.iter().enumerate() {
        let (o, u) = (m.ray_origin(), m.direction());
        let r = 0.01;
        let centre = [o[0] + (0.02 + r) * u[0], o[1] + (0.02 + r) * u[1]];
        let arena = arena(
            Pose::from_degrees(0.0, 0.0, 0.0),
            &[],
            &[Obstacle {
                center: centre,
                radius: r,
            }],
        );
        let mut world = World::new(&arena, &config(false), 1);
        assert_eq!(world.true_reading(i), 614, "sensor {i}");
        let ray = world.sensor_ray(i);
        assert!((ray.hit.unwrap() - 0.02).abs() < 1e-12);
        if i < 6 {
            assert_eq!(world.true_reading(6), 0);
            assert_eq!(world.true_reading(7), 0);
        }
    }
}

#[test]
fn nothing_within_range_reads_zero() {
    // In the middle of a 1 m room the nearest wall is 0.5 m away.
    let walls = [
        wall([0.0, 0.0], [1.0, 0.0]),
        wall([1.0, 0.0], [1.0, 1.0]),
        wall([1.0, 1.0], [0.0, 1.0]),
        wall([0.0, 1.0], [0.0, 0.0]),
    ];
    for noise in [false, true] {
        let arena = arena(Pose::from_degrees(0.5, 0.5, 10.0), &walls, &[]);
        let mut world = World::new(&arena, &config(noise), 5);
        assert!(!world.any_wall_in_sensor_range());
        assert_eq!(world.true_readings(), [0; 8]);
        assert_eq!(world.clearance(), None);
        let far = open_space(Pose::from_degrees(0.0, 0.0, 0.0));
        let mut world = World::new(&far, &config(noise), 5);
        assert_eq!(world.readings(), [0; 8]);
    }
}

#[test]
fn any_wall_in_sensor_range_is_true_near_a_wall() {
    let arena = arena(
        Pose::from_degrees(0.0, 0.0, 0.0),
        &[wall([0.08, -0.5], [0.08, 0.5])],
        &[],
    );
    let mut world = World::new(&arena, &config(false), 1);
    assert!(world.any_wall_in_sensor_range());
    assert!(world.true_reading(2) > 0);
    let c = world.clearance().unwrap();
    assert!(
        (c - (0.08 - 0.005 - khepera::BODY_RADIUS)).abs() < 1e-12,
        "{c}"
    );
}

#[test]
fn a_faulty_sensor_reads_zero_while_its_true_reading_is_unchanged() {
    let arena = arena(
        Pose::from_degrees(0.0, 0.0, 0.0),
        &[wall([0.06, -0.5], [0.06, 0.5])],
        &[],
    );
    for noise in [false, true] {
        let mut world = World::new(&arena, &config(noise), 9);
        let healthy = world.true_readings();
        assert!(healthy[2] > 0 && healthy[3] > 0);
        let faults = SensorSet::from_indices(&[2, 5]).unwrap();
        world.set_faults(faults);
        assert_eq!(world.faults(), faults);
        let observed = world.readings();
        assert_eq!(observed[2], 0);
        assert_eq!(observed[5], 0);
        assert_eq!(observed[3], healthy[3]);
        assert_eq!(world.true_readings(), healthy);
        // Across a step too (wheels stopped: same pose, fresh noise).
        world.step();
        assert_eq!(world.reading(2), 0);
        assert!(world.true_reading(2) > 0);
        world.set_faults(SensorSet::empty());
        assert_eq!(world.reading(2), world.true_reading(2));
    }
}

#[test]
fn readings_are_cached_until_the_pose_or_step_changes() {
    let arena = arena(
        Pose::from_degrees(0.0, 0.0, 0.0),
        &[wall([0.06, -0.5], [0.06, 0.5])],
        &[],
    );
    let mut world = World::new(&arena, &config(false), 1);
    let near = world.true_reading(2);
    world.set_pose(Pose::from_degrees(-0.01, 0.0, 0.0));
    let farther = world.true_reading(2);
    assert!(farther < near, "{farther} >= {near}");
    world.set_pose(Pose::from_degrees(0.0, 0.0, 180.0));
    assert_eq!(world.true_reading(2), 0);
    assert!(world.true_reading(6) > 0);
}
