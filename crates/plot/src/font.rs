//! The embedded font, DejaVu Sans: its bytes, the family name plotters knows it by, its one-time
//! registration with plotters (SVG and plotters' own text) and its parse for `ab_glyph` (the PNG
//! text of `crisp`, the text measures of `diagram` and of the interval charts' labels).
//!
//! Invariants: every text of this crate is drawn or measured with these bytes and no other font;
//! both the registration and the parse happen at most once per process (idempotent, safe from any
//! thread), and a font that does not parse is reported, never a panic.

use std::sync::OnceLock;

use ab_glyph::{Font as _, FontRef, ScaleFont as _};
use plotters::style::FontStyle;

/// DejaVu Sans (license in `assets/LICENSE-DejaVu.txt`), registered as the family `"sans-serif"`.
pub(crate) const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The font family every text in this crate uses.
pub(crate) const FONT: &str = "sans-serif";

/// Registers the embedded font with plotters once per process; false if the font did not parse.
pub(crate) fn font_registered() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED
        .get_or_init(|| plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok())
}

/// The embedded font, parsed once.
pub(crate) fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok())
        .as_ref()
}

/// The advance width of `text` in the embedded font at `ab_glyph`'s `scale` (the font's whole
/// height, ascent to descent), kerning included: plotters' size of a text style is this scale, so
/// this is the width plotters lays that text out in. `None` if the font did not parse.
pub(crate) fn advance(text: &str, scale: f64) -> Option<f64> {
    let scaled = font()?.as_scaled(scale as f32);
    let mut width = 0.0f32;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(prev) = previous {
            width += scaled.kern(prev, id);
        }
        width += scaled.h_advance(id);
        previous = Some(id);
    }
    Some(f64::from(width))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_font_loads() {
        assert!(font_registered());
    }
}
