//! Training on a Gymnasium environment, with checkpoints and byte-identical resume.
//!
//! Files in the output directory (all written atomically):
//! * `config.toml` — the run's configuration;
//! * `layout.json` — what the program's functions mean: each feature's range and where it came
//!   from, the action grid;
//! * `generations.csv` — `generation,best,mean,median,worst,validation` (mean returns; the
//!   validation column is empty without `run.stop_at`);
//! * `checkpoint.json` — the population (with Q values) and history, every
//!   `run.checkpoint_every` generations and after the last;
//! * `best.json` — the best program of the last generation, with its Q values;
//! * `summary.json` — the run's headline numbers ([`GymSummary`]), written last.
//!
//! Invariants: a run is a pure function of its configuration; stopping it (Ctrl-C, or a crash)
//! and resuming gives the same bytes as a run that was never stopped; a run that reached
//! `run.stop_at` stops after that generation.

use crate::config::GymConfig;
use crate::error::Error;
use crate::play::{PlayOptions, mean_sd, play, validation_seeds};
use crate::space::Layout;
use crate::task::GymTask;
use gnp::evolution::Run;
use gnp::{Library, Program, ProgramDocument, Subnodes};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

const CHECKPOINT_FORMAT: &str = "gnprl-gym-checkpoint";
const CHECKPOINT_VERSION: u32 = 1;

/// One row of `generations.csv`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationRow {
    pub generation: u32,
    pub best: f64,
    pub mean: f64,
    pub median: f64,
    pub worst: f64,
    /// The best program's mean return over the validation episodes, when validated.
    pub validation: Option<f64>,
}

/// The headline numbers of a finished run (`summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GymSummary {
    pub env: String,
    pub seed: u64,
    pub subnodes: Subnodes,
    pub population: u32,
    /// Generations evaluated (fewer than configured when `stop_at` was reached).
    pub generations: u32,
    /// Training episodes: generations × population × episodes per evaluation.
    pub episodes: u64,
    /// Environment steps of those episodes.
    pub steps: u64,
    /// Validation episodes played on top (`run.stop_at`).
    pub validation_episodes: u64,
    /// The generation whose best program first averaged `stop_at` in validation.
    pub solved_generation: Option<u32>,
    pub final_best: f64,
    pub final_mean: f64,
    pub final_validation: Option<f64>,
}

impl GymSummary {
    /// The summary of a run of `config` that evaluated the generations of `history` in `steps`
    /// environment steps.
    pub fn of(config: &GymConfig, history: &[GenerationRow], steps: u64) -> GymSummary {
        let evaluated = history.len() as u32;
        let last = history.last();
        GymSummary {
            env: config.env.clone(),
            seed: config.seed,
            subnodes: config.gnp.program.subnodes,
            population: config.gnp.evolution.population,
            generations: evaluated,
            episodes: u64::from(evaluated)
                * u64::from(config.gnp.evolution.population)
                * u64::from(config.gnp.episode.episodes),
            steps,
            validation_episodes: history.iter().filter(|r| r.validation.is_some()).count() as u64
                * u64::from(config.run.validation_episodes),
            solved_generation: solved_generation(config, history),
            final_best: last.map_or(f64::NAN, |r| r.best),
            final_mean: last.map_or(f64::NAN, |r| r.mean),
            final_validation: last.and_then(|r| r.validation),
        }
    }
}

/// The first generation whose best program reached `run.stop_at` in validation.
fn solved_generation(config: &GymConfig, history: &[GenerationRow]) -> Option<u32> {
    let target = config.run.stop_at?;
    history
        .iter()
        .find(|r| r.validation.is_some_and(|v| v >= target))
        .map(|r| r.generation)
}

/// What a checkpoint holds.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Checkpoint {
    format: String,
    version: u32,
    config: String,
    generation: u32,
    history: Vec<GenerationRow>,
    steps: u64,
    last_best: Option<ProgramDocument>,
    population: Vec<ProgramDocument>,
}

/// A checkpoint's contents with its programs loaded.
struct Restored {
    generation: u32,
    history: Vec<GenerationRow>,
    steps: u64,
    last_best: Option<Program>,
    population: Vec<Program>,
}

/// Reads `out/checkpoint.json` of the run whose configuration is `config_toml` (another run's
/// is [`Error::OtherRun`]), its programs checked against `library`.
fn read_checkpoint(out: &Path, config_toml: &str, library: &Library) -> Result<Restored, Error> {
    let path = out.join("checkpoint.json");
    let text = gnprl_io::read_text(&path)?;
    let bad = |message: String| Error::Checkpoint {
        path: path.clone(),
        message,
    };
    let checkpoint: Checkpoint = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    if checkpoint.format != CHECKPOINT_FORMAT || checkpoint.version != CHECKPOINT_VERSION {
        return Err(bad(format!(
            "format {:?} version {}, expected {CHECKPOINT_FORMAT:?} version {CHECKPOINT_VERSION}",
            checkpoint.format, checkpoint.version
        )));
    }
    if checkpoint.config != config_toml {
        return Err(Error::OtherRun {
            dir: out.to_path_buf(),
        });
    }
    let load = |doc: ProgramDocument| {
        doc.into_program(library)
            .map_err(|e| bad(format!("a program: {e}")))
    };
    Ok(Restored {
        generation: checkpoint.generation,
        history: checkpoint.history,
        steps: checkpoint.steps,
        last_best: checkpoint.last_best.map(load).transpose()?,
        population: checkpoint
            .population
            .into_iter()
            .map(load)
            .collect::<Result<Vec<_>, _>>()?,
    })
}

/// Writes `out/checkpoint.json`: the run of `config_toml` at `generation` (the next to
/// evaluate), with its history, steps, last best program and population.
fn write_checkpoint(
    out: &Path,
    config_toml: &str,
    generation: u32,
    history: &[GenerationRow],
    steps: u64,
    last_best: Option<&Program>,
    population: &[Program],
) -> Result<(), Error> {
    let checkpoint = Checkpoint {
        format: CHECKPOINT_FORMAT.into(),
        version: CHECKPOINT_VERSION,
        config: config_toml.to_string(),
        generation,
        history: history.to_vec(),
        steps,
        last_best: last_best.map(Program::to_document),
        population: population.iter().map(Program::to_document).collect(),
    };
    write(out.join("checkpoint.json"), &json(&checkpoint))
}

/// Progress after one generation.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub generation: u32,
    pub generations: u32,
    pub best: f64,
    pub mean: f64,
    pub validation: Option<f64>,
}

/// How [`train`] reports and stops.
pub struct TrainOptions<'a> {
    /// Continue the run in the directory from its checkpoint.
    pub resume: bool,
    pub progress: &'a (dyn Fn(&Progress) + Sync),
    /// Set when the run must stop: it saves a checkpoint and returns [`Error::Interrupted`].
    pub stop: Option<&'a AtomicBool>,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct Trained {
    pub summary: GymSummary,
    pub best: Program,
    pub history: Vec<GenerationRow>,
    pub layout: Layout,
}

/// The task of `config`: its environment, the layout made from it, the reward scale.
pub fn task_of(config: &GymConfig) -> Result<GymTask, Error> {
    if config.external {
        return Err(Error::External {
            env: config.env.clone(),
        });
    }
    let env = gnprl_envs::make(&config.env)?;
    let layout = Layout::of(env.as_ref(), &config.task.layout())?;
    Ok(GymTask::new(env, layout)?.with_reward_scale(config.task.reward_scale))
}

fn generations_csv(history: &[GenerationRow]) -> String {
    let mut out = String::from("generation,best,mean,median,worst,validation\n");
    for r in history {
        out.push_str(&format!(
            "{},{},{},{},{},{}\n",
            r.generation,
            r.best,
            r.mean,
            r.median,
            r.worst,
            r.validation.map_or(String::new(), |v| v.to_string())
        ));
    }
    out
}

fn write(path: PathBuf, text: &str) -> Result<(), Error> {
    gnprl_io::write_atomic(&path, text.as_bytes())?;
    Ok(())
}

fn json<T: Serialize>(value: &T) -> String {
    let mut text = serde_json::to_string_pretty(value).expect("serialises");
    text.push('\n');
    text
}

/// Trains the run of `config` into `out` (resuming its checkpoint with `options.resume`).
pub fn train(config: &GymConfig, out: &Path, options: &TrainOptions) -> Result<Trained, Error> {
    config.validate()?;
    let template = task_of(config)?;
    let library = template.layout().library();
    let config_toml = config.to_toml();
    gnprl_io::create_dir(out)?;
    let config_path = out.join("config.toml");
    if config_path.is_file() {
        let existing = gnprl_io::read_text(&config_path)?;
        if !options.resume {
            return Err(Error::Exists {
                dir: out.to_path_buf(),
            });
        }
        if existing != config_toml {
            return Err(Error::OtherRun {
                dir: out.to_path_buf(),
            });
        }
    }
    let checkpoint_path = out.join("checkpoint.json");
    let (mut run, mut history, mut steps, mut last_best) =
        if options.resume && checkpoint_path.is_file() {
            let restored = read_checkpoint(out, &config_toml, &library)?;
            (
                Run::resume(
                    config.gnp.clone(),
                    library.clone(),
                    config.seed,
                    restored.generation,
                    restored.population,
                ),
                restored.history,
                restored.steps,
                restored.last_best,
            )
        } else {
            (
                Run::new(config.gnp.clone(), library.clone(), config.seed),
                Vec::new(),
                0,
                None,
            )
        };
    write(config_path, &config_toml)?;
    write(out.join("layout.json"), &json(template.layout()))?;

    let save = |run: &Run, history: &[GenerationRow], steps: u64, best: &Option<Program>| {
        write_checkpoint(
            out,
            &config_toml,
            run.generation(),
            history,
            steps,
            best.as_ref(),
            run.population(),
        )?;
        write(out.join("generations.csv"), &generations_csv(history))
    };
    let solved = |history: &[GenerationRow]| solved_generation(config, history);
    let generations = config.gnp.evolution.generations;
    while !run.is_finished() && solved(&history).is_none() {
        if options.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            save(&run, &history, steps, &last_best)?;
            return Err(Error::Interrupted);
        }
        let report = run.advance(&template);
        steps += report
            .outcomes
            .iter()
            .map(|o| u64::from(o.steps))
            .sum::<u64>();
        let validation = match config.run.stop_at {
            Some(_) => {
                let seeds = validation_seeds(config.run.validation_episodes);
                let played = play(
                    &report.best,
                    &template,
                    &config.gnp,
                    &seeds,
                    &PlayOptions::default(),
                )?;
                let returns: Vec<f64> = played.iter().map(|e| e.total).collect();
                Some(mean_sd(&returns).0)
            }
            None => None,
        };
        let s = report.stats;
        let row = GenerationRow {
            generation: report.generation,
            best: s.best,
            mean: s.mean,
            median: s.median,
            worst: s.worst,
            validation,
        };
        history.push(row);
        last_best = Some(report.best);
        (options.progress)(&Progress {
            generation: row.generation,
            generations,
            best: row.best,
            mean: row.mean,
            validation,
        });
        let done = run.is_finished() || solved(&history).is_some();
        if done || run.generation() % config.run.checkpoint_every == 0 {
            save(&run, &history, steps, &last_best)?;
        }
    }
    let best = last_best.ok_or_else(|| Error::Checkpoint {
        path: checkpoint_path.clone(),
        message: "the run has no evaluated generation".into(),
    })?;
    let summary = GymSummary::of(config, &history, steps);
    write(out.join("best.json"), &best.to_json_string())?;
    write(out.join("summary.json"), &json(&summary))?;
    Ok(Trained {
        summary,
        best,
        history,
        layout: template.layout().clone(),
    })
}

/// Loads a program file (`best.json`) for the layout of `config`.
pub fn load_program(path: &Path, layout: &Layout) -> Result<Program, Error> {
    let text = gnprl_io::read_text(path)?;
    Program::from_json_str(&text, &layout.library()).map_err(|source| Error::Program {
        path: path.display().to_string(),
        source,
    })
}

/// The gym run's configuration beside a program file (`DIR/config.toml` for `DIR/best.json`),
/// if there is one and it is a gym run's (it names an `env`); `None` for another task's run.
pub fn config_beside(program: &Path) -> Result<Option<GymConfig>, Error> {
    let Some(path) = program
        .parent()
        .map(|d| d.join("config.toml"))
        .filter(|p| p.is_file())
    else {
        return Ok(None);
    };
    let text = gnprl_io::read_text(&path)?;
    let is_gym = text
        .parse::<toml::Table>()
        .is_ok_and(|t| t.get("env").is_some_and(toml::Value::is_str));
    if !is_gym {
        return Ok(None);
    }
    GymConfig::from_toml(&text, &path.display().to_string()).map(Some)
}

/// Draws `program` as its graph into `path` (.dot, .svg or .png), its nodes named by the
/// layout's features and actions ("pole angle ≥ 0.031", "push left").
pub fn write_graph(
    path: &Path,
    program: &Program,
    layout: &Layout,
    title: &str,
) -> Result<(), Error> {
    let view = gnp_graph::View::new(program, layout).with_title(title);
    Ok(gnp_graph::write(path, &view)?)
}

/// The generation a stopped run in `dir` resumes from, if it left a checkpoint.
pub fn checkpoint_generation(dir: &Path) -> Option<u32> {
    #[derive(Deserialize)]
    struct Head {
        generation: u32,
    }
    let text = std::fs::read_to_string(dir.join("checkpoint.json")).ok()?;
    serde_json::from_str::<Head>(&text)
        .ok()
        .map(|h| h.generation)
}

/// The layout of the run whose program is `program` (a `best.json`): a native run's is made from
/// its environment, an external run's read from its `layout.json`.
pub fn layout_beside(program: &Path, config: &GymConfig) -> Result<Layout, Error> {
    if !config.external {
        return Ok(task_of(config)?.layout().clone());
    }
    let path = program.with_file_name("layout.json");
    let text = gnprl_io::read_text(&path)?;
    let layout: Layout = serde_json::from_str(&text).map_err(|e| Error::Parse {
        origin: path.display().to_string(),
        message: e.to_string(),
    })?;
    layout.validate()?;
    Ok(layout)
}

/// Writes an external run's files into `out` after a generation: `config.toml`, `layout.json`,
/// `generations.csv`, `best.json` and, every `run.checkpoint_every` generations or when
/// `finished`, `checkpoint.json` (then also `summary.json` when finished).
pub fn save_external(
    out: &Path,
    config: &GymConfig,
    evolution: &crate::Evolution,
    finished: bool,
) -> Result<(), Error> {
    gnprl_io::create_dir(out)?;
    let config_toml = config.to_toml();
    let config_path = out.join("config.toml");
    if config_path.is_file() && gnprl_io::read_text(&config_path)? != config_toml {
        return Err(Error::OtherRun {
            dir: out.to_path_buf(),
        });
    }
    write(config_path, &config_toml)?;
    write(out.join("layout.json"), &json(evolution.layout()))?;
    let history = evolution.history();
    write(out.join("generations.csv"), &generations_csv(history))?;
    let best = evolution.best();
    if let Some(best) = best {
        write(out.join("best.json"), &best.to_json_string())?;
    }
    if finished
        || evolution
            .generation()
            .is_multiple_of(config.run.checkpoint_every)
    {
        write_checkpoint(
            out,
            &config_toml,
            evolution.generation(),
            history,
            evolution.steps(),
            best,
            evolution.population(),
        )?;
    }
    if finished {
        let summary = GymSummary::of(config, history, evolution.steps());
        write(out.join("summary.json"), &json(&summary))?;
    }
    Ok(())
}

/// An external run continued from the checkpoint in `out`, if there is one for `config`.
pub fn resume_external(
    out: &Path,
    config: &GymConfig,
    layout: Layout,
    slots: usize,
) -> Result<Option<crate::Evolution>, Error> {
    let path = out.join("checkpoint.json");
    if !path.is_file() {
        return Ok(None);
    }
    layout.validate()?;
    let restored = read_checkpoint(out, &config.to_toml(), &layout.library())?;
    crate::Evolution::resume(
        config.gnp.clone(),
        config.seed,
        layout,
        slots,
        restored.generation,
        restored.population,
        restored.history,
        restored.last_best,
        restored.steps,
    )
    .map(Some)
}
