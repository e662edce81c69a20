//! `gnprl sweep plan|run|merge|status|upgrade`: the command line of sweeps, on the machinery of
//! the `gnprl-sweep` crate, for the wall task ([`gnprl::WallSweep`]) and Gymnasium runs
//! ([`gnprl_gym::GymSweep`]): a spec's `task` says which (none: the wall), and every later
//! command reads it from the directory's `plan.json`. The same `run` command line works as a
//! Slurm array task, a Kubernetes Indexed Job pod or a GNU parallel job: the selection comes
//! from a flag, else from the scheduler's environment, else it is every run. `merge` also
//! writes the paper's report for a wall spec that asks for it ([`gnprl::merge_paper`]).

use crate::STOP;
use crate::progress::{experiment_reporter, finished_any, progress_bar};
use anyhow::Context;
use clap::{Args, Subcommand};
use gnprl::{Error, RunOptions, RunState, Selection, SweepSpec};
use gnprl_gym::GymSweep;
use gnprl_sweep::{SweepPlan, Task};
use std::path::{Path, PathBuf};
use std::time::Duration;

#[derive(Subcommand)]
pub enum SweepCommand {
    /// Expand a sweep spec into an ordered run list in DIR; prints the number of runs and how to submit them
    Plan {
        /// The sweep spec (TOML: base configuration, [grid] of keys × values, runs, tests; see docs/guide/sweeps.md)
        #[arg(long, value_name = "SWEEP.toml")]
        spec: PathBuf,
        /// The sweep directory to write (a directory holding a compatible plan is extended)
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Run runs of the sweep in DIR: --index I, --shard K/N, else the scheduler's task (SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX), else all. Finished runs, and runs another worker holds, are skipped; any number of workers may share DIR
    Run(RunArgs),
    /// Gather the finished runs into runs.csv, summary.csv, summary.md and plots/; list missing runs (exit code 1 if any, unless --allow-missing)
    Merge {
        /// The sweep directory
        #[arg(long, value_name = "DIR")]
        dir: PathBuf,
        /// Exit with 0 even when runs are missing (the summaries hold the finished runs)
        #[arg(long)]
        allow_missing: bool,
    },
    /// Show which runs are done, running (with each claim's host, pid and heartbeat age), failed, stopped part-way, abandoned by a worker that is gone, or not started
    Status {
        /// The sweep directory
        #[arg(long, value_name = "DIR")]
        dir: PathBuf,
        #[command(flatten)]
        lease: LeaseArg,
    },
    /// Rewrite a sweep directory written by an earlier gnprl in this version's form (plan.json, every run's config.toml and summary.json: an adaptive program as subnodes = "adaptive"). Form only: finished runs stay finished, results do not change. Not needed to read an old directory, which reads as it is
    Upgrade {
        /// The sweep directory
        #[arg(long, value_name = "DIR")]
        dir: PathBuf,
    },
}

#[derive(Args)]
#[command(
    after_help = "Without --index or --shard the runs come from the scheduler's environment:\n  Slurm array task: shard SLURM_ARRAY_TASK_ID/(SLURM_ARRAY_TASK_MAX+1) (or .../SLURM_ARRAY_TASK_COUNT)\n  Kubernetes Indexed Job: shard JOB_COMPLETION_INDEX/GNPRL_SHARDS, or run JOB_COMPLETION_INDEX if GNPRL_SHARDS is unset\n  neither: every run.\nThreads: SLURM_CPUS_PER_TASK when set, else RAYON_NUM_THREADS, else all cores.\nExit codes: 0 done, 1 a run failed (error.txt in its directory), 2 bad input, 130 interrupted (SIGINT/SIGTERM; checkpoint saved)."
)]
pub struct RunArgs {
    /// The sweep directory (made by `gnprl sweep plan`)
    #[arg(long, value_name = "DIR")]
    dir: PathBuf,
    /// Run only the run with this index (0-based)
    #[arg(long, value_name = "I", conflicts_with = "shard")]
    index: Option<usize>,
    /// Run the runs i with i mod N = K
    #[arg(long, value_name = "K/N", value_parser = Selection::parse_shard)]
    shard: Option<Selection>,
    #[command(flatten)]
    lease: LeaseArg,
}

/// How long another host's claim on a run is respected without a heartbeat.
#[derive(Args)]
pub struct LeaseArg {
    /// Seconds a run claimed by a worker on another host stays its own without a heartbeat (workers refresh every 30 s); then another worker takes it over [default: 300]
    #[arg(long = "lease", value_name = "SECONDS", value_parser = clap::value_parser!(u64).range(1..))]
    seconds: Option<u64>,
}

impl LeaseArg {
    fn duration(&self) -> Duration {
        self.seconds
            .map_or(gnprl::DEFAULT_LEASE, Duration::from_secs)
    }
}

pub fn command(cmd: SweepCommand) -> anyhow::Result<()> {
    match cmd {
        SweepCommand::Plan { spec, out } => plan(spec, out),
        SweepCommand::Run(args) => run(args),
        SweepCommand::Merge { dir, allow_missing } => merge(dir, allow_missing),
        SweepCommand::Status { dir, lease } => status(dir, lease.duration()),
        SweepCommand::Upgrade { dir } => upgrade(dir),
    }
}

fn upgrade(dir: PathBuf) -> anyhow::Result<()> {
    let upgraded = gnprl::upgrade(&gnprl::sweep_task(), &dir)?;
    if upgraded.changed() {
        println!(
            "upgraded {}: plan.json {}, {} configuration files and {} run summaries rewritten",
            dir.display(),
            if upgraded.plan {
                "rewritten"
            } else {
                "unchanged"
            },
            upgraded.configs,
            upgraded.summaries
        );
    } else {
        println!("{} is already in this version's form", dir.display());
    }
    Ok(())
}

/// The task of the sweep in `dir`, as its `plan.json` names it (none: the wall's).
fn task_of_dir(dir: &Path) -> anyhow::Result<Option<String>> {
    let path = dir.join(gnprl_sweep::PLAN_FILE);
    let Ok(text) = std::fs::read_to_string(&path) else {
        // The task's own loading says what is missing.
        return Ok(None);
    };
    #[derive(serde::Deserialize)]
    struct Head {
        task: Option<String>,
    }
    Ok(serde_json::from_str::<Head>(&text)
        .map(|h| h.task)
        .unwrap_or(None))
}

fn is_gym(task: Option<&str>) -> bool {
    task == Some(GymSweep::NAME)
}

fn plan(spec_path: PathBuf, out: PathBuf) -> anyhow::Result<()> {
    let text = gnprl_io::read_text(&spec_path)?;
    let shown = spec_path.display().to_string();
    let spec = SweepSpec::from_toml_str(&text, &shown)?;
    let spec_dir = spec_path.parent().unwrap_or(std::path::Path::new("."));
    if is_gym(spec.task.as_deref()) {
        let task = GymSweep;
        let base = task.base_config(spec.preset.as_deref(), spec.base_path(spec_dir).as_deref())?;
        let plan = spec
            .plan(&task, &base, spec_dir)
            .map_err(gnprl_gym::GymSweepError::from)
            .with_context(|| shown.clone())?;
        return write_plan(&task, &plan, &text, &out);
    }
    let task = gnprl::sweep_task();
    let plan = task
        .plan_spec(&spec, spec_dir)
        .map_err(|e| e.in_file(&shown))?;
    write_plan(&task, &plan, &text, &out)
}

/// Writes a plan into `out` and says how to run it.
fn write_plan<T: Task>(
    task: &T,
    plan: &SweepPlan<T>,
    spec_text: &str,
    out: &Path,
) -> anyhow::Result<()> {
    let kept = plan.write(task, out, Some(spec_text), false)?;
    let total = plan.total_runs();
    println!(
        "planned {total} runs ({} grid points × {} runs) in {}",
        plan.points.len(),
        plan.runs_per_point,
        out.display()
    );
    if kept > 0 {
        println!("  {kept} of them were in the directory's earlier plan: finished ones are kept");
    }
    println!("  here:      gnprl sweep run --dir {}", out.display());
    // Slurm's default MaxArraySize is 1001: a larger sweep shares runs among 1000 tasks.
    let tasks = total.min(1000);
    println!(
        "  Slurm:     mkdir -p logs && sbatch --array=0-{} deploy/slurm/sweep.sbatch {}{}",
        tasks - 1,
        out.display(),
        if tasks < total {
            "   (1000 tasks, each a shard: Slurm's default MaxArraySize is 1001)"
        } else {
            ""
        }
    );
    println!(
        "  parallel:  parallel gnprl sweep run --dir {} --shard {{}}/4 ::: 0 1 2 3",
        out.display()
    );
    println!("  then:      gnprl sweep merge --dir {}", out.display());
    Ok(())
}

fn run(args: RunArgs) -> anyhow::Result<()> {
    if is_gym(task_of_dir(&args.dir)?.as_deref()) {
        let task = GymSweep;
        let plan = SweepPlan::load(&task, &args.dir)?;
        return run_with(&task, &plan, &args, |options| {
            gnprl_sweep::run_plan(&task, &plan, &args.dir, selection_of(&args)?, options)
                .map_err(anyhow::Error::from)
        });
    }
    let task = gnprl::sweep_task();
    let plan = task.load_plan(&args.dir)?;
    run_with(&task, &plan, &args, |options| {
        task.run(&args.dir, selection_of(&args)?, options)
            .map_err(anyhow::Error::from)
    })
}

/// The runs `args` select: a flag, else the scheduler's environment, else all.
fn selection_of(args: &RunArgs) -> anyhow::Result<Selection> {
    Ok(match (args.index, args.shard) {
        (Some(i), _) => Selection::Index(i),
        (None, Some(shard)) => shard,
        (None, None) => Selection::from_env(|name| std::env::var(name).ok())
            .map_err(Error::from)?
            .unwrap_or(Selection::ALL),
    })
}

/// Runs the selected runs of `plan` with `execute`, with progress, and reports.
fn run_with<T: Task>(
    task: &T,
    plan: &SweepPlan<T>,
    args: &RunArgs,
    execute: impl FnOnce(&RunOptions) -> anyhow::Result<gnprl::RunReport>,
) -> anyhow::Result<()> {
    let selection = selection_of(args)?;
    let indices = selection.indices(plan.total_runs()).map_err(Error::from)?;
    eprintln!(
        "sweep {}: {selection}, {} of {} runs, {} threads",
        args.dir.display(),
        indices.len(),
        plan.total_runs(),
        rayon::current_num_threads()
    );
    let generations: u64 = indices
        .iter()
        .map(|&i| {
            plan.job(task, &args.dir, i)
                .map(|j| task.generations(&j.config))
        })
        .sum::<Result<u64, T::Error>>()?;
    let bar = progress_bar(
        generations,
        "{bar:30} {percent}% {msg} [{elapsed_precise}, ETA {eta}]",
    );
    let progress = experiment_reporter(bar.clone());
    let log = |line: &str| match &bar {
        Some(bar) => bar.println(line),
        None => eprintln!("{line}"),
    };
    let result = execute(&RunOptions {
        progress: &progress,
        stop: Some(&STOP),
        log: &log,
        lease: args.lease.duration(),
    });
    let report = finished_any(bar, result, || {
        format!(
            "stopped: finished runs and checkpoints are saved in {}. Run the same command again to continue.",
            args.dir.display()
        )
    })?;
    println!(
        "{selection}: {} ran, {} already done, {} held by another process, {} failed",
        report.ran.len(),
        report.skipped_done.len(),
        report.skipped_running.len(),
        report.failed.len()
    );
    if !report.failed.is_empty() {
        for (i, message) in &report.failed {
            eprintln!("run {i} failed: {message}");
        }
        anyhow::bail!(
            "{} runs failed (error.txt in their directories); rerun the same command to retry them",
            report.failed.len()
        );
    }
    Ok(())
}

fn merge(dir: PathBuf, allow_missing: bool) -> anyhow::Result<()> {
    if is_gym(task_of_dir(&dir)?.as_deref()) {
        let merged = gnprl_sweep::merge(&GymSweep, &dir)
            .with_context(|| format!("merging {}", dir.display()))?;
        return report_merge(&merged, false, &dir, allow_missing);
    }
    let (merged, paper) =
        gnprl::merge_paper(&dir).with_context(|| format!("merging {}", dir.display()))?;
    report_merge(&merged, paper.is_some(), &dir, allow_missing)
}

/// Says what a merge wrote and which runs are missing (an error unless `allow_missing`).
fn report_merge<T: Task>(
    merged: &gnprl_sweep::Merged<T>,
    paper: bool,
    dir: &Path,
    allow_missing: bool,
) -> anyhow::Result<()> {
    println!(
        "merged {} of {} runs into {} (runs.csv, summary.csv, summary.md, plots/{})",
        merged.results.len(),
        merged.plan.total_runs(),
        dir.display(),
        if paper {
            ", and the paper's report.md"
        } else {
            ""
        }
    );
    for (i, message) in &merged.failed {
        eprintln!("run {i} failed: {message}");
    }
    if !merged.complete() {
        let missing = gnprl::ranges(&merged.missing);
        eprintln!(
            "missing runs: {missing} — finish them with `gnprl sweep run --dir {} --index I` or `mkdir -p logs && sbatch --array={missing} deploy/slurm/sweep.sbatch {}`",
            dir.display(),
            dir.display()
        );
        if !allow_missing {
            anyhow::bail!(
                "{} of {} runs are missing (pass --allow-missing to accept a partial merge)",
                merged.missing.len(),
                merged.plan.total_runs()
            );
        }
    }
    Ok(())
}

fn status(dir: PathBuf, lease: Duration) -> anyhow::Result<()> {
    if is_gym(task_of_dir(&dir)?.as_deref()) {
        let task = GymSweep;
        let (plan, states) = gnprl_sweep::status(&task, &dir, lease)?;
        return report_status(&task, &plan, &states, &dir);
    }
    let task = gnprl::sweep_task();
    let (plan, states) = task.status(&dir, lease)?;
    report_status(&task, &plan, &states, &dir)
}

/// Prints every run's state and how to finish the sweep.
fn report_status<T: Task>(
    task: &T,
    plan: &SweepPlan<T>,
    states: &[RunState],
    dir: &Path,
) -> anyhow::Result<()> {
    let pick = |f: &dyn Fn(&RunState) -> bool| -> Vec<usize> {
        states
            .iter()
            .enumerate()
            .filter(|(_, s)| f(s))
            .map(|(i, _)| i)
            .collect()
    };
    let done = pick(&|s| *s == RunState::Done);
    let running = pick(&|s| matches!(s, RunState::Running(_)));
    let failed = pick(&|s| matches!(s, RunState::Failed(_)));
    let partial = pick(&|s| matches!(s, RunState::Partial(_)));
    let trained = pick(&|s| *s == RunState::Trained);
    let abandoned = pick(&|s| matches!(s, RunState::Abandoned(..)));
    let missing = pick(&|s| *s == RunState::Missing);
    println!(
        "{}: {} runs — done {}, running {}, failed {}, trained but not tested {}, stopped part-way {}, abandoned {}, not started {}",
        dir.display(),
        plan.total_runs(),
        done.len(),
        running.len(),
        failed.len(),
        trained.len(),
        partial.len(),
        abandoned.len(),
        missing.len()
    );
    for (i, state) in states.iter().enumerate() {
        let job = plan.job(task, dir, i)?;
        let what = match state {
            RunState::Done => continue,
            RunState::Running(claim) => format!("running: claimed by {}", claim.describe()),
            RunState::Abandoned(claim, generation) => format!(
                "abandoned: claimed by {}, which is gone{}; the next worker takes it over",
                claim.describe(),
                generation.map_or(String::new(), |g| format!(
                    " (checkpoint at generation {g})"
                ))
            ),
            RunState::Failed(message) => format!("failed: {message}"),
            RunState::Partial(g) => {
                format!("stopped at generation {g} (resumes from its checkpoint)")
            }
            RunState::Trained => {
                "trained, not tested yet (`sweep merge` or `sweep run` tests it)".to_string()
            }
            RunState::Missing => "not started".to_string(),
        };
        println!("  run {i:>4}  {}  {what}", job.dir.display());
    }
    let unfinished: Vec<usize> = (0..states.len())
        .filter(|&i| states[i] != RunState::Done && !running.contains(&i))
        .collect();
    if !unfinished.is_empty() {
        println!(
            "to finish: mkdir -p logs && sbatch --array={} deploy/slurm/sweep.sbatch {}",
            gnprl::ranges(&unfinished),
            dir.display()
        );
    }
    Ok(())
}
