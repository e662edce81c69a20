//! [`PlotError`]: why a picture could not be written. Every message names the target path.

use std::path::PathBuf;

/// Why a picture could not be written. Every variant carries the path that was asked for.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The path's extension is neither `.svg` nor `.png`.
    #[error("{}: unsupported picture format (the file name must end in .svg or .png)", path.display())]
    UnsupportedExtension {
        /// The path as given.
        path: PathBuf,
    },
    /// A width or height of zero pixels.
    #[error("{}: picture size must be at least 1x1 pixels, got {width}x{height}", path.display())]
    InvalidSize {
        /// The path as given.
        path: PathBuf,
        /// Requested width, pixels.
        width: u32,
        /// Requested height, pixels.
        height: u32,
    },
    /// [`panels`](crate::panels) was asked for zero columns.
    #[error("{}: panels need at least one column, got columns = 0", path.display())]
    NoColumns {
        /// The path as given.
        path: PathBuf,
    },
    /// [`interval_chart`](crate::interval_chart) was given a chart without categories.
    #[error("{}: an interval chart needs at least one category", path.display())]
    NoCategories {
        /// The path as given.
        path: PathBuf,
    },
    /// A series of an [`IntervalChart`](crate::IntervalChart) does not have one entry per
    /// category.
    #[error(
        "{}: interval series {index} ({name:?}) has {points} points, but the chart has {categories} categories",
        path.display()
    )]
    SeriesLength {
        /// The path as given.
        path: PathBuf,
        /// The series' index in the chart.
        index: usize,
        /// The series' name.
        name: String,
        /// How many points it has.
        points: usize,
        /// How many categories the chart has.
        categories: usize,
    },
    /// Creating the directory, writing the temporary file or renaming it failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file that could not be written (the target, or its directory).
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Plotters failed while drawing (a layout that does not fit, a font problem, ...).
    #[error("cannot draw {}: {message}", path.display())]
    Draw {
        /// The path as given.
        path: PathBuf,
        /// Plotters' description of the failure.
        message: String,
    },
    /// The rendered pixels could not be encoded as PNG.
    #[error("cannot encode {} as PNG: {message}", path.display())]
    Encode {
        /// The path as given.
        path: PathBuf,
        /// The encoder's description of the failure.
        message: String,
    },
}

impl PlotError {
    /// Whether the error is what the caller asked for (a picture's name or size, or a chart's
    /// shape), not a failed write or drawing.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            PlotError::UnsupportedExtension { .. }
                | PlotError::InvalidSize { .. }
                | PlotError::NoCategories { .. }
                | PlotError::SeriesLength { .. }
        )
    }
}
