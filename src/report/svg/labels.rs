//! Label placement: text with a white halo, the rough box a label takes,
//! and the overlap test that keeps labels from piling onto each other.

use super::markup::{c, esc};
use crate::Real;
use std::fmt::Write;

/// Text with a white halo, readable over lines.
pub(super) fn label(s: &mut String, x: Real, y: Real, size: Real, anchor: &str, extra: &str, text: &str) {
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="{}" text-anchor="{anchor}" stroke="white" stroke-width="3" stroke-linejoin="round" paint-order="stroke"{extra}>{}</text>"#,
        c(x),
        c(y),
        c(size),
        esc(text)
    );
}

/// Rough box of a label, px (left, top, right, bottom): glyphs taken as
/// 0.6 em wide, enough to keep labels from piling onto each other.
pub(super) fn text_box(x: Real, y: Real, size: Real, anchor: &str, text: &str) -> [Real; 4] {
    let w = 0.6 * size * text.chars().count() as Real;
    let left = match anchor {
        "end" => x - w,
        "middle" => x - 0.5 * w,
        _ => x,
    };
    [left, y - 0.8 * size, left + w, y + 0.25 * size]
}

/// Two label boxes overlap.
pub(super) fn overlaps(a: &[Real; 4], b: &[Real; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}
