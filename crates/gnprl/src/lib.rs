//! # gnprl — GNP-RL wall following and the paper's experiments
//!
//! Joins the algorithm ([`gnp`]) and the simulator ([`khepera`]) into the wall-following task of
//! Mabu et al., and runs the paper's method as library functions that the `gnprl` binary
//! (crates/cli), the Python package (python/) and the tests call alike. What the code
//! implements, and every decision where the paper is silent, is written down in docs/MODEL.md.
//!
//! ## Where to start
//! Everything a caller needs is re-exported here; the modules are private.
//! * **The paper's experiment:** [`Reproduction::new`] with a [`Preset`], then
//!   [`Reproduction::plan`] and [`reproduce`]: tables, figures, claims and a report.
//! * **One training run:** an [`ExperimentConfig`] (every parameter, one TOML file; the kind of
//!   program is its [`Subnodes`]), [`load_arena`], then [`train`].
//! * **Testing a trained program:** [`TestSetup::load`] and [`TestSetup::run`], or
//!   [`run_scenario`] with a [`Scenario`] (Simulation I, II or a [`FaultSchedule`]) and
//!   [`TestOptions`] (the [`FaultOrder`], Sarsa on or frozen).
//! * **Sweeps:** [`sweep_task`] — the wall task ([`WallSweep`]) with the paper's report
//!   registered — plans a [`SweepSpec`], runs a [`Selection`] of its runs, and merges them; the
//!   machinery is the `gnprl_sweep` crate's.
//! * **Pictures and pages:** [`trajectory`], [`write_replay`] (the replay page), [`write_graph`]
//!   (a program's graph with a test's counts).
//! * **The task itself:** [`WallTask`] (judgments on IR sensors, wheel-speed processing),
//!   [`reward`] (Eq. 1), [`wall_library`].
//!
//! ## Layers
//! From the top; a module uses only the layers below it (a test reads the `use crate::` lines
//! and keeps it so):
//! 1. `paper` — the paper's experiment over a sweep: the reproduction, its tables, figures,
//!    claims and report.
//! 2. `sweep` — the wall task as a `gnprl_sweep::Task`.
//! 3. `bench`, `trajectory`, `replay` and `graph` — speed figures; the picture of a test
//!    episode; the page that plays one; the program's graph with a test's counts.
//! 4. `train` and `scenario` — one training run with checkpoints; the tests of a trained program.
//! 5. `wall` — the task: judgments, processing, the reward, the open-loop baseline.
//! 6. `faults` — fault schedules and the orders in which sensors fail.
//! 7. `config` — every parameter in one TOML file, presets, keys laid over a configuration.
//! 8. `error` and `seeds` — the error every layer returns; the purposes of the random streams.
//!
//! ## Invariants
//! * A run is a pure function of (configuration, seed): results do not depend on thread count.
//! * Every file is written atomically ([`gnprl_io::write_atomic`]).
//! * Errors name the file, key or value at fault ([`Error`]).
#![warn(unreachable_pub)]

mod bench;
mod config;
mod error;
mod faults;
mod graph;
mod paper;
mod replay;
mod scenario;
mod seeds;
mod sweep;
mod train;
mod trajectory;
mod wall;

// Configuration.
pub use config::{
    ExperimentConfig, KeyError, KeyValue, PSEUDO_KEYS, Preset, RunConfig, Subnodes, TaskConfig,
    TestConfig, flatten as flatten_keys, load_arena,
};
pub use error::{Error, Result};
pub use gnprl_sweep::Error as SweepError;

// The task.
pub use faults::{FaultOrder, FaultSchedule, FaultsError, MIRROR, PAPER_FAULT_ORDER};
pub use wall::{
    SET_LEFT_WHEEL, SET_RIGHT_WHEEL, StepTrace, Traced, WallLabels, WallTask, best_open_loop,
    library as wall_library, load_individual, near_a_wall, open_loop_fitness, reward, speed_term,
};

// Training and testing.
pub use scenario::{
    EpisodeRecord, Probe, Row, STEPS_AFTER_LAST_FAULT, Scenario, ScenarioError, ScenarioResult,
    Segment, TestMode, TestOptions, TestSetup, Visit, WallSide, faulty_label, probe, rewards_csv,
    run_scenario, run_test_episode, segments, test_config,
};
pub use train::{
    CHECKPOINT_FORMAT, CHECKPOINT_VERSION, Checkpoint, GenerationRow, Progress as TrainProgress,
    TrainOptions, TrainOutcome, TrainSummary, generations_csv, train,
};

// Pictures, pages and speed.
pub use bench::{Figure, all as bench_all};
pub use graph::{Phase, Usage, check_graph_path, episode_usage, graph_dot, phases, write_graph};
pub use replay::{
    ReplayData, check_replay_path, pose_text, program_graph_svg, replay_html, replay_of,
    shown_episode, test_subtitle, write_replay, write_run_replay,
};
pub use trajectory::{floor_plan, placement, svg_and_png, trajectory};

// Sweeps.
pub use sweep::{
    CLAIM_FILE, CustomTest, DEFAULT_LEASE, Found, Holder, Job, Merged, PlanError,
    Progress as SweepProgress, RunOptions, RunReport, RunResult, RunState, Selection, SweepPlan,
    SweepSpec, Test, Upgraded, WallRun, WallSweep, WallTests, ranges, upgrade,
};

// The paper's experiment.
pub use paper::{
    Cell, CellTest, CellVerdict, Claim, ClaimTest, ConfigSummary, ExperimentSummary, Measure,
    Pairwise, PaperReport, Planned, ReproduceOptions, Reproduction, TRAINING, Verdict, claims,
    command_line, family_line, merge as merge_paper, moving_average, reproduce, sweep_task,
};
