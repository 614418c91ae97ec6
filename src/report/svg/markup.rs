//! The small pieces every picture is written with: text made safe for XML,
//! pixel coordinates and quantities as text, and titles cut to fit.

use crate::Real;

/// Text made safe for XML character data and attribute values.
pub(crate) fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            // Control characters other than tab/newline are not XML 1.0.
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' && c != '\r' => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// A pixel coordinate for an attribute: two decimals, and 0 for anything
/// non-finite so the document stays valid whatever the numbers did.
pub(crate) fn c(v: Real) -> String {
    if v.is_finite() {
        let r = format!("{v:.2}");
        if r == "-0.00" { "0.00".into() } else { r }
    } else {
        "0".into()
    }
}

/// A quantity for a caption or tooltip: `digits` decimals, "n/a" when not
/// finite.
pub(super) fn q(v: Real, digits: usize) -> String {
    if v.is_finite() { format!("{v:.digits$}") } else { "n/a".into() }
}

/// A title cut to `max` characters (with an ellipsis), so that it fits.
pub(super) fn short_title(title: &str, max: usize) -> String {
    if title.chars().count() <= max {
        return title.to_string();
    }
    let mut t: String = title.chars().take(max - 1).collect();
    t.push('\u{2026}');
    t
}
