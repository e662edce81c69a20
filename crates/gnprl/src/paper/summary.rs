//! The numbers of the reproduction: per configuration, means and spreads over its runs of the
//! training curve, the Table 3 and Table 4 columns and the reward curves of Figs. 9 and 10; and
//! every measure of the study ([`super::study`]) with its values per run ([`Cell`]), which the
//! claims test, and the mechanism per segment.
//!
//! Invariant: a function of the runs' results and studies only (every run of a configuration
//! has the same number of generations and test steps, as one plan gives them); values are in
//! run order, so the values of two measures of one configuration pair run by run.

use super::reproduce::Reproduction;
use super::study::{Measure, RunStudy, TRAINING};
use crate::config::Subnodes;
use crate::faults::FaultOrder;
use crate::scenario::{Row, Scenario, TestMode};
use crate::seeds;
use crate::sweep::RunResult;
use gnp::seed::derive;
use gnprl_stats::MeanSd;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One configuration's results over its runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConfigSummary {
    pub subnodes: Subnodes,
    pub runs: u32,
    /// Best fitness of the last generation.
    pub final_best: MeanSd,
    pub best_per_generation: Vec<MeanSd>,
    /// Table 3 column: rows 0..=5 faulty sensors.
    pub sim1: Vec<MeanSd>,
    /// Table 4 column.
    pub sim2: Vec<MeanSd>,
    /// Simulation I reward per step, mean over runs.
    pub sim1_curve: Vec<f64>,
    /// Simulation II with five faults, reward per step, mean over runs.
    pub sim2_k5_curve: Vec<f64>,
    /// Runs whose probe found them following walls on their left, and on their right.
    pub left_followers: u32,
    pub right_followers: u32,
}

/// One measure of one configuration over its runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub subnodes: Subnodes,
    pub measure: Measure,
    /// One value per run, in run order.
    pub values: Vec<f64>,
    pub mean: f64,
    pub sd: f64,
    /// The 95 % percentile-bootstrap interval of the mean (2,000 resamples, a fixed seed).
    pub ci: (f64, f64),
}

/// The mechanism of one configuration in one segment of Simulation I, mean ± sd over runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MechanismCell {
    pub subnodes: Subnodes,
    pub arena: String,
    pub order: FaultOrder,
    pub mode: TestMode,
    /// Faulty sensors in the segment.
    pub faulty: usize,
    pub reward: MeanSd,
    pub faulty_reads: MeanSd,
    pub switched: MeanSd,
    pub touching: MeanSd,
}

impl ConfigSummary {
    /// The table column of Simulation I or II (empty for a custom test).
    pub fn rows(&self, scenario: &Scenario) -> &[MeanSd] {
        match scenario {
            Scenario::Sim1 => &self.sim1,
            Scenario::Sim2 => &self.sim2,
            Scenario::Custom { .. } => &[],
        }
    }
}

/// The whole experiment's numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExperimentSummary {
    pub preset: String,
    pub runs: u32,
    pub population: u32,
    pub generations: u32,
    pub steps: u32,
    pub arena: String,
    /// Best fitness of a constant-speed controller (441 pairs tried).
    pub open_loop: f64,
    pub open_loop_speeds: (i32, i32),
    pub configs: Vec<ConfigSummary>,
    /// The fault orders the report gives tables and claims for: `paper`, `matched`, then any
    /// asked for.
    pub orders: Vec<FaultOrder>,
    /// The unseen arenas of Simulation III, by name.
    pub unseen: Vec<String>,
    /// Every measure of every configuration, with its values per run (written to `cells.csv`,
    /// not to `results.json`).
    #[serde(skip_serializing, default)]
    pub cells: Vec<Cell>,
    /// (Written to `mechanism.csv` per run, not to `results.json`.)
    #[serde(skip_serializing, default)]
    pub mechanism: Vec<MechanismCell>,
}

impl ExperimentSummary {
    pub fn config(&self, subnodes: Subnodes) -> Option<&ConfigSummary> {
        self.configs.iter().find(|c| c.subnodes == subnodes)
    }

    /// The cell of `measure` for a configuration, if it was measured.
    pub fn cell(&self, subnodes: Subnodes, measure: &Measure) -> Option<&Cell> {
        self.cells
            .iter()
            .find(|c| c.subnodes == subnodes && &c.measure == measure)
    }

    /// Its values per run (empty if not measured).
    pub fn values(&self, subnodes: Subnodes, measure: &Measure) -> &[f64] {
        self.cell(subnodes, measure).map_or(&[], |c| &c.values)
    }

    /// Per run, the mean over the unseen arenas of a measure taken there (`arena` replaced).
    pub fn unseen_mean(&self, subnodes: Subnodes, measure: &Measure) -> Vec<f64> {
        let per_arena: Vec<&[f64]> = self
            .unseen
            .iter()
            .map(|a| {
                let mut m = measure.clone();
                m.arena = a.clone();
                self.values(subnodes, &m)
            })
            .collect();
        let runs = per_arena.iter().map(|v| v.len()).min().unwrap_or(0);
        (0..runs)
            .map(|r| per_arena.iter().map(|v| v[r]).sum::<f64>() / per_arena.len() as f64)
            .collect()
    }
}

fn rows_stats(results: &[&RunResult], pick: impl Fn(&RunResult) -> &[Row]) -> Vec<MeanSd> {
    let rows = pick(results[0]).len();
    (0..rows)
        .map(|i| MeanSd::of(results.iter().map(|r| pick(r)[i].mean_reward)))
        .collect()
}

/// The mean over runs of a per-step curve.
fn mean_curve(runs: &[&RunResult], curve: impl Fn(&RunResult) -> &[f64]) -> Vec<f64> {
    let steps = curve(runs[0]).len();
    (0..steps)
        .map(|s| runs.iter().map(|r| curve(r)[s]).sum::<f64>() / runs.len() as f64)
        .collect()
}

/// Means and spreads over runs, per configuration; `open_loop` is the best open-loop
/// controller's (fitness, (left, right) speeds). `results` and `studies` are sorted by
/// (configuration, run) alike.
pub(super) fn summarize(
    reproduction: &Reproduction,
    results: &[RunResult],
    studies: &[RunStudy],
    unseen: Vec<String>,
    (open_loop, open_loop_speeds): (f64, (i32, i32)),
) -> ExperimentSummary {
    let configs = reproduction
        .configurations
        .iter()
        .map(|&m| {
            let runs: Vec<&RunResult> =
                results.iter().filter(|r| r.trained.subnodes == m).collect();
            let generations = runs[0].trained.history.len();
            let best_per_generation = (0..generations)
                .map(|g| MeanSd::of(runs.iter().map(|r| r.trained.history[g].best)))
                .collect();
            ConfigSummary {
                subnodes: m,
                runs: runs.len() as u32,
                final_best: MeanSd::of(runs.iter().map(|r| r.trained.final_best())),
                best_per_generation,
                sim1: rows_stats(&runs, |r| r.rows("sim1")),
                sim2: rows_stats(&runs, |r| r.rows("sim2")),
                sim1_curve: mean_curve(&runs, |r| &r.trained.sim1_rewards),
                sim2_k5_curve: mean_curve(&runs, |r| &r.trained.sim2_k5_rewards),
                left_followers: studies
                    .iter()
                    .filter(|s| s.subnodes == m && s.side == crate::scenario::WallSide::Left)
                    .count() as u32,
                right_followers: studies
                    .iter()
                    .filter(|s| s.subnodes == m && s.side == crate::scenario::WallSide::Right)
                    .count() as u32,
            }
        })
        .collect();
    let cells = cells(reproduction, results, studies);
    let mechanism = mechanism(reproduction, studies);
    let config = &reproduction.config;
    ExperimentSummary {
        preset: reproduction.preset.name().to_string(),
        runs: reproduction.runs,
        population: config.evolution.population,
        generations: config.evolution.generations,
        steps: config.episode.steps,
        arena: config.task.arena.clone(),
        open_loop,
        open_loop_speeds,
        configs,
        orders: reproduction.report_orders(),
        unseen,
        cells,
        mechanism,
    }
}

/// Every measure per configuration, values in run order: the final best fitness from the
/// results, the rest from the studies.
fn cells(reproduction: &Reproduction, results: &[RunResult], studies: &[RunStudy]) -> Vec<Cell> {
    let mut out = Vec::new();
    for &m in &reproduction.configurations {
        let mut values: BTreeMap<Measure, Vec<f64>> = BTreeMap::new();
        values.insert(
            Measure::new(TRAINING, "train", FaultOrder::Paper, TestMode::Learning, 0),
            results
                .iter()
                .filter(|r| r.trained.subnodes == m)
                .map(|r| r.trained.final_best())
                .collect(),
        );
        for study in studies.iter().filter(|s| s.subnodes == m) {
            for (measure, v) in &study.measures {
                values.entry(measure.clone()).or_default().push(*v);
            }
        }
        for (measure, values) in values {
            let stats = MeanSd::of(values.iter().copied());
            let seed = derive(
                reproduction.config.run.seed,
                &[seeds::BOOTSTRAP, out.len() as u64],
            );
            let ci = gnprl_stats::bootstrap_mean_ci(&values, 2000, 0.95, seed)
                .unwrap_or((stats.mean, stats.mean));
            out.push(Cell {
                subnodes: m,
                measure,
                values,
                mean: stats.mean,
                sd: stats.sd,
                ci,
            });
        }
    }
    out
}

/// The mechanism per configuration, place, order, mode and segment, over runs (a share without
/// a denominator in a run is left out of that run's).
fn mechanism(reproduction: &Reproduction, studies: &[RunStudy]) -> Vec<MechanismCell> {
    type Key = (String, FaultOrder, TestMode, usize);
    let mut out = Vec::new();
    for &m in &reproduction.configurations {
        let mut groups: BTreeMap<Key, Vec<&crate::scenario::mechanism::Segment>> = BTreeMap::new();
        for study in studies.iter().filter(|s| s.subnodes == m) {
            for row in &study.mechanism {
                groups
                    .entry((row.arena.clone(), row.order, row.mode, row.segment.faulty))
                    .or_default()
                    .push(&row.segment);
            }
        }
        let finite = |v: Vec<f64>| MeanSd::of(v.into_iter().filter(|x| x.is_finite()));
        for ((arena, order, mode, faulty), segments) in groups {
            out.push(MechanismCell {
                subnodes: m,
                arena,
                order,
                mode,
                faulty,
                reward: finite(segments.iter().map(|s| s.reward).collect()),
                faulty_reads: finite(segments.iter().map(|s| s.faulty_reads).collect()),
                switched: finite(segments.iter().map(|s| s.switched).collect()),
                touching: finite(segments.iter().map(|s| s.touching).collect()),
            });
        }
    }
    out
}
