//! [`ConfigError`]: a configuration value out of its allowed range, in a module of its own so
//! that every part of the configuration (`config`, `adaptive`) can return it without importing
//! the others.

use thiserror::Error;

/// A configuration value out of its allowed range. The message names the key and the value.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{key} = {value}: {expected}")]
pub struct ConfigError {
    /// Dotted key, e.g. `learning.alpha`.
    pub key: String,
    pub value: String,
    pub expected: String,
}

impl ConfigError {
    pub fn new(key: &str, value: impl ToString, expected: impl Into<String>) -> Self {
        ConfigError {
            key: key.to_string(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}
