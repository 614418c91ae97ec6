//! From the file as written ([`super::schema`]) to the validated [`Case`]:
//! defaults, plausible ranges, names, chorda trees, resampling.
//!
//! Every physical number has a plausible range; a value outside it is an
//! error that states the range, so that a typo never reaches the solver.

use super::error::{CaseError, Issue, LoadError};
use super::limits;
use super::model::*;
use super::schema::*;
use super::spans::{FieldPath, SpanIndex};
use crate::disjoint::DisjointSets;
use crate::geometry::resample_leaflet;
use crate::tissue::{SegmentLaw, Suture, TissueState, critical_force, table1::FiveParams};
use crate::{Real, Vec2};
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

/// Coordinates and lengths must lie within +/- this many mm.
pub const COORD_LIMIT_MM: Real = 200.0;

/// Sample and track times must increase by at least this, s: the splines
/// through them divide by the spacing.
pub const MIN_DT_S: Real = 1e-6;

/// Collects issues with their lines.
pub(crate) struct Ctx<'a> {
    spans: &'a SpanIndex<'a>,
    pub(crate) issues: Vec<Issue>,
    /// Borderline values: one warning line each, the case stays valid.
    pub(crate) warnings: Vec<Issue>,
}

impl<'a> Ctx<'a> {
    pub(crate) fn new(spans: &'a SpanIndex<'a>) -> Self {
        Self { spans, issues: Vec::new(), warnings: Vec::new() }
    }

    fn issue(&self, path: &FieldPath, msg: String) -> Issue {
        Issue { path: self.spans.describe(path), line: self.spans.line_of(path), message: msg }
    }

    pub(crate) fn err(&mut self, path: &FieldPath, msg: impl Into<String>) {
        let i = self.issue(path, msg.into());
        self.issues.push(i);
    }

    pub(crate) fn warn(&mut self, path: &FieldPath, msg: impl Into<String>) {
        let i = self.issue(path, msg.into());
        self.warnings.push(i);
    }

    /// Checks that `v` is finite, of a sane magnitude ([`limits::absurd`])
    /// and within [lo, hi] (or (lo, hi] when `open_lo`), in `unit`.
    fn range(&mut self, path: &FieldPath, v: Real, lo: Real, hi: Real, open_lo: bool, unit: &str) -> bool {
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
    fn count(&mut self, path: &FieldPath, what: &str, n: usize, limit: usize) -> bool {
        if n > limit {
            self.err(path, format!("{n} {what}: the limit is {limit} (docs/limits.md)"));
            return false;
        }
        true
    }

    fn point(&mut self, path: &FieldPath, p: &RawPoint) -> Option<Vec2> {
        let ok0 = self.range(&path.idx(0), p[0], -COORD_LIMIT_MM, COORD_LIMIT_MM, false, "mm");
        let ok1 = self.range(&path.idx(1), p[1], -COORD_LIMIT_MM, COORD_LIMIT_MM, false, "mm");
        (ok0 && ok1).then(|| Vec2::new(p[0], p[1]))
    }
}

fn valid_name(s: &str) -> bool {
    !s.is_empty() && !s.contains([':', '/']) && !s.chars().any(char::is_whitespace)
}

/// Reads, parses and validates a case file.
pub fn load(path: &Path) -> Result<Case, CaseError> {
    match load_with_warnings(path) {
        Ok((c, _)) => Ok(c),
        Err(LoadError::Invalid(e)) => Err(e),
        Err(LoadError::Unreadable(e)) => Err(CaseError::single(path, "(file)", None, e.to_string())),
    }
}

/// Reads, parses and validates a case file, keeping apart a file that
/// cannot be read from one that is invalid, and returning the warnings
/// (borderline values, one line each) of a valid case.
pub fn load_with_warnings(path: &Path) -> Result<(Case, Vec<Issue>), LoadError> {
    let text = match limits::read_input(path, "case file", limits::MAX_CASE_BYTES) {
        Ok(t) => t,
        Err(e) if e.is_io() => return Err(LoadError::Unreadable(e)),
        Err(e) => return Err(LoadError::Invalid(CaseError::single(path, "(file)", None, e.to_string()))),
    };
    parse_with_warnings(&text, path).map_err(LoadError::Invalid)
}

/// Parses and validates case text; `path` names it in errors and resolves
/// relative file names.
pub fn parse(text: &str, path: &Path) -> Result<Case, CaseError> {
    parse_with_warnings(text, path).map(|(c, _)| c)
}

/// [`parse`], with the warnings of a valid case.
pub fn parse_with_warnings(text: &str, path: &Path) -> Result<(Case, Vec<Issue>), CaseError> {
    if text.len() as u64 > limits::MAX_CASE_BYTES {
        let e =
            format!("the case text is {} bytes: the limit is {} (docs/limits.md)", text.len(), limits::MAX_CASE_BYTES);
        return Err(CaseError::single(path, "(file)", None, e));
    }
    let spans = SpanIndex::new(text);
    // The generic pass first: a nan or a huge array anywhere is named with
    // its field and line before the schema sees it.
    let mut issues = Vec::new();
    limits::scan_document(&spans, &mut issues);
    if !issues.is_empty() {
        return Err(CaseError { file: path.to_path_buf(), issues });
    }
    let raw: RawCase = match toml::from_str(text) {
        Ok(r) => r,
        Err(e) => return Err(toml_error(&spans, &e, path)),
    };
    let mut ctx = Ctx::new(&spans);
    let case = build(&raw, path, &mut ctx);
    if ctx.issues.is_empty()
        && let Some(c) = case
    {
        super::plausible::check(&c, &raw, &mut ctx);
        if ctx.issues.is_empty() {
            return Ok((c, ctx.warnings));
        }
    }
    if ctx.issues.is_empty() {
        ctx.err(&FieldPath::root(), "invalid case");
    }
    Err(CaseError { file: path.to_path_buf(), issues: ctx.issues })
}

/// Scans other TOML input (a layouts file) with the generic pass of
/// [`limits::scan_document`]: non-finite or absurd numbers, huge strings and
/// arrays are refused with the field and the line.
pub fn scan_toml(text: &str, path: &Path) -> Result<(), CaseError> {
    let spans = SpanIndex::new(text);
    let mut issues = Vec::new();
    limits::scan_document(&spans, &mut issues);
    if issues.is_empty() { Ok(()) } else { Err(CaseError { file: path.to_path_buf(), issues }) }
}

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
pub(crate) fn closest<'x>(given: &str, candidates: impl Iterator<Item = &'x str>) -> Option<String> {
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

fn build(raw: &RawCase, file: &Path, ctx: &mut Ctx) -> Option<Case> {
    let root = FieldPath::root();
    if raw.format != 1 {
        ctx.err(&root.key("format"), format!("format {} is not supported: expected 1", raw.format));
    }
    if raw.name.trim().is_empty() {
        ctx.err(&root.key("name"), "the case name is empty");
    }

    // [slice]
    let slice_raw = raw.slice.as_ref();
    let sp = root.key("slice");
    let width_mm = slice_raw.and_then(|s| s.width_mm).unwrap_or(5.0);
    ctx.range(&sp.key("width_mm"), width_mm, 0.1, 50.0, false, "mm");
    let period_s = slice_raw.and_then(|s| s.period_s).unwrap_or(0.91);
    ctx.range(&sp.key("period_s"), period_s, 0.1, 5.0, false, "s");
    let slice = Slice { width_mm, period_s };

    // [leaflet.*]
    let lp = root.key("leaflet");
    let iga = raw.leaflet.model == Some(LeafletModelName::Iga);
    for k in raw.leaflet.sides.keys() {
        if k != "AL" && k != "PL" {
            let hint =
                closest(k, ["AL", "PL"].into_iter()).map(|c| format!("; did you mean `{c}`?")).unwrap_or_default();
            ctx.err(&lp.key(k), format!("unknown leaflet `{k}`: expected AL and PL{hint}"));
        }
    }
    let mut leaflets = Vec::new();
    for side in Side::BOTH {
        let p = lp.key(side.as_str());
        match raw.leaflet.sides.get(side.as_str()) {
            None => {
                ctx.err(&p, format!("missing leaflet `{}`: both AL and PL are required", side.as_str()));
            }
            Some(l) => {
                if let Some(leaf) = build_leaflet(side, l, iga, &p, ctx) {
                    leaflets.push(leaf);
                }
            }
        }
    }

    // [papillary]
    let pp = root.key("papillary");
    let mut papillary = Vec::new();
    if raw.papillary.is_empty() {
        ctx.err(&pp, "at least one papillary tip is required");
    }
    if !ctx.count(&pp, "papillary tips", raw.papillary.len(), limits::MAX_PAPILLARY) {
        return None;
    }
    for (name, xy) in &raw.papillary {
        let p = pp.key(name);
        if !valid_name(name) {
            ctx.err(&p, format!("`{name}` is not a valid point name (no `:`, `/` or spaces)"));
        }
        if let Some(pos) = ctx.point(&p, xy) {
            papillary.push(Papillary { name: name.clone(), pos });
        }
    }

    if leaflets.len() != 2 || papillary.len() != raw.papillary.len() {
        return None;
    }
    let leaflets: [Leaflet; 2] = [leaflets[0].clone(), leaflets[1].clone()];
    check_leaflets_apart(&leaflets, &lp, ctx);
    let leaflet_model = build_leaflet_model(&raw.leaflet, &leaflets, &lp, ctx);

    let mut case = Case {
        source: file.to_path_buf(),
        name: raw.name.clone(),
        description: raw.description.clone().unwrap_or_default(),
        slice,
        leaflets,
        leaflet_model,
        papillary,
        chordae: Vec::new(),
        pressure: Pressure {
            peak_mmhg: 110.0,
            samples: Vec::new(),
            model: None,
            circulation_dp: Vec::new(),
            peak_given: false,
        },
        motion: Motion::default(),
        plan: None,
        uncertainty: Uncertainty::default(),
        expected: None,
        circulation: crate::circulation::KsParams::default(),
        load_cases: Vec::new(),
        node_aliases: Vec::new(),
    };

    // [[chorda]]
    if !ctx.count(&root.key("chorda"), "chordae", raw.chorda.len(), limits::MAX_CHORDAE) {
        return None;
    }
    let inner_total: usize = raw.chorda.iter().map(|c| c.inner_mm.as_ref().map_or(0, |m| m.len())).sum();
    if !ctx.count(&root.key("chorda"), "inner nodes over all chordae", inner_total, limits::MAX_INNER_NODES) {
        return None;
    }
    let mut names = HashSet::new();
    for (i, c) in raw.chorda.iter().enumerate() {
        let p = root.key("chorda").idx(i);
        if !names.insert(c.name.clone()) {
            ctx.err(&p.key("name"), format!("chorda name `{}` is used twice", c.name));
        }
        if let Some(ch) = build_chorda(&case, c, &p, ctx) {
            case.chordae.push(ch);
        }
    }

    // [pressure]
    let pr = root.key("pressure");
    if let Some(rp) = &raw.pressure {
        if let Some(v) = rp.peak_mmhg {
            ctx.range(&pr.key("peak_mmhg"), v, 0.0, 400.0, false, "mmHg");
            case.pressure.peak_mmhg = v;
        }
        if let Some(s) = &rp.samples {
            let sp = pr.key("samples");
            if s.len() < 2 {
                ctx.err(&sp, "at least 2 samples [t_s, dp_mmHg] are required");
            }
            let mut last = -1.0;
            for (k, [t, dp]) in s.iter().enumerate() {
                let ep = sp.idx(k);
                if ctx.range(&ep.idx(0), *t, 0.0, case.slice.period_s, false, "s (0 to slice.period_s)")
                    && *t < last + MIN_DT_S
                {
                    ctx.err(
                        &ep.idx(0),
                        format!("sample times must increase strictly (by at least {MIN_DT_S} s): {t} after {last}"),
                    );
                }
                ctx.range(&ep.idx(1), *dp, -400.0, 400.0, false, "mmHg");
                last = *t;
                case.pressure.samples.push((*t, *dp));
            }
        }
        if rp.model.is_some() && rp.samples.is_some() {
            ctx.err(&pr.key("model"), "give either pressure.samples or pressure.model, not both");
        }
        case.pressure.model = rp.model;
    }

    // [motion]
    if let Some(m) = &raw.motion {
        let mp = root.key("motion");
        if let Some(f) = &m.frames_csv {
            let base = file.parent().unwrap_or(Path::new("."));
            let full: PathBuf = base.join(f);
            if !full.is_file() {
                ctx.err(&mp.key("frames_csv"), format!("frames file `{}` does not exist", full.display()));
            }
            case.motion.frames_csv = Some(full);
        }
        if !ctx.count(&mp.key("track"), "tracks", m.track.len(), limits::MAX_TRACKS) {
            return None;
        }
        for (name, tr) in &m.track {
            let tp = mp.key("track").key(name);
            if resolve_global_point(&case, name).is_none() {
                ctx.err(
                    &tp,
                    format!("track for `{name}`: no such point (a papillary tip or a leaflet node AL:k / PL:k)"),
                );
                continue;
            }
            if tr.t_s.is_empty() {
                ctx.err(&tp.key("t_s"), "a track needs at least one sample");
            }
            if tr.t_s.len() != tr.xy_mm.len() {
                ctx.err(&tp.key("xy_mm"), format!("{} positions for {} times", tr.xy_mm.len(), tr.t_s.len()));
            }
            let mut last = -1.0;
            for (k, t) in tr.t_s.iter().enumerate() {
                let ok = t.is_finite() && *t >= 0.0 && *t < case.slice.period_s;
                if !ok {
                    ctx.err(
                        &tp.key("t_s").idx(k),
                        format!(
                            "{t} is out of range: expected [0, {}) s (0 <= t < slice.period_s)",
                            case.slice.period_s
                        ),
                    );
                } else if *t < last + MIN_DT_S {
                    ctx.err(
                        &tp.key("t_s").idx(k),
                        format!("track times must increase strictly (by at least {MIN_DT_S} s): {t} after {last}"),
                    );
                }
                last = *t;
            }
            let mut xy = Vec::new();
            for (k, p) in tr.xy_mm.iter().enumerate() {
                if let Some(v) = ctx.point(&tp.key("xy_mm").idx(k), p) {
                    xy.push(v);
                }
            }
            // A surgeon's name (`AL:edge`, `PL:edge-4mm`) tracks the node it
            // maps to, so the kinematics prescribe that node.
            let point = match super::node_name::resolve(&case.leaflets, name) {
                Some((side, node, Some(_))) => format!("{}:{node}", side.as_str()),
                _ => name.clone(),
            };
            case.motion.tracks.push(Track { point, t_s: tr.t_s.clone(), xy_mm: xy });
        }
    }

    // [plan]
    if let Some(rp) = &raw.plan {
        case.plan = build_plan(&case, rp, &root.key("plan"), ctx);
    }

    // [uncertainty]
    if let Some(u) = &raw.uncertainty {
        case.uncertainty = build_uncertainty(u, &root.key("uncertainty"), ctx);
    }

    // [expected]
    if let Some(e) = &raw.expected {
        let ep = root.key("expected");
        ctx.range(&ep.key("best_peak_n"), e.best_peak_n, 1e-6, 1e4, false, "N");
        let rel_tol = e.rel_tol.unwrap_or(0.01);
        ctx.range(&ep.key("rel_tol"), rel_tol, 1e-9, 1.0, false, "");
        case.expected = Some(Expected { best_peak_n: e.best_peak_n, rel_tol });
    }
    case.node_aliases = super::node_name::aliases(raw, &case);

    // [circulation], [[load_case]], and pressure.model's orbit.
    build_circulation(raw, &mut case, ctx);
    build_load_cases(raw, &mut case, ctx);
    resolve_pressure_model(raw, &mut case, ctx);

    Some(case)
}

/// `leaflet.model`, `leaflet.degree`, `leaflet.elements` and the
/// per-leaflet `elements` (docs/iga.md): the mesh settings belong to the
/// isogeometric model and are refused with the link chain.
fn build_leaflet_model(raw: &RawLeaflets, leaflets: &[Leaflet; 2], lp: &FieldPath, ctx: &mut Ctx) -> LeafletModel {
    let iga = raw.model == Some(LeafletModelName::Iga);
    let not_iga = |what: &str| format!("`{what}` sets the isogeometric mesh: it needs leaflet.model = \"iga\"");
    if !iga {
        if raw.degree.is_some() {
            ctx.err(&lp.key("degree"), not_iga("degree"));
        }
        if raw.elements.is_some() {
            ctx.err(&lp.key("elements"), not_iga("elements"));
        }
        for side in Side::BOTH {
            if raw.sides.get(side.as_str()).is_some_and(|l| l.elements.is_some()) {
                ctx.err(&lp.key(side.as_str()).key("elements"), not_iga("elements"));
            }
        }
        return LeafletModel::Links;
    }
    let degree = raw.degree.unwrap_or(IGA_DEFAULT_DEGREE as i64);
    if !(2..=IGA_MAX_DEGREE as i64).contains(&degree) {
        ctx.err(
            &lp.key("degree"),
            format!(
                "{degree} is out of range: expected a degree from 2 to {IGA_MAX_DEGREE} (a Kirchhoff rod needs C1 curves)"
            ),
        );
    }
    let mut elements = [0usize; 2];
    for side in Side::BOTH {
        let own = raw.sides.get(side.as_str()).and_then(|l| l.elements);
        let (n, path) = match (own, raw.elements) {
            (Some(n), _) => (n, lp.key(side.as_str()).key("elements")),
            (None, Some(n)) => (n, lp.key("elements")),
            (None, None) => {
                ((IGA_DEFAULT_ELEMENTS_PER_LINK * leaflets[side as usize].links) as i64, lp.key("elements"))
            }
        };
        // The shared `leaflet.elements` is reported once, not per leaflet.
        let shared_reported =
            own.is_none() && side == Side::PL && raw.sides.get("AL").is_none_or(|l| l.elements.is_none());
        if !(1..=IGA_MAX_ELEMENTS as i64).contains(&n) && !shared_reported {
            ctx.err(&path, format!("{n} is out of range: expected 1 to {IGA_MAX_ELEMENTS} elements per leaflet"));
        }
        elements[side as usize] = n.clamp(1, IGA_MAX_ELEMENTS as i64) as usize;
    }
    let degree = degree.clamp(2, IGA_MAX_DEGREE as i64) as usize;
    // The rods must be buildable from the points (they are, for distinct
    // points; a failure here is reported rather than met in the solver).
    for (side, l) in Side::BOTH.iter().zip(leaflets) {
        let built =
            crate::geometry::leaflet::iga_reference(&l.points_mm, degree, elements[*side as usize]).and_then(|c| {
                crate::iga::rod::Rod::new(
                    c,
                    crate::iga::rod::RodSection::leaflet(l.modulus_mpa, l.thickness_mm, 1.0),
                    Default::default(),
                )
            });
        if let Err(e) = built {
            ctx.err(&lp.key(side.as_str()).key("points_mm"), format!("no isogeometric leaflet from these points: {e}"));
        }
    }
    LeafletModel::Iga(IgaMesh { degree, elements })
}

fn build_leaflet(side: Side, l: &RawLeaflet, iga: bool, p: &FieldPath, ctx: &mut Ctx) -> Option<Leaflet> {
    let n0 = ctx.issues.len();
    let default_links = if side == Side::AL { 10 } else { 8 };
    let links = l.links.unwrap_or(default_links);
    if !(1..=limits::MAX_LINKS as i64).contains(&links) {
        ctx.err(
            &p.key("links"),
            format!("{links} is out of range: expected 1 to {} links (docs/limits.md)", limits::MAX_LINKS),
        );
    }
    let thickness_mm = l.thickness_mm.unwrap_or(1.0);
    ctx.range(&p.key("thickness_mm"), thickness_mm, 0.01, 10.0, false, "mm");
    let modulus_mpa = l.modulus_mpa.unwrap_or(6.0);
    ctx.range(&p.key("modulus_mpa"), modulus_mpa, 0.1, 1e5, false, "MPa");
    let pp = p.key("points_mm");
    if !ctx.count(&pp, "points", l.points_mm.len(), limits::MAX_LEAFLET_POINTS) {
        return None;
    }
    if l.points_mm.len() < 2 {
        ctx.err(&pp, format!("{} point(s): at least 2 are required (hinge to free edge)", l.points_mm.len()));
    }
    let mut pts: Vec<Vec2> = Vec::new();
    for (k, xy) in l.points_mm.iter().enumerate() {
        if let Some(v) = ctx.point(&pp.idx(k), xy) {
            if let Some(prev) = pts.last()
                && (v - prev).norm() < 1e-6
            {
                ctx.err(&pp.idx(k), "repeats the previous point");
            }
            pts.push(v);
        }
    }
    if ctx.issues.len() != n0 {
        return None;
    }
    let links = links as usize;
    // The isogeometric leaflet names its stations on the fitted curve,
    // also when the points are exactly the link chain's nodes.
    let nodes =
        if iga { crate::geometry::leaflet::stations_on_fit(&pts, links) } else { resample_leaflet(&pts, links) };
    if nodes.iter().any(|n| !n.x.is_finite() || !n.y.is_finite())
        || nodes.windows(2).any(|w| (w[1] - w[0]).norm() < 1e-6)
    {
        ctx.err(&pp, "the points do not give a chain of non-zero links");
        return None;
    }
    Some(Leaflet { side, points_mm: pts, links, thickness_mm, modulus_mpa, nodes })
}

/// Refuses leaflets that cross in the starting geometry: a link of one
/// (between its resampled nodes) properly intersecting a link of the
/// other. The solvers keep the leaflets apart by contact, which cannot
/// undo a crossing (each node would be pushed to the wrong side), and the
/// reference geometry is the zero-stress state, so a crossing is an input
/// error, not a state to simulate.
fn check_leaflets_apart(leaflets: &[Leaflet; 2], lp: &FieldPath, ctx: &mut Ctx) {
    let cross = |u: Vec2, v: Vec2| u.x * v.y - u.y * v.x;
    let (al, pl) = (&leaflets[0].nodes, &leaflets[1].nodes);
    for i in 0..al.len().saturating_sub(1) {
        let (a0, a1) = (al[i], al[i + 1]);
        for j in 0..pl.len().saturating_sub(1) {
            let (b0, b1) = (pl[j], pl[j + 1]);
            let d1 = cross(a1 - a0, b0 - a0);
            let d2 = cross(a1 - a0, b1 - a0);
            let d3 = cross(b1 - b0, a0 - b0);
            let d4 = cross(b1 - b0, a1 - b0);
            if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
                let t = d3 / (d3 - d4);
                let at = a0 + (a1 - a0) * t;
                ctx.err(
                    &lp.key("PL").key("points_mm"),
                    format!(
                        "the leaflets cross in the starting geometry: AL link {i}-{} and PL link {j}-{} \
                         intersect at ({:.2}, {:.2}) mm; the leaflets must start apart (they may touch)",
                        i + 1,
                        j + 1,
                        at.x,
                        at.y
                    ),
                );
                return;
            }
        }
    }
}

/// Resolves a global point name: `AL:k`, `PL:k` or a papillary tip.
pub(crate) fn resolve_global_point(case: &Case, name: &str) -> Option<PointRef> {
    if let Some((side, node)) = case.leaflet_node(name) {
        return (node <= case.leaflet(side).links).then_some(PointRef::Leaflet { side, node });
    }
    case.papillary_index(name).map(PointRef::Papillary)
}

fn build_chorda(case: &Case, c: &RawChorda, p: &FieldPath, ctx: &mut Ctx) -> Option<Chorda> {
    let n0 = ctx.issues.len();
    if !valid_name(&c.name) {
        ctx.err(&p.key("name"), format!("`{}` is not a valid chorda name (non-empty, no `:`, `/` or spaces)", c.name));
    }
    let neo = c.kind == ChordaKind::Neochord;

    // Inner nodes.
    let mut inner: Vec<(String, Vec2)> = Vec::new();
    if let Some(map) = &c.inner_mm {
        for (name, xy) in map {
            let ip = p.key("inner_mm").key(name);
            if !valid_name(name) {
                ctx.err(&ip, format!("`{name}` is not a valid inner node name (no `:`, `/` or spaces)"));
            } else if case.papillary_index(name).is_some() {
                ctx.err(&ip, format!("inner node `{name}` has the name of a papillary tip"));
            }
            if let Some(v) = ctx.point(&ip, xy) {
                inner.push((name.clone(), v));
            }
        }
    }

    // Segments.
    let sp = p.key("segments");
    if !ctx.count(&sp, "segments", c.segments.len(), limits::MAX_SEGMENTS_PER_CHORDA) {
        return None;
    }
    if c.segments.is_empty() {
        ctx.err(&sp, "a chorda needs at least one segment");
    }
    let mut ends: Vec<(PointRef, PointRef)> = Vec::new();
    for (k, [a, b]) in c.segments.iter().enumerate() {
        let ep = sp.idx(k);
        let mut res = [None, None];
        for (j, name) in [a, b].iter().enumerate() {
            let r = resolve_global_point(case, name)
                .or_else(|| inner.iter().position(|(n, _)| n == *name).map(PointRef::Inner));
            if r.is_none() {
                let hint = match parse_leaflet_node(name) {
                    Some((side, _)) => format!(
                        "`{name}` does not exist: {} has nodes 0 to {}",
                        side.as_str(),
                        case.leaflet(side).links
                    ),
                    None => {
                        let near = closest(
                            name,
                            case.papillary.iter().map(|p| p.name.as_str()).chain(inner.iter().map(|(n, _)| n.as_str())),
                        );
                        super::node_name::node_name_problem(case, name).unwrap_or_else(|| {
                            format!(
                                "`{name}` is not a papillary tip, a leaflet node or an inner node of this chorda{}",
                                near.map(|c| format!("; did you mean `{c}`?")).unwrap_or_default()
                            )
                        })
                    }
                };
                ctx.err(&ep.idx(j), hint);
            }
            res[j] = r;
        }
        if let [Some(ra), Some(rb)] = res {
            if ra == rb {
                ctx.err(&ep, format!("segment joins `{a}` to itself"));
            }
            ends.push((ra, rb));
        }
    }
    if ctx.issues.len() != n0 {
        return None;
    }

    // Tree check: no cycle, every part reaches an end, inner nodes used and
    // branching (a dangling inner node has no equilibrium).
    let mut verts: Vec<PointRef> = Vec::new();
    let vid = |verts: &mut Vec<PointRef>, r: PointRef| match verts.iter().position(|v| *v == r) {
        Some(i) => i,
        None => {
            verts.push(r);
            verts.len() - 1
        }
    };
    let mut sets = DisjointSets::default();
    let mut degree: BTreeMap<usize, usize> = BTreeMap::new();
    for (k, (a, b)) in ends.iter().enumerate() {
        let ia = vid(&mut verts, *a);
        let ib = vid(&mut verts, *b);
        sets.grow(verts.len());
        if !sets.union(ia, ib) {
            ctx.err(&sp.idx(k), "this segment closes a cycle: a chorda must be a tree");
        }
        if let PointRef::Inner(i) = a {
            *degree.entry(*i).or_default() += 1;
        }
        if let PointRef::Inner(i) = b {
            *degree.entry(*i).or_default() += 1;
        }
    }
    for (i, (name, _)) in inner.iter().enumerate() {
        match degree.get(&i).copied().unwrap_or(0) {
            0 => ctx.err(&p.key("inner_mm").key(name), format!("inner node `{name}` is not used by any segment")),
            1 => ctx.err(
                &p.key("inner_mm").key(name),
                format!("inner node `{name}` has a single segment: a branch point needs at least two"),
            ),
            _ => {}
        }
    }
    // Each component must hold an end (leaflet node or papillary tip).
    let mut anchored: HashSet<usize> = HashSet::new();
    for (i, v) in verts.iter().enumerate() {
        if !matches!(v, PointRef::Inner(_)) {
            anchored.insert(sets.find(i));
        }
    }
    for (i, v) in verts.iter().enumerate() {
        if let PointRef::Inner(k) = v
            && !anchored.contains(&sets.find(i))
        {
            ctx.err(
                &p.key("inner_mm").key(&inner[*k].0),
                format!("inner node `{}` is in a part of the chorda not connected to any end", inner[*k].0),
            );
        }
    }

    // Laws, rest lengths, cross-section.
    let nseg = ends.len();
    let tissue = c.tissue.unwrap_or(TissueState::Healthy);
    let state = c.state.unwrap_or_default();
    let mut cut = vec![false; nseg];
    if let Some(cs) = &c.cut {
        for (k, &i) in cs.iter().enumerate() {
            if i < 0 || i as usize >= nseg {
                ctx.err(
                    &p.key("cut").idx(k),
                    format!("segment index {i} does not exist: expected 0 to {}", nseg.saturating_sub(1)),
                );
            } else if cut[i as usize] {
                ctx.err(&p.key("cut").idx(k), format!("segment {i} is listed twice"));
            } else {
                cut[i as usize] = true;
            }
        }
    }
    let ref_len = |k: usize| -> Real {
        let (a, b) = ends[k];
        (pos_of(case, &inner, a) - pos_of(case, &inner, b)).norm()
    };
    let mut rest = vec![0.0; nseg];
    for k in 0..nseg {
        rest[k] = ref_len(k);
    }
    let mut laws = vec![SegmentLaw::Table1; nseg];
    let (cross_section, suture, critical_n);
    if neo {
        for (field, set) in [
            ("cross_section_mm2", c.cross_section_mm2.is_some()),
            ("tissue", c.tissue.is_some()),
            ("law", c.law.is_some()),
            ("five_element", c.five_element.is_some()),
            ("stiffness_n_per_mm", c.stiffness_n_per_mm.is_some()),
            ("rest_mm", c.rest_mm.is_some()),
            ("inner_mm", c.inner_mm.is_some()),
        ] {
            if set {
                ctx.err(
                    &p.key(field),
                    format!("`{field}` does not apply to a neochord: its law comes from `suture` and `length_mm`"),
                );
            }
        }
        if nseg != 1 {
            ctx.err(&sp, format!("a neochord is one segment (anchor to leaflet node); got {nseg}"));
        }
        let s = build_suture(c.suture.as_ref(), &p.key("suture"), ctx, true);
        let lp = p.key("length_mm");
        match c.length_mm {
            None => ctx.err(&lp, "a neochord needs its sewn length `length_mm`"),
            Some(l) => {
                if ctx.range(&lp, l, 0.01, COORD_LIMIT_MM, false, "mm") {
                    rest[0] = l;
                    laws[0] = SegmentLaw::Linear { c: s.stiffness(l) };
                }
            }
        }
        cross_section = s.area_mm2();
        critical_n = s.limit_n;
        suture = Some(s);
    } else {
        for (field, set) in [("length_mm", c.length_mm.is_some()), ("suture", c.suture.is_some())] {
            if set {
                ctx.err(&p.key(field), format!("`{field}` is only for kind = \"neochord\""));
            }
        }
        let cp = p.key("cross_section_mm2");
        cross_section = match c.cross_section_mm2 {
            None => {
                ctx.err(&cp, "a native chorda needs `cross_section_mm2` (it selects the Table 2 row)");
                0.0
            }
            Some(s) => {
                ctx.range(&cp, s, 0.01, 20.0, false, "mm²");
                s
            }
        };
        critical_n = critical_force(cross_section, tissue);
        suture = None;
        let law = c.law.unwrap_or(LawName::Table1);
        if law != LawName::Linear && c.stiffness_n_per_mm.is_some() {
            ctx.err(&p.key("stiffness_n_per_mm"), "`stiffness_n_per_mm` is only for law = \"linear\"");
        }
        if law != LawName::FiveElement && c.five_element.is_some() {
            ctx.err(&p.key("five_element"), "`five_element` is only for law = \"five_element\"");
        }
        match law {
            LawName::Table1 => {}
            LawName::Linear => {
                let kp = p.key("stiffness_n_per_mm");
                match &c.stiffness_n_per_mm {
                    None => ctx.err(&kp, "law = \"linear\" needs `stiffness_n_per_mm` (one value, or one per segment)"),
                    Some(OneOrMany::One(v)) => {
                        if ctx.range(&kp, *v, 1e-6, 1e4, false, "N/mm") {
                            laws.iter_mut().for_each(|l| *l = SegmentLaw::Linear { c: *v });
                        }
                    }
                    Some(OneOrMany::Many(vs)) => {
                        if vs.len() != nseg {
                            ctx.err(&kp, format!("{} stiffnesses for {nseg} segments", vs.len()));
                        } else {
                            for (k, v) in vs.iter().enumerate() {
                                if ctx.range(&kp.idx(k), *v, 1e-6, 1e4, false, "N/mm") {
                                    laws[k] = SegmentLaw::Linear { c: *v };
                                }
                            }
                        }
                    }
                }
            }
            LawName::FiveElement => {
                let fp = p.key("five_element");
                match &c.five_element {
                    None => ctx.err(&fp, "law = \"five_element\" needs `five_element = { ep, e1, e2, eta1, eta2 }`"),
                    Some(f) => {
                        let mut ok = true;
                        for (n, v) in [("ep", f.ep), ("e1", f.e1), ("e2", f.e2)] {
                            ok &= ctx.range(&fp.key(n), v, 0.0, 1e4, false, "N/mm");
                        }
                        for (n, v) in [("eta1", f.eta1), ("eta2", f.eta2)] {
                            ok &= ctx.range(&fp.key(n), v, 1e-6, 1e6, false, "N·s/mm");
                        }
                        if ok && f.ep + f.e1 + f.e2 <= 0.0 {
                            ctx.err(&fp, "ep + e1 + e2 must be positive");
                            ok = false;
                        }
                        if ok {
                            let fpar = FiveParams { ep: f.ep, e1: f.e1, e2: f.e2, eta1: f.eta1, eta2: f.eta2 };
                            laws.iter_mut().for_each(|l| *l = SegmentLaw::FiveElement(fpar));
                        }
                    }
                }
            }
        }
        if let Some(rs) = &c.rest_mm {
            let rp = p.key("rest_mm");
            if rs.len() != nseg {
                ctx.err(&rp, format!("{} rest lengths for {nseg} segments", rs.len()));
            } else {
                for (k, v) in rs.iter().enumerate() {
                    if ctx.range(&rp.idx(k), *v, 0.01, COORD_LIMIT_MM, false, "mm") {
                        rest[k] = *v;
                    }
                }
            }
        }
    }
    for k in 0..nseg {
        if ref_len(k) < 1e-6 {
            ctx.err(&sp.idx(k), "segment has zero length in the reference geometry");
        }
    }
    if ctx.issues.len() != n0 {
        return None;
    }
    let segments = (0..nseg)
        .map(|k| Segment {
            from: ends[k].0,
            to: ends[k].1,
            rest_mm: rest[k],
            law: laws[k],
            cut: cut[k],
            rest_given: neo || c.rest_mm.is_some(),
        })
        .collect();
    Some(Chorda {
        name: c.name.clone(),
        kind: c.kind,
        inner,
        segments,
        cross_section_mm2: cross_section,
        tissue,
        state,
        suture,
        critical_n,
    })
}

fn pos_of(case: &Case, inner: &[(String, Vec2)], r: PointRef) -> Vec2 {
    match r {
        PointRef::Inner(i) => inner[i].1,
        PointRef::Leaflet { side, node } => case.leaflet(side).nodes[node],
        PointRef::Papillary(i) => case.papillary[i].pos,
    }
}

fn build_suture(s: Option<&RawSuture>, p: &FieldPath, ctx: &mut Ctx, allow_limit: bool) -> Suture {
    let mut out = Suture::default();
    if let Some(s) = s {
        if let Some(d) = s.diameter_mm {
            ctx.range(&p.key("diameter_mm"), d, 0.01, 5.0, false, "mm");
            out.diameter_mm = d;
        }
        if let Some(m) = s.modulus_mpa {
            ctx.range(&p.key("modulus_mpa"), m, 0.1, 1e5, false, "MPa");
            out.modulus_mpa = m;
        }
        if let Some(l) = s.limit_n {
            if !allow_limit {
                ctx.err(&p.key("limit_n"), "`limit_n` does not apply here");
            }
            ctx.range(&p.key("limit_n"), l, 0.01, 1e4, false, "N");
            out.limit_n = l;
        }
    }
    out
}

fn build_plan(case: &Case, rp: &RawPlan, p: &FieldPath, ctx: &mut Ctx) -> Option<Plan> {
    let mut plan = Plan::default();
    if let Some(n) = rp.max_neochordae {
        if !(0..=limits::MAX_NEOCHORDAE as i64).contains(&n) {
            ctx.err(
                &p.key("max_neochordae"),
                format!("{n} is out of range: expected 0 to {} (docs/limits.md)", limits::MAX_NEOCHORDAE),
            );
        } else {
            plan.max_neochordae = n as usize;
        }
    }
    let ap = p.key("attach");
    if rp.attach.is_empty() {
        ctx.err(&ap, "at least one candidate attachment node is required");
    }
    for (k, a) in rp.attach.iter().enumerate() {
        match case.leaflet_node(a) {
            Some((side, node)) if node >= 1 && node <= case.leaflet(side).links => {
                if plan.attach.contains(&(side, node)) {
                    ctx.err(&ap.idx(k), format!("`{a}` is listed twice"));
                }
                plan.attach.push((side, node));
            }
            Some((_, 0)) => {
                ctx.err(
                    &ap.idx(k),
                    format!("`{a}` is the annulus hinge: a neochord is sewn to a leaflet node 1 or more"),
                );
            }
            Some((side, _)) => ctx.err(
                &ap.idx(k),
                format!("`{a}` does not exist: {} has nodes 1 to {}", side.as_str(), case.leaflet(side).links),
            ),
            None => ctx.err(
                &ap.idx(k),
                super::node_name::node_name_problem(case, a)
                    .unwrap_or_else(|| format!("`{a}` is not a leaflet node (AL:k, AL:edge or AL:edge-Xmm)")),
            ),
        }
    }
    let anp = p.key("anchor");
    if rp.anchor.is_empty() {
        ctx.err(&anp, "at least one candidate anchor (papillary tip) is required");
    }
    for (k, a) in rp.anchor.iter().enumerate() {
        match case.papillary_index(a) {
            Some(i) => {
                if plan.anchor.contains(&i) {
                    ctx.err(&anp.idx(k), format!("`{a}` is listed twice"));
                }
                plan.anchor.push(i);
            }
            None => {
                let near = closest(a, case.papillary.iter().map(|p| p.name.as_str()))
                    .map(|c| format!("; did you mean `{c}`?"))
                    .unwrap_or_default();
                ctx.err(&anp.idx(k), format!("`{a}` is not a papillary tip{near}"))
            }
        }
    }
    if let Some([lo, hi]) = rp.length_mm {
        let lp = p.key("length_mm");
        let ok0 = ctx.range(&lp.idx(0), lo, 0.01, COORD_LIMIT_MM, false, "mm");
        let ok1 = ctx.range(&lp.idx(1), hi, 0.01, COORD_LIMIT_MM, false, "mm");
        if ok0 && ok1 && lo >= hi {
            ctx.err(&lp, format!("[{lo}, {hi}]: the lower bound must be below the upper"));
        }
        plan.length_mm = (lo, hi);
    }
    plan.suture = build_suture(rp.suture.as_ref(), &p.key("suture"), ctx, true);
    if let Some(mc) = &rp.may_cut
        && ctx.count(&p.key("may_cut"), "segments that may be cut", mc.len(), limits::MAX_MAY_CUT)
    {
        for (k, s) in mc.iter().enumerate() {
            let ep = p.key("may_cut").idx(k);
            let parsed = s.rsplit_once('/').and_then(|(c, i)| {
                let ci = case.chordae.iter().position(|ch| ch.name == c)?;
                let si: usize = i.parse().ok()?;
                Some((ci, si))
            });
            match parsed {
                Some((ci, si)) if si < case.chordae[ci].segments.len() => {
                    if case.chordae[ci].kind == ChordaKind::Neochord {
                        ctx.err(&ep, format!("`{s}` is a neochord: only native segments can be cut"));
                    }
                    let r = SegmentRef { chorda: ci, segment: si };
                    if plan.may_cut.contains(&r) {
                        ctx.err(&ep, format!("`{s}` is listed twice"));
                    }
                    plan.may_cut.push(r);
                }
                Some((ci, si)) => ctx.err(
                    &ep,
                    format!(
                        "`{s}`: chorda `{}` has segments 0 to {}, not {si}",
                        case.chordae[ci].name,
                        case.chordae[ci].segments.len() - 1
                    ),
                ),
                None => ctx.err(&ep, format!("`{s}` is not CHORDA/segment-index of a chorda in this case")),
            }
        }
    }
    if let Some(v) = rp.safety_factor {
        ctx.range(&p.key("safety_factor"), v, 1.0, 100.0, false, "");
        plan.safety_factor = v;
    }
    if let Some(v) = rp.tissue_limits {
        plan.tissue_limits = v;
    }
    if let Some(v) = rp.coaptation_min_mm {
        ctx.range(&p.key("coaptation_min_mm"), v, 0.0, 50.0, false, "mm");
        plan.coaptation_min_mm = v;
    }
    if let Some(v) = rp.prolapse_max_mm {
        ctx.range(&p.key("prolapse_max_mm"), v, -50.0, 50.0, false, "mm");
        plan.prolapse_max_mm = v;
    }
    if let Some(v) = rp.length_tolerance_mm {
        ctx.range(&p.key("length_tolerance_mm"), v, 0.0, 20.0, false, "mm");
        plan.length_tolerance_mm = v;
    }
    if let Some(v) = rp.objective {
        plan.objective = v;
    }
    if let Some(w) = &rp.weights {
        let wp = p.key("weights");
        let pw = w.peak.unwrap_or(1.0);
        let uw = w.uniform.unwrap_or(0.5);
        ctx.range(&wp.key("peak"), pw, 0.0, 1e6, false, "");
        ctx.range(&wp.key("uniform"), uw, 0.0, 1e6, false, "");
        plan.weights = (pw, uw);
    }
    // The size of the decision space, refused before any solve.
    let pairs = plan.attach.len() * plan.anchor.len();
    let n = limits::layout_count(pairs, plan.max_neochordae, plan.may_cut.len());
    if n > limits::MAX_LAYOUTS {
        ctx.err(
            p,
            format!(
                "this plan enumerates {n} layouts ({} attach x {} anchor, up to {} neochordae, {} segments that may be cut): the limit is {} (docs/limits.md); narrow `attach`, `anchor` or `max_neochordae`",
                plan.attach.len(),
                plan.anchor.len(),
                plan.max_neochordae,
                plan.may_cut.len(),
                limits::MAX_LAYOUTS
            ),
        );
    }
    if let Some(t) = rp.top {
        if !(1..=10000).contains(&t) {
            ctx.err(&p.key("top"), format!("{t} is out of range: expected 1 to 10000"));
        } else {
            plan.top = t as usize;
        }
    }
    if let Some(v) = rp.min_success {
        ctx.range(&p.key("min_success"), v, 0.0, 1.0, false, "");
        plan.min_success = v;
    }
    if let Some(v) = rp.tie_rel {
        ctx.range(&p.key("tie_rel"), v, 0.0, 0.5, false, "");
        plan.tie_rel = v;
    }
    Some(plan)
}

fn build_uncertainty(u: &RawUncertainty, p: &FieldPath, ctx: &mut Ctx) -> Uncertainty {
    let mut out = Uncertainty::default();
    if let Some(n) = u.samples {
        let max = super::limits::MAX_MC_SAMPLES as i64;
        if !(0..=max).contains(&n) {
            ctx.err(
                &p.key("samples"),
                format!("{n} is out of range: expected 0 to {max} samples (the limit, docs/limits.md)"),
            );
        } else {
            out.samples = n as usize;
        }
    }
    if let Some(s) = u.seed {
        if s < 0 {
            ctx.err(&p.key("seed"), format!("{s} is out of range: expected a seed of 0 or more"));
        } else {
            out.seed = s as u64;
        }
    }
    if let Some(b) = u.table1 {
        out.table1 = b;
    }
    if let Some(b) = u.table2 {
        out.table2 = b;
    }
    let fields: [(&str, Option<f64>, Real, &str, &mut Real); 5] = [
        ("linear_cv", u.linear_cv, 2.0, "", &mut out.linear_cv),
        ("length_sd_mm", u.length_sd_mm, 5.0, "mm", &mut out.length_sd_mm),
        ("papillary_sd_mm", u.papillary_sd_mm, 10.0, "mm", &mut out.papillary_sd_mm),
        ("leaflet_cv", u.leaflet_cv, 2.0, "", &mut out.leaflet_cv),
        ("pressure_cv", u.pressure_cv, 1.0, "", &mut out.pressure_cv),
    ];
    for (name, v, hi, unit, slot) in fields {
        if let Some(v) = v {
            ctx.range(&p.key(name), v, 0.0, hi, false, unit);
            *slot = v;
        }
    }
    out
}

/// `[circulation]`: overrides of the Korakianitis-Shi parameters, each
/// range-checked (model.md "Circulation").
fn build_circulation(raw: &RawCase, case: &mut Case, ctx: &mut Ctx) {
    use crate::circulation::korakianitis_shi::{Valve, Vessel};
    let Some(rc) = &raw.circulation else {
        return;
    };
    let p = FieldPath::root().key("circulation");
    let k = &mut case.circulation;
    if let Some(v) = rc.total_volume_ml {
        ctx.range(&p.key("total_volume_ml"), v, 300.0, 5000.0, false, "ml");
        k.total_volume_ml = v;
    }
    let chambers =
        [("lv", &rc.lv, &mut k.lv), ("la", &rc.la, &mut k.la), ("rv", &rc.rv, &mut k.rv), ("ra", &rc.ra, &mut k.ra)];
    for (name, over, ch) in chambers {
        let Some(o) = over else { continue };
        let cp = p.key(name);
        if let Some(v) = o.e_min {
            ctx.range(&cp.key("e_min"), v, 0.0, 10.0, true, "mmHg/ml");
            ch.e_min = v;
        }
        if let Some(v) = o.e_max {
            ctx.range(&cp.key("e_max"), v, 0.0, 20.0, true, "mmHg/ml");
            ch.e_max = v;
        }
        if let Some(v) = o.v_ref {
            ctx.range(&cp.key("v_ref"), v, 0.0, 300.0, false, "ml");
            ch.v_ref = v;
        }
        if ch.e_max < ch.e_min {
            ctx.err(
                &cp,
                format!("e_max {} is below e_min {}: the end-systolic elastance is the larger one", ch.e_max, ch.e_min),
            );
        }
    }
    let valves: [(&str, &Option<RawValve>, &mut Valve); 4] = [
        ("mitral", &rc.mitral, &mut k.mitral),
        ("aortic", &rc.aortic, &mut k.aortic),
        ("tricuspid", &rc.tricuspid, &mut k.tricuspid),
        ("pulmonary", &rc.pulmonary, &mut k.pulmonary),
    ];
    for (name, over, va) in valves {
        let Some(o) = over else { continue };
        let vp = p.key(name);
        if let Some(v) = o.cq {
            ctx.range(&vp.key("cq"), v, 0.0, 5000.0, true, "ml/s/mmHg^0.5");
            va.cq = v;
        }
        if let Some(v) = o.rra {
            ctx.range(&vp.key("rra"), v, 0.0, 1.0, false, "(relative regurgitant area)");
            va.rra = v;
        }
    }
    let vessels: [(&str, &Option<RawVessel>, &mut Vessel, bool); 6] = [
        ("systemic_sinus", &rc.systemic_sinus, &mut k.systemic_sinus, true),
        ("systemic_artery", &rc.systemic_artery, &mut k.systemic_artery, true),
        ("systemic_vein", &rc.systemic_vein, &mut k.systemic_vein, false),
        ("pulmonary_sinus", &rc.pulmonary_sinus, &mut k.pulmonary_sinus, true),
        ("pulmonary_artery", &rc.pulmonary_artery, &mut k.pulmonary_artery, true),
        ("pulmonary_vein", &rc.pulmonary_vein, &mut k.pulmonary_vein, false),
    ];
    for (name, over, ve, has_l) in vessels {
        let Some(o) = over else { continue };
        let vp = p.key(name);
        if let Some(v) = o.r {
            ctx.range(&vp.key("r"), v, 0.0, 20.0, true, "mmHg·s/ml");
            ve.r = v;
        }
        if let Some(v) = o.c {
            ctx.range(&vp.key("c"), v, 0.0, 200.0, true, "ml/mmHg");
            ve.c = v;
        }
        if let Some(v) = o.l {
            if has_l {
                ctx.range(&vp.key("l"), v, 0.0, 0.1, true, "mmHg·s²/ml");
                ve.l = v;
            } else {
                ctx.err(&vp.key("l"), format!("`{name}` has no inertance in this model (the veins are R and C only)"));
            }
        }
    }
}

/// `[[load_case]]`: a name, and either a peak pressure or a scaled
/// circulation.
fn build_load_cases(raw: &RawCase, case: &mut Case, ctx: &mut Ctx) {
    let mut names = HashSet::new();
    for (i, lc) in raw.load_case.iter().enumerate() {
        let p = FieldPath::root().key("load_case").idx(i);
        if lc.name.trim().is_empty() {
            ctx.err(&p.key("name"), "the load case name is empty");
        } else if !names.insert(lc.name.clone()) {
            ctx.err(&p.key("name"), format!("load case name `{}` is used twice", lc.name));
        }
        let scaled = lc.heart_rate_bpm.is_some() || lc.e_max_scale.is_some() || lc.systemic_r_scale.is_some();
        let kind = match (lc.peak_mmhg, scaled) {
            (Some(_), true) => {
                ctx.err(
                    &p.key("peak_mmhg"),
                    "give either peak_mmhg or a scaled circulation (heart_rate_bpm, e_max_scale, systemic_r_scale), not both",
                );
                continue;
            }
            (None, false) => {
                ctx.err(&p, "a load case needs peak_mmhg, or one of heart_rate_bpm, e_max_scale, systemic_r_scale");
                continue;
            }
            (Some(v), false) => {
                ctx.range(&p.key("peak_mmhg"), v, 0.0, 400.0, true, "mmHg");
                LoadKind::Peak { peak_mmhg: v }
            }
            (None, true) => {
                if let Some(v) = lc.heart_rate_bpm {
                    ctx.range(&p.key("heart_rate_bpm"), v, 30.0, 220.0, false, "beats/min");
                }
                let e = lc.e_max_scale.unwrap_or(1.0);
                ctx.range(&p.key("e_max_scale"), e, 0.1, 5.0, false, "");
                let r = lc.systemic_r_scale.unwrap_or(1.0);
                ctx.range(&p.key("systemic_r_scale"), r, 0.1, 5.0, false, "");
                LoadKind::Scaled { heart_rate_bpm: lc.heart_rate_bpm, e_max_scale: e, systemic_r_scale: r }
            }
        };
        case.load_cases.push(LoadCase { name: lc.name.clone(), kind });
    }
}

/// `pressure.model = "korakianitis-shi"`: the orbit of the case's
/// circulation at the slice's period gives dp(t), and `peak_mmhg` defaults
/// to its peak. Only on an otherwise valid case (the orbit is computed
/// here, once, so every command sees the same pressure).
fn resolve_pressure_model(raw: &RawCase, case: &mut Case, ctx: &mut Ctx) {
    case.pressure.peak_given = raw.pressure.as_ref().is_some_and(|p| p.peak_mmhg.is_some());
    if case.pressure.model != Some(PressureModelName::KorakianitisShi) || !ctx.issues.is_empty() {
        return;
    }
    let mp = FieldPath::root().key("pressure").key("model");
    let period = case.slice.period_s;
    if !(0.25..=2.0).contains(&period) {
        ctx.err(
            &FieldPath::root().key("slice").key("period_s"),
            format!("{period} s is out of range for the circulation model: expected [0.25, 2] s (30-240 beats/min)"),
        );
        return;
    }
    match crate::circulation::periodic_orbit(&case.circulation, period, &Default::default()) {
        Ok(o) if o.summary.dp_peak_mmhg.is_nan() || o.summary.dp_peak_mmhg > 400.0 => ctx.err(
            &mp,
            format!(
                "the circulation of this case ([circulation]) peaks at a transmitral pressure of {:.0} mmHg, beyond the plausible 400 mmHg",
                o.summary.dp_peak_mmhg
            ),
        ),
        Ok(o) => {
            if !case.pressure.peak_given {
                case.pressure.peak_mmhg = o.summary.dp_peak_mmhg;
            }
            case.pressure.circulation_dp = o.series.dp;
        }
        Err(e) => ctx.err(&mp, format!("the circulation of this case ([circulation]) cannot drive the valve: {e}")),
    }
}
