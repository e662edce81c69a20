//! Differential-drive kinematics in open space: straight lines, turns on the spot and arcs end
//! where the closed form says.

use std::f64::consts::TAU;

use khepera::{AXLE_LENGTH, Pose, WHEEL_RADIUS, World, normalize_angle};

use crate::{config, open_space};

const DT: f64 = 0.064;

fn angle_diff(a: f64, b: f64) -> f64 {
    normalize_angle(a - b).abs()
}

#[test]
fn straight_drive_covers_v_times_t() {
    for (speed, theta_deg, steps) in [
        (10, 0.0, 100u32),
        (7, 30.0, 250),
        (-4, -135.0, 80),
        (1, 90.0, 1000),
    ] {
        let start = Pose::from_degrees(0.1, -0.2, theta_deg);
        let arena = open_space(start);
        let mut w = World::new(&arena, &config(true), 1);
        w.set_wheel_speeds(speed, speed);
        for _ in 0..steps {
            w.step();
        }
        let dist = f64::from(speed) * WHEEL_RADIUS * DT * f64::from(steps);
        let p = w.pose();
        let (s, c) = start.theta.sin_cos();
        assert!(
            (p.x - (start.x + dist * c)).abs() < 1e-9,
            "speed {speed}: x {}",
            p.x
        );
        assert!(
            (p.y - (start.y + dist * s)).abs() < 1e-9,
            "speed {speed}: y {}",
            p.y
        );
        assert!(angle_diff(p.theta, start.theta) < 1e-12);
        assert_eq!(w.steps(), u64::from(steps));
    }
}

#[test]
fn spinning_in_place_turns_by_omega_t_and_keeps_the_centre() {
    for (left, right, steps) in [(-5, 5, 10u32), (10, -10, 37), (-1, 1, 500)] {
        let start = Pose::from_degrees(0.3, 0.4, 20.0);
        let arena = open_space(start);
        let mut w = World::new(&arena, &config(false), 1);
        w.set_wheel_speeds(left, right);
        for _ in 0..steps {
            w.step();
        }
        let omega = f64::from(right - left) * WHEEL_RADIUS / AXLE_LENGTH;
        let expected = start.theta + omega * DT * f64::from(steps);
        let p = w.pose();
        assert!(
            angle_diff(p.theta, expected) < 1e-9,
            "({left},{right}): {} vs {expected}",
            p.theta
        );
        assert_eq!((p.x, p.y), (start.x, start.y), "the centre moved");
    }
}

#[test]
fn an_arc_ends_where_the_closed_form_says() {
    for (left, right, steps) in [(3, 8, 50u32), (10, 9, 300), (-6, 2, 77), (5, -10, 40)] {
        let start = Pose::from_degrees(-0.2, 0.1, 60.0);
        let arena = open_space(start);
        let mut w = World::new(&arena, &config(true), 1);
        w.set_wheel_speeds(left, right);
        for _ in 0..steps {
            w.step();
        }
        // Turn radius R = (L / 2) (vl + vr) / (vr - vl), centre R to the left of the start heading.
        let (vl, vr) = (
            f64::from(left) * WHEEL_RADIUS,
            f64::from(right) * WHEEL_RADIUS,
        );
        let omega = (vr - vl) / AXLE_LENGTH;
        let r = AXLE_LENGTH / 2.0 * (vl + vr) / (vr - vl);
        let (cx, cy) = (
            start.x - r * start.theta.sin(),
            start.y + r * start.theta.cos(),
        );
        let theta = start.theta + omega * DT * f64::from(steps);
        let (ex, ey) = (cx + r * theta.sin(), cy - r * theta.cos());
        let p = w.pose();
        assert!(
            (p.x - ex).abs() < 1e-9 && (p.y - ey).abs() < 1e-9,
            "({left},{right}): {p:?} vs ({ex}, {ey})"
        );
        assert!(angle_diff(p.theta, theta) < 1e-9);
    }
}

#[test]
fn a_full_circle_comes_back_to_the_start() {
    // (4, 6): omega = 2 * 0.0075 / 0.052 rad/s; 2 pi / omega is not a whole number of steps, so
    // drive the whole steps and compare with the closed form at that time instead of the start.
    let start = Pose::from_degrees(0.0, 0.0, 0.0);
    let arena = open_space(start);
    let mut w = World::new(&arena, &config(false), 1);
    w.set_wheel_speeds(4, 6);
    let omega = 2.0 * WHEEL_RADIUS / AXLE_LENGTH;
    let steps = (TAU / omega / DT).round() as u32;
    for _ in 0..steps {
        w.step();
    }
    let r = AXLE_LENGTH / 2.0 * 10.0 / 2.0;
    let theta = omega * DT * f64::from(steps);
    let p = w.pose();
    assert!((p.x - r * theta.sin()).abs() < 1e-9 && (p.y - r * (1.0 - theta.cos())).abs() < 1e-9);
    assert!(p.x.hypot(p.y) < 0.01, "about one full turn: {p:?}");
}

#[test]
fn wheel_speeds_are_clamped_and_poses_normalised() {
    let arena = open_space(Pose::from_degrees(0.0, 0.0, 0.0));
    let mut w = World::new(&arena, &config(false), 1);
    w.set_wheel_speeds(25, -11);
    assert_eq!(w.wheel_speeds(), (10, -10));
    w.set_wheel_speeds(-3, 7);
    assert_eq!(w.wheel_speeds(), (-3, 7));
    w.set_pose(Pose {
        x: 1.0,
        y: 2.0,
        theta: 1.5 * std::f64::consts::PI,
    });
    let p = w.pose();
    assert_eq!((p.x, p.y), (1.0, 2.0));
    assert!((p.theta + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
}

#[test]
fn stopped_wheels_do_not_move_the_robot() {
    let start = Pose::from_degrees(0.25, 0.5, 45.0);
    let arena = open_space(start);
    let mut w = World::new(&arena, &config(true), 1);
    for _ in 0..10 {
        w.step();
    }
    assert_eq!(w.pose(), arena.start());
    assert_eq!(w.steps(), 10);
}
