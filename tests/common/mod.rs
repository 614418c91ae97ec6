//! Helpers shared by the integration tests.
#![allow(dead_code)]

use chordplan::case::{self, Case};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Path of the built binary.
pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_chordplan"))
}

/// Runs the binary with `args`.
pub fn run(args: &[&str]) -> Output {
    Command::new(bin()).args(args).output().expect("run chordplan")
}

/// A fresh scratch folder under the target dir.
pub fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Parses case text (panics with the error on an invalid case).
pub fn case_from(text: &str) -> Case {
    case::parse(text, Path::new("test.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// The two leaflets and tips of a small valve, for building test cases.
pub const VALVE: &str = r#"
format = 1
name = "test"
[leaflet.AL]
points_mm = [[-14.0, 0.0], [-4.0, -4.0], [3.0, -9.0]]
[leaflet.PL]
points_mm = [[15.0, 0.0], [9.0, -5.0], [5.0, -9.0]]
[papillary]
PMA = [-3.0, -27.0]
PMP = [7.0, -27.0]
"#;

/// The problems folder.
pub fn problems() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("problems")
}

/// Case text `text` on the paper's link chain (`leaflet.model = "links"`),
/// unless it names a leaflet model already: what the paper's scenarios and
/// the tests written against the link chain's numbers use (the default is
/// the converged rods, docs/iga.md).
pub fn links_text(text: &str) -> String {
    if text.contains("\nmodel = \"iga\"") || text.contains("\nmodel = \"links\"") {
        return text.to_string();
    }
    if let Some(i) = text.find("\n[leaflet]\n") {
        let at = i + "\n[leaflet]\n".len();
        return format!("{}model = \"links\"\n{}", &text[..at], &text[at..]);
    }
    match text.find("[leaflet.AL]") {
        Some(i) => format!("{}[leaflet]\nmodel = \"links\"\n\n{}", &text[..i], &text[i..]),
        None => text.to_string(),
    }
}

/// A copy of the case file `src` on the link chain ([`links_text`]) in
/// `dir`, under the same file name; returns its path.
pub fn links_copy(src: &Path, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(src).unwrap();
    let out = dir.join(src.file_name().unwrap());
    std::fs::write(&out, links_text(&text)).unwrap();
    out
}
