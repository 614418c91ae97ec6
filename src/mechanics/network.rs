//! The network of one case: its nodes (leaflet stations, papillary tips,
//! chorda inner nodes), which of them are unknown, the chorda segments
//! ([`super::chorda`]) and the leaflet model ([`super::leaflets`]); one
//! assembly of the residual (the net force on every free node) and its
//! analytic Jacobian for both simulation modes.
//!
//! The residual of a free node is the sum of the forces acting on it; the
//! equilibrium is `r = 0` (eq. 3.12 for chordae inner nodes; the quasi-static
//! balance of the leaflet nodes in the mechanical mode).

use super::assembly::{Asm, axial};
use super::leaflets::{self, Leaflets, Scaffold};
use crate::case::{Case, ChordaKind, PointRef, Side};
use crate::tissue::SegmentLaw;
use crate::tissue::five_element;
use crate::{Real, Vec2};

pub use super::assembly::{FIXED, max_node_norm};
pub use super::chorda::{ChordSeg, ChordaInfo, Fade, ViscoStep, visco_params};
pub use super::mode::Mode;
pub use super::workspace::Workspace;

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
    /// The leaflet model (the link chain, the isogeometric rods; the
    /// prescribed chain in the kinematic mode).
    pub leaflets: Box<dyn Leaflets>,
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

impl Workspace {
    /// A workspace sized for `net`.
    pub fn new(net: &Network) -> Self {
        Self::sized(2 * net.free_nodes.len(), &net.ref_pos, net.leaflets.new_scratch())
    }

    /// Resizes after the network gained or lost free nodes or nodes.
    pub fn fit(&mut self, net: &Network) {
        let n = 2 * net.free_nodes.len();
        if self.r.len() != n || !net.leaflets.owns(&*self.leaflet) {
            *self = Self::new(net);
        }
        if self.trial.len() != net.ref_pos.len() {
            self.trial = net.ref_pos.clone();
        }
        if self.saved.len() != net.ref_pos.len() {
            self.saved = net.ref_pos.clone();
        }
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
        let leaflets = leaflets::build(
            mode,
            Scaffold {
                case,
                leaflet_nodes: &leaflet_nodes,
                names: &mut names,
                ref_pos: &mut ref_pos,
                free: &mut free,
                segments: &mut segments,
            },
        );
        let free_nodes = order_by_keys(&free, leaflets.band_keys(names.len()), &segments);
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
            width_mm: width,
            leaflet_nodes,
            papillary_nodes,
            thickness_mm: [case.leaflet(Side::AL).thickness_mm, case.leaflet(Side::PL).thickness_mm],
            visco: None,
            fade: None,
            leaflets,
        }
    }

    /// Writes the positions of the derived nodes (the interior stations of
    /// isogeometric leaflets, combinations of control points) from the
    /// others: call after changing free or prescribed positions by hand.
    #[inline]
    pub fn sync(&self, x: &mut [Vec2]) {
        if let Some(d) = self.leaflets.derived() {
            d.sync(x);
        }
    }

    /// Whether node `g` is derived (an interior station of an isogeometric
    /// leaflet): neither free nor prescribable.
    pub fn is_derived(&self, g: u32) -> bool {
        self.leaflets.derived().is_some_and(|d| d.get(g as usize).is_some())
    }

    /// The nodes that carry a leaflet's unknowns, hinge first: its nodes for
    /// the link chain, its control points for an isogeometric leaflet.
    pub fn leaflet_chain(&self, side: usize) -> &[u32] {
        self.leaflets.chain(side)
    }

    /// The contact gap g, mm (`None` without contact).
    pub fn contact_gap(&self) -> Option<Real> {
        self.leaflets.contact_gap()
    }

    /// The line search's contact cut ([`Leaflets::contact_entry_cut`]) for
    /// the last assembly into `ws`, at a trial point of a step from `x`.
    pub fn contact_entry_cut(&self, x: &[Vec2], ws: &Workspace) -> Option<Real> {
        self.leaflets.contact_entry_cut(x, &*ws.leaflet)
    }

    /// Changes the contact gap in place (the continuation that separates
    /// leaflets overlapping at rest).
    pub fn set_contact_gap(&mut self, gap: Real) {
        self.leaflets.set_contact_gap(gap);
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
        self.free_nodes = order_by_keys(&free, self.leaflets.band_keys(self.names.len()), &self.segments);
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

    /// Updates the leaflet model's constraint multipliers held in `x`
    /// ([`Leaflets::update_multipliers`]) and adds the change of the forces
    /// to the residual `ws.r` of the last assembly at `x`, which is then the
    /// residual at `x` with the new multipliers. Returns the largest change
    /// of a force and the largest force imbalance after the update, N (the
    /// latter only when a force changed: 0 otherwise).
    pub fn update_multipliers(&self, x: &mut [Vec2], ws: &mut Workspace) -> (Real, Real) {
        let r = ws.r.as_mut_slice();
        let dof = &self.dof;
        let moved = self.leaflets.update_multipliers(x, &mut |g, f| {
            let d = dof[g as usize];
            if d != FIXED {
                r[2 * d as usize] += f.x;
                r[2 * d as usize + 1] += f.y;
            }
        });
        if moved > 0.0 { (moved, max_node_norm(&ws.r)) } else { (0.0, 0.0) }
    }

    /// Assembles the residual at positions `x` and pressure `dp` (N/mm²)
    /// into `ws.r`, and the Jacobian into `ws.jac` when `jacobian`. Returns
    /// the largest force imbalance at a free node, N.
    pub fn assemble(&self, x: &[Vec2], dp: Real, jacobian: bool, ws: &mut Workspace) -> Real {
        let ws_band = ws.slack_band;
        let ws_early = ws.early_contact;
        let (r, jac, scratch) = ws.begin_assembly(jacobian);
        let mut asm = Asm::new(&self.dof, r, jac, self.leaflets.derived());
        for (k, s) in self.segments.iter().enumerate() {
            if !s.active {
                continue;
            }
            let (a, b) = (s.a as usize, s.b as usize);
            if self.dof[a] == FIXED && self.dof[b] == FIXED && !asm.is_derived(a) && !asm.is_derived(b) {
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
        let clearance = self.leaflets.assemble(x, dp, &mut asm, scratch, jacobian && ws_early);
        ws.end_assembly(jacobian, clearance);
        max_node_norm(&ws.r)
    }
}

/// The free nodes sorted by `key` (the rank of each leaflet node along
/// the band, [`Leaflets::band_keys`]: for the link chain the anterior
/// leaflet from hinge to free edge, then the posterior from free edge to
/// hinge, so that the two free edges, the contact zone, are neighbours),
/// after ranking the chordae's inner nodes next to the leaflet nodes they
/// hold (at the mean rank of their neighbours, inner neighbours ranked
/// first). Links and bending then couple unknowns at most two nodes apart
/// and the Newton matrix is a narrow band with a few couplings across it
/// ([`super::lu`] skips the zeros outside it).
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
