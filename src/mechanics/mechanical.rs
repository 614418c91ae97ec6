//! The mechanical mode (placeholder until the next step): see model.md.

use super::network::{Network, Workspace};
use super::{SolveReport, Status};
use crate::{Real, Vec2};

/// Solves the mechanical equilibrium at pressure `dp` (N/mm²) from rest.
pub fn solve_from_rest(
    _net: &Network,
    _x: &mut [Vec2],
    _dp: Real,
    _ws: &mut Workspace,
) -> SolveReport {
    SolveReport {
        status: Status::NotConverged {
            reason: "mechanical mode not built yet".into(),
        },
        iterations: 0,
        residual_n: Real::NAN,
        method: "none",
    }
}
