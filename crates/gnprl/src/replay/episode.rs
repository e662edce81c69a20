//! A recorded test episode as replay data, and replay pages written to files.
//!
//! [`replay_of`] turns an [`EpisodeRecord`] into [`ReplayData`] step by step: the pose after
//! the move, the readings the program saw, the wheel speeds, the reward, the failed sensors and
//! the nodes executed (as `node, subnode, branch` triples). [`write_run_replay`] runs a test and
//! writes the page of the episode [`shown_episode`] picks, with the program's graph inline.
//!
//! Invariant: step `k` of the data is step `k` of `episode.trace`, so the page's `data-pose`
//! at step `k` is [`pose_text`](super::pose_text)`(episode.trace[k].pose)`, the pose
//! `gnprl trajectory` draws at step `k`.

use super::{Executed, ReplayData, ReplayStep, nodes_from_program, program_graph_svg, replay_html};
use crate::config::ExperimentConfig;
use crate::error::{Error, Result};
use crate::scenario::{EpisodeRecord, Scenario, ScenarioResult, TestOptions, run_scenario};
use gnp::Program;
use khepera::Arena;
use std::path::Path;

/// The replay data of `episode`, which `program` ran in `arena` under `config`: the node table
/// from `program` (its Q values as the episode started), every step of the trace, no graph
/// (see [`program_graph_svg`]) and an empty subtitle.
pub fn replay_of(
    program: &Program,
    arena: &Arena,
    config: &ExperimentConfig,
    episode: &EpisodeRecord,
    title: &str,
) -> ReplayData {
    let mut data = ReplayData::new(title, arena, &config.sim, nodes_from_program(program));
    let mut executed = Vec::new();
    for (k, t) in episode.trace.iter().enumerate() {
        executed.clear();
        let visits = if k < episode.step_ends.len() {
            episode.visits_of(k)
        } else {
            &[]
        };
        executed.extend(visits.iter().map(|v| Executed {
            node: v.node,
            subnode: v.subnode,
            branch: v.branch.unwrap_or(0),
        }));
        data.push_step(&ReplayStep {
            pose: t.pose,
            readings: t.readings,
            left: t.left,
            right: t.right,
            reward: t.reward,
            faults: t.faults,
            executed: &executed,
        });
    }
    data
}

/// The episode of a test that a replay (and `gnprl show`'s counts, and `gnprl trajectory`)
/// shows: the one episode of Simulation I or a custom test; of Simulation II's five, the one
/// with k = 5, where all five sensors fail half way.
pub fn shown_episode(result: &ScenarioResult) -> Option<&EpisodeRecord> {
    result.episodes.iter().max_by_key(|e| e.k)
}

/// Refuses an output path that does not end in `.html` or `.htm` (any case), naming it.
pub fn check_replay_path(path: &Path) -> Result<()> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("html" | "htm") => Ok(()),
        _ => Err(Error::OutputName {
            path: path.to_path_buf(),
            expected: "a replay is an HTML page; the file name must end in .html",
        }),
    }
}

/// Writes the replay page of `data` to `path` (which must end in `.html`), atomically through
/// [`gnprl_io::write_atomic`]; missing parent directories are created.
pub fn write_replay(path: &Path, data: &ReplayData) -> Result<()> {
    check_replay_path(path)?;
    Ok(gnprl_io::write_atomic(path, replay_html(data).as_bytes())?)
}

/// Runs `scenario` on `program` the way the paper's tests do ([`TestOptions::default`]: the
/// paper's fault order, Sarsa on) with test seed `seed`, and writes the replay of its
/// [`shown_episode`] to `path`, with `title`, a subtitle naming the test and the program's graph
/// inline. `gnprl test` and `gnprl replay` default to seed 1; a sweep's run (and so
/// `reproduce`'s tables) tests with `gnp::seed::derive(config.run.seed, &[seeds::TEST])`, so
/// passing that seed replays exactly the episode the run's result reports.
pub fn write_run_replay(
    path: &Path,
    program: &Program,
    arena: &Arena,
    config: &ExperimentConfig,
    scenario: &Scenario,
    seed: u64,
    title: &str,
) -> Result<()> {
    check_replay_path(path)?;
    let result = run_scenario(
        program,
        arena,
        config,
        scenario,
        &TestOptions::default(),
        seed,
    );
    let episode = shown_episode(&result).ok_or_else(|| Error::NoEpisode {
        scenario: scenario.to_string(),
    })?;
    let mut data = replay_of(program, arena, config, episode, title);
    data.subtitle = test_subtitle(scenario, episode, &TestOptions::default(), seed);
    data.graph_svg = Some(program_graph_svg(program)?);
    write_replay(path, &data)
}

/// What a replay's subtitle says about its test: `"Simulation I · fault order paper · Sarsa on
/// · seed 1"`, with `", k = 5"` for Simulation II.
pub fn test_subtitle(
    scenario: &Scenario,
    episode: &EpisodeRecord,
    options: &TestOptions,
    seed: u64,
) -> String {
    let what = match scenario {
        Scenario::Sim2 => format!("{}, k = {}", scenario.title(), episode.k),
        other => other.title(),
    };
    let order = match scenario {
        Scenario::Custom { .. } => String::new(),
        _ => format!(" · fault order {}", options.order),
    };
    format!(
        "{what}{order} · Sarsa {} · seed {seed}",
        match options.mode {
            crate::scenario::TestMode::Learning => "on",
            crate::scenario::TestMode::Frozen => "off (Q frozen)",
            crate::scenario::TestMode::Greedy => "off, greedy",
        }
    )
}
