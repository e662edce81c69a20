//! How much of the wall-following fitness an arena gives away without sensing.
//!
//! For an arena (a built-in name or a file path; several may be given, default: all built-ins),
//! prints the best open-loop controller — constant wheel speeds, all 21 x 21 pairs in [-10, 10]^2,
//! 1000 steps from the start pose — next to a simple hand-written reactive wall follower.
//!
//! Fitness = mean over the steps of the wall-following reward of the GNP-RL task,
//!   r = (vR + vL) / 20 * (1 - sqrt(|vR - vL| / 20)) * C,
//!   C = 1 if all eight true readings are < 1000 and at least one is > 100, else 0,
//! with the readings taken after each step. The formula belongs to the task, not to the simulator;
//! it lives here only to measure arenas.
//!
//! Run: `cargo run --release -p khepera --example open_loop -- default square maze`

use khepera::{Arena, SimConfig, World};

const STEPS: u64 = 1000;
const NOISE_SEED: u64 = 1;

/// The task's reward for one step.
fn reward(left: i32, right: i32, readings: &[u16; 8]) -> f64 {
    let c = readings.iter().all(|&r| r < 1000) && readings.iter().any(|&r| r > 100);
    if !c {
        return 0.0;
    }
    let (vl, vr) = (f64::from(left), f64::from(right));
    (vr + vl) / 20.0 * (1.0 - ((vr - vl).abs() / 20.0).sqrt())
}

/// Mean reward of `STEPS` steps of `controller` (readings -> wheel speeds) from the start pose.
fn fitness(
    arena: &Arena,
    config: &SimConfig,
    mut controller: impl FnMut(&[u16; 8]) -> (i32, i32),
) -> f64 {
    let mut world = World::new(arena, config, NOISE_SEED);
    let mut total = 0.0;
    let mut readings = world.true_readings();
    for _ in 0..STEPS {
        let (l, r) = controller(&readings);
        world.set_wheel_speeds(l, r);
        world.step();
        readings = world.true_readings();
        total += reward(l, r, &readings);
    }
    total / STEPS as f64
}

/// A reactive wall follower keeping the wall on one side (`right = true`: sensors 4 and 5) about
/// 1 cm away, with a little memory:
/// - something ahead (sensor 2 or 3 above 200, or the far-side diagonal above 600): turn on the
///   spot away from the wall side;
/// - a wall on the side (side or diagonal above 100): steer by a PD law on the estimated distance
///   to the wall (from the side reading, or the diagonal one if that is nearer);
/// - no wall: curve towards the wall side for 30 steps (to round an outside corner), then drive
///   straight to find a wall.
fn wall_follower(right: bool) -> impl FnMut(&[u16; 8]) -> (i32, i32) {
    const TARGET: f64 = 0.01; // m
    const GAIN: f64 = 100.0; // speed units per m of error
    const DAMPING: f64 = 2000.0; // speed units per m of change per step
    let distance = |r: u16| 0.05 * (1.0 - f64::from(r) / 1023.0);
    let mut lost_for = u32::MAX / 2;
    let mut previous: Option<f64> = None;
    move |s: &[u16; 8]| {
        let (side, diag, other_diag) = if right {
            (s[5], s[4], s[1])
        } else {
            (s[0], s[1], s[4])
        };
        let front = s[2].max(s[3]);
        // (near, far): speeds of the wheel on the wall side and of the other one.
        let (near, far) = if front > 200 || other_diag > 600 {
            lost_for = 0;
            previous = None;
            (6, -6)
        } else if side > 100 || diag > 100 {
            lost_for = 0;
            // The diagonal sensor looks 45° ahead: scale its distance towards a perpendicular one.
            let d = distance(side).min(distance(diag) * 0.75 + 0.006);
            let change = previous.map_or(0.0, |p| d - p);
            previous = Some(d);
            // turn > 0: too far or drifting away, slow the wall-side wheel to steer towards it.
            let turn = (GAIN * (d - TARGET) + DAMPING * change)
                .round()
                .clamp(-8.0, 8.0) as i32;
            if turn >= 0 {
                (10 - turn, 10)
            } else {
                (10, 10 + turn)
            }
        } else {
            previous = None;
            lost_for = lost_for.saturating_add(1);
            if lost_for < 30 { (3, 10) } else { (10, 10) }
        };
        if right { (far, near) } else { (near, far) }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let specs: Vec<String> = if args.is_empty() {
        Arena::builtin_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    } else {
        args
    };
    let config = SimConfig::default();
    for spec in &specs {
        let arena = match Arena::by_name_or_path(spec) {
            Ok(a) => a,
            Err(e) => {
                eprintln!("{spec}: {e}");
                std::process::exit(1);
            }
        };
        let mut results = Vec::with_capacity(441);
        for l in -10..=10 {
            for r in -10..=10 {
                results.push((fitness(&arena, &config, |_| (l, r)), l, r));
            }
        }
        results.sort_by(|a, b| b.0.total_cmp(&a.0));
        let right = fitness(&arena, &config, wall_follower(true));
        let left = fitness(&arena, &config, wall_follower(false));
        let follower = right.max(left);
        let (best, bl, br) = results[0];
        println!(
            "{:<10} open-loop best {:.3} at (left, right) = ({bl}, {br}); reactive follower {:.3} (right-hand {:.3}, left-hand {:.3}); ratio {:.2}",
            arena.name(),
            best,
            follower,
            right,
            left,
            best / follower
        );
        let top: Vec<String> = results[1..5]
            .iter()
            .map(|(f, l, r)| format!("({l},{r}) {f:.3}"))
            .collect();
        println!("{:<10} next open-loop: {}", "", top.join(", "));
    }
}
