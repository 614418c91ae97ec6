//! The pointwise energy of the planar Kirchhoff rod and its first and second
//! derivatives with respect to the curve's first two parametric derivatives
//! a = x'(u), b = x''(u): everything the element needs, since x' and x''
//! are linear in the control points.
//!
//! Per unit parameter (so that Σ_q w_q f(a_q, b_q) is the strain energy):
//!
//! f(a, b) = EA/(2L) (|a| - L)² + EI/(2L) (a×b/|a|² - τ0)²,
//!
//! with L = |X'(u)| the reference speed and τ0 = X'×X''/|X'|² the
//! reference turning rate dΘ/du. The first term is EA/2 ε² L with the axial
//! strain ε = |x'|/|X'| - 1 (the link chain's k_a (l - L0) in the limit);
//! the second EI/2 (κ - κ0)² L with κ = dθ/ds0 = (a×b/|a|²)/L the change of
//! the tangent angle per unit reference length (the link chain's
//! k_b (φ - φ0)² / 2 with k_b = EI/Lm, in the limit).

use crate::Real;
use nalgebra::{Matrix4, Vector4};

/// Value, gradient and Hessian of f with respect to (a_x, a_y, b_x, b_y).
#[derive(Clone, Copy, Debug)]
pub struct PointEnergy {
    /// f, N·mm per unit parameter.
    pub value: Real,
    /// ∂f/∂(a, b).
    pub grad: Vector4<Real>,
    /// ∂²f/∂(a, b)².
    pub hess: Matrix4<Real>,
}

/// The section constants and reference state at one quadrature point.
#[derive(Clone, Copy, Debug)]
pub struct PointRef {
    /// EA / L, N per unit parameter.
    pub ea_over_l: Real,
    /// EI / L, N·mm² per unit parameter.
    pub ei_over_l: Real,
    /// L = |X'|, mm per unit parameter.
    pub speed: Real,
    /// τ0 = X'×X''/|X'|², rad per unit parameter.
    pub turn: Real,
}

/// The Hessian of f in its 2 × 2 blocks (a before b): the 10 distinct
/// entries, without the structural zeros of ∇²s and ∇²c.
#[derive(Clone, Copy, Debug)]
pub struct HessianBlocks {
    /// ∂²f/∂a² (symmetric): [xx, xy, yy].
    pub aa: [Real; 3],
    /// ∂²f/∂a∂b: `ab[i][j]` = ∂²f/∂a_i∂b_j.
    pub ab: [[Real; 2]; 2],
    /// ∂²f/∂b² (symmetric): [xx, xy, yy].
    pub bb: [Real; 3],
}

/// f, its gradient (a_x, a_y, b_x, b_y) and, when `hessian`, its Hessian
/// in blocks (zero otherwise): the element's kernel.
///
/// Stretching c1/2 (|a| - L)²: gradient c1 (|a| - L) u, Hessian
/// c1 [u uᵀ + (|a| - L)/|a| (I - u uᵀ)] with u = a/|a|. Bending c2/2 h²,
/// h = c/s - τ0, c = a×b, s = a·a: gradient c2 h ∇h with
/// ∇_a h = (b_y, -b_x)/s - 2a c/s², ∇_b h = (-a_y, a_x)/s, Hessian
/// c2 (∇h ∇hᵀ + h ∇²h) with
/// ∇²h = ∇²c/s - (∇c∇sᵀ + ∇s∇cᵀ)/s² - c∇²s/s² + 2c∇s∇sᵀ/s³, whose
/// b-b block is zero (c is linear in b, s does not depend on it), whose
/// a-b block is J/s - 2a ∇_b cᵀ/s² (J = ∂²c/∂a∂b = [[0, 1], [-1, 0]]) and
/// whose a-a block is -(∇_a c 2aᵀ + 2a ∇_a cᵀ)/s² - 2c/s² I + 8c a aᵀ/s³.
#[inline]
pub fn point_energy_blocks(
    rf: &PointRef,
    a: [Real; 2],
    b: [Real; 2],
    hessian: bool,
) -> (Real, [Real; 4], HessianBlocks) {
    let s = a[0] * a[0] + a[1] * a[1];
    let la = s.sqrt();
    let c1 = rf.ea_over_l;
    let d = la - rf.speed;
    let ua = [a[0] / la, a[1] / la];
    let c2 = rf.ei_over_l;
    let c = a[0] * b[1] - a[1] * b[0];
    let h = c / s - rf.turn;
    let value = 0.5 * c1 * d * d + 0.5 * c2 * h * h;
    let inv_s = 1.0 / s;
    let cs2 = c * inv_s * inv_s;
    // ∇c and ∇h; ∇s = (2a, 0).
    let gca = [b[1], -b[0]];
    let gcb = [-a[1], a[0]];
    let gha = [gca[0] * inv_s - 2.0 * a[0] * cs2, gca[1] * inv_s - 2.0 * a[1] * cs2];
    let ghb = [gcb[0] * inv_s, gcb[1] * inv_s];
    let (fs, fb) = (c1 * d, c2 * h);
    let grad = [fs * ua[0] + fb * gha[0], fs * ua[1] + fb * gha[1], fb * ghb[0], fb * ghb[1]];
    let mut hb = HessianBlocks { aa: [0.0; 3], ab: [[0.0; 2]; 2], bb: [0.0; 3] };
    if hessian {
        let t = d / la;
        let st = c1 * (1.0 - t);
        let sd = c1 * t;
        // c2 h ∇²h, a-a block: -(2/s²)(gca aᵀ + a gcaᵀ) - 2c/s² I + 8c a aᵀ/s³.
        let k1 = -2.0 * fb * inv_s * inv_s;
        let k2 = 8.0 * fb * cs2 * inv_s;
        let kd = -2.0 * fb * cs2;
        let hxx = k1 * 2.0 * gca[0] * a[0] + kd + k2 * a[0] * a[0];
        let hxy = k1 * (gca[0] * a[1] + a[0] * gca[1]) + k2 * a[0] * a[1];
        let hyy = k1 * 2.0 * gca[1] * a[1] + kd + k2 * a[1] * a[1];
        hb.aa = [
            st * ua[0] * ua[0] + sd + c2 * gha[0] * gha[0] + hxx,
            st * ua[0] * ua[1] + c2 * gha[0] * gha[1] + hxy,
            st * ua[1] * ua[1] + sd + c2 * gha[1] * gha[1] + hyy,
        ];
        // a-b block: c2 ∇_a h ∇_b hᵀ + c2 h (J/s - 2a ∇_b cᵀ/s²).
        let fj = fb * inv_s;
        for i in 0..2 {
            for j in 0..2 {
                hb.ab[i][j] = c2 * gha[i] * ghb[j] + k1 * a[i] * gcb[j];
            }
        }
        hb.ab[0][1] += fj;
        hb.ab[1][0] -= fj;
        hb.bb = [c2 * ghb[0] * ghb[0], c2 * ghb[0] * ghb[1], c2 * ghb[1] * ghb[1]];
    }
    (value, grad, hb)
}

/// f and its derivatives at (a, b); the Hessian only when `hessian`
/// ([`point_energy_blocks`] as full vectors and matrices).
pub fn point_energy(rf: &PointRef, a: [Real; 2], b: [Real; 2], hessian: bool) -> PointEnergy {
    let (value, g, hb) = point_energy_blocks(rf, a, b, hessian);
    let [axx, axy, ayy] = hb.aa;
    let [bxx, bxy, byy] = hb.bb;
    let ab = hb.ab;
    #[rustfmt::skip]
    let hess = Matrix4::new(
        axx, axy, ab[0][0], ab[0][1],
        axy, ayy, ab[1][0], ab[1][1],
        ab[0][0], ab[1][0], bxx, bxy,
        ab[0][1], ab[1][1], bxy, byy,
    );
    PointEnergy { value, grad: Vector4::new(g[0], g[1], g[2], g[3]), hess }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_central_differences() {
        let rf = PointRef { ea_over_l: 3.0, ei_over_l: 0.7, speed: 1.3, turn: 0.4 };
        let x = [0.9, -0.4, 0.3, 1.1];
        let e = point_energy(&rf, [x[0], x[1]], [x[2], x[3]], true);
        let h = 1e-6;
        for i in 0..4 {
            let mut xp = x;
            let mut xm = x;
            xp[i] += h;
            xm[i] -= h;
            let ep = point_energy(&rf, [xp[0], xp[1]], [xp[2], xp[3]], true);
            let em = point_energy(&rf, [xm[0], xm[1]], [xm[2], xm[3]], true);
            let fd = (ep.value - em.value) / (2.0 * h);
            assert!((fd - e.grad[i]).abs() < 1e-7, "grad {i}: {fd} vs {}", e.grad[i]);
            for j in 0..4 {
                let fd = (ep.grad[j] - em.grad[j]) / (2.0 * h);
                assert!((fd - e.hess[(j, i)]).abs() < 1e-6, "hess {j},{i}: {fd} vs {}", e.hess[(j, i)]);
            }
        }
    }
}
