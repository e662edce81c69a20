//! The library's error type. Every variant names the file, key or value at fault, so the binary
//! can print it as one line and exit with code 2 (bad input) or 1 (anything else).

use std::path::{Path, PathBuf};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum Error {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Toml { path: String, message: String },
    #[error("{0}")]
    Config(#[from] gnp::ConfigError),
    /// The simulator's section of a configuration.
    #[error("sim.{0}")]
    Sim(khepera::SimConfigError),
    /// A command-line flag with a value it cannot take.
    #[error("{flag} {value}: {expected}")]
    Flag {
        flag: &'static str,
        value: String,
        expected: String,
    },
    /// A name that is not one of the known ones (a preset, an experiment size).
    #[error("{what} {name:?}: expected {expected}")]
    UnknownName {
        what: &'static str,
        name: String,
        expected: String,
    },
    /// A configuration of the paper's experiment (its column name) is not valid as the preset,
    /// `--config` and the flags make it; `message` names the key and the value.
    #[error("{message} (configuration {configuration}, from the preset, --config and the flags)")]
    Configuration {
        configuration: String,
        message: String,
    },
    /// A configuration that is not valid, and where its values came from (the flags, a file).
    #[error("{error} ({origin})")]
    Layered { error: Box<Error>, origin: String },
    /// `--subnodes` names a configuration twice.
    #[error("--subnodes lists {configuration} twice: each configuration may appear once")]
    DuplicateConfiguration { configuration: String },
    /// An output directory that already holds a run, and the caller did not ask to resume it.
    #[error("{} already holds {}; pass --resume to {}, or choose another --out", dir.display(), if *finished { "a finished run" } else { "a run" }, if *finished { "use it" } else { "continue it" })]
    RunExists { dir: PathBuf, finished: bool },
    /// An output file whose name says another format than the one written.
    #[error("{}: {expected}", path.display())]
    OutputName {
        path: PathBuf,
        expected: &'static str,
    },
    /// A test that ran no episode where one was to be shown.
    #[error("{scenario}: the test ran no episode")]
    NoEpisode { scenario: String },
    /// Node executions counted for a program they do not belong to.
    #[error(
        "{unmatched} of the episode's {executions} node executions name a node, subnode or branch the program ({shape}) does not have"
    )]
    ForeignUsage {
        unmatched: u64,
        executions: usize,
        shape: String,
    },
    /// Runs of an experiment that did not finish (listed as ranges of their indices).
    #[error("runs {runs} did not finish")]
    RunsMissing { runs: String },
    #[error("{path}: {message}")]
    InFile { path: String, message: String },
    #[error("{}", arena_message(spec, source))]
    Arena {
        spec: String,
        source: khepera::ArenaError,
    },
    #[error("{path}: {source}")]
    Program {
        path: String,
        source: gnp::LoadError,
    },
    #[error("{0}")]
    Plot(#[from] gnprl_plot::PlotError),
    /// A program's graph could not be made or written ([`gnp_graph`]).
    #[error("{0}")]
    Graph(#[from] gnp_graph::GraphError),
    /// Runs of an experiment failed after their input was checked (each run's `error.txt` says
    /// why): the machine's fault, not the input's.
    #[error("{0}")]
    RunsFailed(String),
    /// A sweep's own file or selection is at fault ([`gnprl_sweep`]).
    #[error(transparent)]
    Sweep(gnprl_sweep::Error),
    /// A sweep spec cannot be planned; the message is in the spec's terms.
    #[error(transparent)]
    Plan(Box<gnprl_sweep::PlanError<Error>>),
    #[error("interrupted")]
    Interrupted,
}

impl From<gnprl_sweep::Error> for Error {
    fn from(e: gnprl_sweep::Error) -> Error {
        match e {
            gnprl_sweep::Error::Io(e) => e.into(),
            gnprl_sweep::Error::InFile { path, message } => Error::InFile { path, message },
            gnprl_sweep::Error::Plot(e) => Error::Plot(e),
            other => Error::Sweep(other),
        }
    }
}

impl From<gnprl_sweep::PlanError<Error>> for Error {
    fn from(e: gnprl_sweep::PlanError<Error>) -> Error {
        Error::Plan(Box::new(e))
    }
}

impl From<gnprl_io::IoError> for Error {
    fn from(e: gnprl_io::IoError) -> Error {
        Error::Io {
            path: e.path,
            source: e.source,
        }
    }
}

impl Error {
    /// Whether the error is the user's input (exit code 2) rather than the machine's.
    pub fn is_bad_input(&self) -> bool {
        match self {
            Error::Io { source, .. } => matches!(
                source.kind(),
                std::io::ErrorKind::NotFound
                    | std::io::ErrorKind::IsADirectory
                    | std::io::ErrorKind::InvalidData
                    | std::io::ErrorKind::PermissionDenied
            ),
            Error::Toml { .. }
            | Error::Config(_)
            | Error::Sim(_)
            | Error::Flag { .. }
            | Error::UnknownName { .. }
            | Error::Configuration { .. }
            | Error::DuplicateConfiguration { .. }
            | Error::Layered { .. }
            | Error::RunExists { .. }
            | Error::OutputName { .. }
            | Error::InFile { .. }
            | Error::Arena { .. }
            | Error::Program { .. }
            | Error::Plan(_) => true,
            Error::Sweep(e) => e.is_bad_input(),
            // The picture's path or size is what the user asked for; a failed write is not.
            Error::Plot(e) | Error::Graph(gnp_graph::GraphError::Plot(e)) => e.is_bad_input(),
            Error::Graph(gnp_graph::GraphError::UnsupportedExtension { .. }) => true,
            Error::Graph(_) | Error::RunsFailed(_) | Error::Interrupted => false,
            // Exit code 2 as before these had variants of their own.
            Error::RunsMissing { .. } | Error::NoEpisode { .. } | Error::ForeignUsage { .. } => {
                true
            }
        }
    }

    /// The same error, prefixed with the file it came from.
    pub fn in_file(self, path: &str) -> Error {
        match self {
            e @ (Error::Config(_) | Error::Sim(_) | Error::UnknownName { .. } | Error::Plan(_)) => {
                Error::InFile {
                    path: path.to_string(),
                    message: e.to_string(),
                }
            }
            other => other,
        }
    }

    pub fn io(path: &Path, source: std::io::Error) -> Error {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

/// An arena error with the spec in front, unless the error already names it.
fn arena_message(spec: &str, source: &khepera::ArenaError) -> String {
    match source {
        khepera::ArenaError::NotFound { .. } => source.to_string(),
        _ => format!("arena {spec}: {source}"),
    }
}
