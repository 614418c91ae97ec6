//! `bench`: the regression record of optimum results. Every case in a
//! folder with an `[expected]` table is planned (without the Monte Carlo,
//! which does not move the optimum); its best nominal feasible peak force
//! over all layouts is compared with the expected optimum: PASS within `rel_tol`,
//! IMPROVED below it, REGRESSED above it, FAILED when no feasible plan (or
//! no plan at all) comes out.

use super::search::{PlanSettings, plan};
use crate::Real;
use crate::case::{self, CaseError};
use std::path::{Path, PathBuf};

/// The verdict on one case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Verdict {
    /// Within `rel_tol` of the expected optimum.
    #[serde(rename = "PASS")]
    Pass,
    /// Better than expected by more than `rel_tol`.
    #[serde(rename = "IMPROVED")]
    Improved,
    /// Worse than expected by more than `rel_tol`.
    #[serde(rename = "REGRESSED")]
    Regressed,
    /// No feasible plan, or the plan failed.
    #[serde(rename = "FAILED")]
    Failed,
}

/// One case's line.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BenchCase {
    /// Case name.
    pub case: String,
    /// Best peak force found, N (null when none).
    pub best: Option<Real>,
    /// Expected optimum, N (null when no feasible plan is expected).
    pub expected: Option<Real>,
    /// (best - expected) / expected.
    pub rel_diff: Option<Real>,
    /// Tolerance used.
    pub rel_tol: Real,
    /// Wall time of the plan, s.
    pub elapsed_s: Real,
    /// The verdict.
    pub verdict: Verdict,
    /// Extension: why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
}

/// Judges a found optimum against the expected one.
pub fn verdict(best: Real, expected: Real, rel_tol: Real) -> Verdict {
    let d = (best - expected) / expected;
    if d > rel_tol {
        Verdict::Regressed
    } else if d < -rel_tol {
        Verdict::Improved
    } else {
        Verdict::Pass
    }
}

/// Whether a bench run fails (exit 1): some case REGRESSED or FAILED.
pub fn any_failing(res: &[BenchCase]) -> bool {
    res.iter().any(|r| matches!(r.verdict, Verdict::Regressed | Verdict::Failed))
}

/// The case files with an `[expected]` table in `dir`, sorted by name.
/// Invalid case files are errors (a regression record must not skip them).
pub fn cases_in(dir: &Path) -> Result<Vec<case::Case>, CaseError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| CaseError::single(dir, "(folder)", None, format!("cannot read the folder: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for f in files {
        let c = case::load(&f)?;
        if c.expected.is_some() {
            out.push(c);
        }
    }
    Ok(out)
}

/// Runs the bench over `cases`.
pub fn run(cases: &[case::Case], threads: Option<usize>) -> Vec<BenchCase> {
    let mut out = Vec::new();
    for c in cases {
        let Some(e) = &c.expected else { continue };
        let settings = PlanSettings { threads, ..PlanSettings::default() };
        // The record is of the optimiser's nominal optimum, which the Monte
        // Carlo does not change: it is skipped here.
        let mut nominal = c.clone();
        nominal.uncertainty.samples = 0;
        let t0 = std::time::Instant::now();
        let res = plan(&nominal, &settings);
        let elapsed = t0.elapsed().as_secs_f64();
        let failed = |detail: String| BenchCase {
            case: c.name.clone(),
            best: None,
            expected: e.best_peak_n,
            rel_diff: None,
            rel_tol: e.rel_tol,
            elapsed_s: elapsed,
            verdict: Verdict::Failed,
            detail: Some(detail),
        };
        let line = match res {
            Err(err) => failed(err.to_string()),
            Ok(r) => match (r.best_objective, e.best_peak_n) {
                (None, Some(_)) => failed("no feasible plan".into()),
                (None, None) => BenchCase {
                    verdict: Verdict::Pass,
                    detail: Some("no feasible plan, as expected".into()),
                    ..failed(String::new())
                },
                (Some(best), None) => BenchCase {
                    best: Some(best),
                    verdict: Verdict::Improved,
                    detail: Some("a feasible plan where none was expected: re-derive [expected]".into()),
                    ..failed(String::new())
                },
                (Some(best), Some(x)) => BenchCase {
                    rel_diff: Some((best - x) / x),
                    best: Some(best),
                    verdict: verdict(best, x, e.rel_tol),
                    detail: None,
                    ..failed(String::new())
                },
            },
        };
        out.push(line);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts() {
        assert_eq!(verdict(1.0, 1.0, 0.01), Verdict::Pass);
        assert_eq!(verdict(1.005, 1.0, 0.01), Verdict::Pass);
        assert_eq!(verdict(1.02, 1.0, 0.01), Verdict::Regressed);
        assert_eq!(verdict(0.98, 1.0, 0.01), Verdict::Improved);
    }
}
