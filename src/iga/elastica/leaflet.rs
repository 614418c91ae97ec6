//! An independent continuum reference of the valve's isogeometric leaflets
//! (docs/iga.md, "The leaflets against a continuum reference"): each leaflet is the documented extensible planar
//! Kirchhoff rod on its fitted curve, loaded by the follower pressure and
//! held by single-segment chordae at its stations, solved as a boundary
//! value problem of the rod's ODE by shooting, with no finite element of
//! any kind.
//!
//! **The rod.** The stress-free shape is the leaflet's fitted curve C(u)
//! ([`crate::geometry::leaflet::fitted_curve`]), arc length s0 along it;
//! energy per unit reference length EA/2 ε² + EI/2 (κ - κ0)², ε = |x'| - 1,
//! κ = dθ/ds0, κ0 the curvature of C, EA = E t w, EI = E w t³/12. The hinge
//! (s0 = 0) is held at the first point and turns freely (zero moment), the
//! free edge (s0 = L) carries neither force nor moment.
//!
//! **Loads.** The follower pressure q λ t⊥ per unit reference length, q =
//! dp w (±1 by [`crate::mechanics::leaflets::atrial_normal_sign`]), t⊥ the
//! tangent turned counter-clockwise and λ = 1 + ε (dp w per unit current
//! length), and at each station s_k with a chorda from a fixed tip P the
//! point force T(l) (P - x_k)/l, l = |P - x_k|, T the chorda's own static
//! law ([`SegmentLaw::static_tension`] of l - l0: constitutive, not a
//! discretisation).
//!
//! **Equations** (N the internal force the part beyond s0 exerts on the
//! part before, M = EI (κ - κ0) the moment, θ = θ0 + φ with θ0 the rest
//! tangent angle; the Euler-Lagrange equations of the energy, as in
//! [`super::shoot_cantilever`]):
//!
//! x' = λ t, φ' = M/EI, N' = -q λ t⊥, M' = -λ t × N, λ = 1 + N·t/EA,
//!
//! t = (cos θ, sin θ), and N jumps by -F_k across a station with the chorda
//! force F_k. They are integrated in the fitted curve's own parameter u
//! (d/du = |C'(u)| d/ds0, t = R(φ) C'/|C'|, so neither κ0 nor an arc-length
//! inversion enters the right-hand side) by classical RK4, on pieces split
//! at the fit's knots (where the rest curvature has a kink) and at the
//! stations (the jumps), so that RK4 keeps its fourth order on every piece.
//!
//! **Shooting.** The unknowns are the hinge's rotation φ(0) and its
//! internal force N(0); the conditions are N(L) = 0 and M(L) = 0 (after the
//! free edge's own chorda). Newton with a central-difference Jacobian and a
//! backtracking line search along a continuation from the stress-free
//! state (the pressure ramped from zero, each chorda's rest length from its
//! length at rest to its l0; secant predictor, adaptive steps) on a coarse
//! grid, then Newton again on the fine grid to the rounding floor.

use crate::case::{Case, Leaflet, PointRef, Side};
use crate::geometry::bspline::BSpline;
use crate::iga::quadrature::GaussLegendre;
use crate::tissue::law::SegmentLaw;
use crate::{Real, Vec2};

pub use super::study::StudyCase;

/// Subintervals of each polynomial piece in the arc-length quadrature.
const ARC_SUB: usize = 16;
/// Gauss points of each subinterval of the arc-length quadrature.
const ARC_GAUSS: usize = 20;

/// The stress-free curve of a leaflet, a clamped B-spline C(u), with its
/// arc length s0(u) (Gauss-Legendre, 20 points on 16 subintervals of each
/// polynomial piece: rounding-exact for the smooth speed |C'(u)|) and the
/// inverse u(s0).
#[derive(Clone, Debug)]
pub struct RestCurve {
    spline: BSpline,
    /// The distinct knots, 0 first and 1 last.
    breaks: Vec<Real>,
    /// s0 at each break, mm.
    arc: Vec<Real>,
    gauss: GaussLegendre,
}

impl RestCurve {
    /// The curve `spline` (parameter u from 0 to 1).
    pub fn new(spline: BSpline) -> Self {
        let mut breaks: Vec<Real> = Vec::new();
        for &k in &spline.knots {
            if breaks.last().is_none_or(|&b| k > b) {
                breaks.push(k);
            }
        }
        let mut c = Self { spline, breaks, arc: Vec::new(), gauss: GaussLegendre::new(ARC_GAUSS) };
        let mut arc = vec![0.0];
        for w in c.breaks.windows(2) {
            arc.push(arc[arc.len() - 1] + c.length_between(w[0], w[1]));
        }
        c.arc = arc;
        c
    }

    /// The fitted curve of a leaflet's digitised `points` (hinge first),
    /// the isogeometric leaflet's stress-free shape
    /// ([`crate::geometry::leaflet::fitted_curve`]).
    pub fn fitted(points: &[Vec2]) -> Self {
        Self::new(crate::geometry::leaflet::fitted_curve(points))
    }

    /// The B-spline.
    pub fn spline(&self) -> &BSpline {
        &self.spline
    }

    /// The distinct knots of the B-spline (0 first, 1 last): where the
    /// curve's third derivative, and so the rest curvature's slope, may
    /// jump.
    pub fn breaks(&self) -> &[Real] {
        &self.breaks
    }

    /// Total arc length L, mm.
    pub fn length(&self) -> Real {
        self.arc[self.arc.len() - 1]
    }

    /// C(u).
    pub fn point(&self, u: Real) -> Vec2 {
        self.spline.eval(u.clamp(0.0, 1.0)).0
    }

    /// C'(u) (per unit parameter).
    pub fn derivative(&self, u: Real) -> Vec2 {
        self.spline.eval(u.clamp(0.0, 1.0)).1
    }

    /// The polynomial piece holding u: i with breaks[i] <= u <= breaks[i + 1].
    fn piece(&self, u: Real) -> usize {
        let n = self.breaks.len() - 1;
        (0..n).find(|&i| u <= self.breaks[i + 1]).unwrap_or(n - 1)
    }

    /// The piece holding arc length s.
    fn piece_at_arc(&self, s: Real) -> usize {
        let n = self.breaks.len() - 1;
        (0..n).find(|&i| s <= self.arc[i + 1]).unwrap_or(n - 1)
    }

    /// ∫ |C'(u)| du from a to b inside one piece.
    fn length_between(&self, a: Real, b: Real) -> Real {
        let h = (b - a) / ARC_SUB as Real;
        let mut sum = 0.0;
        for k in 0..ARC_SUB {
            let lo = a + h * k as Real;
            for (u, w) in self.gauss.on(lo, lo + h) {
                sum += w * self.spline.eval(u).1.norm();
            }
        }
        sum
    }

    /// Arc length from the hinge to parameter u, mm.
    pub fn arc_length_at(&self, u: Real) -> Real {
        let u = u.clamp(0.0, 1.0);
        let i = self.piece(u);
        self.arc[i] + self.length_between(self.breaks[i], u)
    }

    /// The parameter u of arc length s (clamped to [0, L]): Newton on
    /// s0(u) = s inside its piece, safeguarded by bisection.
    pub fn parameter_at(&self, s: Real) -> Real {
        let total = self.length();
        if s <= 0.0 {
            return 0.0;
        }
        if s >= total {
            return 1.0;
        }
        let i = self.piece_at_arc(s);
        let (mut lo, mut hi) = (self.breaks[i], self.breaks[i + 1]);
        let (a, base) = (lo, self.arc[i]);
        let mut u = lo + (hi - lo) * (s - base) / (self.arc[i + 1] - base).max(1e-300);
        for _ in 0..100 {
            let f = base + self.length_between(a, u) - s;
            if f.abs() <= 1e-15 * total {
                break;
            }
            if f > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let mut un = u - f / self.derivative(u).norm().max(1e-300);
            if !(un > lo && un < hi) {
                un = 0.5 * (lo + hi);
            }
            if un == u {
                break;
            }
            u = un;
        }
        u
    }

    /// The point at arc length s.
    pub fn point_at_arc(&self, s: Real) -> Vec2 {
        self.point(self.parameter_at(s))
    }

    /// The parameter of the point of the curve nearest `p`, by Newton on
    /// (C(u) - p)·C'(u) = 0 from `guess` (kept in [0, 1]).
    pub fn closest_parameter(&self, p: Vec2, guess: Real) -> Real {
        let f = |u: Real| {
            let (c, d) = self.spline.eval(u);
            (c - p).dot(&d)
        };
        let mut u = guess.clamp(0.0, 1.0);
        for _ in 0..50 {
            let (a, b) = ((u - 1e-6).max(0.0), (u + 1e-6).min(1.0));
            let df = (f(b) - f(a)) / (b - a);
            if df.abs() < 1e-300 {
                break;
            }
            let un = (u - f(u) / df).clamp(0.0, 1.0);
            let done = (un - u).abs() < 1e-16;
            u = un;
            if done {
                break;
            }
        }
        u
    }
}

/// Where the stations `AL:0` … `AL:links` of a leaflet sit on its rest
/// curve: their arc lengths s_k from the hinge, `links + 1` values.
pub type StationRule = fn(&Leaflet, &RestCurve) -> Vec<Real>;

/// Today's stations ([`StationRule`]): `AL:k` at the fraction k/links of
/// the fitted curve's arc length (docs/iga.md, "Node names").
pub fn stations_equal_arc(leaflet: &Leaflet, curve: &RestCurve) -> Vec<Real> {
    let l = curve.length();
    (0..=leaflet.links).map(|k| l * k as Real / leaflet.links as Real).collect()
}

/// The alternative stations ([`StationRule`]): with exactly `links + 1`
/// points, `AL:k` at the arc length of the given point k (its nearest point
/// on the fitted curve, which interpolates up to
/// [`crate::geometry::leaflet::MAX_FIT_CONTROL_POINTS`] points at their
/// chord-length parameters); with any other count [`stations_equal_arc`].
pub fn stations_at_points(leaflet: &Leaflet, curve: &RestCurve) -> Vec<Real> {
    let pts = &leaflet.points_mm;
    if pts.len() != leaflet.links + 1 {
        return stations_equal_arc(leaflet, curve);
    }
    let total: Real = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let mut chord = 0.0;
    let mut out = Vec::with_capacity(pts.len());
    for (k, p) in pts.iter().enumerate() {
        if k > 0 {
            chord += (pts[k] - pts[k - 1]).norm();
        }
        let s = if k == 0 {
            0.0
        } else if k + 1 == pts.len() {
            curve.length()
        } else {
            curve.arc_length_at(curve.closest_parameter(*p, chord / total))
        };
        out.push(s);
    }
    out
}

/// A chorda of the reference: one tension-only segment from a fixed
/// papillary tip to a station of the leaflet.
#[derive(Clone, Debug, PartialEq)]
pub struct StationChorda {
    /// Index of the chorda in [`Case::chordae`].
    pub chorda: usize,
    /// The station k of `AL:k`.
    pub station: usize,
    /// Arc length of the station from the hinge, mm.
    pub s: Real,
    /// The papillary tip, mm (fixed).
    pub tip: Vec2,
    /// Rest length l0, mm (the case's, given or derived).
    pub rest_mm: Real,
    /// The length in the reference's rest state, |P - C(s)|, mm (the start
    /// of the continuation).
    pub rest_at_rest_mm: Real,
    /// Its law (static).
    pub law: SegmentLaw,
}

impl StationChorda {
    /// Tension T(l) (N) with the station at `x`, and the force on the
    /// station, T (P - x)/l.
    pub fn force_at(&self, x: Vec2) -> (Real, Vec2) {
        self.force_on_path(x, 1.0)
    }

    /// [`StationChorda::force_at`] with the rest length
    /// l_r + `load` (l0 - l_r), l_r the length at rest: on the continuation
    /// path, whose start (`load` = 0) is the stress-free rest state even
    /// for a chorda pre-stretched or slack at rest.
    fn force_on_path(&self, x: Vec2, load: Real) -> (Real, Vec2) {
        let d = self.tip - x;
        let l = d.norm();
        let rest = self.rest_at_rest_mm + load * (self.rest_mm - self.rest_at_rest_mm);
        let t = self.law.static_tension(l - rest).0;
        (t, d * (t / l))
    }
}

/// The continuum problem of one leaflet (module docs).
#[derive(Clone, Debug)]
pub struct LeafletRod {
    /// Which leaflet.
    pub side: Side,
    /// The stress-free curve.
    pub curve: RestCurve,
    /// EA, N.
    pub ea: Real,
    /// EI, N·mm².
    pub ei: Real,
    /// q = dp w times the atrial normal's sign, N/mm: the follower
    /// pressure is q t⊥ per unit current length (t⊥ the tangent turned
    /// counter-clockwise).
    pub pressure_load: Real,
    /// Arc lengths of the stations `AL:0` … `AL:links`, mm.
    pub stations: Vec<Real>,
    /// The chordae on the leaflet's stations (a chorda on the hinge `AL:0`
    /// loads the support only).
    pub chordae: Vec<StationChorda>,
}

/// The shooting's unknowns at the hinge and what the rod ends with.
#[derive(Clone, Debug, PartialEq)]
pub struct Shot {
    /// Rotation φ(0) of the hinge's tangent from the rest tangent, rad.
    pub hinge_rotation: Real,
    /// Internal force N(0) just beyond the hinge, N.
    pub hinge_force: Vec2,
    /// N at the free edge after its chordae (zero at equilibrium), N.
    pub edge_force: Vec2,
    /// M at the free edge (zero at equilibrium), N·mm.
    pub edge_moment: Real,
    /// Positions of the stations `AL:0` … `AL:links`, mm.
    pub stations: Vec<Vec2>,
    /// Unit tangents t (hinge to free edge) of the current curve at the
    /// stations.
    pub tangents: Vec<Vec2>,
    /// Tension of each chorda of [`LeafletRod::chordae`], N.
    pub chorda_forces: Vec<Real>,
    /// Points of the current curve (every few RK4 nodes, both ends
    /// included), mm.
    pub curve: Vec<Vec2>,
}

/// The equilibrium of one leaflet.
#[derive(Clone, Debug, PartialEq)]
pub struct RodSolution {
    /// The final shot (its edge force and moment are the residual).
    pub shot: Shot,
    /// RK4 steps along the leaflet of the final shot.
    pub steps: usize,
    /// max(|N(L)|/F, |M(L)|/(F L)), F = |q| L (or 1 N without pressure).
    pub residual: Real,
    /// Newton iterations over the continuation and the final solve.
    pub newton_iterations: usize,
    /// Accepted load steps of the continuation.
    pub load_steps: usize,
}

/// One smooth piece of the integration grid.
#[derive(Clone, Debug)]
struct Piece {
    /// Step in u.
    h: Real,
    /// (|C'|, C'/|C'|) at the 2 n + 1 points u0, u0 + h/2, u0 + h, …
    geo: Vec<(Real, Vec2)>,
    /// Stations at the piece's end.
    stations: Vec<usize>,
    /// Chordae at the piece's end (indices into `LeafletRod::chordae`).
    chordae: Vec<usize>,
}

/// The integration grid of a rod for a number of steps.
#[derive(Clone, Debug)]
struct Grid {
    pieces: Vec<Piece>,
    /// Chordae at the hinge.
    hinge_chordae: Vec<usize>,
    /// Record every this many steps.
    every: usize,
    steps: usize,
}

/// RK4 state: x, y, φ, N_x, N_y, M.
type State = [Real; 6];

impl LeafletRod {
    /// The problem of `side`'s leaflet of `case` with the stations of
    /// `rule`. `Err` when a chorda on this leaflet is not a single intact
    /// segment from a papillary tip to a station (branched chordae and
    /// chordae between the leaflets are outside the reference).
    pub fn from_case(case: &Case, side: Side, rule: StationRule) -> Result<Self, String> {
        let leaflet = case.leaflet(side);
        let curve = RestCurve::fitted(&leaflet.points_mm);
        let stations = rule(leaflet, &curve);
        if stations.len() != leaflet.links + 1 {
            return Err(format!("the station rule gave {} stations for {} links", stations.len(), leaflet.links));
        }
        let (e, t, w) = (leaflet.modulus_mpa, leaflet.thickness_mm, case.slice.width_mm);
        let hinge_x = [case.leaflet(Side::AL).points_mm[0].x, case.leaflet(Side::PL).points_mm[0].x];
        let sign = crate::mechanics::leaflets::atrial_normal_sign(hinge_x, side);
        let dp = case.pressure.peak_mmhg * crate::MMHG_TO_N_PER_MM2;
        let mut chordae = Vec::new();
        for (ci, c) in case.chordae.iter().enumerate() {
            let on_me = c
                .segments
                .iter()
                .any(|s| [s.from, s.to].iter().any(|p| matches!(p, PointRef::Leaflet { side: sd, .. } if *sd == side)));
            if !on_me || !c.intact() {
                continue;
            }
            if c.segments.len() != 1 || !c.inner.is_empty() {
                return Err(format!("chorda {}: only single-segment chordae are in the reference", c.name));
            }
            let seg = &c.segments[0];
            if seg.cut {
                continue;
            }
            let (tip, node) = match (seg.from, seg.to) {
                (PointRef::Papillary(i), PointRef::Leaflet { node, .. })
                | (PointRef::Leaflet { node, .. }, PointRef::Papillary(i)) => (case.papillary[i].pos, node),
                _ => return Err(format!("chorda {}: not from a papillary tip to a leaflet station", c.name)),
            };
            chordae.push(StationChorda {
                chorda: ci,
                station: node,
                s: stations[node],
                tip,
                rest_mm: seg.rest_mm,
                rest_at_rest_mm: (tip - curve.point_at_arc(stations[node])).norm(),
                law: seg.law,
            });
        }
        Ok(Self {
            side,
            curve,
            ea: e * t * w,
            ei: e * w * t.powi(3) / 12.0,
            pressure_load: dp * w * sign,
            stations,
            chordae,
        })
    }

    /// The force scale F = |q| L of the residual (1 N without pressure).
    fn force_scale(&self) -> Real {
        let f = self.pressure_load.abs() * self.curve.length();
        if f > 0.0 { f } else { 1.0 }
    }

    /// The grid of about `steps` RK4 steps: the pieces between the fit's
    /// knots and the stations, each with steps in proportion to its length
    /// (at least 2).
    fn grid(&self, steps: usize) -> Grid {
        // (u, stations there, chordae there).
        let mut marks: Vec<(Real, Vec<usize>, Vec<usize>)> = Vec::new();
        let mut add = |u: Real, st: Option<usize>, ch: Option<usize>| {
            let i = match marks.iter().position(|m| (m.0 - u).abs() < 1e-14) {
                Some(i) => i,
                None => {
                    marks.push((u, Vec::new(), Vec::new()));
                    marks.len() - 1
                }
            };
            marks[i].1.extend(st);
            marks[i].2.extend(ch);
        };
        for &b in self.curve.breaks() {
            add(b, None, None);
        }
        let station_u: Vec<Real> = self.stations.iter().map(|&s| self.curve.parameter_at(s)).collect();
        for (k, &u) in station_u.iter().enumerate() {
            add(u, Some(k), None);
        }
        for (j, c) in self.chordae.iter().enumerate() {
            add(self.curve.parameter_at(c.s), None, Some(j));
        }
        marks.sort_by(|a, b| a.0.total_cmp(&b.0));
        let total = self.curve.length();
        let every = (steps / 500).max(1);
        let mut pieces = Vec::new();
        let mut hinge_chordae = Vec::new();
        let mut s_prev = 0.0;
        for (i, m) in marks.iter().enumerate() {
            if i == 0 {
                // u = 0: the hinge (its stations are the hinge point).
                hinge_chordae.extend(m.2.iter().copied());
                continue;
            }
            let (a, b) = (marks[i - 1].0, m.0);
            let s_b = self.curve.arc_length_at(b);
            let n = ((steps as Real * (s_b - s_prev) / total).ceil() as usize).max(2);
            s_prev = s_b;
            let h = (b - a) / n as Real;
            let geo = (0..=2 * n)
                .map(|j| {
                    let u = if j == 2 * n { b } else { a + 0.5 * h * j as Real };
                    let d = self.curve.derivative(u);
                    let g = d.norm();
                    (g, d / g)
                })
                .collect();
            pieces.push(Piece { h, geo, stations: m.1.clone(), chordae: m.2.clone() });
        }
        Grid { pieces, hinge_chordae, every, steps }
    }

    /// The right-hand side d/du of the state, with |C'| = g and the rest
    /// tangent t0 at u, follower q.
    #[inline]
    fn rhs(&self, y: &State, g: Real, t0: Vec2, q: Real) -> State {
        let (s, c) = y[2].sin_cos();
        let t = Vec2::new(c * t0.x - s * t0.y, s * t0.x + c * t0.y);
        let lam = 1.0 + (y[3] * t.x + y[4] * t.y) / self.ea;
        let gl = g * lam;
        [gl * t.x, gl * t.y, g * y[5] / self.ei, gl * q * t.y, -gl * q * t.x, -gl * (t.x * y[4] - t.y * y[3])]
    }

    fn shoot_grid(&self, grid: &Grid, load: Real, z: [Real; 3], record: bool) -> Shot {
        let q = self.pressure_load * load;
        let hinge = self.curve.point(0.0);
        let mut y: State = [hinge.x, hinge.y, z[0], z[1], z[2], 0.0];
        let mut stations = vec![hinge; self.stations.len()];
        let mut tangents = vec![Vec2::zeros(); self.stations.len()];
        let t0 = self.curve.derivative(0.0).normalize();
        let (sn, cs) = z[0].sin_cos();
        for (k, _) in self.stations.iter().enumerate().filter(|(_, s)| **s <= 0.0) {
            tangents[k] = Vec2::new(cs * t0.x - sn * t0.y, sn * t0.x + cs * t0.y);
        }
        let mut forces = vec![0.0; self.chordae.len()];
        let mut curve = Vec::new();
        for &j in &grid.hinge_chordae {
            forces[j] = self.chordae[j].force_on_path(hinge, load).0;
        }
        if record {
            curve.push(hinge);
        }
        let mut count = 0;
        for p in &grid.pieces {
            let n = (p.geo.len() - 1) / 2;
            let h = p.h;
            for i in 0..n {
                let (g0, t0) = p.geo[2 * i];
                let (gm, tm) = p.geo[2 * i + 1];
                let (g1, t1) = p.geo[2 * i + 2];
                let k1 = self.rhs(&y, g0, t0, q);
                let k2 = self.rhs(&std::array::from_fn(|c| y[c] + 0.5 * h * k1[c]), gm, tm, q);
                let k3 = self.rhs(&std::array::from_fn(|c| y[c] + 0.5 * h * k2[c]), gm, tm, q);
                let k4 = self.rhs(&std::array::from_fn(|c| y[c] + h * k3[c]), g1, t1, q);
                for c in 0..6 {
                    y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
                }
                count += 1;
                if record && count % grid.every == 0 {
                    curve.push(Vec2::new(y[0], y[1]));
                }
            }
            let x = Vec2::new(y[0], y[1]);
            let t0 = p.geo[2 * n].1;
            let (sn, cs) = y[2].sin_cos();
            for &k in &p.stations {
                stations[k] = x;
                tangents[k] = Vec2::new(cs * t0.x - sn * t0.y, sn * t0.x + cs * t0.y);
            }
            for &j in &p.chordae {
                let (t, f) = self.chordae[j].force_on_path(x, load);
                forces[j] = t;
                y[3] -= f.x;
                y[4] -= f.y;
            }
        }
        if record && count % grid.every != 0 {
            curve.push(Vec2::new(y[0], y[1]));
        }
        Shot {
            hinge_rotation: z[0],
            hinge_force: Vec2::new(z[1], z[2]),
            edge_force: Vec2::new(y[3], y[4]),
            edge_moment: y[5],
            stations,
            tangents,
            chorda_forces: forces,
            curve,
        }
    }

    /// One shot from the hinge with rotation `hinge_rotation` and internal
    /// force `hinge_force` in about `steps` RK4 steps, on the continuation
    /// path at `load` (0 to 1): the pressure times `load`, each chorda's
    /// rest length moved by `load` from its length at rest to its l0 (at
    /// `load` = 1 the problem itself, at 0 one whose equilibrium is the
    /// rest shape).
    pub fn shoot(&self, load: Real, hinge_rotation: Real, hinge_force: Vec2, steps: usize) -> Shot {
        self.shoot_grid(&self.grid(steps), load, [hinge_rotation, hinge_force.x, hinge_force.y], true)
    }

    /// Scaled residual (N(L)/F, M(L)/(F L)).
    fn residual(&self, grid: &Grid, load: Real, z: [Real; 3]) -> [Real; 3] {
        let s = self.shoot_grid(grid, load, z, false);
        let f = self.force_scale();
        let r = [s.edge_force.x / f, s.edge_force.y / f, s.edge_moment / (f * self.curve.length())];
        if r.iter().all(|v| v.is_finite()) { r } else { [Real::INFINITY; 3] }
    }

    /// Newton from `z` at `load`: the solution, its iterations and its
    /// scaled residual, or `None` when it stalls above `accept`.
    fn newton(
        &self,
        grid: &Grid,
        load: Real,
        mut z: [Real; 3],
        max_it: usize,
        tol: Real,
        accept: Real,
    ) -> Option<([Real; 3], usize, Real)> {
        let norm = |r: &[Real; 3]| r.iter().fold(0.0 as Real, |m, v| m.max(v.abs()));
        let f = self.force_scale();
        let mut r = self.residual(grid, load, z);
        let mut nr = norm(&r);
        for it in 0..max_it {
            if nr <= tol {
                return Some((z, it, nr));
            }
            let d = [1e-7, 1e-7 * f, 1e-7 * f];
            let mut jac = nalgebra::Matrix3::<Real>::zeros();
            // Central differences: at rest a chorda sits at the kink of its
            // tension-only law, where a one-sided difference can see it
            // slack on both leaflets' chordae and a singular matrix.
            for j in 0..3 {
                let (mut zp, mut zm) = (z, z);
                zp[j] += d[j];
                zm[j] -= d[j];
                let (rp, rm) = (self.residual(grid, load, zp), self.residual(grid, load, zm));
                for i in 0..3 {
                    jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * d[j]);
                }
            }
            let dz = jac.lu().solve(&nalgebra::Vector3::new(-r[0], -r[1], -r[2]))?;
            let mut t = 1.0;
            loop {
                let zt = [z[0] + t * dz[0], z[1] + t * dz[1], z[2] + t * dz[2]];
                let rt = self.residual(grid, load, zt);
                let nt = norm(&rt);
                if nt < nr || nt <= tol {
                    z = zt;
                    r = rt;
                    nr = nt;
                    break;
                }
                if nr <= accept {
                    // No decrease from an acceptable point: the rounding
                    // floor.
                    return Some((z, it + 1, nr));
                }
                t *= 0.5;
                if t < 1e-6 {
                    return None;
                }
            }
        }
        if nr <= accept { Some((z, max_it, nr)) } else { None }
    }

    /// The equilibrium at full pressure on a grid of about `steps` RK4
    /// steps (the continuation runs on at most 1 000).
    pub fn solve(&self, steps: usize) -> Result<RodSolution, String> {
        let coarse = self.grid(steps.min(1000));
        let fine = self.grid(steps);
        let mut z = [0.0; 3];
        let mut prev: Option<(Real, [Real; 3])> = None;
        let (mut load, mut dl): (Real, Real) = (0.0, 0.05);
        let (mut iterations, mut load_steps) = (0, 0);
        while load < 1.0 {
            let target = (load + dl).min(1.0);
            let guess = match prev {
                Some((lp, zp)) if load > lp => {
                    let a = (target - load) / (load - lp);
                    std::array::from_fn(|i| z[i] + a * (z[i] - zp[i]))
                }
                _ => z,
            };
            match self.newton(&coarse, target, guess, 30, 1e-11, 1e-9) {
                Some((zn, it, _)) => {
                    iterations += it;
                    load_steps += 1;
                    prev = Some((load, z));
                    z = zn;
                    load = target;
                    if it <= 6 {
                        dl = (dl * 1.5).min(0.25);
                    }
                }
                None => {
                    dl *= 0.5;
                    if dl < 1e-7 {
                        return Err(format!("{}: the continuation stalled at load {load:.6}", self.side.as_str()));
                    }
                }
            }
        }
        let mut sol = self.newton_on(&fine, z)?;
        sol.newton_iterations += iterations;
        sol.load_steps = load_steps;
        Ok(sol)
    }

    /// Newton at full pressure on `grid` from the hinge unknowns `z`.
    fn newton_on(&self, grid: &Grid, z: [Real; 3]) -> Result<RodSolution, String> {
        let (z, it, res) = self
            .newton(grid, 1.0, z, 30, 1e-15, 1e-11)
            .ok_or_else(|| format!("{}: Newton on the fine grid failed", self.side.as_str()))?;
        let shot = self.shoot_grid(grid, 1.0, z, true);
        Ok(RodSolution { shot, steps: grid.steps, residual: res, newton_iterations: it, load_steps: 0 })
    }

    /// The equilibrium on a grid of about `steps` RK4 steps by Newton from
    /// the solution `from` (of another grid; no continuation): the step
    /// refinement check. Its `load_steps` are 0, its iterations its own.
    pub fn resolve(&self, from: &RodSolution, steps: usize) -> Result<RodSolution, String> {
        let z = [from.shot.hinge_rotation, from.shot.hinge_force.x, from.shot.hinge_force.y];
        self.newton_on(&self.grid(steps), z)
    }
}

/// The continuum reference of a whole valve: both leaflets, no contact.
#[derive(Clone, Debug)]
pub struct ValveReference {
    /// The problems, AL then PL.
    pub rods: [LeafletRod; 2],
    /// Their equilibria.
    pub solutions: [RodSolution; 2],
    /// Tension of every chorda of the case, N (0 for a ruptured or cut one).
    pub chorda_forces: Vec<Real>,
    /// The smallest distance between the two current curves (sampled), mm:
    /// the reference has no contact, so a case is valid only when this is
    /// well above the contact gap.
    pub min_leaflet_distance: Real,
}

impl ValveReference {
    /// The same valve re-solved on about `steps` RK4 steps per leaflet by
    /// Newton from this solution ([`LeafletRod::resolve`]): with twice the
    /// steps, the step-halving check of the reference.
    pub fn resolve(&self, steps: usize) -> Result<ValveReference, String> {
        let solutions =
            [self.rods[0].resolve(&self.solutions[0], steps)?, self.rods[1].resolve(&self.solutions[1], steps)?];
        let mut chorda_forces = self.chorda_forces.clone();
        fill_forces(&self.rods, &solutions, &mut chorda_forces);
        let min_leaflet_distance = min_distance(&solutions);
        Ok(ValveReference { rods: self.rods.clone(), solutions, chorda_forces, min_leaflet_distance })
    }
}

fn fill_forces(rods: &[LeafletRod; 2], solutions: &[RodSolution; 2], out: &mut [Real]) {
    for (rod, sol) in rods.iter().zip(solutions) {
        for (c, &f) in rod.chordae.iter().zip(&sol.shot.chorda_forces) {
            out[c.chorda] = f;
        }
    }
}

fn min_distance(solutions: &[RodSolution; 2]) -> Real {
    solutions[0]
        .shot
        .curve
        .iter()
        .flat_map(|a| solutions[1].shot.curve.iter().map(move |b| (a - b).norm()))
        .fold(Real::INFINITY, Real::min)
}

/// The continuum reference of `case` at its peak pressure, stations by
/// `rule`, about `steps` RK4 steps on each leaflet. `Err` for a chorda
/// outside the reference (see [`LeafletRod::from_case`]) or a failed solve.
pub fn solve_case(case: &Case, rule: StationRule, steps: usize) -> Result<ValveReference, String> {
    let rods = [LeafletRod::from_case(case, Side::AL, rule)?, LeafletRod::from_case(case, Side::PL, rule)?];
    let solutions = [rods[0].solve(steps)?, rods[1].solve(steps)?];
    let mut chorda_forces = vec![0.0; case.chordae.len()];
    fill_forces(&rods, &solutions, &mut chorda_forces);
    let min_leaflet_distance = min_distance(&solutions);
    Ok(ValveReference { rods, solutions, chorda_forces, min_leaflet_distance })
}

/// The largest |a_i - b_i| / |b_i| over the entries with b_i ≠ 0.
pub fn max_relative_difference(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).filter(|(_, y)| **y != 0.0).fold(0.0, |m, (x, y)| m.max((x - y).abs() / y.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iga::elastica::study::StudyCase;

    #[test]
    fn arc_length_of_a_straight_leaflet_and_its_inverse() {
        // Unevenly spaced points on a segment of length 15.
        let (a, b) = (Vec2::new(-14.0, 0.0), Vec2::new(-5.0, -12.0));
        let pts: Vec<Vec2> = [0.0, 0.1, 0.45, 1.0].iter().map(|&t| a + (b - a) * t).collect();
        let c = RestCurve::fitted(&pts);
        assert!((c.length() - 15.0).abs() < 1e-12, "{}", c.length());
        for s in [0.0, 1.0, 7.3, 14.9, 15.0] {
            let x = c.point_at_arc(s);
            assert!((x - (a + (b - a) * (s / 15.0))).norm() < 1e-11, "s = {s}: {x:?}");
            assert!((c.arc_length_at(c.parameter_at(s)) - s).abs() < 1e-12);
        }
    }

    #[test]
    fn the_study_cases_parse_with_the_reference_s_rest_lengths() {
        for sc in StudyCase::ALL {
            let case = sc.case(Some((3, 10))).unwrap();
            for side in Side::BOTH {
                let rod = LeafletRod::from_case(&case, side, stations_equal_arc).unwrap();
                for c in &rod.chordae {
                    let x = rod.curve.point_at_arc(c.s);
                    assert!(((c.tip - x).norm() - c.rest_mm).abs() < 1e-11, "{}: {c:?}", sc.name());
                }
            }
        }
    }
}
