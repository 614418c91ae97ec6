//! One static simulation of a case, as the CLI runs it.

use super::network::{Mode, Network};
use super::results::{self, Frame, Summary};
use super::{Simulator, SolveReport};
use crate::Vec2;
use crate::case::Case;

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
    let mut sim = Simulator::build(case, mode);
    let report = sim.solve();
    let dp_mmhg = match mode {
        Mode::Kinematic => 0.0,
        Mode::Mechanical => case.pressure.peak_mmhg,
    };
    let (net, x) = sim.into_parts();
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
