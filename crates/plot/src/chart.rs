//! Line charts: [`LineChart`] drawn alone ([`line_chart`]) or as a grid of panels ([`panels`]).
//!
//! Invariants: series `i` is drawn in [`palette_color`](crate::palette_color)`(i)`; everything is
//! clipped to the plotting area (a fixed `y_range` never lets a curve run over the axes); the legend
//! goes into the corner the curves cross least.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::PlotError;
use crate::output::{Ctx, DrawResult, Picture, render};
use crate::style::{MARKER_GREY, Sizes, anchored, series_color, text, tick_label, ticks};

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

/// An axis-aligned rectangle in data coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    x: (f64, f64),
    y: (f64, f64),
}

impl Rect {
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        self.x.0 <= x && x <= self.x.1 && self.y.0 <= y && y <= self.y.1
    }
}

/// Draws `chart` filling `area`: title, axes, bands, marker lines, curves, marker labels (in rows
/// between the title and the frame), legend.
fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &LineChart,
) -> DrawResult<DB> {
    let (width, height) = area.dim_in_pixel();
    let sizes = Sizes::for_area((width, height));
    let series: Vec<Vec<(f64, f64)>> = chart.series.iter().map(|s| finite(&s.points)).collect();
    let bands: Vec<Vec<(f64, f64)>> = chart
        .band
        .iter()
        .zip(&series)
        .map(|(band, points)| band_polygon(points, &band.points))
        .collect();
    let view = view(chart, &series, &bands);

    let body = if chart.title.is_empty() {
        area.clone()
    } else {
        let (head, body) = area.split_vertically(sizes.band(sizes.title() * 1.7, height));
        let style = anchored(text(sizes.title(), BLACK), HPos::Center, VPos::Center);
        head.draw_text(
            &chart.title,
            &style,
            ((width / 2) as i32, (sizes.title() * 0.95).round() as i32),
        )?;
        body
    };

    let tick_style = text(sizes.tick(), BLACK);
    let x_ticks = ticks(
        view.x,
        (f64::from(width) / (sizes.tick() * 7.0)).clamp(2.0, 12.0) as usize,
    );
    let y_ticks = ticks(
        view.y,
        (f64::from(height) / (sizes.tick() * 4.0)).clamp(2.0, 10.0) as usize,
    );
    let mut y_label_width = 0;
    for label in &y_ticks.labels {
        y_label_width = y_label_width.max(area.estimate_text_size(label, &tick_style)?.0);
    }
    let y_desc_room = if chart.y_label.is_empty() {
        0.0
    } else {
        sizes.axis() * 1.6
    };
    let x_desc_room = if chart.x_label.is_empty() {
        0.0
    } else {
        sizes.axis() * 1.6
    };
    let build = |extra_top: i32| {
        ChartBuilder::on(&body)
            .margin_top(sizes.len(8.0) + extra_top)
            .margin_bottom(sizes.len(6.0))
            .margin_left(sizes.len(6.0))
            .margin_right(sizes.len(22.0))
            .x_label_area_size((sizes.tick() * 1.9 + x_desc_room).round() as i32)
            .y_label_area_size(
                (f64::from(y_label_width) + sizes.tick() * 0.9 + y_desc_room).round() as i32,
            )
            .build_cartesian_2d(view.x.0..view.x.1, view.y.0..view.y.1)
    };

    // Building draws nothing: lay the marker labels out on a first build, then make room for them.
    let markers: Vec<&(f64, String)> = chart
        .vertical_markers
        .iter()
        .filter(|(x, _)| x.is_finite() && view.x.0 <= *x && *x <= view.x.1)
        .collect();
    let labels = layout_marker_labels(&build(0)?, &markers, sizes)?;
    let label_rows = labels.iter().map(|l| l.row + 1).max().unwrap_or(0);
    let mut ctx = build(label_rows as i32 * marker_row_height(sizes))?;

    let x_step = x_ticks.step;
    let y_step = y_ticks.step;
    let x_format = move |v: &f64| tick_label(*v, x_step);
    let y_format = move |v: &f64| tick_label(*v, y_step);
    ctx.configure_mesh()
        .x_labels(x_ticks.count)
        .y_labels(y_ticks.count)
        .x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style(tick_style.clone())
        .axis_desc_style(text(sizes.axis(), BLACK))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .axis_style(BLACK.mix(0.8))
        .draw()?;

    for (i, polygon) in bands.iter().enumerate() {
        let clipped = clip_polygon(polygon, &view);
        if clipped.len() >= 3 {
            ctx.draw_series(std::iter::once(Polygon::new(
                clipped,
                series_color(i).mix(0.18).filled(),
            )))?;
        }
    }

    let marker_style = ShapeStyle {
        color: MARKER_GREY.mix(0.8),
        filled: false,
        stroke_width: sizes.thin(),
    };
    for (x, _) in &markers {
        ctx.draw_series(DashedLineSeries::new(
            [(*x, view.y.0), (*x, view.y.1)],
            sizes.len(6.0),
            sizes.len(4.0),
            marker_style,
        ))?;
    }

    let line_width = sizes.line();
    let legend_line = sizes.len(LEGEND_LINE);
    for (i, (points, meta)) in series.iter().zip(&chart.series).enumerate() {
        let style = series_color(i).stroke_width(line_width);
        let pieces = clip_polyline(points, &view);
        let nothing = Vec::new();
        // A series with nothing to show still gets its legend entry, from an empty line.
        let pieces = if pieces.is_empty() {
            std::slice::from_ref(&nothing)
        } else {
            &pieces[..]
        };
        let mut labelled = false;
        for piece in pieces {
            let drawn = if piece.len() == 1 {
                ctx.draw_series(std::iter::once(Circle::new(
                    piece[0],
                    line_width as i32 + 2,
                    style.filled(),
                )))?
            } else {
                ctx.draw_series(LineSeries::new(piece.iter().copied(), style))?
            };
            if !labelled && !meta.name.is_empty() {
                labelled = true;
                drawn
                    .label(meta.name.as_str())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + legend_line, y)], style));
            }
        }
    }

    draw_marker_labels(&ctx, &labels, sizes, marker_style)?;

    if chart.series.iter().any(|s| !s.name.is_empty()) {
        ctx.configure_series_labels()
            .position(legend_corner(&series, &view))
            .margin(sizes.len(10.0))
            .legend_area_size(legend_line + sizes.len(8.0))
            .label_font(tick_style)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()?;
    }
    Ok(())
}

/// Length of a legend's sample line, pixels before scaling.
const LEGEND_LINE: f64 = 24.0;

/// Where one vertical marker's label goes.
struct MarkerLabel {
    x: f64,
    text: String,
    /// Offset of the label's left edge from the marker line, pixels.
    dx: i32,
    /// 0 = the row just above the frame, 1 the one above it, ...
    row: usize,
}

/// Height of one row of marker labels, pixels.
fn marker_row_height(sizes: Sizes) -> i32 {
    (sizes.note() * 1.45).round() as i32
}

/// Lays the marker labels out above the frame (see [`stack_labels`]).
fn layout_marker_labels<DB: DrawingBackend>(
    ctx: &Ctx<'_, DB>,
    markers: &[&(f64, String)],
    sizes: Sizes,
) -> Result<Vec<MarkerLabel>, DrawingAreaErrorKind<DB::ErrorType>> {
    let style = text(sizes.note(), MARKER_GREY);
    let area = ctx.plotting_area();
    let xs = area.get_pixel_range().0;
    // The labels may run into the right margin.
    let bounds = (xs.start, xs.end + sizes.len(18.0));
    let top_y = ctx.y_range().end;
    let mut named = Vec::new();
    let mut spans = Vec::new();
    for (x, label) in markers.iter().filter(|(_, label)| !label.is_empty()) {
        let width = area.estimate_text_size(label, &style)?.0 as i32;
        spans.push((ctx.backend_coord(&(*x, top_y)).0, width));
        named.push((*x, label.clone()));
    }
    let placed = stack_labels(&spans, bounds, sizes.len(4.0));
    Ok(named
        .into_iter()
        .zip(placed)
        .map(|((x, text), (dx, row))| MarkerLabel { x, text, dx, row })
        .collect())
}

/// For labels `(line_x, width)` (pixels) in order: `(dx, row)`, the label's left edge relative to
/// its line and its row. A label goes `pad` right of its line, or left of it if it would pass
/// `bounds.1` and there is room on the left; in the lowest row where it (with `pad` around it)
/// overlaps no label placed before.
fn stack_labels(labels: &[(i32, i32)], bounds: (i32, i32), pad: i32) -> Vec<(i32, usize)> {
    let mut rows: Vec<Vec<(i32, i32)>> = Vec::new();
    let mut placed = Vec::new();
    for &(line_x, w) in labels {
        let fits_right = line_x + pad + w <= bounds.1;
        let fits_left = line_x - pad - w >= bounds.0;
        let dx = if fits_right || !fits_left {
            pad
        } else {
            -pad - w
        };
        let span = (line_x + dx - pad, line_x + dx + w + pad);
        let free = |used: &Vec<(i32, i32)>| used.iter().all(|&(a, b)| span.1 <= a || b <= span.0);
        let row = rows.iter().position(free).unwrap_or_else(|| {
            rows.push(Vec::new());
            rows.len() - 1
        });
        rows[row].push(span);
        placed.push((dx, row));
    }
    placed
}

/// Draws the laid-out marker labels above the frame, each on a white backing and joined to the top
/// of its marker line (leads first, so a lead passing a lower row goes behind its label).
fn draw_marker_labels<DB: DrawingBackend>(
    ctx: &Ctx<'_, DB>,
    labels: &[MarkerLabel],
    sizes: Sizes,
    line: ShapeStyle,
) -> DrawResult<DB> {
    let style = text(sizes.note(), MARKER_GREY);
    let row_height = marker_row_height(sizes);
    let pad = sizes.len(2.0);
    let top_y = ctx.y_range().end;
    let area = ctx.plotting_area();
    let centre = |label: &MarkerLabel| -(label.row as i32 * row_height) - row_height / 2;
    for label in labels {
        area.draw(
            &(EmptyElement::at((label.x, top_y))
                + PathElement::new([(0, 0), (0, centre(label))], line)),
        )?;
    }
    for label in labels {
        let (w, h) = area.estimate_text_size(&label.text, &style)?;
        let (w, h) = (w as i32, h as i32);
        let y = centre(label);
        let backing = Rectangle::new(
            [
                (label.dx - pad, y - h / 2 - pad),
                (label.dx + w + pad, y + h / 2 + pad),
            ],
            WHITE.filled(),
        );
        let words = Text::new(
            label.text.clone(),
            (label.dx, y),
            anchored(style.clone(), HPos::Left, VPos::Center),
        );
        area.draw(&(EmptyElement::at((label.x, top_y)) + backing + words))?;
    }
    Ok(())
}

/// The finite points of `points`, in order.
fn finite(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect()
}

/// The shaded band around `series` for `(x, spread)` points: the upper edge left to right, then the
/// lower edge back. Empty when fewer than two band points fall within the series' x range.
fn band_polygon(series: &[(f64, f64)], band: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted = series.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut edge: Vec<(f64, f64, f64)> = band
        .iter()
        .filter(|(x, s)| x.is_finite() && s.is_finite())
        .filter_map(|&(x, s)| interpolate(&sorted, x).map(|y| (x, y + s.abs(), y - s.abs())))
        .collect();
    edge.sort_by(|a, b| a.0.total_cmp(&b.0));
    if edge.len() < 2 {
        return Vec::new();
    }
    let upper = edge.iter().map(|&(x, hi, _)| (x, hi));
    let lower = edge.iter().rev().map(|&(x, _, lo)| (x, lo));
    upper.chain(lower).collect()
}

/// `y` of the polyline through `sorted` (by x) at `x`, or `None` outside its x range.
fn interpolate(sorted: &[(f64, f64)], x: f64) -> Option<f64> {
    let first = sorted.first()?;
    let last = sorted.last()?;
    if x < first.0 || x > last.0 {
        return None;
    }
    let i = sorted.partition_point(|p| p.0 < x);
    if i == 0 {
        return Some(first.1);
    }
    let (x0, y0) = sorted[i - 1];
    let (x1, y1) = sorted[i];
    Some(if x1 > x0 {
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    } else {
        y1
    })
}

/// The data window: x spans the data and markers exactly, y is the fixed range or the data with a
/// 5 % margin. Never empty, always finite.
fn view(chart: &LineChart, series: &[Vec<(f64, f64)>], bands: &[Vec<(f64, f64)>]) -> Rect {
    let data = || series.iter().chain(bands).flatten();
    let markers = chart
        .vertical_markers
        .iter()
        .map(|(x, _)| *x)
        .filter(|x| x.is_finite());
    let x =
        span(data().map(|p| p.0).chain(markers)).map_or((0.0, 1.0), |(lo, hi)| widen(lo, hi, 0.0));
    let fixed = chart
        .y_range
        .filter(|(lo, hi)| lo.is_finite() && hi.is_finite() && lo < hi);
    let y = fixed.unwrap_or_else(|| {
        span(data().map(|p| p.1)).map_or((0.0, 1.0), |(lo, hi)| widen(lo, hi, 0.05))
    });
    Rect { x, y }
}

/// `(min, max)` of `values`, `None` if there are none.
fn span(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// `lo..hi` grown by `margin` of its length on each side; a single value becomes a unit-wide range
/// around it (or ±10 % of it).
fn widen(lo: f64, hi: f64, margin: f64) -> (f64, f64) {
    if hi > lo {
        let m = (hi - lo) * margin;
        (lo - m, hi + m)
    } else {
        let half = if lo == 0.0 {
            0.5
        } else {
            (lo.abs() * 0.1).min(0.5)
        };
        (lo - half, hi + half)
    }
}

/// The corner whose quarter (40 % by 40 %) of the window holds the fewest curve samples.
fn legend_corner(series: &[Vec<(f64, f64)>], view: &Rect) -> SeriesLabelPosition {
    let (w, h) = (view.x.1 - view.x.0, view.y.1 - view.y.0);
    let mut counts = [0usize; 4]; // upper right, lower right, upper left, lower left
    for points in series {
        for pair in points.windows(2) {
            for k in 0..8 {
                let t = f64::from(k) / 8.0;
                let p = (
                    pair[0].0 + (pair[1].0 - pair[0].0) * t,
                    pair[0].1 + (pair[1].1 - pair[0].1) * t,
                );
                let (u, v) = ((p.0 - view.x.0) / w, (p.1 - view.y.0) / h);
                let right = u > 0.6;
                let left = u < 0.4;
                let upper = v > 0.6;
                let lower = v < 0.4;
                for (i, hit) in [right && upper, right && lower, left && upper, left && lower]
                    .into_iter()
                    .enumerate()
                {
                    counts[i] += usize::from(hit);
                }
            }
        }
    }
    match (0..4).min_by_key(|&i| counts[i]) {
        Some(1) => SeriesLabelPosition::LowerRight,
        Some(2) => SeriesLabelPosition::UpperLeft,
        Some(3) => SeriesLabelPosition::LowerLeft,
        _ => SeriesLabelPosition::UpperRight,
    }
}

/// The parts of the polyline `points` inside `rect` (Liang-Barsky on each segment), as polylines.
fn clip_polyline(points: &[(f64, f64)], rect: &Rect) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    if let [only] = points
        && rect.contains(*only)
    {
        return vec![vec![*only]];
    }
    for pair in points.windows(2) {
        match clip_segment(pair[0], pair[1], rect) {
            Some((a, b)) => {
                if current.last() != Some(&a) {
                    if current.len() > 1 {
                        pieces.push(std::mem::take(&mut current));
                    }
                    current.clear();
                    current.push(a);
                }
                current.push(b);
            }
            None => {
                if current.len() > 1 {
                    pieces.push(std::mem::take(&mut current));
                }
                current.clear();
            }
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

/// The part of segment `a`-`b` inside `rect`, if any.
fn clip_segment(a: (f64, f64), b: (f64, f64), rect: &Rect) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - rect.x.0),
        (dx, rect.x.1 - a.0),
        (-dy, a.1 - rect.y.0),
        (dy, rect.y.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (a.0 + dx * t, a.1 + dy * t)
        }
    };
    Some((at(t0), at(t1)))
}

/// `polygon` cut to `rect` (Sutherland-Hodgman).
fn clip_polygon(polygon: &[(f64, f64)], rect: &Rect) -> Vec<(f64, f64)> {
    type Edge = (fn((f64, f64), f64) -> f64, f64);
    // Each edge keeps the points where side(p, limit) >= 0.
    let edges: [Edge; 4] = [
        (|p, lim| p.0 - lim, rect.x.0),
        (|p, lim| lim - p.0, rect.x.1),
        (|p, lim| p.1 - lim, rect.y.0),
        (|p, lim| lim - p.1, rect.y.1),
    ];
    let mut out = polygon.to_vec();
    for (side, limit) in edges {
        let input = std::mem::take(&mut out);
        for (i, &cur) in input.iter().enumerate() {
            let prev = input[(i + input.len() - 1) % input.len()];
            let (sc, sp) = (side(cur, limit), side(prev, limit));
            if (sc >= 0.0) != (sp >= 0.0) {
                let t = sp / (sp - sc);
                out.push((prev.0 + (cur.0 - prev.0) * t, prev.1 + (cur.1 - prev.1) * t));
            }
            if sc >= 0.0 {
                out.push(cur);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNIT: Rect = Rect {
        x: (0.0, 1.0),
        y: (0.0, 1.0),
    };

    #[test]
    fn polyline_leaving_and_reentering_the_window_splits_in_two() {
        let pieces = clip_polyline(&[(0.0, 0.5), (0.5, 2.0), (1.0, 0.5)], &UNIT);
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        assert_eq!(pieces[0][0], (0.0, 0.5));
        assert!((pieces[0][1].1 - 1.0).abs() < 1e-12);
        assert_eq!(*pieces[1].last().unwrap(), (1.0, 0.5));
    }

    #[test]
    fn polyline_inside_stays_whole() {
        let line = vec![(0.1, 0.1), (0.2, 0.5), (0.9, 0.3)];
        assert_eq!(clip_polyline(&line, &UNIT), vec![line]);
    }

    #[test]
    fn polygon_is_cut_at_the_window() {
        let square = [(-1.0, -1.0), (0.5, -1.0), (0.5, 0.5), (-1.0, 0.5)];
        let cut = clip_polygon(&square, &UNIT);
        for p in [(0.0, 0.0), (0.5, 0.0), (0.5, 0.5), (0.0, 0.5)] {
            assert!(
                cut.iter()
                    .any(|q| (q.0 - p.0).abs() < 1e-12 && (q.1 - p.1).abs() < 1e-12),
                "{cut:?}"
            );
        }
        assert!(cut.iter().all(|&p| UNIT.contains(p)));
    }

    #[test]
    fn band_follows_the_interpolated_series() {
        let series = [(0.0, 0.0), (2.0, 2.0)];
        let polygon = band_polygon(&series, &[(0.0, 0.5), (1.0, 0.5), (3.0, 1.0)]);
        // x = 3 is outside the series and dropped; upper edge then lower edge back.
        assert_eq!(
            polygon,
            vec![(0.0, 0.5), (1.0, 1.5), (1.0, 0.5), (0.0, -0.5)]
        );
    }

    #[test]
    fn view_fits_data_with_margin_and_honours_a_fixed_range() {
        let mut chart = LineChart {
            series: vec![Series {
                name: "a".into(),
                points: vec![(0.0, 0.0), (10.0, 1.0), (f64::NAN, 5.0)],
            }],
            vertical_markers: vec![(12.0, "late".into())],
            ..LineChart::default()
        };
        let series: Vec<_> = chart.series.iter().map(|s| finite(&s.points)).collect();
        let v = view(&chart, &series, &[]);
        assert_eq!(v.x, (0.0, 12.0));
        assert!(
            (v.y.0 + 0.05).abs() < 1e-12 && (v.y.1 - 1.05).abs() < 1e-12,
            "{v:?}"
        );
        chart.y_range = Some((0.0, 2.0));
        assert_eq!(view(&chart, &series, &[]).y, (0.0, 2.0));
        chart.y_range = Some((2.0, 2.0)); // empty: ignored
        assert!(view(&chart, &series, &[]).y.1 < 2.0);
    }

    #[test]
    fn marker_labels_stack_only_when_they_would_overlap() {
        // Frame 0..500, labels 100 wide, pad 4: 100 and 150 collide, 300 is clear of both, 480
        // would run past the edge, goes left of its line and so meets 300 in row 0.
        let placed = stack_labels(
            &[(100, 100), (150, 100), (300, 100), (480, 100)],
            (0, 500),
            4,
        );
        assert_eq!(placed, vec![(4, 0), (4, 1), (4, 0), (-104, 1)]);
        // Near the left edge with no room on either side, it stays right of the line.
        assert_eq!(stack_labels(&[(10, 600)], (0, 500), 4), vec![(4, 0)]);
    }

    #[test]
    fn view_of_nothing_is_the_unit_square() {
        assert_eq!(view(&LineChart::default(), &[], &[]), UNIT);
    }

    #[test]
    fn legend_avoids_the_rising_curve() {
        // A curve from lower left to upper right leaves the upper-left and lower-right corners free.
        let rising = vec![vec![(0.0, 0.0), (1.0, 1.0)]];
        let corner = legend_corner(&rising, &UNIT);
        assert!(matches!(
            corner,
            SeriesLabelPosition::LowerRight | SeriesLabelPosition::UpperLeft
        ));
        let falling = vec![vec![(0.0, 1.0), (1.0, 0.0)]];
        assert!(matches!(
            legend_corner(&falling, &UNIT),
            SeriesLabelPosition::UpperRight | SeriesLabelPosition::LowerLeft
        ));
    }
}
