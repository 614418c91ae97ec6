//! chordplan: plans neochordae for mitral valve repair.
//!
//! The modules follow the data flow of the program, each using only those
//! above it (the command line, `src/cli/`, is the binary's and sits on
//! top):
//!
//! ```text
//! iga   tissue   circulation        leaves: no other chordplan module
//! geometry                          the leaflet curves (iga)
//! case                              the case file, validated
//! echo   analysis                   a case from an echo report; echo frames
//! mechanics                         the simulator (Simulator, Leaflets)
//! montecarlo                        the risk over the inputs' scatter
//! planner                           layouts, lengths, ranking
//! report                            JSON, tables, text, SVG, VTK, HTML
//! ```
//!
//! - [`iga`]: NURBS geometry, isogeometric analysis and the Kirchhoff rod
//!   (no chordplan type below it).
//! - [`circulation`]: the lumped-parameter circulation behind the
//!   transmitral pressure dp(t) (its own input structs).
//! - [`tissue`]: the laws of chordae and sutures, Tables 1 and 2, F*.
//! - [`geometry`]: leaflet chains from digitised points (B-spline fit,
//!   equal arc-length stations), echo-frame tracks.
//! - [`case`]: the case file: schema, validation (errors naming the file,
//!   the field and the line) and the validated case the solvers read.
//! - [`echo`]: a case file written from the measurements of an echo report.
//! - [`analysis`]: the echo-frame analysis of section 2 of the paper.
//! - [`mechanics`]: the simulator behind one front door,
//!   [`mechanics::Simulator`]: the network of chordae, the leaflet models
//!   behind one seam ([`mechanics::leaflets::Leaflets`]: the link chain,
//!   the isogeometric rods), Newton, the static solves and the cycle.
//! - [`montecarlo`]: the valve's risk over the scatter of its inputs.
//! - [`planner`]: layouts of neochordae, their lengths, robustness and
//!   ranking.
//! - [`report`]: JSON, tables, text, SVG, VTK and the HTML page.
//!
//! Units inside the code are millimetre, newton and second (stress in
//! N/mm² = MPa, stiffness in N/mm).
//!
//! Equation numbers such as (4.6) refer to the seed paper, "A Mechanical Model
//! of Heart Valves with Chordae for in Silico Real-Time Computations and
//! Cardiac Surgery Planning".

// Index loops mirror the equations (sums over nodes, rows of Table 1).
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod analysis;
pub mod case;
pub mod circulation;
mod disjoint;
pub mod echo;
pub mod geometry;
pub mod iga;
pub mod mechanics;
pub mod montecarlo;
pub mod planner;
pub mod report;

pub mod tissue;

/// The one real type of the crate: 2D mechanics in double precision.
pub type Real = f64;

/// A point or vector of the slice plane, in mm (or N for forces).
pub type Vec2 = nalgebra::Vector2<Real>;

/// 1 mmHg in N/mm² (133.322 Pa).
pub const MMHG_TO_N_PER_MM2: Real = 133.322e-6;
