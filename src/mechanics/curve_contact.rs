//! Closest points between the two isogeometric leaflets and their penalty
//! contact (issue 13: "curve-to-curve penalty contact at quadrature
//! points").
//!
//! **Representation.** The leaflets are B-splines (unit weights), so each
//! element is a polynomial of degree p in its local coordinate
//! t = (v - v_lo)/(v_hi - v_lo): x(t) = Σ_k c_k t^k with c_k = Σ_j M_jk q_j,
//! M_jk = N_j^(k)(v_lo) h^k / k! the power-basis coefficients of the
//! element's basis functions (tabulated once, [`PolyCurve`]). At each
//! assembly the c_k of every element are formed ([`CurveState`]); a point,
//! its derivatives and the basis at any v then cost a Horner scheme each,
//! which makes the Newton iterations of the projections cheap. From the
//! c_k also come the element's Bézier points b_i = Σ_{k<=i} C(i,k)/C(p,k)
//! c_k (its own control polygon: x(t) = Σ_i B_i^p(t) b_i with the
//! Bernstein polynomials B_i^p), whose bounding box is the element's box.
//!
//! **Projection.** The closest point x_B(v*) of the curve B to a point s
//! minimises g(v) = |x_B(v) - s|²/2. Element by element (only the elements
//! whose box, widened by the reach, holds s: the convex-hull property of
//! the Bernstein form puts the element's piece inside the hull of its
//! Bézier points, which are convex combinations of its p + 1 B-spline
//! control points, so their box is inside theirs and tighter: on the
//! reference valve's cubic 20/16 rods it rules out 69 % of the element
//! projections that the control points' boxes let through, all of which
//! ended farther than the reach; nearest box first, and a box farther than
//! the best distance found is skipped), g' = (x_B - s)·x_B' is bracketed at the
//! element's ends and its root found by Newton with bisection; the best
//! element wins. The minimiser is stationary (g' = 0) except at the ends
//! of B, where it is clamped.
//!
//! **Penalty.** At a quadrature point s = x_A(u_q) of one leaflet (fixed
//! parameter u_q, weight w_q ds0 of reference length), with the distance
//! d = |s - x_B(v*)| below the gap g, the energy
//! Π = k_c' w_q (g - d)²/2 (k_c' a stiffness per unit length, N/mm²). Its
//! force on the control points is k_c' w_q (g - d) ∂d/∂q with
//! ∂d/∂q_A,i = R_i(u_q) n and ∂d/∂q_B,j = -N_j(v*) n (n the unit vector
//! from x_B(v*) to s; the envelope theorem: v* is stationary). The exact
//! Jacobian adds the change of the closest point: with φ(q, v) = |s -
//! x_B(v)|, d_qq = φ_qq - φ_qv φ_vqᵀ / φ_vv, where, writing τ = n turned
//! by 90°, t = x_B'(v*), c = x_B''(v*) and tt = τ·t,
//! φ_qq = G_τ G_τᵀ / d (G_τ: A_i R_i τ, B_j -N_j τ),
//! φ_qv: A_i -R_i τ tt/d, B_j -N_j' n + N_j τ tt/d, and
//! φ_vv = tt²/d - n·c. At a clamped end of B the closest point does not
//! move along B (dv*/dq = 0): d_qq = φ_qq. Then ∂r/∂q = -k_c' w_q
//! [∂d ∂dᵀ - (g - d) d_qq].

use crate::iga::rod::Rod;
use crate::{Real, Vec2};
use nalgebra::Matrix2;

/// Most basis functions per element (degree + 1) of a leaflet.
pub const MAX_WIDTH: usize = crate::case::IGA_MAX_DEGREE + 1;

/// The power-basis form of every element's basis functions of a rod.
#[derive(Clone, Debug)]
pub struct PolyCurve {
    /// Functions per element, p + 1.
    pub w: usize,
    /// Per element: v_lo, v_hi, first control point.
    pub elems: Vec<(Real, Real, usize)>,
    /// Per element, M_jk (w × w, row j): N_{first+j}(t) = Σ_k M_jk t^k.
    m: Vec<Real>,
    /// The Bézier points from the power-basis coefficients: b_i =
    /// Σ_k T_ik c_k, T_ik = C(i,k)/C(p,k) for k <= i (w × w, row i).
    to_bezier: Vec<Real>,
    /// The parameter domain.
    pub domain: (Real, Real),
}

impl PolyCurve {
    /// The elements of `rod` (a B-spline: unit weights).
    pub fn new(rod: &Rod) -> Self {
        let kv = &rod.curve().knots()[0];
        let p = kv.degree();
        let w = p + 1;
        let mut elems = Vec::new();
        let mut m = Vec::new();
        let mut ders = vec![0.0; w * w];
        for e in 0..rod.n_elements() {
            let (lo, hi, span) = rod.element_span(e);
            crate::iga::basis::ders_basis_funs(kv, span, lo, p, &mut ders);
            let h = hi - lo;
            for j in 0..w {
                let mut fact = 1.0;
                let mut hk = 1.0;
                for k in 0..w {
                    if k > 0 {
                        fact *= k as Real;
                        hk *= h;
                    }
                    m.push(ders[k * w + j] * hk / fact);
                }
            }
            elems.push((lo, hi, span - p));
        }
        let binomial = |n: usize, k: usize| (0..k).fold(1.0, |r, i| r * (n - i) as Real / (i + 1) as Real);
        let mut to_bezier = vec![0.0; w * w];
        for i in 0..w {
            for k in 0..=i {
                to_bezier[i * w + k] = binomial(i, k) / binomial(p, k);
            }
        }
        Self { w, elems, m, to_bezier, domain: rod.curve().domain() }
    }

    /// N_{first+j}(t) and dN/dv at local t of element `e`, into `n`, `dn`.
    #[inline]
    pub fn basis(&self, e: usize, t: Real, n: &mut [Real], dn: &mut [Real]) {
        let w = self.w;
        let (lo, hi, _) = self.elems[e];
        let inv_h = 1.0 / (hi - lo);
        for j in 0..w {
            let row = &self.m[(e * w + j) * w..(e * w + j + 1) * w];
            let (mut v, mut d) = (0.0, 0.0);
            for k in (0..w).rev() {
                d = d * t + v;
                v = v * t + row[k];
            }
            n[j] = v;
            dn[j] = d * inv_h;
        }
    }
}

/// A curve in its current state: the power-basis coefficients c_k of every
/// element and the bounding box of its Bézier points.
#[derive(Clone, Debug, Default)]
pub struct CurveState {
    coef: Vec<Vec2>,
    /// Bounding box (min, max) of each element's Bézier points: it holds
    /// the element's piece of the curve.
    pub boxes: Vec<(Vec2, Vec2)>,
    /// Bounding box of the whole curve (of the elements' boxes).
    pub bbox: (Vec2, Vec2),
}

impl CurveState {
    /// Forms the coefficients and the boxes of `pc` at the control points
    /// `q`.
    pub fn update(&mut self, pc: &PolyCurve, q: &[Vec2]) {
        let w = pc.w;
        self.coef.clear();
        self.boxes.clear();
        let mut all = (Vec2::repeat(Real::INFINITY), Vec2::repeat(Real::NEG_INFINITY));
        for (e, &(_, _, first)) in pc.elems.iter().enumerate() {
            let start = self.coef.len();
            for k in 0..w {
                let mut c = Vec2::zeros();
                for j in 0..w {
                    c += q[first + j] * pc.m[(e * w + j) * w + k];
                }
                self.coef.push(c);
            }
            // The end points are b_0 = c_0 and b_p = Σ c_k (the curve's
            // values); the inner ones from the coefficients.
            let c = &self.coef[start..];
            let (mut lo, mut hi) = (c[0], c[0]);
            for i in 1..w {
                let row = &pc.to_bezier[i * w..i * w + i + 1];
                let b: Vec2 = row.iter().zip(c).map(|(&t, &ck)| ck * t).sum();
                lo = lo.inf(&b);
                hi = hi.sup(&b);
            }
            all = (all.0.inf(&lo), all.1.sup(&hi));
            self.boxes.push((lo, hi));
        }
        self.bbox = all;
    }

    /// x, dx/dt, d²x/dt² of element `e` at local t.
    #[inline]
    fn eval_t(&self, w: usize, e: usize, t: Real) -> (Vec2, Vec2, Vec2) {
        let c = &self.coef[e * w..(e + 1) * w];
        let (mut x, mut d1, mut d2) = (Vec2::zeros(), Vec2::zeros(), Vec2::zeros());
        for k in (0..w).rev() {
            d2 = d2 * t + d1 * 2.0;
            d1 = d1 * t + x;
            x = x * t + c[k];
        }
        (x, d1, d2)
    }

    /// x(v), x'(v), x''(v) on element `e` of `pc`.
    #[inline]
    pub fn eval(&self, pc: &PolyCurve, e: usize, v: Real) -> (Vec2, Vec2, Vec2) {
        let (lo, hi, _) = pc.elems[e];
        let h = hi - lo;
        let (x, d1, d2) = self.eval_t(pc.w, e, (v - lo) / h);
        (x, d1 / h, d2 / (h * h))
    }
}

/// The closest point of a curve to a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closest {
    /// Its parameter v*.
    pub v: Real,
    /// Its element.
    pub element: usize,
    /// The distance, mm.
    pub d: Real,
    /// The point x_B(v*).
    pub x: Vec2,
    /// x_B'(v*).
    pub t: Vec2,
    /// x_B''(v*).
    pub c: Vec2,
    /// False when v* is clamped at an end of the curve (not stationary).
    pub interior: bool,
}

/// The minimiser of |x(t) - s| over element `e` (local t in [0, 1]):
/// (t, distance).
fn on_element(cs: &CurveState, w: usize, e: usize, s: Vec2) -> (Real, Real) {
    // g'(t), g''(t) and the squared distance (its root is taken once, at
    // the end: the comparisons are the same on squares).
    let g1 = |t: Real| {
        let (x, d1, d2) = cs.eval_t(w, e, t);
        let r = x - s;
        (r.dot(&d1), d1.norm_squared() + r.dot(&d2), r.norm_squared())
    };
    let (t, d2) = on_element_sq(g1);
    (t, d2.sqrt())
}

/// [`on_element`] on the squared distance.
#[inline]
fn on_element_sq(g1: impl Fn(Real) -> (Real, Real, Real)) -> (Real, Real) {
    let (fa, _, da) = g1(0.0);
    let (fb, _, db) = g1(1.0);
    if fa >= 0.0 && fb <= 0.0 {
        // Not convex here: the better end.
        return if da <= db { (0.0, da) } else { (1.0, db) };
    }
    if fa >= 0.0 {
        return (0.0, da);
    }
    if fb <= 0.0 {
        return (1.0, db);
    }
    // fa < 0 < fb: a root of g' in between; Newton with bisection.
    let (mut a, mut b) = (0.0, 1.0);
    let mut t = -fa / (fb - fa);
    for _ in 0..60 {
        let (f, fp, d) = g1(t);
        if f == 0.0 {
            return (t, d);
        }
        if f < 0.0 {
            a = t;
        } else {
            b = t;
        }
        let mut tn = t - f / fp;
        if !(fp > 0.0 && tn > a && tn < b) {
            tn = 0.5 * (a + b);
        }
        if (tn - t).abs() <= 4.0 * Real::EPSILON || b - a <= 4.0 * Real::EPSILON {
            return (tn, g1(tn).2);
        }
        t = tn;
    }
    (t, g1(t).2)
}

/// The closest point of the curve (`pc` in state `cs`) to `s`, if it is
/// within `reach`.
pub fn closest_point(pc: &PolyCurve, cs: &CurveState, s: Vec2, reach: Real) -> Option<Closest> {
    closest_point_among(pc, cs, s, reach, 0..cs.boxes.len())
}

/// The elements of the curve in state `cs` whose boxes come within
/// `reach` of the box (`lo`, `hi`), in order, into `out`: every element
/// that [`closest_point`] could take for a point in that box.
pub fn elements_near_box(cs: &CurveState, lo: Vec2, hi: Vec2, reach: Real, out: &mut Vec<usize>) {
    out.clear();
    for (e, &(l, h)) in cs.boxes.iter().enumerate() {
        if box_gap_squared((l, h), (lo, hi)) <= reach * reach {
            out.push(e);
        }
    }
}

/// The squared distance between two boxes (min, max), 0 when they meet; a
/// point is the box (p, p).
#[inline(always)]
fn box_gap_squared(a: (Vec2, Vec2), b: (Vec2, Vec2)) -> Real {
    let dx = (a.0.x - b.1.x).max(b.0.x - a.1.x).max(0.0);
    let dy = (a.0.y - b.1.y).max(b.0.y - a.1.y).max(0.0);
    dx * dx + dy * dy
}

/// [`closest_point`] over the elements `elems` (in increasing order) only:
/// the same answer when they include every element whose box is within
/// `reach` of `s` ([`elements_near_box`] of a box holding `s`), since no
/// other element can come within the reach.
pub fn closest_point_among(
    pc: &PolyCurve,
    cs: &CurveState,
    s: Vec2,
    reach: Real,
    elems: impl Iterator<Item = usize> + Clone,
) -> Option<Closest> {
    let (lo, hi) = cs.bbox;
    if s.x < lo.x - reach || s.x > hi.x + reach || s.y < lo.y - reach || s.y > hi.y + reach {
        return None;
    }
    // Candidate elements by the distance from s to their boxes.
    let mut cand = [(0.0, 0usize); 64];
    let mut nc = 0;
    let mut overflow = false;
    for e in elems.clone() {
        // Squared distances throughout (no square root per box).
        let bd = box_gap_squared(cs.boxes[e], (s, s));
        if bd > reach * reach {
            continue;
        }
        if nc < cand.len() {
            cand[nc] = (bd, e);
            nc += 1;
        } else {
            overflow = true;
        }
    }
    let cand = &mut cand[..nc];
    cand.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best: Option<(Real, Real, usize)> = None;
    let try_element = |e: usize, best: &mut Option<(Real, Real, usize)>| {
        let (t, d) = on_element(cs, pc.w, e, s);
        if best.is_none_or(|b| d < b.1) {
            *best = Some((t, d, e));
        }
    };
    for &(bd, e) in cand.iter() {
        if best.is_some_and(|b| bd > b.1 * b.1) {
            break;
        }
        try_element(e, &mut best);
    }
    if overflow {
        // More candidates than the buffer: try every element.
        for e in elems {
            try_element(e, &mut best);
        }
    }
    let (t, d, element) = best?;
    if d > reach {
        return None;
    }
    let (vlo, vhi, _) = pc.elems[element];
    let v = vlo + t * (vhi - vlo);
    let (x, tan, c) = cs.eval(pc, element, v);
    let interior = !((t == 0.0 && vlo <= pc.domain.0) || (t == 1.0 && vhi >= pc.domain.1));
    Some(Closest { v, element, d, x, t: tan, c, interior })
}

/// Scratch of [`pair`]: per control point vectors and the blocks.
#[derive(Clone, Debug)]
pub struct PairScratch {
    /// ∂d/∂q (then the forces), A's points then B's.
    pub force: [Vec2; 2 * MAX_WIDTH],
    tvec: [Vec2; 2 * MAX_WIDTH],
    pvec: [Vec2; 2 * MAX_WIDTH],
    nb: [Real; MAX_WIDTH],
    dnb: [Real; MAX_WIDTH],
    /// ∂r_k/∂q_l, row-major over the points involved.
    pub jac: [Matrix2<Real>; 4 * MAX_WIDTH * MAX_WIDTH],
}

impl Default for PairScratch {
    fn default() -> Self {
        Self {
            force: [Vec2::zeros(); 2 * MAX_WIDTH],
            tvec: [Vec2::zeros(); 2 * MAX_WIDTH],
            pvec: [Vec2::zeros(); 2 * MAX_WIDTH],
            nb: [0.0; MAX_WIDTH],
            dnb: [0.0; MAX_WIDTH],
            jac: [Matrix2::zeros(); 4 * MAX_WIDTH * MAX_WIDTH],
        }
    }
}

/// The contact of one quadrature point s of leaflet A (basis values `ra`)
/// with leaflet B (`pc`, closest point `cl`), penalty k_c' w (`kw`, N/mm),
/// gap `gap`: the force on each control point involved (A's `ra.len()`,
/// then B's element's p + 1) in `ps.force`, and with `jacobian` the blocks
/// ∂r_k/∂q_l in `ps.jac` (row-major, m × m, m the number of points).
/// Returns the number m of points, 0 when not in contact.
///
/// The exact Jacobian has three parts: the normal stiffness k ∂d ∂dᵀ, the
/// sliding of the closest point along B (positive), and the rotation of
/// the normal, -k (g - d)/d τ τᵀ in the stiffness: a negative tangential
/// stiffness, like a compressed spring's, which grows without bound as a
/// point is driven deep into the gap (d -> 0). `rotation` false leaves
/// that last part out (a matrix for the first Newton iterations of a
/// solve from rest only, [`super::newton::BAND_ITERATIONS`]: the force is
/// unchanged, so the equilibrium is the same and the final iterations,
/// with the exact matrix, converge quadratically).
#[allow(clippy::too_many_arguments)]
pub fn pair(
    s: Vec2,
    ra: &[Real],
    pc: &PolyCurve,
    cl: &Closest,
    gap: Real,
    kw: Real,
    jacobian: bool,
    rotation: bool,
    ps: &mut PairScratch,
) -> usize {
    let d = cl.d;
    if d > gap * (1.0 + 1e-12) || d == 0.0 {
        return 0;
    }
    let n = (s - cl.x) / d;
    let tau = Vec2::new(-n.y, n.x);
    let pen = (gap - d).max(0.0);
    let wa = ra.len();
    let wb = pc.w;
    let (vlo, vhi, _) = pc.elems[cl.element];
    pc.basis(cl.element, (cl.v - vlo) / (vhi - vlo), &mut ps.nb, &mut ps.dnb);
    // ∂d/∂q per control point (A then B), reused for the force.
    for i in 0..wa {
        ps.force[i] = n * ra[i];
    }
    for j in 0..wb {
        ps.force[wa + j] = -n * ps.nb[j];
    }
    let m = wa + wb;
    if jacobian {
        for i in 0..wa {
            ps.tvec[i] = tau * ra[i];
        }
        for j in 0..wb {
            ps.tvec[wa + j] = -tau * ps.nb[j];
        }
        let tt = tau.dot(&cl.t);
        let phi_vv = tt * tt / d - n.dot(&cl.c);
        let moving = cl.interior && phi_vv > 1e-12 * cl.t.norm_squared() / d;
        if moving {
            for i in 0..wa {
                ps.pvec[i] = -tau * (ra[i] * tt / d);
            }
            for j in 0..wb {
                ps.pvec[wa + j] = -n * ps.dnb[j] + tau * (ps.nb[j] * tt / d);
            }
        }
        let c_t = if rotation { pen / d } else { 0.0 };
        let c_p = if moving { pen / phi_vv } else { 0.0 };
        for k in 0..m {
            for l in 0..m {
                let mut h = ps.force[k] * ps.force[l].transpose() - ps.tvec[k] * ps.tvec[l].transpose() * c_t;
                if moving {
                    h += ps.pvec[k] * ps.pvec[l].transpose() * c_p;
                }
                ps.jac[k * m + l] = -h * kw;
            }
        }
    }
    let f = kw * pen;
    for v in ps.force.iter_mut().take(m) {
        *v *= f;
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iga::rod::RodSection;

    /// A wavy rod of `degree` on `elements` elements: a straight one's
    /// control points moved off the line.
    fn wavy(degree: usize, elements: usize) -> (Rod, Vec<Vec2>) {
        let rod = Rod::straight(
            Vec2::zeros(),
            Vec2::new(1.0, 0.0),
            20.0,
            degree,
            elements,
            RodSection::leaflet(1.0, 1.0, 1.0),
        )
        .unwrap();
        let q = rod
            .reference()
            .iter()
            .enumerate()
            .map(|(k, p)| p + Vec2::new(0.3 * (k as Real * 1.7).sin(), 3.0 * (k as Real * 0.9).cos()))
            .collect();
        (rod, q)
    }

    #[test]
    fn element_boxes_hold_the_curve_and_are_inside_the_control_points_box() {
        for (degree, elements) in [(2, 5), (3, 7), (4, 4), (6, 3)] {
            let (rod, q) = wavy(degree, elements);
            let pc = PolyCurve::new(&rod);
            let mut cs = CurveState::default();
            cs.update(&pc, &q);
            let curve = crate::iga::Nurbs::bspline([rod.curve().knots()[0].clone()], q.clone()).unwrap();
            for (e, &(lo, hi, first)) in pc.elems.iter().enumerate() {
                let (blo, bhi) = cs.boxes[e];
                // Inside the box of the element's B-spline control points.
                let ctrl = &q[first..first + degree + 1];
                let clo = ctrl.iter().fold(ctrl[0], |m, p| m.inf(p));
                let chi = ctrl.iter().fold(ctrl[0], |m, p| m.sup(p));
                assert!(blo.x >= clo.x - 1e-12 && blo.y >= clo.y - 1e-12, "p {degree} e {e}");
                assert!(bhi.x <= chi.x + 1e-12 && bhi.y <= chi.y + 1e-12, "p {degree} e {e}");
                // Holding the piece of the curve, its ends on the box.
                for k in 0..=50 {
                    let v = lo + (hi - lo) * k as Real / 50.0;
                    let x = curve.eval([v]);
                    assert!(x.x >= blo.x - 1e-12 && x.x <= bhi.x + 1e-12, "p {degree} e {e} v {v}");
                    assert!(x.y >= blo.y - 1e-12 && x.y <= bhi.y + 1e-12, "p {degree} e {e} v {v}");
                    if k == 0 || k == 50 {
                        assert!((cs.eval(&pc, e, v).0 - x).norm() < 1e-12);
                    }
                }
            }
            // Strictly tighter than the control points' boxes somewhere.
            let tighter = pc.elems.iter().enumerate().any(|(e, &(_, _, first))| {
                let ctrl = &q[first..first + degree + 1];
                let chi = ctrl.iter().fold(ctrl[0], |m, p| m.sup(p));
                cs.boxes[e].1.y < chi.y - 1e-3
            });
            assert!(tighter, "p {degree}");
        }
    }
}
