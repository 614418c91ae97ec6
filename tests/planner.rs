//! The planner from the outside: ranked plans, re-evaluation through
//! compare, determinism over thread counts, brute force, windows, the
//! regression bench.

mod common;

use common::*;
use serde_json::Value;
use std::path::Path;

/// The narrowest of a plan's per-neochord length windows, mm (JSON
/// `length_windows_mm`).
fn narrowest_window(p: &Value) -> f64 {
    p["length_windows_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w[1].as_f64().unwrap() - w[0].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min)
}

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

/// The plans of `case` (`extra` arguments to `plan`) re-evaluated through
/// `compare`: the same numbers and, from the same samples, the same risk.
fn plans_reevaluate_through_compare(case: &Path, dir: &Path, extra: &[&str], min_plans: usize, min_layouts: u64) {
    let mut args = vec!["plan", case.to_str().unwrap(), "--json", "-", "--samples", "200"];
    args.extend_from_slice(extra);
    let (_, v) = json_of(&args);
    let plans: Vec<&Value> = v["plans"].as_array().unwrap().iter().collect();
    assert!(plans.len() >= min_plans, "{v}");
    assert_eq!(plans[0]["rank"], 1);
    assert_eq!(plans[0]["feasible"], true);
    assert!(v["layouts_evaluated"].as_u64().unwrap() >= min_layouts);
    // Qualifying plans come first.
    let q: Vec<bool> = plans.iter().map(|p| p["qualifies"].as_bool().unwrap()).collect();
    assert!(q.windows(2).all(|w| w[0] || !w[1]));
    // The plan records its settings.
    assert_eq!(v["settings"]["uncertainty"]["samples"], 200);
    assert_eq!(v["settings"]["min_success"], 0.9);
    let lay = dir.join("top.toml");
    std::fs::write(&lay, layouts_toml(&plans)).unwrap();
    let (code, c) = json_of(&[
        "compare",
        case.to_str().unwrap(),
        lay.to_str().unwrap(),
        "--json",
        "-",
        "--risk",
        "--samples",
        "200",
    ]);
    assert_eq!(code, Some(0));
    for (p, l) in plans.iter().zip(c["layouts"].as_array().unwrap()) {
        assert_eq!(l["status"], "converged");
        // The same samples (common random numbers): the same risk.
        assert_eq!(l["risk"], p["risk"], "{p} vs {l}");
        assert_eq!(l["feasible"], p["feasible"], "{p} vs {l}");
        for k in ["peak_force_n", "max_utilisation", "cv", "coaptation_mm", "prolapse_mm"] {
            let (a, b) = (p[k].as_f64().unwrap(), l[k].as_f64().unwrap());
            assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "{k}: plan {a} compare {b}");
        }
        assert_eq!(l["peak_chorda"], p["peak_chorda"]);
    }
}

/// broken-marginal-al on the default converged rods with the coaptation
/// target lowered to 2.5 mm, where three single-neochord layouts meet the
/// limits (4 mm is out of reach on the rods): a cheap multi-fidelity plan.
fn rods_case(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(problems().join("broken-marginal-al.toml")).unwrap();
    assert!(text.contains("coaptation_min_mm = 4.0"));
    let case = dir.join("rods.toml");
    std::fs::write(&case, text.replace("coaptation_min_mm = 4.0", "coaptation_min_mm = 2.5")).unwrap();
    case
}

#[test]
fn top_plans_reevaluate_to_the_same_numbers_through_compare() {
    let dir = scratch("planner_compare");
    // Ranking and risk logic on the numbers they were derived on (79
    // layouts; on the converged rods no layout of this valve meets the
    // limits, so the shown plans keep their 50-sample first stage).
    let case = links_copy(&problems().join("regurgitation-pl.toml"), &dir);
    plans_reevaluate_through_compare(&case, &dir, &[], 5, 79);
    // The multi-fidelity plan reports the rods' numbers, not the chain's:
    // its feasible plans re-evaluate on the rods to the same numbers.
    plans_reevaluate_through_compare(&rods_case(&dir), &dir, &["--top", "3"], 3, 7);
}

#[test]
fn ranking_does_not_depend_on_the_thread_count() {
    let dir = scratch("planner_threads");
    // regurgitation-pl on the link chain (two-neochord layouts; on the rods
    // it takes minutes), and the multi-fidelity plan on the rods.
    for case in [links_copy(&problems().join("regurgitation-pl.toml"), &dir), rods_case(&dir)] {
        let case = case.to_str().unwrap();
        let (_, mut a) = json_of(&["plan", case, "--json", "-", "--threads", "1", "--samples", "200"]);
        let (_, mut b) = json_of(&["plan", case, "--json", "-", "--threads", "2", "--samples", "200"]);
        a["elapsed_s"] = Value::Null;
        b["elapsed_s"] = Value::Null;
        assert_eq!(a, b);
    }
}

/// The planner's best on `case` is at least as good (within 0.5 %) as
/// brute force over a 0.25 mm length grid evaluated through `compare`.
fn planner_beats_the_grid(case: &Path, dir: &Path) {
    let (_, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--samples", "0"]);
    let best = v["best_objective_value"].as_f64().unwrap_or_else(|| panic!("no feasible plan: {v}"));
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
    assert!(grid_best.is_finite(), "the grid finds no feasible layout");
    assert!(best <= grid_best * 1.005, "planner {best} vs grid {grid_best}");
}

#[test]
fn planner_beats_a_brute_force_grid_through_compare() {
    let dir = scratch("planner_grid");
    // The 1-D search is the subject, on the numbers it was derived on; on
    // the converged rods no layout of this valve reaches 4 mm coaptation
    // (the next test plans on them).
    let case = links_copy(&problems().join("broken-marginal-al.toml"), &dir);
    planner_beats_the_grid(&case, &dir);
}

/// The same on the converged rods (the default: screened on the link
/// chain, re-optimised on the rods), with the coaptation target lowered to
/// 2.5 mm so that some layouts are feasible on the rods (three of them; 4
/// mm is out of reach there).
#[test]
fn planner_beats_a_brute_force_grid_on_the_converged_rods() {
    let dir = scratch("planner_grid_rods");
    planner_beats_the_grid(&rods_case(&dir), &dir);
}

/// Each plan's per-neochord windows bound its nominal feasibility: just
/// inside both edges it is feasible, just outside infeasible.
#[test]
fn length_windows_bound_feasibility() {
    let dir = scratch("planner_window");
    // The windows' logic is the subject; on the converged rods no layout of
    // this valve meets the limits, so there is no window to probe.
    let case = links_copy(&problems().join("regurgitation-pl.toml"), &dir);
    let (_, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--samples", "0", "--top", "6"]);
    let mut s = String::new();
    let mut expect = Vec::new();
    for (pi, p) in v["plans"].as_array().unwrap().iter().enumerate() {
        let neos = p["neochordae"].as_array().unwrap();
        let wins = p["length_windows_mm"].as_array().unwrap();
        if p["feasible"] != true || neos.is_empty() {
            continue;
        }
        assert_eq!(wins.len(), neos.len(), "{p}");
        for (k, w) in wins.iter().enumerate() {
            let (lo, hi) = (w[0].as_f64().unwrap(), w[1].as_f64().unwrap());
            let l = neos[k]["length_mm"].as_f64().unwrap();
            assert!(lo <= l + 1e-9 && l <= hi + 1e-9, "{p}");
            let mut probes = vec![(lo + 0.02, true), (hi - 0.02, true), (0.5 * (lo + hi), true), (lo - 0.05, false)];
            if hi < 39.0 {
                probes.push((hi + 0.05, false));
            }
            for (x, feasible) in probes {
                if x <= lo + 0.02 && feasible && hi - lo < 0.04 {
                    continue;
                }
                let items: Vec<String> = neos
                    .iter()
                    .enumerate()
                    .map(|(j, n)| {
                        let len = if j == k { x } else { n["length_mm"].as_f64().unwrap() };
                        format!("{{ anchor = {}, attach = {}, length_mm = {len:?} }}", n["anchor"], n["attach"])
                    })
                    .collect();
                let cuts: Vec<String> = p["cut"].as_array().unwrap().iter().map(|c| c.to_string()).collect();
                s.push_str(&format!(
                    "[[layout]]\nname = \"p{pi}-n{k}-{x}\"\nneochordae = [{}]\ncut = [{}]\n",
                    items.join(", "),
                    cuts.join(", ")
                ));
                expect.push(feasible);
            }
        }
    }
    assert!(expect.len() >= 8);
    let lay = dir.join("w.toml");
    std::fs::write(&lay, s).unwrap();
    let (_, c) = json_of(&["compare", case.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
    for (l, e) in c["layouts"].as_array().unwrap().iter().zip(expect) {
        assert_eq!(l["feasible"].as_bool().unwrap(), e, "{l}");
    }
}

/// With `length_tolerance_mm = 1`, the plan is feasible at every length
/// of its band (a 0.1 mm grid over +/- 1 mm), not only at its corners, and
/// compare reports the same numbers for it with the tolerance.
#[test]
fn length_tolerance_holds_over_the_whole_band() {
    let dir = scratch("planner_tol");
    // The tolerance band is the subject; on the converged rods no layout of
    // this valve meets the limits, so it is planned on the link chain.
    let text = links_text(&std::fs::read_to_string(problems().join("regurgitation-pl.toml")).unwrap())
        .replace("length_tolerance_mm = 0.0", "length_tolerance_mm = 1.0")
        .replace("max_neochordae = 2", "max_neochordae = 1");
    let case = dir.join("tol.toml");
    std::fs::write(&case, text).unwrap();
    let (_, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--samples", "100", "--top", "3"]);
    let plans: Vec<&Value> = v["plans"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["feasible"] == true && p["neochordae"].as_array().unwrap().len() == 1)
        .collect();
    assert!(!plans.is_empty(), "{v}");
    let mut s = String::new();
    for p in &plans {
        let n = &p["neochordae"][0];
        let l = n["length_mm"].as_f64().unwrap();
        for i in 0..=20 {
            let x = l - 1.0 + 0.1 * i as f64;
            s.push_str(&format!(
                "[[layout]]\nname = \"{x}\"\nneochordae = [{{ anchor = {}, attach = {}, length_mm = {x:?} }}]\n",
                n["anchor"], n["attach"]
            ));
        }
    }
    let lay = dir.join("l.toml");
    std::fs::write(&lay, s).unwrap();
    let plain = links_copy(&problems().join("regurgitation-pl.toml"), &dir);
    let (_, c) = json_of(&["compare", plain.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
    for l in c["layouts"].as_array().unwrap() {
        assert_eq!(l["feasible"], true, "{l}");
    }
    // Re-evaluated with the tolerance, compare gives the plan's numbers.
    std::fs::write(&lay, layouts_toml(&plans)).unwrap();
    let (_, c) = json_of(&["compare", case.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
    for (p, l) in plans.iter().zip(c["layouts"].as_array().unwrap()) {
        assert_eq!(l["feasible"], p["feasible"]);
        for k in ["peak_force_n", "max_utilisation", "cv", "coaptation_mm", "prolapse_mm"] {
            let (a, b) = (p[k].as_f64().unwrap(), l[k].as_f64().unwrap());
            assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "{k}: plan {a} compare {b}");
        }
    }
}

/// Where the un-repaired valve meets every target and qualifies, it is
/// the first plan: a repair that adds nothing is not ranked above it.
#[test]
fn no_neochord_ranks_first_where_it_qualifies() {
    // The ranking is the subject: on the link chain this valve as it is
    // qualifies; on the converged rods it has 1.9 mm of coaptation and no
    // layout qualifies.
    let case = links_copy(&problems().join("broken-marginal-al.toml"), &scratch("planner_none_first"));
    let (_, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--samples", "300"]);
    let plans = v["plans"].as_array().unwrap();
    let none = plans
        .iter()
        .find(|p| p["neochordae"].as_array().unwrap().is_empty() && p["cut"].as_array().unwrap().is_empty());
    let none = none.expect("the no-repair layout is a plan like any other");
    assert_eq!(none["qualifies"], true, "{none}");
    assert_eq!(none["rank"], 1);
    assert_eq!(none["tie_group"], 1);
}

/// Inside a tie group a plan with a zero window never ranks above one with
/// a wider window; every shown neochord carries a meaningful force; no plan
/// is another plan plus a cut that changes nothing.
#[test]
fn tie_groups_windows_and_folding() {
    let dir = scratch("planner_ties");
    // Tie groups need qualifying plans: on the converged rods no layout of
    // these valves meets the limits, so they are planned on the link chain.
    let text = links_text(&std::fs::read_to_string(problems().join("regurgitation-pl.toml")).unwrap())
        .replace("top = 10", "top = 12\nmin_success = 0.0");
    let case = dir.join("ties.toml");
    std::fs::write(&case, text).unwrap();
    let (_, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--samples", "200"]);
    let plans = v["plans"].as_array().unwrap();
    let mut groups = 0;
    for g in 1..=plans.len() {
        let members: Vec<&Value> = plans.iter().filter(|p| p["tie_group"] == g).collect();
        if members.is_empty() {
            continue;
        }
        groups += 1;
        let first = members[0];
        if !first["neochordae"].as_array().unwrap().is_empty() && narrowest_window(first) < 0.05 {
            for m in &members[1..] {
                assert!(
                    narrowest_window(m) < 0.05
                        || m["neochordae"].as_array().unwrap().len() > first["neochordae"].as_array().unwrap().len(),
                    "group {g}: {first} before {m}"
                );
            }
        }
    }
    assert!(groups >= 2, "{v}");
    for p in plans {
        for n in p["neochordae"].as_array().unwrap() {
            assert!(n["force_n"].as_f64().unwrap() >= 0.02, "{p}");
        }
        // The shown lengths lie in their windows.
        for (n, w) in p["neochordae"].as_array().unwrap().iter().zip(p["length_windows_mm"].as_array().unwrap()) {
            let (lo, hi, l) = (w[0].as_f64().unwrap(), w[1].as_f64().unwrap(), n["length_mm"].as_f64().unwrap());
            assert!(l >= lo - 1e-9 && l <= hi + 1e-9, "{p}");
        }
        // Within tie_rel of the layout's optimum.
        let (o, b) = (p["objective_value"].as_f64().unwrap(), p["optimum_objective_value"].as_f64().unwrap());
        assert!(o <= b * 1.01 + 1e-12, "{p}");
    }
    let seagull = links_copy(&problems().join("seagull-plan.toml"), &dir);
    let (_, v) = json_of(&["plan", seagull.to_str().unwrap(), "--json", "-", "--samples", "0"]);
    let plans = v["plans"].as_array().unwrap();
    for a in plans {
        for b in plans {
            if a["neochordae"] == b["neochordae"] && a["cut"] != b["cut"] {
                assert!(
                    (a["peak_force_n"].as_f64().unwrap() - b["peak_force_n"].as_f64().unwrap()).abs() > 1e-6,
                    "{a} vs {b}"
                );
            }
        }
    }
}

/// Coaptation is measured continuously: refined tenfold around its
/// steepest step, its largest jump shrinks (a step function would not).
#[test]
fn coaptation_is_continuous_in_a_neochord_length() {
    let dir = scratch("planner_coapt");
    let case = problems().join("regurgitation-pl.toml");
    let grid = |lo: f64, h: f64, n: usize| -> Vec<(f64, f64)> {
        let mut s = String::new();
        for i in 0..=n {
            let l = lo + h * i as f64;
            s.push_str(&format!(
                "[[layout]]\nname = \"{l}\"\nneochordae = [{{ anchor = \"PMP\", attach = \"PL:8\", length_mm = {l:?} }}]\n"
            ));
        }
        let lay = dir.join("g.toml");
        std::fs::write(&lay, s).unwrap();
        let (_, c) = json_of(&["compare", case.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
        c["layouts"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
            .map(|(i, l)| (lo + h * i as f64, l["coaptation_mm"].as_f64().unwrap()))
            .collect()
    };
    let coarse = grid(12.0, 0.05, 120);
    let (i, jump) = coarse
        .windows(2)
        .enumerate()
        .map(|(i, w)| (i, (w[1].1 - w[0].1).abs()))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(jump > 0.0);
    let fine = grid(coarse[i].0, 0.005, 10);
    let fine_jump = fine.windows(2).map(|w| (w[1].1 - w[0].1).abs()).fold(0.0, f64::max);
    assert!(fine_jump < 0.34 * jump, "coarse jump {jump} at {}, fine {fine_jump}", coarse[i].0);
    // The values at the ends agree.
    assert!((fine[0].1 - coarse[i].1).abs() < 1e-9 && (fine[10].1 - coarse[i + 1].1).abs() < 1e-6);
}

/// The 1-D length search does not step over feasible pieces: every single
/// neochord layout that a 0.02 mm grid finds feasible is reported feasible
/// by the planner, at an optimum within 0.5 % of the grid's.
#[test]
fn length_search_finds_every_feasible_piece() {
    let dir = scratch("planner_pieces");
    // The 1-D search on the numbers it was derived on: on the converged rods
    // no layout of this valve meets the limits (and 13 200 solves there are
    // slow; planner_beats_a_brute_force_grid_on_the_converged_rods checks
    // the rods).
    let text = links_text(&std::fs::read_to_string(problems().join("regurgitation-pl.toml")).unwrap())
        .replace("max_neochordae = 2", "max_neochordae = 1")
        .replace("top = 10", "top = 100");
    let case = dir.join("one.toml");
    std::fs::write(&case, &text).unwrap();
    let (_, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--samples", "0"]);
    let mut s = String::new();
    let mut names = Vec::new();
    for anchor in ["PMA", "PMP"] {
        for attach in ["PL:5", "PL:6", "PL:7", "PL:8", "AL:9", "AL:10"] {
            names.push((anchor, attach));
            for i in 0..=1100 {
                let l = 8.0 + 0.02 * i as f64;
                s.push_str(&format!(
                    "[[layout]]\nname = \"{anchor}>{attach}\"\nneochordae = [{{ anchor = \"{anchor}\", attach = \"{attach}\", length_mm = {l:?} }}]\n"
                ));
            }
        }
    }
    let lay = dir.join("grid.toml");
    std::fs::write(&lay, s).unwrap();
    let (_, c) = json_of(&["compare", case.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
    let rows = c["layouts"].as_array().unwrap();
    let mut checked = 0;
    for (anchor, attach) in names {
        let key = format!("{anchor}>{attach}");
        let best = rows
            .iter()
            .filter(|l| l["name"] == key.as_str() && l["feasible"] == true)
            .map(|l| l["peak_force_n"].as_f64().unwrap())
            .fold(f64::INFINITY, f64::min);
        if !best.is_finite() {
            continue;
        }
        let plan = v["plans"].as_array().unwrap().iter().find(|p| {
            let n = p["neochordae"].as_array().unwrap();
            n.len() == 1 && n[0]["anchor"] == anchor && n[0]["attach"] == attach
        });
        // A layout folded away (its neochord carries nothing) has no plan.
        let Some(plan) = plan else { continue };
        assert_eq!(plan["feasible"], true, "{key}: grid best {best}, planner {plan}");
        let found = plan["optimum_objective_value"].as_f64().unwrap();
        assert!(found <= best * 1.005, "{key}: planner {found} vs grid {best}");
        checked += 1;
    }
    assert!(checked >= 6, "{checked}");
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

/// The problems' optima on the paper's link chain (their [expected]
/// comments): broken-marginal-al PMP>AL:10@14.90, regurgitation-pl
/// PMP>PL:8@15.90 PMP>AL:10@14.83, seagull-plan.
const LINKS_OPTIMA: [(&str, &str); 3] =
    [("broken-marginal-al", "0.580967"), ("regurgitation-pl", "0.578882"), ("seagull-plan", "0.340049")];

/// On the converged rods, the default, the shipped planning problems have
/// no feasible layout (`[expected] feasible = false`): bench says PASS
/// when the plan finds none, IMPROVED when it finds one.
#[test]
fn bench_expects_no_feasible_plan_on_the_rods() {
    let dir = scratch("bench_rods");
    for name in ["seagull-plan", "broken-marginal-al"] {
        std::fs::copy(problems().join(format!("{name}.toml")), dir.join(format!("{name}.toml"))).unwrap();
    }
    let o = run(&["bench", dir.to_str().unwrap(), "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    for c in v["cases"].as_array().unwrap() {
        assert_eq!(c["verdict"], "PASS", "{c}");
        assert!(c["expected"].is_null() && c["best"].is_null(), "{c}");
    }
    // A case that expects none but has a feasible plan: IMPROVED, exit 0.
    let text = links_text(&std::fs::read_to_string(problems().join("seagull-plan.toml")).unwrap());
    let d2 = scratch("bench_rods_improved");
    std::fs::write(d2.join("s.toml"), text).unwrap();
    let o = run(&["bench", d2.to_str().unwrap(), "--json", "-"]);
    assert_eq!(o.status.code(), Some(0));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["cases"][0]["verdict"], "IMPROVED", "{v}");
}

#[test]
fn bench_passes_on_problems_and_catches_a_regression() {
    // The bench's verdicts are the subject, and the problems' [expected]
    // optima were derived on the link chain (on the converged rods no layout
    // of them reaches 4 mm coaptation): bench runs on link-chain copies.
    // Each problem's [expected] says `feasible = false` (on the rods); its
    // comment keeps the chain's optimum, which the links copy expects.
    let links = scratch("bench_links");
    for (name, best) in LINKS_OPTIMA {
        let p = links_copy(&problems().join(format!("{name}.toml")), &links);
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains(&format!("best_peak_n = {best}")) && text.contains("\nfeasible = false\n"), "{name}");
        std::fs::write(&p, text.replace("\nfeasible = false\n", &format!("\nbest_peak_n = {best}\n"))).unwrap();
    }
    let o = run(&["bench", links.to_str().unwrap(), "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert!(cases.len() >= 3);
    for c in cases {
        assert!(c["verdict"] == "PASS" || c["verdict"] == "IMPROVED", "{c}");
    }
    // An expected optimum far below what can be reached is a regression.
    let dir = scratch("bench_regressed");
    let text = links_text(&std::fs::read_to_string(problems().join("seagull-plan.toml")).unwrap());
    assert!(text.contains("\nfeasible = false\n"));
    let text = text.replace("\nfeasible = false\n", "\nbest_peak_n = 0.2\n");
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
    // The re-check and the picture are the subject, which need qualifying
    // plans: on the converged rods no layout of this valve meets the limits.
    let case = links_copy(&problems().join("broken-marginal-al.toml"), &dir);
    let svg = dir.join("best.svg");
    let (code, v) = json_of(&[
        "plan",
        case.to_str().unwrap(),
        "--cycle",
        "--top",
        "3",
        "--samples",
        "100",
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

/// Every objective runs and ranks qualifying plans by its own value in tie
/// groups: each group's members are within tie_rel of its best, and the
/// groups' bests increase; pareto puts the non-dominated (peak, cv) plans
/// first.
#[test]
fn every_objective_ranks_by_its_value() {
    let dir = scratch("planner_objectives");
    // The ranking by each objective is the subject, which needs qualifying
    // plans: on the converged rods no layout of this valve meets the limits.
    let base = links_text(&std::fs::read_to_string(problems().join("regurgitation-pl.toml")).unwrap());
    for obj in ["utilisation", "uniform", "weighted", "pareto"] {
        let text = base.replace(
            "objective = \"peak\"",
            &format!("objective = \"{obj}\"\nweights = {{ peak = 1.0, uniform = 0.5 }}"),
        );
        let case = dir.join(format!("{obj}.toml"));
        std::fs::write(&case, text).unwrap();
        let (code, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--top", "20", "--samples", "0"]);
        assert_eq!(code, Some(0), "{obj}");
        assert_eq!(v["objective"], obj);
        let plans: Vec<&Value> = v["plans"].as_array().unwrap().iter().filter(|p| p["qualifies"] == true).collect();
        assert!(plans.len() >= 3, "{obj}");
        let value = |p: &Value| match obj {
            "utilisation" => p["max_utilisation"].as_f64().unwrap(),
            "uniform" => p["cv"].as_f64().unwrap(),
            "weighted" => p["peak_force_n"].as_f64().unwrap() + 0.5 * p["cv"].as_f64().unwrap(),
            _ => p["peak_force_n"].as_f64().unwrap(),
        };
        for p in &plans {
            assert!((p["objective_value"].as_f64().unwrap() - value(p)).abs() < 1e-9);
        }
        if obj == "pareto" {
            let front: Vec<&&Value> = plans.iter().take_while(|p| p["pareto"] == true).collect();
            assert!(!front.is_empty());
            // On the front, a lower peak comes with a higher cv.
            let mut f: Vec<&&Value> = front.clone();
            f.sort_by(|a, b| value(a).total_cmp(&value(b)));
            for w in f.windows(2) {
                assert!(w[0]["cv"].as_f64() >= w[1]["cv"].as_f64(), "{w:?}");
            }
        } else {
            let mut last_best = f64::NEG_INFINITY;
            let mut g = 0;
            for p in &plans {
                let pg = p["tie_group"].as_u64().unwrap();
                let members: Vec<f64> = plans.iter().filter(|q| q["tie_group"] == pg).map(|q| value(q)).collect();
                let best = members.iter().cloned().fold(f64::INFINITY, f64::min);
                assert!(
                    value(p) <= best + 0.01 * best.abs().max(1e-12) + 1e-12,
                    "{obj}: {} in a group whose best is {best}",
                    value(p)
                );
                if pg != g {
                    assert!(best >= last_best, "{obj}: group {pg} best {best} after {last_best}");
                    last_best = best;
                    g = pg;
                }
            }
        }
    }
}

/// Without a Monte Carlo (`--samples 0`) the reported lengths are moved
/// off the edges of their windows inside the tie band: every neochord of a
/// feasible plan whose window is wider than 0.5 mm keeps at least one band
/// step (0.25 mm) from both edges, or a quarter of the window.
#[test]
fn nominal_lengths_are_not_on_the_window_edge() {
    let dir = scratch("planner_nominal");
    for name in ["regurgitation-pl.toml", "broken-marginal-al.toml"] {
        // The sewing margin is the subject, which needs feasible plans: on
        // the converged rods no layout of these valves meets the limits.
        let case = links_copy(&problems().join(name), &dir);
        let (code, v) = json_of(&["plan", case.to_str().unwrap(), "--json", "-", "--top", "10", "--samples", "0"]);
        assert_eq!(code, Some(0), "{name}");
        let mut checked = 0;
        for p in v["plans"].as_array().unwrap().iter().filter(|p| p["feasible"] == true) {
            for (n, w) in p["neochordae"].as_array().unwrap().iter().zip(p["length_windows_mm"].as_array().unwrap()) {
                let l = n["length_mm"].as_f64().unwrap();
                let (a, b) = (w[0].as_f64().unwrap(), w[1].as_f64().unwrap());
                if b - a <= 0.5 {
                    continue;
                }
                let margin = (l - a).min(b - l);
                assert!(
                    margin >= (0.25f64).min(0.25 * (b - a)) - 0.02,
                    "{name} rank {}: {l:.2} mm in its window {a:.2}..{b:.2}",
                    p["rank"]
                );
                checked += 1;
            }
        }
        assert!(checked >= 3, "{name}: {checked} neochordae checked");
    }
}

/// `plan` says when the leaflets' discretisation is coarser than the
/// margins it judges plans by, when a case forces a fixed model: on the
/// paper's 10/8 links of regurgitation-pl the estimated coaptation error is
/// over 0.5 mm (the converged valve has about 2.5 mm less), and the warning
/// names it; on cubic rods of 40/32 elements there is no warning. The
/// default model meets its accuracy target by construction, so a plan on it
/// prints no such warning (src/cli/plan.rs does not estimate it).
#[test]
fn plan_warns_when_the_leaflet_discretisation_is_coarse() {
    use chordplan::mechanics::discretisation::estimate;
    use chordplan::report::table::discretisation_warning;
    let dir = scratch("planner_coarse");
    let links = links_copy(&problems().join("regurgitation-pl.toml"), &dir);
    let o = run(&["plan", links.to_str().unwrap(), "--samples", "0"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("coarse for this valve") && err.contains("coaptation error of +"), "{err}");
    let q = run(&["plan", links.to_str().unwrap(), "--samples", "0", "--quiet"]);
    assert!(q.stderr.is_empty(), "{}", String::from_utf8_lossy(&q.stderr));
    let e = estimate(&chordplan::case::load(&links).unwrap()).unwrap();
    assert!(e.coaptation_error_mm > 0.5, "{}", e.coaptation_error_mm);
    // The default (converged) model: no warning, where the same valve on the
    // links gets one (broken-marginal-al: a plan on the rods is cheap there).
    let bm = problems().join("broken-marginal-al.toml");
    let o = run(&["plan", links_copy(&bm, &dir).to_str().unwrap(), "--samples", "0"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("coarse for this valve"));
    let o = run(&["plan", bm.to_str().unwrap(), "--samples", "0"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("coarse"), "{err}");
    let text = std::fs::read_to_string(problems().join("regurgitation-pl.toml")).unwrap().replacen(
        "[leaflet.AL]",
        "[leaflet]\nmodel = \"iga\"\nelements = 40\n\n[leaflet.AL]",
        1,
    );
    let mut fine = case_from(&text);
    if let chordplan::case::LeafletModel::Iga(m) = &mut fine.leaflet_model {
        m.elements = [40, 32];
    }
    assert_eq!(discretisation_warning(&fine, &estimate(&fine)), None);
}

/// Windows are computed only for the plans that are shown and those whose
/// window breaks a tie deciding what is shown: a shorter table is the head
/// of a longer one (same layouts, lengths, numbers and windows), and every
/// shown feasible plan has one window per neochord and its format-1
/// window, ordered inside each tie group as the ranking says.
#[test]
fn a_short_table_is_the_head_of_a_long_one() {
    // Windows need feasible plans: on the converged rods no layout of this
    // valve meets the limits, so it is planned on the link chain.
    let case = links_copy(&problems().join("regurgitation-pl.toml"), &scratch("planner_head"));
    let case = case.to_str().unwrap();
    let (_, short) = json_of(&["plan", case, "--json", "-", "--samples", "0", "--top", "3"]);
    let (_, long) = json_of(&["plan", case, "--json", "-", "--samples", "0", "--top", "10"]);
    let (s, l) = (short["plans"].as_array().unwrap(), long["plans"].as_array().unwrap());
    assert_eq!(s.len(), 3);
    assert_eq!(l.len(), 10);
    assert_eq!(&s[..], &l[..3]);
    // The group of the third plan has more members than the short table
    // shows, so its windows decided which of them are shown.
    assert_eq!(l[3]["tie_group"], l[2]["tie_group"]);
    for p in l {
        if p["feasible"] == true {
            let n = p["neochordae"].as_array().unwrap().len();
            assert_eq!(p["length_windows_mm"].as_array().unwrap().len(), n, "{p}");
            assert_eq!(p["length_window_mm"].is_null(), n == 0, "{p}");
        }
    }
    for w in l.windows(2) {
        let same = w[0]["tie_group"] == w[1]["tie_group"]
            && w[0]["tie_group"] != Value::Null
            && w[0]["neochordae"].as_array().unwrap().len() == w[1]["neochordae"].as_array().unwrap().len()
            && w[0]["cut"].as_array().unwrap().len() == w[1]["cut"].as_array().unwrap().len();
        if same {
            assert!(narrowest_window(&w[0]) >= narrowest_window(&w[1]), "window order: {} then {}", w[0], w[1]);
        }
    }
}

/// When no plan qualifies and several tie on the best P(success) (on the
/// rods every seagull-plan layout fails nominally, P 0.000), the headline
/// names the best-ranked of them, not the last.
#[test]
fn no_plan_headline_names_the_first_of_tied_plans() {
    let o = run(&["plan", problems().join("seagull-plan.toml").to_str().unwrap(), "--samples", "50"]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("NO PLAN QUALIFIES: the best P(success) is 0.000 (rank 1)"), "{out}");
}
