//! The pieces every document is built from: named points as a JSON object
//! in their order, and the rule for undefined numbers (omitted, never NaN).

use crate::{Real, Vec2};
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

/// Named points serialised as a JSON object in their given order.
#[derive(Clone, Debug)]
pub struct Points(pub Vec<(String, Vec2)>);

impl Serialize for Points {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, &[v.x, v.y])?;
        }
        m.end()
    }
}

// Undefined quantities (issue 10; docs/outputs.md, "Undefined values"):
// omitted rather than written as NaN or as a made-up number.

/// `Some(v)` when `v` is finite.
pub fn defined(v: Real) -> Option<Real> {
    v.is_finite().then_some(v)
}

/// The cv of the loaded chordae's forces, defined only when at least one
/// chorda carries load (the largest force above
/// [`crate::mechanics::results::LOADED_N`]).
pub fn loaded_cv(peak_force_n: Real, cv: Real) -> Option<Real> {
    (peak_force_n > crate::mechanics::results::LOADED_N).then_some(cv).and_then(defined)
}

/// The `accuracy` entry of every document that reports forces or closure:
/// the leaflet discretisation the numbers were computed at and its
/// estimated error (`mechanics::accuracy`).
#[derive(Serialize)]
pub struct AccuracyJson {
    /// `converged` (chosen to meet `target`) or `fixed` (the case's own).
    pub mode: String,
    /// `met`, `not_met`, `estimated` or `not_estimated`.
    pub status: String,
    /// Why there is no estimate or the target is not met.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The discretisation, e.g. `iga p=4, 20/16 elements`.
    pub discretisation: String,
    /// The target of a converged case: `force_rel` (of the peak force),
    /// `length_mm` (coaptation and prolapse).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<AccuracyTargetJson>,
    /// The meshes solved to choose and estimate it.
    pub meshes: Vec<String>,
    /// The estimated error at the discretisation used (null without one).
    pub estimate: Option<ErrorEstimateJson>,
    /// `plan` on converged rods: the shown plans re-solved on the mesh
    /// refined once (`planner::search::PlanCheck`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plans_checked: Option<PlanCheckJson>,
}

/// The check of the shown plans on the mesh refined once.
#[derive(Serialize)]
pub struct PlanCheckJson {
    /// The refined mesh.
    pub refined: String,
    /// Largest change of a plan's peak or neochord force, over its peak.
    pub force_rel: Real,
    /// Largest change of a plan's coaptation, mm.
    pub coaptation_mm: Real,
    /// Largest change of a plan's prolapse, mm.
    pub prolapse_mm: Real,
    /// Within the accuracy target.
    pub met: bool,
}

/// An accuracy target.
#[derive(Serialize)]
pub struct AccuracyTargetJson {
    /// Chordal forces, relative to the peak chordal force.
    pub force_rel: Real,
    /// Coaptation and prolapse, mm.
    pub length_mm: Real,
}

/// An estimated discretisation error.
#[derive(Serialize)]
pub struct ErrorEstimateJson {
    /// Largest chordal force error over the peak chordal force.
    pub force_rel: Real,
    /// Coaptation error, mm.
    pub coaptation_mm: Real,
    /// Prolapse error, mm.
    pub prolapse_mm: Real,
    /// Convergence order used.
    pub order: Real,
    /// Whether it was observed from three meshes (else assumed).
    pub order_observed: bool,
}

/// The `accuracy` entry of `case` (None before `mechanics::accuracy::resolve`).
pub fn accuracy_json(case: &crate::case::Case) -> Option<AccuracyJson> {
    let r = case.accuracy.as_ref()?;
    Some(AccuracyJson {
        mode: r.mode.to_string(),
        status: r.status.to_string(),
        reason: r.reason.clone(),
        discretisation: r.label.clone(),
        target: r.target.map(|t| AccuracyTargetJson { force_rel: t.force_rel, length_mm: t.length_mm }),
        meshes: r.meshes.clone(),
        estimate: r.estimate.map(|e| ErrorEstimateJson {
            force_rel: e.force_rel,
            coaptation_mm: e.coaptation_mm,
            prolapse_mm: e.prolapse_mm,
            order: e.order,
            order_observed: e.observed,
        }),
        plans_checked: None,
    })
}
