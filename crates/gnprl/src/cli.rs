//! Flags, their layering over configuration files, progress display and exit codes.
//!
//! Configuration is resolved in layers: the defaults (the paper's values, or a preset's), then a
//! `--config` TOML file (only the keys it names), then the flags. The result, not the file alone,
//! is validated before anything runs: a file may hold a value that only a flag makes valid.

use anyhow::{Context, anyhow};
use clap::{Args, Parser, Subcommand, ValueEnum};
use gnprl::config::ExperimentConfig;
use gnprl::reproduce::{self, Plan, Preset, ReproduceOptions};
use gnprl::scenario::{Scenario, ScenarioResult, rewards_csv, run_scenario};
use gnprl::train::{self, TrainOptions};
use gnprl::wall::FaultSchedule;
use gnprl::{Error, io, load_arena};
use indicatif::{ProgressBar, ProgressStyle};
use khepera::{Pose, World};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

mod sweep;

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
    Train(TrainArgs),
    /// Test a trained individual with faulty sensors (Simulation I or II, or a custom schedule)
    Test(TestArgs),
    /// Draw the path of an individual over a test episode, with sensor failures marked
    Trajectory(TrajectoryArgs),
    /// The paper's whole experiment: train and test SGNP, GNP-RL 2..5 subnodes and GNP-RL adaptive; write tables, figures and a report
    Reproduce(ReproduceArgs),
    /// Arena files: render, check, list
    #[command(subcommand)]
    Arena(ArenaCommand),
    /// Print the eight IR readings of a robot at a pose, as one line of integers
    Sense(SenseArgs),
    /// Measure speed: simulator and episode steps/s on one core, seconds per generation, scaling
    Bench(BenchArgs),
    /// Parameter studies: plan a grid of configuration keys × runs, run it here or as a Slurm array / Kubernetes Indexed Job, merge, status
    #[command(subcommand)]
    Sweep(sweep::SweepCommand),
    /// The second task: Tileworld, SGNP vs GNP-RL (2 subnodes), trained on fixed layouts, tested on unseen random ones
    Tileworld(TileworldArgs),
}

#[derive(Args)]
struct TileworldArgs {
    /// Size: tiny (a second), quick (about a minute), full (several minutes)
    #[arg(long, default_value = "quick", value_parser = ["tiny", "quick", "full"])]
    size: String,
    /// Output directory [default: out/tileworld-<size>]
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct BenchArgs {
    /// Short measurements and no scaling series (about 15 s instead of a few minutes)
    #[arg(long)]
    quick: bool,
    #[arg(long, value_name = "NAME|PATH", default_value = "default")]
    arena: String,
}

/// Flags that override configuration keys.
#[derive(Args, Clone, Default)]
struct Overrides {
    /// TOML configuration file (every key optional; see `config.toml` in a training directory)
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Arena: a built-in name (default, square, maze) or the path of an arena file
    #[arg(long, value_name = "NAME|PATH")]
    arena: Option<String>,
    /// Seed of the run; in reproduce, the master seed each run's seed is derived from [default: 1]
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Generations [default: 500; reproduce: the preset's]
    #[arg(long, value_name = "G")]
    generations: Option<u32>,
    /// Population size N; the split stays 1 elite, 40% crossover, the rest mutation [default: 600; reproduce: the preset's]
    #[arg(long, value_name = "N")]
    population: Option<u32>,
    /// Steps per training episode T [default: 1000; reproduce: the preset's]
    #[arg(long, value_name = "T")]
    steps: Option<u32>,
}

#[derive(Args)]
struct TrainArgs {
    /// Subnodes per node: 1 is standard GNP (SGNP), or "adaptive" (4 subnodes, 2 selectable until trouble; docs/ADAPTIVE.md) [default: 2]
    #[arg(long, short = 'm', value_name = "M|adaptive", value_parser = reproduce::parse_subnodes)]
    subnodes: Option<u32>,
    #[command(flatten)]
    overrides: Overrides,
    /// Write a checkpoint every K generations [default: 10]
    #[arg(long, value_name = "K")]
    checkpoint_every: Option<u32>,
    /// Output directory
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Continue the run in DIR from its last checkpoint, with DIR/config.toml as the configuration (flags still override it)
    #[arg(long)]
    resume: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum ScenarioName {
    Sim1,
    Sim2,
}

/// What `test` and `trajectory` run: an individual, a protocol and its settings.
#[derive(Args)]
struct EpisodeArgs {
    /// The individual (best.json of a training run)
    #[arg(long, value_name = "FILE")]
    individual: PathBuf,
    /// The protocol: sim1 (one more fault every 1000 steps) or sim2 (k faults at step 501, k = 1..5; trajectory draws k = 5)
    #[arg(long, value_enum, default_value = "sim1", conflicts_with = "faults")]
    scenario: ScenarioName,
    /// A custom fault schedule instead, e.g. "1000:2,2000:5" or "500:2+5+6" (after STEP steps, SENSORS fail too)
    #[arg(long, value_name = "SCHEDULE")]
    faults: Option<String>,
    /// Episode length of a custom schedule [default: 1000 after the last fault]
    #[arg(long, value_name = "N", requires = "faults")]
    length: Option<u32>,
    /// Freeze the Q values (no Sarsa during the test)
    #[arg(long)]
    no_learning: bool,
    /// Configuration of the task and simulator [default: config.toml beside the individual, if any]
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Arena (overrides the configuration's)
    #[arg(long, value_name = "NAME|PATH")]
    arena: Option<String>,
    /// Seed of the test episodes
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
}

impl EpisodeArgs {
    /// Loads the individual and its configuration and runs the scenario.
    fn run(&self) -> anyhow::Result<(gnp::Program, khepera::Arena, ScenarioResult)> {
        let program = train::load_individual(&self.individual)?;
        let config = test_config(
            &self.individual,
            self.config.as_deref(),
            self.arena.as_ref(),
        )?;
        if config.adaptive.enabled && program.subnodes() <= config.adaptive.base_subnodes {
            return Err(Error::Invalid(format!(
                "{}: the individual has {} subnodes per node, but the adaptive configuration keeps {} selectable (adaptive.base_subnodes); test it with the config.toml of its own run",
                self.individual.display(),
                program.subnodes(),
                config.adaptive.base_subnodes
            ))
            .into());
        }
        let arena = load_arena(&config.task.arena)?;
        let scenario = scenario_of(self.scenario, self.faults.as_deref(), self.length)?;
        let result = run_scenario(
            &program,
            &arena,
            &config,
            &scenario,
            !self.no_learning,
            self.seed,
        );
        Ok((program, arena, result))
    }
}

#[derive(Args)]
struct TestArgs {
    #[command(flatten)]
    episode: EpisodeArgs,
    /// Output directory for rewards.csv and rows.json
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

#[derive(Args)]
struct TrajectoryArgs {
    #[command(flatten)]
    episode: EpisodeArgs,
    /// Output picture: .svg or .png
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

#[derive(Args)]
struct ReproduceArgs {
    /// Size: quick (N = 200, 150 generations, 5 runs: minutes; the default), paper (N = 600, 500 generations, 10 runs), tiny (seconds)
    #[arg(long, default_value = "quick", value_parser = ["tiny", "quick", "paper"])]
    preset: String,
    /// Runs per configuration [quick: 5, tiny: 2, paper: 10]
    #[arg(long, value_name = "R")]
    runs: Option<u32>,
    /// Configurations to run: subnode counts and/or "adaptive", e.g. 1,2,4 [default: 1,2,3,4,5,adaptive]
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = reproduce::parse_subnodes)]
    subnodes: Option<Vec<u32>>,
    #[command(flatten)]
    overrides: Overrides,
    /// Output directory [default: out/<preset>]
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Subcommand)]
enum ArenaCommand {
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
    /// Validate an arena file
    Check { path: PathBuf },
    /// List the built-in arenas
    List,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum OnOff {
    On,
    Off,
}

#[derive(Args)]
struct SenseArgs {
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

/// Runs the tool and maps the outcome to an exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    // Only the commands that read STOP between generations can honour the promise below; for the
    // others the default action of SIGINT (quit at once) is the truthful one.
    let saves_on_interrupt = matches!(
        cli.command,
        Command::Train(_) | Command::Reproduce(_) | Command::Sweep(sweep::SweepCommand::Run(_))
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
            let bad_input = e
                .chain()
                .find_map(|c| c.downcast_ref::<Error>())
                .map(|g| (g.is_bad_input(), matches!(g, Error::Interrupted)));
            match bad_input {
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

/// The error's contexts and message. The library's errors already say their causes, so the chain
/// stops there (printing it whole would repeat them).
fn one_line(e: &anyhow::Error) -> String {
    let mut parts = Vec::new();
    for cause in e.chain() {
        parts.push(cause.to_string());
        if cause.downcast_ref::<Error>().is_some() {
            break;
        }
    }
    parts.join(": ")
}

fn run(cli: Cli) -> anyhow::Result<()> {
    use_scheduler_threads()?;
    match cli.command {
        Command::Train(args) => train_command(args),
        Command::Test(args) => test_command(args),
        Command::Trajectory(args) => trajectory_command(args),
        Command::Reproduce(args) => reproduce_command(args),
        Command::Arena(cmd) => arena_command(cmd),
        Command::Sweep(cmd) => sweep::command(cmd),
        Command::Sense(args) => sense_command(args),
        Command::Tileworld(args) => {
            let size: tileworld::ExperimentSize =
                args.size.parse().map_err(|e: String| Error::Invalid(e))?;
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
            gnprl::bench::all(&arena, args.quick, &mut |f| println!("{f}"));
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
        Error::Invalid(format!(
            "environment variable SLURM_CPUS_PER_TASK={text:?}: expected a number of cores"
        ))
    })?;
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .context("setting up the thread pool")?;
    Ok(())
}

/// `base`, then the keys of `file`; not validated yet, because the flags override the file and
/// the caller validates what it ends with (see [`checked`]).
fn layered(base: &ExperimentConfig, file: Option<&Path>) -> Result<ExperimentConfig, Error> {
    match file {
        Some(path) => base.overlaid_with_file_unvalidated(path),
        None => Ok(base.clone()),
    }
}

fn apply(config: &mut ExperimentConfig, o: &Overrides) {
    if let Some(a) = &o.arena {
        config.task.arena = a.clone();
    }
    if let Some(s) = o.seed {
        config.run.seed = s;
    }
    if let Some(g) = o.generations {
        config.evolution.generations = g;
    }
    if let Some(n) = o.population {
        reproduce::set_population(config, n);
    }
    if let Some(t) = o.steps {
        config.episode.steps = t;
    }
}

fn checked(config: ExperimentConfig, flag_hint: &str) -> Result<ExperimentConfig, Error> {
    config
        .validate()
        .map_err(|e| Error::Invalid(format!("{e} ({flag_hint})")))?;
    Ok(config)
}

fn train_command(args: TrainArgs) -> anyhow::Result<()> {
    // Resuming, the run's own config.toml is the base, so that `train --out DIR --resume`
    // continues it without its flags retyped (flags still override; a changed result is refused).
    let own_config = args
        .resume
        .then(|| args.out.join("config.toml"))
        .filter(|p| args.overrides.config.is_none() && p.is_file());
    let file = args.overrides.config.clone().or(own_config);
    let mut config = layered(&ExperimentConfig::default(), file.as_deref())?;
    apply(&mut config, &args.overrides);
    if let Some(m) = args.subnodes {
        reproduce::set_subnodes(&mut config, m);
    }
    if let Some(k) = args.checkpoint_every {
        config.run.checkpoint_every = k;
    }
    let hint = match &file {
        Some(path) => format!("from the flags and {}", path.display()),
        None => "from the flags".to_string(),
    };
    let mut config = checked(config, &hint)?;
    // A relative arena path would be read against the directory a later `test` runs in.
    let arena = gnprl::resolve_arena(&mut config, Path::new("."))?;
    let generations = config.evolution.generations;
    let bar = progress_bar(
        u64::from(generations),
        "generation {pos}/{len} {msg} [{elapsed_precise}, ETA {eta}]",
    );
    let progress = |p: &train::Progress| match &bar {
        Some(bar) => {
            bar.set_position(u64::from(p.generation + 1));
            bar.set_message(format!("best {:.4} mean {:.4}", p.best, p.mean));
        }
        None => eprintln!(
            "generation {}/{} best {:.4} mean {:.4}",
            p.generation + 1,
            p.generations,
            p.best,
            p.mean
        ),
    };
    let started = Instant::now();
    let result = train::train(
        &config,
        &arena,
        &args.out,
        &TrainOptions {
            resume: args.resume,
            progress: &progress,
            stop: Some(&STOP),
        },
    );
    let outcome = finished(bar, result, || {
        format!(
            "stopped: checkpoint saved in {}. Resume with: gnprl train --out {} --resume",
            args.out.display(),
            args.out.display()
        )
    })?;
    println!(
        "trained {} generations in {:.1} s: final best fitness {:.4}, mean {:.4}; best individual in {}",
        generations,
        started.elapsed().as_secs_f64(),
        outcome.summary.final_best,
        outcome.summary.final_mean,
        args.out.join("best.json").display()
    );
    Ok(())
}

pub(crate) fn progress_bar(len: u64, template: &str) -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(len);
    bar.set_style(ProgressStyle::with_template(template).expect("a valid progress template"));
    Some(bar)
}

/// The configuration a test uses: `--config`, else `config.toml` beside the individual, else defaults.
fn test_config(
    individual: &Path,
    config: Option<&Path>,
    arena: Option<&String>,
) -> Result<ExperimentConfig, Error> {
    let beside = individual.parent().map(|d| d.join("config.toml"));
    let file = match config {
        Some(p) => Some(p.to_path_buf()),
        None => beside.filter(|p| p.is_file()),
    };
    let mut c = layered(&ExperimentConfig::default(), file.as_deref())?;
    if let Some(a) = arena {
        c.task.arena = a.clone();
    }
    let hint = match &file {
        Some(path) => format!("the test configuration {}", path.display()),
        None => "the test configuration".to_string(),
    };
    checked(c, &hint)
}

fn scenario_of(
    name: ScenarioName,
    faults: Option<&str>,
    length: Option<u32>,
) -> Result<Scenario, Error> {
    Ok(match faults {
        Some(text) => {
            let schedule: FaultSchedule = text
                .parse()
                .map_err(|e: String| Error::Invalid(format!("--faults {text:?}: {e}")))?;
            let last = schedule.entries().last().map_or(0, |&(s, _)| s);
            let steps = length.unwrap_or(last.saturating_add(1000));
            if steps == 0 {
                return Err(Error::Invalid("--length 0: expected at least 1".into()));
            }
            Scenario::Custom { schedule, steps }
        }
        None => match name {
            ScenarioName::Sim1 => Scenario::Sim1,
            ScenarioName::Sim2 => Scenario::Sim2,
        },
    })
}

fn test_command(args: TestArgs) -> anyhow::Result<()> {
    let (program, arena, result) = args.episode.run()?;
    io::write_atomic(
        &args.out.join("rewards.csv"),
        rewards_csv(std::slice::from_ref(&result)).as_bytes(),
    )?;
    io::write_atomic(
        &args.out.join("rows.json"),
        serde_json::to_string_pretty(&result.rows)
            .context("serialising the rows")?
            .as_bytes(),
    )?;
    let title = match &result.scenario {
        Scenario::Sim1 => "Simulation I (Table 3 row)".to_string(),
        Scenario::Sim2 => "Simulation II (Table 4 row)".to_string(),
        Scenario::Custom { schedule, steps } => {
            format!("custom schedule {schedule} over {steps} steps")
        }
    };
    println!(
        "{title} — {} with {} subnodes, Sarsa {}, arena {}",
        args.episode.individual.display(),
        program.subnodes(),
        if args.episode.no_learning {
            "off"
        } else {
            "on"
        },
        arena.name()
    );
    let width = result.rows.iter().map(|r| r.label.len()).max().unwrap_or(0);
    for row in &result.rows {
        println!("{:<width$}  {:.4}", row.label, row.mean_reward);
    }
    println!(
        "per-step rewards in {}",
        args.out.join("rewards.csv").display()
    );
    Ok(())
}

fn trajectory_command(args: TrajectoryArgs) -> anyhow::Result<()> {
    gnprl_plot::check_picture_path(&args.out).map_err(Error::from)?;
    let (program, arena, result) = args.episode.run()?;
    let episode = result
        .episodes
        .iter()
        .max_by_key(|e| e.k)
        .ok_or_else(|| anyhow!("the scenario ran no episode"))?;
    let mean = episode.rewards().sum::<f64>() / episode.trace.len().max(1) as f64;
    let title = format!(
        "{} subnodes, {} ({} steps, mean reward {mean:.3})",
        program.subnodes(),
        match &result.scenario {
            Scenario::Sim1 => "Simulation I".to_string(),
            Scenario::Sim2 => "Simulation II, 5 faults".to_string(),
            Scenario::Custom { schedule, .. } => format!("faults {schedule}"),
        },
        episode.trace.len()
    );
    gnprl::figures::trajectory(&args.out, &arena, episode, &title)?;
    println!("wrote {}", args.out.display());
    Ok(())
}

fn reproduce_command(args: ReproduceArgs) -> anyhow::Result<()> {
    let preset = Preset::parse(&args.preset).expect("clap checked the preset");
    let mut plan = Plan::new(preset);
    plan.config = layered(&plan.config, args.overrides.config.as_deref())?;
    apply(&mut plan.config, &args.overrides);
    if let Some(r) = args.runs {
        plan.runs = r;
    }
    if let Some(list) = args.subnodes {
        plan.subnodes = list;
    }
    plan.validate()?;
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(preset.name()));
    eprintln!(
        "reproducing: {} configurations × {} runs, population {}, {} generations, {} steps, arena {} → {}",
        plan.subnodes.len(),
        plan.runs,
        plan.config.evolution.population,
        plan.config.evolution.generations,
        plan.config.episode.steps,
        plan.config.task.arena,
        out.display()
    );
    let total = plan.subnodes.len() as u64
        * u64::from(plan.runs)
        * u64::from(plan.config.evolution.generations);
    let bar = progress_bar(
        total,
        "{bar:30} {percent}% {msg} [{elapsed_precise}, ETA {eta}]",
    );
    let progress = experiment_reporter(bar.clone());
    let started = Instant::now();
    let result = reproduce::reproduce(
        &plan,
        &out,
        &ReproduceOptions {
            progress: &progress,
            stop: Some(&STOP),
        },
    );
    let summary = finished(bar, result, || {
        format!(
            "stopped: finished runs and checkpoints are saved in {}. Run the same command again to continue.",
            out.display()
        )
    })?;
    let claims: Vec<_> = gnprl::report::claims(&summary)
        .into_iter()
        .filter(|c| !c.beyond_paper)
        .collect();
    let agree = claims
        .iter()
        .filter(|c| c.verdict == gnprl::report::Verdict::Agrees)
        .count();
    println!(
        "done in {:.1} s: {agree} of {} claims agree with the paper; see {}",
        started.elapsed().as_secs_f64(),
        claims.len(),
        out.join("report.md").display()
    );
    Ok(())
}

/// Progress of many runs: the bar, or (without a terminal, as in a Slurm log) a line per run and
/// per twentieth of the generations.
pub(crate) fn experiment_reporter(
    bar: Option<ProgressBar>,
) -> impl Fn(&reproduce::ExperimentProgress) + Sync {
    let last_logged = std::sync::Mutex::new((0u64, 0u64));
    move |p: &reproduce::ExperimentProgress| match &bar {
        Some(bar) => {
            bar.set_position(p.generations_done);
            bar.set_message(format!("runs {}/{}", p.runs_done, p.runs_total));
        }
        None => {
            let mut last = last_logged.lock().unwrap_or_else(|e| e.into_inner());
            let twentieth = p.generations_done * 20 / p.generations_total.max(1);
            if p.runs_done != last.0 || twentieth != last.1 {
                *last = (p.runs_done, twentieth);
                eprintln!(
                    "progress: runs {}/{}, generations {}/{}",
                    p.runs_done, p.runs_total, p.generations_done, p.generations_total
                );
            }
        }
    }
}

/// Clears the progress bar and, when the run was interrupted, says how to continue.
pub(crate) fn finished<T>(
    bar: Option<ProgressBar>,
    result: Result<T, Error>,
    how_to_resume: impl FnOnce() -> String,
) -> anyhow::Result<T> {
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    match result {
        Err(Error::Interrupted) => {
            eprintln!("{}", how_to_resume());
            Err(Error::Interrupted.into())
        }
        other => Ok(other?),
    }
}

fn parse_pose(text: &str) -> Result<Pose, Error> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let bad = || {
        Error::Invalid(format!(
            "--pose {text:?}: expected X,Y,THETA_DEG, three finite numbers (metres, degrees)"
        ))
    };
    if parts.len() != 3 {
        return Err(bad());
    }
    let v: Vec<f64> = parts
        .iter()
        .map(|p| p.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    Ok(Pose::from_degrees(v[0], v[1], v[2]))
}

fn arena_command(cmd: ArenaCommand) -> anyhow::Result<()> {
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
                    let length = ray.hit.unwrap_or(range);
                    (
                        ray.origin,
                        [
                            ray.origin[0] + ray.direction[0] * length,
                            ray.origin[1] + ray.direction[1] * length,
                        ],
                    )
                })
                .collect();
            let picture = gnprl_plot::ArenaPicture {
                arena: &arena,
                title: format!("arena {}", arena.name()),
                trajectory: Vec::new(),
                markers: Vec::new(),
                robot: Some(pose),
                rays,
            };
            gnprl_plot::arena(&out, &picture, (800, 800))?;
            println!("wrote {}", out.display());
            Ok(())
        }
        ArenaCommand::Check { path } => {
            let arena = khepera::Arena::load(&path).map_err(|source| Error::Arena {
                spec: path.display().to_string(),
                source,
            })?;
            println!("ok: {}", arena.summary());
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

fn sense_command(args: SenseArgs) -> anyhow::Result<()> {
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
