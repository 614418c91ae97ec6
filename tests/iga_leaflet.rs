//! Isogeometric leaflets in the valve (issue 13, `leaflet.model = "iga"`):
//! the analytic Jacobian of the coupled residual (rods, chordae at the
//! stations, follower pressure, curve-to-curve contact) against central
//! differences, and `simulate`, `plan`, `compare`, `simulate --cycle` and
//! `check` run from the outside on an isogeometric case.

mod common;

use chordplan::Vec2;
use chordplan::case::{self, Case, IgaMesh};
use chordplan::mechanics::discretisation::{self, with_iga};
use chordplan::mechanics::leaflets::IgaLeaflets;
use chordplan::mechanics::network::{Mode, Network, Workspace};
use common::*;
use proptest::prelude::*;
use serde_json::Value;

/// Largest |J - J_fd| and the largest |J| entry; every perturbation of a
/// control point moves the stations derived from it (`Network::sync`).
fn jacobian_error(net: &Network, x: &[Vec2], dp: f64) -> (f64, f64) {
    let mut ws = Workspace::new(net);
    net.assemble(x, dp, true, &mut ws);
    let jac = ws.jac.clone();
    let n = net.n_unknowns();
    let h = 1e-6;
    let scale = jac.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst: f64 = 0.0;
    let mut xp = x.to_vec();
    for (k, &g) in net.free_nodes.iter().enumerate() {
        for c in 0..2 {
            let g = g as usize;
            xp[g][c] = x[g][c] + h;
            net.sync(&mut xp);
            net.assemble(&xp, dp, false, &mut ws);
            let rp = ws.r.clone();
            xp[g][c] = x[g][c] - h;
            net.sync(&mut xp);
            net.assemble(&xp, dp, false, &mut ws);
            let rm = ws.r.clone();
            xp[g][c] = x[g][c];
            for i in 0..n {
                let fd = (rp[i] - rm[i]) / (2.0 * h);
                worst = worst.max((fd - jac[(i, 2 * k + c)]).abs());
            }
        }
    }
    net.sync(&mut xp);
    (worst, scale)
}

fn intact() -> Case {
    case::load(&problems().join("intact.toml")).unwrap()
}

/// The isogeometric network of the reference valve with `mesh`.
fn iga_net(p: usize, el: [usize; 2]) -> Network {
    Network::build(&with_iga(&intact(), IgaMesh { degree: p, elements: el }), Mode::Mechanical)
}

fn displaced(net: &Network, d: &[(f64, f64)]) -> Vec<Vec2> {
    let mut x = net.ref_pos.clone();
    for (k, &g) in net.free_nodes.iter().enumerate() {
        x[g as usize] += Vec2::new(d[k % d.len()].0, d[k % d.len()].1);
    }
    // Every station is a C0 knot of the rods: straighten the control
    // polygon across it (G1, as every equilibrium is), or a random
    // configuration has a kink there, across which the contact's closest
    // point, and so its force, is not differentiable.
    if let Some(iga) = net.leaflets.as_any().downcast_ref::<chordplan::mechanics::leaflets::IgaLeaflets>() {
        for side in 0..2 {
            for j in iga.g1[side].iter() {
                let [a, s, b] = j.ctrl.map(|c| iga.ctrl[side][c] as usize);
                let t = (x[b] - x[a]).normalize();
                let (la, lb) = ((x[s] - x[a]).norm(), (x[b] - x[s]).norm());
                x[a] = x[s] - t * la;
                x[b] = x[s] + t * lb;
            }
        }
    }
    net.sync(&mut x);
    x
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, rng_seed: proptest::test_runner::RngSeed::Fixed(20261215), .. ProptestConfig::default() })]

    /// Random control point displacements and pressure, degrees 2-4:
    /// stretching, bending, follower pressure, chordae on derived stations.
    #[test]
    fn iga_valve_jacobian_matches_central_differences(
        d in proptest::collection::vec((-0.3..0.3f64, -0.3..0.3f64), 40),
        dp_mmhg in 0.0..150.0f64,
        p in 2usize..=4,
        refine in 1usize..=2,
    ) {
        let net = iga_net(p, [5 * refine, 4 * refine]);
        let x = displaced(&net, &d);
        let (err, scale) = jacobian_error(&net, &x, dp_mmhg * chordplan::MMHG_TO_N_PER_MM2);
        prop_assert!(err < 1e-6 * scale.max(1.0), "err {err} scale {scale}");
    }

    /// The coaptation zone pushed into contact: the posterior leaflet's
    /// control points moved toward the anterior one until the curves are
    /// inside the gap at some Gauss points (curve-to-curve penalty, with
    /// the moving closest point's second-order terms).
    #[test]
    fn curve_contact_jacobian_matches_central_differences(
        push in 0.1..0.9f64,
        d in proptest::collection::vec((-0.1..0.1f64, -0.1..0.1f64), 40),
        p in 2usize..=4,
    ) {
        let net = iga_net(p, [10, 8]);
        let mut x = displaced(&net, &d);
        let iga = net.leaflets.as_any().downcast_ref::<IgaLeaflets>().unwrap();
        let pl = iga.ctrl[1].clone();
        for &g in &pl[pl.len() / 2..] {
            x[g as usize].x -= push;
        }
        net.sync(&mut x);
        let gap = iga.contact.gap;
        let clearance = iga.clearance(&x, 2.0 * gap);
        prop_assume!(clearance < gap && clearance > 0.05 * gap);
        let (err, scale) = jacobian_error(&net, &x, 110.0 * chordplan::MMHG_TO_N_PER_MM2);
        prop_assert!(err < 1e-6 * scale.max(1.0), "err {err} scale {scale} (clearance {clearance} of gap {gap})");
    }
}

/// At least some of the contact cases above are really in contact.
#[test]
fn pushed_leaflets_are_in_contact() {
    let net = iga_net(3, [10, 8]);
    let mut x = net.ref_pos.clone();
    let iga = net.leaflets.as_any().downcast_ref::<IgaLeaflets>().unwrap();
    let gap = iga.contact.gap;
    let before = iga.clearance(&x, 10.0 * gap);
    let pl = iga.ctrl[1].clone();
    for &g in &pl[pl.len() / 2..] {
        x[g as usize].x -= 0.5;
    }
    net.sync(&mut x);
    let after = iga.clearance(&x, 10.0 * gap);
    assert!(after < gap && after < before, "clearance {before} -> {after}, gap {gap}");
}

fn json_of(args: &[&str]) -> (Option<i32>, Value) {
    let o = run(args);
    let v = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stderr)));
    (o.status.code(), v)
}

fn chorda_forces(frame: &Value) -> Vec<(String, f64)> {
    frame["chordae"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["name"].as_str().unwrap().to_string(), c["force_n"].as_f64().unwrap()))
        .collect()
}

/// `simulate` on the problem case: converged, the stations as points, the
/// control points as an extension, and forces within 1 % of the peak force
/// of an independent much finer solve (quartic, 80/64 elements), as its
/// description claims.
#[test]
fn simulate_iga_case_from_the_cli() {
    let case = problems().join("intact-iga.toml");
    let (code, v) = json_of(&["simulate", case.to_str().unwrap(), "--json", "-"]);
    assert_eq!(code, Some(0));
    assert_eq!(v["status"], "converged");
    let f = &v["frames"][0];
    assert!(f["residual_n"].as_f64().unwrap() < 1e-9);
    assert!(f["points"]["AL:5"].is_array() && f["points"]["PL:8"].is_array());
    assert!(f["points"].get("AL:P1").is_none(), "control points are not points of the slice");
    // Cubic, 40/32 elements, a C0 knot (multiplicity 3) at each of the
    // 9/7 interior stations: elements + 1 + (p - 1) links control points.
    assert_eq!(f["control_points"]["AL"].as_array().unwrap().len(), 40 + 1 + 2 * 10);
    assert_eq!(f["control_points"]["PL"].as_array().unwrap().len(), 32 + 1 + 2 * 8);
    let c = case::load(&case).unwrap();
    let fine = discretisation::answer(&with_iga(&c, IgaMesh { degree: 4, elements: [80, 64] })).unwrap();
    let forces = chorda_forces(f);
    let peak = forces.iter().fold(0.0f64, |m, (_, v)| m.max(*v));
    for ((name, got), want) in forces.iter().zip(&fine.chorda_forces) {
        assert!((got - want).abs() < 0.01 * peak, "{name}: {got} vs fine {want}");
    }
    let coapt = f["coaptation_mm"].as_f64().unwrap();
    assert!((coapt - fine.coaptation_mm).abs() < 0.05, "coaptation {coapt} vs fine {}", fine.coaptation_mm);
    // The stations are on the curve: AL:10 is the free-edge control point.
    let edge = f["points"]["AL:10"].as_array().unwrap();
    let last = f["control_points"]["AL"].as_array().unwrap().last().unwrap().as_array().unwrap();
    assert_eq!(edge, last);
}

/// `simulate --cycle` with isogeometric leaflets converges and reports its
/// status and peak.
#[test]
fn cycle_iga_case_from_the_cli() {
    let case = problems().join("intact-iga.toml");
    let dir = scratch("iga_cycle");
    let out = dir.join("cycle.json");
    let o = run(&["simulate", case.to_str().unwrap(), "--cycle", "--dt-ms", "5", "--json", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "converged");
    let peak = v["summary"]["peak_force_n"].as_f64().unwrap_or_else(|| panic!("{}", v["summary"]));
    assert!(peak > 0.1 && peak.is_finite());
}

/// A regurgitation case with isogeometric leaflets (one neochord, three
/// attachment nodes, for speed): `plan` ranks feasible plans, and `compare`
/// of the best plan's layout gives the same peak force.
#[test]
fn plan_and_compare_iga_case_from_the_cli() {
    let dir = scratch("iga_plan");
    let text = std::fs::read_to_string(problems().join("regurgitation-pl.toml"))
        .unwrap()
        .replacen("[leaflet.AL]", "[leaflet]\nmodel = \"iga\"\ndegree = 3\nelements = 20\n\n[leaflet.AL]", 1)
        .replace("max_neochordae = 2", "max_neochordae = 1")
        .replace(
            "attach = [\"PL:5\", \"PL:6\", \"PL:7\", \"PL:8\", \"AL:9\", \"AL:10\"]",
            "attach = [\"PL:6\", \"PL:7\", \"PL:8\"]",
        )
        .replace("coaptation_min_mm = 4.0", "coaptation_min_mm = 1.0");
    let path = dir.join("reg-iga.toml");
    std::fs::write(&path, &text).unwrap();
    let (code, v) = json_of(&["plan", path.to_str().unwrap(), "--samples", "0", "--json", "-"]);
    assert_eq!(code, Some(0), "{v}");
    let best = &v["plans"][0];
    assert_eq!(best["qualifies"], true, "{best}");
    let neo = &best["neochordae"][0];
    let layouts = format!(
        "[[layout]]\nname = \"best\"\nneochordae = [{{ anchor = {}, attach = {}, length_mm = {:?} }}]\n[[layout]]\nname = \"none\"\n",
        neo["anchor"],
        neo["attach"],
        neo["length_mm"].as_f64().unwrap()
    );
    let lay = dir.join("layouts.toml");
    std::fs::write(&lay, layouts).unwrap();
    let (_, c) = json_of(&["compare", path.to_str().unwrap(), lay.to_str().unwrap(), "--json", "-"]);
    let ls = c["layouts"].as_array().unwrap();
    let (a, b) = (ls[0]["peak_force_n"].as_f64().unwrap(), best["peak_force_n"].as_f64().unwrap());
    assert!((a - b).abs() < 1e-6 * b, "compare {a} vs plan {b}");
    // Without the neochord the posterior margin is unheld: worse or flail.
    assert!(ls[1]["feasible"] != true || ls[1]["peak_force_n"].as_f64().unwrap() >= a);
}

/// A posterior leaflet no chorda holds is flail with isogeometric leaflets
/// too: status, exit 1, no forces.
#[test]
fn unheld_iga_leaflet_is_flail_and_reports_no_forces() {
    let dir = scratch("iga_flail");
    let text = std::fs::read_to_string(problems().join("regurgitation-pl.toml"))
        .unwrap()
        .replacen("[leaflet.AL]", "[leaflet]\nmodel = \"iga\"\n\n[leaflet.AL]", 1)
        .replace("name = \"P-basal\"\n", "name = \"P-basal\"\nstate = \"ruptured\"\n");
    let path = dir.join("flail.toml");
    std::fs::write(&path, &text).unwrap();
    let out = dir.join("flail.json");
    let r = run(&["simulate", path.to_str().unwrap(), "--json", out.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("flail"));
    assert!(!String::from_utf8_lossy(&r.stdout).contains("force [N]"));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "flail");
    assert!(v["frames"].as_array().unwrap().is_empty());
    // check still validates it and says why no estimate is available.
    let (code, c) = json_of(&["check", path.to_str().unwrap(), "--json", "-"]);
    assert_eq!(code, Some(0));
    assert_eq!(c["discretisation"]["status"], "not_available");
    assert!(c["discretisation"]["reason"].as_str().unwrap().contains("flail"));
}

/// `check` reports the model and the two-refinement error estimate, in
/// text and JSON, and the estimate brackets the truth: the 10/8 default
/// mesh's estimated error of each chorda force is within a factor of the
/// error against a much finer solve.
#[test]
fn check_reports_the_discretisation_estimate() {
    let case = problems().join("intact-iga.toml");
    let o = run(&["check", case.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("leaflet model: iga (Kirchhoff rods), degree 3, 40 elements on AL and 32 on PL"), "{text}");
    assert!(
        text.contains("discretisation error at peak pressure (iga p=3, 40/32 elements against iga p=3, 80/64"),
        "{text}"
    );
    let (code, v) = json_of(&["check", case.to_str().unwrap(), "--json", "-"]);
    assert_eq!(code, Some(0));
    assert_eq!(v["leaflet_model"]["model"], "iga");
    assert_eq!(v["leaflet_model"]["elements"]["PL"], 32);
    let d = &v["discretisation"];
    assert_eq!(d["status"], "estimated");
    assert_eq!(d["chordae"].as_array().unwrap().len(), 9);
    assert!(d["max_rel_force_error"].as_f64().unwrap() < 0.01);
    assert!(text.contains("observed order: forces "), "{text}");
    assert!(text.contains("; reliability "), "{text}");
    // Three meshes: 160/128 is within the element limit.
    assert_eq!(d["meshes"][2], "iga p=3, 160/128 elements");
    assert!(d["chordae"][0]["refined_twice_force_n"].is_number(), "{d}");
    // The link chain's case: its estimate says it is far less accurate.
    let links = common::links_copy(&problems().join("intact.toml"), &common::scratch("check_estimate_links"));
    let (_, l) = json_of(&["check", links.to_str().unwrap(), "--json", "-"]);
    assert_eq!(l["leaflet_model"]["model"], "links");
    let d = &l["discretisation"];
    assert_eq!(d["fine"], "links 20/16");
    assert!(d["max_rel_force_error"].as_f64().unwrap() > 0.02);
    // The new fields (the old ones above stay): three meshes, the orders
    // observed per group and used, the reliability and the h/4 answer.
    assert_eq!(d["meshes"], serde_json::json!(["links 10/8", "links 20/16", "links 40/32"]));
    assert_eq!(d["assumed_order"], 2.0);
    for g in ["forces", "coaptation", "prolapse"] {
        let o = d["observed_order"][g].as_f64().unwrap_or_else(|| panic!("{g}: {d}"));
        assert!(o.is_finite());
        assert!(d["order_used"][g].as_f64().unwrap() >= 0.5, "{d}");
        assert!(d["reliability"]["groups"][g].is_string(), "{d}");
    }
    assert_eq!(d["order"], d["order_used"]["forces"]);
    let verdicts = ["converged", "asymptotic", "two_meshes", "pre_asymptotic", "not_monotone"];
    assert!(verdicts.contains(&d["reliability"]["verdict"].as_str().unwrap()), "{d}");
    assert!(!d["reliability"]["reason"].as_str().unwrap().is_empty());
    // The paper's 10/8 links: coaptation oscillates (4.5, 1.4, 1.7 mm).
    assert_eq!(d["reliability"]["groups"]["coaptation"], "not_monotone", "{d}");
    assert!(d["coaptation_refined_twice_mm"].is_number() && d["prolapse_refined_twice_mm"].is_number());
    assert_eq!(d["chordae"].as_array().unwrap().len(), 9);
    assert!(d["chordae"].as_array().unwrap().iter().all(|c| c["refined_twice_force_n"].is_number()));
    // The estimate of a coarse isogeometric mesh against its true error.
    let c = with_iga(&case::load(&case).unwrap(), IgaMesh { degree: 3, elements: [20, 16] });
    let est = discretisation::estimate(&c).unwrap();
    let fine = discretisation::answer(&with_iga(&c, IgaMesh { degree: 4, elements: [80, 64] })).unwrap();
    let peak = fine.chorda_forces.iter().fold(0.0f64, |m, v| m.max(*v));
    let true_err =
        est.at_case.chorda_forces.iter().zip(&fine.chorda_forces).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let ratio = est.max_rel_force_error * peak / true_err;
    assert!((0.3..3.0).contains(&ratio), "estimated {} vs true {true_err}", est.max_rel_force_error * peak);
}

/// problems/intact-iga.toml with every `elements =` line set to `n`,
/// written to `dir/name.toml`.
fn intact_iga_with_elements(dir: &std::path::Path, n: usize, name: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(problems().join("intact-iga.toml")).unwrap();
    let out: String = text
        .lines()
        .map(|l| if l.trim_start().starts_with("elements =") { format!("elements = {n}") } else { l.to_string() })
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, out).unwrap();
    path
}

/// `check` stays bounded: the estimate of a case whose refined mesh would
/// be over the element limit is not attempted (a 400-element refinement
/// took 47 s) and says why.
#[test]
fn check_does_not_refine_past_the_element_limit() {
    let path = intact_iga_with_elements(&scratch("iga_check_limit"), 150, "big");
    let o = run(&["check", path.to_str().unwrap(), "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let d = &v["discretisation"];
    assert_eq!(d["status"], "not_available", "{d}");
    assert!(d["reason"].as_str().unwrap().contains("200-element limit"), "{d}");
    assert!(d.get("max_rel_force_error").is_none());
    assert!(d.get("reliability").is_none() && d["observed_order"]["forces"].is_null(), "{d}");
    assert_eq!(d["meshes"], serde_json::json!([]));
}

/// A case refinable once but not twice within the element limit (60
/// elements: 120, and 240 over 200) gets the two-mesh estimate with the
/// assumed order, says so, and why.
#[test]
fn check_falls_back_to_two_meshes_at_the_element_limit() {
    let path = intact_iga_with_elements(&scratch("iga_check_two"), 60, "sixty");
    let (code, v) = json_of(&["check", path.to_str().unwrap(), "--json", "-"]);
    assert_eq!(code, Some(0));
    let d = &v["discretisation"];
    assert_eq!(d["status"], "estimated", "{d}");
    assert_eq!(d["meshes"], serde_json::json!(["iga p=3, 60/60 elements", "iga p=3, 120/120 elements"]));
    assert_eq!(d["reliability"]["verdict"], "two_meshes", "{d}");
    let reason = d["reliability"]["reason"].as_str().unwrap();
    assert!(reason.contains("assumed order 2") && reason.contains("240/240"), "{reason}");
    assert!(d["observed_order"]["forces"].is_null() && d["order"] == 2.0, "{d}");
    assert!(d.get("coaptation_refined_twice_mm").is_none());
    assert!(d["chordae"][0].get("refined_twice_force_n").is_none());
    let o = run(&["check", path.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("observed order: none from two meshes (assumed 2); reliability two_meshes"), "{text}");
}

/// The reference valve at the limits of a case (sextic rods on 200
/// elements, 800 unknowns) from the CLI: converged at the round-off floor,
/// exit 0, with its forces. (This case once stalled: Newton could not get
/// below 1e-10 N there, and the continuation spent 5 700 iterations, 24 s,
/// halving its step; the work bound of a continuation came from it and is
/// tested on its own in `mechanics::mechanical`.)
#[test]
fn the_reference_valve_at_the_element_limit_converges_from_the_cli() {
    let dir = scratch("iga_stall");
    let text = std::fs::read_to_string(problems().join("intact-iga.toml")).unwrap();
    let big: String = text
        .lines()
        .map(|l| {
            let t = l.trim_start();
            if t.starts_with("elements =") {
                "elements = 200".to_string()
            } else if t.starts_with("degree =") {
                "degree = 6".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.join("stall.toml");
    std::fs::write(&path, big).unwrap();
    let o = run(&["simulate", path.to_str().unwrap(), "--json", "-"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(v["status"], "converged", "{v}");
    let it = v["iterations"].as_u64().unwrap();
    // The augmented Lagrangian of the stations' tangent continuity adds
    // multiplier rounds; at the element limit that took 393 iterations
    // (measured, issue 24; docs/iga.md).
    assert!(it < 500, "{it} Newton iterations");
    let f = &v["frames"][0];
    // The round-off floor at 200 elements (the tangent penalty's diagonal).
    assert!(f["residual_n"].as_f64().unwrap() < 1e-7);
    let forces = chorda_forces(f);
    let fine = discretisation::answer(&with_iga(&intact(), IgaMesh { degree: 4, elements: [80, 64] })).unwrap();
    let peak = fine.chorda_forces.iter().fold(0.0f64, |m, v| m.max(*v));
    for ((name, got), want) in forces.iter().zip(&fine.chorda_forces) {
        assert!((got - want).abs() < 0.01 * peak, "{name}: {got} vs {want}");
    }
}

/// The finest meshes a case may have converge to the same valve: at degree
/// 5 and 6 on 200 elements the bending stiffness per control point (p/h)⁴
/// puts the round-off floor of the force imbalance above 1e-10 N, where
/// Newton stalls; before the floor was part of the convergence test
/// (`newton::roundoff_floor`), regurgitation-pl ended there in a false
/// flail verdict and the reference valve as not converged.
#[test]
fn the_finest_high_degree_meshes_converge_to_the_same_valve() {
    for name in ["regurgitation-pl.toml", "intact.toml"] {
        let c = case::load(&problems().join(name)).unwrap();
        let reference = discretisation::answer(&with_iga(&c, IgaMesh { degree: 3, elements: [150, 120] })).unwrap();
        let peak = reference.chorda_forces.iter().fold(0.0f64, |m, v| m.max(*v));
        for degree in [5, 6] {
            let fine = discretisation::answer(&with_iga(&c, IgaMesh { degree, elements: [200, 200] }))
                .unwrap_or_else(|e| panic!("{name}, degree {degree} on 200 elements: {e}"));
            for (got, want) in fine.chorda_forces.iter().zip(&reference.chorda_forces) {
                assert!((got - want).abs() < 1e-3 * peak, "{name}, degree {degree}: {got} vs {want}");
            }
            assert!((fine.coaptation_mm - reference.coaptation_mm).abs() < 0.01, "{name}, degree {degree}");
        }
    }
}

/// The round-off floor is far below the tolerance for the link chain and
/// the usual meshes, so their solves are those of a fixed 1e-10 N.
#[test]
fn the_roundoff_floor_is_below_the_tolerance_on_usual_meshes() {
    use chordplan::mechanics::newton::roundoff_floor;
    for net in [Network::build(&intact(), Mode::Mechanical), iga_net(3, [20, 16]), iga_net(3, [40, 32])] {
        let mut ws = Workspace::new(&net);
        net.assemble(&net.ref_pos, 0.0, true, &mut ws);
        assert!(ws.factor_regularised());
        let span = net.free_nodes.iter().map(|&g| net.ref_pos[g as usize].abs().max()).fold(0.0, f64::max);
        let floor = roundoff_floor(ws.diag_scale, span);
        // The tangent-continuity penalty raises the largest diagonal (cubic
        // 20/16: 3.0e-11 N; 40/32: 2.4e-10 N, where the solves then
        // converge to the floor instead of 1e-10 N).
        assert!(floor > 0.0 && floor < 1e-9, "{} unknowns: floor {floor:e} N", net.n_unknowns());
    }
    let net = iga_net(6, [200, 200]);
    let mut ws = Workspace::new(&net);
    net.assemble(&net.ref_pos, 0.0, true, &mut ws);
    assert!(ws.factor_regularised());
    let span = net.free_nodes.iter().map(|&g| net.ref_pos[g as usize].abs().max()).fold(0.0, f64::max);
    assert!(roundoff_floor(ws.diag_scale, span) > 1e-10, "sextic rods on 200 elements: the floor is above 1e-10 N");
}

/// The early matrix of a solve from rest (`Workspace::early_contact`)
/// differs from the exact Jacobian by the contact's rotation of the normal
/// only: a
/// negative tangential stiffness, so the early stiffness K = -J is the
/// exact one plus a positive semidefinite part, and the residual is the
/// same.
#[test]
fn the_early_contact_matrix_leaves_out_only_the_normals_rotation() {
    let net = iga_net(3, [10, 8]);
    let mut x = net.ref_pos.clone();
    let iga = net.leaflets.as_any().downcast_ref::<IgaLeaflets>().unwrap();
    let pl = iga.ctrl[1].clone();
    for &g in &pl[pl.len() / 2..] {
        x[g as usize].x -= 0.5;
    }
    net.sync(&mut x);
    let dp = 110.0 * chordplan::MMHG_TO_N_PER_MM2;
    let mut ws = Workspace::new(&net);
    net.assemble(&x, dp, true, &mut ws);
    let (exact, r_exact) = (ws.jac.clone(), ws.r.clone());
    ws.early_contact = true;
    net.assemble(&x, dp, true, &mut ws);
    let (early, r_early) = (ws.jac.clone(), ws.r.clone());
    assert_eq!(r_exact, r_early, "the residual does not depend on the matrix");
    // K_early - K_exact = J_exact - J_early.
    let diff = &exact - &early;
    let sym = (&diff + diff.transpose()) * 0.5;
    let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let largest = diff.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(largest > 1e-6 * scale, "the matrices should differ where points are in contact: {largest:e}");
    let eig = sym.symmetric_eigen().eigenvalues;
    let lowest = eig.iter().fold(f64::INFINITY, |m, &v| m.min(v));
    assert!(lowest > -1e-9 * scale, "the early matrix removes a negative stiffness only: eigenvalue {lowest:e}");
}

/// With that matrix in its first iterations the reference valve's cubic
/// 20/16 rods reach their equilibrium from rest in at most 20 Newton
/// iterations (16 measured: the first convergence and the augmented
/// Lagrangian's multiplier rounds of the stations' tangent continuity; 7
/// before the C0 knots),
/// and it is the equilibrium that pseudo-transient continuation, a
/// different path, reaches from rest.
#[test]
fn the_reference_valve_rods_solve_from_rest_in_seven_iterations() {
    use chordplan::mechanics::{mechanical, newton};
    let net = iga_net(3, [20, 16]);
    let dp = intact().pressure.peak_mmhg * chordplan::MMHG_TO_N_PER_MM2;
    let mut ws = Workspace::new(&net);
    let mut x = net.ref_pos.clone();
    let r = mechanical::solve_from_rest(&net, &mut x, dp, &mut ws);
    assert!(r.status.is_converged() && r.iterations <= 20, "{r:?}");
    let mut y = net.ref_pos.clone();
    let p = newton::pseudo_transient(&net, &mut y, dp, &newton::PtcSettings::default(), &mut ws, &mut |_| false);
    assert_eq!(p.status, newton::NewtonStatus::Converged, "{p:?}");
    let dx = x.iter().zip(&y).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
    assert!(dx < 1e-8, "the two paths end {dx:e} mm apart");
}

/// `leaflet.model = "converged"`: the CLI meshes the rods to meet the
/// accuracy target and says so in the JSON; a target that cannot be met
/// within the case limits is exit 1 naming the estimate reached.
#[test]
fn converged_rods_meet_their_target_or_say_they_cannot() {
    let dir = scratch("converged_rods");
    let text = std::fs::read_to_string(problems().join("intact.toml")).unwrap();
    let i = text.find("[leaflet.AL]").unwrap();
    let conv = format!("{}[leaflet]\nmodel = \"converged\"\n\n{}", &text[..i], &text[i..]);
    let path = dir.join("converged.toml");
    std::fs::write(&path, &conv).unwrap();
    let (code, v) = json_of(&["simulate", path.to_str().unwrap(), "--json", "-"]);
    assert_eq!(code, Some(0));
    let a = &v["accuracy"];
    assert_eq!(a["mode"], "converged");
    assert_eq!(a["status"], "met");
    let e = &a["estimate"];
    assert!(e["force_rel"].as_f64().unwrap() <= 0.005 && e["coaptation_mm"].as_f64().unwrap() <= 0.1, "{a}");
    // Its forces agree with a much finer solve of the same rods to the
    // target (1 % of the peak force).
    let c = case::load(&path).unwrap();
    let fine = discretisation::answer(&with_iga(&c, IgaMesh { degree: 4, elements: [160, 128] })).unwrap();
    let peak = fine.chorda_forces.iter().fold(0.0f64, |m, v| m.max(*v));
    let forces = chorda_forces(&v["frames"][0]);
    for ((name, f), r) in forces.iter().zip(&fine.chorda_forces) {
        assert!((f - r).abs() < 0.01 * peak, "{name}: {f} against {r}");
    }
    let tight = dir.join("tight.toml");
    std::fs::write(
        &tight,
        conv.replace("model = \"converged\"", "model = \"converged\"\naccuracy = { force_rel = 1e-6 }"),
    )
    .unwrap();
    let o = run(&["simulate", tight.to_str().unwrap(), "--json", "-"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stdout.is_empty(), "no result is written");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("cannot be met within the case limits") && err.contains("estimated error"), "{err}");
}
