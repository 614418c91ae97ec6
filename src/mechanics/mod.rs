//! The simulator: one valve slice as a network of nodes, chordae and two
//! leaflets, its residual and analytic Jacobian, Newton, and the two
//! simulation modes (kinematic, mechanical) at one pressure or over a
//! cardiac cycle.
//!
//! The front door is [`Simulator`] (`simulator.rs`): it owns a valve's
//! network, workspace, state and base path; the planner, the Monte Carlo,
//! the report and the command line go through it. Inside, the data flow
//! reads down this list:
//!
//! - `mode.rs`: which points are unknown ([`Mode`]).
//! - `chorda.rs`: the chorda segments and records, a chorda's force, the
//!   cycle's viscoelastic step and fade.
//! - `leaflets/`: the leaflet models behind one trait
//!   ([`leaflets::Leaflets`]): `model.rs` the trait, `link_chain.rs` the
//!   paper's links, `iga/` the isogeometric rods; `mod.rs` builds one.
//! - `network.rs`: the [`Network`] of a case (nodes, topology, chordae, the
//!   leaflet model) and its one assembly.
//! - `assembly.rs`: the assembly by 2 x 2 blocks, the free-node numbering,
//!   derived nodes, the axial member.
//! - `kernels.rs`: element kernels (axial, bending, node-to-link contact).
//! - `curve_contact.rs`: closest points and penalty contact of two curves.
//! - `crossing.rs`: the geometric tests of leaflets passing through each
//!   other.
//! - `coaptation.rs`: the coaptation length of two polylines.
//! - `workspace.rs`: Newton's reusable scratch ([`Workspace`]).
//! - `lu.rs`: the banded in-place LU factorisation.
//! - `newton.rs`: Newton with a capped step and line search; pseudo-time.
//! - `flail.rs`: flail and crossing diagnostics of a state.
//! - `mechanical.rs`: the mechanical solves: from rest by load
//!   continuation, from a recorded base path, warm.
//! - `kinematic.rs`, `convex.rs`: the kinematic solve (section 4 of the
//!   paper) and its convex cross-check with clarabel.
//! - `sensitivity.rs`: the equilibrium's sensitivities to rest lengths.
//! - `results.rs`: numbers read off a state (forces, frames, the summary).
//! - `status.rs`: the status every solve reports.
//! - `cycle.rs`: one cardiac cycle with viscoelastic chordae and ruptures.
//! - `discretisation.rs`: the discretisation error of a case's leaflets.
//! - `accuracy.rs`: the converged default: the mesh that meets a case's
//!   accuracy target, and the estimate every answer carries.
//! - `simulate.rs`: one static simulation as the command line runs it.
//! - `simulator.rs`: the front door.

pub mod accuracy;
pub mod assembly;
pub mod chorda;
pub mod coaptation;
pub mod convex;
pub mod crossing;
pub mod curve_contact;
pub mod cycle;
pub mod discretisation;
pub mod flail;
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
pub mod simulator;
pub mod status;
pub mod workspace;

pub use network::{Mode, Network, Workspace};
pub use simulator::{Perturbation, Repair, RepairNeochord, Simulator};
pub use status::{SolveReport, Status};
