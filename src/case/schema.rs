//! The case file as written (format 1): serde types that mirror
//! `docs/case-format.md` one to one. Defaults and ranges are applied
//! by [`super::validate`], so that every error can name its field.

/// Which Table 2 row bounds the native chordae in a plan (defined with
/// Table 2, [`crate::tissue::table2`]).
pub use crate::tissue::TissueLimits;
use serde::Deserialize;
use std::collections::BTreeMap;

/// A point `[x_mm, y_mm]`.
pub(crate) type RawPoint = [f64; 2];

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCase {
    pub(crate) format: i64,
    pub(crate) name: String,
    pub(crate) description: Option<String>,
    pub(crate) slice: Option<RawSlice>,
    pub(crate) leaflet: RawLeaflets,
    pub(crate) papillary: BTreeMap<String, RawPoint>,
    #[serde(default)]
    pub(crate) chorda: Vec<RawChorda>,
    pub(crate) pressure: Option<RawPressure>,
    pub(crate) motion: Option<RawMotion>,
    pub(crate) plan: Option<RawPlan>,
    pub(crate) uncertainty: Option<RawUncertainty>,
    pub(crate) expected: Option<RawExpected>,
    pub(crate) circulation: Option<RawCirculation>,
    #[serde(default)]
    pub(crate) load_case: Vec<RawLoadCase>,
}

/// `[slice]`.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSlice {
    pub(crate) width_mm: Option<f64>,
    pub(crate) period_s: Option<f64>,
}

/// `[leaflet.AL]`, `[leaflet.PL]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLeaflet {
    pub(crate) points_mm: Vec<RawPoint>,
    pub(crate) links: Option<i64>,
    pub(crate) thickness_mm: Option<f64>,
    pub(crate) modulus_mpa: Option<f64>,
    /// With `leaflet.model = "iga"`: this leaflet's number of elements.
    pub(crate) elements: Option<i64>,
}

/// The leaflet model named by `leaflet.model`.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LeafletModelName {
    /// Isogeometric rods meshed to meet `accuracy`.
    Converged,
    /// The paper's chain of links with bending springs (the default).
    Links,
    /// Isogeometric Kirchhoff rods on NURBS curves, on the case's mesh.
    Iga,
}

/// `leaflet.accuracy`.
#[derive(Debug, Deserialize, Clone, Copy, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAccuracy {
    pub(crate) force_rel: Option<f64>,
    pub(crate) length_mm: Option<f64>,
}

/// The `[leaflet]` table: the two leaflets (`[leaflet.AL]`, `[leaflet.PL]`;
/// any other sub-table is kept so that validation can name it) and the
/// settings of the leaflet model shared by both (`model`, `degree`,
/// `elements`).
#[derive(Debug, Default)]
pub(crate) struct RawLeaflets {
    pub(crate) sides: BTreeMap<String, RawLeaflet>,
    pub(crate) model: Option<LeafletModelName>,
    pub(crate) degree: Option<i64>,
    pub(crate) elements: Option<i64>,
    pub(crate) accuracy: Option<RawAccuracy>,
}

impl<'de> Deserialize<'de> for RawLeaflets {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = RawLeaflets;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "the leaflets [leaflet.AL] and [leaflet.PL], and optionally model, degree, elements, accuracy",
                )
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<RawLeaflets, A::Error> {
                let mut out = RawLeaflets::default();
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "model" => out.model = Some(map.next_value()?),
                        "degree" => out.degree = Some(map.next_value()?),
                        "elements" => out.elements = Some(map.next_value()?),
                        "accuracy" => out.accuracy = Some(map.next_value()?),
                        _ => {
                            let l: RawLeaflet = map.next_value()?;
                            out.sides.insert(key, l);
                        }
                    }
                }
                Ok(out)
            }
        }
        d.deserialize_map(V)
    }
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
pub(crate) enum LawName {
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
#[derive(Debug)]
pub(crate) enum OneOrMany {
    One(f64),
    Many(Vec<f64>),
}

impl<'de> Deserialize<'de> for OneOrMany {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = OneOrMany;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a stiffness in N/mm, or a list of them, one per segment")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<OneOrMany, E> {
                Ok(OneOrMany::One(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<OneOrMany, E> {
                Ok(OneOrMany::One(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<OneOrMany, E> {
                Ok(OneOrMany::One(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<OneOrMany, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    v.push(x);
                }
                Ok(OneOrMany::Many(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// `five_element = { ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFive {
    pub(crate) ep: f64,
    pub(crate) e1: f64,
    pub(crate) e2: f64,
    pub(crate) eta1: f64,
    pub(crate) eta2: f64,
}

/// `suture = { ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSuture {
    pub(crate) diameter_mm: Option<f64>,
    pub(crate) modulus_mpa: Option<f64>,
    pub(crate) limit_n: Option<f64>,
}

/// `[[chorda]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawChorda {
    pub(crate) name: String,
    pub(crate) kind: ChordaKind,
    pub(crate) segments: Vec<[String; 2]>,
    pub(crate) inner_mm: Option<BTreeMap<String, RawPoint>>,
    pub(crate) cross_section_mm2: Option<f64>,
    pub(crate) tissue: Option<crate::tissue::TissueState>,
    pub(crate) law: Option<LawName>,
    pub(crate) five_element: Option<RawFive>,
    pub(crate) stiffness_n_per_mm: Option<OneOrMany>,
    pub(crate) rest_mm: Option<Vec<f64>>,
    pub(crate) state: Option<ChordaState>,
    pub(crate) cut: Option<Vec<i64>>,
    pub(crate) length_mm: Option<f64>,
    pub(crate) suture: Option<RawSuture>,
}

/// `[pressure]`.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPressure {
    pub(crate) peak_mmhg: Option<f64>,
    pub(crate) samples: Option<Vec<[f64; 2]>>,
    pub(crate) model: Option<PressureModelName>,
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
pub(crate) struct RawMotion {
    pub(crate) frames_csv: Option<String>,
    #[serde(default)]
    pub(crate) track: BTreeMap<String, RawTrack>,
}

/// `[motion.track.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTrack {
    pub(crate) t_s: Vec<f64>,
    pub(crate) xy_mm: Vec<RawPoint>,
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
pub(crate) struct RawWeights {
    pub(crate) peak: Option<f64>,
    pub(crate) uniform: Option<f64>,
}

/// `[plan]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPlan {
    pub(crate) max_neochordae: Option<i64>,
    pub(crate) attach: Vec<String>,
    pub(crate) anchor: Vec<String>,
    pub(crate) length_mm: Option<[f64; 2]>,
    pub(crate) suture: Option<RawSuture>,
    pub(crate) may_cut: Option<Vec<String>>,
    pub(crate) safety_factor: Option<f64>,
    pub(crate) tissue_limits: Option<TissueLimits>,
    pub(crate) coaptation_min_mm: Option<f64>,
    pub(crate) prolapse_max_mm: Option<f64>,
    pub(crate) length_tolerance_mm: Option<f64>,
    pub(crate) objective: Option<Objective>,
    pub(crate) weights: Option<RawWeights>,
    pub(crate) top: Option<i64>,
    pub(crate) min_success: Option<f64>,
    pub(crate) tie_rel: Option<f64>,
}

/// `[uncertainty]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUncertainty {
    pub(crate) samples: Option<i64>,
    pub(crate) seed: Option<i64>,
    pub(crate) table1: Option<bool>,
    pub(crate) table2: Option<bool>,
    pub(crate) linear_cv: Option<f64>,
    pub(crate) length_sd_mm: Option<f64>,
    pub(crate) papillary_sd_mm: Option<f64>,
    pub(crate) leaflet_cv: Option<f64>,
    pub(crate) pressure_cv: Option<f64>,
}

/// `[expected]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawExpected {
    pub(crate) best_peak_n: Option<f64>,
    pub(crate) feasible: Option<bool>,
    pub(crate) rel_tol: Option<f64>,
}

/// `[circulation]`: overrides of the Korakianitis-Shi parameters.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCirculation {
    pub(crate) total_volume_ml: Option<f64>,
    pub(crate) lv: Option<RawChamber>,
    pub(crate) la: Option<RawChamber>,
    pub(crate) rv: Option<RawChamber>,
    pub(crate) ra: Option<RawChamber>,
    pub(crate) mitral: Option<RawValve>,
    pub(crate) aortic: Option<RawValve>,
    pub(crate) tricuspid: Option<RawValve>,
    pub(crate) pulmonary: Option<RawValve>,
    pub(crate) systemic_sinus: Option<RawVessel>,
    pub(crate) systemic_artery: Option<RawVessel>,
    pub(crate) systemic_vein: Option<RawVessel>,
    pub(crate) pulmonary_sinus: Option<RawVessel>,
    pub(crate) pulmonary_artery: Option<RawVessel>,
    pub(crate) pulmonary_vein: Option<RawVessel>,
}

/// A chamber override: `{ e_min, e_max, v_ref }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawChamber {
    pub(crate) e_min: Option<f64>,
    pub(crate) e_max: Option<f64>,
    pub(crate) v_ref: Option<f64>,
}

/// A valve override: `{ cq, rra }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawValve {
    pub(crate) cq: Option<f64>,
    pub(crate) rra: Option<f64>,
}

/// A vessel override: `{ r, c, l }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawVessel {
    pub(crate) r: Option<f64>,
    pub(crate) c: Option<f64>,
    pub(crate) l: Option<f64>,
}

/// `[[load_case]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLoadCase {
    pub(crate) name: String,
    pub(crate) peak_mmhg: Option<f64>,
    pub(crate) heart_rate_bpm: Option<f64>,
    pub(crate) e_max_scale: Option<f64>,
    pub(crate) systemic_r_scale: Option<f64>,
}
