//! # gnprl-sweep — parameter sweeps of training runs, for any task
//!
//! A sweep is a grid over configuration keys × runs per grid point, expanded once into a fixed,
//! numbered run list (`plan.json`) that any scheduler can spread: Slurm job arrays, Kubernetes
//! Indexed Jobs, GNU parallel, or one process. A run is trained, then tested by the plan's named
//! tests, whose rows it stores under their names (`result.json`). There is no cluster protocol:
//! runs are independent, and a run's directory is its only state.
//!
//! This crate knows nothing of any task: a task plugs in through [`Task`] (its configurations,
//! its tests, how to train and test one run, the numbers a merge tabulates), and a layer above
//! it may register [`Report`]s that plans ask for by name. The wall-following task of the gnprl
//! crate is one such task.
//!
//! ## Where to start
//! * [`SweepSpec`] — what the user writes (`SWEEP.toml`); [`SweepSpec::plan`] expands it for a
//!   task into a [`SweepPlan`], checking every grid point once.
//! * [`SweepPlan`] — the run list; [`SweepPlan::job`] is one run ([`Job`]), with its seed
//!   ([`run_seed`]) and directory.
//! * [`run_plan`] — works through a [`Selection`] of runs under claims ([`claim`]) that many
//!   workers share safely; [`execute`] runs one.
//! * [`status`] and [`merge`] — what every run's directory says; the merged `runs.csv`,
//!   `summary.csv`, `summary.md` and `plots/`.
//!
//! ## Layout of a sweep directory
//! * `sweep.toml` — the spec as given (for the record) and `plan.json` — the resolved plan: every
//!   grid point's full configuration, the tests, the master seed. Running reads only
//!   `plan.json`, so a cluster node needs neither the spec nor its base file.
//! * `runs/<point>/run<R>/` — one run: the task's files and `result.json`, written last (a run
//!   with `result.json` is finished and is skipped). While a worker works on a run it keeps
//!   `running.json` there ([`claim`]); a run that failed leaves `error.txt`.
//! * after [`merge`]: `runs.csv` (one row per finished run), `summary.csv` and `summary.md` (one
//!   row per grid point, mean and sd over its runs) and `plots/<metric>-vs-<axis>.{svg,png}`.
//!
//! ## Invariants
//! * Run `i` is a pure function of (plan, i): its seed derives from the master seed, its point's
//!   name and its run number ([`run_seed`]; a task that pairs its runs leaves out the name,
//!   [`Task::run_seed`]), never from `i`, so growing a grid keeps every finished run.
//! * Merged files depend only on the finished runs' `result.json`, never on which process,
//!   shard or thread count produced them.
//! * Every file is written atomically ([`gnprl_io::write_atomic`]); a worker writes only into a
//!   run whose claim it holds.

pub mod claim;
mod error;
mod expand;
mod merge;
mod plan;
mod plots;
mod run;
pub mod seed_toml;
mod select;
mod spec;
mod status;
mod task;

pub use claim::{DEFAULT_LEASE, Found, Holder};
pub use error::{Error, Invalid, UnknownName};
pub use expand::{KeyPathError, PlanError, flatten, set_key};
pub use merge::{Merged, merge};
pub use plan::{PLAN_FILE, SPEC_FILE};
pub use run::{Progress, RunOptions, RunReport, execute, run_plan};
pub use select::{Selection, ranges};
pub use spec::{Section, SweepSpec};
pub use status::{RunState, status};
pub use task::{
    Axis, Column, Control, Job, KeyError, KeyValue, Metric, Outcome, Point, Read, Report,
    RunResult, SweepPlan, Task, TestRows, run_seed,
};
