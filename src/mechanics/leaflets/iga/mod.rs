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
//! curve-to-curve penalty contact ([`crate::mechanics::curve_contact`]) at the rods'
//! Gauss points: both leaflets' points against the other curve, as the
//! link chain tests both leaflets' nodes against the other's links, with
//! the gap g = (t_AL + t_PL)/2 and the penalty per unit length
//! k_c' = 10 min over the leaflets of E t w / ℓ², ℓ = the leaflet's length
//! / links: the link chain's k_c = 10 min k_a spread over one link length,
//! independent of the mesh so that refinement converges to one problem.

use super::model::{
    AxialMember, COAPTATION_FACTOR, Discretisation, LeafletScratch, Leaflets, Scaffold, SolveHints, atrial_normal_sign,
    directional, own_scratch, own_scratch_mut, rederive_rest,
};
use crate::case::{Case, IgaMesh, LeafletModel, Side};
use crate::iga::rod::{Rod, RodOptions, RodSection};
use crate::mechanics::assembly::{Asm, DerivedNodes};
use crate::mechanics::crossing::{self, CrossScratch};
use crate::mechanics::curve_contact::{CurveState, PairScratch, PolyCurve};
use crate::{Real, Vec2};
use std::any::Any;
use std::sync::Arc;

mod assemble;
mod closure;

/// Convergence order of the isogeometric leaflets' chordal forces in the
/// element size at the default degree (measured, docs/iga.md).
pub const IGA_ORDER: Real = 2.0;

/// The label of an isogeometric mesh, e.g. `iga p=4, 20/16 elements`.
pub fn mesh_label(m: &IgaMesh) -> String {
    format!("iga p={}, {}/{} elements", m.degree, m.elements[0], m.elements[1])
}

/// `case` with isogeometric leaflets of `mesh` (its stations `AL:k` as in
/// the case), rest lengths taken from the geometry re-derived.
pub fn with_iga(case: &Case, mesh: IgaMesh) -> Case {
    let mut c = case.clone();
    c.leaflet_model = LeafletModel::Iga(mesh);
    // The stations are the case's (the same for every model and mesh).
    for l in c.leaflets.iter_mut() {
        l.nodes = crate::geometry::leaflet::points_at_fractions(&l.points_mm, &l.stations);
    }
    rederive_rest(&mut c);
    c
}

/// The isogeometric discretisation `mesh` of `case`.
pub(super) fn discretisation(mesh: IgaMesh) -> Discretisation {
    Discretisation {
        model: "iga",
        degree: Some(mesh.degree),
        elements: Some(mesh.elements),
        label: mesh_label(&mesh),
        description: format!(
            "iga (Kirchhoff rods), degree {}, {} elements on AL and {} on PL",
            mesh.degree, mesh.elements[0], mesh.elements[1]
        ),
        order: IGA_ORDER,
        // The refined solve must stay within what a case may ask for, so
        // that `check` stays bounded (docs/limits.md).
        refinable: 2 * mesh.elements[0].max(mesh.elements[1]) <= crate::case::IGA_MAX_ELEMENTS,
    }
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
    /// The table of `rod` at `pts` (parameter, Gauss weight), the
    /// reference speed being `speed` (the rest shape's length L).
    fn new(rod: &Rod, pts: impl Iterator<Item = (Real, Real)>, speed: Real) -> Self {
        let mut cb = rod.basis_buffer();
        let w = rod.degree() + 1;
        let mut t = Table { w, ..Default::default() };
        for (u, wt) in pts {
            rod.basis_at(u, &mut cb);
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
    /// The stations of each leaflet (its nodes `AL:0` … `AL:links`).
    pub station_nodes: [Vec<u32>; 2],
    /// Contact of the curves.
    pub contact: CurveContactSettings,
    /// A factor on both rods' EA and EI (1 as built): a sampled leaflet
    /// modulus factor (Monte Carlo).
    pub modulus_scale: Real,
    /// Turning angle of the station polyline at each interior station in
    /// the reference geometry (the folded-joint test of a flail leaflet).
    pub station_phi0: [Vec<Real>; 2],
    /// Per global node: whether it is a control point that is not a
    /// station (hidden: not a point of the slice).
    hidden: Arc<Vec<bool>>,
    /// Per leaflet, the control points (rod indices) around each interior
    /// station, [before, station, after]: the tangent-continuity (G1)
    /// penalty across the station's C0 knot.
    pub g1: Arc<[Vec<G1Joint>; 2]>,
    /// Per leaflet, the control-point index of each station.
    pub station_ctrl: Arc<[Vec<usize>; 2]>,
    /// The reference speed |X'| = L of each rod (arc-length parameter), mm.
    pub ref_speed: [Real; 2],
    /// Gauss points of each rod (contact slaves, pressure work).
    quad: Arc<[Table; 2]>,
    /// Points along each curve for crossing tests, element ends included.
    samples: Arc<[Table; 2]>,
    /// The elements of each rod in power form (projections).
    poly: Arc<[PolyCurve; 2]>,
}

/// The stiffness of the tangent-continuity (G1) penalty across a
/// station's C0 knot, N·mm/rad: a rotational spring k_g between the two
/// legs of the control polygon at the station (the bending-strip idea of
/// isogeometric shells, Kiendl et al. 2010), k_g = α EI / h with h the
/// shorter adjacent element, α = [`G1_ALPHA`]. The penalty is the
/// quadratic part of an augmented Lagrangian: its multipliers are updated
/// until the constraint holds to the solve's tolerance, so k_g sets how
/// fast that goes (and how well Newton converges), not the answer
/// (docs/iga.md, "Chordae anywhere").
pub fn g1_stiffness(ei: Real, h: Real) -> Real {
    G1_ALPHA * ei / h
}

/// The multiplier updates of the augmented Lagrangian (module docs): λ +=
/// k c at every joint; returns the largest change of a joint's force,
/// |k c| |∇c|, N, and tells `force` the change of the forces on the
/// joint's control points, -∇c Δλ (the penalty's forces are -∇c (k c + λ),
/// `assemble::g1_penalty`).
pub fn update_g1_multipliers(me: &IgaLeaflets, x: &mut [Vec2], force: &mut dyn FnMut(u32, Vec2)) -> Real {
    let mut big: Real = 0.0;
    for side in 0..2 {
        for j in me.g1[side].iter() {
            let nodes = j.ctrl.map(|c| me.ctrl[side][c]);
            let [a, s, b] = nodes.map(|g| x[g as usize]);
            let (u, v) = (s - a, b - s);
            let c = u.x * v.y - u.y * v.x;
            let dl = j.k_over_n2 * me.modulus_scale * c;
            x[j.lambda_node as usize].x += dl;
            big = big.max(dl.abs() * (u.norm() + v.norm()));
            let du = Vec2::new(v.y, -v.x);
            let dv = Vec2::new(-u.y, u.x);
            force(nodes[0], du * dl);
            force(nodes[1], (dv - du) * dl);
            force(nodes[2], -dv * dl);
        }
    }
    big
}

/// The tangent-continuity penalty at one interior station.
#[derive(Clone, Copy, Debug)]
pub struct G1Joint {
    /// The control points (rod indices) [before, station, after].
    pub ctrl: [usize; 3],
    /// k_g / (|u0| |v0|)², the penalty on (u × v)² / 2, N/mm³.
    pub k_over_n2: Real,
    /// The node whose x coordinate holds the joint's multiplier λ
    /// (N/mm, on u × v): a prescribed pseudo-node, so that λ travels with
    /// the state (warm starts) and not with the workspace.
    pub lambda_node: u32,
}

/// Builds of [`IgaLeaflets::build`] kept, most recent last.
const BUILD_CACHE_SIZE: usize = 8;

/// The last [`BUILD_CACHE_SIZE`] builds of [`IgaLeaflets::build`], each with
/// the key of its inputs ([`build_key`]).
#[allow(clippy::type_complexity)]
static BUILD_CACHE: std::sync::OnceLock<std::sync::Mutex<Vec<(Vec<u64>, Arc<(IgaLeaflets, IgaNodes)>)>>> =
    std::sync::OnceLock::new();

/// Every input of [`IgaLeaflets::build`], as bits: the mesh, the node
/// numbering, the slice width, and per leaflet what the build reads of it
/// (its points, stations, links, modulus and thickness).
fn build_key(case: &Case, mesh: IgaMesh, leaflet_nodes: &[Vec<u32>; 2], first: u32) -> Vec<u64> {
    let mut k = vec![mesh.degree as u64, mesh.elements[0] as u64, mesh.elements[1] as u64, first as u64];
    k.push(case.slice.width_mm.to_bits());
    for side in Side::BOTH {
        let l = case.leaflet(side);
        let ids = &leaflet_nodes[side as usize];
        k.extend([l.links as u64, l.modulus_mpa.to_bits(), l.thickness_mm.to_bits()]);
        k.extend([l.points_mm.len() as u64, l.stations.len() as u64, ids.len() as u64]);
        k.extend(l.points_mm.iter().flat_map(|p| [p.x.to_bits(), p.y.to_bits()]));
        k.extend(l.stations.iter().map(|v| v.to_bits()));
        k.extend(ids.iter().map(|&g| g as u64));
    }
    k
}

/// The factor α of [`g1_stiffness`].
pub const G1_ALPHA: Real = 100.0;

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
    /// being tested ([`crate::mechanics::curve_contact::elements_near_box`]).
    near: Vec<usize>,
    /// The Gauss point deepest in the other curve at the last assembly:
    /// (leaflet, index among its Gauss points, distance d < gap), for the
    /// line search's contact cut ([`IgaLeaflets::gauss_point_distance`]).
    deepest: Option<(usize, usize, Real)>,
    /// The sampled curves of the crossing test.
    cross: CrossScratch,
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
            cross: CrossScratch::default(),
        }
    }
}

/// What [`IgaLeaflets::build`] adds to a network under construction.
#[derive(Clone, Debug)]
pub struct IgaNodes {
    /// Names of the interior control points, in node order after `first`.
    pub names: Vec<String>,
    /// Their reference positions.
    pub pos: Vec<Vec2>,
    /// Reference positions of every station (AL, PL), hinge first.
    pub station_pos: [Vec<Vec2>; 2],
}

impl IgaLeaflets {
    /// The leaflets of the case of `s` on its network under construction
    /// with `mesh`: the interior control points become nodes (appended),
    /// the stations move onto the reference curve X_h, the control points
    /// but the hinges become unknowns, and every rest length taken from the
    /// geometry is re-derived (zero stress at rest in the discrete
    /// reference geometry: the stations lie on X_h, their case positions
    /// on the fitted leaflet it interpolates).
    pub fn on_network(s: Scaffold, mesh: IgaMesh) -> Self {
        let (lf, nodes) = IgaLeaflets::build(s.case, mesh, s.leaflet_nodes, s.names.len() as u32);
        for side in 0..2 {
            for (k, &g) in s.leaflet_nodes[side].iter().enumerate() {
                s.ref_pos[g as usize] = nodes.station_pos[side][k];
            }
        }
        s.names.extend(nodes.names);
        s.ref_pos.extend(nodes.pos);
        s.free.resize(s.names.len(), false);
        for c in &lf.ctrl {
            for &g in &c[1..] {
                s.free[g as usize] = true;
            }
        }
        for sg in s.segments.iter_mut().filter(|sg| !sg.rest_given) {
            sg.rest = (s.ref_pos[sg.b as usize] - s.ref_pos[sg.a as usize]).norm();
        }
        lf
    }

    /// The leaflets of `case` with `mesh`, their stations being the nodes
    /// `leaflet_nodes` and their interior control points the nodes from
    /// `first` on (returned in [`IgaNodes`] for the caller to append).
    ///
    /// The last few builds are kept ([`BUILD_CACHE`]): a build from the
    /// same inputs (every number of the case it reads, bit for bit) is a
    /// copy of the earlier one, whose rods, tables and curves it shares.
    /// The build is deterministic, so the copy is what building again
    /// gives; it spares the rest shape's arc-length inversion at every
    /// Gauss point (3 ms on quartic 20/16 rods), which a network built per
    /// plan (cycles, Monte Carlo) paid each time.
    pub fn build(case: &Case, mesh: IgaMesh, leaflet_nodes: &[Vec<u32>; 2], first: u32) -> (Self, IgaNodes) {
        let key = build_key(case, mesh, leaflet_nodes, first);
        let cache = BUILD_CACHE.get_or_init(Default::default);
        if let Some((_, built)) = cache.lock().unwrap_or_else(|e| e.into_inner()).iter().find(|(k, _)| *k == key) {
            return (built.0.clone(), built.1.clone());
        }
        let built = Self::build_uncached(case, mesh, leaflet_nodes, first);
        let mut c = cache.lock().unwrap_or_else(|e| e.into_inner());
        if c.len() >= BUILD_CACHE_SIZE {
            c.remove(0);
        }
        c.push((key, Arc::new(built.clone())));
        built
    }

    /// [`IgaLeaflets::build`] without the cache.
    fn build_uncached(case: &Case, mesh: IgaMesh, leaflet_nodes: &[Vec<u32>; 2], first: u32) -> (Self, IgaNodes) {
        let width = case.slice.width_mm;
        let hinge_x = [case.leaflet(Side::AL).points_mm[0].x, case.leaflet(Side::PL).points_mm[0].x];
        let mut rods = Vec::new();
        let mut ctrl: [Vec<u32>; 2] = [Vec::new(), Vec::new()];
        let mut stations: [Vec<Real>; 2] = [Vec::new(), Vec::new()];
        let mut names = Vec::new();
        let mut pos = Vec::new();
        let mut station_pos: [Vec<Vec2>; 2] = [Vec::new(), Vec::new()];
        let mut g1: [Vec<G1Joint>; 2] = [Vec::new(), Vec::new()];
        let mut station_ctrls: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
        let mut next = first;
        let mut kc: Real = Real::INFINITY;
        let mut hidden = vec![false; first as usize];
        let mut ref_speed = [0.0; 2];
        for side in Side::BOTH {
            let l = case.leaflet(side);
            let i = side as usize;
            // Validation built the same curve (it cannot fail here).
            let shape = crate::geometry::leaflet::RestShape::new(&l.points_mm).expect("validated isogeometric leaflet");
            let (curve, station_ctrl) = crate::geometry::leaflet::iga_reference(
                &shape,
                &l.points_mm,
                &l.stations,
                mesh.degree,
                mesh.elements[i],
            )
            .expect("validated isogeometric leaflet");
            let section = RodSection::leaflet(l.modulus_mpa, l.thickness_mm, width);
            let mut rod = Rod::new(curve, section, RodOptions::default()).expect("validated isogeometric leaflet");
            // The rest shape is the fitted leaflet itself on every mesh.
            rod.set_reference(|u| shape.reference_at(u));
            ref_speed[i] = shape.length();
            let n = rod.n_ctrl();
            let ids = &leaflet_nodes[i];
            let mut next_station = 0;
            for k in 0..n {
                if next_station < station_ctrl.len() && station_ctrl[next_station] == k {
                    ctrl[i].push(ids[next_station]);
                    next_station += 1;
                } else {
                    ctrl[i].push(next);
                    next += 1;
                    hidden.push(true);
                    names.push(format!("{}:P{k}", side.as_str()));
                    pos.push(rod.reference()[k]);
                }
            }
            for (k, &c) in station_ctrl.iter().enumerate() {
                stations[i].push(l.stations[k]);
                station_pos[i].push(rod.reference()[c]);
                if k > 0 && k < l.links {
                    let kv = &rod.curve().knots()[0];
                    let knots = kv.knots();
                    let p = mesh.degree;
                    // The elements on either side of the station's knot.
                    let (j0, j1) = (c + 1, c + p);
                    let h = shape.length() * (knots[j0] - knots[j0 - 1]).min(knots[j1 + 1] - knots[j1]);
                    let r = rod.reference();
                    let n2 = (r[c] - r[c - 1]).norm_squared() * (r[c + 1] - r[c]).norm_squared();
                    let kg = g1_stiffness(section.ei, h);
                    g1[i].push(G1Joint { ctrl: [c - 1, c, c + 1], k_over_n2: kg / n2, lambda_node: u32::MAX });
                }
            }
            station_ctrls[i] = station_ctrl;
            let length = shape.length();
            let ell = length / l.links as Real;
            kc = kc.min(10.0 * section.ea / (ell * ell));
            rods.push(rod);
        }
        // The multipliers of the tangent-continuity constraints, one
        // prescribed pseudo-node each (hidden), after the control points.
        for (i, side) in Side::BOTH.iter().enumerate() {
            for (k, j) in g1[i].iter_mut().enumerate() {
                j.lambda_node = next;
                next += 1;
                hidden.push(true);
                names.push(format!("{}:G{}", side.as_str(), k + 1));
                pos.push(Vec2::zeros());
            }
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
            Table { starts, ..Table::new(rod, pts.into_iter(), ref_speed[i]) }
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
            Table::new(rod, pts.into_iter(), ref_speed[i])
        });
        let station_phi0 = [0, 1].map(|i| polyline_turns(&station_pos[i]));
        let poly = [PolyCurve::new(&rods[0]), PolyCurve::new(&rods[1])];
        let n_nodes = next as usize;
        let gap = 0.5 * (case.leaflet(Side::AL).thickness_mm + case.leaflet(Side::PL).thickness_mm);
        let me = IgaLeaflets {
            mesh,
            rods: Arc::new(rods),
            ctrl,
            stations,
            normal_sign: [atrial_normal_sign(hinge_x, Side::AL), atrial_normal_sign(hinge_x, Side::PL)],
            width_mm: width,
            hidden: {
                hidden.resize(n_nodes, false);
                Arc::new(hidden)
            },
            g1: Arc::new(g1),
            station_ctrl: Arc::new(station_ctrls),
            ref_speed,
            station_nodes: leaflet_nodes.clone(),
            contact: CurveContactSettings { gap, kc_per_mm: kc },
            modulus_scale: 1.0,
            station_phi0,
            quad: Arc::new(quad),
            samples: Arc::new(samples),
            poly: Arc::new(poly),
        };
        (me, IgaNodes { names, pos, station_pos })
    }

    /// Whether node `g` is an interior control point (not a point of the
    /// slice: not reported among the points).
    pub fn is_interior_ctrl(&self, g: u32) -> bool {
        self.hidden.get(g as usize).copied().unwrap_or(false)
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
        key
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

/// Turning angles at the interior points of a polyline.
fn polyline_turns(p: &[Vec2]) -> Vec<Real> {
    (1..p.len().saturating_sub(1))
        .map(|k| crate::geometry::leaflet::turning_angle(p[k] - p[k - 1], p[k + 1] - p[k]))
        .collect()
}

impl Leaflets for IgaLeaflets {
    fn clone_box(&self) -> Box<dyn Leaflets> {
        Box::new(self.clone())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn new_scratch(&self) -> Box<dyn LeafletScratch> {
        Box::new(IgaScratch::new(self))
    }

    fn owns(&self, scratch: &dyn LeafletScratch) -> bool {
        scratch.as_any().is::<IgaScratch>()
    }

    fn is_mechanical(&self) -> bool {
        true
    }

    /// No chord steps: they made the isogeometric solves slower (intact,
    /// cubic 40/32 elements from rest: 731 -> 1 236 µs; 20/16 warm: 5 %).
    /// The contact's early matrix takes the reference valve's cubic 20/16
    /// rods from rest from 10 iterations to 7.
    fn solve_hints(&self) -> SolveHints {
        SolveHints { chord_steps: false, early_contact: true }
    }

    /// None: every station is a control point (at its C0 knot).
    fn derived(&self) -> Option<&DerivedNodes> {
        None
    }

    fn is_hidden(&self, g: u32) -> bool {
        self.is_interior_ctrl(g)
    }

    fn chain(&self, side: usize) -> &[u32] {
        &self.ctrl[side]
    }

    fn band_keys(&self, n_nodes: usize) -> Vec<Real> {
        IgaLeaflets::band_keys(self, n_nodes)
    }

    fn assemble(
        &self,
        x: &[Vec2],
        dp: Real,
        asm: &mut Asm,
        scratch: &mut dyn LeafletScratch,
        early_contact: bool,
    ) -> Real {
        self.assemble_rods(x, dp, asm, own_scratch_mut::<IgaScratch>(scratch), early_contact);
        Real::INFINITY
    }

    fn contact_gap(&self) -> Option<Real> {
        Some(self.contact.gap)
    }

    fn set_contact_gap(&mut self, gap: Real) {
        self.contact.gap = gap;
    }

    /// The Gauss point deepest in the other curve at the last assembly.
    fn contact_entry_cut(&self, x: &[Vec2], scratch: &dyn LeafletScratch) -> Option<Real> {
        let (a, k, d1) = own_scratch::<IgaScratch>(scratch).deepest?;
        let gap = self.contact.gap;
        let d0 = self.gauss_point_distance(x, a, k, 100.0 * gap)?;
        (d0 > gap && d1 < gap).then(|| ((d0 - gap) / (d0 - d1)).clamp(1.0 / 1024.0, 0.5))
    }

    fn clearance(&self, x: &[Vec2]) -> Real {
        IgaLeaflets::clearance(self, x, self.contact.gap)
    }

    fn closer_than(&self, x: &[Vec2], limit: Real) -> bool {
        self.gauss_closer_than(x, limit)
    }

    /// The curves sampled as polylines (`CROSS_SAMPLES` points per
    /// element) at both ends of the step.
    fn crosses(
        &self,
        x0: &[Vec2],
        x1: &[Vec2],
        scratch: &mut dyn LeafletScratch,
        _within: Option<(Real, Real)>,
    ) -> bool {
        let cs = &mut own_scratch_mut::<IgaScratch>(scratch).cross;
        cs.sample(|x, out| self.polylines_into(x, out), x0, x1);
        crossing::polylines_cross_on_step(&cs.p0, &cs.p1)
    }

    /// The curves, sampled; named by the stations around the crossing.
    fn crossing(&self, x: &[Vec2], names: &[String]) -> Option<String> {
        let p = self.polylines(x);
        let (i, j) = crossing::first_crossing(&p[0], &p[1])?;
        let name = |side: usize, k: usize| {
            let u = self.sample_u(side, k);
            let st = &self.stations[side];
            let s = st.iter().rposition(|&v| v <= u).unwrap_or(0).min(st.len().saturating_sub(2));
            let n = |g: u32| names[g as usize].clone();
            format!("{}-{}", n(self.station_nodes[side][s]), n(self.station_nodes[side][s + 1]))
        };
        Some(format!("{} / {}", name(0, i), name(1, j)))
    }

    /// The station polyline's joints (the link chain's joints at the same
    /// points).
    fn folded_joint(&self, x: &[Vec2], limit: Real) -> Option<u32> {
        self.folded_station(&self.station_nodes, x, limit).map(|(side, k)| self.station_nodes[side][k])
    }

    fn distal_unknowns(&self, side: usize, from: usize) -> &[u32] {
        self.ctrl_beyond(side, from - 1)
    }

    fn closure(&self, x: &[Vec2]) -> (Real, Real) {
        self.curve_closure(x, COAPTATION_FACTOR)
    }

    /// The highest point of the curves moves with the curve there (the
    /// maximum's own shift along the curve does not change its height to
    /// first order): the directional derivative of the measure.
    fn prolapse_rate(&self, x: &[Vec2], dx: &[Vec2]) -> Real {
        directional(|y| self.curve_closure(y, COAPTATION_FACTOR).1, x, dx, 1e-6)
    }

    fn pressure_forces(&self, x: &[Vec2], dp: Real, out: &mut Vec<(u32, Vec2)>) {
        self.rod_pressure_forces(x, dp, out);
    }

    fn control_polygons(&self, x: &[Vec2]) -> Vec<(String, Vec<Vec2>)> {
        ["AL", "PL"].iter().enumerate().map(|(s, n)| (n.to_string(), self.control_points(s, x))).collect()
    }

    fn axial_members(&self) -> Vec<AxialMember> {
        Vec::new()
    }

    fn set_modulus_scale(&mut self, scale: Real) {
        self.modulus_scale = scale;
    }

    fn update_multipliers(&self, x: &mut [Vec2], force: &mut dyn FnMut(u32, Vec2)) -> Real {
        update_g1_multipliers(self, x, force)
    }
}
