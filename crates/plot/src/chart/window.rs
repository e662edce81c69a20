//! The data window of a chart and what is cut to it: the finite points, the shaded bands, the
//! window itself (`view`), the legend's corner, and clipping (Liang-Barsky for polylines,
//! Sutherland-Hodgman for polygons).
//!
//! Plain numbers in data coordinates; nothing here draws.
//!
//! # Invariants
//! - The window is never empty and always finite: x spans the data and the markers exactly, y is
//!   a usable fixed range or the data with a 5 % margin.
//! - Non-finite points, of the series and of the bands, are dropped before the window is fitted.
//! - Clipped polylines and polygons lie within the window.

use plotters::prelude::SeriesLabelPosition;

use super::LineChart;

/// An axis-aligned rectangle in data coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Rect {
    pub(super) x: (f64, f64),
    pub(super) y: (f64, f64),
}

impl Rect {
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        self.x.0 <= x && x <= self.x.1 && self.y.0 <= y && y <= self.y.1
    }
}

/// The finite points of `points`, in order.
pub(super) fn finite(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect()
}

/// The shaded band around `series` for `(x, spread)` points: the upper edge left to right, then the
/// lower edge back. Empty when fewer than two band points fall within the series' x range.
pub(super) fn band_polygon(series: &[(f64, f64)], band: &[(f64, f64)]) -> Vec<(f64, f64)> {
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
pub(super) fn view(
    chart: &LineChart,
    series: &[Vec<(f64, f64)>],
    bands: &[Vec<(f64, f64)>],
) -> Rect {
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
pub(super) fn span(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// `lo..hi` grown by `margin` of its length on each side; a single value becomes a unit-wide range
/// around it (or ±10 % of it).
pub(super) fn widen(lo: f64, hi: f64, margin: f64) -> (f64, f64) {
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
pub(super) fn legend_corner(series: &[Vec<(f64, f64)>], view: &Rect) -> SeriesLabelPosition {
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
pub(super) fn clip_polyline(points: &[(f64, f64)], rect: &Rect) -> Vec<Vec<(f64, f64)>> {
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
pub(super) fn clip_polygon(polygon: &[(f64, f64)], rect: &Rect) -> Vec<(f64, f64)> {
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
    use crate::chart::Series;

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
