//! A gym run directory's files, read and written: `generations.csv` ([`GenerationRow`],
//! [`generations_csv`]), `checkpoint.json` ([`write_checkpoint`], [`read_checkpoint`]), a
//! program file and what it carries ([`load_program`],
//! [`held_out_records`]) and the configuration beside it ([`config_beside`]). The native
//! trainer (`train.rs`) and the run whose environments Python steps (`external.rs`) both
//! write through here.
//!
//! Invariants: every file is written atomically ([`write`]); a checkpoint belongs to one
//! configuration, compared as values ([`GymConfig::same_as_toml`], the wall task's rule too),
//! and is refused for another ([`Error::OtherRun`]).

use crate::config::GymConfig;
use crate::error::Error;
use crate::space::Layout;
use gnp::{Library, Program, ProgramDocument, ValidationDocument};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
    /// Its mean over a confirmation's episodes, when its validation reached `run.stop_at` and
    /// the run confirms (`run.confirmation_episodes`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confirmation: Option<f64>,
    /// The confirmation's one-sided lower prediction bound on a test's mean
    /// ([`crate::train::lower_bound`], at the level of the run's confirmation number): the run stops when it
    /// reaches `run.stop_at`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confirmation_lower: Option<f64>,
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
    /// The champion so far with its held-out records (`run.champion = "validated"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    champion: Option<ProgramDocument>,
}

/// A checkpoint's contents with its programs loaded.
pub(crate) struct Restored {
    pub(crate) generation: u32,
    pub(crate) history: Vec<GenerationRow>,
    pub(crate) steps: u64,
    pub(crate) last_best: Option<Program>,
    /// The last best's held-out records (kept in its document).
    pub(crate) last_records: Vec<ValidationDocument>,
    pub(crate) population: Vec<Program>,
    pub(crate) champion: Option<ProgramDocument>,
}

/// Reads `out/checkpoint.json` of the run of `config` (another run's, by
/// [`GymConfig::same_as_toml`], is [`Error::OtherRun`]), its programs checked against `library`.
pub(crate) fn read_checkpoint(
    out: &Path,
    config: &GymConfig,
    library: &Library,
) -> Result<Restored, Error> {
    let path = out.join(gnprl_io::run_dir::CHECKPOINT_FILE);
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
    if !config.same_as_toml(&checkpoint.config) {
        return Err(Error::OtherRun {
            dir: out.to_path_buf(),
        });
    }
    let load = |doc: ProgramDocument| {
        doc.into_program(library)
            .map_err(|e| bad(format!("a program: {e}")))
    };
    if let Some(champion) = &checkpoint.champion {
        load(champion.clone())?;
    }
    Ok(Restored {
        generation: checkpoint.generation,
        history: checkpoint.history,
        steps: checkpoint.steps,
        last_records: checkpoint
            .last_best
            .as_ref()
            .map(|d| d.validation.clone())
            .unwrap_or_default(),
        last_best: checkpoint.last_best.map(load).transpose()?,
        population: checkpoint
            .population
            .into_iter()
            .map(load)
            .collect::<Result<Vec<_>, _>>()?,
        champion: checkpoint.champion,
    })
}

/// Writes `out/checkpoint.json`: the run of `config_toml` at `generation` (the next to
/// evaluate), with its history, steps, last best program, population and champion.
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_checkpoint(
    out: &Path,
    config_toml: &str,
    generation: u32,
    history: &[GenerationRow],
    steps: u64,
    last_best: Option<(&Program, &[ValidationDocument])>,
    population: &[Program],
    champion: Option<&ProgramDocument>,
) -> Result<(), Error> {
    let checkpoint = Checkpoint {
        format: CHECKPOINT_FORMAT.into(),
        version: CHECKPOINT_VERSION,
        config: config_toml.to_string(),
        generation,
        history: history.to_vec(),
        steps,
        last_best: last_best.map(|(program, records)| {
            let mut doc = program.to_document();
            doc.validation = records.to_vec();
            doc
        }),
        population: population.iter().map(Program::to_document).collect(),
        champion: champion.cloned(),
    };
    write(
        out.join(gnprl_io::run_dir::CHECKPOINT_FILE),
        &json(&checkpoint),
    )
}

/// `generations.csv`; the `confirmation` column only when the run confirms, so that the files
/// of runs without it keep their bytes.
pub(crate) fn generations_csv(history: &[GenerationRow], confirms: bool) -> String {
    let mut out = String::from("generation,best,mean,median,worst,validation");
    out.push_str(if confirms {
        ",confirmation,confirmation_lower\n"
    } else {
        "\n"
    });
    let cell = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for r in history {
        out.push_str(&format!(
            "{},{},{},{},{},{}",
            r.generation,
            r.best,
            r.mean,
            r.median,
            r.worst,
            cell(r.validation)
        ));
        if confirms {
            out.push(',');
            out.push_str(&cell(r.confirmation));
            out.push(',');
            out.push_str(&cell(r.confirmation_lower));
        }
        out.push('\n');
    }
    out
}

pub(crate) fn write(path: PathBuf, text: &str) -> Result<(), Error> {
    // Into the run's directory, which its claim made: one removed under the run stays removed.
    gnprl_io::write_atomic_into(&path, text.as_bytes())?;
    Ok(())
}

pub(crate) fn json<T: Serialize>(value: &T) -> String {
    let mut text = serde_json::to_string_pretty(value).expect("serialises");
    text.push('\n');
    text
}

/// Loads a program file (`best.json`) for the layout of `config`.
pub fn load_program(path: &Path, layout: &Layout) -> Result<Program, Error> {
    let text = gnprl_io::read_text(path)?;
    Program::from_json_str(&text, &layout.library()).map_err(|source| Error::Program {
        path: path.display().to_string(),
        source,
    })
}

/// The held-out records a program file (`best.json`) carries: how its trainer validated it
/// (empty for a program trained without validation).
pub fn held_out_records(path: &Path) -> Result<Vec<ValidationDocument>, Error> {
    let text = gnprl_io::read_text(path)?;
    let doc: ProgramDocument = serde_json::from_str(&text).map_err(|e| Error::Parse {
        origin: path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(doc.validation)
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
