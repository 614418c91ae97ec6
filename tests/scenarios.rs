//! The paper's qualitative results (section 5) on the cases in problems/,
//! and the force balance of every problem. Status first, then numbers.

mod common;

use chordplan::case::{self, Case};
use chordplan::mechanics::Status;
use chordplan::mechanics::mechanical;
use chordplan::mechanics::network::{Mode, Network, Workspace};
use chordplan::mechanics::results::{self, Frame};
use chordplan::mechanics::simulate::{self, Outcome};
use chordplan::{MMHG_TO_N_PER_MM2, Vec2};
use common::*;

/// A problem on the paper's link chain (`model = "links"`): the paper's
/// scenarios were computed on it, and so are these tests (issue 24). What
/// of them holds on the converged rods, the default, is
/// [`paper_scenarios_on_the_converged_valve`].
fn load(name: &str) -> Case {
    let path = problems().join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{e}"));
    case::parse(&links_text(&text), &path).unwrap_or_else(|e| panic!("{e}"))
}

/// A problem as shipped (the converged rods).
fn load_default(name: &str) -> Case {
    case::load(&problems().join(name)).unwrap_or_else(|e| panic!("{e}"))
}

fn solve(name: &str) -> Outcome {
    solve_case(name, &load(name))
}

fn solve_case(name: &str, c: &Case) -> Outcome {
    let o = simulate::static_solve(c, Mode::Mechanical);
    assert_eq!(o.report.status, Status::Converged, "{name}: {:?}", o.report);
    o
}

/// The paper's section 5 claims re-checked on the converged rods (issue
/// 24, deliverable 5): each one's direction holds, some magnitudes do not,
/// and one claim fails. Measured: a broken marginal chorda raises its
/// neighbours by 9-30 % (the chain: more than 10 % each; A-marg-1 rises
/// 8.8 % on the rods); four neochordae lower the margin's load cv by 8.5 %
/// (0.859 -> 0.786; the chain: more than 20 %) and its peak; the intact
/// reference valve coapts over 1.9 mm, not the 4 mm the chain gave, so
/// "intact >= 4 mm, broken posterior marginals < 4 mm" fails on its first
/// half (coaptation still falls, 1.92 -> 1.14 mm, and prolapse rises).
#[test]
fn paper_scenarios_on_the_converged_valve() {
    let solve_d = |n: &str| solve_case(n, &load_default(n));
    let intact = solve_d("intact.toml");
    for (file, broken, neighbours) in [
        ("broken-marginal-al.toml", "A-marg-2", ["A-marg-1", "A-marg-3"]),
        ("broken-marginal-pl.toml", "P-marg-2", ["P-marg-1", "P-marg-3"]),
    ] {
        let b = solve_d(file);
        assert_eq!(force(&b.frames[0], broken), 0.0);
        for n in neighbours {
            let (fi, fb) = (force(&intact.frames[0], n), force(&b.frames[0], n));
            assert!(fb > 1.05 * fi, "{file}: {n} {fi} -> {fb}");
        }
    }
    let broken = solve_d("broken-marginal-both.toml");
    let repaired = solve_d("neochordae-four.toml");
    let margin = ["AL:8", "AL:9", "AL:10", "PL:6", "PL:7", "PL:8"];
    let cv_all = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt() / m
    };
    let (cb, cr) = (cv_all(&node_loads(&broken, &margin)), cv_all(&node_loads(&repaired, &margin)));
    assert!(cr < 0.95 * cb && cr > 0.8 * cb, "margin cv {cb} -> {cr}");
    let i = intact.summary.unwrap();
    let r = solve_d("regurgitation-pl.toml").summary.unwrap();
    assert!(i.coaptation_mm < 2.5 && r.coaptation_mm < i.coaptation_mm, "{} -> {}", i.coaptation_mm, r.coaptation_mm);
    assert!(r.prolapse_mm > i.prolapse_mm);
}

fn force(f: &Frame, chorda: &str) -> f64 {
    f.chordae.iter().find(|c| c.name == chorda).unwrap_or_else(|| panic!("no chorda {chorda}")).force_n
}

/// Total chordal force pulling on each leaflet node named in `nodes`.
fn node_loads(o: &Outcome, nodes: &[&str]) -> Vec<f64> {
    let f = &o.frames[0];
    nodes
        .iter()
        .map(|n| {
            let g = o.net.node(n).unwrap();
            o.net.segments.iter().zip(&f.segments).filter(|(s, _)| s.a == g || s.b == g).map(|(_, st)| st.force_n).sum()
        })
        .collect()
}

#[test]
fn every_problem_balances_to_1e_9_newton() {
    let mut n = 0;
    for entry in std::fs::read_dir(problems()).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let c = case::load(&p).unwrap_or_else(|e| panic!("{e}"));
            for mode in [Mode::Mechanical, Mode::Kinematic] {
                let o = simulate::static_solve(&c, mode);
                assert_eq!(o.report.status, Status::Converged, "{}: {mode:?} {:?}", p.display(), o.report);
                assert!(o.report.residual_n < 1e-9, "{}: residual {}", p.display(), o.report.residual_n);
            }
            n += 1;
        }
    }
    assert!(n >= 8, "only {n} problems");
}

#[test]
fn broken_marginal_chorda_overloads_its_neighbours() {
    let intact = solve("intact.toml");
    for (file, broken, neighbours, node) in [
        ("broken-marginal-al.toml", "A-marg-2", ["A-marg-1", "A-marg-3"], "AL:9"),
        ("broken-marginal-pl.toml", "P-marg-2", ["P-marg-1", "P-marg-3"], "PL:7"),
    ] {
        let b = solve(file);
        let (fi, fb) = (&intact.frames[0], &b.frames[0]);
        // Its own part of the leaflet is unloaded: nothing pulls on the node.
        assert_eq!(force(fb, broken), 0.0);
        assert!(node_loads(&b, &[node])[0] < 1e-12);
        assert!(node_loads(&intact, &[node])[0] > 0.02);
        for n in neighbours {
            assert!(force(fb, n) > 1.1 * force(fi, n), "{file}: {n} {} -> {}", force(fi, n), force(fb, n));
        }
    }
}

#[test]
fn four_neochordae_make_the_margin_uniform_and_lower_the_peak() {
    let broken = solve("broken-marginal-both.toml");
    let repaired = solve("neochordae-four.toml");
    let margin = ["AL:8", "AL:9", "AL:10", "PL:6", "PL:7", "PL:8"];
    let lb = node_loads(&broken, &margin);
    let lr = node_loads(&repaired, &margin);
    // cv over every margin node (zeros included: an unsupported node is
    // the non-uniformity a surgeon repairs).
    let cv_all = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt() / m
    };
    assert!(cv_all(&lr) < 0.8 * cv_all(&lb), "margin cv {} -> {}", cv_all(&lb), cv_all(&lr));
    let peak = |o: &Outcome| node_loads(o, &margin).iter().cloned().fold(0.0, f64::max);
    assert!(peak(&repaired) < 0.95 * peak(&broken), "peak margin load {} -> {}", peak(&broken), peak(&repaired));
    // Every native marginal chorda left carries less.
    for n in ["A-marg-1", "A-marg-3", "P-marg-1", "P-marg-3"] {
        assert!(force(&repaired.frames[0], n) < force(&broken.frames[0], n), "{n}");
    }
}

#[test]
fn cutting_the_seagull_segment_shifts_its_load_to_its_siblings() {
    let c = load("intact.toml");
    let mut net = Network::build(&c, Mode::Mechanical);
    let dp = c.pressure.peak_mmhg * MMHG_TO_N_PER_MM2;
    let mut ws = Workspace::new(&net);
    let mut x = net.ref_pos.clone();
    assert!(mechanical::solve_from_rest(&net, &mut x, dp, &mut ws).status.is_converged());
    let ci = net.chordae.iter().position(|ch| ch.name == "A-basal").unwrap();
    let segs = net.chordae[ci].segments.clone();
    let before: Vec<f64> = segs.clone().map(|k| results::segment_force(&net, k, &x)).collect();
    // The central segment (index 2, b -> AL:4) is the short one.
    net.segments[segs.start + 2].active = false;
    let rep = mechanical::resolve_warm(&net, &mut x, dp, &mut ws);
    assert!(rep.status.is_converged(), "{rep:?}");
    let after: Vec<f64> = segs.clone().map(|k| results::segment_force(&net, k, &x)).collect();
    assert!(before[2] > 0.05, "the seagull segment was loaded: {before:?}");
    assert_eq!(after[2], 0.0);
    assert!(after[1] > before[1] && after[3] > before[3], "siblings {before:?} -> {after:?}");
    // The repair file (cut + two neochordae) lowers the peak of the chorda.
    let repaired = solve("seagull-cut.toml");
    let intact = solve("intact.toml");
    assert!(force(&repaired.frames[0], "A-basal") < 0.9 * force(&intact.frames[0], "A-basal"));
}

#[test]
fn disease_level_strength_raises_the_utilisation() {
    let h = solve("intact.toml");
    let d = solve("intact-disease.toml");
    let (sh, sd) = (h.summary.unwrap(), d.summary.unwrap());
    assert!((sh.peak_force_n - sd.peak_force_n).abs() < 1e-12, "same forces");
    assert!(sd.max_utilisation > 4.0 * sh.max_utilisation, "{} -> {}", sh.max_utilisation, sd.max_utilisation);
}

#[test]
fn broken_posterior_marginals_lose_coaptation() {
    let i = solve("intact.toml").summary.unwrap();
    let r = solve("regurgitation-pl.toml").summary.unwrap();
    assert!(i.coaptation_mm >= 4.0 && r.coaptation_mm < 4.0, "{} -> {}", i.coaptation_mm, r.coaptation_mm);
    assert!(r.prolapse_mm > i.prolapse_mm);
}

/// A hinged one-link leaflet held by one linear chorda, against the moment
/// balance about the hinge: the follower pressure on a link of length l
/// gives dp w l² / 2 (half of dp w l at the free end), which the chorda
/// must balance with F d, d the distance from the hinge to the chorda's line.
#[test]
fn one_link_leaflet_obeys_its_moment_balance() {
    let text = r#"
format = 1
name = "one-link"
[slice]
width_mm = 4.0
[leaflet.AL]
points_mm = [[0.0, 0.0], [10.0, -2.0]]
links = 1
[leaflet.PL]
points_mm = [[60.0, 0.0], [50.0, -2.0]]
links = 1
[papillary]
PA = [6.0, -25.0]
PB = [54.0, -25.0]
[[chorda]]
name = "A"
kind = "marginal"
segments = [["PA", "AL:1"]]
cross_section_mm2 = 0.5
law = "linear"
stiffness_n_per_mm = 2.0
[[chorda]]
name = "B"
kind = "marginal"
segments = [["PB", "PL:1"]]
cross_section_mm2 = 0.5
law = "linear"
stiffness_n_per_mm = 2.0
[pressure]
peak_mmhg = 100.0
"#;
    let c = case_from(text);
    let o = simulate::static_solve(&c, Mode::Mechanical);
    assert_eq!(o.report.status, Status::Converged, "{:?}", o.report);
    let tip = o.x[o.net.node("AL:1").unwrap() as usize];
    let pm = Vec2::new(6.0, -25.0);
    let l = tip.norm();
    let u = (pm - tip) / (pm - tip).norm();
    let d = (tip.x * u.y - tip.y * u.x).abs();
    let dp = 100.0 * MMHG_TO_N_PER_MM2;
    let expected = dp * 4.0 * l * l / 2.0 / d;
    let f = force(&o.frames[0], "A");
    assert!((f - expected).abs() < 1e-9 * expected, "chorda {f} vs moment balance {expected}");
    // And the chorda force is its law at its length.
    assert!((f - 2.0 * ((pm - tip).norm() - (pm - Vec2::new(10.0, -2.0)).norm())).abs() < 1e-9);
}

/// A leaflet no chorda holds has no equilibrium under a follower load: the
/// solve says `flail` with the node and reports no forces; the CLI exits 1
/// and still writes its JSON.
#[test]
fn unheld_leaflet_is_flail_and_reports_no_forces() {
    let dir = scratch("flail");
    let text = std::fs::read_to_string(problems().join("regurgitation-pl.toml"))
        .unwrap()
        .replace("name = \"P-basal\"\n", "name = \"P-basal\"\nstate = \"ruptured\"\n");
    let path = dir.join("flail.toml");
    std::fs::write(&path, &text).unwrap();
    let c = case::load(&path).unwrap();
    let o = simulate::static_solve(&c, Mode::Mechanical);
    assert_eq!(o.report.status, Status::Flail { node: "PL:8".into() });
    assert!(o.frames.is_empty() && o.summary.is_none());
    let out = dir.join("flail.json");
    let r = run(&["simulate", path.to_str().unwrap(), "--json", out.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("flail"));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "flail");
    assert_eq!(v["node"], "PL:8");
    assert!(v["frames"].as_array().unwrap().is_empty());
    assert!(v["summary"].is_null());
}

/// The warm start: after a 0.5 mm change of one neochord length the warm
/// re-solve reaches the same equilibrium as a solve from rest.
#[test]
fn warm_resolve_matches_cold_solve() {
    let c = load("neochordae-four.toml");
    let mut net = Network::build(&c, Mode::Mechanical);
    let dp = c.pressure.peak_mmhg * MMHG_TO_N_PER_MM2;
    let mut ws = Workspace::new(&net);
    let mut x = net.ref_pos.clone();
    assert!(mechanical::solve_from_rest(&net, &mut x, dp, &mut ws).status.is_converged());
    let seg = net.chordae.iter().find(|ch| ch.name == "N-P7").unwrap().segments.start;
    let l = net.segments[seg].rest - 0.5;
    let suture = chordplan::tissue::Suture::default();
    net.set_neochord_length(seg, l, suture.stiffness(l));
    let rep = mechanical::resolve_warm(&net, &mut x, dp, &mut ws);
    assert!(rep.status.is_converged() && rep.method == "warm", "{rep:?}");
    let mut y = net.ref_pos.clone();
    assert!(mechanical::solve_from_rest(&net, &mut y, dp, &mut ws).status.is_converged());
    for (a, b) in x.iter().zip(&y) {
        assert!((a - b).norm() < 1e-8);
    }
    assert!(rep.iterations <= 6, "warm start took {} iterations", rep.iterations);
}

/// Regression: a posterior leaflet whose chordae are all 4 mm slack at rest
/// has an equilibrium (it swings up until they engage), but the swing is a
/// zero-stiffness mode: Newton's capped steps crawl along it. With 40
/// iterations per load step the solve stalled and was reported as flail;
/// it now converges, with the leaflet prolapsing.
#[test]
fn leaflet_with_all_chordae_slack_swings_until_they_engage() {
    let mut text = links_text(&std::fs::read_to_string(problems().join("intact.toml")).unwrap());
    let c0 = case_from(&text);
    for name in ["P-marg-1", "P-marg-2", "P-marg-3", "P-basal"] {
        let ch = c0.chordae.iter().find(|c| c.name == name).unwrap();
        let rest: Vec<String> = ch.segments.iter().map(|s| format!("{}", s.rest_mm + 4.0)).collect();
        text = text
            .replace(&format!("name = \"{name}\"\n"), &format!("name = \"{name}\"\nrest_mm = [{}]\n", rest.join(", ")));
    }
    let c = case_from(&text);
    let o = simulate::static_solve(&c, Mode::Mechanical);
    assert_eq!(o.report.status, Status::Converged, "{:?}", o.report);
    assert!(o.report.residual_n < 1e-9);
    let s = o.summary.unwrap();
    assert!(s.prolapse_mm > 2.0, "prolapse {}", s.prolapse_mm);
    assert!(force(&o.frames[0], "P-marg-3") > 0.01 || force(&o.frames[0], "P-marg-1") > 0.01);
}

/// A case's network, its peak pressure (N/mm²), a workspace and the base
/// valve's recorded path from rest.
fn recorded_base(c: &Case) -> (Network, f64, Workspace, mechanical::BasePath) {
    let net = Network::build(c, Mode::Mechanical);
    let dp = c.pressure.peak_mmhg * MMHG_TO_N_PER_MM2;
    let mut ws = Workspace::new(&net);
    let base = mechanical::BasePath::record(&net, dp, &mut ws);
    (net, dp, ws, base)
}

/// Deliverable 3 of issue 9: the reported numbers of a layout come from its
/// solve from rest (a valve with contact can have two equilibria, and the
/// path from rest picks one). `solve_from_base` resumes the base valve's
/// recorded path at the last step before the layout's neochordae first
/// engage, and must give exactly the solve from rest: the same status, the
/// same iterations and bit-identical positions, over many lengths of one
/// and two neochordae on the flail-margin valve (and a cut).
#[test]
fn solve_from_base_is_the_solve_from_rest_bit_for_bit() {
    let (base_net, dp, mut ws, base) = recorded_base(&load("regurgitation-pl.toml"));
    let mut x = base_net.ref_pos.clone();
    let r = mechanical::solve_from_rest(&base_net, &mut x, dp, &mut ws);
    assert_eq!((&r.status, r.iterations), (&base.report.status, base.report.iterations));
    assert_eq!(x, base.x);
    let suture = chordplan::tissue::Suture::default();
    let (mut resumed, mut total, mut saved, mut spent) = (0, 0, 0usize, 0usize);
    let layouts: [&[(&str, &str)]; 5] = [
        &[("PMP", "PL:8")],
        &[("PMP", "PL:6")],
        &[("PMA", "AL:10")],
        &[("PMA", "PL:7")],
        &[("PMP", "PL:8"), ("PMP", "PL:6")],
    ];
    for (li, layout) in layouts.iter().enumerate() {
        for k in 0..=44 {
            let l = 8.0 + 0.5 * k as f64 + 0.01 * li as f64;
            let mut net = base_net.clone();
            for (j, (a, b)) in layout.iter().enumerate() {
                let lj = l + 1.5 * j as f64;
                net.add_neochord(
                    format!("N{j}"),
                    net.node(a).unwrap(),
                    net.node(b).unwrap(),
                    lj,
                    suture.stiffness(lj),
                    30.0,
                );
            }
            if li == 4 && k % 2 == 0 {
                // Cut the PL:2 branch of the posterior basal chorda too.
                let ci = net.chordae.iter().position(|ch| ch.name == "P-basal").unwrap();
                let s = net.chordae[ci].segments.start + 1;
                net.segments[s].active = false;
            }
            let mut y = net.ref_pos.clone();
            let a = mechanical::solve_from_rest(&net, &mut y, dp, &mut ws);
            let mut z = vec![Vec2::zeros(); y.len()];
            let b = mechanical::solve_from_base(&net, &base, &mut z, dp, &mut ws);
            assert_eq!(a.status, b.status, "{layout:?} at {l} mm");
            assert_eq!(a.iterations, b.iterations, "{layout:?} at {l} mm");
            assert!(y == z, "{layout:?} at {l} mm: positions differ");
            total += 1;
            if let Some(i) = base.resume_index(&net, dp).filter(|&i| i > 0) {
                resumed += 1;
                let _ = i;
            }
            spent += a.iterations;
            saved += a.iterations.saturating_sub(a.iterations.min(b.iterations));
        }
    }
    let _ = (saved, spent);
    // Neochordae longer than their span at rest start slack: those resume.
    assert!(resumed * 4 >= total, "only {resumed} of {total} layouts resumed the base path");
}

/// A valve that is flail before repair (no chorda holds the posterior
/// leaflet) gives its layouts a warm start all the same: the rest of the
/// valve at peak pressure with the flail leaflet held in its reference
/// geometry. A neochord sewn near its span then converges from it (in
/// about as many iterations as from rest: 10 against 9, the solve from rest
/// growing its step cap) to the equilibrium the solve from rest
/// finds, instead of failing a 200-iteration Newton from the reference
/// geometry first.
#[test]
fn flail_base_gives_a_warm_start_with_the_leaflet_held() {
    let text = std::fs::read_to_string(problems().join("regurgitation-pl.toml"))
        .unwrap()
        .replace("name = \"P-basal\"\n", "name = \"P-basal\"\nstate = \"ruptured\"\n");
    let c = case_from(&text);
    let base = Network::build(&c, Mode::Mechanical);
    let dp = c.pressure.peak_mmhg * MMHG_TO_N_PER_MM2;
    let mut ws = Workspace::new(&base);
    let wb = mechanical::WarmBase::of(&base, dp, &mut ws);
    assert_eq!(wb.report.status, Status::Flail { node: "PL:8".into() });
    assert_eq!(wb.held.as_deref(), Some("PL:8"));
    // The posterior leaflet stays where it was drawn; the anterior moved.
    for (side, moved) in [(0, true), (1, false)] {
        let d = base.leaflet_nodes[side]
            .iter()
            .map(|&g| (wb.x[g as usize] - base.ref_pos[g as usize]).norm())
            .fold(0.0, f64::max);
        assert_eq!(d > 0.1, moved, "leaflet {side} moved {d} mm");
    }
    let suture = chordplan::tissue::Suture::default();
    let mut net = base.clone();
    let (pmp, pl8) = (net.node("PMP").unwrap(), net.node("PL:8").unwrap());
    let span = (net.ref_pos[pl8 as usize] - net.ref_pos[pmp as usize]).norm();
    net.add_neochord("N1".into(), pmp, pl8, span - 1.0, suture.stiffness(span - 1.0), 30.0);
    let mut ws = Workspace::new(&net);
    let mut x = wb.x.clone();
    let warm = mechanical::resolve_warm(&net, &mut x, dp, &mut ws);
    assert!(warm.status.is_converged() && warm.method == "warm", "{warm:?}");
    let mut y = net.ref_pos.clone();
    let cold = mechanical::solve_from_rest(&net, &mut y, dp, &mut ws);
    assert!(cold.status.is_converged());
    assert!(warm.iterations <= cold.iterations + 2, "warm {} vs cold {}", warm.iterations, cold.iterations);
    let d = x.iter().zip(&y).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
    assert!(d < 1e-6, "warm and cold equilibria differ by {d} mm");
}

/// The reported equilibrium of a layout does not flip branch between
/// neochord lengths 0.01 mm apart (with contact and follower pressure a
/// valve can have two; the solve from rest must pick one by a path that
/// depends smoothly on the length): on regurgitation-pl, two sweeps of 101
/// lengths where a Newton that grew its step cap once landed single
/// lengths on the other branch (coaptation 0.4-0.7 mm between neighbours
/// at 3.59 mm). No point may differ from two neighbours that agree.
#[test]
fn neochord_length_sweeps_stay_on_one_branch() {
    use chordplan::case::Side;
    use chordplan::planner::compare::{NamedLayout, compare};
    use chordplan::planner::{Layout, NeoSpec};
    let case = load("regurgitation-pl.toml");
    let pm = |name: &str| case.papillary_index(name).unwrap();
    let mut layouts = Vec::new();
    for (anchor, k, from) in [("PMP", 6, 21.4), ("PMA", 8, 20.0)] {
        for i in 0..=100 {
            let l = from + 0.01 * i as f64;
            layouts.push(NamedLayout {
                name: format!("{anchor}>PL:{k}@{l:.2}"),
                layout: Layout {
                    neos: vec![NeoSpec { anchor: pm(anchor), attach: (Side::PL, k), length_mm: l }],
                    cuts: Vec::new(),
                },
            });
        }
    }
    let (out, _) = compare(&case, &layouts, false, false).unwrap();
    assert!(out.iter().all(|c| c.metrics.status.is_converged()));
    for sweep in out.chunks(101) {
        for w in sweep.windows(3) {
            let c = |i: usize| w[i].metrics.summary.coaptation_mm;
            let f = |i: usize| w[i].metrics.summary.peak_force_n;
            let neighbours_agree = (c(0) - c(2)).abs() < 0.02 && (f(0) - f(2)).abs() < 2e-3;
            let odd = (c(1) - c(0)).abs() > 0.1 || (f(1) - f(0)).abs() > 0.02;
            assert!(
                !(neighbours_agree && odd),
                "{} is on another branch: coaptation {:.3} mm, peak {:.4} N between {:.3} and {:.3} mm",
                w[1].name,
                c(1),
                f(1),
                c(0),
                c(2)
            );
        }
    }
}

/// On the converged rods (the default) the resumed path is not bit for bit
/// the solve from rest: the tangent-continuity multipliers are updated
/// after each converged load step, and the resumed path's first update
/// starts from the recorded step's multipliers, so the last bits differ.
/// Measured over 135 single-neochord layouts of this valve: 59 differ, by
/// at most 1.5e-11 mm, with the same status everywhere.
#[test]
fn solve_from_base_matches_the_solve_from_rest_on_the_rods() {
    let (base_net, dp, mut ws, base) = recorded_base(&load_default("regurgitation-pl.toml"));
    let suture = chordplan::tissue::Suture::default();
    for (a, b) in [("PMP", "PL:8"), ("PMA", "PL:7")] {
        for k in (0..=44).step_by(4) {
            let l = 8.0 + 0.5 * k as f64;
            let mut net = base_net.clone();
            net.add_neochord("N1".into(), net.node(a).unwrap(), net.node(b).unwrap(), l, suture.stiffness(l), 30.0);
            let mut y = net.ref_pos.clone();
            let ra = mechanical::solve_from_rest(&net, &mut y, dp, &mut ws);
            let mut z = vec![Vec2::zeros(); y.len()];
            let rb = mechanical::solve_from_base(&net, &base, &mut z, dp, &mut ws);
            assert_eq!(ra.status, rb.status, "{a}>{b} at {l} mm");
            let d = y.iter().zip(&z).take(net.names.len()).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max);
            assert!(d < 1e-9, "{a}>{b} at {l} mm: positions differ by {d:e} mm");
        }
    }
}
