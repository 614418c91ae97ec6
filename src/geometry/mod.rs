//! Geometry of the slice: leaflet chains from digitised points (B-spline
//! fitting and equal arc-length resampling, thesis section 7).
//!
//! - [`bspline`]: the least-squares B-spline fit of digitised points;
//! - [`leaflet`]: a leaflet's stations at equal arc length on its fit, its
//!   isogeometric reference curve, turning angles;
//! - [`track`]: periodic tracks of prescribed points over a cycle.

pub mod bspline;
pub mod leaflet;
pub mod track;

pub use bspline::BSpline;
pub use leaflet::{leaflet_nodes, resample_leaflet};
