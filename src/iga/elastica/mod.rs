//! Independent reference solutions of the planar elastica, to verify the
//! isogeometric rod: the closed form of the inextensible cantilever under a
//! dead end load (Bisshopp & Drucker 1945, elliptic integrals by Carlson's
//! symmetric forms), and a shooting solution of the extensible elastica's
//! ODE (Kirchhoff rod, the same constitutive law as [`super::rod`]) under a
//! dead end force and a follower line load, integrated by RK4 from the free
//! end to the clamp.
//!
//! Equations (s0 reference arc length from the clamp, θ tangent angle, N
//! the internal force vector, m = EI (θ' - κ0) the bending moment):
//! θ' = κ0 + m/EI, m' = -λ N·t⊥, N' = -q λ t⊥, x' = λ t, with
//! t = (cos θ, sin θ), t⊥ = (-sin θ, cos θ), stretch λ = 1 + N·t/EA, and
//! at the free end N = F, m = 0. These follow from the rod's energy
//! EA/2 (λ - 1)² + EI/2 (θ' - κ0)² by variation (the Euler-Lagrange
//! equations of `rod::kernel`).
//!
//! [`leaflet`] extends the shooting to the valve's leaflets: the rod on the
//! fitted leaflet curve with a free hinge, the follower pressure and
//! chordae at interior stations, the continuum reference of the rod study
//! (docs/iga.md, "The leaflets against a continuum reference").

use crate::{Real, Vec2};

pub mod leaflet;
pub mod study;

/// Carlson's R_F(x, y, z) by duplication, relative error ~1e-16.
pub fn carlson_rf(x: Real, y: Real, z: Real) -> Real {
    let (mut x, mut y, mut z) = (x, y, z);
    loop {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * sy + sy * sz + sz * sx;
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        let a = (x + y + z) / 3.0;
        let (dx, dy) = (1.0 - x / a, 1.0 - y / a);
        let dz = -(dx + dy);
        if dx.abs().max(dy.abs()).max(dz.abs()) < 1e-4 {
            let e2 = dx * dy - dz * dz;
            let e3 = dx * dy * dz;
            return (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / a.sqrt();
        }
    }
}

/// Carlson's R_D(x, y, z) by duplication, relative error ~1e-16.
pub fn carlson_rd(x: Real, y: Real, z: Real) -> Real {
    let (mut x, mut y, mut z) = (x, y, z);
    let mut sum = 0.0;
    let mut fac = 1.0;
    loop {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * sy + sy * sz + sz * sx;
        sum += fac / (sz * (z + lam));
        fac *= 0.25;
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        let a = 0.2 * (x + y + 3.0 * z);
        let (dx, dy, dz) = (1.0 - x / a, 1.0 - y / a, 1.0 - z / a);
        if dx.abs().max(dy.abs()).max(dz.abs()) < 1e-4 {
            let ea = dx * dy;
            let eb = dz * dz;
            let ec = ea - eb;
            let ed = ea - 6.0 * eb;
            let ee = ed + ec + ec;
            let series = 1.0
                + ed * (-3.0 / 14.0 + 9.0 / 88.0 * ed - 9.0 / 52.0 * dz * ee)
                + dz * (ee / 6.0 + dz * (-9.0 / 22.0 * ec + dz * 3.0 / 26.0 * ea));
            return 3.0 * sum + fac * series / (a * a.sqrt());
        }
    }
}

/// Incomplete elliptic integral of the first kind F(φ, k) (modulus k).
pub fn elliptic_f(phi: Real, k: Real) -> Real {
    let (s, c) = phi.sin_cos();
    s * carlson_rf(c * c, 1.0 - k * k * s * s, 1.0)
}

/// Incomplete elliptic integral of the second kind E(φ, k).
pub fn elliptic_e(phi: Real, k: Real) -> Real {
    let (s, c) = phi.sin_cos();
    let (cc, q) = (c * c, 1.0 - k * k * s * s);
    s * carlson_rf(cc, q, 1.0) - k * k * s * s * s * carlson_rd(cc, q, 1.0) / 3.0
}

/// The inextensible cantilever (clamped horizontally at the origin, length
/// L) under a dead load P perpendicular to it at the free end, in closed
/// form: with α = L √(P/EI), the tip rotation ψ solves
/// α = K(k) - F(φ1, k), k² = (1 + sin ψ)/2, sin φ1 = 1/(k√2); the tip sits
/// at x = √(2 EI sin ψ / P) along the beam and y = L - 2 √(EI/P)
/// (E(k) - E(φ1, k)) across it, in the direction of the load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipLoadElastica {
    /// Tip rotation ψ, rad.
    pub tip_angle: Real,
    /// Tip coordinate along the undeformed beam, as a fraction of L.
    pub x_over_l: Real,
    /// Tip deflection in the direction of the load, as a fraction of L.
    pub y_over_l: Real,
}

/// [`TipLoadElastica`] for the load parameter α² = P L²/EI (> 0).
pub fn tip_load_elastica(alpha2: Real) -> TipLoadElastica {
    let alpha = alpha2.sqrt();
    let pi2 = std::f64::consts::FRAC_PI_2;
    let f = |psi: Real| {
        let k = ((1.0 + psi.sin()) / 2.0).sqrt();
        let phi1 = (1.0 / (k * 2f64.sqrt())).asin();
        (k, phi1, elliptic_f(pi2, k) - elliptic_f(phi1, k))
    };
    // α(ψ) grows from 0 to ∞ on (0, π/2): bisection.
    let (mut lo, mut hi) = (0.0, pi2);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid).2 < alpha {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-16 {
            break;
        }
    }
    let psi = 0.5 * (lo + hi);
    let (k, phi1, _) = f(psi);
    TipLoadElastica {
        tip_angle: psi,
        x_over_l: (2.0 * psi.sin()).sqrt() / alpha,
        y_over_l: 1.0 - 2.0 / alpha * (elliptic_e(pi2, k) - elliptic_e(phi1, k)),
    }
}

/// A cantilever for the shooting reference: clamped at the origin with
/// tangent angle `clamp_angle`, reference length `length`, reference
/// curvature `kappa0` (constant), section EA (infinite for an inextensible
/// rod) and EI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cantilever {
    /// Reference length, mm.
    pub length: Real,
    /// EA, N (`Real::INFINITY`: inextensible).
    pub ea: Real,
    /// EI, N·mm².
    pub ei: Real,
    /// Reference curvature κ0, 1/mm.
    pub kappa0: Real,
    /// Tangent angle at the clamp, rad.
    pub clamp_angle: Real,
    /// Dead force at the free end, N.
    pub tip_force: Vec2,
    /// Follower line load per unit current length, N/mm, along t⊥.
    pub follower: Real,
}

/// The shooting solution: tip, energy, and the clamp's reactions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticaSolution {
    /// Tip position, mm.
    pub tip: Vec2,
    /// Tip tangent angle, rad.
    pub tip_angle: Real,
    /// Strain energy ∫ N_t²/(2EA) + m²/(2EI) ds0, N·mm.
    pub energy: Real,
    /// Bending moment at the clamp, N·mm.
    pub clamp_moment: Real,
    /// Mismatch of the clamp angle after shooting, rad.
    pub mismatch: Real,
}

/// State (θ, N_x, N_y, m, x, y, U) and its derivative along s0.
fn rhs(c: &Cantilever, y: &[Real; 7]) -> [Real; 7] {
    let (s, co) = y[0].sin_cos();
    let n = Vec2::new(y[1], y[2]);
    let t = Vec2::new(co, s);
    let tp = Vec2::new(-s, co);
    let nt = n.dot(&t);
    let lam = if c.ea.is_finite() { 1.0 + nt / c.ea } else { 1.0 };
    let m = y[3];
    let f = tp * (c.follower * lam);
    let du = if c.ea.is_finite() { nt * nt / (2.0 * c.ea) } else { 0.0 } + m * m / (2.0 * c.ei);
    [c.kappa0 + m / c.ei, -f.x, -f.y, -lam * n.dot(&tp), lam * t.x, lam * t.y, du]
}

/// Integrates from the tip (s0 = L, angle `tip_angle`) to the clamp in
/// `steps` RK4 steps; returns the state at the clamp.
fn shoot(c: &Cantilever, tip_angle: Real, steps: usize) -> [Real; 7] {
    let mut y = [tip_angle, c.tip_force.x, c.tip_force.y, 0.0, 0.0, 0.0, 0.0];
    let h = -c.length / steps as Real;
    let add = |y: &[Real; 7], k: &[Real; 7], a: Real| -> [Real; 7] { std::array::from_fn(|i| y[i] + a * k[i]) };
    for _ in 0..steps {
        let k1 = rhs(c, &y);
        let k2 = rhs(c, &add(&y, &k1, 0.5 * h));
        let k3 = rhs(c, &add(&y, &k2, 0.5 * h));
        let k4 = rhs(c, &add(&y, &k3, h));
        for i in 0..7 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    y
}

/// The cantilever's equilibrium by shooting on the tip angle (secant
/// iterations from `guess`, the tip angle of a nearby solution, e.g. the
/// previous load step; the loads are ramped in `ramp` steps so that the
/// physical branch is followed), `steps` RK4 steps along the rod.
pub fn shoot_cantilever(c: &Cantilever, guess: Real, ramp: usize, steps: usize) -> ElasticaSolution {
    let mut angle = guess;
    let mut sol = None;
    for r in 1..=ramp.max(1) {
        let f = r as Real / ramp.max(1) as Real;
        let cr = Cantilever { tip_force: c.tip_force * f, follower: c.follower * f, ..*c };
        let g = |a: Real| shoot(&cr, a, steps)[0] - cr.clamp_angle;
        let (mut a0, mut a1) = (angle, angle + 1e-3);
        let (mut g0, mut g1) = (g(a0), g(a1));
        for _ in 0..100 {
            if g1.abs() < 1e-15 || g1 == g0 || (a1 - a0).abs() < 1e-15 * (1.0 + a1.abs()) {
                break;
            }
            let a2 = a1 - g1 * (a1 - a0) / (g1 - g0);
            a0 = a1;
            g0 = g1;
            a1 = a2;
            g1 = g(a1);
        }
        angle = a1;
        sol = Some((cr, a1, g1));
    }
    let (cr, a, mismatch) = sol.expect("at least one ramp step");
    let y = shoot(&cr, a, steps);
    // The ODE ran from the tip (at the origin) to the clamp: shift so that
    // the clamp is at the origin.
    ElasticaSolution { tip: Vec2::new(-y[4], -y[5]), tip_angle: a, energy: -y[6], clamp_moment: y[3], mismatch }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elliptic_integrals_match_known_values() {
        let pi2 = std::f64::consts::FRAC_PI_2;
        assert!((elliptic_f(pi2, 0.0) - pi2).abs() < 1e-15);
        assert!((elliptic_e(pi2, 0.0) - pi2).abs() < 1e-15);
        assert!((elliptic_e(pi2, 1.0) - 1.0).abs() < 1e-14);
        // K(1/√2) = Γ(1/4)² / (4 √π) = 1.854 074 677 301 372.
        assert!((elliptic_f(pi2, 0.5f64.sqrt()) - 1.854_074_677_301_372).abs() < 1e-14);
        // E(1/√2) = 1.350 643 881 047 675.
        assert!((elliptic_e(pi2, 0.5f64.sqrt()) - 1.350_643_881_047_675).abs() < 1e-14);
    }

    #[test]
    fn small_loads_give_the_linear_beam() {
        // δ = P L³ / (3 EI) for a small load: α² = 1e-4 gives δ/L = α²/3.
        let s = tip_load_elastica(1e-4);
        assert!((s.y_over_l - 1e-4 / 3.0).abs() < 1e-9, "{}", s.y_over_l);
        assert!((s.tip_angle - 0.5e-4).abs() < 1e-9);
    }

    #[test]
    fn shooting_reproduces_the_closed_form() {
        // Inextensible, α² = 5: the shooting ODE against the elliptic form.
        let c = Cantilever {
            length: 2.0,
            ea: Real::INFINITY,
            ei: 0.3,
            kappa0: 0.0,
            clamp_angle: 0.0,
            tip_force: Vec2::new(0.0, -5.0 * 0.3 / 4.0),
            follower: 0.0,
        };
        let s = shoot_cantilever(&c, 0.0, 4, 4000);
        let e = tip_load_elastica(5.0);
        assert!((s.tip.x / 2.0 - e.x_over_l).abs() < 1e-11, "{} vs {}", s.tip.x / 2.0, e.x_over_l);
        assert!((-s.tip.y / 2.0 - e.y_over_l).abs() < 1e-11, "{} vs {}", -s.tip.y / 2.0, e.y_over_l);
        assert!((-s.tip_angle - e.tip_angle).abs() < 1e-11);
        assert!(s.mismatch.abs() < 1e-13);
    }
}
