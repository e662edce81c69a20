//! `gnprl arena` (render, check, list) and `gnprl sense`: arenas and what the robot's sensors
//! read in them.

use crate::args::parse_pose;
use clap::{Args, Subcommand, ValueEnum};
use gnprl::{Error, load_arena};
use khepera::World;
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum ArenaCommand {
    /// Draw an arena (optionally a robot at a pose with its sensor rays) to .svg or .png
    Render {
        #[arg(long, value_name = "NAME|PATH", default_value = "default")]
        arena: String,
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Draw the robot and its rays at X,Y,THETA_DEG (metres, degrees) [default: the start pose]
        #[arg(long, value_name = "X,Y,THETA_DEG", allow_hyphen_values = true)]
        pose: Option<String>,
    },
    /// Validate an arena: a built-in name (default, square, maze) or the path of an arena file
    Check {
        #[arg(value_name = "NAME|PATH")]
        arena: String,
    },
    /// List the built-in arenas
    List,
    /// Write a random room (an outer wall of random shape, inner walls, round obstacles, a start pose with room to move), the same for the same seed, always valid for `arena check`
    Generate {
        /// Seed of the room
        #[arg(long, value_name = "S")]
        seed: u64,
        /// The arena file to write (TOML)
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Width of the square the room is cut from, metres [default: 1, like the default arena]
        #[arg(long, value_name = "M")]
        size: Option<f64>,
        /// Inner walls to place [default: 4]
        #[arg(long, value_name = "N")]
        inner_walls: Option<usize>,
        /// Round obstacles to place [default: 3]
        #[arg(long, value_name = "N")]
        obstacles: Option<usize>,
        /// The narrowest gap between two shapes, metres [default: 0.12]
        #[arg(long, value_name = "M")]
        min_gap: Option<f64>,
    },
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum OnOff {
    On,
    Off,
}

#[derive(Args)]
pub struct SenseArgs {
    #[arg(long, value_name = "NAME|PATH", default_value = "default")]
    arena: String,
    /// Robot pose: x and y in metres, heading in degrees (x forward)
    #[arg(long, value_name = "X,Y,THETA_DEG", allow_hyphen_values = true)]
    pose: String,
    /// Sensor noise
    #[arg(long, value_enum, default_value = "on")]
    noise: OnOff,
    /// Noise seed
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

pub fn arena_command(cmd: ArenaCommand) -> anyhow::Result<()> {
    match cmd {
        ArenaCommand::Render { arena, out, pose } => {
            gnprl_plot::check_picture_path(&out).map_err(Error::from)?;
            let arena = load_arena(&arena)?;
            let pose = match pose {
                Some(p) => parse_pose(&p)?,
                None => arena.start(),
            };
            let sim = khepera::SimConfig {
                sensor_noise: false,
                ..Default::default()
            };
            let mut world = World::new(&arena, &sim, 0);
            world.set_pose(pose);
            let range = sim.sensor_range;
            let rays = (0..khepera::SENSOR_COUNT)
                .map(|i| {
                    let ray = world.sensor_ray(i);
                    (ray.origin, ray.point_at(ray.hit.unwrap_or(range)))
                })
                .collect();
            let plan = gnprl::floor_plan(&arena);
            let picture = gnprl_plot::ArenaPicture {
                arena: &plan,
                title: format!("arena {}", arena.name()),
                trajectory: Vec::new(),
                markers: Vec::new(),
                robot: Some(gnprl::placement(pose)),
                rays,
            };
            gnprl_plot::arena(&out, &picture, (800, 800))?;
            println!("wrote {}", out.display());
            Ok(())
        }
        ArenaCommand::Check { arena } => {
            let arena = load_arena(&arena)?;
            println!("ok: {}", arena.summary());
            Ok(())
        }
        ArenaCommand::Generate {
            seed,
            out,
            size,
            inner_walls,
            obstacles,
            min_gap,
        } => {
            let defaults = khepera::GenerateOptions::default();
            let options = khepera::GenerateOptions {
                size: size.unwrap_or(defaults.size),
                inner_walls: inner_walls.unwrap_or(defaults.inner_walls),
                obstacles: obstacles.unwrap_or(defaults.obstacles),
                min_gap: min_gap.unwrap_or(defaults.min_gap),
            };
            let arena = khepera::generate(seed, &options).map_err(|source| Error::Arena {
                spec: format!("generate --seed {seed}"),
                source,
            })?;
            gnprl_io::write_atomic(&out, arena.to_toml_string().as_bytes())?;
            println!("wrote {}: {}", out.display(), arena.summary());
            Ok(())
        }
        ArenaCommand::List => {
            for name in khepera::Arena::builtin_names() {
                let arena = load_arena(name)?;
                println!("{name:<8} {}", arena.description());
            }
            Ok(())
        }
    }
}

pub fn sense_command(args: SenseArgs) -> anyhow::Result<()> {
    let arena = load_arena(&args.arena)?;
    let pose = parse_pose(&args.pose)?;
    arena.with_start(pose).map_err(|source| Error::Arena {
        spec: format!("{} with --pose {}", args.arena, args.pose),
        source,
    })?;
    let sim = khepera::SimConfig {
        sensor_noise: args.noise == OnOff::On,
        ..Default::default()
    };
    let mut world = World::new(&arena, &sim, args.seed);
    world.set_pose(pose);
    let readings = world.true_readings();
    let line: Vec<String> = readings.iter().map(|r| r.to_string()).collect();
    println!("{}", line.join(" "));
    Ok(())
}
