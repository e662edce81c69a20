//! The picture of a test episode: the robot's path in its arena, with the points where sensors
//! failed marked and the robot drawn where the episode ended; and [`floor_plan`], what a
//! simulator's arena looks like to the chart crate (which knows no simulator).

use crate::error::Result;
use crate::scenario::EpisodeRecord;
use gnprl_plot::{ArenaPicture, Disc, FloorPlan, Placement, WallSegment};
use khepera::{Arena, Pose};
use std::path::Path;

/// `arena` as plain geometry to draw: its walls, obstacles, start pose, bounds and the Khepera's
/// body radius.
pub fn floor_plan(arena: &Arena) -> FloorPlan {
    FloorPlan {
        name: arena.name().to_string(),
        walls: arena
            .walls()
            .iter()
            .map(|w| WallSegment {
                a: w.a,
                b: w.b,
                thickness: w.thickness,
            })
            .collect(),
        obstacles: arena
            .obstacles()
            .iter()
            .map(|o| Disc {
                center: o.center,
                radius: o.radius,
            })
            .collect(),
        start: placement(arena.start()),
        body_radius: khepera::BODY_RADIUS,
        bounds: arena.bounds(),
    }
}

/// A simulator pose as the chart crate's placement.
pub fn placement(pose: Pose) -> Placement {
    Placement {
        x: pose.x,
        y: pose.y,
        theta: pose.theta,
    }
}

/// The path of an episode in its arena, with the points where sensors failed marked.
pub fn trajectory(path: &Path, arena: &Arena, episode: &EpisodeRecord, title: &str) -> Result<()> {
    let trajectory: Vec<[f64; 2]> = std::iter::once([arena.start().x, arena.start().y])
        .chain(episode.trace.iter().map(|t| [t.pose.x, t.pose.y]))
        .collect();
    let mut markers = Vec::new();
    for pair in episode.trace.windows(2) {
        if pair[1].faults != pair[0].faults {
            let new = pair[1].faults.bits() & !pair[0].faults.bits();
            let names: Vec<String> = khepera::SensorSet::from_bits(new)
                .iter()
                .map(|s| s.to_string())
                .collect();
            markers.push((
                [pair[1].pose.x, pair[1].pose.y],
                format!(
                    "step {}: sensor {} fails",
                    pair[1].step + 1,
                    names.join("+")
                ),
            ));
        }
    }
    if let Some(first) = episode.trace.first().filter(|t| !t.faults.is_empty()) {
        markers.insert(
            0,
            (
                [arena.start().x, arena.start().y],
                format!("faulty from the start: {}", first.faults),
            ),
        );
    }
    let plan = floor_plan(arena);
    let picture = ArenaPicture {
        arena: &plan,
        title: title.to_string(),
        trajectory,
        markers,
        robot: episode.trace.last().map(|t| placement(t.pose)),
        rays: Vec::new(),
    };
    Ok(gnprl_plot::arena(path, &picture, (800, 800))?)
}

/// Draws one picture twice, as `<stem>.svg` and `<stem>.png` in `out`.
pub fn svg_and_png(out: &Path, stem: &str, draw: impl Fn(&Path) -> Result<()>) -> Result<()> {
    for ext in ["svg", "png"] {
        draw(&out.join(format!("{stem}.{ext}")))?;
    }
    Ok(())
}
