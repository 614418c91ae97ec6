//! Reading the inputs of a command: a case (warnings on stderr) and a
//! layouts file, each unreadable (exit 3) apart from invalid (exit 2).

use super::output::{Fail, note, quiet};
use anyhow::Result;
use chordplan::case::{self, Case, LoadError, limits};
use std::path::Path;

/// Loads a case: unreadable (3) apart from invalid (2); warnings on stderr.
pub fn load(path: &Path) -> Result<Case> {
    match case::load_with_warnings(path) {
        Ok((c, warnings)) => {
            if !quiet() {
                for w in case::warning_lines(path, &warnings) {
                    note(&w);
                }
            }
            Ok(c)
        }
        Err(LoadError::Unreadable(e)) => Err(Fail::Input(e.to_string()).into()),
        Err(LoadError::Invalid(e)) => Err(Fail::Invalid("case", e.to_string()).into()),
    }
}

/// Loads a case and resolves its leaflet discretisation
/// (`mechanics::accuracy::resolve`): a converged case on the mesh that meets
/// its accuracy target. A target that cannot be met within the case limits
/// is a negative result (exit 1) naming the estimate reached.
pub fn load_resolved(path: &Path) -> Result<Case> {
    let c = load(path)?;
    resolve(c)
}

/// Resolves the leaflet discretisation of a loaded case ([`load_resolved`]).
pub fn resolve(c: Case) -> Result<Case> {
    match chordplan::mechanics::accuracy::resolve(&c) {
        Ok(r) => Ok(r),
        Err(s) => Err(anyhow::anyhow!("{}: {}", c.source.display(), s.message)),
    }
}

/// Reads a layouts file of `compare`: unreadable (3) apart from invalid (2).
pub fn load_layouts(path: &Path, c: &Case) -> Result<Vec<chordplan::planner::compare::NamedLayout>> {
    let text = match limits::read_input(path, "layouts file", limits::MAX_LAYOUTS_BYTES) {
        Ok(t) => t,
        Err(e) if e.is_io() => return Err(Fail::Input(e.to_string()).into()),
        Err(e) => return Err(Fail::Invalid("layouts file", e.to_string()).into()),
    };
    case::scan_toml(&text, path).map_err(|e| Fail::Invalid("layouts file", e.to_string()))?;
    let l = chordplan::planner::compare::parse_layouts(&text, path, c)
        .map_err(|e| Fail::Invalid("layouts file", e.to_string()))?;
    if l.len() > limits::MAX_COMPARE_LAYOUTS {
        return Err(Fail::Invalid(
            "layouts file",
            format!(
                "{}: {} layouts: the limit is {} (docs/limits.md)",
                path.display(),
                l.len(),
                limits::MAX_COMPARE_LAYOUTS
            ),
        )
        .into());
    }
    if let Some((i, x)) = l.iter().enumerate().find(|(_, x)| x.layout.neos.len() > limits::MAX_NEOCHORDAE) {
        return Err(Fail::Invalid(
            "layouts file",
            format!(
                "{}: layout[{i}] ({}): {} neochordae: the limit is {} (docs/limits.md)",
                path.display(),
                x.name,
                x.layout.neos.len(),
                limits::MAX_NEOCHORDAE
            ),
        )
        .into());
    }
    Ok(l)
}
