//! The results record of one solved state as JSON: a frame with its
//! points, segments and chordae, shared by `simulate` and `simulate --cycle`.

use super::common::{Points, defined};
use crate::Real;
use crate::mechanics::network::Network;
use crate::mechanics::results::Frame;
use serde::Serialize;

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
