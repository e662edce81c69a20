//! Laying keys over a configuration: the one way every layer does it — a `--config` file over a
//! preset, a sweep's `[set]` and `[grid]` over its base.
//!
//! A key is a dotted configuration path (`learning.alpha`, `task.arena`) or one of the
//! [`PSEUDO_KEYS`], which set several paths at once the way the command-line flags do:
//! `subnodes` (a number or `"adaptive"`, as `train -m`) and `population` (which keeps the
//! paper's split of the population, as `--population`).
//!
//! Invariants: a key that names no configuration value is an error naming it, never ignored; an
//! integer given for a floating-point key means that number; a pseudo-key may not silently undo
//! a key given beside it. The result is not validated here: the caller validates what it ends
//! with, so that a key may hold a value only valid together with another.

use super::{ExperimentConfig, Subnodes};
use thiserror::Error;

/// Keys that are not configuration paths; see the module documentation.
pub const PSEUDO_KEYS: [&str; 2] = ["subnodes", "population"];

/// The configuration's sections, for error messages.
const SECTIONS: &str =
    "run, task, program, timing, learning, evolution, episode, sim, test, adaptive";

/// A key and its value: the sweep's.
pub use gnprl_sweep::KeyValue;

/// Why keys could not be laid over a configuration. Messages start with the key.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KeyError {
    #[error("{key}: no configuration section {section:?} (sections: {SECTIONS}; or {})", PSEUDO_KEYS.join(", "))]
    NoSection { key: String, section: String },
    #[error("{key}: not a configuration key (see config.toml in a run directory for them all, or use {})", PSEUDO_KEYS.join(", "))]
    NoKey { key: String },
    #[error("{key}: {value} is not {}", if key == "subnodes" { "a number of subnodes (1, 2, ...) or \"adaptive\"" } else { "a population size (1, 2, ...)" })]
    BadPseudo { key: String, value: String },
    /// A value of the wrong type (the TOML reader's message).
    #[error("{0}")]
    Type(String),
    #[error("{key} = {value} is overridden by {} (they set {key} themselves); sweep one or the other", PSEUDO_KEYS.join(" / "))]
    Overridden { key: String, value: String },
}

/// `(dotted key, value)` for every leaf of a table that is not itself a table, in the table's
/// order: the sweep's reading of `[set]` and `[grid]`, used for `--config` files too.
pub use gnprl_sweep::flatten;

impl ExperimentConfig {
    /// This configuration with `keys` laid over it (see the module documentation); not
    /// validated.
    pub fn with_keys(&self, keys: &[KeyValue]) -> Result<ExperimentConfig, KeyError> {
        let mut table = self.to_table();
        let mut pseudo = Vec::new();
        for (key, value) in keys {
            if PSEUDO_KEYS.contains(&key.as_str()) {
                pseudo.push((key, value));
                continue;
            }
            set_path(&mut table, key, value)?;
        }
        let mut config: ExperimentConfig = table
            .try_into()
            .map_err(|e: toml::de::Error| KeyError::Type(e.message().to_string()))?;
        let any_pseudo = !pseudo.is_empty();
        for (key, value) in pseudo {
            match (key.as_str(), value) {
                ("subnodes", v) => {
                    config.program.subnodes = v
                        .clone()
                        .try_into::<Subnodes>()
                        .map_err(|_| bad_pseudo(key, value))?
                }
                ("population", toml::Value::Integer(n))
                    if (1..=i64::from(u32::MAX)).contains(n) =>
                {
                    config.set_population(*n as u32)
                }
                _ => return Err(bad_pseudo(key, value)),
            }
        }
        // `subnodes` and `population` set several keys; one given explicitly beside them must
        // keep its value, or two grid points would differ in name only.
        if !any_pseudo {
            return Ok(config);
        }
        let result = config.to_table();
        for (key, value) in keys {
            if !PSEUDO_KEYS.contains(&key.as_str()) && !same_value(get_path(&result, key), value) {
                return Err(KeyError::Overridden {
                    key: key.clone(),
                    value: value.to_string(),
                });
            }
        }
        Ok(config)
    }

    /// The configuration as a TOML table (what `config.toml` holds, parsed).
    pub(crate) fn to_table(&self) -> toml::Table {
        toml::from_str(&self.to_toml()).expect("a configuration reads back")
    }
}

fn bad_pseudo(key: &str, value: &toml::Value) -> KeyError {
    KeyError::BadPseudo {
        key: key.to_string(),
        value: value.to_string(),
    }
}

/// Sets the dotted `key` of `table`, which must already hold it ([`gnprl_sweep::set_key`]); every
/// key is in a section.
fn set_path(table: &mut toml::Table, key: &str, value: &toml::Value) -> Result<(), KeyError> {
    let no_key = || KeyError::NoKey {
        key: key.to_string(),
    };
    if !key.contains('.') {
        return Err(no_key());
    }
    gnprl_sweep::set_key(table, key, value).map_err(|e| match e {
        gnprl_sweep::KeyPathError::NoSection(section) => KeyError::NoSection {
            key: key.to_string(),
            section,
        },
        gnprl_sweep::KeyPathError::NoKey => no_key(),
    })
}

fn get_path<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let parts: Vec<&str> = key.split('.').collect();
    let (leaf, sections) = parts.split_last().expect("split yields one part");
    let mut node = Some(table);
    for part in sections {
        node = node.and_then(|t| t.get(*part)).and_then(|v| v.as_table());
    }
    node.and_then(|t| t.get(*leaf))
}

fn same_value(now: Option<&toml::Value>, given: &toml::Value) -> bool {
    let same_float = |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan());
    match (now, given) {
        (Some(toml::Value::Float(a)), toml::Value::Integer(b)) => same_float(*a, *b as f64),
        (Some(toml::Value::Float(a)), toml::Value::Float(b)) => same_float(*a, *b),
        (Some(a), b) => a == b,
        (None, _) => false,
    }
}
