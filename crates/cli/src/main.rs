//! The `gnprl` command-line tool: parses flags into a validated configuration, then calls the
//! library (`gnprl`, `tileworld`). Nothing here computes a result: each command's module turns
//! its flags into library values, calls one library function and reports.
//!
//! Exit codes: 0 success, 1 failure, 2 bad input (flags or files), 130 interrupted.

mod arena;
mod args;
mod gym;
mod progress;
mod replay;
mod reproduce;
mod show;
mod sweep;
mod test;
mod train;

use anyhow::{Context, anyhow};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand};
use gnprl::{Error, load_arena};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C or SIGTERM; the long-running commands stop after the current generation.
static STOP: AtomicBool = AtomicBool::new(false);

#[derive(Parser)]
#[command(
    name = "gnprl",
    version,
    about = "Genetic Network Programming with Reinforcement Learning: evolve Khepera wall followers and reproduce Mabu et al.'s sensor-fault experiments",
    long_about = None
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evolve wall-following programs (one run) into an output directory
    Train(train::TrainArgs),
    /// Test a trained individual with faulty sensors (Simulation I or II, or a custom schedule)
    Test(test::TestArgs),
    /// Draw the path of an individual over a test episode, with sensor failures marked
    Trajectory(test::TrajectoryArgs),
    /// Draw an individual as its graph (DOT, SVG or PNG): bare, or with --scenario/--faults a test episode's node and subnode counts before and after each failure (the test's other flags only matter then)
    Show(show::ShowArgs),
    /// Write a test episode as one self-contained HTML page that plays it: the robot, its rays, failed sensors, the nodes executed, the reward
    Replay(replay::ReplayArgs),
    /// The paper's whole experiment: train and test SGNP, GNP-RL 2..5 subnodes and GNP-RL adaptive; write tables, figures and a report
    Reproduce(reproduce::ReproduceArgs),
    /// Arena files: render, check, list
    #[command(subcommand)]
    Arena(arena::ArenaCommand),
    /// Print the eight IR readings of a robot at a pose, as one line of integers
    Sense(arena::SenseArgs),
    /// Measure speed: simulator and episode steps/s on one core, seconds per generation, scaling, and a generation on CartPole-v1
    Bench(BenchArgs),
    /// Parameter studies: plan a grid of configuration keys × runs, run it here or as a Slurm array / Kubernetes Indexed Job, merge, status
    #[command(subcommand)]
    Sweep(sweep::SweepCommand),
    /// Gymnasium's environments (CartPole-v1, MountainCar-v0, Acrobot-v1, Pendulum-v1, MountainCarContinuous-v0, native): list them, train GNP-RL programs, test them with faults
    #[command(subcommand)]
    Gym(gym::GymCommand),
    /// The second task: Tileworld, SGNP vs GNP-RL (2 subnodes), trained on fixed layouts, tested on unseen random ones
    Tileworld(TileworldArgs),
}

#[derive(Args)]
struct TileworldArgs {
    /// Size: tiny (a second), quick (about a minute), full (several minutes)
    #[arg(
        long,
        default_value = "quick",
        value_parser = PossibleValuesParser::new(["tiny", "quick", "full"]).try_map(|s| s.parse::<tileworld::ExperimentSize>())
    )]
    size: tileworld::ExperimentSize,
    /// Output directory [default: out/tileworld-<size>]
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct BenchArgs {
    /// Short measurements and no scaling series (about 15 s instead of a few minutes)
    #[arg(long)]
    quick: bool,
    /// Arena: a built-in name (default, square, maze) or the path of an arena file
    #[arg(long, value_name = "NAME|PATH", default_value = "default")]
    arena: String,
}

/// Runs the tool and maps the outcome to an exit code.
fn main() -> ExitCode {
    restore_sigpipe();
    let cli = Cli::parse();
    // Only the commands that read STOP between generations can honour the promise below; for the
    // others the default action of SIGINT (quit at once) is the truthful one.
    let saves_on_interrupt = matches!(
        cli.command,
        Command::Train(_)
            | Command::Reproduce(_)
            | Command::Sweep(sweep::SweepCommand::Run(_))
            | Command::Gym(gym::GymCommand::Train(_))
    );
    let _ = saves_on_interrupt.then(|| ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            eprintln!("\ninterrupted again: exiting without saving");
            std::process::exit(130);
        }
        eprintln!(
            "\ninterrupt: finishing the current generation and saving a checkpoint (Ctrl-C again to quit at once)"
        );
    }));
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let kind = e.chain().find_map(classify);
            match kind {
                Some((_, true)) => ExitCode::from(130),
                Some((true, _)) => {
                    eprintln!("error: {}", one_line(&e));
                    ExitCode::from(2)
                }
                _ => {
                    eprintln!("error: {}", one_line(&e));
                    ExitCode::from(1)
                }
            }
        }
    }
}

/// Whether an error of one of the libraries is bad input, and whether it is an interruption;
/// `None` for an error of none of them.
fn classify(e: &(dyn std::error::Error + 'static)) -> Option<(bool, bool)> {
    if let Some(g) = e.downcast_ref::<Error>() {
        return Some((g.is_bad_input(), matches!(g, Error::Interrupted)));
    }
    if let Some(g) = e.downcast_ref::<gnprl_gym::Error>() {
        return Some((g.is_bad_input(), matches!(g, gnprl_gym::Error::Interrupted)));
    }
    if let Some(g) = e.downcast_ref::<gnprl_gym::GymSweepError>() {
        let interrupted = matches!(
            g,
            gnprl_gym::GymSweepError::Gym(gnprl_gym::Error::Interrupted)
        );
        return Some((g.is_bad_input(), interrupted));
    }
    None
}

/// Whether the error is an interruption (Ctrl-C, SIGTERM), of any task.
fn is_interrupted(e: &anyhow::Error) -> bool {
    e.chain().find_map(classify).is_some_and(|(_, i)| i)
}

/// The error's contexts and message. The library's errors already say their causes, so the chain
/// stops there (printing it whole would repeat them).
fn one_line(e: &anyhow::Error) -> String {
    let mut parts = Vec::new();
    for cause in e.chain() {
        parts.push(cause.to_string());
        if classify(cause).is_some() {
            break;
        }
    }
    parts.join(": ")
}

fn run(cli: Cli) -> anyhow::Result<()> {
    use_scheduler_threads()?;
    match cli.command {
        Command::Train(args) => train::command(args),
        Command::Test(args) => test::test_command(args),
        Command::Trajectory(args) => test::trajectory_command(args),
        Command::Show(args) => show::command(args),
        Command::Replay(args) => replay::command(args),
        Command::Reproduce(args) => reproduce::command(args),
        Command::Arena(cmd) => arena::arena_command(cmd),
        Command::Sweep(cmd) => sweep::command(cmd),
        Command::Gym(cmd) => gym::command(cmd),
        Command::Sense(args) => arena::sense_command(args),
        Command::Tileworld(args) => {
            let size = args.size;
            let out = args
                .out
                .unwrap_or_else(|| PathBuf::from("out").join(format!("tileworld-{}", args.size)));
            let summary = tileworld::experiment(&out, size, &|line| eprintln!("{line}"))
                .map_err(|e| anyhow!("{e}"))?;
            println!("{summary}");
            println!("results in {}", out.display());
            Ok(())
        }
        Command::Bench(args) => {
            let arena = load_arena(&args.arena)?;
            gnprl::bench_all(&arena, args.quick, &mut |f| println!("{f}"));
            // A Gymnasium task's generation: its episodes end early and its environment is
            // cheaper than the simulator, so its cost is the program's (docs/PERFORMANCE.md).
            let (warmup, repetitions) = if args.quick { (300, 3) } else { (600, 11) };
            let g = gnprl_gym::bench_generation("CartPole-v1", 2, 600, warmup, repetitions)?;
            println!(
                "(6) GNP-RL generation, CartPole-v1, 600 × 1 episode, m = 2, {} threads   {:.4} s ({} steps, {:.2} Msteps/s; median of {repetitions} generations after {warmup} of training)",
                g.threads,
                g.seconds,
                g.steps,
                g.steps as f64 / g.seconds / 1e6
            );
            Ok(())
        }
    }
}

/// A Slurm task gets the cores it asked for (`--cpus-per-task`), not every core of its node:
/// rayon takes `SLURM_CPUS_PER_TASK` threads when that is set, even over a `RAYON_NUM_THREADS`
/// exported from the login shell (sbatch passes the submitting environment on).
fn use_scheduler_threads() -> anyhow::Result<()> {
    let Ok(text) = std::env::var("SLURM_CPUS_PER_TASK") else {
        return Ok(());
    };
    let threads: usize = text.trim().parse().ok().filter(|&n| n > 0).ok_or_else(|| {
        Error::from(gnprl::SweepError::Environment {
            variable: "SLURM_CPUS_PER_TASK",
            value: format!("{text:?}"),
            expected: "expected a number of cores".into(),
        })
    })?;
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .context("setting up the thread pool")?;
    Ok(())
}

/// Rust ignores SIGPIPE, so printing to a closed pipe (`gnprl sweep status | head`) would panic
/// inside `println!` with a backtrace. Restoring the default action ends the process quietly
/// instead, as other command-line tools do; files are never written through a pipe here.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first in `main`, before any thread starts; `signal` with `SIG_DFL` installs
    // no handler of ours.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
