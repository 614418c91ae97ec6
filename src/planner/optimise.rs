//! Continuous lengths of one layout, with argmin.
//!
//! The objective (peak force, utilisation, cv, with a penalty for violated
//! limits) is a maximum over chordae: continuous but not smooth in the
//! lengths, and flat where a neochord is slack. Hence derivative-free
//! solvers: for one neochord a coarse scan of the length range (which finds
//! the basin and steps over flat slack plateaus) and Brent's method on the
//! bracket around the best scan point; for several, Nelder-Mead started at
//! the best single-neochord lengths. Measured on the regurgitation problem
//! (see the closing note of the planner issue) this was as good as a fine
//! grid and far cheaper; gradients from the implicit-function theorem would
//! not help at the kinks of a minimax.

use super::evaluate::{Evaluator, Metrics};
use crate::Real;
use argmin::core::{CostFunction, Error, Executor};
use argmin::solver::brent::BrentOpt;
use argmin::solver::neldermead::NelderMead;
use std::cell::RefCell;

/// Adapter: the evaluator as argmin's cost function (the model knows nothing
/// of the optimiser). Lengths outside the bounds are clamped and penalised.
struct Cost<'a> {
    ev: RefCell<&'a mut Evaluator>,
    bounds: (Real, Real),
    tol: Real,
    best: RefCell<Option<(Real, Vec<Real>, Metrics)>>,
}

impl Cost<'_> {
    fn value(&self, lengths: &[Real]) -> Real {
        let (lo, hi) = self.bounds;
        let clamped: Vec<Real> = lengths.iter().map(|l| l.clamp(lo, hi)).collect();
        let outside: Real = lengths.iter().zip(&clamped).map(|(a, b)| (a - b).abs()).sum();
        let mut ev = self.ev.borrow_mut();
        let m = ev.eval_robust(&clamped, self.tol);
        let plan = ev.plan().clone();
        let v = m.penalised(&plan) + 10.0 * outside;
        let mut best = self.best.borrow_mut();
        let better = match best.as_ref() {
            None => true,
            Some((bv, bl, _)) => v < *bv || (v == *bv && clamped < *bl),
        };
        if better && outside == 0.0 {
            *best = Some((v, clamped, m));
        }
        v
    }
}

impl CostFunction for Cost<'_> {
    type Param = Vec<Real>;
    type Output = Real;
    fn cost(&self, p: &Self::Param) -> Result<Self::Output, Error> {
        Ok(self.value(p))
    }
}

struct Cost1<'a, 'b>(&'b Cost<'a>);

impl CostFunction for Cost1<'_, '_> {
    type Param = Real;
    type Output = Real;
    fn cost(&self, p: &Real) -> Result<Real, Error> {
        Ok(self.0.value(&[*p]))
    }
}

/// The best lengths found for a layout, with their metrics.
#[derive(Clone, Debug)]
pub struct Optimum {
    /// Lengths, mm.
    pub lengths: Vec<Real>,
    /// Metrics there.
    pub metrics: Metrics,
    /// Penalised objective there.
    pub value: Real,
}

/// Points of the coarse scan of one length.
pub const SCAN_POINTS: usize = 10;

/// Optimises the lengths of the evaluator's neochordae within `bounds`,
/// starting from `start` (one per neochord). `tol` is the plan's length
/// tolerance (robust evaluation when > 0).
pub fn optimise(ev: &mut Evaluator, start: &[Real], bounds: (Real, Real), tol: Real) -> Optimum {
    let k = start.len();
    let cost = Cost { ev: RefCell::new(ev), bounds, tol, best: RefCell::new(None) };
    let (lo, hi) = bounds;
    if k == 0 {
        cost.value(&[]);
    } else if k == 1 {
        // Coarse scan, then Brent on the bracket around the best point.
        let h = (hi - lo) / (SCAN_POINTS - 1) as Real;
        let mut vals = Vec::with_capacity(SCAN_POINTS);
        for i in 0..SCAN_POINTS {
            vals.push(cost.value(&[lo + h * i as Real]));
        }
        let ib = (0..SCAN_POINTS).min_by(|&a, &b| vals[a].total_cmp(&vals[b])).unwrap_or(0);
        let a = lo + h * ib.saturating_sub(1) as Real;
        let b = (lo + h * (ib + 1) as Real).min(hi);
        let solver = BrentOpt::new(a, b).set_tolerance(1e-6, 1e-3);
        let _ = Executor::new(Cost1(&cost), solver).configure(|s| s.max_iters(40)).run();
    } else {
        // Nelder-Mead from the start, simplex steps of 1.5 mm.
        let x0: Vec<Real> = start.iter().map(|l| l.clamp(lo, hi)).collect();
        let mut simplex = vec![x0.clone()];
        for i in 0..k {
            let mut p = x0.clone();
            p[i] = if p[i] + 1.5 <= hi { p[i] + 1.5 } else { p[i] - 1.5 };
            simplex.push(p);
        }
        if let Ok(solver) = NelderMead::new(simplex).with_sd_tolerance(1e-5) {
            let _ = Executor::new(&cost, solver).configure(|s| s.max_iters(60 * k as u64)).run();
        }
    }
    let best = cost.best.into_inner();
    match best {
        Some((value, lengths, metrics)) => Optimum { lengths, metrics, value },
        None => {
            let l: Vec<Real> = start.iter().map(|l| l.clamp(lo, hi)).collect();
            let ev = cost.ev.into_inner();
            let m = ev.eval(&l);
            let v = m.penalised(ev.plan());
            Optimum { lengths: l, metrics: m, value: v }
        }
    }
}

impl<'a> CostFunction for &Cost<'a> {
    type Param = Vec<Real>;
    type Output = Real;
    fn cost(&self, p: &Self::Param) -> Result<Self::Output, Error> {
        Ok(self.value(p))
    }
}
