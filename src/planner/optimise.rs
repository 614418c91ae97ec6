//! Continuous lengths of one layout, with argmin.
//!
//! The objective (peak force, utilisation, cv, with a penalty for violated
//! limits) is a maximum over chordae: continuous but not smooth in the
//! lengths, and flat where a neochord is slack. For one neochord a scan of
//! the length range every 0.5 mm, refined by bisection wherever two
//! infeasible probes are not certified infeasible by their constraint
//! values and slopes (so that no feasible piece is stepped over; coaptation
//! is continuous in the length) and not flail at the same node at both
//! ends (a piece narrower than the scan step cannot be sewn), then Brent's
//! method between the neighbours of the best probe (on the regurgitation
//! problem this matches a 0.02 mm grid, tests/planner.rs). For several
//! neochordae, sequential quadratic steps on the sensitivities
//! ([`super::sqp`]) from two or three starts ([`optimise`]).

use super::evaluate::{Evaluator, Metrics};
use super::sqp::SqpResult;
use crate::Real;
use crate::case::Plan;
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
    /// One length of a single neochord, as a [`Probe`].
    fn probe(&self, l: Real) -> Probe {
        let (v, m) = self.eval(&[l]);
        let flail = match m.status {
            crate::mechanics::Status::Flail { node } => Some(node),
            _ => None,
        };
        Probe { length: l, value: v, feasible: m.feasible, g: m.constraints, flail }
    }

    fn value(&self, lengths: &[Real]) -> Real {
        self.eval(lengths).0
    }

    fn eval(&self, lengths: &[Real]) -> (Real, Metrics) {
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
            *best = Some((v, clamped, m.clone()));
        }
        (v, m)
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

/// A start of the several-neochordae search puts every neochord this much
/// shorter than its span at rest (taut), mm.
pub const SQP_TAUT_MM: Real = 1.5;

/// Spacing of the scan of one length, mm.
pub const SCAN_STEP_MM: Real = 0.5;
/// Narrowest interval the scan refines to, mm.
pub const SCAN_MIN_MM: Real = 0.05;
/// Safety factor on the slopes of the constraints estimated from the scan.
pub const SLOPE_SAFETY: Real = 2.0;

/// One evaluated length of a single-neochord scan.
#[derive(Clone, Debug)]
pub struct Probe {
    /// Length, mm.
    pub length: Real,
    /// Penalised objective.
    pub value: Real,
    /// Feasible there.
    pub feasible: bool,
    /// Constraint values (empty when the solve failed).
    pub g: Vec<Real>,
    /// The node of the leaflet part that is flail there, if the solve
    /// ended flail.
    pub flail: Option<String>,
}

/// Whether no length strictly between probes `a` and `b` (both infeasible)
/// can be feasible: some constraint is violated at both ends by more than a
/// function with slope at most `slopes[j]` can recover over the interval
/// (min over [a, b] >= (g_a + g_b - L h) / 2 > 0).
fn certified_infeasible(a: &Probe, b: &Probe, slopes: &[Real]) -> bool {
    if a.g.is_empty() || b.g.is_empty() {
        return false;
    }
    let h = (b.length - a.length).abs();
    a.g.iter().zip(&b.g).zip(slopes).any(|((ga, gb), l)| *ga > 0.0 && *gb > 0.0 && ga + gb > l * h)
}

/// The largest secant slope of each constraint over adjacent probes, times
/// [`SLOPE_SAFETY`].
fn slope_bounds(probes: &[Probe]) -> Vec<Real> {
    let n = probes.iter().map(|p| p.g.len()).max().unwrap_or(0);
    let mut out = vec![0.0; n];
    for w in probes.windows(2) {
        if w[0].g.len() != n || w[1].g.len() != n {
            continue;
        }
        let h = (w[1].length - w[0].length).abs().max(1e-12);
        for j in 0..n {
            out[j] = Real::max(out[j], (w[1].g[j] - w[0].g[j]).abs() / h);
        }
    }
    out.iter().map(|v| SLOPE_SAFETY * v).collect()
}

/// Scans one neochord's length over `bounds` so that no feasible piece is
/// stepped over: a scan every [`SCAN_STEP_MM`], then every interval between
/// two infeasible probes that is not certified infeasible (a constraint
/// violated at both ends by more than its estimated slope allows) is
/// bisected, down to [`SCAN_MIN_MM`]. The constraints are continuous in the
/// length (coaptation is measured continuously), so a feasible piece wider
/// than the final resolution, or one whose constraints are no steeper than
/// twice the steepest slope the scan saw, is found. An interval whose two
/// ends are flail at the same node is not bisected: a feasible piece there
/// would be narrower than [`SCAN_STEP_MM`], unsewable.
fn scan(cost: &Cost, bounds: (Real, Real)) -> Vec<Probe> {
    let (lo, hi) = bounds;
    let n = (((hi - lo) / SCAN_STEP_MM).ceil() as usize).max(1);
    let mut probes: Vec<Probe> = (0..=n)
        .map(|i| {
            let l = if i == n { hi } else { lo + (hi - lo) * i as Real / n as Real };
            cost.probe(l)
        })
        .collect();
    for _round in 0..8 {
        let slopes = slope_bounds(&probes);
        let mut added = Vec::new();
        for w in probes.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            if a.feasible || b.feasible || b.length - a.length < 2.0 * SCAN_MIN_MM {
                continue;
            }
            // The same leaflet part flail at both ends: a feasible piece
            // between would be narrower than the scan step, a length no
            // surgeon can sew to (the sewing error is 1-2 mm), and bisecting
            // down to SCAN_MIN_MM cost 7 flail solves per interval (on
            // `regurgitation-pl` up to 4 neochordae, 400 solves of about 150
            // Newton and pseudo-time steps each, a tenth of the plan).
            if a.flail.is_some() && a.flail == b.flail {
                continue;
            }
            if !certified_infeasible(a, b, &slopes) {
                added.push(cost.probe(0.5 * (a.length + b.length)));
            }
        }
        if added.is_empty() {
            break;
        }
        probes.extend(added);
        probes.sort_by(|a, b| a.length.total_cmp(&b.length));
    }
    probes
}

/// Optimises the lengths of the evaluator's neochordae within `bounds`,
/// starting from `start` (one per neochord). `tol` is the plan's length
/// tolerance (robust evaluation when > 0). One neochord: `scan`, then
/// Brent between the neighbours of the best probe. Several: sequential
/// quadratic steps ([`super::sqp`]) from two or three starts built from
/// `start` (the best single-neochord lengths) and the taut lengths.
pub fn optimise(ev: &mut Evaluator, start: &[Real], bounds: (Real, Real), tol: Real) -> Optimum {
    let k = start.len();
    if k >= 2 {
        // Sequential quadratic steps on the sensitivities, from every
        // neochord taut (SQP_TAUT_MM shorter than its span at rest: a slack
        // neochord has no gradient to follow), from the midpoint of that and
        // the best single-neochord lengths, and, for two neochordae, from
        // the best single-neochord lengths themselves. The best is kept.
        // With three or more neochordae the single-neochord lengths leave
        // most of them slack (each alone carries the load at its own
        // optimum), where the search cannot move them: on the shipped
        // problems that start won only layouts that end folded or more than
        // 3 % from the best, at a third of the solves (docs/performance.md).
        let plan = ev.plan().clone();
        let taut: Vec<Real> = ev.span_lengths().iter().map(|s| (s - SQP_TAUT_MM).clamp(bounds.0, bounds.1)).collect();
        let mid: Vec<Real> = start.iter().zip(&taut).map(|(a, b)| 0.5 * (a + b)).collect();
        let starts = if k == 2 { vec![start.to_vec(), taut, mid] } else { vec![taut, mid] };
        let mut best: Option<SqpResult> = None;
        for s0 in starts {
            if best.as_ref().is_some_and(|b| b.lengths == s0) {
                continue;
            }
            let r = sqp_from(ev, &s0, bounds, tol, &plan);
            if best.as_ref().is_none_or(|b| r.value < b.value) {
                best = Some(r);
            }
        }
        let r = best.expect("at least two starts");
        return Optimum { lengths: r.lengths, metrics: r.metrics, value: r.value };
    }
    let cost = Cost { ev: RefCell::new(ev), bounds, tol, best: RefCell::new(None) };
    let (lo, hi) = bounds;
    if k == 0 {
        cost.value(&[]);
    } else if k == 1 {
        let probes = scan(&cost, bounds);
        brent_around(&cost, &probes, best_probe(&probes));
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

/// The sequential quadratic steps ([`super::sqp`]) from `start` on the
/// penalised objective with the length tolerance `tol`.
fn sqp_from(ev: &mut Evaluator, start: &[Real], bounds: (Real, Real), tol: Real, plan: &Plan) -> SqpResult {
    let mut val = |ev: &mut Evaluator, l: &[Real]| {
        let m = ev.eval_robust(l, tol);
        (m.penalised(plan), m)
    };
    super::sqp::minimise(ev, start, bounds, &mut val)
}

/// The index of the scan's best (lowest penalised) probe.
fn best_probe(probes: &[Probe]) -> usize {
    (0..probes.len()).min_by(|&a, &b| probes[a].value.total_cmp(&probes[b].value)).unwrap_or(0)
}

/// Brent's method between the neighbours of probe `ib` (the cost keeps the
/// best point it sees).
fn brent_around(cost: &Cost, probes: &[Probe], ib: usize) {
    let a = probes[ib.saturating_sub(1)].length;
    let b = probes[(ib + 1).min(probes.len() - 1)].length;
    if b > a {
        let solver = BrentOpt::new(a, b).set_tolerance(1e-6, 1e-3);
        let _ = Executor::new(Cost1(cost), solver).configure(|s| s.max_iters(40)).run();
    }
}

/// Half-width of the window [`refine`] scans around its start, mm.
pub const REFINE_WINDOW_MM: Real = 3.0;

/// The optimum of the evaluator's lengths near `start`, an optimum of the
/// same layout on another model (the second stage of a multi-fidelity plan,
/// `super::search`): one neochord, the [`scan`] of
/// `start` ± [`REFINE_WINDOW_MM`] (within `bounds`) and Brent's method
/// between the neighbours of its best probe, or the whole [`optimise`] when
/// that best probe lies on an edge of the window that is not a bound (the
/// optimum may be further); several neochordae, the sequential quadratic
/// steps from `start` alone. The same answer as [`optimise`] whenever the
/// optimum of this model is within the window of `start` and the objective
/// has no better piece outside it.
pub fn refine(ev: &mut Evaluator, start: &[Real], bounds: (Real, Real), tol: Real) -> Optimum {
    let k = start.len();
    if k != 1 {
        if k == 0 {
            return optimise(ev, start, bounds, tol);
        }
        let plan = ev.plan().clone();
        let r = sqp_from(ev, start, bounds, tol, &plan);
        return Optimum { lengths: r.lengths, metrics: r.metrics, value: r.value };
    }
    let (lo, hi) = bounds;
    let s = start[0].clamp(lo, hi);
    let window = ((s - REFINE_WINDOW_MM).max(lo), (s + REFINE_WINDOW_MM).min(hi));
    let edge = {
        let cost = Cost { ev: RefCell::new(&mut *ev), bounds, tol, best: RefCell::new(None) };
        let probes = scan(&cost, window);
        let ib = best_probe(&probes);
        let at_open_edge = (ib == 0 && window.0 > lo) || (ib + 1 == probes.len() && window.1 < hi);
        if !at_open_edge {
            brent_around(&cost, &probes, ib);
            cost.best.into_inner()
        } else {
            None
        }
    };
    match edge {
        Some((value, lengths, metrics)) => Optimum { lengths, metrics, value },
        None => optimise(ev, start, bounds, tol),
    }
}
