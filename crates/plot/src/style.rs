//! Colours, text sizes and tick labels shared by every picture.
//!
//! Sizes scale with the picture (or panel) so a 600-pixel-high chart and a 1200-pixel-high one look
//! alike; no text is ever smaller than [`MIN_FONT_PX`].

use plotters::coord::ranged1d::Ranged as _;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::font::FONT;

/// The Okabe-Ito palette as `[r, g, b]`, reordered so the first colours read best on white: blue,
/// vermillion, bluish green, reddish purple, orange, sky blue, black, yellow. Series `i` of a line
/// chart is drawn in `PALETTE[i % 8]`.
pub const PALETTE: [[u8; 3]; 8] = [
    [0x00, 0x72, 0xB2],
    [0xD5, 0x5E, 0x00],
    [0x00, 0x9E, 0x73],
    [0xCC, 0x79, 0xA7],
    [0xE6, 0x9F, 0x00],
    [0x56, 0xB4, 0xE9],
    [0x00, 0x00, 0x00],
    [0xF0, 0xE4, 0x42],
];

/// The colour of series `index`: `PALETTE[index % PALETTE.len()]`.
pub fn palette_color(index: usize) -> [u8; 3] {
    PALETTE[index % PALETTE.len()]
}

/// [`palette_color`] as a plotters colour.
pub(crate) fn series_color(index: usize) -> RGBColor {
    let [r, g, b] = palette_color(index);
    RGBColor(r, g, b)
}

/// Vermillion, for failure markers.
pub(crate) const MARKER_RED: RGBColor = RGBColor(0xD5, 0x5E, 0x00);
/// Bluish green, for the start pose.
pub(crate) const START_GREEN: RGBColor = RGBColor(0x00, 0x9E, 0x73);
/// Reddish purple, for sensor rays.
pub(crate) const RAY_PURPLE: RGBColor = RGBColor(0xCC, 0x79, 0xA7);
/// Grey of vertical markers and their labels.
pub(crate) const MARKER_GREY: RGBColor = RGBColor(0x60, 0x60, 0x60);
/// Walls.
pub(crate) const WALL_GREY: RGBColor = RGBColor(0x40, 0x40, 0x40);
/// Obstacle fill.
pub(crate) const OBSTACLE_GREY: RGBColor = RGBColor(0x90, 0x90, 0x90);

/// The smallest text drawn, pixels.
pub(crate) const MIN_FONT_PX: f64 = 12.0;

/// Text and line sizes for one picture or panel of `width` x `height` pixels.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sizes {
    /// 1.0 for a 650 x 490 picture; grows with the shorter side (width counted as 3/4 of it).
    pub scale: f64,
}

impl Sizes {
    /// Sizes for an area of `(width, height)` pixels.
    pub fn for_area((width, height): (u32, u32)) -> Sizes {
        let short = f64::from(width).min(f64::from(height) * 4.0 / 3.0);
        Sizes {
            scale: (short / 650.0).clamp(0.5, 3.0),
        }
    }

    fn px(self, base: f64) -> f64 {
        (base * self.scale).max(MIN_FONT_PX)
    }

    /// Chart title, pixels.
    pub fn title(self) -> f64 {
        self.px(22.0)
    }
    /// Axis descriptions ("generation", "x (m)"), pixels.
    pub fn axis(self) -> f64 {
        self.px(17.0)
    }
    /// Tick labels and legend entries, pixels.
    pub fn tick(self) -> f64 {
        self.px(14.0)
    }
    /// Marker labels, pixels.
    pub fn note(self) -> f64 {
        self.px(13.0)
    }
    /// Width of data lines, pixels.
    pub fn line(self) -> u32 {
        (2.0 * self.scale).round().max(2.0) as u32
    }
    /// Width of marker lines, pixels.
    pub fn thin(self) -> u32 {
        (1.2 * self.scale).round().max(1.0) as u32
    }
    /// The height of a title band of `base` pixels (already scaled), but at most a third of an
    /// area `height` pixels high, so what is left below is never empty.
    pub fn band(self, base: f64, height: u32) -> i32 {
        base.round().min(f64::from(height) / 3.0).max(0.0) as i32
    }
    /// A length in pixels scaled like the text.
    pub fn len(self, base: f64) -> i32 {
        (base * self.scale).round().max(1.0) as i32
    }
}

/// A text style in the crate's font.
pub(crate) fn text(size_px: f64, color: RGBColor) -> TextStyle<'static> {
    let mut style = TextStyle::from((FONT, size_px).into_font());
    style.color = color.to_backend_color();
    style
}

/// `style` anchored at `h`, `v`.
pub(crate) fn anchored(style: TextStyle<'static>, h: HPos, v: VPos) -> TextStyle<'static> {
    style.pos(Pos::new(h, v))
}

/// A tick label for `value` on an axis whose ticks are `step` apart: as many decimals as the step
/// needs, no "-0".
pub(crate) fn tick_label(value: f64, step: f64) -> String {
    let magnitude = value.abs().max(step.abs());
    if magnitude != 0.0 && !(1e-4..1e7).contains(&magnitude) {
        return format!("{value:.1e}");
    }
    let decimals = if step > 0.0 && step.is_finite() {
        (0..=8)
            .find(|&d| {
                let scaled = step * 10f64.powi(d);
                (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
            })
            .unwrap_or(8) as usize
    } else {
        2
    };
    let label = format!("{value:.decimals$}");
    if label
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        label.trim_start_matches('-').to_string()
    } else {
        label
    }
}

/// Tick positions on one axis of `(low, high)` with at most `count` ticks, as plotters' mesh will
/// place them: their spacing and labels.
pub(crate) struct Ticks {
    pub count: usize,
    pub step: f64,
    pub labels: Vec<String>,
}

pub(crate) fn ticks((lo, hi): (f64, f64), count: usize) -> Ticks {
    let points = RangedCoordf64::from(lo..hi).key_points(count);
    let step = match points.as_slice() {
        [a, b, ..] => b - a,
        _ => hi - lo,
    };
    let labels = points.iter().map(|v| tick_label(*v, step)).collect();
    Ticks {
        count,
        step,
        labels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(value: f64, step: f64, expected: &str) {
        assert_eq!(
            tick_label(value, step),
            expected,
            "tick_label({value}, {step})"
        );
    }

    #[test]
    fn tick_labels_have_the_decimals_of_the_step() {
        check(0.0, 0.2, "0.0");
        check(0.4, 0.2, "0.4");
        check(-0.0, 0.5, "0.0");
        check(-1e-17, 0.1, "0.0");
        check(150.0, 50.0, "150");
        check(1000.0, 200.0, "1000");
        check(0.125, 0.025, "0.125");
        check(2.0e8, 1.0e8, "2.0e8");
    }

    #[test]
    fn palette_wraps_around() {
        assert_eq!(palette_color(0), palette_color(8));
        assert_ne!(palette_color(0), palette_color(1));
    }
}
