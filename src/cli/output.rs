//! The output plumbing every command shares: why a run stopped ([`Fail`])
//! and its exit code, `--quiet`, lines on stderr and text on stdout (a
//! closed pipe is not an error), the output checks done before any work
//! (`-` for stdout), and writing files, folders and JSON documents.

use anyhow::{Context, Result};
use chordplan::report;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Why a run stopped, with its exit code and heading.
#[derive(Debug, thiserror::Error)]
pub enum Fail {
    /// The command line asks for something impossible (exit 2).
    #[error("{0}")]
    Usage(String),
    /// An input file is invalid or over a limit (exit 2); `.0` names it
    /// ("case", "layouts file", …).
    #[error("{1}")]
    Invalid(&'static str, String),
    /// An input file cannot be read (exit 3).
    #[error("{0}")]
    Input(String),
    /// An output cannot be written (exit 4).
    #[error("{0}")]
    Output(String),
}

/// Exit code: a negative result.
pub const EXIT_NEGATIVE: u8 = 1;
/// Exit code: invalid input or command line.
pub const EXIT_INVALID: u8 = 2;
/// Exit code: an input file cannot be read.
pub const EXIT_INPUT: u8 = 3;
/// Exit code: an output cannot be written.
pub const EXIT_OUTPUT: u8 = 4;

/// `--quiet`.
pub static QUIET: AtomicBool = AtomicBool::new(false);

/// Whether `--quiet` was given.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A line on stderr; a closed stderr is not an error.
pub fn note(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// Text for stdout. A closed stdout (`| head`) ends the output quietly; any
/// other failure (a full disk) is an output error.
pub fn say(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Fail::Output(format!("stdout: {e}")).into()),
    }
}

/// One output of a command: a file (`-` is stdout) or a folder.
#[derive(Clone, Copy)]
pub enum Out<'a> {
    File(&'static str, &'a Path),
    Dir(&'static str, &'a Path),
}

/// The output checks done before any work: `-` only where a single file
/// goes, at most one output on stdout, no path twice, no input overwritten,
/// and every path writable. Returns whether stdout takes an output (then no
/// table is printed).
pub fn check_outputs(outs: &[Option<Out>], inputs: &[&Path]) -> Result<bool> {
    let outs: Vec<Out> = outs.iter().flatten().copied().collect();
    let mut on_stdout: Vec<&str> = Vec::new();
    for o in &outs {
        match *o {
            Out::File(flag, p) if report::is_stdout(p) => on_stdout.push(flag),
            Out::Dir(flag, p) if p.as_os_str() == "-" || report::is_stdout(p) => {
                return Err(Fail::Usage(format!(
                    "{flag} names a folder here (it gets several files): `-` (stdout) cannot take it"
                ))
                .into());
            }
            _ => {}
        }
    }
    if on_stdout.len() > 1 {
        return Err(Fail::Usage(format!(
            "{} both write to stdout: name a file for one of them",
            on_stdout.join(" and ")
        ))
        .into());
    }
    let canon = |p: &Path| std::fs::canonicalize(p).ok();
    let ins: Vec<PathBuf> = inputs.iter().filter_map(|p| canon(p)).collect();
    let mut seen: Vec<(PathBuf, &str, bool)> = Vec::new();
    for o in &outs {
        let (flag, p) = match *o {
            Out::File(f, p) | Out::Dir(f, p) => (f, p),
        };
        if report::is_stdout(p) {
            continue;
        }
        let key = canon(p).unwrap_or_else(|| p.to_path_buf());
        if ins.contains(&key) {
            return Err(Fail::Usage(format!(
                "{flag} {}: that is an input file; refusing to overwrite it",
                p.display()
            ))
            .into());
        }
        // Two folders may be the same (their files have different names);
        // a file may not be named twice, nor be one of the folders.
        let is_dir = matches!(o, Out::Dir(..));
        if let Some((_, other, _)) = seen.iter().find(|(k, _, d)| *k == key && !(*d && is_dir)) {
            return Err(Fail::Usage(format!("{other} and {flag} name the same path {}", p.display())).into());
        }
        seen.push((key, flag, is_dir));
        let r = match o {
            Out::File(..) => report::check_output_file(p),
            Out::Dir(..) => report::check_output_dir(p),
        };
        r.map_err(|e| Fail::Output(format!("{flag} {}: {e}", p.display())))?;
    }
    Ok(!on_stdout.is_empty())
}

/// Writes one output file; a closed stdout is not an error.
pub fn write_file(path: &Path, data: &[u8]) -> Result<()> {
    match report::write_output(path, data) {
        Ok(()) => Ok(()),
        Err(e) if report::is_stdout(path) && e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Fail::Output(format!("{}: {e}", path.display())).into()),
    }
}

/// Creates an output folder.
pub fn make_dir(dir: &Path) -> Result<()> {
    report::create_output_dir(dir).map_err(|e| Fail::Output(format!("{}: {e}", dir.display())).into())
}

/// Serialises a document (pretty JSON and a newline).
pub fn to_json(value: &impl serde::Serialize) -> Result<Vec<u8>> {
    let mut data = serde_json::to_vec_pretty(value).context("serialising JSON")?;
    data.push(b'\n');
    Ok(data)
}

/// Writes a document as pretty JSON to `path` (`-` is stdout).
pub fn emit(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    write_file(path, &to_json(value)?)
}

/// Whether a number appears in CSV text that is not finite (header aside).
pub fn csv_has_non_finite(text: &str) -> bool {
    text.lines().skip(1).flat_map(|l| l.split(',')).any(|t| t == "NaN" || t.ends_with("inf"))
}
