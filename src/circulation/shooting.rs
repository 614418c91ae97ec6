//! The periodic orbit by Newton shooting on the period map P: x(0) -> x(T)
//! (model.md "Circulation"; the thesis uses a Newton-Krylov solver, which at
//! 14 unknowns is a dense Newton with the exact derivative of the map).
//!
//! A closed loop conserves its total volume w·x, so w·(P(x) - x) = 0 for
//! every x: the Jacobian M - I of the periodicity equations is singular
//! along it. One equation (the one `replace` names) is replaced by
//! w·x = V, which fixes the volume and makes the system regular; nothing is
//! lost, since the dropped equation is a combination of the others.
//!
//! Globalisation: a full Newton step is taken when it lowers the
//! periodicity residual; otherwise the step is halved (at most 4 times) and,
//! failing that, the iteration falls back on one plain period x <- P(x)
//! (the physical transient, which always moves toward the attracting
//! orbit). From the cold start the first iterations are such transients.

use super::integrator::StepFailure;
use crate::Real;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// A period map and what the shooting needs to know of it.
pub trait PeriodMap {
    /// Number of unknowns.
    fn dim(&self) -> usize;
    /// x(T) from x(0); with `jac`, also dx(T)/dx(0) written into it.
    fn map(&mut self, x: &DVector<Real>, jac: Option<&mut DMatrix<Real>>) -> Result<DVector<Real>, StepFailure>;
    /// A conserved linear invariant: weights w, the value V to fix, and the
    /// index of the periodicity equation to replace by w·x = V.
    fn invariant(&self) -> Option<(DVector<Real>, Real, usize)>;
}

/// A step that cuts the residual by less than this factor asks for a fresh
/// derivative of the map at the next iterate (an integration with its
/// sensitivity, about three periods' work); better steps update the old
/// derivative by Broyden's rank-one formula at the cost of one period.
const FRESH_RATIO: Real = 0.3;

/// Settings of the shooting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShootingSettings {
    /// Largest number of Newton iterations (including transient periods).
    /// Default 40.
    pub max_iter: usize,
    /// Periodicity tolerance: max_i |x_i(T) - x_i(0)| in the state's units
    /// (ml, mmHg, ml/s). Default 1e-7.
    pub tol: Real,
}

impl Default for ShootingSettings {
    fn default() -> Self {
        Self { max_iter: 40, tol: 1e-7 }
    }
}

/// How the orbit search ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OrbitStatus {
    /// Periodic within the tolerance.
    Converged,
    /// Stopped at the iteration limit.
    NotConverged,
    /// The integration failed (reason).
    IntegrationFailed(String),
}

/// The outcome of an orbit search.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrbitReport {
    /// Converged or why not.
    pub status: OrbitStatus,
    /// Newton iterations (each one period with its derivative), plus plain
    /// transient periods taken as fallback.
    pub iterations: usize,
    /// Periods integrated in all (including line-search trials).
    pub periods: usize,
    /// Periodicity residual max_i |x_i(T) - x_i(0)| of the returned state
    /// (ml, mmHg, ml/s).
    pub residual: Real,
    /// "newton-shooting" or "cycling".
    pub method: &'static str,
}

fn residual(px: &DVector<Real>, x: &DVector<Real>) -> Real {
    (px - x).amax()
}

/// Newton shooting from `x0`. Returns the initial state of the orbit (or
/// the last iterate), the report (the residual is that of the returned
/// state) and the last derivative of the map.
///
/// With `jac0` (the derivative from a coarser grid, say), the iteration
/// starts from it. The derivative of the map (the expensive part: a period
/// with its sensitivity) is recomputed only when the last step cut the
/// residual by less than `FRESH_RATIO`; otherwise Broyden's update keeps
/// it current from the steps taken (quasi-Newton, superlinear).
pub fn newton_shooting(
    map: &mut impl PeriodMap,
    x0: DVector<Real>,
    settings: &ShootingSettings,
    jac0: Option<DMatrix<Real>>,
) -> (DVector<Real>, OrbitReport, DMatrix<Real>) {
    let n = map.dim();
    let inv = map.invariant();
    let mut x = x0;
    let mut periods = 1;
    let report = |status, iterations, periods, residual| OrbitReport {
        status,
        iterations,
        periods,
        residual,
        method: "newton-shooting",
    };
    let (mut jac, first) = match jac0 {
        Some(j) => {
            let p = map.map(&x, None);
            (j, p)
        }
        None => {
            let mut j = DMatrix::zeros(n, n);
            let p = map.map(&x, Some(&mut j));
            (j, p)
        }
    };
    let mut px = match first {
        Ok(p) => p,
        Err(e) => return (x, report(OrbitStatus::IntegrationFailed(e.to_string()), 0, 1, Real::NAN), jac),
    };
    let mut res = residual(&px, &x);
    let mut iterations = 0;
    let mut ratio: Real = 0.0;
    while res > settings.tol {
        if iterations >= settings.max_iter {
            return (x, report(OrbitStatus::NotConverged, iterations, periods, res), jac);
        }
        iterations += 1;
        // (M - I) d = -(P(x) - x), one row replaced by w·d = V - w·x.
        let mut a = jac.clone();
        for i in 0..n {
            a[(i, i)] -= 1.0;
        }
        let mut b = &x - &px;
        if let Some((w, v, k)) = &inv {
            a.set_row(*k, &w.transpose());
            b[*k] = v - w.dot(&x);
        }
        // A fresh derivative when the last step made poor progress;
        // otherwise Broyden's rank-one update of the old one (below).
        let fresh = ratio > FRESH_RATIO;
        let step = a.lu().solve(&b);
        let mut accepted = false;
        if let Some(d) = step.filter(|d| d.iter().all(|v| v.is_finite())) {
            let mut lambda = 1.0;
            for _ in 0..5 {
                let xt = &x + &d * lambda;
                let mut jt = DMatrix::zeros(n, n);
                periods += 1;
                if let Ok(pt) = map.map(&xt, fresh.then_some(&mut jt)) {
                    let rt = residual(&pt, &xt);
                    if rt.is_finite() && rt < res {
                        if fresh {
                            jac = jt;
                        } else {
                            // Broyden: M += (dP - M dx) dx^T / (dx^T dx).
                            let dx = &xt - &x;
                            let dp = &pt - &px;
                            let nn = dx.norm_squared();
                            if nn > 0.0 {
                                let u = (dp - &jac * &dx) / nn;
                                jac += u * dx.transpose();
                            }
                        }
                        x = xt;
                        px = pt;
                        ratio = rt / res;
                        res = rt;
                        accepted = true;
                        break;
                    }
                }
                lambda *= 0.5;
            }
        }
        if !accepted {
            // One physical period from x (the transient toward the orbit),
            // with a fresh derivative.
            x = px;
            periods += 1;
            px = match map.map(&x, Some(&mut jac)) {
                Ok(p) => p,
                Err(e) => {
                    let st = OrbitStatus::IntegrationFailed(e.to_string());
                    return (x, report(st, iterations, periods, Real::NAN), jac);
                }
            };
            let r = residual(&px, &x);
            ratio = 1.0;
            res = r;
        }
    }
    (x, report(OrbitStatus::Converged, iterations, periods, res), jac)
}

/// The reference method: integrate period after period from `x0` until the
/// state repeats within `settings.tol` (at most `max_periods`).
pub fn cycle_until_periodic(
    map: &mut impl PeriodMap,
    x0: DVector<Real>,
    settings: &ShootingSettings,
    max_periods: usize,
) -> (DVector<Real>, OrbitReport) {
    let mut x = x0;
    let mut res = Real::INFINITY;
    let mut periods = 0;
    while periods < max_periods {
        let px = match map.map(&x, None) {
            Ok(p) => p,
            Err(e) => {
                let status = OrbitStatus::IntegrationFailed(e.to_string());
                return (
                    x,
                    OrbitReport { status, iterations: periods, periods, residual: Real::NAN, method: "cycling" },
                );
            }
        };
        periods += 1;
        res = residual(&px, &x);
        if res <= settings.tol {
            return (
                x,
                OrbitReport {
                    status: OrbitStatus::Converged,
                    iterations: periods,
                    periods,
                    residual: res,
                    method: "cycling",
                },
            );
        }
        x = px;
    }
    (
        x,
        OrbitReport {
            status: OrbitStatus::NotConverged,
            iterations: periods,
            periods,
            residual: res,
            method: "cycling",
        },
    )
}
