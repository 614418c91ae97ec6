//! Status of a simulation: solvers never panic on non-convergence; they say
//! what happened and how well the balance holds.

use crate::Real;

/// How a solve ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Force balance within tolerance.
    Converged,
    /// A leaflet part that no taut chorda holds: no static equilibrium under
    /// the follower pressure.
    Flail {
        /// The node that flails (a free edge).
        node: String,
    },
    /// The solver stopped without reaching the tolerance.
    NotConverged {
        /// Why.
        reason: String,
    },
    /// A non-finite value appeared.
    NonFinite {
        /// Where.
        node: String,
    },
}

impl Status {
    /// The JSON status string of case-format.md.
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::Flail { .. } => "flail",
            Status::NotConverged { .. } | Status::NonFinite { .. } => "not_converged",
        }
    }

    /// Whether the forces can be reported.
    pub fn is_converged(&self) -> bool {
        matches!(self, Status::Converged)
    }

    /// A one-line explanation for failures (empty when converged).
    pub fn detail(&self) -> String {
        match self {
            Status::Converged => String::new(),
            Status::Flail { node } => format!("no taut chorda holds the leaflet at {node}"),
            Status::NotConverged { reason } => reason.clone(),
            Status::NonFinite { node } => format!("non-finite value at {node}"),
        }
    }

    /// The node a failure names, if any.
    pub fn node(&self) -> Option<&str> {
        match self {
            Status::Flail { node } | Status::NonFinite { node } => Some(node),
            _ => None,
        }
    }
}

/// A solve's status with its numbers.
#[derive(Clone, Debug)]
pub struct SolveReport {
    /// How it ended.
    pub status: Status,
    /// Newton (or interior-point) iterations.
    pub iterations: usize,
    /// Largest force imbalance at a free node, N.
    pub residual_n: Real,
    /// Which path produced the answer: `newton`, `clarabel+newton`, …
    pub method: &'static str,
}

impl SolveReport {
    /// A converged report.
    pub fn converged(iterations: usize, residual_n: Real, method: &'static str) -> Self {
        Self { status: Status::Converged, iterations, residual_n, method }
    }
}
