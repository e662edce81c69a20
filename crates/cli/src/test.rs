//! `gnprl test` and `gnprl trajectory`: a trained individual under a test protocol — its rows
//! and per-step rewards, or the picture of its path.

use crate::args::EpisodeArgs;
use anyhow::{Context, anyhow};
use clap::Args;
use gnprl::{Error, Scenario, rewards_csv};
use std::path::PathBuf;

#[derive(Args)]
pub struct TestArgs {
    #[command(flatten)]
    episode: EpisodeArgs,
    /// Output directory for rewards.csv and rows.json
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

#[derive(Args)]
pub struct TrajectoryArgs {
    #[command(flatten)]
    episode: EpisodeArgs,
    /// Output picture: .svg or .png
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

pub fn test_command(args: TestArgs) -> anyhow::Result<()> {
    let episode = args.episode.run()?;
    let result = &episode.result;
    gnprl_io::write_atomic(
        &args.out.join("rewards.csv"),
        rewards_csv(std::slice::from_ref(result)).as_bytes(),
    )?;
    gnprl_io::write_atomic(
        &args.out.join("rows.json"),
        serde_json::to_string_pretty(&result.rows)
            .context("serialising the rows")?
            .as_bytes(),
    )?;
    let title = match &result.scenario {
        Scenario::Sim1 => "Simulation I (Table 3 row)".to_string(),
        Scenario::Sim2 => "Simulation II (Table 4 row)".to_string(),
        Scenario::Custom { faults, steps } => {
            format!("custom schedule {faults} over {steps} steps")
        }
    };
    let order = match &result.scenario {
        Scenario::Custom { .. } => String::new(),
        _ => format!(", fault order {}", args.episode.fault_order),
    };
    println!(
        "{title} — {} with {}, Sarsa {}, arena {}{order}",
        args.episode.individual.display(),
        episode.subnodes_phrase(),
        if args.episode.no_learning {
            "off"
        } else {
            "on"
        },
        episode.arena.name()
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

pub fn trajectory_command(args: TrajectoryArgs) -> anyhow::Result<()> {
    gnprl_plot::check_picture_path(&args.out).map_err(Error::from)?;
    let run = args.episode.run()?;
    let episode =
        gnprl::shown_episode(&run.result).ok_or_else(|| anyhow!("the scenario ran no episode"))?;
    let mean = episode.rewards().sum::<f64>() / episode.trace.len().max(1) as f64;
    let title = format!(
        "{}, {} ({} steps, mean reward {mean:.3})",
        run.subnodes_phrase(),
        match &run.result.scenario {
            Scenario::Sim1 => "Simulation I".to_string(),
            Scenario::Sim2 => "Simulation II, 5 faults".to_string(),
            Scenario::Custom { faults, .. } => format!("faults {faults}"),
        },
        episode.trace.len()
    );
    gnprl::trajectory(&args.out, &run.arena, episode, &title)?;
    println!("wrote {}", args.out.display());
    Ok(())
}
