//! The seam between the leaflet models: the [`Leaflets`] trait every model
//! implements (the link chain of the paper, the isogeometric rods), its
//! scratch, and the few numbers all models share.
//!
//! The network ([`crate::mechanics::network::Network`]) holds the chordae
//! and the topology; everything that depends on how a leaflet is
//! discretised goes through this trait: the assembly of its residual and
//! Jacobian (stretching, bending, the follower pressure, contact), the
//! nodes derived from others, the contact gap and the line search's cut,
//! the crossing test, the flail and fold diagnostics, and the closure
//! measures (coaptation, prolapse). A new model is one new file with one
//! `impl Leaflets`, and one arm in [`super::build`].

use crate::case::{Case, PointRef};
use crate::mechanics::assembly::{Asm, DerivedNodes};
use crate::mechanics::chorda::ChordSeg;
use crate::{Real, Vec2};
use std::any::Any;
use std::fmt::Debug;

/// Two leaflets coapt where they are within this factor times the contact
/// gap of each other (model.md, "Coaptation length").
pub const COAPTATION_FACTOR: Real = 1.05;

/// How Newton best approaches a model's equilibria (each measured; see
/// the implementations).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SolveHints {
    /// Chord steps (reusing the last factors) speed the model's solves:
    /// a fast first attempt from rest, and chord steps near a warm
    /// solution.
    pub chord_steps: bool,
    /// Solves from rest assemble the contact's early matrix (without the
    /// rotation of its normal) in their first iterations.
    pub early_contact: bool,
}

/// One axial member of a leaflet model that pictures draw as a cell: its
/// ends, its stiffness as built and its rest length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxialMember {
    /// First end (global node).
    pub a: u32,
    /// Second end.
    pub b: u32,
    /// Axial stiffness k_a, N/mm.
    pub ka: Real,
    /// Rest length, mm.
    pub rest: Real,
}

/// A model's scratch for assembly and the crossing test, kept in the
/// [`crate::mechanics::Workspace`] (reused across solves, never
/// serialised).
pub trait LeafletScratch: Any + Debug + Send + Sync {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn LeafletScratch>;
    /// For the model that made it, to read its own type.
    fn as_any(&self) -> &dyn Any;
    /// For the model that made it, to write its own type.
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

impl<T: Any + Clone + Debug + Send + Sync> LeafletScratch for T {
    fn clone_box(&self) -> Box<dyn LeafletScratch> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

impl Clone for Box<dyn LeafletScratch> {
    fn clone(&self) -> Self {
        LeafletScratch::clone_box(&**self)
    }
}

/// The model's own scratch `T` in `s` (a model is only handed the scratch
/// it made, [`Leaflets::new_scratch`]).
pub(super) fn own_scratch<T: Any>(s: &dyn LeafletScratch) -> &T {
    s.as_any().downcast_ref().expect("a leaflet model is handed its own scratch")
}

/// [`own_scratch`], to write.
pub(super) fn own_scratch_mut<T: Any>(s: &mut dyn LeafletScratch) -> &mut T {
    s.as_any_mut().downcast_mut().expect("a leaflet model is handed its own scratch")
}

/// A leaflet model: the two leaflets of a slice, discretised one way.
///
/// Node indices are the network's global nodes; `x` holds every node's
/// position (mm), forces are in N. The model keeps the nodes of each
/// leaflet it was built on (its *stations*, `AL:0` … `AL:links`, hinge
/// first).
pub trait Leaflets: Debug + Send + Sync {
    /// A boxed copy (a network is cloned per worker).
    fn clone_box(&self) -> Box<dyn Leaflets>;

    /// The concrete model, for tests and tools that inspect it.
    fn as_any(&self) -> &dyn Any;

    /// A fresh scratch for this model.
    fn new_scratch(&self) -> Box<dyn LeafletScratch>;

    /// Whether `scratch` is this model's (a workspace reused for another
    /// network is rebuilt otherwise).
    fn owns(&self, scratch: &dyn LeafletScratch) -> bool;

    /// Whether the leaflets carry load as unknowns of the network (false
    /// when they are prescribed: the kinematic mode).
    fn is_mechanical(&self) -> bool;

    /// How Newton best approaches this model's equilibria.
    fn solve_hints(&self) -> SolveHints;

    /// The nodes derived from others (interior stations of a curve), if
    /// any: neither free nor prescribable.
    fn derived(&self) -> Option<&DerivedNodes>;

    /// The nodes hidden from the reported points (interior control points:
    /// not points of the slice).
    fn is_hidden(&self, g: u32) -> bool;

    /// The nodes that carry leaflet `side`'s unknowns, hinge first.
    fn chain(&self, side: usize) -> &[u32];

    /// The rank of every node along the band of the Newton matrix (AL from
    /// its hinge, PL from its free edge back to its hinge, so that the free
    /// edges are neighbours), NaN for nodes that are not the model's.
    fn band_keys(&self, n_nodes: usize) -> Vec<Real>;

    /// Adds the leaflets' forces at `x` and pressure `dp` (N/mm²), and
    /// their Jacobian blocks when `asm` assembles one, to `asm`: the
    /// stretching, bending, follower pressure and contact. With
    /// `early_contact` the contact's matrix leaves out the rotation of its
    /// normal. Returns a lower bound on the distance between the leaflets
    /// at `x` that the crossing test may use ([`Leaflets::crosses`];
    /// infinity when the model offers none).
    fn assemble(
        &self,
        x: &[Vec2],
        dp: Real,
        asm: &mut Asm,
        scratch: &mut dyn LeafletScratch,
        early_contact: bool,
    ) -> Real;

    /// The contact gap g, mm (`None` without contact).
    fn contact_gap(&self) -> Option<Real>;

    /// Changes the contact gap in place (the continuation that separates
    /// leaflets overlapping at rest).
    fn set_contact_gap(&mut self, gap: Real);

    /// The line search's contact cut: when the last assembly (at a trial
    /// point of a step from `x`) has a point deepest in the other leaflet
    /// at distance d1 < g that was outside the gap at `x` (d0 > g), the
    /// fraction (d0 - g) / (d0 - d1) of the step at which it enters the
    /// gap (clamped to [1/1024, 1/2]); `None` otherwise.
    fn contact_entry_cut(&self, x: &[Vec2], scratch: &dyn LeafletScratch) -> Option<Real>;

    /// The smallest distance at `x` between the leaflets as the contact
    /// measures it, mm (infinity without contact).
    fn clearance(&self, x: &[Vec2]) -> Real;

    /// Whether [`Leaflets::clearance`] at `x` is below `limit` (the search
    /// may stop at the first pair closer than that).
    fn closer_than(&self, x: &[Vec2], limit: Real) -> bool;

    /// Whether the step from `x0` to `x1` makes the leaflets pass through
    /// each other. `within`: (the clearance at `x0` that
    /// [`Leaflets::assemble`] returned, the largest move of a node), with
    /// which a model may skip the test when no node can reach the other
    /// leaflet.
    fn crosses(&self, x0: &[Vec2], x1: &[Vec2], scratch: &mut dyn LeafletScratch, within: Option<(Real, Real)>)
    -> bool;

    /// The first pair of pieces, one of each leaflet, that cross at `x`,
    /// named by the stations around them (`AL:i-AL:i+1 / PL:j-PL:j+1`).
    fn crossing(&self, x: &[Vec2], names: &[String]) -> Option<String>;

    /// The node of the joint folded most beyond `limit` rad from its
    /// reference angle, if any (a flail leaflet part).
    fn folded_joint(&self, x: &[Vec2], limit: Real) -> Option<u32>;

    /// The unknowns of leaflet `side`'s part distal to its station
    /// `from - 1` (the part from station `from` on, which no chorda holds).
    fn distal_unknowns(&self, side: usize, from: usize) -> &[u32];

    /// Coaptation length and prolapse at `x` (model.md): the length along
    /// AL within [`COAPTATION_FACTOR`] times the gap of PL, and the height
    /// of the highest leaflet point, hinges excluded, above the hinge line
    /// toward the atrium, mm.
    fn closure(&self, x: &[Vec2]) -> (Real, Real);

    /// The rate of the prolapse along the node velocities `dx` at `x`.
    fn prolapse_rate(&self, x: &[Vec2], dx: &[Vec2]) -> Real;

    /// The pressure forces on the leaflets' nodes at `x` (N), as the
    /// assembly applies them, appended to `out` (for the work of the
    /// pressure in a cycle).
    fn pressure_forces(&self, x: &[Vec2], dp: Real, out: &mut Vec<(u32, Vec2)>);

    /// The control points of each leaflet at `x` (AL, PL), hinge first,
    /// for models whose unknowns are not points of the slice (empty
    /// otherwise).
    fn control_polygons(&self, x: &[Vec2]) -> Vec<(String, Vec<Vec2>)>;

    /// The axial members pictures draw as cells (the links), if any.
    fn axial_members(&self) -> Vec<AxialMember>;

    /// Scales the leaflets' modulus (stretching and bending stiffness) by
    /// `scale` from the model as built (1 restores it): a Monte Carlo
    /// sample's leaflet factor.
    fn set_modulus_scale(&mut self, scale: Real);

    /// Updates the model's constraint multipliers held in `x` (the
    /// isogeometric leaflets' tangent continuity, an augmented Lagrangian)
    /// and returns the largest change of a force this makes, N; Newton
    /// updates them once near an equilibrium and goes on until that change
    /// is below its tolerance. `force(node, df)` is told the change of the
    /// force on each node (the forces being linear in the multipliers, the
    /// residual at `x` after the update is the one before plus these).
    /// None (0) for a model without constraints.
    fn update_multipliers(&self, _x: &mut [Vec2], _force: &mut dyn FnMut(u32, Vec2)) -> Real {
        0.0
    }
}

impl Clone for Box<dyn Leaflets> {
    fn clone(&self) -> Self {
        Leaflets::clone_box(&**self)
    }
}

/// The derivative of a geometric measure `f` of the positions along the
/// node velocities `dx`: the chain rule d f/dl = grad f · dx/dl, by a
/// central difference on the geometry alone (no solve), step `h` mm along
/// `dx` (1e-6 is a good choice for the coaptation length: it is piecewise
/// smooth in the positions).
pub fn directional(f: impl Fn(&[Vec2]) -> Real, x: &[Vec2], dx: &[Vec2], h: Real) -> Real {
    let plus: Vec<Vec2> = x.iter().zip(dx).map(|(p, d)| p + d * h).collect();
    let minus: Vec<Vec2> = x.iter().zip(dx).map(|(p, d)| p - d * h).collect();
    (f(&plus) - f(&minus)) / (2.0 * h)
}

/// +1 when the atrial normal of `side`'s leaflet is its tangent (hinge to
/// free edge) turned counter-clockwise, -1 when clockwise: the leaflet whose
/// hinge has the smaller x turns counter-clockwise (model.md, "Pressure").
/// `hinge_x` holds the hinges' x, AL then PL.
pub fn atrial_normal_sign(hinge_x: [Real; 2], side: crate::case::Side) -> Real {
    let me = hinge_x[side as usize];
    let other = hinge_x[side.other() as usize];
    if me < other || (me == other && side == crate::case::Side::AL) { 1.0 } else { -1.0 }
}

/// The follower pressure on a piece `d` (from its first end to its second)
/// of a leaflet: the force q R d on each end, R the quarter turn
/// counter-clockwise and q = dp w / 2 times the atrial normal's sign, so
/// that each end takes half of dp w |d| along the normal.
#[inline(always)]
pub fn follower_force(d: Vec2, q: Real) -> Vec2 {
    Vec2::new(-d.y, d.x) * q
}

/// The network under construction that a leaflet model adds to: the nodes
/// so far (every leaflet station, papillary tip and chorda inner node),
/// which of them are free, and the chorda segments.
pub struct Scaffold<'a> {
    /// The case.
    pub case: &'a Case,
    /// The stations of each leaflet (AL, PL), hinge first.
    pub leaflet_nodes: &'a [Vec<u32>; 2],
    /// Global node names; a model may append nodes of its own.
    pub names: &'a mut Vec<String>,
    /// Reference positions, mm.
    pub ref_pos: &'a mut Vec<Vec2>,
    /// Which nodes are unknowns.
    pub free: &'a mut Vec<bool>,
    /// The chorda segments (a model that moves the stations re-derives the
    /// rest lengths taken from the geometry).
    pub segments: &'a mut [ChordSeg],
}

/// What a case's leaflet model says of its own discretisation
/// ([`super::discretisation`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Discretisation {
    /// The model's name in the case file and the JSON: `links` or `iga`.
    pub model: &'static str,
    /// The rods' degree (isogeometric leaflets only).
    pub degree: Option<usize>,
    /// Elements of each leaflet, AL then PL (isogeometric leaflets only).
    pub elements: Option<[usize; 2]>,
    /// The label, e.g. `links 10/8` or `iga p=3, 10/8 elements`.
    pub label: String,
    /// The model described for the terminal, e.g. `links (the paper's
    /// chain of links)`.
    pub description: String,
    /// The convergence order r of the chordal forces in the mesh size
    /// (measured, docs/iga.md).
    pub order: Real,
    /// Whether the refined discretisation ([`super::refined`]) stays within
    /// what a case may ask for.
    pub refinable: bool,
}

/// Renames every reference to a leaflet point `AL:k` to `AL:(f k)` in `c`:
/// its chordae, plan attachments, node aliases and motion tracks.
pub(super) fn remap_nodes(c: &mut Case, f: usize) {
    for ch in c.chordae.iter_mut() {
        for s in ch.segments.iter_mut() {
            for p in [&mut s.from, &mut s.to] {
                if let PointRef::Leaflet { node, .. } = p {
                    *node *= f;
                }
            }
        }
    }
    if let Some(plan) = c.plan.as_mut() {
        for a in plan.attach.iter_mut() {
            a.1 *= f;
        }
    }
    for a in c.node_aliases.iter_mut() {
        a.node *= f;
    }
    for t in c.motion.tracks.iter_mut() {
        if let Some((side, k)) = crate::case::parse_leaflet_node(&t.point) {
            t.point = format!("{}:{}", side.as_str(), k * f);
        }
    }
}

/// Re-derives in `c` every rest length taken from the geometry.
pub(super) fn rederive_rest(c: &mut Case) {
    for ci in 0..c.chordae.len() {
        for si in 0..c.chordae[ci].segments.len() {
            let s = &c.chordae[ci].segments[si];
            if !s.rest_given {
                let l = (c.point_pos(ci, s.to) - c.point_pos(ci, s.from)).norm();
                c.chordae[ci].segments[si].rest_mm = l;
            }
        }
    }
}
