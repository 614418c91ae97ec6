//! One static simulation of a case, as the CLI runs it.

use super::network::{Mode, Network, Workspace};
use super::results::{self, Frame, Summary};
use super::{SolveReport, kinematic};
use crate::case::Case;
use crate::{MMHG_TO_N_PER_MM2, Vec2};

/// The outcome of a simulation.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The network solved.
    pub net: Network,
    /// Status and numbers of the (last) solve.
    pub report: SolveReport,
    /// Solved positions of every node (meaningless unless converged).
    pub x: Vec<Vec2>,
    /// Frames (one for a static solve); empty unless converged.
    pub frames: Vec<Frame>,
    /// Summary; `None` unless converged.
    pub summary: Option<Summary>,
}

/// Solves `case` once in `mode`: the kinematic balance at the reference
/// geometry, or the mechanical equilibrium at `pressure.peak_mmhg`.
pub fn static_solve(case: &Case, mode: Mode) -> Outcome {
    let net = Network::build(case, mode);
    let mut ws = Workspace::new(&net);
    let mut x = net.ref_pos.clone();
    let (report, dp_mmhg) = match mode {
        Mode::Kinematic => (kinematic::solve(&net, &mut x, false, &mut ws), 0.0),
        Mode::Mechanical => {
            let dp = case.pressure.peak_mmhg;
            (super::mechanical::solve_from_rest(&net, &mut x, dp * MMHG_TO_N_PER_MM2, &mut ws), dp)
        }
    };
    finish(net, report, x, dp_mmhg, 0.0)
}

/// Builds the outcome's frame and summary when the solve converged.
pub fn finish(net: Network, report: SolveReport, x: Vec<Vec2>, dp_mmhg: f64, t_s: f64) -> Outcome {
    if !report.status.is_converged() {
        return Outcome { net, report, x, frames: Vec::new(), summary: None };
    }
    let forces = results::static_forces(&net, &x);
    let f = results::frame(&net, &x, &forces, t_s, dp_mmhg, report.residual_n);
    let frames = vec![f];
    let summary = Some(results::summary(&frames));
    Outcome { net, report, x, frames, summary }
}
