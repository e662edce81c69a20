//! Text that must fit: a label's width at a text size, a label cut to its room with "…", and
//! legend entries wrapped into rows.

use crate::font::advance;

/// The width plotters lays `text` out in at a text size of `size` pixels.
pub(super) fn width_of(text: &str, size: f64) -> f64 {
    advance(text, size).unwrap_or(text.chars().count() as f64 * size * 0.65)
}

/// `text`, or as much of it as fits in `room` pixels at `size` followed by "…".
pub(super) fn fit_label(text: &str, size: f64, room: f64) -> String {
    if width_of(text, size) <= room {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    let cut = |n: usize| {
        let mut s: String = chars[..n].iter().collect();
        s.truncate(s.trim_end().len());
        s.push('…');
        s
    };
    // The longest prefix that fits (widths grow with the prefix).
    let (mut lo, mut hi) = (0, chars.len());
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        if width_of(&cut(mid), size) <= room {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    cut(lo)
}

/// Entries of `widths` pixels wrapped into rows at most `room` wide with `gap` between entries
/// (an entry wider than `room` gets a row of its own): the indices of each row's entries.
pub(super) fn wrap(widths: &[f64], room: f64, gap: f64) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = 0.0;
    for (i, &w) in widths.iter().enumerate() {
        match rows.last_mut() {
            Some(row) if used + gap + w <= room => {
                row.push(i);
                used += gap + w;
            }
            _ => {
                rows.push(vec![i]);
                used = w;
            }
        }
    }
    rows
}
