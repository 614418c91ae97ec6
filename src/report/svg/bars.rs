//! Grouped bars of a force per leaflet node: the force along the margin
//! (the seed paper's Fig. 13).

use super::axis::{nice_axis, tick_label};
use super::markup::{c, esc, q, short_title};
use crate::Real;
use std::fmt::Write;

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
