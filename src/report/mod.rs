//! Output: the JSON of case-format.md, readable tables, pictures, the guard
//! that no non-finite number is written, and files written whole or not at
//! all.
//! [`text`]: the text the commands print that no other file renders.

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
