//! Readable tables for the terminal.

use crate::mechanics::SolveReport;
use crate::mechanics::results::{Frame, Summary};
use std::fmt::Write;

/// The per-chorda table of one frame, with a header line.
pub fn simulate_table(case: &str, mode: &str, rep: &SolveReport, frame: &Frame, summary: &Summary) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "case {case}: {mode} solve {} in {} iterations ({}), residual {:.2e} N, dp {:.1} mmHg",
        rep.status.as_str(),
        rep.iterations,
        rep.method,
        rep.residual_n,
        frame.dp_mmhg
    );
    let _ = writeln!(
        s,
        "{:<16} {:<9} {:>10} {:>12} {:>12}  state",
        "chorda", "kind", "force [N]", "critical [N]", "utilisation"
    );
    for c in &frame.chordae {
        let state = if c.ruptured {
            "ruptured"
        } else if c.utilisation >= 1.0 {
            "OVER CRITICAL"
        } else if c.force_n <= 1e-9 {
            "slack"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "{:<16} {:<9} {:>10.4} {:>12.4} {:>12.4}  {}",
            c.name,
            c.kind.as_str(),
            c.force_n,
            c.critical_n,
            c.utilisation,
            state
        );
    }
    let _ = writeln!(
        s,
        "peak {:.4} N in {}, max utilisation {:.4}, cv {:.4}, coaptation {:.2} mm, prolapse {:.2} mm",
        summary.peak_force_n,
        summary.peak_chorda,
        summary.max_utilisation,
        summary.cv,
        summary.coaptation_mm,
        summary.prolapse_mm
    );
    s
}
