//! The adaptability study beyond the paper's two tables, run on each finished run's trained
//! program (`best.json`): every test in each fault order and each test mode (the ablation),
//! Simulation III in arenas no training saw, and the mechanism of recovery per segment.
//!
//! Per run, in the training arena: Simulation I and II in all four fault orders with Sarsa on,
//! in the `paper` and `matched` orders also frozen and greedy, and a fault-free episode of the
//! training length in each mode. In each unseen arena (the built-in `square` and `maze` unless
//! one is the training arena, and generated rooms): the fault-free episode and Simulation I in
//! the `paper` and `matched` orders, in each mode. Simulation I episodes also give the mechanism
//! (`scenario::mechanism`) per segment.
//!
//! Invariants: a run's study is a pure function of (program, configuration, unseen arenas) — the
//! tests use the run's test seed, as the sweep's own tests do, so the `paper`-order learning rows
//! equal `result.json`'s; runs are studied in parallel and collected in order, so the thread
//! count changes nothing.

use crate::config::{ExperimentConfig, Subnodes};
use crate::error::{Error, Result};
use crate::faults::{FaultOrder, FaultSchedule};
use crate::scenario::mechanism::{Segment, segments};
use crate::scenario::{Scenario, TestMode, TestOptions, WallSide, run_scenario};
use crate::seeds;
use gnp::Program;
use gnp::seed::derive;
use khepera::Arena;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Where a measure was taken and how: the arena, the test, the fault order, the mode and the
/// table row.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Measure {
    /// `training` for the training arena, else the unseen arena's name.
    pub arena: String,
    /// `train` (final best fitness), `clean` (a fault-free episode), `sim1` or `sim2`.
    pub test: String,
    pub order: FaultOrder,
    pub mode: TestMode,
    /// The table row: faulty sensors for Simulation I and II, 0 otherwise.
    pub row: usize,
}

impl Measure {
    pub fn new(arena: &str, test: &str, order: FaultOrder, mode: TestMode, row: usize) -> Self {
        Measure {
            arena: arena.to_string(),
            test: test.to_string(),
            order,
            mode,
            row,
        }
    }

    /// A training-arena Simulation I or II row with Sarsa on (the paper's tables).
    pub fn table(test: &str, order: FaultOrder, row: usize) -> Self {
        Measure::new(TRAINING, test, order, TestMode::Learning, row)
    }
}

/// The training arena's name in measures.
pub const TRAINING: &str = "training";

/// One segment of a Simulation I episode, with where it was taken.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct MechanismRow {
    pub arena: String,
    pub order: FaultOrder,
    pub mode: TestMode,
    pub segment: Segment,
}

/// Everything the study measured on one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct RunStudy {
    pub subnodes: Subnodes,
    pub run: u32,
    /// The wall side the fault-free probe measured, and the steps each side won.
    pub side: WallSide,
    pub left_steps: u32,
    pub right_steps: u32,
    /// The sensors `matched` and `usage` failed for this program.
    pub matched: [usize; 5],
    pub usage: [usize; 5],
    pub measures: Vec<(Measure, f64)>,
    pub mechanism: Vec<MechanismRow>,
}

/// A trained run to study: its program and configuration.
pub(super) struct StudyInput {
    pub subnodes: Subnodes,
    pub run: u32,
    pub program: Program,
    pub config: ExperimentConfig,
}

/// The unseen arenas of Simulation III: the built-in `square` and `maze` (but the training
/// arena), then `generated` rooms seeded from the master seed, named `unseen-K`.
pub(super) fn unseen_arenas(
    training: &str,
    generated: u32,
    master_seed: u64,
) -> Result<Vec<Arena>> {
    let mut arenas: Vec<Arena> = ["square", "maze"]
        .into_iter()
        .filter(|&name| name != training)
        .map(crate::config::load_arena)
        .collect::<Result<_>>()?;
    for k in 0..generated {
        let seed = derive(master_seed, &[seeds::UNSEEN_ARENA, u64::from(k)]);
        let room =
            khepera::generate(seed, &khepera::GenerateOptions::default()).map_err(|source| {
                Error::Arena {
                    spec: format!("unseen-{k}"),
                    source,
                }
            })?;
        arenas.push(rename(&room, &format!("unseen-{k}")));
    }
    Ok(arenas)
}

/// `arena` under another name (a generated room is named after its seed).
fn rename(arena: &Arena, name: &str) -> Arena {
    Arena::new(
        name,
        arena.description(),
        arena.start(),
        arena.walls(),
        arena.obstacles(),
    )
    .expect("a valid arena stays valid under another name")
}

/// Studies every run, in parallel; the studies come back in the inputs' order.
pub(super) fn study(inputs: &[StudyInput], training: &Arena, unseen: &[Arena]) -> Vec<RunStudy> {
    inputs
        .par_iter()
        .map(|input| study_run(input, training, unseen))
        .collect()
}

/// The orders of the training arena's Sarsa-on tests, and of everything else.
const ALL_ORDERS: [FaultOrder; 4] = FaultOrder::ALL;
const MAIN_ORDERS: [FaultOrder; 2] = [FaultOrder::Paper, FaultOrder::Matched];

fn study_run(input: &StudyInput, training: &Arena, unseen: &[Arena]) -> RunStudy {
    let config = &input.config;
    let program = &input.program;
    let seed = derive(config.run.seed, &[seeds::TEST]);
    let mut measures = Vec::new();
    let mut mechanism = Vec::new();
    let clean = Scenario::custom(FaultSchedule::none(), Some(config.episode.steps))
        .expect("a fault-free episode of the training length is a valid test");
    let segment = config.test.sim1_segment;
    let sim1_bounds: Vec<u32> = (0..=6).map(|i| i * segment).collect();
    let mut probe = None;
    let places = std::iter::once((TRAINING, training)).chain(unseen.iter().map(|a| (a.name(), a)));
    for (place, arena) in places {
        for mode in TestMode::ALL {
            let options = |order| TestOptions { order, mode };
            let result = run_scenario(
                program,
                arena,
                config,
                &clean,
                &options(FaultOrder::Paper),
                seed,
            );
            measures.push((
                Measure::new(place, "clean", FaultOrder::Paper, mode, 0),
                result.rows[0].mean_reward,
            ));
            let orders: &[FaultOrder] = if place == TRAINING && mode == TestMode::Learning {
                &ALL_ORDERS
            } else {
                &MAIN_ORDERS
            };
            let tests: &[Scenario] = if place == TRAINING {
                &[Scenario::Sim1, Scenario::Sim2]
            } else {
                &[Scenario::Sim1]
            };
            for &order in orders {
                for scenario in tests {
                    let result =
                        run_scenario(program, arena, config, scenario, &options(order), seed);
                    if place == TRAINING && mode == TestMode::Learning && probe.is_none() {
                        probe = result.probe.clone();
                    }
                    for row in &result.rows {
                        measures.push((
                            Measure::new(place, scenario.name(), order, mode, row.faulty),
                            row.mean_reward,
                        ));
                    }
                    if *scenario == Scenario::Sim1 && MAIN_ORDERS.contains(&order) {
                        mechanism.extend(
                            segments(&result.episodes[0], &sim1_bounds).into_iter().map(
                                |segment| MechanismRow {
                                    arena: place.to_string(),
                                    order,
                                    mode,
                                    segment,
                                },
                            ),
                        );
                    }
                }
            }
        }
    }
    let probe = probe.expect("the training arena's matched tests ran a probe");
    RunStudy {
        subnodes: input.subnodes,
        run: input.run,
        side: probe.side,
        left_steps: probe.left_steps,
        right_steps: probe.right_steps,
        matched: probe.order(FaultOrder::Matched),
        usage: probe.order(FaultOrder::Usage),
        measures,
        mechanism,
    }
}
