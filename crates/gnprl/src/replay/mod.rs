//! The replay page: one self-contained HTML file that plays a test episode in a browser.
//!
//! [`replay_html`] inlines a [`ReplayData`] as JSON into the template `assets/replay.html`
//! (vanilla JS and CSS, no library, no network access of any kind). The page draws the arena,
//! the robot at each step with its eight IR rays coloured by reading, the failed sensors, the
//! trail, the nodes and subnodes the program executed in the step, the wheel speeds, the step
//! reward and a reward chart with its moving average and the fault events. Play/pause, speed,
//! a scrubber and keyboard shortcuts move through the episode.
//!
//! Module map: this file, the data and the page; `episode`, a recorded test episode as data
//! ([`replay_of`]) and pages written to files ([`write_replay`], [`write_run_replay`]);
//! `program`, the node table and the program's graph.
//!
//! ## Data format (`"format": "gnprl-replay"`, `"version": 1`)
//! One JSON object; arrays over steps are flat, step `k` (0-based) owning a fixed-size slice.
//! Lengths, metres, radians and seconds throughout; robot frame x forward, y left.
//! * `format` = `"gnprl-replay"`, `version` = 1: the page refuses anything else.
//! * `title`, `subtitle` (may be empty): shown in the header and as the page title.
//! * `arena`: `name`; `walls` `[{a: [x, y], b: [x, y], thickness}]` (centre line and full
//!   thickness); `obstacles` `[{centre: [x, y], radius}]`; `bounds` `[[xmin, ymin], [xmax, ymax]]`.
//! * `robot`: `radius` (0.0285), `sensor_range` (0.05: a reading `r > 0` means a hit at
//!   `range (1 - r / max_reading)` from the ray's origin, where the sensor axis leaves the body),
//!   `max_reading` (1023), `sensors` — eight `{position: [x, y], direction}` (mount point, robot
//!   frame; axis angle counter-clockwise from forward).
//! * `control_period`: seconds per step (0.064). The page shows step `k` at time
//!   `(k + 1) × control_period`, the end of the step.
//! * `start`: `[x, y, theta]`, the pose before step 0.
//! * `steps`: the number of steps `n`.
//! * `poses`: `3n` numbers, `x, y, theta` after step `k` at `3k..3k+3`, rounded to
//!   [`POSE_DECIMALS`] decimals (so [`pose_text`] is what the page shows).
//! * `readings`: `8n` integers in `0..=max_reading`, the eight readings the program saw in step
//!   `k` (taken before the step's move; a failed sensor reads 0) at `8k..8k+8`.
//! * `wheels`: `2n` integers, the `left, right` wheel speeds used in step `k`.
//! * `rewards`: `n` numbers, the step rewards, rounded to [`REWARD_DECIMALS`] decimals.
//! * `exec_counts`: `n` integers, how many nodes step `k` executed; `exec`: their
//!   `node, subnode, branch` triples, step after step, in execution order (step `k`'s start at
//!   three times the sum of the counts before it). `branch` is the judgment's result (0 = A:
//!   reading ≥ threshold, 1 = B), 0 for a processing node.
//! * `nodes`: the program's node table, index = node number: `{kind: "start" | "judgment" |
//!   "processing", name (e.g. "J3"), subnodes: [{label (e.g. "sensor 3 ≥ 512"), q}]}` (the start
//!   node has no subnodes).
//! * `faults`: `[{step, sensors: [...]}]` in step order: `sensors` fail from 0-based `step` on
//!   (they accumulate and never recover).
//! * `ma_window`: the trailing window of the reward's moving average: the average at step `k`
//!   is the mean reward of steps `max(0, k - w + 1)..=k`.
//! * `graph_svg` (optional): an inline SVG of the program; its element with id `node-K` gets
//!   the CSS class `active` while node `K` executes, and so does an element with id `edge-A-B`
//!   (or with attributes `data-from="A" data-to="B"`) while the step goes from node `A` to node
//!   `B` ([`program_graph_svg`] makes one: gnp-graph's drawing).
//!
//! ## What the page exposes for tests
//! Attributes of `<body>`: `data-ready="true"` once the first step is drawn; `data-step`, the
//! step shown (0-based); `data-pose`, its pose as `"x,y,theta"`, the data's own decimal text
//! ([`pose_text`]); `data-steps`, the step count; `data-drawn`, how many distinct steps were
//! drawn so far (a step counts once its robot, rays and trail are on the arena canvas and the
//! close-up); `data-done="true"` when `#play=end` has drawn the last step; `data-error`, the
//! message of any uncaught error or refused data (the page checks lengths, node and subnode
//! indices, readings and fault sensors before drawing anything). URL hash: `#seek=K` shows step
//! K; `#play=end` plays from step 0 to the end as fast as possible, drawing every step (the
//! side panels and the chart cursor follow once per batch of steps). `tools/replay-check.sh`
//! and `tools/replay-screenshot.sh` drive it with headless Chromium.
//!
//! Invariant: the returned HTML loads nothing: no URL, no `src`, the JSON's `<` written as
//! `\u003c` so that no string in the data can close the script element.

mod episode;
mod program;
#[cfg(test)]
mod tests;

pub use episode::{
    check_replay_path, replay_of, shown_episode, test_subtitle, write_replay, write_run_replay,
};
pub(crate) use program::nodes_from_program;
pub use program::program_graph_svg;

use khepera::{Arena, MAX_READING, Pose, SENSOR_COUNT, SENSOR_MOUNTS, SensorSet, SimConfig};
use serde::{Deserialize, Serialize};

/// The template; [`PLACEHOLDER`] is replaced by the data.
const TEMPLATE: &str = include_str!("../../assets/replay.html");

/// Where the JSON goes in the template (exactly once, inside a `type="application/json"` script).
pub(crate) const PLACEHOLDER: &str = "__REPLAY_DATA__";

/// The `format` field.
pub(crate) const FORMAT: &str = "gnprl-replay";

/// The `version` field; raised on any change of meaning.
pub(crate) const VERSION: u32 = 1;

/// Decimals kept in poses (10 µm, 10 µrad).
pub(crate) const POSE_DECIMALS: i32 = 5;

/// Decimals kept in rewards and Q values.
pub(crate) const REWARD_DECIMALS: i32 = 4;

/// The default moving-average window, steps.
pub(crate) const DEFAULT_MA_WINDOW: u32 = 100;

/// Everything the replay page shows (format in the module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayData {
    pub format: String,
    pub version: u32,
    pub title: String,
    #[serde(default)]
    pub subtitle: String,
    pub arena: ReplayArena,
    pub robot: ReplayRobot,
    pub control_period: f64,
    pub start: [f64; 3],
    pub steps: usize,
    pub poses: Vec<f64>,
    pub readings: Vec<u16>,
    pub wheels: Vec<i32>,
    pub rewards: Vec<f64>,
    pub exec_counts: Vec<u32>,
    pub exec: Vec<u32>,
    pub nodes: Vec<ReplayNode>,
    pub faults: Vec<FaultEvent>,
    pub ma_window: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub graph_svg: Option<String>,
}

/// The arena as the page draws it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayArena {
    pub name: String,
    pub walls: Vec<ReplayWall>,
    pub obstacles: Vec<ReplayObstacle>,
    pub bounds: [[f64; 2]; 2],
}

/// A wall: the centre line `a`-`b` and the full thickness.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayWall {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub thickness: f64,
}

/// A round obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayObstacle {
    pub centre: [f64; 2],
    pub radius: f64,
}

/// The robot's body and sensors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayRobot {
    pub radius: f64,
    pub sensor_range: f64,
    pub max_reading: u16,
    pub sensors: Vec<ReplaySensor>,
}

/// One sensor's mount point (robot frame) and axis angle (radians, counter-clockwise from forward).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplaySensor {
    pub position: [f64; 2],
    pub direction: f64,
}

/// One node of the program: its kind, a short name and its subnodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayNode {
    /// `"start"`, `"judgment"` or `"processing"`.
    pub kind: String,
    pub name: String,
    pub subnodes: Vec<ReplaySubnode>,
}

/// One subnode: what it does, in words, and its Q value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplaySubnode {
    pub label: String,
    pub q: f64,
}

/// Sensors failing from 0-based `step` on.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FaultEvent {
    pub step: u32,
    pub sensors: Vec<usize>,
}

/// One node executed in a step: the node, the subnode chosen there and the branch taken (0 for
/// a processing node).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Executed {
    pub node: u32,
    pub subnode: u32,
    pub branch: u32,
}

/// One ended step, as [`ReplayData::push_step`] takes it.
#[derive(Clone, Copy, Debug)]
pub struct ReplayStep<'a> {
    /// Pose after the step's move.
    pub pose: Pose,
    /// The readings the program saw (0 on a failed sensor).
    pub readings: [u16; SENSOR_COUNT],
    pub left: i32,
    pub right: i32,
    pub reward: f64,
    /// The sensors failed during the step.
    pub faults: SensorSet,
    /// The nodes executed, in order.
    pub executed: &'a [Executed],
}

impl ReplayArena {
    /// The arena's walls, obstacles and bounds.
    pub fn from_arena(arena: &Arena) -> ReplayArena {
        let (lo, hi) = arena.bounds();
        ReplayArena {
            name: arena.name().to_string(),
            walls: arena
                .walls()
                .iter()
                .map(|w| ReplayWall {
                    a: w.a,
                    b: w.b,
                    thickness: w.thickness,
                })
                .collect(),
            obstacles: arena
                .obstacles()
                .iter()
                .map(|o| ReplayObstacle {
                    centre: o.center,
                    radius: o.radius,
                })
                .collect(),
            bounds: [lo, hi],
        }
    }
}

impl ReplayRobot {
    /// The simulated Khepera I: body radius, the eight sensor mounts and the configured range.
    pub fn khepera(sim: &SimConfig) -> ReplayRobot {
        ReplayRobot {
            radius: khepera::BODY_RADIUS,
            sensor_range: sim.sensor_range,
            max_reading: MAX_READING,
            sensors: SENSOR_MOUNTS
                .iter()
                .map(|m| ReplaySensor {
                    position: m.position,
                    direction: m.direction_deg.to_radians(),
                })
                .collect(),
        }
    }
}

impl ReplayData {
    /// An episode of no steps yet in `arena`, starting at the arena's start pose, with the node
    /// table `nodes` (e.g. `nodes_from_program`).
    pub fn new(title: &str, arena: &Arena, sim: &SimConfig, nodes: Vec<ReplayNode>) -> ReplayData {
        let start = arena.start();
        ReplayData {
            format: FORMAT.to_string(),
            version: VERSION,
            title: title.to_string(),
            subtitle: String::new(),
            arena: ReplayArena::from_arena(arena),
            robot: ReplayRobot::khepera(sim),
            control_period: sim.control_period,
            start: [start.x, start.y, start.theta],
            steps: 0,
            poses: Vec::new(),
            readings: Vec::new(),
            wheels: Vec::new(),
            rewards: Vec::new(),
            exec_counts: Vec::new(),
            exec: Vec::new(),
            nodes,
            faults: Vec::new(),
            ma_window: DEFAULT_MA_WINDOW,
            graph_svg: None,
        }
    }

    /// Appends the next step, rounding as the format says and recording new faults as an event.
    ///
    /// # Panics
    /// If a sensor failed before this step is not failed in it (sensors never recover).
    pub fn push_step(&mut self, step: &ReplayStep) {
        let failed = self.faulty();
        assert!(
            step.faults.union(failed) == step.faults,
            "step {}: sensors {failed} failed before, only {} now (sensors never recover)",
            self.steps,
            step.faults
        );
        let new: Vec<usize> = step
            .faults
            .iter()
            .filter(|&s| !failed.contains(s))
            .collect();
        if !new.is_empty() {
            self.faults.push(FaultEvent {
                step: self.steps as u32,
                sensors: new,
            });
        }
        let Pose { x, y, theta } = step.pose;
        self.poses
            .extend([x, y, theta].map(|v| rounded(v, POSE_DECIMALS)));
        self.readings.extend(step.readings);
        self.wheels.extend([step.left, step.right]);
        self.rewards.push(rounded(step.reward, REWARD_DECIMALS));
        self.exec_counts.push(step.executed.len() as u32);
        for e in step.executed {
            self.exec.extend([e.node, e.subnode, e.branch]);
        }
        self.steps += 1;
    }

    /// The sensors failed so far (the union of the fault events).
    pub fn faulty(&self) -> SensorSet {
        let mut set = SensorSet::empty();
        for s in self.faults.iter().flat_map(|e| &e.sensors) {
            set.insert(*s);
        }
        set
    }

    /// The data as JSON, safe to put inside a `<script>` element: every `<` is `\u003c` (it can
    /// only occur inside strings, where the escape means the same).
    pub fn to_inline_json(&self) -> String {
        // Plain data with finite numbers: serialising cannot fail.
        let json = serde_json::to_string(self).expect("replay data serialises to JSON");
        json.replace('<', "\\u003c")
    }
}

/// The replay page of `data`: the template with the data inlined.
pub fn replay_html(data: &ReplayData) -> String {
    let (before, after) = TEMPLATE
        .split_once(PLACEHOLDER)
        .expect("the replay template has its placeholder");
    let json = data.to_inline_json();
    let mut html = String::with_capacity(before.len() + json.len() + after.len());
    html.push_str(before);
    html.push_str(&json);
    html.push_str(after);
    html
}

/// `value` rounded to `decimals` decimals, without a negative zero (the nearest double to the
/// decimal, so that JSON writes it with at most `decimals` decimals).
pub(crate) fn rounded(value: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    let r = (value * scale).round() / scale;
    if r == 0.0 { 0.0 } else { r }
}

/// The text the page shows in `data-pose` for a step whose pose is `pose`: `"x,y,theta"`, each
/// rounded to five decimals (`POSE_DECIMALS`) and written as the JSON has it (e.g. `"0.61234,0.5,1.0"`).
pub fn pose_text(pose: Pose) -> String {
    [pose.x, pose.y, pose.theta]
        .map(|v| serde_json::to_string(&rounded(v, POSE_DECIMALS)).expect("a finite number"))
        .join(",")
}
