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
    stations_on_fit(points, links)
}

/// The nodes of a leaflet of `links` links from its digitised `points`
/// (hinge first), as the leaflet model places them: with `on_fit` (the
/// isogeometric leaflet) the stations on the fitted curve
/// ([`stations_on_fit`]), also when the points are exactly the link
/// chain's nodes; otherwise the link chain of [`resample_leaflet`].
pub fn leaflet_nodes(points: &[Vec2], links: usize, on_fit: bool) -> Vec<Vec2> {
    if on_fit { stations_on_fit(points, links) } else { resample_leaflet(points, links) }
}

/// The smooth leaflet through digitised `points` (hinge first): the clamped
/// cubic B-spline on chord-length parameters with up to
/// [`MAX_FIT_CONTROL_POINTS`] control points (it interpolates up to that
/// many points). The link chain is resampled on it, and the isogeometric
/// leaflet takes it as its reference geometry.
pub fn fitted_curve(points: &[Vec2]) -> BSpline {
    BSpline::fit(points, 3, points.len().min(MAX_FIT_CONTROL_POINTS))
}

/// `links + 1` points equally spaced in arc length along
/// [`fitted_curve`], the hinge and the free edge kept exactly.
pub fn stations_on_fit(points: &[Vec2], links: usize) -> Vec<Vec2> {
    let mut nodes = fitted_curve(points).resample_equal_arc(links);
    nodes[0] = points[0];
    nodes[links] = points[points.len() - 1];
    nodes
}

/// The reference curve of an isogeometric leaflet of `degree` p with
/// `elements` uniform elements: the B-spline X_h on the knots
/// 0 … 1 (uniform) that interpolates the fitted leaflet ([`fitted_curve`])
/// at the Greville abscissae ξ_i of those knots, the parameter ξ being the
/// fraction of the fitted curve's arc length: X_h(ξ_i) = C(s = ξ_i L).
///
/// So ξ = k / links is the station `AL:k` of the fitted leaflet (exactly
/// at every interpolation point, and to the interpolation error, O(h^{p+1})
/// where the fit is smooth, in between), stations fall on knots when the
/// element count is a multiple of the link count, and the elements have
/// equal lengths. Interpolation at the Greville abscissae is well posed
/// for every degree (Schoenberg-Whitney); the hinge and the free edge are
/// the end control points, kept exactly.
pub fn iga_reference(
    points: &[Vec2],
    degree: usize,
    elements: usize,
) -> Result<crate::iga::Curve<2>, crate::iga::IgaError> {
    use crate::iga::arclength::ArcLength;
    use crate::iga::{IgaError, KnotVector, Nurbs};
    let fit = fitted_curve(points).to_nurbs()?;
    let arc = ArcLength::new(&fit, 8);
    let kv = KnotVector::uniform(degree, elements)?;
    let xi = kv.greville();
    let n = xi.len();
    let mut rhs = nalgebra::DMatrix::<Real>::zeros(n, 2);
    for (i, &g) in xi.iter().enumerate() {
        let p = if i == 0 {
            points[0]
        } else if i + 1 == n {
            points[points.len() - 1]
        } else {
            fit.eval([arc.u_at_fraction(g)])
        };
        rhs[(i, 0)] = p.x;
        rhs[(i, 1)] = p.y;
    }
    // Collocation matrix N_j(ξ_i), banded (p + 1 non-zeros a row).
    let mut a = nalgebra::DMatrix::<Real>::zeros(n, n);
    let mut row = vec![0.0; degree + 1];
    for (i, &g) in xi.iter().enumerate() {
        let span = kv.span(g);
        crate::iga::basis::basis_funs(&kv, span, g, &mut row);
        for (j, &v) in row.iter().enumerate() {
            a[(i, span - degree + j)] = v;
        }
    }
    let sol = a.lu().solve(&rhs).ok_or_else(|| IgaError::Net("the Greville interpolation is singular".into()))?;
    let mut ctrl: Vec<Vec2> = (0..n).map(|i| Vec2::new(sol[(i, 0)], sol[(i, 1)])).collect();
    ctrl[0] = points[0];
    ctrl[n - 1] = points[points.len() - 1];
    Nurbs::bspline([kv], ctrl)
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
    fn iga_reference_follows_the_fit_by_arc_length() {
        // Points on a circular arc (radius 20 mm, 70 degrees): the fit is
        // close to the arc, and X_h(ξ) to the fit at arc-length fraction ξ.
        let r = 20.0;
        let pts: Vec<Vec2> = (0..12)
            .map(|k| {
                let t = 0.2 + 70f64.to_radians() * k as Real / 11.0;
                Vec2::new(r * t.cos(), r * t.sin())
            })
            .collect();
        let fit = fitted_curve(&pts).to_nurbs().unwrap();
        let arc = crate::iga::arclength::ArcLength::new(&fit, 8);
        for (p, el) in [(2, 16), (3, 10), (4, 20)] {
            let c = iga_reference(&pts, p, el).unwrap();
            assert_eq!(c.knots()[0].n_elements(), el);
            assert!((c.eval([0.0]) - pts[0]).norm() < 1e-14 && (c.eval([1.0]) - pts[11]).norm() < 1e-14);
            for k in 0..=40 {
                let xi = k as Real / 40.0;
                let want = fit.eval([arc.u_at_fraction(xi)]);
                let err = (c.eval([xi]) - want).norm();
                assert!(err < 2e-3, "p {p}, {el} elements, xi {xi}: {err}");
            }
        }
    }

    #[test]
    fn turning_sign() {
        let u = Vec2::new(1.0, 0.0);
        assert!((turning_angle(u, Vec2::new(0.0, 1.0)) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!(turning_angle(u, Vec2::new(1.0, -1.0)) < 0.0);
    }
}
