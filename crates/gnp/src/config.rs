//! Every parameter of the algorithm (docs/MODEL.md, "The program" to "Evolution"), with the paper's values as defaults.
//!
//! The structs deserialise from TOML/JSON sections with unknown keys rejected
//! (`deny_unknown_fields`) and missing keys taking their default. A configuration is only used after
//! [`GnpConfig::validate`] accepted it; its errors name the key and the value.

use crate::Subnodes;
pub use crate::error::ConfigError;
use serde::{Deserialize, Serialize};

/// The whole algorithm's configuration.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GnpConfig {
    pub program: ProgramConfig,
    pub timing: TimingConfig,
    pub learning: LearningConfig,
    pub evolution: EvolutionConfig,
    pub episode: EpisodeConfig,
    pub adaptive: crate::AdaptiveConfig,
}

/// Shape of an individual (paper Table 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProgramConfig {
    /// Judgment nodes. Paper: 8.
    pub judgment_nodes: u32,
    /// Processing nodes. Paper: 6.
    pub processing_nodes: u32,
    /// Subnodes per macro node, `m` (a number; 1 is standard GNP, SGNP; the paper compares
    /// 1..=5), or `"adaptive"` ([`crate::adaptive`]). Default 2.
    pub subnodes: Subnodes,
}

impl Default for ProgramConfig {
    fn default() -> Self {
        ProgramConfig {
            judgment_nodes: 8,
            processing_nodes: 6,
            subnodes: Subnodes::Fixed(2),
        }
    }
}

/// Time delays (paper §2.1, §3.3), in abstract time units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimingConfig {
    /// Delay of the start node, used once per episode. Default 0.
    pub start_delay: u32,
    /// Delay of a judgment node. Paper: 1.
    pub judgment_delay: u32,
    /// Delay of a processing node. Paper: 5.
    pub processing_delay: u32,
    /// A step ends right after the node that brings the step's time to this value or more.
    /// Paper: "exceeds nine", i.e. 10.
    pub step_threshold: u32,
}

impl Default for TimingConfig {
    fn default() -> Self {
        TimingConfig {
            start_delay: 0,
            judgment_delay: 1,
            processing_delay: 5,
            step_threshold: 10,
        }
    }
}

/// Sarsa and ε-greedy (paper §2.3, §2.4.1, Table 2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearningConfig {
    /// Learning rate α, in (0, 1]. Paper: 0.9.
    pub alpha: f64,
    /// Discount rate γ, in [0, 1). Paper: 0.3. (The paper allows 1; we refuse it because Q values
    /// then grow without bound over a long episode.)
    pub gamma: f64,
    /// Exploration rate ε of the ε-greedy choice, in [0, 1]. Paper: 0.1.
    pub epsilon: f64,
    /// Whether Sarsa updates Q values while a program runs. Default true (the paper learns in
    /// training and in testing); false freezes Q.
    pub enabled: bool,
    /// Reset every Q value to 0 before each evaluation (non-Lamarckian). Default false: learned
    /// Q values stay in the individual and offspring inherit them.
    pub reset_q_before_evaluation: bool,
}

impl Default for LearningConfig {
    fn default() -> Self {
        LearningConfig {
            alpha: 0.9,
            gamma: 0.3,
            epsilon: 0.1,
            enabled: true,
            reset_q_before_evaluation: false,
        }
    }
}

/// Evolution (paper §2.4.2, §3.2, Table 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvolutionConfig {
    /// Population size N. Paper: 600.
    pub population: u32,
    /// Best individuals copied unchanged (with their Q values). Paper: 1.
    pub elite: u32,
    /// Offspring made by crossover. Paper: 240.
    pub crossover: u32,
    /// Offspring made by mutation. Paper: 359.
    pub mutation: u32,
    /// Tournament size; the paper gives none. Default 6 (decision).
    pub tournament: u32,
    /// Probability `Pc` that a node is exchanged by crossover. Paper: 0.1.
    pub crossover_rate: f64,
    /// Probability `Pm` of each mutation of each gene. Paper: 0.01.
    pub mutation_rate: f64,
    /// Generations. The paper's count is not available; default 500 (a decision: docs/MODEL.md, "Evolution").
    pub generations: u32,
}

impl Default for EvolutionConfig {
    fn default() -> Self {
        EvolutionConfig {
            population: 600,
            elite: 1,
            crossover: 240,
            mutation: 359,
            tournament: 6,
            crossover_rate: 0.1,
            mutation_rate: 0.01,
            generations: 500,
        }
    }
}

/// The episodes of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodeConfig {
    /// Steps per episode T. Paper: 1000.
    pub steps: u32,
    /// Episodes per evaluation; the fitness is their mean and Q values carry over from one to the
    /// next. Paper: 1. (Tasks with several training worlds use one episode per world.)
    pub episodes: u32,
    /// Whether every individual of a generation meets the same episodes: the same task seeds,
    /// those of individual 0 ([`crate::evolution::task_seed`]), so that fitness compares
    /// programs, not luck of the draw. Default false: each individual's own seeds, as the
    /// paper's tasks have always had them (written only when true, so that configurations saved
    /// before the key existed are unchanged).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub shared_seeds: bool,
    /// After a generation's evaluation, its `rescore_top` fittest individuals (the elite among
    /// them when it is) play `rescore_episodes` more episodes, which every one of them shares,
    /// and their fitness becomes the mean over all their episodes before the elite, the
    /// generation's best and the tournaments are chosen: selection on more than one lucky draw
    /// ([`crate::evolution::rescore`]). Default 0: off, the paper's procedure (written only
    /// when set, so that configurations saved before the key existed are unchanged).
    #[serde(skip_serializing_if = "is_zero")]
    pub rescore_top: u32,
    /// Episodes of that re-scoring (used when `rescore_top` > 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub rescore_episodes: u32,
}

fn is_zero(value: &u32) -> bool {
    *value == 0
}

impl EpisodeConfig {
    /// Episodes one generation of `population` individuals plays in training.
    pub fn per_generation(&self, population: u32) -> u64 {
        let rescored = if self.rescore_top > 0 {
            u64::from(self.rescore_top.min(population)) * u64::from(self.rescore_episodes)
        } else {
            0
        };
        u64::from(population) * u64::from(self.episodes.max(1)) + rescored
    }
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig {
            steps: 1000,
            episodes: 1,
            shared_seeds: false,
            rescore_top: 0,
            rescore_episodes: 0,
        }
    }
}

fn unit_interval(key: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(ConfigError::new(key, value, "expected a number in [0, 1]"))
    }
}

impl GnpConfig {
    /// Checks every value; the first problem found is returned, naming its key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let p = &self.program;
        if p.judgment_nodes + p.processing_nodes < 2 {
            return Err(ConfigError::new(
                "program.judgment_nodes + program.processing_nodes",
                p.judgment_nodes + p.processing_nodes,
                "expected at least 2 nodes (connections never point to their own node)",
            ));
        }
        if p.processing_nodes == 0 {
            return Err(ConfigError::new(
                "program.processing_nodes",
                0,
                "expected at least 1 (a program without processing nodes never acts)",
            ));
        }
        if p.judgment_nodes + p.processing_nodes > 65_535 {
            return Err(ConfigError::new(
                "program.judgment_nodes + program.processing_nodes",
                p.judgment_nodes + p.processing_nodes,
                "expected at most 65535 nodes",
            ));
        }
        if !(1..=Subnodes::MAX).contains(&p.subnodes.per_node()) {
            return Err(ConfigError::new(
                "program.subnodes",
                p.subnodes,
                "expected 1..=64 or \"adaptive\"",
            ));
        }
        let t = &self.timing;
        if t.judgment_delay == 0 {
            return Err(ConfigError::new(
                "timing.judgment_delay",
                0,
                "expected >= 1 (a step must end)",
            ));
        }
        if t.processing_delay == 0 {
            return Err(ConfigError::new(
                "timing.processing_delay",
                0,
                "expected >= 1 (a step must end)",
            ));
        }
        if t.step_threshold == 0 {
            return Err(ConfigError::new(
                "timing.step_threshold",
                0,
                "expected >= 1",
            ));
        }
        let l = &self.learning;
        if !(l.alpha.is_finite() && l.alpha > 0.0 && l.alpha <= 1.0) {
            return Err(ConfigError::new(
                "learning.alpha",
                l.alpha,
                "expected a number in (0, 1]",
            ));
        }
        if !(l.gamma.is_finite() && (0.0..1.0).contains(&l.gamma)) {
            return Err(ConfigError::new(
                "learning.gamma",
                l.gamma,
                "expected a number in [0, 1) (gamma >= 1 lets Q values diverge)",
            ));
        }
        unit_interval("learning.epsilon", l.epsilon)?;
        let e = &self.evolution;
        if e.population == 0 {
            return Err(ConfigError::new(
                "evolution.population",
                0,
                "expected at least 1",
            ));
        }
        let sum = u64::from(e.elite) + u64::from(e.crossover) + u64::from(e.mutation);
        if sum != u64::from(e.population) {
            return Err(ConfigError::new(
                "evolution.elite + evolution.crossover + evolution.mutation",
                format!("{} + {} + {} = {sum}", e.elite, e.crossover, e.mutation),
                format!("expected the population size {}", e.population),
            ));
        }
        if e.tournament == 0 || e.tournament > e.population {
            return Err(ConfigError::new(
                "evolution.tournament",
                e.tournament,
                format!("expected 1..={} (the population size)", e.population),
            ));
        }
        unit_interval("evolution.crossover_rate", e.crossover_rate)?;
        unit_interval("evolution.mutation_rate", e.mutation_rate)?;
        if p.subnodes.is_adaptive() {
            self.adaptive.validate(p.subnodes.per_node())?;
        }
        if self.episode.episodes == 0 {
            return Err(ConfigError::new(
                "episode.episodes",
                0,
                "expected at least 1",
            ));
        }
        if self.episode.steps == 0 {
            return Err(ConfigError::new("episode.steps", 0, "expected at least 1"));
        }
        let ep = &self.episode;
        if ep.rescore_top > e.population {
            return Err(ConfigError::new(
                "episode.rescore_top",
                ep.rescore_top,
                format!("expected 0..={} (the population size)", e.population),
            ));
        }
        if ep.rescore_top > 0 && ep.rescore_episodes == 0 {
            return Err(ConfigError::new(
                "episode.rescore_episodes",
                0,
                "expected at least 1 when episode.rescore_top is set",
            ));
        }
        Ok(())
    }

    /// The paper's Table 2 with `subnodes` subnodes per node.
    pub fn paper(subnodes: u32) -> Self {
        let mut config = GnpConfig::default();
        config.program.subnodes = Subnodes::Fixed(subnodes);
        config
    }
}
