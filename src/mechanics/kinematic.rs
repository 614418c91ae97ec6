//! The kinematic solve (paper section 4): leaflet nodes and papillary tips
//! prescribed, the inner nodes of branched chordae unknown. Newton from the
//! linear guess (4.7), with the convex form as fallback for linear laws.

use super::convex;
use super::network::{FIXED, Mode, Network, Workspace};
use super::newton::{self, NewtonSettings, NewtonStatus};
use super::status::{SolveReport, Status};
use crate::{Real, Vec2};
use nalgebra::DMatrix;

/// The paper's linear initial guess (4.7) generalised to any tree: each
/// inner node at the stiffness-weighted mean of its neighbours,
///
///   sum_k gamma_k (x_j - x_nb(k)) = 0  for every inner node j,
///
/// gamma_k the stiffness of segment k at zero elongation. It is the exact
/// equilibrium of zero-rest-length linear springs. A node cut off from every
/// prescribed point is held at its current position by a tiny tie.
pub fn linear_guess(net: &Network, x: &mut [Vec2]) {
    let nf = net.free_nodes.len();
    if nf == 0 {
        return;
    }
    let mut l = DMatrix::<Real>::zeros(nf, nf);
    let mut rhs = DMatrix::<Real>::zeros(nf, 2);
    let mut wmax: Real = 0.0;
    for s in net.segments.iter().filter(|s| s.active) {
        let g = s.law.initial_stiffness();
        wmax = wmax.max(g);
        let (a, b) = (s.a as usize, s.b as usize);
        for (me, other) in [(a, b), (b, a)] {
            let dm = net.dof[me];
            if dm == FIXED {
                continue;
            }
            let i = dm as usize;
            l[(i, i)] += g;
            let d_o = net.dof[other];
            if d_o == FIXED {
                rhs[(i, 0)] += g * x[other].x;
                rhs[(i, 1)] += g * x[other].y;
            } else {
                l[(i, d_o as usize)] -= g;
            }
        }
    }
    // Exact solve first; a node cut off from every prescribed point makes
    // the matrix singular, and then a tiny tie holds it where it is.
    let sol = l.clone().lu().solve(&rhs).filter(|s| s.iter().all(|v| v.is_finite()));
    let sol = sol.or_else(|| {
        let tie = 1e-9 * wmax.max(1.0);
        for (k, &gn) in net.free_nodes.iter().enumerate() {
            l[(k, k)] += tie;
            rhs[(k, 0)] += tie * x[gn as usize].x;
            rhs[(k, 1)] += tie * x[gn as usize].y;
        }
        l.lu().solve(&rhs)
    });
    if let Some(sol) = sol {
        for (k, &gn) in net.free_nodes.iter().enumerate() {
            let p = Vec2::new(sol[(k, 0)], sol[(k, 1)]);
            if p.x.is_finite() && p.y.is_finite() {
                x[gn as usize] = p;
            }
        }
    }
}

/// Newton polish of the convex solution: from clarabel's point (which fixes
/// the slack set and the basin) Newton converges in a few steps to 1e-10 N.
pub fn convex_then_polish(net: &Network, x: &mut [Vec2], ws: &mut Workspace) -> Option<SolveReport> {
    let c = convex::solve(net, x, true)?;
    if !matches!(c.status, clarabel::solver::SolverStatus::Solved | clarabel::solver::SolverStatus::AlmostSolved) {
        return None;
    }
    let pol = newton::solve(net, x, 0.0, &NewtonSettings::default(), ws);
    Some(if pol.status == NewtonStatus::Converged {
        SolveReport::converged(pol.iterations, pol.residual_n, "clarabel+newton")
    } else {
        SolveReport {
            status: Status::NotConverged { reason: format!("newton polish of the convex solution: {:?}", pol.status) },
            iterations: pol.iterations,
            residual_n: pol.residual_n,
            method: "clarabel+newton",
        }
    })
}

/// Solves the kinematic network `net` with the prescribed points already in
/// `x` (free nodes are overwritten; with `warm` they are the start, else the
/// linear guess is).
pub fn solve(net: &Network, x: &mut [Vec2], warm: bool, ws: &mut Workspace) -> SolveReport {
    debug_assert_eq!(net.mode, Mode::Kinematic);
    if !warm {
        linear_guess(net, x);
    }
    let settings = NewtonSettings::default();
    let start: Vec<Vec2> = x.to_vec();
    let rep = newton::solve(net, x, 0.0, &settings, ws);
    if rep.status == NewtonStatus::Converged {
        return SolveReport::converged(rep.iterations, rep.residual_n, "newton");
    }
    // Fallback: the convex form, then a Newton polish from its solution.
    x.copy_from_slice(&start);
    if let Some(c) = convex::solve(net, x, true)
        && matches!(c.status, clarabel::solver::SolverStatus::Solved | clarabel::solver::SolverStatus::AlmostSolved)
    {
        let cvx = x.to_vec();
        let pol = newton::solve(net, x, 0.0, &settings, ws);
        if pol.status == NewtonStatus::Converged {
            return SolveReport::converged(rep.iterations + pol.iterations, pol.residual_n, "clarabel+newton");
        }
        x.copy_from_slice(&cvx);
        let r = net.assemble(x, 0.0, false, ws);
        if r < settings.tol_n * 100.0 {
            return SolveReport::converged(rep.iterations, r, "clarabel");
        }
        return SolveReport {
            status: Status::NotConverged { reason: format!("convex solve residual {r:.3e} N above tolerance") },
            iterations: rep.iterations + pol.iterations,
            residual_n: r,
            method: "clarabel",
        };
    }
    let status = match rep.status {
        NewtonStatus::NonFinite(g) => Status::NonFinite { node: net.names[g as usize].clone() },
        other => Status::NotConverged { reason: format!("newton: {other:?}") },
    };
    SolveReport { status, iterations: rep.iterations, residual_n: rep.residual_n, method: "newton" }
}
