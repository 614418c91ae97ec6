//! Coaptation length measured continuously (model.md, "Coaptation length").
//!
//! The coaptation length is the length, along the anterior leaflet's
//! polyline, of the part of it that lies within a radius `r` (1.05 times the
//! contact gap) of the posterior leaflet's polyline. For one AL link
//! p(s) = a + s (b - a), s in [0, 1], and one PL link, the distance from
//! p(s) to the PL link is a convex function of s (the distance to a convex
//! set along a line), so the set where it is at most `r` is one interval:
//! the intersection of the AL link with the capsule of radius `r` around the
//! PL link. The union of these intervals over the PL links, times the AL
//! link's length, is that link's share. The ends of each stretch are thus
//! located on their links exactly, and the length varies continuously with
//! the node positions (format 1 first counted whole AL links by their
//! midpoints, a step function of about one link length).

use crate::{Real, Vec2};

/// The interval of s in [0, 1] where |a + s (b - a) - c| <= r (a disc), if
/// any.
fn disc_interval(a: Vec2, e: Vec2, c: Vec2, r: Real) -> Option<(Real, Real)> {
    // |w + s e|² = r², w = a - c: ee s² + 2 we s + ww - r² = 0.
    let w = a - c;
    let ee = e.norm_squared();
    let we = w.dot(&e);
    let ww = w.norm_squared() - r * r;
    if ee <= 0.0 {
        return (ww <= 0.0).then_some((0.0, 1.0));
    }
    let disc = we * we - ee * ww;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    // Stable roots of the quadratic.
    let q = -(we + we.signum() * sq);
    let (mut s0, mut s1) = if q != 0.0 { (q / ee, ww / q) } else { (-sq / ee, sq / ee) };
    if s0 > s1 {
        std::mem::swap(&mut s0, &mut s1);
    }
    Some((s0, s1))
}

/// The interval of s (unbounded) where a + s e lies in the slab
/// {x: 0 <= (x - c0)·t <= len, |(x - c0)·n| <= r} around the segment c0-c1.
fn slab_interval(a: Vec2, e: Vec2, c0: Vec2, c1: Vec2, r: Real) -> Option<(Real, Real)> {
    let d = c1 - c0;
    let len = d.norm();
    if len <= 0.0 {
        return None;
    }
    let t = d / len;
    let n = Vec2::new(-t.y, t.x);
    let mut lo = Real::NEG_INFINITY;
    let mut hi = Real::INFINITY;
    // Each constraint: alpha + s beta within [min, max].
    for (alpha, beta, min, max) in [((a - c0).dot(&t), e.dot(&t), 0.0, len), ((a - c0).dot(&n), e.dot(&n), -r, r)] {
        if beta.abs() < 1e-300 {
            if alpha < min || alpha > max {
                return None;
            }
            continue;
        }
        let (mut s0, mut s1) = ((min - alpha) / beta, (max - alpha) / beta);
        if s0 > s1 {
            std::mem::swap(&mut s0, &mut s1);
        }
        lo = lo.max(s0);
        hi = hi.min(s1);
    }
    (lo <= hi).then_some((lo, hi))
}

/// The interval of s in [0, 1] where the point a + s (b - a) lies within
/// `r` of the segment c0-c1 (the capsule around it), if any.
pub fn capsule_interval(a: Vec2, b: Vec2, c0: Vec2, c1: Vec2, r: Real) -> Option<(Real, Real)> {
    let e = b - a;
    // The capsule is convex, so its trace on the line is one interval: the
    // hull of the traces of its three convex pieces.
    let mut lo = Real::INFINITY;
    let mut hi = Real::NEG_INFINITY;
    for iv in
        [disc_interval(a, e, c0, r), disc_interval(a, e, c1, r), slab_interval(a, e, c0, c1, r)].into_iter().flatten()
    {
        lo = lo.min(iv.0);
        hi = hi.max(iv.1);
    }
    let (lo, hi) = (lo.max(0.0), hi.min(1.0));
    (lo < hi).then_some((lo, hi))
}

/// Coaptation length (mm): the length along the polyline `al` within `r` of
/// the polyline `pl`. `scratch` holds the intervals of one link (reused, so
/// the inner loop does not allocate once it has grown).
pub fn coaptation_length(al: &[Vec2], pl: &[Vec2], r: Real, scratch: &mut Vec<(Real, Real)>) -> Real {
    let mut total = 0.0;
    // Broad phase: a point within r of a PL link lies in the link's
    // bounding box grown by r (a little more, against rounding).
    let reach = r * (1.0 + 1e-9);
    for w in al.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (lo, hi) = (a.inf(&b), a.sup(&b));
        scratch.clear();
        for v in pl.windows(2) {
            let (clo, chi) = (v[0].inf(&v[1]), v[0].sup(&v[1]));
            if lo.x > chi.x + reach || hi.x < clo.x - reach || lo.y > chi.y + reach || hi.y < clo.y - reach {
                continue;
            }
            if let Some(iv) = capsule_interval(a, b, v[0], v[1], r) {
                scratch.push(iv);
            }
        }
        if scratch.is_empty() {
            continue;
        }
        scratch.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut covered = 0.0;
        let (mut cur0, mut cur1) = scratch[0];
        for &(s0, s1) in &scratch[1..] {
            if s0 > cur1 {
                covered += cur1 - cur0;
                cur0 = s0;
                cur1 = s1;
            } else {
                cur1 = cur1.max(s1);
            }
        }
        covered += cur1 - cur0;
        total += covered * (b - a).norm();
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: Real, y: Real) -> Vec2 {
        Vec2::new(x, y)
    }

    /// Brute force: the fraction of fine sample points within r.
    fn brute(al: &[Vec2], pl: &[Vec2], r: Real) -> Real {
        let n = 20000;
        let mut total = 0.0;
        for w in al.windows(2) {
            let mut inside = 0;
            for i in 0..n {
                let p = w[0] + (w[1] - w[0]) * ((i as Real + 0.5) / n as Real);
                let d = pl
                    .windows(2)
                    .map(|u| crate::mechanics::results::point_segment_distance(p, u[0], u[1]))
                    .fold(Real::INFINITY, Real::min);
                if d <= r {
                    inside += 1;
                }
            }
            total += (w[1] - w[0]).norm() * inside as Real / n as Real;
        }
        total
    }

    #[test]
    fn parallel_leaflets_coapt_over_their_overlap() {
        // AL along x = 0 from y = 0 down to -10; PL along x = 1 from -4 to -12.
        let al = [v(0.0, 0.0), v(0.0, -5.0), v(0.0, -10.0)];
        let pl = [v(1.0, -4.0), v(1.0, -12.0)];
        let mut s = Vec::new();
        // Within r = 1.05 of PL: y in [-4 - sqrt(1.05² - 1), -10], the disc
        // around (1, -4) adds sqrt(0.1025) above -4.
        let expect = 6.0 + (1.05f64 * 1.05 - 1.0).sqrt();
        let got = coaptation_length(&al, &pl, 1.05, &mut s);
        assert!((got - expect).abs() < 1e-12, "{got} vs {expect}");
        // Too far apart: nothing.
        assert_eq!(coaptation_length(&al, &pl, 0.9, &mut s), 0.0);
    }

    #[test]
    fn matches_brute_force_on_bent_chains() {
        let al = [v(-3.0, 0.0), v(0.0, -2.0), v(1.5, -5.0), v(1.2, -8.0), v(0.4, -10.0)];
        let pl = [v(4.0, 0.0), v(2.5, -3.0), v(2.2, -6.0), v(1.0, -9.0), v(-0.5, -10.5)];
        let mut s = Vec::new();
        for r in [0.5, 1.05, 1.5, 2.5] {
            let got = coaptation_length(&al, &pl, r, &mut s);
            let want = brute(&al, &pl, r);
            assert!((got - want).abs() < 2e-3, "r = {r}: {got} vs {want}");
        }
    }

    #[test]
    fn continuous_as_a_leaflet_slides() {
        // Slide PL along y in tiny steps: the length changes by tiny amounts.
        let al = [v(0.0, 0.0), v(0.0, -2.4), v(0.0, -4.8), v(0.0, -7.2)];
        let mut s = Vec::new();
        let mut last: Option<Real> = None;
        for k in 0..2000 {
            let y0 = -1.0 - 6.0 * k as Real / 2000.0;
            let pl = [v(1.0, y0), v(1.0, y0 - 10.0)];
            let c = coaptation_length(&al, &pl, 1.05, &mut s);
            if let Some(l) = last {
                assert!((c - l).abs() <= 6.0 / 2000.0 + 1e-12, "jump at step {k}: {l} -> {c}");
            }
            last = Some(c);
        }
    }
}
