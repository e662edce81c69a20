//! The robot's pose and the differential-drive motion, integrated exactly.
//!
//! With ground speeds `vl`, `vr` of the wheels (m/s), the body moves at `v = (vl + vr) / 2` along its
//! heading and turns at `omega = (vr - vl) / AXLE_LENGTH` (rad/s). Over a time `dt` with constant
//! speeds the centre follows a circular arc (a straight line when `omega == 0`, a turn on the spot
//! when `v == 0`), which [`Motion::advance_turning`] computes in closed form, so the step length does not
//! change the path.
//!
//! Invariant: headings handed out by [`Motion::advance_turning`] are normalised to `(-pi, pi]`, and the
//! cached `cos`, `sin` are those of the heading up to rounding (below 1e-13 between resyncs).

use std::f64::consts::{PI, TAU};

use serde::{Deserialize, Serialize};

use crate::{AXLE_LENGTH, WHEEL_RADIUS};

/// Position and heading of the robot: metres and radians; world frame with theta = 0 facing +x and
/// theta = pi/2 facing +y (x forward, y left in the robot's own frame).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Radians, counter-clockwise from +x.
    pub theta: f64,
}

impl Pose {
    /// A pose from metres and degrees.
    pub fn from_degrees(x: f64, y: f64, theta_deg: f64) -> Pose {
        Pose {
            x,
            y,
            theta: theta_deg.to_radians(),
        }
    }
}

/// `theta` mapped into `(-pi, pi]`.
pub fn normalize_angle(theta: f64) -> f64 {
    let t = (theta + PI).rem_euclid(TAU) - PI;
    if t == -PI { PI } else { t }
}

/// Body speeds from wheel speeds: `(v, omega)` in m/s and rad/s for wheel speeds in speed units
/// (rad/s of wheel rotation).
pub fn body_speeds(left: i32, right: i32) -> (f64, f64) {
    let vl = f64::from(left) * WHEEL_RADIUS;
    let vr = f64::from(right) * WHEEL_RADIUS;
    ((vl + vr) / 2.0, (vr - vl) / AXLE_LENGTH)
}

/// The pose with its heading's cosine and sine, advanced along exact arcs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Motion {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub cos: f64,
    pub sin: f64,
}

impl Motion {
    pub fn new(pose: Pose) -> Motion {
        let theta = normalize_angle(pose.theta);
        let (sin, cos) = theta.sin_cos();
        Motion {
            x: pose.x,
            y: pose.y,
            theta,
            cos,
            sin,
        }
    }

    pub fn pose(&self) -> Pose {
        Pose {
            x: self.x,
            y: self.y,
            theta: self.theta,
        }
    }

    /// Moves for `dt` seconds at `v` m/s and `omega` rad/s along the exact arc, given the cosine
    /// and sine of the turn `omega * dt` (the world keeps a table of them: wheel speeds are
    /// integers, so a period has only 41 possible turns). The new heading's cosine and sine are the
    /// old ones rotated by the turn, which saves a `sin_cos` per step; [`Motion::resync`] bounds the
    /// rounding drift this accumulates.
    #[inline]
    pub fn advance_turning(&mut self, v: f64, omega: f64, dt: f64, turn: (f64, f64)) {
        if omega == 0.0 {
            self.x += v * dt * self.cos;
            self.y += v * dt * self.sin;
            return;
        }
        let mut theta = self.theta + omega * dt;
        // One control period turns by at most 2 * 10 * WHEEL_RADIUS / AXLE_LENGTH * dt, far below
        // a full turn for sane periods; the loop form stays right for any dt.
        while theta > PI {
            theta -= TAU;
        }
        while theta <= -PI {
            theta += TAU;
        }
        let (cd, sd) = turn;
        let sin = self.sin * cd + self.cos * sd;
        let cos = self.cos * cd - self.sin * sd;
        // Centre of the turn is at distance v / omega to the left of the heading.
        let r = v / omega;
        self.x += r * (sin - self.sin);
        self.y -= r * (cos - self.cos);
        self.theta = theta;
        self.cos = cos;
        self.sin = sin;
    }

    /// Recomputes the cosine and sine from the heading (removes rotation rounding drift).
    pub fn resync(&mut self) {
        (self.sin, self.cos) = self.theta.sin_cos();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalize_maps_into_half_open_interval() {
        assert_eq!(normalize_angle(PI), PI);
        assert_eq!(normalize_angle(-PI), PI);
        assert!((normalize_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((normalize_angle(0.1 + 4.0 * TAU) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn full_turn_returns_to_start() {
        let mut m = Motion::new(Pose {
            x: 0.3,
            y: 0.2,
            theta: 0.5,
        });
        let (v, omega) = body_speeds(4, 9);
        let period = TAU / omega;
        for _ in 0..1000 {
            let (s, c) = (omega * period / 1000.0).sin_cos();
            m.advance_turning(v, omega, period / 1000.0, (c, s));
        }
        assert!(
            (m.x - 0.3).abs() < 1e-12 && (m.y - 0.2).abs() < 1e-12,
            "{m:?}"
        );
    }
}
