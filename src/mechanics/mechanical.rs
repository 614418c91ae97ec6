//! The mechanical mode (model.md, "Discretisation of the mechanical mode"):
//! hinges and papillary tips prescribed; leaflet nodes and chordae inner
//! nodes free, loaded by the follower transmitral pressure, held by the
//! chordae, bending at the joints, and kept apart by contact.
//!
//! Solved by Newton with load continuation from zero pressure: the step in
//! pressure doubles after a success and halves after a failure.

use super::flail::leaflet_all_slack;
pub use super::flail::{
    FLAIL_FOLD_RAD, crossing_links, everted_edge, flail_by_step, flail_node, folded_joint, unheld_leaflet,
    unsupported_from,
};
use super::network::{FIXED, Mode, Network, SLACK_BAND_MM, Workspace};
use super::newton::{self, NewtonSettings, NewtonStatus};
use super::{SolveReport, Status};
use crate::{Real, Vec2};

/// Smallest continuation step (fraction of the final pressure).
const MIN_STEP: Real = 1.0 / 4096.0;

/// Newton iterations of a warm re-solve before it hands over to pseudo-time.
const WARM_MAX_ITER: usize = 40;

/// The work a continuation may spend before it gives up, in dense-LU
/// flops: Newton iterations times n³/3 for n unknowns, at least
/// [`MIN_MARCH_ITERATIONS`] iterations. A stalled continuation of an
/// isogeometric valve at the element limit (800 unknowns, 4 ms an
/// iteration) spent 5 700 iterations (24 s) halving its step (that one, the
/// reference valve on sextic rods, stalled at the round-off floor of the
/// imbalance, which Newton's test now accepts: it converges in 20); this
/// bounds such a stall to about 2 s. The link chain's networks are small
/// enough (and its factorisation banded) that the bound is far above
/// anything they reach.
const MARCH_FLOPS: Real = 1e11;
/// Fewest Newton iterations a continuation may always spend.
const MIN_MARCH_ITERATIONS: usize = 500;

/// Newton settings of the mechanical mode: steps capped at 0.5 mm. With
/// contact and follower pressure a valve can have more than one
/// equilibrium (a free edge resting on either side of the other); longer
/// steps let the path from rest jump between them from one length to the
/// next (measured: 12 of 40 neochord lengths 0.01 mm apart flipped branch
/// with 2 mm steps, none with 0.5 mm).
///
/// The constraint multipliers of the isogeometric leaflets are updated at
/// every iteration below a force imbalance of 1e-2 N
/// ([`NewtonSettings::multipliers_below_n`]), not only once converged:
/// quartic 20/16 rods, regurgitation-pl, from rest 26 -> 20 iterations,
/// warm re-solves 9 -> 6 and 11 -> 7; intact 15 -> 10, 8 -> 6, 10 -> 7
/// (1e-1 N and 1e-3 N did as well, 1e-6 N half as well).
fn settings() -> NewtonSettings {
    NewtonSettings { max_iter: 200, max_step_mm: 0.5, multipliers_below_n: 1e-2, ..NewtonSettings::default() }
}

/// [`settings`] for the first attempt of a solve from rest: a step capped
/// to less than half its Newton step reuses the last factors (a chord
/// step, [`NewtonSettings::chord_below_cap`]). Measured on `compare` of
/// 8 000 layouts 0.01 mm apart (regurgitation-pl and intact, canonical
/// solves): 1.4x faster, every number the same as without. Where that
/// attempt does not converge (on the flail valve of the echo walkthrough
/// a chord step swung the leaflet through the other; the reference valve
/// refined to 40/32 links ended flail), the solve is repeated with
/// [`settings`], so that no valve solves worse than before (a flail
/// valve pays for both attempts; a solve it slows down, such as a
/// neochord 3 mm longer than its span on regurgitation-pl, 41 -> 59
/// iterations, is the price of the average). Growing the cap after full capped steps was
/// tried too, and made isolated lengths land on another branch (2 of
/// 4 000 on regurgitation-pl): the cap stays 0.5 mm. Isogeometric
/// leaflets do not use it ([`from_rest`]).
fn fast_settings() -> NewtonSettings {
    NewtonSettings { chord_below_cap: 0.5, ..chord_near_solution(settings()) }
}

/// `s` with chord steps below a force imbalance of 1e-3 N
/// ([`NewtonSettings::chord_below_residual_n`]), for the link chain:
/// measured single-thread, Monte Carlo samples 6 % and the reference
/// valve's solve from rest 5 % faster (cubic isogeometric rods: 20/16
/// elements 5 % slower, so not for them).
fn chord_near_solution(s: NewtonSettings) -> NewtonSettings {
    NewtonSettings { chord_below_residual_n: 1e-3, ..s }
}

fn failure(
    net: &Network,
    x: &[Vec2],
    dq: &[Real],
    st: &NewtonStatus,
    iters: usize,
    res: Real,
    what: &str,
) -> SolveReport {
    if let NewtonStatus::NonFinite(g) = st {
        return SolveReport {
            status: Status::NonFinite { node: net.names[*g as usize].clone() },
            iterations: iters,
            residual_n: res,
            method: "newton",
        };
    }
    if let Some(node) = flail_node(net, x) {
        return SolveReport { status: Status::Flail { node }, iterations: iters, residual_n: res, method: "newton" };
    }
    for side in 0..2 {
        if leaflet_all_slack(net, x, side) {
            let node = net.names[*net.leaflet_nodes[side].last().unwrap() as usize].clone();
            return SolveReport {
                status: Status::Flail { node },
                iterations: iters,
                residual_n: res,
                method: "newton",
            };
        }
    }
    if let Some(node) = flail_by_step(net, dq) {
        return SolveReport { status: Status::Flail { node }, iterations: iters, residual_n: res, method: "newton" };
    }
    SolveReport {
        status: Status::NotConverged { reason: format!("{what}: newton {st:?}") },
        iterations: iters,
        residual_n: res,
        method: "newton",
    }
}

/// Checks a converged state: a flail part (folded joint, everted edge) is
/// `flail`; leaflets that pass through each other are not a valve.
fn accept(net: &Network, x: &[Vec2], iters: usize, res: Real, method: &'static str) -> SolveReport {
    if let Some(node) = flail_node(net, x) {
        return SolveReport { status: Status::Flail { node }, iterations: iters, residual_n: res, method };
    }
    if let Some(links) = crossing_links(net, x) {
        return SolveReport {
            status: Status::NotConverged {
                reason: format!("the leaflets pass through each other ({links}): no physical equilibrium found"),
            },
            iterations: iters,
            residual_n: res,
            method,
        };
    }
    SolveReport::converged(iters, res, method)
}

/// Solves at pressure `dp` (N/mm²) starting from the reference geometry in
/// `x`, with load continuation.
///
/// When the leaflets overlap at rest (a node of one closer to the other
/// than the contact gap, as a digitised or perturbed geometry can be), the
/// reference geometry is not an equilibrium even at zero pressure, and a
/// Newton step that resolves the overlap at once swings the leaflets along
/// their zero-stiffness modes. The overlap is first removed by a
/// continuation of the contact gap at zero pressure, from the smallest
/// clearance at rest up to the gap, while the pressure is raised (at zero
/// pressure the separated leaflets would hang on zero-stiffness modes).
pub fn solve_from_rest(net: &Network, x: &mut [Vec2], dp: Real, ws: &mut Workspace) -> SolveReport {
    from_rest(net, x, dp, ws, None, None).0
}

/// The path from rest, recorded ([`Recorder`]) or resumed from a state of a
/// recorded one: with [`fast_settings`], and if that does not converge,
/// again from rest with [`settings`] (recording that path instead; a
/// resumed fast path that fails fails as the fast path from rest does, and
/// both then take the same conservative path). Also returns whether the
/// answer is the first attempt's (a recorded path can only be resumed if
/// it is, [`BasePath::fast`]).
fn from_rest(
    net: &Network,
    x: &mut [Vec2],
    dp: Real,
    ws: &mut Workspace,
    mut rec: Option<&mut Recorder>,
    start: Option<MarchState>,
) -> (SolveReport, bool) {
    let hints = net.leaflets.solve_hints();
    if !hints.chord_steps {
        // A model that chord steps slow down (the isogeometric leaflets,
        // intact, cubic 40/32 elements: 731 -> 1 236 µs): its first attempt
        // is the conservative one, with the contact's early matrix where
        // the model asks for it (the reference valve's cubic 20/16 rods:
        // 10 iterations -> 7, newton::BAND_ITERATIONS).
        let s = NewtonSettings { early_contact: hints.early_contact, ..settings() };
        return (from_rest_with(net, x, dp, ws, rec, start, &s), true);
    }
    let x0 = x.to_vec();
    let fast = from_rest_with(net, x, dp, ws, rec.as_deref_mut(), start, &fast_settings());
    // Only a converged answer is taken: the fast path also ends flail
    // where the conservative one converges (the reference valve with its
    // leaflets refined to 40/32 links), so a flail verdict is checked too.
    if fast.status.is_converged() {
        return (fast, true);
    }
    x.copy_from_slice(&x0);
    if let Some(r) = rec.as_deref_mut() {
        *r = Recorder::new(r.n);
    }
    let mut slow = from_rest_with(net, x, dp, ws, rec, None, &settings());
    slow.iterations += fast.iterations;
    (slow, false)
}

/// [`from_rest`] with the Newton settings `s`.
#[allow(clippy::too_many_arguments)]
fn from_rest_with(
    net: &Network,
    x: &mut [Vec2],
    dp: Real,
    ws: &mut Workspace,
    rec: Option<&mut Recorder>,
    start: Option<MarchState>,
    s: &NewtonSettings,
) -> SolveReport {
    debug_assert_eq!(net.mode, Mode::Mechanical);
    if let Some(node) = unheld_leaflet(net) {
        return SolveReport {
            status: Status::Flail { node },
            iterations: 0,
            residual_n: Real::NAN,
            method: "topology",
        };
    }
    let s = *s;
    if let Some(gap) = net.contact_gap()
        && clearance_below(net, x, gap * (1.0 - 1e-9))
    {
        // The clearance at rest and the network with the gap between it
        // and the case's gap are needed for the steps short of the full
        // pressure only: the first step, usually the only one, is the
        // case's own network at its gap.
        let rest = x.to_vec();
        let g1 = gap;
        let mut clearance = None;
        let mut work: Option<Network> = None;
        let r = march(
            net,
            &net.free_nodes,
            x,
            ws,
            &mut |x, lam, ws, obs| {
                if lam == 1.0 {
                    return newton::solve_observed(net, x, dp, &s, ws, obs);
                }
                let c = *clearance.get_or_insert_with(|| contact_clearance(net, &rest));
                let g0 = c * (1.0 - 1e-6);
                let w = work.get_or_insert_with(|| net.clone());
                w.set_contact_gap(g0 + (g1 - g0) * lam);
                newton::solve_observed(w, x, dp * lam, &s, ws, obs)
            },
            rec,
            start,
        );
        return match r {
            Ok((iters, res)) => accept(net, x, iters, res, "continuation"),
            Err((st, iters, res, lam, _)) => {
                let clearance = clearance.unwrap_or_else(|| contact_clearance(net, &rest));
                let what = format!(
                    "continuation (pressure and contact gap, the leaflets overlapping at rest: clearance \
                     {clearance:.3} mm, gap {g1:.3} mm) stalled at {:.1} %",
                    100.0 * lam
                );
                failure(net, x, ws.dq.as_slice(), &st, iters, res, &what)
            }
        };
    }
    let r = march(
        net,
        &net.free_nodes,
        x,
        ws,
        &mut |x, lam, ws, obs| newton::solve_observed(net, x, dp * lam, &s, ws, obs),
        rec,
        start,
    );
    match r {
        Ok((iters, res)) => accept(net, x, iters, res, "continuation"),
        Err((st, iters, res, lam, good)) => {
            // Probably a limit point of the pressure path: the leaflet snaps
            // (e.g. a free edge that no chorda holds slides off the other
            // leaflet). Follow the snap in pseudo-time from the last
            // equilibrium at the full pressure: it ends at an equilibrium or
            // at a flail state; otherwise the stall is reported as it was.
            let failed_x = x.to_vec();
            let dq = ws.dq.as_slice().to_vec();
            x.copy_from_slice(&good);
            let mut flail = |y: &[Vec2]| flail_node(net, y).is_some();
            let ptc = newton::pseudo_transient(net, x, dp, &newton::PtcSettings::default(), ws, &mut flail);
            let iters = iters + ptc.iterations;
            if ptc.status == NewtonStatus::Converged {
                return accept(net, x, iters, ptc.residual_n, "continuation+ptc");
            }
            if let Some(node) = flail_node(net, x) {
                return SolveReport {
                    status: Status::Flail { node },
                    iterations: iters,
                    residual_n: ptc.residual_n,
                    method: "continuation+ptc",
                };
            }
            x.copy_from_slice(&failed_x);
            failure(
                net,
                x,
                &dq,
                &st,
                iters,
                res,
                &format!("continuation stalled at {:.1} % of the pressure", 100.0 * lam),
            )
        }
    }
}

/// The state of a [`march`] after a converged step.
#[derive(Clone, Debug)]
struct MarchState {
    good: Vec<Vec2>,
    prev: Option<(Vec<Vec2>, Real)>,
    lam: Real,
    step: Real,
    iters: usize,
}

/// A converged step of a recorded path from rest.
#[derive(Clone, Debug)]
struct Checkpoint {
    lam: Real,
    step: Real,
    iters: usize,
    good: Vec<Vec2>,
    /// For every pair of nodes (a < b), the largest distance between them
    /// at any point where the residual was evaluated on the way here, mm.
    reach: Vec<Real>,
}

/// Records a path from rest: its converged steps and how far apart every
/// pair of nodes ever was.
#[derive(Clone, Debug, Default)]
struct Recorder {
    n: usize,
    reach: Vec<Real>,
    checkpoints: Vec<Checkpoint>,
}

impl Recorder {
    fn new(n: usize) -> Self {
        Self { n, reach: vec![0.0; n * (n.saturating_sub(1)) / 2], checkpoints: Vec::new() }
    }

    /// Index of the pair (a, b), a != b.
    fn pair(n: usize, a: usize, b: usize) -> usize {
        let (a, b) = if a < b { (a, b) } else { (b, a) };
        a * n - a * (a + 1) / 2 + (b - a - 1)
    }

    fn observe(&mut self, x: &[Vec2]) {
        let n = self.n;
        let mut k = 0;
        for a in 0..n {
            for b in a + 1..n {
                let d = (x[b] - x[a]).norm();
                if d > self.reach[k] {
                    self.reach[k] = d;
                }
                k += 1;
            }
        }
    }

    fn checkpoint(&mut self, st: &MarchState) {
        self.checkpoints.push(Checkpoint {
            lam: st.lam,
            step: st.step,
            iters: st.iters,
            good: st.good.clone(),
            reach: self.reach.clone(),
        });
    }
}

/// The recorded path from rest of a base valve at its peak pressure, from
/// which the solve from rest of the same valve with neochordae added (or
/// segments cut, or rest lengths changed) resumes ([`solve_from_base`]).
#[derive(Clone, Debug)]
pub struct BasePath {
    /// The base network's segments.
    segments: Vec<crate::mechanics::network::ChordSeg>,
    /// Its free nodes, in order.
    free_nodes: Vec<u32>,
    /// The starting positions (the reference geometry).
    start: Vec<Vec2>,
    /// The pressure, N/mm².
    dp: Real,
    checkpoints: Vec<Checkpoint>,
    /// Whether the path is the first attempt's ([`fast_settings`]): a
    /// layout resumes it on that attempt, so a path recorded by the
    /// conservative retry cannot be resumed.
    fast: bool,
    /// The base valve's solve (its status: a flail base has no path beyond
    /// the start, and every layout then solves from rest).
    pub report: SolveReport,
    /// The base valve's solution (the reference geometry unless converged).
    pub x: Vec<Vec2>,
}

impl BasePath {
    /// Solves `net` from rest at `dp` (N/mm²), recording its path: the same
    /// numbers as [`solve_from_rest`], plus what [`solve_from_base`] needs.
    /// Costs about twice a solve from rest (every evaluated state is
    /// measured), once per case.
    pub fn record(net: &Network, dp: Real, ws: &mut Workspace) -> Self {
        let n = net.names.len();
        let mut rec = Recorder::new(n);
        let mut x = net.ref_pos.clone();
        let (report, fast) = from_rest(net, &mut x, dp, ws, Some(&mut rec), None);
        if rec.checkpoints.is_empty() {
            // Flail by topology: no path, only the start.
            rec.checkpoints.push(Checkpoint {
                lam: 0.0,
                step: 1.0,
                iters: 0,
                good: net.ref_pos.clone(),
                reach: rec.reach.clone(),
            });
        }
        if !report.status.is_converged() {
            x = net.ref_pos.clone();
        }
        BasePath {
            segments: net.segments.clone(),
            free_nodes: net.free_nodes.clone(),
            start: net.ref_pos.clone(),
            dp,
            checkpoints: rec.checkpoints,
            fast,
            report,
            x,
        }
    }

    /// The index of the last converged step of the base path at which
    /// `net` (the base network changed as [`solve_from_base`] allows) had
    /// not yet differed from the base at any evaluated state, or `None`
    /// when `net` is not such a change of the base (or `dp` differs).
    pub fn resume_index(&self, net: &Network, dp: Real) -> Option<usize> {
        if dp != self.dp
            || !self.fast
            || net.free_nodes != self.free_nodes
            || net.ref_pos != self.start
            || net.visco.is_some()
            || net.fade.is_some()
            || net.segments.len() < self.segments.len()
        {
            return None;
        }
        // Segments that differ from the base (added, cut, re-laid): each
        // must have been slack by more than the slack band at every state
        // the base path evaluated, so that it changed no residual and no
        // Jacobian on the way.
        let mut limits: Vec<(usize, Real)> = Vec::new();
        let n = net.names.len();
        for (k, s) in net.segments.iter().enumerate() {
            let limit = match self.segments.get(k) {
                Some(b) => {
                    if b.a != s.a || b.b != s.b {
                        return None;
                    }
                    if b.active == s.active && b.rest == s.rest && b.law == s.law && b.scale == s.scale {
                        continue;
                    }
                    let mut l = Real::INFINITY;
                    if b.active {
                        l = l.min(b.rest);
                    }
                    if s.active {
                        l = l.min(s.rest);
                    }
                    l
                }
                None if s.active => s.rest,
                None => continue,
            };
            if s.a == s.b {
                return None;
            }
            limits.push((Recorder::pair(n, s.a as usize, s.b as usize), limit - SLACK_BAND_MM - 1e-9));
        }
        self.checkpoints.iter().rposition(|c| limits.iter().all(|&(p, l)| c.reach[p] < l))
    }
}

/// The solve from rest of `net` at `dp`, resumed from the recorded path of
/// its base valve: bit-for-bit the numbers of [`solve_from_rest`] (same
/// equilibrium, same branch, same report), at the cost of the part of the
/// path after the changes first matter.
///
/// Contract: `net` is the network `base` was recorded on, changed only by
/// added segments ([`Network::add_neochord`]), deactivated segments (cuts,
/// ruptures) and changed rest lengths or laws of segments, at the same
/// pressure, with the same prescribed positions. The path from rest is
/// identical to the base's for as long as every changed segment is slack
/// by more than [`SLACK_BAND_MM`] at every state evaluated (it then adds
/// nothing to the residual or the Jacobian), and the continuation's state
/// at that point is the base's: the solve resumes at the last converged
/// step of the base path where that holds. A change that matters from the
/// start (a neochord shorter than its span at rest), or a network that is
/// not such a change, solves from rest. `x` receives the solution.
pub fn solve_from_base(net: &Network, base: &BasePath, x: &mut [Vec2], dp: Real, ws: &mut Workspace) -> SolveReport {
    let Some(i) = base.resume_index(net, dp) else {
        x.copy_from_slice(&net.ref_pos);
        return solve_from_rest(net, x, dp, ws);
    };
    if i == 0 {
        x.copy_from_slice(&net.ref_pos);
        return solve_from_rest(net, x, dp, ws);
    }
    let c = &base.checkpoints[i];
    let p = &base.checkpoints[i - 1];
    let start = MarchState {
        good: c.good.clone(),
        prev: Some((p.good.clone(), p.lam)),
        lam: c.lam,
        step: c.step,
        iters: c.iters,
    };
    // The contact clearance that selects the path is measured at rest.
    x.copy_from_slice(&net.ref_pos);
    from_rest(net, x, dp, ws, None, Some(start)).0
}

/// The smallest distance at `x` from a leaflet node (hinge excluded) to a
/// link of the other leaflet, mm (infinity without contact).
pub fn contact_clearance(net: &Network, x: &[Vec2]) -> Real {
    net.leaflets.clearance(x)
}

/// Whether [`contact_clearance`] at `x` is below `limit` (the search
/// stopped at the first pair closer than that).
fn clearance_below(net: &Network, x: &[Vec2], limit: Real) -> bool {
    net.leaflets.closer_than(x, limit)
}

/// A failed march: Newton's status, iterations, residual, the parameter
/// reached, and the last converged state.
type MarchFailure = (NewtonStatus, usize, Real, Real, Vec<Vec2>);

/// The solve of one continuation step: `solve_at(x, lambda, ws, observe)`
/// solves at lambda from the predictor in `x`, passing every evaluated
/// state to `observe`.
type StepSolve<'a> = dyn FnMut(&mut [Vec2], Real, &mut Workspace, &mut dyn FnMut(&[Vec2])) -> newton::NewtonReport + 'a;

/// Continuation in a parameter lambda from 0 (where `x` is converged) to 1.
/// The step doubles after a success and halves after a failure, down to
/// [`MIN_STEP`]; a secant predictor extrapolates the last two states.
/// `rec` records the path; `start` resumes a recorded one. Returns the
/// iterations taken and the final residual.
fn march(
    net: &Network,
    free: &[u32],
    x: &mut [Vec2],
    ws: &mut Workspace,
    solve_at: &mut StepSolve,
    mut rec: Option<&mut Recorder>,
    start: Option<MarchState>,
) -> Result<(usize, Real), MarchFailure> {
    let mut st = start.unwrap_or_else(|| MarchState { good: x.to_vec(), prev: None, lam: 0.0, step: 1.0, iters: 0 });
    let n = (2 * free.len()).max(1) as Real;
    let budget = ((MARCH_FLOPS / (n * n * n / 3.0)) as usize).max(MIN_MARCH_ITERATIONS);
    if let Some(r) = rec.as_deref_mut() {
        r.checkpoint(&st);
    }
    let mut noop = |_: &[Vec2]| {};
    loop {
        let target = (st.lam + st.step).min(1.0);
        x.copy_from_slice(&st.good);
        // Secant predictor from the last two converged states.
        if let Some((p, lp)) = &st.prev {
            let f = (target - st.lam) / (st.lam - lp).max(1e-300);
            if f.is_finite() && f <= 4.0 {
                for &g in free {
                    let g = g as usize;
                    x[g] = st.good[g] + (st.good[g] - p[g]) * f;
                }
                net.sync(x);
            }
        }
        let rep = match rec.as_deref_mut() {
            Some(r) => solve_at(x, target, ws, &mut |y| r.observe(y)),
            None => solve_at(x, target, ws, &mut noop),
        };
        st.iters += rep.iterations;
        if rep.status == NewtonStatus::Converged {
            match st.prev.as_mut() {
                Some((p, lp)) => {
                    p.copy_from_slice(&st.good);
                    *lp = st.lam;
                }
                None => st.prev = Some((st.good.clone(), st.lam)),
            }
            st.good.copy_from_slice(x);
            st.lam = target;
            st.step = (st.step * 2.0).min(1.0);
            if let Some(r) = rec.as_deref_mut() {
                r.checkpoint(&st);
            }
            if st.lam >= 1.0 {
                return Ok((st.iters, rep.residual_n));
            }
        } else {
            st.step *= 0.5;
            if st.step < MIN_STEP || st.iters > budget {
                return Err((rep.status, st.iters, rep.residual_n, st.lam, st.good));
            }
        }
    }
}

/// A state to warm-start the layouts of a valve from (issue 9): the base
/// valve's equilibrium at peak pressure, or, when the base valve is flail
/// (a leaflet that no chorda holds has no equilibrium under the follower
/// load), the equilibrium of the rest of the valve with the flail leaflet
/// held in its reference geometry (the closed valve of the case). A
/// layout's neochordae then only have to hold that leaflet near where it
/// already is, instead of every layout starting from rest.
#[derive(Clone, Debug)]
pub struct WarmBase {
    /// The positions to warm-start from.
    pub x: Vec<Vec2>,
    /// The base valve's own solve (flail, or converged).
    pub report: SolveReport,
    /// The leaflet held in place (its free edge) when the base is flail.
    pub held: Option<String>,
}

impl WarmBase {
    /// Solves the base valve `net` from rest at `dp` (N/mm²) and, when it is
    /// flail, the valve with the flail leaflet held (see [`WarmBase`]).
    pub fn of(net: &Network, dp: Real, ws: &mut Workspace) -> Self {
        let mut x = net.ref_pos.clone();
        let report = solve_from_rest(net, &mut x, dp, ws);
        let Status::Flail { node } = &report.status else {
            if !report.status.is_converged() {
                x.copy_from_slice(&net.ref_pos);
            }
            return WarmBase { x, report, held: None };
        };
        let Some(side) = (0..2).find(|&s| net.leaflet_nodes[s].iter().any(|&g| net.names[g as usize] == *node)) else {
            return WarmBase { x: net.ref_pos.clone(), report, held: None };
        };
        let mut held = net.clone();
        held.prescribe(&net.leaflet_chain(side)[1..]);
        let mut hws = Workspace::new(&held);
        let mut y = net.ref_pos.clone();
        let r = solve_from_rest(&held, &mut y, dp, &mut hws);
        if !r.status.is_converged() {
            y.copy_from_slice(&net.ref_pos);
        }
        let name = net.names[*net.leaflet_nodes[side].last().unwrap() as usize].clone();
        WarmBase { x: y, report, held: Some(name) }
    }
}

/// Re-solves at `dp` from a previous equilibrium in `x` (e.g. after one
/// neochord length or one chorda state changed): Newton straight from the
/// previous state, then continuation from rest if that fails.
pub fn resolve_warm(net: &Network, x: &mut [Vec2], dp: Real, ws: &mut Workspace) -> SolveReport {
    resolve_warm_from(net, x, dp, ws, true)
}

/// [`resolve_warm`] from a state known to be out of balance, such as a
/// Monte Carlo sample's nominal equilibrium under the sample's parameters:
/// Newton's first assembly (with its matrix) is the only one at `x`, with
/// no residual-only test before it (one assembly fewer per sample of
/// the 14 measured on the reference valve). The same iterates and result.
pub fn resolve_warm_changed(net: &Network, x: &mut [Vec2], dp: Real, ws: &mut Workspace) -> SolveReport {
    resolve_warm_from(net, x, dp, ws, false)
}

fn resolve_warm_from(net: &Network, x: &mut [Vec2], dp: Real, ws: &mut Workspace, test_balance: bool) -> SolveReport {
    if let Some(node) = unheld_leaflet(net) {
        return SolveReport {
            status: Status::Flail { node },
            iterations: 0,
            residual_n: Real::NAN,
            method: "topology",
        };
    }
    // A start at the reference geometry is no warm start: Newton at full
    // pressure from rest swings the leaflets far and fails (200 iterations
    // lost per solve on a valve whose base was flail).
    let at_rest = net.free_nodes.iter().all(|&g| x[g as usize] == net.ref_pos[g as usize]);
    if at_rest && dp != 0.0 {
        return solve_from_rest(net, x, dp, ws);
    }
    // Already in balance (an unchanged sample, a length the search asks
    // twice): the residual alone says so, without the Jacobian.
    let s = if net.leaflets.solve_hints().chord_steps { chord_near_solution(settings()) } else { settings() };
    ws.fit(net);
    if test_balance {
        let r0 = net.assemble(x, dp, false, ws);
        if r0 < s.tol_n {
            return accept(net, x, 0, r0, "warm");
        }
    }
    ws.saved.copy_from_slice(x);
    // A warm start converges in a few iterations (5-12 measured) or not
    // at all: a leaflet that lost its support (a neochord gone slack) has
    // no equilibrium near, and 200 iterations were spent there before the
    // pseudo-time below found it flail.
    let warm = NewtonSettings { max_iter: WARM_MAX_ITER, ..s };
    let rep = newton::solve(net, x, dp, &warm, ws);
    if rep.status == NewtonStatus::Converged {
        return accept(net, x, rep.iterations, rep.residual_n, "warm");
    }
    // Pseudo-time from the warm start: it follows a leaflet that snaps
    // (the previous equilibrium is gone) and walks into a flail state in at
    // most PtcSettings::max_iter steps, where load continuation from rest
    // would halve its step a dozen times at 200 iterations each before
    // saying so (measured: 1 000-7 000 iterations per flail solve).
    let saved = std::mem::take(&mut ws.saved);
    x.copy_from_slice(&saved);
    ws.saved = saved;
    let mut flail = |y: &[Vec2]| flail_node(net, y).is_some();
    let ptc = newton::pseudo_transient(net, x, dp, &newton::PtcSettings::default(), ws, &mut flail);
    let iters = rep.iterations + ptc.iterations;
    if ptc.status == NewtonStatus::Converged {
        let mut r = accept(net, x, iters, ptc.residual_n, "warm+ptc");
        if r.status.is_converged() || matches!(r.status, Status::Flail { .. }) {
            return r;
        }
        r.iterations = iters;
    }
    if let Some(node) = flail_node(net, x) {
        return SolveReport {
            status: Status::Flail { node },
            iterations: iters,
            residual_n: ptc.residual_n,
            method: "warm+ptc",
        };
    }
    for (g, p) in x.iter_mut().enumerate() {
        if net.dof[g] != FIXED {
            *p = net.ref_pos[g];
        }
    }
    net.sync(x);
    let mut r = solve_from_rest(net, x, dp, ws);
    r.iterations += iters;
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A continuation whose every step fails (`per_call` Newton iterations
    /// each) on `nodes` free nodes: the steps it tried and the iterations
    /// it spent.
    fn stalled_march(nodes: usize, per_call: usize) -> (usize, usize) {
        let net = Network::build(
            &crate::case::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/intact.toml")).unwrap(),
            Mode::Mechanical,
        );
        let mut ws = Workspace::new(&net);
        let free: Vec<u32> = (0..nodes as u32).collect();
        let mut x = vec![Vec2::zeros(); nodes];
        let mut calls = 0;
        let mut solve = |_: &mut [Vec2], _: Real, _: &mut Workspace, _: &mut dyn FnMut(&[Vec2])| {
            calls += 1;
            newton::NewtonReport { status: NewtonStatus::MaxIterations, iterations: per_call, residual_n: 1.0 }
        };
        let r = march(&net, &free, &mut x, &mut ws, &mut solve, None, None);
        let Err((status, iters, _, lam, _)) = r else { panic!("a march of failing steps succeeded") };
        assert_eq!(status, NewtonStatus::MaxIterations);
        assert_eq!(lam, 0.0);
        (calls, iters)
    }

    #[test]
    fn a_stalled_continuation_gives_up_within_its_work_bound() {
        // 800 unknowns (an isogeometric valve at the element limit): the
        // budget is 1e11 / (800³/3) = 585 iterations, so three failed steps
        // of 200 iterations end it, not the thirteen halvings to MIN_STEP.
        assert_eq!(stalled_march(400, 200), (3, 600));
        // A link chain's 40 unknowns: the budget is far above, and the march
        // ends when its step falls below MIN_STEP (1/4096: 13 halvings).
        assert_eq!(stalled_march(20, 200), (13, 2600));
        // At least MIN_MARCH_ITERATIONS, however large the network.
        let (calls, iters) = stalled_march(2000, 100);
        assert_eq!((calls, iters), (6, 600));
        assert!(iters > MIN_MARCH_ITERATIONS);
    }
}
