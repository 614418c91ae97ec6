//! A plan's or a layout's numbers at each `[[load_case]]`, shared by the
//! `plan` and the `compare` documents.

use crate::Real;
use serde::Serialize;

/// A plan's (or layout's) numbers at one `[[load_case]]`.
#[derive(Serialize)]
pub struct LoadCaseJson {
    /// The load case's name.
    pub name: String,
    /// Its peak transmitral pressure, mmHg.
    pub peak_mmhg: Real,
    /// Every limit met there.
    pub feasible: bool,
    /// Largest chorda force there, N (absent when the solve failed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_force_n: Option<Real>,
    /// The chorda carrying it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_chorda: Option<String>,
    /// Largest F/F* there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_utilisation: Option<Real>,
    /// Coaptation there, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coaptation_mm: Option<Real>,
    /// Prolapse there, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prolapse_mm: Option<Real>,
}

/// The load-case numbers of a metrics record.
pub fn load_cases_json(m: &crate::planner::Metrics) -> Vec<LoadCaseJson> {
    m.load_cases
        .iter()
        .map(|l| {
            let ok = l.converged;
            LoadCaseJson {
                name: l.name.clone(),
                peak_mmhg: l.peak_mmhg,
                feasible: l.feasible,
                peak_force_n: ok.then_some(l.summary.peak_force_n),
                peak_chorda: ok.then(|| l.summary.peak_chorda.clone()),
                max_utilisation: ok.then_some(l.summary.max_utilisation),
                coaptation_mm: ok.then_some(l.summary.coaptation_mm),
                prolapse_mm: ok.then_some(l.summary.prolapse_mm),
            }
        })
        .collect()
}
