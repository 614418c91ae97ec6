//! A geometrically exact planar Kirchhoff rod on a NURBS curve: the
//! isogeometric leaflet of issue 13. The unknowns are the control points
//! q_i of the current curve x(u) = Σ R_i(u) q_i; the reference curve X(u)
//! (same knots and weights) is stress free.
//!
//! Energy (per unit reference length s0, see [`kernel`]): EA/2 ε² +
//! EI/2 (κ - κ0)² with ε = |x'|/|X'| - 1 and κ = dθ/ds0, the section
//! constants of the valve's link chain: EA = E t w, EI = E w t³/12 (E
//! leaflet modulus, t thickness, w slice width). Loads: a follower line
//! load p w per unit *current* length along the normal (which turns with
//! the curve), and forces at parametric points (a chorda attached at x(u)
//! pulls the control points with the basis values R_i(u)).
//!
//! Conventions shared with `mechanics::network`: the residual is the net
//! force on each control point (N; equilibrium r = 0; internal forces
//! -∂U/∂q plus loads) and the Jacobian is ∂r/∂q (the negative tangent
//! stiffness), stored 2 × 2 block by block, x before y.

pub mod kernel;
pub mod solve;

use super::nurbs::CurveBasis;
use super::{Curve, GaussLegendre, IgaError, KnotVector, Nurbs};
use crate::{Real, Vec2};
use kernel::{PointRef, point_energy, point_energy_blocks};
use nalgebra::{DMatrix, DVector};
use std::ops::Range;

/// Section stiffnesses of the rod.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodSection {
    /// Axial stiffness EA, N.
    pub ea: Real,
    /// Bending stiffness EI, N·mm².
    pub ei: Real,
}

impl RodSection {
    /// The leaflet strip of the link chain: EA = E t w, EI = E w t³ / 12
    /// (E in N/mm², t and w in mm).
    pub fn leaflet(modulus_mpa: Real, thickness_mm: Real, width_mm: Real) -> Self {
        Self { ea: modulus_mpa * thickness_mm * width_mm, ei: modulus_mpa * width_mm * thickness_mm.powi(3) / 12.0 }
    }
}

/// A dead force applied at the curve point x(u): control point i receives
/// R_i(u) F (the work-conjugate distribution).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointForce {
    /// Parameter of the point of application.
    pub u: Real,
    /// The force, N.
    pub force: Vec2,
}

/// The loads of one solve.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RodLoads {
    /// Follower line load per unit current length, N/mm (p w for a
    /// pressure p on a strip of width w), along the current normal: the
    /// unit tangent turned counter-clockwise for positive values.
    pub follower: Real,
    /// Dead point forces.
    pub points: Vec<PointForce>,
}

impl RodLoads {
    /// The loads multiplied by `s` (a load step).
    pub fn scaled(&self, s: Real) -> Self {
        Self {
            follower: self.follower * s,
            points: self.points.iter().map(|p| PointForce { u: p.u, force: p.force * s }).collect(),
        }
    }
}

/// One element: its control points and its quadrature points.
#[derive(Clone, Debug)]
struct RodElement {
    first: usize,
    span: usize,
    lo: Real,
    hi: Real,
    quad: Range<usize>,
}

/// Reference data at one quadrature point.
#[derive(Clone, Copy, Debug)]
struct Quad {
    u: Real,
    /// Gauss weight times du: Σ weight f = ∫ f du.
    weight: Real,
    rf: PointRef,
}

/// The rod: reference curve, section, and the basis tabulated at its
/// quadrature points (computed once; assembly only reads them).
#[derive(Clone, Debug)]
pub struct Rod {
    curve: Curve<2>,
    section: RodSection,
    elements: Vec<RodElement>,
    quad: Vec<Quad>,
    /// R, R', R'' at each quadrature point: 3 (p + 1) values each.
    table: Vec<Real>,
    /// Per element, G_ij = ∫ R_i R_j' du ((p + 1)² values, row i): the
    /// follower load q R_i perp(x') is linear in the control points,
    /// Σ_j q G_ij perp(q_j), with the constant Jacobian q G_ij [[0, -1], [1, 0]].
    follower: Vec<Real>,
}

/// Settings of a rod's discretisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodOptions {
    /// Gauss points per element; `None` means p + 1 (exact for the
    /// polynomial parts of the integrands of a straight reference).
    pub gauss_points: Option<usize>,
}

impl Default for RodOptions {
    /// p + 1 Gauss points per element.
    fn default() -> Self {
        Self { gauss_points: None }
    }
}

impl Rod {
    /// The rod of an isogeometric leaflet whose stress-free shape is
    /// `reference` (its reference curve,
    /// `geometry::leaflet::iga_reference`): the leaflet's section
    /// ([`RodSection::leaflet`]) and the default options. An error here
    /// means the leaflet's points give no usable rod (validation reports
    /// it as an input error).
    pub fn leaflet(
        reference: Curve<2>,
        modulus_mpa: Real,
        thickness_mm: Real,
        width_mm: Real,
    ) -> Result<Self, IgaError> {
        Self::new(reference, RodSection::leaflet(modulus_mpa, thickness_mm, width_mm), RodOptions::default())
    }

    /// A rod whose stress-free shape is `curve`.
    pub fn new(curve: Curve<2>, section: RodSection, options: RodOptions) -> Result<Self, IgaError> {
        let p = curve.knots()[0].degree();
        if p < 2 {
            return Err(IgaError::Degree { degree: p, max: super::MAX_DEGREE });
        }
        if !(section.ea > 0.0 && section.ei > 0.0 && section.ea.is_finite() && section.ei.is_finite()) {
            return Err(IgaError::Net(format!(
                "section EA {} N, EI {} N·mm² must be finite and > 0",
                section.ea, section.ei
            )));
        }
        let rule = GaussLegendre::new(options.gauss_points.unwrap_or(p + 1));
        let w = p + 1;
        let mut cb = CurveBasis::new(p, 2);
        let mut elements = Vec::new();
        let mut quad = Vec::new();
        let mut table = Vec::new();
        let mut follower = Vec::new();
        for e in curve.knots()[0].elements() {
            let start = quad.len();
            let g0 = follower.len();
            follower.resize(g0 + w * w, 0.0);
            for (u, wt) in rule.on(e.lo, e.hi) {
                curve.curve_basis(u, Some(e.span), &mut cb);
                let (mut d1, mut d2) = (Vec2::zeros(), Vec2::zeros());
                for j in 0..w {
                    d1 += curve.ctrl()[cb.first + j] * cb.row(1)[j];
                    d2 += curve.ctrl()[cb.first + j] * cb.row(2)[j];
                }
                let speed = d1.norm();
                if speed.is_nan() || speed <= 0.0 {
                    return Err(IgaError::Net(format!("the reference curve has zero speed at u = {u}")));
                }
                let turn = (d1.x * d2.y - d1.y * d2.x) / (speed * speed);
                quad.push(Quad {
                    u,
                    weight: wt,
                    rf: PointRef { ea_over_l: section.ea / speed, ei_over_l: section.ei / speed, speed, turn },
                });
                table.extend_from_slice(&cb.ders[..3 * w]);
                for i in 0..w {
                    for j in 0..w {
                        follower[g0 + i * w + j] += wt * cb.row(0)[i] * cb.row(1)[j];
                    }
                }
            }
            elements.push(RodElement { first: e.span - p, span: e.span, lo: e.lo, hi: e.hi, quad: start..quad.len() });
        }
        Ok(Self { curve, section, elements, quad, table, follower })
    }

    /// Replaces the reference state at every quadrature point by
    /// `f(u) = (speed |X'(u)|, turning rate dΘ/du)`: the rod's stress-free
    /// shape given exactly (e.g. a leaflet's fitted curve by arc length,
    /// `geometry::leaflet::RestShape`) instead of by its own control points,
    /// so that every mesh of a leaflet has the same rest shape. The control
    /// points stay the reference curve's (the start of a solve);
    /// [`Rod::strains_at`] still measures against them.
    pub fn set_reference(&mut self, f: impl Fn(Real) -> (Real, Real)) {
        for q in self.quad.iter_mut() {
            let (speed, turn) = f(q.u);
            q.rf = PointRef { ea_over_l: self.section.ea / speed, ei_over_l: self.section.ei / speed, speed, turn };
        }
    }

    /// A straight stress-free rod from `start` along the unit direction
    /// `dir`, of length `length`, with `elements` equal elements of degree
    /// `degree` (control points at the Greville abscissae, so the
    /// parameterisation has constant speed).
    pub fn straight(
        start: Vec2,
        dir: Vec2,
        length: Real,
        degree: usize,
        elements: usize,
        section: RodSection,
    ) -> Result<Self, IgaError> {
        let kv = KnotVector::uniform(degree, elements)?;
        let d = dir.normalize();
        let ctrl = kv.greville().iter().map(|&g| start + d * (g * length)).collect();
        Rod::new(Nurbs::bspline([kv], ctrl)?, section, RodOptions::default())
    }

    /// The reference (stress-free) curve.
    pub fn curve(&self) -> &Curve<2> {
        &self.curve
    }

    /// The section.
    pub fn section(&self) -> RodSection {
        self.section
    }

    /// The degree p.
    pub fn degree(&self) -> usize {
        self.curve.knots()[0].degree()
    }

    /// Number of control points (the unknowns are 2 per control point).
    pub fn n_ctrl(&self) -> usize {
        self.curve.ctrl().len()
    }

    /// Number of elements (non-empty knot spans).
    pub fn n_elements(&self) -> usize {
        self.elements.len()
    }

    /// Control points of element `e`: p + 1 consecutive indices.
    pub fn element_ctrl(&self, e: usize) -> Range<usize> {
        let f = self.elements[e].first;
        f..f + self.degree() + 1
    }

    /// Parameter interval and knot span index of element `e`.
    pub fn element_span(&self, e: usize) -> (Real, Real, usize) {
        let el = &self.elements[e];
        (el.lo, el.hi, el.span)
    }

    /// The quadrature points (u, weight · du) of element `e`: where a later
    /// curve-to-curve contact would be evaluated.
    pub fn element_quadrature(&self, e: usize) -> impl Iterator<Item = (Real, Real)> + '_ {
        self.quad[self.elements[e].quad.clone()].iter().map(|q| (q.u, q.weight))
    }

    /// The reference control points (the stress-free state, a start for
    /// Newton).
    pub fn reference(&self) -> &[Vec2] {
        self.curve.ctrl()
    }

    /// A buffer for [`Rod::basis_at`]: R, R', R'' of the p + 1 functions.
    pub fn basis_buffer(&self) -> CurveBasis {
        CurveBasis::new(self.degree(), 2)
    }

    /// The non-zero basis functions at `u` and their first two derivatives
    /// (for distributing a point force: control point `out.first + j`
    /// receives `out.row(0)[j]` F).
    pub fn basis_at(&self, u: Real, out: &mut CurveBasis) {
        self.curve.curve_basis(u, None, out);
    }

    /// x(u) of the current control points `q` from a filled basis buffer.
    pub fn point(&self, q: &[Vec2], b: &CurveBasis) -> Vec2 {
        b.row(0).iter().enumerate().map(|(j, &r)| q[b.first + j] * r).sum()
    }

    /// x'(u) of the current control points `q` from a filled basis buffer.
    pub fn tangent(&self, q: &[Vec2], b: &CurveBasis) -> Vec2 {
        b.row(1).iter().enumerate().map(|(j, &r)| q[b.first + j] * r).sum()
    }

    /// x(u) of the current control points `q` (allocates a buffer; use
    /// [`Rod::point`] in loops).
    pub fn position(&self, q: &[Vec2], u: Real) -> Vec2 {
        let mut b = self.basis_buffer();
        self.basis_at(u, &mut b);
        self.point(q, &b)
    }

    /// Axial strain ε = |x'|/|X'| - 1 and bending strain κ - κ0 (1/mm) at
    /// `u` of the configuration `q`.
    pub fn strains_at(&self, q: &[Vec2], u: Real) -> (Real, Real) {
        let mut b = self.basis_buffer();
        self.basis_at(u, &mut b);
        let (a, bb, a0, b0) = self.derivs_cur_ref(q, &b);
        let l = a0.norm();
        let turn = |a: Vec2, b: Vec2| (a.x * b.y - a.y * b.x) / a.norm_squared();
        (a.norm() / l - 1.0, (turn(a, bb) - turn(a0, b0)) / l)
    }

    fn derivs_cur_ref(&self, q: &[Vec2], b: &CurveBasis) -> (Vec2, Vec2, Vec2, Vec2) {
        let x0 = self.curve.ctrl();
        let (mut a, mut bb, mut a0, mut b0) = (Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), Vec2::zeros());
        for j in 0..b.width() {
            a += q[b.first + j] * b.row(1)[j];
            bb += q[b.first + j] * b.row(2)[j];
            a0 += x0[b.first + j] * b.row(1)[j];
            b0 += x0[b.first + j] * b.row(2)[j];
        }
        (a, bb, a0, b0)
    }

    /// Strain energy U = ∫ EA/2 ε² + EI/2 (κ - κ0)² ds0 of `q`, N·mm.
    pub fn strain_energy(&self, q: &[Vec2]) -> Real {
        let w = self.degree() + 1;
        let mut u = 0.0;
        for el in &self.elements {
            for k in el.quad.clone() {
                let (a, b) = self.ab(q, el.first, k, w);
                u += self.quad[k].weight * point_energy(&self.quad[k].rf, a, b, false).value;
            }
        }
        u
    }

    #[inline]
    fn ab(&self, q: &[Vec2], first: usize, k: usize, w: usize) -> ([Real; 2], [Real; 2]) {
        let t = &self.table[3 * w * k..3 * w * (k + 1)];
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        for j in 0..w {
            let p = q[first + j];
            a[0] += t[w + j] * p.x;
            a[1] += t[w + j] * p.y;
            b[0] += t[2 * w + j] * p.x;
            b[1] += t[2 * w + j] * p.y;
        }
        (a, b)
    }

    /// The element residual and Jacobian of element `e` at `q` under the
    /// follower line load `follower` (N/mm): `r` (2(p+1) values, x then y
    /// per local control point) and, when given, `k` (row-major
    /// 2(p+1) × 2(p+1), `k[i][j]` = ∂r_i/∂q_j) are overwritten. Neither
    /// allocates. Point forces are not included ([`Rod::point_force_into`]).
    pub fn element_into(&self, e: usize, q: &[Vec2], follower: Real, r: &mut [Real], k: Option<&mut [Real]>) {
        self.element_into_scaled(e, q, follower, 1.0, r, k);
    }

    /// [`Rod::element_into`] with the section's stiffnesses EA and EI both
    /// multiplied by `stiffness` (a sampled leaflet modulus factor: the
    /// strain energy is linear in E; the follower load is not scaled).
    pub fn element_into_scaled(
        &self,
        e: usize,
        q: &[Vec2],
        follower: Real,
        stiffness: Real,
        r: &mut [Real],
        k: Option<&mut [Real]>,
    ) {
        // Monomorphised on the number of functions per element, so that the
        // small loops unroll: every degree a rod can have (2 to MAX_DEGREE,
        // checked by Rod::new and the knot vectors).
        const _: () = assert!(crate::iga::MAX_DEGREE == 10);
        match self.degree() + 1 {
            3 => self.element_w::<3>(e, q, follower, stiffness, r, k),
            4 => self.element_w::<4>(e, q, follower, stiffness, r, k),
            5 => self.element_w::<5>(e, q, follower, stiffness, r, k),
            6 => self.element_w::<6>(e, q, follower, stiffness, r, k),
            7 => self.element_w::<7>(e, q, follower, stiffness, r, k),
            8 => self.element_w::<8>(e, q, follower, stiffness, r, k),
            9 => self.element_w::<9>(e, q, follower, stiffness, r, k),
            10 => self.element_w::<10>(e, q, follower, stiffness, r, k),
            11 => self.element_w::<11>(e, q, follower, stiffness, r, k),
            w => unreachable!("a rod's degree is 2..=MAX_DEGREE (Rod::new, KnotVector::new), not {}", w - 1),
        }
    }

    /// [`Rod::element_into_scaled`] for W = p + 1 functions per element.
    fn element_w<const W: usize>(
        &self,
        e: usize,
        q: &[Vec2],
        follower: Real,
        stiffness: Real,
        r: &mut [Real],
        k: Option<&mut [Real]>,
    ) {
        let el = &self.elements[e];
        let mut re = [[0.0; 2]; W];
        let mut qe = [Vec2::zeros(); W];
        qe.copy_from_slice(&q[el.first..el.first + W]);
        let want_k = k.is_some();
        // Block (i, j) row-major: [xx, xy, yx, yy].
        let mut ke = [[[0.0; 4]; W]; W];
        // The Gauss points in chunks of W (one chunk at the default p + 1
        // points): per point the basis rows and T_j = H B_j; then each
        // block is accumulated over the chunk's points in a register, in
        // the order of the points, the same sums as point by point.
        let mut r1s = [[0.0; W]; W];
        let mut r2s = [[0.0; W]; W];
        let mut tjs = [[[0.0; 8]; W]; W];
        let mut start = el.quad.start;
        while start < el.quad.end {
            let end = (start + W).min(el.quad.end);
            for (m, qi) in (start..end).enumerate() {
                let t = &self.table[3 * W * qi..3 * W * (qi + 1)];
                let r1 = &mut r1s[m];
                let r2 = &mut r2s[m];
                r1.copy_from_slice(&t[W..2 * W]);
                r2.copy_from_slice(&t[2 * W..3 * W]);
                let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
                for j in 0..W {
                    a[0] += r1[j] * qe[j].x;
                    a[1] += r1[j] * qe[j].y;
                    b[0] += r2[j] * qe[j].x;
                    b[1] += r2[j] * qe[j].y;
                }
                let (_, g, hb) = point_energy_blocks(&self.quad[qi].rf, a, b, want_k);
                // Internal force: -∂U/∂q_i = -(R_i' f_a + R_i'' f_b).
                let wq = self.quad[qi].weight * stiffness;
                for i in 0..W {
                    re[i][0] -= wq * (r1[i] * g[0] + r2[i] * g[2]);
                    re[i][1] -= wq * (r1[i] * g[1] + r2[i] * g[3]);
                }
                if want_k {
                    // The internal part is Bᵀ H B with B the rows (R', R'')
                    // per coordinate: T_j = H B_j (4 x 2) once per j, from
                    // the Hessian's blocks, then the 2 x 2 block (i, j) =
                    // R_i' T_j[a] + R_i'' T_j[b], accumulated for j >= i
                    // only (H is symmetric) and mirrored after the last
                    // point.
                    let [axx, axy, ayy] = hb.aa;
                    let [bxx, bxy, byy] = hb.bb;
                    let ab = hb.ab;
                    for j in 0..W {
                        let (p1, p2) = (wq * r1[j], wq * r2[j]);
                        tjs[m][j] = [
                            p1 * axx + p2 * ab[0][0],
                            p1 * axy + p2 * ab[0][1],
                            p1 * axy + p2 * ab[1][0],
                            p1 * ayy + p2 * ab[1][1],
                            p1 * ab[0][0] + p2 * bxx,
                            p1 * ab[1][0] + p2 * bxy,
                            p1 * ab[0][1] + p2 * bxy,
                            p1 * ab[1][1] + p2 * byy,
                        ];
                    }
                }
            }
            if want_k {
                let nq = end - start;
                for i in 0..W {
                    for j in i..W {
                        let mut kb = ke[i][j];
                        for m in 0..nq {
                            let (a1, a2) = (r1s[m][i], r2s[m][i]);
                            let t = &tjs[m][j];
                            for c in 0..4 {
                                kb[c] -= a1 * t[c] + a2 * t[4 + c];
                            }
                        }
                        ke[i][j] = kb;
                    }
                }
            }
            start = end;
        }
        // Follower load: +q R_i perp(x'), perp(a) = (-a_y, a_x) = |a| n,
        // integrated once per element: Σ_j q G_ij perp(q_j).
        let gf = &self.follower[e * W * W..(e + 1) * W * W];
        for i in 0..W {
            let (mut fx, mut fy) = (0.0, 0.0);
            for j in 0..W {
                fx -= gf[i * W + j] * qe[j].y;
                fy += gf[i * W + j] * qe[j].x;
            }
            r[2 * i] = re[i][0] + follower * fx;
            r[2 * i + 1] = re[i][1] + follower * fy;
        }
        if let Some(k) = k {
            for i in 0..W {
                for j in 0..i {
                    let m = ke[j][i];
                    ke[i][j] = [m[0], m[2], m[1], m[3]];
                }
            }
            let n = 2 * W;
            for i in 0..W {
                for j in 0..W {
                    // d(q R_i perp(a))/dq_j = q G_ij [[0, -1], [1, 0]] (not
                    // symmetric: added after the mirror).
                    let (m, f) = (ke[i][j], follower * gf[i * W + j]);
                    let (r0, r1) = (2 * i * n + 2 * j, (2 * i + 1) * n + 2 * j);
                    k[r0] = m[0];
                    k[r0 + 1] = m[1] - f;
                    k[r1] = m[2] + f;
                    k[r1 + 1] = m[3];
                }
            }
        }
    }

    /// Adds the dead force `f` at x(u) to a global residual `r` (2 per
    /// control point): r_i += R_i(u) f. `b` is a scratch buffer from
    /// [`Rod::basis_buffer`].
    pub fn point_force_into(&self, f: &PointForce, b: &mut CurveBasis, r: &mut [Real]) {
        self.basis_at(f.u, b);
        for (j, &v) in b.row(0).iter().enumerate() {
            r[2 * (b.first + j)] += v * f.force.x;
            r[2 * (b.first + j) + 1] += v * f.force.y;
        }
    }

    /// Assembles the global residual (and Jacobian when `jacobian`) of all
    /// control points, no constraint applied, into `ws` (no allocation).
    /// Returns the largest |r| of a control point, N.
    pub fn assemble(&self, q: &[Vec2], loads: &RodLoads, jacobian: bool, ws: &mut RodAssembly) -> Real {
        let w = self.degree() + 1;
        let n = 2 * w;
        ws.r.fill(0.0);
        if jacobian {
            ws.jac.fill(0.0);
        }
        for e in 0..self.elements.len() {
            let first = self.elements[e].first;
            self.element_into(e, q, loads.follower, &mut ws.er, if jacobian { Some(&mut ws.ek) } else { None });
            for i in 0..n {
                ws.r[2 * first + i] += ws.er[i];
            }
            if jacobian {
                for i in 0..n {
                    for j in 0..n {
                        ws.jac[(2 * first + i, 2 * first + j)] += ws.ek[i * n + j];
                    }
                }
            }
        }
        for f in &loads.points {
            self.point_force_into(f, &mut ws.basis, ws.r.as_mut_slice());
        }
        (0..self.n_ctrl()).map(|i| (ws.r[2 * i].powi(2) + ws.r[2 * i + 1].powi(2)).sqrt()).fold(0.0, Real::max)
    }
}

/// Global buffers of one rod's assembly, sized once.
#[derive(Clone, Debug)]
pub struct RodAssembly {
    /// Residual, 2 per control point.
    pub r: DVector<Real>,
    /// Jacobian ∂r/∂q.
    pub jac: DMatrix<Real>,
    er: Vec<Real>,
    ek: Vec<Real>,
    basis: CurveBasis,
}

impl RodAssembly {
    /// Buffers for `rod`.
    pub fn new(rod: &Rod) -> Self {
        let n = 2 * rod.n_ctrl();
        let m = 2 * (rod.degree() + 1);
        Self {
            r: DVector::zeros(n),
            jac: DMatrix::zeros(n, n),
            er: vec![0.0; m],
            ek: vec![0.0; m * m],
            basis: rod.basis_buffer(),
        }
    }
}
