//! The simulator: network assembly, residual and Jacobian, Newton, the
//! convex cross-check with clarabel, and the two simulation modes.

pub mod assembly;
pub mod chorda;
pub mod coaptation;
pub mod convex;
pub mod crossing;
pub mod curve_contact;
pub mod cycle;
pub mod discretisation;
pub mod kernels;
pub mod kinematic;
pub mod leaflets;
pub mod lu;
pub mod mechanical;
pub mod mode;
pub mod network;
pub mod newton;
pub mod results;
pub mod sensitivity;
pub mod simulate;
pub mod status;
pub mod workspace;

pub use network::{Mode, Network, Workspace};
pub use status::{SolveReport, Status};
