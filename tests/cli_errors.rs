//! Bad input from the outside: every invalid situation of case-format.md is
//! refused with exit code 2, a message naming the file, the field and the
//! line, no panic, and no output file created or truncated.

mod common;

use common::*;

const BASE: &str = r#"format = 1
name = "bad"
[leaflet.AL]
points_mm = [[-14.0, 0.0], [-4.0, -4.0], [3.0, -9.0]]
[leaflet.PL]
points_mm = [[15.0, 0.0], [9.0, -5.0], [5.0, -9.0]]
[papillary]
PMA = [-3.0, -27.0]
PMP = [7.0, -27.0]
[[chorda]]
name = "M"
kind = "marginal"
segments = [["PMA", "AL:10"]]
cross_section_mm2 = 0.4
"#;

/// (label, case text, field path expected in the message, text marking the
/// expected line, further text expected in the message).
fn cases() -> Vec<(&'static str, String, &'static str, &'static str, &'static str)> {
    vec![
        ("unknown top-level field", format!("{BASE}colour = \"red\"\n"), "colour", "colour", "unknown field"),
        (
            "unknown chorda field",
            format!(
                "{BASE}[[chorda]]\nname = \"B\"\nkind = \"basal\"\nsegments = [[\"PMP\", \"PL:3\"]]\ncross_section_mm2 = 1.0\nstrength = 3\n"
            ),
            "chorda[1]",
            "strength",
            "unknown field",
        ),
        ("missing name", BASE.replace("name = \"bad\"\n", ""), "(file)", "", "missing field `name`"),
        (
            "point that does not exist",
            BASE.replace("[\"PMA\", \"AL:10\"]", "[\"PMA\", \"AL:12\"]"),
            "chorda[0].segments[0][1]",
            "AL:12",
            "AL has nodes 0 to 10",
        ),
        (
            "unknown papillary tip",
            BASE.replace("[\"PMA\", \"AL:10\"]", "[\"PMX\", \"AL:10\"]"),
            "chorda[0].segments[0][0]",
            "PMX",
            "not a papillary tip",
        ),
        (
            "non-finite pressure",
            format!("{BASE}[pressure]\npeak_mmhg = nan\n"),
            "pressure.peak_mmhg",
            "peak_mmhg",
            "non-finite",
        ),
        (
            "pressure out of range",
            format!("{BASE}[pressure]\npeak_mmhg = 900.0\n"),
            "pressure.peak_mmhg",
            "peak_mmhg",
            "[0, 400] mmHg",
        ),
        (
            "cross-section out of range",
            BASE.replace("cross_section_mm2 = 0.4", "cross_section_mm2 = 50.0"),
            "chorda[0].cross_section_mm2",
            "cross_section_mm2",
            "(0, 20] mm²",
        ),
        (
            "coordinate out of range",
            BASE.replace("PMP = [7.0, -27.0]", "PMP = [7.0, -2700.0]"),
            "papillary.PMP[1]",
            "PMP =",
            "[-200, 200] mm",
        ),
        (
            "cycle in a chorda",
            format!(
                "{BASE}[[chorda]]\nname = \"C\"\nkind = \"basal\"\ninner_mm = {{ a = [0.0, -15.0], b = [1.0, -12.0] }}\nsegments = [[\"PMA\", \"a\"], [\"a\", \"b\"], [\"b\", \"PMA\"], [\"b\", \"AL:5\"]]\ncross_section_mm2 = 1.0\n"
            ),
            "chorda[1].segments[2]",
            "segments = [[\"PMA\", \"a\"]",
            "cycle",
        ),
        (
            "part not connected to any end",
            format!(
                "{BASE}[[chorda]]\nname = \"D\"\nkind = \"basal\"\ninner_mm = {{ a = [0.0, -15.0], b = [1.0, -12.0], c = [2.0, -10.0] }}\nsegments = [[\"PMA\", \"AL:5\"], [\"a\", \"b\"], [\"b\", \"c\"], [\"c\", \"a\"]]\ncross_section_mm2 = 1.0\n"
            ),
            "chorda[1]",
            "",
            "chorda",
        ),
        (
            "dangling inner node",
            format!(
                "{BASE}[[chorda]]\nname = \"E\"\nkind = \"basal\"\ninner_mm = {{ a = [0.0, -15.0] }}\nsegments = [[\"PMA\", \"a\"]]\ncross_section_mm2 = 1.0\n"
            ),
            "chorda[1].inner_mm.a",
            "inner_mm",
            "single segment",
        ),
        (
            "wrong type",
            BASE.replace("[leaflet.AL]\n", "[leaflet.AL]\nlinks = \"ten\"\n"),
            "leaflet.AL.links",
            "links",
            "invalid type",
        ),
        ("TOML syntax error", format!("{BASE}[pressure\npeak_mmhg = 100.0\n"), "", "[pressure", ""),
        (
            "neochord without length",
            format!("{BASE}[[chorda]]\nname = \"N1\"\nkind = \"neochord\"\nsegments = [[\"PMA\", \"AL:9\"]]\n"),
            "chorda[1].length_mm",
            "[[chorda]]\nname = \"N1\"",
            "length_mm",
        ),
        (
            "duplicate chorda name",
            format!(
                "{BASE}[[chorda]]\nname = \"M\"\nkind = \"marginal\"\nsegments = [[\"PMA\", \"AL:9\"]]\ncross_section_mm2 = 0.4\n"
            ),
            "chorda[1].name",
            "name = \"M\"\nkind = \"marginal\"\nsegments = [[\"PMA\", \"AL:9\"]]",
            "used twice",
        ),
        (
            "one-point leaflet",
            BASE.replace("[[15.0, 0.0], [9.0, -5.0], [5.0, -9.0]]", "[[15.0, 0.0]]"),
            "leaflet.PL.points_mm",
            "[[15.0, 0.0]]",
            "at least 2",
        ),
        (
            "plan attaches to the hinge",
            format!("{BASE}[plan]\nattach = [\"AL:0\"]\nanchor = [\"PMA\"]\n"),
            "plan.attach[0]",
            "attach",
            "hinge",
        ),
        (
            "track of an unknown point",
            format!("{BASE}[motion.track.PMZ]\nt_s = [0.0]\nxy_mm = [[0.0, -27.0]]\n"),
            "motion.track.PMZ",
            "[motion.track.PMZ]",
            "no such point",
        ),
        (
            "unknown law",
            BASE.replace("cross_section_mm2 = 0.4", "cross_section_mm2 = 0.4\nlaw = \"hooke\""),
            "chorda[0].law",
            "law = ",
            "unknown variant",
        ),
        (
            "isogeometric degree below 2",
            format!("{BASE}[leaflet]\nmodel = \"iga\"\ndegree = 1\n"),
            "leaflet.degree",
            "degree = 1",
            "expected a degree from 2 to 6",
        ),
        (
            "isogeometric degree above the maximum",
            format!("{BASE}[leaflet]\nmodel = \"iga\"\ndegree = 7\n"),
            "leaflet.degree",
            "degree = 7",
            "expected a degree from 2 to 6",
        ),
        (
            "unknown leaflet model",
            format!("{BASE}[leaflet]\nmodel = \"fem\"\n"),
            "leaflet.model",
            "model = ",
            "unknown variant `fem`, expected `links` or `iga`",
        ),
        (
            "no isogeometric elements",
            format!("{BASE}[leaflet]\nmodel = \"iga\"\nelements = 0\n"),
            "leaflet.elements",
            "elements = 0",
            "expected 1 to 200 elements",
        ),
        (
            "too many elements on one leaflet",
            BASE.replace("[leaflet.PL]\n", "elements = 500\n[leaflet.PL]\n") + "[leaflet]\nmodel = \"iga\"\n",
            "leaflet.AL.elements",
            "elements = 500",
            "expected 1 to 200 elements",
        ),
        (
            "a mesh without the isogeometric model",
            format!("{BASE}[leaflet]\ndegree = 3\n"),
            "leaflet.degree",
            "degree = 3",
            "needs leaflet.model = \"iga\"",
        ),
        (
            "rest lengths do not match segments",
            BASE.replace("cross_section_mm2 = 0.4", "cross_section_mm2 = 0.4\nrest_mm = [10.0, 12.0]"),
            "chorda[0].rest_mm",
            "rest_mm",
            "2 rest lengths for 1 segments",
        ),
    ]
}

fn line_of(text: &str, marker: &str) -> Option<usize> {
    if marker.is_empty() {
        return None;
    }
    let at = text.find(marker).unwrap_or_else(|| panic!("marker {marker:?} not in text"));
    Some(text[..at].matches('\n').count() + 1)
}

#[test]
fn malformed_cases_are_refused_with_field_and_line() {
    let dir = scratch("cli_errors");
    for (k, (label, text, field, marker, extra)) in cases().into_iter().enumerate() {
        let case = dir.join(format!("bad{k}.toml"));
        std::fs::write(&case, &text).unwrap();
        let case_s = case.to_str().unwrap();
        for cmd in [&["check", case_s][..], &["simulate", case_s, "--mode", "kinematic"][..]] {
            // An existing output file must survive untouched.
            let out = dir.join(format!("out{k}.json"));
            std::fs::write(&out, "KEEP").unwrap();
            let mut args = cmd.to_vec();
            let out_s = out.to_str().unwrap().to_string();
            args.extend(["--json", &out_s]);
            let o = run(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{label}: exit code; stderr: {err}");
            assert!(!err.contains("panicked"), "{label}: panic: {err}");
            assert!(err.contains(case_s), "{label}: file not named: {err}");
            assert!(err.contains(field), "{label}: field {field:?} not named: {err}");
            assert!(err.contains(extra), "{label}: {extra:?} not said: {err}");
            if let Some(line) = line_of(&text, marker) {
                assert!(err.contains(&format!("{case_s}:{line}:")), "{label}: line {line} not named: {err}");
            }
            assert_eq!(std::fs::read_to_string(&out).unwrap(), "KEEP", "{label}: output touched");
            // A new output file is not created either.
            let fresh = dir.join(format!("fresh{k}.json"));
            let mut args = cmd.to_vec();
            let fresh_s = fresh.to_str().unwrap().to_string();
            args.extend(["--json", &fresh_s]);
            let o = run(&args);
            assert_eq!(o.status.code(), Some(2));
            assert!(!fresh.exists(), "{label}: output created");
        }
    }
}

#[test]
fn missing_case_file_is_an_input_error() {
    let o = run(&["check", "/nonexistent/case.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("/nonexistent/case.toml") && err.contains("cannot read"), "{err}");
}

#[test]
fn kinematic_json_on_stdout_is_parseable() {
    let case = problems().join("intact.toml");
    let o = run(&["simulate", case.to_str().unwrap(), "--mode", "kinematic", "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON only");
    assert_eq!(v["status"], "converged");
    assert_eq!(v["mode"], "kinematic");
    let f = &v["frames"][0];
    assert!(f["residual_n"].as_f64().unwrap() < 1e-9);
    assert!(f["points"]["A-basal/b"].is_array());
    // At the reference geometry every native chorda is at zero stress.
    for c in f["chordae"].as_array().unwrap() {
        assert!(c["force_n"].as_f64().unwrap().abs() < 1e-9);
        assert!(c["critical_n"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn check_json_lists_derived_quantities() {
    let case = problems().join("intact.toml");
    let o = run(&["check", case.to_str().unwrap(), "--json", "-"]);
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["points"].as_object().unwrap().len(), 11 + 9 + 2 + 2);
    assert_eq!(v["leaflets"]["AL"]["link_stiffness_n_per_mm"].as_array().unwrap().len(), 10);
    assert_eq!(v["leaflets"]["PL"]["bending_stiffness_nmm_per_rad"].as_array().unwrap().len(), 7);
    let basal = v["chordae"].as_array().unwrap().iter().find(|c| c["name"] == "A-basal").unwrap();
    assert_eq!(basal["segments"].as_array().unwrap().len(), 4);
    assert!((basal["critical_n"].as_f64().unwrap() - 69.0 * 0.149 * 1.5).abs() < 1e-9);
}
