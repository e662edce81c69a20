//! `gnprl show`: a trained individual as its directed graph (DOT, SVG or PNG), bare or with the
//! node executions of a test episode counted per phase (before and after each failure).

use crate::args::EpisodeArgs;
use anyhow::anyhow;
use clap::Args;
use gnprl::{Scenario, Usage};
use std::path::PathBuf;

#[derive(Args)]
pub struct ShowArgs {
    #[command(flatten)]
    episode: EpisodeArgs,
    /// Output file: .dot (or .gv) for Graphviz, .svg or .png laid out and drawn by gnprl
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

pub fn command(args: ShowArgs) -> anyhow::Result<()> {
    gnprl::check_graph_path(&args.out)?;
    let name = args.episode.individual.display().to_string();
    if let Some(config) = gnprl_gym::config_beside(&args.episode.individual)? {
        if args.episode.names_a_scenario() {
            anyhow::bail!(gnprl_gym::Error::Parse {
                origin: name,
                message: "a gym program is drawn bare: the wall task's --scenario and --faults do not apply (gnprl gym test runs its faults)".into(),
            });
        }
        let layout = gnprl_gym::layout_beside(&args.episode.individual, &config)?;
        let program = gnprl_gym::load_program(&args.episode.individual, &layout)?;
        let title = format!("{name} ({}): {}", config.env, shape(&program, None));
        gnprl_gym::write_graph(&args.out, &program, &layout, &title)?;
        println!("wrote {} (the program, no counts)", args.out.display());
        return Ok(());
    }
    if !args.episode.names_a_scenario() {
        let program = gnprl::load_individual(&args.episode.individual)?;
        let title = format!("{name}: {}", shape(&program, None));
        gnprl::write_graph(&args.out, &program, None, &title)?;
        println!("wrote {} (the program, no counts)", args.out.display());
        return Ok(());
    }
    let run = args.episode.run()?;
    let episode =
        gnprl::shown_episode(&run.result).ok_or_else(|| anyhow!("the scenario ran no episode"))?;
    let usage = gnprl::episode_usage(&run.program, episode)?;
    let test = match &run.result.scenario {
        Scenario::Sim2 => format!("Simulation II, k = {}", episode.k),
        other => other.title(),
    };
    let title = format!(
        "{name}: {}; node executions in {test} ({} steps)",
        shape(&run.program, Some(run.config.program.subnodes)),
        episode.trace.len()
    );
    gnprl::write_graph(&args.out, &run.program, Some(&usage), &title)?;
    println!("wrote {}", args.out.display());
    print_counts(&run.program, &usage, episode.visits.len());
    Ok(())
}

/// "8 judgment and 6 processing nodes × 3 subnodes", and "(adaptive)" for a program that its
/// configuration runs with adaptive subnodes.
fn shape(program: &gnp::Program, subnodes: Option<gnprl::Subnodes>) -> String {
    format!(
        "{} judgment and {} processing nodes × {} subnodes{}",
        program.judgment_nodes(),
        program.processing_nodes(),
        program.subnodes(),
        if subnodes.is_some_and(|s| s.is_adaptive()) {
            " (adaptive)"
        } else {
            ""
        }
    )
}

/// One line per phase: its first step (1-based, as the paper counts) and its node executions,
/// then the total, which is the episode's.
fn print_counts(program: &gnp::Program, usage: &Usage, executed: usize) {
    let width = usage
        .phases()
        .iter()
        .map(|p| p.name.len())
        .max()
        .unwrap_or(0);
    for (i, phase) in usage.phases().iter().enumerate() {
        let visits: u64 = (1..program.node_count())
            .map(|n| usage.visits(i, gnp::NodeId(n)))
            .sum();
        println!(
            "  {:<width$}  from step {:>5}  {visits:>7} node executions",
            phase.name,
            phase.start + 1
        );
    }
    println!(
        "  {:<width$}  {:>15}  {:>7} node executions (the episode's {executed})",
        "all",
        "",
        usage.total()
    );
}
