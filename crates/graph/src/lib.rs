//! # gnp-graph — what an evolved program is: its graph
//!
//! A [`gnp::Program`] drawn as the directed graph it is: the start node, each judgment node with
//! one row per subnode (what it judges, its Q value), each processing node likewise (what it
//! does, its Q value), and the connections between them labelled with the subnode and branch
//! they leave from (`2A`: subnode 2, branch A). With [`Usage`] counts — node executions observed
//! through [`gnp::EpisodeObserver::on_node`], split into phases such as "before" and "after a
//! fault" — each node shows its visits and each subnode its choices per phase, edge widths
//! follow how often they were taken, and what never ran is greyed, so a switch to alternative
//! subnodes after a fault can be seen.
//!
//! ## Where to start
//!
//! * [`View::new`] — a program and the task's [`Labels`] ([`Generic`] if it has no words);
//!   [`View::with_usage`] adds counts, [`View::with_title`] a title.
//! * [`Usage::new`] with its [`Phase`]s, or [`Usage::single`] — the observer to hand to
//!   [`gnp::run_episode`] so that the picture shows what ran.
//! * [`write()`] — the graph to a `.dot`, `.svg` or `.png` file; [`check_path`] before the episode.
//! * [`svg`], [`dot`], [`diagram`] — the same in memory.
//!
//! ## Brief overview
//!
//! * [`View`] — what to draw: the program, the task's [`Labels`] (the words for function
//!   indices and parameters, which `gnp` never has), optional [`Usage`], a title.
//! * [`dot`] — Graphviz DOT text, for Graphviz users (HTML-like tables, one edge per connection
//!   leaving from its subnode's row).
//! * [`diagram`] / [`svg`] — the graph laid out and drawn by this crate, no Graphviz needed: a
//!   [`gnprl_plot::Diagram`], or its SVG, in which node K is the group `id="node-K"` (for a
//!   replay that lights up the node being executed).
//! * [`write()`] — any of the three to a file chosen by its extension (`.dot`, `.svg`, `.png`),
//!   atomically; [`check_path`] refuses a bad extension before any work.
//!
//! ## The layout: `dagre`
//!
//! A layered ("Sugiyama") layout suits a program: execution flows from the start node down, and
//! a layered layout can give edge labels room of their own. The candidates on crates.io, tried on
//! a random program of 15 nodes × 5 subnodes (85 merged edges, up to 10 connections leaving a
//! judgment node):
//!
//! * `layout-rs` 0.1.3 (MIT, no dependencies, releases since 2022): lays out and
//!   renders in one call through its own backend trait; it ranked the nodes one per rank, routed
//!   many edges in wide loops around the whole graph and put labels on the lines: a tangle of
//!   about 3400 × 3400 pixels, also with the edges pre-oriented as `draw.rs` does.
//! * `rust-sugiyama` 0.4 (MIT, on `petgraph`): node coordinates only: no edge routes and no
//!   label placement, which is most of the work here.
//! * `dugong` (a port of dagre.js, MIT/Apache-2.0): needs Rust 1.95; this workspace supports
//!   1.90.
//! * `dagre` 0.1 (Apache-2.0): a port of dagre.js, the layered layout Mermaid and many diagram
//!   tools have used for years, cross-validated against it: network-simplex ranking, barycentre
//!   crossing reduction, Brandes-Köpf placement, a dummy node per edge label so that labels get
//!   their own space. On the same program it gave a compact drawing (about 2900 × 1700 pixels)
//!   with every label on its edge and no box overlapping another, and it is deterministic (its
//!   maps keep insertion order). It adds `log` and itself to the build (its `serde` and
//!   `serde_json` were in the workspace already). It is young and has one maintainer; that is
//!   the risk taken for a picture one can read, and only `draw.rs` talks to it.
//!
//! ## Invariants
//!
//! * No IO but in [`write()`]; nothing here runs a program (counts come from the caller's
//!   episode through [`Usage`]).
//! * Both outputs show the same content from one model (`model.rs`): the same rows, counts,
//!   greying and colours.
//! * Node K is `node-K` in every output that has ids (this crate's SVG, and Graphviz's SVG of
//!   the DOT text).
//! * Bad input is an error, never a panic: a connection to a node the program does not have,
//!   counts made for another program's shape, phases out of order, an unknown file extension.
//!
//! ## Module map
//!
//! - `labels`: [`Labels`], [`Generic`].
//! - `usage`: [`Usage`], [`Phase`]; the observer.
//! - `model`: what both outputs show, worked out once.
//! - `dot`: DOT text. `draw`: the layout and the diagram. `style`: colours and the legend.
//! - `error`: [`GraphError`].

mod dot;
mod draw;
mod error;
mod labels;
mod model;
mod style;
mod usage;

use std::path::Path;

use gnp::Program;

pub use error::GraphError;
pub use gnprl_plot::Diagram;
pub use labels::{Generic, Labels, letter};
pub use usage::{Phase, Usage};

/// What to draw. `usage`, when given, must have been made for `program`'s shape.
#[derive(Clone, Copy)]
pub struct View<'a> {
    pub program: &'a Program,
    pub labels: &'a dyn Labels,
    pub usage: Option<&'a Usage>,
    /// Drawn above the graph; nothing if empty.
    pub title: &'a str,
}

impl<'a> View<'a> {
    /// `program` named by `labels`, without counts or title.
    pub fn new(program: &'a Program, labels: &'a dyn Labels) -> View<'a> {
        View {
            program,
            labels,
            usage: None,
            title: "",
        }
    }

    pub fn with_usage(self, usage: &'a Usage) -> View<'a> {
        View {
            usage: Some(usage),
            ..self
        }
    }

    pub fn with_title(self, title: &'a str) -> View<'a> {
        View { title, ..self }
    }
}

/// The graph as Graphviz DOT text (`dot -Tsvg` draws it).
pub fn dot(view: &View) -> Result<String, GraphError> {
    Ok(dot::dot(&model::Model::new(view)?, view.title))
}

/// The graph laid out and ready to draw (pixels).
pub fn diagram(view: &View) -> Result<Diagram, GraphError> {
    Ok(draw::diagram(&model::Model::new(view)?, view.title))
}

/// The laid-out graph as an SVG document; node K is the group `id="node-K"`.
pub fn svg(view: &View) -> Result<String, GraphError> {
    Ok(gnprl_plot::diagram_svg(&diagram(view)?))
}

/// Checks that `path` names a format [`write()`] writes, so that a caller can refuse a bad output
/// path before it runs the episode the picture shows.
pub fn check_path(path: &Path) -> Result<(), GraphError> {
    match format_of(path) {
        Some(_) => Ok(()),
        None => Err(GraphError::UnsupportedExtension {
            path: path.to_path_buf(),
        }),
    }
}

#[derive(Clone, Copy)]
enum Format {
    Dot,
    Picture,
}

/// The format a file name's extension (any case) names.
fn format_of(path: &Path) -> Option<Format> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("dot" | "gv") => Some(Format::Dot),
        Some("svg" | "png") => Some(Format::Picture),
        _ => None,
    }
}

/// Writes the graph to `path` in the format its extension names (any case): `.dot` (or `.gv`)
/// as [`dot`], `.svg` as [`svg`], `.png` the same drawing as a bitmap. Atomic as every picture
/// of `gnprl-plot`: written to a temporary sibling with a name unique to the writer, then
/// renamed (`gnprl-io`); missing parent directories are created.
pub fn write(path: &Path, view: &View) -> Result<(), GraphError> {
    match format_of(path) {
        Some(Format::Dot) => Ok(gnprl_plot::write_atomically(path, dot(view)?.as_bytes())?),
        Some(Format::Picture) => Ok(gnprl_plot::diagram(path, &diagram(view)?)?),
        None => Err(GraphError::UnsupportedExtension {
            path: path.to_path_buf(),
        }),
    }
}
