//! Tileworld as a task of the sweep ([`gnprl_sweep::Task`]): [`TileSweep`] trains one run with
//! `gnp::evolution::Run` on the fixed layouts and tests its best program on the unseen random
//! layouts (`test`) and again on the fixed ones (`fixed`), one row per layout. The committed
//! experiment ([`fn@crate::experiment`]) is a sweep of this task over `subnodes = [1, 2]`.
//!
//! Invariants: a run is a pure function of its configuration and seed; run `r` of every
//! configuration has the same seed, `derive(master, [r])` (paired runs, as the experiment has
//! always had them), not the sweep's default that also depends on the point's name; a run writes
//! `config.toml` and the sweep's `result.json` only.

use crate::layout::Layout;
use crate::setup::{SizeParams, gnp_config, play, test_layout_seeds, write_atomic};
use crate::task::{self, TileTask};
use crate::{Error, purpose};
use crate::{TEST_OBSTACLES, TEST_SIDE};
use gnp::evolution::Run;
use gnp::seed::derive;
use gnp::{GnpConfig, Subnodes};
use gnprl_sweep::{Control, Invalid, Job, KeyError, KeyValue, Metric, Outcome, RunResult};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::atomic::Ordering;

/// One run's configuration: the algorithm's, the run's seed and how many random layouts test it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TileConfig {
    /// The run's seed (quoted above `i64::MAX`, where TOML's integers stop).
    #[serde(with = "gnprl_sweep::seed_toml")]
    pub seed: u64,
    /// Unseen random layouts the trained program is tested on.
    pub test_layouts: u32,
    pub gnp: GnpConfig,
}

/// A test of a trained program.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TileTest {
    /// The unseen random layouts, Sarsa on.
    Test,
    /// The fixed training layouts, replayed the same way.
    Train,
}

/// One layout's episode: the fitness and the tiles dropped (of 3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TileRow {
    pub fitness: f64,
    pub tiles: u32,
}

/// The training of one run: its best, mean, median and worst fitness per generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TileTrained {
    pub subnodes: Subnodes,
    pub history: Vec<[f64; 4]>,
}

/// Tileworld as a sweep task.
#[derive(Clone, Copy, Debug, Default)]
pub struct TileSweep;

impl TileSweep {
    /// The base configuration of an experiment of `params`: SGNP, to be swept over `subnodes`.
    pub fn base(params: &SizeParams) -> TileConfig {
        TileConfig {
            seed: 0,
            test_layouts: params.test_layouts,
            gnp: gnp_config(params, 1, Layout::fixed().len() as u32),
        }
    }
}

/// Why a tileworld sweep run stopped or failed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Tile(#[from] Error),
    #[error(transparent)]
    Sweep(#[from] gnprl_sweep::Error),
    #[error("{origin}: {message}")]
    Config { origin: String, message: String },
    #[error("interrupted")]
    Interrupted,
}

impl gnprl_sweep::Task for TileSweep {
    type Config = TileConfig;
    type Test = TileTest;
    type Row = TileRow;
    type Trained = TileTrained;
    type Error = SweepError;

    const NAME: &'static str = "tileworld";
    const SEED_KEY: &'static str = "seed";

    fn tests(&self, section: &toml::Table) -> Result<Vec<TileTest>, Invalid> {
        if let Some(key) = section.keys().next() {
            return Err(format!("{key}: not a key of a tileworld sweep").into());
        }
        Ok(vec![TileTest::Test, TileTest::Train])
    }

    fn base_config(
        &self,
        preset: Option<&str>,
        base: Option<&Path>,
    ) -> Result<TileConfig, SweepError> {
        if let Some(path) = base {
            return Err(SweepError::Config {
                origin: format!("base = {:?}", path.display().to_string()),
                message: "a tileworld sweep starts from a size's preset (tiny, quick, full); set keys in [set] instead".into(),
            });
        }
        let size: crate::ExperimentSize =
            preset
                .unwrap_or("quick")
                .parse()
                .map_err(|e: gnprl_sweep::UnknownName| SweepError::Config {
                    origin: "preset".into(),
                    message: e.to_string(),
                })?;
        Ok(TileSweep::base(&size.params()))
    }

    /// `subnodes` and the algorithm's dotted keys (`gnp.learning.alpha`, or without the `gnp.`).
    fn with_keys(&self, config: &TileConfig, keys: &[KeyValue]) -> Result<TileConfig, KeyError> {
        let mut table =
            toml::Table::try_from(config).expect("a tileworld configuration serialises");
        for (key, value) in keys {
            let path = match key.as_str() {
                "subnodes" => "gnp.program.subnodes".to_string(),
                k if k == "test_layouts" || k.starts_with("gnp.") => k.to_string(),
                k => format!("gnp.{k}"),
            };
            gnprl_sweep::set_key(&mut table, &path, value)
                .map_err(|_| KeyError::Key(format!("{key}: not a tileworld key")))?;
        }
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| KeyError::Type(e.message().to_string()))
    }

    fn validate(&self, config: &TileConfig) -> Result<(), Invalid> {
        config.gnp.validate().map_err(|e| e.to_string().into())
    }

    fn resolve(&self, _config: &mut TileConfig, _spec_dir: &Path) -> Result<(), SweepError> {
        Ok(())
    }

    fn config_to_toml(&self, config: &TileConfig) -> String {
        toml::to_string(config).expect("a tileworld configuration serialises")
    }

    fn config_from_toml(&self, text: &str, origin: &str) -> Result<TileConfig, SweepError> {
        let config: TileConfig = toml::from_str(text).map_err(|e| SweepError::Config {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        config.gnp.validate().map_err(Error::from)?;
        Ok(config)
    }

    fn set_seed(&self, config: &mut TileConfig, seed: u64) {
        config.seed = seed;
    }

    /// Paired runs: run `r` of every configuration has the seed `derive(master, [r])`.
    fn run_seed(&self, master: u64, _point: &str, run: u32) -> u64 {
        derive(master, &[u64::from(run)])
    }

    fn generations(&self, config: &TileConfig) -> u64 {
        u64::from(config.gnp.evolution.generations)
    }

    fn test_name(&self, test: &TileTest) -> String {
        match test {
            TileTest::Test => "test".into(),
            TileTest::Train => "fixed".into(),
        }
    }

    fn rows_of(&self, test: &TileTest) -> (usize, &'static str) {
        match test {
            TileTest::Test => (0, "r"),
            TileTest::Train => (Layout::fixed().len(), "r"),
        }
    }

    fn row_value(row: &TileRow) -> f64 {
        row.fitness
    }

    fn execute(
        &self,
        job: &Job<TileConfig>,
        tests: &[TileTest],
        control: &Control,
    ) -> Result<Outcome<Self>, SweepError> {
        let config = &job.config;
        let fixed = Layout::fixed();
        let training = TileTask::new(fixed.clone())?;
        let mut evolution = Run::new(config.gnp.clone(), task::library(), config.seed);
        let mut history = Vec::new();
        let mut last = None;
        while !evolution.is_finished() {
            if control.stop.is_some_and(|s| s.load(Ordering::SeqCst)) {
                return Err(SweepError::Interrupted);
            }
            let report = evolution.advance(&training);
            let s = report.stats;
            history.push([s.best, s.mean, s.median, s.worst]);
            (control.on_generation)();
            last = Some(report);
        }
        let best = last.expect("at least one generation").best;
        let mut rows = Vec::new();
        for test in tests {
            let played = match test {
                TileTest::Test => {
                    let layouts: Vec<Layout> = test_layout_seeds(config.test_layouts)
                        .iter()
                        .map(|&s| Layout::random(s, TEST_SIDE, TEST_SIDE, TEST_OBSTACLES))
                        .collect::<Result<_, _>>()
                        .map_err(Error::from)?;
                    play(
                        &best,
                        &layouts,
                        &config.gnp,
                        derive(config.seed, &[purpose::TEST]),
                    )?
                }
                TileTest::Train => play(
                    &best,
                    &fixed,
                    &config.gnp,
                    derive(config.seed, &[purpose::TRAIN_REPLAY]),
                )?,
            };
            rows.push(
                played
                    .into_iter()
                    .map(|(fitness, tiles)| TileRow { fitness, tiles })
                    .collect(),
            );
        }
        write_atomic(&job.config_file(), self.config_to_toml(config).as_bytes())?;
        Ok(Outcome {
            trained: TileTrained {
                subnodes: config.gnp.program.subnodes,
                history,
            },
            rows,
        })
    }

    fn is_interrupted(error: &SweepError) -> bool {
        matches!(error, SweepError::Interrupted)
    }

    /// A run has no committed form short of its `result.json`.
    fn is_trained(&self, _dir: &Path) -> bool {
        false
    }

    fn checkpoint_generation(&self, _dir: &Path) -> Option<u32> {
        None
    }

    fn training_metrics(&self) -> Vec<Metric<Self>> {
        let last =
            |r: &RunResult<TileSweep>, i: usize| r.trained.history.last().map_or(0.0, |h| h[i]);
        vec![
            Metric {
                name: "train_best".into(),
                read: Box::new(move |r: &RunResult<TileSweep>| last(r, 0)),
            },
            Metric {
                name: "train_mean".into(),
                read: Box::new(move |r: &RunResult<TileSweep>| last(r, 1)),
            },
        ]
    }
}
