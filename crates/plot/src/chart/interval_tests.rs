//! The interval chart's window, slots, label fitting and legend wrapping.

use super::*;

fn chart(points: Vec<Option<Interval>>) -> IntervalChart {
    IntervalChart {
        categories: (0..points.len()).map(|i| format!("c{i}")).collect(),
        series: vec![IntervalSeries {
            name: "s".into(),
            points,
        }],
        ..IntervalChart::default()
    }
}

fn at(value: f64, low: f64, high: f64) -> Option<Interval> {
    Some(Interval { value, low, high })
}

#[test]
fn window_fits_whiskers_lines_and_band_and_skips_non_finite() {
    let mut c = chart(vec![
        at(0.5, 0.4, 0.6),
        at(f64::NAN, -100.0, 100.0), // no value: its whisker counts for nothing
        at(0.7, f64::INFINITY, 0.8),
        None,
    ]);
    let (lo, hi) = x_window(&c);
    assert!(
        (lo - 0.38).abs() < 1e-12 && (hi - 0.82).abs() < 1e-12,
        "{lo} {hi}"
    );
    c.reference_lines = vec![(0.0, String::new()), (f64::NAN, "x".into())];
    c.band = Some((0.3, 1.0, "band".into()));
    let (lo, hi) = x_window(&c);
    assert!(
        (lo + 0.05).abs() < 1e-12 && (hi - 1.05).abs() < 1e-12,
        "{lo} {hi}"
    );
    c.x_range = Some((0.0, 1.0));
    assert_eq!(x_window(&c), (0.0, 1.0));
    c.x_range = Some((1.0, 1.0)); // empty: ignored
    assert_ne!(x_window(&c), (1.0, 1.0));
    assert_eq!(x_window(&IntervalChart::default()), (0.0, 1.0));
    let huge = chart(vec![
        at(f64::MAX, f64::MAX, f64::MAX),
        at(-f64::MAX, 0.0, 0.0),
    ]);
    let (lo, hi) = x_window(&huge);
    assert!(lo.is_finite() && hi.is_finite() && lo < hi);
}

#[test]
fn dodged_series_spread_over_the_row_from_the_top() {
    assert_eq!(slots(3, false), (vec![0.0; 3], 1.0));
    assert_eq!(slots(1, true), (vec![0.0], 1.0));
    let (offsets, slot) = slots(4, true);
    assert!((slot - 0.2).abs() < 1e-12);
    assert!(
        offsets
            .windows(2)
            .all(|w| (w[0] - w[1] - slot).abs() < 1e-12)
    );
    assert!((offsets[0] + offsets[3]).abs() < 1e-12 && offsets[0] > 0.0);
}

#[test]
fn long_labels_are_cut_to_fit_with_an_ellipsis() {
    let long = "a claim whose statement runs on and on past any reasonable column";
    assert_eq!(fit_label("short", 14.0, 1000.0), "short");
    let cut = fit_label(long, 14.0, 150.0);
    assert!(cut.ends_with('…') && !cut.ends_with(" …"), "{cut}");
    assert!(width_of(&cut, 14.0) <= 150.0);
    assert!(long.starts_with(cut.trim_end_matches('…')));
    // One more character would not fit.
    let n = cut.chars().count() - 1;
    let longer: String = long.chars().take(n + 1).collect();
    assert!(width_of(&fit_label(&longer, 14.0, 1e9), 14.0) + width_of("…", 14.0) > 150.0);
    assert_eq!(fit_label(long, 14.0, 1.0), "…");
}

#[test]
fn legend_entries_wrap_into_rows() {
    assert_eq!(
        wrap(&[40.0, 40.0, 40.0], 100.0, 10.0),
        vec![vec![0, 1], vec![2]]
    );
    assert_eq!(wrap(&[200.0, 10.0], 100.0, 10.0), vec![vec![0], vec![1]]);
    assert!(wrap(&[], 100.0, 10.0).is_empty());
}
