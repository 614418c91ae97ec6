//! The collector of issues ([`Ctx`]) and the checks every section shares:
//! a number within its range, a count within its limit, a point of the
//! slice, a name without separators.

use crate::case::error::Issue;
use crate::case::limits;
use crate::case::schema::RawPoint;
use crate::case::spans::{FieldPath, SpanIndex};
use crate::{Real, Vec2};

/// Coordinates and lengths must lie within +/- this many mm.
pub const COORD_LIMIT_MM: Real = 200.0;

/// Sample and track times must increase by at least this, s: the splines
/// through them divide by the spacing.
pub const MIN_DT_S: Real = 1e-6;

/// Collects issues with their lines.
pub(super) struct Ctx<'a> {
    spans: &'a SpanIndex<'a>,
    pub(super) issues: Vec<Issue>,
    /// Borderline values: one warning line each, the case stays valid.
    pub(super) warnings: Vec<Issue>,
}

impl<'a> Ctx<'a> {
    pub(super) fn new(spans: &'a SpanIndex<'a>) -> Self {
        Self { spans, issues: Vec::new(), warnings: Vec::new() }
    }

    fn issue(&self, path: &FieldPath, msg: String) -> Issue {
        Issue { path: self.spans.describe(path), line: self.spans.line_of(path), message: msg }
    }

    pub(super) fn err(&mut self, path: &FieldPath, msg: impl Into<String>) {
        let i = self.issue(path, msg.into());
        self.issues.push(i);
    }

    pub(super) fn warn(&mut self, path: &FieldPath, msg: impl Into<String>) {
        let i = self.issue(path, msg.into());
        self.warnings.push(i);
    }

    /// Checks that `v` is finite, of a sane magnitude ([`limits::absurd`])
    /// and within [lo, hi] (or (lo, hi] when `open_lo`), in `unit`.
    pub(super) fn range(&mut self, path: &FieldPath, v: Real, lo: Real, hi: Real, open_lo: bool, unit: &str) -> bool {
        if let Some(why) = limits::absurd(v) {
            self.err(
                path,
                format!("{why}: expected {}{lo}, {hi}] {unit}", if open_lo { "(" } else { "[" }).trim_end().to_string(),
            );
            return false;
        }
        let ok = (if open_lo { v > lo } else { v >= lo }) && v <= hi;
        if !ok {
            let l = if open_lo { "(" } else { "[" };
            self.err(path, format!("{v} is out of range: expected {l}{lo}, {hi}] {unit}").trim_end().to_string());
        }
        ok
    }

    /// Checks a count against its limit (docs/limits.md).
    pub(super) fn count(&mut self, path: &FieldPath, what: &str, n: usize, limit: usize) -> bool {
        if n > limit {
            self.err(path, format!("{n} {what}: the limit is {limit} (docs/limits.md)"));
            return false;
        }
        true
    }

    pub(super) fn point(&mut self, path: &FieldPath, p: &RawPoint) -> Option<Vec2> {
        let ok0 = self.range(&path.idx(0), p[0], -COORD_LIMIT_MM, COORD_LIMIT_MM, false, "mm");
        let ok1 = self.range(&path.idx(1), p[1], -COORD_LIMIT_MM, COORD_LIMIT_MM, false, "mm");
        (ok0 && ok1).then(|| Vec2::new(p[0], p[1]))
    }
}

pub(super) fn valid_name(s: &str) -> bool {
    !s.is_empty() && !s.contains([':', '/']) && !s.chars().any(char::is_whitespace)
}
