//! "Did you mean" hints: a TOML parse or schema error as a
//! [`CaseError`] with the field and the line, a missing section placed
//! before the next one present, and the closest known word to a typo.

use crate::case::error::CaseError;
use crate::case::spans::SpanIndex;
use std::path::Path;

/// A TOML parse or schema error as a [`CaseError`] naming the file, the
/// field at the error's span and its line (used for case and layouts files).
pub(crate) fn toml_error(spans: &SpanIndex, e: &toml::de::Error, path: &Path) -> CaseError {
    let msg = e.message().trim().replace('\n', " ");
    let (line, fpath, msg) = match e.span() {
        // A missing top-level field is reported at the start of the
        // document: it belongs to the file, not to its first key; say where
        // it goes.
        Some(s) if s.start == 0 && msg.starts_with("missing field") => {
            let (line, hint) = missing_section_hint(spans, &msg);
            (line, "(file)".to_string(), format!("{msg}{hint}"))
        }
        Some(s) => (Some(spans.line_of_offset(s.start)), spans.describe(&spans.path_at(&s)), msg),
        None => (None, "(file)".to_string(), msg),
    };
    let msg = match did_you_mean(&msg) {
        Some(best) => format!("{msg}; did you mean `{best}`?"),
        None => msg,
    };
    CaseError::single(path, fpath, line, msg)
}

/// The top-level sections and keys of a case file in their usual order.
const SECTION_ORDER: [&str; 14] = [
    "format",
    "name",
    "description",
    "slice",
    "leaflet",
    "papillary",
    "chorda",
    "pressure",
    "circulation",
    "load_case",
    "motion",
    "plan",
    "uncertainty",
    "expected",
];

/// Where a missing top-level field belongs: the line of the next section
/// present in the usual order, or the end of the file.
fn missing_section_hint(spans: &SpanIndex, msg: &str) -> (Option<usize>, String) {
    let Some(field) = backticked(msg).into_iter().next() else { return (None, String::new()) };
    let Some(at) = SECTION_ORDER.iter().position(|s| *s == field) else { return (None, String::new()) };
    let what = match field {
        "format" | "name" => format!("`{field} = …`"),
        "chorda" => "a `[[chorda]]` table".to_string(),
        "leaflet" => "the `[leaflet.AL]` and `[leaflet.PL]` tables".to_string(),
        f => format!("a `[{f}]` section"),
    };
    for next in &SECTION_ORDER[at + 1..] {
        if let Some(l) = spans.section_line(next) {
            let shown = if *next == "chorda" { "[[chorda]]".to_string() } else { format!("[{next}]") };
            return (Some(l), format!(": add {what} before line {l} (`{shown}`)"));
        }
    }
    let l = spans.line_count().max(1);
    (Some(l), format!(": add {what} at the end of the file (after line {l})"))
}

/// The words in backticks of a message, in order.
fn backticked(msg: &str) -> Vec<&str> {
    msg.split('`').skip(1).step_by(2).collect()
}

/// For "unknown field `x`, expected one of `a`, `b`" (and unknown variants),
/// the expected word closest to `x`, when it is close enough to be a typo.
fn did_you_mean(msg: &str) -> Option<String> {
    if !(msg.starts_with("unknown field") || msg.starts_with("unknown variant")) {
        return None;
    }
    let words = backticked(msg);
    let (given, expected) = words.split_first()?;
    closest(given, expected.iter().copied())
}

/// The candidate closest to `given` by edit distance (case-insensitive),
/// when at most a third of its characters (at least 1, at most 3) differ.
pub(super) fn closest<'x>(given: &str, candidates: impl Iterator<Item = &'x str>) -> Option<String> {
    let g = given.to_lowercase();
    let limit = (g.chars().count() / 3).clamp(1, 3);
    candidates
        .map(|c| (edit_distance(&g, &c.to_lowercase()), c))
        .filter(|(d, c)| *d <= limit && *c != given)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c.to_string())
}

/// Levenshtein distance with adjacent transpositions (optimal string
/// alignment), on characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    if a.len().abs_diff(b.len()) > 3 || a.len() > 128 || b.len() > 128 {
        return usize::MAX;
    }
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for i in 0..=a.len() {
        d[i * w] = i;
    }
    for j in 0..=b.len() {
        d[j] = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * w + j] + 1).min(d[i * w + j - 1] + 1).min(d[(i - 1) * w + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * w + j - 2] + 1);
            }
            d[i * w + j] = v;
        }
    }
    d[a.len() * w + b.len()]
}
