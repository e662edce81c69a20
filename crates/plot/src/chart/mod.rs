//! Line charts: [`LineChart`] drawn alone ([`line_chart`]) or as a grid of panels ([`panels`]); and
//! interval charts ([`IntervalChart`], [`interval_chart`]), which share their marker labels and
//! window helpers.
//!
//! Invariants: series `i` is drawn in [`palette_color`](crate::palette_color)`(i)`; everything is
//! clipped to the plotting area (a fixed `y_range` never lets a curve run over the axes); a line
//! chart's legend goes into the corner the curves cross least, an interval chart's below the frame.
//!
//! # Files
//! - `mod.rs`: [`Series`], [`LineChart`], [`line_chart`], [`panels`] and the two pictures they
//!   render (one chart filling the picture, a grid of charts under a title).
//! - `draw.rs`: one chart drawn into an area: title, axes, bands, marker lines, curves, legend.
//! - `interval.rs`: [`IntervalChart`] and [`interval_chart`]: rows of points with whiskers, its
//!   own layout (label column, legend below the frame) and drawing; `interval_tests.rs` its
//!   unit tests.
//! - `labels.rs`: text that must fit (a label's width, a label cut with "…", legend rows).
//! - `markers.rs`: the labels of the vertical markers, stacked in rows above the frame.
//! - `window.rs`: the data window and what is cut to it: finite points, bands, the legend's
//!   corner, polyline and polygon clipping.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::PlotError;
use crate::output::{DrawResult, Picture, render};
use crate::style::{Sizes, anchored, text};

mod draw;
mod interval;
mod labels;
mod markers;
mod window;

use draw::draw_chart;
pub use interval::{Interval, IntervalChart, IntervalSeries, interval_chart};

/// One named curve: `(x, y)` points in increasing x order. Non-finite points are skipped.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    /// Legend entry (an empty name gets no legend entry).
    pub name: String,
    /// The points, joined in this order.
    pub points: Vec<(f64, f64)>,
}

/// A chart of curves over a common x axis, e.g. the best fitness per generation of each configuration.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineChart {
    /// Drawn above the chart (nothing if empty).
    pub title: String,
    /// Description under the x axis, e.g. "generation".
    pub x_label: String,
    /// Description beside the y axis, e.g. "best fitness".
    pub y_label: String,
    /// The curves; series `i` gets palette colour `i`.
    pub series: Vec<Series>,
    /// Fixed `(low, high)` of the y axis; `None` (or a range that is empty or not finite) fits the
    /// data, bands included, with a 5 % margin.
    pub y_range: Option<(f64, f64)>,
    /// `(x, label)`: a dashed grey vertical line at `x` with `label` just above the frame at its
    /// top (e.g. the time a sensor fails); labels that would overlap stack in rows. Markers outside
    /// the x range of the data widen it; an empty label draws the line alone.
    pub vertical_markers: Vec<(f64, String)>,
    /// Optional spread bands: `band[i].points` are `(x, spread)` and shade `y ± spread` around
    /// series `i` (its y linearly interpolated at each x), in the series' colour. May be shorter than
    /// `series` or empty; `band[i].name` is not used.
    pub band: Vec<Series>,
}

/// Draws one chart into one file (`.svg` or `.png` by extension) of `size` = (width, height) pixels.
pub fn line_chart(path: &Path, chart: &LineChart, size: (u32, u32)) -> Result<(), PlotError> {
    render(path, size, &Single(chart))
}

/// Draws `charts` as panels in a grid of `columns` columns (rows as needed, filled row by row) under
/// the overall `title`, into one file of `size` = (width, height) pixels.
pub fn panels(
    path: &Path,
    title: &str,
    charts: &[LineChart],
    columns: usize,
    size: (u32, u32),
) -> Result<(), PlotError> {
    if columns == 0 {
        return Err(PlotError::NoColumns {
            path: path.to_path_buf(),
        });
    }
    render(
        path,
        size,
        &Grid {
            title,
            charts,
            columns,
        },
    )
}

/// A chart that fills the picture.
struct Single<'a>(&'a LineChart);

impl Picture for Single<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        draw_chart(root, self.0)
    }
}

/// Charts in a grid under a title.
struct Grid<'a> {
    title: &'a str,
    charts: &'a [LineChart],
    columns: usize,
}

impl Picture for Grid<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let (width, height) = root.dim_in_pixel();
        let sizes = Sizes::for_area((width, height));
        let body = if self.title.is_empty() {
            root.clone()
        } else {
            let title_px = sizes.title();
            let (head, body) = root.split_vertically(sizes.band(title_px * 2.0, height));
            let style = anchored(text(title_px, BLACK), HPos::Center, VPos::Center);
            head.draw_text(
                self.title,
                &style,
                ((width / 2) as i32, (title_px * 1.1).round() as i32),
            )?;
            body
        };
        let rows = self.charts.len().div_ceil(self.columns).max(1);
        for (cell, chart) in body
            .split_evenly((rows, self.columns))
            .iter()
            .zip(self.charts)
        {
            draw_chart(cell, chart)?;
        }
        Ok(())
    }
}
