//! A training run's directory: the one rule by which every trainer (the wall task's, the gym
//! task's native and Python-stepped ones) starts a run in a directory or resumes the run it
//! holds.
//!
//! The rule ([`claim`]): a directory holds a run once it holds `config.toml`, which a trainer
//! writes before its first generation, or a checkpoint (`checkpoint.json`, which the trainer
//! then checks against its configuration). A run is never overwritten: without `resume` a
//! directory that holds one is refused ([`RunDirError::Exists`]); with `resume`, the run it
//! holds must be of the same configuration (the trainer says what "same" is, by values, never
//! by text) or it is refused ([`RunDirError::OtherRun`]), and is then continued from its
//! checkpoint, or started again when it was killed before its first one (nothing is lost:
//! the trainer's generations are deterministic). A directory with neither file gets a new
//! run, with or without `resume`. What a killed writer left (`*.tmp`) is removed first,
//! so that a resumed run's directory is an uninterrupted one's.

use std::path::{Path, PathBuf};

use crate::{IoError, create_dir, read_text, remove_stale_temps};

/// The file whose presence makes a directory hold a run, and whose configuration is asked.
pub const CONFIG_FILE: &str = "config.toml";
/// A trainer's checkpoint: a directory that holds one holds a run, even without `config.toml`.
pub const CHECKPOINT_FILE: &str = "checkpoint.json";

/// What a trainer does in a directory it claimed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Claim {
    /// No run there yet: start one.
    New,
    /// The directory holds this configuration's run: continue it (from its checkpoint, if it
    /// has one; its finished result, if it finished).
    Resume,
}

/// Why a directory cannot take the run.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// It holds a run and the caller did not ask to resume it.
    #[error("{} already holds a run ({CONFIG_FILE})", dir.display())]
    Exists { dir: PathBuf },
    /// It holds a run of another configuration.
    #[error("{} holds a run with another configuration ({CONFIG_FILE})", dir.display())]
    OtherRun { dir: PathBuf },
    #[error(transparent)]
    Io(#[from] IoError),
}

/// Claims `dir` for a run (module docs): creates it, removes stale temporary files, and says
/// whether to start or resume. `same_config` is asked, with the text of the directory's
/// `config.toml` (when it has one), whether it is the caller's configuration.
pub fn claim(
    dir: &Path,
    resume: bool,
    same_config: impl FnOnce(&str) -> bool,
) -> Result<Claim, RunDirError> {
    create_dir(dir)?;
    remove_stale_temps(dir)?;
    let config = dir.join(CONFIG_FILE);
    let holds_config = config.is_file();
    if !holds_config && !dir.join(CHECKPOINT_FILE).exists() {
        return Ok(Claim::New);
    }
    if !resume {
        return Err(RunDirError::Exists {
            dir: dir.to_path_buf(),
        });
    }
    if holds_config && !same_config(&read_text(&config)?) {
        return Err(RunDirError::OtherRun {
            dir: dir.to_path_buf(),
        });
    }
    Ok(Claim::Resume)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_is_claimed_by_one_rule() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("run");
        // No directory, or one with neither config.toml nor a checkpoint: a new run, resume
        // or not.
        assert_eq!(claim(&dir, false, |_| unreachable!()).unwrap(), Claim::New);
        assert_eq!(claim(&dir, true, |_| unreachable!()).unwrap(), Claim::New);
        std::fs::write(dir.join(".best.json.abc123.tmp"), "half").unwrap();
        std::fs::write(dir.join(CONFIG_FILE), "seed = 1\n").unwrap();
        // A run there: refused without resume, its configuration asked with resume.
        assert!(matches!(
            claim(&dir, false, |_| true),
            Err(RunDirError::Exists { .. })
        ));
        assert!(matches!(
            claim(&dir, true, |text| text == "seed = 2\n"),
            Err(RunDirError::OtherRun { .. })
        ));
        assert_eq!(
            claim(&dir, true, |text| text == "seed = 1\n").unwrap(),
            Claim::Resume
        );
        // A checkpoint alone holds a run too (its configuration is the trainer's to check).
        let other = root.path().join("other");
        std::fs::create_dir_all(&other).unwrap();
        std::fs::write(other.join(CHECKPOINT_FILE), "{}").unwrap();
        assert!(matches!(
            claim(&other, false, |_| unreachable!()),
            Err(RunDirError::Exists { .. })
        ));
        assert_eq!(
            claim(&other, true, |_| unreachable!()).unwrap(),
            Claim::Resume
        );
        // The killed writer's temporary file is gone.
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from(CONFIG_FILE)]);
    }
}
