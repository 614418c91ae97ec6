//! The `simulate` document: status of the solve, its frames and summary.

use super::common::{defined, loaded_cv};
use super::frame::{FrameJson, frame_json};
use crate::Real;
use crate::case::Case;
use crate::mechanics::SolveReport;
use crate::mechanics::network::Network;
use crate::mechanics::results::{Frame, Summary};
use serde::Serialize;

/// The summary.
#[derive(Serialize)]
pub struct SummaryJson {
    /// Largest chorda force, N.
    pub peak_force_n: Real,
    /// The chorda carrying it.
    pub peak_chorda: String,
    /// Largest F / F*; absent when undefined (no chorda with F* > 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_utilisation: Option<Real>,
    /// Coefficient of variation of the loaded chordae's peak forces; absent
    /// when no chorda carries load (undefined).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cv: Option<Real>,
    /// Coaptation length, mm.
    pub coaptation_mm: Real,
    /// Prolapse above the hinge line, mm.
    pub prolapse_mm: Real,
}

/// The `simulate` document.
#[derive(Serialize)]
pub struct SimulateJson {
    /// Extension: the leaflet discretisation the numbers were computed at
    /// and its estimated error (absent when not resolved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<super::common::AccuracyJson>,
    /// Case name.
    pub case: String,
    /// mechanical or kinematic.
    pub mode: String,
    /// converged, flail, not_converged or invalid.
    pub status: String,
    /// Extension: why a solve failed (absent when converged).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
    /// Extension: the node a failure names (flail, non-finite).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub node: Option<String>,
    /// Extension: largest force imbalance of the last solve, N; absent
    /// when the solve stopped before computing one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual_n: Option<Real>,
    /// Extension: iterations of the last solve.
    pub iterations: usize,
    /// Extension: the path that produced the answer.
    pub method: String,
    /// Frames; empty when the solve failed (no forces are reported then).
    pub frames: Vec<FrameJson>,
    /// Summary; null when the solve failed.
    pub summary: Option<SummaryJson>,
    /// Extension (`--risk`): the Monte Carlo of the valve as it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub risk: Option<crate::montecarlo::Risk>,
}

/// Converts a summary.
pub fn summary_json(s: &Summary) -> SummaryJson {
    SummaryJson {
        peak_force_n: s.peak_force_n,
        peak_chorda: s.peak_chorda.clone(),
        max_utilisation: defined(s.max_utilisation),
        cv: loaded_cv(s.peak_force_n, s.cv),
        coaptation_mm: s.coaptation_mm,
        prolapse_mm: s.prolapse_mm,
    }
}

/// The whole `simulate` document. Forces appear only when `report` converged.
pub fn simulate_json(
    case: &Case,
    net: &Network,
    report: &SolveReport,
    frames: &[Frame],
    summary: Option<&Summary>,
) -> SimulateJson {
    let ok = report.status.is_converged();
    SimulateJson {
        accuracy: super::common::accuracy_json(case),
        case: case.name.clone(),
        mode: net.mode.as_str().to_string(),
        status: report.status.as_str().to_string(),
        detail: (!ok).then(|| report.status.detail()),
        node: report.status.node().map(str::to_string),
        residual_n: defined(report.residual_n),
        iterations: report.iterations,
        method: report.method.to_string(),
        frames: if ok { frames.iter().map(|f| frame_json(net, f)).collect() } else { Vec::new() },
        summary: if ok { summary.map(summary_json) } else { None },
        risk: None,
    }
}
