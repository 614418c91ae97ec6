//! Tests of the pictures: well-formed XML with finite numbers, every part
//! of the valve picture present, the utilisation scale, round axes, and the
//! force chart's scaling, legend and markers.

use super::axis::nice_axis;
use super::chart::force_time_svg;
use super::scale::{GREY, NEO, OVER, U_STOPS, hex, u_pos, utilisation_colour};
use super::valve::{ValveOptions, valve_svg, valve_svg_with};
use crate::Vec2;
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
    let best =
        frame.chordae.iter().filter(|c| !c.ruptured).max_by(|a, b| a.utilisation.total_cmp(&b.utilisation)).unwrap();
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
