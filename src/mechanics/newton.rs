//! Newton-Raphson with the analytic Jacobian, a capped step and a
//! backtracking (Armijo) line search on the merit |r|²/2.

pub use super::crossing::{first_crossing, links_cross, polylines_cross_on_step, segments_intersect};
use super::leaflets::LeafletScratch;
use super::network::{FIXED, Network, Workspace};
use crate::{Real, Vec2};

/// Newton iterations whose matrix is the early one: the chordae's slack
/// band ([`Workspace::slack_band`]), and in a solve from rest
/// ([`NewtonSettings::early_contact`]) the isogeometric contact without
/// the rotation of its normal. The latter is a negative tangential
/// stiffness k (g - d)/d at each Gauss point inside the gap, a fair part of
/// the penalty stiffness k where the fitted curves' overlap at rest leaves
/// them after the first steps ((g - d)/d up to about 1), and far above the
/// bending stiffness that holds the sliding of the two coapting free edges:
/// in the exact matrix that sliding becomes a mode of negative stiffness
/// (reference valve, cubic 20/16 elements, after two iterations:
/// -0.0055 N/mm, +0.048 at the equilibrium), along which Newton then steps
/// 1.4 mm away from an equilibrium 0.06 mm off and takes four iterations
/// to return.
pub const BAND_ITERATIONS: usize = 4;

/// The most multiplier updates of one solve (the augmented Lagrangian of
/// a leaflet model's constraints, [`super::leaflets::Leaflets::update_multipliers`]).
pub const MAX_MULTIPLIER_UPDATES: usize = 30;

/// Settings of one Newton solve.
#[derive(Clone, Copy, Debug)]
pub struct NewtonSettings {
    /// Converged when the largest force imbalance at a free node is below
    /// this, N, or below the round-off floor of the assembly when that is
    /// higher ([`roundoff_floor`]). Default 1e-10.
    pub tol_n: Real,
    /// Iteration limit. Default 60.
    pub max_iter: usize,
    /// Largest displacement of a node in one step, mm (the step is scaled
    /// down, keeping its direction). Default 2.
    pub max_step_mm: Real,
    /// Smallest line-search step. Default 1/1024.
    pub min_alpha: Real,
    /// Full steps taken in a row when the line search fails (watchdog for
    /// kinks of the tension-only and contact laws). Default 3.
    pub max_nonmonotone: usize,
    /// A step capped to less than this fraction of its Newton step only
    /// walks towards the solution: when it is taken in full, the next
    /// iteration solves with the same factors (a chord step, at most
    /// three in a row), without assembling or factorising its Jacobian.
    /// Default 0: always a fresh matrix.
    pub chord_below_cap: Real,
    /// Below this force imbalance, N, the next iteration also reuses the
    /// factors (at most three in a row, and only while each such step
    /// lowers the imbalance fourfold). Default 0: never.
    pub chord_below_residual_n: Real,
    /// The first [`BAND_ITERATIONS`] matrices with the isogeometric
    /// contact's early tangent, without the rotation of its normal
    /// ([`Workspace::early_contact`]): for a solve from rest, whose first
    /// steps leave Gauss points inside the gap. Default false
    /// (a warm start is near its equilibrium, where the exact matrix
    /// converges quadratically from the first iteration).
    pub early_contact: bool,
    /// Below this force imbalance, N, each iteration first updates the
    /// leaflet model's constraint multipliers (the augmented Lagrangian,
    /// [`Network::update_multipliers`]) and then takes its Newton step,
    /// instead of updating them only once converged and solving again.
    /// The end is the same: converged with an update that moves no force
    /// by more than the tolerance. Default 0: only once converged.
    pub multipliers_below_n: Real,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        Self {
            tol_n: 1e-10,
            max_iter: 60,
            max_step_mm: 2.0,
            min_alpha: 1.0 / 1024.0,
            max_nonmonotone: 3,
            chord_below_cap: 0.0,
            chord_below_residual_n: 0.0,
            early_contact: false,
            multipliers_below_n: 0.0,
        }
    }
}

/// How a Newton solve ended.
#[derive(Clone, Debug, PartialEq)]
pub enum NewtonStatus {
    /// The residual is below tolerance.
    Converged,
    /// The iteration limit was reached.
    MaxIterations,
    /// No step along the Newton direction lowered the residual.
    LineSearchFailed,
    /// The Jacobian could not be factorised even with regularisation.
    Singular,
    /// A non-finite value appeared at this global node.
    NonFinite(u32),
}

/// Result of a Newton solve.
#[derive(Clone, Debug)]
pub struct NewtonReport {
    /// How it ended.
    pub status: NewtonStatus,
    /// Iterations taken.
    pub iterations: usize,
    /// Final largest force imbalance at a free node, N.
    pub residual_n: Real,
}

/// Solves `net` at pressure `dp` (N/mm²) from the positions `x` (updated in
/// place; prescribed nodes are left as they are).
///
/// Each iteration assembles the residual and the Jacobian once: the first
/// trial point of the line search (the full step) is assembled with its
/// Jacobian, which is the next iteration's matrix when the full step is
/// accepted (the usual case). The matrix is factorised in place
/// ([`super::lu`]); nothing is allocated. Two exceptions save work: a step
/// predicted to converge is assembled without its matrix, and with
/// [`NewtonSettings::chord_below_cap`] a small capped step reuses the
/// factors of the last.
pub fn solve(net: &Network, x: &mut [Vec2], dp: Real, s: &NewtonSettings, ws: &mut Workspace) -> NewtonReport {
    solve_observed(net, x, dp, s, ws, &mut |_| {})
}

/// [`solve`], calling `observe` with every set of positions at which the
/// residual is evaluated (the start and each trial point), in order: a
/// record of where the solve went (see [`super::mechanical::BasePath`]).
#[inline]
pub fn solve_observed<O: FnMut(&[Vec2]) + ?Sized>(
    net: &Network,
    x: &mut [Vec2],
    dp: Real,
    s: &NewtonSettings,
    ws: &mut Workspace,
    observe: &mut O,
) -> NewtonReport {
    ws.fit(net);
    let n = net.n_unknowns();
    early_matrix(ws, true, s);
    observe(x);
    let mut res = net.assemble(x, dp, true, ws);
    early_matrix(ws, false, s);
    // The clearance of the leaflets at x (Workspace::clearance).
    let mut clear_x = ws.clearance;
    if n == 0 {
        return NewtonReport { status: NewtonStatus::Converged, iterations: 0, residual_n: 0.0 };
    }
    let mut it = 0;
    let mut nonmono = 0;
    // The residual before the last iteration (for the convergence
    // prediction below).
    let mut res_prev = Real::INFINITY;
    // The tolerance: tol_n, or the round-off floor once a matrix of this
    // solve has been factorised and shows it higher (a solve's verdict
    // depends on its own matrices only, not on the workspace's history).
    let span = coordinate_span(net, x);
    let mut tol = s.tol_n;
    // Whether this iteration reuses the factors of the last one (see
    // chord_below_cap), and how many did so in a row.
    let mut reuse = false;
    let mut chords = 0;
    // Multiplier updates made (augmented Lagrangian) once converged, and
    // whether the residual is that of such an update, not yet stepped on
    // (no second update at the same point).
    let mut updates = 0;
    let mut just_updated = false;
    loop {
        if let Some(done) = verdict(net, x, res, it, tol, s.max_iter) {
            // Converged with the constraint multipliers as they were: update
            // them (augmented Lagrangian) and go on from here while that
            // moves a force by more than the tolerance.
            if matches!(done.status, NewtonStatus::Converged) && updates < MAX_MULTIPLIER_UPDATES {
                let moved = net.leaflets.update_multipliers(x, &mut |_, _| {});
                if moved > tol {
                    updates += 1;
                    res = net.assemble(x, dp, true, ws);
                    reuse = false;
                    res_prev = Real::INFINITY;
                    just_updated = true;
                    continue;
                }
            }
            return done;
        }
        // Near the equilibrium: the multipliers' update first, the residual
        // patched (exact: the forces are linear in them), then the step with
        // the matrix at the old multipliers (it differs by their change
        // times the constraints' curvature, which vanishes as they settle).
        if res < s.multipliers_below_n && !reuse && !std::mem::take(&mut just_updated) {
            let (moved, r) = net.update_multipliers(x, ws);
            if moved > 0.0 {
                res = r;
                if res < tol {
                    continue;
                }
            }
        }
        it += 1;
        // Quadratic convergence, r_next ~ r^2 (r / r_prev^2): when that
        // predicts this step converges, its full step is assembled without
        // the Jacobian (nobody uses the matrix at the solution; the
        // sensitivities assemble their own), and only if it does not
        // converge after all is the matrix assembled there (one residual
        // evaluation lost).
        let last = it >= 2 && res * (res / res_prev).powi(2) < 0.01 * tol;
        res_prev = res;
        let phi0 = ws.r.norm_squared();
        ws.dq.copy_from(&ws.r);
        ws.dq.neg_mut();
        if reuse {
            chords += 1;
        } else {
            chords = 0;
            if !ws.factor_regularised() {
                return NewtonReport { status: NewtonStatus::Singular, iterations: it, residual_n: res };
            }
            tol = tol.max(roundoff_floor(ws.diag_scale, span));
        }
        let mut dq = std::mem::take(&mut ws.dq);
        ws.solve_factored(dq.as_mut_slice());
        ws.dq = dq;
        if ws.dq.iter().any(|v| !v.is_finite()) {
            return NewtonReport { status: NewtonStatus::Singular, iterations: it, residual_n: res };
        }
        // Cap the step.
        let mut big: Real = 0.0;
        for k in 0..n / 2 {
            big = big.max((ws.dq[2 * k].powi(2) + ws.dq[2 * k + 1].powi(2)).sqrt());
        }
        let cap = if big > s.max_step_mm { s.max_step_mm / big } else { 1.0 };
        // A step cut to a small fraction of the Newton step only walks
        // towards the solution: the next one can use these factors again
        // (a chord step; the matrix hardly changes over one capped step),
        // which saves its Jacobian and its factorisation.
        // Near the solution, too (chord_below_residual_n): a chord step
        // there still gains at least a factor 4, or the matrix is renewed.
        let walk = cap < s.chord_below_cap;
        let chord_next = (walk || res < s.chord_below_residual_n) && chords < 3 && !last;
        // The slack band for the first iterations only (see Workspace): the
        // matrix assembled at the full step is the next iteration's.
        let band_next = it < BAND_ITERATIONS;
        // Line search.
        let mut alpha = 1.0;
        let mut accepted = false;
        // Whether ws.jac holds the Jacobian at the accepted point.
        let mut jac_ready = false;
        ws.trial.copy_from_slice(x);
        loop {
            let f = alpha * cap;
            for (k, &g) in net.free_nodes.iter().enumerate() {
                let g = g as usize;
                ws.trial[g] = x[g] + Vec2::new(ws.dq[2 * k], ws.dq[2 * k + 1]) * f;
            }
            net.sync(&mut ws.trial);
            let trial = std::mem::take(&mut ws.trial);
            let full = alpha == 1.0;
            let with_jac = full && !last && !chord_next;
            early_matrix(ws, band_next, s);
            observe(&trial);
            let r_trial = net.assemble(&trial, dp, with_jac, ws);
            early_matrix(ws, false, s);
            ws.trial = trial;
            let clear_trial = ws.clearance;
            // No node moves farther than this.
            let moved = f * big;
            let phi = ws.r.norm_squared();
            if r_trial.is_finite()
                && phi <= phi0 * (1.0 - 2e-4 * alpha * cap)
                && !crosses_within(net, x, &ws.trial, &mut *ws.leaflet, clear_x, moved)
            {
                accepted = true;
                jac_ready = with_jac;
                res = r_trial;
                clear_x = clear_trial;
                break;
            }
            // A capped step along a zero-stiffness mode, e.g. a leaflet
            // whose chordae are all slack turning about its hinge, leaves
            // the residual (nearly) unchanged until the chordae engage:
            // accept such flat steps so that the leaflet can travel there.
            if full
                && cap < 1.0
                && r_trial.is_finite()
                && phi <= phi0 * (1.0 + 1e-9)
                && !crosses_within(net, x, &ws.trial, &mut *ws.leaflet, clear_x, moved)
            {
                accepted = true;
                jac_ready = with_jac;
                res = r_trial;
                clear_x = clear_trial;
                break;
            }
            // A node (or a Gauss point of an isogeometric leaflet) that was
            // outside the contact gap at x and is deep in the other leaflet
            // at the trial point (the imbalance grew a hundredfold: the
            // penalty's force) is cut back to where it enters the gap, the
            // distance interpolated along the step, instead of halving the
            // step four to nine times to get there.
            let factor = if phi > 100.0 * phi0 { net.contact_entry_cut(x, ws).unwrap_or(0.5) } else { 0.5 };
            alpha *= factor;
            if alpha < s.min_alpha {
                break;
            }
        }
        if !accepted {
            // Watchdog: the residual is only piecewise smooth (a chorda
            // going slack, a contact opening), and a Newton step that
            // crosses a kink may raise |r| before the next step, with the
            // new active set, converges. Take the full (capped) step, at
            // most `max_nonmonotone` times in a row.
            let mut full_ok = false;
            if nonmono < s.max_nonmonotone {
                nonmono += 1;
                for (k, &g) in net.free_nodes.iter().enumerate() {
                    let g = g as usize;
                    ws.trial[g] = x[g] + Vec2::new(ws.dq[2 * k], ws.dq[2 * k + 1]) * cap;
                }
                net.sync(&mut ws.trial);
                full_ok = !crosses_in(net, x, &ws.trial, &mut *ws.leaflet);
                // Not assembled there.
                clear_x = 0.0;
            }
            if !full_ok {
                let r = net.assemble(x, dp, false, ws);
                return NewtonReport { status: NewtonStatus::LineSearchFailed, iterations: it, residual_n: r };
            }
        } else {
            nonmono = 0;
        }
        for &g in &net.free_nodes {
            x[g as usize] = ws.trial[g as usize];
        }
        net.sync(x);
        reuse = accepted && alpha == 1.0 && chord_next && (walk || chords == 0 || res < 0.25 * res_prev);
        let converged = res < tol;
        if !jac_ready && !reuse && !converged {
            early_matrix(ws, band_next, s);
            res = net.assemble(x, dp, true, ws);
            early_matrix(ws, false, s);
            clear_x = ws.clearance;
        }
    }
}

/// Sets the workspace to assemble the early matrix of the first
/// [`BAND_ITERATIONS`] (`on`) or the exact one: the chordae's slack band,
/// and the contact without its normal's rotation where `s` asks for it.
fn early_matrix(ws: &mut Workspace, on: bool, s: &NewtonSettings) {
    ws.slack_band = on;
    ws.early_contact = on && s.early_contact;
}

/// Whether moving from `x0` to `x1` makes the leaflets pass through each
/// other (penalty contact acts only within the gap, so a large step could
/// tunnel through it): the leaflet model's crossing test
/// ([`super::leaflets::Leaflets::crosses`]), with a scratch of its own.
pub fn crosses(net: &Network, x0: &[Vec2], x1: &[Vec2]) -> bool {
    net.leaflets.crosses(x0, x1, &mut *net.leaflets.new_scratch(), None)
}

/// [`crosses`] for a step that moves no node by more than `moved` mm from
/// `x0`, where the leaflets' clearance is `clearance` mm (the last
/// assembly's lower bound on their distance): the model may skip the test
/// when no node can reach the other leaflet.
pub fn crosses_within(
    net: &Network,
    x0: &[Vec2],
    x1: &[Vec2],
    scratch: &mut dyn LeafletScratch,
    clearance: Real,
    moved: Real,
) -> bool {
    net.leaflets.crosses(x0, x1, scratch, Some((clearance, moved)))
}

/// [`crosses`] with the model's scratch (a workspace's).
pub fn crosses_in(net: &Network, x0: &[Vec2], x1: &[Vec2], scratch: &mut dyn LeafletScratch) -> bool {
    net.leaflets.crosses(x0, x1, scratch, None)
}

/// The end of an iteration at residual `res` (N) after `it` iterations,
/// if it ends there: a non-finite residual, convergence below `tol_n`, or
/// the iteration limit (Newton's and pseudo-time's common checks).
fn verdict(net: &Network, x: &[Vec2], res: Real, it: usize, tol_n: Real, max_iter: usize) -> Option<NewtonReport> {
    let status = if !res.is_finite() {
        NewtonStatus::NonFinite(first_bad(net, x))
    } else if res < tol_n {
        NewtonStatus::Converged
    } else if it >= max_iter {
        NewtonStatus::MaxIterations
    } else {
        return None;
    };
    Some(NewtonReport { status, iterations: it, residual_n: res })
}

fn first_bad(net: &Network, x: &[Vec2]) -> u32 {
    for (g, p) in x.iter().enumerate() {
        if net.dof[g] != FIXED && !(p.x.is_finite() && p.y.is_finite()) {
            return g as u32;
        }
    }
    net.free_nodes.first().copied().unwrap_or(0)
}

/// The round-off floor of the force imbalance, N: ε (the double
/// precision's) times the largest diagonal stiffness of the Newton matrix
/// `diag_scale` (N/mm) times the largest coordinate of a free node `span`
/// (mm). A node's position is only known to ε of its coordinates, and the
/// residual moves by the stiffness times that: no iterate can get the
/// imbalance much below this. Measured: finely meshed isogeometric leaflets
/// of high degree, whose bending stiffness per control point grows as
/// (p/h)⁴, stall at a tenth of it (regurgitation-pl with quintic rods on
/// 200 elements: diagonal 5.6e5 N/mm, coordinates to 15 mm, floor 1.9e-9 N,
/// Newton stalls at 1.7e-10 N), where a test against 1e-10 N alone never
/// ends and the solve wandered into a false flail verdict. For the link
/// chain and the usual meshes it is far below 1e-10 N (the reference
/// valve's links at equilibrium: 7e-13 N), so the tolerance is unchanged there.
pub fn roundoff_floor(diag_scale: Real, span: Real) -> Real {
    Real::EPSILON * diag_scale * span
}

/// The largest coordinate (absolute) of a free node at `x`, mm.
fn coordinate_span(net: &Network, x: &[Vec2]) -> Real {
    net.free_nodes.iter().map(|&g| x[g as usize].abs().max()).fold(0.0, Real::max)
}

/// Settings of [`pseudo_transient`].
#[derive(Clone, Copy, Debug)]
pub struct PtcSettings {
    /// Converged when the largest force imbalance at a free node is below
    /// this, N, or below the round-off floor ([`roundoff_floor`], from the
    /// first matrix of the walk) when that is higher. Default 1e-10.
    pub tol_n: Real,
    /// Step limit. Default 400.
    pub max_iter: usize,
    /// Largest displacement of a node in one step, mm. Default 0.5.
    pub max_step_mm: Real,
}

impl Default for PtcSettings {
    fn default() -> Self {
        Self { tol_n: 1e-10, max_iter: 400, max_step_mm: 0.5 }
    }
}

/// Pseudo-transient continuation (Kelley and Keyes, SIAM J. Numer. Anal.
/// 35, 1998): implicit Euler steps of the overdamped motion
/// `delta dx/dtau = r(x)`, each one Newton step on
/// `r(x) - delta (x - x_k) = 0`, i.e. `(J - delta I) dq = -r`.
///
/// The damping `delta` (N/mm) is adapted so that the largest node step
/// stays between half and all of `max_step_mm`: halved after a short step,
/// raised by half after a capped one, so the walk moves at a steady pace
/// through soft regions and turns into plain (capped) Newton near an
/// equilibrium, where the steps shrink on their own. Unlike load
/// continuation it follows a leaflet through a snap (a limit point of the
/// pressure path), where the nearest equilibrium is far away or does not
/// exist. A step that would pass a leaflet node through the other leaflet
/// is refused and retried with four times the damping.
///
/// `stop(x)` is asked after each step; when it returns true the walk ends
/// (status `MaxIterations`, `x` at that state): e.g. once a joint has
/// folded past the flail limit, which no equilibrium can follow.
pub fn pseudo_transient(
    net: &Network,
    x: &mut [Vec2],
    dp: Real,
    s: &PtcSettings,
    ws: &mut Workspace,
    stop: &mut dyn FnMut(&[Vec2]) -> bool,
) -> NewtonReport {
    ws.fit(net);
    let n = net.n_unknowns();
    let mut res = net.assemble(x, dp, true, ws);
    if n == 0 {
        return NewtonReport { status: NewtonStatus::Converged, iterations: 0, residual_n: 0.0 };
    }
    let mut scale: Real = 0.0;
    for i in 0..n {
        scale = scale.max(ws.jac[(i, i)].abs());
    }
    let scale = scale.max(1e-9);
    let dmax = 1e6 * scale;
    let mut delta = scale;
    let mut it = 0;
    let tol = s.tol_n.max(roundoff_floor(scale, coordinate_span(net, x)));
    let mut updates = 0;
    loop {
        if let Some(done) = verdict(net, x, res, it, tol, s.max_iter) {
            // The constraint multipliers, as in [`solve_observed`].
            if matches!(done.status, NewtonStatus::Converged) && updates < MAX_MULTIPLIER_UPDATES {
                let moved = net.leaflets.update_multipliers(x, &mut |_, _| {});
                if moved > tol {
                    updates += 1;
                    res = net.assemble(x, dp, true, ws);
                    continue;
                }
            }
            return done;
        }
        it += 1;
        // The damping, plus the tiny regularisation of `solve` for rows
        // without stiffness.
        let shift = delta + 1e-12 * scale;
        for i in 0..n {
            ws.jac[(i, i)] -= shift;
        }
        ws.dq.copy_from(&ws.r);
        ws.dq.neg_mut();
        // The in-place profile LU of Newton (no copy, no allocation): the
        // damping only touches the diagonal, inside the assembled profile.
        let solved = ws.factor() && {
            let mut dq = std::mem::take(&mut ws.dq);
            ws.solve_factored(dq.as_mut_slice());
            ws.dq = dq;
            true
        };
        if !solved || ws.dq.iter().any(|v| !v.is_finite()) {
            delta = (4.0 * delta).clamp(scale * 1e-3, dmax);
            res = net.assemble(x, dp, true, ws);
            continue;
        }
        let mut big: Real = 0.0;
        for k in 0..n / 2 {
            big = big.max((ws.dq[2 * k].powi(2) + ws.dq[2 * k + 1].powi(2)).sqrt());
        }
        let cap = if big > s.max_step_mm { s.max_step_mm / big } else { 1.0 };
        ws.trial.copy_from_slice(x);
        for (k, &g) in net.free_nodes.iter().enumerate() {
            let g = g as usize;
            ws.trial[g] = x[g] + Vec2::new(ws.dq[2 * k], ws.dq[2 * k + 1]) * cap;
        }
        net.sync(&mut ws.trial);
        // ws.clearance is x's: x was the last point assembled.
        if crosses_within(net, x, &ws.trial, &mut *ws.leaflet, ws.clearance, cap * big) {
            delta = (4.0 * delta).clamp(scale * 1e-3, dmax);
            res = net.assemble(x, dp, true, ws);
            continue;
        }
        for &g in &net.free_nodes {
            x[g as usize] = ws.trial[g as usize];
        }
        net.sync(x);
        if 2.0 * big < s.max_step_mm {
            delta *= 0.5;
        } else if big > s.max_step_mm {
            delta = (1.5 * delta).min(dmax);
        }
        res = net.assemble(x, dp, true, ws);
        if stop(x) {
            return NewtonReport { status: NewtonStatus::MaxIterations, iterations: it, residual_n: res };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::network::{Mode, Workspace};
    use proptest::prelude::*;

    fn closed_valve() -> (Network, Vec<Vec2>) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/intact.toml");
        let case = crate::case::load(&path).unwrap();
        let net = Network::build(&case, Mode::Mechanical);
        let mut x = net.ref_pos.clone();
        let dp = case.pressure.peak_mmhg * crate::MMHG_TO_N_PER_MM2;
        let mut ws = Workspace::new(&net);
        assert!(super::super::mechanical::solve_from_rest(&net, &mut x, dp, &mut ws).status.is_converged());
        (net, x)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        /// Skipping the crossing test by the clearance never hides a
        /// crossing: wherever crosses_within skips, crosses_in finds none.
        /// Steps from the closed valve (free edges in contact) and from a
        /// perturbed one, in random directions and sizes from 1e-4 to 2 mm.
        #[test]
        fn the_clearance_skip_hides_no_crossing(
            seed in 0u64..u64::MAX,
            log_size in -4.0f64..0.3,
            shake in 0.0f64..0.6,
        ) {
            let (net, x_eq) = closed_valve();
            let mut ws = Workspace::new(&net);
            let mut state = seed | 1;
            let mut uniform = move || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as Real / (1u64 << 53) as Real * 2.0 - 1.0
            };
            let mut x0 = x_eq.clone();
            for &g in &net.free_nodes {
                x0[g as usize] += Vec2::new(uniform(), uniform()) * shake;
            }
            net.assemble(&x0, 0.0, false, &mut ws);
            let clearance = ws.clearance;
            let size = 10f64.powf(log_size);
            let mut x1 = x0.clone();
            let mut moved: Real = 0.0;
            for &g in &net.free_nodes {
                let d = Vec2::new(uniform(), uniform()) * size;
                moved = moved.max(d.norm());
                x1[g as usize] += d;
            }
            let full = crosses_in(&net, &x0, &x1, &mut *ws.leaflet);
            let skipped = crosses_within(&net, &x0, &x1, &mut *ws.leaflet, clearance, moved);
            prop_assert_eq!(full, skipped, "clearance {} moved {}", clearance, moved);
        }
    }
}
