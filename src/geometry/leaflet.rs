//! A leaflet as a chain of links from its annulus hinge to its free edge.

use super::bspline::BSpline;
use crate::{Real, Vec2};

/// The most control points a leaflet fit uses. Up to this many digitised
/// points the cubic fit interpolates them (the least-squares fit with zero
/// residual); beyond it the fit smooths, which is what clicked echo points
/// need and still resolves any chain of up to ~20 links.
pub const MAX_FIT_CONTROL_POINTS: usize = 24;

/// The nodes of a leaflet with `links` links from digitised `points`
/// (hinge first).
///
/// Exactly `links + 1` points are taken as the nodes themselves. Any other
/// count is fitted by a clamped cubic B-spline on chord-length parameters
/// (least squares, [`MAX_FIT_CONTROL_POINTS`]) and resampled to `links`
/// links of equal arc length; the hinge and the free edge are kept exactly.
pub fn resample_leaflet(points: &[Vec2], links: usize) -> Vec<Vec2> {
    if points.len() == links + 1 {
        return points.to_vec();
    }
    let spline = BSpline::fit(points, 3, points.len().min(MAX_FIT_CONTROL_POINTS));
    let mut nodes = spline.resample_equal_arc(links);
    nodes[0] = points[0];
    nodes[links] = points[points.len() - 1];
    nodes
}

/// Signed turning angle (rad) from link `u` to link `v`: positive when `v`
/// turns counter-clockwise from `u`.
pub fn turning_angle(u: Vec2, v: Vec2) -> Real {
    (u.x * v.y - u.y * v.x).atan2(u.dot(&v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_resamples_exactly() {
        let a = Vec2::new(-14.0, 0.0);
        let b = Vec2::new(4.0, -12.0);
        // Unevenly spaced points on the segment.
        let ts = [0.0, 0.07, 0.2, 0.5, 0.55, 0.9, 1.0];
        let pts: Vec<Vec2> = ts.iter().map(|&t| a + (b - a) * t).collect();
        let nodes = resample_leaflet(&pts, 10);
        assert_eq!(nodes.len(), 11);
        for (k, n) in nodes.iter().enumerate() {
            let exact = a + (b - a) * (k as Real / 10.0);
            assert!((n - exact).norm() < 1e-6, "node {k}: {n:?} vs {exact:?}");
        }
    }

    #[test]
    fn circular_arc_resamples_to_equal_arcs() {
        // 23 points (uneven) on an arc of radius 20 mm over 70 degrees.
        let r = 20.0;
        let (t0, t1) = (0.2_f64, 0.2 + 70f64.to_radians());
        let m = 23;
        let pts: Vec<Vec2> = (0..m)
            .map(|k| {
                let s = k as Real / (m - 1) as Real;
                let s = s + 0.02 * (s * std::f64::consts::PI * 3.0).sin() * s * (1.0 - s);
                let t = t0 + (t1 - t0) * s;
                Vec2::new(r * t.cos(), r * t.sin())
            })
            .collect();
        let nodes = resample_leaflet(&pts, 10);
        for (k, n) in nodes.iter().enumerate() {
            let t = t0 + (t1 - t0) * k as Real / 10.0;
            let exact = Vec2::new(r * t.cos(), r * t.sin());
            assert!((n - exact).norm() < 1e-6, "node {k}: err {}", (n - exact).norm());
        }
    }

    #[test]
    fn exact_count_is_kept() {
        let pts = vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(3.0, -1.0)];
        assert_eq!(resample_leaflet(&pts, 2), pts);
    }

    #[test]
    fn turning_sign() {
        let u = Vec2::new(1.0, 0.0);
        assert!((turning_angle(u, Vec2::new(0.0, 1.0)) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!(turning_angle(u, Vec2::new(1.0, -1.0)) < 0.0);
    }
}
