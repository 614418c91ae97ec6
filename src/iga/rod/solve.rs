//! Boundary conditions by constraining control points, and a small Newton
//! solver with load stepping for a rod on its own: the verification of the
//! rod against closed forms (the valve's leaflets are solved by the
//! network's Newton, `mechanics::leaflets::iga`).
//!
//! Constraints act on control points: fixed (both coordinates), sliding
//! along a direction (one free coordinate), or free. A hinged end fixes its
//! end control point (the end turns freely: zero moment is the natural
//! boundary condition). A clamped end also makes the next control point
//! slide along the clamp's tangent: the end tangent x'(0) ∝ q_1 - q_0 keeps
//! its direction while the end may still stretch. Fixing that second point
//! too would also fix the end's stretch |x'(0)|, a constraint the
//! extensible rod does not have (it locks a boundary layer of width ~ t).

use super::{Rod, RodAssembly, RodLoads};
use crate::{Real, Vec2};
use nalgebra::{DMatrix, DVector};

/// How a control point may move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constraint {
    /// Both coordinates free.
    Free,
    /// Only along this direction (normalised).
    Slide(Vec2),
    /// Held where it is.
    Fixed,
}

/// A rod end condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// Nothing held.
    Free,
    /// Position held, rotation free.
    Hinged,
    /// Position and tangent direction held.
    Clamped,
}

/// The constraints of every control point from the two end conditions
/// (u = start, u = end); the clamp direction is the reference tangent.
pub fn end_constraints(rod: &Rod, start: End, end: End) -> Vec<Constraint> {
    let n = rod.n_ctrl();
    let x = rod.reference();
    let mut c = vec![Constraint::Free; n];
    for (e, i0, i1) in [(start, 0, 1), (end, n - 1, n - 2)] {
        match e {
            End::Free => {}
            End::Hinged => c[i0] = Constraint::Fixed,
            End::Clamped => {
                c[i0] = Constraint::Fixed;
                c[i1] = Constraint::Slide((x[i1] - x[i0]).normalize());
            }
        }
    }
    c
}

/// The map from reduced unknowns z to control-point moves: q_k += d_k z_k.
#[derive(Clone, Debug)]
pub struct DofMap {
    /// Per reduced unknown: (control point, unit direction).
    pub dofs: Vec<(usize, Vec2)>,
}

impl DofMap {
    /// The reduced unknowns of `constraints`.
    pub fn new(constraints: &[Constraint]) -> Self {
        let mut dofs = Vec::new();
        for (i, c) in constraints.iter().enumerate() {
            match c {
                Constraint::Free => {
                    dofs.push((i, Vec2::x()));
                    dofs.push((i, Vec2::y()));
                }
                Constraint::Slide(d) => dofs.push((i, d.normalize())),
                Constraint::Fixed => {}
            }
        }
        Self { dofs }
    }

    /// Number of reduced unknowns.
    pub fn len(&self) -> usize {
        self.dofs.len()
    }

    /// Whether nothing can move.
    pub fn is_empty(&self) -> bool {
        self.dofs.is_empty()
    }
}

/// Settings of [`solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodNewtonSettings {
    /// Converged when the largest reduced residual is below `tol_rel`
    /// times the load scale (the sum of the point forces' magnitudes plus
    /// |follower| × the rod's length), N/N. Default 1e-10.
    pub tol_rel: Real,
    /// Also converged when a Newton step moves no control point by more
    /// than this fraction of the rod's length (the residual has reached the
    /// floor of its rounding, which grows with the mesh's stiffness; the
    /// report gives the residual either way). Default 1e-13.
    pub step_tol_rel: Real,
    /// Newton iterations per load step. Default 25.
    pub max_iter: usize,
    /// Load steps to start with (each may be halved, and grows by 1.5 after
    /// a step that took at most 5 iterations). Default 8.
    pub load_steps: usize,
    /// Halvings of load steps, in total, before giving up. Default 20.
    pub max_halvings: usize,
    /// Largest move of a control point in one Newton step, as a fraction
    /// of the rod's reference length. Default 0.25.
    pub max_step_frac: Real,
}

impl Default for RodNewtonSettings {
    fn default() -> Self {
        Self { tol_rel: 1e-10, step_tol_rel: 1e-13, max_iter: 25, load_steps: 8, max_halvings: 20, max_step_frac: 0.25 }
    }
}

/// How a rod solve ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RodStatus {
    /// Balance within tolerance at the full load.
    Converged,
    /// A load step could not be completed even after halving; the
    /// fraction of the load reached is given.
    Stalled {
        /// Load fraction of the last converged state.
        reached: Real,
    },
    /// The reduced Jacobian could not be factorised.
    Singular,
    /// A non-finite value appeared.
    NonFinite,
}

/// Result of [`solve`].
#[derive(Clone, Debug)]
pub struct RodReport {
    /// How it ended.
    pub status: RodStatus,
    /// Newton iterations over all load steps.
    pub iterations: usize,
    /// Load steps taken (accepted).
    pub load_steps: usize,
    /// Final largest reduced residual, N.
    pub residual_n: Real,
}

/// Buffers of [`solve`], sized once for a rod and a set of constraints.
#[derive(Clone, Debug)]
pub struct RodWorkspace {
    /// The global assembly.
    pub asm: RodAssembly,
    /// Reduced residual.
    pub rz: DVector<Real>,
    /// Reduced Jacobian.
    pub jz: DMatrix<Real>,
    /// Newton step.
    pub dz: DVector<Real>,
    start: Vec<Vec2>,
    prev: Vec<Vec2>,
    trial: Vec<Vec2>,
}

impl RodWorkspace {
    /// Buffers for `rod` with the unknowns `dofs`.
    pub fn new(rod: &Rod, dofs: &DofMap) -> Self {
        let n = dofs.len();
        Self {
            asm: RodAssembly::new(rod),
            rz: DVector::zeros(n),
            jz: DMatrix::zeros(n, n),
            dz: DVector::zeros(n),
            start: rod.reference().to_vec(),
            prev: rod.reference().to_vec(),
            trial: rod.reference().to_vec(),
        }
    }
}

/// Reduced residual (and Jacobian) at `q`; returns its largest entry.
fn reduced(rod: &Rod, dofs: &DofMap, q: &[Vec2], loads: &RodLoads, jac: bool, ws: &mut RodWorkspace) -> Real {
    rod.assemble(q, loads, jac, &mut ws.asm);
    let r = &ws.asm.r;
    for (k, &(i, d)) in dofs.dofs.iter().enumerate() {
        ws.rz[k] = d.x * r[2 * i] + d.y * r[2 * i + 1];
    }
    if jac {
        let j = &ws.asm.jac;
        for (k, &(i, di)) in dofs.dofs.iter().enumerate() {
            for (l, &(m, dm)) in dofs.dofs.iter().enumerate() {
                let (a, b, c, e) =
                    (j[(2 * i, 2 * m)], j[(2 * i, 2 * m + 1)], j[(2 * i + 1, 2 * m)], j[(2 * i + 1, 2 * m + 1)]);
                ws.jz[(k, l)] = di.x * (a * dm.x + b * dm.y) + di.y * (c * dm.x + e * dm.y);
            }
        }
    }
    ws.rz.amax()
}

/// Solves the rod under `loads` from the configuration `q` (updated in
/// place; constrained control points keep their positions in `q`), with
/// load stepping: the loads are ramped from 0 to 1, each step starts from
/// the secant extrapolation of the last two equilibria, and a step that
/// Newton cannot finish (no descent, or too many iterations) is retried at
/// half the size.
pub fn solve(
    rod: &Rod,
    dofs: &DofMap,
    loads: &RodLoads,
    q: &mut [Vec2],
    s: &RodNewtonSettings,
    ws: &mut RodWorkspace,
) -> RodReport {
    let length: Real = crate::iga::arclength::ArcLength::new(rod.curve(), 2).total();
    let cap = s.max_step_frac * length;
    let load_scale = loads.points.iter().map(|p| p.force.norm()).sum::<Real>() + loads.follower.abs() * length;
    let tol = s.tol_rel * load_scale;
    let mut reached = 0.0;
    let mut last_step = 0.0;
    let mut step = 1.0 / s.load_steps.max(1) as Real;
    let mut halvings = 0;
    let mut iterations = 0;
    let mut steps = 0;
    let mut residual = 0.0;
    ws.prev.copy_from_slice(q);
    while reached < 1.0 {
        let target = (reached + step).min(1.0);
        let lo = loads.scaled(target);
        ws.start.copy_from_slice(q);
        // Secant predictor from the last two equilibria.
        if last_step > 0.0 {
            let f = (target - reached) / last_step;
            for (k, &(i, _)) in dofs.dofs.iter().enumerate() {
                let _ = k;
                q[i] = ws.start[i] + (ws.start[i] - ws.prev[i]) * f;
            }
        }
        let (ok, it, res) = newton(rod, dofs, &lo, q, s, tol, cap, ws);
        iterations += it;
        residual = res;
        match ok {
            Step::Converged => {
                last_step = target - reached;
                reached = target;
                steps += 1;
                ws.prev.copy_from_slice(&ws.start);
                if it <= 5 {
                    step *= 1.5;
                }
            }
            Step::Failed | Step::Singular | Step::NonFinite => {
                q.copy_from_slice(&ws.start);
                halvings += 1;
                step *= 0.5;
                if halvings > s.max_halvings {
                    let status = match ok {
                        Step::Singular => RodStatus::Singular,
                        Step::NonFinite => RodStatus::NonFinite,
                        _ => RodStatus::Stalled { reached },
                    };
                    return RodReport { status, iterations, load_steps: steps, residual_n: residual };
                }
            }
        }
    }
    RodReport { status: RodStatus::Converged, iterations, load_steps: steps, residual_n: residual }
}

enum Step {
    Converged,
    Failed,
    Singular,
    NonFinite,
}

/// Newton at fixed loads (tolerance `tol`, N) with a capped step and a
/// backtracking line search on |r_z|²; fails when the line search finds no
/// descent down to a 1/32 step (the load step is then halved).
#[allow(clippy::too_many_arguments)]
fn newton(
    rod: &Rod,
    dofs: &DofMap,
    loads: &RodLoads,
    q: &mut [Vec2],
    s: &RodNewtonSettings,
    tol: Real,
    cap: Real,
    ws: &mut RodWorkspace,
) -> (Step, usize, Real) {
    let mut res = reduced(rod, dofs, q, loads, true, ws);
    for it in 0..=s.max_iter {
        if !res.is_finite() {
            return (Step::NonFinite, it, res);
        }
        if res <= tol {
            return (Step::Converged, it, res);
        }
        if it == s.max_iter {
            break;
        }
        ws.dz.copy_from(&ws.rz);
        ws.dz.neg_mut();
        let lu = ws.jz.clone().lu();
        if !lu.solve_mut(&mut ws.dz) || ws.dz.iter().any(|v| !v.is_finite()) {
            return (Step::Singular, it, res);
        }
        let big = ws.dz.amax();
        if big <= s.step_tol_rel * cap / s.max_step_frac {
            for (k, &(i, d)) in dofs.dofs.iter().enumerate() {
                q[i] += d * ws.dz[k];
            }
            let res = reduced(rod, dofs, q, loads, false, ws);
            return (Step::Converged, it + 1, res);
        }
        let scale = if big > cap { cap / big } else { 1.0 };
        let phi0 = ws.rz.norm_squared();
        let mut alpha = 1.0;
        loop {
            ws.trial.copy_from_slice(q);
            for (k, &(i, d)) in dofs.dofs.iter().enumerate() {
                ws.trial[i] += d * (ws.dz[k] * alpha * scale);
            }
            let trial = std::mem::take(&mut ws.trial);
            let r = reduced(rod, dofs, &trial, loads, false, ws);
            ws.trial = trial;
            let phi = ws.rz.norm_squared();
            if r.is_finite() && phi <= (1.0 - 1e-4 * alpha) * phi0 {
                q.copy_from_slice(&ws.trial);
                break;
            }
            alpha *= 0.5;
            if alpha < 1.0 / 32.0 {
                res = reduced(rod, dofs, q, loads, false, ws);
                return (Step::Failed, it + 1, res);
            }
        }
        res = reduced(rod, dofs, q, loads, true, ws);
    }
    (Step::Failed, s.max_iter, res)
}
