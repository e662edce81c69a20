//! `gnprl replay`: a test episode as one self-contained HTML page that plays it (the arena, the
//! robot and its rays, the failed sensors, the nodes executed, the program's graph, the reward).

use crate::args::EpisodeArgs;
use anyhow::anyhow;
use clap::Args;

use std::path::PathBuf;

#[derive(Args)]
pub struct ReplayArgs {
    #[command(flatten)]
    episode: EpisodeArgs,
    /// Output page: .html (script, style and data inline; it loads nothing)
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

pub fn command(args: ReplayArgs) -> anyhow::Result<()> {
    gnprl::check_replay_path(&args.out)?;
    let run = args.episode.run()?;
    let episode =
        gnprl::shown_episode(&run.result).ok_or_else(|| anyhow!("the scenario ran no episode"))?;
    let title = format!(
        "{}: {}",
        args.episode.individual.display(),
        run.subnodes_phrase()
    );
    let mut data = gnprl::replay_of(&run.program, &run.arena, &run.config, episode, &title);
    data.subtitle = gnprl::test_subtitle(
        &run.result.scenario,
        episode,
        &args.episode.options(),
        args.episode.seed,
    );
    data.graph_svg = Some(gnprl::program_graph_svg(&run.program)?);
    gnprl::write_replay(&args.out, &data)?;
    let bytes = std::fs::metadata(&args.out).map_or(0, |m| m.len());
    println!(
        "wrote {} ({} steps, {bytes} bytes; open it in a browser)",
        args.out.display(),
        data.steps
    );
    Ok(())
}
