//! The report page: one self-contained HTML file (inline CSS and SVG, no
//! script, no font, no network) with the case, the ranked plans, the best
//! plans' pictures, the force along the leaflet margin before and after the
//! best plan (the seed paper's Fig. 13 style), and the best plan's forces
//! over one cardiac cycle.
//!
//! [`gather`] runs what the page shows (a solve per pictured plan, one
//! cycle) from a [`PlanResult`]; [`render`] writes the page from that data,
//! one small function per section, so that a section (e.g. the plan table,
//! [`plan_row`]) can grow columns without touching the others.

use super::svg;
use crate::Real;
use crate::case::{Case, Side};
use crate::mechanics::Mode;
use crate::mechanics::cycle::{self, CycleSettings};
use crate::mechanics::results::Frame;
use crate::mechanics::simulate;
use crate::planner::search::apply_layout;
use crate::planner::{PlanResult, Ranked};
use std::fmt::Write;

/// Plans pictured on the page (besides the valve without repair).
pub const PICTURED: usize = 3;

/// A pictured valve state.
#[derive(Clone, Debug)]
pub struct Picture {
    /// Caption (which plan).
    pub caption: String,
    /// The SVG document, or why there is none (a failed solve).
    pub svg: Result<String, String>,
}

/// Everything the page shows.
#[derive(Clone, Debug)]
pub struct ReportData {
    /// The case.
    pub case: Case,
    /// The planner's output.
    pub result: PlanResult,
    /// No repair first, then the best plans.
    pub pictures: Vec<Picture>,
    /// Force per attachment node of the leaflet margin, no repair vs best
    /// plan (SVG), or why not.
    pub margin: Result<String, String>,
    /// The best plan's chorda forces over one cycle (SVG), or why not.
    pub cycle: Result<String, String>,
    /// The warning that the leaflets' discretisation is coarser than the
    /// plans' margins ([`super::table::discretisation_warning`]), if any.
    pub caveat: Option<String>,
}

/// The static solve of `case` with `ranked`'s layout (None: no repair).
fn solve(case: &Case, ranked: Option<&Ranked>) -> (Case, simulate::Outcome) {
    let c = match ranked {
        Some(r) => apply_layout(case, &r.layout),
        None => case.clone(),
    };
    let o = simulate::static_solve(&c, Mode::Mechanical);
    (c, o)
}

/// Sum of chorda segment forces at each leaflet node, N: the load a node
/// of the margin takes (the seed paper's Fig. 13 plots it along the edge).
pub fn node_forces(frame: &Frame) -> Vec<(String, Real)> {
    let mut out: Vec<(String, Real)> = Vec::new();
    for s in &frame.segments {
        for end in [&s.from, &s.to] {
            if crate::case::node_name::parse(end).is_none() {
                continue;
            }
            match out.iter_mut().find(|(n, _)| n == end) {
                Some((_, f)) => *f += s.force_n,
                None => out.push((end.clone(), s.force_n)),
            }
        }
    }
    out
}

/// Orders node names AL first, then by index.
fn node_key(name: &str) -> (u8, usize) {
    match crate::case::node_name::parse(name) {
        Some((side, crate::case::NodeName::Index(k))) => (if side == Side::AL { 0 } else { 1 }, k),
        _ => (2, 0),
    }
}

/// Runs the solves the page needs.
pub fn gather(case: &Case, result: PlanResult) -> ReportData {
    let mut pictures = Vec::new();
    let (_, base) = solve(case, None);
    let pic = |o: &simulate::Outcome, title: &str| match o.frames.first() {
        Some(f) if o.report.status.is_converged() => Ok(svg::valve_svg(&o.net, f, title)),
        _ => Err(format!("{}: {}", o.report.status.as_str(), o.report.status.detail())),
    };
    pictures
        .push(Picture { caption: "Without repair".into(), svg: pic(&base, &format!("{}: without repair", case.name)) });
    let mut best: Option<(Case, simulate::Outcome)> = None;
    let mut best_feasible: Option<(Case, simulate::Outcome)> = None;
    for r in result.plans.iter().filter(|r| !r.layout.neos.is_empty() || !r.layout.cuts.is_empty()).take(PICTURED) {
        let (c, o) = solve(case, Some(r));
        let title = format!("plan {}: {}", r.rank, r.layout.describe(case));
        pictures
            .push(Picture { caption: format!("Plan {} ({})", r.rank, r.layout.describe(case)), svg: pic(&o, &title) });
        if best.is_none() && r.qualifies {
            best = Some((c.clone(), o.clone()));
        }
        if best_feasible.is_none() && r.metrics.feasible {
            best_feasible = Some((c, o));
        }
    }
    // Without a qualifying repair, the best feasible one is shown (the
    // plan table says it does not qualify).
    let best = best.or(best_feasible);

    let margin = match &best {
        None => Err("no qualifying plan with a neochord or cut to compare".to_string()),
        Some((_, o)) => match o.frames.first() {
            None => Err("the best plan's solve failed".to_string()),
            Some(after) => {
                let before = base.frames.first().map(node_forces).unwrap_or_default();
                let after = node_forces(after);
                let mut nodes: Vec<String> = before.iter().chain(&after).map(|(n, _)| n.clone()).collect();
                nodes.sort_by_key(|n| node_key(n));
                nodes.dedup();
                let get = |v: &[(String, Real)], n: &str| v.iter().find(|(m, _)| m == n).map(|x| x.1).unwrap_or(0.0);
                let series = vec![
                    (
                        if base.report.status.is_converged() {
                            "without repair".to_string()
                        } else {
                            format!("without repair ({}: no forces)", base.report.status.as_str())
                        },
                        nodes.iter().map(|n| get(&before, n)).collect(),
                    ),
                    ("best plan".to_string(), nodes.iter().map(|n| get(&after, n)).collect()),
                ];
                Ok(svg::margin_force_svg(&format!("{}: chordal force per leaflet node", case.name), &nodes, &series))
            }
        },
    };

    let cycle = match &best {
        None => Err("no qualifying plan to run over a cycle".to_string()),
        Some((c, _)) => match cycle::run(c, Mode::Mechanical, &CycleSettings { dt_s: 1e-3, every: 5 }) {
            Err(e) => Err(format!("the cycle could not run: {e}")),
            Ok(r) if !r.report.status.is_converged() => {
                Err(format!("the cycle failed: {}: {}", r.report.status.as_str(), r.report.status.detail()))
            }
            Ok(r) => {
                let t: Vec<Real> = r.steps.iter().map(|s| s.t_s).collect();
                let series: Vec<(String, Vec<Real>, Option<Real>)> = r
                    .net
                    .chordae
                    .iter()
                    .enumerate()
                    .map(|(k, ch)| {
                        (ch.name.clone(), r.steps.iter().map(|s| s.chorda_forces[k]).collect(), Some(ch.critical_n))
                    })
                    .collect();
                let events: Vec<(Real, String)> = r.events.iter().map(|e| (e.t_s, e.chorda.clone())).collect();
                Ok(svg::force_time_svg(&format!("{}: best plan over one cycle", case.name), &t, &series, &events))
            }
        },
    };
    let caveat = super::table::discretisation_warning(case, &crate::mechanics::discretisation::estimate(case));
    ReportData { case: case.clone(), result, pictures, margin, cycle, caveat }
}

/// Text made safe for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn num(v: Real, d: usize) -> String {
    if v.is_finite() { format!("{v:.d$}") } else { "&ndash;".into() }
}

const CSS: &str = "body{font-family:Helvetica,Arial,sans-serif;margin:24px auto;max-width:1180px;color:#222;line-height:1.4}\
h1{font-size:26px;margin-bottom:4px}h2{font-size:20px;margin-top:32px;border-bottom:1px solid #ccc;padding-bottom:4px}\
table{border-collapse:collapse;font-size:13px;margin:8px 0}th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}\
th{background:#f0f0f0}td.l,th.l{text-align:left}tr.infeasible td{color:#999}.muted{color:#666;font-size:13px}.caveat{background:#fff4e0;border-left:4px solid #e08a00;padding:6px 10px}\
figure{display:inline-block;margin:8px 12px 8px 0;vertical-align:top;max-width:570px}figcaption{font-size:13px;color:#444}\
figure svg{max-width:100%;height:auto;border:1px solid #ddd}.note{background:#fff8e1;border:1px solid #f0d58c;padding:6px 10px}";

/// The case: what was simulated.
pub fn section_summary(case: &Case) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "<section id=\"case\"><h2>Case</h2>");
    if !case.description.trim().is_empty() {
        let _ = writeln!(s, "<p class=\"muted\">{}</p>", esc(case.description.trim()).replace('\n', " "));
    }
    let _ = writeln!(
        s,
        "<table><tr><th class=\"l\">leaflet</th><th>length [mm]</th><th>links</th><th>thickness [mm]</th><th>modulus [MPa]</th></tr>"
    );
    for l in &case.leaflets {
        let len = l.distance_from_edge_mm().first().copied().unwrap_or(0.0);
        let _ = writeln!(
            s,
            "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            l.side.as_str(),
            num(len, 2),
            l.links,
            num(l.thickness_mm, 2),
            num(l.modulus_mpa, 2)
        );
    }
    let _ = writeln!(s, "</table>");
    let _ = writeln!(
        s,
        "<p>Peak transmitral pressure {} mmHg; papillary tips {}.</p>",
        num(case.pressure.peak_mmhg, 1),
        case.papillary
            .iter()
            .map(|p| format!("{} ({}, {}) mm", esc(&p.name), num(p.pos.x, 1), num(p.pos.y, 1)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        s,
        "<table><tr><th class=\"l\">chorda</th><th class=\"l\">kind</th><th>segments</th><th>S [mm²]</th><th>F* [N]</th><th class=\"l\">state</th></tr>"
    );
    for ch in &case.chordae {
        let _ = writeln!(
            s,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>",
            esc(&ch.name),
            ch.kind.as_str(),
            ch.segments.len(),
            num(ch.cross_section_mm2, 2),
            num(ch.critical_n, 3),
            if ch.intact() { "intact" } else { "ruptured" }
        );
    }
    let _ = writeln!(s, "</table></section>");
    s
}

/// The header row of the plan table.
pub fn plan_header() -> String {
    "<tr><th>rank</th><th>group</th><th class=\"l\">layout (anchor&gt;node@length mm)</th><th>peak [N]</th><th class=\"l\">where</th>\
     <th>max F/F*</th><th>cv</th><th>coaptation [mm]</th><th>prolapse [mm]</th><th>neochord F [N]</th><th>windows [mm]</th>\
     <th>P(success) [95% CI]</th><th class=\"l\">most at risk</th><th class=\"l\">qualifies</th></tr>"
        .to_string()
}

/// One row of the plan table: its tie group, numbers, the neochordae's own
/// forces, per-neochord windows, P(success) with its interval, the most
/// at-risk chorda and whether it qualifies (and why not).
pub fn plan_row(case: &Case, r: &Ranked) -> String {
    let m = &r.metrics;
    let w = if r.windows.is_empty() {
        "&ndash;".to_string()
    } else {
        let plan = case.plan.clone().unwrap_or_default();
        r.windows
            .iter()
            .map(|w| super::table::window_cell(&plan, *w, "&ndash;", "&ge;&nbsp;", "&le;&nbsp;"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let neo = if r.layout.neos.is_empty() {
        "&ndash;".to_string()
    } else {
        m.neo_forces_n.iter().map(|f| num(*f, 3)).collect::<Vec<_>>().join(" / ")
    };
    let (ps, risk) = match &r.risk {
        Some(k) => (
            format!("{} [{}, {}]", num(k.p_success, 3), num(k.p_success_ci95[0], 3), num(k.p_success_ci95[1], 3)),
            k.most_at_risk.as_ref().map(|a| esc(&super::table::at_risk_cell(a))).unwrap_or_default(),
        ),
        None => ("&ndash;".to_string(), "&ndash;".to_string()),
    };
    let verdict = if r.qualifies {
        "yes".to_string()
    } else if !m.feasible {
        format!("no: {}", esc(&m.violations.join("; ")))
    } else {
        "no: P(success) below min_success".to_string()
    };
    format!(
        "<tr class=\"plan{}\"><td>{}</td><td>{}</td><td class=\"l\">{}</td><td>{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td></tr>",
        if r.qualifies { "" } else { " infeasible" },
        r.rank,
        r.tie_group.map(|g| g.to_string()).unwrap_or_else(|| "&ndash;".into()),
        esc(&r.layout.describe(case)),
        num(m.summary.peak_force_n, 4),
        esc(&m.summary.peak_chorda),
        num(m.summary.max_utilisation, 4),
        num(m.summary.cv, 3),
        num(m.summary.coaptation_mm, 2),
        num(m.summary.prolapse_mm, 2),
        neo,
        w,
        ps,
        risk,
        verdict
    )
}

/// The ranked plans.
pub fn section_plans(case: &Case, res: &PlanResult) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "<section id=\"plans\"><h2>Ranked plans</h2>");
    let _ = writeln!(
        s,
        "<p class=\"muted\">{} layouts ({} folded away), {} mechanical solves in {:.2} s. {}</p>",
        res.layouts_evaluated,
        res.folded,
        res.solves,
        res.elapsed_s,
        esc(&crate::report::table::plan_settings_line(case))
    );
    let p = case.plan.clone().unwrap_or_default();
    let _ = writeln!(
        s,
        "<p class=\"muted\">Uncertainty: {}. A plan qualifies when it is feasible at its lengths{}; plans whose objective is within {} % of their group's best are ties (same group), ordered by fewer neochordae, fewer cuts, higher P(success), wider window. A length is where to sew: within the tie band, the one with the highest P(success); a window is the range of that neochord's length over which the plan stays feasible with the others fixed.</p>",
        esc(&crate::report::table::uncertainty_line(&case.uncertainty)),
        if p.min_success > 0.0 && case.uncertainty.samples > 0 {
            format!(" and P(success) &ge; {}", p.min_success)
        } else {
            String::new()
        },
        100.0 * p.tie_rel
    );
    if !res.plans.iter().any(|r| r.qualifies) {
        let best = res.plans.iter().filter_map(|r| r.risk.as_ref().map(|k| k.p_success)).fold(f64::NAN, f64::max);
        let _ = writeln!(
            s,
            "<p class=\"note\"><strong>No plan qualifies.</strong> {}</p>",
            if best.is_finite() { format!("The best P(success) is {}.", num(best, 3)) } else { String::new() }
        );
    }
    let _ = writeln!(s, "<table id=\"plan-table\">{}", plan_header());
    for r in &res.plans {
        let _ = writeln!(s, "{}", plan_row(case, r));
    }
    let _ = writeln!(s, "</table></section>");
    s
}

fn figure(caption: &str, svg: &Result<String, String>) -> String {
    match svg {
        Ok(svg) => format!("<figure>{svg}<figcaption>{}</figcaption></figure>", esc(caption)),
        Err(why) => format!("<p class=\"note\">{}: no picture ({})</p>", esc(caption), esc(why)),
    }
}

/// The valve without repair and with the best plans.
pub fn section_pictures(pictures: &[Picture]) -> String {
    let mut s = String::from("<section id=\"pictures\"><h2>The valve at peak systole</h2>\n");
    s.push_str("<p class=\"muted\">Chorda colour: utilisation F/F* on a log scale; neochordae black, named at both ends.</p>\n");
    for p in pictures {
        s.push_str(&figure(&p.caption, &p.svg));
        s.push('\n');
    }
    s.push_str("</section>\n");
    s
}

/// Force along the margin, before and after.
pub fn section_margin(margin: &Result<String, String>) -> String {
    format!(
        "<section id=\"margin\"><h2>Force along the leaflets, before and after</h2>\n<p class=\"muted\">Sum of the chordal forces at each leaflet node (native chordae and neochordae), without repair and with the best plan: a good repair spreads the load.</p>\n{}\n</section>\n",
        figure("Chordal force per leaflet node", margin)
    )
}

/// The best plan over one cycle.
pub fn section_cycle(cycle: &Result<String, String>) -> String {
    format!(
        "<section id=\"cycle\"><h2>Best plan over one cardiac cycle</h2>\n<p class=\"muted\">Five-element chordae, the case's pressure waveform and motion; F* marked, ruptures annotated.</p>\n{}\n</section>\n",
        figure("Chorda forces over one cycle", cycle)
    )
}

/// The whole page.
pub fn render(d: &ReportData) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">");
    let _ = writeln!(s, "<title>chordplan report: {}</title>", esc(&d.case.name));
    let _ = writeln!(s, "<style>{CSS}</style></head><body>");
    let _ = writeln!(s, "<h1>chordplan report: {}</h1>", esc(&d.case.name));
    let best = d.result.plans.first();
    let verdict = match best {
        Some(r) if r.qualifies => format!(
            "Best plan: {} (peak {} N in {}{}).",
            esc(&r.layout.describe(&d.case)),
            num(r.metrics.summary.peak_force_n, 3),
            esc(&r.metrics.summary.peak_chorda),
            r.risk.as_ref().map(|k| format!(", P(success) {}", num(k.p_success, 2))).unwrap_or_default()
        ),
        _ => "No plan qualifies under the case's limits.".to_string(),
    };
    let _ = writeln!(
        s,
        "<p><strong>{verdict}</strong> <span class=\"muted\">From {}.</span></p>",
        esc(&d.case.source.display().to_string())
    );
    if let Some(w) = &d.caveat {
        let w = w.trim_start_matches("warning: ");
        let mut c = w.chars();
        let w: String = c.next().map(|f| f.to_uppercase().chain(c).collect()).unwrap_or_default();
        let _ = writeln!(s, "<p class=\"caveat\"><strong>Caveat.</strong> {}</p>", esc(&w));
    }
    s.push_str(&section_summary(&d.case));
    s.push_str(&section_plans(&d.case, &d.result));
    s.push_str(&section_pictures(&d.pictures));
    s.push_str(&section_margin(&d.margin));
    s.push_str(&section_cycle(&d.cycle));
    let _ = writeln!(
        s,
        "<p class=\"muted\">chordplan {}: a 2D long-axis slice model; read forces against the limits, not as exact values.</p>",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(s, "</body></html>");
    s
}
