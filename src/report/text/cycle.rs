//! The summary `chordplan simulate --cycle` prints: the run, its ruptures,
//! the peak and the energy, from the cycle's JSON document.

use super::number::num;
use crate::case::Case;
use crate::report::json;
use std::fmt::Write;

/// The readable summary of one simulated cycle of `c`: a header line (mode,
/// status, steps, iterations), one line per rupture event, then the peak
/// and the energy when the document has a summary.
pub fn cycle_text(c: &Case, doc: &json::CycleJson) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "case {}: {} cycle {} ({} steps of {:.3} ms, {} Newton iterations)",
        c.name,
        doc.mode,
        doc.status,
        (c.slice.period_s / doc.dt_s).round(),
        doc.dt_s * 1e3,
        doc.iterations
    );
    for e in &doc.events {
        let _ = writeln!(
            s,
            "  t = {:.3} s: {} ruptured at {:.4} N (critical {:.4} N)",
            e.t_s, e.chorda, e.force_n, e.critical_n
        );
    }
    if let Some(m) = &doc.summary {
        let _ = writeln!(
            s,
            "peak {:.4} N in {} at t = {:.3} s, max utilisation {}, cv {}, coaptation {:.2} mm, prolapse {:.2} mm",
            m.peak_force_n,
            m.peak_chorda,
            m.peak_t_s,
            num(m.max_utilisation, 4),
            num(m.cv, 4),
            m.coaptation_mm,
            m.prolapse_mm
        );
        let work = m.work_pressure_mj.map(|w| format!("pressure work {w:.4} mJ, ")).unwrap_or_default();
        let _ =
            writeln!(s, "energy: {work}dissipated in the chordae {:.4} mJ, {} rupture(s)", m.dissipated_mj, m.ruptures);
    }
    s
}
