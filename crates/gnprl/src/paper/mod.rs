//! The paper's experiment, as a layer over [`crate::sweep`]: the reproduction ([`reproduce`]),
//! the summary of its runs ([`summary`]), the paper's claims with their verdicts ([`claims`]),
//! the tables, CSVs and report ([`report`]) and Figs. 8-10 ([`figures`]); the paper's own
//! numbers are in [`published`].
//!
//! Invariant: everything here is computed from a sweep's finished runs (`result.json`) and the
//! plan; nothing reads the clock but `timing.json`, so the files are byte-identical for the
//! same results.

mod claims;
mod csv;
mod figures;
mod published;
mod report;
mod reproduce;
mod run;
mod study;
mod summary;

pub use claims::{CellTest, CellVerdict, Claim, ClaimTest, Pairwise, Verdict, claims};
pub use csv::moving_average;
pub use report::{command_line, family_line};
pub use reproduce::{Planned, Reproduction};
pub use run::{ReproduceOptions, reproduce};
pub use study::{Measure, TRAINING};
pub use summary::{Cell, ConfigSummary, ExperimentSummary};

use crate::error::Result;
use crate::seeds;
use crate::sweep::{self, Merged, SweepPlan, WallSweep};
use gnp::seed::derive;
use gnprl_sweep::Report;
use std::path::Path;

/// The paper's report, registered with the wall task's sweeps: a plan with `report = "paper"`
/// must have a preset, a grid over `subnodes` only, and Simulation I and II in the paper's
/// fault order; merging it ([`merge`]) writes the tables, figures, claims and report.
#[derive(Clone, Copy, Debug, Default)]
pub struct PaperReport;

impl Report<WallSweep> for PaperReport {
    fn name(&self) -> &'static str {
        "paper"
    }

    fn check(&self, plan: &SweepPlan) -> std::result::Result<(), gnprl_sweep::Invalid> {
        use crate::scenario::Scenario;
        let has = |s: Scenario| {
            plan.tests
                .iter()
                .any(|t| t.scenario == s && t.order.is_paper())
        };
        let preset = plan
            .preset
            .as_deref()
            .and_then(crate::config::Preset::parse);
        if preset.is_none()
            || plan.axes.len() != 1
            || plan.axes[0].key != "subnodes"
            || !has(Scenario::Sim1)
            || !has(Scenario::Sim2)
        {
            return Err(
                "report = \"paper\" needs a preset, a grid over subnodes only, and the tests sim1 and sim2".into(),
            );
        }
        Ok(())
    }
}

/// The wall task with the paper's report registered: the sweep task of `gnprl sweep` and of
/// [`reproduce`].
pub fn sweep_task() -> WallSweep {
    WallSweep::with_reports(vec![&PaperReport])
}

/// Merges the sweep in `dir` and, when its plan asks for the paper's report (`report =
/// "paper"`) and every run finished, writes the paper's tables, figures and report and returns
/// their summary.
pub fn merge(dir: &Path) -> Result<(Merged, Option<ExperimentSummary>)> {
    let task = sweep_task();
    let merged = task.merge(dir)?;
    if merged.plan.report.as_deref() != Some("paper") || !merged.complete() {
        return Ok((merged, None));
    }
    let reproduction = Reproduction::from_sweep_plan(&task, &merged.plan, dir)?;
    let mut results: Vec<sweep::RunResult> =
        merged.results.iter().map(|(_, r)| r.clone()).collect();
    results.sort_by_key(|r| (table_order(r.trained.subnodes), r.run));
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
            let job = merged.plan.job(&task, dir, *index)?;
            Ok(study::StudyInput {
                subnodes: result.trained.subnodes,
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
        if !configurations.contains(&r.trained.subnodes) {
            configurations.push(r.trained.subnodes);
        }
    }
    for m in configurations {
        let mut runs: Vec<(f64, u32)> = results
            .iter()
            .filter(|r| r.trained.subnodes == m)
            .map(|r| {
                let sim1 = r.rows("sim1");
                let mean =
                    sim1.iter().map(|row| row.mean_reward).sum::<f64>() / sim1.len().max(1) as f64;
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
        let plan = crate::trajectory::floor_plan(arena);
        let picture = gnprl_plot::ArenaPicture {
            arena: &plan,
            title: format!("unseen arena {}", arena.name()),
            trajectory: Vec::new(),
            markers: Vec::new(),
            robot: Some(plan.start),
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
