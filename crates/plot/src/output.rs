//! From a drawing to a file: the format chosen by the extension, the embedded font (from `font`)
//! registered before drawing, rendering in memory (also returned as RGB bytes, for callers that
//! show a picture without a file) and the atomic write (through `gnprl_io`: a temporary file unique
//! to the write, then a rename).
//!
//! Invariant: nothing is written to disk before the whole picture has been rendered and encoded, and
//! a failed write removes its temporary file.

use std::path::Path;

use image::ImageEncoder as _;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::PlotError;
use crate::crisp::CrispText;
use crate::font::font_registered;

/// The result of drawing on any plotters backend.
pub(crate) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A chart with metre or generation axes: both coordinates `f64`.
pub(crate) type Ctx<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Something that can draw itself on any plotters backend (SVG or bitmap).
pub(crate) trait Picture {
    /// Draws the whole picture on `root`, which covers the full image.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// The output formats, chosen by the file name's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Svg,
    Png,
}

/// Checks that `path` names a picture format this crate writes (`.svg` or `.png`, any case),
/// so that a caller can refuse a bad output path before it does the work the picture shows.
pub fn check_picture_path(path: &Path) -> Result<(), PlotError> {
    Format::of(path).map(|_| ())
}

impl Format {
    /// `.svg` or `.png`, case-insensitive.
    fn of(path: &Path) -> Result<Format, PlotError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(PlotError::UnsupportedExtension {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Renders `picture` at `size` pixels (width, height) and writes it atomically to `path`.
pub(crate) fn render(
    path: &Path,
    size: (u32, u32),
    picture: &impl Picture,
) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    check_size(path, size)?;
    ensure_font(path)?;
    let bytes = match format {
        Format::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                picture
                    .draw(&root)
                    .map_err(|e| draw_error(path, e.to_string()))?;
                root.present()
                    .map_err(|e| draw_error(path, e.to_string()))?;
            }
            svg.into_bytes()
        }
        Format::Png => png_bytes(path, size, picture)?,
    };
    write_atomically(path, &bytes)
}

/// Like [`render`], but the SVG is `svg()`, written by the caller's own code rather than through
/// plotters (which cannot give elements ids); the PNG still comes from `picture`.
pub(crate) fn render_own_svg(
    path: &Path,
    size: (u32, u32),
    svg: impl FnOnce() -> String,
    picture: &impl Picture,
) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    check_size(path, size)?;
    let bytes = match format {
        Format::Svg => svg().into_bytes(),
        Format::Png => png_bytes(path, size, picture)?,
    };
    write_atomically(path, &bytes)
}

/// Refuses a picture of zero width or height.
fn check_size(path: &Path, (width, height): (u32, u32)) -> Result<(), PlotError> {
    if width == 0 || height == 0 {
        return Err(PlotError::InvalidSize {
            path: path.to_path_buf(),
            width,
            height,
        });
    }
    Ok(())
}

/// Registers the embedded font, or says that it could not be.
fn ensure_font(path: &Path) -> Result<(), PlotError> {
    if font_registered() {
        Ok(())
    } else {
        Err(draw_error(
            path,
            "the embedded DejaVu Sans font could not be loaded".to_string(),
        ))
    }
}

fn draw_error(path: &Path, message: String) -> PlotError {
    PlotError::Draw {
        path: path.to_path_buf(),
        message,
    }
}

/// `picture` drawn on an RGB bitmap of `size` pixels (text through [`CrispText`]), row by row
/// from the top left; `path` only names the picture in errors.
fn rgb_bytes(path: &Path, size: (u32, u32), picture: &impl Picture) -> Result<Vec<u8>, PlotError> {
    ensure_font(path)?;
    let (width, height) = size;
    let mut rgb = vec![0u8; width as usize * height as usize * 3];
    {
        let root = CrispText(BitMapBackend::with_buffer(&mut rgb, size)).into_drawing_area();
        picture
            .draw(&root)
            .map_err(|e| draw_error(path, e.to_string()))?;
        root.present()
            .map_err(|e| draw_error(path, e.to_string()))?;
    }
    Ok(rgb)
}

/// The name in-memory pictures go by in errors, having no path.
pub(crate) const IN_MEMORY: &str = "(in-memory RGB image)";

/// Renders `picture` at `size` pixels into RGB bytes (what the PNG encoder takes), without
/// writing anything: the same pixels as the PNG file [`render`] writes.
pub(crate) fn render_rgb(size: (u32, u32), picture: &impl Picture) -> Result<Vec<u8>, PlotError> {
    let path = Path::new(IN_MEMORY);
    check_size(path, size)?;
    rgb_bytes(path, size, picture)
}

/// `picture` drawn on an RGB bitmap and encoded as PNG in memory; `path` only names the picture
/// in errors.
fn png_bytes(path: &Path, size: (u32, u32), picture: &impl Picture) -> Result<Vec<u8>, PlotError> {
    let (width, height) = size;
    let rgb = rgb_bytes(path, size, picture)?;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&rgb, width, height, image::ColorType::Rgb8)
        .map_err(|e| PlotError::Encode {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    Ok(png)
}

/// Writes `bytes` through the workspace's one atomic writer ([`gnprl_io::write_atomic`]): a
/// temporary file unique to this write, then a rename, so two processes drawing the same picture
/// never share a temporary file. Public for pictures in a format this crate does not draw itself
/// (a graph's DOT text), so that they are written the same way.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    gnprl_io::write_atomic(path, bytes).map_err(|e| PlotError::Io {
        path: e.path,
        source: e.source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_follows_the_extension_case_insensitively() {
        assert_eq!(Format::of(Path::new("a/b.svg")).unwrap(), Format::Svg);
        assert_eq!(Format::of(Path::new("b.PNG")).unwrap(), Format::Png);
        for bad in ["b.jpg", "b", "b.svg.tmp", ".png"] {
            let err = Format::of(Path::new(bad)).unwrap_err();
            assert!(err.to_string().contains(bad), "{err}");
        }
    }
}
