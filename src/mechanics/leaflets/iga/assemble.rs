//! The isogeometric leaflets' share of the network assembly: the rods
//! (stretching, bending, follower pressure, [`crate::iga::rod`]), the
//! penalty contact of the curves at the Gauss points
//! ([`crate::mechanics::curve_contact`]), the clearance between the curves
//! and the pressure forces of a cycle's work.

use super::{IgaLeaflets, IgaScratch};
use crate::mechanics::assembly::Asm;
use crate::mechanics::curve_contact::{self, CurveState};
use crate::{Real, Vec2};
use nalgebra::Matrix2;

impl IgaLeaflets {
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
    pub(super) fn assemble_rods(&self, x: &[Vec2], dp: Real, asm: &mut Asm, s: &mut IgaScratch, early: bool) {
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
        self.g1_assemble(x, asm, s, jac);
        self.contact_assemble(asm, s, self.contact.gap, jac, !early);
    }

    /// The tangent-continuity penalty at every interior station
    /// ([`g1_penalty`]), × the modulus scale.
    fn g1_assemble(&self, x: &[Vec2], asm: &mut Asm, s: &IgaScratch, jac: bool) {
        for side in 0..2 {
            let q = &s.q[side];
            for g in self.g1[side].iter() {
                let t = g.ctrl;
                let nodes = [self.ctrl[side][t[0]], self.ctrl[side][t[1]], self.ctrl[side][t[2]]];
                let lambda = x[g.lambda_node as usize].x;
                let (f, k) = g1_penalty(q[t[0]], q[t[1]], q[t[2]], g.k_over_n2 * self.modulus_scale, lambda, jac);
                for n in 0..3 {
                    asm.force_ctrl(nodes[n], f[n]);
                }
                if jac {
                    asm.element_ctrl(&nodes, |i, j| {
                        let b = &k[i][j];
                        [b[(0, 0)], b[(1, 0)], b[(0, 1)], b[(1, 1)]]
                    });
                }
            }
        }
    }

    /// The penalty contact of the curves at the Gauss points of each (the
    /// matrix with the normal's rotation when `rotation`).
    fn contact_assemble(&self, asm: &mut Asm, s: &mut IgaScratch, gap: Real, jac: bool, rotation: bool) {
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
        asm: &mut Asm,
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
    pub fn gauss_closer_than(&self, x: &[Vec2], limit: Real) -> bool {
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

    /// The pressure forces on the control points at `x` (N): the follower
    /// load dp w per unit current length along the atrial normal,
    /// distributed by the basis (for the work of the pressure in a cycle).
    pub fn rod_pressure_forces(&self, x: &[Vec2], dp: Real, out: &mut Vec<(u32, Vec2)>) {
        for side in 0..2 {
            let q = self.control_points(side, x);
            let tab = &self.quad[side];
            let follower = dp * self.width_mm * self.normal_sign[side];
            // Gauss weight per unit parameter: ds0 / |X'|.
            for k in 0..tab.len() {
                let wdu = tab.ds0[k] / self.ref_speed[side];
                let a = tab.tangent(k, &q);
                let f = Vec2::new(-a.y, a.x) * (follower * wdu);
                for (j, &r) in tab.r(k).iter().enumerate() {
                    out.push((self.ctrl[side][tab.first[k] + j], f * r));
                }
            }
        }
    }
}

/// The tangent-continuity (G1) penalty at a station's C0 knot: with the
/// control polygon's legs u = s - a and v = b - s on either side of the
/// station s, the augmented Lagrangian λ c + k/2 c² with c = u × v (zero
/// exactly when the legs are parallel, whatever the rotation), λ the
/// joint's multiplier and k = k_g / (|u0| |v0|)² (`k`, so that for small
/// kinks φ the penalty is k_g φ²/2 in the leg lengths at rest).
/// Returns the forces on (a, s, b) and, with `jac`, their derivatives:
/// ∂f_n/∂x_m = -k ∇_n c ∇_m cᵀ - (k c + λ) ∂²c/∂x_n∂x_m, the bilinear c's
/// second derivatives being ±J, J = [[0, 1], [-1, 0]].
#[inline]
pub fn g1_penalty(a: Vec2, s: Vec2, b: Vec2, k: Real, lambda: Real, jac: bool) -> ([Vec2; 3], [[Matrix2<Real>; 3]; 3]) {
    let u = s - a;
    let v = b - s;
    let c = u.x * v.y - u.y * v.x;
    let du = Vec2::new(v.y, -v.x);
    let dv = Vec2::new(-u.y, u.x);
    let g = [-du, du - dv, dv];
    let m = -(k * c + lambda);
    let f = [g[0] * m, g[1] * m, g[2] * m];
    let mut kk = [[Matrix2::zeros(); 3]; 3];
    if jac {
        let j = Matrix2::new(0.0, 1.0, -1.0, 0.0);
        let z = Matrix2::zeros();
        let h = [[z, j, -j], [j.transpose(), z, j], [-j.transpose(), j.transpose(), z]];
        for n in 0..3 {
            for mm in 0..3 {
                kk[n][mm] = -k * (g[n] * g[mm].transpose()) + h[n][mm] * m;
            }
        }
    }
    (f, kk)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g1_penalty_jacobian_matches_central_differences() {
        let x0 = [Vec2::new(0.0, 0.0), Vec2::new(0.31, 0.07), Vec2::new(0.55, 0.21)];
        let (k, lambda) = (7.0, -1.3);
        let (_, jac) = g1_penalty(x0[0], x0[1], x0[2], k, lambda, true);
        let h = 1e-6;
        for m in 0..3 {
            for c in 0..2 {
                let mut xp = x0;
                let mut xm = x0;
                xp[m][c] += h;
                xm[m][c] -= h;
                let (fp, _) = g1_penalty(xp[0], xp[1], xp[2], k, lambda, false);
                let (fm, _) = g1_penalty(xm[0], xm[1], xm[2], k, lambda, false);
                for n in 0..3 {
                    let fd = (fp[n] - fm[n]) / (2.0 * h);
                    for r in 0..2 {
                        assert!(
                            (fd[r] - jac[n][m][(r, c)]).abs() < 1e-7,
                            "n {n} m {m} r {r} c {c}: {} vs {}",
                            fd[r],
                            jac[n][m][(r, c)]
                        );
                    }
                }
            }
        }
    }
}
