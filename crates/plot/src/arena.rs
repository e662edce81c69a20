//! Arena pictures: a [`FloorPlan`] (walls, round obstacles, a start pose) to scale with a
//! trajectory, markers, the robot and its rays.
//!
//! The floor plan is plain geometry in metres: this crate knows no simulator, and the task that
//! has one (the wall task's `gnprl::floor_plan`) says what its arena looks like.
//!
//! Invariants: one metre is the same number of pixels on both axes (the plotting frame is shrunk to
//! the arena's aspect ratio, never the arena stretched to the frame); walls are drawn as the capsules
//! a simulator collides with (every point within `thickness / 2` of the centre line), obstacles as
//! discs of their radius, the robot as a disc of [`FloorPlan::body_radius`].

use std::f64::consts::PI;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::PlotError;
use crate::output::{Ctx, DrawResult, Picture, render, render_rgb};
use crate::style::{
    MARKER_RED, OBSTACLE_GREY, RAY_PURPLE, START_GREEN, Sizes, WALL_GREY, anchored, text,
    tick_label, ticks,
};

/// A position and heading in the plane: metres, and radians counter-clockwise from +x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Radians, counter-clockwise from +x.
    pub theta: f64,
}

/// A wall: the points within `thickness / 2` of the segment `a`-`b` (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSegment {
    /// One end of the centre line.
    pub a: [f64; 2],
    /// The other end of the centre line.
    pub b: [f64; 2],
    /// The full thickness.
    pub thickness: f64,
}

/// A round obstacle (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    /// The centre.
    pub center: [f64; 2],
    /// The radius.
    pub radius: f64,
}

/// What an arena looks like from above, in metres.
#[derive(Clone, Debug, PartialEq)]
pub struct FloorPlan {
    /// The title when the picture gives none.
    pub name: String,
    /// The walls, drawn as capsules.
    pub walls: Vec<WallSegment>,
    /// The round obstacles.
    pub obstacles: Vec<Disc>,
    /// Where the robot starts, drawn as an outline with an arrow.
    pub start: Placement,
    /// The robot's radius (its body and start are drawn as discs of it).
    pub body_radius: f64,
    /// `(min, max)` corners of the box the picture shows at least.
    pub bounds: ([f64; 2], [f64; 2]),
}

/// An arena with what happened in it. Everything is in metres, in the arena's frame.
#[derive(Clone, Debug)]
pub struct ArenaPicture<'a> {
    /// The walls, obstacles and start pose to draw.
    pub arena: &'a FloorPlan,
    /// Drawn above the picture; the arena's name if empty.
    pub title: String,
    /// The robot's centre at each step, drawn as a line fading from light (first step) to dark
    /// blue (last step).
    pub trajectory: Vec<[f64; 2]>,
    /// Labelled points, e.g. where a sensor failed: a vermillion cross with its label beside it.
    pub markers: Vec<([f64; 2], String)>,
    /// If set, the robot's body disc and a tick from its centre in the heading direction.
    pub robot: Option<Placement>,
    /// Sensor rays as `(origin, end)` segments, drawn thin.
    pub rays: Vec<([f64; 2], [f64; 2])>,
}

/// Draws `picture` into one file (`.svg` or `.png` by extension) of `size` = (width, height) pixels,
/// axes in metres with equal scales.
pub fn arena(path: &Path, picture: &ArenaPicture, size: (u32, u32)) -> Result<(), PlotError> {
    render(path, size, picture)
}

/// Draws `picture` into RGB bytes of `size` = (width, height) pixels, three per pixel, rows from
/// the top (an array of shape `(height, width, 3)`), as [`arena`] would draw its PNG; nothing is
/// written. Errors name the picture `(in-memory RGB image)`.
pub fn arena_rgb(picture: &ArenaPicture, size: (u32, u32)) -> Result<Vec<u8>, PlotError> {
    render_rgb(size, picture)
}

/// Light end of the trajectory's colour ramp (first step).
const TRAIL_START: (f64, f64, f64) = (150.0, 200.0, 235.0);
/// Dark end of the trajectory's colour ramp (last step).
const TRAIL_END: (f64, f64, f64) = (0.0, 45.0, 110.0);
/// At most this many differently coloured pieces of trajectory (keeps SVG files small).
const TRAIL_PIECES: usize = 64;
/// Vertices of a full circle.
const CIRCLE_VERTICES: usize = 72;

impl Picture for ArenaPicture<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let (width, height) = root.dim_in_pixel();
        let sizes = Sizes::for_area((width, height));
        let title = if self.title.is_empty() {
            self.arena.name.as_str()
        } else {
            self.title.as_str()
        };
        let (head, body) = root.split_vertically(sizes.band(sizes.title() * 2.0, height));
        let title_style = anchored(text(sizes.title(), BLACK), HPos::Center, VPos::Center);
        head.draw_text(
            title,
            &title_style,
            ((width / 2) as i32, (sizes.title() * 1.1).round() as i32),
        )?;

        let (lo, hi) = self.extent();
        let mut ctx = equal_aspect_chart(&body, (lo, hi), sizes)?;
        self.draw_arena(&mut ctx, sizes)?;
        self.draw_overlays(&mut ctx, sizes)
    }
}

impl ArenaPicture<'_> {
    /// `(min, max)` corners of everything drawn, with a margin.
    fn extent(&self) -> ([f64; 2], [f64; 2]) {
        let (mut lo, mut hi) = self.arena.bounds;
        let body_radius = self.arena.body_radius;
        let mut include = |p: [f64; 2], r: f64| {
            if p[0].is_finite() && p[1].is_finite() {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k] - r);
                    hi[k] = hi[k].max(p[k] + r);
                }
            }
        };
        let start = self.arena.start;
        include([start.x, start.y], 3.0 * body_radius);
        self.trajectory.iter().for_each(|&p| include(p, 0.0));
        self.markers.iter().for_each(|(p, _)| include(*p, 0.0));
        self.rays.iter().for_each(|(a, b)| {
            include(*a, 0.0);
            include(*b, 0.0);
        });
        if let Some(pose) = self.robot {
            include([pose.x, pose.y], body_radius);
        }
        let pad = ((hi[0] - lo[0]).max(hi[1] - lo[1]) * 0.03).max(0.01);
        ([lo[0] - pad, lo[1] - pad], [hi[0] + pad, hi[1] + pad])
    }

    /// Walls, obstacles and the start pose.
    fn draw_arena<DB: DrawingBackend>(
        &self,
        ctx: &mut Ctx<'_, DB>,
        sizes: Sizes,
    ) -> DrawResult<DB> {
        let walls = self
            .arena
            .walls
            .iter()
            .map(|w| Polygon::new(capsule(w.a, w.b, w.thickness / 2.0), WALL_GREY.filled()));
        ctx.draw_series(walls)?;
        for obstacle in &self.arena.obstacles {
            let outline = circle(obstacle.center, obstacle.radius);
            ctx.draw_series(std::iter::once(Polygon::new(
                outline.clone(),
                OBSTACLE_GREY.filled(),
            )))?;
            ctx.draw_series(std::iter::once(PathElement::new(
                closed(outline),
                WALL_GREY.stroke_width(1),
            )))?;
        }

        let (start, body_radius) = (self.arena.start, self.arena.body_radius);
        let body = closed(circle([start.x, start.y], body_radius));
        ctx.draw_series(std::iter::once(PathElement::new(
            body,
            START_GREEN.stroke_width(1),
        )))?;
        let (c, s) = (start.theta.cos(), start.theta.sin());
        let length = 3.0 * body_radius;
        let tip = (start.x + c * length, start.y + s * length);
        let head = body_radius * 0.9;
        let back = (tip.0 - c * head, tip.1 - s * head);
        let (nx, ny) = (-s * head * 0.5, c * head * 0.5);
        ctx.draw_series(std::iter::once(PathElement::new(
            [(start.x, start.y), back],
            START_GREEN.stroke_width(sizes.line()),
        )))?;
        ctx.draw_series(std::iter::once(Polygon::new(
            [tip, (back.0 + nx, back.1 + ny), (back.0 - nx, back.1 - ny)],
            START_GREEN.filled(),
        )))?;
        Ok(())
    }

    /// Trajectory, rays, robot and markers, in that order (later ones on top).
    fn draw_overlays<DB: DrawingBackend>(
        &self,
        ctx: &mut Ctx<'_, DB>,
        sizes: Sizes,
    ) -> DrawResult<DB> {
        let trail: Vec<(f64, f64)> = self
            .trajectory
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
            .map(|p| (p[0], p[1]))
            .collect();
        if trail.len() >= 2 {
            let segments = trail.len() - 1;
            let pieces = segments.min(TRAIL_PIECES);
            for k in 0..pieces {
                let (from, to) = (k * segments / pieces, (k + 1) * segments / pieces);
                let t = if pieces == 1 {
                    1.0
                } else {
                    k as f64 / (pieces - 1) as f64
                };
                let color = ramp(t);
                ctx.draw_series(std::iter::once(PathElement::new(
                    trail[from..=to].to_vec(),
                    color.stroke_width(sizes.line()),
                )))?;
            }
        }

        let rays = self
            .rays
            .iter()
            .filter(|(a, b)| a.iter().chain(b).all(|v| v.is_finite()));
        ctx.draw_series(rays.map(|(a, b)| {
            PathElement::new([(a[0], a[1]), (b[0], b[1])], RAY_PURPLE.stroke_width(1))
        }))?;

        if let Some(pose) = self
            .robot
            .filter(|p| p.x.is_finite() && p.y.is_finite() && p.theta.is_finite())
        {
            let body_radius = self.arena.body_radius;
            let body = circle([pose.x, pose.y], body_radius);
            ctx.draw_series(std::iter::once(Polygon::new(
                body.clone(),
                WHITE.mix(0.75).filled(),
            )))?;
            ctx.draw_series(std::iter::once(PathElement::new(
                closed(body),
                BLACK.stroke_width(sizes.line()),
            )))?;
            let rim = (
                pose.x + pose.theta.cos() * body_radius,
                pose.y + pose.theta.sin() * body_radius,
            );
            ctx.draw_series(std::iter::once(PathElement::new(
                [(pose.x, pose.y), rim],
                BLACK.stroke_width(sizes.line()),
            )))?;
        }

        self.draw_markers(ctx, sizes)
    }

    /// A cross at each marker with its label on a white backing, placed beside the cross where it
    /// stays inside the frame and clear of the labels placed before it.
    fn draw_markers<DB: DrawingBackend>(
        &self,
        ctx: &mut Ctx<'_, DB>,
        sizes: Sizes,
    ) -> DrawResult<DB> {
        let style = text(sizes.note(), BLACK);
        let cross = sizes.len(6.0);
        let gap = cross + sizes.len(3.0);
        let pad = sizes.len(3.0);
        let (xs, ys) = ctx.plotting_area().get_pixel_range();
        let mut placed: Vec<(i32, i32, i32, i32)> = Vec::new();
        for (p, label) in &self.markers {
            if !(p[0].is_finite() && p[1].is_finite()) {
                continue;
            }
            let at = (p[0], p[1]);
            ctx.draw_series(std::iter::once(Cross::new(
                at,
                cross,
                MARKER_RED.stroke_width(sizes.line() + 1),
            )))?;
            if label.is_empty() {
                continue;
            }
            let (w, h) = ctx.plotting_area().estimate_text_size(label, &style)?;
            let (w, h) = (w as i32 + 2 * pad, h as i32 + 2 * pad);
            let (px, py) = ctx.backend_coord(&at);
            // Offsets of the box's top-left corner from the cross: right, left, above, below.
            let candidates = [
                (gap, -h / 2),
                (-gap - w, -h / 2),
                (-w / 2, -gap - h),
                (-w / 2, gap),
                (gap, gap),
                (gap, -gap - h),
            ];
            let boxed = |(dx, dy): (i32, i32)| (px + dx, py + dy, px + dx + w, py + dy + h);
            let inside = |b: (i32, i32, i32, i32)| {
                b.0 >= xs.start && b.2 <= xs.end && b.1 >= ys.start && b.3 <= ys.end
            };
            let clear = |b: (i32, i32, i32, i32)| {
                placed
                    .iter()
                    .all(|q| b.2 <= q.0 || q.2 <= b.0 || b.3 <= q.1 || q.3 <= b.1)
            };
            let offset = candidates
                .iter()
                .copied()
                .find(|&o| inside(boxed(o)) && clear(boxed(o)))
                .or_else(|| candidates.iter().copied().find(|&o| inside(boxed(o))))
                .unwrap_or(candidates[0]);
            placed.push(boxed(offset));
            let (dx, dy) = offset;
            let backing = Rectangle::new([(dx, dy), (dx + w, dy + h)], WHITE.mix(0.85).filled());
            let border = Rectangle::new(
                [(dx, dy), (dx + w, dy + h)],
                MARKER_RED.mix(0.6).stroke_width(1),
            );
            let words = Text::new(
                label.clone(),
                (dx + pad, dy + h / 2),
                anchored(style.clone(), HPos::Left, VPos::Center),
            );
            ctx.plotting_area()
                .draw(&(EmptyElement::at(at) + backing + border + words))?;
        }
        Ok(())
    }
}

/// A chart over `lo..hi` (metres) in `area` whose plotting frame has the aspect ratio of the data, so
/// a metre is as long on x as on y; the frame is centred in what the axes leave free.
fn equal_aspect_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    (lo, hi): ([f64; 2], [f64; 2]),
    sizes: Sizes,
) -> Result<Ctx<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let (width, height) = area.dim_in_pixel();
    let tick_style = text(sizes.tick(), BLACK);
    let x_ticks = ticks(
        (lo[0], hi[0]),
        (f64::from(width) / (sizes.tick() * 6.0)).clamp(2.0, 12.0) as usize,
    );
    let y_ticks = ticks(
        (lo[1], hi[1]),
        (f64::from(height) / (sizes.tick() * 4.0)).clamp(2.0, 12.0) as usize,
    );
    let mut widest = 0;
    for label in &y_ticks.labels {
        widest = widest.max(area.estimate_text_size(label, &tick_style)?.0);
    }
    let x_label_area = (sizes.tick() * 1.9 + sizes.axis() * 1.6).round() as i32;
    let y_label_area = (f64::from(widest) + sizes.tick() * 0.9 + sizes.axis() * 1.6).round() as i32;
    let margin = sizes.len(12.0);
    let build = |extra_x: i32, extra_y: i32| {
        ChartBuilder::on(area)
            .margin_left(margin + extra_x)
            .margin_right(margin + extra_x)
            .margin_top(sizes.len(4.0) + extra_y)
            .margin_bottom(margin + extra_y)
            .x_label_area_size(x_label_area)
            .y_label_area_size(y_label_area)
            .build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1])
    };
    // Building draws nothing (no caption): measure the frame first, then shrink it to the aspect.
    let (frame_w, frame_h) = build(0, 0)?.plotting_area().dim_in_pixel();
    let (span_x, span_y) = (hi[0] - lo[0], hi[1] - lo[1]);
    let metres_per_px =
        (span_x / f64::from(frame_w.max(1))).max(span_y / f64::from(frame_h.max(1)));
    let extra_x = ((f64::from(frame_w) - span_x / metres_per_px) / 2.0)
        .floor()
        .max(0.0) as i32;
    let extra_y = ((f64::from(frame_h) - span_y / metres_per_px) / 2.0)
        .floor()
        .max(0.0) as i32;
    let mut ctx = build(extra_x, extra_y)?;

    let (x_step, y_step) = (x_ticks.step, y_ticks.step);
    let x_format = move |v: &f64| tick_label(*v, x_step);
    let y_format = move |v: &f64| tick_label(*v, y_step);
    ctx.configure_mesh()
        .x_labels(x_ticks.count)
        .y_labels(y_ticks.count)
        .x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(tick_style)
        .axis_desc_style(text(sizes.axis(), BLACK))
        .bold_line_style(BLACK.mix(0.10))
        .light_line_style(BLACK.mix(0.03))
        .axis_style(BLACK.mix(0.8))
        .draw()?;
    Ok(ctx)
}

/// The outline of the points within `radius` of segment `a`-`b`: half circles around `b` and `a`
/// joined by the two sides.
fn capsule(a: [f64; 2], b: [f64; 2], radius: f64) -> Vec<(f64, f64)> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let along = dy.atan2(dx);
    let half = CIRCLE_VERTICES / 2;
    let arc = |c: [f64; 2], from: f64| {
        (0..=half).map(move |k| {
            let phi = from - PI * k as f64 / half as f64;
            (c[0] + radius * phi.cos(), c[1] + radius * phi.sin())
        })
    };
    // Around b from its left side (+90 degrees from the wall's direction) clockwise to its right
    // side, then around a from its right side on to its left side.
    arc(b, along + PI / 2.0)
        .chain(arc(a, along - PI / 2.0))
        .collect()
}

/// The outline of the disc of `radius` around `center`, not closed.
fn circle(center: [f64; 2], radius: f64) -> Vec<(f64, f64)> {
    (0..CIRCLE_VERTICES)
        .map(|k| {
            let phi = 2.0 * PI * k as f64 / CIRCLE_VERTICES as f64;
            (
                center[0] + radius * phi.cos(),
                center[1] + radius * phi.sin(),
            )
        })
        .collect()
}

/// `outline` with its first point repeated at the end, for drawing it as a path.
fn closed(mut outline: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    if let Some(&first) = outline.first() {
        outline.push(first);
    }
    outline
}

/// The trajectory colour at `t` in `0..=1` (0 = first step).
fn ramp(t: f64) -> RGBColor {
    let mix = |a: f64, b: f64| (a + (b - a) * t.clamp(0.0, 1.0)).round() as u8;
    RGBColor(
        mix(TRAIL_START.0, TRAIL_END.0),
        mix(TRAIL_START.1, TRAIL_END.1),
        mix(TRAIL_START.2, TRAIL_END.2),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distance_to_segment(p: (f64, f64), a: [f64; 2], b: [f64; 2]) -> f64 {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let t = (((p.0 - a[0]) * dx + (p.1 - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        ((p.0 - a[0] - t * dx).powi(2) + (p.1 - a[1] - t * dy).powi(2)).sqrt()
    }

    #[test]
    fn capsule_outline_lies_at_half_thickness_from_the_centre_line() {
        let (a, b) = ([0.1, 0.2], [0.7, -0.3]);
        let outline = capsule(a, b, 0.01);
        assert_eq!(outline.len(), CIRCLE_VERTICES + 2);
        for p in outline {
            assert!((distance_to_segment(p, a, b) - 0.01).abs() < 1e-12, "{p:?}");
        }
    }

    #[test]
    fn capsule_winds_one_way() {
        // Shoelace area of an axis-aligned capsule: the rectangle plus one full disc.
        let outline = capsule([0.0, 0.0], [1.0, 0.0], 0.1);
        let n = outline.len();
        let area: f64 = (0..n)
            .map(|i| outline[i].0 * outline[(i + 1) % n].1 - outline[(i + 1) % n].0 * outline[i].1)
            .sum::<f64>()
            / 2.0;
        assert!((area.abs() - (0.2 + PI * 0.01)).abs() < 1e-3, "{area}");
    }

    #[test]
    fn trajectory_ramp_runs_light_to_dark() {
        let brightness = |c: RGBColor| u32::from(c.0) + u32::from(c.1) + u32::from(c.2);
        assert!(brightness(ramp(0.0)) > brightness(ramp(0.5)));
        assert!(brightness(ramp(0.5)) > brightness(ramp(1.0)));
    }
}
