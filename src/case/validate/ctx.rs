//! The collector of issues ([`Ctx`]) and the checks every section shares:
//! a number within its range, a count within its limit, a point of the
//! slice, a name without separators.

use crate::case::error::Issue;
use crate::case::limits::{self, COORD_LIMIT_MM};
use crate::case::schema::RawPoint;
use crate::case::settings::SettingError;
use crate::case::spans::{FieldPath, SpanIndex};
use crate::tissue::SutureError;
use crate::{Real, Vec2};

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

    /// Reports the problems of a settings struct's `validate()` below
    /// its section `base`, in the words of [`Self::range`].
    pub(super) fn settings(&mut self, base: &FieldPath, problems: &[SettingError]) {
        for e in problems {
            match e {
                SettingError::OutOfRange { field, value, lo, hi, unit } => {
                    self.range(&below(base, field), *value, *lo, *hi, false, unit);
                }
                SettingError::LengthBounds { .. } => self.err(&base.key("length_mm"), e.to_string()),
                SettingError::TooManyLayouts { .. } => self.err(base, e.to_string()),
                SettingError::Suture(s) => self.suture(&base.key("suture"), std::slice::from_ref(s)),
            }
        }
    }

    /// Reports the problems of [`crate::tissue::Suture::validate`] below
    /// the suture's table `base`.
    pub(super) fn suture(&mut self, base: &FieldPath, problems: &[SutureError]) {
        for e in problems {
            self.range(&base.key(e.field), e.value, e.lo, e.hi, false, e.unit);
        }
    }

    /// Runs `f` and moves the issues it reports to position `mark` (an
    /// earlier length of `issues`), so that they keep the order of the
    /// file format.
    pub(super) fn report_at(&mut self, mark: usize, f: impl FnOnce(&mut Self)) {
        let n = self.issues.len();
        f(self);
        let new: Vec<Issue> = self.issues.drain(n..).collect();
        self.issues.splice(mark..mark, new);
    }

    pub(super) fn point(&mut self, path: &FieldPath, p: &RawPoint) -> Option<Vec2> {
        let ok0 = self.range(&path.idx(0), p[0], -COORD_LIMIT_MM, COORD_LIMIT_MM, false, "mm");
        let ok1 = self.range(&path.idx(1), p[1], -COORD_LIMIT_MM, COORD_LIMIT_MM, false, "mm");
        (ok0 && ok1).then(|| Vec2::new(p[0], p[1]))
    }
}

/// The path of a dotted key below `base` (`weights.peak`; a number is an
/// index: `length_mm.0`).
pub(super) fn below(base: &FieldPath, dotted: &str) -> FieldPath {
    dotted.split('.').fold(base.clone(), |p, k| match k.parse::<usize>() {
        Ok(i) => p.idx(i),
        Err(_) => p.key(k),
    })
}

pub(super) fn valid_name(s: &str) -> bool {
    !s.is_empty() && !s.contains([':', '/']) && !s.chars().any(char::is_whitespace)
}
