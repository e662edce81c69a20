//! [`Error`]: everything that can go wrong in this crate, each message naming the field, the
//! value, the file or the environment and step at fault. [`Error::is_bad_input`] tells the
//! caller's input (exit code 2 in the CLI) from a failure while running.

use std::path::PathBuf;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum Error {
    /// An unknown id, or an action the environment refuses.
    #[error("{0}")]
    EnvSetup(#[from] gnprl_envs::EnvError),
    /// The environment failed while a program ran it.
    #[error("{env}: {source}")]
    Env {
        env: String,
        source: gnprl_envs::EnvError,
    },
    /// An episode ended on an error of the environment (a refused action, a NaN or infinite
    /// observation): the message names the environment and the step.
    #[error("episode with seed {seed}: {message}")]
    Episode { seed: u64, message: String },
    #[error("{0}")]
    Config(gnp::ConfigError),
    #[error("{key} = {value}: expected {expected}")]
    Option {
        key: &'static str,
        value: String,
        expected: &'static str,
    },
    #[error("{origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("fault schedule {schedule:?}, entry {entry:?}: expected {expected}")]
    Schedule {
        schedule: String,
        entry: String,
        expected: String,
    },
    #[error("feature order {order:?}: expected {expected}")]
    Order { order: String, expected: String },
    #[error(
        "{env}: action dimension {dimension} is unbounded, so no grid of values can be laid over it"
    )]
    UnboundedAction { env: String, dimension: usize },
    /// An environment stepped from outside gave a value no episode can go on from (a NaN or
    /// infinite observation or reward, an observation of the wrong size): the message names the
    /// environment, the value, and where it came (the steps its episode had taken, its seed).
    #[error("env {env}: {problem}, after {} of the episode with seed {seed} (slot {slot})", steps_text(*steps))]
    Misbehaved {
        env: String,
        problem: String,
        steps: u32,
        seed: u64,
        slot: usize,
    },
    /// A space declares more than a layout can hold (checked before anything is made from it).
    #[error("env {env}: the {role} space {space} {size}; gnprl takes at most {limit} ({why})")]
    SpaceTooLarge {
        env: String,
        role: &'static str,
        space: String,
        size: String,
        limit: u64,
        why: &'static str,
    },
    #[error("a layout made for {layout} cannot drive {env}")]
    LayoutMismatch { env: String, layout: String },
    #[error("{path}: {source}")]
    Program {
        path: String,
        source: gnp::LoadError,
    },
    #[error("{path}: {message}")]
    Checkpoint { path: PathBuf, message: String },
    #[error(
        "{dir} holds a run with another configuration (its config.toml holds other values): choose another output directory, or resume the run with its own configuration"
    )]
    OtherRun { dir: PathBuf },
    #[error(
        "{dir} already holds a run (config.toml): resume it (--resume on the command line, resume=True in Python), or choose another output directory"
    )]
    Exists { dir: PathBuf },
    #[error(transparent)]
    Io(#[from] gnprl_io::IoError),
    #[error(transparent)]
    Graph(#[from] gnp_graph::GraphError),
    #[error(
        "{env} runs outside gnprl (trained by gnprl.evolve in Python): play it from Python, where its environment is"
    )]
    External { env: String },
    /// The environments a caller steps failed (an exception in Python): the caller's own error,
    /// which it keeps and raises itself.
    #[error("env {env}: {message}")]
    Pool { env: String, message: String },
    #[error("interrupted")]
    Interrupted,
}

impl Error {
    /// Whether the error is the caller's input (a bad id, key, value, schedule or file) rather
    /// than a failure while running.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Error::EnvSetup(_)
                | Error::Config(_)
                | Error::Option { .. }
                | Error::Parse { .. }
                | Error::Schedule { .. }
                | Error::Order { .. }
                | Error::UnboundedAction { .. }
                | Error::SpaceTooLarge { .. }
                | Error::Misbehaved { .. }
                | Error::LayoutMismatch { .. }
                | Error::Program { .. }
                | Error::OtherRun { .. }
                | Error::Exists { .. }
                | Error::External { .. }
        )
    }
}

/// "1 step", "3 steps": the steps an episode had taken when something happened (one number for
/// the event, whether the environment counts its steps from 0 or from 1).
pub fn steps_text(steps: u32) -> String {
    if steps == 1 {
        "1 step".into()
    } else {
        format!("{steps} steps")
    }
}

/// The run directory's refusals (gnprl_io::run_dir), in this crate's words.
impl From<gnprl_io::run_dir::RunDirError> for Error {
    fn from(e: gnprl_io::run_dir::RunDirError) -> Error {
        use gnprl_io::run_dir::RunDirError;
        match e {
            RunDirError::Exists { dir } => Error::Exists { dir },
            RunDirError::OtherRun { dir } => Error::OtherRun { dir },
            RunDirError::Io(e) => Error::Io(e),
        }
    }
}
