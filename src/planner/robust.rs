//! Where to sew: the robust lengths of a layout and its length windows
//! (model.md, "The planner", Lengths and Output).
//!
//! - [`robust_lengths`]: among the lengths whose nominal objective is within
//!   `tie_rel` of the layout's optimum (its tie band), the ones with the
//!   highest P(success), so that a plan is not reported on the edge of its
//!   feasible window when the objective is flat there.
//! - [`length_windows`]: per neochord, the lengths over which the plan stays
//!   nominally feasible with the others fixed.
//! - [`common_margin`]: the format-1 window of a plan with several
//!   neochordae, the common +/- margin around its lengths.
//!
//! Windows are walked outward in steps of [`WINDOW_STEP_MM`] and every step
//! between two feasible lengths that the constraint margins do not certify
//! (a constraint g with slope at most L stays below 0 on [a, b] when
//! g_a + g_b + L h < 0) is checked at its midpoint, so that an infeasible
//! sliver inside a window is not stepped over; the edge is bisected to
//! [`WINDOW_RESOLUTION_MM`]. Windows are not clipped to `plan.length_mm`:
//! a length on the search bound has the window the physics gives it, within
//! [`WINDOW_REACH_MM`] beyond the bounds.

use super::evaluate::Evaluator;
use super::ranked::MEANINGFUL_FORCE_N;
use crate::Real;
use crate::case::Plan;
use crate::montecarlo::Draws;

/// Step of the outward walk of a window, mm.
pub const WINDOW_STEP_MM: Real = 0.25;
/// Resolution of a window's edges, mm.
pub const WINDOW_RESOLUTION_MM: Real = 0.01;
/// How far beyond `plan.length_mm` a window may reach, mm.
pub const WINDOW_REACH_MM: Real = 10.0;
/// Shortest neochord a window may reach, mm (a suture loop needs a knot).
pub const MIN_NEOCHORD_MM: Real = 2.0;
/// Step between the candidate lengths of the tie band, mm.
pub const BAND_STEP_MM: Real = 0.25;
/// Most candidate lengths of one neochord screened for P(success): the
/// ends, quartiles and middle of its tie band.
pub const BAND_CANDIDATES: usize = 5;
/// Safety factor on the constraint slopes seen along a walk.
const SLOPE_SAFETY: Real = 2.0;

/// The lengths a window search may visit.
pub fn window_limits(plan: &Plan) -> (Real, Real) {
    ((plan.length_mm.0 - WINDOW_REACH_MM).max(MIN_NEOCHORD_MM), plan.length_mm.1 + WINDOW_REACH_MM)
}

/// Feasibility and constraint values at `lengths` over the band ±`tol`
/// (0: nominal), canonical (from rest: the branch the plan is reported on).
fn probe(ev: &mut Evaluator, lengths: &[Real], tol: Real) -> (bool, Vec<Real>) {
    probe_mode(ev, lengths, tol, true)
}

/// [`probe`], warm-started from the last solve when `canonical` is false.
fn probe_mode(ev: &mut Evaluator, lengths: &[Real], tol: Real, canonical: bool) -> (bool, Vec<Real>) {
    let was = ev.canonical;
    ev.canonical = canonical;
    let m = ev.eval_robust(lengths, tol);
    ev.canonical = was;
    (m.feasible, m.constraints)
}

/// Whether every constraint stays negative between two feasible points
/// `h` apart given slope bounds.
fn certified(ga: &[Real], gb: &[Real], slopes: &[Real], h: Real) -> bool {
    if ga.len() != gb.len() || ga.is_empty() {
        return false;
    }
    ga.iter().zip(gb).zip(slopes).all(|((a, b), l)| a + b + l * h < 0.0)
}

/// The farthest length from `l0` (feasible, constraints `g0`) in direction
/// `dir` (+1 or -1), at most `limit`, such that the whole stretch between
/// is feasible; `f` gives feasibility and constraints at a length.
fn reach(f: &mut dyn FnMut(Real) -> (bool, Vec<Real>), l0: Real, g0: Vec<Real>, dir: Real, limit: Real) -> Real {
    let mut slopes = vec![0.0; g0.len()];
    let mut a = (l0, g0);
    loop {
        let room = (limit - a.0) * dir;
        if room <= 1e-9 {
            return a.0;
        }
        let b_len = a.0 + dir * WINDOW_STEP_MM.min(room);
        let (fb, gb) = f(b_len);
        if !fb {
            return bisect_edge(f, a.0, b_len);
        }
        let h = (b_len - a.0).abs();
        if gb.len() == slopes.len() && a.1.len() == slopes.len() {
            for j in 0..slopes.len() {
                slopes[j] = Real::max(slopes[j], SLOPE_SAFETY * (gb[j] - a.1[j]).abs() / h.max(1e-12));
            }
        }
        if !certified(&a.1, &gb, &slopes, h)
            && let Some(bad) = infeasible_inside(f, a.0, b_len, 0)
        {
            return bisect_edge(f, a.0, bad);
        }
        a = (b_len, gb);
    }
}

/// An infeasible length strictly between `a` and `b` (both feasible), found
/// by midpoints down to [`WINDOW_RESOLUTION_MM`], nearest `a` first.
fn infeasible_inside(f: &mut dyn FnMut(Real) -> (bool, Vec<Real>), a: Real, b: Real, depth: usize) -> Option<Real> {
    if (b - a).abs() < 2.0 * WINDOW_RESOLUTION_MM || depth > 5 {
        return None;
    }
    let m = 0.5 * (a + b);
    if !f(m).0 {
        return Some(m);
    }
    infeasible_inside(f, a, m, depth + 1).or_else(|| infeasible_inside(f, m, b, depth + 1))
}

/// Bisects between a feasible `good` and an infeasible `bad` length to
/// [`WINDOW_RESOLUTION_MM`]; returns the feasible side.
fn bisect_edge(f: &mut dyn FnMut(Real) -> (bool, Vec<Real>), mut good: Real, mut bad: Real) -> Real {
    while (bad - good).abs() > WINDOW_RESOLUTION_MM {
        let m = 0.5 * (good + bad);
        if f(m).0 {
            good = m;
        } else {
            bad = m;
        }
    }
    good
}

/// Per neochord, the interval of its length over which the plan stays
/// nominally feasible with the other lengths fixed (empty when the plan is
/// infeasible at `lengths`). The evaluator is left at `lengths`.
pub fn length_windows(ev: &mut Evaluator, lengths: &[Real], limits: (Real, Real)) -> Vec<(Real, Real)> {
    length_windows_tol(ev, lengths, limits, 0.0)
}

/// [`length_windows`] with feasibility over the band ±`tol` of every length
/// (the format-1 window of one neochord with a length tolerance).
pub fn length_windows_tol(ev: &mut Evaluator, lengths: &[Real], limits: (Real, Real), tol: Real) -> Vec<(Real, Real)> {
    let (ok, g0) = probe(ev, lengths, tol);
    if !ok {
        probe(ev, lengths, tol);
        return Vec::new();
    }
    let mut out = Vec::with_capacity(lengths.len());
    for i in 0..lengths.len() {
        let mut ends = [0.0; 2];
        for (slot, (dir, limit)) in [(1.0, limits.1), (-1.0, limits.0)].into_iter().enumerate() {
            // The walk warm-started from the reported state (cheap), its
            // edge then checked on the reported branch (from rest): feasible
            // just inside, infeasible just outside. Should the branches
            // disagree, the walk is redone from rest.
            probe(ev, lengths, tol);
            let mut l = lengths.to_vec();
            let mut warm = |v: Real| {
                l[i] = v;
                probe_mode(ev, &l, tol, false)
            };
            let e = reach(&mut warm, lengths[i], g0.clone(), dir, limit);
            let mut l = lengths.to_vec();
            let mut at = |v: Real, ev: &mut Evaluator| {
                l[i] = v;
                probe(ev, &l, tol).0
            };
            let outside = e + dir * 1.5 * WINDOW_RESOLUTION_MM;
            let agrees = at(e, ev) && ((limit - e) * dir <= 1e-9 || !at(outside, ev));
            ends[slot] = if agrees {
                e
            } else {
                let mut l = lengths.to_vec();
                let mut cold = |v: Real| {
                    l[i] = v;
                    probe(ev, &l, tol)
                };
                reach(&mut cold, lengths[i], g0.clone(), dir, limit)
            };
        }
        out.push((ends[1], ends[0]));
    }
    probe(ev, lengths, tol);
    out
}

/// The format-1 window of several neochordae: the largest margin m (up to
/// `max_margin`, to [`WINDOW_RESOLUTION_MM`]) such that every corner of
/// `lengths ± m` is feasible, each corner checked with the plan's length
/// tolerance `tol`.
pub fn common_margin(ev: &mut Evaluator, lengths: &[Real], tol: Real, max_margin: Real) -> Real {
    let k = lengths.len();
    let corners_ok = |ev: &mut Evaluator, d: Real| {
        (0..(1usize << k)).all(|mask| {
            let l: Vec<Real> = (0..k).map(|i| lengths[i] + if mask >> i & 1 == 1 { d } else { -d }).collect();
            l.iter().all(|v| *v >= MIN_NEOCHORD_MM) && ev.eval_robust(&l, tol).feasible
        })
    };
    let mut ok = 0.0;
    let mut d: Real = WINDOW_STEP_MM;
    let mut bad = None;
    while d <= max_margin + 1e-12 {
        if corners_ok(ev, d) {
            ok = d;
            d += WINDOW_STEP_MM;
        } else {
            bad = Some(d);
            break;
        }
    }
    if let Some(mut bad) = bad {
        while bad - ok > WINDOW_RESOLUTION_MM {
            let m = 0.5 * (ok + bad);
            if corners_ok(ev, m) {
                ok = m;
            } else {
                bad = m;
            }
        }
    }
    ev.eval_robust(lengths, tol);
    ok
}

/// Whether `lengths` is in the tie band: feasible (with the plan's length
/// tolerance), objective within `threshold`, and every neochord carrying
/// at least [`MEANINGFUL_FORCE_N`] (a slack neochord would
/// make the plan its own sub-layout). Warm-started solves (the
/// walk moves in small steps); the chosen lengths are re-solved from rest
/// before they are reported.
fn in_band(ev: &mut Evaluator, lengths: &[Real], threshold: Real, limits: (Real, Real)) -> bool {
    if lengths.iter().any(|l| *l < limits.0 || *l > limits.1) {
        return false;
    }
    let canonical = ev.canonical;
    ev.canonical = false;
    let tol = ev.plan().length_tolerance_mm;
    let m = ev.eval_robust(lengths, tol);
    ev.canonical = canonical;
    let plan = ev.plan().clone();
    m.feasible && m.objective(&plan) <= threshold && m.neo_forces_n.iter().all(|f| *f >= MEANINGFUL_FORCE_N)
}

/// The tie-band threshold of an objective value: within `tie_rel` of it
/// (relative to its magnitude, with a floor of 1e-12 for objectives at 0).
pub fn tie_threshold(best: Real, tie_rel: Real) -> Real {
    best + tie_rel * best.abs().max(1e-12)
}

/// Margin a length should keep from either edge of its window when it can,
/// mm: the published sizing error of a sewn neochord is about 2 mm.
pub const SEWING_MARGIN_MM: Real = 2.0;

/// The lengths to report without a Monte Carlo (`uncertainty.samples = 0`):
/// starting at the nominal optimum `opt` (objective `opt_value`), each
/// neochord in turn is moved, within the layout's tie band, away from the
/// nearer edge of its window until it keeps [`SEWING_MARGIN_MM`] (or half
/// the window when narrower) on both sides, in steps of [`BAND_STEP_MM`],
/// the step where the band ends bisected to [`WINDOW_RESOLUTION_MM`].
/// So a plan is not reported on the edge of its window when the objective
/// is flat there, as model.md asks of the lengths, with the window standing
/// in for P(success).
pub fn centred_lengths(ev: &mut Evaluator, opt: &[Real], opt_value: Real) -> Vec<Real> {
    let plan = ev.plan().clone();
    let threshold = tie_threshold(opt_value, plan.tie_rel);
    let bounds = plan.length_mm;
    let tol = plan.length_tolerance_mm;
    let mut l = opt.to_vec();
    for i in 0..l.len() {
        // The window's edges within the margin only (a full window walk per
        // neochord would cost far more than the whole plan's search).
        let (ok, g0) = probe_mode(ev, &l, tol, false);
        if !ok {
            return l;
        }
        let mut ends = [0.0; 2];
        for (slot, dir) in [-1.0, 1.0].into_iter().enumerate() {
            let mut at = l.clone();
            let mut warm = |v: Real| {
                at[i] = v;
                probe_mode(ev, &at, tol, false)
            };
            ends[slot] = reach(&mut warm, l[i], g0.clone(), dir, l[i] + dir * SEWING_MARGIN_MM);
        }
        let (a, b) = (ends[0], ends[1]);
        let m = SEWING_MARGIN_MM.min(0.5 * (b - a));
        let target = if l[i] - a < m - 1e-9 {
            a + m
        } else if b - l[i] < m - 1e-9 {
            b - m
        } else {
            continue;
        };
        let target = target.clamp(bounds.0, bounds.1);
        let dir = (target - l[i]).signum();
        in_band(ev, &l, threshold, bounds);
        while (target - l[i]) * dir > 1e-9 {
            let mut next = l.clone();
            next[i] = if (target - l[i]).abs() <= BAND_STEP_MM { target } else { l[i] + dir * BAND_STEP_MM };
            if !in_band(ev, &next, threshold, bounds) {
                // The band ends within this step: as far as it reaches, to
                // WINDOW_RESOLUTION_MM (a length 0.2 mm from its window's
                // edge was left there when the first step already left the
                // band).
                let (good, bad) = (l[i], next[i]);
                let mut band = |v: Real| {
                    next[i] = v;
                    (in_band(ev, &next, threshold, bounds), Vec::new())
                };
                l[i] = bisect_edge(&mut band, good, bad);
                break;
            }
            l = next;
        }
    }
    l
}

/// The robust lengths of a layout whose nominal optimum is `opt` with
/// objective `opt_value`: the lengths of its tie band with the highest
/// P(success) over the screening draws `screen` (common random numbers, so
/// nearby lengths are compared with little noise). One neochord: the band
/// is walked in steps of [`BAND_STEP_MM`] and up to [`BAND_CANDIDATES`]
/// evenly spread lengths are screened. Several: one pass over the
/// neochordae, each walked up to ±1 mm in steps of [`BAND_STEP_MM`] while it
/// stays in the band, screening where the band ends (or at 1 mm).
/// Ties keep the optimum.
/// Returns the lengths and how many were screened.
pub fn robust_lengths(ev: &mut Evaluator, opt: &[Real], opt_value: Real, screen: &Draws) -> (Vec<Real>, usize) {
    let plan = ev.plan().clone();
    let threshold = tie_threshold(opt_value, plan.tie_rel);
    let limits = plan.length_mm;
    let p_of = |ev: &mut Evaluator, l: &[Real]| ev.risk(l, screen, false).map(|r| r.p_success).unwrap_or(-1.0);
    let mut best = opt.to_vec();
    let mut best_p = p_of(ev, &best);
    let mut screened = 1;
    if opt.len() == 1 {
        let mut band = vec![opt[0]];
        for dir in [-1.0, 1.0] {
            let mut l = opt[0];
            // Restart the warm chain at the optimum for each direction.
            in_band(ev, &[opt[0]], threshold, limits);
            for _ in 0..64 {
                l += dir * BAND_STEP_MM;
                if !in_band(ev, &[l], threshold, limits) {
                    break;
                }
                band.push(l);
            }
        }
        band.sort_by(Real::total_cmp);
        let picks: Vec<Real> = if band.len() <= BAND_CANDIDATES {
            band
        } else {
            (0..BAND_CANDIDATES)
                .map(|j| band[(j * (band.len() - 1) + (BAND_CANDIDATES - 1) / 2) / (BAND_CANDIDATES - 1)])
                .collect()
        };
        for l in picks {
            if (l - opt[0]).abs() < 1e-12 {
                continue;
            }
            let p = p_of(ev, &[l]);
            screened += 1;
            if p > best_p {
                best_p = p;
                best = vec![l];
            }
        }
    } else {
        for i in 0..opt.len() {
            let base = best.clone();
            for dir in [-1.0, 1.0] {
                in_band(ev, &base, threshold, limits);
                for step in 1..=4 {
                    let mut l = base.clone();
                    l[i] += dir * BAND_STEP_MM * step as Real;
                    if !in_band(ev, &l, threshold, limits) {
                        break;
                    }
                    // Screen the band's end along this neochord (at most
                    // 1 mm out): the middle of a window is where P(success)
                    // peaks, and a coordinate pass has no room for more.
                    let mut next = l.clone();
                    next[i] += dir * BAND_STEP_MM;
                    if step < 4 && in_band(ev, &next, threshold, limits) {
                        continue;
                    }
                    let p = p_of(ev, &l);
                    screened += 1;
                    if p > best_p {
                        best_p = p;
                        best = l;
                    }
                }
            }
        }
    }
    (best, screened)
}
