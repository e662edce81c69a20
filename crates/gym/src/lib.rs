//! # gnprl-gym — GNP-RL on Gymnasium's environments
//!
//! A task for the `gnp` crate over an environment's observation and action spaces, so that a
//! GNP-RL program can be evolved for CartPole-v1, MountainCar-v0, Acrobot-v1, Pendulum-v1 or
//! MountainCarContinuous-v0 (the native copies of `gnprl-envs`), with faults for any observation
//! feature and the paper's two test protocols on any environment.
//!
//! ## Where to start
//! * [`GymConfig::new`] — the defaults for an environment id; [`train()`] — one run into a
//!   directory (checkpoints, resume, progress, stop), returning its best program.
//! * [`play()`] — a program on given seeds ([`test_seeds`]: the seeds no training uses), with a
//!   [`FeatureSchedule`] of faults and a [`FaultMode`]; [`simulation_one`] and
//!   [`simulation_two`] — the paper's protocols over a feature order ([`usage_order`]: most read
//!   first).
//! * [`Layout::of`] — what the functions mean for an environment (the features' ranges, the
//!   action grid), and [`GymTask::new`] — the task itself, for [`gnp::run_episode`] and
//!   [`gnp::evolution::Run`].
//!
//! ## Brief overview
//! * `space`: [`Layout`], [`Feature`], [`Actions`] — judgment `k` is "observation[k] ≥ a" with
//!   `a` one of `thresholds` values over the feature's range (a bounded space's bounds, else the
//!   range seen in random rollouts); processing `d` sets action dimension `d` (a discrete
//!   action's value, or one of `action_grid` values over a `Box` dimension).
//! * `task`: [`GymTask`] — the paper's time units (judgment 1, processing 5, a step ends at 10
//!   or more), the action held from step to step, Sarsa on the environment's reward (optionally
//!   scaled), episodes ended by `terminated` and `truncated`, failed features.
//! * `faults`: [`FeatureSchedule`] (`100:2,200:0+3`), [`FaultMode`] (zero, freeze, noise),
//!   [`Protocol`] (Simulation I and II), [`FeatureOrder`].
//! * `config`: [`GymConfig`] (`config.toml`).
//! * `train`: [`train()`], one run, and [`train_on`], the one trainer every run goes through
//!   (its episodes played by an [`Episodes`]: the native task's copies, or a caller's pool).
//! * `run_dir`: a run directory's files ([`GenerationRow`], checkpoints, [`load_program`],
//!   [`config_beside`]).
//! * `play`: testing a trained program.
//! * `policy`: [`Policy`] — a program as a policy for another's loop (observation in, action
//!   out, reward back), the Python package's `Program.act`.
//! * `external`: [`train_external`] — a run whose environments the caller steps ([`EnvPool`]:
//!   Python's `gnprl.evolve` on any Gymnasium environment), the same trainer and files.
//! * `outside`: such an environment's spaces ([`ObservationSpace`], [`ActionSpace`],
//!   [`Declared`], [`check_declared`]) and [`Layout::external`].
//! * `sweep`: [`GymSweep`] — gym runs as a task of `gnprl-sweep` (`task = "gym"` in a spec).
//! * `bench`: [`bench_generation`], one generation's seconds.
//! * `diagnose`: [`diagnose`] — the ablation behind `docs/results/gym/diagnosis.md`
//!   (`gnprl gym diagnose`).
//!
//! ## Invariants
//! * The algorithm is `gnp`'s, untouched: the crate implements [`gnp::Task`] and calls
//!   `gnp::evolution::Run` and `gnp::run_episode`, the code path of the wall task; a program
//!   stepped from outside ([`Policy`], [`train_external`]) goes through `gnp::Stepper`, which is
//!   `run_episode`'s episode one step at a time.
//! * A run is a pure function of its configuration, and gives the same bytes on 1 or 2 threads:
//!   every random stream derives from the run's seed or an episode's seed.
//! * Every file is written atomically.

mod bench;
mod config;
mod diagnose;
mod error;
mod external;
mod faults;
mod outside;
mod play;
mod policy;
mod run_dir;
mod space;
mod sweep;
mod task;
mod train;

pub use bench::{GenerationBench, bench_generation};
pub use config::{Champion, GymConfig, Overrides, RunOptions, TaskOptions};
pub use diagnose::{
    DiagnosisRow, DiagnosisSize, diagnose, from_csv as diagnosis_from_csv,
    report as diagnosis_report, to_csv as diagnosis_csv, write_report as write_diagnosis,
};
pub use error::Error;
pub use external::{EnvPool, StepOutcome, claim_external, train_external};
pub use faults::{
    FaultMode, FaultedView, FeatureOrder, FeatureSchedule, FeatureSet, MAX_FEATURES, NoiseStream,
    Protocol,
};
pub use outside::{ActionSpace, Declared, ObservationSpace, check_declared};
pub use play::{
    CONFIRMATION_SEEDS, EpisodeResult, PlayOptions, TEST_SEEDS, TestMode, VALIDATION_SEEDS,
    VALIDATION_SPAN, confirmation_seeds, mean_sd, play, simulation_one, simulation_two, test_seeds,
    usage_order, validation_seeds,
};
pub use policy::{Policy, PolicyAction};
pub use run_dir::{GenerationRow, config_beside, held_out_records, load_program};
pub use space::{
    Actions, Feature, Layout, LayoutOptions, MAX_ACTION_DIMENSIONS, MAX_DISCRETE_VALUES, MAX_GRID,
    MAX_OBSERVATION_FEATURES, RangeMeter, RangeSource, is_unbounded, measure_ranges, short,
};
pub use sweep::{GymRow, GymSweep, GymSweepError, GymTest, GymTestKind, GymTrained};
pub use task::GymTask;
pub use train::{
    Episodes, GymSummary, PREDICTED_TEST_EPISODES, Progress, RUN_FALSE_PASS, TrainOptions, Trained,
    confirmation_level, layout_beside, lower_bound, task_of, train, train_on, write_graph,
};

/// The environments a run can name, with the return at which Gymnasium counts each solved
/// ([`solved_return`]).
pub fn environments() -> Vec<(&'static str, Option<f64>)> {
    gnprl_envs::IDS
        .iter()
        .map(|&id| (id, solved_return(id)))
        .collect()
}

/// The mean return at which Gymnasium's registry counts an environment solved
/// (`gymnasium.spec(id).reward_threshold`); Pendulum-v1 has none.
pub fn solved_return(id: &str) -> Option<f64> {
    gnprl_envs::spec(id).ok().and_then(|s| s.reward_threshold)
}

/// The purposes of this crate's random streams, beside `gnp::seed::purpose`.
pub mod purpose {
    /// The random actions that measure an unbounded feature's range.
    pub const RANGE_ROLLOUTS: u64 = 0x6a11;
    /// A `noise` fault's values, per episode.
    pub const NOISE: u64 = 0x0153;
    /// The executor's choices in a test episode, per episode seed.
    pub const TEST_CHOICES: u64 = 0x7e5c;
}
