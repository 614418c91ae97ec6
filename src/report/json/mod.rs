//! JSON documents of case-format.md. Field names are a contract: extend,
//! never rename.
//!
//! Files, one per command's documents, over the pieces they share:
//! - `check.rs`: the `check` document ([`check_json`]) with the leaflet
//!   model and the discretisation estimate.
//! - `simulate.rs`: the `simulate` document ([`simulate_json`]) and its
//!   summary.
//! - `cycle.rs`: the `simulate --cycle` document ([`cycle_json`]), its
//!   summary and events, and the forces over time as CSV ([`cycle_csv`]).
//! - `plan.rs`: the `plan` document ([`plan_doc`]): settings, counts and
//!   ranked plans.
//! - `compare.rs`: the `compare` document ([`compare_json`]).
//! - `failure.rs`: what a run that could not compute its numbers writes:
//!   the stderr line, the failed `plan` document, the non-finite document.
//! - `frame.rs`: the results record of one solved state ([`frame_json`]),
//!   shared by `simulate` and the cycle.
//! - `load_cases.rs`: the numbers at each `[[load_case]]`, shared by `plan`
//!   and `compare`.
//! - `common.rs`: named points ([`Points`]) and the rule for undefined
//!   numbers ([`defined`], [`loaded_cv`]).

mod check;
mod common;
mod compare;
mod cycle;
mod failure;
mod frame;
mod load_cases;
mod plan;
mod simulate;

pub use check::{
    CheckChorda, CheckChordaError, CheckDiscretisation, CheckGroups, CheckJson, CheckLeaflet, CheckLeafletModel,
    CheckNodeName, CheckReliability, CheckSegment, check_json, discretisation_json, leaflet_model_json,
};
pub use common::{Points, defined, loaded_cv};
pub use compare::{CompareJson, CompareLayoutJson, compare_json};
pub use cycle::{CycleJson, CycleSummaryJson, EventJson, cycle_csv, cycle_json, cycle_summary};
pub use failure::{NonFiniteJson, PlanFailureJson, failure_line, plan_failure_json};
pub use frame::{ChordaJson, FrameJson, SegmentJson, frame_json};
pub use load_cases::{LoadCaseJson, load_cases_json};
pub use plan::{NeoJson, PlanDocJson, PlanJson, SettingsJson, plan_doc, plan_json, settings_json};
pub use simulate::{SimulateJson, SummaryJson, simulate_json, summary_json};
