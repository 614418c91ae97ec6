//! `compare`: given layouts (dozens to thousands) evaluated side by side on
//! one case, in parallel, reported in input order. The suture, safety
//! factor and limits come from the case's `[plan]` (defaults without one).
//! A layout whose solve fails gets its status and is infeasible; the others
//! are still evaluated.

use super::evaluate::{self, Evaluator, Metrics};
use super::layout::{Layout, NeoSpec};
use crate::Real;
use crate::case::spans::{FieldPath, SpanIndex};
use crate::case::{Case, CaseError, ChordaKind, Issue, SegmentRef};
use rayon::prelude::*;
use serde::Deserialize;
use std::path::Path;
use std::time::Instant;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLayouts {
    #[serde(default)]
    layout: Vec<RawLayout>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLayout {
    name: String,
    #[serde(default)]
    neochordae: Vec<RawNeo>,
    #[serde(default)]
    cut: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNeo {
    anchor: String,
    attach: String,
    length_mm: f64,
}

/// A named layout from a layouts file.
#[derive(Clone, Debug)]
pub struct NamedLayout {
    /// Its name.
    pub name: String,
    /// The layout.
    pub layout: Layout,
}

/// Reads and validates a layouts file against `case`.
pub fn load_layouts(path: &Path, case: &Case) -> Result<Vec<NamedLayout>, CaseError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CaseError::single(path, "(file)", None, format!("cannot read the layouts file: {e}")))?;
    parse_layouts(&text, path, case)
}

/// Parses layouts text; errors name the file, the field and the line.
pub fn parse_layouts(text: &str, path: &Path, case: &Case) -> Result<Vec<NamedLayout>, CaseError> {
    let spans = SpanIndex::new(text);
    let raw: RawLayouts = toml::from_str(text).map_err(|e| crate::case::validate::toml_error(&spans, &e, path))?;
    let mut issues = Vec::new();
    let mut err =
        |p: &FieldPath, m: String| issues.push(Issue { path: p.to_string(), line: spans.line_of(p), message: m });
    let mut out = Vec::new();
    if raw.layout.is_empty() {
        err(&FieldPath::root(), "no [[layout]] tables".into());
    }
    for (i, l) in raw.layout.iter().enumerate() {
        let lp = FieldPath::root().key("layout").idx(i);
        let mut lay = Layout::default();
        for (k, n) in l.neochordae.iter().enumerate() {
            let np = lp.key("neochordae").idx(k);
            let anchor = case.papillary_index(&n.anchor);
            if anchor.is_none() {
                err(&np.key("anchor"), format!("`{}` is not a papillary tip of the case", n.anchor));
            }
            let attach = case.leaflet_node(&n.attach).filter(|(s, k)| *k >= 1 && *k <= case.leaflet(*s).links);
            if attach.is_none() {
                err(
                    &np.key("attach"),
                    format!(
                        "`{}` is not a leaflet node AL:k / PL:k (k >= 1), AL:edge or AL:edge-Xmm of the case",
                        n.attach
                    ),
                );
            }
            if !(n.length_mm.is_finite() && n.length_mm > 0.0 && n.length_mm <= 200.0) {
                err(&np.key("length_mm"), format!("{} is out of range: expected (0, 200] mm", n.length_mm));
            }
            if let (Some(a), Some(t)) = (anchor, attach) {
                lay.neos.push(NeoSpec { anchor: a, attach: t, length_mm: n.length_mm });
            }
        }
        for (k, c) in l.cut.iter().enumerate() {
            let cp = lp.key("cut").idx(k);
            let r = c.rsplit_once('/').and_then(|(ch, s)| {
                let ci = case.chordae.iter().position(|x| x.name == ch)?;
                let si: usize = s.parse().ok()?;
                (si < case.chordae[ci].segments.len() && case.chordae[ci].kind != ChordaKind::Neochord)
                    .then_some(SegmentRef { chorda: ci, segment: si })
            });
            match r {
                Some(r) => lay.cuts.push(r),
                None => err(&cp, format!("`{c}` is not CHORDA/segment-index of a native chorda of the case")),
            }
        }
        out.push(NamedLayout { name: l.name.clone(), layout: lay });
    }
    if issues.is_empty() { Ok(out) } else { Err(CaseError { file: path.to_path_buf(), issues }) }
}

/// One compared layout.
#[derive(Clone, Debug)]
pub struct Compared {
    /// Its name.
    pub name: String,
    /// Its metrics.
    pub metrics: Metrics,
    /// Its Monte Carlo risk (with `risk`; `None` when its solve failed).
    pub risk: Option<crate::montecarlo::Risk>,
}

/// Evaluates every layout (in parallel; results in input order); with
/// `risk`, each layout also gets its Monte Carlo (the case's
/// `[uncertainty]`, common random numbers across layouts).
pub fn compare(
    case: &Case,
    layouts: &[NamedLayout],
    risk: bool,
    progress: bool,
) -> Result<(Vec<Compared>, Real), super::search::PlanError> {
    let t0 = Instant::now();
    let loads = evaluate::load_cases(case)
        .map_err(|e| super::search::PlanError::LoadCase(case.source.display().to_string(), e))?;
    let base = evaluate::base(case);
    let path = evaluate::base_path(&base);
    let plan = evaluate::plan_of(case);
    let draws = (risk && case.uncertainty.samples > 0)
        .then(|| crate::montecarlo::Draws::new(case, &case.uncertainty, plan.tissue_limits));
    let pb = if progress {
        let pb = indicatif::ProgressBar::with_draw_target(
            Some(layouts.len() as u64),
            indicatif::ProgressDrawTarget::stderr(),
        );
        pb.set_prefix("compare");
        pb
    } else {
        indicatif::ProgressBar::hidden()
    };
    let out: Vec<Compared> = layouts
        .par_iter()
        .map_init(
            || None::<Evaluator>,
            |_, l| {
                let mut ev = Evaluator::new(case, &base, &l.layout);
                ev.set_load_cases(&loads);
                ev.set_base_path(path.clone());
                ev.canonical = true;
                let lengths: Vec<Real> = l.layout.neos.iter().map(|n| n.length_mm).collect();
                let m = ev.eval_robust(&lengths, plan.length_tolerance_mm);
                let r = match &draws {
                    Some(d) if m.status.is_converged() => ev.risk(&lengths, d, false),
                    _ => None,
                };
                pb.inc(1);
                Compared { name: l.name.clone(), metrics: m, risk: r }
            },
        )
        .collect();
    pb.finish_and_clear();
    Ok((out, t0.elapsed().as_secs_f64()))
}
