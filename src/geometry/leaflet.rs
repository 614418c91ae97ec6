//! A leaflet as a chain of links from its annulus hinge to its free edge.

use super::bspline::BSpline;
use crate::{Real, Vec2};

/// The most control points a leaflet fit uses. Up to this many digitised
/// points the cubic fit interpolates them (the least-squares fit with zero
/// residual); beyond it the fit smooths, which is what clicked echo points
/// need and still resolves any chain of up to ~20 links.
pub const MAX_FIT_CONTROL_POINTS: usize = 24;

/// The arc-length fractions of a leaflet's `links + 1` stations on its
/// fitted curve ([`fitted_curve`]), hinge first: the same stations for
/// every leaflet model and every mesh of a case.
///
/// When exactly `links + 1` points are given (and the fit interpolates
/// them, up to [`MAX_FIT_CONTROL_POINTS`]) the stations are the given
/// points themselves, at their own arc positions on the curve through
/// them: the link chain is then the polygon inscribed in the curve the
/// rods are built on. Any other count gives `links + 1` stations equally
/// spaced in arc length.
pub fn station_fractions(points: &[Vec2], links: usize) -> Vec<Real> {
    let n = links.max(1);
    let equal = || (0..=n).map(|k| k as Real / n as Real).collect();
    if points.len() != n + 1 || points.len() > MAX_FIT_CONTROL_POINTS || n < 2 {
        return equal();
    }
    let Ok(curve) = fitted_curve(points).to_nurbs() else {
        return equal();
    };
    let arc = crate::iga::arclength::ArcLength::new(&curve, 8);
    let total = arc.total();
    let chord: Real = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    if !(total > 0.0 && chord > 0.0) {
        return equal();
    }
    // The fit's chord-length parameters (`BSpline::fit`, eq. 9.5).
    let mut u = 0.0;
    let mut fr = vec![0.0];
    for k in 1..n {
        u += (points[k] - points[k - 1]).norm() / chord;
        fr.push(arc.s_of_u(u) / total);
    }
    fr.push(1.0);
    if fr.windows(2).all(|w| w[1] > w[0]) && fr.iter().all(|v| v.is_finite()) { fr } else { equal() }
}

/// The points of the fitted curve at arc-length `fractions` (hinge and
/// free edge exactly the first and last point; with exactly one point per
/// fraction, the given points themselves).
pub fn points_at_fractions(points: &[Vec2], fractions: &[Real]) -> Vec<Vec2> {
    let m = fractions.len();
    if m == points.len() && station_fractions(points, m - 1) == fractions {
        return points.to_vec();
    }
    let curve = fitted_curve(points).to_nurbs();
    let mut out: Vec<Vec2> = match &curve {
        Ok(c) => {
            let arc = crate::iga::arclength::ArcLength::new(c, 8);
            fractions.iter().map(|&t| c.eval([arc.u_at_fraction(t)])).collect()
        }
        Err(_) => fitted_curve(points).resample_equal_arc(m.saturating_sub(1).max(1)),
    };
    if let (Some(f), Some(l)) = (out.first_mut(), points.first()) {
        *f = *l;
    }
    if let (Some(f), Some(l)) = (out.last_mut(), points.last()) {
        *f = *l;
    }
    out
}

/// Each interval of `fractions` cut into `factor` equal parts (the
/// stations of a link chain refined `factor` times: station k becomes
/// station `factor k`).
pub fn subdivide_fractions(fractions: &[Real], factor: usize) -> Vec<Real> {
    let f = factor.max(1);
    let mut out = vec![fractions.first().copied().unwrap_or(0.0)];
    for w in fractions.windows(2) {
        for j in 1..=f {
            out.push(w[0] + (w[1] - w[0]) * j as Real / f as Real);
        }
    }
    out
}

/// The nodes of a leaflet with `links` links from digitised `points`
/// (hinge first): the stations of [`station_fractions`] on the fitted
/// curve. Exactly `links + 1` points are taken as the nodes themselves;
/// any other count is fitted by a clamped cubic B-spline on chord-length
/// parameters (least squares, [`MAX_FIT_CONTROL_POINTS`]) and resampled to
/// `links` links of equal arc length; the hinge and the free edge are kept
/// exactly.
pub fn resample_leaflet(points: &[Vec2], links: usize) -> Vec<Vec2> {
    points_at_fractions(points, &station_fractions(points, links))
}

/// The nodes of a leaflet of `links` links from its digitised `points`:
/// the same stations for every leaflet model ([`resample_leaflet`]).
pub fn leaflet_nodes(points: &[Vec2], links: usize, _on_fit: bool) -> Vec<Vec2> {
    resample_leaflet(points, links)
}

/// The smooth leaflet through digitised `points` (hinge first): the clamped
/// cubic B-spline on chord-length parameters with up to
/// [`MAX_FIT_CONTROL_POINTS`] control points (it interpolates up to that
/// many points). The link chain is resampled on it, and the isogeometric
/// leaflet takes it as its rest shape.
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

/// The rest shape of a leaflet: its fitted curve ([`fitted_curve`])
/// parameterised by the arc-length fraction ξ ∈ [0, 1]. The isogeometric
/// leaflet's energy takes its reference speed |X'(ξ)| = L and rest
/// curvature κ0 from here, exactly, on every mesh.
#[derive(Clone, Debug)]
pub struct RestShape {
    curve: crate::iga::Curve<2>,
    arc: crate::iga::arclength::ArcLength<2>,
}

impl RestShape {
    /// The rest shape of the leaflet through `points`.
    pub fn new(points: &[Vec2]) -> Result<Self, crate::iga::IgaError> {
        let curve = fitted_curve(points).to_nurbs()?;
        let arc = crate::iga::arclength::ArcLength::new(&curve, 8);
        Ok(Self { curve, arc })
    }

    /// The length L, mm.
    pub fn length(&self) -> Real {
        self.arc.total()
    }

    /// The point at arc fraction `xi`.
    pub fn point(&self, xi: Real) -> Vec2 {
        self.curve.eval([self.arc.u_at_fraction(xi)])
    }

    /// The unit tangent at arc fraction `xi`.
    pub fn tangent(&self, xi: Real) -> Vec2 {
        let d = self.curve.derivs(self.arc.u_at_fraction(xi), 1);
        d[1].normalize()
    }

    /// (speed L = |dX/dξ| mm, turning rate dΘ/dξ = κ0 L rad) at arc
    /// fraction `xi`: the reference state of the rod's energy.
    pub fn reference_at(&self, xi: Real) -> (Real, Real) {
        let u = self.arc.u_at_fraction(xi);
        let d = self.curve.derivs(u, 2);
        let (d1, d2) = (d[1], d[2]);
        let s = d1.norm();
        let kappa = (d1.x * d2.y - d1.y * d2.x) / (s * s * s);
        let l = self.length();
        (l, kappa * l)
    }
}

/// The reference curve of an isogeometric leaflet of `degree` p on its
/// stations: the parameter ξ is the arc-length fraction of the fitted
/// leaflet ([`RestShape`]); every interior station ξ_k (`fractions`) is a
/// knot of multiplicity p (a C⁰ knot, so the curve's stretch may jump
/// there where a chorda pulls along the leaflet; the tangent's direction is
/// held continuous by the leaflet model), each link [ξ_k, ξ_k+1] is cut
/// into equal elements, `elements` in all shared among the links in
/// proportion to their lengths (at least one each), and the control points
/// interpolate the fitted leaflet at the Greville abscissae (X_h(ξ_i) =
/// C(s = ξ_i L); at a C⁰ knot the station's control point is the station
/// itself). `shape` is the rest shape of `points` ([`RestShape::new`]).
/// Returns the curve and the control-point index of each station.
pub fn iga_reference(
    shape: &RestShape,
    points: &[Vec2],
    fractions: &[Real],
    degree: usize,
    elements: usize,
) -> Result<(crate::iga::Curve<2>, Vec<usize>), crate::iga::IgaError> {
    use crate::iga::{IgaError, KnotVector, Nurbs};
    let p = degree;
    let links = fractions.len().saturating_sub(1).max(1);
    let per_link = elements_per_link(fractions, elements);
    let mut knots = vec![0.0; p + 1];
    let mut station_ctrl = vec![0];
    for k in 0..links {
        let (a, b) = (fractions[k], fractions[k + 1]);
        let m = per_link[k];
        for j in 1..m {
            knots.push(a + (b - a) * j as Real / m as Real);
        }
        if k + 1 < links {
            knots.extend(std::iter::repeat_n(b, p));
            station_ctrl.push(knots.len() - p - 1);
        }
    }
    knots.extend(std::iter::repeat_n(1.0, p + 1));
    let kv = KnotVector::new(p, knots)?;
    let xi = kv.greville();
    let n = xi.len();
    station_ctrl.push(n - 1);
    let mut rhs = nalgebra::DMatrix::<Real>::zeros(n, 2);
    for (i, &g) in xi.iter().enumerate() {
        let q = if i == 0 {
            points[0]
        } else if i + 1 == n {
            points[points.len() - 1]
        } else {
            shape.point(g)
        };
        rhs[(i, 0)] = q.x;
        rhs[(i, 1)] = q.y;
    }
    // Collocation matrix N_j(ξ_i), banded (p + 1 non-zeros a row).
    let mut a = nalgebra::DMatrix::<Real>::zeros(n, n);
    let mut row = vec![0.0; p + 1];
    for (i, &g) in xi.iter().enumerate() {
        let span = kv.span(g);
        crate::iga::basis::basis_funs(&kv, span, g, &mut row);
        for (j, &v) in row.iter().enumerate() {
            a[(i, span - p + j)] = v;
        }
    }
    let sol = a.lu().solve(&rhs).ok_or_else(|| IgaError::Net("the Greville interpolation is singular".into()))?;
    let mut ctrl: Vec<Vec2> = (0..n).map(|i| Vec2::new(sol[(i, 0)], sol[(i, 1)])).collect();
    ctrl[0] = points[0];
    ctrl[n - 1] = points[points.len() - 1];
    // The legs of the control polygon at each interior station along the
    // rest shape's tangent there, so that the reference curve is G1 at its
    // C0 knots as the rest shape is (the leaflet model's tangent penalty
    // then starts at rest). A leg shared by two stations (degree 2, one
    // element between them) goes to where the two tangents meet.
    let mut legs: Vec<Vec<(Vec2, Vec2)>> = vec![Vec::new(); n];
    for (k, &c) in station_ctrl.iter().enumerate().take(station_ctrl.len() - 1).skip(1) {
        let t = shape.tangent(fractions[k]);
        legs[c - 1].push((ctrl[c], t));
        legs[c + 1].push((ctrl[c], t));
    }
    for (i, l) in legs.iter().enumerate() {
        match l.as_slice() {
            [(s0, t)] => ctrl[i] = s0 + t * (ctrl[i] - s0).dot(t),
            [(s1, t1), (s2, t2)] => {
                let det = t1.x * (-t2.y) - t1.y * (-t2.x);
                if det.abs() > 1e-6 {
                    let d = s2 - s1;
                    let a = (d.x * (-t2.y) - d.y * (-t2.x)) / det;
                    ctrl[i] = s1 + t1 * a;
                }
            }
            _ => {}
        }
    }
    Ok((Nurbs::bspline([kv], ctrl)?, station_ctrl))
}

/// How many elements each link [ξ_k, ξ_k+1] of a leaflet gets when it has
/// `elements` in all: in proportion to the link's length (largest
/// remainders), at least one each (so at least one element per link).
pub fn elements_per_link(fractions: &[Real], elements: usize) -> Vec<usize> {
    let links = fractions.len().saturating_sub(1).max(1);
    let total = elements.max(links);
    let lens: Vec<Real> = fractions.windows(2).map(|w| w[1] - w[0]).collect();
    if lens.len() != links {
        return vec![total];
    }
    let mut m: Vec<usize> = lens.iter().map(|&l| ((l * total as Real).floor() as usize).max(1)).collect();
    while m.iter().sum::<usize>() > total {
        // Take from the link with the most elements per length.
        let k = (0..links)
            .filter(|&k| m[k] > 1)
            .max_by(|&a, &b| (m[a] as Real / lens[a]).total_cmp(&(m[b] as Real / lens[b])));
        match k {
            Some(k) => m[k] -= 1,
            None => break,
        }
    }
    while m.iter().sum::<usize>() < total {
        // Give to the link with the fewest elements per length.
        let k = (0..links).min_by(|&a, &b| (m[a] as Real / lens[a]).total_cmp(&(m[b] as Real / lens[b])));
        match k {
            Some(k) => m[k] += 1,
            None => break,
        }
    }
    m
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
        // close to the arc, and X_h(ξ) to the fit at arc-length fraction ξ;
        // every station is a C0 knot whose control point is the station,
        // and the control polygon is straight across it (G1).
        let r = 20.0;
        let pts: Vec<Vec2> = (0..12)
            .map(|k| {
                let t = 0.2 + 70f64.to_radians() * k as Real / 11.0;
                Vec2::new(r * t.cos(), r * t.sin())
            })
            .collect();
        let fit = fitted_curve(&pts).to_nurbs().unwrap();
        let arc = crate::iga::arclength::ArcLength::new(&fit, 8);
        let fr = station_fractions(&pts, 11);
        for (p, el) in [(2, 22), (3, 11), (4, 33)] {
            let shape = RestShape::new(&pts).unwrap();
            let (c, st) = iga_reference(&shape, &pts, &fr, p, el).unwrap();
            assert_eq!(c.knots()[0].n_elements(), el);
            assert_eq!(st.len(), 12);
            assert!((c.eval([0.0]) - pts[0]).norm() < 1e-14 && (c.eval([1.0]) - pts[11]).norm() < 1e-14);
            for (k, &i) in st.iter().enumerate() {
                // The stations are the given points.
                assert!((c.ctrl()[i] - pts[k]).norm() < 1e-9, "p {p}: station {k}");
                if k > 0 && k < 11 {
                    let (u, v) = (c.ctrl()[i] - c.ctrl()[i - 1], c.ctrl()[i + 1] - c.ctrl()[i]);
                    assert!((u.x * v.y - u.y * v.x).abs() < 1e-12 * u.norm() * v.norm(), "p {p}: kink at {k}");
                }
            }
            for k in 0..=40 {
                let xi = k as Real / 40.0;
                let want = fit.eval([arc.u_at_fraction(xi)]);
                let err = (c.eval([xi]) - want).norm();
                assert!(err < 2e-3, "p {p}, {el} elements, xi {xi}: {err}");
            }
        }
    }

    #[test]
    fn stations_are_the_given_points_and_refine_between_them() {
        let pts = vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.2), Vec2::new(3.0, -1.0), Vec2::new(3.5, -3.0)];
        let fr = station_fractions(&pts, 3);
        assert_eq!(points_at_fractions(&pts, &fr), pts);
        let fine = subdivide_fractions(&fr, 2);
        assert_eq!(fine.len(), 7);
        let nodes = points_at_fractions(&pts, &fine);
        for k in 0..4 {
            assert!((nodes[2 * k] - pts[k]).norm() < 1e-9, "station {k}");
        }
        assert_eq!(elements_per_link(&fr, 2), vec![1, 1, 1]);
        assert_eq!(elements_per_link(&fr, 9).iter().sum::<usize>(), 9);
    }

    #[test]
    fn turning_sign() {
        let u = Vec2::new(1.0, 0.0);
        assert!((turning_angle(u, Vec2::new(0.0, 1.0)) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!(turning_angle(u, Vec2::new(1.0, -1.0)) < 0.0);
    }
}
