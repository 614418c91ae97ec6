//! Newton-Raphson with the analytic Jacobian, a capped step and a
//! backtracking (Armijo) line search on the merit |r|²/2.

use super::network::{FIXED, Network, Workspace, max_node_norm};
use crate::{Real, Vec2};

/// Settings of one Newton solve.
#[derive(Clone, Copy, Debug)]
pub struct NewtonSettings {
    /// Converged when the largest force imbalance at a free node is below
    /// this, N. Default 1e-10.
    pub tol_n: Real,
    /// Iteration limit. Default 60.
    pub max_iter: usize,
    /// Largest displacement of a node in one step, mm (the step is scaled
    /// down, keeping its direction). Default 2.
    pub max_step_mm: Real,
    /// Smallest line-search step. Default 1/1024.
    pub min_alpha: Real,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        Self {
            tol_n: 1e-10,
            max_iter: 60,
            max_step_mm: 2.0,
            min_alpha: 1.0 / 1024.0,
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
pub fn solve(
    net: &Network,
    x: &mut [Vec2],
    dp: Real,
    s: &NewtonSettings,
    ws: &mut Workspace,
) -> NewtonReport {
    ws.fit(net);
    let n = net.n_unknowns();
    let mut res = net.assemble(x, dp, true, ws);
    if n == 0 {
        return NewtonReport {
            status: NewtonStatus::Converged,
            iterations: 0,
            residual_n: 0.0,
        };
    }
    let mut it = 0;
    loop {
        if !res.is_finite() {
            return NewtonReport {
                status: NewtonStatus::NonFinite(first_bad(net, x)),
                iterations: it,
                residual_n: res,
            };
        }
        if res < s.tol_n {
            return NewtonReport {
                status: NewtonStatus::Converged,
                iterations: it,
                residual_n: res,
            };
        }
        if it >= s.max_iter {
            return NewtonReport {
                status: NewtonStatus::MaxIterations,
                iterations: it,
                residual_n: res,
            };
        }
        it += 1;
        let phi0 = ws.r.norm_squared();
        // Regularise: rows without stiffness (a node whose segments are all
        // slack) get a tiny diagonal, so that their step is zero when their
        // force is zero.
        let mut scale: Real = 0.0;
        for i in 0..n {
            scale = scale.max(ws.jac[(i, i)].abs());
        }
        let eps = 1e-12 * scale.max(1e-12);
        for i in 0..n {
            ws.jac[(i, i)] -= eps;
        }
        ws.dq.copy_from(&ws.r);
        ws.dq.neg_mut();
        let lu = ws.jac.clone().lu();
        if !lu.solve_mut(&mut ws.dq) || ws.dq.iter().any(|v| !v.is_finite()) {
            return NewtonReport {
                status: NewtonStatus::Singular,
                iterations: it,
                residual_n: res,
            };
        }
        // Cap the step.
        let mut big: Real = 0.0;
        for k in 0..n / 2 {
            big = big.max((ws.dq[2 * k].powi(2) + ws.dq[2 * k + 1].powi(2)).sqrt());
        }
        let cap = if big > s.max_step_mm {
            s.max_step_mm / big
        } else {
            1.0
        };
        // Line search.
        let mut alpha = 1.0;
        let mut accepted = false;
        ws.trial.copy_from_slice(x);
        loop {
            let f = alpha * cap;
            for (k, &g) in net.free_nodes.iter().enumerate() {
                let g = g as usize;
                ws.trial[g] = x[g] + Vec2::new(ws.dq[2 * k], ws.dq[2 * k + 1]) * f;
            }
            let trial = std::mem::take(&mut ws.trial);
            let r_trial = net.assemble(&trial, dp, false, ws);
            ws.trial = trial;
            let phi = ws.r.norm_squared();
            if r_trial.is_finite() && phi <= phi0 * (1.0 - 2e-4 * alpha * cap) {
                accepted = true;
                break;
            }
            alpha *= 0.5;
            if alpha < s.min_alpha {
                break;
            }
        }
        if !accepted {
            // Restore the residual of the current point for the report.
            let r = net.assemble(x, dp, false, ws);
            return NewtonReport {
                status: NewtonStatus::LineSearchFailed,
                iterations: it,
                residual_n: r,
            };
        }
        for &g in &net.free_nodes {
            x[g as usize] = ws.trial[g as usize];
        }
        res = net.assemble(x, dp, true, ws);
        let _ = max_node_norm;
    }
}

fn first_bad(net: &Network, x: &[Vec2]) -> u32 {
    for (g, p) in x.iter().enumerate() {
        if net.dof[g] != FIXED && !(p.x.is_finite() && p.y.is_finite()) {
            return g as u32;
        }
    }
    net.free_nodes.first().copied().unwrap_or(0)
}
