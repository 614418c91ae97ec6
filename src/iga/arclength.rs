//! The arc-length parameter of a NURBS curve and its inverse: s(u) =
//! ∫_{u0}^{u} |x'(v)| dv by Gauss-Legendre on sub-intervals of every knot
//! span, u(s) by safeguarded Newton. The valve model names leaflet points
//! `AL:k` as the k-th of `links + 1` points equally spaced in arc length;
//! on an isogeometric leaflet they are `u_at_fraction(k / links)`.

use super::nurbs::CurveBasis;
use super::{Curve, GaussLegendre};
use crate::Real;

/// Gauss points per sub-interval.
const GAUSS_POINTS: usize = 10;

/// A table of (u, s) at the break points of a fine partition of each knot
/// span, for evaluating s(u) and its inverse to ~1e-13 relative.
#[derive(Clone, Debug)]
pub struct ArcLength<const D: usize> {
    curve: Curve<D>,
    us: Vec<Real>,
    ss: Vec<Real>,
    rule: GaussLegendre,
}

impl<const D: usize> ArcLength<D> {
    /// The map of `curve`, each knot span cut into `sub` (≥ 1) pieces.
    pub fn new(curve: &Curve<D>, sub: usize) -> Self {
        let rule = GaussLegendre::new(GAUSS_POINTS);
        let mut me = Self { curve: curve.clone(), us: Vec::new(), ss: Vec::new(), rule };
        let (u0, _) = curve.domain();
        me.us.push(u0);
        me.ss.push(0.0);
        for e in curve.knots()[0].elements() {
            for k in 1..=sub.max(1) {
                let a = *me.us.last().unwrap_or(&u0);
                let b = e.lo + (e.hi - e.lo) * k as Real / sub.max(1) as Real;
                let l = me.integrate(a, b);
                me.us.push(b);
                me.ss.push(me.ss.last().unwrap_or(&0.0) + l);
            }
        }
        me
    }

    /// |x'(u)|, the speed of the parameterisation.
    pub fn speed(&self, u: Real) -> Real {
        let mut b = CurveBasis::new(self.curve.knots()[0].degree(), 1);
        self.speed_with(u, &mut b)
    }

    /// [`ArcLength::speed`] with the caller's basis buffer (no allocation).
    fn speed_with(&self, u: Real, b: &mut CurveBasis) -> Real {
        self.curve.curve_basis(u, None, b);
        let mut d = nalgebra::SVector::<Real, D>::zeros();
        for (j, &r) in b.row(1).iter().enumerate() {
            d += self.curve.ctrl()[b.first + j] * r;
        }
        d.norm()
    }

    fn integrate(&self, a: Real, b: Real) -> Real {
        let mut cb = CurveBasis::new(self.curve.knots()[0].degree(), 1);
        self.integrate_with(a, b, &mut cb)
    }

    /// [`ArcLength::integrate`] with the caller's basis buffer.
    fn integrate_with(&self, a: Real, b: Real, cb: &mut CurveBasis) -> Real {
        self.rule.on(a, b).map(|(u, w)| w * self.speed_with(u, cb)).sum()
    }

    /// Total length of the curve.
    pub fn total(&self) -> Real {
        *self.ss.last().unwrap_or(&0.0)
    }

    /// s(u), the arc length from the start to `u` (clamped to the domain).
    pub fn s_of_u(&self, u: Real) -> Real {
        let (lo, hi) = self.curve.domain();
        let u = u.clamp(lo, hi);
        let j = self.us.partition_point(|&v| v <= u).clamp(1, self.us.len() - 1);
        self.ss[j - 1] + self.integrate(self.us[j - 1], u)
    }

    /// u(s), the parameter at arc length `s` (clamped to [0, total]).
    pub fn u_of_s(&self, s: Real) -> Real {
        let total = self.total();
        let s = s.clamp(0.0, total);
        let j = self.ss.partition_point(|&v| v <= s).clamp(1, self.ss.len() - 1);
        let (mut lo, mut hi) = (self.us[j - 1], self.us[j]);
        let base = self.ss[j - 1];
        let seg = (self.ss[j] - base).max(Real::MIN_POSITIVE);
        let mut u = lo + (hi - lo) * ((s - base) / seg).clamp(0.0, 1.0);
        // One basis buffer for the whole inversion (the same values as a
        // fresh one per evaluation).
        let mut cb = CurveBasis::new(self.curve.knots()[0].degree(), 1);
        for _ in 0..60 {
            let f = base + self.integrate_with(self.us[j - 1], u, &mut cb) - s;
            if f.abs() <= 1e-14 * total.max(1.0) {
                break;
            }
            if f > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let mut un = u - f / self.speed_with(u, &mut cb).max(Real::MIN_POSITIVE);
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

    /// u at the fraction `t` ∈ [0, 1] of the total length.
    pub fn u_at_fraction(&self, t: Real) -> Real {
        self.u_of_s(t * self.total())
    }

    /// The parameters of `count + 1` points equally spaced in arc length,
    /// ends included (`AL:0` … `AL:count` of a leaflet with `count` links).
    pub fn equal_stations(&self, count: usize) -> Vec<Real> {
        let (lo, hi) = self.curve.domain();
        let n = count.max(1);
        let mut out: Vec<Real> = (0..=n).map(|k| self.u_at_fraction(k as Real / n as Real)).collect();
        out[0] = lo;
        out[n] = hi;
        out
    }
}
