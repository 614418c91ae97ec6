//! Hand-written SVG pictures: the valve slice at a solved state, and chorda
//! forces against time. Plain strings and no dependency: the files open in
//! any browser and paste into a report as they are.
//!
//! Model coordinates are mm with y pointing up toward the atrium; SVG y
//! points down, so every point is flipped on the way out. The valve keeps
//! its aspect ratio (one scale, px/mm, for both axes) so angles and lengths
//! read true. Nothing non-finite ever reaches an attribute: such points are
//! skipped, so a diverged solve still gives a picture rather than a panic.

use crate::case::ChordaKind;
use crate::mechanics::network::Network;
use crate::mechanics::results::Frame;
use crate::{Real, Vec2};
use std::fmt::Write;

/// Valve picture size, px.
const VALVE_W: Real = 800.0;
const VALVE_H: Real = 700.0;
/// Valve drawing box, px: room above for the title, right for the legend,
/// below for the caption.
const VALVE_BOX: [Real; 4] = [30.0, 50.0, 640.0, 630.0];
/// Space kept free inside the drawing box around the fitted points, px, so
/// labels and circles at the extremes stay inside the picture.
const VALVE_MARGIN: Real = 36.0;

/// Chart size, px.
const CHART_W: Real = 800.0;
const CHART_H: Real = 480.0;
/// Chart plot area, px (left, top, right, bottom).
const CHART_BOX: [Real; 4] = [80.0, 50.0, 610.0, 420.0];

/// Anterior leaflet colour (blue: kept off the utilisation scale).
const AL_COLOUR: &str = "#1f4e9c";
/// Posterior leaflet colour (purple).
const PL_COLOUR: &str = "#7b3294";
/// Ruptured chordae and cut segments.
const GREY: &str = "#9a9a9a";
/// A chorda at or above its critical force.
const OVER: &str = "#7f0000";

/// Utilisation scale: colour stops at u = 0.01, 0.03, 0.1, 0.3 and 1 on a
/// log axis (green, light green, yellow, orange, red), so the realistic
/// range 0.02-0.15 spans half the scale instead of its bottom sixth.
const U_STOPS: [(Real, [u8; 3]); 5] = [
    (0.01, [0x1a, 0x98, 0x50]),
    (0.03, [0x91, 0xcf, 0x60]),
    (0.1, [0xfe, 0xe0, 0x8b]),
    (0.3, [0xfc, 0x8d, 0x59]),
    (1.0, [0xd7, 0x30, 0x27]),
];
/// Lowest utilisation the scale tells apart (everything below is its
/// bottom colour).
const U_MIN: Real = 0.01;

/// Neochordae: black, off the utilisation scale and the leaflets' colours.
const NEO: &str = "#000000";

/// Series colours of the force chart: Kelly's 20 colours of maximum
/// contrast (Kelly 1965, without white and black), cycled with a dash
/// pattern beyond 20.
const PALETTE: [&str; 20] = [
    "#f3c300", "#875692", "#f38400", "#a1caf1", "#be0032", "#c2b280", "#848482", "#008856", "#e68fac", "#0067a5",
    "#f99379", "#604e97", "#f6a600", "#b3446c", "#dcd300", "#882d17", "#8db600", "#654522", "#e25822", "#2b3d26",
];

/// Colour and dash of series `i`: the palette, then again dashed.
fn series_style(i: usize) -> (&'static str, &'static str) {
    let dash = if (i / PALETTE.len()) % 2 == 1 { r#" stroke-dasharray="6 3""# } else { "" };
    (PALETTE[i % PALETTE.len()], dash)
}

/// Text made safe for XML character data and attribute values.
pub(crate) fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            // Control characters other than tab/newline are not XML 1.0.
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' && c != '\r' => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// A pixel coordinate for an attribute: two decimals, and 0 for anything
/// non-finite so the document stays valid whatever the numbers did.
pub(crate) fn c(v: Real) -> String {
    if v.is_finite() {
        let r = format!("{v:.2}");
        if r == "-0.00" { "0.00".into() } else { r }
    } else {
        "0".into()
    }
}

/// A quantity for a caption or tooltip: `digits` decimals, "n/a" when not
/// finite.
fn q(v: Real, digits: usize) -> String {
    if v.is_finite() { format!("{v:.digits$}") } else { "n/a".into() }
}

fn finite(p: Vec2) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

/// Position of utilisation `u` on the scale, 0 (u <= 0.01) to 1 (u >= 1):
/// log10(u / 0.01) / 2.
fn u_pos(u: Real) -> Real {
    if u.is_nan() {
        return 0.0;
    }
    ((u.max(U_MIN).log10() - U_MIN.log10()) / (-U_MIN.log10())).clamp(0.0, 1.0)
}

/// Colour of utilisation `u` = F/F*: the stops of [`U_STOPS`] at their log
/// positions, linear in sRGB between them (as the legend's SVG gradient,
/// whose stops sit at the same positions).
fn utilisation_colour(u: Real) -> String {
    let p = u_pos(u);
    let mut k = 0;
    while k + 2 < U_STOPS.len() && p > u_pos(U_STOPS[k + 1].0) {
        k += 1;
    }
    let (p0, p1) = (u_pos(U_STOPS[k].0), u_pos(U_STOPS[k + 1].0));
    let f = ((p - p0) / (p1 - p0)).clamp(0.0, 1.0);
    let (a, b) = (U_STOPS[k].1, U_STOPS[k + 1].1);
    let mix = |i: usize| (a[i] as Real + (b[i] as Real - a[i] as Real) * f).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(0), mix(1), mix(2))
}

fn hex(rgb: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2])
}

/// A round 1-2-5 step near `raw` (> 0).
fn nice_step(raw: Real) -> Real {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = (10.0 as Real).powf(raw.log10().floor());
    let norm = raw / mag;
    let m = if norm < 1.5 {
        1.0
    } else if norm < 3.0 {
        2.0
    } else if norm < 7.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Axis limits widened to round values and about five ticks between them:
/// (low, high, step, ticks). Degenerate ranges are padded, never empty.
pub(crate) fn nice_axis(min: Real, max: Real) -> (Real, Real, Real, Vec<Real>) {
    let (mut a, mut b) = if min.is_finite() && max.is_finite() { (min.min(max), min.max(max)) } else { (0.0, 1.0) };
    if b - a <= 1e-12 * a.abs().max(b.abs()) {
        let pad = if a == 0.0 { 0.5 } else { 0.1 * a.abs() };
        a -= pad;
        b += pad;
    }
    // Divide first: b - a may overflow near the f64 limit.
    let step = nice_step(b / 5.0 - a / 5.0);
    // Rounding outward may overflow at the f64 limit: keep the data bound.
    let lo = Some((a / step).floor() * step).filter(|v| v.is_finite()).unwrap_or(a);
    let hi = Some((b / step).ceil() * step).filter(|v| v.is_finite()).unwrap_or(b);
    let mut ticks = Vec::new();
    for k in 0..=100 {
        let v = lo + k as Real * step;
        if v.is_nan() || v > hi + 1e-9 * step {
            break;
        }
        ticks.push(if v.abs() < 1e-9 * step { 0.0 } else { v });
    }
    (lo, hi, step, ticks)
}

/// A tick label with as many decimals as the step needs.
pub(crate) fn tick_label(v: Real, step: Real) -> String {
    if !(v.is_finite() && step.is_finite()) {
        return "n/a".into();
    }
    if step < 1e-4 || v.abs() >= 1e7 {
        return format!("{v:.2e}");
    }
    let d = (-step.log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{v:.d$}")
}

/// A round length for the valve's scale bar, mm, near `mm`.
fn scale_bar_mm(mm: Real) -> Real {
    let s = nice_step(mm);
    if s.is_finite() && s > 0.0 { s } else { 10.0 }
}

/// The uniform mm-to-px map of the valve picture.
struct Fit {
    /// px per mm.
    scale: Real,
    /// Model point at the box centre, mm.
    centre_mm: Vec2,
    /// Box centre, px.
    centre_px: (Real, Real),
}

impl Fit {
    /// Fits `pts` (finite, mm) into the drawing box with the margin.
    fn new(pts: &[Vec2]) -> Self {
        let (mut x0, mut x1, mut y0, mut y1) = (Real::INFINITY, Real::NEG_INFINITY, Real::INFINITY, Real::NEG_INFINITY);
        for p in pts {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        if !(x0 <= x1 && y0 <= y1) {
            (x0, x1, y0, y1) = (-10.0, 10.0, -10.0, 10.0);
        }
        // A single point or a straight line still needs an area: 1 mm.
        let sx = (x1 - x0).max(1.0);
        let sy = (y1 - y0).max(1.0);
        let [bl, bt, br, bb] = VALVE_BOX;
        let w = br - bl - 2.0 * VALVE_MARGIN;
        let h = bb - bt - 2.0 * VALVE_MARGIN;
        let mut scale = (w / sx).min(h / sy);
        if !(scale.is_finite() && scale > 0.0) {
            scale = 1.0;
        }
        Fit {
            scale,
            centre_mm: Vec2::new(0.5 * (x0 + x1), 0.5 * (y0 + y1)),
            centre_px: (0.5 * (bl + br), 0.5 * (bt + bb)),
        }
    }

    /// Pixel position of a model point (y flipped).
    fn px(&self, p: Vec2) -> (Real, Real) {
        (
            self.centre_px.0 + (p.x - self.centre_mm.x) * self.scale,
            self.centre_px.1 - (p.y - self.centre_mm.y) * self.scale,
        )
    }
}

/// Text with a white halo, readable over lines.
fn label(s: &mut String, x: Real, y: Real, size: Real, anchor: &str, extra: &str, text: &str) {
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="{}" text-anchor="{anchor}" stroke="white" stroke-width="3" stroke-linejoin="round" paint-order="stroke"{extra}>{}</text>"#,
        c(x),
        c(y),
        c(size),
        esc(text)
    );
}

/// Rough box of a label, px (left, top, right, bottom): glyphs taken as
/// 0.6 em wide, enough to keep labels from piling onto each other.
fn text_box(x: Real, y: Real, size: Real, anchor: &str, text: &str) -> [Real; 4] {
    let w = 0.6 * size * text.chars().count() as Real;
    let left = match anchor {
        "end" => x - w,
        "middle" => x - 0.5 * w,
        _ => x,
    };
    [left, y - 0.8 * size, left + w, y + 0.25 * size]
}

fn overlaps(a: &[Real; 4], b: &[Real; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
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

/// A title cut to `max` characters (with an ellipsis), so that it fits.
fn short_title(title: &str, max: usize) -> String {
    if title.chars().count() <= max {
        return title.to_string();
    }
    let mut t: String = title.chars().take(max - 1).collect();
    t.push('\u{2026}');
    t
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

/// A line chart of chorda force (N) against time (s), as a standalone SVG
/// document of about 800 x 480 px.
///
/// Each series is (name, force at each of `t_s`, optional critical force
/// F* in N). The force axis is scaled to the forces, not to F*: an F*
/// within a quarter above the largest force is drawn as a dashed line in
/// the series colour and labelled with its value; higher ones are listed in
/// a note above the plot ("F* above the scale"), and every legend entry
/// names its F*. `events` (time s, chorda name) mark ruptures: a dark red
/// vertical line at the time, labelled. Colours: Kelly's 20 colours of
/// maximum contrast, then the same dashed.
///
/// Robust by design: samples beyond the shorter of `t_s` and a series are
/// ignored, non-finite samples are skipped (the line breaks there, isolated
/// samples show as dots), and empty input gives empty axes with "no data".
pub fn force_time_svg(
    title: &str,
    t_s: &[f64],
    series: &[(String, Vec<f64>, Option<f64>)],
    events: &[(f64, String)],
) -> String {
    chart(title, "t [s]", "force [N]", t_s, series, events)
}

/// A line chart of several series against time, as [`force_time_svg`] draws
/// it, with the axis titles given (e.g. "displacement \[mm\]" for the echo
/// displacement curves d_n(t)). The optional third field of a series is a
/// horizontal reference line.
pub fn line_chart_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    t_s: &[f64],
    series: &[(String, Vec<f64>, Option<f64>)],
) -> String {
    chart(title, x_label, y_label, t_s, series, &[])
}

/// Grouped bars of a force per leaflet node (the seed paper's Fig. 13:
/// force along the margin), one group per node in `nodes`, one bar per
/// series (name, value per node, N), as a standalone SVG of about
/// 800 x 420 px. Non-finite values are drawn as no bar.
pub fn margin_force_svg(title: &str, nodes: &[String], series: &[(String, Vec<f64>)]) -> String {
    const W: Real = 800.0;
    const H: Real = 420.0;
    let [bl, bt, br, bb] = [80.0, 50.0, 620.0, 360.0];
    let colours = ["#9a9a9a", "#0067a5", "#f38400", "#008856"];
    let mut top: Real = 0.0;
    for (_, v) in series {
        for x in v.iter().filter(|x| x.is_finite()) {
            top = top.max(*x);
        }
    }
    let (ylo, yhi, ystep, yticks) = nice_axis(0.0, if top > 0.0 { top * 1.1 } else { 1.0 });
    let map_y = |f: Real| bb - (f - ylo) / (yhi - ylo) * (bb - bt);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="Helvetica, Arial, sans-serif">"#
    );
    let _ = writeln!(s, "<title>{}</title>", esc(title));
    let _ = writeln!(s, r#"<rect x="0" y="0" width="{W}" height="{H}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="28" font-size="17" font-weight="bold" text-anchor="middle" class="title">{}</text>"#,
        c(0.5 * (bl + br)),
        esc(&short_title(title, 60))
    );
    for &f in &yticks {
        let y = map_y(f);
        let _ = writeln!(
            s,
            r##"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#e3e3e3"/><text x="{}" y="{}" font-size="11" text-anchor="end" class="y-tick">{}</text>"##,
            c(bl),
            c(br),
            c(bl - 8.0),
            c(y + 4.0),
            esc(&tick_label(f, ystep)),
            y = c(y)
        );
    }
    let n = nodes.len().max(1) as Real;
    let group = (br - bl) / n;
    let k = series.len().max(1) as Real;
    let bar = (0.8 * group / k).min(28.0);
    for (i, name) in nodes.iter().enumerate() {
        let gx = bl + group * (i as Real + 0.5);
        for (j, (sname, v)) in series.iter().enumerate() {
            let Some(f) = v.get(i).copied().filter(|f| f.is_finite()) else { continue };
            let x = gx - 0.5 * bar * k + bar * j as Real;
            let y = map_y(f.max(0.0));
            let _ = writeln!(
                s,
                r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}" class="bar"><title>{} at {}: {} N</title></rect>"#,
                c(x),
                c(y),
                c(bar * 0.92),
                c((bb - y).max(0.0)),
                colours[j % colours.len()],
                esc(sname),
                esc(name),
                q(f, 3)
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="11" text-anchor="middle" class="node">{}</text>"#,
            c(gx),
            c(bb + 16.0),
            esc(name)
        );
    }
    let _ = writeln!(
        s,
        r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#333333"/><line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#333333"/>"##,
        c(bl),
        c(bb),
        c(br),
        c(bb),
        c(bl),
        c(bt),
        c(bl),
        c(bb)
    );
    let (ax, ay) = (22.0, 0.5 * (bt + bb));
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="13" text-anchor="middle" transform="rotate(-90 {} {})">force at the node [N]</text>"#,
        c(ax),
        c(ay),
        c(ax),
        c(ay)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="13" text-anchor="middle">leaflet node (AL: hinge 0 to free edge, then PL)</text>"#,
        c(0.5 * (bl + br)),
        c(bb + 40.0)
    );
    let _ = writeln!(s, r#"<g font-size="12" class="legend">"#);
    for (j, (sname, _)) in series.iter().enumerate() {
        let y = bt + 10.0 + 20.0 * j as Real;
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="14" height="10" fill="{}"/><text x="{}" y="{}" class="legend-entry">{}</text>"#,
            c(br + 20.0),
            c(y - 9.0),
            colours[j % colours.len()],
            c(br + 40.0),
            c(y),
            esc(sname)
        );
    }
    let _ = writeln!(s, "</g>");
    s.push_str("</svg>\n");
    s
}

/// An F* is drawn in the plot when it is at most this factor above the
/// largest sample; higher ones go into the note.
const CRIT_IN_PLOT: Real = 1.25;

fn chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    t_s: &[f64],
    series: &[(String, Vec<f64>, Option<f64>)],
    events: &[(f64, String)],
) -> String {
    // Data ranges over finite samples only.
    let (mut t0, mut t1) = (Real::INFINITY, Real::NEG_INFINITY);
    let (mut f0, mut f1): (Real, Real) = (0.0, 0.0);
    let mut any = false;
    for (_, f, _) in series {
        for (t, v) in t_s.iter().zip(f) {
            if t.is_finite() && v.is_finite() {
                any = true;
                t0 = t0.min(*t);
                t1 = t1.max(*t);
                f0 = f0.min(*v);
                f1 = f1.max(*v);
            }
        }
    }
    // F* values close above the data are shown on the axis; the rest not.
    let data_max = f1;
    let in_plot = |cr: Real| cr.is_finite() && (data_max <= 0.0 || cr <= CRIT_IN_PLOT * data_max) && cr >= f0;
    for (_, _, crit) in series {
        if let Some(cr) = crit.filter(|v| in_plot(*v)) {
            f1 = f1.max(cr);
        }
    }
    if !any {
        // The time axis of the samples, if any, even with no force to plot.
        for t in t_s.iter().filter(|t| t.is_finite()) {
            t0 = t0.min(*t);
            t1 = t1.max(*t);
        }
        if t0 > t1 {
            (t0, t1) = (0.0, 1.0);
        }
    }
    if f1 - f0 <= 0.0 {
        f1 = f0 + 1.0;
    }
    let (xlo, xhi, xstep, xticks) = nice_axis(t0, t1);
    let (ylo, yhi, ystep, yticks) = nice_axis(f0, f1);
    let [bl, bt, br, bb] = CHART_BOX;
    // Halved so spans near the f64 limit do not overflow to infinity.
    let xspan = 0.5 * xhi - 0.5 * xlo;
    let yspan = 0.5 * yhi - 0.5 * ylo;
    let map_x = |t: Real| bl + (0.5 * t - 0.5 * xlo) / xspan * (br - bl);
    let map_y = |f: Real| bb - (0.5 * f - 0.5 * ylo) / yspan * (bb - bt);

    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif">"#,
        w = CHART_W,
        h = CHART_H
    );
    let _ = writeln!(s, "<title>{}</title>", esc(title));
    let _ = writeln!(s, r#"<rect x="0" y="0" width="{CHART_W}" height="{CHART_H}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="24" font-size="17" font-weight="bold" text-anchor="middle" class="title">{}</text>"#,
        c(0.5 * (bl + br)),
        esc(&short_title(title, 60))
    );

    // Grid and ticks.
    let _ = writeln!(s, r#"<g font-size="11">"#);
    for &t in &xticks {
        let x = map_x(t);
        let _ = writeln!(
            s,
            r##"<line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#e3e3e3" stroke-width="1"/><line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#333333"/><text x="{x}" y="{}" text-anchor="middle" class="x-tick">{}</text>"##,
            c(bt),
            c(bb),
            c(bb),
            c(bb + 5.0),
            c(bb + 18.0),
            esc(&tick_label(t, xstep)),
            x = c(x)
        );
    }
    for &f in &yticks {
        let y = map_y(f);
        let _ = writeln!(
            s,
            r##"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#e3e3e3" stroke-width="1"/><line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#333333"/><text x="{}" y="{}" text-anchor="end" class="y-tick">{}</text>"##,
            c(bl),
            c(br),
            c(bl - 5.0),
            c(bl),
            c(bl - 8.0),
            c(y + 4.0),
            esc(&tick_label(f, ystep)),
            y = c(y)
        );
    }
    let _ = writeln!(s, "</g>");
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#333333" stroke-width="1"/>"##,
        c(bl),
        c(bt),
        c(br - bl),
        c(bb - bt)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="13" text-anchor="middle">{}</text>"#,
        c(0.5 * (bl + br)),
        c(bb + 40.0),
        esc(x_label)
    );
    let (ax, ay) = (22.0, 0.5 * (bt + bb));
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="13" text-anchor="middle" transform="rotate(-90 {} {})">{}</text>"#,
        c(ax),
        c(ay),
        c(ax),
        c(ay),
        esc(y_label)
    );

    if !any {
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{}" font-size="14" fill="#888888" text-anchor="middle">no data</text>"##,
            c(0.5 * (bl + br)),
            c(0.5 * (bt + bb))
        );
    }

    // Critical lines within the scale, under the curves, with their value;
    // the others in one note above the plot, grouped by value.
    let mut above: Vec<(Real, Vec<&str>)> = Vec::new();
    for (i, (name, _, crit)) in series.iter().enumerate() {
        let Some(cr) = crit.filter(|v| v.is_finite()) else {
            continue;
        };
        if !in_plot(cr) {
            match above.iter_mut().find(|(v, _)| (v - cr).abs() <= 1e-9 * cr.abs().max(1.0)) {
                Some((_, names)) => names.push(name),
                None => above.push((cr, vec![name])),
            }
            continue;
        }
        let (colour, _) = series_style(i);
        let y = map_y(cr);
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="{colour}" stroke-width="1.3" stroke-dasharray="7 4" opacity="0.85" class="critical"><title>{} critical force {} N</title></line><text x="{}" y="{}" font-size="10" text-anchor="end" fill="{colour}" class="critical-label">F* {} N</text>"#,
            c(bl),
            c(br),
            esc(name),
            q(cr, 3),
            c(br - 4.0),
            c(map_y(cr) - 3.0),
            q(cr, 2),
            y = c(y)
        );
    }
    if !above.is_empty() {
        above.sort_by(|a, b| a.0.total_cmp(&b.0));
        let parts: Vec<String> = above
            .iter()
            .map(|(v, names)| {
                let who = if names.len() <= 2 { names.join(", ") } else { format!("{} chordae", names.len()) };
                format!("{} N ({who})", q(*v, 2))
            })
            .collect();
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{}" font-size="11" fill="#555555" class="critical-above">F* above the scale: {}</text>"##,
            c(bl),
            c(bt - 8.0),
            esc(&short_title(&parts.join("; "), 95))
        );
    }
    for (i, (name, f, _)) in series.iter().enumerate() {
        let (colour, dash) = series_style(i);
        // Runs of consecutive finite samples.
        let mut runs: Vec<Vec<(Real, Real)>> = Vec::new();
        let mut run: Vec<(Real, Real)> = Vec::new();
        for (t, v) in t_s.iter().zip(f) {
            if t.is_finite() && v.is_finite() {
                run.push((map_x(*t), map_y(*v)));
            } else if !run.is_empty() {
                runs.push(std::mem::take(&mut run));
            }
        }
        if !run.is_empty() {
            runs.push(run);
        }
        if runs.is_empty() {
            continue;
        }
        let mut d = String::new();
        let mut dots = String::new();
        for r in &runs {
            if r.len() == 1 {
                let _ = write!(dots, r#"<circle cx="{}" cy="{}" r="3" fill="{colour}"/>"#, c(r[0].0), c(r[0].1));
                continue;
            }
            for (k, (x, y)) in r.iter().enumerate() {
                let _ = write!(d, "{}{} {} ", if k == 0 { "M" } else { "L" }, c(*x), c(*y));
            }
        }
        let _ = write!(s, r#"<g class="series"><title>{}</title>"#, esc(name));
        if !d.is_empty() {
            let _ = write!(
                s,
                r#"<path d="{}" fill="none" stroke="{colour}" stroke-width="2"{dash} stroke-linejoin="round" stroke-linecap="round"/>"#,
                d.trim_end()
            );
        }
        s.push_str(&dots);
        s.push_str("</g>\n");
    }

    // Ruptures: a line at the time of each event, labelled, on top.
    for (k, (t, name)) in events.iter().enumerate() {
        if !(t.is_finite() && *t >= xlo && *t <= xhi) {
            continue;
        }
        let x = map_x(*t);
        let ly = bt + 14.0 + 13.0 * (k % 6) as Real;
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{OVER}" stroke-width="1.5" stroke-dasharray="3 3" class="rupture"/>"#,
            c(x),
            c(bt),
            c(x),
            c(bb)
        );
        let anchor = if x > 0.5 * (bl + br) { "end" } else { "start" };
        let dx = if anchor == "end" { -4.0 } else { 4.0 };
        label(
            &mut s,
            x + dx,
            ly,
            11.0,
            anchor,
            &format!(r#" fill="{OVER}" font-weight="bold" class="rupture-label""#),
            &format!("{name} ruptured, t = {} s", q(*t, 3)),
        );
    }

    // Legend, right of the plot; rows shrink when there are many series.
    if !series.is_empty() {
        let lx = br + 20.0;
        let avail = bb - bt - 30.0;
        let row = (avail / series.len() as Real).clamp(4.0, 18.0);
        let font = (0.7 * row).clamp(4.0, 12.0);
        let _ = writeln!(s, r#"<g font-size="{}" class="legend">"#, c(font));
        let mut y = bt + 8.0;
        for (i, (name, _, crit)) in series.iter().enumerate() {
            let (colour, dash) = series_style(i);
            let txt = match crit.filter(|v| v.is_finite()) {
                Some(cr) => format!("{name} (F* {} N)", q(cr, 2)),
                None => name.clone(),
            };
            let _ = writeln!(
                s,
                r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="{colour}" stroke-width="2.5"{dash}/><text x="{}" y="{}" class="legend-entry">{}</text>"#,
                c(lx),
                c(lx + 22.0),
                c(lx + 28.0),
                c(y + 0.35 * font),
                esc(&txt),
                y = c(y)
            );
            y += row;
        }
        if series.iter().any(|(_, _, cr)| cr.is_some_and(|v| v.is_finite())) {
            y += 6.0;
            let _ = writeln!(
                s,
                r##"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#555555" stroke-width="1.3" stroke-dasharray="7 4"/><text x="{}" y="{}" class="legend-entry">critical force F*</text>"##,
                c(lx),
                c(lx + 22.0),
                c(lx + 28.0),
                c(y + 0.35 * font),
                y = c(y)
            );
        }
        if !events.is_empty() {
            y += row.max(12.0);
            let _ = writeln!(
                s,
                r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="{OVER}" stroke-width="1.5" stroke-dasharray="3 3"/><text x="{}" y="{}" class="legend-entry">rupture</text>"#,
                c(lx),
                c(lx + 22.0),
                c(lx + 28.0),
                c(y + 0.35 * font),
                y = c(y)
            );
        }
        let _ = writeln!(s, "</g>");
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::network::{Mode, Network};
    use crate::mechanics::results;

    const CASE: &str = r#"
format = 1
name = "t"
[leaflet.AL]
points_mm = [[-14.0, 0.0], [-4.0, -4.0], [3.0, -9.0]]
[leaflet.PL]
points_mm = [[15.0, 0.0], [9.0, -5.0], [5.0, -9.0]]
[papillary]
PMA = [-3.0, -27.0]
PMP = [7.0, -27.0]
[[chorda]]
name = "A-basal"
kind = "basal"
inner_mm = { b = [-6.0, -14.0] }
segments = [["PMA", "b"], ["b", "AL:4"], ["b", "AL:6"]]
cross_section_mm2 = 1.5
[[chorda]]
name = "P-marg"
kind = "marginal"
segments = [["PMP", "PL:8"]]
cross_section_mm2 = 0.4
state = "ruptured"
"#;

    fn net() -> Network {
        let case = crate::case::parse(CASE, std::path::Path::new("t.toml")).expect("test case");
        Network::build(&case, Mode::Mechanical)
    }

    /// Every tag opened is closed in order, and every `&` starts an entity.
    fn assert_well_formed(svg: &str) {
        let t = svg.trim();
        assert!(t.starts_with("<svg"), "starts with <svg");
        assert!(t.ends_with("</svg>"), "ends with </svg>");
        assert_eq!(t.matches("<svg").count(), t.matches("</svg>").count());
        for (i, _) in t.match_indices('&') {
            let rest = &t[i..];
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"].iter().any(|e| rest.starts_with(e)),
                "raw & at {i}: {}",
                &rest[..rest.len().min(20)]
            );
        }
        let mut stack: Vec<&str> = Vec::new();
        let mut rest = t;
        while let Some(open) = rest.find('<') {
            let close = rest[open..].find('>').expect("unclosed <") + open;
            let tag = &rest[open + 1..close];
            assert!(!tag.contains('<'), "< inside a tag: {tag}");
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(stack.pop(), Some(name.trim()), "mismatched </{name}>");
            } else if !tag.ends_with('/') {
                let name = tag.split_whitespace().next().unwrap_or("");
                stack.push(name);
            }
            let text = &rest[close + 1..];
            let next = text.find('<').unwrap_or(text.len());
            assert!(!text[..next].contains('>'), "raw > in text");
            rest = text;
        }
        assert!(stack.is_empty(), "unclosed tags: {stack:?}");
        assert!(!t.contains("NaN") && !t.contains("inf\""), "non-finite number");
    }

    #[test]
    fn valve_picture_has_everything() {
        let net = net();
        let over = net.chordae[0].critical_n * 1.5;
        let forces: Vec<f64> = net
            .segments
            .iter()
            .enumerate()
            .map(|(k, sg)| {
                if !sg.active {
                    0.0
                } else if k == 0 {
                    over
                } else {
                    0.1 * k as f64
                }
            })
            .collect();
        let frame = results::frame(&net, &net.ref_pos, &forces, 0.0, 110.0, 0.0);
        assert!(frame.chordae[0].utilisation >= 1.0);
        let svg = valve_svg(&net, &frame, "case <t> & \"quotes\"");
        assert_well_formed(&svg);
        for ch in &net.chordae {
            assert!(svg.contains(&ch.name), "{} missing", ch.name);
        }
        assert!(svg.contains("PMA") && svg.contains("PMP"));
        assert!(svg.contains("AL") && svg.contains("PL"));
        assert!(svg.contains("case &lt;t&gt; &amp; &quot;quotes&quot;"));
        assert!(svg.contains(OVER), "over-critical chorda drawn dark red");
        assert!(svg.contains(GREY), "ruptured chorda drawn grey");
        assert!(svg.contains("110.0 mmHg"));
        assert!(svg.contains("most critical: A-basal"), "the over-critical chorda is the most critical");
        assert!(svg.contains("stroke-dasharray=\"8 5\""), "annulus");
        assert!(svg.contains("<rect x="), "branch node square");
    }

    #[test]
    fn valve_picture_survives_bad_points() {
        let net = net();
        let forces = vec![f64::NAN; net.segments.len()];
        let mut x = net.ref_pos.clone();
        x[1] = Vec2::new(f64::NAN, 0.0);
        let mut frame = results::frame(&net, &x, &forces, 0.0, f64::NAN, 0.0);
        assert_well_formed(&valve_svg(&net, &frame, ""));
        frame.points.clear();
        frame.chordae.clear();
        frame.segments.clear();
        assert_well_formed(&valve_svg(&net, &frame, "empty"));
    }

    #[test]
    fn utilisation_scale_separates_realistic_values() {
        for (u, rgb) in U_STOPS {
            assert_eq!(utilisation_colour(u), hex(rgb), "stop {u}");
        }
        assert_eq!(utilisation_colour(0.0), hex(U_STOPS[0].1));
        assert_eq!(utilisation_colour(7.0), hex(U_STOPS[4].1));
        assert_eq!(utilisation_colour(f64::NAN), hex(U_STOPS[0].1));
        let rgb = |h: String| -> [f64; 3] {
            let v = u32::from_str_radix(&h[1..], 16).unwrap();
            [(v >> 16) as f64, ((v >> 8) & 0xff) as f64, (v & 0xff) as f64]
        };
        let dist =
            |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        // The realistic range 0.02-0.15 spans clearly different colours
        // (on the old linear scale both were within 40 of pure green).
        let (a, b) = (rgb(utilisation_colour(0.02)), rgb(utilisation_colour(0.15)));
        assert!(dist(a, b) > 120.0, "0.02 {a:?} vs 0.15 {b:?}");
        assert!(dist(rgb(utilisation_colour(0.05)), rgb(utilisation_colour(0.1))) > 40.0);
        assert!((u_pos(0.1) - 0.5).abs() < 1e-12 && u_pos(0.01) == 0.0 && u_pos(1.0) == 1.0);
    }

    #[test]
    fn nice_axis_is_round() {
        let (lo, hi, step, ticks) = nice_axis(0.0, 0.83);
        assert_eq!((lo, step), (0.0, 0.2));
        assert!(hi >= 0.83 && ticks.len() >= 4 && ticks.len() <= 8);
        let (lo, hi, _, ticks) = nice_axis(3.0, 3.0);
        assert!(lo < 3.0 && hi > 3.0 && !ticks.is_empty());
        let (lo, hi, _, ticks) = nice_axis(-f64::MAX, f64::MAX);
        assert!(lo.is_finite() && hi >= lo && ticks.len() <= 101);
    }

    #[test]
    fn force_chart_cases() {
        let t: Vec<f64> = (0..11).map(|k| 0.08 * k as f64).collect();
        let series = vec![
            ("A-basal".to_string(), t.iter().map(|t| 2.0 * t).collect::<Vec<_>>(), Some(1.2)),
            ("P<marg>&".to_string(), vec![0.1, f64::NAN, 0.3, 0.4, f64::INFINITY, 0.2, 0.1, 0.0, 0.0, 0.0, 0.5], None),
        ];
        let svg = force_time_svg("forces", &t, &series, &[]);
        assert_well_formed(&svg);
        assert!(svg.contains("A-basal") && svg.contains("P&lt;marg&gt;&amp;"));
        assert!(svg.contains("t [s]") && svg.contains("force [N]"));
        assert!(svg.contains("stroke-dasharray=\"7 4\""), "critical line");

        // Empty input of every kind.
        assert_well_formed(&force_time_svg("", &[], &[], &[]));
        assert_well_formed(&force_time_svg("x", &t, &[], &[]));
        assert_well_formed(&force_time_svg("x", &[], &series, &[]));
        // One sample.
        let one = vec![("a".to_string(), vec![0.7], Some(1.0))];
        assert_well_formed(&force_time_svg("one", &[0.25], &one, &[]));
        // All zero, all NaN, mismatched lengths, many series.
        let zero = vec![("z".to_string(), vec![0.0; 11], None)];
        assert_well_formed(&force_time_svg("zero", &t, &zero, &[]));
        let nan = vec![("n".to_string(), vec![f64::NAN; 11], Some(f64::NAN))];
        assert_well_formed(&force_time_svg("nan", &t, &nan, &[]));
        let short = vec![("s".to_string(), vec![1.0, 2.0], None)];
        assert_well_formed(&force_time_svg("short", &t, &short, &[]));
        let huge = vec![("h".to_string(), vec![-f64::MAX, f64::MAX, 0.0], Some(f64::MAX))];
        assert_well_formed(&force_time_svg("huge", &[0.0, 1.0, 2.0], &huge, &[]));
        let many: Vec<_> = (0..40).map(|i| (format!("c{i}"), vec![i as f64; 11], Some(50.0))).collect();
        assert_well_formed(&force_time_svg("many", &t, &many, &[]));
        let t_nan = vec![f64::NAN, 0.1, 0.2];
        let s3 = vec![("q".to_string(), vec![1.0, 2.0, 3.0], None)];
        assert_well_formed(&force_time_svg("tnan", &t_nan, &s3, &[]));
    }

    /// Every element of an SVG parsed as XML, with every numeric
    /// attribute checked finite.
    fn parse_svg(svg: &str) -> roxmltree::Document<'_> {
        let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not XML: {e}"));
        for n in doc.descendants().filter(|n| n.is_element()) {
            for a in n.attributes() {
                if ["x", "y", "x1", "y1", "x2", "y2", "cx", "cy", "r", "width", "height", "offset", "font-size"]
                    .contains(&a.name())
                {
                    let v: f64 = a.value().parse().unwrap_or_else(|_| panic!("{}={:?}", a.name(), a.value()));
                    assert!(v.is_finite(), "{}={}", a.name(), a.value());
                }
            }
        }
        doc
    }

    fn texts_of<'a>(doc: &'a roxmltree::Document, class: &str) -> Vec<&'a str> {
        doc.descendants()
            .filter(|n| n.attribute("class").is_some_and(|c| c.split(' ').any(|w| w == class)))
            .filter_map(|n| n.text())
            .collect()
    }

    const NEO_CASE: &str = r#"
[[chorda]]
name = "N1"
kind = "neochord"
segments = [["PMP", "PL:8"]]
length_mm = 18.0
"#;

    #[test]
    fn valve_picture_structure() {
        let case = crate::case::parse(&format!("{CASE}{NEO_CASE}"), std::path::Path::new("t.toml")).expect("case");
        let net = Network::build(&case, Mode::Mechanical);
        let forces: Vec<f64> = (0..net.segments.len()).map(|k| 0.05 * (k + 1) as f64).collect();
        let frame = results::frame(&net, &net.ref_pos, &forces, 0.0, 110.0, 0.0);
        let svg = valve_svg_with(&net, &frame, "structure", &ValveOptions { node_labels: true });
        let doc = parse_svg(&svg);
        let legend = texts_of(&doc, "legend-entry");
        for want in ["neochord (PTFE)", "AL leaflet", "PL leaflet", "ruptured / cut", "papillary tip"] {
            assert!(legend.contains(&want), "legend lacks {want}: {legend:?}");
        }
        let ticks = texts_of(&doc, "u-tick");
        assert!(ticks.contains(&"0.02") && ticks.contains(&"0.1"), "{ticks:?}");
        // N1 at both ends.
        let ends: Vec<_> = doc
            .descendants()
            .filter(|n| n.attribute("class").is_some_and(|c| c.starts_with("neochord-end")))
            .map(|n| (n.attribute("class").unwrap().to_string(), n.text().unwrap_or("").to_string()))
            .collect();
        assert_eq!(ends.len(), 2, "{ends:?}");
        assert!(ends.iter().all(|(_, t)| t == "N1"));
        assert!(ends.iter().any(|(c, _)| c.ends_with("anchor")) && ends.iter().any(|(c, _)| c.ends_with("attachment")));
        // The neochord is black, not on the utilisation scale.
        assert!(doc.descendants().any(|n| n.has_tag_name("line") && n.attribute("stroke") == Some(NEO)));
        // Node labels AL:0..AL:10 and PL:0..PL:8.
        let nodes = texts_of(&doc, "node-label");
        assert_eq!(nodes.len(), 11 + 9);
        assert!(nodes.contains(&"AL:10") && nodes.contains(&"PL:0"));
        // Force values on the chordae; the ruptured one says so.
        let labels = texts_of(&doc, "chorda-label");
        assert!(labels.iter().any(|l| l.starts_with("A-basal ") && l.ends_with(" N")), "{labels:?}");
        assert!(labels.contains(&"P-marg ruptured"), "{labels:?}");
        // The footer names the chorda of the highest utilisation.
        let best = frame
            .chordae
            .iter()
            .filter(|c| !c.ruptured)
            .max_by(|a, b| a.utilisation.total_cmp(&b.utilisation))
            .unwrap();
        let cap = texts_of(&doc, "critical");
        assert_eq!(cap.len(), 1);
        assert!(cap[0].starts_with(&format!("most critical: {} at F/F*", best.name)), "{cap:?}");
        // Without the option there are no node labels.
        let plain = valve_svg(&net, &frame, "plain");
        assert!(texts_of(&parse_svg(&plain), "node-label").is_empty());
    }

    #[test]
    fn force_chart_is_scaled_to_the_forces() {
        let t: Vec<f64> = (0..51).map(|k| 0.02 * k as f64).collect();
        let wave = |a: f64| t.iter().map(|t| a * (std::f64::consts::PI * t).sin().max(0.0)).collect::<Vec<_>>();
        let series: Vec<(String, Vec<f64>, Option<f64>)> = (0..20)
            .map(|i| (format!("c{i}"), wave(0.1 + 0.03 * i as f64), Some(if i == 0 { 0.8 } else { 20.0 })))
            .collect();
        let events = vec![(0.3, "c3".to_string())];
        let svg = force_time_svg("twenty", &t, &series, &events);
        let doc = parse_svg(&svg);
        // Axis: the largest force is 0.67 N; F* 20 N is not on it.
        let yt: Vec<f64> = texts_of(&doc, "y-tick").iter().map(|v| v.parse().unwrap()).collect();
        let top = yt.iter().cloned().fold(0.0, f64::max);
        assert!((0.67..=1.0).contains(&top), "y axis to {top}");
        let above = texts_of(&doc, "critical-above");
        assert!(above.len() == 1 && above[0].contains("20.00 N (19 chordae)"), "{above:?}");
        // F* 0.8 N is within a quarter above the forces: drawn and labelled.
        assert_eq!(texts_of(&doc, "critical-label"), vec!["F* 0.80 N"]);
        // The rupture is marked at its time, with its chorda.
        let r = texts_of(&doc, "rupture-label");
        assert!(r.len() == 1 && r[0].starts_with("c3 ruptured"), "{r:?}");
        // 20 series, 20 distinct colours.
        let colours: std::collections::HashSet<&str> =
            doc.descendants().filter(|n| n.has_tag_name("path")).filter_map(|n| n.attribute("stroke")).collect();
        assert_eq!(colours.len(), 20);
        assert_eq!(texts_of(&doc, "legend-entry").len(), 20 + 2);
    }
}
