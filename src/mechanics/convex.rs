//! The convex form of a linear tension-only chordae network (model.md): with
//! fixed ends, the equilibrium minimises sum c_k/2 max(0, l_k - l0_k)², which
//! as a second-order-cone program reads
//!
//!   minimise sum c_k/2 t_k²  s.t.  t_k >= |r_a - r_b| - l0_k,
//!
//! solved by clarabel with a certificate, including slack branches where
//! Newton's Jacobian is singular.

use super::network::{FIXED, Network};
use crate::{Real, Vec2};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SecondOrderConeT, SolverStatus, SupportedConeT,
};

/// Outcome of the convex solve.
#[derive(Clone, Debug)]
pub struct ConvexReport {
    /// clarabel's status.
    pub status: SolverStatus,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// Whether every active segment with a free end is linear elastic.
pub fn applies(net: &Network) -> bool {
    !net.leaflets.is_mechanical() && net.segments.iter().all(|s| !s.active || s.law.linear_stiffness().is_some())
}

/// Solves the SOCP; on success writes the free nodes of `x`. Returns `None`
/// when the form does not apply (a nonlinear law, or leaflet links).
///
/// clarabel stops at a relative gap of 1e-10 (`tight`) or 1e-8: on
/// ill-conditioned trees (two nearly parallel branches) that leaves force
/// errors of ~1e-7 N, and tighter tolerances end in `AlmostSolved` with
/// worse points, so callers that need 1e-10 N polish the answer with
/// Newton from this start ([`super::kinematic::solve`] does).
pub fn solve(net: &Network, x: &mut [Vec2], tight: bool) -> Option<ConvexReport> {
    if !applies(net) {
        return None;
    }
    let nf = net.free_nodes.len();
    let segs: Vec<usize> = net
        .segments
        .iter()
        .enumerate()
        .filter(|(_, s)| s.active && (net.dof[s.a as usize] != FIXED || net.dof[s.b as usize] != FIXED))
        .map(|(k, _)| k)
        .collect();
    let ns = segs.len();
    let nvar = 2 * nf + ns;
    // Objective: P = diag(c_k) on the t's (upper triangle).
    let mut pi = Vec::new();
    let mut pj = Vec::new();
    let mut pv = Vec::new();
    for (k, &si) in segs.iter().enumerate() {
        pi.push(2 * nf + k);
        pj.push(2 * nf + k);
        pv.push(net.segments[si].law.linear_stiffness()?);
    }
    let p = CscMatrix::new_from_triplets(nvar, nvar, pi, pj, pv);
    let q = vec![0.0; nvar];
    // Constraints A z + s = b: one 3-row SOC per segment, (t_k + l0, r_a - r_b).
    // t_k >= 0 is implied at the optimum (t² is least at 0 when the segment
    // is slack) and is left out: with it a slack segment makes the program
    // degenerate (no strict complementarity) and the interior-point
    // accuracy drops to ~1e-7.
    let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = vec![0.0; 3 * ns];
    for (k, &si) in segs.iter().enumerate() {
        let s = &net.segments[si];
        let row = 3 * k;
        ai.push(row);
        aj.push(2 * nf + k);
        av.push(-1.0);
        b[row] = s.rest;
        for (node, sign) in [(s.a as usize, 1.0), (s.b as usize, -1.0)] {
            let d = net.dof[node];
            for c in 0..2 {
                if d == FIXED {
                    b[row + 1 + c] += sign * x[node][c];
                } else {
                    ai.push(row + 1 + c);
                    aj.push(2 * d as usize + c);
                    av.push(-sign);
                }
            }
        }
    }
    let a = CscMatrix::new_from_triplets(3 * ns, nvar, ai, aj, av);
    let mut cones: Vec<SupportedConeT<Real>> = Vec::with_capacity(ns);
    for _ in 0..ns {
        cones.push(SecondOrderConeT(3));
    }
    let tol = if tight { 1e-10 } else { 1e-8 };
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(tol)
        .tol_gap_rel(tol)
        .tol_feas(tol)
        .max_iter(200)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    let sol = &solver.solution;
    if matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        for (k, &g) in net.free_nodes.iter().enumerate() {
            x[g as usize] = Vec2::new(sol.x[2 * k], sol.x[2 * k + 1]);
        }
    }
    Some(ConvexReport { status: sol.status, iterations: sol.iterations })
}
