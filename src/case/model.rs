//! The validated case: geometry resampled, defaults applied, names resolved.
//! Plain data; the solvers build their networks from it.

use super::schema::{ChordaKind, ChordaState, Objective, PressureModelName, TissueLimits};
pub use crate::circulation::load_case::{LoadCase, LoadKind};
use crate::tissue::{SegmentLaw, Suture, TissueState};
use crate::{Real, Vec2};
use std::path::PathBuf;

/// The two leaflets of the mitral valve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    /// Anterior leaflet.
    AL = 0,
    /// Posterior leaflet.
    PL = 1,
}

impl Side {
    /// Both sides, AL first.
    pub const BOTH: [Side; 2] = [Side::AL, Side::PL];
    /// "AL" or "PL".
    pub fn as_str(&self) -> &'static str {
        match self {
            Side::AL => "AL",
            Side::PL => "PL",
        }
    }
    /// The other leaflet.
    pub fn other(&self) -> Side {
        match self {
            Side::AL => Side::PL,
            Side::PL => Side::AL,
        }
    }
}

/// `[slice]` with defaults applied.
#[derive(Clone, Debug, PartialEq)]
pub struct Slice {
    /// Width of the strip the slice stands for, mm. Default 5.
    pub width_mm: Real,
    /// Cardiac period, s. Default 0.91 (paper Fig. 3).
    pub period_s: Real,
}

/// A leaflet after resampling.
#[derive(Clone, Debug, PartialEq)]
pub struct Leaflet {
    /// Which leaflet.
    pub side: Side,
    /// The points as given in the file (hinge first).
    pub points_mm: Vec<Vec2>,
    /// Number of links. Default 10 (AL) or 8 (PL).
    pub links: usize,
    /// Thickness, mm. Default 1.
    pub thickness_mm: Real,
    /// Axial modulus, MPa. Default 6.
    pub modulus_mpa: Real,
    /// The `links + 1` nodes (stations), hinge first, the same for every
    /// leaflet model: the given points when exactly `links + 1` are given,
    /// otherwise `links + 1` points equally spaced in arc length along the
    /// fitted curve ([`crate::geometry::leaflet::fitted_curve`]).
    pub nodes: Vec<Vec2>,
    /// The arc-length fraction of each node on the fitted curve
    /// ([`crate::geometry::leaflet::station_fractions`]), hinge 0, free
    /// edge 1: where the isogeometric leaflet's stations sit.
    pub stations: Vec<Real>,
}

/// How the leaflets are modelled (`leaflet.model`, one model for both).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LeafletModel {
    /// The paper's chain of `links` links with bending springs (model.md,
    /// "Discretisation of the mechanical mode"): `model = "links"`.
    Links,
    /// Isogeometric Kirchhoff rods on NURBS curves (docs/iga.md) on a mesh
    /// the case fixes: the leaflet's points `AL:k` are stations on the
    /// curve.
    Iga(IgaMesh),
    /// `model = "converged"`: isogeometric rods on the
    /// coarsest mesh whose estimated error meets the target, chosen by
    /// `mechanics::accuracy::resolve` (which turns this into
    /// [`LeafletModel::Iga`] and records the estimate in
    /// [`Case::accuracy`]). Solved unresolved, it stands for
    /// [`CONVERGED_FALLBACK_ELEMENTS_PER_LINK`] elements per link.
    Converged(AccuracyTarget),
}

impl Default for LeafletModel {
    /// The link chain (still the default: see docs/iga.md, "Converged
    /// rods").
    fn default() -> Self {
        LeafletModel::Links
    }
}

/// The accuracy a converged case asks for (`[leaflet] accuracy = {
/// force_rel, length_mm }`, `degree`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccuracyTarget {
    /// Degree of the rods. Default [`CONVERGED_DEFAULT_DEGREE`].
    pub degree: usize,
    /// Largest chordal force error relative to the peak chordal force.
    /// Default [`DEFAULT_FORCE_REL`].
    pub force_rel: Real,
    /// Largest coaptation and prolapse error, mm. Default
    /// [`DEFAULT_LENGTH_MM`].
    pub length_mm: Real,
}

impl Default for AccuracyTarget {
    fn default() -> Self {
        Self { degree: CONVERGED_DEFAULT_DEGREE, force_rel: DEFAULT_FORCE_REL, length_mm: DEFAULT_LENGTH_MM }
    }
}

/// Default chordal force target of a converged case: 1 % of the peak force.
pub const DEFAULT_FORCE_REL: Real = 0.01;
/// Default coaptation and prolapse target of a converged case, mm.
pub const DEFAULT_LENGTH_MM: Real = 0.2;
/// Default degree of a converged case's rods (quartic: the coarsest
/// meshes within the targets in the study of docs/iga.md).
pub const CONVERGED_DEFAULT_DEGREE: usize = 4;
/// Elements per link of an unresolved converged case (a library caller
/// that solves it without `mechanics::accuracy::resolve`).
pub const CONVERGED_FALLBACK_ELEMENTS_PER_LINK: usize = 2;

/// The discretisation a case's answers were computed at and how far from
/// converged they are (`accuracy` in every JSON that reports forces or
/// closure; written by `mechanics::accuracy::resolve`).
#[derive(Clone, Debug, PartialEq)]
pub struct AccuracyRecord {
    /// `converged` (the mesh was chosen to meet the target), `fixed` (the
    /// case fixes its model and mesh).
    pub mode: &'static str,
    /// `met`, `not_met` (the finest mesh within the limits misses the
    /// target), `estimated` (a fixed model's estimate), `not_estimated`
    /// (with `reason`).
    pub status: &'static str,
    /// Why there is no estimate, or why the target is not met.
    pub reason: Option<String>,
    /// The target (converged cases).
    pub target: Option<AccuracyTarget>,
    /// The discretisation used, e.g. `iga p=4, 20/16 elements`.
    pub label: String,
    /// The meshes solved to choose and estimate it, coarse to fine.
    pub meshes: Vec<String>,
    /// The estimated error of the answers at the mesh used.
    pub estimate: Option<ErrorEstimate>,
}

/// An estimated discretisation error (Richardson's, from the mesh used and
/// finer ones).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorEstimate {
    /// Largest chordal force error over the peak chordal force.
    pub force_rel: Real,
    /// Coaptation error, mm (absolute).
    pub coaptation_mm: Real,
    /// Prolapse error, mm (absolute).
    pub prolapse_mm: Real,
    /// The convergence order used (observed when three meshes gave one).
    pub order: Real,
    /// Whether the order was observed (three meshes) or assumed.
    pub observed: bool,
}

/// The discretisation of an isogeometric leaflet pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IgaMesh {
    /// Polynomial degree p of both rods (2 to [`IGA_MAX_DEGREE`]). Default
    /// [`IGA_DEFAULT_DEGREE`].
    pub degree: usize,
    /// Elements of each rod (AL, PL), uniform in the arc length of the
    /// fitted leaflet. Default [`IGA_DEFAULT_ELEMENTS_PER_LINK`] per link.
    pub elements: [usize; 2],
}

/// Default degree of an isogeometric leaflet.
pub const IGA_DEFAULT_DEGREE: usize = 3;
/// Highest degree accepted in a case.
pub const IGA_MAX_DEGREE: usize = 6;
/// Default elements per link of an isogeometric leaflet (so that every
/// station `AL:k` lies on a knot).
pub const IGA_DEFAULT_ELEMENTS_PER_LINK: usize = 1;
/// Most elements per leaflet accepted in a case.
pub const IGA_MAX_ELEMENTS: usize = 200;

/// A papillary muscle tip.
#[derive(Clone, Debug, PartialEq)]
pub struct Papillary {
    /// Its key under `[papillary]`.
    pub name: String,
    /// Position in the reference geometry, mm.
    pub pos: Vec2,
}

/// A point a chorda segment ends on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PointRef {
    /// Node `node` of a leaflet.
    Leaflet {
        /// Which leaflet.
        side: Side,
        /// Node index (0 = hinge).
        node: usize,
    },
    /// A papillary tip, by index into [`Case::papillary`].
    Papillary(usize),
    /// An inner node of the same chorda, by index into [`Chorda::inner`].
    Inner(usize),
}

/// One tension-only segment of a chorda.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// First end.
    pub from: PointRef,
    /// Second end.
    pub to: PointRef,
    /// Rest length l0, mm.
    pub rest_mm: Real,
    /// Its law.
    pub law: SegmentLaw,
    /// Cut by the surgeon: carries nothing.
    pub cut: bool,
    /// The rest length was given (`rest_mm`, or a neochord's `length_mm`)
    /// rather than taken from the geometry.
    pub rest_given: bool,
}

/// A chorda: a tree of segments between ends and inner nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Chorda {
    /// Unique name.
    pub name: String,
    /// Marginal, basal, strut or neochord.
    pub kind: ChordaKind,
    /// Inner (branch) nodes: name and reference position.
    pub inner: Vec<(String, Vec2)>,
    /// Segments in file order.
    pub segments: Vec<Segment>,
    /// Cross-section, mm² (native chordae; the suture's for a neochord).
    pub cross_section_mm2: Real,
    /// Tissue state (native chordae).
    pub tissue: TissueState,
    /// Intact or ruptured.
    pub state: ChordaState,
    /// The suture of a neochord.
    pub suture: Option<Suture>,
    /// Critical force F*, N: Table 2 for native chordae, the suture's limit
    /// for a neochord.
    pub critical_n: Real,
}

impl Chorda {
    /// Whether this chorda can carry load at all.
    pub fn intact(&self) -> bool {
        self.state == ChordaState::Intact
    }
}

/// `[pressure]` with defaults applied.
#[derive(Clone, Debug, PartialEq)]
pub struct Pressure {
    /// Transmitral pressure of peak analyses, mmHg. Default 110.
    pub peak_mmhg: Real,
    /// Periodic samples (t_s, dp_mmHg), strictly increasing in t.
    pub samples: Vec<(Real, Real)>,
    /// Built-in model, if named.
    pub model: Option<PressureModelName>,
    /// With `model = "korakianitis-shi"`: dp(t) = p_LV - p_LA of the
    /// circulation's periodic orbit at the slice's period, mmHg, at
    /// `n + 1` equally spaced times from 0 to the period (computed when the
    /// case is loaded; empty otherwise).
    pub circulation_dp: Vec<Real>,
    /// Whether `peak_mmhg` was given in the file (with a model it defaults
    /// to the orbit's peak of dp).
    pub peak_given: bool,
}

/// A prescribed track of one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// The point's global name (`PMA`, `AL:0`, …).
    pub point: String,
    /// Sample times, s, strictly increasing in [0, period).
    pub t_s: Vec<Real>,
    /// Positions, mm.
    pub xy_mm: Vec<Vec2>,
}

/// `[motion]`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Motion {
    /// Frames file, resolved against the case file's folder.
    pub frames_csv: Option<PathBuf>,
    /// Explicit tracks.
    pub tracks: Vec<Track>,
}

/// A native segment a plan may cut.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct SegmentRef {
    /// Index into [`Case::chordae`].
    pub chorda: usize,
    /// Segment index in that chorda.
    pub segment: usize,
}

/// `[plan]` with defaults applied.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Most neochordae a plan may add. Default 2.
    pub max_neochordae: usize,
    /// Candidate attachment nodes.
    pub attach: Vec<(Side, usize)>,
    /// Candidate anchors (indices into [`Case::papillary`]).
    pub anchor: Vec<usize>,
    /// Length bounds, mm. Default [8, 35].
    pub length_mm: (Real, Real),
    /// The suture used.
    pub suture: Suture,
    /// Native segments the plan may cut.
    pub may_cut: Vec<SegmentRef>,
    /// F <= F*/safety_factor for every chorda. Default 1.
    pub safety_factor: Real,
    /// Which Table 2 row bounds the native chordae. Default as-case.
    pub tissue_limits: TissueLimits,
    /// Least coaptation length, mm. Default 4 (surgical target).
    pub coaptation_min_mm: Real,
    /// Largest prolapse, mm. Default 2 (echo threshold).
    pub prolapse_max_mm: Real,
    /// Length tolerance a plan must withstand, mm. Default 0.
    pub length_tolerance_mm: Real,
    /// Objective. Default peak.
    pub objective: Objective,
    /// Weights of `weighted`: (peak, uniform). Default (1, 0.5).
    pub weights: (Real, Real),
    /// Plans to report. Default 10.
    pub top: usize,
    /// A plan qualifies when its P(success) under `[uncertainty]` is at
    /// least this. Default 0.9; 0 reports the probability without gating.
    pub min_success: Real,
    /// Objective values within this fraction of their tie group's best are
    /// ties. Default 0.01.
    pub tie_rel: Real,
}

impl Default for Plan {
    fn default() -> Self {
        Self {
            max_neochordae: 2,
            attach: Vec::new(),
            anchor: Vec::new(),
            length_mm: (8.0, 35.0),
            suture: Suture::default(),
            may_cut: Vec::new(),
            safety_factor: 1.0,
            tissue_limits: TissueLimits::AsCase,
            coaptation_min_mm: 4.0,
            prolapse_max_mm: 2.0,
            length_tolerance_mm: 0.0,
            objective: Objective::Peak,
            weights: (1.0, 0.5),
            top: 10,
            min_success: 0.9,
            tie_rel: 0.01,
        }
    }
}

/// `[uncertainty]` with defaults applied: the Monte Carlo of a valve
/// (model.md, "Uncertainty").
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Uncertainty {
    /// Samples per plan (0 = off). Default 1000.
    pub samples: usize,
    /// Seed of the keyed random numbers. Default 1.
    pub seed: u64,
    /// Sample Table 1 per chorda (one percentile for every row). Default true.
    pub table1: bool,
    /// Sample E* and dL* of Table 2 per chorda. Default true.
    pub table2: bool,
    /// CV of the stiffness of linear and constant five-element chordae.
    /// Default 0.3.
    pub linear_cv: Real,
    /// SD of a neochord's sewn length, mm. Default 1.
    pub length_sd_mm: Real,
    /// SD of a papillary tip's position per axis, mm. Default 1.
    pub papillary_sd_mm: Real,
    /// CV of the leaflet modulus. Default 0 (off).
    pub leaflet_cv: Real,
    /// CV of the peak pressure. Default 0 (off).
    pub pressure_cv: Real,
}

impl Default for Uncertainty {
    fn default() -> Self {
        Self {
            samples: 1000,
            seed: 1,
            table1: true,
            table2: true,
            linear_cv: 0.3,
            length_sd_mm: 1.0,
            papillary_sd_mm: 1.0,
            leaflet_cv: 0.0,
            pressure_cv: 0.0,
        }
    }
}

/// `[expected]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Expected {
    /// Best known optimum (peak force), N; `None` when no layout is known
    /// to meet the limits (`feasible = false`).
    pub best_peak_n: Option<Real>,
    /// Relative tolerance of a regression. Default 0.01.
    pub rel_tol: Real,
}

/// How a distance-from-edge name was mapped to a node.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeAlias {
    /// The name as written (`PL:edge-4mm`).
    pub name: String,
    /// The node it names.
    pub side: Side,
    /// Its index.
    pub node: usize,
    /// The distance asked for, mm.
    pub requested_mm: Real,
    /// The node's own distance from the free edge, mm.
    pub actual_mm: Real,
}

impl NodeAlias {
    /// `PL:edge-4mm -> PL:6 (3.90 mm from the free edge)`.
    pub fn describe(&self) -> String {
        format!("{} -> {}:{} ({:.2} mm from the free edge)", self.name, self.side.as_str(), self.node, self.actual_mm)
    }
}

/// A validated case.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// The file it was read from.
    pub source: PathBuf,
    /// `name`.
    pub name: String,
    /// `description`.
    pub description: String,
    /// `[slice]`.
    pub slice: Slice,
    /// AL and PL, in that order.
    pub leaflets: [Leaflet; 2],
    /// `leaflet.model` (default: the link chain).
    pub leaflet_model: LeafletModel,
    /// The discretisation the answers are computed at and its estimated
    /// error, once `mechanics::accuracy::resolve` has run (None before).
    pub accuracy: Option<AccuracyRecord>,
    /// Papillary tips, sorted by name.
    pub papillary: Vec<Papillary>,
    /// Chordae in file order.
    pub chordae: Vec<Chorda>,
    /// `[pressure]`.
    pub pressure: Pressure,
    /// `[motion]`.
    pub motion: Motion,
    /// `[plan]`, if any.
    pub plan: Option<Plan>,
    /// `[uncertainty]` (defaults when absent).
    pub uncertainty: Uncertainty,
    /// `[expected]`, if any.
    pub expected: Option<Expected>,
    /// `[circulation]`: the Korakianitis-Shi parameters (the published
    /// ones where the file overrides nothing).
    pub circulation: crate::circulation::KsParams,
    /// `[[load_case]]` entries in file order.
    pub load_cases: Vec<LoadCase>,
    /// Distance-from-edge node names used in the file (`PL:edge-4mm`) and
    /// the nodes they map to ([`super::node_name`]).
    pub node_aliases: Vec<NodeAlias>,
}

impl Case {
    /// The leaflet of a side.
    pub fn leaflet(&self, side: Side) -> &Leaflet {
        &self.leaflets[side as usize]
    }

    /// The global name of a point of chorda `c` (`AL:3`, `PMA`, `A-basal/b`).
    pub fn point_name(&self, c: usize, p: PointRef) -> String {
        match p {
            PointRef::Leaflet { side, node } => format!("{}:{}", side.as_str(), node),
            PointRef::Papillary(i) => self.papillary[i].name.clone(),
            PointRef::Inner(i) => {
                format!("{}/{}", self.chordae[c].name, self.chordae[c].inner[i].0)
            }
        }
    }

    /// The local name of a point of chorda `c`, as written in its segments.
    pub fn local_point_name(&self, c: usize, p: PointRef) -> String {
        match p {
            PointRef::Inner(i) => self.chordae[c].inner[i].0.clone(),
            _ => self.point_name(c, p),
        }
    }

    /// Reference position of a point of chorda `c`.
    pub fn point_pos(&self, c: usize, p: PointRef) -> Vec2 {
        match p {
            PointRef::Leaflet { side, node } => self.leaflet(side).nodes[node],
            PointRef::Papillary(i) => self.papillary[i].pos,
            PointRef::Inner(i) => self.chordae[c].inner[i].1,
        }
    }

    /// Index of a papillary tip by name.
    pub fn papillary_index(&self, name: &str) -> Option<usize> {
        self.papillary.iter().position(|p| p.name == name)
    }
}

/// Parses `AL:k` / `PL:k` into a side and node index (no range check).
pub fn parse_leaflet_node(s: &str) -> Option<(Side, usize)> {
    let (side, k) = s.split_once(':')?;
    let side = match side {
        "AL" => Side::AL,
        "PL" => Side::PL,
        _ => return None,
    };
    if k.is_empty() || !k.bytes().all(|b| b.is_ascii_digit()) || k.len() > 6 {
        return None;
    }
    Some((side, k.parse().ok()?))
}
