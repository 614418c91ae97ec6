//! The text a command prints (or writes as CSV) that no other report file
//! renders: each function takes plain data (the case, a JSON document, a
//! result) and returns a `String`; the binary only writes it.
//!
//! - [`check`]: `check`'s summary of a valid case.
//! - [`cycle`]: `simulate --cycle`'s summary of one cycle.
//! - [`motion`]: `motion`'s per-node table and its two CSV tables.
//! - [`bench`](mod@bench): `bench`'s table of verdicts.
//! - [`orbit`]: the circulation orbit's one-line summary (the Wiggers
//!   diagram's caption).
//! - [`number`]: one table cell's number, or `-` when undefined.

pub mod bench;
pub mod check;
pub mod cycle;
pub mod motion;
pub mod number;
pub mod orbit;
