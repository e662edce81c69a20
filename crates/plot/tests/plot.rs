//! Every picture kind written as SVG and PNG from small synthetic inputs; the atomic write; errors.
//! Diagrams: ids, geometry shared by both formats, broken input left out. Interval charts
//! (`plot/interval.rs`): labels and legend, refused shapes, non-finite points, long labels, the
//! same bytes twice.

use std::fs;
use std::path::{Path, PathBuf};

use gnprl_plot::{
    Anchor, ArenaPicture, Arrow, Diagram, DiagramBox, Disc, FloorPlan, Interval, IntervalChart,
    IntervalSeries, Label, LineChart, PALETTE, Placement, PlotError, Series, Stripe, WallSegment,
    arena, arena_rgb, diagram, diagram_svg, interval_chart, line_chart, panels, text_width,
    write_atomically,
};

const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";

/// A fresh, empty directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("gnprl-plot-tests")
        .join(test);
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// The files in `dir`, by name.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Writes `name.svg` and `name.png` in a fresh directory with `write` and checks both files, that
/// the SVG holds every one of `texts`, and that nothing else (no `.tmp`) is left behind.
fn check(name: &str, texts: &[&str], write: impl Fn(&Path) -> Result<(), PlotError>) {
    let dir = scratch(name);
    let svg_path = dir.join(format!("{name}.svg"));
    let png_path = dir.join(format!("{name}.png"));
    write(&svg_path).unwrap_or_else(|e| panic!("{e}"));
    write(&png_path).unwrap_or_else(|e| panic!("{e}"));

    let svg = fs::read_to_string(&svg_path).unwrap();
    assert!(svg.contains("<svg"), "{name}.svg is not SVG");
    for text in texts {
        assert!(svg.contains(text), "{name}.svg lacks {text:?}");
    }
    let png = fs::read(&png_path).unwrap();
    assert!(png.starts_with(PNG_MAGIC), "{name}.png is not PNG");
    assert!(
        png.len() > 1000,
        "{name}.png is suspiciously small ({} bytes)",
        png.len()
    );
    assert_eq!(
        listing(&dir),
        vec![format!("{name}.png"), format!("{name}.svg")]
    );
}

/// Checks that writing to `picture.jpg` fails naming the path and leaves the directory empty.
fn check_unsupported(name: &str, write: impl Fn(&Path) -> Result<(), PlotError>) {
    let dir = scratch(name);
    let path = dir.join("picture.jpg");
    let err = write(&path).unwrap_err();
    assert!(
        matches!(err, PlotError::UnsupportedExtension { .. }),
        "{err:?}"
    );
    assert!(
        err.to_string().contains(&path.display().to_string()),
        "{err}"
    );
    assert!(listing(&dir).is_empty());
}

fn fitness_chart(title: &str) -> LineChart {
    let curve = |scale: f64| {
        (0..=50)
            .map(|g| (f64::from(g), scale * (1.0 - (-f64::from(g) / 12.0).exp())))
            .collect()
    };
    LineChart {
        title: title.to_string(),
        x_label: "generation".to_string(),
        y_label: "best fitness".to_string(),
        series: vec![
            Series {
                name: "GNP-RL 8 sensors".to_string(),
                points: curve(1.0),
            },
            Series {
                name: "GNP-RL 4 sensors".to_string(),
                points: curve(0.8),
            },
            Series {
                name: "standard GNP".to_string(),
                points: curve(0.6),
            },
        ],
        y_range: None,
        vertical_markers: vec![
            (20.0, "sensor 2 fails".to_string()),
            (35.0, "sensor 5 fails".to_string()),
        ],
        band: vec![Series {
            name: String::new(),
            points: (0..=50).map(|g| (f64::from(g), 0.05)).collect(),
        }],
    }
}

/// A 1 m × 0.6 m box with one round obstacle, the robot starting near a corner.
fn small_arena() -> FloorPlan {
    let wall = |a: [f64; 2], b: [f64; 2]| WallSegment {
        a,
        b,
        thickness: 0.02,
    };
    FloorPlan {
        name: "box".to_string(),
        walls: vec![
            wall([0.0, 0.0], [1.0, 0.0]),
            wall([1.0, 0.0], [1.0, 0.6]),
            wall([1.0, 0.6], [0.0, 0.6]),
            wall([0.0, 0.6], [0.0, 0.0]),
        ],
        obstacles: vec![Disc {
            center: [0.6, 0.3],
            radius: 0.08,
        }],
        start: Placement {
            x: 0.15,
            y: 0.15,
            theta: 0.0,
        },
        body_radius: 0.0275,
        bounds: ([-0.01, -0.01], [1.01, 0.61]),
    }
}

fn picture(arena: &FloorPlan) -> ArenaPicture<'_> {
    let trajectory: Vec<[f64; 2]> = (0..200)
        .map(|i| f64::from(i) / 200.0 * std::f64::consts::TAU)
        .map(|t| [0.5 + 0.35 * t.cos(), 0.3 + 0.2 * t.sin()])
        .collect();
    ArenaPicture {
        arena,
        title: "wall following in box".to_string(),
        markers: vec![(trajectory[60], "sensor 2 fails".to_string())],
        robot: Some(Placement {
            x: 0.85,
            y: 0.3,
            theta: 1.5,
        }),
        rays: vec![([0.87, 0.31], [0.95, 0.31]), ([0.86, 0.33], [0.9, 0.4])],
        trajectory,
    }
}

#[test]
fn line_chart_writes_svg_and_png() {
    let chart = fitness_chart("Best fitness per generation");
    let names = [
        "Best fitness per generation",
        "GNP-RL 8 sensors",
        "GNP-RL 4 sensors",
        "standard GNP",
        "sensor 2 fails",
    ];
    check("line_chart", &names, |path| {
        line_chart(path, &chart, (800, 500))
    });
}

#[test]
fn panels_write_svg_and_png() {
    let charts = [
        fitness_chart("8 sensors"),
        fitness_chart("4 sensors"),
        fitness_chart("2 sensors"),
    ];
    let names = [
        "Sensor failures",
        "8 sensors",
        "4 sensors",
        "2 sensors",
        "standard GNP",
    ];
    check("panels", &names, |path| {
        panels(path, "Sensor failures", &charts, 2, (1000, 700))
    });
}

#[test]
fn arena_writes_svg_and_png() {
    let arena_ = small_arena();
    let picture = picture(&arena_);
    check(
        "arena",
        &["wall following in box", "sensor 2 fails", "x (m)"],
        |path| arena(path, &picture, (700, 500)),
    );
}

/// The in-memory picture is the PNG's pixels, and writes nothing.
#[test]
fn arena_rgb_is_the_png_pixels() {
    let arena_ = small_arena();
    let picture = picture(&arena_);
    let dir = scratch("arena-rgb");
    let png = dir.join("a.png");
    arena(&png, &picture, (300, 200)).unwrap();
    let decoded = image::open(&png).unwrap().to_rgb8();
    let rgb = arena_rgb(&picture, (300, 200)).unwrap();
    assert_eq!(rgb.len(), 300 * 200 * 3);
    assert_eq!(rgb, decoded.into_raw());
    assert!(rgb.iter().any(|&b| b < 128), "something dark is drawn");
    let e = arena_rgb(&picture, (0, 10)).unwrap_err().to_string();
    assert!(
        e.contains("(in-memory RGB image)") && e.contains("0x10"),
        "{e}"
    );
}

#[test]
fn arena_without_title_is_titled_by_its_name() {
    let arena_ = small_arena();
    let picture = ArenaPicture {
        arena: &arena_,
        title: String::new(),
        trajectory: vec![],
        markers: vec![],
        robot: None,
        rays: vec![],
    };
    check("arena_untitled", &["box"], |path| {
        arena(path, &picture, (400, 300))
    });
}

#[test]
fn unsupported_extension_is_an_error_naming_the_path() {
    let chart = fitness_chart("t");
    check_unsupported("unsupported_line_chart", |path| {
        line_chart(path, &chart, (400, 300))
    });
    check_unsupported("unsupported_panels", |path| {
        panels(path, "t", std::slice::from_ref(&chart), 1, (400, 300))
    });
    let arena_ = small_arena();
    let picture = picture(&arena_);
    check_unsupported("unsupported_arena", |path| {
        arena(path, &picture, (400, 300))
    });
    let claims = claims_chart(3);
    check_unsupported("unsupported_interval", |path| {
        interval_chart(path, &claims, (400, 300))
    });
}

#[test]
fn zero_columns_and_zero_size_are_errors_naming_the_path() {
    let dir = scratch("bad_layout");
    let path = dir.join("p.svg");
    let err = panels(&path, "t", &[fitness_chart("a")], 0, (400, 300)).unwrap_err();
    assert!(
        matches!(err, PlotError::NoColumns { .. }) && err.to_string().contains("p.svg"),
        "{err}"
    );
    let err = line_chart(&path, &fitness_chart("a"), (0, 300)).unwrap_err();
    assert!(
        matches!(err, PlotError::InvalidSize { .. }) && err.to_string().contains("p.svg"),
        "{err}"
    );
    assert!(listing(&dir).is_empty());
}

#[test]
fn rewriting_replaces_the_file_and_missing_directories_are_created() {
    let dir = scratch("rewrite");
    let path = dir.join("figs").join("fig8.svg");
    line_chart(&path, &fitness_chart("first"), (400, 300)).unwrap();
    line_chart(&path, &fitness_chart("second"), (400, 300)).unwrap();
    let svg = fs::read_to_string(&path).unwrap();
    assert!(svg.contains("second") && !svg.contains("first"));
    assert_eq!(listing(&dir.join("figs")), vec!["fig8.svg".to_string()]);
}

#[test]
fn failed_write_leaves_no_tmp_file() {
    // The target is a directory, so the rename over it fails after the .tmp file was written.
    let dir = scratch("failed_write");
    let path = dir.join("taken.svg");
    fs::create_dir(&path).unwrap();
    let err = line_chart(&path, &fitness_chart("t"), (400, 300)).unwrap_err();
    assert!(
        matches!(err, PlotError::Io { .. }) && err.to_string().contains("taken.svg"),
        "{err}"
    );
    assert_eq!(listing(&dir), vec!["taken.svg".to_string()]);
}

#[test]
fn degenerate_charts_still_draw() {
    // Empty series, a single point, NaN points, a fixed range the data overshoot, markers with no data.
    let chart = LineChart {
        title: "odd <data> & more".to_string(),
        series: vec![
            Series {
                name: "empty".to_string(),
                points: vec![],
            },
            Series {
                name: "one point".to_string(),
                points: vec![(3.0, 2.0)],
            },
            Series {
                name: "with NaN".to_string(),
                points: vec![
                    (0.0, f64::NAN),
                    (1.0, 5.0),
                    (f64::INFINITY, 1.0),
                    (4.0, -3.0),
                ],
            },
        ],
        y_range: Some((0.0, 1.0)),
        vertical_markers: vec![(f64::NAN, "never".to_string()), (2.0, String::new())],
        band: vec![Series::default(); 5],
        ..LineChart::default()
    };
    check(
        "degenerate",
        &["odd &lt;data&gt; &amp; more", "one point"],
        |path| line_chart(path, &chart, (300, 200)),
    );
    check("empty_chart", &[], |path| {
        line_chart(path, &LineChart::default(), (300, 200))
    });
    check("no_panels", &["nothing"], |path| {
        panels(path, "nothing", &[], 3, (300, 200))
    });
}

#[test]
fn tiny_pictures_do_not_panic() {
    // Label areas and margins larger than the picture must not underflow inside plotters.
    let dir = scratch("tiny");
    let arena_ = small_arena();
    let picture = picture(&arena_);
    for size in [(1, 1), (20, 10), (60, 40)] {
        for ext in ["svg", "png"] {
            let path = dir.join(format!("t{}x{}.{ext}", size.0, size.1));
            // Drawing may fail for want of room; it must not panic, and must leave no .tmp file.
            let _ = line_chart(&path, &fitness_chart("tiny"), size);
            let _ = panels(
                &path,
                "tiny",
                &[fitness_chart("a"), fitness_chart("b")],
                2,
                size,
            );
            let _ = arena(&path, &picture, size);
            let _ = interval_chart(&path, &claims_chart(25), size);
            let _ = interval_chart(&path, &arenas_chart(), size);
        }
    }
    assert!(listing(&dir).iter().all(|name| !name.ends_with(".tmp")));
}

fn note(x: f64, y: f64, text: &str, anchor: Anchor) -> Label {
    Label {
        x,
        y,
        text: text.to_string(),
        size: 12.0,
        color: [0, 0, 0],
        anchor,
    }
}

/// Two boxes joined by an arrow with a label, a title.
fn small_diagram() -> Diagram {
    let boxed = |id: &str, x: f64, y: f64, rows: &[&str]| DiagramBox {
        id: id.to_string(),
        x,
        y,
        width: 140.0,
        height: 20.0 + 18.0 * rows.len() as f64,
        fill: [255, 255, 255],
        stroke: [80, 80, 80],
        stroke_width: 1.0,
        stripes: vec![Stripe {
            y,
            height: 20.0,
            fill: [210, 230, 245],
        }],
        rules: vec![y + 20.0],
        labels: std::iter::once(note(x + 6.0, y + 10.0, id, Anchor::Start))
            .chain(
                rows.iter()
                    .enumerate()
                    .map(|(i, r)| note(x + 134.0, y + 29.0 + 18.0 * i as f64, r, Anchor::End)),
            )
            .collect(),
    };
    Diagram {
        width: 400.0,
        height: 300.0,
        background: [255, 255, 255],
        notes: vec![note(10.0, 12.0, "boxes & <arrows>", Anchor::Start)],
        arrows: vec![Arrow {
            id: "edge-a-b".into(),
            start: [80.0, 80.0],
            curves: vec![[[80.0, 120.0], [300.0, 140.0], [300.0, 190.0]]],
            width: 3.0,
            color: [40, 60, 90],
            label: Some(note(190.0, 135.0, "0A 2B", Anchor::Middle)),
        }],
        boxes: vec![
            boxed("node-0", 10.0, 30.0, &["sensor 3 ≥ 512", "Q 0.125"]),
            boxed("node-1", 230.0, 190.0, &["right wheel = 7"]),
        ],
    }
}

#[test]
fn diagram_writes_svg_and_png_with_the_callers_ids() {
    let d = small_diagram();
    check(
        "diagram",
        &[
            r#"<g id="node-0" class="box">"#,
            r#"<g id="node-1" class="box">"#,
            r#"<g id="edge-a-b" class="arrow">"#,
            "sensor 3 ≥ 512",
            "boxes &amp; &lt;arrows&gt;",
            "0A 2B",
        ],
        |path| diagram(path, &d),
    );
    // The file's SVG is the string's.
    let dir = scratch("diagram_same");
    let path = dir.join("d.svg");
    diagram(&path, &d).unwrap();
    assert_eq!(fs::read_to_string(&path).unwrap(), diagram_svg(&d));
}

#[test]
fn diagram_png_draws_the_boxes_where_they_are() {
    let d = small_diagram();
    let dir = scratch("diagram_pixels");
    let path = dir.join("d.png");
    diagram(&path, &d).unwrap();
    let img = image_rgb(&path);
    let at = |x: u32, y: u32| img.get_pixel(x, y).0;
    // Inside the header stripe of node-0 (away from its text), and the white background.
    assert_eq!(at(140, 35), [210, 230, 245]);
    assert_eq!(at(395, 5), [255, 255, 255]);
    // The arrow's curve passes through (114.4, 107.0) a quarter of its way, in its colour.
    let mut near = (112..=117).flat_map(|x| (105..=109).map(move |y| (x, y)));
    assert!(
        near.any(|(x, y)| at(x, y) == [40, 60, 90]),
        "no line near (114, 107)"
    );
}

fn image_rgb(path: &Path) -> image::RgbImage {
    image::open(path).unwrap().to_rgb8()
}

#[test]
fn diagram_leaves_out_what_it_cannot_draw() {
    let mut d = small_diagram();
    d.arrows[0].curves[0][1] = [f64::NAN, 1.0];
    d.boxes[1].width = f64::INFINITY;
    d.notes.push(note(f64::NAN, 0.0, "lost", Anchor::Start));
    let svg = diagram_svg(&d);
    assert!(!svg.contains("edge-a-b") && !svg.contains("node-1") && !svg.contains("lost"));
    assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
    assert!(svg.contains("node-0"));
    let dir = scratch("diagram_broken");
    diagram(&dir.join("d.png"), &d).unwrap();
    // A picture without a size is refused, naming the file.
    d.width = f64::NAN;
    let err = diagram(&dir.join("e.png"), &d).unwrap_err();
    assert!(matches!(err, PlotError::InvalidSize { .. }) && err.to_string().contains("e.png"));
    assert_eq!(listing(&dir), vec!["d.png".to_string()]);
}

#[test]
fn text_width_measures_the_font_the_pictures_use() {
    assert!(text_width("WWW", 12.0) > text_width("iii", 12.0));
    let w = text_width("sensor 3 ≥ 512", 12.0);
    // DejaVu Sans at 12 px: a little under 7 px per character of this text.
    assert!((70.0..100.0).contains(&w), "{w}");
}

#[test]
fn any_bytes_are_written_atomically() {
    let dir = scratch("atomic_bytes");
    let path = dir.join("sub").join("g.dot");
    write_atomically(&path, b"digraph {}").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"digraph {}");
    assert_eq!(listing(&dir.join("sub")), vec!["g.dot".to_string()]);
}

#[path = "plot/interval.rs"]
mod interval;

use interval::{arenas_chart, claims_chart};
