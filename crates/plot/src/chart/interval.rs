//! Interval ("forest") charts: [`IntervalChart`] drawn by [`interval_chart`]. Categories are rows
//! from top to bottom, labelled left of the frame; the value axis is horizontal; each series puts at
//! most one point per row, a filled disc at its value with a capped whisker from its low to its
//! high end.
//!
//! # Invariants
//! - Series `i` (its points and its legend entry) is drawn in `series_color(i)`; a named series
//!   gets exactly one legend entry, even with nothing to show.
//! - With `dodge`, series `i` sits at the same height in every row (series 0 at the top), so a
//!   series reads as a column of points; without it every point sits on the row's centre.
//! - The label column is as wide as the widest category label, but at most 60 % of the picture;
//!   a label that does not fit is cut and ends in "…". A chart of many rows gets smaller text
//!   throughout (at most down to the smallest scale of `Sizes`) until labels of the tick labels'
//!   size fit its rows; beyond that the labels alone shrink, never below the crate's smallest text.
//! - The legend goes below the frame (wrapped in rows, centred), so it never covers a point; the
//!   reference lines' labels go above it, stacked as a line chart's markers.
//! - A point with a non-finite value is not drawn; a non-finite end of its whisker is left out
//!   (the whisker then runs from the value to the other end). Nothing non-finite reaches the axes,
//!   and whiskers, band and lines are cut to the x window.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::PlotError;
use crate::output::{DrawResult, Picture, render};
use crate::style::{
    MARKER_GREY, MIN_FONT_PX, Sizes, anchored, series_color, text, tick_label, ticks,
};

use super::labels::{fit_label, width_of, wrap};
use super::markers::{draw_marker_labels, layout_marker_labels, marker_row_height};
use super::window::{span, widen};

/// A point with its interval, e.g. a mean and its 95 % bootstrap interval.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Interval {
    /// Where the point's disc is drawn.
    pub value: f64,
    /// The interval's lower end, where the whisker's left cap is drawn.
    pub low: f64,
    /// The interval's upper end, where the whisker's right cap is drawn.
    pub high: f64,
}

/// One named set of points, at most one per category of its [`IntervalChart`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IntervalSeries {
    /// Legend entry (an empty name gets no legend entry).
    pub name: String,
    /// One entry per category, in the chart's order; `None` puts no point in that row.
    pub points: Vec<Option<Interval>>,
}

/// A horizontal interval ("forest") chart: a row per category, a point with its whisker per series
/// and row, e.g. an effect size and its 95 % interval per claim, or a mean reward per arena and
/// configuration.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IntervalChart {
    /// Drawn above the chart (nothing if empty).
    pub title: String,
    /// Description under the x axis, e.g. "A12".
    pub x_label: String,
    /// The rows' labels, top to bottom. Must not be empty.
    pub categories: Vec<String>,
    /// The series; series `i` gets palette colour `i`, and each must have exactly one entry per
    /// category.
    pub series: Vec<IntervalSeries>,
    /// Fixed `(low, high)` of the x axis; `None` (or a range that is empty or not finite) fits the
    /// points and their whiskers, the reference lines and the band, with a 5 % margin.
    pub x_range: Option<(f64, f64)>,
    /// `(x, label)`: a dashed grey vertical line at `x` across all rows, with `label` just above
    /// the frame (labels that would overlap stack in rows); an empty label draws the line alone.
    pub reference_lines: Vec<(f64, String)>,
    /// `(from, to, label)`: a light grey band shading `from..to` across all rows (e.g. "no
    /// meaningful effect"), with `label` as its legend entry (none if empty).
    pub band: Option<(f64, f64, String)>,
    /// `true`: the series' points in a row are spread over its height so that they do not
    /// overlap (series 0 at the top); `false`: all sit on the row's centre (for series that never
    /// share a row).
    pub dodge: bool,
}

/// Draws `chart` into one file (`.svg` or `.png` by extension) of `size` = (width, height) pixels.
///
/// An empty `categories` is [`PlotError::NoCategories`]; a series with a number of points other
/// than the number of categories is [`PlotError::SeriesLength`].
pub fn interval_chart(
    path: &Path,
    chart: &IntervalChart,
    size: (u32, u32),
) -> Result<(), PlotError> {
    check_shape(path, chart)?;
    render(path, size, &Forest(chart))
}

/// Refuses a chart without rows, or with a series that does not have one entry per row.
fn check_shape(path: &Path, chart: &IntervalChart) -> Result<(), PlotError> {
    if chart.categories.is_empty() {
        return Err(PlotError::NoCategories {
            path: path.to_path_buf(),
        });
    }
    for (index, series) in chart.series.iter().enumerate() {
        if series.points.len() != chart.categories.len() {
            return Err(PlotError::SeriesLength {
                path: path.to_path_buf(),
                index,
                name: series.name.clone(),
                points: series.points.len(),
                categories: chart.categories.len(),
            });
        }
    }
    Ok(())
}

/// An interval chart that fills the picture.
struct Forest<'a>(&'a IntervalChart);

impl Picture for Forest<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        draw_forest(root, self.0)
    }
}

/// Light grey of the band.
const BAND_GREY: RGBColor = RGBColor(0xDD, 0xDD, 0xDD);
/// Share of a row's height the dodged points spread over.
const DODGE_SPREAD: f64 = 0.8;
/// Most of the picture's width the label column may take.
const LABEL_COLUMN_SHARE: f64 = 0.6;

/// The x window: the fixed range if usable, else everything drawn with a 5 % margin. Never empty,
/// always finite.
fn x_window(chart: &IntervalChart) -> (f64, f64) {
    if let Some((lo, hi)) = chart.x_range
        && lo.is_finite()
        && hi.is_finite()
        && lo < hi
    {
        return (lo, hi);
    }
    let points = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().flatten())
        .filter(|p| p.value.is_finite())
        .flat_map(|p| [p.value, p.low, p.high]);
    let lines = chart.reference_lines.iter().map(|(x, _)| *x);
    let band = chart.band.iter().flat_map(|(a, b, _)| [*a, *b]);
    span(points.chain(lines).chain(band).filter(|x| x.is_finite())).map_or(
        (0.0, 1.0),
        |(lo, hi)| {
            let wide = widen(lo, hi, 0.05);
            // Values near the largest float would widen to infinity: then the span alone.
            if wide.0.is_finite() && wide.1.is_finite() {
                wide
            } else {
                (lo, hi)
            }
        },
    )
}

/// Offset of each series' points from its row's centre, in rows (up is positive), and the height
/// each series has in a row.
fn slots(series: usize, dodge: bool) -> (Vec<f64>, f64) {
    if !dodge || series < 2 {
        return (vec![0.0; series], 1.0);
    }
    let slot = DODGE_SPREAD / series as f64;
    let middle = (series - 1) as f64 / 2.0;
    let offsets = (0..series).map(|i| (middle - i as f64) * slot).collect();
    (offsets, slot)
}

/// A legend entry: a series or the band.
#[derive(Clone, Copy)]
enum Entry {
    Series(usize),
    Band,
}

/// The vertical layout of a chart at one text scale: everything but the frame, and so the height
/// of a row.
struct Layout {
    sizes: Sizes,
    /// Height of the title band (0 without a title), pixels.
    title_band: i32,
    /// Legend entries: width (sample and text) of each, and the rows they wrap into.
    entry_widths: Vec<f64>,
    legend_rows: Vec<Vec<usize>>,
    /// Height of one legend row, and of the whole legend band under the frame, pixels.
    legend_row_height: i32,
    legend_band: i32,
    /// Height of the x axis' tick labels and description, pixels.
    x_area: i32,
    /// Size of the category labels, pixels.
    label_px: f64,
}

/// Share of a row's height the category labels' text size may take.
const LABEL_SHARE_OF_ROW: f64 = 0.55;

impl Layout {
    /// The layout of `chart` in a picture of `(width, height)` pixels with a legend of `names`:
    /// the text scale of [`Sizes::for_area`], lowered (down to its least) until the rows are high
    /// enough for labels of the tick labels' size, so that a tall chart of many rows does not get
    /// text too large for its rows.
    fn new(chart: &IntervalChart, names: &[&str], (width, height): (u32, u32)) -> Layout {
        let mut sizes = Sizes::for_area((width, height));
        loop {
            let layout = Layout::at(sizes, chart, names, (width, height));
            if layout.label_px >= sizes.tick() || sizes.scale <= 0.5 {
                return layout;
            }
            sizes = Sizes {
                scale: (sizes.scale * 0.93).max(0.5),
            };
        }
    }

    /// The layout at text sizes `sizes`.
    fn at(
        sizes: Sizes,
        chart: &IntervalChart,
        names: &[&str],
        (width, height): (u32, u32),
    ) -> Layout {
        let title_band = if chart.title.is_empty() {
            0
        } else {
            sizes.band(sizes.title() * 1.7, height)
        };
        let body = height as i32 - title_band;
        let legend_px = sizes.tick();
        let entry_widths: Vec<f64> = names
            .iter()
            .map(|name| legend_sample(sizes) + width_of(name, legend_px))
            .collect();
        let side = f64::from(sizes.len(LEGEND_SIDE));
        let legend_rows = wrap(
            &entry_widths,
            f64::from(width) - 2.0 * side,
            f64::from(sizes.len(LEGEND_GAP)),
        );
        let legend_row_height = (legend_px * 1.7).round() as i32;
        let legend_band = if legend_rows.is_empty() {
            0
        } else {
            sizes.band(
                f64::from(legend_row_height * legend_rows.len() as i32 + sizes.len(8.0)),
                body.max(0) as u32,
            )
        };
        let x_desc_room = if chart.x_label.is_empty() {
            0.0
        } else {
            sizes.axis() * 1.6
        };
        let x_area = (sizes.tick() * 1.9 + x_desc_room).round() as i32;
        // One row of reference labels if any has a label (more only if they collide).
        let window = x_window(chart);
        let labelled = chart.reference_lines.iter().any(|(x, label)| {
            x.is_finite() && window.0 <= *x && *x <= window.1 && !label.is_empty()
        });
        let reference_row = if labelled {
            marker_row_height(sizes)
        } else {
            0
        };
        let frame =
            body - legend_band - margin_top(sizes) - margin_bottom(sizes) - x_area - reference_row;
        let row_px = f64::from(frame.max(0)) / chart.categories.len().max(1) as f64;
        let label_px = (row_px * LABEL_SHARE_OF_ROW)
            .min(sizes.tick())
            .max(MIN_FONT_PX);
        Layout {
            sizes,
            title_band,
            entry_widths,
            legend_rows,
            legend_row_height,
            legend_band,
            x_area,
            label_px,
        }
    }
}

/// Margin above the frame (and its reference labels), pixels.
fn margin_top(sizes: Sizes) -> i32 {
    sizes.len(8.0)
}

/// Margin under the x axis' description, pixels.
fn margin_bottom(sizes: Sizes) -> i32 {
    sizes.len(6.0)
}

/// Space between legend entries, and at least left on either side of a legend row, pixels before
/// scaling.
const LEGEND_GAP: f64 = 24.0;
const LEGEND_SIDE: f64 = 10.0;

/// Width of a legend entry's sample and the gap after it, pixels.
fn legend_sample(sizes: Sizes) -> f64 {
    f64::from(sizes.len(26.0) + sizes.len(7.0))
}

/// Draws `chart` filling `area`: title, legend (below), frame and x axis, row shading, band,
/// reference lines, whiskers and points, category labels, reference labels.
fn draw_forest<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &IntervalChart,
) -> DrawResult<DB> {
    let (width, height) = area.dim_in_pixel();
    let rows = chart.categories.len().max(1);
    let window = x_window(chart);

    let mut entries: Vec<(Entry, &str)> = chart
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.name.is_empty())
        .map(|(i, s)| (Entry::Series(i), s.name.as_str()))
        .collect();
    if let Some((_, _, label)) = &chart.band
        && !label.is_empty()
    {
        entries.push((Entry::Band, label.as_str()));
    }
    let names: Vec<&str> = entries.iter().map(|(_, name)| *name).collect();
    let layout = Layout::new(chart, &names, (width, height));
    let sizes = layout.sizes;

    let body = if chart.title.is_empty() {
        area.clone()
    } else {
        let (head, body) = area.split_vertically(layout.title_band);
        let style = anchored(text(sizes.title(), BLACK), HPos::Center, VPos::Center);
        head.draw_text(
            &chart.title,
            &style,
            ((width / 2) as i32, (sizes.title() * 0.95).round() as i32),
        )?;
        body
    };
    let body_height = body.dim_in_pixel().1 as i32;
    let (upper, lower) = body.split_vertically(body_height - layout.legend_band);

    // The reference lines in the window; their labels go above the frame.
    let lines: Vec<&(f64, String)> = chart
        .reference_lines
        .iter()
        .filter(|(x, _)| x.is_finite() && window.0 <= *x && *x <= window.1)
        .collect();

    // The label column: as wide as the widest label, cut to its share of the picture.
    let label_px = layout.label_px;
    let label_gap = f64::from(sizes.len(8.0));
    let margin_left = sizes.len(6.0);
    let room =
        (f64::from(width) * LABEL_COLUMN_SHARE - f64::from(margin_left) - label_gap).max(0.0);
    let labels: Vec<String> = chart
        .categories
        .iter()
        .map(|c| fit_label(c, label_px, room))
        .collect();
    let widest = labels
        .iter()
        .map(|l| width_of(l, label_px))
        .fold(0.0, f64::max);
    let label_column = (widest + label_gap).ceil() as i32;

    let build = |extra_top: i32| {
        ChartBuilder::on(&upper)
            .margin_top(margin_top(sizes) + extra_top)
            .margin_bottom(margin_bottom(sizes))
            .margin_left(margin_left)
            .margin_right(sizes.len(22.0))
            .x_label_area_size(layout.x_area)
            .y_label_area_size(label_column)
            .build_cartesian_2d(window.0..window.1, 0.0..rows as f64)
    };
    let marker_labels = layout_marker_labels(&build(0)?, &lines, sizes)?;
    let label_rows = marker_labels.iter().map(|l| l.row + 1).max().unwrap_or(0);
    let mut ctx = build(label_rows as i32 * marker_row_height(sizes))?;

    let frame_width = {
        let xs = ctx.plotting_area().get_pixel_range().0;
        f64::from(xs.end - xs.start)
    };
    let x_ticks = ticks(
        window,
        (frame_width / (sizes.tick() * 6.0)).clamp(2.0, 12.0) as usize,
    );
    let x_step = x_ticks.step;
    let x_format = move |v: &f64| tick_label(*v, x_step);
    ctx.configure_mesh()
        .disable_y_mesh()
        .x_labels(x_ticks.count)
        .y_labels(0)
        .x_label_formatter(&x_format)
        .x_desc(chart.x_label.as_str())
        .label_style(text(sizes.tick(), BLACK))
        .axis_desc_style(text(sizes.axis(), BLACK))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .axis_style(BLACK.mix(0.8))
        .draw()?;

    // Every other row lightly shaded, so that a label can be followed to its points.
    let centre = |row: usize| rows as f64 - row as f64 - 0.5;
    ctx.draw_series((0..rows).filter(|r| r % 2 == 1).map(|r| {
        Rectangle::new(
            [(window.0, centre(r) - 0.5), (window.1, centre(r) + 0.5)],
            BLACK.mix(0.035).filled(),
        )
    }))?;

    if let Some((a, b, _)) = &chart.band
        && a.is_finite()
        && b.is_finite()
    {
        let (from, to) = (a.min(*b).max(window.0), a.max(*b).min(window.1));
        if from < to {
            ctx.draw_series(std::iter::once(Rectangle::new(
                [(from, 0.0), (to, rows as f64)],
                BAND_GREY.mix(0.75).filled(),
            )))?;
        }
    }

    let line_style = ShapeStyle {
        color: MARKER_GREY.mix(0.8),
        filled: false,
        stroke_width: sizes.thin(),
    };
    for (x, _) in &lines {
        ctx.draw_series(DashedLineSeries::new(
            [(*x, 0.0), (*x, rows as f64)],
            sizes.len(6.0),
            sizes.len(4.0),
            line_style,
        ))?;
    }

    // Whiskers and points.
    let row_height = {
        let ys = ctx.plotting_area().get_pixel_range().1;
        f64::from(ys.end - ys.start) / rows as f64
    };
    let (offsets, slot) = slots(chart.series.len(), chart.dodge);
    let room = row_height * slot * if slot < 1.0 { 0.42 } else { 0.3 };
    let radius = f64::from(sizes.len(5.5)).min(room).max(2.0).round() as i32;
    let cap = f64::from(sizes.len(6.0)).min(room).max(1.0).round() as i32;
    let whisker_width = sizes.thin().max(2);
    let inside = |x: f64| window.0 <= x && x <= window.1;
    for (i, series) in chart.series.iter().enumerate() {
        let color = series_color(i);
        let whisker = color.stroke_width(whisker_width);
        for (row, point) in series.points.iter().enumerate() {
            let Some(p) = point.filter(|p| p.value.is_finite()) else {
                continue;
            };
            let y = centre(row) + offsets[i];
            let ends: Vec<f64> = [p.low, p.high]
                .into_iter()
                .filter(|x| x.is_finite())
                .collect();
            let lo = ends.iter().copied().fold(p.value, f64::min);
            let hi = ends.iter().copied().fold(p.value, f64::max);
            let (from, to) = (lo.max(window.0), hi.min(window.1));
            if from < to {
                ctx.draw_series(std::iter::once(PathElement::new(
                    [(from, y), (to, y)],
                    whisker,
                )))?;
            }
            for &end in ends.iter().filter(|&&x| inside(x)) {
                ctx.plotting_area().draw(
                    &(EmptyElement::at((end, y))
                        + PathElement::new([(0, -cap), (0, cap)], whisker)),
                )?;
            }
            if inside(p.value) {
                ctx.plotting_area().draw(
                    &(EmptyElement::at((p.value, y))
                        + Circle::new((0, 0), radius + 1, WHITE.filled())
                        + Circle::new((0, 0), radius, color.filled())),
                )?;
            }
        }
    }

    // Category labels, right-aligned against the frame.
    let label_style = anchored(text(label_px, BLACK), HPos::Right, VPos::Center);
    let pad = sizes.len(6.0);
    for (row, label) in labels.iter().enumerate() {
        ctx.plotting_area().draw(
            &(EmptyElement::at((window.0, centre(row)))
                + Text::new(label.clone(), (-pad, 0), label_style.clone())),
        )?;
    }

    draw_marker_labels(&ctx, &marker_labels, sizes, line_style)?;

    // The legend: each row centred in the picture.
    let legend_style = anchored(text(sizes.tick(), BLACK), HPos::Left, VPos::Center);
    let sample = sizes.len(26.0);
    let half = sample / 2;
    let legend_cap = sizes.len(5.0);
    let legend_radius = sizes.len(5.0);
    let box_half = (sizes.tick() * 0.45).round() as i32;
    let entry_gap = f64::from(sizes.len(LEGEND_GAP));
    let side = f64::from(sizes.len(LEGEND_SIDE));
    for (r, row) in layout.legend_rows.iter().enumerate() {
        let widths = row.iter().map(|&k| layout.entry_widths[k]);
        let total = widths.sum::<f64>() + entry_gap * (row.len() - 1) as f64;
        let mut x = ((f64::from(width) - total) / 2.0).max(side);
        let y = sizes.len(4.0) + layout.legend_row_height * r as i32 + layout.legend_row_height / 2;
        for &k in row {
            let (entry, name) = entries[k];
            let at = EmptyElement::at(((x.round() as i32) + half, y));
            match entry {
                Entry::Series(i) => {
                    let color = series_color(i);
                    let whisker = color.stroke_width(whisker_width);
                    let tick =
                        |dx: i32| PathElement::new([(dx, -legend_cap), (dx, legend_cap)], whisker);
                    lower.draw(
                        &(at + PathElement::new([(-half, 0), (half, 0)], whisker)
                            + tick(-half)
                            + tick(half)
                            + Circle::new((0, 0), legend_radius, color.filled())),
                    )?;
                }
                Entry::Band => {
                    let corners = [(-half, -box_half), (half, box_half)];
                    lower.draw(
                        &(at + Rectangle::new(corners, BAND_GREY.filled())
                            + Rectangle::new(corners, BLACK.mix(0.3))),
                    )?;
                }
            }
            lower.draw(&Text::new(
                name.to_string(),
                ((x + legend_sample(sizes)).round() as i32, y),
                legend_style.clone(),
            ))?;
            x += layout.entry_widths[k] + entry_gap;
        }
    }
    Ok(())
}

#[cfg(test)]
#[path = "interval_tests.rs"]
mod tests;
