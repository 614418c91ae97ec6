//! Rheology of chordae and sutures: the elastic laws used by static solves,
//! the five-element viscoelastic law, and the rupture data of the paper.
//!
//! - [`table1`]: Table 1 of the paper (strain-dependent five-element
//!   parameters, ovine chordae).
//! - [`table2`]: Table 2 (critical tensile modulus and elongation, human
//!   chordae), the critical force F* = E* (dL*/100) S, and which row's F*
//!   applies under a plan's `tissue_limits`.
//! - [`five_element`]: the five-element viscoelastic law and its time step.
//! - [`suture`]: the PTFE neochord (c = E S / l0).
//! - [`law`]: the segment law as the solvers see it.

pub mod five_element;
pub mod law;
pub mod suture;
pub mod table1;
pub mod table2;

pub use law::SegmentLaw;
pub use suture::{Suture, SutureError};
pub use table2::{CrossSectionClass, TissueLimits, TissueState, critical_force, critical_force_under, limit_state};
