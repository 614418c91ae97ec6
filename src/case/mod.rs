//! The case file (format 1, docs/case-format.md): serde schema,
//! validation with errors that name the file, the field and the line, and
//! the validated model the solvers read.

pub mod error;
pub mod frames;
mod inputs;
pub mod limits;
pub mod model;
pub mod node_name;
pub mod schema;
pub mod spans;
pub mod validate;

pub use error::{CaseError, Issue, LoadError, warning_lines};
pub use model::*;
pub use node_name::NodeName;
pub use schema::{ChordaKind, ChordaState, LeafletModelName, Objective, TissueLimits};
pub use validate::{load, load_with_warnings, parse, parse_with_warnings, scan_toml};
