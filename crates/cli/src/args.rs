//! Flags shared by several commands and how they are layered over configuration files.
//!
//! Configuration is resolved in layers: the defaults (the paper's values, or a preset's), then a
//! `--config` TOML file (only the keys it names), then the flags. The result, not the file alone,
//! is validated before anything runs: a file may hold a value that only a flag makes valid.

use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use gnprl::{
    Error, ExperimentConfig, FaultOrder, FaultSchedule, Scenario, ScenarioResult, TestOptions,
    TestSetup,
};
use khepera::Pose;
use std::path::{Path, PathBuf};

/// Flags that override configuration keys.
#[derive(Args, Clone, Default)]
pub struct Overrides {
    /// TOML configuration file (every key optional; see `config.toml` in a training directory)
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Arena: a built-in name (default, square, maze) or the path of an arena file
    #[arg(long, value_name = "NAME|PATH")]
    pub arena: Option<String>,
    /// Seed of the run; in reproduce, the master seed each run's seed is derived from [default: 1]
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Generations [default: 500; reproduce: the preset's]
    #[arg(long, value_name = "G")]
    pub generations: Option<u32>,
    /// Population size N; the split stays 1 elite, 40% crossover, the rest mutation [default: 600; reproduce: the preset's]
    #[arg(long, value_name = "N")]
    pub population: Option<u32>,
    /// Steps per training episode T [default: 1000; reproduce: the preset's]
    #[arg(long, value_name = "T")]
    pub steps: Option<u32>,
}

impl Overrides {
    /// Lays the flags over `config`.
    pub fn apply(&self, config: &mut ExperimentConfig) {
        if let Some(a) = &self.arena {
            config.task.arena = a.clone();
        }
        if let Some(s) = self.seed {
            config.run.seed = s;
        }
        if let Some(g) = self.generations {
            config.evolution.generations = g;
        }
        if let Some(n) = self.population {
            config.set_population(n);
        }
        if let Some(t) = self.steps {
            config.episode.steps = t;
        }
    }
}

/// `base`, then the keys of `file`; not validated yet, because the flags override the file and
/// the caller validates what it ends with (see [`checked`]).
pub fn layered(base: &ExperimentConfig, file: Option<&Path>) -> Result<ExperimentConfig, Error> {
    match file {
        Some(path) => base.overlaid_with_file_unvalidated(path),
        None => Ok(base.clone()),
    }
}

/// The configuration validated, its error followed by where the values came from.
pub fn checked(config: ExperimentConfig, source: &str) -> Result<ExperimentConfig, Error> {
    config.validate().map_err(|e| Error::Layered {
        error: Box::new(e),
        origin: source.to_string(),
    })?;
    Ok(config)
}

/// What `test`, `trajectory`, `show` and `replay` run: an individual, a protocol and its
/// settings.
#[derive(Args)]
pub struct EpisodeArgs {
    /// The individual (best.json of a training run)
    #[arg(long, value_name = "FILE")]
    pub individual: PathBuf,
    /// The protocol: sim1 (one more fault every 1000 steps) or sim2 (k faults at step 501, k = 1..5; trajectory, show and replay draw k = 5) [default: sim1; show: none, the bare program]
    #[arg(
        long,
        conflicts_with = "faults",
        value_parser = PossibleValuesParser::new(["sim1", "sim2"]).try_map(|s| s.parse::<Scenario>())
    )]
    pub scenario: Option<Scenario>,
    /// A custom fault schedule instead, e.g. "1000:2,2000:5" or "500:2+5+6" (after STEP steps, SENSORS fail too)
    #[arg(long, value_name = "SCHEDULE")]
    pub faults: Option<String>,
    /// Episode length of a custom schedule [default: 1000 after the last fault]; every fault must fall inside it
    #[arg(long, value_name = "N", requires = "faults")]
    pub length: Option<u32>,
    /// The order in which sim1 and sim2 fail their five sensors: paper (2, 5, 6, 4, 7), mirror (3, 0, 7, 1, 6), matched (paper or mirror, by the wall side the program follows in a fault-free episode) or usage (the five sensors its judgments read most there)
    #[arg(
        long,
        value_name = "ORDER",
        default_value = "paper",
        conflicts_with = "faults",
        value_parser = PossibleValuesParser::new(["paper", "mirror", "matched", "usage"]).try_map(|s| s.parse::<FaultOrder>())
    )]
    pub fault_order: FaultOrder,
    /// Freeze the Q values (no Sarsa during the test)
    #[arg(long)]
    pub no_learning: bool,
    /// Configuration of the task and simulator [default: config.toml beside the individual, if any]
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Arena (overrides the configuration's)
    #[arg(long, value_name = "NAME|PATH")]
    pub arena: Option<String>,
    /// Seed of the test episodes
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
}

/// What [`EpisodeArgs::run`] loaded and ran.
pub struct Episode {
    pub program: gnp::Program,
    pub arena: khepera::Arena,
    /// The configuration the test ran with.
    pub config: ExperimentConfig,
    pub result: ScenarioResult,
}

impl Episode {
    /// `"3 subnodes"`, or `"adaptive subnodes"` when the configuration runs the program
    /// adaptively: the program's own count otherwise, since a configuration that is not the
    /// run's own (the default, a generic --config) may name another.
    pub fn subnodes_phrase(&self) -> String {
        let subnodes = self.config.program.subnodes;
        if subnodes.is_adaptive() {
            subnodes.phrase()
        } else {
            gnprl::Subnodes::Fixed(self.program.subnodes()).phrase()
        }
    }
}

impl EpisodeArgs {
    /// Whether the flags name a scenario (`--scenario` or `--faults`) rather than leave the
    /// default; `show` draws the bare program without one.
    pub fn names_a_scenario(&self) -> bool {
        self.scenario.is_some() || self.faults.is_some()
    }

    /// The scenario the flags name: `--faults` (with `--length`), else `--scenario`, else sim1.
    pub fn scenario(&self) -> Result<Scenario, Error> {
        let Some(text) = &self.faults else {
            return Ok(self.scenario.clone().unwrap_or(Scenario::Sim1));
        };
        let faults: FaultSchedule = text.parse().map_err(|e: gnprl::FaultsError| Error::Flag {
            flag: "--faults",
            value: format!("{text:?}"),
            expected: e.to_string(),
        })?;
        Scenario::custom(faults, self.length).map_err(|e| Error::Flag {
            flag: "--faults",
            value: match self.length {
                Some(n) => format!("{text:?} --length {n}"),
                None => format!("{text:?}"),
            },
            expected: e.to_string(),
        })
    }

    /// Loads the individual and its configuration ([`TestSetup::load`]) and runs the scenario.
    pub fn run(&self) -> anyhow::Result<Episode> {
        let scenario = self.scenario()?;
        let setup = TestSetup::load(
            &self.individual,
            self.config.as_deref(),
            self.arena.as_deref(),
        )?;
        let result = setup.run(&scenario, &self.options(), self.seed);
        Ok(Episode {
            program: setup.program,
            arena: setup.arena,
            config: setup.config,
            result,
        })
    }

    /// How the test runs: `--fault-order`, and Sarsa on unless `--no-learning`.
    pub fn options(&self) -> TestOptions {
        TestOptions {
            order: self.fault_order,
            ..TestOptions::learning(!self.no_learning)
        }
    }
}

/// `X,Y,THETA_DEG`: metres and degrees.
pub fn parse_pose(text: &str) -> Result<Pose, Error> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let bad = || Error::Flag {
        flag: "--pose",
        value: format!("{text:?}"),
        expected: "expected X,Y,THETA_DEG, three finite numbers (metres, degrees)".into(),
    };
    if parts.len() != 3 {
        return Err(bad());
    }
    let v: Vec<f64> = parts
        .iter()
        .map(|p| p.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    Ok(Pose::from_degrees(v[0], v[1], v[2]))
}
