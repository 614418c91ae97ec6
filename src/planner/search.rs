//! The whole plan (model.md, "The planner"): enumerate layouts, optimise
//! each one's lengths nominally, fold away what changes nothing, then, in
//! order of nominal objective, give the candidates their robust lengths,
//! their Monte Carlo risk and their windows until the table is full, and
//! rank them ([`super::rank`]); with `cycle`, check the top plans over a
//! full viscoelastic cycle.

use super::evaluate::{self, Evaluator, Metrics};
use super::layout::{self, Layout};
pub use super::ranked::{MEANINGFUL_FORCE_N, Ranked};
use super::{optimise, rank, robust};
use crate::Real;
use crate::case::{Case, Objective, Plan, Side};
use crate::mechanics::Simulator;
use crate::mechanics::cycle::{self, CycleSettings};
use crate::mechanics::network::Mode;
use crate::montecarlo::{Draws, Risk};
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

/// The outcome of `plan`.
#[derive(Clone, Debug)]
pub struct PlanResult {
    /// Layouts whose lengths were optimised.
    pub layouts_evaluated: usize,
    /// Mechanical solves done (Monte Carlo samples included).
    pub solves: usize,
    /// Wall time, s.
    pub elapsed_s: Real,
    /// The top plans, ranked.
    pub plans: Vec<Ranked>,
    /// The case had no [plan] table: defaults were used.
    pub used_defaults: bool,
    /// The best nominal objective of any feasible layout (the optimiser's
    /// optimum, what `bench` compares with `[expected]`).
    pub best_objective: Option<Real>,
    /// Layouts folded away: a neochord below [`MEANINGFUL_FORCE_N`] or a cut
    /// of a segment that would carry less (their sub-layouts stand for them).
    pub folded: usize,
    /// Feasible candidates (after folding) and how many of them were
    /// finished: robust lengths, risk, windows ([`finish_cap`]).
    pub feasible_candidates: (usize, usize),
    /// On converged rods: the shown plans checked on the mesh refined once.
    pub check: Option<PlanCheck>,
    /// The case as planned when the check made the plan run again on a
    /// finer mesh (its accuracy record says so); None when it is the
    /// case given.
    pub case: Option<Box<Case>>,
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
    /// A load case has no pressure (its circulation has no orbit).
    #[error("{0}: {1}")]
    LoadCase(String, String),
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
            pool.install(|| plan_verified(case, settings))
        }
        None => plan_verified(case, settings),
    }
}

/// The accuracy check of a plan on converged rods at its own answers: the
/// shown plans re-solved at their lengths on a mesh refined once (twice
/// the elements). The mesh was chosen on the valve as given; a repair can
/// move the contact where that mesh is coarser than the target allows
/// (a neochord at a free edge: on `regurgitation-pl` the quartic 20/16
/// mesh put one plan's coaptation 0.3 mm from the refined answer).
#[derive(Clone, Debug)]
pub struct PlanCheck {
    /// The refined mesh, e.g. `iga p=4, 40/32 elements`.
    pub refined: String,
    /// Largest change of a shown plan's peak force or neochord force, over
    /// its peak force.
    pub force_rel: Real,
    /// Largest change of a shown plan's coaptation, mm.
    pub coaptation_mm: Real,
    /// Largest change of a shown plan's prolapse, mm.
    pub prolapse_mm: Real,
    /// Within the case's accuracy target.
    pub met: bool,
    /// Solves the check took.
    pub solves: usize,
}

/// Plans `case`; on converged rods, checks the shown plans on the mesh
/// refined once ([`PlanCheck`]) and, when they change by more than the
/// accuracy target, plans again on that mesh (within the element limit).
fn plan_verified(case: &Case, settings: &PlanSettings) -> Result<PlanResult, PlanError> {
    let t0 = Instant::now();
    let mut c = case.clone();
    // Solves of the plans superseded by a finer one (the counts and the
    // time reported are the whole command's).
    let mut earlier = 0;
    loop {
        let mut res = plan_inner(&c, settings)?;
        res.solves += earlier;
        let checked = check_at_plans(&c, &res);
        res.elapsed_s = t0.elapsed().as_secs_f64();
        let Some((check, finer)) = checked else {
            return Ok(res);
        };
        res.solves += check.solves;
        earlier = res.solves;
        let met = check.met;
        res.check = Some(check);
        match finer {
            Some(f) if !met => {
                c = f;
            }
            _ => {
                if c.leaflet_model != case.leaflet_model {
                    res.case = Some(Box::new(c));
                }
                return Ok(res);
            }
        }
    }
}

/// The check of the shown plans of `res` on the mesh of `case` refined
/// once, and that refined case (with its accuracy record saying why) when
/// it is within the element limit. None when `case` is not on converged
/// rods or nothing was shown.
fn check_at_plans(case: &Case, res: &PlanResult) -> Option<(PlanCheck, Option<Case>)> {
    let crate::case::LeafletModel::Iga(mesh) = case.leaflet_model else {
        return None;
    };
    let rec = case.accuracy.as_ref().filter(|a| a.mode == "converged")?;
    let target = rec.target?;
    if res.plans.is_empty() {
        return None;
    }
    let fine_mesh =
        crate::case::IgaMesh { degree: mesh.degree, elements: [2 * mesh.elements[0], 2 * mesh.elements[1]] };
    let within = fine_mesh.elements.iter().all(|e| *e <= crate::case::IGA_MAX_ELEMENTS);
    let finer = crate::mechanics::leaflets::iga::with_iga(case, fine_mesh);
    let base = evaluate::base(&finer);
    let path = evaluate::base_path(&base);
    let loads = evaluate::load_cases(&finer).ok()?;
    let tol = evaluate::plan_of(case).length_tolerance_mm;
    let diffs: Vec<(Real, Real, Real, usize)> = res
        .plans
        .par_iter()
        .map(|r| {
            let mut ev = Evaluator::new(&finer, &base, &r.layout);
            ev.set_load_cases(&loads);
            ev.set_base_path(path.clone());
            ev.canonical = true;
            let l: Vec<Real> = r.layout.neos.iter().map(|n| n.length_mm).collect();
            let m = ev.eval_robust(&l, tol);
            if !m.status.is_converged() || !r.metrics.status.is_converged() {
                return (Real::INFINITY, Real::INFINITY, Real::INFINITY, ev.solves);
            }
            let peak = r.metrics.summary.peak_force_n.max(m.summary.peak_force_n).max(1e-12);
            // The peak force and each neochord's force (what a plan reports).
            let f = r
                .metrics
                .neo_forces_n
                .iter()
                .zip(&m.neo_forces_n)
                .map(|(a, b)| (a - b).abs())
                .fold((r.metrics.summary.peak_force_n - m.summary.peak_force_n).abs(), Real::max);
            (
                f / peak,
                (r.metrics.summary.coaptation_mm - m.summary.coaptation_mm).abs(),
                (r.metrics.summary.prolapse_mm - m.summary.prolapse_mm).abs(),
                ev.solves,
            )
        })
        .collect();
    let solves = diffs.iter().map(|d| d.3).sum();
    let worst =
        diffs.iter().fold((0.0 as Real, 0.0 as Real, 0.0 as Real), |w, d| (w.0.max(d.0), w.1.max(d.1), w.2.max(d.2)));
    let met = worst.0 <= target.force_rel && worst.1 <= target.length_mm && worst.2 <= target.length_mm;
    let label = crate::mechanics::leaflets::iga::mesh_label(&fine_mesh);
    let check = PlanCheck {
        refined: label.clone(),
        force_rel: worst.0,
        coaptation_mm: worst.1,
        prolapse_mm: worst.2,
        met,
        solves,
    };
    let next = within.then(|| {
        let mut f = finer;
        if let Some(r) = f.accuracy.as_mut() {
            r.reason = Some(format!(
                "the plans on {} changed by {:.2} % of the peak force, {:.3} mm of coaptation and {:.3} mm of \
                 prolapse on {label}: planned again on {label}",
                r.label,
                100.0 * worst.0,
                worst.1,
                worst.2
            ));
            r.meshes.push(label.clone());
            r.label = label;
        }
        f
    });
    Some((check, next))
}

/// Monte Carlo samples of the screening runs that choose robust lengths
/// (the first ones of the full run: common random numbers).
pub const SCREEN_SAMPLES: usize = 50;

/// Samples of the first stage of a plan's Monte Carlo (the screening run's,
/// reused): a plan whose P(success) interval lies below `min_success` after
/// them cannot qualify and is only completed to the full count if it is
/// shown and meets the limits at its lengths.
pub const FIRST_STAGE_SAMPLES: usize = 50;

/// A layout after its nominal optimisation.
#[derive(Clone)]
struct Candidate {
    layout: Layout,
    lengths: Vec<Real>,
    metrics: Metrics,
    objective: Real,
    order: usize,
    pareto: bool,
}

fn plan_inner(case: &Case, settings: &PlanSettings) -> Result<PlanResult, PlanError> {
    let t0 = Instant::now();
    let plan = evaluate::plan_of(case);
    let base = base_checked(case)?;
    let loads = evaluate::load_cases(case).map_err(|e| PlanError::LoadCase(case.source.display().to_string(), e))?;
    let path = evaluate::base_path(&base);
    // Multi-fidelity (module docs): the layouts are screened on the link
    // chain over the same stations when the case is solved on converged
    // rods, and every candidate that is finished is re-optimised on them.
    let screen_model = screening_model(case);
    let (s_case, s_base, s_path) = match &screen_model {
        Some(s) => (&s.case, &s.base, s.path.clone()),
        None => (case, &base, path.clone()),
    };
    let stages = layout::enumerate(case);
    let total: usize = stages.iter().map(|s| s.len()).sum();
    let pb = progress_bar(total, settings.progress);
    let bounds = plan.length_mm;
    let tol = plan.length_tolerance_mm;
    // Best single-neochord lengths per (anchor, attach, cuts): the starts
    // of the multi-neochord layouts.
    let mut singles: HashMap<(usize, Side, usize, String), Real> = HashMap::new();
    let mut all: Vec<Candidate> = Vec::new();
    let mut solves = 0;
    let mut folded = 0;
    let mut order = 0;
    for stage in &stages {
        let results: Vec<(Candidate, usize, bool)> = stage
            .par_iter()
            .map(|lay| {
                let mut ev = Evaluator::new(s_case, s_base, lay);
                ev.set_load_cases(&loads);
                ev.set_base_path(s_path.clone());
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
                let opt = optimise::optimise(&mut ev, &start, bounds, tol);
                // The reported numbers: the optimum's lengths solved from
                // rest (what `compare` computes for the same layout).
                ev.canonical = true;
                let metrics = ev.eval_robust(&opt.lengths, tol);
                let fold = folds(&ev, lay, &metrics);
                let l = lay.with_lengths(&opt.lengths);
                pb.inc(1);
                let objective = metrics.objective(&plan);
                (
                    Candidate { layout: l, lengths: opt.lengths, metrics, objective, order: 0, pareto: false },
                    ev.solves,
                    fold,
                )
            })
            .collect();
        for (mut c, s, fold) in results {
            solves += s;
            if c.layout.neos.len() == 1 {
                let n = &c.layout.neos[0];
                singles.insert((n.anchor, n.attach.0, n.attach.1, format!("{:?}", c.layout.cuts)), n.length_mm);
            }
            c.order = order;
            order += 1;
            // Multi-fidelity: the rods decide what folds (a neochord slack
            // at its chain optimum may carry load on the rods: on
            // broken-marginal-al with a 2.5 mm coaptation limit the chain
            // folded away PMA>AL:8, which the rods find feasible).
            if fold && screen_model.is_none() {
                folded += 1;
            } else {
                all.push(c);
            }
        }
    }
    pb.finish_and_clear();
    if plan.objective == Objective::Pareto {
        mark_pareto(&mut all, |c| &c.metrics, |c| &mut c.pareto);
    }
    let mut best_objective = all.iter().filter(|c| c.metrics.feasible).map(|c| c.objective).reduce(Real::min);
    // Candidates: feasible by nominal objective, then infeasible by
    // violation; enumeration order breaks ties.
    all.sort_by(|a, b| rank::by_nominal(&a.metrics, a.objective, &b.metrics, b.objective).then(a.order.cmp(&b.order)));
    let top = settings.top.unwrap_or(plan.top).max(1);
    let draws = (case.uncertainty.samples > 0).then(|| Draws::new(case, &case.uncertainty, plan.tissue_limits));
    let screen = draws.as_ref().map(|d| d.truncated(SCREEN_SAMPLES.min(d.len())));
    let n_feasible = all.iter().take_while(|c| c.metrics.feasible).count();
    let batch = rayon::current_num_threads().max(1);
    let ctx = Finish {
        case,
        base: &base,
        plan: &plan,
        draws: draws.as_ref(),
        screen: screen.as_ref(),
        loads: &loads,
        path: path.clone(),
        refine: screen_model.is_some(),
    };
    let mut tally = Tally { ratio: 1.0, ..Tally::default() };

    let mut done: Vec<Ranked> = Vec::new();
    let mut i = 0;
    // Feasible candidates in objective order until `top` plans qualify and
    // the next candidate cannot join the last qualifier's tie group (its
    // nominal optimum is the best it can report).
    let cap = finish_cap(top);
    while i < n_feasible && i < cap {
        let j = (i + batch).min(n_feasible).min(cap);
        let res: Vec<Finished> = all[i..j].par_iter().map(|c| ctx.finish(c)).collect();
        for (f, c) in res.into_iter().zip(&all[i..j]) {
            tally.take(f, c.objective, &mut done);
        }
        i = j;
        // Without a screening model the ratio stays 1.
        if i < n_feasible && enough(&done, top, plan.tie_rel, all[i].objective * tally.ratio) {
            break;
        }
    }
    // Too few qualify: the best of the rest, by violation, fill the table
    // (ranked among the non-qualifying by P(success)).
    let qualifying = done.iter().filter(|r| r.qualifies).count();
    if qualifying < top {
        let room = top - qualifying;
        let rest: Vec<&Candidate> = all[n_feasible..].iter().take(room).collect();
        let res: Vec<Finished> = rest.par_iter().map(|c| ctx.finish(c)).collect();
        for (f, c) in res.into_iter().zip(&rest) {
            tally.take(f, c.objective, &mut done);
        }
    }
    solves += tally.solves;
    folded += tally.folded;
    if ctx.refine {
        best_objective = tally.fine_best;
    }
    if plan.objective == Objective::Pareto {
        mark_pareto(&mut done, |r| &r.metrics, |r| &mut r.pareto);
    }
    // Windows: first for the plans whose window can decide a rank up to
    // `top` (it breaks ties inside a tie group), then for the other plans
    // shown. A window costs tens of solves per neochord, and most finished
    // candidates are never shown.
    let mut windowed = vec![false; done.len()];
    for i in rank::window_dependent(&done, plan.tie_rel, top) {
        windowed[i] = true;
    }
    solves += add_windows(&ctx, &mut done, &windowed);
    // The enumeration order names the layout across the re-ranking.
    let windowed: std::collections::HashSet<usize> =
        done.iter().zip(&windowed).filter(|(_, w)| **w).map(|(r, _)| r.order).collect();
    rank::rank(&mut done, plan.tie_rel);
    done.truncate(top);
    let missing: Vec<bool> = done.iter().map(|r| !windowed.contains(&r.order)).collect();
    solves += add_windows(&ctx, &mut done, &missing);
    rank::rank(&mut done, plan.tie_rel);
    // Complete the Monte Carlo of the shown plans that stopped early and
    // meet the limits at their lengths, so every P(success) that can
    // qualify a plan is over the full count.
    if let Some(d) = draws.as_ref() {
        let completed: Vec<Option<(Option<Risk>, usize)>> = done
            .par_iter()
            .map(|r| {
                // A plan that fails at its own lengths cannot qualify
                // whatever its samples say: its first stage stands (its
                // interval says how wide it is).
                let short = r.metrics.feasible && r.risk.as_ref().is_some_and(|k| k.samples < d.len());
                short.then(|| {
                    let mut ev = Evaluator::new(case, &base, &r.layout);
                    ev.set_load_cases(&loads);
                    ev.set_base_path(path.clone());
                    let l: Vec<Real> = r.layout.neos.iter().map(|n| n.length_mm).collect();
                    let k = ev.risk(&l, d, false);
                    (k, ev.solves)
                })
            })
            .collect();
        let mut changed = false;
        for (r, c) in done.iter_mut().zip(completed) {
            if let Some((k, s)) = c {
                solves += s;
                r.risk = k;
                r.qualifies = r.metrics.feasible
                    && (plan.min_success <= 0.0 || r.risk.as_ref().is_none_or(|k| k.p_success >= plan.min_success));
                changed = true;
            }
        }
        if changed {
            rank::rank(&mut done, plan.tie_rel);
        }
    }
    if settings.cycle {
        let checks: Vec<Option<String>> = done.par_iter().map(|r| cycle_check(case, &r.layout)).collect();
        let mut changed = false;
        for (r, c) in done.iter_mut().zip(checks) {
            if let Some(why) = c {
                r.metrics.feasible = false;
                r.metrics.violation += 1.0;
                r.metrics.violations.push(why);
                r.qualifies = false;
                changed = true;
            }
        }
        if changed {
            rank::rank(&mut done, plan.tie_rel);
        }
    }
    Ok(PlanResult {
        layouts_evaluated: total,
        solves,
        elapsed_s: t0.elapsed().as_secs_f64(),
        plans: done,
        used_defaults: case.plan.is_none(),
        best_objective,
        folded,
        feasible_candidates: (n_feasible, i),
        check: None,
        case: None,
    })
}

/// What the finished candidates add up to.
#[derive(Default)]
struct Tally {
    solves: usize,
    /// Candidates folded away on the model they were finished on.
    folded: usize,
    /// The best nominal optimum of a finished candidate, feasible there
    /// (multi-fidelity: the best objective is the fine model's, not the
    /// screening model's).
    fine_best: Option<Real>,
    /// The smallest ratio of a finished candidate's objective to its
    /// screening objective: the next candidate's screening objective times
    /// it bounds what that candidate can reach (1 without a screening
    /// model, where the two are the same).
    ratio: Real,
}

impl Tally {
    /// Counts finished candidate `f` (screening objective `screened`) and
    /// adds its plan to `done` unless it folded.
    fn take(&mut self, f: Finished, screened: Real, done: &mut Vec<Ranked>) {
        self.solves += f.solves;
        if let Some(v) = f.fine {
            self.fine_best = Some(self.fine_best.map_or(v, |b| b.min(v)));
            if screened > 0.0 && v > 0.0 {
                self.ratio = self.ratio.min(v / screened);
            }
        }
        match f.ranked {
            Some(r) => done.push(r),
            None => self.folded += 1,
        }
    }
}

/// Whether a layout's solve at its lengths changes nothing a surgeon could
/// measure: a neochord or a cut segment (were it not cut) carries less
/// than [`MEANINGFUL_FORCE_N`]; its sub-layout stands for it.
fn folds(ev: &Evaluator, layout: &Layout, m: &Metrics) -> bool {
    m.status.is_converged()
        && (m.neo_forces_n.iter().any(|f| *f < MEANINGFUL_FORCE_N)
            || ev.cut_forces(layout).iter().any(|f| *f < MEANINGFUL_FORCE_N))
}

/// The screening model of a multi-fidelity plan and its base valve.
struct Screen {
    case: Case,
    base: Simulator,
    path: std::sync::Arc<crate::mechanics::mechanical::BasePath>,
}

/// The model a plan screens its layouts on (module docs): the link chain
/// over the case's stations when the case is solved on converged rods
/// (its accuracy record says `converged`) and that chain's valve solves at
/// peak pressure; otherwise none (the plan runs on the case's model alone).
fn screening_model(case: &Case) -> Option<Screen> {
    let converged = case.accuracy.as_ref().is_some_and(|a| a.mode == "converged")
        || matches!(case.leaflet_model, crate::case::LeafletModel::Converged(_));
    if !converged {
        return None;
    }
    let c = crate::mechanics::leaflets::link_chain::with_links(case, 1);
    let base = base_checked(&c).ok()?;
    let path = evaluate::base_path(&base);
    Some(Screen { case: c, base, path })
}

/// Computes the windows ([`Finish::windows`]) of the plans marked in `which`,
/// in parallel; returns the solves done.
fn add_windows(ctx: &Finish, plans: &mut [Ranked], which: &[bool]) -> usize {
    plans.par_iter_mut().zip(which.par_iter()).map(|(r, w)| if *w { ctx.windows(r) } else { 0 }).sum()
}

/// Most feasible candidates finished (robust lengths, Monte Carlo,
/// windows) when fewer than `top` qualify: ten tables' worth, at least 100
/// (a bound on the work of a large search; P(success) and the objective
/// need not go together, so every candidate up to it is finished). Without
/// a qualifying plan the table ranks these by P(success); a candidate
/// further down in nominal objective is not finished, and the table's
/// header says how many were.
pub fn finish_cap(top: usize) -> usize {
    (10 * top).max(100)
}

/// Whether the processed plans fill the table: at least `top` qualify and
/// the next candidate's objective (`next`) is beyond the tie group of the
/// `top`-th qualifier.
fn enough(done: &[Ranked], top: usize, tie_rel: Real, next: Real) -> bool {
    let mut q: Vec<Real> = done.iter().filter(|r| r.qualifies).map(|r| r.objective).collect();
    if q.len() < top {
        return false;
    }
    q.sort_by(Real::total_cmp);
    // Walk the groups up to the top-th qualifier.
    let mut start = 0;
    loop {
        let threshold = robust::tie_threshold(q[start], tie_rel);
        let end = q.iter().position(|v| *v > threshold).unwrap_or(q.len());
        if end >= top {
            return next > threshold;
        }
        start = end;
    }
}

/// A finished candidate ([`Finish::finish`]).
struct Finished {
    /// The plan; `None` when, re-optimised on the fine model, a neochord
    /// or cut of it changes nothing measurable there (folded: its
    /// sub-layout stands for it).
    ranked: Option<Ranked>,
    solves: usize,
    /// Its nominal optimum objective on the model it was finished on, when
    /// feasible there.
    fine: Option<Real>,
}

/// What finishing a candidate needs.
struct Finish<'a> {
    case: &'a Case,
    base: &'a Simulator,
    plan: &'a Plan,
    draws: Option<&'a Draws>,
    screen: Option<&'a Draws>,
    loads: &'a [(String, Real)],
    path: std::sync::Arc<crate::mechanics::mechanical::BasePath>,
    /// Multi-fidelity: the candidates come from the screening model and are
    /// re-optimised here ([`optimise::refine`]) before they are finished.
    refine: bool,
}

impl Finish<'_> {
    /// The candidate as a ranked plan: robust lengths (feasible candidates
    /// with a Monte Carlo), its numbers there (from rest), its risk and
    /// whether it qualifies; its windows are left to [`Finish::windows`]
    /// (only the plans that can be shown need them). Returns the solves
    /// done too, and the candidate's nominal optimum objective on this
    /// model when it is feasible there.
    fn finish(&self, screened: &Candidate) -> Finished {
        let plan = self.plan;
        let tol = plan.length_tolerance_mm;
        let mut ev = Evaluator::new(self.case, self.base, &screened.layout);
        ev.set_load_cases(self.loads);
        ev.set_base_path(self.path.clone());
        let refined;
        let mut folded = false;
        let c = if self.refine {
            let opt = optimise::refine(&mut ev, &screened.lengths, plan.length_mm, tol);
            ev.canonical = true;
            let metrics = ev.eval_robust(&opt.lengths, tol);
            folded = folds(&ev, &screened.layout, &metrics);
            let layout = screened.layout.with_lengths(&opt.lengths);
            let objective = metrics.objective(plan);
            refined = Candidate { layout, lengths: opt.lengths, metrics, objective, ..screened.clone() };
            &refined
        } else {
            ev.canonical = true;
            screened
        };
        let fine = (c.metrics.feasible && !folded).then_some(c.objective);
        if folded {
            return Finished { ranked: None, solves: ev.solves, fine };
        }
        let mut lengths = c.lengths.clone();
        if c.metrics.feasible
            && !lengths.is_empty()
            && let Some(screen) = self.screen
        {
            lengths = robust::robust_lengths(&mut ev, &c.lengths, c.objective, screen).0;
        } else if c.metrics.feasible && !lengths.is_empty() {
            lengths = robust::centred_lengths(&mut ev, &c.lengths, c.objective);
        }
        let mut metrics = ev.eval_robust(&lengths, tol);
        // The band is feasible by construction; should a re-solve disagree,
        // the optimum's lengths stand.
        if c.metrics.feasible && !metrics.feasible {
            lengths = c.lengths.clone();
            metrics = ev.eval_robust(&lengths, tol);
        }
        // The risk in stages: a plan whose P(success) interval already lies
        // below min_success after the first stage cannot qualify and stops
        // there (its estimate is completed if it is shown).
        let risk = match self.draws {
            Some(d) if metrics.status.is_converged() => {
                let min = plan.min_success;
                ev.risk_staged(
                    &lengths,
                    d,
                    &[FIRST_STAGE_SAMPLES, d.len()],
                    |r| min > 0.0 && r.p_success_ci95[1] < min,
                    false,
                )
            }
            _ => None,
        };
        let qualifies = metrics.feasible
            && (plan.min_success <= 0.0 || risk.as_ref().is_none_or(|r| r.p_success >= plan.min_success));
        let layout = c.layout.with_lengths(&lengths);
        let objective = metrics.objective(plan);
        Finished {
            ranked: Some(Ranked {
                rank: 0,
                layout,
                metrics,
                objective,
                optimum_objective: c.objective,
                window: None,
                windows: Vec::new(),
                pareto: c.pareto,
                order: c.order,
                risk,
                qualifies,
                tie_group: None,
            }),
            solves: ev.solves,
            fine,
        }
    }
}

impl Finish<'_> {
    /// The windows of a finished plan at its reported lengths: the
    /// per-neochord `windows` (nominal) and the format-1 `window` (with the
    /// length tolerance; the common margin of several neochordae). Empty
    /// when the plan is infeasible there. Returns the solves done.
    fn windows(&self, r: &mut Ranked) -> usize {
        let plan = self.plan;
        let tol = plan.length_tolerance_mm;
        let lengths: Vec<Real> = r.layout.neos.iter().map(|n| n.length_mm).collect();
        if !r.metrics.feasible || lengths.is_empty() {
            return 0;
        }
        let mut ev = Evaluator::new(self.case, self.base, &r.layout);
        ev.set_load_cases(self.loads);
        ev.set_base_path(self.path.clone());
        ev.canonical = true;
        let limits = robust::window_limits(plan);
        r.windows = robust::length_windows(&mut ev, &lengths, limits);
        r.window = if lengths.len() == 1 {
            if tol > 0.0 {
                robust::length_windows_tol(&mut ev, &lengths, limits, tol).first().copied()
            } else {
                r.windows.first().copied()
            }
        } else {
            let m = robust::common_margin(&mut ev, &lengths, tol, 5.0);
            // 0 - m, not -m: no "-0" in the output when there is no margin.
            Some((0.0 - m, m))
        };
        ev.solves
    }
}

fn base_checked(case: &Case) -> Result<Simulator, PlanError> {
    let base = evaluate::base(case);
    let mut ev = Evaluator::new(case, &base, &Layout::default());
    let m = ev.eval(&[]);
    if !m.status.is_converged() && !matches!(m.status, crate::mechanics::Status::Flail { .. }) {
        return Err(PlanError::Base(case.source.display().to_string(), m.status.detail()));
    }
    Ok(base)
}

/// Which of the points (feasible, peak force, cv) are feasible and not
/// dominated in (peak force, cv) by another feasible point.
fn pareto_front(pts: &[(bool, Real, Real)]) -> Vec<bool> {
    pts.iter()
        .enumerate()
        .map(|(i, p)| {
            p.0 && !pts
                .iter()
                .enumerate()
                .any(|(j, q)| j != i && q.0 && q.1 <= p.1 && q.2 <= p.2 && (q.1 < p.1 || q.2 < p.2))
        })
        .collect()
}

/// Marks the feasible items not dominated in (peak force, cv): candidates
/// at their nominal optima, or finished plans at the numbers they are
/// reported with (their robust lengths).
fn mark_pareto<T>(r: &mut [T], metrics: impl Fn(&T) -> &Metrics, pareto: impl Fn(&mut T) -> &mut bool) {
    let pts: Vec<(bool, Real, Real)> =
        r.iter().map(metrics).map(|m| (m.feasible, m.summary.peak_force_n, m.summary.cv)).collect();
    for (p, f) in r.iter_mut().zip(pareto_front(&pts)) {
        *pareto(p) = f;
    }
}

/// The case with a layout's neochordae and cuts, as a case file would say
/// it (for the cycle re-check and for pictures).
pub fn apply_layout(case: &Case, lay: &Layout) -> Case {
    lay.apply(case)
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
