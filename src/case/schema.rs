//! The case file as written (format 1): serde types that mirror
//! `shared/design/case-format.md` one to one. Defaults and ranges are applied
//! by [`super::validate`], so that every error can name its field.

use serde::Deserialize;
use std::collections::BTreeMap;

/// A point `[x_mm, y_mm]`.
pub type RawPoint = [f64; 2];

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCase {
    pub format: i64,
    pub name: String,
    pub description: Option<String>,
    pub slice: Option<RawSlice>,
    pub leaflet: BTreeMap<String, RawLeaflet>,
    pub papillary: BTreeMap<String, RawPoint>,
    #[serde(default)]
    pub chorda: Vec<RawChorda>,
    pub pressure: Option<RawPressure>,
    pub motion: Option<RawMotion>,
    pub plan: Option<RawPlan>,
    pub expected: Option<RawExpected>,
}

/// `[slice]`.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawSlice {
    pub width_mm: Option<f64>,
    pub period_s: Option<f64>,
}

/// `[leaflet.AL]`, `[leaflet.PL]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLeaflet {
    pub points_mm: Vec<RawPoint>,
    pub links: Option<i64>,
    pub thickness_mm: Option<f64>,
    pub modulus_mpa: Option<f64>,
}

/// Kind of a chorda.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ChordaKind {
    /// Attached to the free edge.
    Marginal,
    /// Attached to the body of the leaflet.
    Basal,
    /// A thick secondary (strut) chorda.
    Strut,
    /// A PTFE suture sewn by the surgeon.
    Neochord,
}

impl ChordaKind {
    /// The name used in case files and JSON.
    pub fn as_str(&self) -> &'static str {
        match self {
            ChordaKind::Marginal => "marginal",
            ChordaKind::Basal => "basal",
            ChordaKind::Strut => "strut",
            ChordaKind::Neochord => "neochord",
        }
    }
}

/// Law named in a case file.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum LawName {
    Table1,
    Linear,
    FiveElement,
}

/// State of a whole chorda.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ChordaState {
    /// Carries load.
    #[default]
    Intact,
    /// Broken: carries nothing.
    Ruptured,
}

/// One value or one per segment.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    One(f64),
    Many(Vec<f64>),
}

/// `five_element = { ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFive {
    pub ep: f64,
    pub e1: f64,
    pub e2: f64,
    pub eta1: f64,
    pub eta2: f64,
}

/// `suture = { ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSuture {
    pub diameter_mm: Option<f64>,
    pub modulus_mpa: Option<f64>,
    pub limit_n: Option<f64>,
}

/// `[[chorda]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawChorda {
    pub name: String,
    pub kind: ChordaKind,
    pub segments: Vec<[String; 2]>,
    pub inner_mm: Option<BTreeMap<String, RawPoint>>,
    pub cross_section_mm2: Option<f64>,
    pub tissue: Option<crate::tissue::TissueState>,
    pub law: Option<LawName>,
    pub five_element: Option<RawFive>,
    pub stiffness_n_per_mm: Option<OneOrMany>,
    pub rest_mm: Option<Vec<f64>>,
    pub state: Option<ChordaState>,
    pub cut: Option<Vec<i64>>,
    pub length_mm: Option<f64>,
    pub suture: Option<RawSuture>,
}

/// `[pressure]`.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawPressure {
    pub peak_mmhg: Option<f64>,
    pub samples: Option<Vec<[f64; 2]>>,
    pub model: Option<PressureModelName>,
}

/// Built-in pressure models.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PressureModelName {
    /// The Korakianitis-Shi (2006) lumped-parameter circulation.
    KorakianitisShi,
}

/// `[motion]`.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawMotion {
    pub frames_csv: Option<String>,
    #[serde(default)]
    pub track: BTreeMap<String, RawTrack>,
}

/// `[motion.track.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTrack {
    pub t_s: Vec<f64>,
    pub xy_mm: Vec<RawPoint>,
}

/// Which Table 2 row bounds the native chordae in a plan.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TissueLimits {
    /// Each chorda's own `tissue`.
    #[default]
    AsCase,
    /// The healthy row for every native chorda.
    Healthy,
    /// The disease row for every native chorda.
    Disease,
}

/// Planner objective.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// The largest chorda force.
    #[default]
    Peak,
    /// The largest F/F*.
    Utilisation,
    /// The cv of the loaded chordae's forces.
    Uniform,
    /// weights.peak * peak + weights.uniform * cv.
    Weighted,
    /// The non-dominated set of (peak, uniform).
    Pareto,
}

/// `weights = { peak, uniform }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawWeights {
    pub peak: Option<f64>,
    pub uniform: Option<f64>,
}

/// `[plan]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlan {
    pub max_neochordae: Option<i64>,
    pub attach: Vec<String>,
    pub anchor: Vec<String>,
    pub length_mm: Option<[f64; 2]>,
    pub suture: Option<RawSuture>,
    pub may_cut: Option<Vec<String>>,
    pub safety_factor: Option<f64>,
    pub tissue_limits: Option<TissueLimits>,
    pub coaptation_min_mm: Option<f64>,
    pub prolapse_max_mm: Option<f64>,
    pub length_tolerance_mm: Option<f64>,
    pub objective: Option<Objective>,
    pub weights: Option<RawWeights>,
    pub top: Option<i64>,
}

/// `[expected]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawExpected {
    pub best_peak_n: f64,
    pub rel_tol: Option<f64>,
}
