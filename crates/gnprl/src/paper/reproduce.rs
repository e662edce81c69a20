//! The paper's experiment in one call: SGNP and GNP-RL with 2..=5 subnodes, and beyond the paper
//! GNP-RL with an adaptive number of subnodes, R runs each, trained and then tested in Simulation
//! I and II; tables, figures and a claim-by-claim report.
//!
//! A [`Reproduction`] resolves into one sweep plan ([`Reproduction::plan`]), planned and checked
//! once, with errors that name the user's flags; [`reproduce`](super::reproduce) runs it on the machinery of
//! [`crate::sweep`], so the output directory is a sweep directory (`gnprl sweep status|merge`
//! work on it, and `gnprl sweep run --shard` can spread it over machines):
//! * `plan.json`, `sweep.toml`, `config.toml` (the base configuration);
//! * `runs/subnodes={M}/run{R}/` — one training run (see [`crate::train`]) plus `result.json`,
//!   written last: a run with `result.json` is finished and is skipped when the experiment is
//!   rerun; a run without it resumes from its checkpoint, and a run whose training finished
//!   (its committed form) is only tested;
//! * the sweep's `runs.csv`, `summary.csv`, `summary.md`, `plots/`, and the paper's `table3.md`,
//!   `table4.md`, `report.md`, `results.json`, `fig8|fig9|fig10.{svg,png,csv}`;
//! * `timing.json` — wall-clock seconds (kept out of every other file, so that results are
//!   byte-identical across machines and thread counts).
//!
//! Invariant: the results are a pure function of (configuration, preset, runs); a run's seed is
//! derived from the master seed, its configuration's directory name and the run index.

use crate::config::{ExperimentConfig, Preset, Subnodes};
use crate::error::{Error, Result};
use crate::faults::FaultOrder;
use crate::sweep::{PlanError, SweepPlan, SweepSpec, WallSweep, WallTests};
use std::path::Path;

/// A configuration as a grid value: `3` or `"adaptive"`.
fn subnodes_value(s: Subnodes) -> toml::Value {
    toml::Value::try_from(s).expect("a Subnodes serialises")
}

/// What to run: the preset, the base configuration (the preset's, with `--config` and the
/// flags laid over it), runs per configuration and the configurations.
#[derive(Clone, Debug)]
pub struct Reproduction {
    pub preset: Preset,
    /// The base configuration; each configuration sets its own subnodes over it.
    pub config: ExperimentConfig,
    pub runs: u32,
    /// The configurations, in the order of the tables (default: the paper's five and the
    /// adaptive one).
    pub configurations: Vec<Subnodes>,
    /// Fault orders to report beside `paper` and `matched` (`--fault-order`); all four are in
    /// the study's CSV whatever this holds.
    pub extra_orders: Vec<FaultOrder>,
}

/// A [`Reproduction`] planned and checked: the sweep it runs.
#[derive(Clone, Debug)]
pub struct Planned {
    pub reproduction: Reproduction,
    pub sweep: SweepPlan,
    pub(crate) spec: SweepSpec,
}

impl Reproduction {
    pub fn new(preset: Preset) -> Reproduction {
        Reproduction {
            preset,
            config: preset.config(),
            runs: preset.runs(),
            configurations: Subnodes::paper_and_adaptive(),
            extra_orders: Vec::new(),
        }
    }

    /// The orders the report gives tables and claims for: `paper`, `matched`, then the extra
    /// ones, each once.
    pub fn report_orders(&self) -> Vec<FaultOrder> {
        let mut orders = vec![FaultOrder::Paper, FaultOrder::Matched];
        for &o in &self.extra_orders {
            if !orders.contains(&o) {
                orders.push(o);
            }
        }
        orders
    }

    /// Generated rooms in Simulation III: 5 at the paper's size, 2 at the quick, 1 at the tiny.
    pub fn unseen_rooms(&self) -> u32 {
        match self.preset {
            Preset::Paper => 5,
            Preset::Quick => 2,
            Preset::Tiny => 1,
        }
    }

    /// The experiment as a sweep: `subnodes` over the configurations, Simulation I and II, and
    /// the paper's report.
    pub fn sweep_spec(&self) -> SweepSpec {
        let mut grid = toml::Table::new();
        grid.insert(
            "subnodes".into(),
            toml::Value::Array(
                self.configurations
                    .iter()
                    .map(|&s| subnodes_value(s))
                    .collect(),
            ),
        );
        SweepSpec {
            name: format!("paper reproduction ({} preset)", self.preset.name()),
            preset: Some(self.preset.name().into()),
            base: None,
            seed: self.config.run.seed,
            runs: self.runs,
            task: None,
            section: WallTests {
                fault_orders: self
                    .report_orders()
                    .iter()
                    .map(|o| o.name().to_string())
                    .collect(),
                ..WallTests::default()
            }
            .section(),
            set: toml::Table::new(),
            grid,
            report: Some("paper".into()),
        }
    }

    /// Plans the experiment once, checking every configuration; an error names what the user
    /// set (a flag, or a key of `--config`), not the sweep that runs it.
    pub fn plan(&self) -> Result<Planned> {
        if self.configurations.is_empty() {
            return Err(Error::Flag {
                flag: "--subnodes",
                value: "\"\"".into(),
                expected: "no configurations to run; give at least one".into(),
            });
        }
        let spec = self.sweep_spec();
        let sweep = spec
            .plan(&super::sweep_task(), &self.config, Path::new("."))
            .map_err(|e| self.in_flags_terms(e))?;
        Ok(Planned {
            reproduction: self.clone(),
            sweep,
            spec,
        })
    }

    fn in_flags_terms(&self, e: PlanError<Error>) -> Error {
        match e {
            PlanError::NoRuns => Error::Flag {
                flag: "--runs",
                value: self.runs.to_string(),
                expected: "expected at least 1".into(),
            },
            PlanError::DuplicateValue { label, .. } => Error::DuplicateConfiguration {
                configuration: label
                    .parse::<Subnodes>()
                    .map_or(label, Subnodes::column_name),
            },
            PlanError::InvalidPoint { point, message, .. } => Error::Configuration {
                configuration: self.configurations[point].column_name(),
                message,
            },
            PlanError::Resolve { source, .. } => *source,
            other => other.into(),
        }
    }

    /// The reproduction a `report = "paper"` sweep plan describes (the base configuration is
    /// run 0's, with the master seed).
    pub fn from_sweep_plan(task: &WallSweep, plan: &SweepPlan, dir: &Path) -> Result<Reproduction> {
        let preset = plan
            .preset
            .as_deref()
            .and_then(Preset::parse)
            .ok_or_else(|| Error::InFile {
                path: dir.join(gnprl_sweep::PLAN_FILE).display().to_string(),
                message: "the paper report needs a preset".into(),
            })?;
        let mut config = plan.job(task, dir, 0)?.config;
        config.run.seed = plan.seed;
        let mut extra_orders = Vec::new();
        for test in &plan.tests {
            if !matches!(test.order, FaultOrder::Paper | FaultOrder::Matched)
                && !extra_orders.contains(&test.order)
            {
                extra_orders.push(test.order);
            }
        }
        Ok(Reproduction {
            preset,
            config,
            runs: plan.runs_per_point,
            configurations: plan.axes[0]
                .labels
                .iter()
                .map(|l| {
                    l.parse::<Subnodes>().map_err(|e| Error::InFile {
                        path: dir.join(gnprl_sweep::PLAN_FILE).display().to_string(),
                        message: format!("axis subnodes: {e}"),
                    })
                })
                .collect::<Result<_>>()?,
            extra_orders,
        })
    }
}
