//! Parameter sweeps: a grid over configuration keys × runs per grid point, expanded into a stable,
//! ordered run list that an existing scheduler spreads (Slurm job arrays, Kubernetes Indexed Jobs,
//! GNU parallel). There is no cluster protocol: runs are independent, and a run's directory is
//! its only state.
//!
//! Layout of a sweep directory:
//! * `sweep.toml` — the spec as given (for the record) and `plan.json` — the resolved plan: every
//!   grid point's full configuration, the tests, the master seed. `run` reads only `plan.json`, so
//!   a cluster node needs neither the spec nor its base file.
//! * `runs/<point>/run<R>/` — one run: the training files of [`crate::train`], `rewards.csv`, and
//!   `result.json`, written last (a run with `result.json` is finished and is skipped). While a
//!   process works on a run it keeps `running.json` there; a run that failed leaves `error.txt`.
//! * after `merge`: `runs.csv` (one row per finished run), `summary.csv` and `summary.md` (one row
//!   per grid point, mean and sd over its runs) and `plots/<metric>-vs-<axis>.{svg,png}`. A spec
//!   with `report = "paper"` gets the paper's tables, figures and claims too, from the layer
//!   above ([`crate::paper::merge`]).
//!
//! The seams, one file each: [`spec`] (what the user writes), [`plan`] (the run list, planned and
//! checked once), [`select`] (a process's share), [`claim`] (who works on a run), [`run`]
//! (training and testing runs), [`status`], [`merge`] and [`plots`].
//!
//! Invariants: run `i` is a pure function of (plan, i); merged files depend only on the finished
//! runs' `result.json`, never on which process, shard or thread count produced them.

pub mod claim;
pub mod expand;
pub mod merge;
pub mod plan;
pub mod plots;
pub mod run;
pub mod select;
pub mod spec;
pub mod status;
pub mod upgrade;

pub use claim::{DEFAULT_LEASE, Found, Holder};
pub use expand::PlanError;
pub use merge::{Merged, MetricTable, merge};
pub use plan::{Axis, Job, PLAN_FILE, Point, SPEC_FILE, SweepPlan, Test};
pub use run::{CustomRows, Progress, RunOptions, RunReport, RunResult, execute, run, run_plan};
pub use select::{Selection, ranges};
pub use spec::{CustomTest, SweepSpec};
pub use status::{RunState, status};
pub use upgrade::{Upgraded, upgrade};
