//! `gnprl gym list|train|test`: GNP-RL on Gymnasium's environments (the `gnprl-gym` crate).
//! Flags become a [`GymConfig`] or test options; the library trains and plays.

use crate::STOP;
use crate::progress::{finished_any, generation_done, progress_bar};
use anyhow::Context;
use clap::{Args, Subcommand};
use gnprl_gym::{
    Error, FaultMode, FeatureOrder, FeatureSchedule, GymConfig, PlayOptions, Protocol, TestMode,
    TrainOptions, mean_sd,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Subcommand)]
pub enum GymCommand {
    /// The environments: their features (with the ranges judgments use), actions, time limit and solved threshold
    List,
    /// Evolve GNP-RL programs for an environment (one run) into an output directory
    Train(TrainArgs),
    /// Play a trained program on unseen seeds, with or without faults; prints mean and sd of the return
    Test(TestArgs),
    /// The ablation of why champions hold or not (docs/results/gym/diagnosis.md): subnodes 1-4 × one factor at a time from the benchmark study's settings, on CartPole-v1 and Acrobot-v1
    Diagnose(DiagnoseArgs),
}

#[derive(Args)]
pub struct DiagnoseArgs {
    /// Output directory: diagnosis.csv (one row per run) and diagnosis.md
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// full: 5 seeds per cell at the study's budgets (about 20 minutes on 2 cores); tiny: a few seconds, for tests
    #[arg(long, value_name = "SIZE", default_value = "full", value_parser = |s: &str| s.parse::<gnprl_gym::DiagnosisSize>())]
    size: gnprl_gym::DiagnosisSize,
    /// Only rewrite diagnosis.md from the diagnosis.csv in DIR (no training)
    #[arg(long)]
    report_only: bool,
}

#[derive(Args)]
pub struct TrainArgs {
    /// Environment id (`gnprl gym list`); not needed with --config or --resume
    #[arg(long, value_name = "ID")]
    env: Option<String>,
    /// Subnodes per node: 1 is standard GNP (SGNP), or "adaptive" [default: 2]
    #[arg(long, short = 'm', value_name = "M|adaptive", value_parser = |s: &str| s.parse::<gnp::Subnodes>())]
    subnodes: Option<gnp::Subnodes>,
    /// Individuals per generation, in the paper's shares (1 elite, 40 % crossover, the rest mutation) [default: 300]
    #[arg(long, value_name = "N")]
    population: Option<u32>,
    /// Generations at most [default: 1000]
    #[arg(long, value_name = "G")]
    generations: Option<u32>,
    /// Episodes per evaluation (fitness = mean return; the generation shares their seeds) [default: 3]
    #[arg(long, value_name = "E")]
    episodes: Option<u32>,
    /// The run's seed [default: 1]
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Stop once a generation's best program averages at least this return over 100 validation episodes (seeds 2000000, ...) and the lower bound of its confirmation reaches it too (--confirmation-episodes), or "none" to train every generation [default: the environment's solved return (gnprl gym list), none for Pendulum-v1]
    #[arg(long, value_name = "RETURN|none", allow_negative_numbers = true, value_parser = parse_stop_at)]
    stop_at: Option<StopAt>,
    /// Exploration rate ε of Sarsa's ε-greedy choice of a subnode, in training and in adapting tests [default: 0: exploration makes champions that do not hold (docs/results/gym/diagnosis.md); the paper's is 0.1]
    #[arg(long, value_name = "EPSILON")]
    epsilon: Option<f64>,
    /// Which program best.json keeps: "validated" (the generation's best with the highest mean over its held-out episodes, or the confirmed one) or "last-best" (the last generation's best) [default: validated]
    #[arg(long, value_name = "CHAMPION", value_parser = parse_champion)]
    champion: Option<gnprl_gym::Champion>,
    /// Episodes of the confirmation: a program whose validation reaches --stop-at stops the run only if the lower prediction bound from this many new episodes (seeds 3000000, ...) on a 100-episode test's mean reaches --stop-at too (a false pass in at most 1 % of runs; 0: no confirmation) [default: 500]
    #[arg(long, value_name = "N")]
    confirmation_episodes: Option<u32>,
    /// A wall-clock budget: the first generation that ends after this many seconds is the run's last (best.json and summary.json written as at the end of the generations); how many generations it buys depends on the machine [default: none]
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true, value_parser = parse_seconds)]
    max_seconds: Option<f64>,
    /// Re-score a generation's N fittest on --rescore-episodes more episodes before the elite and the tournaments are chosen (0: off, the paper's procedure) [default: 5]
    #[arg(long, value_name = "N")]
    rescore_top: Option<u32>,
    /// Episodes of that re-scoring [default: 10]
    #[arg(long, value_name = "E")]
    rescore_episodes: Option<u32>,
    /// A configuration file (TOML, as the run's config.toml); flags override it
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Write a checkpoint every K generations [default: 10]
    #[arg(long, value_name = "K")]
    checkpoint_every: Option<u32>,
    /// Output directory
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Continue the run in DIR from its checkpoint, with DIR/config.toml as the configuration
    #[arg(long)]
    resume: bool,
}

#[derive(Args)]
pub struct TestArgs {
    /// The program (a run's best.json); the run's config.toml beside it gives the environment and the task's options
    #[arg(long, value_name = "FILE")]
    individual: PathBuf,
    /// Environment id; must be the run's if its config.toml is there [default: the run's]
    #[arg(long, value_name = "ID")]
    env: Option<String>,
    /// Test episodes, on seeds 1000000, 1000001, ... (no training uses them)
    #[arg(long, value_name = "N", default_value_t = 100)]
    episodes: u32,
    /// Faults: STEP:FEATURE[+FEATURE...],... e.g. "100:2,200:0+3" (from step 100 feature 2 fails, from step 200 features 0 and 3 too)
    #[arg(long, value_name = "SCHEDULE", conflicts_with = "protocol")]
    faults: Option<String>,
    /// The paper's protocols: sim1 (one more feature fails every segment), sim2 (k features fail half way, k = 0..n)
    #[arg(long, value_parser = ["sim1", "sim2"])]
    protocol: Option<String>,
    /// The features the protocol fails, in order: usage (most read first, in 10 fault-free episodes), index, or a list "2,0,3"
    #[arg(long, value_name = "ORDER", default_value = "usage")]
    order: String,
    /// What a failed feature reads: zero, freeze (its last value) or noise (uniform over its range)
    #[arg(long, value_name = "FAULT_MODE", default_value = "zero", value_parser = |s: &str| s.parse::<FaultMode>())]
    fault_mode: FaultMode,
    /// How the program plays: adapting (Sarsa on, ε as trained: the paper's tests), adapting-greedy (Sarsa on, ε 0), frozen-greedy (Sarsa off, ε 0: a fixed policy), or frozen (Sarsa off, ε as trained)
    #[arg(long, value_name = "MODE", default_value = "adapting", value_parser = parse_test_mode)]
    mode: TestMode,
    /// The same as --mode frozen (Sarsa off while testing, ε as trained)
    #[arg(long, conflicts_with = "mode")]
    frozen: bool,
}

/// `--mode`: a test mode; a fault mode there (its name before `--fault-mode` existed) says where
/// it went.
fn parse_test_mode(text: &str) -> Result<TestMode, String> {
    if text.parse::<FaultMode>().is_ok() {
        return Err(format!(
            "{text:?} is a fault mode: give it as --fault-mode {text}; --mode is the test mode (adapting, adapting-greedy, frozen-greedy, frozen)"
        ));
    }
    text.parse()
        .map_err(|e: gnprl_sweep::UnknownName| e.to_string())
}

/// `--stop-at`: a return, or none.
#[derive(Clone, Copy, Debug)]
struct StopAt(Option<f64>);

fn parse_champion(text: &str) -> Result<gnprl_gym::Champion, String> {
    match text {
        "validated" => Ok(gnprl_gym::Champion::Validated),
        "last-best" => Ok(gnprl_gym::Champion::LastBest),
        _ => Err(format!("{text:?}: expected validated or last-best")),
    }
}

fn parse_stop_at(text: &str) -> Result<StopAt, String> {
    if text == "none" {
        return Ok(StopAt(None));
    }
    text.parse::<f64>()
        .ok()
        .filter(|r| r.is_finite())
        .map(|r| StopAt(Some(r)))
        .ok_or_else(|| format!("{text:?}: expected a return (a number) or none"))
}

fn parse_seconds(text: &str) -> Result<f64, String> {
    text.parse::<f64>()
        .ok()
        .filter(|s| s.is_finite() && *s > 0.0)
        .ok_or_else(|| format!("{text:?}: expected a number of seconds > 0"))
}

pub fn command(cmd: GymCommand) -> anyhow::Result<()> {
    match cmd {
        GymCommand::List => list(),
        GymCommand::Train(args) => train(args),
        GymCommand::Test(args) => test(args),
        GymCommand::Diagnose(args) => diagnose(args),
    }
}

/// The command that writes the committed diagnosis, as its report names it.
const DIAGNOSE_COMMAND: &str = "gnprl gym diagnose --out docs/results/gym";

fn diagnose(args: DiagnoseArgs) -> anyhow::Result<()> {
    let rows = if args.report_only {
        let path = args.out.join("diagnosis.csv");
        let text = gnprl_io::read_text(&path)?;
        gnprl_gym::diagnosis_from_csv(&text, &path.display().to_string())?
    } else {
        let started = Instant::now();
        let progress = |row: &gnprl_gym::DiagnosisRow, done: usize, total: usize| {
            eprintln!(
                "[{done}/{total}] {} {} = {} m = {} seed {}: test {:.1} (adapting), {:.1} (frozen greedy) [{:.0} s]",
                row.env,
                row.factor,
                row.level,
                row.subnodes,
                row.seed,
                row.adapting,
                row.frozen_greedy,
                started.elapsed().as_secs_f64()
            );
        };
        gnprl_gym::diagnose(args.size, &progress)?
    };
    gnprl_gym::write_diagnosis(&args.out, &rows, DIAGNOSE_COMMAND)?;
    println!(
        "{} runs: {} and {}",
        rows.len(),
        args.out.join("diagnosis.csv").display(),
        args.out.join("diagnosis.md").display()
    );
    Ok(())
}

fn list() -> anyhow::Result<()> {
    for (id, solved) in gnprl_gym::environments() {
        let config = GymConfig::new(id, gnp::Subnodes::Fixed(2))?;
        let task = gnprl_gym::task_of(&config)?;
        let layout = task.layout();
        let env = task.env();
        println!(
            "{id}: {} steps at most{}",
            env.max_episode_steps(),
            solved.map_or(String::new(), |s| format!(
                ", solved at a mean return of {s}"
            ))
        );
        for (k, f) in layout.features.iter().enumerate() {
            println!(
                "  feature {k}: {:<28} [{}, {}] ({})",
                f.name,
                gnprl_gym::short(f.low),
                gnprl_gym::short(f.high),
                match f.source {
                    gnprl_gym::RangeSource::Space => "the space's bounds",
                    gnprl_gym::RangeSource::Rollouts => "unbounded: seen in 100 random episodes",
                    gnprl_gym::RangeSource::Discrete => "discrete",
                }
            );
        }
        match &layout.actions {
            gnprl_gym::Actions::Discrete { names, .. } => {
                println!("  actions: {}", names.join(", "))
            }
            gnprl_gym::Actions::Grid { grid, names } => {
                for (name, values) in names.iter().zip(grid) {
                    println!(
                        "  action {name}: {} values from {} to {}",
                        values.len(),
                        gnprl_gym::short(values[0]),
                        gnprl_gym::short(values[values.len() - 1])
                    );
                }
            }
            gnprl_gym::Actions::MultiDiscrete { nvec } => println!("  actions: {nvec:?}"),
        }
    }
    Ok(())
}

fn train(args: TrainArgs) -> anyhow::Result<()> {
    let own = args.out.join("config.toml");
    let file = args
        .config
        .clone()
        .or_else(|| (args.resume && own.is_file()).then_some(own));
    let mut config = match &file {
        Some(path) => {
            let text = gnprl_io::read_text(path)?;
            GymConfig::from_toml(&text, &path.display().to_string())?
        }
        None => {
            let env = args.env.clone().ok_or_else(|| Error::Option {
                key: "--env",
                value: "(none)".into(),
                expected: "an environment id (gnprl gym list), or --config FILE",
            })?;
            GymConfig::new(&env, gnp::Subnodes::Fixed(2))?
        }
    };
    if let Some(env) = &args.env
        && *env != config.env
    {
        config.set_env(env)?;
    }
    gnprl_gym::Overrides {
        subnodes: args.subnodes,
        population: args.population,
        generations: args.generations,
        episodes: args.episodes,
        seed: args.seed,
        stop_at: args.stop_at.map(|StopAt(r)| r),
        checkpoint_every: args.checkpoint_every,
        epsilon: args.epsilon,
        champion: args.champion,
        confirmation_episodes: args.confirmation_episodes,
        rescore_top: args.rescore_top,
        rescore_episodes: args.rescore_episodes,
    }
    .apply(&mut config);
    config.validate()?;
    let generations = config.gnp.evolution.generations;
    let bar = progress_bar(
        u64::from(generations),
        "generation {pos}/{len} {msg} [{elapsed_precise}, ETA {eta}]",
    );
    let progress = |p: &gnprl_gym::Progress| {
        let validation = p
            .validation
            .map_or(String::new(), |v| format!(" validation {v:.2}"));
        let message = format!("best {:.2} mean {:.2}{validation}", p.best, p.mean);
        generation_done(&bar, p.generation, p.generations, &message);
    };
    let started = Instant::now();
    let result = gnprl_gym::train(
        &config,
        &args.out,
        &TrainOptions {
            resume: args.resume,
            progress: &progress,
            stop: Some(&STOP),
            deadline: args
                .max_seconds
                .map(|s| std::time::Instant::now() + std::time::Duration::from_secs_f64(s)),
        },
    );
    let trained = finished_any(bar, result.map_err(anyhow::Error::from), || {
        format!(
            "stopped: checkpoint saved in {}. Resume with: gnprl gym train --out {} --resume",
            args.out.display(),
            args.out.display()
        )
    })?;
    let s = &trained.summary;
    println!(
        "{}: trained {} ({} episodes, {} steps) in {:.1} s: final best {:.2}, mean {:.2}{}; best program in {}",
        s.env,
        crate::progress::count(s.generations, "generation"),
        s.episodes,
        s.steps,
        started.elapsed().as_secs_f64(),
        s.final_best,
        s.final_mean,
        match (s.solved_generation, config.run.stop_at) {
            (Some(g), Some(target)) => format!(
                "; validation {:.2} ≥ {target} at generation {}",
                s.final_validation.unwrap_or(f64::NAN),
                g + 1
            ),
            (None, Some(target)) => format!(
                "; validation {:.2} did not reach {target}",
                s.final_validation.unwrap_or(f64::NAN)
            ),
            _ => String::new(),
        },
        args.out.join("best.json").display()
    );
    if let (Some(g), Some(held_out)) = (s.champion_generation, s.champion_held_out) {
        println!(
            "champion: the best program of generation {}, held-out mean {held_out:.2} (gnprl gym test --individual {} shows it beside the test)",
            g + 1,
            args.out.join("best.json").display()
        );
    }
    Ok(())
}

/// The run's configuration beside `individual`, or the defaults of `env`.
fn test_config(individual: &Path, env: Option<&str>) -> anyhow::Result<GymConfig> {
    let beside = individual
        .parent()
        .map(|d| d.join("config.toml"))
        .filter(|p| p.is_file());
    match (beside, env) {
        (Some(path), env) => {
            let text = gnprl_io::read_text(&path)?;
            let config = GymConfig::from_toml(&text, &path.display().to_string())?;
            if let Some(env) = env
                && env != config.env
            {
                return Err(Error::Parse {
                    origin: "--env".into(),
                    message: format!(
                        "{env:?}, but the program was trained on {} ({})",
                        config.env,
                        path.display()
                    ),
                }
                .into());
            }
            Ok(config)
        }
        (None, Some(env)) => Ok(GymConfig::new(env, gnp::Subnodes::Fixed(2))?),
        (None, None) => Err(Error::Option {
            key: "--env",
            value: "(none)".into(),
            expected: "an environment id: there is no config.toml beside the program",
        }
        .into()),
    }
}

fn test(args: TestArgs) -> anyhow::Result<()> {
    let config = test_config(&args.individual, args.env.as_deref())?;
    let task = gnprl_gym::task_of(&config)?;
    let program = gnprl_gym::load_program(&args.individual, task.layout())?;
    let features = task.layout().features.len();
    let seeds = gnprl_gym::test_seeds(args.episodes.max(1));
    let test_mode = if args.frozen {
        TestMode::Frozen
    } else {
        args.mode
    };
    let name = args.individual.display();
    if let Some(protocol) = &args.protocol {
        let order = match FeatureOrder::parse(&args.order, features)? {
            FeatureOrder::Usage => gnprl_gym::usage_order(
                &program,
                &task,
                &config.gnp,
                &gnprl_gym::validation_seeds(10),
            )?,
            FeatureOrder::Index => (0..features).collect(),
            FeatureOrder::Given(order) => order,
        };
        let names: Vec<&str> = order
            .iter()
            .map(|&k| task.layout().features[k].name.as_str())
            .collect();
        println!(
            "{name} on {}: {}, features failing in the order {} ({}), fault mode {}, test mode {test_mode}, {} episodes",
            config.env,
            if protocol == "sim1" {
                "Simulation I"
            } else {
                "Simulation II"
            },
            order
                .iter()
                .map(|k| k.to_string())
                .collect::<Vec<_>>()
                .join(","),
            names.join(", "),
            args.fault_mode.name(),
            seeds.len()
        );
        if protocol == "sim1" {
            let steps = config.gnp.episode.steps;
            let segment = Protocol::segment(steps, order.len());
            let means = gnprl_gym::simulation_one(
                &program,
                &task,
                &config.gnp,
                &seeds,
                &order,
                args.fault_mode,
                test_mode,
            )?;
            println!("failed  steps          mean return  share of segment 0");
            for (k, m) in means.iter().enumerate() {
                let end = if k == order.len() {
                    steps
                } else {
                    (k as u32 + 1) * segment
                };
                println!(
                    "{k:>6}  {:>5}..{:<5}  {m:>12.2}  {:>8.3}",
                    k as u32 * segment,
                    end,
                    m / means[0]
                );
            }
        } else {
            let returns = gnprl_gym::simulation_two(
                &program,
                &task,
                &config.gnp,
                &seeds,
                &order,
                args.fault_mode,
                test_mode,
            )?;
            println!("k  mean return  sd       share of k = 0");
            let base = mean_sd(&returns[0]).0;
            for (k, r) in returns.iter().enumerate() {
                let (mean, sd) = mean_sd(r);
                println!("{k}  {mean:>11.2}  {sd:>7.2}  {:>8.3}", mean / base);
            }
        }
        return Ok(());
    }
    let schedule = match &args.faults {
        Some(text) => FeatureSchedule::parse(text, features)?,
        None => FeatureSchedule::none(),
    };
    let played = gnprl_gym::play(
        &program,
        &task,
        &config.gnp,
        &seeds,
        &PlayOptions {
            test: test_mode,
            schedule: schedule.clone(),
            mode: args.fault_mode,
            segment: 0,
        },
    )
    .with_context(|| format!("testing {name}"))?;
    let returns: Vec<f64> = played.iter().map(|e| e.total).collect();
    let (mean, sd) = mean_sd(&returns);
    let min = returns.iter().copied().fold(f64::INFINITY, f64::min);
    let max = returns.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    println!(
        "{name} on {}: {} episodes (seeds {}..{}), faults {schedule} ({}), mode {test_mode}: mean return {mean:.2}, sd {sd:.2}, min {min:.2}, max {max:.2}",
        config.env,
        seeds.len(),
        seeds[0],
        seeds[seeds.len() - 1],
        args.fault_mode.name()
    );
    for v in gnprl_gym::held_out_records(&args.individual)? {
        println!(
            "{} when it was chosen (generation {}): mean return {:.2}, sd {:.2} over {} episodes (seeds {}..{}), mode {}",
            v.role,
            v.generation + 1,
            v.mean,
            v.sd,
            v.episodes,
            v.first_seed,
            v.first_seed + u64::from(v.episodes.max(1)) - 1,
            v.mode
        );
    }
    Ok(())
}
