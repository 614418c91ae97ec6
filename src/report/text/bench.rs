//! The table `chordplan bench` prints: per case the best peak force found,
//! the expected optimum, their relative difference, the time and the
//! verdict.

use crate::planner::bench::BenchCase;
use std::fmt::Write;

/// The readable table of a bench run: a header, one line per case (`-`
/// where a number is missing, the failure's detail in parentheses), or a
/// line saying no case had an `[expected]` table.
pub fn bench_text(res: &[BenchCase]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<24} {:>10} {:>10} {:>9} {:>8}  verdict",
        "case", "best [N]", "expected", "rel diff", "time [s]"
    );
    for r in res {
        let _ = writeln!(
            s,
            "{:<24} {:>10} {:>10} {:>9} {:>8.2}  {}{}",
            r.case,
            r.best.map(|b| format!("{b:.4}")).unwrap_or_else(|| "-".into()),
            r.expected.map(|b| format!("{b:.4}")).unwrap_or_else(|| "none".into()),
            r.rel_diff.map(|d| format!("{:+.2}%", 100.0 * d)).unwrap_or_else(|| "-".into()),
            r.elapsed_s,
            serde_json::to_value(r.verdict).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default(),
            r.detail.as_ref().map(|d| format!(" ({d})")).unwrap_or_default()
        );
    }
    if res.is_empty() {
        let _ = writeln!(s, "no case with an [expected] table");
    }
    s
}
