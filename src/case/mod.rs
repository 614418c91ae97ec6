//! The case file (format 1, docs/case-format.md): serde schema,
//! validation with errors that name the file, the field and the line, and
//! the validated model the solvers read.
//!
//! The files, from the text to the model (each uses only files listed
//! before it, [`validate`] excepted, which uses them all):
//!
//! - [`spans`]: field paths and the line of each field in the TOML text;
//! - [`error`]: the errors (an issue with its field and line, an invalid
//!   case, an unreadable file);
//! - [`limits`]: bounded work (the generic scan of the document, the
//!   bounded read of an input file, the limits of every count);
//! - [`schema`]: the file as written (serde);
//! - [`model`]: the validated case (plain data);
//! - [`settings`]: the settings a user fills (`[plan]`, `[uncertainty]`)
//!   validate themselves;
//! - [`node_name`]: names of leaflet nodes and points (`AL:edge-4mm`);
//! - `inputs.rs`: a case converts into the circulation's input structs
//!   (the case uses [`crate::circulation`], never the other way round);
//! - [`frames`]: the echo frames file of `[motion]`;
//! - [`validate`]: from the file to the model (a folder, one file per
//!   section).

pub mod error;
pub mod frames;
mod inputs;
pub mod limits;
pub mod model;
pub mod node_name;
pub mod schema;
pub mod settings;
pub mod spans;
pub mod validate;

pub use error::{CaseError, Issue, LoadError, warning_lines};
pub use model::*;
pub use node_name::NodeName;
pub use schema::{ChordaKind, ChordaState, LeafletModelName, Objective, TissueLimits};
pub use validate::{load, load_with_warnings, parse, parse_with_warnings, scan_toml};
