//! Sequential quadratic steps for the lengths of several neochordae
//! (model.md, "The planner", Search: sequential convex steps with clarabel
//! for the minimax objective).
//!
//! The objective is a maximum over chordae (peak force, or utilisation), or
//! a smooth function of the forces (cv), under the limits g_j <= 0 (every
//! chorda's F / allowed - 1, coaptation, prolapse). At the current lengths l
//! the equilibrium's sensitivities ([`Evaluator::linearise`], from the
//! implicit-function theorem: one back-substitution per neochord) give a
//! first-order model, and one convex quadratic program, solved by clarabel,
//! gives the step d:
//!
//! ```text
//! minimise   w_peak t + w_cv (grad cv . d) + rho sum(s) + (mu/2) |d|^2
//! subject to f_c + grad f_c . d <= t          (every chorda c: the epigraph of the max)
//!            g_j + grad g_j . d <= s_j,  s >= 0   (the limits, with elastic slacks)
//!            |d_i| <= Delta,  lo <= l_i + d_i <= hi
//! ```
//!
//! The step is taken when the penalised objective of the re-solved valve
//! (objective + 100 x violation, what the other searches minimise) falls;
//! the trust radius Delta doubles then (when the step used most of it) and
//! otherwise shrinks to a quarter of the step tried ([`REJECT_SHRINK`], the
//! factor of Nocedal and Wright's Algorithm 4.1). A rejected
//! step changes only Delta: the model at l is kept and the valve returns to
//! l's equilibrium without a solve (measured when Delta was halved: about a
//! third of the solves and two thirds of the linearisations of a search).
//! The kinks of the minimax and of the tension-only and contact laws are
//! handled by the epigraph and by the trust region; a slack neochord has
//! zero gradient, so the search starts from lengths where every neochord
//! is taut ([`super::optimise::optimise`] names the starts).

use super::evaluate::{Evaluator, Linearisation, Metrics};
use crate::case::{Objective, Plan};
use crate::{Real, Vec2};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

/// Starting trust radius, mm.
pub const TRUST_START_MM: Real = 1.0;
/// Largest trust radius, mm.
pub const TRUST_MAX_MM: Real = 4.0;
/// The search stops when the trust radius falls below this, mm.
pub const TRUST_MIN_MM: Real = 2e-3;
/// Most steps.
pub const MAX_STEPS: usize = 40;
/// A rejected step shrinks the trust radius to this fraction of its
/// length. Every search ends with a run of rejected steps at the kink of
/// its optimum, from about 1 mm down to [`TRUST_MIN_MM`]: with halving that
/// was about 9 trial solves per search, and two thirds of the trials of
/// `plan` on `regurgitation-pl` up to 4 neochordae were rejected
/// (docs/performance.md).
pub const REJECT_SHRINK: Real = 0.25;
/// Penalty on the elastic slacks of the limits (as [`Metrics::penalised`]).
const RHO: Real = 100.0;
/// Proximal weight (N/mm²): keeps the program strictly convex.
const MU: Real = 1e-4;

/// The best lengths an SQP search found, and the solves it took.
#[derive(Clone, Debug)]
pub struct SqpResult {
    /// Lengths, mm.
    pub lengths: Vec<Real>,
    /// Metrics there (warm-started solve).
    pub metrics: Metrics,
    /// Penalised objective there.
    pub value: Real,
    /// Steps taken (accepted or not).
    pub steps: usize,
}

/// The value of the objective to linearise, as (weight of the epigraph t,
/// weight of cv, per-chorda scaling of the forces in the epigraph).
fn weights(plan: &Plan, lin: &Linearisation) -> (Real, Real, Vec<Real>) {
    let n = lin.chorda_force.len();
    match plan.objective {
        Objective::Peak | Objective::Pareto => (1.0, 0.0, vec![1.0; n]),
        Objective::Utilisation => (1.0, 0.0, lin.critical.iter().map(|f| 1.0 / f.max(1e-12)).collect()),
        Objective::Uniform => (0.0, 1.0, vec![1.0; n]),
        Objective::Weighted => (plan.weights.0, plan.weights.1, vec![1.0; n]),
    }
}

/// The cv of the loaded chordae and its gradient with respect to the
/// lengths (chain rule through the forces; the set of loaded chordae is
/// taken as fixed).
fn cv_and_grad(lin: &Linearisation, k: usize) -> (Real, Vec<Real>) {
    let loaded: Vec<usize> =
        (0..lin.chorda_force.len()).filter(|&c| lin.chorda_force[c] > crate::mechanics::results::LOADED_N).collect();
    let n = loaded.len() as Real;
    if loaded.len() < 2 {
        return (0.0, vec![0.0; k]);
    }
    let f: Vec<Real> = loaded.iter().map(|&c| lin.chorda_force[c]).collect();
    let mean = f.iter().sum::<Real>() / n;
    let var = f.iter().map(|v| (v - mean).powi(2)).sum::<Real>() / n;
    let sd = var.sqrt();
    let cv = sd / mean;
    let mut grad = vec![0.0; k];
    if sd <= 0.0 {
        return (cv, grad);
    }
    for (j, &c) in loaded.iter().enumerate() {
        // d cv / d f_j = ((f_j - mean) / (n sd) - cv / n) / mean.
        let dcv = ((f[j] - mean) / (n * sd) - cv / n) / mean;
        for i in 0..k {
            grad[i] += dcv * lin.chorda_grad[c][i];
        }
    }
    (cv, grad)
}

/// One quadratic program: the step d (length k) within the trust radius.
fn step(lin: &Linearisation, plan: &Plan, l: &[Real], bounds: (Real, Real), delta: Real) -> Option<Vec<Real>> {
    let k = l.len();
    let nc = lin.chorda_force.len();
    let (w_t, w_cv, scale) = weights(plan, lin);
    // Limits g_j + grad g_j . d <= s_j.
    let mut limits: Vec<(Real, Vec<Real>)> = Vec::with_capacity(nc + 2);
    for c in 0..nc {
        let a = lin.allowed[c].max(1e-12);
        limits.push((lin.chorda_force[c] / a - 1.0, lin.chorda_grad[c].iter().map(|g| g / a).collect()));
    }
    let cmin = plan.coaptation_min_mm;
    let cs = cmin.max(1.0);
    limits.push(((cmin - lin.coaptation_mm) / cs, lin.coaptation_grad.iter().map(|g| -g / cs).collect()));
    limits.push(((lin.prolapse_mm - plan.prolapse_max_mm) / 2.0, lin.prolapse_grad.iter().map(|g| g / 2.0).collect()));
    // Rows that cannot matter anywhere in the box |d_i| <= Delta are left
    // out (the program's solution is the same, at a fraction of the
    // interior-point work): a limit that stays satisfied over the whole box
    // (g + |grad g|_1 Delta < 0), and an epigraph row whose chorda cannot
    // reach the largest force some other chorda surely keeps.
    let reach = |grad: &[Real]| grad.iter().map(|g| g.abs()).sum::<Real>() * delta;
    limits.retain(|(g, grad)| g + reach(grad) >= 0.0);
    let floor = (0..nc)
        .map(|c| scale[c] * (lin.chorda_force[c] - reach(&lin.chorda_grad[c])))
        .fold(Real::NEG_INFINITY, Real::max);
    let epigraph: Vec<usize> =
        (0..nc).filter(|&c| scale[c] * (lin.chorda_force[c] + reach(&lin.chorda_grad[c])) >= floor).collect();
    let ng = limits.len();
    // Variables z = [d (k), t, s (ng)].
    let nv = k + 1 + ng;
    let it = k;
    let is = k + 1;
    let mut q = vec![0.0; nv];
    q[it] = w_t;
    let (_, cv_grad) = cv_and_grad(lin, k);
    for i in 0..k {
        q[i] = w_cv * cv_grad[i];
    }
    for j in 0..ng {
        q[is + j] = RHO;
    }
    let p = CscMatrix::new_from_triplets(nv, nv, (0..k).collect(), (0..k).collect(), vec![MU; k]);
    let (mut ai, mut aj, mut av, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut row = 0;
    // Epigraph rows (only when the objective has a max part): s_c f_c +
    // s_c grad . d - t <= 0.
    if w_t > 0.0 {
        for &c in &epigraph {
            for i in 0..k {
                ai.push(row);
                aj.push(i);
                av.push(scale[c] * lin.chorda_grad[c][i]);
            }
            ai.push(row);
            aj.push(it);
            av.push(-1.0);
            b.push(-scale[c] * lin.chorda_force[c]);
            row += 1;
        }
    } else {
        // t is unused: pin it at 0.
        ai.push(row);
        aj.push(it);
        av.push(1.0);
        b.push(0.0);
        row += 1;
        ai.push(row);
        aj.push(it);
        av.push(-1.0);
        b.push(0.0);
        row += 1;
    }
    // Limits: grad g . d - s_j <= -g_j; and -s_j <= 0.
    for (j, (g, grad)) in limits.iter().enumerate() {
        for i in 0..k {
            ai.push(row);
            aj.push(i);
            av.push(grad[i]);
        }
        ai.push(row);
        aj.push(is + j);
        av.push(-1.0);
        b.push(-g);
        row += 1;
        ai.push(row);
        aj.push(is + j);
        av.push(-1.0);
        b.push(0.0);
        row += 1;
    }
    // Box: d_i <= min(delta, hi - l_i), -d_i <= min(delta, l_i - lo).
    for i in 0..k {
        ai.push(row);
        aj.push(i);
        av.push(1.0);
        b.push(delta.min(bounds.1 - l[i]).max(0.0));
        row += 1;
        ai.push(row);
        aj.push(i);
        av.push(-1.0);
        b.push(delta.min(l[i] - bounds.0).max(0.0));
        row += 1;
    }
    let a = CscMatrix::new_from_triplets(row, nv, ai, aj, av);
    let cones = [NonnegativeConeT(row)];
    // Without iterative refinement of the KKT solves: a trust-region step
    // needs the interior point's 1e-8, not 1e-13 linear solves (5 % of a
    // plan's time, the steps unchanged to 1e-7 mm).
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .iterative_refinement_enable(false)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    let sol = &solver.solution;
    if !matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return None;
    }
    let d: Vec<Real> = sol.x[..k].to_vec();
    d.iter().all(|v| v.is_finite()).then_some(d)
}

/// A candidate's evaluation: lengths -> (penalised objective, metrics).
pub type Valuation<'a> = dyn FnMut(&mut Evaluator, &[Real]) -> (Real, Metrics) + 'a;

/// Minimises the penalised objective over the lengths of the evaluator's
/// neochordae within `bounds` from `start`, by sequential quadratic steps
/// in a trust region. `value` evaluates a candidate (lengths -> penalised
/// objective and metrics; e.g. with the length tolerance); the model is
/// linearised at the warm-started nominal solve.
pub fn minimise(ev: &mut Evaluator, start: &[Real], bounds: (Real, Real), value: &mut Valuation) -> SqpResult {
    let plan = ev.plan().clone();
    let mut l: Vec<Real> = start.iter().map(|v| v.clamp(bounds.0, bounds.1)).collect();
    let (mut v, mut m) = value(ev, &l);
    // The equilibrium at l (the valuation leaves the state at its nominal
    // lengths): a rejected trial returns to it instead of re-solving.
    let mut x_l: Vec<Vec2> = ev.positions().to_vec();
    // The model at l, kept while trials from l are rejected (only the
    // trust radius changes).
    let mut model: Option<Linearisation> = None;
    let mut delta = TRUST_START_MM;
    let mut steps = 0;
    while steps < MAX_STEPS && delta >= TRUST_MIN_MM {
        steps += 1;
        if model.is_none() {
            // The model at l: a nominal (warm) solve, then its
            // sensitivities.
            let nominal = ev.eval(&l);
            if !nominal.status.is_converged() {
                break;
            }
            model = ev.linearise();
        }
        let Some(lin) = model.as_ref() else { break };
        let Some(d) = step(lin, &plan, &l, bounds, delta) else { break };
        let norm = d.iter().fold(0.0, |a: Real, b| a.max(b.abs()));
        if norm < 1e-6 {
            break;
        }
        let trial: Vec<Real> = l.iter().zip(&d).map(|(a, b)| (a + b).clamp(bounds.0, bounds.1)).collect();
        let (tv, tm) = value(ev, &trial);
        if tv < v - 1e-12 {
            l = trial;
            v = tv;
            m = tm;
            x_l.copy_from_slice(ev.positions());
            model = None;
            if norm >= 0.9 * delta {
                delta = (2.0 * delta).min(TRUST_MAX_MM);
            }
        } else {
            ev.restore(&l, &x_l);
            delta = REJECT_SHRINK * norm.min(delta);
        }
    }
    SqpResult { lengths: l, metrics: m, value: v, steps }
}
