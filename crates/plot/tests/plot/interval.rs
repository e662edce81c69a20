//! Interval charts: labels and legend, refused shapes, non-finite points, long labels, the same
//! bytes twice.

use super::*;

const VERDICTS: [&str; 4] = [
    "supported",
    "contradicted",
    "no meaningful effect",
    "inconclusive",
];

/// A forest plot of `n` claims: A12 with its interval, one series per verdict (each claim in the
/// series of its verdict), the band of no meaningful effect and a reference line at 0.5.
pub(super) fn claims_chart(n: usize) -> IntervalChart {
    let series = VERDICTS
        .iter()
        .enumerate()
        .map(|(v, name)| IntervalSeries {
            name: name.to_string(),
            points: (0..n)
                .map(|i| {
                    (i % VERDICTS.len() == v).then(|| {
                        let value = 0.05 + 0.9 * i as f64 / n as f64;
                        Interval {
                            value,
                            low: value - 0.06,
                            high: value + 0.06,
                        }
                    })
                })
                .collect(),
        })
        .collect();
    IntervalChart {
        title: "Claims <A12> & intervals".to_string(),
        x_label: "A12".to_string(),
        categories: (0..n)
            .map(|i| format!("H{}: GNP-RL beats SGNP in arena {i}", i + 1))
            .collect(),
        series,
        x_range: Some((0.0, 1.0)),
        reference_lines: vec![(0.5, "no difference".to_string())],
        band: Some((0.36, 0.64, "negligible (0.36 to 0.64)".to_string())),
        dodge: false,
    }
}

const CONFIGURATIONS: [&str; 6] = [
    "SGNP",
    "GNP-RL 2sub",
    "GNP-RL 4sub",
    "GNP-RL 2sub adaptive",
    "GNP-RL 4sub adaptive",
    "GP",
];

/// Mean reward of six configurations in four arenas, each with its interval, dodged.
pub(super) fn arenas_chart() -> IntervalChart {
    let arenas = ["default", "maze", "corridor", "open field"];
    IntervalChart {
        title: "Mean reward per arena".to_string(),
        x_label: "mean reward".to_string(),
        categories: arenas.iter().map(|a| a.to_string()).collect(),
        series: CONFIGURATIONS
            .iter()
            .enumerate()
            .map(|(k, name)| IntervalSeries {
                name: name.to_string(),
                points: (0..arenas.len())
                    .map(|a| {
                        let value = 100.0 + 20.0 * k as f64 - 10.0 * a as f64;
                        Some(Interval {
                            value,
                            low: value - 15.0,
                            high: value + 15.0,
                        })
                    })
                    .collect(),
            })
            .collect(),
        dodge: true,
        ..IntervalChart::default()
    }
}

#[test]
fn interval_chart_writes_svg_and_png_with_every_label() {
    let claims = claims_chart(6);
    let mut texts: Vec<&str> = claims.categories.iter().map(String::as_str).collect();
    texts.extend(VERDICTS);
    texts.extend([
        "Claims &lt;A12&gt; &amp; intervals",
        "negligible (0.36 to 0.64)",
        "no difference",
        "A12",
    ]);
    check("interval_claims", &texts, |path| {
        interval_chart(path, &claims, (1400, 60 + 34 * 6))
    });
    let arenas = arenas_chart();
    let mut texts: Vec<&str> = arenas.categories.iter().map(String::as_str).collect();
    texts.extend(CONFIGURATIONS);
    check("interval_arenas", &texts, |path| {
        interval_chart(path, &arenas, (900, 600))
    });
}

/// At the sizes the paper uses, every series' colour is drawn (the discs' fill), and the picture
/// has the size asked for.
#[test]
fn interval_chart_png_draws_every_series() {
    let dir = scratch("interval_pixels");
    for (name, chart, size, colours) in [
        (
            "claims",
            claims_chart(25),
            (1400, 60 + 34 * 25),
            VERDICTS.len(),
        ),
        ("arenas", arenas_chart(), (900, 600), CONFIGURATIONS.len()),
    ] {
        let path = dir.join(format!("{name}.png"));
        interval_chart(&path, &chart, size).unwrap();
        let img = image_rgb(&path);
        assert_eq!(img.dimensions(), size);
        for colour in &PALETTE[..colours] {
            assert!(
                img.pixels().any(|p| p.0 == *colour),
                "{name}: no pixel in {colour:?}"
            );
        }
    }
}

#[test]
fn interval_chart_refuses_a_series_of_the_wrong_length_naming_it() {
    let dir = scratch("interval_bad");
    let path = dir.join("c.svg");
    let mut chart = claims_chart(5);
    chart.series[2].points.pop();
    let err = interval_chart(&path, &chart, (800, 400)).unwrap_err();
    assert!(
        matches!(
            &err,
            PlotError::SeriesLength { index: 2, name, points: 4, categories: 5, .. }
                if name == "no meaningful effect"
        ),
        "{err:?}"
    );
    let message = err.to_string();
    for part in ["c.svg", "no meaningful effect", "4 points", "5 categories"] {
        assert!(message.contains(part), "{message}");
    }
    assert!(err.is_bad_input());

    let empty = IntervalChart {
        series: vec![IntervalSeries::default()],
        ..IntervalChart::default()
    };
    let err = interval_chart(&path, &empty, (800, 400)).unwrap_err();
    assert!(
        matches!(err, PlotError::NoCategories { .. }) && err.to_string().contains("c.svg"),
        "{err:?}"
    );
    assert!(err.is_bad_input());
    assert!(listing(&dir).is_empty());
}

#[test]
fn interval_chart_skips_non_finite_points() {
    let odd = |value: f64, low: f64, high: f64| Some(Interval { value, low, high });
    let mut chart = IntervalChart {
        title: "odd".to_string(),
        categories: vec!["a".into(), "b".into(), "c".into(), "d".into()],
        series: vec![
            IntervalSeries {
                name: "broken".to_string(),
                points: vec![
                    odd(f64::NAN, 0.0, 1.0),
                    odd(0.5, f64::NEG_INFINITY, 0.7),
                    odd(0.4, 0.3, f64::NAN),
                    None,
                ],
            },
            IntervalSeries {
                name: "nothing".to_string(),
                points: vec![odd(f64::INFINITY, f64::NAN, 2.0), None, None, None],
            },
        ],
        reference_lines: vec![(f64::NAN, "lost".to_string())],
        band: Some((f64::NAN, 1.0, "half a band".to_string())),
        x_range: Some((f64::NAN, 1.0)),
        dodge: true,
        ..IntervalChart::default()
    };
    check(
        "interval_odd",
        &["broken", "nothing", "half a band"],
        |path| interval_chart(path, &chart, (600, 400)),
    );
    let svg = fs::read_to_string(scratch_file("interval_odd", "interval_odd.svg")).unwrap();
    assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
    assert!(!svg.contains("lost"));
    // Nothing finite at all: the axes still draw, over the unit range.
    for series in &mut chart.series {
        series.points = vec![odd(f64::NAN, 0.0, 0.0); 4];
    }
    check("interval_nothing", &["0.0", "1.0"], |path| {
        interval_chart(path, &chart, (600, 400))
    });
}

/// The path of `file` in the directory `check(test, ..)` wrote.
fn scratch_file(test: &str, file: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("gnprl-plot-tests")
        .join(test)
        .join(file)
}

#[test]
fn interval_chart_cuts_labels_too_long_for_the_column() {
    let long = "H1: a claim so long that its statement alone would fill the whole width of the \
                picture, and then some more, with room to spare for nothing else at all";
    let mut chart = claims_chart(2);
    chart.categories[0] = long.to_string();
    let dir = scratch("interval_long");
    let path = dir.join("c.svg");
    interval_chart(&path, &chart, (800, 200)).unwrap();
    let svg = fs::read_to_string(&path).unwrap();
    assert!(!svg.contains(long));
    let cut = long.split(" ").take(4).collect::<Vec<_>>().join(" ");
    assert!(svg.contains(&cut) && svg.contains('…'), "{svg}");
    assert!(svg.contains(&chart.categories[1]));
}

#[test]
fn interval_chart_draws_the_same_bytes_twice() {
    let dir = scratch("interval_twice");
    for chart in [claims_chart(25), arenas_chart()] {
        for ext in ["svg", "png"] {
            let (a, b) = (dir.join(format!("a.{ext}")), dir.join(format!("b.{ext}")));
            interval_chart(&a, &chart, (900, 600)).unwrap();
            interval_chart(&b, &chart, (900, 600)).unwrap();
            assert_eq!(fs::read(&a).unwrap(), fs::read(&b).unwrap(), "{ext}");
        }
    }
}
