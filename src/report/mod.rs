//! Output: the JSON of case-format.md, readable tables, pictures, the guard
//! that no non-finite number is written, and files written whole or not at
//! all.
//!
//! Files:
//! - `json/`: the JSON documents, one file per command (`check.rs`,
//!   `simulate.rs`, `cycle.rs`, `plan.rs`, `compare.rs`, `failure.rs`) over
//!   the shared pieces (`frame.rs`, `load_cases.rs`, `common.rs`); its
//!   `mod.rs` lists them.
//! - `svg/`: the SVG pictures: the valve (`valve.rs`, `fit.rs`), the line
//!   charts (`chart.rs`), the margin force bars (`bars.rs`), and what they
//!   are drawn with (`scale.rs` colours, `labels.rs`, `axis.rs`,
//!   `markup.rs`); its `mod.rs` lists them.
//! - `html.rs`: the one-page HTML report.
//! - `wiggers.rs`: the Wiggers diagram of the circulation.
//! - `circulation.rs`: the outputs of `chordplan circulation` (JSON, CSV,
//!   summary, the sweep).
//! - `table.rs`: readable tables for the terminal.
//! - `text/`: the other text the commands print (the check, cycle, motion
//!   and bench summaries, the orbit caption), one file each.
//! - `vtk.rs`: the solved slice as VTK polydata.
//! - `finite.rs`: the guard that no non-finite number is written.
//! - `output.rs`: output files and folders, written whole or not at all.

pub mod circulation;
pub mod finite;
pub mod html;
pub mod json;
pub mod output;
pub mod svg;
pub mod table;
pub mod text;
pub mod vtk;
pub mod wiggers;

pub use output::{check_output_dir, check_output_file, create_output_dir, is_stdout, write_output};
