//! The planner: which neochordae to sew, where, on which papillary muscle
//! and how long (model.md, "The planner").
//!
//! - [`layout`]: the discrete decisions (neochord attachment and anchor,
//!   native cuts) and their enumeration without duplicates.
//! - [`evaluate`]: the inner model, the mechanical solve at peak pressure,
//!   wrapped with objectives, limits and violations.
//! - [`optimise`]: the continuous lengths of one layout (argmin).
//! - [`search`]: the whole plan: enumeration, optimisation, windows, ranking.
//! - [`compare`]: given layouts evaluated side by side.
//! - [`bench`]: the regression record of optimum results.

pub mod bench;
pub mod compare;
pub mod evaluate;
pub mod layout;
pub mod optimise;
pub mod search;

pub use evaluate::{Evaluator, Metrics};
pub use layout::{Layout, NeoSpec};
pub use search::{PlanResult, PlanSettings, Ranked, plan};
