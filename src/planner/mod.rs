//! The planner: which neochordae to sew, where, on which papillary muscle
//! and how long (model.md, "The planner").
//!
//! - [`layout`]: the discrete decisions (neochord attachment and anchor,
//!   native cuts) and their enumeration without duplicates.
//! - [`evaluate`]: the inner model, the mechanical solve at peak pressure,
//!   wrapped with objectives, limits and violations.
//! - [`optimise`]: the continuous lengths of one layout (argmin).
//! - [`robust`]: where to sew: robust lengths within the tie band, and the
//!   length windows.
//! - [`sqp`]: sequential quadratic steps (clarabel) on the sensitivities,
//!   for the lengths of several neochordae.
//! - [`rank`]: the chance-constrained, tie-aware ranking.
//! - [`ranked`]: what search, rank and robust share: one ranked plan and
//!   the force below which a neochord carries nothing.
//! - [`search`]: the whole plan: enumeration, optimisation, folding, risk,
//!   windows, ranking.
//! - [`compare`]: given layouts evaluated side by side.
//! - [`bench`](mod@bench): the regression record of optimum results.

pub mod bench;
pub mod compare;
pub mod evaluate;
pub mod layout;
pub mod optimise;
pub mod rank;
pub mod ranked;
pub mod robust;
pub mod search;
pub mod sqp;

pub use evaluate::{Evaluator, Metrics};
pub use layout::{Layout, NeoSpec};
pub use ranked::Ranked;
pub use search::{PlanResult, PlanSettings, plan};
