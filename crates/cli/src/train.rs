//! `gnprl train`: one training run into a directory, with a progress bar and resume.

use crate::STOP;
use crate::args::{Overrides, checked, layered};
use crate::progress::{finished, generation_done, progress_bar};
use clap::Args;
use gnprl::{ExperimentConfig, Subnodes, TrainOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args)]
pub struct TrainArgs {
    /// Subnodes per node: 1 is standard GNP (SGNP), or "adaptive" (4 subnodes, 2 selectable until trouble; docs/ADAPTIVE.md) [default: 2]
    #[arg(long, short = 'm', value_name = "M|adaptive", value_parser = |s: &str| s.parse::<Subnodes>())]
    subnodes: Option<Subnodes>,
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

pub fn command(args: TrainArgs) -> anyhow::Result<()> {
    // Resuming, the run's own config.toml is the base, so that `train --out DIR --resume`
    // continues it without its flags retyped (flags still override; a changed result is refused).
    let own_config = args
        .resume
        .then(|| args.out.join("config.toml"))
        .filter(|p| args.overrides.config.is_none() && p.is_file());
    let file = args.overrides.config.clone().or(own_config);
    let mut config = layered(&ExperimentConfig::default(), file.as_deref())?;
    args.overrides.apply(&mut config);
    if let Some(m) = args.subnodes {
        config.program.subnodes = m;
    }
    if let Some(k) = args.checkpoint_every {
        config.run.checkpoint_every = k;
    }
    let source = match &file {
        Some(path) => format!("from the flags and {}", path.display()),
        None => "from the flags".to_string(),
    };
    let mut config = checked(config, &source)?;
    // A relative arena path would be read against the directory a later `test` runs in.
    let arena = config.resolve_arena(Path::new("."))?;
    let generations = config.evolution.generations;
    let bar = progress_bar(
        u64::from(generations),
        "generation {pos}/{len} {msg} [{elapsed_precise}, ETA {eta}]",
    );
    let progress = |p: &gnprl::TrainProgress| {
        let message = format!("best {:.4} mean {:.4}", p.best, p.mean);
        generation_done(&bar, p.generation, p.generations, &message);
    };
    let started = Instant::now();
    let result = gnprl::train(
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
        "trained {} in {:.1} s: final best fitness {:.4}, mean {:.4}; best individual in {}",
        crate::progress::count(generations, "generation"),
        started.elapsed().as_secs_f64(),
        outcome.summary.final_best,
        outcome.summary.final_mean,
        args.out.join("best.json").display()
    );
    Ok(())
}
