//! Converged rods (issue 24, `leaflet.model = "converged"`): the leaflet discretisation a case is
//! solved on, chosen to meet an accuracy target, and the estimate of its
//! error that every answer carries.
//!
//! **Converged cases** (`leaflet.model = "converged"`): the
//! valve as given (no neochordae) is solved at its peak pressure from rest
//! on rods of the target's degree with m = 1, 2, 4, … elements per link
//! (every mesh has the same stations and the same rest shape). Mesh m's
//! error is Richardson's estimate from meshes m and 2m, e_m = (q_m −
//! q_2m) 2^r/(2^r − 1), with the order r observed from m/2, m, 2m when
//! three meshes exist ([`observed_order`], clamped to [`ORDER_BAND`]) and
//! [`ASSUMED_ORDER`] otherwise. The coarsest m whose estimate is within
//! [`SAFETY`] times the target for the chordal forces (relative to the
//! peak force), the coaptation and the prolapse is chosen: the margin is
//! for the repaired valves the planner solves on the same mesh, which the
//! estimate of the unrepaired valve stands for. When even the finest mesh
//! within the case limits misses the target, [`resolve`] says so
//! ([`Shortfall`]). When the valve as given does not solve (a flail
//! leaflet), no estimate exists: the mesh is
//! [`crate::case::CONVERGED_FALLBACK_ELEMENTS_PER_LINK`] per link and the
//! record says why (`not_estimated`); the planner then estimates at its
//! optimum instead.
//!
//! **Fixed models** (`"links"`, `"iga"`): the case's own mesh, with the
//! two-mesh estimate of `mechanics::discretisation::estimate`.

use super::discretisation::{self, Answer, answer, with_iga};
use super::leaflets::iga::mesh_label;
use crate::Real;
use crate::case::{AccuracyRecord, AccuracyTarget, Case, ErrorEstimate, IGA_MAX_ELEMENTS, IgaMesh, LeafletModel, Side};

/// The share of the target a base-valve estimate must stay within.
pub const SAFETY: Real = 0.5;
/// The order assumed with two meshes only.
pub const ASSUMED_ORDER: Real = 2.0;
/// The band an observed order is clamped to.
pub const ORDER_BAND: (Real, Real) = (1.0, 8.0);

/// A converged case whose target cannot be met within the case limits.
#[derive(Clone, Debug)]
pub struct Shortfall {
    /// The case resolved to the finest mesh tried (its record `not_met`).
    pub case: Box<Case>,
    /// What was reached, for the user.
    pub message: String,
}

/// The observed order from three answers at h, h/2, h/4 of one quantity's
/// differences d1 = |q_h − q_h/2|, d2 = |q_h/2 − q_h/4|: log2(d1/d2),
/// clamped to [`ORDER_BAND`]; None when d2 is at round-off or the
/// differences do not decrease.
pub fn observed_order(d1: Real, d2: Real) -> Option<Real> {
    (d2 > 1e-13 && d1 > d2).then(|| (d1 / d2).log2().clamp(ORDER_BAND.0, ORDER_BAND.1))
}

fn diffs(a: &Answer, b: &Answer) -> (Real, Real, Real, Real) {
    let peak = a.chorda_forces.iter().chain(&b.chorda_forces).fold(0.0, |m: Real, v| m.max(*v));
    let f = a.chorda_forces.iter().zip(&b.chorda_forces).fold(0.0, |m: Real, (x, y)| m.max((x - y).abs()));
    (
        if peak > 0.0 { f / peak } else { 0.0 },
        (a.coaptation_mm - b.coaptation_mm).abs(),
        (a.prolapse_mm - b.prolapse_mm).abs(),
        peak,
    )
}

/// Richardson's error estimate of `coarse` from `fine` (one refinement by
/// 2), the order observed with `coarser` when given.
pub fn estimate_of(coarser: Option<&Answer>, coarse: &Answer, fine: &Answer) -> ErrorEstimate {
    let (f1, c1, p1, _) = diffs(coarse, fine);
    let orders = coarser.map(|c0| {
        let (f0, c0d, p0, _) = diffs(c0, coarse);
        [observed_order(f0, f1), observed_order(c0d, c1), observed_order(p0, p1)]
    });
    let order_of = |k: usize| orders.and_then(|o| o[k]);
    let factor = |r: Real| {
        let k = (2.0 as Real).powf(r);
        k / (k - 1.0)
    };
    let rf = order_of(0).unwrap_or(ASSUMED_ORDER);
    let rc = order_of(1).unwrap_or(ASSUMED_ORDER);
    let rp = order_of(2).unwrap_or(ASSUMED_ORDER);
    ErrorEstimate {
        force_rel: f1 * factor(rf),
        coaptation_mm: c1 * factor(rc),
        prolapse_mm: p1 * factor(rp),
        order: rf,
        observed: order_of(0).is_some(),
    }
}

/// Whether `e` is within `share` of target `t`.
pub fn within(e: &ErrorEstimate, t: &AccuracyTarget, share: Real) -> bool {
    e.force_rel <= share * t.force_rel && e.coaptation_mm <= share * t.length_mm && e.prolapse_mm <= share * t.length_mm
}

/// The meshes a converged case tries, coarse to fine: m = 1, 2, 4, …
/// elements per link of degree `t.degree`, within the element limit.
pub fn ladder(case: &Case, t: &AccuracyTarget) -> Vec<IgaMesh> {
    let links = [case.leaflet(Side::AL).links, case.leaflet(Side::PL).links];
    let mut out = Vec::new();
    let mut m = 1;
    while m * links[0].max(links[1]) <= IGA_MAX_ELEMENTS {
        out.push(IgaMesh { degree: t.degree, elements: [m * links[0], m * links[1]] });
        m *= 2;
    }
    out
}

/// `case` with its leaflet model resolved (module docs): a converged case
/// on the mesh that meets its target, any case with its
/// [`AccuracyRecord`] in `accuracy`. `Err` when a converged case's target
/// cannot be met within the case limits.
pub fn resolve(case: &Case) -> Result<Case, Shortfall> {
    let t = match case.leaflet_model {
        LeafletModel::Converged(t) => t,
        _ => return Ok(fixed(case)),
    };
    let meshes = ladder(case, &t);
    let mut answers: Vec<(IgaMesh, Answer)> = Vec::new();
    let mut failure: Option<String> = None;
    for mesh in &meshes {
        match answer(&with_iga(case, *mesh)) {
            Ok(a) => answers.push((*mesh, a)),
            Err(e) => {
                failure = Some(format!("at {}: {e}", mesh_label(mesh)));
                break;
            }
        }
        let n = answers.len();
        if n >= 2 {
            let coarser = (n >= 3).then(|| &answers[n - 3].1);
            let e = estimate_of(coarser, &answers[n - 2].1, &answers[n - 1].1);
            if within(&e, &t, SAFETY) {
                return Ok(resolved(case, answers[n - 2].0, &t, &answers, "met", None, Some(e)));
            }
        }
    }
    let n = answers.len();
    if n < 2 {
        // No estimate: the valve as given does not solve (or one mesh only).
        let mesh = super::leaflets::fallback_mesh(case, t);
        let why = failure.unwrap_or_else(|| "one mesh only within the element limit".into());
        let reason = format!(
            "the valve as given does not solve on the meshes tried ({why}): no estimate; solved on {}",
            mesh_label(&mesh)
        );
        return Ok(resolved(case, mesh, &t, &answers, "not_estimated", Some(reason), None));
    }
    let coarser = (n >= 3).then(|| &answers[n - 3].1);
    let e = estimate_of(coarser, &answers[n - 2].1, &answers[n - 1].1);
    // The finest solved mesh is the best answer there is; its error is at
    // most the estimate of the one before.
    let mesh = answers[n - 1].0;
    let why = match &failure {
        Some(f) => format!("the next mesh did not solve ({f})"),
        None => format!("{} elements per leaflet is the limit", IGA_MAX_ELEMENTS),
    };
    let message = format!(
        "the accuracy target (chordal forces within {} % of the peak force, coaptation and prolapse within {} mm) \
         cannot be met within the case limits: {why}; on {} the estimated error is {:.3} % of the peak force, \
         coaptation {:.3} mm, prolapse {:.3} mm",
        100.0 * t.force_rel,
        t.length_mm,
        mesh_label(&answers[n - 2].0),
        100.0 * e.force_rel,
        e.coaptation_mm,
        e.prolapse_mm
    );
    let c = resolved(case, mesh, &t, &answers, "not_met", Some(message.clone()), Some(e));
    Err(Shortfall { case: Box::new(c), message })
}

fn resolved(
    case: &Case,
    mesh: IgaMesh,
    t: &AccuracyTarget,
    answers: &[(IgaMesh, Answer)],
    status: &'static str,
    reason: Option<String>,
    estimate: Option<ErrorEstimate>,
) -> Case {
    let mut c = with_iga(case, mesh);
    c.accuracy = Some(AccuracyRecord {
        mode: "converged",
        status,
        reason,
        target: Some(*t),
        label: mesh_label(&mesh),
        meshes: answers.iter().map(|(m, _)| mesh_label(m)).collect(),
        estimate,
    });
    c
}

/// A fixed model's record: its two-mesh estimate
/// ([`discretisation::estimate`]), or why there is none.
fn fixed(case: &Case) -> Case {
    let mut c = case.clone();
    let lbl = discretisation::label(case);
    let (status, reason, estimate, meshes) = match discretisation::estimate(case) {
        Ok(e) => (
            "estimated",
            None,
            Some(ErrorEstimate {
                force_rel: e.max_rel_force_error,
                coaptation_mm: e.coaptation_error_mm.abs(),
                prolapse_mm: e.prolapse_error_mm.abs(),
                order: e.order,
                observed: false,
            }),
            vec![e.coarse.clone(), e.fine.clone()],
        ),
        Err(why) => ("not_estimated", Some(why), None, vec![lbl.clone()]),
    };
    c.accuracy = Some(AccuracyRecord { mode: "fixed", status, reason, target: None, label: lbl, meshes, estimate });
    c
}
