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

use super::leaflets;
use super::mechanical;
use super::network::{Mode, Network, Workspace};
use super::results;
use crate::case::Case;
use crate::{MMHG_TO_N_PER_MM2, Real};

pub use super::leaflets::iga::{IGA_ORDER, with_iga};
pub use super::leaflets::link_chain::{LINK_ORDER, with_links};

/// The case's own discretisation refined once: twice the links, or twice
/// the elements at the same degree.
pub fn refined(case: &Case) -> Case {
    leaflets::refined(case)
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
    let chorda_forces = net.chordae.iter().take(case.chordae.len()).map(|c| c.force(&forces)).collect();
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
    leaflets::discretisation(case).label
}

/// The convergence order r assumed for `case`'s model.
pub fn order(case: &Case) -> Real {
    leaflets::discretisation(case).order
}

/// The discretisation error estimate of `case` from two solves (module
/// docs). `Err` says which solve failed (a flail valve, say).
pub fn estimate(case: &Case) -> Result<Estimate, String> {
    // The refined solve must stay within what a case may ask for, so that
    // `check` stays bounded (docs/limits.md): a 400-element rod is not.
    if !leaflets::discretisation(case).refinable {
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
