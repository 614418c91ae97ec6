//! What a run that could not compute its numbers still writes: the line
//! for stderr, the `plan` document of a plan that could not run, and the
//! document of any command whose result held a non-finite number.

use super::plan::PlanJson;
use crate::Real;
use crate::case::Case;
use crate::mechanics::Status;
use serde::Serialize;

/// The status of a failed solve as a short line for stderr.
pub fn failure_line(case: &Case, status: &Status, residual: Real) -> String {
    // A flail found from the topology has no Newton residual to show.
    let res = if residual.is_finite() { format!("residual {residual:.3e} N; ") } else { String::new() };
    format!("{}: {} ({}); {res}no forces reported", case.source.display(), status.as_str(), status.detail())
}

// ---- Failure documents (issue 10): a run that could not compute its
// numbers still writes its JSON, with its status and no number it did not
// compute. ----

/// The `plan` document of a plan that could not run (the valve without
/// neochordae does not solve, or a result held a non-finite number).
#[derive(Serialize)]
pub struct PlanFailureJson {
    /// Case name.
    pub case: String,
    /// `not_converged` (or `non_finite`).
    pub status: String,
    /// Why.
    pub detail: String,
    /// Layouts evaluated: none that can be reported.
    pub layouts_evaluated: usize,
    /// No plans.
    pub plans: Vec<PlanJson>,
}

/// A [`PlanFailureJson`].
pub fn plan_failure_json(case: &Case, status: &str, detail: String) -> PlanFailureJson {
    PlanFailureJson {
        case: case.name.clone(),
        status: status.to_string(),
        detail,
        layouts_evaluated: 0,
        plans: Vec::new(),
    }
}

/// A document of any command whose result held a non-finite number: the
/// status `non_finite`, the field, and nothing else.
#[derive(Serialize)]
pub struct NonFiniteJson {
    /// Case (or input) name.
    pub case: String,
    /// `non_finite`.
    pub status: String,
    /// Which field was not finite.
    pub detail: String,
}
