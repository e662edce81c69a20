//! `gnprl reproduce`: the paper's experiment at a preset's size, with the flags laid over it.

use crate::STOP;
use crate::args::{Overrides, layered};
use crate::progress::{experiment_reporter, finished, progress_bar};
use clap::Args;
use gnprl::{
    FaultOrder, Preset, ReproduceOptions, Reproduction, Subnodes, claims, family_line, reproduce,
};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct ReproduceArgs {
    /// Size: quick (N = 200, 150 generations, 5 runs: minutes; the default), paper (N = 600, 500 generations, 30 runs), tiny (seconds)
    #[arg(long, default_value = "quick", value_parser = ["tiny", "quick", "paper"])]
    preset: String,
    /// Runs per configuration [quick: 5, tiny: 2, paper: 30]
    #[arg(long, value_name = "R")]
    runs: Option<u32>,
    /// Configurations to run: subnode counts and/or "adaptive", e.g. 1,2,4 [default: 1,2,3,4,5,adaptive]
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = |s: &str| s.parse::<Subnodes>())]
    subnodes: Option<Vec<Subnodes>>,
    /// Also give tables and claims for this fault order (beside paper and matched, which the report always has; all four are in cells.csv): mirror or usage; may be repeated
    #[arg(long = "fault-order", value_name = "ORDER", value_parser = |s: &str| s.parse::<FaultOrder>())]
    fault_orders: Vec<FaultOrder>,
    #[command(flatten)]
    overrides: Overrides,
    /// Output directory [default: out/<preset>]
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

pub fn command(args: ReproduceArgs) -> anyhow::Result<()> {
    let preset: Preset = args.preset.parse()?;
    let mut reproduction = Reproduction::new(preset);
    reproduction.config = layered(&reproduction.config, args.overrides.config.as_deref())?;
    args.overrides.apply(&mut reproduction.config);
    if let Some(r) = args.runs {
        reproduction.runs = r;
    }
    if let Some(list) = args.subnodes {
        reproduction.configurations = list;
    }
    reproduction.extra_orders = args.fault_orders;
    let planned = reproduction.plan()?;
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(preset.name()));
    let config = &reproduction.config;
    eprintln!(
        "reproducing: {} configurations × {} runs, population {}, {} generations, {} steps, arena {} → {}",
        reproduction.configurations.len(),
        reproduction.runs,
        config.evolution.population,
        config.evolution.generations,
        config.episode.steps,
        config.task.arena,
        out.display()
    );
    let bar = progress_bar(
        planned.sweep.points.len() as u64
            * u64::from(reproduction.runs)
            * u64::from(config.evolution.generations),
        "{bar:30} {percent}% {msg} [{elapsed_precise}, ETA {eta}]",
    );
    let progress = experiment_reporter(bar.clone());
    let started = Instant::now();
    let result = reproduce(
        &planned,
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
    let claims = claims(&summary);
    println!(
        "done in {:.1} s; see {}",
        started.elapsed().as_secs_f64(),
        out.join("report.md").display()
    );
    for order in &summary.orders {
        let family: Vec<_> = claims.iter().filter(|c| c.family == order.name()).collect();
        println!(
            "  the paper's claims, {order} fault order: {}",
            family_line(&family)
        );
    }
    let unseen: Vec<_> = claims.iter().filter(|c| c.family == "unseen").collect();
    if !unseen.is_empty() {
        println!("  unseen arenas: {}", family_line(&unseen));
    }
    Ok(())
}
