//! Linear-elastic stiffness and mass of a trivariate NURBS volume: the
//! thesis's isogeometric stiffness (section 7, eqs. 13-16).
//!
//! K^e_{AB} = ∫_{Ω^e} B_Aᵀ D B_B dΩ (eq. 13) with the isotropic material
//! D_{ijkl} = λ δ_ij δ_kl + μ (δ_ik δ_jl + δ_il δ_jk) (eq. 14; λ, μ the Lamé
//! parameters), B_A the strain-displacement matrix of shape function R_A
//! (eq. 15; Voigt order xx, yy, zz, yz, xz, xy with engineering shears), and
//! the integral pulled back to the parametric element through |J|, the
//! determinant of ∂x/∂ξ (eq. 16), with Gauss-Legendre points on each knot
//! span. The thesis's typeset eq. (15) lost some entries in conversion; the
//! B used here is the standard one of Cottrell, Hughes & Bazilevs (the
//! thesis's reference \[5\]). For isotropy B_Aᵀ D B_B reduces, block (i, j),
//! to λ ∂_i R_A ∂_j R_B + μ (∂_j R_A ∂_i R_B + δ_ij ∇R_A·∇R_B), which is what
//! the kernel evaluates (a unit test checks it against B_Aᵀ D B_B).
//!
//! Unknowns: 3 displacement components per control point, dof 3A + c.

use super::knots::Element;
use super::{GaussLegendre, PatchBasis, Volume};
use crate::Real;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3};

/// An isotropic linear-elastic material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Young's modulus E, N/mm² (MPa).
    pub young: Real,
    /// Poisson's ratio ν.
    pub poisson: Real,
}

impl Material {
    /// Lamé parameters (λ, μ) = (E ν / ((1 + ν)(1 - 2ν)), E / (2(1 + ν)))
    /// (the thesis's definitions below eq. 16).
    pub fn lame(&self) -> (Real, Real) {
        let (e, nu) = (self.young, self.poisson);
        (e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu)))
    }

    /// D in Voigt notation (eq. 14), order xx, yy, zz, yz, xz, xy.
    pub fn voigt(&self) -> Matrix6<Real> {
        let (l, m) = self.lame();
        let mut d = Matrix6::zeros();
        for i in 0..3 {
            for j in 0..3 {
                d[(i, j)] = l;
            }
            d[(i, i)] = l + 2.0 * m;
            d[(i + 3, i + 3)] = m;
        }
        d
    }

    /// Stress σ = λ tr(ε) I + 2 μ ε of the strain ε.
    pub fn stress(&self, eps: &Matrix3<Real>) -> Matrix3<Real> {
        let (l, m) = self.lame();
        Matrix3::identity() * (l * eps.trace()) + eps * (2.0 * m)
    }
}

/// B_A of eq. (15) for the physical gradient `g` = ∇_x R_A (6 × 3).
pub fn strain_displacement(g: &Vector3<Real>) -> nalgebra::SMatrix<Real, 6, 3> {
    let mut b = nalgebra::SMatrix::<Real, 6, 3>::zeros();
    b[(0, 0)] = g.x;
    b[(1, 1)] = g.y;
    b[(2, 2)] = g.z;
    b[(3, 1)] = g.z;
    b[(3, 2)] = g.y;
    b[(4, 0)] = g.z;
    b[(4, 2)] = g.x;
    b[(5, 0)] = g.y;
    b[(5, 1)] = g.x;
    b
}

/// A volume with its material and quadrature: assembles eqs. 13-16.
#[derive(Clone, Debug)]
pub struct Elastic<'a> {
    /// The geometry (and the basis of the displacement field).
    pub volume: &'a Volume,
    /// The material.
    pub material: Material,
    rules: [GaussLegendre; 3],
    elements: Vec<[Element; 3]>,
}

/// Scratch for one element: the basis at a point and physical gradients.
#[derive(Clone, Debug)]
pub struct ElementWorkspace {
    basis: PatchBasis<3>,
    grad: Vec<Vector3<Real>>,
    det: Real,
}

impl<'a> Elastic<'a> {
    /// `volume` of `material`, with p + 1 Gauss points per direction and
    /// element (exact for the polynomial part of the integrand of an affine
    /// element; the standard full rule of isogeometric analysis).
    pub fn new(volume: &'a Volume, material: Material) -> Self {
        let p = volume.degrees();
        Self::with_gauss(volume, material, [p[0] + 1, p[1] + 1, p[2] + 1])
    }

    /// As [`Elastic::new`] with `gauss[d]` points in direction d.
    pub fn with_gauss(volume: &'a Volume, material: Material, gauss: [usize; 3]) -> Self {
        Self {
            volume,
            material,
            rules: std::array::from_fn(|d| GaussLegendre::new(gauss[d])),
            elements: volume.elements(),
        }
    }

    /// Number of elements.
    pub fn n_elements(&self) -> usize {
        self.elements.len()
    }

    /// Quadrature points per element.
    pub fn points_per_element(&self) -> usize {
        self.rules.iter().map(|r| r.len()).product()
    }

    /// Number of unknowns (3 per control point).
    pub fn n_dofs(&self) -> usize {
        3 * self.volume.ctrl().len()
    }

    /// A workspace for the element routines.
    pub fn workspace(&self) -> ElementWorkspace {
        ElementWorkspace {
            basis: PatchBasis::new(self.volume.degrees()),
            grad: vec![Vector3::zeros(); self.volume.n_local()],
            det: 0.0,
        }
    }

    /// Visits every quadrature point of element `e`: fills `ws` with the
    /// basis and the physical gradients ∇_x R_A and calls `f(ws, w |J|)`.
    fn for_points(&self, e: usize, ws: &mut ElementWorkspace, mut f: impl FnMut(&ElementWorkspace, Real)) {
        let el = &self.elements[e];
        let spans = [el[0].span, el[1].span, el[2].span];
        for (z, wz) in self.rules[2].on(el[2].lo, el[2].hi) {
            for (y, wy) in self.rules[1].on(el[1].lo, el[1].hi) {
                for (x, wx) in self.rules[0].on(el[0].lo, el[0].hi) {
                    self.point_gradients([x, y, z], spans, ws);
                    let det = ws.det;
                    f(ws, wx * wy * wz * det);
                }
            }
        }
    }

    /// Basis and physical gradients at `xi` on `spans`; |det ∂x/∂ξ| (eq.
    /// 16; its absolute value, so that a left-handed parameterisation
    /// integrates as well) is left in the workspace.
    fn point_gradients(&self, xi: [Real; 3], spans: [usize; 3], ws: &mut ElementWorkspace) {
        self.volume.basis_on(spans, xi, &mut ws.basis);
        let j = ws.basis.jacobian(self.volume.ctrl());
        let det = j.determinant();
        // ∇_x R = J⁻ᵀ ∇_ξ R.
        let jinv_t = j.try_inverse().unwrap_or_else(Matrix3::zeros).transpose();
        for (a, g) in ws.grad.iter_mut().enumerate() {
            let d = ws.basis.dr[a];
            *g = jinv_t * Vector3::new(d[0], d[1], d[2]);
        }
        ws.det = det.abs();
    }

    /// The stiffness of element `e` (eq. 13) into `ke` (row-major, order
    /// 3 n_local: local function A, component i at row 3A + i), and the
    /// global control points of its local functions into `index`.
    pub fn element_stiffness(&self, e: usize, ws: &mut ElementWorkspace, ke: &mut [Real], index: &mut [usize]) {
        let nl = self.volume.n_local();
        let n = 3 * nl;
        ke[..n * n].iter_mut().for_each(|v| *v = 0.0);
        let (lam, mu) = self.material.lame();
        let mut first = true;
        self.for_points(e, ws, |ws, w| {
            if first {
                index[..nl].copy_from_slice(&ws.basis.index);
                first = false;
            }
            add_point_stiffness(&ws.grad, lam * w, mu * w, ke, n);
        });
    }

    /// The stiffness of one quadrature point (eqs. 13-15 at one point):
    /// what the thesis timed "per quadrature point". Adds into `ke`.
    pub fn point_stiffness(&self, xi: [Real; 3], weight: Real, ws: &mut ElementWorkspace, ke: &mut [Real]) {
        let spans: [usize; 3] = std::array::from_fn(|d| self.volume.knots()[d].span(xi[d]));
        self.point_gradients(xi, spans, ws);
        let (lam, mu) = self.material.lame();
        let w = weight * ws.det;
        add_point_stiffness(&ws.grad, lam * w, mu * w, ke, 3 * self.volume.n_local());
    }

    /// The global stiffness matrix (dense).
    pub fn stiffness(&self) -> DMatrix<Real> {
        let n = self.n_dofs();
        let nl = self.volume.n_local();
        let mut k = DMatrix::zeros(n, n);
        let mut ws = self.workspace();
        let mut ke = vec![0.0; 9 * nl * nl];
        let mut idx = vec![0; nl];
        for e in 0..self.n_elements() {
            self.element_stiffness(e, &mut ws, &mut ke, &mut idx);
            for a in 0..nl {
                for b in 0..nl {
                    for i in 0..3 {
                        for j in 0..3 {
                            k[(3 * idx[a] + i, 3 * idx[b] + j)] += ke[(3 * a + i) * 3 * nl + 3 * b + j];
                        }
                    }
                }
            }
        }
        k
    }

    /// The consistent mass matrix M_{3A+i, 3B+j} = δ_ij ∫ ρ R_A R_B dΩ. In
    /// the crate's units (mm, N, s) the density is in N·s²/mm⁴
    /// (1 kg/m³ = 10⁻¹² N·s²/mm⁴).
    pub fn mass(&self, density: Real) -> DMatrix<Real> {
        let n = self.n_dofs();
        let mut m = DMatrix::zeros(n, n);
        let mut ws = self.workspace();
        for e in 0..self.n_elements() {
            self.for_points(e, &mut ws, |ws, w| {
                let b = &ws.basis;
                for (a, &ga) in b.index.iter().enumerate() {
                    for (c, &gc) in b.index.iter().enumerate() {
                        let v = density * w * b.r[a] * b.r[c];
                        for i in 0..3 {
                            m[(3 * ga + i, 3 * gc + i)] += v;
                        }
                    }
                }
            });
        }
        m
    }

    /// Integrates the body force `f(x)` (N/mm³) against every shape
    /// function: F_{3A+i} = ∫ R_A f_i dΩ.
    pub fn body_force(&self, f: impl Fn(Vector3<Real>) -> Vector3<Real>) -> DVector<Real> {
        let mut out = DVector::zeros(self.n_dofs());
        let mut ws = self.workspace();
        for e in 0..self.n_elements() {
            self.for_points(e, &mut ws, |ws, w| {
                let x = ws.basis.point(self.volume.ctrl());
                let fx = f(x);
                for (a, &g) in ws.basis.index.iter().enumerate() {
                    for i in 0..3 {
                        out[3 * g + i] += w * ws.basis.r[a] * fx[i];
                    }
                }
            });
        }
        out
    }

    /// Integrates the traction `t(x, n)` (N/mm², n the outward unit normal)
    /// over the face ξ_dir = start (`end == false`) or end of the domain:
    /// F_{3A+i} = ∫ R_A t_i dΓ, Gauss on each face element.
    pub fn traction(
        &self,
        dir: usize,
        end: bool,
        t: impl Fn(Vector3<Real>, Vector3<Real>) -> Vector3<Real>,
    ) -> DVector<Real> {
        let mut out = DVector::zeros(self.n_dofs());
        let mut b = PatchBasis::new(self.volume.degrees());
        let kv = &self.volume.knots()[dir];
        let (lo, hi) = kv.domain();
        let xi_f = if end { hi } else { lo };
        let span_f = kv.span(xi_f);
        let others: Vec<usize> = (0..3).filter(|&d| d != dir).collect();
        let e0 = self.volume.knots()[others[0]].elements();
        let e1 = self.volume.knots()[others[1]].elements();
        for a in &e0 {
            for c in &e1 {
                for (s, ws_) in self.rules[others[0]].on(a.lo, a.hi) {
                    for (r, wr) in self.rules[others[1]].on(c.lo, c.hi) {
                        let mut xi = [0.0; 3];
                        let mut spans = [0usize; 3];
                        xi[dir] = xi_f;
                        spans[dir] = span_f;
                        xi[others[0]] = s;
                        spans[others[0]] = a.span;
                        xi[others[1]] = r;
                        spans[others[1]] = c.span;
                        self.volume.basis_on(spans, xi, &mut b);
                        let j = b.jacobian(self.volume.ctrl());
                        let t0 = j.column(others[0]).into_owned();
                        let t1 = j.column(others[1]).into_owned();
                        let mut nrm = t0.cross(&t1);
                        let da = nrm.norm();
                        nrm /= da;
                        // Outward: against ∂x/∂ξ_dir at the start face, along it at the end.
                        let inward = j.column(dir).into_owned();
                        if (nrm.dot(&inward) > 0.0) != end {
                            nrm = -nrm;
                        }
                        let x = b.point(self.volume.ctrl());
                        let tx = t(x, nrm);
                        for (k, &g) in b.index.iter().enumerate() {
                            for i in 0..3 {
                                out[3 * g + i] += ws_ * wr * da * b.r[k] * tx[i];
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// Displacement and its gradient ∂u_i/∂x_j at `xi` for control
    /// displacements `u` (3 per control point).
    pub fn displacement_at(
        &self,
        u: &DVector<Real>,
        xi: [Real; 3],
        ws: &mut ElementWorkspace,
    ) -> (Vector3<Real>, Matrix3<Real>) {
        let spans: [usize; 3] = std::array::from_fn(|d| self.volume.knots()[d].span(xi[d]));
        self.point_gradients(xi, spans, ws);
        field(u, ws)
    }

    /// Errors of the displacement `u` against an exact solution
    /// `exact(x) = (u(x), ∇u(x))`: (L2 norm of u_h - u, energy norm
    /// √∫ (ε_h - ε):C:(ε_h - ε) dΩ), by the element quadrature.
    pub fn errors(
        &self,
        u: &DVector<Real>,
        exact: impl Fn(Vector3<Real>) -> (Vector3<Real>, Matrix3<Real>),
    ) -> (Real, Real) {
        let mut ws = self.workspace();
        let (mut l2, mut en) = (0.0, 0.0);
        for e in 0..self.n_elements() {
            self.for_points(e, &mut ws, |ws, w| {
                let x = ws.basis.point(self.volume.ctrl());
                let (uh, gh) = field(u, ws);
                let (ue, ge) = exact(x);
                l2 += w * (uh - ue).norm_squared();
                let de = gh - ge;
                let eps = (de + de.transpose()) * 0.5;
                en += w * (self.material.stress(&eps).component_mul(&eps)).sum();
            });
        }
        (l2.sqrt(), en.sqrt())
    }

    /// The volume ∫ dΩ.
    pub fn measure(&self) -> Real {
        let mut ws = self.workspace();
        let mut v = 0.0;
        for e in 0..self.n_elements() {
            self.for_points(e, &mut ws, |_, w| v += w);
        }
        v
    }
}

fn field(u: &DVector<Real>, ws: &ElementWorkspace) -> (Vector3<Real>, Matrix3<Real>) {
    let mut uu = Vector3::zeros();
    let mut g = Matrix3::zeros();
    for (a, &idx) in ws.basis.index.iter().enumerate() {
        let ua = Vector3::new(u[3 * idx], u[3 * idx + 1], u[3 * idx + 2]);
        uu += ua * ws.basis.r[a];
        g += ua * ws.grad[a].transpose();
    }
    (uu, g)
}

/// Adds one point's λ ∂_i R_A ∂_j R_B + μ (∂_j R_A ∂_i R_B + δ_ij ∇R_A·∇R_B)
/// (= B_Aᵀ D B_B, weights folded into `lam`, `mu`) to `ke` (row-major,
/// leading dimension `n`).
#[inline]
fn add_point_stiffness(grad: &[Vector3<Real>], lam: Real, mu: Real, ke: &mut [Real], n: usize) {
    for (a, ga) in grad.iter().enumerate() {
        for (b, gb) in grad.iter().enumerate() {
            let dot = mu * ga.dot(gb);
            let row = 3 * a * n + 3 * b;
            for i in 0..3 {
                for j in 0..3 {
                    let mut v = lam * ga[i] * gb[j] + mu * ga[j] * gb[i];
                    if i == j {
                        v += dot;
                    }
                    ke[row + i * n + j] += v;
                }
            }
        }
    }
}

/// Solves K u = f with the displacement components `prescribed` (dof,
/// value) imposed, by Cholesky of the free block (K symmetric positive
/// definite once the rigid motions are held). `None` when that block is
/// not positive definite (too few constraints).
pub fn solve_constrained(k: &DMatrix<Real>, f: &DVector<Real>, prescribed: &[(usize, Real)]) -> Option<DVector<Real>> {
    let n = k.nrows();
    let mut fixed = vec![None; n];
    for &(d, v) in prescribed {
        fixed[d] = Some(v);
    }
    let free: Vec<usize> = (0..n).filter(|&d| fixed[d].is_none()).collect();
    let mut u = DVector::from_fn(n, |d, _| fixed[d].unwrap_or(0.0));
    let kf = DMatrix::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let ku = k * &u;
    let rhs = DVector::from_fn(free.len(), |i, _| f[free[i]] - ku[free[i]]);
    let sol = kf.cholesky()?.solve(&rhs);
    for (i, &d) in free.iter().enumerate() {
        u[d] = sol[i];
    }
    Some(u)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isotropic_kernel_is_b_transpose_d_b() {
        let m = Material { young: 3.0, poisson: 0.27 };
        let (l, mu) = m.lame();
        let ga = Vector3::new(0.3, -1.1, 0.7);
        let gb = Vector3::new(-0.4, 0.2, 0.9);
        let full = strain_displacement(&ga).transpose() * m.voigt() * strain_displacement(&gb);
        let mut ke = vec![0.0; 36];
        add_point_stiffness(&[ga, gb], l, mu, &mut ke, 6);
        for i in 0..3 {
            for j in 0..3 {
                assert!((ke[i * 6 + 3 + j] - full[(i, j)]).abs() < 1e-14);
            }
        }
    }
}
