//! The discretisation error of a case's leaflets (issue 13): the same
//! valve with its leaflets discretised differently, every leaflet point
//! keeping its meaning, and the estimate `chordplan check` reports.
//!
//! **Refining a case.** A link chain of `links` links refines to `f links`
//! links resampled at equal arc length on the fitted leaflet (the cubic
//! B-spline through the points, [`crate::geometry::leaflet::fitted_curve`]),
//! and `AL:k` becomes `AL:f k`: the same station, the k-th of `links + 1`
//! points equally spaced in arc length. (A case whose points are exactly
//! its `links + 1` nodes uses them as given, a polygon inscribed in that
//! curve: the refined chain lies on the curve itself, so the difference
//! includes the polygon's geometric error, which is part of the link
//! chain's discretisation error.) An isogeometric case refines its
//! elements (h) or its degree (p) on the same fitted leaflet; its
//! stations do not move.
//!
//! **The estimate** ([`estimate`]): the case is solved at its own
//! discretisation (h) and at the refined one (h/2: twice the links, or
//! twice the elements). For each chorda force, coaptation and prolapse
//! the difference q_h - q_{h/2} is reported and, with the order r of the
//! model (measured on the reference valves, docs/iga.md: [`LINK_ORDER`],
//! [`IGA_ORDER`]), Richardson's estimate of the error of the case's own
//! answer, e_h = (q_h - q_{h/2}) 2^r / (2^r - 1), and of the refined
//! answer, e_{h/2} = (q_h - q_{h/2}) / (2^r - 1). The largest relative
//! chorda-force error (relative to the largest chorda force, so that a
//! nearly slack chorda does not dominate) summarises it.

use super::mechanical;
use super::network::{Mode, Network, Workspace};
use super::results;
use crate::case::{Case, IgaMesh, LeafletModel, PointRef, Side};
use crate::{MMHG_TO_N_PER_MM2, Real};

/// Convergence order of the link chain's chordal forces in the link
/// length (measured, docs/iga.md).
pub const LINK_ORDER: Real = 2.0;
/// Convergence order of the isogeometric leaflets' chordal forces in the
/// element size at the default degree (measured, docs/iga.md).
pub const IGA_ORDER: Real = 2.0;

/// `case` with `factor` times as many links per leaflet, on the fitted
/// leaflet, every leaflet point `AL:k` renamed `AL:(factor k)`, rest lengths
/// taken from the geometry re-derived. The leaflet model becomes the link
/// chain. `factor` 1 keeps the link chain of the case as it is.
pub fn with_links(case: &Case, factor: usize) -> Case {
    let mut c = case.clone();
    let f = factor.max(1);
    if f == 1 && case.leaflet_model == LeafletModel::Links {
        return c;
    }
    c.leaflet_model = LeafletModel::Links;
    for l in c.leaflets.iter_mut() {
        l.links *= f;
        l.nodes = crate::geometry::leaflet::stations_on_fit(&l.points_mm, l.links);
    }
    remap_nodes(&mut c, f);
    rederive_rest(&mut c);
    c
}

/// `case` with isogeometric leaflets of `mesh` (its stations `AL:k` as in
/// the case), rest lengths taken from the geometry re-derived.
pub fn with_iga(case: &Case, mesh: IgaMesh) -> Case {
    let mut c = case.clone();
    c.leaflet_model = LeafletModel::Iga(mesh);
    for l in c.leaflets.iter_mut() {
        l.nodes = crate::geometry::leaflet::stations_on_fit(&l.points_mm, l.links);
    }
    rederive_rest(&mut c);
    c
}

/// The case's own discretisation refined once: twice the links, or twice
/// the elements at the same degree.
pub fn refined(case: &Case) -> Case {
    match case.leaflet_model {
        LeafletModel::Links => with_links(case, 2),
        LeafletModel::Iga(m) => {
            with_iga(case, IgaMesh { degree: m.degree, elements: [2 * m.elements[0], 2 * m.elements[1]] })
        }
    }
}

fn remap_nodes(c: &mut Case, f: usize) {
    for ch in c.chordae.iter_mut() {
        for s in ch.segments.iter_mut() {
            for p in [&mut s.from, &mut s.to] {
                if let PointRef::Leaflet { node, .. } = p {
                    *node *= f;
                }
            }
        }
    }
    if let Some(plan) = c.plan.as_mut() {
        for a in plan.attach.iter_mut() {
            a.1 *= f;
        }
    }
    for a in c.node_aliases.iter_mut() {
        a.node *= f;
    }
    for t in c.motion.tracks.iter_mut() {
        if let Some((side, k)) = crate::case::parse_leaflet_node(&t.point) {
            t.point = format!("{}:{}", side.as_str(), k * f);
        }
    }
}

fn rederive_rest(c: &mut Case) {
    for ci in 0..c.chordae.len() {
        for si in 0..c.chordae[ci].segments.len() {
            let s = &c.chordae[ci].segments[si];
            if !s.rest_given {
                let l = (c.point_pos(ci, s.to) - c.point_pos(ci, s.from)).norm();
                c.chordae[ci].segments[si].rest_mm = l;
            }
        }
    }
}

/// The quantities compared between two discretisations.
#[derive(Clone, Debug, PartialEq)]
pub struct Answer {
    /// Force of every chorda (its largest segment force), N, case order.
    pub chorda_forces: Vec<Real>,
    /// Coaptation length, mm.
    pub coaptation_mm: Real,
    /// Prolapse, mm.
    pub prolapse_mm: Real,
}

/// Solves `case` at its peak pressure from rest (mechanical mode).
/// `Err` with the status line when the solve does not converge.
pub fn answer(case: &Case) -> Result<Answer, String> {
    let net = Network::build(case, Mode::Mechanical);
    let mut ws = Workspace::new(&net);
    let mut x = net.ref_pos.clone();
    let rep = mechanical::solve_from_rest(&net, &mut x, case.pressure.peak_mmhg * MMHG_TO_N_PER_MM2, &mut ws);
    if !rep.status.is_converged() {
        return Err(format!("{} ({})", rep.status.as_str(), rep.status.detail()));
    }
    let forces = results::static_forces(&net, &x);
    let chorda_forces = net
        .chordae
        .iter()
        .take(case.chordae.len())
        .map(|c| c.segments.clone().map(|k| forces[k]).fold(0.0, Real::max))
        .collect();
    let (coaptation_mm, prolapse_mm) = results::closure(&net, &x);
    Ok(Answer { chorda_forces, coaptation_mm, prolapse_mm })
}

/// A two-refinement error estimate of a case's answer.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// The case's discretisation, e.g. `links 10/8` or `iga p=3, 10/8 elements`.
    pub coarse: String,
    /// The refined one.
    pub fine: String,
    /// The order r used.
    pub order: Real,
    /// The case's answer.
    pub at_case: Answer,
    /// The refined answer.
    pub refined: Answer,
    /// Richardson's error estimate of the case's chorda forces,
    /// e_h = (q_h - q_{h/2}) 2^r/(2^r - 1), N.
    pub force_error_n: Vec<Real>,
    /// The same for coaptation, mm.
    pub coaptation_error_mm: Real,
    /// The same for prolapse, mm.
    pub prolapse_error_mm: Real,
    /// The largest |force error| relative to the largest chorda force.
    pub max_rel_force_error: Real,
}

/// The label of a case's discretisation.
pub fn label(case: &Case) -> String {
    let (a, p) = (case.leaflet(Side::AL).links, case.leaflet(Side::PL).links);
    match case.leaflet_model {
        LeafletModel::Links => format!("links {a}/{p}"),
        LeafletModel::Iga(m) => format!("iga p={}, {}/{} elements", m.degree, m.elements[0], m.elements[1]),
    }
}

/// The convergence order r assumed for `case`'s model.
pub fn order(case: &Case) -> Real {
    match case.leaflet_model {
        LeafletModel::Links => LINK_ORDER,
        LeafletModel::Iga(_) => IGA_ORDER,
    }
}

/// The discretisation error estimate of `case` from two solves (module
/// docs). `Err` says which solve failed (a flail valve, say).
pub fn estimate(case: &Case) -> Result<Estimate, String> {
    // The refined solve must stay within what a case may ask for, so that
    // `check` stays bounded (docs/limits.md): a 400-element rod is not.
    if let LeafletModel::Iga(m) = case.leaflet_model
        && 2 * m.elements[0].max(m.elements[1]) > crate::case::IGA_MAX_ELEMENTS
    {
        return Err(format!(
            "the refined mesh ({}) would be over the {}-element limit of a leaflet: the estimate needs at most {} elements",
            label(&refined(case)),
            crate::case::IGA_MAX_ELEMENTS,
            crate::case::IGA_MAX_ELEMENTS / 2
        ));
    }
    let fine_case = refined(case);
    let at_case = answer(case).map_err(|e| format!("at the case's discretisation ({}): {e}", label(case)))?;
    let refined_answer =
        answer(&fine_case).map_err(|e| format!("at the refined discretisation ({}): {e}", label(&fine_case)))?;
    let order = order(case);
    let k = 2f64.powf(order);
    let factor = k / (k - 1.0);
    let force_error_n: Vec<Real> =
        at_case.chorda_forces.iter().zip(&refined_answer.chorda_forces).map(|(a, b)| (a - b) * factor).collect();
    let fmax = at_case.chorda_forces.iter().chain(&refined_answer.chorda_forces).fold(0.0, |m: Real, v| m.max(*v));
    let max_rel_force_error =
        if fmax > 0.0 { force_error_n.iter().fold(0.0, |m: Real, e| m.max(e.abs())) / fmax } else { 0.0 };
    Ok(Estimate {
        coarse: label(case),
        fine: label(&fine_case),
        order,
        coaptation_error_mm: (at_case.coaptation_mm - refined_answer.coaptation_mm) * factor,
        prolapse_error_mm: (at_case.prolapse_mm - refined_answer.prolapse_mm) * factor,
        at_case,
        refined: refined_answer,
        force_error_n,
        max_rel_force_error,
    })
}
