//! Analyses of measured data, apart from the simulation: what the paper
//! derives from the echo images before any mechanics is solved.
//!
//! - [`motion`]: section 2 of the paper on digitised frames: displacement
//!   curves d_n(t), tracks relative to the leaflet's base, and their fit
//!   y = b exp(a x).

pub mod motion;

pub use motion::{ExpFit, MotionAnalysis, NodeMotion, analyse, fit_exponential};
