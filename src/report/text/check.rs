//! The summary `chordplan check` prints: the case as the simulator sees it
//! (leaflets, nodes, papillary tips, chordae).

use crate::case::Case;
use crate::report::table;
use std::fmt::Write;

/// The readable summary of a valid case: its leaflets (links, rest length),
/// the node table, the papillary tips and one line per chorda.
pub fn check_text(c: &Case) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{}: valid case `{}`", c.source.display(), c.name);
    for l in &c.leaflets {
        let rest: Vec<f64> = l.nodes.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let _ = writeln!(
            s,
            "  leaflet {}: {} links of {:.3} mm (from {} points), length {:.2} mm",
            l.side.as_str(),
            l.links,
            rest.iter().sum::<f64>() / rest.len() as f64,
            l.points_mm.len(),
            rest.iter().sum::<f64>()
        );
    }
    s.push_str(&table::node_table(c));
    let _ =
        writeln!(s, "  papillary tips: {}", c.papillary.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", "));
    let _ =
        writeln!(s, "  {:<16} {:<9} {:>6} {:>9} {:>12}  state", "chorda", "kind", "segs", "S [mm²]", "critical [N]");
    for ch in &c.chordae {
        let _ = writeln!(
            s,
            "  {:<16} {:<9} {:>6} {:>9.3} {:>12.4}  {}",
            ch.name,
            ch.kind.as_str(),
            ch.segments.len(),
            ch.cross_section_mm2,
            ch.critical_n,
            if ch.intact() { "intact" } else { "ruptured" }
        );
    }
    if c.plan.is_some() {
        let _ = writeln!(s, "  has a [plan] section");
    }
    s
}
