//! The sweep's own errors: a plan or run file that is not what it should be, a selection of runs
//! that the plan does not have, a scheduler's environment that makes no sense. A task's errors
//! are its own type ([`crate::Task::Error`]), which every sweep error converts into.
//!
//! [`Invalid`] is what a task's [`crate::Task::validate`] and a report's
//! [`crate::Report::check`] return: a rule a configuration or a plan breaks.
//!
//! Invariant: every message names the file, variable or value at fault.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum Error {
    #[error(transparent)]
    Io(#[from] gnprl_io::IoError),
    /// A file of the sweep that is not what it should be: `plan.json`, `result.json`, a run's
    /// configuration.
    #[error("{path}: {message}")]
    InFile { path: String, message: String },
    /// A run index the plan does not have (`--index`, a scheduler's task id).
    #[error("run index {index}: the sweep has runs 0..={}", total.saturating_sub(1))]
    NoSuchRun { index: usize, total: usize },
    /// A scheduler's environment variable that does not select runs.
    #[error("environment variable {variable}={value}: {expected}")]
    Environment {
        variable: &'static str,
        value: String,
        expected: String,
    },
    /// A picture of the merge could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] gnprl_plot::PlotError),
}

impl Error {
    /// Whether the error is the user's input rather than the machine's.
    pub fn is_bad_input(&self) -> bool {
        match self {
            Error::Io(e) => e.is_bad_input(),
            Error::InFile { .. } | Error::NoSuchRun { .. } | Error::Environment { .. } => true,
            Error::Plot(e) => e.is_bad_input(),
        }
    }

    pub(crate) fn in_file(path: &std::path::Path, message: impl Into<String>) -> Error {
        Error::InFile {
            path: path.display().to_string(),
            message: message.into(),
        }
    }
}

/// A configuration or a plan that breaks one of its rules; the message names the key and the
/// value (`subnodes = 0: expected at least 1`).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{message}")]
pub struct Invalid {
    /// What is wrong, naming the key and the value.
    pub message: String,
}

impl From<String> for Invalid {
    fn from(message: String) -> Invalid {
        Invalid { message }
    }
}

/// A name that is none of the ones a setting takes (`fault mode "blur": expected zero, freeze or
/// noise`): what the `FromStr` of a named choice returns.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{what} {value:?}: expected {expected}")]
pub struct UnknownName {
    /// What the name names (`fault mode`, `size`).
    pub what: &'static str,
    /// The name given.
    pub value: String,
    /// The names it may be, in words.
    pub expected: &'static str,
}

impl From<&str> for Invalid {
    fn from(message: &str) -> Invalid {
        Invalid {
            message: message.to_string(),
        }
    }
}
