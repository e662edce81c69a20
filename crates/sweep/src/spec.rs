//! [`SweepSpec`]: a sweep as the user writes it (`SWEEP.toml`): the base configuration (a preset
//! and a file), fixed keys (`[set]`), the grid (`[grid]`), runs per grid point, the master seed,
//! the report it asks for, and the task's own keys (its tests), kept in the order written.
//!
//! A spec is only read here; [`SweepSpec::plan`] ([`crate::expand`]) expands and checks it into
//! a plan for a task.

use crate::error::Error;
use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::path::Path;

/// A sweep as the user writes it (`SWEEP.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// A name for the report. Default "sweep".
    #[serde(default = "default_name")]
    pub name: String,
    /// The task the sweep trains; a spec without one is for the task that plans it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task: Option<String>,
    /// Start from a preset's configuration instead of the task's defaults.
    #[serde(default)]
    pub preset: Option<String>,
    /// A configuration file (relative to the spec) laid over the preset.
    #[serde(default)]
    pub base: Option<String>,
    /// The master seed every run's seed derives from. Default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Runs per grid point. Default 1.
    #[serde(default = "default_runs")]
    pub runs: u32,
    /// The task's own keys (which tests every trained program gets), in the order written.
    #[serde(flatten)]
    pub section: Section,
    /// Fixed configuration keys (`"evolution.generations" = 50` or `[set.evolution]` tables).
    #[serde(default)]
    pub set: toml::Table,
    /// The grid: configuration key → list of values.
    #[serde(default)]
    pub grid: toml::Table,
    /// A report the task's layer registered (`"paper"`): merging also writes it.
    #[serde(default)]
    pub report: Option<String>,
}

fn default_name() -> String {
    "sweep".into()
}
fn default_seed() -> u64 {
    1
}
fn default_runs() -> u32 {
    1
}

impl SweepSpec {
    /// Parses a spec; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<SweepSpec, Error> {
        toml::from_str(text).map_err(|e| Error::InFile {
            path: origin.to_string(),
            message: e.to_string(),
        })
    }

    /// The spec as TOML (what `sweep.toml` holds).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a sweep spec serialises")
    }

    /// The `base` file, relative to `spec_dir`.
    pub fn base_path(&self, spec_dir: &Path) -> Option<std::path::PathBuf> {
        self.base.as_ref().map(|b| spec_dir.join(b))
    }
}

/// The task's keys of a spec, in the order written (a [`toml::Table`] would sort them).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Section(pub Vec<(String, toml::Value)>);

impl Section {
    /// The keys as a table, for the task to read with its own (strict) types.
    pub fn to_table(&self) -> toml::Table {
        self.0.iter().cloned().collect()
    }
}

impl Serialize for Section {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (key, value) in &self.0 {
            map.serialize_entry(key, value)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for Section {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Section, D::Error> {
        struct SectionVisitor;
        impl<'de> Visitor<'de> for SectionVisitor {
            type Value = Section;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("the task's keys")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Section, A::Error> {
                let mut entries = Vec::new();
                while let Some((key, value)) = map.next_entry::<String, toml::Value>()? {
                    entries.push((key, value));
                }
                Ok(Section(entries))
            }
        }
        deserializer.deserialize_map(SectionVisitor)
    }
}
