//! [`Preset`]: the named sizes of an experiment (`tiny`, `quick`, `paper`), each a base
//! configuration and a number of runs per configuration.
//!
//! Invariant: a preset's configuration is the paper's defaults (docs/MODEL.md) resized, with the
//! paper's split of the population kept; `paper` is the paper's scale itself.

use super::ExperimentConfig;

/// A named size of the experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// Seconds: for the test suite.
    Tiny,
    /// The README's first command: the shape of the results in minutes.
    Quick,
    /// The paper's scale: N = 600, 500 generations, 30 runs, T = 1000.
    Paper,
}

impl Preset {
    pub const ALL: [Preset; 3] = [Preset::Tiny, Preset::Quick, Preset::Paper];

    pub fn parse(name: &str) -> Option<Preset> {
        Preset::ALL.into_iter().find(|p| p.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            Preset::Tiny => "tiny",
            Preset::Quick => "quick",
            Preset::Paper => "paper",
        }
    }

    /// Runs per configuration.
    pub fn runs(self) -> u32 {
        match self {
            Preset::Tiny => 2,
            Preset::Quick => 5,
            Preset::Paper => 30,
        }
    }

    /// The preset's base configuration (the paper's values, resized).
    pub fn config(self) -> ExperimentConfig {
        let mut c = ExperimentConfig::default();
        match self {
            Preset::Tiny => {
                c.set_population(12);
                c.evolution.generations = 3;
                c.evolution.tournament = 3;
                c.episode.steps = 150;
                c.test.sim1_segment = 100;
                c.test.sim2_steps = 200;
                c.test.sim2_fault_at = 100;
            }
            Preset::Quick => {
                c.set_population(200);
                c.evolution.generations = 150;
            }
            Preset::Paper => {}
        }
        c.run.checkpoint_every = match self {
            Preset::Paper => 25,
            _ => 10,
        };
        c
    }
}

impl std::str::FromStr for Preset {
    type Err = crate::error::Error;

    fn from_str(name: &str) -> Result<Preset, crate::error::Error> {
        Preset::parse(name).ok_or_else(|| crate::error::Error::UnknownName {
            what: "preset",
            name: name.to_string(),
            expected: "\"tiny\", \"quick\" or \"paper\"".into(),
        })
    }
}
