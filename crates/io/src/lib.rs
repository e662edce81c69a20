//! # gnprl-io — the workspace's one way to write and read files
//!
//! Every crate of the workspace that writes a file (results, checkpoints, pictures) writes it
//! through [`write_atomic`] (and most read text through [`read_text`]), so that these promises
//! hold everywhere:
//!
//! * **No partial file.** A file is written to a temporary sibling, flushed to disk and renamed
//!   over its name. An interrupted writer leaves at most a `*.tmp` file, never half a result.
//! * **No shared temporary file.** The temporary name is created exclusively (`O_EXCL`, by the
//!   `tempfile` crate) with a random part, so two writers of the same file — threads, processes,
//!   or hosts sharing a directory — never write into each other's temporary file; the last rename
//!   wins, and both write whole files.
//! * **Errors name the path** ([`IoError`]).
//!
//! Temporary files are named `.NAME.XXXXXX.tmp`: hidden, and recognisable by
//! [`remove_stale_temps`].
//!
//! ## Where to start
//! * [`write_atomic`] — a whole file or none, missing parent directories created;
//!   [`write_atomic_into`] — the same into a directory that must exist (a run's files).
//! * [`read_text`] — a UTF-8 text file.
//! * [`IoError`] — every function's error; [`IoError::is_bad_input`] tells the caller's mistake
//!   from the machine's.
//! * [`remove_stale_temps`] — what killed writers left in a directory.
//! * [`run_dir::claim`] — the one rule by which a trainer starts or resumes the run a directory
//!   holds.

pub mod run_dir;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// An IO failure with the path it concerns.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct IoError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

impl IoError {
    pub fn new(path: &Path, source: std::io::Error) -> IoError {
        IoError {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Whether the failure is the caller's input (a missing file, a directory where a file was
    /// expected, unreadable or invalid data) rather than the machine's.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self.source.kind(),
            std::io::ErrorKind::NotFound
                | std::io::ErrorKind::IsADirectory
                | std::io::ErrorKind::InvalidData
                | std::io::ErrorKind::PermissionDenied
        )
    }
}

/// Reads a UTF-8 text file; a directory or a missing file is an error naming the path.
pub fn read_text(path: &Path) -> Result<String, IoError> {
    if path.is_dir() {
        return Err(IoError::new(
            path,
            std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "is a directory, expected a file",
            ),
        ));
    }
    fs::read_to_string(path).map_err(|e| IoError::new(path, e))
}

/// Writes `bytes` to `path` atomically (see the crate documentation), creating missing parent
/// directories. The file gets the permissions `File::create` would give it (0666 less the umask),
/// not the private 0600 of a temporary file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let parent = parent_of(path);
    fs::create_dir_all(parent).map_err(|e| IoError::new(parent, e))?;
    write_atomic_into(path, bytes)
}

/// [`write_atomic`] into a directory that must exist: a missing one is an error, never made
/// again. A run writes its files so once its directory is made (`run_dir::claim`), so that a
/// directory removed under a running run (by its user, or by a worker's orphan watch) stays
/// removed.
pub fn write_atomic_into(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let parent = parent_of(path);
    let name = path
        .file_name()
        .ok_or_else(|| {
            IoError::new(
                path,
                std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"),
            )
        })?
        .to_string_lossy()
        .into_owned();
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(fs::Permissions::from_mode(0o666));
    }
    let mut temp = builder
        .tempfile_in(parent)
        .map_err(|e| IoError::new(path, e))?;
    temp.write_all(bytes)
        .and_then(|()| temp.as_file().sync_all())
        .map_err(|e| IoError::new(path, e))?;
    // On failure the temporary file is dropped, and so removed.
    temp.persist(path)
        .map_err(|e| IoError::new(path, e.error))?;
    Ok(())
}

/// The directory a file is written in (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Creates a directory and its parents.
pub fn create_dir(path: &Path) -> Result<(), IoError> {
    fs::create_dir_all(path).map_err(|e| IoError::new(path, e))
}

/// Whether `name` is one of [`write_atomic`]'s temporary files (or an older version's
/// `NAME.<host>.<pid>.<n>.tmp` / `NAME.tmp`): every `*.tmp` name counts.
pub fn is_temp_name(name: &str) -> bool {
    name.ends_with(".tmp")
}

/// Removes temporary files that a killed writer left in `dir` (not in its subdirectories). Only
/// for a directory no other live process writes to: a temporary file there holds nothing a
/// result needs, since it was never renamed into place.
pub fn remove_stale_temps(dir: &Path) -> Result<(), IoError> {
    let entries = match fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(IoError::new(dir, e)),
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let temp = path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(is_temp_name);
        if temp && path.is_file() {
            match fs::remove_file(&path) {
                Ok(()) => {}
                // Another cleaner or the writer's own rename got there first.
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(IoError::new(&path, e)),
            }
        }
    }
    Ok(())
}

/// This machine's host name (`unknown` if it cannot be read), with characters that do not belong
/// in a file name replaced by `_`.
pub fn host_name() -> String {
    let name = fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into());
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_write_replaces_the_file_whole_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/a.txt");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(read_text(&path).unwrap(), "second");
        assert_eq!(names(&dir.path().join("sub")), ["a.txt"]);
    }

    #[cfg(unix)]
    #[test]
    fn written_files_are_readable_by_others_like_file_create_makes_them() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let ours = dir.path().join("atomic");
        let plain = dir.path().join("plain");
        write_atomic(&ours, b"x").unwrap();
        fs::File::create(&plain).unwrap();
        let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&ours), mode(&plain));
    }

    /// Regression: the plot crate wrote every picture through `NAME.tmp`, so two processes
    /// drawing the same picture could rename each other's half-written file into place.
    #[test]
    fn many_writers_of_one_file_never_share_a_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("shared.bin");
        std::thread::scope(|s| {
            for t in 0..8u8 {
                let path = &path;
                s.spawn(move || {
                    let bytes = vec![t; 64 * 1024];
                    for _ in 0..20 {
                        write_atomic(path, &bytes).unwrap();
                    }
                });
            }
        });
        let bytes = fs::read(&path).unwrap();
        assert_eq!(bytes.len(), 64 * 1024);
        assert!(bytes.iter().all(|&b| b == bytes[0]), "a torn file");
        assert_eq!(names(dir.path()), ["shared.bin"]);
    }

    #[test]
    fn errors_name_the_path_and_say_whether_the_input_is_at_fault() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("missing.toml");
        let e = read_text(&missing).unwrap_err();
        assert!(e.to_string().contains("missing.toml"), "{e}");
        assert!(e.is_bad_input());
        let e = read_text(dir.path()).unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        assert!(e.is_bad_input());
    }

    #[test]
    fn stale_temporary_files_are_removed_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        fs::write(dir.path().join(".a.txt.Xy12Ab.tmp"), "half").unwrap();
        fs::write(dir.path().join("b.txt.host.12.0.tmp"), "half").unwrap();
        fs::write(dir.path().join("keep.txt"), "whole").unwrap();
        fs::create_dir(dir.path().join("d.tmp")).unwrap();
        remove_stale_temps(dir.path()).unwrap();
        assert_eq!(names(dir.path()), ["d.tmp", "keep.txt"]);
        remove_stale_temps(&dir.path().join("absent")).unwrap();
    }

    #[test]
    fn host_names_are_safe_in_file_names() {
        let h = host_name();
        assert!(!h.is_empty());
        assert!(
            h.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '.' || c == '_')
        );
    }
}
