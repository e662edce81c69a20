//! The pictures of gnprl: line charts, grids of line charts, interval charts, arena pictures and
//! diagrams, written as SVG or PNG.
//!
//! # Where to start
//! * [`line_chart`] with a [`LineChart`] of [`Series`]: one chart; [`panels`] for a grid of them.
//! * [`interval_chart`] with an [`IntervalChart`] of [`IntervalSeries`] of [`Interval`]s: a point
//!   and its interval per category and series (a forest plot).
//! * [`arena`] with an [`ArenaPicture`]: an arena and what happened in it; [`arena_rgb`] for the
//!   bytes of a live view.
//! * [`diagram`] or [`diagram_svg`] with a [`Diagram`] of [`DiagramBox`]es and [`Arrow`]s: a graph
//!   the caller laid out, its boxes sized with [`text_width`].
//! * [`check_picture_path`]: refuses a bad output path before the work; every error is a
//!   [`PlotError`].
//!
//! # Brief overview
//! * [`LineChart`] with its [`Series`]: curves over a common x axis (fitness per generation), with
//!   optional shaded spread bands and labelled vertical markers (sensor-failure times). Drawn alone by
//!   [`line_chart`] or as a grid of panels under one title by [`panels`].
//! * [`IntervalChart`] with its [`IntervalSeries`]: a row per category (labelled at the left, long
//!   labels cut with "…"), a horizontal value axis, each series' [`Interval`]s as discs with capped
//!   whiskers (dodged within the row if asked), an optional shaded band and dashed reference lines;
//!   the legend below the frame. Drawn by [`interval_chart`]; a series without one entry per
//!   category is [`PlotError::SeriesLength`].
//! * [`ArenaPicture`]: a [`FloorPlan`] to scale (walls as capsules of their thickness, obstacles
//!   as discs, the start pose as an arrow: plain geometry, so that this crate knows no simulator) with a trajectory, labelled markers, the robot and its
//!   sensor rays laid over it. Drawn by [`arena`], or into RGB bytes in memory by [`arena_rgb`] (a
//!   simulation's live view).
//! * [`Diagram`]: boxes and arrows the caller has laid out (a program's graph), drawn by
//!   [`diagram`] or as an SVG string by [`diagram_svg`]; [`text_width`] measures text for the
//!   layout. The SVG gives every box and arrow the caller's `id`.
//!
//! # Invariants
//! * This crate only draws: it never runs a simulation or an evolution, and it reads no files.
//! * The file's extension picks the format (`.svg` or `.png`, case-insensitive); anything else is
//!   [`PlotError::UnsupportedExtension`]. Every file is written atomically: the picture is rendered in
//!   memory, written to a temporary file beside the target that is unique to the write
//!   (`gnprl_io::write_atomic`) and renamed over it, so an interrupted run never leaves half a
//!   picture, and two processes drawing the same picture never share a temporary file.
//!   Missing parent directories are created.
//! * Series `i` of a chart always gets colour [`PALETTE`]`[i % 8]` (Okabe-Ito, colour-blind
//!   friendly): pass configurations in the same order everywhere and they keep their colour.
//! * Text uses the DejaVu Sans font embedded in this crate (family `"sans-serif"`); no system font
//!   library is needed or consulted.
//! * Non-finite coordinates (NaN, ±inf) are skipped, never drawn and never allowed to break the axes.
//! * The only process-wide state is plotters' font table, into which the embedded font is registered
//!   once (idempotent; plotters requires it).
//!
//! # Module map
//! - `chart`: [`LineChart`], [`line_chart`], [`panels`]; clipping, bands, legend placement; and in
//!   `chart::interval` [`IntervalChart`], [`interval_chart`] (sharing the marker labels and the
//!   data window's helpers).
//! - `arena`: [`ArenaPicture`], [`FloorPlan`], [`arena`]; capsules, discs, the equal-aspect frame.
//! - `diagram`: [`Diagram`], [`diagram`], [`diagram_svg`], [`text_width`]; its own SVG writer.
//! - `style`: [`PALETTE`], text sizes that scale with the picture, tick labels.
//! - `output`: extension to format, in-memory rendering (and RGB bytes), the atomic write.
//! - `font`: the embedded font: its bytes and family name, its registration with plotters, its
//!   parse for `ab_glyph`.
//! - `crisp`: a bitmap backend wrapper drawing evenly spaced PNG text.
//! - `error`: [`PlotError`].

#![warn(missing_docs)]

mod arena;
mod chart;
mod crisp;
mod diagram;
mod error;
mod font;
mod output;
mod style;

pub use arena::{ArenaPicture, Disc, FloorPlan, Placement, WallSegment, arena, arena_rgb};
pub use chart::{
    Interval, IntervalChart, IntervalSeries, LineChart, Series, interval_chart, line_chart, panels,
};
pub use diagram::{
    Anchor, Arrow, Diagram, DiagramBox, Label, Rgb, Stripe, diagram, diagram_svg, text_width,
};
pub use error::PlotError;
pub use output::{check_picture_path, write_atomically};
pub use style::{PALETTE, palette_color};
