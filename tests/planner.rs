//! The planner from the outside: ranked plans, re-evaluation through
//! compare, determinism over thread counts, brute force, windows, the
//! regression bench.

mod common;

use common::*;
use serde_json::Value;
use std::path::Path;

fn json_of(args: &[&str]) -> (Option<i32>, Value) {
    let o = run(args);
    let v = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stderr)));
    (o.status.code(), v)
}

fn layouts_toml(plans: &[&Value]) -> String {
    let mut s = String::new();
    for (i, p) in plans.iter().enumerate() {
        s.push_str(&format!("[[layout]]\nname = \"plan{}\"\nneochordae = [", i + 1));
        let neos: Vec<String> = p["neochordae"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| {
                format!(
                    "{{ anchor = {}, attach = {}, length_mm = {:?} }}",
                    n["anchor"],
                    n["attach"],
                    n["length_mm"].as_f64().unwrap()
                )
            })
            .collect();
        s.push_str(&neos.join(", "));
        s.push_str("]\ncut = [");
        let cuts: Vec<String> = p["cut"].as_array().unwrap().iter().map(|c| c.to_string()).collect();
        s.push_str(&cuts.join(", "));
        s.push_str("]\n");
    }
    s
}

#[test]
fn top_plans_reevaluate_to_the_same_numbers_through_compare() {
    let dir = scratch("planner_compare");
    let case = problems().join("regurgitation-pl.toml");
    let (code, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-"]);
    assert_eq!(code, Some(0));
    let plans: Vec<&Value> = v["plans"].as_array().unwrap().iter().collect();
    assert!(plans.len() >= 5);
    assert_eq!(plans[0]["rank"], 1);
    assert_eq!(plans[0]["feasible"], true);
    assert!(v["layouts_evaluated"].as_u64().unwrap() >= 79);
    // Feasible plans come first and are sorted by peak force.
    let feas: Vec<bool> = plans.iter().map(|p| p["feasible"].as_bool().unwrap()).collect();
    assert!(feas.windows(2).all(|w| w[0] || !w[1]));
    let lay = dir.join("top.toml");
    std::fs::write(&lay, layouts_toml(&plans)).unwrap();
    let (code, c) = json_of(&["compare", case.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
    assert_eq!(code, Some(0));
    for (p, l) in plans.iter().zip(c["layouts"].as_array().unwrap()) {
        assert_eq!(l["status"], "converged");
        assert_eq!(l["feasible"], p["feasible"], "{p} vs {l}");
        for k in ["peak_force_n", "max_utilisation", "cv", "coaptation_mm", "prolapse_mm"] {
            let (a, b) = (p[k].as_f64().unwrap(), l[k].as_f64().unwrap());
            assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "{k}: plan {a} compare {b}");
        }
        assert_eq!(l["peak_chorda"], p["peak_chorda"]);
    }
}

#[test]
fn ranking_does_not_depend_on_the_thread_count() {
    let case = problems().join("regurgitation-pl.toml");
    let (_, a) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--threads", "1"]);
    let (_, b) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--threads", "2"]);
    assert_eq!(a["plans"], b["plans"]);
}

/// The planner's best is at least as good (within 0.5 %) as brute force
/// over a 0.25 mm length grid evaluated through `compare`.
#[test]
fn planner_beats_a_brute_force_grid_through_compare() {
    let dir = scratch("planner_grid");
    let case = problems().join("broken-marginal-al.toml");
    let (_, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-"]);
    let best = v["plans"][0]["peak_force_n"].as_f64().unwrap();
    let mut s = String::new();
    for anchor in ["PMA", "PMP"] {
        for attach in ["AL:8", "AL:9", "AL:10"] {
            for i in 0..=88 {
                let l = 8.0 + 0.25 * i as f64;
                s.push_str(&format!(
                    "[[layout]]\nname = \"{anchor}-{attach}-{l}\"\nneochordae = [{{ anchor = \"{anchor}\", attach = \"{attach}\", length_mm = {l:?} }}]\n"
                ));
            }
        }
    }
    s.push_str("[[layout]]\nname = \"none\"\n");
    let lay = dir.join("grid.toml");
    std::fs::write(&lay, s).unwrap();
    let (code, c) = json_of(&["compare", case.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
    assert_eq!(code, Some(0));
    let grid_best = c["layouts"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| l["feasible"] == true)
        .map(|l| l["peak_force_n"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(c["layouts"].as_array().unwrap().len(), 6 * 89 + 1);
    assert!(best <= grid_best * 1.005, "planner {best} vs grid {grid_best}");
}

#[test]
fn single_neochord_window_bounds_feasibility() {
    let dir = scratch("planner_window");
    let case = problems().join("broken-marginal-al.toml");
    let (_, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-"]);
    let p = &v["plans"][0];
    let w = p["length_window_mm"].as_array().unwrap();
    let (lo, hi) = (w[0].as_f64().unwrap(), w[1].as_f64().unwrap());
    let l = p["neochordae"][0]["length_mm"].as_f64().unwrap();
    assert!(lo <= l && l <= hi);
    let n = &p["neochordae"][0];
    let mut s = String::new();
    for (name, x) in [("inside-lo", lo + 0.02), ("inside-hi", hi - 0.02), ("outside-lo", lo - 0.05)] {
        if x > 8.0 {
            s.push_str(&format!(
                "[[layout]]\nname = \"{name}\"\nneochordae = [{{ anchor = {}, attach = {}, length_mm = {x:?} }}]\n",
                n["anchor"], n["attach"]
            ));
        }
    }
    let lay = dir.join("w.toml");
    std::fs::write(&lay, s).unwrap();
    let (_, c) = json_of(&["compare", case.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
    for l in c["layouts"].as_array().unwrap() {
        let inside = l["name"].as_str().unwrap().starts_with("inside");
        assert_eq!(l["feasible"].as_bool().unwrap(), inside, "{l}");
    }
}

#[test]
fn length_tolerance_makes_plans_robust() {
    let dir = scratch("planner_tol");
    let text = std::fs::read_to_string(problems().join("broken-marginal-al.toml"))
        .unwrap()
        .replace("objective = \"peak\"", "objective = \"peak\"\nlength_tolerance_mm = 1.0")
        .replace("[expected]", "[expected_unused]")
        .replace("best_peak_n", "# best_peak_n")
        .replace("rel_tol", "# rel_tol")
        .replace("[expected_unused]", "");
    let case = dir.join("tol.toml");
    std::fs::write(&case, text).unwrap();
    let (code, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-"]);
    assert_eq!(code, Some(0));
    let p = &v["plans"][0];
    assert_eq!(p["feasible"], true);
    let n = &p["neochordae"][0];
    let l = n["length_mm"].as_f64().unwrap();
    let mut s = String::new();
    for x in [l - 1.0, l + 1.0] {
        s.push_str(&format!(
            "[[layout]]\nname = \"{x}\"\nneochordae = [{{ anchor = {}, attach = {}, length_mm = {x:?} }}]\n",
            n["anchor"], n["attach"]
        ));
    }
    let lay = dir.join("l.toml");
    std::fs::write(&lay, s).unwrap();
    // Without the tolerance, both ends of the window are feasible.
    let plain = problems().join("broken-marginal-al.toml");
    let (_, c) = json_of(&["compare", plain.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
    for l in c["layouts"].as_array().unwrap() {
        assert_eq!(l["feasible"], true, "{l}");
    }
}

#[test]
fn compare_reports_failed_solves_per_layout() {
    let dir = scratch("compare_fail");
    let case = problems().join("regurgitation-pl.toml");
    let lay = dir.join("f.toml");
    std::fs::write(
        &lay,
        "[[layout]]\nname = \"ok\"\nneochordae = [{ anchor = \"PMP\", attach = \"PL:8\", length_mm = 15.0 }]\n\
         [[layout]]\nname = \"no support\"\ncut = [\"P-basal/0\"]\n\
         [[layout]]\nname = \"ok2\"\nneochordae = [{ anchor = \"PMP\", attach = \"PL:7\", length_mm = 17.0 }]\n",
    )
    .unwrap();
    let (code, c) = json_of(&["compare", case.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
    assert_eq!(code, Some(0));
    let l = c["layouts"].as_array().unwrap();
    assert_eq!(l.iter().map(|x| x["name"].as_str().unwrap()).collect::<Vec<_>>(), ["ok", "no support", "ok2"]);
    assert_eq!(l[1]["status"], "flail");
    assert_eq!(l[1]["feasible"], false);
    assert!(l[1]["peak_force_n"].is_null());
    assert_eq!(l[0]["status"], "converged");
    assert_eq!(l[2]["status"], "converged");
    // A bad layouts file names its field and line.
    std::fs::write(
        &lay,
        "[[layout]]\nname = \"x\"\nneochordae = [{ anchor = \"PMZ\", attach = \"PL:8\", length_mm = 15.0 }]\n",
    )
    .unwrap();
    let o = run(&["compare", case.to_str().unwrap(), lay.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(":3:") && err.contains("layout[0].neochordae[0].anchor"), "{err}");
}

#[test]
fn bench_passes_on_problems_and_catches_a_regression() {
    let o = run(&["bench", problems().to_str().unwrap(), "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert!(cases.len() >= 3);
    for c in cases {
        assert!(c["verdict"] == "PASS" || c["verdict"] == "IMPROVED", "{c}");
    }
    // An expected optimum far below what can be reached is a regression.
    let dir = scratch("bench_regressed");
    let text = std::fs::read_to_string(problems().join("seagull-plan.toml")).unwrap();
    let text = text.replace("best_peak_n = 0.340049", "best_peak_n = 0.2");
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let o = run(&["bench", dir.to_str().unwrap(), "--json", "-"]);
    assert_eq!(o.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["cases"][0]["verdict"], "REGRESSED");
    assert!(Path::new(&problems()).exists());
}

#[test]
fn plan_with_cycle_recheck_and_svg() {
    let dir = scratch("plan_cycle");
    let case = problems().join("broken-marginal-al.toml");
    let svg = dir.join("best.svg");
    let (code, v) = json_of(&[
        "plan",
        case.to_str().unwrap(),
        "--cycle",
        "--top",
        "3",
        "--json",
        "-",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0));
    assert_eq!(v["plans"].as_array().unwrap().len(), 3);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("</svg>"));
    let o = run(&["plan", problems().join("intact.toml").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "a case without [plan] is an input error");
}

/// Every objective runs and ranks feasible plans by its own value; pareto
/// puts the non-dominated (peak, cv) plans first.
#[test]
fn every_objective_ranks_by_its_value() {
    let dir = scratch("planner_objectives");
    let base = std::fs::read_to_string(problems().join("regurgitation-pl.toml")).unwrap();
    for obj in ["utilisation", "uniform", "weighted", "pareto"] {
        let text = base.replace(
            "objective = \"peak\"",
            &format!("objective = \"{obj}\"\nweights = {{ peak = 1.0, uniform = 0.5 }}"),
        );
        let case = dir.join(format!("{obj}.toml"));
        std::fs::write(&case, text).unwrap();
        let (code, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--top", "20"]);
        assert_eq!(code, Some(0), "{obj}");
        assert_eq!(v["objective"], obj);
        let plans: Vec<&Value> = v["plans"].as_array().unwrap().iter().filter(|p| p["feasible"] == true).collect();
        assert!(plans.len() >= 3, "{obj}");
        let value = |p: &Value| match obj {
            "utilisation" => p["max_utilisation"].as_f64().unwrap(),
            "uniform" => p["cv"].as_f64().unwrap(),
            "weighted" => p["peak_force_n"].as_f64().unwrap() + 0.5 * p["cv"].as_f64().unwrap(),
            _ => p["peak_force_n"].as_f64().unwrap(),
        };
        if obj == "pareto" {
            let front: Vec<&&Value> = plans.iter().take_while(|p| p["pareto"] == true).collect();
            assert!(!front.is_empty());
            // On the front, a lower peak comes with a higher cv.
            for w in front.windows(2) {
                assert!(value(w[0]) <= value(w[1]) && w[0]["cv"].as_f64() >= w[1]["cv"].as_f64(), "{w:?}");
            }
        } else {
            for w in plans.windows(2) {
                assert!(value(w[0]) <= value(w[1]) + 1e-12, "{obj}: {} then {}", value(w[0]), value(w[1]));
            }
            assert!((plans[0]["objective_value"].as_f64().unwrap() - value(plans[0])).abs() < 1e-9);
        }
    }
}
