//! Geometry of the slice: leaflet chains from digitised points (B-spline
//! fitting and equal arc-length resampling, thesis section 7).

pub mod bspline;
pub mod leaflet;
pub mod track;

pub use bspline::BSpline;
pub use leaflet::{leaflet_nodes, resample_leaflet};
