//! The text of a case built from an echo report: format 1, every number
//! with a comment saying where it came from (measured, a published default,
//! or derived from the two), and a `[plan]` to edit.

use super::{LINKS, PlannedChorda, Resolved, closure::ClosureFrom};
use crate::Real;
use crate::case::Side;
use std::fmt::Write;

fn pm_name(side: Side) -> &'static str {
    match side {
        Side::AL => "PMA",
        Side::PL => "PMP",
    }
}

fn dist(a: [Real; 2], b: [Real; 2]) -> Real {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Arc length of each node from the free edge, mm.
fn from_edge(nodes: &[[Real; 2]]) -> Vec<Real> {
    let mut d = vec![0.0; nodes.len()];
    for k in (0..nodes.len().saturating_sub(1)).rev() {
        d[k] = d[k + 1] + dist(nodes[k], nodes[k + 1]);
    }
    d
}

/// The surgeon's name of node `k` of a leaflet: `PL:edge` or
/// `PL:edge-3.9mm` (one decimal; nodes lie at least a millimetre apart,
/// so the name maps back to the same node).
pub fn edge_name(side: Side, nodes: &[[Real; 2]], k: usize) -> String {
    let d = from_edge(nodes)[k];
    if k + 1 == nodes.len() { format!("{}:edge", side.as_str()) } else { format!("{}:edge-{d:.1}mm", side.as_str()) }
}

/// A TOML string (the name is checked to have no quotes or backslashes).
fn quoted(s: &str) -> String {
    format!("\"{s}\"")
}

/// Writes the case text of a resolved report.
pub(crate) fn case_text(r: &Resolved) -> String {
    let mut s = String::new();
    let c = &r.closure;
    let e = &r.report;
    let _ = writeln!(s, "# Built by `chordplan new` from an echo report: every number says where it came from.");
    if let Some(cmd) = &e.command {
        let _ = writeln!(s, "# Command: {}", cmd.replace('\n', " "));
    }
    let _ = writeln!(
        s,
        "# Geometry: the valve closed at peak systole (chordae at rest length in it), one long-axis slice;"
    );
    let _ = writeln!(s, "# x across the annulus (AL hinge at -D/2, PL hinge at +D/2), y toward the atrium, mm.");
    let _ = writeln!(s, "format = 1");
    let _ = writeln!(s, "name = {}", quoted(&e.name));
    let how = match c.from {
        ClosureFrom::Angles(a, p) => format!("leaflet angles {a} and {p} degrees (measured)"),
        ClosureFrom::Tenting => format!("tenting height {} mm (measured)", c.tenting_mm),
        ClosureFrom::Default => format!(
            "tenting height {:.2} mm chosen so that each leaflet has a {:.1} mm coaptation zone",
            c.tenting_mm, c.zone_mm[0]
        ),
    };
    let ruptured: Vec<&str> = r.chordae.iter().filter(|ch| ch.ruptured).map(|ch| ch.name.as_str()).collect();
    let elongated: Vec<String> =
        r.chordae.iter().filter_map(|ch| ch.elongated_mm.map(|mm| format!("{} by {mm} mm", ch.name))).collect();
    let state = match (ruptured.is_empty(), elongated.is_empty()) {
        (true, true) => "Every chorda intact.".to_string(),
        _ => format!(
            "{}{}",
            if ruptured.is_empty() { String::new() } else { format!("Ruptured: {}. ", ruptured.join(", ")) },
            if elongated.is_empty() { String::new() } else { format!("Elongated: {}.", elongated.join(", ")) }
        ),
    };
    let _ = writeln!(
        s,
        "description = \"\"\"\nFrom an echo report: annulus {:.1} mm antero-posterior, AL {:.1} mm, PL {:.1} mm,\n{how}.\nThe leaflets meet {:.2} mm below the annular plane and lie against each other\nover {:.2} mm (AL) and {:.2} mm (PL). {state}\n\"\"\"",
        r.annulus.value, r.lengths[0].value, r.lengths[1].value, c.tenting_mm, c.zone_mm[0], c.zone_mm[1]
    );
    let _ = writeln!(s);
    let _ = writeln!(s, "[slice]");
    let _ = writeln!(s, "width_mm = 5.0                 # the case format's default strip of valve");
    let _ = writeln!(s, "period_s = 0.91                # cardiac period of the seed paper's Fig. 3");
    let _ = writeln!(s);
    let _ = writeln!(s, "# Annulus AP diameter D = {:.2} mm: {}", r.annulus.value, r.annulus.source);
    let _ = writeln!(s, "# Contact gap {:.2} mm = mean leaflet thickness.", c.gap_mm);
    let _ = writeln!(s);
    let _ = writeln!(s, "[leaflet]");
    let _ = writeln!(s, "# The builder places each leaflet as the paper's link chain: straight links with a corner at");
    let _ = writeln!(s, "# the coaptation point, the closure computed on the chain. The converged rods (the default");
    let _ = writeln!(s, "# model, docs/iga.md) fit a smooth curve through these nodes, which rounds that corner and");
    let _ = writeln!(s, "# closes less, so this case keeps the chain; delete the line to solve it on the rods.");
    let _ = writeln!(s, "model = \"links\"");
    for side in Side::BOTH {
        let i = side as usize;
        let nodes = &r.nodes[i];
        let nb = r.body_links[i];
        let d = from_edge(nodes);
        let _ = writeln!(s);
        let _ = writeln!(s, "[leaflet.{}]", side.as_str());
        let _ = writeln!(s, "# Length {:.2} mm hinge to free edge: {}", r.lengths[i].value, r.lengths[i].source);
        let _ = writeln!(
            s,
            "# {} + 1 nodes, used as given: a straight body of {nb} links ({:.2} mm) to the coaptation point, then",
            LINKS[i], c.body_mm[i]
        );
        let _ = writeln!(
            s,
            "# a coaptation zone of {} links ({:.2} mm) toward the ventricle, facing the other leaflet's zone.",
            LINKS[i] - nb,
            c.zone_mm[i]
        );
        let _ = writeln!(s, "points_mm = [");
        for (k, p) in nodes.iter().enumerate() {
            let role = if k == 0 {
                format!("hinge: x = {}D/2 on the annular plane", if side == Side::AL { "-" } else { "+" })
            } else if k == nb {
                format!("coaptation point, {:.2} mm below the annular plane", c.tenting_mm)
            } else if k + 1 == nodes.len() {
                "free edge".to_string()
            } else if k < nb {
                "body".to_string()
            } else {
                "coaptation zone".to_string()
            };
            let _ = writeln!(
                s,
                "  [{:8.3}, {:8.3}],  # {}:{k} ({:.2} mm from the free edge) {role}",
                p[0],
                p[1],
                side.as_str(),
                d[k]
            );
        }
        let _ = writeln!(s, "]");
        let _ = writeln!(s, "links = {}                     # the format's default for {}", LINKS[i], side.as_str());
        let _ = writeln!(s, "thickness_mm = {:.3}            # {}", r.thickness[i].value, r.thickness[i].source);
        let _ = writeln!(s, "modulus_mpa = {:.3}             # {}", r.modulus.value, r.modulus.source);
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "[papillary]");
    for (i, side) in Side::BOTH.into_iter().enumerate() {
        let (p, why) = &r.papillary[i];
        let _ = writeln!(s, "{} = [{:.3}, {:.3}]   # {why}", pm_name(side), p[0], p[1]);
    }
    for ch in &r.chordae {
        chorda(&mut s, r, ch);
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "[pressure]");
    let _ = writeln!(s, "peak_mmhg = {:.1}               # {}", r.peak.value, r.peak.source);
    plan(&mut s, r);
    s
}

fn chorda(s: &mut String, r: &Resolved, ch: &PlannedChorda) {
    let i = ch.side as usize;
    let nodes = &r.nodes[i];
    let pm = r.papillary[i].0;
    let pmn = pm_name(ch.side);
    let _ = writeln!(s);
    let _ = writeln!(s, "[[chorda]]");
    let _ = writeln!(s, "name = {}", quoted(&ch.name));
    let place = match ch.kind {
        "marginal" => "on the coaptation zone and free edge",
        "strut" => "on the middle of the body",
        _ => "on the half of the body next to the annulus",
    };
    let _ = writeln!(s, "kind = \"{}\"                # {place}", ch.kind);
    let name = |k: usize| format!("{}:{k}", ch.side.as_str());
    let lengths: Vec<Real> = if ch.nodes.len() == 1 {
        let k = ch.nodes[0];
        let _ =
            writeln!(s, "segments = [[\"{pmn}\", \"{}\"]]  # {} is {}", name(k), name(k), edge_name(ch.side, nodes, k));
        vec![dist(pm, nodes[k])]
    } else {
        // Branch point a quarter of the way from the attachment nodes'
        // centroid to the papillary tip (the reference valve's shape).
        let n = ch.nodes.len() as Real;
        let cx = ch.nodes.iter().map(|&k| nodes[k][0]).sum::<Real>() / n;
        let cy = ch.nodes.iter().map(|&k| nodes[k][1]).sum::<Real>() / n;
        let b = [cx + 0.25 * (pm[0] - cx), cy + 0.25 * (pm[1] - cy)];
        let _ = writeln!(
            s,
            "inner_mm = {{ b = [{:.3}, {:.3}] }}   # branch point a quarter of the way from its leaflet nodes to {pmn}",
            b[0], b[1]
        );
        let segs: Vec<String> = ch.nodes.iter().map(|&k| format!("[\"b\", \"{}\"]", name(k))).collect();
        let named: Vec<String> =
            ch.nodes.iter().map(|&k| format!("{} is {}", name(k), edge_name(ch.side, nodes, k))).collect();
        let _ = writeln!(s, "segments = [[\"{pmn}\", \"b\"], {}]  # {}", segs.join(", "), named.join(", "));
        std::iter::once(dist(pm, b)).chain(ch.nodes.iter().map(|&k| dist(b, nodes[k]))).collect()
    };
    let _ = writeln!(s, "cross_section_mm2 = {:.2}       # {}", ch.cross_section.value, ch.cross_section.source);
    if r.tissue == crate::tissue::TissueState::Disease {
        let _ = writeln!(s, "tissue = \"disease\"             # measured (--tissue): Table 2's disease row");
    }
    if ch.ruptured {
        let _ = writeln!(s, "state = \"ruptured\"             # measured (--ruptured)");
    }
    if let Some(mm) = ch.elongated_mm {
        // The first segment (the trunk of a branched chorda) carries it.
        let rest: Vec<String> =
            lengths.iter().enumerate().map(|(k, l)| format!("{:.3}", if k == 0 { l + mm } else { *l })).collect();
        let _ = writeln!(
            s,
            "rest_mm = [{}]   # measured (--elongated): {mm} mm longer than in the closed geometry ({:.3} mm)",
            rest.join(", "),
            lengths[0]
        );
    }
}

fn plan(s: &mut String, r: &Resolved) {
    let affected: Vec<Side> = Side::BOTH
        .into_iter()
        .filter(|&side| r.chordae.iter().any(|c| c.side == side && (c.ruptured || c.elongated_mm.is_some())))
        .collect();
    let sides = if affected.is_empty() { Side::BOTH.to_vec() } else { affected };
    let mut attach = Vec::new();
    for side in &sides {
        let i = *side as usize;
        let nodes = &r.nodes[i];
        for k in r.body_links[i]..nodes.len() {
            attach.push(edge_name(*side, nodes, k));
        }
    }
    let attach: Vec<String> = attach.iter().map(|a| quoted(a)).collect();
    let _ = writeln!(s);
    let _ = writeln!(s, "# The planning problem: edit freely. Attachment points name a distance from the free");
    let _ = writeln!(s, "# edge along the leaflet (`PL:edge-4mm` = the node nearest 4 mm from the edge; `check`");
    let _ = writeln!(s, "# lists the nodes and the mapping); AL:k / PL:k name node k directly.");
    let _ = writeln!(s, "[plan]");
    let _ = writeln!(s, "max_neochordae = 2             # up to two neochordae per plan");
    let _ = writeln!(
        s,
        "attach = [{}]   # the coaptation zone of {}",
        attach.join(", "),
        if sides.len() == 2 { "both leaflets" } else { "the diseased leaflet" }
    );
    let _ = writeln!(s, "anchor = [\"PMA\", \"PMP\"]       # either papillary muscle");
    let _ = writeln!(s, "length_mm = [8.0, 35.0]        # the format's default surgical range");
    let _ =
        writeln!(s, "suture = {{ diameter_mm = 0.3, modulus_mpa = 100.0 }}   # one CV-5 ePTFE strand, E = 100 N/mm^2");
    let _ = writeln!(s, "safety_factor = 2.0            # keep every chorda at half its Table 2 critical force");
    let _ = writeln!(s, "tissue_limits = \"as-case\"      # each chorda's own Table 2 row");
    let _ = writeln!(
        s,
        "coaptation_min_mm = 4.0        # surgical target: coaptation 4-10 mm after repair (Woo lab chapter)"
    );
    let _ =
        writeln!(s, "prolapse_max_mm = 2.0          # echo prolapse: a leaflet 2 mm or more beyond the annular plane");
    let _ = writeln!(s, "objective = \"peak\"             # rank by the peak chordal force");
    let _ = writeln!(s, "top = 10                       # plans to report");
}
