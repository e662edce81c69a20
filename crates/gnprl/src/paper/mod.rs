//! The paper's experiment, as a layer over [`crate::sweep`]: the reproduction ([`reproduce`]),
//! the summary of its runs ([`summary`]), the paper's claims with their verdicts ([`claims`]),
//! the tables, CSVs and report ([`report`]) and Figs. 8-10 ([`figures`]); the paper's own
//! numbers are in [`published`].
//!
//! Invariant: everything here is computed from a sweep's finished runs (`result.json`) and the
//! plan; nothing reads the clock but `timing.json`, so the files are byte-identical for the
//! same results.

pub mod claims;
pub mod csv;
pub mod figures;
pub mod published;
pub mod report;
pub mod reproduce;
pub mod study;
pub mod summary;

pub use claims::{Claim, Verdict, claims};
pub use reproduce::{Planned, ReproduceOptions, Reproduction, reproduce};
pub use summary::{ConfigSummary, ExperimentSummary};

use crate::error::Result;
use crate::seeds;
use crate::sweep::{self, Merged};
use gnp::seed::derive;
use std::path::Path;

/// Merges the sweep in `dir` ([`sweep::merge`]) and, when its plan asks for the paper's report
/// (`report = "paper"`) and every run finished, writes the paper's tables, figures and report
/// and returns their summary.
pub fn merge(dir: &Path) -> Result<(Merged, Option<ExperimentSummary>)> {
    let merged = sweep::merge(dir)?;
    if merged.plan.report.as_deref() != Some("paper") || !merged.complete() {
        return Ok((merged, None));
    }
    let reproduction = Reproduction::from_sweep_plan(&merged.plan, dir)?;
    let mut results: Vec<sweep::RunResult> =
        merged.results.iter().map(|(_, r)| r.clone()).collect();
    results.sort_by_key(|r| (table_order(r.subnodes), r.run));
    let config = &reproduction.config;
    let arena = crate::config::load_arena(&config.task.arena)?;
    let open_loop = crate::wall::best_open_loop(
        &arena,
        &config.sim,
        &config.task,
        config.episode.steps,
        derive(config.run.seed, &[seeds::OPEN_LOOP]),
    );
    let unseen = study::unseen_arenas(
        arena.name(),
        reproduction.unseen_rooms(),
        reproduction.config.run.seed,
    )?;
    write_unseen_arenas(&dir.join("arenas"), &unseen)?;
    let inputs = merged
        .results
        .iter()
        .map(|(index, result)| {
            let job = merged.plan.job(dir, *index)?;
            Ok(study::StudyInput {
                subnodes: result.subnodes,
                run: result.run,
                program: crate::train::load_individual(&job.dir.join("best.json"))?,
                config: job.config,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    write_median_replays(&dir.join("replays"), &results, &inputs, &arena)?;
    let mut studies = study::study(&inputs, &arena, &unseen);
    studies.sort_by_key(|s| (table_order(s.subnodes), s.run));
    let names = unseen.iter().map(|a| a.name().to_string()).collect();
    let summary = summary::summarize(&reproduction, &results, &studies, names, open_loop);
    report::write_all(dir, &reproduction, &summary, &studies)?;
    Ok((merged, Some(summary)))
}

/// The order in which the per-run files list the configurations: adaptive first, then by the
/// number of subnodes (as the committed results have always had it).
fn table_order(subnodes: crate::config::Subnodes) -> u32 {
    match subnodes {
        crate::config::Subnodes::Adaptive => 0,
        crate::config::Subnodes::Fixed(m) => m,
    }
}

/// For each configuration, the replay of its median run by Simulation I reward (the lower median
/// of an even number), Sarsa on, in the paper's order, with the run's own test seed: the episode
/// behind its column of Table 3. Written as `replays/subnodes=M.html`.
fn write_median_replays(
    dir: &Path,
    results: &[sweep::RunResult],
    inputs: &[study::StudyInput],
    arena: &khepera::Arena,
) -> Result<()> {
    let mut configurations: Vec<crate::config::Subnodes> = Vec::new();
    for r in results {
        if !configurations.contains(&r.subnodes) {
            configurations.push(r.subnodes);
        }
    }
    for m in configurations {
        let mut runs: Vec<(f64, u32)> = results
            .iter()
            .filter(|r| r.subnodes == m)
            .map(|r| {
                let mean = r.sim1.iter().map(|row| row.mean_reward).sum::<f64>()
                    / r.sim1.len().max(1) as f64;
                (mean, r.run)
            })
            .collect();
        runs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let Some(&(reward, run)) = runs.get(runs.len().saturating_sub(1) / 2) else {
            continue;
        };
        let input = inputs
            .iter()
            .find(|i| i.subnodes == m && i.run == run)
            .expect("every result has its study input");
        let title = format!(
            "{}, run {run} (the median of {} runs by Simulation I reward, {reward:.3})",
            m.column_name(),
            runs.len()
        );
        crate::replay::write_run_replay(
            &dir.join(format!("subnodes={m}.html")),
            &input.program,
            arena,
            &input.config,
            &crate::scenario::Scenario::Sim1,
            derive(input.config.run.seed, &[seeds::TEST]),
            &title,
        )?;
    }
    Ok(())
}

/// The unseen arenas, for the record: `NAME.toml` (a valid `--arena` file) and `NAME.png`.
fn write_unseen_arenas(dir: &Path, arenas: &[khepera::Arena]) -> Result<()> {
    for arena in arenas {
        gnprl_io::write_atomic(
            &dir.join(format!("{}.toml", arena.name())),
            arena.to_toml_string().as_bytes(),
        )?;
        let picture = gnprl_plot::ArenaPicture {
            arena,
            title: format!("unseen arena {}", arena.name()),
            trajectory: Vec::new(),
            markers: Vec::new(),
            robot: Some(arena.start()),
            rays: Vec::new(),
        };
        gnprl_plot::arena(
            &dir.join(format!("{}.png", arena.name())),
            &picture,
            (500, 500),
        )?;
    }
    Ok(())
}
