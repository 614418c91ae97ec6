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

/// atan(t) to about one unit in the last place: Moshier's Cephes `atan`
/// (range reduction at tan(3 pi / 8) and 0.66, then t + t z P(z) / Q(z)
/// with z = t²). Half the time of the C library's `atan2`, which was a
/// tenth of a Monte Carlo sample (perf, the reference valve).
#[inline]
fn atan(t: Real) -> Real {
    const P: [Real; 5] = [
        -8.750_608_600_031_904e-1,
        -1.615_753_718_733_365e1,
        -7.500_855_792_314_705e1,
        -1.228_866_684_490_136e2,
        -6.485_021_904_942_025e1,
    ];
    const Q: [Real; 5] = [
        2.485_846_490_142_306_3e1,
        1.650_270_098_316_988_6e2,
        4.328_810_604_912_902_7e2,
        4.853_903_996_359_137e2,
        1.945_506_571_482_614e2,
    ];
    // tan(3 pi / 8) and the low bits of pi / 2 beyond its double.
    const T3P8: Real = 2.414_213_562_373_095;
    const MOREBITS: Real = 6.123_233_995_736_766e-17;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    let a = t.abs();
    let (x, y0, more) = if a > T3P8 {
        (-1.0 / a, FRAC_PI_2, MOREBITS)
    } else if a > 0.66 {
        ((a - 1.0) / (a + 1.0), FRAC_PI_4, 0.5 * MOREBITS)
    } else {
        (a, 0.0, 0.0)
    };
    let z = x * x;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    let r = y0 + (x * (z * p / q) + x) + more;
    if t.is_sign_negative() { -r } else { r }
}

/// atan2(y, x) in (-pi, pi] from `atan` (Cephes), with the C library's signs at
/// x = 0 and y = ±0.
#[inline]
pub fn atan2(y: Real, x: Real) -> Real {
    use std::f64::consts::{FRAC_PI_2, PI};
    if x > 0.0 {
        atan(y / x)
    } else if x < 0.0 {
        atan(y / x) + PI.copysign(y)
    } else if x == 0.0 && y != 0.0 {
        FRAC_PI_2.copysign(y)
    } else if x == 0.0 {
        // atan2(±0, -0) = ±pi, atan2(±0, +0) = ±0.
        if x.is_sign_negative() { PI.copysign(y) } else { y }
    } else {
        y.atan2(x)
    }
}

/// The wrapped angle change dphi = phi - phi0 of the joint and d phi / d x
/// for (a, i, b), with u = xi - xa, v = xb - xi.
#[inline]
fn bend_angle(u: Vec2, v: Vec2, phi0: Real) -> (Real, [Vec2; 3]) {
    let phi = atan2(u.x * v.y - u.y * v.x, u.dot(&v));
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

/// Distance from `p` to the segment a-b.
pub fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> Real {
    let e = b - a;
    let ee = e.norm_squared();
    let s = if ee > 0.0 { ((p - a).dot(&e) / ee).clamp(0.0, 1.0) } else { 0.0 };
    (p - a - e * s).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`atan2`] against the C library over every quadrant, the branch
    /// points of the range reduction and the signed zeros.
    #[test]
    fn atan2_matches_the_c_library() {
        let mut worst: Real = 0.0;
        for i in 0..200_001 {
            let a = -std::f64::consts::PI + i as Real * (std::f64::consts::TAU / 200_000.0);
            for r in [1e-3, 0.7, 1.0, 13.0] {
                let (y, x) = (r * a.sin(), r * a.cos());
                let (got, want) = (atan2(y, x), y.atan2(x));
                worst = worst.max((got - want).abs() / want.abs().max(1e-300));
            }
        }
        assert!(worst < 4.0 * Real::EPSILON, "worst relative error {worst:e}");
        for t in [0.66, 0.660_000_000_1, 2.414_213_562_373_095, 2.414_213_562_4, 1e-300, 1e300] {
            for (y, x) in [(t, 1.0), (-t, 1.0), (t, -1.0), (-t, -1.0), (1.0, t), (1.0, -t)] {
                let (got, want) = (atan2(y, x), y.atan2(x));
                assert!((got - want).abs() <= 2.0 * Real::EPSILON * want.abs(), "atan2({y}, {x}) = {got}, not {want}");
            }
        }
        for (y, x) in
            [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0), (1.0, 0.0), (-1.0, -0.0), (0.0, -2.0), (-0.0, -2.0)]
        {
            let (got, want) = (atan2(y, x), Real::atan2(y, x));
            assert!(
                got == want && got.is_sign_negative() == want.is_sign_negative(),
                "atan2({y}, {x}) = {got}, not {want}"
            );
        }
        assert!(atan2(Real::NAN, 1.0).is_nan() && atan2(1.0, Real::NAN).is_nan());
    }
}
