//! Renders one picture of each kind (PNG and SVG) into a directory, to look at:
//! `cargo run -p gnprl-plot --example gallery -- /tmp/gallery`.
//!
//! The arena pictures show a made-up floor plan and path (this crate knows no simulator; the
//! wall task draws the simulator's arenas through `gnprl::floor_plan`).

use std::path::PathBuf;

use gnprl_plot::{
    ArenaPicture, Disc, FloorPlan, Interval, IntervalChart, IntervalSeries, LineChart, Placement,
    Series, WallSegment, arena, interval_chart, line_chart, panels,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "gallery".to_string()),
    );
    let configs = ["GNP-RL", "GNP-RL, 4 sensors", "standard GNP", "GP"];
    let curve = |k: usize, g: usize| {
        let g = g as f64;
        let rate = 6.0 + 4.0 * k as f64;
        (0.9 - 0.12 * k as f64) * (1.0 - (-g / rate).exp()) + 0.01 * (g * 0.7 + k as f64).sin()
    };
    let chart = |title: &str, markers: Vec<(f64, String)>| LineChart {
        title: title.to_string(),
        x_label: "generation".to_string(),
        y_label: "best fitness".to_string(),
        series: (0..configs.len())
            .map(|k| Series {
                name: configs[k].to_string(),
                points: (0..=100).map(|g| (g as f64, curve(k, g))).collect(),
            })
            .collect(),
        y_range: None,
        vertical_markers: markers,
        band: (0..configs.len())
            .map(|k| Series {
                name: String::new(),
                points: (0..=100)
                    .map(|g| (g as f64, 0.02 + 0.01 * k as f64))
                    .collect(),
            })
            .collect(),
    };
    let fig8 = chart(
        "Best fitness per generation (mean of 10 runs, band: ±1 s.d.)",
        vec![],
    );
    for ext in ["png", "svg"] {
        line_chart(&dir.join(format!("fig8.{ext}")), &fig8, (1000, 620))?;
    }

    let failures = vec![
        (30.0, "sensor 2 fails".to_string()),
        (34.0, "sensor 5 fails".to_string()),
        (70.0, "sensor 0 fails".to_string()),
    ];
    let fig9: Vec<LineChart> = configs
        .iter()
        .map(|name| LineChart {
            series: chart("", vec![]).series.into_iter().take(2).collect(),
            ..chart(name, failures.clone())
        })
        .collect();
    for ext in ["png", "svg"] {
        panels(
            &dir.join(format!("fig9.{ext}")),
            "Fitness under sensor failures",
            &fig9,
            2,
            (1400, 900),
        )?;
    }

    let plan = room();
    let picture = drive(&plan, 600);
    for ext in ["png", "svg"] {
        arena(&dir.join(format!("arena_room.{ext}")), &picture, (800, 800))?;
    }
    arena(&dir.join("arena_wide.png"), &drive(&plan, 300), (1000, 500))?;

    let claims = claims_chart();
    let rows = claims.categories.len() as u32;
    let arenas = arenas_chart();
    for ext in ["png", "svg"] {
        interval_chart(
            &dir.join(format!("interval_claims.{ext}")),
            &claims,
            (1400, 60 + 34 * rows),
        )?;
        interval_chart(
            &dir.join(format!("interval_arenas.{ext}")),
            &arenas,
            (900, 600),
        )?;
    }
    println!("wrote pictures to {}", dir.display());
    Ok(())
}

/// A 1.2 m × 0.8 m room with an inner wall and two round obstacles.
fn room() -> FloorPlan {
    let wall = |a: [f64; 2], b: [f64; 2]| WallSegment {
        a,
        b,
        thickness: 0.02,
    };
    FloorPlan {
        name: "room".to_string(),
        walls: vec![
            wall([0.0, 0.0], [1.2, 0.0]),
            wall([1.2, 0.0], [1.2, 0.8]),
            wall([1.2, 0.8], [0.0, 0.8]),
            wall([0.0, 0.8], [0.0, 0.0]),
            wall([0.6, 0.0], [0.6, 0.35]),
        ],
        obstacles: vec![
            Disc {
                center: [0.3, 0.55],
                radius: 0.06,
            },
            Disc {
                center: [0.95, 0.3],
                radius: 0.08,
            },
        ],
        start: Placement {
            x: 0.15,
            y: 0.15,
            theta: 0.0,
        },
        body_radius: 0.0275,
        bounds: ([-0.01, -0.01], [1.21, 0.81]),
    }
}

/// A looping path of `steps` points around the room, a sensor failing a third of the way in, the
/// robot and two rays at its end.
fn drive(plan: &FloorPlan, steps: usize) -> ArenaPicture<'_> {
    let trajectory: Vec<[f64; 2]> = (0..steps)
        .map(|i| i as f64 / steps as f64 * std::f64::consts::TAU)
        .map(|t| [0.6 + 0.45 * t.cos(), 0.5 + 0.22 * t.sin()])
        .collect();
    let end = trajectory[steps - 1];
    ArenaPicture {
        arena: plan,
        title: format!("A made-up path in \"{}\" ({steps} steps)", plan.name),
        markers: vec![(trajectory[steps / 3], "sensor 2 fails".to_string())],
        robot: Some(Placement {
            x: end[0],
            y: end[1],
            theta: std::f64::consts::FRAC_PI_2,
        }),
        rays: vec![
            (end, [end[0] + 0.1, end[1]]),
            (end, [end[0] + 0.07, end[1] + 0.07]),
        ],
        trajectory,
    }
}

/// A forest plot of made-up claims: the effect size A12 and its 95 % interval per claim, coloured
/// by verdict, over the band of no meaningful effect.
fn claims_chart() -> IntervalChart {
    let verdicts = [
        "supported",
        "contradicted",
        "no meaningful effect",
        "inconclusive",
    ];
    let subjects = [
        "GNP-RL 2sub beats SGNP on wall following",
        "GNP-RL 4sub beats GNP-RL 2sub after sensor 2 fails",
        "adaptive learning rate beats the fixed one in the maze arena under every failure order",
        "SGNP's fitness falls after two sensor failures",
        "the tileworld score rises with the number of sub-nodes",
        "Q-learning keeps the robot off the walls",
    ];
    let n = 25;
    let categories: Vec<String> = (0..n)
        .map(|i| format!("H{}: {}", i + 1, subjects[i % subjects.len()]))
        .collect();
    let verdict_of = |i: usize| [0, 0, 2, 1, 3, 0, 2][i % 7];
    let series = verdicts
        .iter()
        .enumerate()
        .map(|(v, name)| IntervalSeries {
            name: name.to_string(),
            points: (0..n)
                .map(|i| {
                    (verdict_of(i) == v).then(|| {
                        let value = match v {
                            0 => 0.72 + 0.01 * (i % 9) as f64,
                            1 => 0.25 - 0.01 * (i % 5) as f64,
                            2 => 0.5 + 0.01 * (i % 7) as f64 - 0.03,
                            _ => 0.62,
                        };
                        let half = 0.05 + 0.01 * (i % 4) as f64 + if v == 3 { 0.1 } else { 0.0 };
                        Interval {
                            value,
                            low: (value - half).max(0.0),
                            high: (value + half).min(1.0),
                        }
                    })
                })
                .collect(),
        })
        .collect();
    IntervalChart {
        title: "Effect sizes of the claims (A12 with 95 % interval)".to_string(),
        x_label: "A12".to_string(),
        categories,
        series,
        x_range: Some((0.0, 1.0)),
        reference_lines: vec![(0.5, "no difference".to_string())],
        band: Some((
            0.36,
            0.64,
            "no meaningful effect (0.36 to 0.64)".to_string(),
        )),
        dodge: false,
    }
}

/// Mean reward per arena of six configurations, each with its 95 % interval, dodged in the row.
fn arenas_chart() -> IntervalChart {
    let configurations = [
        "SGNP",
        "GNP-RL 2sub",
        "GNP-RL 4sub",
        "GNP-RL 2sub, adaptive",
        "GNP-RL 4sub, adaptive",
        "GP",
    ];
    let arenas = ["default", "maze", "corridor", "open field"];
    IntervalChart {
        title: "Mean reward per arena (95 % bootstrap interval)".to_string(),
        x_label: "mean reward".to_string(),
        categories: arenas.iter().map(|a| a.to_string()).collect(),
        series: configurations
            .iter()
            .enumerate()
            .map(|(k, name)| IntervalSeries {
                name: name.to_string(),
                points: (0..arenas.len())
                    .map(|a| {
                        let value = 120.0 + 25.0 * k as f64 - 18.0 * a as f64
                            + 9.0 * ((k * 3 + a) as f64).sin();
                        let half = 12.0 + 3.0 * ((k + a) % 4) as f64;
                        Some(Interval {
                            value,
                            low: value - half,
                            high: value + half,
                        })
                    })
                    .collect(),
            })
            .collect(),
        x_range: None,
        reference_lines: vec![],
        band: None,
        dodge: true,
    }
}
