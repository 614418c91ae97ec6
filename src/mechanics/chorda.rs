//! The chordae as the network holds them: their segments (tension-only,
//! with their law, eq. 3.6-3.11), the chorda records, and the two states a
//! cycle puts them in (the viscoelastic step, the fade of a rupture).

use crate::Real;
use crate::case::ChordaKind;
use crate::tissue::SegmentLaw;
use crate::tissue::five_element::{ArmState, Params};

/// A tension-only chorda segment between two global nodes.
#[derive(Clone, Debug)]
pub struct ChordSeg {
    /// Index of the chorda in [`super::network::Network::chordae`].
    pub chorda: usize,
    /// Segment index within its chorda.
    pub index: usize,
    /// First end (global node).
    pub a: u32,
    /// Second end (global node).
    pub b: u32,
    /// Rest length l0, mm.
    pub rest: Real,
    /// The static law.
    pub law: SegmentLaw,
    /// False when cut or when its chorda is ruptured.
    pub active: bool,
    /// The rest length was given, not taken from the geometry.
    pub rest_given: bool,
    /// A factor on the law's force and tangent (1 as built): a Monte Carlo
    /// sample's stiffness factor, changed in place by [`super::network::Network::set_scale`].
    pub scale: Real,
}

/// A chorda as the network reports it.
#[derive(Clone, Debug)]
pub struct ChordaInfo {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: ChordaKind,
    /// Critical force F* (or the suture limit), N.
    pub critical_n: Real,
    /// Ruptured (carries nothing).
    pub ruptured: bool,
    /// Its segments in [`super::network::Network::segments`].
    pub segments: std::ops::Range<usize>,
}

/// Segments whose force is scaled by `s` (see [`super::network::Network::fade`]).
#[derive(Clone, Debug)]
pub struct Fade {
    /// One flag per segment.
    pub mask: Vec<bool>,
    /// The scale, 0..=1.
    pub s: Real,
}

/// The step of the five-element law the segments take in a cycle.
#[derive(Clone, Debug)]
pub struct ViscoStep {
    /// Step length h, s.
    pub h: Real,
    /// Arm state of each segment at the start of the step.
    pub state: Vec<ArmState>,
}

/// The five-element parameters of a law, `None` for a purely elastic one
/// (linear chordae and PTFE neochordae have no dashpots).
pub fn visco_params(law: &SegmentLaw) -> Option<Params> {
    match law {
        SegmentLaw::Linear { .. } => None,
        SegmentLaw::FiveElement(p) => Some(Params::Constant(*p)),
        SegmentLaw::Table1 => Some(Params::Table1),
        SegmentLaw::Tabulated { .. } => None,
    }
}

impl ChordaInfo {
    /// The chorda's force: the largest of its segments' forces
    /// `segment_forces` (indexed by network segment), N.
    #[inline]
    pub fn force(&self, segment_forces: &[Real]) -> Real {
        self.segments.clone().map(|k| segment_forces[k]).fold(0.0, Real::max)
    }
}
