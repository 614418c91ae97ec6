//! Periodic motion tracks: a C2 periodic cubic spline through samples
//! (t, v) over one cardiac period, and a planar track (x(t), y(t)) built
//! from two of them.
//!
//! The annulus hinges and papillary tips follow prescribed periodic tracks
//! (`docs/model.md`, "Kinematics over the cycle"; the paper's Fig. 4
//! shows such closed trajectories over T = 0.91 s). A cubic spline with
//! periodic end conditions is the smoothest interpolant that closes the loop:
//! value, velocity and acceleration all match across t = T, so a cycle
//! simulation sees no jerk where one period meets the next.
//!
//! # Construction
//!
//! Samples t_0 < t_1 < … < t_{n-1} in [0, T) with values v_i; the loop is
//! closed by the virtual knot t_n = t_0 + T with v_n = v_0. On interval i
//! (h_i = t_{i+1} - t_i, A = (t_{i+1} - t)/h_i, B = 1 - A) the spline is
//!
//! ```text
//! S(t) = A v_i + B v_{i+1} + ((A³ - A) M_i + (B³ - B) M_{i+1}) h_i² / 6
//! ```
//!
//! with M_i = S''(t_i). C1 continuity at every knot gives the cyclic
//! tridiagonal system (indices mod n)
//!
//! ```text
//! h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1}
//!     = 6 ((v_{i+1} - v_i)/h_i - (v_i - v_{i-1})/h_{i-1}),
//! ```
//!
//! strictly diagonally dominant, so it has one solution; it is solved by the
//! Thomas algorithm with the Sherman-Morrison correction for the two corner
//! entries (n >= 3), or densely for n = 2 (where both neighbours of a knot
//! are the same knot).

use crate::{Real, Vec2};
use nalgebra::{Matrix2, Vector2};

/// Bad samples for a periodic track. Every variant says which sample (0-based
/// index in the list given) is wrong and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// No samples at all: a track needs at least one (one sample = a point
    /// that does not move).
    #[error("a periodic track needs at least one sample, got none")]
    Empty,
    /// Times and values of different lengths.
    #[error("a periodic track needs one value per time: {times} times but {values} values")]
    LengthMismatch {
        /// Number of times given.
        times: usize,
        /// Number of values given.
        values: usize,
    },
    /// The period is not a finite positive number of seconds.
    #[error("the period must be a finite number of seconds > 0, got {period_s}")]
    BadPeriod {
        /// The period given, s.
        period_s: Real,
    },
    /// A sample time is NaN or infinite.
    #[error("sample {index}: time {t_s} s is not a finite number")]
    NonFiniteTime {
        /// 0-based sample index.
        index: usize,
        /// The time given.
        t_s: Real,
    },
    /// A sample value is NaN or infinite.
    #[error("sample {index}: value {value} is not a finite number")]
    NonFiniteValue {
        /// 0-based sample index.
        index: usize,
        /// The value given.
        value: Real,
    },
    /// A sample time outside [0, period).
    #[error(
        "sample {index}: time {t_s} s is outside [0, {period_s}) s (the sample at t = 0 closes the loop at t = period; do not repeat it)"
    )]
    TimeOutOfRange {
        /// 0-based sample index.
        index: usize,
        /// The time given, s.
        t_s: Real,
        /// The period, s.
        period_s: Real,
    },
    /// Sample times that do not increase strictly.
    #[error(
        "sample {index}: time {t_s} s does not come after the previous sample's {previous_s} s (times must increase strictly)"
    )]
    NotIncreasing {
        /// 0-based index of the offending sample.
        index: usize,
        /// Its time, s.
        t_s: Real,
        /// The previous sample's time, s.
        previous_s: Real,
    },
}

/// A scalar C2 periodic cubic spline v(t) with period T (s): interpolates
/// its samples, and its value, first and second derivative are continuous
/// everywhere, including across t = T (see the module docs for the
/// equations). The unit of v is the caller's (mm for tracks).
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicSpline {
    /// Knots t_0 … t_n, s, with t_n = t_0 + T closing the loop.
    t: Vec<Real>,
    /// Values v_0 … v_n with v_n = v_0.
    v: Vec<Real>,
    /// Second derivatives M_0 … M_n at the knots with M_n = M_0, unit of v / s².
    m: Vec<Real>,
    /// Period T, s.
    period_s: Real,
}

impl PeriodicSpline {
    /// The periodic spline through samples `(t_s[i], v[i])` with period
    /// `period_s` (s). Times must be finite, in [0, period) and strictly
    /// increasing; the first sample closes the loop at `t_s[0] + period`.
    /// One sample gives a constant, two samples a smooth closed curve
    /// through both.
    pub fn new(t_s: &[Real], v: &[Real], period_s: Real) -> Result<Self, TrackError> {
        if t_s.len() != v.len() {
            return Err(TrackError::LengthMismatch { times: t_s.len(), values: v.len() });
        }
        if t_s.is_empty() {
            return Err(TrackError::Empty);
        }
        if !(period_s.is_finite() && period_s > 0.0) {
            return Err(TrackError::BadPeriod { period_s });
        }
        for (index, (&t, &value)) in t_s.iter().zip(v).enumerate() {
            if !t.is_finite() {
                return Err(TrackError::NonFiniteTime { index, t_s: t });
            }
            if !value.is_finite() {
                return Err(TrackError::NonFiniteValue { index, value });
            }
            if !(0.0..period_s).contains(&t) {
                return Err(TrackError::TimeOutOfRange { index, t_s: t, period_s });
            }
            if index > 0 && t <= t_s[index - 1] {
                return Err(TrackError::NotIncreasing { index, t_s: t, previous_s: t_s[index - 1] });
            }
        }
        let n = t_s.len();
        let mut t = t_s.to_vec();
        t.push(t_s[0] + period_s);
        let mut vv = v.to_vec();
        vv.push(v[0]);
        let m = if n == 1 {
            vec![0.0, 0.0]
        } else {
            let mut m = second_derivatives(&t, &vv);
            m.push(m[0]);
            m
        };
        Ok(Self { t, v: vv, m, period_s })
    }

    /// The period T, s.
    pub fn period_s(&self) -> Real {
        self.period_s
    }

    /// Interval index i and local coordinates (h, A, B) for time `t` (s),
    /// after wrapping it into the knot range [t_0, t_0 + T).
    fn locate(&self, t: Real) -> (usize, Real, Real, Real) {
        let p = self.period_s;
        let mut tau = t.rem_euclid(p);
        // rem_euclid can round a tiny negative t up to exactly p.
        if tau >= p {
            tau = 0.0;
        }
        if tau < self.t[0] {
            tau += p;
        }
        let n = self.t.len() - 1;
        // First knot strictly greater than tau, minus one: t_i <= tau < t_{i+1}.
        let i = self.t[..n].partition_point(|&k| k <= tau).saturating_sub(1).min(n - 1);
        let h = self.t[i + 1] - self.t[i];
        let b = ((tau - self.t[i]) / h).clamp(0.0, 1.0);
        (i, h, 1.0 - b, b)
    }

    /// The value v(t); t in s, any real (wrapped into one period).
    pub fn eval(&self, t: Real) -> Real {
        let (i, h, a, b) = self.locate(t);
        a * self.v[i]
            + b * self.v[i + 1]
            + ((a * a * a - a) * self.m[i] + (b * b * b - b) * self.m[i + 1]) * h * h / 6.0
    }

    /// The first derivative dv/dt (unit of v per s) at t (s).
    pub fn d1(&self, t: Real) -> Real {
        let (i, h, a, b) = self.locate(t);
        (self.v[i + 1] - self.v[i]) / h - (3.0 * a * a - 1.0) / 6.0 * h * self.m[i]
            + (3.0 * b * b - 1.0) / 6.0 * h * self.m[i + 1]
    }

    /// The second derivative d²v/dt² (unit of v per s²) at t (s); piecewise
    /// linear and continuous.
    pub fn d2(&self, t: Real) -> Real {
        let (i, _, a, b) = self.locate(t);
        a * self.m[i] + b * self.m[i + 1]
    }
}

/// Solves the cyclic tridiagonal system of the module docs for M_0 … M_{n-1},
/// given the n + 1 closed knots `t` and values `v` (n >= 2).
fn second_derivatives(t: &[Real], v: &[Real]) -> Vec<Real> {
    let n = t.len() - 1;
    let h: Vec<Real> = (0..n).map(|i| t[i + 1] - t[i]).collect();
    let slope: Vec<Real> = (0..n).map(|i| (v[i + 1] - v[i]) / h[i]).collect();
    // Row i: sub = h_{i-1}, diag = 2(h_{i-1} + h_i), sup = h_i, rhs.
    let prev = |i: usize| (i + n - 1) % n;
    let sub: Vec<Real> = (0..n).map(|i| h[prev(i)]).collect();
    let diag: Vec<Real> = (0..n).map(|i| 2.0 * (h[prev(i)] + h[i])).collect();
    let sup: Vec<Real> = h.clone();
    let rhs: Vec<Real> = (0..n).map(|i| 6.0 * (slope[i] - slope[prev(i)])).collect();
    if n == 2 {
        // Both neighbours of each knot are the other knot: the sub- and
        // super-diagonal entries add up in one 2x2 matrix.
        let a = Matrix2::new(diag[0], sub[0] + sup[0], sub[1] + sup[1], diag[1]);
        let r = Vector2::new(rhs[0], rhs[1]);
        // Diagonally dominant (4(h0+h1) vs h0+h1), never singular.
        let x = a.lu().solve(&r).unwrap_or_else(Vector2::zeros);
        return vec![x[0], x[1]];
    }
    cyclic_thomas(&sub, &diag, &sup, &rhs)
}

/// Solves a cyclic tridiagonal system (n >= 3) by Sherman-Morrison: row i
/// reads sub[i] x_{i-1} + diag[i] x_i + sup[i] x_{i+1} = rhs[i] with indices
/// mod n (Numerical Recipes, section 2.7, "cyclic"). The matrix must be
/// diagonally dominant (it is for splines), so no pivoting is needed.
fn cyclic_thomas(sub: &[Real], diag: &[Real], sup: &[Real], rhs: &[Real]) -> Vec<Real> {
    let n = diag.len();
    let alpha = sub[0]; // A[0][n-1]
    let beta = sup[n - 1]; // A[n-1][0]
    let gamma = -diag[0];
    let mut d = diag.to_vec();
    d[0] -= gamma;
    d[n - 1] -= alpha * beta / gamma;
    let x = thomas(sub, &d, sup, rhs);
    let mut u = vec![0.0; n];
    u[0] = gamma;
    u[n - 1] = beta;
    let z = thomas(sub, &d, sup, &u);
    let fact = (x[0] + alpha * x[n - 1] / gamma) / (1.0 + z[0] + alpha * z[n - 1] / gamma);
    x.iter().zip(&z).map(|(xi, zi)| xi - fact * zi).collect()
}

/// Thomas algorithm for a plain tridiagonal system (sub[0] and sup[n-1]
/// ignored).
fn thomas(sub: &[Real], diag: &[Real], sup: &[Real], rhs: &[Real]) -> Vec<Real> {
    let n = diag.len();
    let mut c = vec![0.0; n];
    let mut x = vec![0.0; n];
    let mut bet = diag[0];
    x[0] = rhs[0] / bet;
    for i in 1..n {
        c[i] = sup[i - 1] / bet;
        bet = diag[i] - sub[i] * c[i];
        x[i] = (rhs[i] - sub[i] * x[i - 1]) / bet;
    }
    for i in (0..n - 1).rev() {
        x[i] -= c[i + 1] * x[i + 1];
    }
    x
}

/// A periodic planar track r(t) = (x(t), y(t)) in mm, each coordinate a
/// [`PeriodicSpline`] on the same samples: the prescribed motion of a hinge,
/// a papillary tip or a digitised leaflet node over one cardiac period.
#[derive(Clone, Debug, PartialEq)]
pub struct Track2 {
    x: PeriodicSpline,
    y: PeriodicSpline,
}

impl Track2 {
    /// The track through positions `xy_mm[i]` (mm) at times `t_s[i]` (s),
    /// with period `period_s` (s); the same rules as [`PeriodicSpline::new`].
    pub fn new(t_s: &[Real], xy_mm: &[Vec2], period_s: Real) -> Result<Self, TrackError> {
        let xs: Vec<Real> = xy_mm.iter().map(|p| p.x).collect();
        let ys: Vec<Real> = xy_mm.iter().map(|p| p.y).collect();
        Ok(Self { x: PeriodicSpline::new(t_s, &xs, period_s)?, y: PeriodicSpline::new(t_s, &ys, period_s)? })
    }

    /// The period T, s.
    pub fn period_s(&self) -> Real {
        self.x.period_s()
    }

    /// The position r(t), mm, at time t (s; wrapped into one period).
    pub fn eval(&self, t: Real) -> Vec2 {
        Vec2::new(self.x.eval(t), self.y.eval(t))
    }

    /// The velocity dr/dt, mm/s, at time t (s).
    pub fn velocity(&self, t: Real) -> Vec2 {
        Vec2::new(self.x.d1(t), self.y.d1(t))
    }

    /// The acceleration d²r/dt², mm/s², at time t (s).
    pub fn acceleration(&self, t: Real) -> Vec2 {
        Vec2::new(self.x.d2(t), self.y.d2(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Irregular samples with the first one after t = 0, so the period
    /// boundary falls inside the wrap-around interval.
    fn irregular() -> (Vec<Real>, Vec<Real>, Real) {
        let t = vec![0.05, 0.12, 0.3, 0.34, 0.52, 0.7, 0.88];
        let v = vec![1.0, -2.0, 0.5, 3.0, 2.5, -1.0, 0.0];
        (t, v, 0.91)
    }

    #[test]
    fn interpolates_the_samples() {
        let (t, v, p) = irregular();
        let s = PeriodicSpline::new(&t, &v, p).unwrap();
        for (ti, vi) in t.iter().zip(&v) {
            assert!((s.eval(*ti) - vi).abs() < 1e-12, "at {ti}");
            // One period later and earlier, too.
            assert!((s.eval(ti + p) - vi).abs() < 1e-9);
            assert!((s.eval(ti - 3.0 * p) - vi).abs() < 1e-9);
        }
    }

    /// Left and right limits of value, d1 and d2 agree at every knot, at the
    /// period boundary t = T and at t = 0. Within +/- 1e-9 s the smooth part
    /// of each quantity drifts by at most |next derivative| x 2e-9, so the
    /// tolerance is relative to the quantity's scale (a kink or jump would be
    /// of order one relative to it).
    fn check_continuity(s: &PeriodicSpline, at: &[Real]) {
        let e = 1e-9;
        for &tk in at {
            let (l0, r0) = (s.eval(tk - e), s.eval(tk + e));
            let (l1, r1) = (s.d1(tk - e), s.d1(tk + e));
            let (l2, r2) = (s.d2(tk - e), s.d2(tk + e));
            let close = |l: Real, r: Real, tol: Real| (l - r).abs() <= tol * (1.0 + l.abs());
            assert!(close(l0, r0, 1e-7), "C0 at {tk}: {l0} vs {r0}");
            assert!(close(l1, r1, 1e-5), "C1 at {tk}: {l1} vs {r1}");
            assert!(close(l2, r2, 1e-5), "C2 at {tk}: {l2} vs {r2}");
        }
    }

    #[test]
    fn c2_across_knots_and_period() {
        let (t, v, p) = irregular();
        let s = PeriodicSpline::new(&t, &v, p).unwrap();
        let mut at = t.clone();
        at.push(p);
        at.push(0.0);
        at.push(t[0] + p);
        check_continuity(&s, &at);
        // The second derivative is not trivially zero (a real cubic).
        assert!(t.iter().any(|&tk| s.d2(tk).abs() > 1.0));
    }

    #[test]
    fn c2_with_a_sample_at_zero_and_two_samples() {
        let t = [0.0, 0.2, 0.5];
        let v = [3.0, -1.0, 4.0];
        let s = PeriodicSpline::new(&t, &v, 0.91).unwrap();
        check_continuity(&s, &[0.0, 0.2, 0.5, 0.91]);
        let s2 = PeriodicSpline::new(&[0.1, 0.4], &[1.0, 2.0], 0.91).unwrap();
        assert!((s2.eval(0.1) - 1.0).abs() < 1e-12);
        assert!((s2.eval(0.4) - 2.0).abs() < 1e-12);
        check_continuity(&s2, &[0.1, 0.4, 0.91, 1.01]);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let (t, v, p) = irregular();
        let s = PeriodicSpline::new(&t, &v, p).unwrap();
        let h = 1e-6;
        for k in 0..50 {
            let tt = 0.013 + k as Real * 0.0371;
            let fd1 = (s.eval(tt + h) - s.eval(tt - h)) / (2.0 * h);
            let fd2 = (s.d1(tt + h) - s.d1(tt - h)) / (2.0 * h);
            assert!((fd1 - s.d1(tt)).abs() < 1e-4 * (1.0 + fd1.abs()), "d1 at {tt}");
            assert!((fd2 - s.d2(tt)).abs() < 1e-3 * (1.0 + fd2.abs()), "d2 at {tt}");
        }
    }

    #[test]
    fn reproduces_a_sine() {
        let p = 0.91;
        let n = 16;
        let t: Vec<Real> = (0..n).map(|k| k as Real * p / n as Real).collect();
        let v: Vec<Real> = t.iter().map(|&t| (2.0 * PI * t / p).sin()).collect();
        let s = PeriodicSpline::new(&t, &v, p).unwrap();
        let w = 2.0 * PI / p;
        for k in 0..1000 {
            let tt = -p + 3.0 * p * k as Real / 1000.0;
            assert!((s.eval(tt) - (w * tt).sin()).abs() < 1e-3, "value at {tt}");
            // Velocity relative to its amplitude w.
            assert!((s.d1(tt) - w * (w * tt).cos()).abs() < 1e-2 * w, "d1 at {tt}");
        }
    }

    #[test]
    fn one_sample_is_constant() {
        let s = PeriodicSpline::new(&[0.3], &[-7.5], 0.91).unwrap();
        for tt in [-1.0, 0.0, 0.3, 0.5, 0.9, 2.7] {
            assert_eq!(s.eval(tt), -7.5);
            assert_eq!(s.d1(tt), 0.0);
            assert_eq!(s.d2(tt), 0.0);
        }
        let tr = Track2::new(&[0.0], &[Vec2::new(1.0, 2.0)], 0.91).unwrap();
        assert_eq!(tr.eval(0.77), Vec2::new(1.0, 2.0));
        assert_eq!(tr.velocity(0.77), Vec2::zeros());
    }

    #[test]
    fn large_sample_count_matches_dense_solve() {
        // Sherman-Morrison against a dense LU of the same cyclic system.
        let n = 40;
        let p = 0.91;
        let t: Vec<Real> = (0..n).map(|k| (k as Real + 0.3 * ((k * 7 % 5) as Real) / 5.0) * p / n as Real).collect();
        let v: Vec<Real> = (0..n).map(|k| ((k * 13 % 11) as Real) - 5.0).collect();
        let s = PeriodicSpline::new(&t, &v, p).unwrap();
        let mut tk = t.clone();
        tk.push(t[0] + p);
        let h: Vec<Real> = (0..n).map(|i| tk[i + 1] - tk[i]).collect();
        let mut a = nalgebra::DMatrix::zeros(n, n);
        let mut r = nalgebra::DVector::zeros(n);
        for i in 0..n {
            let im = (i + n - 1) % n;
            let ip = (i + 1) % n;
            a[(i, im)] += h[im];
            a[(i, i)] += 2.0 * (h[im] + h[i]);
            a[(i, ip)] += h[i];
            r[i] = 6.0 * ((v[ip] - v[i]) / h[i] - (v[i] - v[im]) / h[im]);
        }
        let m = a.lu().solve(&r).unwrap();
        for i in 0..n {
            assert!((s.d2(t[i]) - m[i]).abs() < 1e-8 * (1.0 + m[i].abs()));
        }
    }

    #[test]
    fn bad_samples_are_typed_errors() {
        let p = 0.91;
        assert_eq!(PeriodicSpline::new(&[], &[], p), Err(TrackError::Empty));
        assert!(matches!(
            PeriodicSpline::new(&[0.0, 0.1], &[1.0], p),
            Err(TrackError::LengthMismatch { times: 2, values: 1 })
        ));
        assert!(matches!(PeriodicSpline::new(&[0.0], &[1.0], 0.0), Err(TrackError::BadPeriod { .. })));
        assert!(matches!(
            PeriodicSpline::new(&[0.0, 0.91], &[1.0, 2.0], p),
            Err(TrackError::TimeOutOfRange { index: 1, .. })
        ));
        assert!(matches!(PeriodicSpline::new(&[-0.1], &[1.0], p), Err(TrackError::TimeOutOfRange { index: 0, .. })));
        assert!(matches!(
            PeriodicSpline::new(&[0.0, 0.2, 0.2], &[1.0, 2.0, 3.0], p),
            Err(TrackError::NotIncreasing { index: 2, .. })
        ));
        assert!(matches!(
            PeriodicSpline::new(&[0.0, Real::NAN], &[1.0, 2.0], p),
            Err(TrackError::NonFiniteTime { index: 1, .. })
        ));
        assert!(matches!(
            PeriodicSpline::new(&[0.0], &[Real::INFINITY], p),
            Err(TrackError::NonFiniteValue { index: 0, .. })
        ));
        let msg = PeriodicSpline::new(&[0.0, 0.95], &[1.0, 2.0], p).unwrap_err().to_string();
        assert!(msg.contains("sample 1") && msg.contains("0.95"), "{msg}");
    }

    #[test]
    fn track2_velocity_of_a_circle() {
        let p = 1.0;
        let n = 32;
        let t: Vec<Real> = (0..n).map(|k| k as Real / n as Real).collect();
        let xy: Vec<Vec2> = t.iter().map(|&t| Vec2::new((2.0 * PI * t).cos(), (2.0 * PI * t).sin()) * 3.0).collect();
        let tr = Track2::new(&t, &xy, p).unwrap();
        assert_eq!(tr.period_s(), 1.0);
        for k in 0..100 {
            let tt = k as Real * 0.0123;
            assert!((tr.eval(tt).norm() - 3.0).abs() < 1e-4);
            // |v| = 2 pi r, perpendicular to r.
            assert!((tr.velocity(tt).norm() - 6.0 * PI).abs() < 1e-2);
            assert!(tr.velocity(tt).dot(&tr.eval(tt)).abs() < 1e-2);
        }
    }
}
