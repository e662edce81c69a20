//! Plane geometry: a tiny 2D vector, and the one shape the simulator knows, a capsule.
//!
//! Every shape of an arena is a [`Shape`]: the set of points within `radius` of a core segment `a`-`b`.
//! A wall is a capsule with `radius = thickness / 2`; a round obstacle is a capsule whose core is a
//! single point (`len == 0`), i.e. a disc. One representation keeps collision and ray casting to one
//! code path each.
//!
//! Invariants of a [`Shape`] (established by the constructors, relied on by every query):
//! `radius > 0`; `len >= 0`; if `len > 0` then `w` is the unit vector from `a` to `b` and `n` is `w`
//! turned by +90°; if `len == 0` then `w = n = 0` and `b == a`. All lengths in metres.

use std::ops::{Add, Mul, Sub};

/// A point or a vector in the plane, metres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Vec2 {
    pub x: f64,
    pub y: f64,
}

impl Vec2 {
    pub const fn new(x: f64, y: f64) -> Vec2 {
        Vec2 { x, y }
    }

    pub fn from_array(a: [f64; 2]) -> Vec2 {
        Vec2::new(a[0], a[1])
    }

    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }

    pub fn norm_sq(self) -> f64 {
        self.dot(self)
    }

    pub fn norm(self) -> f64 {
        self.norm_sq().sqrt()
    }

    /// `self` turned by +90°.
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }

    /// `self` (given in a frame turned by the angle whose cosine and sine are `c`, `s`) in the outer frame.
    pub fn rotated(self, c: f64, s: f64) -> Vec2 {
        Vec2::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}

/// A capsule: the points within `radius` of the segment `a`-`b` (a disc when `len == 0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Shape {
    pub a: Vec2,
    pub b: Vec2,
    /// Unit direction from `a` to `b` (zero for a disc).
    pub w: Vec2,
    /// `w` turned by +90° (zero for a disc).
    pub n: Vec2,
    /// Length of the core segment, m.
    pub len: f64,
    /// Distance from the core to the surface, m (> 0).
    pub radius: f64,
}

impl Shape {
    /// A capsule around the segment `a`-`b`; `a != b` (callers validate), `radius > 0`.
    pub fn capsule(a: Vec2, b: Vec2, radius: f64) -> Shape {
        let d = b - a;
        let len = d.norm();
        debug_assert!(len > 0.0 && radius > 0.0);
        let w = d * (1.0 / len);
        Shape {
            a,
            b,
            w,
            n: w.perp(),
            len,
            radius,
        }
    }

    /// A disc of `radius > 0` around `center`.
    pub fn disc(center: Vec2, radius: f64) -> Shape {
        debug_assert!(radius > 0.0);
        Shape {
            a: center,
            b: center,
            w: Vec2::default(),
            n: Vec2::default(),
            len: 0.0,
            radius,
        }
    }

    /// The point of the core segment nearest to `p`.
    pub fn closest_core_point(&self, p: Vec2) -> Vec2 {
        let s = (p - self.a).dot(self.w).clamp(0.0, self.len);
        self.a + self.w * s
    }

    /// Distance from `p` to the core segment, m.
    pub fn core_distance(&self, p: Vec2) -> f64 {
        (p - self.closest_core_point(p)).norm()
    }

    /// The distance between the core and the axis-aligned box `[lo, hi]`, minus the radius: a lower
    /// bound of the surface distance of every point of the box (used to fill the grid, where an
    /// under-estimate only lengthens a list).
    pub fn surface_distance_to_box(&self, lo: Vec2, hi: Vec2) -> f64 {
        segment_box_distance(self.a, self.b, lo, hi) - self.radius
    }

    /// The parameter `t` in `[0, max_t]` at which the ray `o + t u` (`u` a unit vector) first meets
    /// the shape, or `f64::INFINITY` if it does not within `max_t`. A ray starting inside returns 0.
    #[inline(always)]
    pub fn ray_hit(&self, o: Vec2, u: Vec2, max_t: f64) -> f64 {
        let r = self.radius;
        let d = o - self.a;
        if self.len == 0.0 {
            return ray_circle(d, u, r, max_t);
        }
        let h0 = d.dot(self.n);
        let s0 = d.dot(self.w);
        // `s_band`: the position along the core where the ray is once inside the band |h| <= r.
        let s_band = if h0.abs() > r {
            let hu = u.dot(self.n);
            // Outside the band and not heading into it: the capsule lies entirely within the band.
            if h0 * hu >= 0.0 {
                return f64::INFINITY;
            }
            // Entry into the band at t = gap / rate; compared by multiplication so that misses
            // (most rays) never divide.
            let (gap, rate) = (h0.abs() - r, hu.abs());
            if gap > max_t * rate {
                return f64::INFINITY;
            }
            let t = gap / rate;
            let s = s0 + t * u.dot(self.w);
            if (0.0..=self.len).contains(&s) {
                return t;
            }
            s
        } else {
            if (0.0..=self.len).contains(&s0) {
                return 0.0;
            }
            s0
        };
        // The ray is in the band beyond one end; it can only meet that end's disc first: to reach the
        // other end it would have to cross the flat part, whose end edge lies inside this end's disc.
        if s_band < 0.0 {
            ray_circle(d, u, r, max_t)
        } else {
            ray_circle(o - self.b, u, r, max_t)
        }
    }
}

/// First `t` in `[0, max_t]` at which `oc + t u` is within `r` of the origin (`oc` is the ray origin
/// relative to the circle centre, `u` a unit vector), else infinity; 0 if it starts inside.
#[inline(always)]
fn ray_circle(oc: Vec2, u: Vec2, r: f64, max_t: f64) -> f64 {
    let c = oc.norm_sq() - r * r;
    if c <= 0.0 {
        return 0.0;
    }
    let b = oc.dot(u);
    // Heading away, or even the closest approach (at t = -b) minus r lies beyond max_t.
    if b >= 0.0 || -b - r > max_t {
        return f64::INFINITY;
    }
    let disc = b * b - c;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    // -b - sqrt(disc) written as c / (-b + sqrt(disc)) to avoid cancellation for near hits.
    let t = c / (-b + disc.sqrt());
    if t > max_t { f64::INFINITY } else { t }
}

/// Distance between the segment `a`-`b` and the axis-aligned box `[lo, hi]` (0 if they meet).
pub(crate) fn segment_box_distance(a: Vec2, b: Vec2, lo: Vec2, hi: Vec2) -> f64 {
    let inside = |p: Vec2| p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y;
    if inside(a) || inside(b) {
        return 0.0;
    }
    let corners = [lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)];
    let mut best = f64::INFINITY;
    for i in 0..4 {
        let (c, d) = (corners[i], corners[(i + 1) % 4]);
        best = best.min(segment_segment_distance(a, b, c, d));
    }
    best
}

/// Distance from `p` to the segment `a`-`b` (a point if `a == b`).
pub(crate) fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let d = b - a;
    let l2 = d.norm_sq();
    let s = if l2 > 0.0 {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + d * s)).norm()
}

/// Distance between two segments (0 if they cross).
pub(crate) fn segment_segment_distance(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> f64 {
    let cross = |o: Vec2, p: Vec2, q: Vec2| (p - o).perp().dot(q - o);
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn ray_hits_flat_side_end_disc_and_misses() {
        let wall = Shape::capsule(v(0.0, 0.0), v(1.0, 0.0), 0.01);
        // Straight down onto the flat side.
        assert!((wall.ray_hit(v(0.5, 0.05), v(0.0, -1.0), 1.0) - 0.04).abs() < 1e-15);
        // Along the axis into the end disc at a.
        assert!((wall.ray_hit(v(-0.05, 0.0), v(1.0, 0.0), 1.0) - 0.04).abs() < 1e-15);
        // Into the end disc at b from beyond b, coming down at x = b.x + 0.005.
        let t = wall.ray_hit(v(1.005, 0.05), v(0.0, -1.0), 1.0);
        let expected = 0.05 - (0.01f64 * 0.01 - 0.005 * 0.005).sqrt();
        assert!((t - expected).abs() < 1e-15, "{t} vs {expected}");
        // Heading away, parallel outside, too short.
        assert_eq!(wall.ray_hit(v(0.5, 0.05), v(0.0, 1.0), 1.0), f64::INFINITY);
        assert_eq!(wall.ray_hit(v(0.5, 0.05), v(1.0, 0.0), 1.0), f64::INFINITY);
        assert_eq!(
            wall.ray_hit(v(0.5, 0.05), v(0.0, -1.0), 0.03),
            f64::INFINITY
        );
        // Inside.
        assert_eq!(wall.ray_hit(v(0.5, 0.0), v(0.0, 1.0), 1.0), 0.0);
    }

    #[test]
    fn ray_hits_disc() {
        let disc = Shape::disc(v(0.0, 0.0), 0.1);
        assert!((disc.ray_hit(v(-0.3, 0.0), v(1.0, 0.0), 1.0) - 0.2).abs() < 1e-15);
        assert_eq!(disc.ray_hit(v(-0.3, 0.2), v(1.0, 0.0), 1.0), f64::INFINITY);
        assert_eq!(disc.ray_hit(v(0.05, 0.0), v(1.0, 0.0), 1.0), 0.0);
    }

    #[test]
    fn segment_box_distance_cases() {
        let (lo, hi) = (v(0.0, 0.0), v(1.0, 1.0));
        assert_eq!(segment_box_distance(v(0.5, 0.5), v(3.0, 3.0), lo, hi), 0.0);
        assert_eq!(segment_box_distance(v(-1.0, 0.5), v(2.0, 0.5), lo, hi), 0.0);
        assert!((segment_box_distance(v(2.0, -1.0), v(2.0, 3.0), lo, hi) - 1.0).abs() < 1e-15);
        let d = segment_box_distance(v(2.0, 2.0), v(3.0, 3.0), lo, hi);
        assert!((d - 2f64.sqrt()).abs() < 1e-15);
    }
}
