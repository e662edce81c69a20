//! Selecting a process's share of a sweep: one run (`--index`), a shard (`--shard K/N`), or what
//! a scheduler hands the process through its environment (a Slurm array task, a Kubernetes
//! Indexed Job pod).
//!
//! Invariant: the shards K/N for K = 0..N cover every run exactly once (shard K holds the runs
//! with `i mod N = K`), whatever the plan's size.

use crate::error::Error;
use std::fmt::Write as _;

/// Which runs of a plan a process takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// The run with this index.
    Index(usize),
    /// Runs `i` with `i mod count = shard`.
    Shard { shard: usize, count: usize },
}

impl Selection {
    pub const ALL: Selection = Selection::Shard { shard: 0, count: 1 };

    /// Parses `K/N` (`--shard`).
    pub fn parse_shard(text: &str) -> Result<Selection, crate::Invalid> {
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| format!("{text:?}: expected K/N, e.g. 0/4"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| format!("{text:?}: K is not a number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("{text:?}: N is not a number"))?;
        if n == 0 || k >= n {
            return Err(format!("{text:?}: expected 0 <= K < N").into());
        }
        Ok(Selection::Shard { shard: k, count: n })
    }

    /// The selection a scheduler hands this process through its environment, if any:
    /// * Slurm job array: task `SLURM_ARRAY_TASK_ID` is shard K/N with K the task id and
    ///   N = `SLURM_ARRAY_TASK_MAX` + 1 (else `SLURM_ARRAY_TASK_COUNT`), so `--array=0-(R-1)`
    ///   runs run i as task i, a smaller array spreads the runs round-robin, and resubmitting
    ///   the unfinished indices `status` lists (`--array=3,7`) covers exactly them: each is at
    ///   most the array's max, so it is the first run of its shard, and the shard's later runs
    ///   are finished (and skipped);
    /// * Kubernetes Indexed Job: `JOB_COMPLETION_INDEX` is shard K of `GNPRL_SHARDS`, or the run
    ///   index when `GNPRL_SHARDS` is unset.
    ///
    /// `var` reads a variable (a parameter so tests need not touch the process environment).
    pub fn from_env(var: impl Fn(&str) -> Option<String>) -> Result<Option<Selection>, Error> {
        let env = |variable: &'static str, value: String, expected: String| Error::Environment {
            variable,
            value,
            expected,
        };
        let number = |name: &'static str| -> Result<Option<usize>, Error> {
            match var(name) {
                None => Ok(None),
                Some(text) => text
                    .trim()
                    .parse()
                    .map(Some)
                    .map_err(|_| env(name, format!("{text:?}"), "expected a number".into())),
            }
        };
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let count = match number("SLURM_ARRAY_TASK_MAX")? {
                Some(max) => Some(max.checked_add(1).ok_or_else(|| {
                    env(
                        "SLURM_ARRAY_TASK_MAX",
                        max.to_string(),
                        "too large for an array".into(),
                    )
                })?),
                None => number("SLURM_ARRAY_TASK_COUNT")?,
            };
            return Ok(Some(match count {
                Some(count) if id < count => Selection::Shard { shard: id, count },
                Some(count) => {
                    return Err(env(
                        "SLURM_ARRAY_TASK_ID",
                        id.to_string(),
                        format!("expected an id below the array's size {count}"),
                    ));
                }
                None => Selection::Index(id),
            }));
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            return Ok(Some(match number("GNPRL_SHARDS")? {
                Some(0) => {
                    return Err(env(
                        "GNPRL_SHARDS",
                        "0".into(),
                        "expected at least 1".into(),
                    ));
                }
                Some(count) if index < count => Selection::Shard {
                    shard: index,
                    count,
                },
                Some(count) => {
                    return Err(env(
                        "JOB_COMPLETION_INDEX",
                        index.to_string(),
                        format!("expected an index below GNPRL_SHARDS={count}"),
                    ));
                }
                None => Selection::Index(index),
            }));
        }
        Ok(None)
    }

    /// The indices of a plan of `total` runs this selection takes, in order.
    pub fn indices(self, total: usize) -> Result<Vec<usize>, Error> {
        match self {
            Selection::Index(i) if i < total => Ok(vec![i]),
            Selection::Index(index) => Err(Error::NoSuchRun { index, total }),
            Selection::Shard { shard, count } => Ok((shard..total).step_by(count).collect()),
        }
    }
}

impl std::fmt::Display for Selection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Selection::Index(i) => write!(f, "run {i}"),
            Selection::Shard { shard, count } => write!(f, "shard {shard}/{count}"),
        }
    }
}

/// `3-5,9`: indices as ranges, the form `sbatch --array` takes.
pub fn ranges(indices: &[usize]) -> String {
    let mut out = String::new();
    let mut i = 0;
    while i < indices.len() {
        let mut j = i;
        while j + 1 < indices.len() && indices[j + 1] == indices[j] + 1 {
            j += 1;
        }
        if !out.is_empty() {
            out.push(',');
        }
        if j > i {
            let _ = write!(out, "{}-{}", indices[i], indices[j]);
        } else {
            let _ = write!(out, "{}", indices[i]);
        }
        i = j + 1;
    }
    out
}
