//! The `check` document: the case as read, with derived stiffnesses, node
//! names, the leaflet model and the discretisation error estimate.

use super::common::Points;
use crate::Real;
use crate::case::{Case, PointRef, Side};
use crate::tissue::SegmentLaw;
use serde::Serialize;

/// A segment in the `check` document.
#[derive(Serialize)]
pub struct CheckSegment {
    /// First end (inner nodes by local name).
    pub from: String,
    /// Second end.
    pub to: String,
    /// Rest length l0, mm.
    pub rest_mm: Real,
    /// Law name.
    pub law: String,
    /// For linear laws (and neochordae), N/mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_n_per_mm: Option<Real>,
    /// For the five-element law with constant parameters.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub five_element: Option<crate::tissue::table1::FiveParams>,
    /// Cut segments.
    pub cut: bool,
}

/// A chorda in the `check` document.
#[derive(Serialize)]
pub struct CheckChorda {
    /// Name.
    pub name: String,
    /// marginal, basal, strut or neochord.
    pub kind: String,
    /// intact or ruptured.
    pub state: String,
    /// healthy or disease.
    pub tissue: String,
    /// Cross-section, mm².
    pub cross_section_mm2: Real,
    /// Critical force F* (Table 2, or the suture limit), N.
    pub critical_n: Real,
    /// Every segment.
    pub segments: Vec<CheckSegment>,
}

/// A leaflet in the `check` document: the derived stiffnesses.
#[derive(Serialize)]
pub struct CheckLeaflet {
    /// Number of links.
    pub links: usize,
    /// Thickness, mm.
    pub thickness_mm: Real,
    /// Modulus, MPa.
    pub modulus_mpa: Real,
    /// Rest length of each link, mm.
    pub link_rest_mm: Vec<Real>,
    /// k_a = E t w / L0 per link, N/mm.
    pub link_stiffness_n_per_mm: Vec<Real>,
    /// k_b = E w t³ / (12 Lm) per interior node (1…links-1), N·mm/rad.
    pub bending_stiffness_nmm_per_rad: Vec<Real>,
}

/// The `check` document.
#[derive(Serialize)]
pub struct CheckJson {
    /// Case name.
    pub case: String,
    /// converged, flail, not_converged or invalid.
    pub status: String,
    /// Free text of the case.
    pub description: String,
    /// Slice width, mm.
    pub width_mm: Real,
    /// Cardiac period, s.
    pub period_s: Real,
    /// Peak transmitral pressure, mmHg.
    pub peak_mmhg: Real,
    /// Every named point, [x, y] in mm.
    pub points: Points,
    /// Derived leaflet stiffnesses, by leaflet.
    pub leaflets: std::collections::BTreeMap<String, CheckLeaflet>,
    /// Every chorda.
    pub chordae: Vec<CheckChorda>,
    /// Critical force F* (Table 2, or the suture limit), N.
    pub critical_n: std::collections::BTreeMap<String, Real>,
    /// The case has a `[plan]` section.
    pub has_plan: bool,
    /// The case has an `[expected]` section.
    pub has_expected: bool,
    /// Extension: each distance-from-edge node name used in the file
    /// (`PL:edge-4mm`) and the node it maps to; absent when none is used.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub node_names: Vec<CheckNodeName>,
    /// Extension (issue 13): the leaflet model and its mesh.
    pub leaflet_model: CheckLeafletModel,
    /// Extension (issue 13): the discretisation error estimate from two
    /// or three meshes (`chordplan check` fills it; absent when not computed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub discretisation: Option<CheckDiscretisation>,
}

/// The leaflet model of a case (`leaflet.model`, docs/iga.md).
#[derive(Serialize)]
pub struct CheckLeafletModel {
    /// `links` or `iga`.
    pub model: String,
    /// Degree of the isogeometric rods (absent for links).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub degree: Option<usize>,
    /// Elements of each isogeometric leaflet (absent for links).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elements: Option<std::collections::BTreeMap<String, usize>>,
}

/// The discretisation error estimate (`mechanics::discretisation::estimate`).
#[derive(Serialize)]
pub struct CheckDiscretisation {
    /// `estimated`, or `not_available` when a solve failed.
    pub status: String,
    /// Why it is not available (the failed solve's status).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The case's discretisation (`links 10/8`, `iga p=3, 10/8 elements`).
    pub coarse: String,
    /// The refined one (twice the links or the elements).
    pub fine: String,
    /// Convergence order r Richardson's estimate of the chorda forces used
    /// (`order_used.forces`; the assumed order when not available).
    pub order: Real,
    /// Per chorda: the case's force, the refined force and the estimated
    /// error of the case's force, N.
    pub chordae: Vec<CheckChordaError>,
    /// Largest |force error| relative to the largest chorda force (absent
    /// when not available).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_rel_force_error: Option<Real>,
    /// Coaptation at the case's and the refined discretisation, and the
    /// estimated error of the case's, mm (absent when not available).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coaptation_mm: Option<[Real; 3]>,
    /// The same for prolapse, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prolapse_mm: Option<[Real; 3]>,
    /// Labels of every solved mesh, the case's first (h, h/2 and, when it
    /// was solved, h/4); empty when not available.
    pub meshes: Vec<String>,
    /// Coaptation at the twice-refined discretisation (h/4), mm (three
    /// meshes only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coaptation_refined_twice_mm: Option<Real>,
    /// Prolapse at the twice-refined discretisation, mm (three meshes only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prolapse_refined_twice_mm: Option<Real>,
    /// The model's assumed convergence order (used with two meshes).
    pub assumed_order: Real,
    /// The order observed from three meshes per group (null with two
    /// meshes, when not available, or where the group is converged).
    pub observed_order: CheckGroups<Option<Real>>,
    /// The order Richardson's estimate used per group (absent when not
    /// available).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order_used: Option<CheckGroups<Real>>,
    /// How far the estimate can be trusted (absent when not available).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reliability: Option<CheckReliability>,
}

/// One value per quantity group of the estimate.
#[derive(Serialize)]
pub struct CheckGroups<T> {
    /// The chorda forces (one vector, max-norm).
    pub forces: T,
    /// Coaptation.
    pub coaptation: T,
    /// Prolapse.
    pub prolapse: T,
}

impl<T: Clone> From<&crate::mechanics::discretisation::Groups<T>> for CheckGroups<T> {
    fn from(g: &crate::mechanics::discretisation::Groups<T>) -> Self {
        CheckGroups { forces: g.forces.clone(), coaptation: g.coaptation.clone(), prolapse: g.prolapse.clone() }
    }
}

/// The reliability of the estimate (`mechanics::discretisation::Reliability`).
#[derive(Serialize)]
pub struct CheckReliability {
    /// The worst group's verdict: `converged`, `asymptotic`, `two_meshes`,
    /// `pre_asymptotic` or `not_monotone`.
    pub verdict: String,
    /// Why, in a few words.
    pub reason: String,
    /// Each group's own verdict.
    pub groups: CheckGroups<String>,
}

/// One chorda's discretisation error.
#[derive(Serialize)]
pub struct CheckChordaError {
    /// Chorda name.
    pub name: String,
    /// Force at the case's discretisation, N.
    pub force_n: Real,
    /// Force at the refined discretisation, N.
    pub refined_force_n: Real,
    /// Richardson's estimate of the error of `force_n`, N.
    pub error_n: Real,
    /// Force at the twice-refined discretisation, N (three meshes only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refined_twice_force_n: Option<Real>,
}

/// The `leaflet_model` entry of the `check` document.
pub fn leaflet_model_json(case: &Case) -> CheckLeafletModel {
    let d = crate::mechanics::leaflets::discretisation(case);
    CheckLeafletModel {
        model: d.model.into(),
        degree: d.degree,
        elements: d.elements.map(|[a, p]| [("AL".to_string(), a), ("PL".to_string(), p)].into_iter().collect()),
    }
}

/// The `discretisation` entry of the `check` document from the estimate
/// (or the reason it failed).
pub fn discretisation_json(
    case: &Case,
    est: &Result<crate::mechanics::discretisation::Estimate, String>,
) -> CheckDiscretisation {
    use crate::mechanics::discretisation as d;
    match est {
        Ok(e) => CheckDiscretisation {
            status: "estimated".into(),
            reason: None,
            coarse: e.coarse.clone(),
            fine: e.fine.clone(),
            order: e.order,
            chordae: case
                .chordae
                .iter()
                .enumerate()
                .map(|(k, c)| CheckChordaError {
                    name: c.name.clone(),
                    force_n: e.at_case.chorda_forces[k],
                    refined_force_n: e.refined.chorda_forces[k],
                    error_n: e.force_error_n[k],
                    refined_twice_force_n: e.refined_twice.as_ref().map(|t| t.chorda_forces[k]),
                })
                .collect(),
            max_rel_force_error: Some(e.max_rel_force_error),
            coaptation_mm: Some([e.at_case.coaptation_mm, e.refined.coaptation_mm, e.coaptation_error_mm]),
            prolapse_mm: Some([e.at_case.prolapse_mm, e.refined.prolapse_mm, e.prolapse_error_mm]),
            meshes: e.meshes.clone(),
            coaptation_refined_twice_mm: e.refined_twice.as_ref().map(|t| t.coaptation_mm),
            prolapse_refined_twice_mm: e.refined_twice.as_ref().map(|t| t.prolapse_mm),
            assumed_order: e.assumed_order,
            observed_order: (&e.observed_order).into(),
            order_used: Some((&e.order_used).into()),
            reliability: Some(CheckReliability {
                verdict: e.reliability.verdict.as_str().into(),
                reason: e.reliability.reason.clone(),
                groups: CheckGroups {
                    forces: e.reliability.groups.forces.as_str().into(),
                    coaptation: e.reliability.groups.coaptation.as_str().into(),
                    prolapse: e.reliability.groups.prolapse.as_str().into(),
                },
            }),
        },
        Err(why) => CheckDiscretisation {
            status: "not_available".into(),
            reason: Some(why.clone()),
            coarse: d::label(case),
            fine: d::label(&d::refined(case)),
            order: d::order(case),
            chordae: Vec::new(),
            max_rel_force_error: None,
            coaptation_mm: None,
            prolapse_mm: None,
            meshes: Vec::new(),
            coaptation_refined_twice_mm: None,
            prolapse_refined_twice_mm: None,
            assumed_order: d::order(case),
            observed_order: CheckGroups { forces: None, coaptation: None, prolapse: None },
            order_used: None,
            reliability: None,
        },
    }
}

/// How a distance-from-edge name was mapped to a node.
#[derive(Serialize)]
pub struct CheckNodeName {
    /// The name as written.
    pub name: String,
    /// The node (`PL:6`).
    pub node: String,
    /// The distance asked for, mm.
    pub requested_mm: Real,
    /// The node's distance from the free edge, mm.
    pub from_edge_mm: Real,
}

/// Builds the `check` document of a valid case.
pub fn check_json(case: &Case) -> CheckJson {
    let mut pts = Vec::new();
    for side in Side::BOTH {
        for (k, p) in case.leaflet(side).nodes.iter().enumerate() {
            pts.push((format!("{}:{}", side.as_str(), k), *p));
        }
    }
    for p in &case.papillary {
        pts.push((p.name.clone(), p.pos));
    }
    for (ci, c) in case.chordae.iter().enumerate() {
        for (i, (_, p)) in c.inner.iter().enumerate() {
            pts.push((case.point_name(ci, PointRef::Inner(i)), *p));
        }
    }
    let w = case.slice.width_mm;
    let leaflets = Side::BOTH
        .iter()
        .map(|&side| {
            let l = case.leaflet(side);
            let rest: Vec<Real> = l.nodes.windows(2).map(|p| (p[1] - p[0]).norm()).collect();
            let ka = rest.iter().map(|r| l.modulus_mpa * l.thickness_mm * w / r).collect();
            let kb = (1..l.links)
                .map(|k| l.modulus_mpa * w * l.thickness_mm.powi(3) / (12.0 * 0.5 * (rest[k - 1] + rest[k])))
                .collect();
            (
                side.as_str().to_string(),
                CheckLeaflet {
                    links: l.links,
                    thickness_mm: l.thickness_mm,
                    modulus_mpa: l.modulus_mpa,
                    link_rest_mm: rest,
                    link_stiffness_n_per_mm: ka,
                    bending_stiffness_nmm_per_rad: kb,
                },
            )
        })
        .collect();
    let chordae = case
        .chordae
        .iter()
        .enumerate()
        .map(|(ci, c)| CheckChorda {
            name: c.name.clone(),
            kind: c.kind.as_str().to_string(),
            state: if c.intact() { "intact" } else { "ruptured" }.to_string(),
            tissue: match c.tissue {
                crate::tissue::TissueState::Healthy => "healthy",
                crate::tissue::TissueState::Disease => "disease",
            }
            .to_string(),
            cross_section_mm2: c.cross_section_mm2,
            critical_n: c.critical_n,
            segments: c
                .segments
                .iter()
                .map(|s| CheckSegment {
                    from: case.local_point_name(ci, s.from),
                    to: case.local_point_name(ci, s.to),
                    rest_mm: s.rest_mm,
                    law: s.law.name().to_string(),
                    stiffness_n_per_mm: match s.law {
                        SegmentLaw::Linear { c } => Some(c),
                        _ => None,
                    },
                    five_element: match s.law {
                        SegmentLaw::FiveElement(p) => Some(p),
                        _ => None,
                    },
                    cut: s.cut,
                })
                .collect(),
        })
        .collect();
    CheckJson {
        case: case.name.clone(),
        status: "valid".into(),
        description: case.description.clone(),
        width_mm: case.slice.width_mm,
        period_s: case.slice.period_s,
        peak_mmhg: case.pressure.peak_mmhg,
        points: Points(pts),
        leaflets,
        chordae,
        critical_n: case.chordae.iter().map(|c| (c.name.clone(), c.critical_n)).collect(),
        has_plan: case.plan.is_some(),
        has_expected: case.expected.is_some(),
        node_names: case
            .node_aliases
            .iter()
            .map(|a| CheckNodeName {
                name: a.name.clone(),
                node: format!("{}:{}", a.side.as_str(), a.node),
                requested_mm: a.requested_mm,
                from_edge_mm: a.actual_mm,
            })
            .collect(),
        leaflet_model: leaflet_model_json(case),
        discretisation: None,
    }
}
