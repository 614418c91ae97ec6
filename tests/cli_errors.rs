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
            "chorda[1] (B)",
            "strength",
            "unknown field",
        ),
        ("missing name", BASE.replace("name = \"bad\"\n", ""), "(file)", "", "missing field `name`"),
        (
            "point that does not exist",
            BASE.replace("[\"PMA\", \"AL:10\"]", "[\"PMA\", \"AL:12\"]"),
            "chorda[0] (M).segments[0][1]",
            "AL:12",
            "AL has nodes 0 to 10",
        ),
        (
            "unknown papillary tip",
            BASE.replace("[\"PMA\", \"AL:10\"]", "[\"PMX\", \"AL:10\"]"),
            "chorda[0] (M).segments[0][0]",
            "PMX",
            "not a papillary tip",
        ),
        (
            "non-finite pressure",
            format!("{BASE}[pressure]\npeak_mmhg = nan\n"),
            "pressure.peak_mmhg",
            "peak_mmhg",
            "not a finite number",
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
            "chorda[0] (M).cross_section_mm2",
            "cross_section_mm2",
            "[0.01, 20] mm²",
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
            "chorda[1] (C).segments[2]",
            "segments = [[\"PMA\", \"a\"]",
            "cycle",
        ),
        (
            "part not connected to any end",
            format!(
                "{BASE}[[chorda]]\nname = \"D\"\nkind = \"basal\"\ninner_mm = {{ a = [0.0, -15.0], b = [1.0, -12.0], c = [2.0, -10.0] }}\nsegments = [[\"PMA\", \"AL:5\"], [\"a\", \"b\"], [\"b\", \"c\"], [\"c\", \"a\"]]\ncross_section_mm2 = 1.0\n"
            ),
            "chorda[1] (D)",
            "",
            "chorda",
        ),
        (
            "dangling inner node",
            format!(
                "{BASE}[[chorda]]\nname = \"E\"\nkind = \"basal\"\ninner_mm = {{ a = [0.0, -15.0] }}\nsegments = [[\"PMA\", \"a\"]]\ncross_section_mm2 = 1.0\n"
            ),
            "chorda[1] (E).inner_mm.a",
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
            "chorda[1] (N1).length_mm",
            "[[chorda]]\nname = \"N1\"",
            "length_mm",
        ),
        (
            "duplicate chorda name",
            format!(
                "{BASE}[[chorda]]\nname = \"M\"\nkind = \"marginal\"\nsegments = [[\"PMA\", \"AL:9\"]]\ncross_section_mm2 = 0.4\n"
            ),
            "chorda[1] (M).name",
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
            "chorda[0] (M).law",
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
            "unknown variant `fem`, expected one of `converged`, `links`, `iga`",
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
            "a rod degree with the link chain",
            format!("{BASE}[leaflet]\nmodel = \"links\"\ndegree = 3\n"),
            "leaflet.degree",
            "degree = 3",
            "needs leaflet.model = \"converged\" or \"iga\"",
        ),
        (
            "rest lengths do not match segments",
            BASE.replace("cross_section_mm2 = 0.4", "cross_section_mm2 = 0.4\nrest_mm = [10.0, 12.0]"),
            "chorda[0] (M).rest_mm",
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
    assert_eq!(o.status.code(), Some(3));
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

/// The reference valve with `edit` applied to its text.
fn intact_with(edit: impl Fn(&str) -> String) -> String {
    edit(&std::fs::read_to_string(problems().join("intact.toml")).unwrap())
}

/// Runs `check` on `text`; (exit code, stderr).
fn check_text(dir: &std::path::Path, name: &str, text: &str) -> (Option<i32>, String) {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    let o = run(&["check", p.to_str().unwrap()]);
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn unit_slips_are_refused_with_a_hint_and_borderline_values_warned() {
    let dir = scratch("cli_errors_units");
    // The whole geometry in cm.
    let cm = intact_with(|t| {
        t.lines()
            .map(|l| {
                if l.starts_with("points_mm") || l.starts_with("PM") || l.contains("inner_mm") {
                    let mut out = String::new();
                    let mut num = String::new();
                    for ch in l.chars().chain(std::iter::once(' ')) {
                        if ch.is_ascii_digit() || ch == '.' || (ch == '-' && num.is_empty()) {
                            num.push(ch);
                        } else {
                            if let Ok(v) = num.parse::<f64>() {
                                out.push_str(&format!("{:.4}", v / 10.0));
                            } else {
                                out.push_str(&num);
                            }
                            num.clear();
                            out.push(ch);
                        }
                    }
                    out.trim_end().to_string()
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    });
    let (code, err) = check_text(&dir, "cm.toml", &cm);
    assert_eq!(code, Some(2), "{err}");
    for needle in ["leaflet.AL.points_mm", "AL length 2.35", "expected 6 to 60 mm", "cm", "annulus", "papillary.PMA"] {
        assert!(err.contains(needle), "{needle:?} not in {err}");
    }
    // A kPa pressure.
    let (code, err) = check_text(&dir, "kpa.toml", &format!("{BASE}[pressure]\npeak_mmhg = 16.7\n"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("pressure.peak_mmhg") && err.contains("kPa") && err.contains("125 mmHg"), "{err}");
    // Plan lengths and a neochord in cm.
    let (code, err) = check_text(
        &dir,
        "len.toml",
        &format!("{BASE}[plan]\nattach = [\"AL:9\"]\nanchor = [\"PMA\"]\nlength_mm = [1.0, 3.0]\n"),
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("plan.length_mm") && err.contains("cm"), "{err}");
    let (code, err) = check_text(
        &dir,
        "neo.toml",
        &format!(
            "{BASE}[[chorda]]\nname = \"N1\"\nkind = \"neochord\"\nsegments = [[\"PMA\", \"AL:9\"]]\nlength_mm = 1.8\n"
        ),
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("chorda[1] (N1).length_mm") && err.contains("1.8") && err.contains("18.0 mm"), "{err}");
    // Borderline: one warning line, and the case stays valid.
    let (code, err) = check_text(&dir, "warn.toml", &format!("{BASE}[pressure]\npeak_mmhg = 250.0\n"));
    assert_eq!(code, Some(0), "{err}");
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning: ")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(warnings[0].contains("pressure.peak_mmhg") && warnings[0].contains("250"), "{err}");
    // --quiet silences it.
    let p = dir.join("warn.toml");
    let o = run(&["check", p.to_str().unwrap(), "--quiet"]);
    assert!(o.stderr.is_empty());
}

#[test]
fn misspelt_fields_missing_sections_and_named_chordae() {
    let dir = scratch("cli_errors_hints");
    let (code, err) = check_text(&dir, "typo.toml", &format!("{BASE}[pressur]\npeak_mmhg = 100.0\n"));
    assert_eq!(code, Some(2));
    assert!(err.contains("did you mean `pressure`?"), "{err}");
    let (code, err) = check_text(&dir, "typo2.toml", &BASE.replace("cross_section_mm2", "cross_section_mm"));
    assert_eq!(code, Some(2));
    assert!(err.contains("did you mean `cross_section_mm2`?") && err.contains("chorda[0] (M)"), "{err}");
    let (code, err) = check_text(&dir, "typo3.toml", &BASE.replace("[\"PMA\", \"AL:10\"]", "[\"PMB\", \"AL:10\"]"));
    assert_eq!(code, Some(2));
    assert!(err.contains("did you mean `PMA`?"), "{err}");
    // A missing section names the line where it belongs.
    let text = BASE.replace("[papillary]\nPMA = [-3.0, -27.0]\nPMP = [7.0, -27.0]\n", "");
    let (code, err) = check_text(&dir, "nopap.toml", &text);
    assert_eq!(code, Some(2));
    let line = text[..text.find("[[chorda]]").unwrap()].matches('\n').count() + 1;
    assert!(err.contains(&format!("nopap.toml:{line}:")) && err.contains("[papillary]"), "{err}");
    // An error deep in a chorda names it by index and name.
    let intact = intact_with(|t| t.replacen("[\"b\", \"AL:4\"]", "[\"b\", \"AL:40\"]", 1));
    let (code, err) = check_text(&dir, "deep.toml", &intact);
    assert_eq!(code, Some(2));
    assert!(err.contains("chorda[4] (A-basal).segments[2][1]"), "{err}");
}

#[test]
fn limits_and_absurd_numbers_are_refused_before_any_work() {
    let dir = scratch("cli_errors_limits");
    let t0 = std::time::Instant::now();
    let cases: Vec<(&str, String, &str)> = vec![
        ("subnormal", format!("{BASE}[pressure]\npeak_mmhg = 1e-310\n"), "pressure.peak_mmhg"),
        (
            "nan in a sub-table",
            format!("{BASE}[plan]\nattach = [\"AL:9\"]\nanchor = [\"PMA\"]\nweights = {{ peak = nan }}\n"),
            "plan.weights.peak",
        ),
        ("inf in an unknown table", format!("{BASE}[colour]\nred = inf\n"), "colour.red"),
        ("huge number", BASE.replace("cross_section_mm2 = 0.4", "cross_section_mm2 = 1e308"), "cross_section_mm2"),
        ("too many links", BASE.replace("[leaflet.AL]\n", "[leaflet.AL]\nlinks = 5000\n"), "1 to 24 links"),
        (
            "long array",
            BASE.replace(
                "[[-14.0, 0.0], [-4.0, -4.0], [3.0, -9.0]]",
                &format!("[{}]", vec!["[-14.0, 0.0]"; 20_000].join(", ")),
            ),
            "limit is 2000",
        ),
        ("huge name", BASE.replace("name = \"M\"", &format!("name = \"{}\"", "M".repeat(5000))), "limit is 64"),
        (
            "too many layouts",
            format!(
                "{BASE}[plan]\nmax_neochordae = 8\nattach = [{}]\nanchor = [\"PMA\", \"PMP\"]\n",
                (1..=10).map(|k| format!("\"AL:{k}\"")).collect::<Vec<_>>().join(", ")
            ),
            "layouts",
        ),
    ];
    for (label, text, needle) in cases {
        let (code, err) = check_text(&dir, &format!("{}.toml", label.replace(' ', "-")), &text);
        assert_eq!(code, Some(2), "{label}: {err}");
        assert!(err.contains(needle), "{label}: {needle:?} not in {err}");
    }
    // A file over the size limit (and /dev/zero) is refused, not read.
    let big = dir.join("big.toml");
    std::fs::write(&big, vec![b'#'; 2 << 20]).unwrap();
    let o = run(&["check", big.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    #[cfg(unix)]
    {
        let o = run(&["check", "/dev/zero"]);
        assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert!(t0.elapsed().as_secs_f64() < 10.0);
}
