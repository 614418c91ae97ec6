//! Errors of the case layer: every one names the file, the field path and,
//! where the TOML text has it, the line.

use std::fmt;
use std::path::PathBuf;

/// One problem with a case file (or a file it names).
#[derive(Clone, Debug, PartialEq)]
pub struct Issue {
    /// The field path, e.g. `chorda[3].segments[1]`.
    pub path: String,
    /// 1-based line in the file, where known.
    pub line: Option<usize>,
    /// What is wrong, with the allowed range where there is one.
    pub message: String,
}

/// An invalid case file: one or more issues in one file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct CaseError {
    /// The file as the user named it.
    pub file: PathBuf,
    /// Every problem found, in file order where possible.
    pub issues: Vec<Issue>,
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, i) in self.issues.iter().enumerate() {
            if k > 0 {
                writeln!(f)?;
            }
            match i.line {
                Some(l) => write!(f, "{}:{}: {}: {}", self.file.display(), l, i.path, i.message)?,
                None => write!(f, "{}: {}: {}", self.file.display(), i.path, i.message)?,
            }
        }
        Ok(())
    }
}

impl CaseError {
    /// An error with a single issue.
    pub fn single(
        file: impl Into<PathBuf>,
        path: impl Into<String>,
        line: Option<usize>,
        message: impl Into<String>,
    ) -> Self {
        Self { file: file.into(), issues: vec![Issue { path: path.into(), line, message: message.into() }] }
    }
}

/// Why an input file could not be read (not its content: see
/// [`CaseError`]).
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The operating system refused (missing, no permission, …).
    #[error("{}: cannot read the {what}: {error}", .path.display())]
    Io {
        /// The file as named.
        path: std::path::PathBuf,
        /// What the file is (case file, layouts file, frames file).
        what: &'static str,
        /// The error.
        error: std::io::Error,
    },
    /// A folder, a device or a socket where a file was expected.
    #[error("{}: cannot read the {what}: {kind}, not a file", .path.display())]
    NotAFile {
        /// The file as named.
        path: std::path::PathBuf,
        /// What the file is.
        what: &'static str,
        /// What it is instead.
        kind: &'static str,
    },
    /// Larger than the limit (a content problem: reported as invalid input).
    #[error("{}: the {what} is larger than the limit of {limit} bytes ({})", .path.display(), human_bytes(*.limit))]
    TooLarge {
        /// The file as named.
        path: std::path::PathBuf,
        /// What the file is.
        what: &'static str,
        /// The limit, bytes.
        limit: u64,
    },
    /// Not UTF-8 text.
    #[error("{}: the {what} is not UTF-8 text (byte {at})", .path.display())]
    NotText {
        /// The file as named.
        path: std::path::PathBuf,
        /// What the file is.
        what: &'static str,
        /// Offset of the first invalid byte.
        at: usize,
    },
}

impl ReadError {
    /// Whether the file could not be read at all (exit 3), as opposed to a
    /// file that was read and is not acceptable (too large, not text: exit 2).
    pub fn is_io(&self) -> bool {
        matches!(self, ReadError::Io { .. } | ReadError::NotAFile { .. })
    }
}

fn human_bytes(b: u64) -> String {
    if b >= 1 << 20 { format!("{} MiB", b >> 20) } else { format!("{} KiB", b >> 10) }
}

/// Why a case could not be loaded: a file that cannot be read (exit 3 in
/// the CLI) is kept apart from one that is invalid (exit 2).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read (missing, no permission, a folder, …).
    #[error(transparent)]
    Unreadable(#[from] ReadError),
    /// The file was read and is invalid.
    #[error(transparent)]
    Invalid(#[from] CaseError),
}

/// Warnings printed one per line, in the format of errors.
pub fn warning_lines(file: &std::path::Path, warnings: &[Issue]) -> Vec<String> {
    warnings
        .iter()
        .map(|i| match i.line {
            Some(l) => format!("warning: {}:{}: {}: {}", file.display(), l, i.path, i.message),
            None => format!("warning: {}: {}: {}", file.display(), i.path, i.message),
        })
        .collect()
}
