//! `chordplan new` from outside: cases built from echo measurements over a
//! grid of plausible inputs pass `check`, simulate to a competent valve when
//! every chorda is intact, and flail (or prolapse) when the marginal chordae
//! of a leaflet are ruptured; the edge names resolve; bad input is refused.

mod common;
use common::*;
use serde_json::Value;
use std::path::Path;

fn new(dir: &Path, name: &str, args: &[&str]) -> (std::process::Output, std::path::PathBuf) {
    let out = dir.join(format!("{name}.toml"));
    let mut a = vec!["new", "--name", name, "-o", out.to_str().unwrap()];
    a.extend_from_slice(args);
    (run(&a), out)
}

/// (status, coaptation, prolapse) of a mechanical solve from the JSON.
fn simulate(case: &Path) -> (String, f64, f64) {
    let r = run(&["simulate", case.to_str().unwrap(), "--json", "-"]);
    let v: Value = serde_json::from_slice(&r.stdout).unwrap_or_else(|e| panic!("{e}: {:?}", r));
    let st = v["status"].as_str().unwrap().to_string();
    let s = &v["summary"];
    (st, s["coaptation_mm"].as_f64().unwrap_or(f64::NAN), s["prolapse_mm"].as_f64().unwrap_or(f64::NAN))
}

fn pathological((st, _, prolapse): &(String, f64, f64)) -> bool {
    st == "flail" || (st == "converged" && *prolapse >= 2.0)
}

#[test]
fn grid_of_echo_inputs() {
    let dir = scratch("echo-grid");
    let (mut built, mut refused, mut warned) = (0, 0, 0);
    for d in [24.0, 26.0, 28.0, 30.0, 32.0] {
        for al in [18.0, 22.0, 26.0] {
            for pl in [10.0, 13.0, 16.0] {
                let name = format!("g{d}-{al}-{pl}");
                let args = ["--annulus-mm", &d.to_string(), "--al-mm", &al.to_string(), "--pl-mm", &pl.to_string()];
                let (r, path) = new(&dir, &name, &args);
                let err = String::from_utf8_lossy(&r.stderr).to_string();
                if r.status.code() == Some(2) {
                    // Refused only when the leaflets are short for the
                    // annulus: two 4.5 mm zones plus at most twice the 4 mm
                    // tenting of length spent going down.
                    assert!(err.contains("cannot close"), "{name}: {err}");
                    assert!(al + pl < d - 1.0 + 2.0 * 4.5 + 2.0 * 4.0, "{name} refused with enough leaflet: {err}");
                    assert!(!path.exists(), "{name}: nothing written when refused");
                    refused += 1;
                    continue;
                }
                assert_eq!(r.status.code(), Some(0), "{name}: {err}");
                built += 1;
                let c = run(&["check", path.to_str().unwrap()]);
                assert!(c.status.success(), "{name}: check: {}", String::from_utf8_lossy(&c.stderr));
                let intact = simulate(&path);
                let competent = intact.0 == "converged" && intact.1 >= 4.0 && intact.2 < 2.0;
                if !competent {
                    // Never silently: `new` said so, with the same numbers.
                    assert!(err.contains("not competent"), "{name}: intact {intact:?} without a warning: {err}");
                    assert!(err.contains(&format!("{:.2} mm", intact.1)), "{name}: {err}");
                    warned += 1;
                    continue;
                }
                for leaflet in ["AL", "PL"] {
                    let group = format!("{leaflet}:marginal");
                    let (r, p) =
                        new(&dir, &format!("{name}-{leaflet}"), &[&args[..], &["--ruptured", &group]].concat());
                    assert!(r.status.success(), "{name} {group}: {}", String::from_utf8_lossy(&r.stderr));
                    let res = simulate(&p);
                    assert!(pathological(&res), "{name}: marginal chordae of {leaflet} ruptured: {res:?}");
                }
            }
        }
    }
    eprintln!("grid: {built} built ({warned} not competent intact, said so), {refused} refused");
    assert!(built >= 12 && warned <= 2, "{built} built, {warned} incompetent");
}

/// The default case: competent intact; elongated anterior marginal chordae
/// lose the coaptation; a planned repair of the ruptured posterior
/// marginals is feasible.
#[test]
fn default_case_pathologies_and_plan() {
    let dir = scratch("echo-default");
    let (r, intact) = new(&dir, "intact", &[]);
    assert!(r.status.success());
    assert!(!String::from_utf8_lossy(&r.stderr).contains("warning"), "{}", String::from_utf8_lossy(&r.stderr));
    let (st, coapt, prolapse) = simulate(&intact);
    assert!(st == "converged" && coapt >= 4.0 && prolapse < 2.0, "{st} {coapt} {prolapse}");

    let (_, el) = new(&dir, "elongated", &["--elongated", "AL:marginal=4"]);
    let text = std::fs::read_to_string(&el).unwrap();
    assert_eq!(text.matches("measured (--elongated): 4 mm longer").count(), 3, "{text}");
    let (st, coapt, _) = simulate(&el);
    assert!(st == "flail" || coapt < 4.0, "elongated AL marginals still competent: {st} {coapt}");

    let (_, pl) = new(&dir, "pl", &["--ruptured", "PL:marginal"]);
    let r = run(&["plan", pl.to_str().unwrap(), "--json", "-", "--top", "3"]);
    let v: Value = serde_json::from_slice(&r.stdout).unwrap();
    let best = &v["plans"][0];
    assert_eq!(best["feasible"], true, "{best}");
    assert!(best["neochordae"].as_array().is_some_and(|n| !n.is_empty()), "{best}");
    // The walkthrough of docs/new-case.md: its valve is flail before repair,
    // and the plan of the valve as it is is listed with its status and no
    // numbers (it once made the whole JSON non-finite: exit 1, no plan).
    let (_, p17) =
        new(&dir, "p17", &["--annulus-mm", "27", "--al-mm", "24", "--pl-mm", "15", "--ruptured", "PL:marginal"]);
    let r = run(&["plan", p17.to_str().unwrap(), "--json", "-", "--samples", "0", "--top", "20"]);
    assert_eq!(r.status.code(), Some(0), "{}", String::from_utf8_lossy(&r.stderr));
    let v: Value = serde_json::from_slice(&r.stdout).unwrap();
    let plans = v["plans"].as_array().unwrap();
    let as_is = plans.iter().find(|p| p["neochordae"].as_array().is_some_and(|n| n.is_empty())).unwrap();
    assert_eq!(as_is["status"], "flail", "{as_is}");
    assert!(as_is.get("peak_force_n").is_none() && as_is["feasible"] == false, "{as_is}");
    assert!(plans[0]["peak_force_n"].as_f64().is_some_and(f64::is_finite));
}

/// Edge names in the written [plan] resolve to the zone nodes, and check
/// reports the mapping; measured papillary tips and thickness land in the
/// file with `measured` comments.
#[test]
fn written_file_names_and_sources() {
    let dir = scratch("echo-names");
    let (r, p) = new(
        &dir,
        "m",
        &[
            "--pma-mm=-5,-25",
            "--pmp-mm",
            "7,-24",
            "--al-thickness-mm",
            "1.2",
            "--tissue",
            "disease",
            "--peak-mmhg",
            "120",
        ],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("PMA = [-5.000, -25.000]   # measured (--pma-mm"), "{text}");
    assert!(text.contains("thickness_mm = 1.200            # measured (--al-thickness-mm)"));
    assert!(text.contains("peak_mmhg = 120.0"));
    assert_eq!(text.matches("tissue = \"disease\"").count(), 9);
    let c = run(&["check", p.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&c.stdout);
    assert!(out.contains("name AL:edge -> AL:10 (0.00 mm from the free edge)"), "{out}");
    assert!(out.contains("name PL:edge -> PL:8"), "{out}");
    let j = run(&["check", p.to_str().unwrap(), "--json", "-"]);
    let v: Value = serde_json::from_slice(&j.stdout).unwrap();
    let names = v["node_names"].as_array().unwrap();
    assert!(
        names.iter().any(|n| n["name"] == "PL:edge" && n["node"] == "PL:8" && n["from_edge_mm"] == 0.0),
        "{names:?}"
    );
}

#[test]
fn bad_echo_input_is_refused_naming_the_option() {
    let dir = scratch("echo-bad");
    for (args, want) in [
        (vec!["--annulus-mm", "3.0"], "--annulus-mm = 3"),
        (vec!["--al-mm", "2.3"], "--al-mm = 2.3"),
        (vec!["--peak-mmhg", "14.7"], "--peak-mmhg = 14.7"),
        (vec!["--al-angle-deg", "25"], "both leaflet angles"),
        (vec!["--ruptured", "P-marg-7"], "P-marg-7: no such chorda"),
        (vec!["--elongated", "PL:marginal"], "expected NAME=MM"),
        (vec!["--pma-mm", "4"], "expected X,Y"),
        (vec!["--pl-marginal", "9"], "--pl-marginal 9"),
    ] {
        let (r, p) = new(&dir, "bad", &args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!p.exists());
    }
}
