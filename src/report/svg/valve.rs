//! The valve picture: the slice at a solved state with leaflets, chordae
//! coloured by utilisation, papillary tips, labels, scale bar, legend and
//! caption.

use super::axis::{nice_step, tick_label};
use super::fit::{Fit, VALVE_BOX, VALVE_H, VALVE_W, finite};
use super::labels::{label, overlaps, text_box};
use super::markup::{c, esc, q, short_title};
use super::scale::{AL_COLOUR, GREY, NEO, OVER, PL_COLOUR, U_MIN, U_STOPS, hex, u_pos, utilisation_colour};
use crate::case::ChordaKind;
use crate::mechanics::network::Network;
use crate::mechanics::results::Frame;
use crate::{Real, Vec2};
use std::fmt::Write;

/// A round length for the valve's scale bar, mm, near `mm`.
fn scale_bar_mm(mm: Real) -> Real {
    let s = nice_step(mm);
    if s.is_finite() && s > 0.0 { s } else { 10.0 }
}

/// The valve slice at the solved state of `frame`, as a standalone SVG
/// document of about 800 x 700 px, for a surgeon to read at a glance.
///
/// Drawn: the annulus (dashed, hinge to hinge: the first node of each
/// leaflet chain), both leaflets as thick polylines (AL blue, PL purple,
/// labelled at the free edge) with their nodes as dots, the papillary tips
/// as labelled circles, chordae inner (branch) nodes as squares, and every
/// chorda segment coloured by its chorda's utilisation u = F/F* on a
/// continuous green (0) - yellow (0.5) - red (1) scale; a chorda at u >= 1 is
/// drawn extra thick in dark red, ruptured chordae and cut segments grey
/// dashed. A legend, a scale bar of round length (mm), `title` and a
/// caption (time, dp in mmHg, peak force and its chorda, coaptation and
/// prolapse in mm) complete it. Hovering a segment shows its force in a
/// browser.
///
/// `frame` must come from `net` (points indexed by global node id, segments
/// and chordae in network order); missing or non-finite entries are skipped.
/// All points are fitted with a uniform scale, so the aspect ratio is true.
pub fn valve_svg(net: &Network, frame: &Frame, title: &str) -> String {
    valve_svg_with(net, frame, title, &ValveOptions::default())
}

/// Options of [`valve_svg_with`].
#[derive(Clone, Copy, Debug, Default)]
pub struct ValveOptions {
    /// Label every leaflet node (`AL:0` … `AL:10`, `PL:0` … `PL:8`).
    pub node_labels: bool,
}

/// [`valve_svg`] with options: node labels.
pub fn valve_svg_with(net: &Network, frame: &Frame, title: &str, opts: &ValveOptions) -> String {
    let pos = |g: u32| -> Option<Vec2> { frame.points.get(g as usize).map(|p| p.1).filter(|p| finite(*p)) };
    let pts: Vec<Vec2> = frame.points.iter().map(|p| p.1).filter(|p| finite(*p)).collect();
    let fit = Fit::new(&pts);

    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif">"#,
        w = VALVE_W,
        h = VALVE_H
    );
    let _ = writeln!(s, "<title>{}</title>", esc(title));
    let stops: String = U_STOPS
        .iter()
        .map(|(u, rgb)| format!(r#"<stop offset="{:.4}" stop-color="{}"/>"#, u_pos(*u), hex(*rgb)))
        .collect();
    let _ = writeln!(
        s,
        r##"<defs><linearGradient id="chordplan-u-scale" x1="0" y1="1" x2="0" y2="0">{stops}</linearGradient></defs>"##
    );
    let _ = writeln!(s, r#"<rect x="0" y="0" width="{VALVE_W}" height="{VALVE_H}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="30" font-size="18" font-weight="bold" text-anchor="middle" class="title">{}</text>"#,
        c(0.5 * VALVE_W),
        esc(&short_title(title, 72))
    );

    // Annulus: the hinge line, which prolapse is measured against.
    let hinges =
        [net.leaflet_nodes[0].first().and_then(|&g| pos(g)), net.leaflet_nodes[1].first().and_then(|&g| pos(g))];
    if let [Some(h0), Some(h1)] = hinges {
        let (a, b) = (fit.px(h0), fit.px(h1));
        let _ = writeln!(
            s,
            r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#555555" stroke-width="1.5" stroke-dasharray="8 5"><title>annulus (hinge line)</title></line>"##,
            c(a.0),
            c(a.1),
            c(b.0),
            c(b.1)
        );
        label(&mut s, 0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1) - 8.0, 11.0, "middle", r##" fill="#555555""##, "annulus");
    }

    // Chorda segments, under the leaflets: grey ones first, then by rising
    // utilisation so the most loaded lie on top.
    struct Seg {
        k: usize,
        u: Real,
        grey: bool,
    }
    let mut segs: Vec<Seg> = Vec::new();
    for (k, seg) in net.segments.iter().enumerate() {
        let cs = frame.chordae.get(seg.chorda);
        let ruptured = net.chordae.get(seg.chorda).is_some_and(|ch| ch.ruptured) || cs.is_some_and(|ch| ch.ruptured);
        let active = seg.active && frame.segments.get(k).is_none_or(|fs| fs.active);
        let u = match cs {
            Some(ch) if !ch.utilisation.is_nan() => ch.utilisation,
            _ => 0.0,
        };
        segs.push(Seg { k, u, grey: ruptured || !active });
    }
    segs.sort_by(|a, b| (!a.grey).cmp(&!b.grey).then(a.u.total_cmp(&b.u)).then(a.k.cmp(&b.k)));
    let _ = writeln!(s, r#"<g stroke-linecap="round">"#);
    for sg in &segs {
        let seg = &net.segments[sg.k];
        let (Some(pa), Some(pb)) = (pos(seg.a), pos(seg.b)) else {
            continue;
        };
        let (a, b) = (fit.px(pa), fit.px(pb));
        let name = net.chordae.get(seg.chorda).map(|ch| ch.name.as_str()).unwrap_or("?");
        let force = frame.segments.get(sg.k).map(|fs| fs.force_n).unwrap_or(Real::NAN);
        let (stroke, width, dash, state) = if sg.grey {
            let st = if net.chordae.get(seg.chorda).is_some_and(|ch| ch.ruptured) { "ruptured" } else { "cut" };
            (GREY.to_string(), 1.6, r#" stroke-dasharray="5 4""#, st)
        } else if sg.u >= 1.0 {
            (OVER.to_string(), 5.0, "", "OVER CRITICAL")
        } else if net.chordae.get(seg.chorda).is_some_and(|ch| ch.kind == ChordaKind::Neochord) {
            (NEO.to_string(), 2.6, "", "neochord")
        } else {
            (utilisation_colour(sg.u), 2.2, "", "")
        };
        let tip = format!(
            "{name} segment {}: {} N, F/F* {}{}{}",
            seg.index,
            q(force, 3),
            q(sg.u, 2),
            if state.is_empty() { "" } else { ", " },
            state
        );
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{stroke}" stroke-width="{width}"{dash}><title>{}</title></line>"#,
            c(a.0),
            c(a.1),
            c(b.0),
            c(b.1),
            esc(&tip)
        );
    }
    let _ = writeln!(s, "</g>");

    // Label boxes already taken, px: chorda names avoid them.
    let mut placed: Vec<[Real; 4]> = Vec::new();

    // Leaflets, labelled just past the free edge on their own hinge's side.
    for (side, (colour, name)) in [(AL_COLOUR, "AL"), (PL_COLOUR, "PL")].into_iter().enumerate() {
        let chain: Vec<(Real, Real)> =
            net.leaflet_nodes[side].iter().filter_map(|&g| pos(g)).map(|p| fit.px(p)).collect();
        if chain.is_empty() {
            continue;
        }
        let mut d = String::new();
        for (x, y) in &chain {
            let _ = write!(d, "{},{} ", c(*x), c(*y));
        }
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="5" stroke-linecap="round" stroke-linejoin="round"><title>{name} leaflet</title></polyline>"#,
            d.trim_end()
        );
        for (x, y) in &chain {
            let _ = writeln!(
                s,
                r#"<circle cx="{}" cy="{}" r="2.4" fill="white" stroke="{colour}" stroke-width="1"/>"#,
                c(*x),
                c(*y)
            );
        }
        if opts.node_labels {
            // Outside the valve: AL labels to the upper left of their node,
            // PL labels to the upper right.
            let (dx, anchor) = if side == 0 { (-4.0, "end") } else { (4.0, "start") };
            for (k, &g) in net.leaflet_nodes[side].iter().enumerate() {
                let Some(p) = pos(g) else { continue };
                let (x, y) = fit.px(p);
                let text = format!("{name}:{k}");
                placed.push(text_box(x + dx, y - 4.0, 8.5, anchor, &text));
                label(&mut s, x + dx, y - 4.0, 8.5, anchor, &format!(r#" fill="{colour}" class="node-label""#), &text);
            }
        }
        let edge = chain[chain.len() - 1];
        let own = chain[0].0;
        let other = match hinges[1 - side] {
            Some(h) => fit.px(h).0,
            None => own + if side == 0 { 1.0 } else { -1.0 },
        };
        let left = own <= other;
        let (dx, anchor) = if left { (-9.0, "end") } else { (9.0, "start") };
        placed.push(text_box(edge.0 + dx, edge.1 + 16.0, 15.0, anchor, name));
        label(
            &mut s,
            edge.0 + dx,
            edge.1 + 16.0,
            15.0,
            anchor,
            &format!(r#" font-weight="bold" fill="{colour}""#),
            name,
        );
    }

    // Inner (branch) nodes: every node that is neither leaflet nor tip.
    let mut is_fixed_kind = vec![false; net.names.len().max(frame.points.len())];
    for &g in net.leaflet_nodes[0].iter().chain(&net.leaflet_nodes[1]).chain(&net.papillary_nodes) {
        if let Some(f) = is_fixed_kind.get_mut(g as usize) {
            *f = true;
        }
    }
    let mut inner: Vec<u32> = net
        .segments
        .iter()
        .flat_map(|sg| [sg.a, sg.b])
        .filter(|&g| !is_fixed_kind.get(g as usize).copied().unwrap_or(true))
        .collect();
    inner.sort_unstable();
    inner.dedup();
    for g in inner {
        let Some(p) = pos(g) else { continue };
        let (x, y) = fit.px(p);
        let name = net.names.get(g as usize).map(String::as_str).unwrap_or("?");
        let _ = writeln!(
            s,
            r##"<rect x="{}" y="{}" width="6" height="6" fill="#333333"><title>{}</title></rect>"##,
            c(x - 3.0),
            c(y - 3.0),
            esc(name)
        );
    }

    // Papillary tips.
    for &g in &net.papillary_nodes {
        let Some(p) = pos(g) else { continue };
        let (x, y) = fit.px(p);
        let name = net.names.get(g as usize).map(String::as_str).unwrap_or("?");
        let _ = writeln!(
            s,
            r##"<circle cx="{}" cy="{}" r="7" fill="#f4d6c6" stroke="#8c4a2f" stroke-width="2"><title>papillary tip {}</title></circle>"##,
            c(x),
            c(y),
            esc(name)
        );
        placed.push(text_box(x, y + 22.0, 12.0, "middle", name));
        label(&mut s, x, y + 22.0, 12.0, "middle", r#" font-weight="bold""#, name);
    }

    // Chorda names, near the leaflet end of their leaflet-side segment where
    // the fan of chordae has spread out; slid along the segment (then off
    // it) until clear of the labels already placed.
    let leaflet_node = |g: u32| net.leaflet_nodes[0].contains(&g) || net.leaflet_nodes[1].contains(&g);
    for (ci, ch) in net.chordae.iter().enumerate() {
        let range = ch.segments.clone();
        let pick = range
            .clone()
            .filter_map(|k| net.segments.get(k))
            .find_map(|sg| {
                if leaflet_node(sg.b) {
                    Some((sg.b, sg.a))
                } else if leaflet_node(sg.a) {
                    Some((sg.a, sg.b))
                } else {
                    None
                }
            })
            .or_else(|| range.clone().filter_map(|k| net.segments.get(k)).next().map(|sg| (sg.b, sg.a)));
        let Some((near, far)) = pick else { continue };
        let (Some(pn), Some(pf)) = (pos(near), pos(far)) else {
            continue;
        };
        let (xn, yn) = fit.px(pn);
        let (xf, yf) = fit.px(pf);
        let at = |t: Real, dy: Real| (xn + t * (xf - xn) + 5.0, yn + t * (yf - yn) + dy);
        let candidates = [0.0, 12.0, -12.0, 24.0]
            .into_iter()
            .flat_map(|dy| [0.3, 0.42, 0.54, 0.66, 0.2, 0.78].into_iter().map(move |t| (t, dy)));
        let mut spot = at(0.3, 0.0);
        for (t, dy) in candidates {
            let (x, y) = at(t, dy);
            let b = text_box(x, y, 10.0, "start", &ch.name);
            if !placed.iter().any(|p| overlaps(p, &b)) {
                spot = (x, y);
                break;
            }
        }
        let (x, y) = spot;
        let u = frame.chordae.get(ci).map(|cs| cs.utilisation).unwrap_or(0.0);
        let f = frame.chordae.get(ci).map(|cs| cs.force_n).unwrap_or(Real::NAN);
        let text = if ch.ruptured { format!("{} ruptured", ch.name) } else { format!("{} {} N", ch.name, q(f, 2)) };
        placed.push(text_box(x, y, 10.0, "start", &text));
        let extra = if ch.ruptured {
            format!(r#" fill="{GREY}" font-style="italic" class="chorda-label""#)
        } else if u >= 1.0 {
            format!(r#" fill="{OVER}" font-weight="bold" class="chorda-label""#)
        } else if ch.kind == ChordaKind::Neochord {
            format!(r#" fill="{NEO}" font-weight="bold" class="chorda-label""#)
        } else {
            r##" fill="#222222" class="chorda-label""##.to_string()
        };
        label(&mut s, x, y, 10.0, "start", &extra, &text);
    }

    // Neochordae labelled at both ends: at the papillary anchor and at the
    // leaflet node it is sewn to, so N1 in the legend, the table and the
    // picture is one suture.
    let mut at_anchor: Vec<(u32, usize)> = Vec::new();
    for ch in net.chordae.iter().filter(|ch| ch.kind == ChordaKind::Neochord) {
        for k in ch.segments.clone() {
            let Some(sg) = net.segments.get(k) else { continue };
            let (pm, leaf) = if net.papillary_nodes.contains(&sg.b) { (sg.b, sg.a) } else { (sg.a, sg.b) };
            let (Some(pa), Some(pb)) = (pos(pm), pos(leaf)) else { continue };
            let (a, b) = (fit.px(pa), fit.px(pb));
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt().max(1e-9);
            let (ux, uy) = ((b.0 - a.0) / len, (b.1 - a.1) / len);
            // Anchor labels stack in a column beside their papillary tip
            // (several neochordae often share one).
            let nth = match at_anchor.iter_mut().find(|(g, _)| *g == pm) {
                Some((_, n)) => {
                    *n += 1;
                    *n
                }
                None => {
                    at_anchor.push((pm, 0));
                    0
                }
            };
            for (end, (ex, ey), sign) in [("anchor", a, 1.0), ("attachment", b, -1.0)] {
                let (x, y) = if end == "anchor" {
                    (ex + 30.0, ey - 12.0 - 12.0 * nth as Real)
                } else {
                    // A little way along the suture from its end, sideways.
                    (ex + sign * 16.0 * ux - 8.0 * uy, ey + sign * 16.0 * uy + 8.0 * ux)
                };
                placed.push(text_box(x, y, 11.0, "middle", &ch.name));
                label(
                    &mut s,
                    x,
                    y,
                    11.0,
                    "middle",
                    &format!(r#" fill="{NEO}" font-weight="bold" class="neochord-end {end}""#),
                    &ch.name,
                );
            }
        }
    }

    // Scale bar, bottom left of the drawing box.
    let bar_mm = scale_bar_mm(90.0 / fit.scale);
    let bar_px = bar_mm * fit.scale;
    let (bx, by) = (VALVE_BOX[0] + 10.0, VALVE_BOX[3] - 8.0);
    let _ = writeln!(
        s,
        r##"<path d="M {} {} V {} H {} V {}" fill="none" stroke="#333333" stroke-width="1.5"/>"##,
        c(bx),
        c(by - 5.0),
        c(by),
        c(bx + bar_px),
        c(by - 5.0)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="11" text-anchor="middle">{} mm</text>"#,
        c(bx + 0.5 * bar_px),
        c(by - 8.0),
        tick_label(bar_mm, bar_mm)
    );

    legend_valve(&mut s);

    // Caption: the most critical chorda (highest F/F*) first, the one that
    // decides a repair; then the highest force, which need not be it.
    let intact = |ch: &&crate::mechanics::results::ChordaState| !ch.ruptured;
    let critical = frame
        .chordae
        .iter()
        .filter(intact)
        .filter(|ch| ch.utilisation.is_finite())
        .max_by(|a, b| a.utilisation.total_cmp(&b.utilisation));
    let strongest = frame
        .chordae
        .iter()
        .filter(intact)
        .filter(|ch| ch.force_n.is_finite())
        .max_by(|a, b| a.force_n.total_cmp(&b.force_n));
    let line1 = match (critical, strongest) {
        (Some(cr), Some(st)) => format!(
            "most critical: {} at F/F* {} ({} N of F* {} N)  \u{b7}  highest force {} N in {}",
            cr.name,
            q(cr.utilisation, 3),
            q(cr.force_n, 3),
            q(cr.critical_n, 2),
            q(st.force_n, 3),
            st.name
        ),
        _ => "most critical: n/a".to_string(),
    };
    let line2 = format!(
        "t {} s  \u{b7}  \u{394}p {} mmHg  \u{b7}  coaptation {} mm  \u{b7}  prolapse {} mm",
        q(frame.t_s, 3),
        q(frame.dp_mmhg, 1),
        q(frame.coaptation_mm, 2),
        q(frame.prolapse_mm, 2)
    );
    for (text, y, class) in [(line1, VALVE_H - 48.0, "caption critical"), (line2, VALVE_H - 30.0, "caption")] {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="13" text-anchor="middle" class="{class}">{}</text>"#,
            c(0.5 * VALVE_W),
            c(y),
            esc(&text)
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{}" y="{}" font-size="10" fill="#666666" text-anchor="middle">y toward the atrium; ventricle below. Chorda colour: utilisation F/F* of its most loaded segment.</text>"##,
        c(0.5 * VALVE_W),
        c(VALVE_H - 12.0)
    );
    s.push_str("</svg>\n");
    s
}

/// The valve legend, right of the drawing box: the utilisation bar on its
/// log scale with ticks at round values, then one entry per drawn kind.
fn legend_valve(s: &mut String) {
    let x = VALVE_BOX[2] + 20.0;
    let mut y = 70.0;
    let _ = writeln!(s, r#"<g font-size="11" class="legend">"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="12" font-weight="bold" class="legend-title">utilisation F/F*</text>"#,
        c(x),
        c(y)
    );
    y += 10.0;
    let bar_h = 170.0;
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="16" height="{}" fill="url(#chordplan-u-scale)" stroke="#444444" stroke-width="0.8" class="u-scale"/>"##,
        c(x),
        c(y),
        c(bar_h)
    );
    for (u, txt) in [
        (1.0, "\u{2265} 1"),
        (0.5, "0.5"),
        (0.2, "0.2"),
        (0.1, "0.1"),
        (0.05, "0.05"),
        (0.02, "0.02"),
        (U_MIN, "\u{2264} 0.01"),
    ] {
        let ty = y + (1.0 - u_pos(u)) * bar_h;
        let _ = writeln!(
            s,
            r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#444444" stroke-width="0.8"/><text x="{}" y="{}" class="u-tick">{}</text>"##,
            c(x + 16.0),
            c(ty),
            c(x + 20.0),
            c(ty),
            c(x + 23.0),
            c(ty + 4.0),
            esc(txt)
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{}" y="{}" font-size="9" fill="#666666">log scale</text>"##,
        c(x),
        c(y + bar_h + 13.0)
    );
    y += bar_h + 32.0;
    let line_item = |s: &mut String, y: Real, attrs: &str, txt: &str| {
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke-linecap="round" {attrs}/><text x="{}" y="{}" class="legend-entry">{}</text>"#,
            c(x),
            c(y),
            c(x + 28.0),
            c(y),
            c(x + 34.0),
            c(y + 4.0),
            esc(txt)
        );
    };
    line_item(s, y, &format!(r#"stroke="{NEO}" stroke-width="2.6""#), "neochord (PTFE)");
    y += 20.0;
    line_item(s, y, &format!(r#"stroke="{OVER}" stroke-width="5""#), "u \u{2265} 1 (over F*)");
    y += 20.0;
    line_item(s, y, &format!(r#"stroke="{GREY}" stroke-width="1.6" stroke-dasharray="5 4""#), "ruptured / cut");
    y += 20.0;
    line_item(s, y, &format!(r#"stroke="{AL_COLOUR}" stroke-width="5""#), "AL leaflet");
    y += 20.0;
    line_item(s, y, &format!(r#"stroke="{PL_COLOUR}" stroke-width="5""#), "PL leaflet");
    y += 20.0;
    line_item(s, y, r##"stroke="#555555" stroke-width="1.5" stroke-dasharray="8 5""##, "annulus");
    y += 20.0;
    let _ = writeln!(
        s,
        r##"<circle cx="{}" cy="{}" r="7" fill="#f4d6c6" stroke="#8c4a2f" stroke-width="2"/><text x="{}" y="{}" class="legend-entry">papillary tip</text>"##,
        c(x + 14.0),
        c(y),
        c(x + 34.0),
        c(y + 4.0)
    );
    y += 20.0;
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="6" height="6" fill="#333333"/><text x="{}" y="{}" class="legend-entry">branch node</text>"##,
        c(x + 11.0),
        c(y - 3.0),
        c(x + 34.0),
        c(y + 4.0)
    );
    let _ = writeln!(s, "</g>");
}
