//! The `compare` document: each given layout's numbers, in input order.

use super::common::{defined, loaded_cv};
use super::load_cases::{LoadCaseJson, load_cases_json};
use crate::Real;
use crate::case::Case;
use serde::Serialize;

/// One layout of `compare`.
#[derive(Serialize)]
pub struct CompareLayoutJson {
    /// Name.
    pub name: String,
    /// converged, flail, not_converged or invalid.
    pub status: String,
    /// Every limit met.
    pub feasible: bool,
    /// Largest chorda force, N.
    pub peak_force_n: Option<Real>,
    /// The chorda carrying it.
    pub peak_chorda: String,
    /// Largest F / F*.
    pub max_utilisation: Option<Real>,
    /// Coefficient of variation of the loaded chordae's peak forces.
    pub cv: Option<Real>,
    /// Coaptation length, mm.
    pub coaptation_mm: Option<Real>,
    /// Prolapse above the hinge line, mm.
    pub prolapse_mm: Option<Real>,
    /// What is violated.
    pub violations: Vec<String>,
    /// Extension: the force residual of the solve, N; absent when the solve
    /// stopped before computing one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual_n: Option<Real>,
    /// Format 1 extension (`--risk`): the Monte Carlo risk of the layout.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub risk: Option<crate::montecarlo::Risk>,
    /// Format 1 extension: its numbers at each `[[load_case]]`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub load_cases: Vec<LoadCaseJson>,
}

/// The `compare` document.
#[derive(Serialize)]
pub struct CompareJson {
    /// Extension: the leaflet discretisation the numbers were computed at
    /// and its estimated error (absent when not resolved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<super::common::AccuracyJson>,
    /// Case name.
    pub case: String,
    /// Wall time, s.
    pub elapsed_s: Real,
    /// Layouts in input order.
    pub layouts: Vec<CompareLayoutJson>,
}

/// Builds the `compare` document (numbers are null for failed solves).
pub fn compare_json(case: &Case, res: &[crate::planner::compare::Compared], elapsed_s: Real) -> CompareJson {
    let num = |ok: bool, v: Real| ok.then_some(v);
    CompareJson {
        accuracy: super::common::accuracy_json(case),
        case: case.name.clone(),
        elapsed_s,
        layouts: res
            .iter()
            .map(|c| {
                let m = &c.metrics;
                let ok = m.status.is_converged();
                CompareLayoutJson {
                    name: c.name.clone(),
                    status: m.status.as_str().to_string(),
                    feasible: m.feasible,
                    peak_force_n: num(ok, m.summary.peak_force_n),
                    peak_chorda: m.summary.peak_chorda.clone(),
                    max_utilisation: num(ok, m.summary.max_utilisation).and_then(defined),
                    cv: num(ok, m.summary.cv).and_then(|cv| loaded_cv(m.summary.peak_force_n, cv)),
                    coaptation_mm: num(ok, m.summary.coaptation_mm),
                    prolapse_mm: num(ok, m.summary.prolapse_mm),
                    violations: m.violations.clone(),
                    residual_n: defined(m.residual_n),
                    risk: c.risk.clone(),
                    load_cases: load_cases_json(m),
                }
            })
            .collect(),
    }
}
