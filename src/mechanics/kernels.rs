//! Element kernels: forces on the element's nodes and their derivatives.
//! Each returns the force on every node and the blocks d f_n / d x_m.

use crate::{Real, Vec2};
use nalgebra::Matrix2;

/// Forces on the three nodes of an element and their derivatives
/// `k[n][m] = d f_n / d x_m`.
pub type Element3 = ([Vec2; 3], [[Matrix2<Real>; 3]; 3]);

/// d(F u)/d x_b for an axial member from a to b: with u the unit vector,
/// l its length, F the tension and k = dF/dl,
/// K = k u uᵀ + (F / l) (I - u uᵀ) (the geometric stiffness in the second
/// term keeps a taut chorda stiff across its direction).
#[inline]
pub fn axial_stiffness(u: Vec2, l: Real, f: Real, k: Real) -> Matrix2<Real> {
    let uu = u * u.transpose();
    uu * k + (Matrix2::identity() - uu) * (f / l)
}

/// g(w) = d(angle of w)/dw = J w / |w|², J the counter-clockwise rotation.
#[inline]
fn dangle(w: Vec2) -> Vec2 {
    Vec2::new(-w.y, w.x) / w.norm_squared()
}

/// d g(w) / d w = J / |w|² - 2 J w wᵀ / |w|⁴.
#[inline]
fn ddangle(w: Vec2) -> Matrix2<Real> {
    let n2 = w.norm_squared();
    let j = Matrix2::new(0.0, -1.0, 1.0, 0.0);
    j / n2 - (j * w) * w.transpose() * (2.0 / (n2 * n2))
}

/// The wrapped angle change dphi = phi - phi0 of the joint and d phi / d x
/// for (a, i, b), with u = xi - xa, v = xb - xi.
#[inline]
fn bend_angle(u: Vec2, v: Vec2, phi0: Real) -> (Real, [Vec2; 3]) {
    let phi = (u.x * v.y - u.y * v.x).atan2(u.dot(&v));
    let mut dphi = phi - phi0;
    // Wrap to (-pi, pi].
    let tau = std::f64::consts::TAU;
    if dphi > std::f64::consts::PI {
        dphi -= tau;
    } else if dphi <= -std::f64::consts::PI {
        dphi += tau;
    }
    let gu = dangle(u);
    let gv = dangle(v);
    (dphi, [gu, -gu - gv, gv])
}

/// The forces of [`bending`] alone (the residual without the Jacobian).
#[inline]
pub fn bending_force(xa: Vec2, xi: Vec2, xb: Vec2, kb: Real, phi0: Real) -> [Vec2; 3] {
    let (dphi, g) = bend_angle(xi - xa, xb - xi, phi0);
    let m = -kb * dphi;
    [g[0] * m, g[1] * m, g[2] * m]
}

/// Rotational spring at joint `xi` between links (xa→xi) and (xi→xb):
/// energy kb (phi - phi0)² / 2, phi the signed turning angle (model.md,
/// "Bending"). Returns the forces on (a, i, b) and their derivatives.
#[inline(always)]
pub fn bending(xa: Vec2, xi: Vec2, xb: Vec2, kb: Real, phi0: Real) -> ([Vec2; 3], [[Matrix2<Real>; 3]; 3]) {
    let u = xi - xa;
    let v = xb - xi;
    // dphi/dx for a, i, b.
    let (dphi, g) = bend_angle(u, v, phi0);
    let m = -kb * dphi;
    let f = [g[0] * m, g[1] * m, g[2] * m];
    let hu = ddangle(u);
    let hv = ddangle(v);
    // d g_n / d x_m.
    let z = Matrix2::zeros();
    let dg = [[-hu, hu, z], [hu, -hu + hv, -hv], [z, -hv, hv]];
    let mut k = [[Matrix2::zeros(); 3]; 3];
    for n in 0..3 {
        for mm in 0..3 {
            k[n][mm] = -kb * (g[n] * g[mm].transpose()) + dg[n][mm] * m;
        }
    }
    (f, k)
}

/// Penalty contact of node `p` with the link (a, b) of the other leaflet
/// (model.md, "Contact"): when the distance d from p to the closest point
/// c = a + s (b - a) is below the gap g, a force k_c (g - d) along c→p acts on
/// p, and its opposite is shared by a and b as (1 - s, s). Returns `None`
/// when not in contact; otherwise the forces on (p, a, b) and, if asked,
/// their derivatives.
#[inline(always)]
pub fn contact(p: Vec2, a: Vec2, b: Vec2, gap: Real, kc: Real, jacobian: bool) -> Option<Element3> {
    let e = b - a;
    let ee = e.norm_squared();
    let w = p - a;
    let s_raw = if ee > 0.0 { w.dot(&e) / ee } else { 0.0 };
    let interior = s_raw > 0.0 && s_raw < 1.0;
    let s = s_raw.clamp(0.0, 1.0);
    let q = w - e * s;
    let d = q.norm();
    // Active up to and including d == g (within a relative 1e-12): leaflets
    // that just touch, as in a reference geometry built at the gap, stiffen
    // the Newton matrix as a chorda at exactly its rest length does.
    if d > gap * (1.0 + 1e-12) || d == 0.0 {
        return None;
    }
    let n = q / d;
    let fp = n * (kc * (gap - d).max(0.0));
    let f = [fp, -fp * (1.0 - s), -fp * s];
    let mut k = [[Matrix2::zeros(); 3]; 3];
    if jacobian {
        let id = Matrix2::identity();
        // ds/dx for (p, a, b); zero at the ends of the link.
        let ds = if interior {
            let dn_dp = e;
            let dn_da = -(e + w);
            let dn_db = w;
            let dd_da = -e * 2.0;
            let dd_db = e * 2.0;
            [dn_dp / ee, (dn_da - dd_da * s) / ee, (dn_db - dd_db * s) / ee]
        } else {
            [Vec2::zeros(); 3]
        };
        // dq/dx = [I, -(1-s) I, -s I] - e dsᵀ.
        let dq = [id - e * ds[0].transpose(), -id * (1.0 - s) - e * ds[1].transpose(), -id * s - e * ds[2].transpose()];
        let mmat = (id * ((gap - d) / d) - (n * n.transpose()) * (gap / d)) * kc;
        for m in 0..3 {
            let dfp = mmat * dq[m];
            k[0][m] = dfp;
            k[1][m] = -dfp * (1.0 - s) + fp * ds[m].transpose();
            k[2][m] = -dfp * s - fp * ds[m].transpose();
        }
    }
    Some((f, k))
}
