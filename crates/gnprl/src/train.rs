//! Training: evolve wall-following programs, with checkpoints and byte-identical resume.
//!
//! Files in the output directory (all written atomically):
//! * `config.toml` — the fully resolved configuration;
//! * `generations.csv` — `generation,best,mean,median,worst` per generation (deterministic);
//! * `timing.csv` — `generation,seconds` (wall clock, the only non-deterministic output; kept
//!   out of `generations.csv` and the checkpoint for that reason);
//! * `checkpoint.json` — the population (with Q values) and history, every `checkpoint_every`
//!   generations and after the last;
//! * `best.json` — the best individual of the last generation, with its Q values;
//! * `summary.json` — the run's headline numbers.
//!
//! Invariants: a run is a pure function of its configuration; killing it at any moment and
//! resuming gives the same `generations.csv`, `best.json`, `checkpoint.json` and `summary.json`
//! bytes as a run that was never interrupted. A finished run is whole without its checkpoint:
//! `config.toml`, `generations.csv`, `best.json` and `summary.json` (written last) are its
//! committed form, and resuming such a directory returns the run without training again.
//! Whether a directory starts a run or resumes the one it holds is gnprl-io's one rule for
//! every trainer ([`gnprl_io::run_dir::claim`]).

use crate::config::{ExperimentConfig, Subnodes};
use crate::error::{Error, Result};
/// Loads an individual file (`best.json`); it lives with the task whose library it is read against.
pub(crate) use crate::wall::load_individual;
use crate::wall::{self, WallTask};
use gnp::evolution::Run;
use gnp::{Program, ProgramDocument};
use gnprl_io::run_dir::{Claim, RunDirError};
use khepera::Arena;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

pub const CHECKPOINT_FORMAT: &str = "gnprl-checkpoint";
pub const CHECKPOINT_VERSION: u32 = 1;

/// One row of `generations.csv`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationRow {
    pub generation: u32,
    pub best: f64,
    pub mean: f64,
    pub median: f64,
    pub worst: f64,
}

/// What a checkpoint holds.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    pub format: String,
    pub version: u32,
    /// The resolved configuration the run was started with, as TOML.
    pub config: String,
    /// The next generation to evaluate.
    pub generation: u32,
    pub history: Vec<GenerationRow>,
    /// The best individual of the last evaluated generation.
    pub last_best: Option<ProgramDocument>,
    pub population: Vec<ProgramDocument>,
}

/// Headline numbers of a finished run (`summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainSummary {
    pub seed: u64,
    pub subnodes: Subnodes,
    pub generations: u32,
    pub population: u32,
    pub arena: String,
    pub final_best: f64,
    pub final_mean: f64,
    pub best_ever: f64,
}

/// Progress of a run, as seen by a progress display.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub generation: u32,
    pub generations: u32,
    pub best: f64,
    pub mean: f64,
}

/// How to run.
pub struct TrainOptions<'a> {
    /// Continue from `checkpoint.json` in the output directory if there is one.
    pub resume: bool,
    /// Called after every generation.
    pub progress: &'a (dyn Fn(&Progress) + Sync),
    /// Checked between generations: when set, a checkpoint is written and training stops with
    /// [`Error::Interrupted`].
    pub stop: Option<&'a AtomicBool>,
}

impl Default for TrainOptions<'_> {
    fn default() -> Self {
        TrainOptions {
            resume: false,
            progress: &|_| {},
            stop: None,
        }
    }
}

/// The result of a finished run.
#[derive(Clone, Debug)]
pub struct TrainOutcome {
    pub best: Program,
    pub history: Vec<GenerationRow>,
    pub summary: TrainSummary,
}

fn checkpoint_path(out: &Path) -> std::path::PathBuf {
    out.join(gnprl_io::run_dir::CHECKPOINT_FILE)
}

/// Loads `checkpoint.json` of `out` if it exists, checking it belongs to `config`.
fn load_checkpoint(out: &Path, config: &ExperimentConfig) -> Result<Option<Checkpoint>> {
    let path = checkpoint_path(out);
    if !path.exists() {
        return Ok(None);
    }
    let text = gnprl_io::read_text(&path)?;
    let shown = path.display().to_string();
    let checkpoint = Checkpoint::parse(&text, &shown)?;
    if !made_with(config, &checkpoint) {
        return Err(Error::InFile {
            path: shown,
            message: "the checkpoint was made with a different configuration; resume with the same settings or choose another output directory".into(),
        });
    }
    Ok(Some(checkpoint))
}

/// Whether the checkpoint was made with `config` (compared as values, see
/// [`ExperimentConfig::same_as_toml`]), allowing an arena path relative to this directory, as
/// runs written before arena paths were made absolute hold.
fn made_with(config: &ExperimentConfig, checkpoint: &Checkpoint) -> bool {
    made_with_text(config, &checkpoint.config)
}

/// Whether the configuration `text` (a `config.toml`, or a checkpoint's copy of it) is
/// `config`, by the rule of [`made_with`].
fn made_with_text(config: &ExperimentConfig, text: &str) -> bool {
    // Read as every configuration is, so that a checkpoint of an earlier version resumes.
    let Ok(mut old) = crate::config::parse(text) else {
        return false;
    };
    if &old == config {
        return true;
    }
    old.resolve_arena(Path::new(".")).is_ok() && &old == config
}

impl Checkpoint {
    /// Parses a checkpoint and checks its format, version and consistency (`origin` names the
    /// file in errors). The individuals are validated when the run resumes.
    pub fn parse(text: &str, origin: &str) -> Result<Checkpoint> {
        let invalid = |message: String| Error::InFile {
            path: origin.to_string(),
            message,
        };
        let checkpoint: Checkpoint = serde_json::from_str(text)
            .map_err(|e| invalid(format!("not a valid checkpoint: {e}")))?;
        if checkpoint.format != CHECKPOINT_FORMAT || checkpoint.version != CHECKPOINT_VERSION {
            return Err(invalid(format!(
                "format {:?} version {} is not a {CHECKPOINT_FORMAT:?} version {CHECKPOINT_VERSION} checkpoint",
                checkpoint.format, checkpoint.version
            )));
        }
        if checkpoint.history.len() != checkpoint.generation as usize {
            return Err(invalid(format!(
                "inconsistent checkpoint: generation {} with {} history rows",
                checkpoint.generation,
                checkpoint.history.len()
            )));
        }
        if checkpoint.population.is_empty() {
            return Err(invalid("the checkpoint holds no individuals".into()));
        }
        // Every evaluated generation leaves its best, and a finished run's result is that best.
        if checkpoint.last_best.is_some() != (checkpoint.generation > 0) {
            return Err(invalid(format!(
                "inconsistent checkpoint: generation {} with {} last_best",
                checkpoint.generation,
                if checkpoint.last_best.is_some() {
                    "a"
                } else {
                    "no"
                }
            )));
        }
        Ok(checkpoint)
    }
}

fn load_programs(docs: Vec<ProgramDocument>, origin: &str) -> Result<Vec<Program>> {
    docs.into_iter()
        .enumerate()
        .map(|(i, doc)| {
            doc.into_program(wall::library())
                .map_err(|source| Error::Program {
                    path: format!("{origin} (individual {i})"),
                    source,
                })
        })
        .collect()
}

/// `generations.csv` text.
pub fn generations_csv(history: &[GenerationRow]) -> String {
    let mut s = String::from("generation,best,mean,median,worst\n");
    for r in history {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            r.generation, r.best, r.mean, r.median, r.worst
        ));
    }
    s
}

/// The seconds of the first `generations` generations from an existing `timing.csv` (timing is
/// kept out of the checkpoint so that the checkpoint is deterministic); NaN where unknown.
fn previous_seconds(out: &Path, generations: u32) -> Vec<f64> {
    let text = std::fs::read_to_string(out.join("timing.csv")).unwrap_or_default();
    let mut seconds: Vec<f64> = text
        .lines()
        .skip(1)
        .filter_map(|line| line.split(',').nth(1)?.parse().ok())
        .take(generations as usize)
        .collect();
    seconds.resize(generations as usize, f64::NAN);
    seconds
}

fn timing_csv(seconds: &[f64]) -> String {
    let mut s = String::from("generation,seconds\n");
    for (g, t) in seconds.iter().enumerate() {
        s.push_str(&format!("{g},{t:.4}\n"));
    }
    s
}

struct State {
    run: Run,
    history: Vec<GenerationRow>,
    seconds: Vec<f64>,
    last_best: Option<Program>,
}

fn save(out: &Path, config_toml: &str, state: &State) -> Result<()> {
    let checkpoint = Checkpoint {
        format: CHECKPOINT_FORMAT.into(),
        version: CHECKPOINT_VERSION,
        config: config_toml.to_string(),
        generation: state.run.generation(),
        history: state.history.clone(),
        last_best: state.last_best.as_ref().map(Program::to_document),
        population: state
            .run
            .population()
            .iter()
            .map(Program::to_document)
            .collect(),
    };
    let json = serde_json::to_string(&checkpoint).expect("a checkpoint serialises");
    // The CSVs first: a checkpoint never claims generations the CSV does not show.
    gnprl_io::write_atomic(
        &out.join("generations.csv"),
        generations_csv(&state.history).as_bytes(),
    )?;
    gnprl_io::write_atomic(
        &out.join("timing.csv"),
        timing_csv(&state.seconds).as_bytes(),
    )?;
    Ok(gnprl_io::write_atomic(
        &checkpoint_path(out),
        json.as_bytes(),
    )?)
}

/// Trains one run into `out`. See the module documentation for the files and the promises.
pub fn train(
    config: &ExperimentConfig,
    arena: &Arena,
    out: &Path,
    options: &TrainOptions,
) -> Result<TrainOutcome> {
    config.validate()?;
    let claim = gnprl_io::run_dir::claim(out, options.resume, |text| {
        made_with_text(config, text)
    })
    .map_err(|e| match e {
        RunDirError::Exists { dir } => Error::RunExists {
            finished: dir.join("summary.json").is_file() && !checkpoint_path(&dir).exists(),
            dir,
        },
        RunDirError::OtherRun { dir } => Error::InFile {
            path: dir.join(gnprl_io::run_dir::CONFIG_FILE).display().to_string(),
            message: "this run was made with a different configuration; resume with the same settings or choose another output directory".into(),
        },
        RunDirError::Io(e) => e.into(),
    })?;
    let config_toml = config.to_toml();
    let gnp_config = config.gnp();
    let library = wall::library().clone();
    if claim == Claim::Resume
        && !checkpoint_path(out).exists()
        && let Some(outcome) = finished_without_checkpoint(out, config)?
    {
        return Ok(outcome);
    }
    let existing = match claim {
        Claim::Resume => load_checkpoint(out, config)?,
        Claim::New => None,
    };
    let mut state = match existing {
        Some(checkpoint) => {
            let origin = checkpoint_path(out).display().to_string();
            let population = load_programs(checkpoint.population, &origin)?;
            let e = &config.evolution;
            if population.len() != e.population as usize || checkpoint.generation > e.generations {
                return Err(Error::InFile {
                    path: origin,
                    message: format!(
                        "inconsistent checkpoint: {} individuals at generation {}, but the configuration has population {} and {} generations",
                        population.len(),
                        checkpoint.generation,
                        e.population,
                        e.generations
                    ),
                });
            }
            let p = &config.program;
            if let Some(i) = population.iter().position(|x| {
                (x.judgment_nodes(), x.processing_nodes(), x.subnodes())
                    != (p.judgment_nodes, p.processing_nodes, p.subnodes.per_node())
            }) {
                return Err(Error::InFile {
                    path: origin,
                    message: format!(
                        "individual {i} does not have the configured shape ({} judgment, {} processing nodes, {} subnodes)",
                        p.judgment_nodes, p.processing_nodes, p.subnodes
                    ),
                });
            }
            let last_best = match checkpoint.last_best {
                Some(doc) => Some(load_programs(vec![doc], &origin)?.remove(0)),
                None => None,
            };
            State {
                run: Run::resume(
                    gnp_config,
                    library,
                    config.run.seed,
                    checkpoint.generation,
                    population,
                ),
                seconds: previous_seconds(out, checkpoint.generation),
                history: checkpoint.history,
                last_best,
            }
        }
        None => State {
            run: Run::new(gnp_config, library, config.run.seed),
            history: Vec::new(),
            seconds: Vec::new(),
            last_best: None,
        },
    };
    gnprl_io::write_atomic(&out.join("config.toml"), config_toml.as_bytes())?;

    let template = WallTask::new(arena, &config.sim, &config.task);
    let generations = config.evolution.generations;
    while !state.run.is_finished() {
        if options.stop.is_some_and(|s| s.load(Ordering::SeqCst)) {
            save(out, &config_toml, &state)?;
            return Err(Error::Interrupted);
        }
        let started = Instant::now();
        let report = state.run.advance(&template);
        state.seconds.push(started.elapsed().as_secs_f64());
        let s = report.stats;
        state.history.push(GenerationRow {
            generation: report.generation,
            best: s.best,
            mean: s.mean,
            median: s.median,
            worst: s.worst,
        });
        state.last_best = Some(report.best);
        (options.progress)(&Progress {
            generation: report.generation,
            generations,
            best: s.best,
            mean: s.mean,
        });
        let done = state.run.generation();
        if done.is_multiple_of(config.run.checkpoint_every) || done == generations {
            save(out, &config_toml, &state)?;
        }
    }
    if state.history.is_empty() {
        return Err(gnp::ConfigError::new("evolution.generations", 0, "nothing to train").into());
    }
    let best = state
        .last_best
        .clone()
        .expect("a finished run has evaluated a generation");
    let last = *state.history.last().expect("non-empty history");
    let summary = TrainSummary {
        seed: config.run.seed,
        subnodes: config.program.subnodes,
        generations,
        population: config.evolution.population,
        arena: arena.name().to_string(),
        final_best: last.best,
        final_mean: last.mean,
        best_ever: state
            .history
            .iter()
            .map(|r| r.best)
            .fold(f64::MIN, f64::max),
    };
    gnprl_io::write_atomic(&out.join("best.json"), best.to_json_string().as_bytes())?;
    gnprl_io::write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)
            .expect("a summary serialises")
            .as_bytes(),
    )?;
    Ok(TrainOutcome {
        best,
        history: state.history,
        summary,
    })
}

/// The run finished in `out` in its committed form (see the module documentation), if there is
/// one: `summary.json` is written last, so its presence means training finished. The files must
/// agree with `config` and with each other.
fn finished_without_checkpoint(
    out: &Path,
    config: &ExperimentConfig,
) -> Result<Option<TrainOutcome>> {
    let summary_path = out.join("summary.json");
    if !summary_path.is_file() {
        return Ok(None);
    }
    let config_path = out.join("config.toml");
    let config_text = gnprl_io::read_text(&config_path)?;
    if !config.same_as_toml(&config_text) {
        return Err(Error::InFile {
            path: config_path.display().to_string(),
            message: "this finished run was made with a different configuration; use the same settings or choose another output directory".into(),
        });
    }
    let in_file = |path: &Path, message: String| Error::InFile {
        path: path.display().to_string(),
        message,
    };
    let mut summary: TrainSummary = serde_json::from_str(&gnprl_io::read_text(&summary_path)?)
        .map_err(|e| in_file(&summary_path, format!("not a run summary: {e}")))?;
    // Earlier versions wrote an adaptive run's per-node count (4) here; the configuration, just
    // checked against config.toml, says which kind of program the run evolved.
    summary.subnodes = config.program.subnodes;
    let csv_path = out.join("generations.csv");
    let history = parse_generations_csv(&gnprl_io::read_text(&csv_path)?)
        .map_err(|e| in_file(&csv_path, e.message))?;
    if history.len() != config.evolution.generations as usize
        || summary.generations != config.evolution.generations
    {
        return Err(in_file(
            &csv_path,
            format!(
                "{} generations recorded for a run of {}: the run did not finish; remove summary.json to train it again",
                history.len(),
                config.evolution.generations
            ),
        ));
    }
    let best = load_individual(&out.join("best.json"))?;
    Ok(Some(TrainOutcome {
        best,
        history,
        summary,
    }))
}

/// Reads `generations.csv` back (Rust prints each `f64` so that it parses to the same bits).
fn parse_generations_csv(text: &str) -> Result<Vec<GenerationRow>, gnprl_sweep::Invalid> {
    let mut lines = text.lines();
    if lines.next() != Some("generation,best,mean,median,worst") {
        return Err("expected the header generation,best,mean,median,worst".into());
    }
    lines
        .enumerate()
        .map(|(i, line)| {
            let bad = || {
                gnprl_sweep::Invalid::from(format!(
                    "line {}: {line:?} is not a generation row",
                    i + 2
                ))
            };
            let fields: Vec<&str> = line.split(',').collect();
            let [generation, best, mean, median, worst] = fields[..] else {
                return Err(bad());
            };
            let number = |f: &str| f.parse::<f64>().map_err(|_| bad());
            Ok(GenerationRow {
                generation: generation.parse().map_err(|_| bad())?,
                best: number(best)?,
                mean: number(mean)?,
                median: number(median)?,
                worst: number(worst)?,
            })
        })
        .collect()
}
