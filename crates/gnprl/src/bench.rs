//! `gnprl bench`: the speed figures of the performance issue, one line each.
//!
//! (1) simulator steps/s reading all 8 sensors (and 3, as a judgment-heavy step does), in the
//! `--arena` (the default one unless told), one core; (2) GNP-RL episode
//! steps/s (program + Sarsa + simulator + reward) for m = 2 and m = 5, one core; (3) seconds per
//! generation of 600 individuals × 1000 steps on all cores; (4) scaling in population, episode
//! length and number of walls (far-away walls must cost nothing); (5) arena size: load time and
//! steps/s in mazes of 10 to 10,000 walls (in `--quick` too).
//!
//! Timings are wall clock and vary with the machine and its load; every figure states its work so
//! that it can be compared.

use crate::config::ExperimentConfig;
use crate::wall::{self, WallTask};
use gnp::evolution::{self, Run};
use khepera::{Arena, SENSOR_COUNT, SimConfig, Wall, World};
use std::time::{Duration, Instant};

/// One measured figure.
#[derive(Clone, Debug)]
pub struct Figure {
    pub name: String,
    pub value: f64,
    pub unit: &'static str,
    /// What was timed, to make the number reproducible.
    pub work: String,
}

impl std::fmt::Display for Figure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let value = if self.value >= 1e6 {
            format!("{:.2} M", self.value / 1e6)
        } else if self.value >= 1e3 {
            format!("{:.1} k", self.value / 1e3)
        } else {
            format!("{:.4} ", self.value)
        };
        write!(f, "{:<58} {value}{} ({})", self.name, self.unit, self.work)
    }
}

/// Runs `f` repeatedly for at least `budget` and returns (calls, seconds).
fn timed(budget: Duration, mut f: impl FnMut()) -> (u64, f64) {
    f(); // warm-up
    let start = Instant::now();
    let mut calls = 0;
    while start.elapsed() < budget {
        f();
        calls += 1;
    }
    (calls, start.elapsed().as_secs_f64())
}

/// A reactive controller on raw readings: keeps something on the right, turns from the front.
fn reactive(r: &[u16; 8]) -> (i32, i32) {
    let front = r[3];
    if front > 300 || r[4] > 600 {
        (-4, 6)
    } else if r[5] > 500 {
        (6, 10)
    } else if r[5] > 150 {
        (10, 10)
    } else {
        (10, 6)
    }
}

/// The sensors read per step when a figure reads `count` of them: all, or those the reactive
/// controller needs most (front, front-right, right).
fn sensor_subset(count: usize) -> &'static [usize] {
    if count >= 8 {
        &[0, 1, 2, 3, 4, 5, 6, 7]
    } else {
        &[3, 4, 5]
    }
}

/// (1) Simulator steps per second reading `sensors` sensors per step (8, or 3: 3, 4, 5), one thread.
pub(crate) fn simulator_steps_per_second(
    arena: &Arena,
    sensors: usize,
    budget: Duration,
) -> Figure {
    let subset = sensor_subset(sensors);
    let config = SimConfig::default();
    let steps_per_call = 10_000u64;
    let mut seed = 0;
    let (calls, secs) = timed(budget, || {
        seed += 1;
        let mut world = World::new(arena, &config, seed);
        for _ in 0..steps_per_call {
            // All eight through the batch call a user would make (one pass, no call per
            // sensor), as the criterion bench does; a subset one by one.
            let mut r = [0u16; 8];
            if subset.len() == SENSOR_COUNT {
                r = world.readings();
            } else {
                for &i in subset {
                    r[i] = world.reading(i);
                }
            }
            let (l, rr) = reactive(&r);
            world.set_wheel_speeds(l, rr);
            world.step();
        }
        std::hint::black_box(world.pose());
    });
    Figure {
        name: format!(
            "(1) simulator, {} sensors read per step, 1 core",
            subset.len()
        ),
        value: (calls * steps_per_call) as f64 / secs,
        unit: "steps/s",
        work: format!("arena {}, {calls} × {steps_per_call} steps", arena.name()),
    }
}

fn bench_config(subnodes: u32, population: u32, steps: u32) -> ExperimentConfig {
    let mut c = ExperimentConfig::default();
    c.program.subnodes = crate::config::Subnodes::Fixed(subnodes);
    c.set_population(population);
    c.episode.steps = steps;
    c
}

/// A population as it looks after `generations` of training (random programs behave unlike
/// evolved ones: many never move and so never read a sensor).
fn trained_population(
    config: &ExperimentConfig,
    arena: &Arena,
    generations: u32,
) -> Vec<gnp::Program> {
    let template = WallTask::new(arena, &config.sim, &config.task);
    let mut run = Run::new(config.gnp(), wall::library().clone(), config.run.seed);
    for _ in 0..generations {
        run.advance(&template);
    }
    run.population().to_vec()
}

/// (2) GNP-RL episode steps per second, one thread, over a trained population.
pub(crate) fn episode_steps_per_second(arena: &Arena, subnodes: u32, budget: Duration) -> Figure {
    let config = bench_config(subnodes, 100, 1000);
    let mut population = trained_population(&config, arena, 10);
    let gnp_config = config.gnp();
    let template = WallTask::new(arena, &config.sim, &config.task);
    let mut episodes = 0u64;
    let (_, secs) = timed(budget, || {
        for (i, program) in population.iter_mut().enumerate().take(10) {
            std::hint::black_box(evolution::evaluate(
                program,
                &template,
                &gnp_config,
                i as u64,
                episodes,
            ));
            episodes += 1;
        }
    });
    // `timed` counts the warm-up call's episodes too: subtract them.
    let timed_episodes = episodes - 10;
    Figure {
        name: format!("(2) GNP-RL episode, m = {subnodes}, 1 core"),
        value: (timed_episodes * 1000) as f64 / secs,
        unit: "steps/s",
        work: format!("{timed_episodes} episodes of 1000 steps, population trained 10 generations"),
    }
}

/// Seconds for one generation (evaluate + breed) on all cores.
fn generation_seconds(config: &ExperimentConfig, arena: &Arena, repeats: u32) -> f64 {
    let template = WallTask::new(arena, &config.sim, &config.task);
    let population = trained_population(config, arena, 3);
    let mut run = Run::resume(
        config.gnp(),
        wall::library().clone(),
        config.run.seed,
        3,
        population,
    );
    let start = Instant::now();
    for _ in 0..repeats {
        run.advance(&template);
    }
    start.elapsed().as_secs_f64() / f64::from(repeats)
}

/// (3) one generation of 600 × 1000 steps, all cores.
pub(crate) fn generation_figure(arena: &Arena, repeats: u32) -> Figure {
    let config = bench_config(2, 600, 1000);
    Figure {
        name: format!(
            "(3) one generation, 600 × 1000 steps, m = 2, {} threads",
            rayon::current_num_threads()
        ),
        value: generation_seconds(&config, arena, repeats),
        unit: "s",
        work: format!("mean of {repeats} generations after 3 of training"),
    }
}

/// The default arena with nine times as many extra walls far outside the room (10× in all).
pub(crate) fn arena_with_far_walls(arena: &Arena) -> Arena {
    let mut walls: Vec<Wall> = arena.walls().to_vec();
    let extra = walls.len() * 9;
    // Beyond everything the arena holds, start pose included (x = 3 m for the built-in ones),
    // so that they can neither touch the robot nor enter its sensors' range.
    let x0 = 3.0_f64.max(arena.bounds().1[0] + 1.0);
    for i in 0..extra {
        let x = x0 + (i % 20) as f64 * 0.2;
        let y = -2.0 + (i / 20) as f64 * 0.2;
        walls.push(Wall {
            a: [x, y],
            b: [x + 0.15, y + 0.05],
            thickness: 0.01,
        });
    }
    Arena::new(
        &format!("{}-far-walls", arena.name()),
        &format!("the arena {} plus distant walls", arena.name()),
        arena.start(),
        &walls,
        arena.obstacles(),
    )
    .expect("walls beyond the arena's bounds do not touch its start pose")
}

/// (4) scaling: seconds per generation against population, episode length and walls.
pub(crate) fn scaling(arena: &Arena) -> Vec<Figure> {
    let mut out = Vec::new();
    for population in [150, 300, 600, 1200] {
        let config = bench_config(2, population, 1000);
        out.push(Figure {
            name: format!("(4) generation, population {population}, T = 1000"),
            value: generation_seconds(&config, arena, 2),
            unit: "s",
            work: "mean of 2 generations".into(),
        });
    }
    for steps in [250, 500, 1000, 2000] {
        let config = bench_config(2, 600, steps);
        out.push(Figure {
            name: format!("(4) generation, population 600, T = {steps}"),
            value: generation_seconds(&config, arena, 2),
            unit: "s",
            work: "mean of 2 generations".into(),
        });
    }
    let far = arena_with_far_walls(arena);
    for a in [arena, &far] {
        out.push(simulator_steps_per_second(a, 8, Duration::from_millis(700)));
        out.last_mut().unwrap().name = format!(
            "(4) simulator, 8 sensors, {} walls + {} obstacles",
            a.walls().len(),
            a.obstacles().len()
        );
    }
    out
}

/// Every figure, in order; `quick` shortens the measurement budgets.
pub fn all(arena: &Arena, quick: bool, report: &mut dyn FnMut(&Figure)) {
    let budget = Duration::from_millis(if quick { 300 } else { 2000 });
    for sensors in [8, 3] {
        report(&simulator_steps_per_second(arena, sensors, budget));
    }
    for m in [2, 5] {
        report(&episode_steps_per_second(arena, m, budget));
    }
    report(&generation_figure(arena, if quick { 1 } else { 5 }));
    for f in arena_size_series(quick) {
        report(&f);
    }
    if !quick {
        for f in scaling(arena) {
            report(&f);
        }
    }
}

/// (5) arena size: the time to load a `khepera::maze_room` of 10, 100, 1,000 and 10,000 walls
/// from its TOML text (parse, validate, build the culling grid, as `gnprl arena check` does), and
/// simulator steps/s in it, 8 sensors read per step, under the reactive controller (the maze keeps
/// the robot near walls); against (1) in the default arena. Self-contained.
pub(crate) fn arena_size_series(quick: bool) -> Vec<Figure> {
    let budget = Duration::from_millis(if quick { 200 } else { 1000 });
    let mut out = Vec::new();
    for walls in [10, 100, 1000, 10_000] {
        let maze = khepera::maze_room(walls, 1);
        let text = maze.to_toml_string();
        let (loads, secs) = timed(budget, || {
            std::hint::black_box(Arena::from_toml_str(&text).expect("a maze reads back"));
        });
        out.push(Figure {
            name: format!("(5) load an arena of {} walls (maze)", maze.walls().len()),
            value: secs * 1e3 / loads as f64,
            unit: "ms",
            work: format!("Arena::from_toml_str of maze_room({walls}, 1), {loads} loads"),
        });
        let mut steps = simulator_steps_per_second(&maze, 8, budget);
        steps.name = format!(
            "(5) simulator, 8 sensors, maze of {} walls",
            maze.walls().len()
        );
        out.push(steps);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The far walls go beyond whatever arena `--arena` names: here a room whose start pose sits
    /// where far walls at a fixed x = 3 m would overlap the robot.
    #[test]
    fn far_walls_stay_beyond_any_arena() {
        let room = Arena::from_toml_str(
            "name = \"east\"\n[start]\nx = 3.5\ny = -2.0\ntheta_deg = 0\n\
             [[walls]]\na = [3.0, -2.5]\nb = [4.0, -2.5]\nthickness = 0.01\n\
             [[walls]]\na = [4.0, -2.5]\nb = [4.0, -1.5]\nthickness = 0.01\n\
             [[walls]]\na = [4.0, -1.5]\nb = [3.0, -1.5]\nthickness = 0.01\n\
             [[walls]]\na = [3.0, -1.5]\nb = [3.0, -2.5]\nthickness = 0.01\n",
        )
        .unwrap();
        let far = arena_with_far_walls(&room);
        assert_eq!(far.walls().len(), 40);
        let room_right = room.bounds().1[0];
        for wall in &far.walls()[4..] {
            assert!(wall.a[0].min(wall.b[0]) >= room_right + 1.0, "{wall:?}");
        }
        // The built-in arenas keep their far walls where the published scaling figures had them.
        let default = Arena::builtin("default").unwrap();
        let walls = arena_with_far_walls(&default);
        assert_eq!(walls.walls()[default.walls().len()].a, [3.0, -2.0]);
    }
}
