//! The whole plan: enumerate layouts, optimise each one's lengths, rank,
//! then give the top plans their length windows (and, with `cycle`, check
//! them over a full viscoelastic cycle).

use super::evaluate::{self, Evaluator, Metrics};
use super::layout::{self, Layout};
use super::optimise;
use crate::case::{Case, Chorda, ChordaKind, ChordaState, Objective, PointRef, Segment, Side};
use crate::mechanics::cycle::{self, CycleSettings};
use crate::mechanics::network::{Mode, Network};
use crate::tissue::{SegmentLaw, TissueState};
use crate::{Real, Vec2};
use rayon::prelude::*;
use std::collections::HashMap;
use std::time::Instant;

/// How to run a plan.
#[derive(Clone, Debug, Default)]
pub struct PlanSettings {
    /// Worker threads (default: rayon's, one per core).
    pub threads: Option<usize>,
    /// Plans to report (default: the case's `plan.top`).
    pub top: Option<usize>,
    /// Re-check the top plans over a full viscoelastic cycle.
    pub cycle: bool,
    /// Show a progress bar on stderr (hidden when stderr is not a terminal).
    pub progress: bool,
}

/// One ranked plan.
#[derive(Clone, Debug)]
pub struct Ranked {
    /// 1-based rank.
    pub rank: usize,
    /// The layout with its optimised lengths.
    pub layout: Layout,
    /// Its metrics at those lengths.
    pub metrics: Metrics,
    /// Objective value (lower is better).
    pub objective: Real,
    /// One neochord: the lengths over which the plan stays feasible, mm;
    /// several: the common margin [-m, +m] around the chosen lengths.
    pub window: Option<(Real, Real)>,
    /// On the Pareto front of (peak, cv) (objective `pareto` only).
    pub pareto: bool,
    /// Index of the layout in enumeration order (the tie-break).
    pub order: usize,
}

/// The outcome of `plan`.
#[derive(Clone, Debug)]
pub struct PlanResult {
    /// Layouts whose lengths were optimised.
    pub layouts_evaluated: usize,
    /// Mechanical solves done.
    pub solves: usize,
    /// Wall time, s.
    pub elapsed_s: Real,
    /// The top plans, feasible first.
    pub plans: Vec<Ranked>,
    /// The case had no [plan] table: defaults were used.
    pub used_defaults: bool,
}

/// Why a plan cannot run.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// No `[plan]` section.
    #[error("{0}: the case has no [plan] section (attach, anchor, … say what may be sewn)")]
    NoPlan(String),
    /// The base valve does not solve.
    #[error("{0}: the valve without neochordae does not solve at peak pressure ({1}); no plan can be ranked")]
    Base(String, String),
    /// The thread pool could not start.
    #[error("cannot start {0} worker threads: {1}")]
    Threads(usize, String),
}

fn progress_bar(total: usize, show: bool) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::with_draw_target(Some(total as u64), indicatif::ProgressDrawTarget::stderr());
    if let Ok(style) = indicatif::ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} layouts ({eta})") {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_prefix("plan");
    pb
}

/// Plans `case` (its `[plan]` section).
pub fn plan(case: &Case, settings: &PlanSettings) -> Result<PlanResult, PlanError> {
    if case.plan.is_none() {
        return Err(PlanError::NoPlan(case.source.display().to_string()));
    }
    match settings.threads {
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
                .map_err(|e| PlanError::Threads(n, e.to_string()))?;
            pool.install(|| plan_inner(case, settings))
        }
        None => plan_inner(case, settings),
    }
}

fn plan_inner(case: &Case, settings: &PlanSettings) -> Result<PlanResult, PlanError> {
    let t0 = Instant::now();
    let plan = evaluate::plan_of(case);
    let (base_net, base_x) = base_checked(case)?;
    let stages = layout::enumerate(case);
    let total: usize = stages.iter().map(|s| s.len()).sum();
    let pb = progress_bar(total, settings.progress);
    let bounds = plan.length_mm;
    let tol = plan.length_tolerance_mm;
    // Best single-neochord lengths per (anchor, attach, cuts): the starts
    // of the multi-neochord layouts.
    let mut singles: HashMap<(usize, Side, usize, String), Real> = HashMap::new();
    let mut all: Vec<(Layout, optimise::Optimum, usize, Vec<Real>)> = Vec::new();
    let mut solves = 0;
    let mut order = 0;
    for stage in &stages {
        let results: Vec<(Layout, optimise::Optimum, usize, Vec<Real>)> = stage
            .par_iter()
            .map(|lay| {
                let mut ev = Evaluator::new(case, &base_net, &base_x, lay);
                let cuts_key = format!("{:?}", lay.cuts);
                let start: Vec<Real> = lay
                    .neos
                    .iter()
                    .zip(ev.span_lengths())
                    .map(|(n, span)| {
                        singles
                            .get(&(n.anchor, n.attach.0, n.attach.1, cuts_key.clone()))
                            .copied()
                            .unwrap_or(span.clamp(bounds.0, bounds.1))
                    })
                    .collect();
                let mut opt = optimise::optimise(&mut ev, &start, bounds, tol);
                // The reported numbers: the optimum's lengths solved from
                // rest (what `compare` computes for the same layout).
                ev.canonical = true;
                opt.metrics = ev.eval_robust(&opt.lengths, tol);
                opt.value = opt.metrics.penalised(&plan);
                let neo_forces =
                    if opt.metrics.status.is_converged() { ev.neo_forces() } else { vec![1.0; lay.neos.len()] };
                let mut l = lay.clone();
                for (n, len) in l.neos.iter_mut().zip(&opt.lengths) {
                    n.length_mm = *len;
                }
                pb.inc(1);
                (l, opt, ev.solves, neo_forces)
            })
            .collect();
        for (l, opt, s, nf) in results {
            solves += s;
            if l.neos.len() == 1 {
                let n = &l.neos[0];
                singles.insert((n.anchor, n.attach.0, n.attach.1, format!("{:?}", l.cuts)), n.length_mm);
            }
            all.push((l, opt, order, nf));
            order += 1;
        }
    }
    pb.finish_and_clear();
    // Dominance: a neochord that is slack at the optimum carries nothing,
    // so the plan is its sub-layout without it; keep one copy of each
    // layout (the best), so the ranking is not padded with useless loops.
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut kept: Vec<(Layout, optimise::Optimum, usize)> = Vec::new();
    for (mut l, opt, ord, neo_forces) in all {
        let keep: Vec<bool> = neo_forces.iter().map(|f| *f > SLACK_N).collect();
        if keep.iter().any(|k| !k) {
            let mut i = 0;
            l.neos.retain(|_| {
                i += 1;
                keep[i - 1]
            });
        }
        let key = format!("{:?}", (&l.neos.iter().map(|n| (n.anchor, n.attach)).collect::<Vec<_>>(), &l.cuts));
        match seen.get(&key) {
            Some(&j) if kept[j].1.value <= opt.value => {}
            Some(&j) => kept[j] = (l, opt, ord.min(kept[j].2)),
            None => {
                seen.insert(key, kept.len());
                kept.push((l, opt, ord));
            }
        }
    }
    let all = kept;
    let mut ranked: Vec<Ranked> = all
        .into_iter()
        .map(|(layout, opt, order)| Ranked {
            rank: 0,
            objective: opt.metrics.objective(&plan),
            metrics: opt.metrics,
            layout,
            window: None,
            pareto: false,
            order,
        })
        .collect();
    if plan.objective == Objective::Pareto {
        mark_pareto(&mut ranked);
    }
    sort(&mut ranked);
    let top = settings.top.unwrap_or(plan.top).max(1);
    ranked.truncate(top);
    // Length windows of the top plans.
    let windows: Vec<(Option<(Real, Real)>, usize)> = ranked
        .par_iter()
        .map(|r| {
            let mut ev = Evaluator::new(case, &base_net, &base_x, &r.layout);
            ev.canonical = true;
            let w = window(&mut ev, &r.layout, &r.metrics, bounds, tol);
            (w, ev.solves)
        })
        .collect();
    for (r, (w, s)) in ranked.iter_mut().zip(windows) {
        r.window = w;
        solves += s;
    }
    if settings.cycle {
        let checks: Vec<Option<String>> = ranked.par_iter().map(|r| cycle_check(case, &r.layout)).collect();
        for (r, c) in ranked.iter_mut().zip(checks) {
            if let Some(why) = c {
                r.metrics.feasible = false;
                r.metrics.violation += 1.0;
                r.metrics.violations.push(why);
            }
        }
        sort(&mut ranked);
    }
    for (i, r) in ranked.iter_mut().enumerate() {
        r.rank = i + 1;
    }
    Ok(PlanResult {
        layouts_evaluated: total,
        solves,
        elapsed_s: t0.elapsed().as_secs_f64(),
        plans: ranked,
        used_defaults: case.plan.is_none(),
    })
}

/// A neochord below this force (N) at a plan's optimum is slack.
pub const SLACK_N: Real = 1e-9;

fn base_checked(case: &Case) -> Result<(Network, Vec<Vec2>), PlanError> {
    let (net, x) = evaluate::base(case);
    let mut ev = Evaluator::new(case, &net, &x, &Layout::default());
    let m = ev.eval(&[]);
    if !m.status.is_converged() && !matches!(m.status, crate::mechanics::Status::Flail { .. }) {
        return Err(PlanError::Base(case.source.display().to_string(), m.status.detail()));
    }
    Ok((net, x))
}

/// Feasible first (by objective), then infeasible (by violation); ties in
/// enumeration order, so the ranking does not depend on the thread count.
fn sort(r: &mut [Ranked]) {
    r.sort_by(|a, b| {
        let ka = (!a.metrics.feasible, !a.pareto);
        let kb = (!b.metrics.feasible, !b.pareto);
        ka.cmp(&kb)
            .then_with(|| {
                if a.metrics.feasible {
                    a.objective.total_cmp(&b.objective)
                } else {
                    a.metrics.violation.total_cmp(&b.metrics.violation)
                }
            })
            .then_with(|| a.order.cmp(&b.order))
    });
}

/// Marks the feasible plans not dominated in (peak force, cv).
fn mark_pareto(r: &mut [Ranked]) {
    let pts: Vec<(bool, Real, Real)> =
        r.iter().map(|p| (p.metrics.feasible, p.metrics.peak_force_n, p.metrics.cv)).collect();
    for (i, p) in r.iter_mut().enumerate() {
        if !pts[i].0 {
            continue;
        }
        let dominated = pts
            .iter()
            .enumerate()
            .any(|(j, q)| j != i && q.0 && q.1 <= pts[i].1 && q.2 <= pts[i].2 && (q.1 < pts[i].1 || q.2 < pts[i].2));
        p.pareto = !dominated;
    }
}

/// The feasibility window of a plan (None when infeasible or without
/// neochordae): one neochord, the interval of its length; several, the
/// common margin m such that every corner of lengths ± m stays feasible.
fn window(ev: &mut Evaluator, lay: &Layout, m: &Metrics, bounds: (Real, Real), tol: Real) -> Option<(Real, Real)> {
    if !m.feasible || lay.neos.is_empty() {
        return None;
    }
    let l0: Vec<Real> = lay.neos.iter().map(|n| n.length_mm).collect();
    let mut feasible_at = |l: &[Real]| -> bool {
        if l.iter().any(|v| *v < bounds.0 - 1e-12 || *v > bounds.1 + 1e-12) {
            return false;
        }
        ev.eval_robust(l, tol).feasible
    };
    // Largest d in [0, dmax] with f(d) true, stepping by 0.25 mm then
    // bisecting to 0.01 mm.
    fn reach(mut f: impl FnMut(Real) -> bool, dmax: Real) -> Real {
        let mut ok = 0.0;
        let mut d: Real = 0.25;
        loop {
            let dd = d.min(dmax);
            if !f(dd) {
                let mut bad = dd;
                while bad - ok > 0.01 {
                    let mid = 0.5 * (ok + bad);
                    if f(mid) {
                        ok = mid;
                    } else {
                        bad = mid;
                    }
                }
                return ok;
            }
            ok = dd;
            if dd >= dmax {
                return ok;
            }
            d += 0.25;
        }
    }
    if l0.len() == 1 {
        let up = reach(|d| feasible_at(&[l0[0] + d]), bounds.1 - l0[0]);
        let down = reach(|d| feasible_at(&[l0[0] - d]), l0[0] - bounds.0);
        Some((l0[0] - down, l0[0] + up))
    } else {
        let k = l0.len();
        let margin = reach(
            |d| {
                (0..(1usize << k)).all(|mask| {
                    let l: Vec<Real> = (0..k).map(|i| l0[i] + if mask >> i & 1 == 1 { d } else { -d }).collect();
                    feasible_at(&l)
                })
            },
            5.0,
        );
        Some((-margin, margin))
    }
}

/// The case with a layout's neochordae and cuts, as a case file would say
/// it (for the cycle re-check and for pictures).
pub fn apply_layout(case: &Case, lay: &Layout) -> Case {
    let plan = evaluate::plan_of(case);
    let mut c = case.clone();
    for cut in &lay.cuts {
        c.chordae[cut.chorda].segments[cut.segment].cut = true;
    }
    let prefix = if case.chordae.iter().any(|ch| ch.name.starts_with('N')) { "plan-N" } else { "N" };
    for (i, n) in lay.neos.iter().enumerate() {
        let s = plan.suture;
        c.chordae.push(Chorda {
            name: format!("{prefix}{}", i + 1),
            kind: ChordaKind::Neochord,
            inner: Vec::new(),
            segments: vec![Segment {
                from: PointRef::Papillary(n.anchor),
                to: PointRef::Leaflet { side: n.attach.0, node: n.attach.1 },
                rest_mm: n.length_mm,
                rest_given: true,
                law: SegmentLaw::Linear { c: s.stiffness(n.length_mm) },
                cut: false,
            }],
            cross_section_mm2: s.area_mm2(),
            tissue: TissueState::Healthy,
            state: ChordaState::Intact,
            suture: Some(s),
            critical_n: s.limit_n,
        });
    }
    c
}

/// Runs the full viscoelastic cycle of a plan; a rupture (or a failed
/// cycle) makes it infeasible: returns why.
fn cycle_check(case: &Case, lay: &Layout) -> Option<String> {
    let c = apply_layout(case, lay);
    match cycle::run(&c, Mode::Mechanical, &CycleSettings { dt_s: 1e-3, every: 1000 }) {
        Err(e) => Some(format!("cycle: {e}")),
        Ok(r) => {
            if !r.report.status.is_converged() {
                return Some(format!("cycle {}: {}", r.report.status.as_str(), r.report.status.detail()));
            }
            r.events.first().map(|e| {
                format!(
                    "ruptures during the cycle: {} at t = {:.3} s ({:.4} N > {:.4} N)",
                    e.chorda, e.t_s, e.force_n, e.critical_n
                )
            })
        }
    }
}
