//! The simulator: network assembly, residual and Jacobian, Newton, the
//! convex cross-check with clarabel, and the two simulation modes.

pub mod coaptation;
pub mod convex;
pub mod curve_contact;
pub mod cycle;
pub mod discretisation;
pub mod iga_leaflet;
pub mod kernels;
pub mod kinematic;
pub mod lu;
pub mod mechanical;
pub mod network;
pub mod newton;
pub mod results;
pub mod sensitivity;
pub mod simulate;
pub mod status;

pub use network::{Mode, Network, Workspace};
pub use status::{SolveReport, Status};
