//! Numbers read off a solved state: segment and chorda forces, utilisation,
//! coaptation, prolapse, and the summary of case-format.md.

use super::network::Network;
use crate::case::ChordaKind;
use crate::{Real, Vec2};

/// One segment at the solved state.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentState {
    /// Chorda index.
    pub chorda: usize,
    /// Segment index within the chorda.
    pub index: usize,
    /// First end (local name: inner nodes without the chorda prefix).
    pub from: String,
    /// Second end.
    pub to: String,
    /// Current length, mm.
    pub length_mm: Real,
    /// Rest length, mm.
    pub rest_mm: Real,
    /// Tension, N (0 when slack, cut or ruptured).
    pub force_n: Real,
    /// False when cut or ruptured.
    pub active: bool,
}

/// One chorda at the solved state.
#[derive(Clone, Debug, PartialEq)]
pub struct ChordaState {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: ChordaKind,
    /// Its largest segment force, N.
    pub force_n: Real,
    /// Critical force F*, N.
    pub critical_n: Real,
    /// force / critical.
    pub utilisation: Real,
    /// Ruptured.
    pub ruptured: bool,
}

/// The state of the valve at one time.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Time, s.
    pub t_s: Real,
    /// Transmitral pressure, mmHg.
    pub dp_mmhg: Real,
    /// Largest force imbalance at a free node, N.
    pub residual_n: Real,
    /// Every named point, in network order.
    pub points: Vec<(String, Vec2)>,
    /// Every segment.
    pub segments: Vec<SegmentState>,
    /// Every chorda.
    pub chordae: Vec<ChordaState>,
    /// Coaptation length, mm.
    pub coaptation_mm: Real,
    /// Prolapse height above the hinge line toward the atrium, mm.
    pub prolapse_mm: Real,
    /// The control points of isogeometric leaflets (AL, PL), hinge first
    /// (empty for the link chain): not points of the slice, but the
    /// state the stations and the curves derive from.
    pub control_points: Vec<(String, Vec<Vec2>)>,
}

/// Summary over a run (case-format.md).
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Largest chorda force, N.
    pub peak_force_n: Real,
    /// The chorda that carries it.
    pub peak_chorda: String,
    /// Largest F/F*.
    pub max_utilisation: Real,
    /// Coefficient of variation (population std / mean) of the peak forces
    /// of the chordae that carry load (peak force above 1e-9 N).
    pub cv: Real,
    /// Coaptation at the frame of peak force, mm.
    pub coaptation_mm: Real,
    /// Largest prolapse over the frames, mm.
    pub prolapse_mm: Real,
}

/// Forces below this (N) count as "carries no load" in cv.
pub const LOADED_N: Real = 1e-9;

fn local_name(net: &Network, g: u32, chorda: &str) -> String {
    let n = &net.names[g as usize];
    match n.strip_prefix(chorda).and_then(|r| r.strip_prefix('/')) {
        Some(local) => local.to_string(),
        None => n.clone(),
    }
}

/// Segment tension at positions `x`.
pub fn segment_force(net: &Network, k: usize, x: &[Vec2]) -> Real {
    let s = &net.segments[k];
    if !s.active {
        return 0.0;
    }
    let l = (x[s.b as usize] - x[s.a as usize]).norm();
    net.segment_law(k, l - s.rest).0
}

/// Reads the frame off positions `x` with segment forces `forces`.
pub fn frame(net: &Network, x: &[Vec2], forces: &[Real], t_s: Real, dp_mmhg: Real, residual_n: Real) -> Frame {
    let points = net
        .names
        .iter()
        .cloned()
        .zip(x.iter().copied())
        .enumerate()
        .filter(|(g, _)| !net.leaflets.is_hidden(*g as u32))
        .map(|(_, p)| p)
        .collect();
    let control_points = net.leaflets.control_polygons(x);
    let segments: Vec<SegmentState> = net
        .segments
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let cname = &net.chordae[s.chorda].name;
            SegmentState {
                chorda: s.chorda,
                index: s.index,
                from: local_name(net, s.a, cname),
                to: local_name(net, s.b, cname),
                length_mm: (x[s.b as usize] - x[s.a as usize]).norm(),
                rest_mm: s.rest,
                force_n: forces[k],
                active: s.active,
            }
        })
        .collect();
    let chordae = net
        .chordae
        .iter()
        .map(|c| {
            let f = c.force(forces);
            ChordaState {
                name: c.name.clone(),
                kind: c.kind,
                force_n: f,
                critical_n: c.critical_n,
                utilisation: f / c.critical_n,
                ruptured: c.ruptured,
            }
        })
        .collect();
    let (coaptation_mm, prolapse_mm) = closure(net, x);
    Frame { t_s, dp_mmhg, residual_n, points, segments, chordae, coaptation_mm, prolapse_mm, control_points }
}

/// Static forces of every segment at `x`.
pub fn static_forces(net: &Network, x: &[Vec2]) -> Vec<Real> {
    (0..net.segments.len()).map(|k| segment_force(net, k, x)).collect()
}

pub use super::kernels::point_segment_distance;
pub use super::leaflets::COAPTATION_FACTOR;

/// Coaptation length and prolapse (model.md): the length along the AL
/// polyline of the part within 1.05 g of the PL polyline, to sub-link
/// precision ([`super::coaptation`]); the height of the highest leaflet
/// node, hinges excluded, above the hinge line toward the atrium.
pub fn closure(net: &Network, x: &[Vec2]) -> (Real, Real) {
    net.leaflets.closure(x)
}

/// Coefficient of variation (population std / mean) of the loaded values.
pub fn cv(values: impl Iterator<Item = Real>) -> Real {
    let v: Vec<Real> = values.filter(|f| *f > LOADED_N).collect();
    if v.len() < 2 {
        return 0.0;
    }
    let mean = v.iter().sum::<Real>() / v.len() as Real;
    let var = v.iter().map(|f| (f - mean).powi(2)).sum::<Real>() / v.len() as Real;
    var.sqrt() / mean
}

/// Summary of frames: peaks over time and chordae.
pub fn summary(frames: &[Frame]) -> Summary {
    let nchord = frames.first().map(|f| f.chordae.len()).unwrap_or(0);
    let mut peaks = vec![0.0; nchord];
    let mut best = (0.0, String::new(), 0usize);
    let mut umax: Real = 0.0;
    let mut prolapse = Real::NEG_INFINITY;
    for (fi, f) in frames.iter().enumerate() {
        for (k, c) in f.chordae.iter().enumerate() {
            peaks[k] = Real::max(peaks[k], c.force_n);
            // The first chorda seeds the peak; a larger force replaces it.
            if c.force_n > best.0 || (best.1.is_empty() && fi == 0 && k == 0) {
                best = (c.force_n, c.name.clone(), fi);
            }
            umax = umax.max(c.utilisation);
        }
        prolapse = prolapse.max(f.prolapse_mm);
    }
    let coapt = frames.get(best.2).map(|f| f.coaptation_mm).unwrap_or(0.0);
    Summary {
        peak_force_n: best.0,
        peak_chorda: best.1,
        max_utilisation: umax,
        cv: cv(peaks.into_iter()),
        coaptation_mm: coapt,
        prolapse_mm: if prolapse.is_finite() { prolapse } else { 0.0 },
    }
}
