//! One network assembly for both simulation modes: nodes, chorda segments,
//! leaflet links, bending springs, follower pressure and contact; a residual
//! (the net force on every free node) and its analytic Jacobian.
//!
//! The residual of a free node is the sum of the forces acting on it; the
//! equilibrium is `r = 0` (eq. 3.12 for chordae inner nodes; the quasi-static
//! balance of the leaflet nodes in the mechanical mode).

use super::iga_leaflet::{IgaLeaflets, IgaScratch};
use super::kernels;
use crate::case::{Case, ChordaKind, LeafletModel, PointRef, Side};
use crate::tissue::SegmentLaw;
use crate::tissue::five_element::{self, ArmState, Params};
use crate::{Real, Vec2};
use nalgebra::{DMatrix, DVector, Matrix2};

/// Which points are unknown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Paper section 4: leaflets and tips prescribed, chordae inner nodes free.
    Kinematic,
    /// Forward: hinges and tips prescribed, leaflet nodes and inner nodes free.
    Mechanical,
}

impl Mode {
    /// "kinematic" or "mechanical".
    pub fn as_str(&self) -> &'static str {
        match self {
            Mode::Kinematic => "kinematic",
            Mode::Mechanical => "mechanical",
        }
    }
}

/// +1 when the atrial normal of `side`'s links is its tangent (hinge to free
/// edge) turned counter-clockwise, -1 when clockwise: the leaflet whose
/// hinge has the smaller x turns counter-clockwise (model.md, "Pressure").
/// `hinge_x` holds the hinges' x, AL then PL.
pub fn atrial_normal_sign(hinge_x: [Real; 2], side: Side) -> Real {
    let me = hinge_x[side as usize];
    let other = hinge_x[side.other() as usize];
    if me < other || (me == other && side == Side::AL) { 1.0 } else { -1.0 }
}

/// Sentinel of a prescribed node in [`Network::dof`].
pub const FIXED: u32 = u32::MAX;

/// A tension-only chorda segment between two global nodes.
#[derive(Clone, Debug)]
pub struct ChordSeg {
    /// Index of the chorda in [`Network::chordae`].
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
    /// sample's stiffness factor, changed in place by [`Network::set_scale`].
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
    /// Its segments in [`Network::segments`].
    pub segments: std::ops::Range<usize>,
}

/// A leaflet link: an axial spring in tension and compression.
#[derive(Clone, Copy, Debug)]
pub struct Link {
    /// Node nearer the hinge.
    pub a: u32,
    /// Node nearer the free edge.
    pub b: u32,
    /// Rest length L0, mm.
    pub rest: Real,
    /// k_a = E t w / L0, N/mm.
    pub ka: Real,
    /// +1: normal toward the atrium is the tangent turned counter-clockwise;
    /// -1: clockwise.
    pub normal_sign: Real,
}

/// A rotational spring at an interior leaflet node.
#[derive(Clone, Copy, Debug)]
pub struct Bend {
    /// Previous node.
    pub a: u32,
    /// The joint.
    pub i: u32,
    /// Next node.
    pub b: u32,
    /// k_b = E w t³ / (12 Lm), N·mm/rad.
    pub kb: Real,
    /// Turning angle in the reference geometry, rad.
    pub phi0: Real,
    /// (cos, sin) of `phi0`, for the fold test of
    /// [`super::mechanical::folded_joint`] without an atan2 per joint.
    pub cs0: (Real, Real),
}

/// Contact between the two leaflets (penalty).
#[derive(Clone, Debug)]
pub struct Contact {
    /// Gap g = (t_AL + t_PL) / 2, mm.
    pub gap: Real,
    /// Penalty stiffness k_c, N/mm.
    pub kc: Real,
    /// Nodes of each leaflet, hinge first (AL, PL).
    pub chains: [Vec<u32>; 2],
}

/// The assembled network of one case.
#[derive(Clone, Debug)]
pub struct Network {
    /// Mode the free set was built for.
    pub mode: Mode,
    /// Global node names (`AL:3`, `PMA`, `A-basal/b`).
    pub names: Vec<String>,
    /// Reference positions, mm.
    pub ref_pos: Vec<Vec2>,
    /// Block index (2 unknowns each) of a free node, or [`FIXED`].
    pub dof: Vec<u32>,
    /// Free nodes in block order.
    pub free_nodes: Vec<u32>,
    /// Every chorda segment (inactive ones carry nothing).
    pub segments: Vec<ChordSeg>,
    /// Chordae, in case order.
    pub chordae: Vec<ChordaInfo>,
    /// Leaflet links (mechanical mode only).
    pub links: Vec<Link>,
    /// Bending springs (mechanical mode only).
    pub bends: Vec<Bend>,
    /// Contact (mechanical mode only).
    pub contact: Option<Contact>,
    /// Slice width w, mm.
    pub width_mm: Real,
    /// Global node of each leaflet's nodes (AL, PL).
    pub leaflet_nodes: [Vec<u32>; 2],
    /// Global node of each papillary tip.
    pub papillary_nodes: Vec<u32>,
    /// Thickness of each leaflet (AL, PL), mm.
    pub thickness_mm: [Real; 2],
    /// During a cycle: the viscoelastic step every non-linear segment takes
    /// (static solves leave it `None` and use the instantaneous law).
    pub visco: Option<ViscoStep>,
    /// While a chorda gives way (rupture in a cycle): its segments' forces
    /// scaled by a factor going from 1 to 0, a homotopy from the state
    /// with the chorda to the state without it.
    pub fade: Option<Fade>,
    /// The isogeometric leaflets (`leaflet.model = "iga"`, mechanical mode):
    /// rods in place of `links` and `bends`, curve contact in place of
    /// `contact`; `None` for the link chain.
    pub iga: Option<Box<IgaLeaflets>>,
}

/// Segments whose force is scaled by `s` (see [`Network::fade`]).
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

impl Network {
    /// Force and tangent of segment `k` at elongation `e` (static law, or
    /// the viscoelastic step during a cycle).
    #[inline]
    pub fn segment_law(&self, k: usize, e: Real) -> (Real, Real) {
        let s = &self.segments[k];
        if let Some(v) = &self.visco
            && let Some(p) = visco_params(&s.law)
        {
            let r = five_element::step(&p, &v.state[k], e, v.h);
            return (r.force * s.scale, r.tangent * s.scale);
        }
        let (f, t) = s.law.static_tension(e);
        (f * s.scale, t * s.scale)
    }

    /// [`Network::segment_law`] for the Newton matrix: a segment slack by
    /// less than [`SLACK_BAND_MM`] gets its taut tangent (its force stays
    /// zero). At the tension-only kink any tangent between 0 and the taut
    /// one is a valid generalised derivative; the taut one keeps Newton from
    /// swinging a leaflet whose chordae are all just slack (a zero-stiffness
    /// mode) far away, e.g. at the onset of systole in a cycle.
    #[inline]
    pub fn segment_law_for_newton(&self, k: usize, e: Real) -> (Real, Real) {
        let (f, t) = self.segment_law(k, e);
        if e < 0.0 && e > -SLACK_BAND_MM && t == 0.0 {
            let (_, t0) = self.segment_law(k, 0.0);
            return (f, t0);
        }
        (f, t)
    }
}

/// The fraction of a papillary tip's displacement that
/// [`Network::move_prescribed`] gives the inner nodes hanging from it
/// (measured on Monte Carlo-like samples: 0.5 saved nothing, 1 a third of
/// the iterations).
pub const INNER_FOLLOW: Real = 1.0;

/// Width of the band below the rest length where [`Network::segment_law_for_newton`]
/// keeps the taut tangent, mm.
pub const SLACK_BAND_MM: Real = 1e-4;

/// Scratch for assembly and Newton: reused across solves, never serialised.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// Residual, 2 per free node.
    pub r: DVector<Real>,
    /// Jacobian dr/dq (column-major); [`Workspace::factor`] overwrites it
    /// with its LU factors.
    pub jac: DMatrix<Real>,
    /// Newton step.
    pub dq: DVector<Real>,
    /// Positions at a trial point of the line search.
    pub trial: Vec<Vec2>,
    /// The start of a warm re-solve, kept for its fallbacks
    /// ([`super::mechanical::resolve_warm`]).
    pub saved: Vec<Vec2>,
    /// Use [`Network::segment_law_for_newton`] in the Jacobian (Newton sets
    /// it for its first iterations only, so that the final ones are exact
    /// and converge quadratically).
    pub slack_band: bool,
    /// Assemble the isogeometric contact's matrix without the rotation of
    /// its normal ([`super::curve_contact::pair`]; the residual is the
    /// same). Newton sets it for the first iterations of a solve from rest
    /// only ([`super::newton::NewtonSettings::early_contact`]).
    pub early_contact: bool,
    /// The largest |J_ii| of the last matrix [`Workspace::factor_regularised`]
    /// factorised, N/mm (the scale of the round-off floor of Newton's
    /// convergence test, [`super::newton::roundoff_floor`]).
    pub diag_scale: Real,
    /// Row swaps of the LU factors in `jac`.
    piv: Vec<usize>,
    /// Bounds of the non-zeros of `jac` (set by the assembly), then of its
    /// factors.
    prof: super::lu::Profile,
    /// First non-zero row of each column of U.
    top: Vec<usize>,
    /// Scratch of the isogeometric assembly (`None` for the link chain).
    iga: Option<IgaScratch>,
    /// The bounding box of each link of a leaflet chain grown by the
    /// contact reach (min x, min y, max x, max y), for the contact's broad
    /// phase.
    boxes: Vec<[Real; 4]>,
    /// Scratch of the crossing test of a step ([`super::newton::crosses_in`]).
    pub(super) cross: super::newton::CrossScratch,
    /// A lower bound, at the positions of the last [`Network::assemble`],
    /// on the distance from every leaflet node but the hinges to every link
    /// of the other leaflet (link chain with contact; infinite otherwise):
    /// the gap, or the least distance of a pair in contact. A step that
    /// moves no node by more than half of it cannot make the leaflets cross
    /// ([`super::newton::crosses_in`]), which then need not be tested.
    pub(super) clearance: Real,
    /// The pair (node, link's ends) at the distance `clearance` (MAX when
    /// none is in contact): the line search cuts a step that drives it
    /// deep into the other leaflet back to where it enters the gap.
    pub(super) clear_pair: [u32; 3],
}

impl Workspace {
    /// A workspace sized for `net`.
    pub fn new(net: &Network) -> Self {
        let n = 2 * net.free_nodes.len();
        Self {
            r: DVector::zeros(n),
            jac: DMatrix::zeros(n, n),
            dq: DVector::zeros(n),
            trial: net.ref_pos.clone(),
            saved: net.ref_pos.clone(),
            slack_band: false,
            early_contact: false,
            diag_scale: 0.0,
            piv: vec![0; n],
            prof: super::lu::Profile::dense(n),
            top: vec![0; n],
            iga: net.iga.as_deref().map(IgaScratch::new),
            boxes: Vec::new(),
            cross: Default::default(),
            clearance: Real::INFINITY,
            clear_pair: [u32::MAX; 3],
        }
    }

    /// Resizes after the network gained or lost free nodes or nodes.
    pub fn fit(&mut self, net: &Network) {
        let n = 2 * net.free_nodes.len();
        if self.r.len() != n || self.iga.is_some() != net.iga.is_some() {
            *self = Self::new(net);
        }
        if self.trial.len() != net.ref_pos.len() {
            self.trial = net.ref_pos.clone();
        }
        if self.saved.len() != net.ref_pos.len() {
            self.saved = net.ref_pos.clone();
        }
    }

    /// Factorises `jac` in place (LU with partial pivoting, see
    /// [`super::lu`]); false when it is singular. The matrix must come from
    /// [`Network::assemble`] (whose profile it uses), or be followed by
    /// [`Workspace::forget_profile`] when written by hand.
    pub fn factor(&mut self) -> bool {
        let n = self.r.len();
        super::lu::factor(
            self.jac.as_mut_slice(),
            n,
            &mut self.piv,
            &mut self.prof.low,
            &mut self.prof.high,
            &mut self.top,
        )
    }

    /// Zeroes `jac`: in each column c only rows 0..=low[c], since the
    /// profile bounds every non-zero of the last assembly and of its
    /// factors (the rows below it are zero already). A quarter to a half
    /// of the matrix on a banded Jacobian, where clearing all of it was a
    /// tenth of an isogeometric solve's instructions.
    fn clear_jacobian(&mut self) {
        let n = self.r.len();
        let a = self.jac.as_mut_slice();
        for (c, &low) in self.prof.low.iter().enumerate().take(n) {
            a[c * n..c * n + low.min(n - 1) + 1].fill(0.0);
        }
    }

    /// [`Workspace::factor`] after the regularisation of the Newton matrix:
    /// rows without stiffness (a node whose segments are all slack, an
    /// inner node of a slack chorda) get a tiny diagonal, 1e-12 of the
    /// largest, so that their step is zero when their force is zero.
    pub fn factor_regularised(&mut self) -> bool {
        let n = self.r.len();
        let mut scale: Real = 0.0;
        for i in 0..n {
            scale = scale.max(self.jac[(i, i)].abs());
        }
        self.diag_scale = scale;
        let eps = 1e-12 * scale.max(1e-12);
        for i in 0..n {
            self.jac[(i, i)] -= eps;
        }
        self.factor()
    }

    /// Declares `jac` dense for the next [`Workspace::factor`].
    pub fn forget_profile(&mut self) {
        let n = self.r.len();
        self.prof.low.iter_mut().for_each(|v| *v = n.saturating_sub(1));
        self.prof.high.iter_mut().for_each(|v| *v = n.saturating_sub(1));
    }

    /// Solves J x = b in place with the factors of the last successful
    /// [`Workspace::factor`].
    pub fn solve_factored(&self, b: &mut [Real]) {
        let n = self.r.len();
        super::lu::solve(self.jac.as_slice(), n, &self.piv, &self.prof.low, &self.top, b);
    }

    /// Solves Jᵀ x = b in place with the factors of the last successful
    /// [`Workspace::factor`].
    pub fn solve_factored_transposed(&self, b: &mut [Real]) {
        let n = self.r.len();
        super::lu::solve_transposed(self.jac.as_slice(), n, &self.piv, &self.prof.low, &self.top, b);
    }
}

impl Network {
    /// Builds the network of `case` for `mode`.
    pub fn build(case: &Case, mode: Mode) -> Self {
        let mut names = Vec::new();
        let mut ref_pos = Vec::new();
        let mut leaflet_nodes: [Vec<u32>; 2] = [Vec::new(), Vec::new()];
        for side in Side::BOTH {
            for (k, p) in case.leaflet(side).nodes.iter().enumerate() {
                leaflet_nodes[side as usize].push(names.len() as u32);
                names.push(format!("{}:{}", side.as_str(), k));
                ref_pos.push(*p);
            }
        }
        let mut papillary_nodes = Vec::new();
        for p in &case.papillary {
            papillary_nodes.push(names.len() as u32);
            names.push(p.name.clone());
            ref_pos.push(p.pos);
        }
        let mut segments = Vec::new();
        let mut chordae = Vec::new();
        let mut inner_free = Vec::new();
        for (ci, c) in case.chordae.iter().enumerate() {
            let base = names.len() as u32;
            for (n, p) in &c.inner {
                names.push(format!("{}/{}", c.name, n));
                ref_pos.push(*p);
                inner_free.push(false);
            }
            let gid = |r: PointRef| -> u32 {
                match r {
                    PointRef::Leaflet { side, node } => leaflet_nodes[side as usize][node],
                    PointRef::Papillary(i) => papillary_nodes[i],
                    PointRef::Inner(i) => base + i as u32,
                }
            };
            let start = segments.len();
            for (k, s) in c.segments.iter().enumerate() {
                let active = c.intact() && !s.cut;
                let (a, b) = (gid(s.from), gid(s.to));
                if active {
                    for g in [a, b] {
                        if g >= base && g < base + c.inner.len() as u32 {
                            let first_inner = inner_free.len() - c.inner.len();
                            inner_free[first_inner + (g - base) as usize] = true;
                        }
                    }
                }
                segments.push(ChordSeg {
                    chorda: ci,
                    index: k,
                    a,
                    b,
                    rest: s.rest_mm,
                    law: s.law,
                    active,
                    rest_given: s.rest_given,
                    scale: 1.0,
                });
            }
            chordae.push(ChordaInfo {
                name: c.name.clone(),
                kind: c.kind,
                critical_n: c.critical_n,
                ruptured: !c.intact(),
                segments: start..segments.len(),
            });
        }
        let n_fixed_prefix = names.len() - inner_free.len();
        let mut free = vec![false; names.len()];
        for (k, f) in inner_free.iter().enumerate() {
            free[n_fixed_prefix + k] = *f;
        }
        let width = case.slice.width_mm;
        let mut links = Vec::new();
        let mut bends = Vec::new();
        let mut contact = None;
        let mut iga = None;
        if let (Mode::Mechanical, LeafletModel::Iga(mesh)) = (mode, case.leaflet_model) {
            let (lf, nodes) = IgaLeaflets::build(case, mesh, &leaflet_nodes, names.len() as u32);
            for side in 0..2 {
                for (k, &g) in leaflet_nodes[side].iter().enumerate() {
                    ref_pos[g as usize] = nodes.station_pos[side][k];
                }
            }
            names.extend(nodes.names);
            ref_pos.extend(nodes.pos);
            free.resize(names.len(), false);
            for c in &lf.ctrl {
                for &g in &c[1..] {
                    free[g as usize] = true;
                }
            }
            // Zero stress at rest in the discrete reference geometry: the
            // stations lie on the reference curve X_h (their case positions
            // lie on the fitted leaflet it interpolates).
            for sg in segments.iter_mut().filter(|sg| !sg.rest_given) {
                sg.rest = (ref_pos[sg.b as usize] - ref_pos[sg.a as usize]).norm();
            }
            iga = Some(Box::new(lf));
        } else if mode == Mode::Mechanical {
            let hinge_x = [case.leaflet(Side::AL).nodes[0].x, case.leaflet(Side::PL).nodes[0].x];
            for side in Side::BOTH {
                let l = case.leaflet(side);
                let ids = &leaflet_nodes[side as usize];
                for &g in &ids[1..] {
                    free[g as usize] = true;
                }
                let normal_sign = atrial_normal_sign(hinge_x, side);
                let e = l.modulus_mpa;
                let t = l.thickness_mm;
                let rests: Vec<Real> = l.nodes.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
                for k in 0..l.links {
                    links.push(Link {
                        a: ids[k],
                        b: ids[k + 1],
                        rest: rests[k],
                        ka: e * t * width / rests[k],
                        normal_sign,
                    });
                }
                for k in 1..l.links {
                    let lm = 0.5 * (rests[k - 1] + rests[k]);
                    let phi0 = crate::geometry::leaflet::turning_angle(
                        l.nodes[k] - l.nodes[k - 1],
                        l.nodes[k + 1] - l.nodes[k],
                    );
                    bends.push(Bend {
                        a: ids[k - 1],
                        i: ids[k],
                        b: ids[k + 1],
                        kb: e * width * t.powi(3) / (12.0 * lm),
                        phi0,
                        cs0: (phi0.cos(), phi0.sin()),
                    });
                }
            }
            let ka_min = links.iter().map(|l| l.ka).fold(Real::INFINITY, Real::min);
            contact = Some(Contact {
                gap: 0.5 * (case.leaflet(Side::AL).thickness_mm + case.leaflet(Side::PL).thickness_mm),
                kc: 10.0 * ka_min,
                chains: leaflet_nodes.clone(),
            });
        }
        let free_nodes = match &iga {
            Some(lf) => order_by_keys(&free, lf.band_keys(names.len()), &segments),
            None => band_order(&free, &leaflet_nodes, &segments),
        };
        let mut dof = vec![FIXED; names.len()];
        for (k, &g) in free_nodes.iter().enumerate() {
            dof[g as usize] = k as u32;
        }
        Network {
            mode,
            names,
            ref_pos,
            dof,
            free_nodes,
            segments,
            chordae,
            links,
            bends,
            contact,
            width_mm: width,
            leaflet_nodes,
            papillary_nodes,
            thickness_mm: [case.leaflet(Side::AL).thickness_mm, case.leaflet(Side::PL).thickness_mm],
            visco: None,
            fade: None,
            iga,
        }
    }

    /// Writes the positions of the derived nodes (the interior stations of
    /// isogeometric leaflets, combinations of control points) from the
    /// others: call after changing free or prescribed positions by hand.
    /// Nothing to do for the link chain.
    #[inline]
    pub fn sync(&self, x: &mut [Vec2]) {
        if let Some(iga) = &self.iga {
            iga.sync(x);
        }
    }

    /// Whether node `g` is derived (an interior station of an isogeometric
    /// leaflet): neither free nor prescribable.
    pub fn is_derived(&self, g: u32) -> bool {
        self.iga.as_ref().is_some_and(|i| i.derived_node(g as usize).is_some())
    }

    /// The nodes that carry a leaflet's unknowns, hinge first: its nodes for
    /// the link chain, its control points for an isogeometric leaflet.
    pub fn leaflet_chain(&self, side: usize) -> &[u32] {
        match &self.iga {
            Some(i) => &i.ctrl[side],
            None => &self.leaflet_nodes[side],
        }
    }

    /// The contact gap g, mm (`None` without contact).
    pub fn contact_gap(&self) -> Option<Real> {
        match (&self.contact, &self.iga) {
            (Some(c), _) => Some(c.gap),
            (None, Some(i)) => Some(i.contact.gap),
            _ => None,
        }
    }

    /// The line search's contact cut: when the last assembly (at a trial
    /// point of a step from `x`) has a node, or a Gauss point of an
    /// isogeometric leaflet, deepest in the other leaflet at distance
    /// d1 < g that was outside the gap at `x` (d0 > g), the fraction
    /// (d0 - g) / (d0 - d1) of the step at which it enters the gap, its
    /// distance interpolated along the step (clamped to [1/1024, 1/2]);
    /// `None` otherwise.
    pub fn contact_entry_cut(&self, x: &[Vec2], ws: &Workspace) -> Option<Real> {
        let (gap, d0, d1) = if let Some(c) = &self.contact {
            if ws.clear_pair[0] == u32::MAX || ws.clearance >= c.gap {
                return None;
            }
            let [p, a, b] = ws.clear_pair.map(|v| v as usize);
            (c.gap, super::results::point_segment_distance(x[p], x[a], x[b]), ws.clearance)
        } else {
            let (lf, scratch) = (self.iga.as_deref()?, ws.iga.as_ref()?);
            let (a, k, d1) = scratch.deepest?;
            let gap = lf.contact.gap;
            (gap, lf.gauss_point_distance(x, a, k, 100.0 * gap)?, d1)
        };
        (d0 > gap && d1 < gap).then(|| ((d0 - gap) / (d0 - d1)).clamp(1.0 / 1024.0, 0.5))
    }

    /// Changes the contact gap in place (the continuation that separates
    /// leaflets overlapping at rest).
    pub fn set_contact_gap(&mut self, gap: Real) {
        if let Some(c) = self.contact.as_mut() {
            c.gap = gap;
        }
        if let Some(i) = self.iga.as_mut() {
            i.contact.gap = gap;
        }
    }

    /// Number of unknowns (2 per free node).
    pub fn n_unknowns(&self) -> usize {
        2 * self.free_nodes.len()
    }

    /// Global node index by name.
    pub fn node(&self, name: &str) -> Option<u32> {
        self.names.iter().position(|n| n == name).map(|i| i as u32)
    }

    /// Adds a neochord from node `anchor` to node `attach` with rest length
    /// `length_mm` and stiffness `c`; returns its chorda index.
    pub fn add_neochord(
        &mut self,
        name: String,
        anchor: u32,
        attach: u32,
        length_mm: Real,
        c: Real,
        limit_n: Real,
    ) -> usize {
        let ci = self.chordae.len();
        let s = self.segments.len();
        self.segments.push(ChordSeg {
            chorda: ci,
            index: 0,
            a: anchor,
            b: attach,
            rest: length_mm,
            law: SegmentLaw::Linear { c },
            active: true,
            rest_given: true,
            scale: 1.0,
        });
        self.chordae.push(ChordaInfo {
            name,
            kind: ChordaKind::Neochord,
            critical_n: limit_n,
            ruptured: false,
            segments: s..s + 1,
        });
        ci
    }

    /// Prescribes `nodes` at their positions in the state being solved: they
    /// leave the unknowns (the free nodes are renumbered). Used to hold a
    /// flail leaflet in place while the rest of the valve is solved
    /// ([`super::mechanical::WarmBase`]).
    pub fn prescribe(&mut self, nodes: &[u32]) {
        let mut free: Vec<bool> = self.dof.iter().map(|&d| d != FIXED).collect();
        for &g in nodes {
            free[g as usize] = false;
        }
        self.free_nodes = match &self.iga {
            Some(lf) => order_by_keys(&free, lf.band_keys(self.names.len()), &self.segments),
            None => band_order(&free, &self.leaflet_nodes, &self.segments),
        };
        self.dof = vec![FIXED; self.names.len()];
        for (k, &g) in self.free_nodes.iter().enumerate() {
            self.dof[g as usize] = k as u32;
        }
    }

    /// Changes the rest length of segment `k` in place (mm), its law
    /// unchanged: a Monte Carlo sample's sewn length of a native segment,
    /// or a rest length derived from a moved papillary tip. Nothing is
    /// rebuilt; a warm re-solve starts from the previous equilibrium.
    pub fn set_rest(&mut self, k: usize, rest_mm: Real) {
        self.segments[k].rest = rest_mm;
    }

    /// Scales the force and tangent of segment `k`'s law by `scale` in place
    /// (1 restores the law as built): a sampled stiffness factor.
    pub fn set_scale(&mut self, k: usize, scale: Real) {
        self.segments[k].scale = scale;
    }

    /// Changes the law of segment `k` in place (e.g. a sampled Table 1
    /// percentile or a scaled linear stiffness).
    pub fn set_law(&mut self, k: usize, law: SegmentLaw) {
        self.segments[k].law = law;
    }

    /// Moves the prescribed node `g` (a papillary tip, a hinge) to `pos`, in
    /// the state `x` and in the reference geometry, and, when `rederive` is
    /// set, gives every segment ending at `g` whose rest length comes from
    /// the geometry (`rest_given` false) its span in the moved reference
    /// geometry (model.md: the valve is at zero stress in its own, sampled
    /// geometry). The free inner nodes of the chordae hanging from `g` move
    /// with it in `x` (a predictor for the warm re-solve that follows: it
    /// took 30 Newton iterations after a 1.5 mm move without, 18 with).
    pub fn move_prescribed(&mut self, x: &mut [Vec2], g: u32, pos: Vec2, rederive: bool) {
        debug_assert_eq!(self.dof[g as usize], FIXED);
        // Predictor: the free inner nodes of the chordae hanging from g
        // move with it (the branch point of a chorda follows its trunk).
        let shift = pos - x[g as usize];
        for s in &self.segments {
            for (end, other) in [(s.a, s.b), (s.b, s.a)] {
                if end == g
                    && self.dof[other as usize] != FIXED
                    && !self.leaflet_nodes.iter().any(|l| l.contains(&other))
                {
                    x[other as usize] += shift * INNER_FOLLOW;
                }
            }
        }
        x[g as usize] = pos;
        self.ref_pos[g as usize] = pos;
        self.sync(x);
        if rederive {
            for s in self.segments.iter_mut().filter(|s| !s.rest_given && (s.a == g || s.b == g)) {
                s.rest = (self.ref_pos[s.b as usize] - self.ref_pos[s.a as usize]).norm();
            }
        }
    }

    /// Changes the rest length and stiffness of a (neochord) segment in place:
    /// the rest of the network is untouched, so a warm re-solve starts from
    /// the previous equilibrium with nothing rebuilt.
    pub fn set_neochord_length(&mut self, segment: usize, length_mm: Real, c: Real) {
        let s = &mut self.segments[segment];
        s.rest = length_mm;
        s.law = SegmentLaw::Linear { c };
    }

    /// Marks a whole chorda ruptured (or intact again): its segments stop (or
    /// resume) carrying load; cut segments stay cut.
    pub fn set_ruptured(&mut self, chorda: usize, ruptured: bool, cut: &[bool]) {
        let range = self.chordae[chorda].segments.clone();
        self.chordae[chorda].ruptured = ruptured;
        for (k, i) in range.enumerate() {
            self.segments[i].active = !ruptured && !cut.get(k).copied().unwrap_or(false);
        }
    }

    /// Assembles the residual at positions `x` and pressure `dp` (N/mm²)
    /// into `ws.r`, and the Jacobian into `ws.jac` when `jacobian`. Returns
    /// the largest force imbalance at a free node, N.
    pub fn assemble(&self, x: &[Vec2], dp: Real, jacobian: bool, ws: &mut Workspace) -> Real {
        let ws_band = ws.slack_band;
        let ws_early = ws.early_contact;
        ws.r.as_mut_slice().fill(0.0);
        let n = ws.r.len();
        if jacobian {
            ws.clear_jacobian();
            ws.prof.start();
        }
        let mut asm = Asm {
            dof: &self.dof,
            r: ws.r.as_mut_slice(),
            jac: if jacobian { Some((ws.jac.as_mut_slice(), &mut ws.prof)) } else { None },
            n,
            iga: self.iga.as_deref(),
        };
        for (k, s) in self.segments.iter().enumerate() {
            if !s.active {
                continue;
            }
            let (a, b) = (s.a as usize, s.b as usize);
            if self.dof[a] == FIXED
                && self.dof[b] == FIXED
                && !self.iga.as_ref().is_some_and(|i| i.derived_node(a).is_some() || i.derived_node(b).is_some())
            {
                continue;
            }
            let d = x[b] - x[a];
            let l = d.norm();
            let (mut f, mut kt) = if jacobian && ws_band {
                self.segment_law_for_newton(k, l - s.rest)
            } else {
                self.segment_law(k, l - s.rest)
            };
            if let Some(fd) = &self.fade
                && fd.mask[k]
            {
                f *= fd.s;
                kt *= fd.s;
            }
            if f == 0.0 && kt == 0.0 {
                continue;
            }
            axial(&mut asm, a, b, d, l, f, kt);
        }
        for lk in &self.links {
            let (a, b) = (lk.a as usize, lk.b as usize);
            let d = x[b] - x[a];
            let l = d.norm();
            axial(&mut asm, a, b, d, l, lk.ka * (l - lk.rest), lk.ka);
        }
        for bd in &self.bends {
            let ids = [bd.a as usize, bd.i as usize, bd.b as usize];
            if asm.jac.is_some() {
                let (f, k) = kernels::bending(x[ids[0]], x[ids[1]], x[ids[2]], bd.kb, bd.phi0);
                let d = [self.dof[ids[0]], self.dof[ids[1]], self.dof[ids[2]]];
                for n in 0..3 {
                    asm.force(ids[n], f[n]);
                    for m in 0..3 {
                        asm.block_dof(d[n], d[m], &k[n][m]);
                    }
                }
            } else {
                let f = kernels::bending_force(x[ids[0]], x[ids[1]], x[ids[2]], bd.kb, bd.phi0);
                for n in 0..3 {
                    asm.force(ids[n], f[n]);
                }
            }
        }
        if dp != 0.0 {
            let rot = Matrix2::new(0.0, -1.0, 1.0, 0.0);
            for lk in &self.links {
                let (a, b) = (lk.a as usize, lk.b as usize);
                let q = 0.5 * dp * self.width_mm * lk.normal_sign;
                let f = rot * (x[b] - x[a]) * q;
                asm.force(a, f);
                asm.force(b, f);
                if asm.jac.is_some() {
                    let kq = rot * q;
                    let mkq = -kq;
                    let (da, db) = (self.dof[a], self.dof[b]);
                    for dn in [da, db] {
                        asm.block_dof(dn, db, &kq);
                        asm.block_dof(dn, da, &mkq);
                    }
                }
            }
        }
        if let Some(c) = &self.contact {
            let reach = c.gap * (1.0 + 1e-9);
            let mut clearance = c.gap;
            let mut pair = [u32::MAX; 3];
            for side in 0..2 {
                let nodes = &c.chains[side];
                let other = &c.chains[1 - side];
                // Broad phase: a node farther than the gap from a link's
                // bounding box cannot touch it; the boxes of the other
                // chain's links, and the box of them all, once per side.
                ws.boxes.clear();
                let mut all = [Real::INFINITY, Real::INFINITY, Real::NEG_INFINITY, Real::NEG_INFINITY];
                for w in other.windows(2) {
                    let (xa, xb) = (x[w[0] as usize], x[w[1] as usize]);
                    let bx = [
                        xa.x.min(xb.x) - reach,
                        xa.y.min(xb.y) - reach,
                        xa.x.max(xb.x) + reach,
                        xa.y.max(xb.y) + reach,
                    ];
                    all = [all[0].min(bx[0]), all[1].min(bx[1]), all[2].max(bx[2]), all[3].max(bx[3])];
                    ws.boxes.push(bx);
                }
                for &p in &nodes[1..] {
                    let p = p as usize;
                    let xp = x[p];
                    if xp.x < all[0] || xp.y < all[1] || xp.x > all[2] || xp.y > all[3] {
                        continue;
                    }
                    for (w, bx) in other.windows(2).zip(&ws.boxes) {
                        if xp.x < bx[0] || xp.y < bx[1] || xp.x > bx[2] || xp.y > bx[3] {
                            continue;
                        }
                        let (a, b) = (w[0] as usize, w[1] as usize);
                        let (xa, xb) = (x[a], x[b]);
                        let Some((f, k)) = kernels::contact(xp, xa, xb, c.gap, c.kc, asm.jac.is_some()) else {
                            // Out of contact, or exactly on the link (d = 0,
                            // no normal): the latter leaves no clearance.
                            if super::results::point_segment_distance(xp, xa, xb) == 0.0 {
                                clearance = 0.0;
                                pair = [u32::MAX; 3];
                            }
                            continue;
                        };
                        // |f_p| = k_c (g - d).
                        let d = c.gap - f[0].norm() / c.kc;
                        if d < clearance {
                            clearance = d;
                            pair = [p as u32, a as u32, b as u32];
                        }
                        let ids = [p, a, b];
                        for n in 0..3 {
                            asm.force(ids[n], f[n]);
                            if asm.jac.is_some() {
                                for m in 0..3 {
                                    asm.block(ids[n], ids[m], &k[n][m]);
                                }
                            }
                        }
                    }
                }
            }
            ws.clearance = clearance;
            ws.clear_pair = pair;
        } else {
            ws.clearance = Real::INFINITY;
        }
        if let (Some(lf), Some(scratch)) = (self.iga.as_deref(), ws.iga.as_mut()) {
            lf.assemble(x, dp, &mut asm, scratch, jacobian && ws_early);
        }
        if jacobian {
            ws.prof.finish();
        }
        max_node_norm(&ws.r)
    }
}

/// The free nodes in the order of their unknowns: the anterior leaflet
/// from hinge to free edge, then the posterior from free edge to hinge, so
/// that the two free edges (the contact zone) are neighbours, and each
/// chordae inner node next to the leaflet nodes it holds (at the mean rank
/// of its neighbours, inner neighbours ranked first). Links and bending
/// then couple unknowns at most two nodes apart and the Newton matrix is a
/// narrow band with a few couplings across it ([`super::lu`] skips the
/// zeros outside it).
fn band_order(free: &[bool], leaflet_nodes: &[Vec<u32>; 2], segments: &[ChordSeg]) -> Vec<u32> {
    let mut key = vec![Real::NAN; free.len()];
    let n_al = leaflet_nodes[0].len();
    for (k, &g) in leaflet_nodes[0].iter().enumerate() {
        key[g as usize] = k as Real;
    }
    let n_pl = leaflet_nodes[1].len();
    for (k, &g) in leaflet_nodes[1].iter().enumerate() {
        key[g as usize] = (n_al + n_pl - k) as Real;
    }
    order_by_keys(free, key, segments)
}

/// The free nodes sorted by `key` (the rank of each leaflet node along
/// the chains, NaN elsewhere), after ranking the chordae's inner nodes
/// (see [`band_order`]).
fn order_by_keys(free: &[bool], mut key: Vec<Real>, segments: &[ChordSeg]) -> Vec<u32> {
    // Inner nodes: the mean key of their ranked neighbours, repeated until
    // nothing changes (a tree of inner nodes ranks from its leaflet ends).
    for _ in 0..free.len() {
        let mut changed = false;
        for g in 0..free.len() {
            if !free[g] || !key[g].is_nan() {
                continue;
            }
            let (mut sum, mut cnt) = (0.0, 0);
            for s in segments {
                let other = if s.a as usize == g {
                    s.b
                } else if s.b as usize == g {
                    s.a
                } else {
                    continue;
                };
                let kv = key[other as usize];
                if !kv.is_nan() {
                    sum += kv;
                    cnt += 1;
                }
            }
            if cnt > 0 {
                key[g] = sum / cnt as Real + 0.5;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let mut order: Vec<u32> = (0..free.len()).filter(|&g| free[g]).map(|g| g as u32).collect();
    let rank = |g: u32| {
        let k = key[g as usize];
        if k.is_nan() { Real::INFINITY } else { k }
    };
    order.sort_by(|&a, &b| rank(a).total_cmp(&rank(b)).then(a.cmp(&b)));
    order
}

/// Largest Euclidean norm of a 2-block of `r`.
pub fn max_node_norm(r: &DVector<Real>) -> Real {
    let mut m: Real = 0.0;
    for k in 0..r.len() / 2 {
        let v = (r[2 * k] * r[2 * k] + r[2 * k + 1] * r[2 * k + 1]).sqrt();
        if v > m || v.is_nan() {
            m = if v.is_nan() { Real::NAN } else { v };
            if v.is_nan() {
                return m;
            }
        }
    }
    m
}

/// The assembly of residual and Jacobian by node (2 x 2 blocks), for the
/// network's elements and the isogeometric leaflets.
pub(super) struct Asm<'a> {
    dof: &'a [u32],
    r: &'a mut [Real],
    /// Column-major n x n, and the bounds of its non-zeros.
    jac: Option<(&'a mut [Real], &'a mut super::lu::Profile)>,
    n: usize,
    /// The isogeometric leaflets, whose derived nodes (interior stations)
    /// pass their forces and blocks on to their control points.
    iga: Option<&'a IgaLeaflets>,
}

impl Asm<'_> {
    /// Whether the Jacobian is being assembled.
    #[inline]
    pub(super) fn has_jacobian(&self) -> bool {
        self.jac.is_some()
    }

    /// Adds the force `f` on node `n` (a derived node: R_i f on each of
    /// its control points).
    #[inline(always)]
    pub(super) fn force(&mut self, n: usize, f: Vec2) {
        if let Some(iga) = self.iga
            && let Some(d) = iga.derived_node(n)
        {
            for &(m, w) in &d.masters {
                self.force_node(m as usize, f * w);
            }
            return;
        }
        self.force_node(n, f);
    }

    /// Adds the force `f` on a node that is not derived (a control point).
    #[inline]
    pub(super) fn force_ctrl(&mut self, n: u32, f: Vec2) {
        self.force_node(n as usize, f);
    }

    /// Adds the blocks of an element coupling the nodes `nodes` (none of
    /// them derived): block (i, j) = `k(i, j)` = d(force on nodes[i]) /
    /// d(x of nodes[j]). The same sums, in the same order, as
    /// adding each block by itself, with the dof lookups and the
    /// profile updated once per node instead of once per block.
    #[inline]
    pub(super) fn element_ctrl(&mut self, nodes: &[u32], k: impl Fn(usize, usize) -> [Real; 4]) {
        let Some((jac, prof)) = self.jac.as_mut() else { return };
        let ld = self.n;
        let mut d = [FIXED; 4 * crate::case::IGA_MAX_DEGREE + 4];
        let d = &mut d[..nodes.len()];
        let mut dmax = 0;
        let mut any = false;
        for (di, &g) in d.iter_mut().zip(nodes) {
            *di = self.dof[g as usize];
            if *di != FIXED {
                dmax = dmax.max(*di);
                any = true;
            }
        }
        if !any {
            return;
        }
        // Every pair of the element's free nodes is a block: the profile's
        // bounds are the largest of them.
        for &di in d.iter().filter(|&&di| di != FIXED) {
            prof.block(di, dmax);
            prof.block(dmax, di);
        }
        for (i, &dn) in d.iter().enumerate() {
            if dn == FIXED {
                continue;
            }
            for (j, &dm) in d.iter().enumerate() {
                if dm == FIXED {
                    continue;
                }
                let m = k(i, j);
                let col0 = 2 * dm as usize * ld + 2 * dn as usize;
                let c = &mut jac[col0..col0 + ld + 2];
                c[0] += m[0];
                c[1] += m[1];
                c[ld] += m[2];
                c[ld + 1] += m[3];
            }
        }
    }

    #[inline(always)]
    fn force_node(&mut self, n: usize, f: Vec2) {
        let d = self.dof[n];
        if d != FIXED {
            let i = 2 * d as usize;
            self.r[i] += f.x;
            self.r[i + 1] += f.y;
        }
    }

    /// Adds d(force on n)/d(x_m); a derived n or m expands to its control
    /// points (R_i R_j k, or R_i k).
    #[inline]
    pub(super) fn block(&mut self, n: usize, m: usize, k: &Matrix2<Real>) {
        if let Some(iga) = self.iga {
            let (a, b) = (iga.derived_node(n), iga.derived_node(m));
            if a.is_some() || b.is_some() {
                let (one_n, one_m) = ([(n as u32, 1.0)], [(m as u32, 1.0)]);
                let ma = a.map_or(&one_n[..], |d| &d.masters[..]);
                let mb = b.map_or(&one_m[..], |d| &d.masters[..]);
                for &(i, wi) in ma {
                    for &(j, wj) in mb {
                        let (di, dj) = (self.dof[i as usize], self.dof[j as usize]);
                        self.block_dof(di, dj, &(k * (wi * wj)));
                    }
                }
                return;
            }
        }
        let (dn, dm) = (self.dof[n], self.dof[m]);
        self.block_dof(dn, dm, k);
    }

    /// [`Asm::block`] by block row and column (either may be [`FIXED`]).
    #[inline(always)]
    fn block_dof(&mut self, dn: u32, dm: u32, k: &Matrix2<Real>) {
        if dn == FIXED || dm == FIXED {
            return;
        }
        let ld = self.n;
        if let Some((j, prof)) = self.jac.as_mut() {
            prof.block(dn, dm);
            let col0 = 2 * dm as usize * ld + 2 * dn as usize;
            let c = &mut j[col0..col0 + ld + 2];
            c[0] += k[(0, 0)];
            c[1] += k[(1, 0)];
            c[ld] += k[(0, 1)];
            c[ld + 1] += k[(1, 1)];
        }
    }

    /// The four blocks of a two-node element whose forces are (f, -f) with
    /// d f / d x_b = k (an axial member): d f_a/d x_a = -k, and so on.
    #[inline(always)]
    fn pair(&mut self, a: usize, b: usize, k: &Matrix2<Real>) {
        if let Some(iga) = self.iga
            && (iga.derived_node(a).is_some() || iga.derived_node(b).is_some())
        {
            // The four blocks expanded to the control points at once:
            // (i, j) = ±k R_i R_j, + across the member, - within an end.
            const W: usize = 2 * (crate::case::IGA_MAX_DEGREE + 1);
            let (mut nodes, mut wts, mut end) = ([0u32; W], [0.0; W], [false; W]);
            let mut m = 0;
            for (g, is_b) in [(a, false), (b, true)] {
                let one = [(g as u32, 1.0)];
                let masters = iga.derived_node(g).map_or(&one[..], |d| &d.masters[..]);
                for &(c, w) in masters {
                    (nodes[m], wts[m], end[m]) = (c, w, is_b);
                    m += 1;
                }
            }
            self.element_ctrl(&nodes[..m], |i, j| {
                let v = k * (wts[i] * wts[j]);
                let s = if end[i] == end[j] { -1.0 } else { 1.0 };
                [s * v[(0, 0)], s * v[(1, 0)], s * v[(0, 1)], s * v[(1, 1)]]
            });
            return;
        }
        let (da, db) = (self.dof[a], self.dof[b]);
        let mk = -k;
        self.block_dof(da, db, k);
        self.block_dof(da, da, &mk);
        self.block_dof(db, da, k);
        self.block_dof(db, db, &mk);
    }
}

/// An axial member a-b with tension `f` and tangent `k` = dF/dl.
#[inline(always)]
fn axial(asm: &mut Asm, a: usize, b: usize, d: Vec2, l: Real, f: Real, k: Real) {
    let u = d / l;
    let fu = u * f;
    asm.force(a, fu);
    asm.force(b, -fu);
    if asm.jac.is_some() {
        let kk = kernels::axial_stiffness(u, l, f, k);
        asm.pair(a, b, &kk);
    }
}
