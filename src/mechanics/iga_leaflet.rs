//! The isogeometric leaflets of the mechanical network (issue 13,
//! `leaflet.model = "iga"`, docs/iga.md): each leaflet is a geometrically
//! exact planar Kirchhoff rod ([`crate::iga::rod`]) on a NURBS curve, coupled
//! to the chordae and to the other leaflet in the one network assembly.
//!
//! **Unknowns.** The rod's control points. The first is the annulus hinge
//! (the node `AL:0`, prescribed), the last the free edge (the node
//! `AL:links`, free); the interior ones are extra nodes named `AL:P1` …
//! (internal: they are not points of the slice and are not reported as
//! points). The free edge needs no condition (zero force and moment, the
//! natural boundary condition).
//!
//! **Stations.** `AL:k` is the point x(ξ_k) of the curve at ξ_k = k/links,
//! the fraction k/links of the fitted leaflet's arc length (the reference
//! curve is parameterised by it, [`crate::geometry::leaflet::iga_reference`]):
//! the k-th of `links + 1` points equally spaced in arc length, so every
//! chorda, plan and node name of a case keeps its meaning. An interior
//! station is a *derived* node: its position is Σ R_i(ξ_k) q_i, and a
//! force F on it acts on the control points as R_i(ξ_k) F (the
//! work-conjugate distribution); its Jacobian blocks are R_i R_j ∂F/∂x
//! between control points and R_i ∂F/∂x_b against another node. Chordae
//! keep ending on node indices: the network assembly expands them.
//!
//! **Loads.** Stretching and bending (EA = E t w, EI = E w t³/12, as the
//! link chain), the follower pressure dp w per unit current length along
//! the atrial normal (model.md's sign), chordae at the stations, and
//! curve-to-curve penalty contact ([`super::curve_contact`]) at the rods'
//! Gauss points: both leaflets' points against the other curve, as the
//! link chain tests both leaflets' nodes against the other's links, with
//! the gap g = (t_AL + t_PL)/2 and the penalty per unit length
//! k_c' = 10 min over the leaflets of E t w / ℓ², ℓ = the leaflet's length
//! / links: the link chain's k_c = 10 min k_a spread over one link length,
//! independent of the mesh so that refinement converges to one problem.

use super::curve_contact::{self, Closest, CurveState, PairScratch, PolyCurve};
use crate::case::{Case, IgaMesh, Side};
use crate::iga::CurveBasis;
use crate::iga::rod::{Rod, RodOptions, RodSection};
use crate::{Real, Vec2};
use std::sync::Arc;

/// Sentinel of a node that is not derived.
const NOT_DERIVED: u32 = u32::MAX;

/// A node whose position is a fixed combination of control points: an
/// interior station x(ξ_k) = Σ R_i(ξ_k) q_i.
#[derive(Clone, Debug)]
pub struct Derived {
    /// The node.
    pub node: u32,
    /// (control point node, R_i(ξ_k)).
    pub masters: Vec<(u32, Real)>,
}

/// Basis values of one leaflet at a fixed list of parameters.
#[derive(Clone, Debug, Default)]
struct Table {
    /// Width p + 1.
    w: usize,
    u: Vec<Real>,
    /// Reference arc length per point (Gauss weight × |X'|), mm.
    ds0: Vec<Real>,
    first: Vec<usize>,
    /// R then R' of each point, 2 w values.
    r: Vec<Real>,
    /// For the Gauss points: the first point of each element, and the
    /// number of points at the end (empty for other tables).
    starts: Vec<usize>,
}

impl Table {
    fn new(rod: &Rod, pts: impl Iterator<Item = (Real, Real)>) -> Self {
        let mut cb = rod.basis_buffer();
        let w = rod.degree() + 1;
        let mut t = Table { w, ..Default::default() };
        for (u, wt) in pts {
            rod.basis_at(u, &mut cb);
            let speed = rod.tangent(rod.reference(), &cb).norm();
            t.u.push(u);
            t.ds0.push(wt * speed);
            t.first.push(cb.first);
            t.r.extend_from_slice(&cb.ders[..w]);
            t.r.extend_from_slice(&cb.ders[w..2 * w]);
        }
        t
    }

    fn len(&self) -> usize {
        self.u.len()
    }

    fn r(&self, k: usize) -> &[Real] {
        &self.r[2 * self.w * k..2 * self.w * k + self.w]
    }

    fn dr(&self, k: usize) -> &[Real] {
        &self.r[2 * self.w * k + self.w..2 * self.w * (k + 1)]
    }

    fn point(&self, k: usize, q: &[Vec2]) -> Vec2 {
        let f = self.first[k];
        self.r(k).iter().enumerate().map(|(j, &v)| q[f + j] * v).sum()
    }

    fn tangent(&self, k: usize, q: &[Vec2]) -> Vec2 {
        let f = self.first[k];
        self.dr(k).iter().enumerate().map(|(j, &v)| q[f + j] * v).sum()
    }
}

/// Contact settings of the curves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveContactSettings {
    /// Gap g = (t_AL + t_PL)/2, mm.
    pub gap: Real,
    /// Penalty per unit length k_c', N/mm².
    pub kc_per_mm: Real,
}

/// The two isogeometric leaflets of a network.
#[derive(Clone, Debug)]
pub struct IgaLeaflets {
    /// The mesh of the case.
    pub mesh: IgaMesh,
    /// The rods, AL then PL: reference curve and section.
    pub rods: Arc<[Rod; 2]>,
    /// Global node of each control point, hinge first, free edge last.
    pub ctrl: [Vec<u32>; 2],
    /// Parameter ξ_k = k/links of each station `AL:k`.
    pub stations: [Vec<Real>; 2],
    /// +1 / -1: the atrial normal is the tangent turned counter-clockwise /
    /// clockwise (model.md, "Pressure").
    pub normal_sign: [Real; 2],
    /// Slice width w, mm.
    pub width_mm: Real,
    /// The interior stations.
    pub derived: Arc<Vec<Derived>>,
    /// Per global node: its index in `derived`, or NOT_DERIVED.
    derived_of: Arc<Vec<u32>>,
    /// Contact of the curves.
    pub contact: CurveContactSettings,
    /// A factor on both rods' EA and EI (1 as built): a sampled leaflet
    /// modulus factor (Monte Carlo).
    pub modulus_scale: Real,
    /// Turning angle of the station polyline at each interior station in
    /// the reference geometry (the folded-joint test of a flail leaflet).
    pub station_phi0: [Vec<Real>; 2],
    /// Gauss points of each rod (contact slaves, pressure work).
    quad: Arc<[Table; 2]>,
    /// Points along each curve for crossing tests, element ends included.
    samples: Arc<[Table; 2]>,
    /// The elements of each rod in power form (projections).
    poly: Arc<[PolyCurve; 2]>,
}

/// Sample points per element of the crossing tests.
const CROSS_SAMPLES: usize = 4;

/// Scratch of the isogeometric assembly, sized once per network.
#[derive(Clone, Debug)]
pub struct IgaScratch {
    q: [Vec<Vec2>; 2],
    er: Vec<Real>,
    ek: Vec<Real>,
    states: [CurveState; 2],
    pair: Box<PairScratch>,
    nodes: Vec<u32>,
    /// The other curve's elements near the element whose Gauss points are
    /// being tested ([`curve_contact::elements_near_box`]).
    near: Vec<usize>,
    /// The Gauss point deepest in the other curve at the last assembly:
    /// (leaflet, index among its Gauss points, distance d < gap), for the
    /// line search's contact cut ([`IgaLeaflets::gauss_point_distance`]).
    pub(super) deepest: Option<(usize, usize, Real)>,
}

impl IgaScratch {
    /// Scratch for `iga`.
    pub fn new(iga: &IgaLeaflets) -> Self {
        let w = iga.rods[0].degree() + 1;
        let n = 2 * w;
        Self {
            q: [iga.rods[0].reference().to_vec(), iga.rods[1].reference().to_vec()],
            er: vec![0.0; n],
            ek: vec![0.0; n * n],
            states: [CurveState::default(), CurveState::default()],
            pair: Box::default(),
            nodes: vec![0; n],
            near: Vec::new(),
            deepest: None,
        }
    }
}

/// What [`IgaLeaflets::build`] adds to a network under construction.
pub struct IgaNodes {
    /// Names of the interior control points, in node order after `first`.
    pub names: Vec<String>,
    /// Their reference positions.
    pub pos: Vec<Vec2>,
    /// Reference positions of every station (AL, PL), hinge first.
    pub station_pos: [Vec<Vec2>; 2],
}

impl IgaLeaflets {
    /// The leaflets of `case` with `mesh`, their stations being the nodes
    /// `leaflet_nodes` and their interior control points the nodes from
    /// `first` on (returned in [`IgaNodes`] for the caller to append).
    pub fn build(case: &Case, mesh: IgaMesh, leaflet_nodes: &[Vec<u32>; 2], first: u32) -> (Self, IgaNodes) {
        let width = case.slice.width_mm;
        let hinge_x = [case.leaflet(Side::AL).points_mm[0].x, case.leaflet(Side::PL).points_mm[0].x];
        let mut rods = Vec::new();
        let mut ctrl: [Vec<u32>; 2] = [Vec::new(), Vec::new()];
        let mut stations: [Vec<Real>; 2] = [Vec::new(), Vec::new()];
        let mut names = Vec::new();
        let mut pos = Vec::new();
        let mut station_pos: [Vec<Vec2>; 2] = [Vec::new(), Vec::new()];
        let mut derived = Vec::new();
        let mut next = first;
        let mut kc: Real = Real::INFINITY;
        for side in Side::BOTH {
            let l = case.leaflet(side);
            let i = side as usize;
            // Validation built the same curve (it cannot fail here).
            let curve = crate::geometry::leaflet::iga_reference(&l.points_mm, mesh.degree, mesh.elements[i])
                .expect("validated isogeometric leaflet");
            let section = RodSection::leaflet(l.modulus_mpa, l.thickness_mm, width);
            let rod = Rod::new(curve, section, RodOptions::default()).expect("validated isogeometric leaflet");
            let n = rod.n_ctrl();
            let ids = &leaflet_nodes[i];
            ctrl[i].push(ids[0]);
            for k in 1..n - 1 {
                ctrl[i].push(next);
                next += 1;
                names.push(format!("{}:P{k}", side.as_str()));
                pos.push(rod.reference()[k]);
            }
            ctrl[i].push(ids[l.links]);
            let mut cb = rod.basis_buffer();
            for k in 0..=l.links {
                let u = k as Real / l.links as Real;
                stations[i].push(u);
                rod.basis_at(u, &mut cb);
                station_pos[i].push(rod.point(rod.reference(), &cb));
                if k > 0 && k < l.links {
                    let masters = cb.row(0).iter().enumerate().map(|(j, &w)| (ctrl[i][cb.first + j], w)).collect();
                    derived.push(Derived { node: ids[k], masters });
                }
            }
            station_pos[i][0] = rod.reference()[0];
            station_pos[i][l.links] = rod.reference()[n - 1];
            let length = crate::iga::arclength::ArcLength::new(rod.curve(), 4).total();
            let ell = length / l.links as Real;
            kc = kc.min(10.0 * section.ea / (ell * ell));
            rods.push(rod);
        }
        let [r0, r1]: [Rod; 2] = rods.try_into().expect("two rods");
        let rods = [r0, r1];
        let quad = [0, 1].map(|i| {
            let rod = &rods[i];
            let mut starts = vec![0];
            let mut pts: Vec<(Real, Real)> = Vec::new();
            for e in 0..rod.n_elements() {
                pts.extend(rod.element_quadrature(e));
                starts.push(pts.len());
            }
            Table { starts, ..Table::new(rod, pts.into_iter()) }
        });
        let samples = [0, 1].map(|i| {
            let rod = &rods[i];
            let mut pts = vec![(0.0, 0.0)];
            for e in 0..rod.n_elements() {
                let (lo, hi, _) = rod.element_span(e);
                for k in 1..=CROSS_SAMPLES {
                    pts.push((lo + (hi - lo) * k as Real / CROSS_SAMPLES as Real, 0.0));
                }
            }
            Table::new(rod, pts.into_iter())
        });
        let station_phi0 = [0, 1].map(|i| polyline_turns(&station_pos[i]));
        let poly = [PolyCurve::new(&rods[0]), PolyCurve::new(&rods[1])];
        let n_nodes = next as usize;
        let mut derived_of = vec![NOT_DERIVED; n_nodes];
        for (k, d) in derived.iter().enumerate() {
            derived_of[d.node as usize] = k as u32;
        }
        let gap = 0.5 * (case.leaflet(Side::AL).thickness_mm + case.leaflet(Side::PL).thickness_mm);
        let me = IgaLeaflets {
            mesh,
            rods: Arc::new(rods),
            ctrl,
            stations,
            normal_sign: [
                super::network::atrial_normal_sign(hinge_x, Side::AL),
                super::network::atrial_normal_sign(hinge_x, Side::PL),
            ],
            width_mm: width,
            derived: Arc::new(derived),
            derived_of: Arc::new(derived_of),
            contact: CurveContactSettings { gap, kc_per_mm: kc },
            modulus_scale: 1.0,
            station_phi0,
            quad: Arc::new(quad),
            samples: Arc::new(samples),
            poly: Arc::new(poly),
        };
        (me, IgaNodes { names, pos, station_pos })
    }

    /// The derived node record of node `g`, if it is one.
    #[inline]
    pub fn derived_node(&self, g: usize) -> Option<&Derived> {
        match self.derived_of.get(g) {
            Some(&k) if k != NOT_DERIVED => Some(&self.derived[k as usize]),
            _ => None,
        }
    }

    /// Whether node `g` is an interior control point (not a point of the
    /// slice: not reported among the points).
    pub fn is_interior_ctrl(&self, g: u32) -> bool {
        self.ctrl.iter().any(|c| c.len() > 2 && c[1..c.len() - 1].contains(&g))
    }

    /// Writes the position of every derived node from its control points.
    pub fn sync(&self, x: &mut [Vec2]) {
        for d in self.derived.iter() {
            let mut p = Vec2::zeros();
            for &(m, w) in &d.masters {
                p += x[m as usize] * w;
            }
            x[d.node as usize] = p;
        }
    }

    /// Band keys of the control points (AL from the hinge, PL from its free
    /// edge back to its hinge, as the link chain numbers its nodes) and of
    /// the stations (the weighted mean of their control points' keys), NaN
    /// elsewhere.
    pub fn band_keys(&self, n_nodes: usize) -> Vec<Real> {
        let mut key = vec![Real::NAN; n_nodes];
        let (na, np) = (self.ctrl[0].len(), self.ctrl[1].len());
        for (k, &g) in self.ctrl[0].iter().enumerate() {
            key[g as usize] = k as Real;
        }
        for (k, &g) in self.ctrl[1].iter().enumerate() {
            key[g as usize] = (na + np - k) as Real;
        }
        for d in self.derived.iter() {
            key[d.node as usize] = d.masters.iter().map(|&(m, w)| key[m as usize] * w).sum();
        }
        key
    }

    fn gather(&self, x: &[Vec2], s: &mut IgaScratch) {
        for side in 0..2 {
            for (k, &g) in self.ctrl[side].iter().enumerate() {
                s.q[side][k] = x[g as usize];
            }
        }
    }

    /// Adds the rods (stretching, bending, follower pressure `dp` N/mm²)
    /// and the contact of the curves to the assembly; with `early` the
    /// contact's matrix leaves out the rotation of the normal (the first
    /// Newton iterations' matrix, [`curve_contact::pair`]).
    pub(super) fn assemble(
        &self,
        x: &[Vec2],
        dp: Real,
        asm: &mut super::network::Asm,
        s: &mut IgaScratch,
        early: bool,
    ) {
        self.gather(x, s);
        let jac = asm.has_jacobian();
        for side in 0..2 {
            let rod = &self.rods[side];
            let follower = dp * self.width_mm * self.normal_sign[side];
            let w = rod.degree() + 1;
            let n = 2 * w;
            for e in 0..rod.n_elements() {
                rod.element_into_scaled(
                    e,
                    &s.q[side],
                    follower,
                    self.modulus_scale,
                    &mut s.er,
                    if jac { Some(&mut s.ek) } else { None },
                );
                let first = rod.element_ctrl(e).start;
                let nodes = &self.ctrl[side][first..first + w];
                for (i, &gi) in nodes.iter().enumerate() {
                    asm.force_ctrl(gi, Vec2::new(s.er[2 * i], s.er[2 * i + 1]));
                }
                if jac {
                    let k = &s.ek;
                    // Row-major 2w × 2w: block (i, j) column-major.
                    asm.element_ctrl(nodes, |i, j| {
                        let (r0, r1) = ((2 * i) * n + 2 * j, (2 * i + 1) * n + 2 * j);
                        [k[r0], k[r1], k[r0 + 1], k[r1 + 1]]
                    });
                }
            }
        }
        self.contact_assemble(asm, s, self.contact.gap, jac, !early);
    }

    /// The penalty contact of the curves at the Gauss points of each (the
    /// matrix with the normal's rotation when `rotation`).
    fn contact_assemble(
        &self,
        asm: &mut super::network::Asm,
        s: &mut IgaScratch,
        gap: Real,
        jac: bool,
        rotation: bool,
    ) {
        for side in 0..2 {
            s.states[side].update(&self.poly[side], &s.q[side]);
        }
        let reach = gap * (1.0 + 1e-9);
        s.deepest = None;
        for a in 0..2 {
            let b = 1 - a;
            // Element by element: its Gauss points lie in its box, so only
            // the other curve's elements near that box can hold their
            // closest points (none: the points are skipped).
            for (e, pts) in self.quad[a].starts.windows(2).enumerate() {
                let (lo, hi) = s.states[a].boxes[e];
                curve_contact::elements_near_box(&s.states[b], lo, hi, reach, &mut s.near);
                if !s.near.is_empty() {
                    for k in pts[0]..pts[1] {
                        self.contact_point(asm, s, a, k, gap, reach, jac, rotation);
                    }
                }
            }
        }
    }

    /// The contact of Gauss point `k` of leaflet `a` with the other curve
    /// (its elements `s.near` only), added to the assembly.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn contact_point(
        &self,
        asm: &mut super::network::Asm,
        s: &mut IgaScratch,
        a: usize,
        k: usize,
        gap: Real,
        reach: Real,
        jac: bool,
        rotation: bool,
    ) {
        let b = 1 - a;
        let tab = &self.quad[a];
        let wa = tab.w;
        let p = tab.point(k, &s.q[a]);
        let near = s.near.iter().copied();
        let Some(cl) = curve_contact::closest_point_among(&self.poly[b], &s.states[b], p, reach, near) else {
            return;
        };
        let kw = self.contact.kc_per_mm * tab.ds0[k];
        let m = curve_contact::pair(p, tab.r(k), &self.poly[b], &cl, gap, kw, jac, rotation, &mut s.pair);
        if m == 0 {
            return;
        }
        if s.deepest.is_none_or(|(_, _, d)| cl.d < d) {
            s.deepest = Some((a, k, cl.d));
        }
        let fa = tab.first[k];
        let fb = self.poly[b].elems[cl.element].2;
        for i in 0..wa {
            s.nodes[i] = self.ctrl[a][fa + i];
        }
        for j in 0..m - wa {
            s.nodes[wa + j] = self.ctrl[b][fb + j];
        }
        for i in 0..m {
            asm.force_ctrl(s.nodes[i], s.pair.force[i]);
        }
        if jac {
            let pj = &s.pair.jac;
            asm.element_ctrl(&s.nodes[..m], |i, j| {
                let b = &pj[i * m + j];
                [b[(0, 0)], b[(1, 0)], b[(0, 1)], b[(1, 1)]]
            });
        }
    }

    /// The smallest distance at `x` from a Gauss point of one leaflet to
    /// the other curve, mm (infinity when none is within `reach`).
    pub fn clearance(&self, x: &[Vec2], reach: Real) -> Real {
        self.clearance_until(x, reach, Real::NEG_INFINITY)
    }

    /// Whether a Gauss point of one leaflet is closer than `limit` to the
    /// other curve at `x` ([`IgaLeaflets::clearance`] below `limit`, the
    /// search stopped at the first such point).
    pub fn closer_than(&self, x: &[Vec2], limit: Real) -> bool {
        self.clearance_until(x, limit, limit) < limit
    }

    /// [`IgaLeaflets::clearance`], returning as soon as a distance below
    /// `stop` is found.
    fn clearance_until(&self, x: &[Vec2], reach: Real, stop: Real) -> Real {
        let q = [self.control_points(0, x), self.control_points(1, x)];
        let mut states = [CurveState::default(), CurveState::default()];
        for side in 0..2 {
            states[side].update(&self.poly[side], &q[side]);
        }
        let mut d = Real::INFINITY;
        let mut near = Vec::new();
        for a in 0..2 {
            let b = 1 - a;
            // Element by element, as in the assembly: only the other
            // curve's elements near an element's box can hold the closest
            // points of its Gauss points.
            for (e, pts) in self.quad[a].starts.windows(2).enumerate() {
                let (lo, hi) = states[a].boxes[e];
                curve_contact::elements_near_box(&states[b], lo, hi, reach, &mut near);
                if near.is_empty() {
                    continue;
                }
                for k in pts[0]..pts[1] {
                    let p = self.quad[a].point(k, &q[a]);
                    let cands = near.iter().copied();
                    if let Some(cl) = curve_contact::closest_point_among(&self.poly[b], &states[b], p, reach, cands) {
                        d = d.min(cl.d);
                        if d < stop {
                            return d;
                        }
                    }
                }
            }
        }
        d
    }

    /// The distance at `x` from Gauss point `k` of leaflet `a` to the
    /// other curve, mm (`None` when it is farther than `reach`). For the
    /// line search's contact cut, a few times per solve: it builds the
    /// other curve's state at `x` afresh.
    pub fn gauss_point_distance(&self, x: &[Vec2], a: usize, k: usize, reach: Real) -> Option<Real> {
        let b = 1 - a;
        let mut state = CurveState::default();
        state.update(&self.poly[b], &self.control_points(b, x));
        let p = self.quad[a].point(k, &self.control_points(a, x));
        curve_contact::closest_point(&self.poly[b], &state, p, reach).map(|c| c.d)
    }

    /// The control points of `side` at `x`.
    pub fn control_points(&self, side: usize, x: &[Vec2]) -> Vec<Vec2> {
        self.ctrl[side].iter().map(|&g| x[g as usize]).collect()
    }

    /// Points along each curve at `x` (element ends and
    /// `CROSS_SAMPLES` (4) per element): the polylines of the crossing tests.
    pub fn polylines(&self, x: &[Vec2]) -> [Vec<Vec2>; 2] {
        [0, 1].map(|side| {
            let q = self.control_points(side, x);
            (0..self.samples[side].len()).map(|k| self.samples[side].point(k, &q)).collect()
        })
    }

    /// [`IgaLeaflets::polylines`] into `out` (resized), without allocating
    /// once `out` has its size: the points straight from the control
    /// points' positions in `x`.
    pub fn polylines_into(&self, x: &[Vec2], out: &mut [Vec<Vec2>; 2]) {
        for side in 0..2 {
            let tab = &self.samples[side];
            let ctrl = &self.ctrl[side];
            let o = &mut out[side];
            o.resize(tab.len(), Vec2::zeros());
            for (k, p) in o.iter_mut().enumerate() {
                let f = tab.first[k];
                *p = tab.r(k).iter().zip(&ctrl[f..]).map(|(&v, &g)| x[g as usize] * v).sum();
            }
        }
    }

    /// The parameter of sample `k` of `side`'s crossing polyline.
    pub fn sample_u(&self, side: usize, k: usize) -> Real {
        self.samples[side].u[k]
    }

    /// The pressure forces on the control points at `x` (N): the follower
    /// load dp w per unit current length along the atrial normal,
    /// distributed by the basis (for the work of the pressure in a cycle).
    pub fn pressure_forces(&self, x: &[Vec2], dp: Real, out: &mut Vec<(u32, Vec2)>) {
        for side in 0..2 {
            let q = self.control_points(side, x);
            let tab = &self.quad[side];
            let rod = &self.rods[side];
            let follower = dp * self.width_mm * self.normal_sign[side];
            // Gauss weight per unit parameter: ds0 / |X'|.
            let mut cb = rod.basis_buffer();
            for k in 0..tab.len() {
                rod.basis_at(tab.u[k], &mut cb);
                let wdu = tab.ds0[k] / rod.tangent(rod.reference(), &cb).norm();
                let a = tab.tangent(k, &q);
                let f = Vec2::new(-a.y, a.x) * (follower * wdu);
                for (j, &r) in tab.r(k).iter().enumerate() {
                    out.push((self.ctrl[side][tab.first[k] + j], f * r));
                }
            }
        }
    }

    /// Coaptation length and prolapse measured on the curves at `x`
    /// (docs/iga.md): the length along the AL curve within 1.05 g of the
    /// PL curve, and the highest point of either curve between its first
    /// station and its free edge above the hinge line, toward the atrium.
    pub fn closure(&self, x: &[Vec2], factor: Real) -> (Real, Real) {
        let q = [self.control_points(0, x), self.control_points(1, x)];
        let coapt = self.coaptation(&q, factor * self.contact.gap);
        (coapt, self.prolapse(&q))
    }

    /// The distance from `p` to curve `side` (capped at `cap`) and its
    /// unit vector from the curve to `p`.
    fn distance(&self, side: usize, cs: &CurveState, p: Vec2, cap: Real) -> (Real, Vec2) {
        match curve_contact::closest_point(&self.poly[side], cs, p, cap) {
            Some(Closest { d, x, .. }) if d > 0.0 => (d, (p - x) / d),
            Some(_) => (0.0, Vec2::zeros()),
            None => (cap, Vec2::zeros()),
        }
    }

    /// Coaptation on the curves within `reach` (see [`IgaLeaflets::closure`]).
    ///
    /// The distance d(u) from x_AL(u) to the PL curve is sampled along AL
    /// at spacings below a quarter of `reach`, with its derivative
    /// d'(u) = n·x_AL'(u) (the closest point is stationary). Each sample
    /// interval's crossings of d = reach are located by bisection-Newton on
    /// the true distance: one where the samples straddle `reach`, two
    /// where they do not but the cubic Hermite interpolant of d dips
    /// across it and the true d at its extremum confirms. The covered
    /// stretches' arc lengths (Gauss, 5 points) add up. Away from PL
    /// (d above twice the reach) nothing is computed: d is 1-Lipschitz in
    /// arc length, so it cannot come within the reach inside an interval.
    fn coaptation(&self, q: &[Vec<Vec2>; 2], reach: Real) -> Real {
        let rod = &self.rods[0];
        let mut dist = DistanceAlong::new(self, q, 3.0 * reach);
        let mut total = 0.0;
        for e in 0..rod.n_elements() {
            let (lo, hi, _) = rod.element_span(e);
            let span = e;
            let len = dist.arc(lo, hi);
            let m = ((4.0 * len / reach).ceil() as usize).clamp(4, 4096);
            let mut prev = (lo, dist.eval(lo, span));
            for k in 1..=m {
                let u = lo + (hi - lo) * k as Real / m as Real;
                let cur = (u, dist.eval(u, span));
                let ((a, (da, ga)), (b, (db, gb))) = (prev, cur);
                prev = cur;
                if da >= 2.0 * reach && db >= 2.0 * reach {
                    continue;
                }
                let (ia, ib) = (da <= reach, db <= reach);
                if ia != ib {
                    let c = dist.root(a, b, da - reach, reach, span);
                    total += if ia { dist.arc(a, c) } else { dist.arc(c, b) };
                    continue;
                }
                // Same side at both ends: a dip (or bump) across the reach
                // inside? At the extrema of the cubic Hermite interpolant.
                let h = b - a;
                let (m0, m1) = (ga * h, gb * h);
                let herm = |t: Real| {
                    let (t2, t3) = (t * t, t * t * t);
                    da * (2.0 * t3 - 3.0 * t2 + 1.0)
                        + m0 * (t3 - 2.0 * t2 + t)
                        + db * (-2.0 * t3 + 3.0 * t2)
                        + m1 * (t3 - t2)
                };
                // p'(t) = qa t² + qb t + qc.
                let qa = 6.0 * (da - db) + 3.0 * (m0 + m1);
                let qb = -6.0 * (da - db) - 4.0 * m0 - 2.0 * m1;
                let qc = m0;
                let mut ext = [Real::NAN; 2];
                if qa.abs() > 1e-300 {
                    let disc = qb * qb - 4.0 * qa * qc;
                    if disc >= 0.0 {
                        let sq = disc.sqrt();
                        ext = [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)];
                    }
                } else if qb.abs() > 1e-300 {
                    ext[0] = -qc / qb;
                }
                let mut split = None;
                for t in ext {
                    if t > 0.0 && t < 1.0 && (herm(t) <= reach) != ia {
                        let um = a + t * h;
                        let (dm, _) = dist.eval(um, span);
                        if (dm <= reach) != ia {
                            split = Some((um, dm));
                            break;
                        }
                    }
                }
                match split {
                    None if ia => total += dist.arc(a, b),
                    None => {}
                    Some((um, dm)) => {
                        let c0 = dist.root(a, um, da - reach, reach, span);
                        let c1 = dist.root(um, b, dm - reach, reach, span);
                        total += if ia { dist.arc(a, c0) + dist.arc(c1, b) } else { dist.arc(c0, c1) };
                    }
                }
            }
        }
        total
    }

    /// The highest point above the hinge line (see [`IgaLeaflets::closure`]):
    /// per leaflet, h(u) = (x(u) - hinge_AL)·n̂ sampled on [ξ_1, 1] (four
    /// points per element and the ends), its best sample refined by
    /// bisection-Newton on h'(u) = x'(u)·n̂ between its neighbours.
    fn prolapse(&self, q: &[Vec<Vec2>; 2]) -> Real {
        let h0 = q[0][0];
        let t = q[1][0] - h0;
        let mut nrm = Vec2::new(-t.y, t.x);
        if nrm.y < 0.0 {
            nrm = -nrm;
        }
        let nrm = nrm / nrm.norm().max(1e-300);
        let mut best = Real::NEG_INFINITY;
        for side in 0..2 {
            let rod = &self.rods[side];
            let mut cb = CurveBasis::new(rod.degree(), 2);
            let u1 = self.stations[side].get(1).copied().unwrap_or(1.0);
            let mut us = vec![u1];
            for e in 0..rod.n_elements() {
                let (lo, hi, _) = rod.element_span(e);
                for k in 0..=4 {
                    let u = lo + (hi - lo) * k as Real / 4.0;
                    if u > u1 {
                        us.push(u);
                    }
                }
            }
            us.sort_by(|a, b| a.total_cmp(b));
            us.dedup();
            let mut cs = CurveState::default();
            cs.update(&self.poly[side], &q[side]);
            let pc = &self.poly[side];
            let h = |u: Real, _: &mut CurveBasis| {
                let e = pc.elems.partition_point(|el| el.1 < u).min(pc.elems.len() - 1);
                let (x, d1, d2) = cs.eval(pc, e, u);
                ((x - h0).dot(&nrm), d1.dot(&nrm), d2.dot(&nrm))
            };
            let hs: Vec<Real> = us.iter().map(|&u| h(u, &mut cb).0).collect();
            let (kbest, &hb) =
                hs.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap_or((0, &Real::NEG_INFINITY));
            let mut side_best = hb;
            // Refine an interior maximum: h' changes sign around it.
            for (lo, hi) in [(kbest.saturating_sub(1), kbest), (kbest, (kbest + 1).min(us.len() - 1))] {
                if lo == hi {
                    continue;
                }
                let (mut a, mut b) = (us[lo], us[hi]);
                let (ga, gb) = (h(a, &mut cb).1, h(b, &mut cb).1);
                if !(ga > 0.0 && gb < 0.0) {
                    continue;
                }
                let mut u = 0.5 * (a + b);
                for _ in 0..60 {
                    let (hv, g, g2) = h(u, &mut cb);
                    side_best = side_best.max(hv);
                    if g == 0.0 || (b - a) < 1e-15 {
                        break;
                    }
                    if g > 0.0 {
                        a = u;
                    } else {
                        b = u;
                    }
                    let mut un = u - g / g2;
                    if !(g2 < 0.0 && un > a && un < b) {
                        un = 0.5 * (a + b);
                    }
                    if un == u {
                        break;
                    }
                    u = un;
                }
                side_best = side_best.max(h(u, &mut cb).0);
            }
            best = best.max(side_best);
        }
        best
    }

    /// The station polyline's folded joint (a turn by more than
    /// `limit` rad from its reference), worst first: (side, station).
    pub fn folded_station(&self, leaflet_nodes: &[Vec<u32>; 2], x: &[Vec2], limit: Real) -> Option<(usize, usize)> {
        let mut worst: Option<(Real, usize, usize)> = None;
        for side in 0..2 {
            let nodes = &leaflet_nodes[side];
            for k in 1..nodes.len().saturating_sub(1) {
                let u = x[nodes[k] as usize] - x[nodes[k - 1] as usize];
                let v = x[nodes[k + 1] as usize] - x[nodes[k] as usize];
                let phi = (u.x * v.y - u.y * v.x).atan2(u.dot(&v));
                let mut d = (phi - self.station_phi0[side][k - 1]).abs();
                if d > std::f64::consts::PI {
                    d = std::f64::consts::TAU - d;
                }
                if d > limit && worst.is_none_or(|(w, _, _)| d > w) {
                    worst = Some((d, side, k));
                }
            }
        }
        worst.map(|(_, s, k)| (s, k))
    }

    /// The control points of `side` beyond station `k` (those whose
    /// basis function reaches past ξ_k): the unknowns of the leaflet part
    /// distal to it.
    pub fn ctrl_beyond(&self, side: usize, k: usize) -> &[u32] {
        let u = self.stations[side][k];
        let kv = &self.rods[side].curve().knots()[0];
        let p = kv.degree();
        let knots = kv.knots();
        // Basis i is supported on [knots[i], knots[i + p + 1]].
        let first = (0..self.ctrl[side].len()).find(|&i| knots[i + p + 1] > u).unwrap_or(self.ctrl[side].len());
        &self.ctrl[side][first..]
    }
}

/// The distance from points of the AL curve to the PL curve, for
/// [`IgaLeaflets::coaptation`].
struct DistanceAlong<'a> {
    me: &'a IgaLeaflets,
    q: &'a [Vec<Vec2>; 2],
    states: [CurveState; 2],
    ca: CurveBasis,
    cap: Real,
    rule: crate::iga::GaussLegendre,
}

impl<'a> DistanceAlong<'a> {
    fn new(me: &'a IgaLeaflets, q: &'a [Vec<Vec2>; 2], cap: Real) -> Self {
        let mut states = [CurveState::default(), CurveState::default()];
        for side in 0..2 {
            states[side].update(&me.poly[side], &q[side]);
        }
        Self {
            me,
            q,
            states,
            ca: CurveBasis::new(me.rods[0].degree(), 2),
            cap,
            rule: crate::iga::GaussLegendre::new(5),
        }
    }

    /// d(u) (capped) and d'(u) = n·x_AL'(u), u on AL's element `e`.
    fn eval(&mut self, u: Real, e: usize) -> (Real, Real) {
        let (x, d1, _) = self.states[0].eval(&self.me.poly[0], e, u);
        let (d, n) = self.me.distance(1, &self.states[1], x, self.cap);
        (d, n.dot(&d1))
    }

    /// Arc length of the AL curve over [a, b] (5-point Gauss).
    fn arc(&mut self, a: Real, b: Real) -> Real {
        let rod = &self.me.rods[0];
        let mut s = 0.0;
        for (u, w) in self.rule.on(a, b) {
            rod.basis_at(u, &mut self.ca);
            s += w * rod.tangent(&self.q[0], &self.ca).norm();
        }
        s
    }

    /// The crossing of d = reach between x0 and x1 (f0 = d(x0) - reach,
    /// opposite in sign to d(x1) - reach): Newton on d with bisection.
    fn root(&mut self, mut x0: Real, mut x1: Real, mut f0: Real, reach: Real, span: usize) -> Real {
        let width = (x1 - x0).abs();
        let mut x = 0.5 * (x0 + x1);
        for _ in 0..80 {
            let (d, g) = self.eval(x, span);
            let f = d - reach;
            if f == 0.0 || (x1 - x0).abs() < 1e-13 * width {
                break;
            }
            if (f < 0.0) == (f0 < 0.0) {
                x0 = x;
                f0 = f;
            } else {
                x1 = x;
            }
            let (l, r) = (x0.min(x1), x0.max(x1));
            let mut xn = x - f / g;
            if !(g != 0.0 && xn > l && xn < r) {
                xn = 0.5 * (x0 + x1);
            }
            if xn == x {
                break;
            }
            x = xn;
        }
        x
    }
}

/// Turning angles at the interior points of a polyline.
fn polyline_turns(p: &[Vec2]) -> Vec<Real> {
    (1..p.len().saturating_sub(1))
        .map(|k| crate::geometry::leaflet::turning_angle(p[k] - p[k - 1], p[k + 1] - p[k]))
        .collect()
}
