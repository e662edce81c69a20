//! Boxes and arrows: a drawing laid out by the caller, written as SVG or PNG.
//!
//! A [`Diagram`] is finished geometry in pixels (x to the right, y down): boxes with stripes,
//! rules and text, arrows as chains of cubic Bézier curves with a label, free-standing notes. This
//! module decides nothing about placement; it only draws, the same picture in both formats. The
//! caller measures its text with [`text_width`] (the embedded font's advances, the ones the PNG is
//! drawn with) to size its boxes.
//!
//! Here: the types, the font's metrics and the geometry both formats share (an arrow's head,
//! what is drawable); `svg` writes the SVG, `draw` draws the PNG.
//!
//! Invariants:
//! * Element order is drawing order: notes, then arrows (line, head, label), then boxes, so a
//!   box covers the ends of the arrows that meet it.
//! * The SVG is written by hand (`svg`), not through plotters, so that every box and arrow is one
//!   `<g>` whose `id` is the caller's ([`DiagramBox::id`], [`Arrow::id`]); ids are written as
//!   given (escaped), and it is the caller's business to keep them unique.
//! * An arrow's head is a triangle whose tip is the end of its last curve; the line stops at the
//!   head's base, so a wide line never pokes out past the tip. Both formats share that geometry.
//! * Anything with a non-finite coordinate or size is left out of the picture, never drawn
//!   broken; text is escaped for XML.

mod draw;
mod svg;

use std::path::Path;

use ab_glyph::{Font as _, ScaleFont as _};

use crate::PlotError;
use crate::font::{advance, font};
use crate::output::render_own_svg;

pub use svg::diagram_svg;

/// A colour as `[r, g, b]`.
pub type Rgb = [u8; 3];

/// Where a text stands relative to its `x`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    /// The text starts at `x`.
    Start,
    /// The text is centred on `x`.
    Middle,
    /// The text ends at `x`.
    End,
}

/// One line of text. `y` is the middle of its capital letters, so a text centred on a row's
/// middle looks centred whatever its descenders; `size` is the font size as SVG means it (the
/// em), in both formats.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Pixels from the left, interpreted by `anchor`.
    pub x: f64,
    /// Pixels from the top: the middle of the capital letters.
    pub y: f64,
    /// The text, one line.
    pub text: String,
    /// Font size, pixels.
    pub size: f64,
    /// Text colour.
    pub color: Rgb,
    /// How the text stands relative to `x`.
    pub anchor: Anchor,
}

/// A filled horizontal stripe across a box (a header, a highlighted row).
#[derive(Clone, Debug, PartialEq)]
pub struct Stripe {
    /// Top of the stripe, pixels from the top of the picture.
    pub y: f64,
    /// Height, pixels.
    pub height: f64,
    /// Fill colour.
    pub fill: Rgb,
}

/// A rectangle with content, drawn as one group named `id`.
#[derive(Clone, Debug, PartialEq)]
pub struct DiagramBox {
    /// The group's id in the SVG (`id="..."`).
    pub id: String,
    /// Left edge, pixels.
    pub x: f64,
    /// Top edge, pixels.
    pub y: f64,
    /// Width, pixels.
    pub width: f64,
    /// Height, pixels.
    pub height: f64,
    /// Background.
    pub fill: Rgb,
    /// Outline colour.
    pub stroke: Rgb,
    /// Outline width, pixels.
    pub stroke_width: f64,
    /// Stripes drawn over the background, across the full width.
    pub stripes: Vec<Stripe>,
    /// Horizontal lines across the box at these heights (pixels from the top of the picture),
    /// in the outline's colour, one pixel wide.
    pub rules: Vec<f64>,
    /// The text, drawn last.
    pub labels: Vec<Label>,
}

/// A line from `start` through cubic Bézier curves, with an arrowhead at its end.
#[derive(Clone, Debug, PartialEq)]
pub struct Arrow {
    /// The group's id in the SVG (`id="..."`).
    pub id: String,
    /// Where the line starts.
    pub start: [f64; 2],
    /// Each curve as its two control points and its end; the next curve starts there. An
    /// arrow without curves is not drawn.
    pub curves: Vec<[[f64; 2]; 3]>,
    /// Line width, pixels.
    pub width: f64,
    /// Line and head colour.
    pub color: Rgb,
    /// Text beside the line, on a background of the picture's colour so that lines crossing it
    /// do not hide it.
    pub label: Option<Label>,
}

/// A finished drawing. See the module documentation.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagram {
    /// Width of the picture, pixels.
    pub width: f64,
    /// Height of the picture, pixels.
    pub height: f64,
    /// Background colour.
    pub background: Rgb,
    /// Free text: a title, a legend.
    pub notes: Vec<Label>,
    /// Drawn before the boxes.
    pub arrows: Vec<Arrow>,
    /// Drawn last.
    pub boxes: Vec<DiagramBox>,
}

/// The scale `ab_glyph` (and so plotters' bitmap text) takes for a font size of `size` pixels
/// as SVG and CSS mean it, the em: `ab_glyph` scales the font's whole height (ascent to descent,
/// 1.16 em in DejaVu Sans) to its scale instead.
fn glyph_scale(size: f64) -> f64 {
    font().map_or(size, |font| {
        let em = font.units_per_em().unwrap_or(2048.0);
        size * f64::from(font.height_unscaled()) / f64::from(em)
    })
}

/// The advance width of `text` at a font size of `size` pixels in the embedded DejaVu Sans,
/// kerning included: how wide both formats draw it (an SVG viewer without DejaVu Sans
/// substitutes a similar font).
pub fn text_width(text: &str, size: f64) -> f64 {
    // Without the font (cannot happen with the shipped one) a generous estimate keeps layouts
    // usable.
    advance(text, glyph_scale(size)).unwrap_or(text.chars().count() as f64 * size * 0.65)
}

/// The height of the embedded font's capital letters at a font size of `size` pixels.
fn cap_height(size: f64) -> f64 {
    font()
        .and_then(|font| {
            let scaled = font.as_scaled(glyph_scale(size) as f32);
            font.outline_glyph(scaled.scaled_glyph('H'))
                .map(|g| f64::from(-g.px_bounds().min.y))
        })
        .unwrap_or(size * 0.73)
}

/// Writes `diagram` to `path`: `.svg` as [`diagram_svg`] writes it, `.png` drawn through plotters
/// at one pixel per unit, atomically like every picture of this crate.
pub fn diagram(path: &Path, diagram: &Diagram) -> Result<(), PlotError> {
    let size = |v: f64| {
        if v.is_finite() && v >= 1.0 {
            v.ceil().min(f64::from(u32::MAX)) as u32
        } else {
            0
        }
    };
    render_own_svg(
        path,
        (size(diagram.width), size(diagram.height)),
        || diagram_svg(diagram),
        diagram,
    )
}

/// Where an arrow's line stops and the triangle of its head: the tip is the end of the last
/// curve, the base is a head length back along the curve's final direction. `None` if the arrow
/// has no curves, a non-finite point, or no direction at its end.
fn head(arrow: &Arrow) -> Option<([f64; 2], [[f64; 2]; 3])> {
    let last = arrow.curves.last()?;
    let points = std::iter::once(&arrow.start).chain(arrow.curves.iter().flatten());
    if !points.clone().all(|p| p[0].is_finite() && p[1].is_finite()) || !arrow.width.is_finite() {
        return None;
    }
    let tip = last[2];
    // The final direction: from the last control point that differs from the tip.
    let before = [last[1], last[0]]
        .into_iter()
        .chain(arrow.curves.iter().rev().skip(1).map(|c| c[2]))
        .chain(std::iter::once(arrow.start))
        .find(|p| (p[0] - tip[0]).hypot(p[1] - tip[1]) > 1e-6)?;
    let (dx, dy) = (tip[0] - before[0], tip[1] - before[1]);
    let norm = dx.hypot(dy);
    let (ux, uy) = (dx / norm, dy / norm);
    let length = 7.0 + 2.0 * arrow.width.max(0.0);
    let half = length * 0.4;
    let base = [tip[0] - ux * length, tip[1] - uy * length];
    let corners = [
        tip,
        [base[0] - uy * half, base[1] + ux * half],
        [base[0] + uy * half, base[1] - ux * half],
    ];
    Some((base, corners))
}

/// The arrow's curves with the last one ending at `end` instead of the tip (its second control
/// point moved by as much, so that the curve keeps its direction).
fn curves_ending_at(arrow: &Arrow, end: [f64; 2]) -> Vec<[[f64; 2]; 3]> {
    let mut curves = arrow.curves.clone();
    if let Some(last) = curves.last_mut() {
        let shift = [end[0] - last[2][0], end[1] - last[2][1]];
        last[1] = [last[1][0] + shift[0], last[1][1] + shift[1]];
        last[2] = end;
    }
    curves
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

fn label_ok(label: &Label) -> bool {
    finite(&[label.x, label.y, label.size]) && label.size > 0.0 && !label.text.is_empty()
}

fn box_ok(b: &DiagramBox) -> bool {
    finite(&[b.x, b.y, b.width, b.height, b.stroke_width]) && b.width > 0.0 && b.height > 0.0
}

/// The rectangle behind an arrow's label: the text's extent with a small margin.
fn label_backdrop(label: &Label) -> [f64; 4] {
    let width = text_width(&label.text, label.size);
    let left = match label.anchor {
        Anchor::Start => label.x,
        Anchor::Middle => label.x - width / 2.0,
        Anchor::End => label.x - width,
    };
    let pad = 2.0;
    let half = label.size * 0.6;
    [left - pad, label.y - half, width + 2.0 * pad, 2.0 * half]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arrow(curves: Vec<[[f64; 2]; 3]>) -> Arrow {
        Arrow {
            id: "a".into(),
            start: [0.0, 0.0],
            curves,
            width: 1.0,
            color: [0, 0, 0],
            label: None,
        }
    }

    #[test]
    fn head_points_along_the_last_direction_with_its_tip_at_the_end() {
        let a = arrow(vec![[[0.0, 10.0], [0.0, 20.0], [0.0, 30.0]]]);
        let (base, [tip, left, right]) = head(&a).unwrap();
        assert_eq!(tip, [0.0, 30.0]);
        assert!((base[0]).abs() < 1e-9 && base[1] < 30.0);
        assert!((left[1] - base[1]).abs() < 1e-9 && (right[1] - base[1]).abs() < 1e-9);
        assert!(
            (left[0] + right[0]).abs() < 1e-9,
            "symmetric about the line"
        );
        // A curve whose last control point sits on its end still has a direction.
        let a = arrow(vec![[[10.0, 0.0], [20.0, 0.0], [20.0, 0.0]]]);
        let (base, _) = head(&a).unwrap();
        assert!(base[0] < 20.0 && base[1].abs() < 1e-9);
        // Nothing to draw: no curves, no length, a NaN.
        assert!(head(&arrow(vec![])).is_none());
        assert!(head(&arrow(vec![[[0.0, 0.0]; 3]])).is_none());
        assert!(head(&arrow(vec![[[f64::NAN, 0.0], [1.0, 1.0], [2.0, 2.0]]])).is_none());
    }

    #[test]
    fn text_width_grows_with_the_text_and_the_size() {
        let w = text_width("sensor 3", 12.0);
        assert!(w > 30.0 && w < 80.0, "{w}");
        assert!(text_width("sensor 3 ≥ 512", 12.0) > w);
        assert!((text_width("sensor 3", 24.0) - 2.0 * w).abs() < 0.5);
        assert_eq!(text_width("", 12.0), 0.0);
    }
}
