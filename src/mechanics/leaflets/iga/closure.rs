//! The closure measures on the isogeometric curves (docs/iga.md): the
//! coaptation length and the prolapse, and the folded-station test of a
//! flail leaflet.

use super::IgaLeaflets;
use crate::iga::CurveBasis;
use crate::mechanics::curve_contact::{self, Closest, CurveState};
use crate::{Real, Vec2};

impl IgaLeaflets {
    /// Coaptation length and prolapse measured on the curves at `x`
    /// (docs/iga.md): the length along the AL curve within 1.05 g of the
    /// PL curve, and the highest point of either curve between its first
    /// station and its free edge above the hinge line, toward the atrium.
    pub fn curve_closure(&self, x: &[Vec2], factor: Real) -> (Real, Real) {
        let q = [self.control_points(0, x), self.control_points(1, x)];
        let coapt = self.coaptation(&q, factor * self.contact.gap);
        (coapt, self.prolapse(&q))
    }

    /// The distance from `p` to curve `side` (capped at `cap`) and its
    /// unit vector from the curve to `p`.
    fn distance(&self, side: usize, cs: &CurveState, p: Vec2, cap: Real) -> (Real, Vec2) {
        match curve_contact::closest_point(&self.poly[side], cs, p, cap) {
            Some(Closest { d, x, .. }) if d > 0.0 => (d, (p - x) / d),
            Some(_) => (0.0, Vec2::zeros()),
            None => (cap, Vec2::zeros()),
        }
    }

    /// Coaptation on the curves within `reach` (see [`IgaLeaflets::curve_closure`]).
    ///
    /// The distance d(u) from x_AL(u) to the PL curve is sampled along AL
    /// at spacings below a quarter of `reach`, with its derivative
    /// d'(u) = n·x_AL'(u) (the closest point is stationary). Each sample
    /// interval's crossings of d = reach are located by bisection-Newton on
    /// the true distance: one where the samples straddle `reach`, two
    /// where they do not but the cubic Hermite interpolant of d dips
    /// across it and the true d at its extremum confirms. The covered
    /// stretches' arc lengths (Gauss, 5 points) add up. Away from PL
    /// (d above twice the reach) nothing is computed: d is 1-Lipschitz in
    /// arc length, so it cannot come within the reach inside an interval.
    fn coaptation(&self, q: &[Vec<Vec2>; 2], reach: Real) -> Real {
        let rod = &self.rods[0];
        let mut dist = DistanceAlong::new(self, q, 3.0 * reach);
        let mut total = 0.0;
        for e in 0..rod.n_elements() {
            let (lo, hi, _) = rod.element_span(e);
            let span = e;
            let len = dist.arc(lo, hi);
            let m = ((4.0 * len / reach).ceil() as usize).clamp(4, 4096);
            let mut prev = (lo, dist.eval(lo, span));
            for k in 1..=m {
                let u = lo + (hi - lo) * k as Real / m as Real;
                let cur = (u, dist.eval(u, span));
                let ((a, (da, ga)), (b, (db, gb))) = (prev, cur);
                prev = cur;
                if da >= 2.0 * reach && db >= 2.0 * reach {
                    continue;
                }
                let (ia, ib) = (da <= reach, db <= reach);
                if ia != ib {
                    let c = dist.root(a, b, da - reach, reach, span);
                    total += if ia { dist.arc(a, c) } else { dist.arc(c, b) };
                    continue;
                }
                // Same side at both ends: a dip (or bump) across the reach
                // inside? At the extrema of the cubic Hermite interpolant.
                let h = b - a;
                let (m0, m1) = (ga * h, gb * h);
                let herm = |t: Real| {
                    let (t2, t3) = (t * t, t * t * t);
                    da * (2.0 * t3 - 3.0 * t2 + 1.0)
                        + m0 * (t3 - 2.0 * t2 + t)
                        + db * (-2.0 * t3 + 3.0 * t2)
                        + m1 * (t3 - t2)
                };
                // p'(t) = qa t² + qb t + qc.
                let qa = 6.0 * (da - db) + 3.0 * (m0 + m1);
                let qb = -6.0 * (da - db) - 4.0 * m0 - 2.0 * m1;
                let qc = m0;
                let mut ext = [Real::NAN; 2];
                if qa.abs() > 1e-300 {
                    let disc = qb * qb - 4.0 * qa * qc;
                    if disc >= 0.0 {
                        let sq = disc.sqrt();
                        ext = [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)];
                    }
                } else if qb.abs() > 1e-300 {
                    ext[0] = -qc / qb;
                }
                let mut split = None;
                for t in ext {
                    if t > 0.0 && t < 1.0 && (herm(t) <= reach) != ia {
                        let um = a + t * h;
                        let (dm, _) = dist.eval(um, span);
                        if (dm <= reach) != ia {
                            split = Some((um, dm));
                            break;
                        }
                    }
                }
                match split {
                    None if ia => total += dist.arc(a, b),
                    None => {}
                    Some((um, dm)) => {
                        let c0 = dist.root(a, um, da - reach, reach, span);
                        let c1 = dist.root(um, b, dm - reach, reach, span);
                        total += if ia { dist.arc(a, c0) + dist.arc(c1, b) } else { dist.arc(c0, c1) };
                    }
                }
            }
        }
        total
    }

    /// The highest point above the hinge line (see [`IgaLeaflets::curve_closure`]):
    /// per leaflet, h(u) = (x(u) - hinge_AL)·n̂ sampled on [ξ_1, 1] (four
    /// points per element and the ends), its best sample refined by
    /// bisection-Newton on h'(u) = x'(u)·n̂ between its neighbours.
    fn prolapse(&self, q: &[Vec<Vec2>; 2]) -> Real {
        let h0 = q[0][0];
        let t = q[1][0] - h0;
        let mut nrm = Vec2::new(-t.y, t.x);
        if nrm.y < 0.0 {
            nrm = -nrm;
        }
        let nrm = nrm / nrm.norm().max(1e-300);
        let mut best = Real::NEG_INFINITY;
        for side in 0..2 {
            let rod = &self.rods[side];
            let mut cb = CurveBasis::new(rod.degree(), 2);
            let u1 = self.stations[side].get(1).copied().unwrap_or(1.0);
            let mut us = vec![u1];
            for e in 0..rod.n_elements() {
                let (lo, hi, _) = rod.element_span(e);
                for k in 0..=4 {
                    let u = lo + (hi - lo) * k as Real / 4.0;
                    if u > u1 {
                        us.push(u);
                    }
                }
            }
            us.sort_by(|a, b| a.total_cmp(b));
            us.dedup();
            let mut cs = CurveState::default();
            cs.update(&self.poly[side], &q[side]);
            let pc = &self.poly[side];
            let h = |u: Real, _: &mut CurveBasis| {
                let e = pc.elems.partition_point(|el| el.1 < u).min(pc.elems.len() - 1);
                let (x, d1, d2) = cs.eval(pc, e, u);
                ((x - h0).dot(&nrm), d1.dot(&nrm), d2.dot(&nrm))
            };
            let hs: Vec<Real> = us.iter().map(|&u| h(u, &mut cb).0).collect();
            let (kbest, &hb) =
                hs.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap_or((0, &Real::NEG_INFINITY));
            let mut side_best = hb;
            // Refine an interior maximum: h' changes sign around it.
            for (lo, hi) in [(kbest.saturating_sub(1), kbest), (kbest, (kbest + 1).min(us.len() - 1))] {
                if lo == hi {
                    continue;
                }
                let (mut a, mut b) = (us[lo], us[hi]);
                let (ga, gb) = (h(a, &mut cb).1, h(b, &mut cb).1);
                if !(ga > 0.0 && gb < 0.0) {
                    continue;
                }
                let mut u = 0.5 * (a + b);
                for _ in 0..60 {
                    let (hv, g, g2) = h(u, &mut cb);
                    side_best = side_best.max(hv);
                    if g == 0.0 || (b - a) < 1e-15 {
                        break;
                    }
                    if g > 0.0 {
                        a = u;
                    } else {
                        b = u;
                    }
                    let mut un = u - g / g2;
                    if !(g2 < 0.0 && un > a && un < b) {
                        un = 0.5 * (a + b);
                    }
                    if un == u {
                        break;
                    }
                    u = un;
                }
                side_best = side_best.max(h(u, &mut cb).0);
            }
            best = best.max(side_best);
        }
        best
    }

    /// The station polyline's folded joint (a turn by more than
    /// `limit` rad from its reference), worst first: (side, station).
    pub fn folded_station(&self, leaflet_nodes: &[Vec<u32>; 2], x: &[Vec2], limit: Real) -> Option<(usize, usize)> {
        let mut worst: Option<(Real, usize, usize)> = None;
        for side in 0..2 {
            let nodes = &leaflet_nodes[side];
            for k in 1..nodes.len().saturating_sub(1) {
                let u = x[nodes[k] as usize] - x[nodes[k - 1] as usize];
                let v = x[nodes[k + 1] as usize] - x[nodes[k] as usize];
                let phi = (u.x * v.y - u.y * v.x).atan2(u.dot(&v));
                let mut d = (phi - self.station_phi0[side][k - 1]).abs();
                if d > std::f64::consts::PI {
                    d = std::f64::consts::TAU - d;
                }
                if d > limit && worst.is_none_or(|(w, _, _)| d > w) {
                    worst = Some((d, side, k));
                }
            }
        }
        worst.map(|(_, s, k)| (s, k))
    }
}

/// The distance from points of the AL curve to the PL curve, for
/// [`IgaLeaflets::coaptation`].
struct DistanceAlong<'a> {
    me: &'a IgaLeaflets,
    q: &'a [Vec<Vec2>; 2],
    states: [CurveState; 2],
    ca: CurveBasis,
    cap: Real,
    rule: crate::iga::GaussLegendre,
}

impl<'a> DistanceAlong<'a> {
    fn new(me: &'a IgaLeaflets, q: &'a [Vec<Vec2>; 2], cap: Real) -> Self {
        let mut states = [CurveState::default(), CurveState::default()];
        for side in 0..2 {
            states[side].update(&me.poly[side], &q[side]);
        }
        Self {
            me,
            q,
            states,
            ca: CurveBasis::new(me.rods[0].degree(), 2),
            cap,
            rule: crate::iga::GaussLegendre::new(5),
        }
    }

    /// d(u) (capped) and d'(u) = n·x_AL'(u), u on AL's element `e`.
    fn eval(&mut self, u: Real, e: usize) -> (Real, Real) {
        let (x, d1, _) = self.states[0].eval(&self.me.poly[0], e, u);
        let (d, n) = self.me.distance(1, &self.states[1], x, self.cap);
        (d, n.dot(&d1))
    }

    /// Arc length of the AL curve over [a, b] (5-point Gauss).
    fn arc(&mut self, a: Real, b: Real) -> Real {
        let rod = &self.me.rods[0];
        let mut s = 0.0;
        for (u, w) in self.rule.on(a, b) {
            rod.basis_at(u, &mut self.ca);
            s += w * rod.tangent(&self.q[0], &self.ca).norm();
        }
        s
    }

    /// The crossing of d = reach between x0 and x1 (f0 = d(x0) - reach,
    /// opposite in sign to d(x1) - reach): Newton on d with bisection.
    fn root(&mut self, mut x0: Real, mut x1: Real, mut f0: Real, reach: Real, span: usize) -> Real {
        let width = (x1 - x0).abs();
        let mut x = 0.5 * (x0 + x1);
        for _ in 0..80 {
            let (d, g) = self.eval(x, span);
            let f = d - reach;
            if f == 0.0 || (x1 - x0).abs() < 1e-13 * width {
                break;
            }
            if (f < 0.0) == (f0 < 0.0) {
                x0 = x;
                f0 = f;
            } else {
                x1 = x;
            }
            let (l, r) = (x0.min(x1), x0.max(x1));
            let mut xn = x - f / g;
            if !(g != 0.0 && xn > l && xn < r) {
                xn = 0.5 * (x0 + x1);
            }
            if xn == x {
                break;
            }
            x = xn;
        }
        x
    }
}
