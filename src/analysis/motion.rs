//! Echo-frame motion analysis of the paper's section 2: from digitised
//! frames, per leaflet node, the displacement curve, the track relative to
//! the leaflet's base, and the exponential fit of that relative track.
//!
//! - Displacement (paper, section 2, the unnumbered equation before Fig. 6):
//!   d_n(t_k) = sqrt((x_nk - x_n0)² + (y_nk - y_n0)²), the distance of node n
//!   at frame k from its position in the first frame, computed on the
//!   measured positions (the heart's motion not subtracted).
//! - Relative track: r_n(t) - r_hinge(t), the node's motion with its
//!   leaflet's base (hinge, node 0: `AL:0` or `PL:0`) subtracted, which the
//!   paper calls subtraction of the coordinate system's movement (Fig. 5).
//! - Fit: the relative track's points (x, y) are fitted by y = b exp(a x)
//!   (paper, section 2: "approximated by exponent functions
//!   y_j = b_j exp(a_j x_j)"), least squares on the original residuals
//!   b exp(a x_i) - y_i, reported with R² = 1 - SS_res / SS_tot and the RMS
//!   residual.
//!
//! Only points named `AL:k` / `PL:k` are leaflet nodes; papillary tips and
//! other named points in the frames are not analysed here.

use crate::case::frames::Frames;
use crate::{Real, Vec2};
use serde::{Serialize, Serializer};

/// The least-squares fit y = b exp(a x) of a relative track (x, y in mm), or
/// why there is none. Serialises as `{"status": "fitted", "a", "b", "r2",
/// "rms_mm"}` or `{"status": "not_fitted", "reason"}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum ExpFit {
    /// A fit: y = b exp(a x).
    Fitted {
        /// Exponent rate a, 1/mm.
        a: Real,
        /// Amplitude b, mm (the fitted y at x = 0).
        b: Real,
        /// Coefficient of determination R² = 1 - SS_res / SS_tot (1 is a
        /// perfect fit; it may be negative for a fit worse than the mean).
        /// When every y is the same (SS_tot = 0), 1 if the fit is exact
        /// (RMS below 1e-12 mm), else 0.
        r2: Real,
        /// RMS residual sqrt(SS_res / n), mm.
        rms_mm: Real,
    },
    /// No fit: the data cannot support one (too few frames, every x equal,
    /// y mostly of mixed sign, the base unknown) or the node is the base.
    NotFitted {
        /// Why, in words.
        reason: String,
    },
}

/// The motion of one leaflet node over the frames.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NodeMotion {
    /// The node's name, `AL:k` or `PL:k`.
    pub point: String,
    /// d_n(t_k) = |r_n(t_k) - r_n(t_0)|, mm, one per frame (t_0 the first
    /// frame; the paper's t = 0).
    pub displacement_mm: Vec<Real>,
    /// r_n(t_k) - r_hinge(t_k), mm, one per frame; serialised as [x, y]
    /// pairs. All zero for the hinge itself; empty when the frames lack the
    /// leaflet's hinge.
    #[serde(serialize_with = "serialize_vec2s")]
    pub relative_mm: Vec<Vec2>,
    /// The fit y = b exp(a x) of `relative_mm`.
    pub fit: ExpFit,
}

/// The section-2 analysis of a set of frames.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MotionAnalysis {
    /// Frame times, s (as in the frames).
    pub times_s: Vec<Real>,
    /// One entry per leaflet node found in the frames: AL nodes first, then
    /// PL, each by node number.
    pub nodes: Vec<NodeMotion>,
}

/// Serialises points as `[[x, y], …]` (nalgebra's serde feature is off).
fn serialize_vec2s<S: Serializer>(v: &[Vec2], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(v.iter().map(|p| [p.x, p.y]))
}

/// The leaflet and node number of a point named `AL:k` or `PL:k` (k decimal
/// digits); the leaflet as its sort rank (AL = 0, PL = 1) and its prefix.
fn leaflet_node(name: &str) -> Option<(u8, &'static str, usize)> {
    let (rank, prefix, rest) = if let Some(r) = name.strip_prefix("AL:") {
        (0, "AL", r)
    } else if let Some(r) = name.strip_prefix("PL:") {
        (1, "PL", r)
    } else {
        return None;
    };
    if rest.is_empty() || !rest.bytes().all(|c| c.is_ascii_digit()) {
        return None;
    }
    Some((rank, prefix, rest.parse().ok()?))
}

/// Runs the section-2 analysis on `frames` (as read by
/// [`crate::case::frames::parse_frames`]): for every leaflet node its
/// displacement curve, relative track and exponential fit (see the module
/// docs). The hinges get displacement curves and a zero relative track but
/// no fit. Never panics; a node whose positions are incomplete (possible
/// only for hand-built `Frames`) gets empty curves and a reason.
pub fn analyse(frames: &Frames) -> MotionAnalysis {
    let mut names: Vec<(u8, usize, &'static str, &str)> =
        frames.points.iter().filter_map(|p| leaflet_node(p).map(|(r, pre, k)| (r, k, pre, p.as_str()))).collect();
    names.sort();
    let positions = |k: usize| -> Option<Vec<Vec2>> { frames.xy_mm.iter().map(|f| f.get(k).copied()).collect() };
    let nodes = names
        .into_iter()
        .map(|(_, k, prefix, name)| {
            let hinge = format!("{prefix}:0");
            let Some(r) = frames.point_index(name).and_then(positions) else {
                return NodeMotion {
                    point: name.to_string(),
                    displacement_mm: Vec::new(),
                    relative_mm: Vec::new(),
                    fit: ExpFit::NotFitted { reason: "malformed frames: some frame lacks this point".into() },
                };
            };
            let displacement_mm = r.first().map_or(Vec::new(), |r0| r.iter().map(|p| (p - r0).norm()).collect());
            let base = frames.point_index(&hinge).and_then(positions);
            let (relative_mm, fit) = match base {
                None => (
                    Vec::new(),
                    ExpFit::NotFitted {
                        reason: format!("the frames have no hinge `{hinge}`: the base motion to subtract is unknown"),
                    },
                ),
                Some(h) => {
                    let rel: Vec<Vec2> = r.iter().zip(&h).map(|(p, q)| p - q).collect();
                    let fit = if k == 0 {
                        ExpFit::NotFitted {
                            reason: format!("`{hinge}` is the base of its leaflet: its relative track is zero"),
                        }
                    } else {
                        fit_exponential(&rel)
                    };
                    (rel, fit)
                }
            };
            NodeMotion { point: name.to_string(), displacement_mm, relative_mm, fit }
        })
        .collect();
    MotionAnalysis { times_s: frames.times_s.clone(), nodes }
}

/// Least-squares fit of y = b exp(a x) to points (x, y) in mm (the paper's
/// section 2 relative tracks).
///
/// Start: the log-linear fit ln(s y) = ln|b| + a x on the points whose y has
/// the sign s of the mean y (s is the sign of b). Then Levenberg-Marquardt on
/// the original residuals b exp(a x_i) - y_i of every point, with x centred
/// on its mean for conditioning. Returns [`ExpFit::NotFitted`] with the
/// reason when there are fewer than 3 points, every x is equal, a value is
/// not finite, or fewer than 3 points (with distinct x) share the mean's
/// sign, so that there is no start.
pub fn fit_exponential(points: &[Vec2]) -> ExpFit {
    let not = |reason: String| ExpFit::NotFitted { reason };
    let n = points.len();
    if n < 3 {
        return not(format!("{n} frame(s): a fit y = b exp(a x) needs at least 3"));
    }
    if points.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
        return not("a relative position is not finite".into());
    }
    let x: Vec<Real> = points.iter().map(|p| p.x).collect();
    let y: Vec<Real> = points.iter().map(|p| p.y).collect();
    let (xmin, xmax) = min_max(&x);
    let xscale = xmin.abs().max(xmax.abs()).max(1.0);
    if xmax - xmin <= 1e-12 * xscale {
        return not(format!("every x_rel is {xmin} mm: y = b exp(a x) cannot follow a vertical line"));
    }
    let ymean = y.iter().sum::<Real>() / n as Real;
    if ymean == 0.0 {
        return not("the mean y_rel is 0: the sign of b is undefined".into());
    }
    let s = ymean.signum();
    let (lx, ly): (Vec<Real>, Vec<Real>) =
        x.iter().zip(&y).filter(|(_, yi)| s * **yi > 0.0).map(|(xi, yi)| (*xi, (s * yi).ln())).unzip();
    let usable = lx.len();
    let (lmin, lmax) = min_max(&lx);
    if usable < 3 || lmax - lmin <= 1e-12 * xscale {
        return not(format!(
            "y_rel changes sign: only {usable} of {n} points share the sign of the mean, too few (with distinct x) for a log-linear start"
        ));
    }
    // Log-linear start in centred x: ln(s y) = c + a (x - x0).
    let x0 = x.iter().sum::<Real>() / n as Real;
    let lxm = lx.iter().sum::<Real>() / usable as Real;
    let lym = ly.iter().sum::<Real>() / usable as Real;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (xi, li) in lx.iter().zip(&ly) {
        sxy += (xi - lxm) * (li - lym);
        sxx += (xi - lxm) * (xi - lxm);
    }
    let a0 = sxy / sxx;
    let c0 = lym + a0 * (x0 - lxm);
    let xc: Vec<Real> = x.iter().map(|xi| xi - x0).collect();
    let (a, bc) = refine(&xc, &y, a0, s * c0.exp());
    // Back to the original x: b exp(a x) = bc exp(a (x - x0)).
    let b = bc * (-a * x0).exp();
    if !(a.is_finite() && b.is_finite()) {
        return not(format!("the fit has no finite amplitude b at x = 0 (a = {a} /mm, x_rel around {x0} mm)"));
    }
    let ss_res = sse(&xc, &y, a, bc);
    let ss_tot: Real = y.iter().map(|yi| (yi - ymean) * (yi - ymean)).sum();
    let rms_mm = (ss_res / n as Real).sqrt();
    let r2 = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else if rms_mm < 1e-12 {
        1.0
    } else {
        0.0
    };
    ExpFit::Fitted { a, b, r2, rms_mm }
}

/// Smallest and largest value (infinities for an empty slice).
fn min_max(v: &[Real]) -> (Real, Real) {
    v.iter().fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)))
}

/// Sum of squared residuals of y = b exp(a x); infinite if it overflows.
fn sse(x: &[Real], y: &[Real], a: Real, b: Real) -> Real {
    let s: Real = x
        .iter()
        .zip(y)
        .map(|(xi, yi)| {
            let r = b * (a * xi).exp() - yi;
            r * r
        })
        .sum();
    if s.is_finite() { s } else { Real::INFINITY }
}

/// Levenberg-Marquardt on r_i = b exp(a x_i) - y_i from (a, b); returns the
/// best (a, b) found. Jacobian rows [b x_i e^{a x_i}, e^{a x_i}]; damping
/// lambda on the diagonal of JᵀJ (Marquardt's scaling). Only steps that lower
/// the sum of squares are taken, so the result is never worse than the
/// start.
fn refine(x: &[Real], y: &[Real], mut a: Real, mut b: Real) -> (Real, Real) {
    let mut f = sse(x, y, a, b);
    if !f.is_finite() {
        return (a, b);
    }
    let mut lambda = 1e-3;
    for _ in 0..500 {
        if f == 0.0 {
            break;
        }
        // Normal equations JᵀJ and Jᵀr.
        let (mut jaa, mut jab, mut jbb, mut ga, mut gb) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (xi, yi) in x.iter().zip(y) {
            let e = (a * xi).exp();
            let r = b * e - yi;
            let da = b * xi * e;
            let db = e;
            jaa += da * da;
            jab += da * db;
            jbb += db * db;
            ga += da * r;
            gb += db * r;
        }
        let mut improved = false;
        while lambda <= 1e12 {
            let m11 = jaa * (1.0 + lambda);
            let m22 = jbb * (1.0 + lambda);
            let det = m11 * m22 - jab * jab;
            if !(det.is_finite() && det > 0.0) {
                lambda *= 10.0;
                continue;
            }
            let sa = -(m22 * ga - jab * gb) / det;
            let sb = -(m11 * gb - jab * ga) / det;
            let (na, nb) = (a + sa, b + sb);
            let nf = sse(x, y, na, nb);
            if nf < f {
                let small_step = sa.abs() <= 1e-14 * (a.abs() + 1e-8) && sb.abs() <= 1e-14 * (b.abs() + 1e-12);
                let small_gain = f - nf <= 1e-15 * f;
                a = na;
                b = nb;
                f = nf;
                lambda = (lambda * 0.1).max(1e-12);
                improved = !(small_step || small_gain);
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fitted(f: &ExpFit) -> (Real, Real, Real, Real) {
        match f {
            ExpFit::Fitted { a, b, r2, rms_mm } => (*a, *b, *r2, *rms_mm),
            ExpFit::NotFitted { reason } => panic!("not fitted: {reason}"),
        }
    }

    fn reason(f: &ExpFit) -> &str {
        match f {
            ExpFit::NotFitted { reason } => reason,
            _ => panic!("expected no fit, got {f:?}"),
        }
    }

    /// y = b exp(a x) sampled on a closed relative loop's x range.
    fn synthetic(a: Real, b: Real, x0: Real, x1: Real, noise: Real) -> Vec<Vec2> {
        let n = 14;
        (0..n)
            .map(|k| {
                let x = x0 + (x1 - x0) * k as Real / (n - 1) as Real;
                // Deterministic noise, mm, of amplitude `noise`.
                let e = noise * (17.0 * k as Real + 0.3).sin();
                Vec2::new(x, b * (a * x).exp() + e)
            })
            .collect()
    }

    #[test]
    fn recovers_exact_exponentials() {
        for (a, b, x0, x1) in [(0.15, -2.0, -10.0, 8.0), (-0.3, 5.0, -4.0, 6.0)] {
            let (fa, fb, r2, rms) = fitted(&fit_exponential(&synthetic(a, b, x0, x1, 0.0)));
            assert!((fa - a).abs() < 1e-6, "a {fa} vs {a}");
            assert!((fb - b).abs() < 1e-6, "b {fb} vs {b}");
            assert!(r2 > 1.0 - 1e-12 && r2 <= 1.0, "r2 {r2}");
            assert!(rms < 1e-9);
        }
    }

    #[test]
    fn recovers_noisy_exponentials() {
        for (a, b, x0, x1) in [(0.15, -2.0, -10.0, 8.0), (-0.3, 5.0, -4.0, 6.0)] {
            let pts = synthetic(a, b, x0, x1, 0.05);
            let (fa, fb, r2, rms) = fitted(&fit_exponential(&pts));
            assert!(((fa - a) / a).abs() < 0.03, "a {fa} vs {a}");
            assert!(((fb - b) / b).abs() < 0.03, "b {fb} vs {b}");
            assert!(r2 > 0.99, "r2 {r2}");
            assert!(rms > 0.01 && rms < 0.06, "rms {rms}");
            // Least squares on the original residuals: no nearby (a, b) is
            // better than the fit.
            let x: Vec<Real> = pts.iter().map(|p| p.x).collect();
            let y: Vec<Real> = pts.iter().map(|p| p.y).collect();
            let best = sse(&x, &y, fa, fb);
            for (da, db) in [(1e-5, 0.0), (-1e-5, 0.0), (0.0, 1e-5), (0.0, -1e-5)] {
                assert!(sse(&x, &y, fa + da, fb + db) >= best);
            }
        }
    }

    #[test]
    fn levenberg_marquardt_from_a_poor_start() {
        let pts = synthetic(-0.3, 5.0, -4.0, 6.0, 0.0);
        let x: Vec<Real> = pts.iter().map(|p| p.x).collect();
        let y: Vec<Real> = pts.iter().map(|p| p.y).collect();
        let (a, b) = refine(&x, &y, -0.1, 2.0);
        assert!((a + 0.3).abs() < 1e-8 && (b - 5.0).abs() < 1e-7, "{a} {b}");
    }

    #[test]
    fn fits_with_a_few_points_of_the_wrong_sign() {
        // y ~ -0.2 exp(0.2 x) near zero crosses it once through noise.
        let mut pts = synthetic(0.2, -0.5, -10.0, 10.0, 0.0);
        pts[0].y = 0.02;
        let (a, b, r2, _) = fitted(&fit_exponential(&pts));
        assert!(b < 0.0 && (a - 0.2).abs() < 0.02, "{a} {b}");
        assert!(r2 > 0.99);
    }

    #[test]
    fn data_that_cannot_support_a_fit() {
        let two = [Vec2::new(0.0, 1.0), Vec2::new(1.0, 2.0)];
        assert!(reason(&fit_exponential(&two)).contains("at least 3"));
        let vertical: Vec<Vec2> = (0..5).map(|k| Vec2::new(2.0, k as Real + 1.0)).collect();
        assert!(reason(&fit_exponential(&vertical)).contains("every x_rel"));
        // Mean negative, but only two negative points: no start.
        let mixed: Vec<Vec2> =
            [1.0, 1.0, 1.0, 1.0, -5.0, -5.0].iter().enumerate().map(|(k, y)| Vec2::new(k as Real, *y)).collect();
        assert!(reason(&fit_exponential(&mixed)).contains("changes sign"));
        let zero: Vec<Vec2> = (0..6).map(|k| Vec2::new(k as Real, 0.0)).collect();
        assert!(matches!(fit_exponential(&zero), ExpFit::NotFitted { .. }));
        let nan = [Vec2::new(0.0, 1.0), Vec2::new(1.0, Real::NAN), Vec2::new(2.0, 3.0)];
        assert!(reason(&fit_exponential(&nan)).contains("not finite"));
    }

    #[test]
    fn constant_y_is_a_flat_exponential() {
        let flat: Vec<Vec2> = (0..5).map(|k| Vec2::new(k as Real, -3.0)).collect();
        let (a, b, r2, rms) = fitted(&fit_exponential(&flat));
        assert!(a.abs() < 1e-12 && (b + 3.0).abs() < 1e-12 && r2 == 1.0 && rms < 1e-12);
    }

    /// Frames of a hinge and nodes: `f(k)` gives the positions at frame k.
    fn frames_of(names: &[&str], n: usize, f: impl Fn(usize) -> Vec<Vec2>) -> Frames {
        Frames {
            times_s: (0..n).map(|k| k as Real * 0.07).collect(),
            points: names.iter().map(|s| s.to_string()).collect(),
            xy_mm: (0..n).map(f).collect(),
        }
    }

    #[test]
    fn displacement_on_a_circle_is_the_chord() {
        // AL:3 moves on a circle of radius 2 through its start; the hinge
        // stays put.
        let n = 13;
        let start = Vec2::new(4.0, -6.0);
        let centre = start + Vec2::new(2.0, 0.0);
        let theta = |k: usize| std::f64::consts::PI + 2.0 * std::f64::consts::PI * k as Real / n as Real;
        let fr = frames_of(&["AL:0", "AL:3", "PMA"], n, |k| {
            let th = theta(k);
            vec![Vec2::new(-14.0, 0.0), centre + 2.0 * Vec2::new(th.cos(), th.sin()), Vec2::new(-3.0, -27.0)]
        });
        let an = analyse(&fr);
        assert_eq!(an.times_s.len(), n);
        let names: Vec<&str> = an.nodes.iter().map(|m| m.point.as_str()).collect();
        assert_eq!(names, ["AL:0", "AL:3"]);
        let node = &an.nodes[1];
        for (k, d) in node.displacement_mm.iter().enumerate() {
            let chord = 2.0 * 2.0 * ((theta(k) - theta(0)) / 2.0).sin().abs();
            assert!((0.0..=4.0 + 1e-12).contains(d), "{d}");
            assert!((d - chord).abs() < 1e-12, "frame {k}: {d} vs {chord}");
        }
        assert_eq!(node.displacement_mm[0], 0.0);
        // The hinge: zero displacement, zero relative track, no fit.
        let h = &an.nodes[0];
        assert!(h.displacement_mm.iter().all(|d| *d == 0.0));
        assert!(h.relative_mm.iter().all(|r| *r == Vec2::zeros()));
        assert!(reason(&h.fit).contains("base"));
    }

    #[test]
    fn node_moving_with_its_hinge_has_a_constant_relative_track() {
        let n = 13;
        let offset = Vec2::new(7.0, -9.0);
        let fr = frames_of(&["PL:2", "PL:0"], n, |k| {
            let t = k as Real * 0.07;
            let hinge = Vec2::new(10.0 + 1.5 * (6.9 * t).sin(), 0.5 * (3.1 * t).cos());
            vec![hinge + offset, hinge]
        });
        let an = analyse(&fr);
        let names: Vec<&str> = an.nodes.iter().map(|m| m.point.as_str()).collect();
        assert_eq!(names, ["PL:0", "PL:2"]);
        let node = &an.nodes[1];
        assert_eq!(node.relative_mm.len(), n);
        for r in &node.relative_mm {
            assert!((r - offset).norm() < 1e-12);
        }
        // It moves, so its displacement is not zero.
        assert!(node.displacement_mm.iter().any(|d| *d > 0.5));
        // Every x_rel is equal: no fit, with a reason.
        assert!(reason(&node.fit).contains("every x_rel"));
    }

    #[test]
    fn fits_a_relative_exponential_track_and_serialises() {
        // The node's relative track is y = -2 exp(0.15 x) while the hinge
        // moves; the fit sees only the relative motion.
        let n = 13;
        let fr = frames_of(&["AL:0", "AL:8", "AL:x", "AL:"], n, |k| {
            let t = k as Real * 0.07;
            let hinge = Vec2::new(-14.0 + (6.9 * t).sin(), 0.8 * (6.9 * t).cos());
            let x = -6.0 + 12.0 * (3.45 * t).sin();
            let rel = Vec2::new(x, -2.0 * (0.15 * x).exp());
            vec![hinge, hinge + rel, hinge, hinge]
        });
        let an = analyse(&fr);
        // `AL:x` and `AL:` are not leaflet nodes.
        assert_eq!(an.nodes.len(), 2);
        let (a, b, r2, _) = fitted(&an.nodes[1].fit);
        assert!((a - 0.15).abs() < 1e-6 && (b + 2.0).abs() < 1e-6 && r2 > 0.999999);

        let v = serde_json::to_value(&an).unwrap();
        assert_eq!(v["times_s"].as_array().unwrap().len(), n);
        let node = &v["nodes"][1];
        assert_eq!(node["point"], "AL:8");
        assert_eq!(node["displacement_mm"].as_array().unwrap().len(), n);
        let r0 = node["relative_mm"][0].as_array().unwrap();
        assert_eq!(r0.len(), 2);
        assert_eq!(node["fit"]["status"], "fitted");
        assert!((node["fit"]["a"].as_f64().unwrap() - 0.15).abs() < 1e-6);
        assert!(node["fit"]["r2"].is_number() && node["fit"]["rms_mm"].is_number());
        assert_eq!(v["nodes"][0]["fit"]["status"], "not_fitted");
        assert!(v["nodes"][0]["fit"]["reason"].is_string());
    }

    #[test]
    fn missing_hinge_and_malformed_frames_do_not_panic() {
        let fr = frames_of(&["PL:4"], 5, |k| vec![Vec2::new(k as Real, 1.0)]);
        let an = analyse(&fr);
        assert_eq!(an.nodes[0].displacement_mm, [0.0, 1.0, 2.0, 3.0, 4.0]);
        assert!(an.nodes[0].relative_mm.is_empty());
        assert!(reason(&an.nodes[0].fit).contains("no hinge `PL:0`"));
        let bad = Frames {
            times_s: vec![0.0, 0.07],
            points: vec!["AL:0".into(), "AL:1".into()],
            xy_mm: vec![vec![Vec2::zeros(), Vec2::zeros()], vec![Vec2::zeros()]],
        };
        let an = analyse(&bad);
        assert!(reason(&an.nodes[1].fit).contains("malformed"));
        let empty = Frames { times_s: vec![], points: vec!["AL:1".into()], xy_mm: vec![] };
        assert!(analyse(&empty).nodes[0].displacement_mm.is_empty());
    }
}
