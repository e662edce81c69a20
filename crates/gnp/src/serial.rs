//! A program as a versioned JSON document (strings in, strings out: the caller does the IO).
//!
//! Invariants: `from_json_str(to_json_string(p)) == p` bit for bit (Q values included; serde_json's
//! `float_roundtrip` parses floats exactly); a document of another format or version, or one that
//! does not describe a valid program for the given library, is rejected with an error saying why.

use crate::program::{NodeId, NodeKind, Program, ProgramError};
use crate::task::Library;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The `format` field of every program document.
pub const FORMAT_NAME: &str = "gnprl-program";
/// The version this crate writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// Why a document could not be loaded.
#[derive(Debug, Error)]
pub enum LoadError {
    #[error("not valid JSON for a program: {0}")]
    Json(#[from] serde_json::Error),
    #[error("format is {found:?}, expected {FORMAT_NAME:?}")]
    WrongFormat { found: String },
    #[error("format version {found} is not supported (this build reads version {FORMAT_VERSION})")]
    WrongVersion { found: u32 },
    #[error("invalid program: {0}")]
    Invalid(#[from] ProgramError),
}

/// One subnode as written to JSON.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubnodeDocument {
    pub function: u32,
    pub param: i32,
    pub q: f64,
    /// One target for a processing subnode, `branches` for a judgment subnode.
    pub next: Vec<u32>,
}

/// One judgment or processing node as written to JSON.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeDocument {
    pub id: u32,
    /// "judgment" or "processing" (informative; the id decides).
    pub kind: String,
    pub subnodes: Vec<SubnodeDocument>,
}

/// The JSON form of a [`Program`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgramDocument {
    pub format: String,
    pub version: u32,
    pub judgment_nodes: u32,
    pub processing_nodes: u32,
    pub subnodes: u32,
    pub branches: u32,
    /// The start node's connection.
    pub start: u32,
    pub nodes: Vec<NodeDocument>,
    /// How the program scored on held-out episodes when its trainer chose it (written by the
    /// trainer, ignored when the program is loaded; absent in documents without it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub validation: Vec<ValidationDocument>,
}

/// One held-out evaluation of a program: which episodes, in which test mode, and the mean and
/// sample standard deviation of their returns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidationDocument {
    /// What this evaluation was for, e.g. "validation" or "confirmation".
    pub role: String,
    /// The episodes' seeds are `first_seed .. first_seed + episodes`.
    pub first_seed: u64,
    pub episodes: u32,
    /// The test mode the episodes were played in, e.g. "adapting".
    pub mode: String,
    pub mean: f64,
    pub sd: f64,
    /// The generation whose best program this was.
    pub generation: u32,
}

#[derive(Deserialize)]
struct Header {
    format: Option<String>,
    version: Option<u32>,
}

impl ProgramDocument {
    /// Pretty JSON, as a `best.json` holds it.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).expect("a program always serialises")
    }

    /// Checks format and version, then builds and validates the program against `library`.
    pub fn into_program(self, library: &Library) -> Result<Program, LoadError> {
        check_header(Some(&self.format), Some(self.version))?;
        let n = self.judgment_nodes + self.processing_nodes;
        let shape = |msg: String| LoadError::Invalid(ProgramError::Shape(msg));
        if n < 2 || self.subnodes == 0 || self.branches < 2 {
            return Err(shape(format!(
                "{} judgment + {} processing nodes, {} subnodes, {} branches",
                self.judgment_nodes, self.processing_nodes, self.subnodes, self.branches
            )));
        }
        if n > 65_535 || self.subnodes > 64 {
            return Err(shape(format!(
                "{n} nodes with {} subnodes is larger than supported",
                self.subnodes
            )));
        }
        if self.branches as usize != library.branches() {
            return Err(shape(format!(
                "{} branches per judgment, the task's library has {}",
                self.branches,
                library.branches()
            )));
        }
        if self.nodes.len() != n as usize {
            return Err(shape(format!(
                "{} nodes listed, expected {n}",
                self.nodes.len()
            )));
        }
        let config = crate::ProgramConfig {
            judgment_nodes: self.judgment_nodes,
            processing_nodes: self.processing_nodes,
            // The shape only: whether the program runs adaptively is its configuration's.
            subnodes: crate::Subnodes::Fixed(self.subnodes),
        };
        let mut program = Program::blank(&config, library);
        program.start_next = self.start;
        for (i, node) in self.nodes.iter().enumerate() {
            let id = i as u32 + 1;
            if node.id != id {
                return Err(shape(format!(
                    "node {} listed at position {id}, expected id {id}",
                    node.id
                )));
            }
            let kind = program.kind(NodeId(id));
            if node.kind != kind.name() {
                return Err(shape(format!(
                    "node {id} has kind {:?}, expected {:?}",
                    node.kind,
                    kind.name()
                )));
            }
            if node.subnodes.len() != self.subnodes as usize {
                return Err(shape(format!(
                    "node {id} has {} subnodes, expected {}",
                    node.subnodes.len(),
                    self.subnodes
                )));
            }
            let expected = program.connection_count(kind) as usize;
            for (p, sub) in node.subnodes.iter().enumerate() {
                if sub.next.len() != expected {
                    return Err(shape(format!(
                        "node {id} subnode {p} has {} connections, expected {expected}",
                        sub.next.len()
                    )));
                }
                if sub.function > u32::from(u16::MAX) {
                    return Err(LoadError::Invalid(ProgramError::BadFunction {
                        node: id,
                        subnode: p as u32,
                        kind: kind.name(),
                        function: sub.function,
                        available: program.functions_of_kind(library, kind),
                    }));
                }
                let s = program.flat(id, p as u32);
                program.functions[s] = sub.function as u16;
                program.params[s] = sub.param;
                program.q[s] = sub.q;
                for (b, &target) in sub.next.iter().enumerate() {
                    program.set_next_raw(s, kind, b as u32, target);
                }
            }
        }
        program.validate(library)?;
        Ok(program)
    }

    /// Parses and loads a document (see [`ProgramDocument::into_program`]).
    pub fn parse(text: &str, library: &Library) -> Result<Program, LoadError> {
        let header: Header = serde_json::from_str(text)?;
        check_header(header.format.as_deref(), header.version)?;
        let doc: ProgramDocument = serde_json::from_str(text)?;
        doc.into_program(library)
    }
}

fn check_header(format: Option<&str>, version: Option<u32>) -> Result<(), LoadError> {
    match format {
        Some(FORMAT_NAME) => {}
        other => {
            return Err(LoadError::WrongFormat {
                found: other.unwrap_or("(missing)").to_string(),
            });
        }
    }
    match version {
        Some(FORMAT_VERSION) => Ok(()),
        Some(found) => Err(LoadError::WrongVersion { found }),
        None => Err(LoadError::WrongVersion { found: 0 }),
    }
}

impl Program {
    /// The program as a JSON document value.
    pub fn to_document(&self) -> ProgramDocument {
        let nodes = (1..self.node_count())
            .map(|id| {
                let kind = self.kind(NodeId(id));
                let connections = self.connection_count(kind);
                NodeDocument {
                    id,
                    kind: kind.name().to_string(),
                    subnodes: (0..self.subnodes)
                        .map(|p| SubnodeDocument {
                            function: self.function(NodeId(id), p),
                            param: self.param(NodeId(id), p),
                            q: self.q(NodeId(id), p),
                            next: (0..connections)
                                .map(|b| self.next(NodeId(id), p, b).0)
                                .collect(),
                        })
                        .collect(),
                }
            })
            .collect();
        debug_assert_eq!(self.kind(NodeId(0)), NodeKind::Start);
        ProgramDocument {
            format: FORMAT_NAME.to_string(),
            version: FORMAT_VERSION,
            judgment_nodes: self.judgment_nodes,
            processing_nodes: self.processing_nodes,
            subnodes: self.subnodes,
            branches: self.branches,
            start: self.start_next,
            nodes,
            validation: Vec::new(),
        }
    }

    /// Pretty JSON of [`Program::to_document`].
    pub fn to_json_string(&self) -> String {
        self.to_document().to_json_string()
    }

    /// Loads a program from JSON, validated against `library`.
    pub fn from_json_str(text: &str, library: &Library) -> Result<Program, LoadError> {
        ProgramDocument::parse(text, library)
    }
}
