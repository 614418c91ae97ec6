//! From the file as written ([`super::schema`]) to the validated [`Case`]:
//! defaults, plausible ranges, names, chorda trees.
//!
//! Every physical number has a plausible range; a value outside it is an
//! error that states the range, so that a typo never reaches the solver.
//! Validation computes no physics of its own: where an input is usable
//! only if the physics accepts it (a leaflet's nodes, an isogeometric rod,
//! the circulation's orbit), it calls the module that owns that physics.
//!
//! The files, in the order of the case format:
//!
//! - `mod.rs` (this file): the entry points ([`load`], [`parse`], …) and
//!   the order of the sections;
//! - `ctx.rs`: the collector of issues and the checks every section shares
//!   (a number in its range, a count within its limit, a point);
//! - `hints.rs`: TOML errors with the field and line, "did you mean";
//! - `leaflets.rs`: `[leaflet.*]`, the leaflets apart, the isogeometric mesh;
//! - `chordae.rs`: `[[chorda]]` trees, laws, F*, sutures;
//! - `sections.rs`: `[pressure]`, `[motion]`, `[expected]`;
//! - `plan.rs`: `[plan]` and `[uncertainty]`;
//! - `circulation.rs`: `[circulation]`, `[[load_case]]`, `pressure.model`;
//! - `plausible.rs`: dimensions and pressures a real valve can have (run on
//!   a case that passed every range check).

mod chordae;
mod circulation;
mod ctx;
mod hints;
mod leaflets;
mod plan;
mod plausible;
mod sections;

pub use super::limits::COORD_LIMIT_MM;
pub use ctx::MIN_DT_S;
pub(crate) use hints::toml_error;

use super::error::{CaseError, Issue, LoadError};
use super::limits;
use super::model::*;
use super::node_name;
use super::schema::*;
use super::spans::{FieldPath, SpanIndex};
use chordae::build_chordae;
use circulation::{build_circulation, build_load_cases, resolve_pressure_model};
use ctx::{Ctx, valid_name};
use leaflets::{build_leaflet_model, build_leaflets, check_leaflets_apart};
use plan::{build_plan, build_uncertainty};
use sections::{build_expected, build_motion, build_pressure};
use std::path::Path;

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
        plausible::check(&c, &raw, &mut ctx);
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
    let leaflets = build_leaflets(&raw.leaflet, &lp, ctx);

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
        accuracy: None,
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
    if !build_chordae(raw, &mut case, ctx) {
        return None;
    }

    // [pressure]
    if let Some(rp) = &raw.pressure {
        build_pressure(rp, &mut case, ctx);
    }

    // [motion]
    if let Some(m) = &raw.motion
        && !build_motion(m, file, &mut case, ctx)
    {
        return None;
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
        case.expected = Some(build_expected(e, ctx));
    }
    case.node_aliases = node_name::aliases(raw, &case);
    // [circulation], [[load_case]], and pressure.model's orbit.
    build_circulation(raw, &mut case, ctx);
    build_load_cases(raw, &mut case, ctx);
    resolve_pressure_model(raw, &mut case, ctx);

    Some(case)
}
