//! JSON documents of case-format.md. Field names are a contract: extend,
//! never rename.

use crate::case::{Case, PointRef, Side};
use crate::mechanics::network::Network;
use crate::mechanics::results::{Frame, Summary};
use crate::mechanics::{SolveReport, Status};
use crate::tissue::SegmentLaw;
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

/// A segment in `simulate` frames.
#[derive(Serialize)]
pub struct SegmentJson {
    /// Chorda name.
    pub chorda: String,
    /// Segment index within the chorda.
    pub index: usize,
    /// First end (inner nodes by local name).
    pub from: String,
    /// Second end.
    pub to: String,
    /// Length, mm.
    pub length_mm: Real,
    /// Rest length l0, mm.
    pub rest_mm: Real,
    /// Tension, N.
    pub force_n: Real,
    /// Extension: false when cut or ruptured.
    pub active: bool,
}

/// A chorda in `simulate` frames.
#[derive(Serialize)]
pub struct ChordaJson {
    /// Name.
    pub name: String,
    /// Extension: marginal, basal, strut or neochord.
    pub kind: String,
    /// Tension, N.
    pub force_n: Real,
    /// Critical force F* (Table 2, or the suture limit), N.
    pub critical_n: Real,
    /// F / F*; absent when F* is not positive (docs/outputs: undefined).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub utilisation: Option<Real>,
    /// Ruptured: carries nothing.
    pub ruptured: bool,
}

/// One frame.
#[derive(Serialize)]
pub struct FrameJson {
    /// Time, s.
    pub t_s: Real,
    /// Transmitral pressure, mmHg.
    pub dp_mmhg: Real,
    /// Largest force imbalance at a free node, N.
    pub residual_n: Real,
    /// Every named point, [x, y] in mm.
    pub points: Points,
    /// Every segment.
    pub segments: Vec<SegmentJson>,
    /// Every chorda.
    pub chordae: Vec<ChordaJson>,
    /// Coaptation length, mm.
    pub coaptation_mm: Real,
    /// Prolapse above the hinge line, mm.
    pub prolapse_mm: Real,
    /// Extension (`leaflet.model = "iga"`): each leaflet's control points,
    /// hinge first, [x, y] in mm; absent for the link chain.
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub control_points: std::collections::BTreeMap<String, Vec<[Real; 2]>>,
}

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

/// Converts a frame.
pub fn frame_json(net: &Network, f: &Frame) -> FrameJson {
    FrameJson {
        t_s: f.t_s,
        dp_mmhg: f.dp_mmhg,
        residual_n: f.residual_n,
        points: Points(f.points.clone()),
        segments: f
            .segments
            .iter()
            .map(|s| SegmentJson {
                chorda: net.chordae[s.chorda].name.clone(),
                index: s.index,
                from: s.from.clone(),
                to: s.to.clone(),
                length_mm: s.length_mm,
                rest_mm: s.rest_mm,
                force_n: s.force_n,
                active: s.active,
            })
            .collect(),
        chordae: f
            .chordae
            .iter()
            .map(|c| ChordaJson {
                name: c.name.clone(),
                kind: c.kind.as_str().to_string(),
                force_n: c.force_n,
                critical_n: c.critical_n,
                utilisation: defined(c.utilisation).filter(|_| c.critical_n > 0.0),
                ruptured: c.ruptured,
            })
            .collect(),
        coaptation_mm: f.coaptation_mm,
        prolapse_mm: f.prolapse_mm,
        control_points: f
            .control_points
            .iter()
            .map(|(k, v)| (k.clone(), v.iter().map(|p| [p.x, p.y]).collect()))
            .collect(),
    }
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
    /// refinements (`chordplan check` fills it; absent when not computed).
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
    /// Convergence order r used by Richardson's estimate.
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
}

/// The `leaflet_model` entry of the `check` document.
pub fn leaflet_model_json(case: &Case) -> CheckLeafletModel {
    match case.leaflet_model {
        crate::case::LeafletModel::Links => CheckLeafletModel { model: "links".into(), degree: None, elements: None },
        crate::case::LeafletModel::Iga(m) => CheckLeafletModel {
            model: "iga".into(),
            degree: Some(m.degree),
            elements: Some(
                [("AL".to_string(), m.elements[0]), ("PL".to_string(), m.elements[1])].into_iter().collect(),
            ),
        },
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
                })
                .collect(),
            max_rel_force_error: Some(e.max_rel_force_error),
            coaptation_mm: Some([e.at_case.coaptation_mm, e.refined.coaptation_mm, e.coaptation_error_mm]),
            prolapse_mm: Some([e.at_case.prolapse_mm, e.refined.prolapse_mm, e.prolapse_error_mm]),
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

/// The status of a failed solve as a short line for stderr.
pub fn failure_line(case: &Case, status: &Status, residual: Real) -> String {
    // A flail found from the topology has no Newton residual to show.
    let res = if residual.is_finite() { format!("residual {residual:.3e} N; ") } else { String::new() };
    format!("{}: {} ({}); {res}no forces reported", case.source.display(), status.as_str(), status.detail())
}

/// A rupture event in the cycle JSON.
#[derive(Serialize)]
pub struct EventJson {
    /// Time, s.
    pub t_s: Real,
    /// Chorda name.
    pub chorda: String,
    /// Tension, N.
    pub force_n: Real,
    /// Critical force F* (Table 2, or the suture limit), N.
    pub critical_n: Real,
}

/// The summary of a cycle: the static summary's fields plus energy.
#[derive(Serialize)]
pub struct CycleSummaryJson {
    /// Largest chorda force, N.
    pub peak_force_n: Real,
    /// The chorda carrying it.
    pub peak_chorda: String,
    /// Extension: time of the peak force, s.
    pub peak_t_s: Real,
    /// Largest F / F*; absent when undefined.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_utilisation: Option<Real>,
    /// Coefficient of variation of the loaded chordae's peak forces; absent
    /// when no chorda carries load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cv: Option<Real>,
    /// Coaptation length, mm.
    pub coaptation_mm: Real,
    /// Prolapse above the hinge line, mm.
    pub prolapse_mm: Real,
    /// Extension: work of the pressure on the leaflets over the cycle, mJ.
    /// Absent in the kinematic mode, where the leaflets follow their tracks
    /// and the pressure is no load of the balance: its work means nothing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub work_pressure_mj: Option<Real>,
    /// Extension: energy dissipated in the chordae's dashpots, mJ.
    pub dissipated_mj: Real,
    /// Extension: number of rupture events.
    pub ruptures: usize,
}

/// The `simulate --cycle` document.
#[derive(Serialize)]
pub struct CycleJson {
    /// Case name.
    pub case: String,
    /// mechanical or kinematic.
    pub mode: String,
    /// converged, flail, not_converged or invalid.
    pub status: String,
    /// Extension: why the run failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
    /// Extension: the node a failure names.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub node: Option<String>,
    /// Extension: time of the step that failed, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failed_at_s: Option<Real>,
    /// Largest force imbalance at a free node, N; absent when not computed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual_n: Option<Real>,
    /// Solver iterations.
    pub iterations: usize,
    /// Solver path.
    pub method: String,
    /// Time step, s.
    pub dt_s: Real,
    /// Every n-th step kept.
    pub every: usize,
    /// Converged frames only (a failed run keeps those before its failure).
    pub frames: Vec<FrameJson>,
    /// Rupture events.
    pub events: Vec<EventJson>,
    /// Summary (null unless converged).
    pub summary: Option<CycleSummaryJson>,
    /// Extension: tracks not used in this mode.
    pub ignored_tracks: Vec<String>,
}

/// Summary of a cycle from every step (not only the kept frames).
pub fn cycle_summary(res: &crate::mechanics::cycle::CycleResult) -> Option<CycleSummaryJson> {
    let names: Vec<&str> = res.net.chordae.iter().map(|c| c.name.as_str()).collect();
    let crit: Vec<Real> = res.net.chordae.iter().map(|c| c.critical_n).collect();
    let mut peaks = vec![0.0; names.len()];
    let mut best = (-1.0, 0usize, 0.0, 0.0);
    let mut umax: Real = 0.0;
    let mut prolapse = Real::NEG_INFINITY;
    for s in &res.steps {
        for (k, f) in s.chorda_forces.iter().enumerate() {
            peaks[k] = Real::max(peaks[k], *f);
            umax = umax.max(f / crit[k]);
            if *f > best.0 {
                best = (*f, k, s.t_s, s.coaptation_mm);
            }
        }
        prolapse = prolapse.max(s.prolapse_mm);
    }
    if res.steps.is_empty() || names.is_empty() {
        return None;
    }
    Some(CycleSummaryJson {
        peak_force_n: best.0.max(0.0),
        peak_chorda: names[best.1].to_string(),
        peak_t_s: best.2,
        max_utilisation: defined(umax),
        cv: loaded_cv(best.0, crate::mechanics::results::cv(peaks.into_iter())),
        coaptation_mm: best.3,
        prolapse_mm: prolapse,
        work_pressure_mj: (res.net.mode == crate::mechanics::Mode::Mechanical).then_some(res.energy.work_pressure_mj),
        dissipated_mj: res.energy.dissipated_mj,
        ruptures: res.events.len(),
    })
}

/// The whole cycle document.
pub fn cycle_json(case: &Case, res: &crate::mechanics::cycle::CycleResult, dt_s: Real, every: usize) -> CycleJson {
    let ok = res.report.status.is_converged();
    CycleJson {
        case: case.name.clone(),
        mode: res.net.mode.as_str().to_string(),
        status: res.report.status.as_str().to_string(),
        detail: (!ok).then(|| res.report.status.detail()),
        node: res.report.status.node().map(str::to_string),
        failed_at_s: res.failed_at_s,
        residual_n: defined(res.report.residual_n),
        iterations: res.report.iterations,
        method: res.report.method.to_string(),
        dt_s,
        every,
        frames: res.frames.iter().map(|f| frame_json(&res.net, f)).collect(),
        events: res
            .events
            .iter()
            .map(|e| EventJson { t_s: e.t_s, chorda: e.chorda.clone(), force_n: e.force_n, critical_n: e.critical_n })
            .collect(),
        summary: if ok { cycle_summary(res) } else { None },
        ignored_tracks: res.ignored_tracks.clone(),
    }
}

/// CSV of chorda forces over time: `t_s,dp_mmhg,<chorda>...` (N).
pub fn cycle_csv(res: &crate::mechanics::cycle::CycleResult) -> String {
    let mut s = String::from("t_s,dp_mmhg,coaptation_mm,prolapse_mm");
    for c in &res.net.chordae {
        s.push(',');
        s.push_str(&c.name);
    }
    s.push('\n');
    for st in &res.steps {
        s.push_str(&format!("{},{},{},{}", st.t_s, st.dp_mmhg, st.coaptation_mm, st.prolapse_mm));
        for f in &st.chorda_forces {
            s.push_str(&format!(",{f}"));
        }
        s.push('\n');
    }
    s
}

/// A neochord of a plan.
#[derive(Serialize)]
pub struct NeoJson {
    /// Papillary tip.
    pub anchor: String,
    /// Leaflet node.
    pub attach: String,
    /// Length, mm: where to sew it.
    pub length_mm: Real,
    /// Extension: its force at the plan's lengths, N (absent when the
    /// solve failed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_n: Option<Real>,
}

/// One plan.
#[derive(Serialize)]
pub struct PlanJson {
    /// 1-based rank.
    pub rank: usize,
    /// Every limit met.
    pub feasible: bool,
    /// Neochordae.
    pub neochordae: Vec<NeoJson>,
    /// Cut segments.
    pub cut: Vec<String>,
    /// Largest chorda force, N; absent when the plan's solve did not
    /// converge (e.g. flail).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_force_n: Option<Real>,
    /// The chorda carrying it.
    pub peak_chorda: String,
    /// Largest F / F*; absent when undefined.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_utilisation: Option<Real>,
    /// Coefficient of variation of the loaded chordae's peak forces; absent
    /// when no chorda carries load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cv: Option<Real>,
    /// Coaptation length, mm; absent when the solve did not converge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coaptation_mm: Option<Real>,
    /// Prolapse above the hinge line, mm; absent when the solve did not
    /// converge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prolapse_mm: Option<Real>,
    /// One neochord: [lo, hi] of its length; several: [-m, +m], the common
    /// margin around the chosen lengths; null when infeasible.
    pub length_window_mm: Option<[Real; 2]>,
    /// Extension: the objective's value; absent when the solve did not
    /// converge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objective_value: Option<Real>,
    /// Extension: on the Pareto front (objective = "pareto").
    pub pareto: bool,
    /// Extension: what an infeasible plan violates.
    pub violations: Vec<String>,
    /// Extension: solver status of the plan's evaluation.
    pub status: String,
    /// Format 1 extension: per neochord (layout order) the lengths over
    /// which the plan stays nominally feasible with the others fixed.
    pub length_windows_mm: Vec<[Real; 2]>,
    /// Format 1 extension: feasible at its nominal lengths and
    /// P(success) >= min_success.
    pub qualifies: bool,
    /// Format 1 extension: its tie group (1 = best); absent when it does not
    /// qualify.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tie_group: Option<usize>,
    /// Extension: the layout's nominal optimum of the objective (the
    /// reported lengths are within `tie_rel` of it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimum_objective_value: Option<Real>,
    /// Format 1 extension: the Monte Carlo risk (absent when
    /// `uncertainty.samples = 0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub risk: Option<crate::montecarlo::Risk>,
    /// Format 1 extension: its numbers at each `[[load_case]]` (absent
    /// without load cases).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub load_cases: Vec<LoadCaseJson>,
}

/// The `plan` document.
#[derive(Serialize)]
pub struct PlanDocJson {
    /// Case name.
    pub case: String,
    /// Extension: the objective ranked by.
    pub objective: String,
    /// Layouts evaluated.
    pub layouts_evaluated: usize,
    /// Extension: mechanical solves done.
    pub solves: usize,
    /// Wall time, s.
    pub elapsed_s: Real,
    /// Format 1 extension: the settings the plan used.
    pub settings: SettingsJson,
    /// Extension: layouts folded away (a neochord or a cut that changes no
    /// force measurably; their sub-layouts stand for them).
    pub folded: usize,
    /// Extension: the best nominal objective of any feasible layout.
    pub best_objective_value: Option<Real>,
    /// Extension: nominally feasible layouts after folding.
    pub feasible_layouts: usize,
    /// Extension: how many of them were finished (robust lengths, risk,
    /// windows), in order of nominal objective.
    pub finished_layouts: usize,
    /// Ranked plans.
    pub plans: Vec<PlanJson>,
}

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
                peak_force_n: ok.then_some(l.peak_force_n),
                peak_chorda: ok.then(|| l.peak_chorda.clone()),
                max_utilisation: ok.then_some(l.max_utilisation),
                coaptation_mm: ok.then_some(l.coaptation_mm),
                prolapse_mm: ok.then_some(l.prolapse_mm),
            }
        })
        .collect()
}

/// The settings of a plan run (case-format.md, `settings`).
#[derive(Serialize)]
pub struct SettingsJson {
    /// The objective ranked by.
    pub objective: String,
    /// Every chorda keeps F <= F* / safety_factor.
    pub safety_factor: Real,
    /// The Table 2 row bounding the native chordae.
    pub tissue_limits: String,
    /// Least coaptation, mm.
    pub coaptation_min_mm: Real,
    /// Largest prolapse, mm.
    pub prolapse_max_mm: Real,
    /// Length tolerance, mm.
    pub length_tolerance_mm: Real,
    /// Least P(success) to qualify.
    pub min_success: Real,
    /// Relative width of a tie group.
    pub tie_rel: Real,
    /// Search range of the lengths, mm.
    pub length_mm: [Real; 2],
    /// The Monte Carlo settings, every field as used.
    pub uncertainty: crate::case::Uncertainty,
}

fn name_of(v: impl Serialize) -> String {
    serde_json::to_value(v).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// The settings document of a plan run on `case`.
pub fn settings_json(case: &Case) -> SettingsJson {
    let p = case.plan.clone().unwrap_or_default();
    SettingsJson {
        objective: name_of(p.objective),
        safety_factor: p.safety_factor,
        tissue_limits: name_of(p.tissue_limits),
        coaptation_min_mm: p.coaptation_min_mm,
        prolapse_max_mm: p.prolapse_max_mm,
        length_tolerance_mm: p.length_tolerance_mm,
        min_success: p.min_success,
        tie_rel: p.tie_rel,
        length_mm: [p.length_mm.0, p.length_mm.1],
        uncertainty: case.uncertainty.clone(),
    }
}

/// A plan as JSON.
pub fn plan_json(case: &Case, r: &crate::planner::Ranked) -> PlanJson {
    let m = &r.metrics;
    // A plan whose solve did not converge (a flail valve as it is) has no
    // numbers: they are omitted, as in `compare`.
    let ok = m.status.is_converged();
    let num = |v: Real| (ok && v.is_finite()).then_some(v);
    PlanJson {
        rank: r.rank,
        feasible: m.feasible,
        neochordae: r
            .layout
            .neos
            .iter()
            .enumerate()
            .map(|(k, n)| NeoJson {
                anchor: case.papillary[n.anchor].name.clone(),
                attach: format!("{}:{}", n.attach.0.as_str(), n.attach.1),
                length_mm: n.length_mm,
                force_n: m.neo_forces_n.get(k).copied(),
            })
            .collect(),
        cut: r.layout.cuts.iter().map(|c| crate::planner::layout::cut_name(case, c)).collect(),
        peak_force_n: num(m.peak_force_n),
        peak_chorda: if ok { m.peak_chorda.clone() } else { String::new() },
        max_utilisation: num(m.max_utilisation).and_then(defined),
        cv: num(m.cv).and_then(|_| loaded_cv(m.peak_force_n, m.cv)),
        coaptation_mm: num(m.coaptation_mm),
        prolapse_mm: num(m.prolapse_mm),
        length_window_mm: r.window.map(|(a, b)| [a, b]),
        objective_value: num(r.objective),
        pareto: r.pareto,
        violations: m.violations.clone(),
        status: m.status.as_str().to_string(),
        length_windows_mm: r.windows.iter().map(|(a, b)| [*a, *b]).collect(),
        qualifies: r.qualifies,
        tie_group: r.tie_group,
        optimum_objective_value: num(r.optimum_objective),
        risk: r.risk.clone(),
        load_cases: load_cases_json(m),
    }
}

/// The whole `plan` document.
pub fn plan_doc(case: &Case, res: &crate::planner::PlanResult) -> PlanDocJson {
    let objective = case.plan.as_ref().map(|p| p.objective).unwrap_or_default();
    PlanDocJson {
        case: case.name.clone(),
        objective: serde_json::to_value(objective)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default(),
        layouts_evaluated: res.layouts_evaluated,
        solves: res.solves,
        elapsed_s: res.elapsed_s,
        settings: settings_json(case),
        folded: res.folded,
        best_objective_value: res.best_objective,
        feasible_layouts: res.feasible_candidates.0,
        finished_layouts: res.feasible_candidates.1,
        plans: res.plans.iter().map(|r| plan_json(case, r)).collect(),
    }
}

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
                    peak_force_n: num(ok, m.peak_force_n),
                    peak_chorda: m.peak_chorda.clone(),
                    max_utilisation: num(ok, m.max_utilisation).and_then(defined),
                    cv: num(ok, m.cv).and_then(|cv| loaded_cv(m.peak_force_n, cv)),
                    coaptation_mm: num(ok, m.coaptation_mm),
                    prolapse_mm: num(ok, m.prolapse_mm),
                    violations: m.violations.clone(),
                    residual_n: defined(m.residual_n),
                    risk: c.risk.clone(),
                    load_cases: load_cases_json(m),
                }
            })
            .collect(),
    }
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
