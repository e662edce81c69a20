//! The experiment configuration: every parameter of a run in one TOML file, and the ways a
//! configuration is built: [`Preset`]s, [`Subnodes`], keys laid over it ([`keys`]), and the arena
//! it names.
//!
//! Sections `[program] [timing] [learning] [evolution] [episode]` are the algorithm's
//! ([`gnp::GnpConfig`]) and `[adaptive]` the automatic number of subnodes (docs/ADAPTIVE.md),
//! `[task]` the wall-following task's, `[sim]` the simulator's ([`khepera::SimConfig`]), `[test]`
//! Simulation I and II's sizes and `[run]` the run's own (seed, checkpoints). Missing keys take
//! the paper's defaults (docs/MODEL.md); unknown keys are errors.
//!
//! Invariant: an [`ExperimentConfig`] handed to a run has passed [`ExperimentConfig::validate`],
//! and [`ExperimentConfig::to_toml`] writes it back exactly.

mod keys;
mod preset;

pub use gnp::Subnodes;
pub use keys::{KeyError, KeyValue, PSEUDO_KEYS, flatten};
pub use preset::Preset;

use crate::error::{Error, Result};
use gnp::{
    ConfigError, EpisodeConfig, EvolutionConfig, GnpConfig, LearningConfig, ProgramConfig,
    TimingConfig,
};
use khepera::SimConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Everything a training run needs besides its output directory.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExperimentConfig {
    pub run: RunConfig,
    pub task: TaskConfig,
    pub program: ProgramConfig,
    pub timing: TimingConfig,
    pub learning: LearningConfig,
    pub evolution: EvolutionConfig,
    pub episode: EpisodeConfig,
    pub sim: SimConfig,
    pub test: TestConfig,
    pub adaptive: gnp::AdaptiveConfig,
}

/// The sizes of the testing protocols (docs/MODEL.md, "Tests"; paper §3.5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TestConfig {
    /// Simulation I: steps per segment; one more sensor fails after each (6 segments). Paper: 1000.
    pub sim1_segment: u32,
    /// Simulation II: steps per episode. Paper: 1000.
    pub sim2_steps: u32,
    /// Simulation II: the sensors fail after this many steps. Paper: 500.
    pub sim2_fault_at: u32,
}

impl Default for TestConfig {
    fn default() -> Self {
        TestConfig {
            sim1_segment: 1000,
            sim2_steps: 1000,
            sim2_fault_at: 500,
        }
    }
}

/// The run itself.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// Seed of the run; every random number derives from it. Default 1.
    #[serde(with = "gnprl_sweep::seed_toml")]
    pub seed: u64,
    /// Write a checkpoint every this many generations (and always after the last). Default 10.
    pub checkpoint_every: u32,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            seed: 1,
            checkpoint_every: 10,
        }
    }
}

/// The wall-following task (docs/MODEL.md, "The task").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskConfig {
    /// A built-in arena name (`default`, `square`, `maze`) or the path of an arena file.
    pub arena: String,
    /// Compute the reward's C from the true sensor values (default; docs/MODEL.md says why)
    /// rather than from the faulty values the program sees.
    pub reward_from_true_sensors: bool,
}

impl Default for TaskConfig {
    fn default() -> Self {
        TaskConfig {
            arena: "default".to_string(),
            reward_from_true_sensors: true,
        }
    }
}

impl ExperimentConfig {
    /// The algorithm's part.
    pub fn gnp(&self) -> GnpConfig {
        GnpConfig {
            program: self.program.clone(),
            timing: self.timing,
            learning: self.learning,
            evolution: self.evolution.clone(),
            episode: self.episode,
            adaptive: self.adaptive,
        }
    }

    /// Resizes the population keeping the paper's split: 1 elite, 40 % crossover, the rest
    /// mutation (the tournament shrinks with a population smaller than it).
    pub fn set_population(&mut self, population: u32) {
        let e = &mut self.evolution;
        e.population = population;
        e.elite = population.min(1);
        e.crossover = (u64::from(population) * 240 / 600) as u32;
        e.mutation = population - e.elite - e.crossover;
        e.tournament = e.tournament.min(population.max(1));
    }

    /// Checks every section; the error names the key and the value.
    pub fn validate(&self) -> Result<(), Error> {
        self.gnp().validate()?;
        self.sim.validate().map_err(Error::Sim)?;
        if self.evolution.generations == 0 {
            return Err(ConfigError::new("evolution.generations", 0, "expected at least 1").into());
        }
        if self.test.sim1_segment == 0 || self.test.sim1_segment > u32::MAX / 6 {
            return Err(ConfigError::new(
                "test.sim1_segment",
                self.test.sim1_segment,
                format!("expected 1..={}", u32::MAX / 6),
            )
            .into());
        }
        if self.test.sim2_fault_at == 0 || self.test.sim2_fault_at >= self.test.sim2_steps {
            return Err(ConfigError::new(
                "test.sim2_fault_at",
                self.test.sim2_fault_at,
                format!("expected 1..{} (test.sim2_steps)", self.test.sim2_steps),
            )
            .into());
        }
        if self.run.checkpoint_every == 0 {
            return Err(ConfigError::new("run.checkpoint_every", 0, "expected at least 1").into());
        }
        if self.task.arena.trim().is_empty() {
            return Err(
                ConfigError::new("task.arena", "\"\"", "expected an arena name or path").into(),
            );
        }
        Ok(())
    }

    /// Parses TOML text (`origin` names the file in errors) and validates it.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, Error> {
        let config = parse(text).map_err(|e| Error::Toml {
            path: origin.to_string(),
            message: e.message,
        })?;
        config.validate().map_err(|e| e.in_file(origin))?;
        Ok(config)
    }

    /// Reads and validates a configuration file.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let text = gnprl_io::read_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// This configuration with the keys of `overlay` (a partial configuration, table by table)
    /// in place of its own, validated; `origin` names the overlay in errors.
    pub fn overlaid(&self, overlay: toml::Table, origin: &str) -> Result<Self, Error> {
        let config = self.merged(overlay, origin)?;
        config.validate().map_err(|e| e.in_file(origin))?;
        Ok(config)
    }

    /// [`overlaid`](Self::overlaid) without the validation, for a caller that changes the
    /// result further (command-line flags) and validates what it ends with: a file may set a
    /// value that is only valid together with a flag.
    fn merged(&self, overlay: toml::Table, origin: &str) -> Result<Self, Error> {
        self.with_keys(&keys::flatten(&overlay))
            .map_err(|e| Error::Toml {
                path: origin.to_string(),
                message: e.to_string(),
            })
    }

    /// This configuration with the keys of the TOML file at `path` in place of its own,
    /// validated.
    pub fn overlaid_with_file(&self, path: &Path) -> Result<Self, Error> {
        let config = self.overlaid_with_file_unvalidated(path)?;
        config
            .validate()
            .map_err(|e| e.in_file(&path.display().to_string()))?;
        Ok(config)
    }

    /// This configuration with the keys of the TOML file at `path` in place of its own, not yet
    /// validated: the caller validates once it has applied its own changes (the flags, which
    /// override the file).
    pub fn overlaid_with_file_unvalidated(&self, path: &Path) -> Result<Self, Error> {
        let text = gnprl_io::read_text(path)?;
        let shown = path.display().to_string();
        // Read the file on its own first, so that syntax errors and unknown keys point at its
        // lines rather than at the merged text.
        parse(&text).map_err(|e| Error::Toml {
            path: shown.clone(),
            message: e.message,
        })?;
        let mut overlay: toml::Table = toml::from_str(&text).map_err(|e| Error::Toml {
            path: shown.clone(),
            message: e.to_string(),
        })?;
        upgrade_legacy(&mut overlay).map_err(|e| Error::Toml {
            path: shown.clone(),
            message: e.message,
        })?;
        self.merged(overlay, &shown)
    }

    /// Whether `text` (a `config.toml` written by this or an earlier version) describes this same
    /// configuration. Compared as values, not as text, so that a key added later with its
    /// default does not make an old run look different.
    pub fn same_as_toml(&self, text: &str) -> bool {
        parse(text).is_ok_and(|other| &other == self)
    }

    /// The fully resolved configuration as TOML (what `config.toml` holds).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("an experiment configuration always serialises")
    }
}

/// Reads a configuration's TOML text, in this version's form or an earlier one's
/// ([`upgrade_legacy`]); the error is the TOML reader's message for the text as given.
pub(crate) fn parse(text: &str) -> std::result::Result<ExperimentConfig, gnprl_sweep::Invalid> {
    let error = match toml::from_str::<ExperimentConfig>(text) {
        Ok(config) => return Ok(config),
        Err(e) => e.to_string(),
    };
    let Ok(mut table) = toml::from_str::<toml::Table>(text) else {
        return Err(error.into());
    };
    if !upgrade_legacy(&mut table)? {
        return Err(error.into());
    }
    toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| e.message().into())
}

/// Rewrites the form earlier versions wrote into this version's: they marked an adaptive program
/// with `[adaptive] enabled = true` beside `program.subnodes = 4`, where this version writes
/// `program.subnodes = "adaptive"`. `enabled = false` (their default) is dropped. Returns
/// whether anything changed; an `enabled = true` beside another number of subnodes is an error
/// naming both keys.
fn upgrade_legacy(table: &mut toml::Table) -> std::result::Result<bool, gnprl_sweep::Invalid> {
    let Some(toml::Value::Table(adaptive)) = table.get_mut("adaptive") else {
        return Ok(false);
    };
    let Some(enabled) = adaptive.remove("enabled") else {
        return Ok(false);
    };
    match enabled {
        toml::Value::Boolean(false) => Ok(true),
        toml::Value::Boolean(true) => {
            let program = table
                .entry("program")
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            let toml::Value::Table(program) = program else {
                return Err("program: expected a table".into());
            };
            let per_node = i64::from(Subnodes::ADAPTIVE_PER_NODE);
            match program.get("subnodes") {
                None => {}
                Some(toml::Value::Integer(m)) if *m == per_node => {}
                Some(toml::Value::String(s)) if s == "adaptive" => {}
                Some(other) => {
                    return Err(format!(
                        "adaptive.enabled = true with program.subnodes = {other}: an adaptive program has {per_node} subnodes per node; write program.subnodes = \"adaptive\" (adaptive.enabled is gone)"
                    ).into());
                }
            }
            program.insert("subnodes".into(), toml::Value::String("adaptive".into()));
            Ok(true)
        }
        other => Err(format!(
            "adaptive.enabled = {other}: expected true or false (better: program.subnodes = \"adaptive\" for an adaptive program, adaptive.enabled is gone)"
        ).into()),
    }
}

/// Resolves an arena name or path into a [`khepera::Arena`], with the spec in the error.
pub fn load_arena(spec: &str) -> Result<khepera::Arena> {
    khepera::Arena::by_name_or_path(spec).map_err(|source| Error::Arena {
        spec: spec.to_string(),
        source,
    })
}

impl ExperimentConfig {
    /// Checks that the configuration's arena loads; a relative path becomes absolute (relative to
    /// `base`), so that a `config.toml` written with it names the same file from any directory.
    /// Returns the loaded arena.
    pub fn resolve_arena(&mut self, base: &Path) -> Result<khepera::Arena> {
        let spec = self.task.arena.clone();
        if khepera::Arena::builtin(&spec).is_none() {
            let path = base.join(&spec);
            let absolute = std::fs::canonicalize(&path).map_err(|e| Error::Arena {
                spec: spec.clone(),
                source: match e.kind() {
                    std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory => {
                        khepera::ArenaError::NotFound { spec: spec.clone() }
                    }
                    _ => khepera::ArenaError::Io { path, source: e },
                },
            })?;
            self.task.arena = absolute.display().to_string();
        }
        load_arena(&self.task.arena)
    }
}
