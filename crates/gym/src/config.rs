//! [`GymConfig`]: one training run on a Gymnasium environment, as `config.toml` holds it: the
//! environment, the run's seed, how the task maps the spaces ([`TaskOptions`]), how the run
//! stops and saves ([`RunOptions`]) and the algorithm's own configuration under `[gnp.*]`.
//!
//! Invariants: unknown keys are refused (`deny_unknown_fields`); [`GymConfig::validate`] names the
//! key and the value of the first problem; `to_toml` followed by `from_toml` gives the same
//! configuration back.

use crate::error::Error;
use crate::space::LayoutOptions;
use gnp::{GnpConfig, Subnodes};
use serde::{Deserialize, Serialize};

/// How the task maps an environment's spaces (docs/MODEL.md, "Gymnasium environments").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskOptions {
    /// Thresholds per bounded observation feature: judgment parameters `0..thresholds`. 1024,
    /// as the Khepera's sensors.
    pub thresholds: u32,
    /// Values per dimension of a `Box` action, evenly from its low to its high bound. 21, as
    /// the wheels' −10..10.
    pub action_grid: u32,
    /// Random-action episodes that measure the range of a feature the space leaves unbounded.
    pub range_rollouts: u32,
    /// Sarsa learns from the environment's reward times this (the fitness is the plain return).
    pub reward_scale: f64,
}

impl Default for TaskOptions {
    fn default() -> Self {
        let layout = LayoutOptions::default();
        TaskOptions {
            thresholds: layout.thresholds,
            action_grid: layout.action_grid,
            range_rollouts: layout.range_rollouts,
            reward_scale: 1.0,
        }
    }
}

impl TaskOptions {
    pub fn layout(&self) -> LayoutOptions {
        LayoutOptions {
            thresholds: self.thresholds,
            action_grid: self.action_grid,
            range_rollouts: self.range_rollouts,
        }
    }
}

/// How a run stops and saves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunOptions {
    /// Write `checkpoint.json` every this many generations (and after the last).
    pub checkpoint_every: u32,
    /// Stop as soon as a generation's best program averages at least this return over the
    /// validation episodes (`None`: train every generation).
    pub stop_at: Option<f64>,
    /// Episodes of the validation (seeds [`crate::VALIDATION_SEEDS`]), when `stop_at` is set
    /// or the champion is chosen on validation.
    pub validation_episodes: u32,
    /// Which program the run keeps as `best.json` (default `last-best`, as runs before the key
    /// existed; written only when it is `validated`).
    #[serde(skip_serializing_if = "Champion::is_last_best")]
    pub champion: Champion,
    /// Episodes of the confirmation (0: none): a program whose validation mean reaches
    /// `stop_at` is played on this many further episodes, seeds new for each confirmation
    /// and disjoint from training, validation and test ([`crate::confirmation_seeds`]), and the
    /// run stops only if their one-sided lower prediction bound on a 100-episode test's mean
    /// (at levels that sum to 1 % over a run) reaches `stop_at` too
    /// ([`crate::train::lower_bound`]; written only when set).
    #[serde(skip_serializing_if = "is_zero")]
    pub confirmation_episodes: u32,
}

fn is_zero(value: &u32) -> bool {
    *value == 0
}

/// Which program a run keeps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Champion {
    /// The last evaluated generation's best (by training fitness).
    #[default]
    LastBest,
    /// Of the generations' best programs, the one whose validation mean is highest (the first
    /// of equals), or the confirmed one when the run stopped on a confirmation.
    Validated,
}

impl Champion {
    fn is_last_best(&self) -> bool {
        *self == Champion::LastBest
    }
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            checkpoint_every: 10,
            stop_at: None,
            validation_episodes: 100,
            champion: Champion::LastBest,
            confirmation_episodes: 0,
        }
    }
}

impl RunOptions {
    /// Whether each generation's best is played on the validation episodes.
    pub fn validates(&self) -> bool {
        self.stop_at.is_some() || self.champion == Champion::Validated
    }
}

/// One training run on a Gymnasium environment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GymConfig {
    /// A native environment's id (`gnprl gym list`).
    pub env: String,
    /// The run's seed (quoted above `i64::MAX`, where TOML's integers stop).
    #[serde(with = "gnprl_sweep::seed_toml")]
    pub seed: u64,
    #[serde(default)]
    pub task: TaskOptions,
    #[serde(default)]
    pub run: RunOptions,
    #[serde(default)]
    pub gnp: GnpConfig,
    /// The environment runs outside this crate (Python's `gnprl.evolve` on any Gymnasium
    /// environment): `env` names it without being one of the native ids, and the run's
    /// `layout.json` says what its functions mean. Written only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub external: bool,
}

impl GymConfig {
    /// The defaults for `env`: the paper's algorithm (Table 2) with `subnodes` subnodes, but
    /// 300 individuals (the paper's shares: 1 elite, 120 crossover, 179 mutation offspring) and
    /// 3 episodes per evaluation whose seeds the generation shares, ε = 0, the 5 fittest of a
    /// generation re-scored on 10 more episodes, episodes as long as the environment's time
    /// limit, at most 1000 generations, the champion chosen on 100 validation episodes and the
    /// run stopped once a generation's best reaches the environment's solved return there and
    /// on a 500-episode confirmation's lower bound (where it has one). docs/MODEL.md
    /// ("Gymnasium environments") says why.
    pub fn new(env: &str, subnodes: Subnodes) -> Result<GymConfig, Error> {
        let max_steps = gnprl_envs::spec(env)
            .map_err(Error::from)?
            .max_episode_steps;
        Ok(GymConfig::defaults(
            env,
            subnodes,
            max_steps,
            crate::solved_return(env),
        ))
    }

    /// The defaults for any environment, from the two constants of it they depend on: its
    /// episode limit and the return it counts as solved (the stop target).
    fn defaults(env: &str, subnodes: Subnodes, max_steps: u32, solved: Option<f64>) -> GymConfig {
        let mut gnp = GnpConfig::default();
        gnp.program.subnodes = subnodes;
        gnp.episode.steps = max_steps;
        gnp.episode.episodes = 3;
        gnp.episode.shared_seeds = true;
        gnp.evolution.generations = 1000;
        gnp.episode.rescore_top = 5;
        gnp.episode.rescore_episodes = 10;
        // No exploration in training: docs/MODEL.md ("Gymnasium environments") and
        // docs/results/gym/diagnosis.md say why.
        gnp.learning.epsilon = 0.0;
        let mut config = GymConfig {
            env: env.to_string(),
            seed: 1,
            task: TaskOptions::default(),
            run: RunOptions {
                stop_at: solved,
                champion: Champion::Validated,
                confirmation_episodes: 500,
                ..RunOptions::default()
            },
            gnp,
            external: false,
        };
        config.set_population(300);
        config
    }

    /// The defaults of [`GymConfig::new`] for an environment outside this crate named `env`,
    /// whose episodes last at most `max_steps` steps and which counts `solved` as solved.
    pub fn external(
        env: &str,
        subnodes: Subnodes,
        max_steps: u32,
        solved: Option<f64>,
    ) -> GymConfig {
        let mut config = GymConfig::defaults(env, subnodes, max_steps, solved);
        // The same trainer as a native run's (crate::external): the same re-scoring,
        // confirmation and validated champion.
        config.external = true;
        config
    }

    /// Checks every value; the first problem names its key and value.
    pub fn validate(&self) -> Result<(), Error> {
        if !self.external {
            gnprl_envs::spec(&self.env).map_err(Error::from)?;
        } else if self.env.is_empty() {
            return Err(Error::Option {
                key: "env",
                value: "\"\"".into(),
                expected: "a name for the environment",
            });
        }
        self.gnp.validate().map_err(Error::Config)?;
        let t = &self.task;
        let option = |key: &'static str, value: String, expected: &'static str| Error::Option {
            key,
            value,
            expected,
        };
        if t.thresholds < 2 || t.thresholds > 1 << 20 {
            return Err(option(
                "task.thresholds",
                t.thresholds.to_string(),
                "2..=1048576",
            ));
        }
        if t.action_grid < 2 || t.action_grid > 1 << 20 {
            return Err(option(
                "task.action_grid",
                t.action_grid.to_string(),
                "2..=1048576",
            ));
        }
        if t.range_rollouts == 0 {
            return Err(option("task.range_rollouts", "0".into(), "at least 1"));
        }
        if !(t.reward_scale.is_finite() && t.reward_scale > 0.0) {
            return Err(option(
                "task.reward_scale",
                t.reward_scale.to_string(),
                "a finite number > 0",
            ));
        }
        let r = &self.run;
        if r.checkpoint_every == 0 {
            return Err(option("run.checkpoint_every", "0".into(), "at least 1"));
        }
        if let Some(target) = r.stop_at
            && !target.is_finite()
        {
            return Err(option("run.stop_at", target.to_string(), "a finite return"));
        }
        if r.validates() && r.validation_episodes == 0 {
            return Err(option(
                "run.validation_episodes",
                "0".into(),
                "at least 1 when run.stop_at is set or run.champion is \"validated\"",
            ));
        }
        let most = crate::play::VALIDATION_SPAN;
        if u64::from(r.validation_episodes) > most || u64::from(r.confirmation_episodes) > most {
            return Err(option(
                "run.validation_episodes + run.confirmation_episodes",
                format!("{} + {}", r.validation_episodes, r.confirmation_episodes),
                "at most 100000 each (the validation seeds' range)",
            ));
        }
        Ok(())
    }

    /// Runs on `env` instead: the episode length and the validation target follow the new
    /// environment where they were the old one's defaults (its time limit, its solved return).
    pub fn set_env(&mut self, env: &str) -> Result<(), Error> {
        let new = gnprl_envs::spec(env)?;
        let old_steps = gnprl_envs::spec(&self.env)
            .ok()
            .map(|s| s.max_episode_steps);
        if old_steps.is_none_or(|steps| steps == self.gnp.episode.steps) {
            self.gnp.episode.steps = new.max_episode_steps;
        }
        if self.run.stop_at == crate::solved_return(&self.env) {
            self.run.stop_at = crate::solved_return(env);
        }
        self.env = env.to_string();
        Ok(())
    }

    /// `population` individuals in the paper's shares (Table 2's 1 elite, 240 crossover and 359
    /// mutation offspring of 600), the tournament no larger than the population.
    pub fn set_population(&mut self, population: u32) {
        let e = &mut self.gnp.evolution;
        e.population = population;
        e.elite = 1.min(population);
        e.crossover = ((u64::from(population) * 240) / 600) as u32;
        e.mutation = population.saturating_sub(e.elite + e.crossover);
        e.tournament = e.tournament.min(population.max(1));
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a gym configuration serialises")
    }

    /// This configuration with the keys of the TOML text `keys` laid over it, tables key by key
    /// (`[gnp.learning] epsilon = 0.05` changes that one value); not validated. An unknown key
    /// or a value of the wrong type is [`Error::Parse`] naming `origin`.
    pub fn overlaid(&self, keys: &str, origin: &str) -> Result<GymConfig, Error> {
        fn merge(table: &mut toml::Table, overlay: toml::Table) {
            for (key, value) in overlay {
                match (table.get_mut(&key), value) {
                    (Some(toml::Value::Table(inner)), toml::Value::Table(value)) => {
                        merge(inner, value)
                    }
                    (_, value) => {
                        table.insert(key, value);
                    }
                }
            }
        }
        let parse = |message: String| Error::Parse {
            origin: origin.to_string(),
            message,
        };
        let mut table = toml::Table::try_from(self).expect("a gym configuration serialises");
        let overlay: toml::Table = toml::from_str(keys).map_err(|e| parse(e.to_string()))?;
        merge(&mut table, overlay);
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| parse(e.message().to_string()))
    }

    /// Whether `text` (a run's `config.toml`, or a checkpoint's copy of it) is this
    /// configuration, compared as values: the rule by which every run directory (the wall
    /// task's too) tells its own run from another's.
    pub fn same_as_toml(&self, text: &str) -> bool {
        toml::from_str::<GymConfig>(text).is_ok_and(|other| &other == self)
    }

    /// Reads and validates a configuration; `origin` names the text in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<GymConfig, Error> {
        let config: GymConfig = toml::from_str(text).map_err(|e| Error::Parse {
            origin: origin.to_string(),
            message: e.message().to_string(),
        })?;
        config.validate()?;
        Ok(config)
    }
}

/// What a front end's options set in a configuration, each `None` leaving its value: the
/// command line's flags (`gnprl gym train`) and `gnprl.evolve`'s arguments go through this one
/// overlay, so that an option means the same in both.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    pub subnodes: Option<Subnodes>,
    /// Individuals, in the paper's shares ([`GymConfig::set_population`]).
    pub population: Option<u32>,
    pub generations: Option<u32>,
    /// Episodes per evaluation.
    pub episodes: Option<u32>,
    pub seed: Option<u64>,
    /// `run.stop_at`: `Some(None)` trains every generation.
    pub stop_at: Option<Option<f64>>,
    pub checkpoint_every: Option<u32>,
    pub epsilon: Option<f64>,
    pub champion: Option<Champion>,
    pub confirmation_episodes: Option<u32>,
    pub rescore_top: Option<u32>,
    pub rescore_episodes: Option<u32>,
}

impl Overrides {
    /// Sets what is given in `config` (not validated).
    pub fn apply(&self, config: &mut GymConfig) {
        if let Some(m) = self.subnodes {
            config.gnp.program.subnodes = m;
        }
        if let Some(n) = self.population {
            config.set_population(n);
        }
        if let Some(g) = self.generations {
            config.gnp.evolution.generations = g;
        }
        if let Some(e) = self.episodes {
            config.gnp.episode.episodes = e;
        }
        if let Some(s) = self.seed {
            config.seed = s;
        }
        if let Some(r) = self.stop_at {
            config.run.stop_at = r;
        }
        if let Some(k) = self.checkpoint_every {
            config.run.checkpoint_every = k;
        }
        if let Some(e) = self.epsilon {
            config.gnp.learning.epsilon = e;
        }
        if let Some(c) = self.champion {
            config.run.champion = c;
        }
        if let Some(n) = self.confirmation_episodes {
            config.run.confirmation_episodes = n;
        }
        if let Some(n) = self.rescore_top {
            config.gnp.episode.rescore_top = n;
        }
        if let Some(e) = self.rescore_episodes {
            config.gnp.episode.rescore_episodes = e;
        }
    }
}
