//! The line chart engine: series of samples against time on round axes
//! with grid and ticks, critical-force lines (or the note of those above
//! the scale), rupture markers and the legend; the force-time and the
//! general line chart are drawn by it.

use super::axis::{nice_axis, tick_label};
use super::labels::label;
use super::markup::{c, esc, q, short_title};
use super::scale::{OVER, series_style};
use crate::Real;
use std::fmt::Write;

/// Chart size, px.
const CHART_W: Real = 800.0;
const CHART_H: Real = 480.0;
/// Chart plot area, px (left, top, right, bottom).
const CHART_BOX: [Real; 4] = [80.0, 50.0, 610.0, 420.0];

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
