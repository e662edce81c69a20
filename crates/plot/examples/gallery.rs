//! Renders one picture of each kind (PNG and SVG) into a directory, to look at:
//! `cargo run -p gnprl-plot --example gallery -- /tmp/gallery`.
//!
//! The arena pictures show a crude hand-written right-wall follower driving the simulator, not an
//! evolved program.

use std::path::PathBuf;

use gnprl_plot::{
    ArenaPicture, Interval, IntervalChart, IntervalSeries, LineChart, Series, arena,
    interval_chart, line_chart, panels,
};
use khepera::{Arena, SENSOR_COUNT, SensorSet, SimConfig, World};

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

    for name in Arena::builtin_names() {
        let arena_ = Arena::builtin(name).expect("built-in arena");
        let picture = drive(&arena_, 600);
        for ext in ["png", "svg"] {
            arena(
                &dir.join(format!("arena_{name}.{ext}")),
                &picture,
                (800, 800),
            )?;
        }
    }
    let wide = Arena::builtin("default").expect("built-in arena");
    arena(&dir.join("arena_wide.png"), &drive(&wide, 300), (1000, 500))?;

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

/// Drives a crude right-wall follower for `steps` steps; sensor 2 fails a third of the way in.
fn drive(arena_: &Arena, steps: usize) -> ArenaPicture<'_> {
    let mut world = World::new(arena_, &SimConfig::default(), 7);
    let mut trajectory = Vec::new();
    let mut markers = Vec::new();
    for step in 0..steps {
        if step == steps / 3 {
            world.set_faults(SensorSet::from_indices(&[2]).expect("sensor index"));
            let p = world.pose();
            markers.push(([p.x, p.y], "sensor 2 fails".to_string()));
        }
        let r = world.readings();
        let front = r[2].max(r[3]);
        let right = r[4].max(r[5]);
        let (left, right_wheel) = if front > 300 {
            (-4, 4)
        } else if right > 500 {
            (3, 6)
        } else if right < 100 {
            (7, 3)
        } else {
            (6, 6)
        };
        world.set_wheel_speeds(left, right_wheel);
        world.step();
        let p = world.pose();
        trajectory.push([p.x, p.y]);
    }
    let range = SimConfig::default().sensor_range;
    let rays = (0..SENSOR_COUNT)
        .map(|i| {
            let ray = world.sensor_ray(i);
            (ray.origin, ray.point_at(ray.hit.unwrap_or(range)))
        })
        .collect();
    ArenaPicture {
        arena: arena_,
        title: format!(
            "Right-wall follower in \"{}\" ({steps} steps)",
            arena_.name()
        ),
        trajectory,
        markers,
        robot: Some(world.pose()),
        rays,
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
