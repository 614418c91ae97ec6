//! The chance-constrained, tie-aware ranking (model.md, "The planner",
//! Ranking).
//!
//! A plan qualifies when it is feasible at its nominal lengths and its
//! P(success) is at least `min_success` (with `min_success = 0`, or without
//! a Monte Carlo, feasibility alone). Qualifying plans come first, by
//! objective in tie groups: the best remaining plan opens a group and every
//! plan within `tie_rel` of it joins; inside a group, fewer neochordae,
//! then fewer cuts, then higher P(success), then the wider window, then the
//! objective. Differences inside a group are smaller than the model's own
//! uncertainty, so the simpler, likelier, easier-to-sew repair goes first;
//! the no-repair layout is a plan like any other and wins its group. Then
//! the plans that do not qualify: the feasible ones (at rest and in every
//! load case) first, each part by P(success). Every
//! remaining tie is broken by the enumeration order, so the ranking does not
//! depend on the thread count.

use super::evaluate::Metrics;
use super::ranked::Ranked;
use super::robust::tie_threshold;
use crate::Real;
use std::cmp::Ordering;

/// The narrowest per-neochord window of a plan, mm (infinite without
/// neochordae, 0 when it has none computed).
pub fn window_width(r: &Ranked) -> Real {
    if r.layout.neos.is_empty() {
        return Real::INFINITY;
    }
    if r.windows.is_empty() {
        return 0.0;
    }
    r.windows.iter().map(|(a, b)| b - a).fold(Real::INFINITY, Real::min)
}

/// Feasible before infeasible; feasible ones by objective, infeasible ones
/// by their summed violation (the nominal order of candidates).
pub fn by_nominal(a: &Metrics, a_objective: Real, b: &Metrics, b_objective: Real) -> Ordering {
    (!a.feasible).cmp(&!b.feasible).then_with(|| {
        if a.feasible { a_objective.total_cmp(&b_objective) } else { a.violation.total_cmp(&b.violation) }
    })
}

fn p_success(r: &Ranked) -> Real {
    r.risk.as_ref().map(|k| k.p_success).unwrap_or(-1.0)
}

/// Inside a tie group, the keys before the window: fewer neochordae, fewer
/// cuts, higher P(success).
fn before_window(a: &Ranked, b: &Ranked) -> Ordering {
    a.layout
        .neos
        .len()
        .cmp(&b.layout.neos.len())
        .then(a.layout.cuts.len().cmp(&b.layout.cuts.len()))
        .then(p_success(b).total_cmp(&p_success(a)))
}

/// Inside a tie group.
fn in_group(a: &Ranked, b: &Ranked) -> Ordering {
    before_window(a, b)
        .then(window_width(b).total_cmp(&window_width(a)))
        .then(a.objective.total_cmp(&b.objective))
        .then(a.order.cmp(&b.order))
}

/// The qualifying plans in objective order (Pareto plans first) and the
/// index ranges of their tie groups in that order.
fn groups(q: &mut [&Ranked], tie_rel: Real) -> Vec<std::ops::Range<usize>> {
    // Pareto plans (objective "pareto") first among the qualifying.
    q.sort_by(|a, b| (!a.pareto).cmp(&!b.pareto).then(a.objective.total_cmp(&b.objective)).then(a.order.cmp(&b.order)));
    let mut out = Vec::new();
    let mut i = 0;
    while i < q.len() {
        let best = q[i].objective;
        let pareto = q[i].pareto;
        let threshold = tie_threshold(best, tie_rel);
        let mut j = i;
        while j < q.len() && q[j].pareto == pareto && q[j].objective <= threshold {
            j += 1;
        }
        out.push(i..j);
        i = j;
    }
    out
}

/// The plans (indices into `plans`) whose windows can decide which plans
/// take the first `top` ranks: the qualifying plans of every run that ties
/// on the keys before the window (neochordae, cuts, P(success)) inside a
/// tie group and starts within the first `top` ranks. The windows of the
/// others change no rank up to `top`, so they need only be computed for
/// the plans that are shown.
pub fn window_dependent(plans: &[Ranked], tie_rel: Real, top: usize) -> Vec<usize> {
    let mut q: Vec<&Ranked> = plans.iter().filter(|r| r.qualifies).collect();
    let ranges = groups(&mut q, tie_rel);
    let index = |r: &Ranked| plans.iter().position(|p| std::ptr::eq(p, r)).expect("a plan of the slice");
    let mut out = Vec::new();
    let mut pos = 0;
    for range in ranges {
        let mut g: Vec<&Ranked> = q[range].to_vec();
        g.sort_by(|a, b| before_window(a, b));
        let mut i = 0;
        while i < g.len() && pos < top {
            let mut j = i + 1;
            while j < g.len() && before_window(g[i], g[j]) == Ordering::Equal {
                j += 1;
            }
            out.extend(g[i..j].iter().map(|r| index(r)));
            pos += j - i;
            i = j;
        }
        if pos >= top {
            break;
        }
    }
    out.sort_unstable();
    out
}

/// Ranks `plans` in place and numbers their tie groups; sets `rank`.
pub fn rank(plans: &mut Vec<Ranked>, tie_rel: Real) {
    let (q, mut nq): (Vec<Ranked>, Vec<Ranked>) = plans.drain(..).partition(|r| r.qualifies);
    let mut refs: Vec<&Ranked> = q.iter().collect();
    let ranges = groups(&mut refs, tie_rel);
    let q: Vec<Ranked> = refs.into_iter().cloned().collect();
    let mut out: Vec<Ranked> = Vec::with_capacity(q.len() + nq.len());
    let mut group = 0;
    for range in ranges {
        group += 1;
        let mut g: Vec<Ranked> = q[range].to_vec();
        g.sort_by(in_group);
        for mut r in g {
            r.tie_group = Some(group);
            out.push(r);
        }
    }
    // Feasible ones (at the rest pressure and in every load case) first:
    // the Monte Carlo samples the rest pressure only, so a plan that fails
    // a load case must not rank above one that holds because its rest
    // P(success) is higher.
    nq.sort_by(|a, b| {
        (!a.metrics.feasible)
            .cmp(&!b.metrics.feasible)
            .then(p_success(b).total_cmp(&p_success(a)))
            .then_with(|| by_nominal(&a.metrics, a.objective, &b.metrics, b.objective))
            .then(a.order.cmp(&b.order))
    });
    for mut r in nq {
        r.tie_group = None;
        out.push(r);
    }
    for (k, r) in out.iter_mut().enumerate() {
        r.rank = k + 1;
    }
    *plans = out;
}
