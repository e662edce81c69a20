//! The PNG drawing of diagrams, through plotters: [`Picture`] for [`Diagram`], at one pixel per
//! unit.
//!
//! Invariants: the same elements in the same order as the SVG (notes, arrows, boxes), with the
//! same head geometry and the same tests for what is left out; curves are flattened into
//! `CURVE_PIECES` straight pieces and every point is rounded to the nearest pixel.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::{
    Anchor, Diagram, Label, Rgb, box_ok, curves_ending_at, finite, glyph_scale, head,
    label_backdrop, label_ok,
};
use crate::output::{DrawResult, Picture};
use crate::style::{anchored, text};

/// Points along a cubic Bézier curve from `p0`, `pieces` of them (the end included, `p0` not).
fn flatten(p0: [f64; 2], curve: &[[f64; 2]; 3], pieces: usize) -> impl Iterator<Item = [f64; 2]> {
    let [p1, p2, p3] = *curve;
    (1..=pieces).map(move |i| {
        let t = i as f64 / pieces as f64;
        let u = 1.0 - t;
        let (a, b, c, d) = (u * u * u, 3.0 * u * u * t, 3.0 * u * t * t, t * t * t);
        [
            a * p0[0] + b * p1[0] + c * p2[0] + d * p3[0],
            a * p0[1] + b * p1[1] + c * p2[1] + d * p3[1],
        ]
    })
}

fn rgb([r, g, b]: Rgb) -> RGBColor {
    RGBColor(r, g, b)
}

fn px(p: [f64; 2]) -> (i32, i32) {
    (p[0].round() as i32, p[1].round() as i32)
}

fn draw_label<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, label: &Label) -> DrawResult<DB> {
    if !label_ok(label) {
        return Ok(());
    }
    let h = match label.anchor {
        Anchor::Start => HPos::Left,
        Anchor::Middle => HPos::Center,
        Anchor::End => HPos::Right,
    };
    let style = anchored(
        text(glyph_scale(label.size), rgb(label.color)),
        h,
        VPos::Center,
    );
    root.draw_text(&label.text, &style, px([label.x, label.y]))
}

/// Pieces per Bézier curve in the PNG: smooth at the lengths an arrow between boxes has.
const CURVE_PIECES: usize = 16;

impl Picture for Diagram {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&rgb(self.background))?;
        for note in &self.notes {
            draw_label(root, note)?;
        }
        for arrow in &self.arrows {
            let Some((base, corners)) = head(arrow) else {
                continue;
            };
            let color = rgb(arrow.color);
            let mut points = vec![px(arrow.start)];
            let mut from = arrow.start;
            for curve in curves_ending_at(arrow, base) {
                points.extend(flatten(from, &curve, CURVE_PIECES).map(px));
                from = curve[2];
            }
            let width = arrow.width.max(0.0).round().max(1.0) as u32;
            root.draw(&PathElement::new(points, color.stroke_width(width)))?;
            root.draw(&Polygon::new(corners.map(px).to_vec(), color.filled()))?;
            if let Some(label) = arrow.label.as_ref().filter(|l| label_ok(l)) {
                let [x, y, w, h] = label_backdrop(label);
                root.draw(&Rectangle::new(
                    [px([x, y]), px([x + w, y + h])],
                    rgb(self.background).mix(0.85).filled(),
                ))?;
                draw_label(root, label)?;
            }
        }
        for b in self.boxes.iter().filter(|b| box_ok(b)) {
            let (left, right) = (b.x, b.x + b.width);
            root.draw(&Rectangle::new(
                [px([left, b.y]), px([right, b.y + b.height])],
                rgb(b.fill).filled(),
            ))?;
            for stripe in b.stripes.iter().filter(|s| finite(&[s.y, s.height])) {
                root.draw(&Rectangle::new(
                    [px([left, stripe.y]), px([right, stripe.y + stripe.height])],
                    rgb(stripe.fill).filled(),
                ))?;
            }
            for &y in b.rules.iter().filter(|y| y.is_finite()) {
                root.draw(&PathElement::new(
                    vec![px([left, y]), px([right, y])],
                    rgb(b.stroke).stroke_width(1),
                ))?;
            }
            let outline = b.stroke_width.max(0.0).round().max(1.0) as u32;
            root.draw(&Rectangle::new(
                [px([left, b.y]), px([right, b.y + b.height])],
                rgb(b.stroke).stroke_width(outline),
            ))?;
            for label in &b.labels {
                draw_label(root, label)?;
            }
        }
        Ok(())
    }
}
