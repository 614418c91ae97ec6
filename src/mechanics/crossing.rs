//! Whether the leaflets pass through each other: the geometric tests
//! behind each leaflet model's crossing test (model.md, "Contact"):
//! proper intersection of two segments, the first crossing of two
//! polylines, a step's sampled curves ([`CrossScratch`]) and the link
//! chains' pairs of links.

use crate::{Real, Vec2};

/// The sampled curves of a crossing test of sampled leaflets (the
/// isogeometric ones), at the start and the end of a step (kept in the
/// workspace: no allocation per trial point), with the positions they were
/// sampled at: the start of a step is sampled once for all its trial
/// points, and an accepted trial point's curves are the next step's start.
#[derive(Clone, Debug, Default)]
pub struct CrossScratch {
    /// The polylines at the start of the step.
    pub p0: [Vec<Vec2>; 2],
    /// The polylines at its end.
    pub p1: [Vec<Vec2>; 2],
    at0: Vec<Vec2>,
    at1: Vec<Vec2>,
}

impl CrossScratch {
    /// Samples the curves with `sample` at the start `x0` (unless they are
    /// those of the last start or end) and the end `x1` of a step.
    pub fn sample(&mut self, sample: impl Fn(&[Vec2], &mut [Vec<Vec2>; 2]), x0: &[Vec2], x1: &[Vec2]) {
        if self.at0.as_slice() != x0 {
            if self.at1.as_slice() == x0 {
                std::mem::swap(&mut self.p0, &mut self.p1);
                std::mem::swap(&mut self.at0, &mut self.at1);
            } else {
                sample(x0, &mut self.p0);
                self.at0.clear();
                self.at0.extend_from_slice(x0);
            }
        }
        sample(x1, &mut self.p1);
        self.at1.clear();
        self.at1.extend_from_slice(x1);
    }
}

/// The crossing test on two curves sampled as polylines (the isogeometric
/// leaflets' polylines) at the start
/// `p0` and the end `p1` of a step: a sample point's path through the
/// other polyline, or polylines that cross at the end and not at the start.
/// The first sample of each (the hinge) does not move.
pub fn polylines_cross_on_step(p0: &[Vec<Vec2>; 2], p1: &[Vec<Vec2>; 2]) -> bool {
    let cross = |p: &[Vec<Vec2>; 2]| first_crossing(&p[0], &p[1]).is_some();
    if cross(p1) && !cross(p0) {
        return true;
    }
    for side in 0..2 {
        let (o0, o1) = (&p0[1 - side], &p1[1 - side]);
        // Broad phase: the other polyline's box over the step.
        let (olo, ohi) = o0
            .iter()
            .chain(o1.iter())
            .fold((Vec2::repeat(Real::INFINITY), Vec2::repeat(Real::NEG_INFINITY)), |(lo, hi), p| {
                (lo.inf(p), hi.sup(p))
            });
        for k in 1..p0[side].len() {
            let (a, b) = (p0[side][k], p1[side][k]);
            if (b - a).norm_squared() < 1e-24 {
                continue;
            }
            let (lo, hi) = (a.inf(&b), a.sup(&b));
            if hi.x < olo.x || lo.x > ohi.x || hi.y < olo.y || lo.y > ohi.y {
                continue;
            }
            for j in 0..o0.len() - 1 {
                let (la, lb) = (
                    o0[j].inf(&o0[j + 1]).inf(&o1[j]).inf(&o1[j + 1]),
                    o0[j].sup(&o0[j + 1]).sup(&o1[j]).sup(&o1[j + 1]),
                );
                if hi.x < la.x || lo.x > lb.x || hi.y < la.y || lo.y > lb.y {
                    continue;
                }
                if segments_intersect(a, b, o1[j], o1[j + 1]) || segments_intersect(a, b, o0[j], o0[j + 1]) {
                    return true;
                }
            }
        }
    }
    false
}

/// The first pair of segments (i of `a`, j of `b`) of two polylines that
/// properly intersect.
pub fn first_crossing(a: &[Vec2], b: &[Vec2]) -> Option<(usize, usize)> {
    let bbox = |p: &[Vec2]| {
        p.iter().fold((Vec2::repeat(Real::INFINITY), Vec2::repeat(Real::NEG_INFINITY)), |(lo, hi), q| {
            (lo.inf(q), hi.sup(q))
        })
    };
    let (blo, bhi) = bbox(b);
    let (alo, ahi) = bbox(a);
    for i in 0..a.len().saturating_sub(1) {
        let (lo, hi) = (a[i].inf(&a[i + 1]), a[i].sup(&a[i + 1]));
        if hi.x < blo.x || lo.x > bhi.x || hi.y < blo.y || lo.y > bhi.y {
            continue;
        }
        for j in 0..b.len().saturating_sub(1) {
            let (l2, h2) = (b[j].inf(&b[j + 1]), b[j].sup(&b[j + 1]));
            if h2.x < alo.x || l2.x > ahi.x || h2.y < alo.y || l2.y > ahi.y {
                continue;
            }
            if hi.x < l2.x || lo.x > h2.x || hi.y < l2.y || lo.y > h2.y {
                continue;
            }
            if segments_intersect(a[i], a[i + 1], b[j], b[j + 1]) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Whether a link of one chain properly intersects a link of the other.
pub fn links_cross(chains: &[Vec<u32>; 2], x: &[Vec2]) -> bool {
    chains[0].windows(2).any(|a| {
        chains[1]
            .windows(2)
            .any(|b| segments_intersect(x[a[0] as usize], x[a[1] as usize], x[b[0] as usize], x[b[1] as usize]))
    })
}

/// Proper intersection of segments p0-p1 and a-b (touching ends excluded).
pub fn segments_intersect(p0: Vec2, p1: Vec2, a: Vec2, b: Vec2) -> bool {
    let cross = |u: Vec2, v: Vec2| u.x * v.y - u.y * v.x;
    let d1 = cross(b - a, p0 - a);
    let d2 = cross(b - a, p1 - a);
    let d3 = cross(p1 - p0, a - p0);
    let d4 = cross(p1 - p0, b - p0);
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}
