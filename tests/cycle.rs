//! The cardiac cycle: the five-element law over time on moving tracks,
//! second-order accuracy in dt, energy, rupture cascades, and the CLI.

mod common;

use chordplan::case;
use chordplan::mechanics::Status;
use chordplan::mechanics::cycle::{self, CycleSettings};
use chordplan::mechanics::network::Mode;
use common::*;

/// One chorda from a papillary tip moving on a periodic track to a fixed
/// leaflet node, with the law given (`five_element = {...}` or linear).
fn moving_pm_case(law: &str) -> String {
    format!(
        r#"
format = 1
name = "moving-pm"
[slice]
period_s = 0.96
[leaflet.AL]
points_mm = [[-14.0, 0.0], [-4.0, -4.0], [3.0, -9.0]]
[leaflet.PL]
points_mm = [[15.0, 0.0], [9.0, -5.0], [5.0, -9.0]]
[papillary]
PMA = [-3.0, -27.0]
PMP = [7.0, -27.0]
[[chorda]]
name = "C"
kind = "marginal"
segments = [["PMA", "AL:10"]]
cross_section_mm2 = 0.8
{law}
[motion.track.PMA]
t_s = [0.0, 0.24, 0.48, 0.72]
xy_mm = [[-3.0, -27.0], [-3.4, -28.6], [-3.2, -27.9], [-2.9, -26.6]]
"#
    )
}

fn force_at(res: &cycle::CycleResult, t: f64) -> f64 {
    let s = res.steps.iter().find(|s| (s.t_s - t).abs() < 1e-9).unwrap_or_else(|| panic!("no step at {t}"));
    s.chorda_forces[0]
}

/// Halving dt shrinks the error about fourfold: the exact exponential arm
/// update with the elongation linear within a step is second order.
#[test]
fn halving_dt_shrinks_the_error_fourfold() {
    for law in [
        "law = \"five_element\"\nfive_element = { ep = 0.92, e1 = 0.31, e2 = 0.28, eta1 = 0.5, eta2 = 0.05 }",
        "law = \"table1\"",
    ] {
        let c = case_from(&moving_pm_case(law));
        let run = |dt: f64| cycle::run(&c, Mode::Kinematic, &CycleSettings { dt_s: dt, every: 1 }).unwrap();
        let reference = run(0.25e-3);
        assert_eq!(reference.report.status, Status::Converged);
        let mut errs = Vec::new();
        for dt in [16e-3, 8e-3, 4e-3] {
            let r = run(dt);
            // Largest error over the times all runs share.
            let e = [0.16, 0.32, 0.48, 0.64, 0.8]
                .iter()
                .map(|&t| (force_at(&r, t) - force_at(&reference, t)).abs())
                .fold(0.0, f64::max);
            errs.push(e);
        }
        let peak = reference.steps.iter().map(|s| s.chorda_forces[0]).fold(0.0, f64::max);
        assert!(peak > 0.3, "the chorda is loaded: {peak}");
        if law.contains("five_element") {
            for w in errs.windows(2) {
                let ratio = w[0] / w[1];
                assert!((3.0..5.5).contains(&ratio), "{law}: errors {errs:?}, ratio {ratio}");
            }
        } else {
            // Table 1's parameters are piecewise linear in the elongation;
            // the steps that cross a row (or the slack kink) are only first
            // order locally, so the ratio is not clean, but the error is
            // small and shrinks.
            assert!(errs[2] < errs[0] && errs[2] < 1e-4 * peak, "{law}: errors {errs:?}");
        }
    }
}

#[test]
fn dissipation_is_non_negative_and_zero_for_elastic_laws() {
    let c = case_from(&moving_pm_case("law = \"linear\"\nstiffness_n_per_mm = 1.5"));
    let r = cycle::run(&c, Mode::Kinematic, &CycleSettings::default()).unwrap();
    assert_eq!(r.report.status, Status::Converged);
    assert_eq!(r.energy.dissipated_mj, 0.0);
    let c = case_from(&moving_pm_case("law = \"table1\""));
    let r = cycle::run(&c, Mode::Kinematic, &CycleSettings::default()).unwrap();
    assert!(r.energy.dissipated_mj > 0.0);
    // On the intact valve over a cycle the pressure's work is what the
    // dashpots dissipate (the annulus is fixed and the state nearly returns).
    // On the link chain: on the converged rods the reference valve's rest
    // curves sit 0.715 mm apart in the coaptation zone where the contact
    // gap is 1.0 mm, so the rest state is not an equilibrium; the t = 0
    // solve swings the anterior leaflet off and it snaps back at the onset
    // of systole, a step the trapezoid rule misprices (W - D = 0.013 mJ at
    // dt 1 ms, D = 0.0034 mJ; docs/iga.md). With a rest that keeps the gap
    // the rods balance too (`rod_pressure_work_balances_dissipation_when_the_rest_keeps_the_gap`).
    let text = std::fs::read_to_string(problems().join("intact.toml")).unwrap();
    let c = case_from(&links_text(&text));
    let r = cycle::run(&c, Mode::Mechanical, &CycleSettings::default()).unwrap();
    assert_eq!(r.report.status, Status::Converged);
    let (w, d) = (r.energy.work_pressure_mj, r.energy.dissipated_mj);
    assert!(d > 0.0 && (w - d).abs() < 0.05 * d, "work {w} dissipated {d}");
}

/// The pressure's work on the isogeometric rods (`model = "converged"`)
/// balances the dashpots over a cycle too, on the intact valve with the
/// posterior coaptation zone 0.35 mm further out: there the rods' fitted
/// rest curves keep the contact gap (on intact.toml itself they are
/// 0.71 mm apart at rest, inside the 1 mm gap, so the solve at t = 0 turns
/// the anterior rod 0.052 rad about its hinge until contact clears,
/// slackening A-marg-1 by 1.08 mm, and the rod snaps back across that
/// rigid mode at the first pressure sample: the trapezoid of one step then
/// books 0.5 f1 dx of a jump that carries almost no work, W = 4.9 D at
/// 1 ms, 2.1 D at 0.1 ms). Measured: W 0.003364, D 0.003242 mJ (+3.8 %) at
/// 1 ms; -0.4 % at 0.25 ms.
#[test]
fn rod_pressure_work_balances_dissipation_when_the_rest_keeps_the_gap() {
    let text = std::fs::read_to_string(problems().join("intact.toml")).unwrap();
    let pl = "[5.100, -5.500], [5.100, -7.450], [5.100, -9.400]";
    assert!(text.contains(pl));
    let text = text.replace(pl, "[5.450, -5.500], [5.450, -7.450], [5.450, -9.400]").replacen(
        "[leaflet.AL]",
        "[leaflet]\nmodel = \"converged\"\n\n[leaflet.AL]",
        1,
    );
    let c = case_from(&text);
    let r = cycle::run(&c, Mode::Mechanical, &CycleSettings::default()).unwrap();
    assert_eq!(r.report.status, Status::Converged);
    let (w, d) = (r.energy.work_pressure_mj, r.energy.dissipated_mj);
    assert!(d > 0.0 && (w - d).abs() < 0.05 * d, "work {w} dissipated {d}");
}

#[test]
fn frames_cover_the_whole_period() {
    let c = case::load(&problems().join("intact.toml")).unwrap();
    let r = cycle::run(&c, Mode::Mechanical, &CycleSettings { dt_s: 1e-3, every: 10 }).unwrap();
    assert_eq!(r.report.status, Status::Converged);
    assert_eq!(r.steps.len(), 911);
    assert_eq!(r.frames.first().unwrap().t_s, 0.0);
    assert!((r.frames.last().unwrap().t_s - 0.91).abs() < 1e-12);
    assert_eq!(r.frames.len(), 92);
    // At t = 0 every chorda is at zero stress.
    assert!(r.steps[0].chorda_forces.iter().all(|f| *f < 1e-12));
}

/// The cascade scenario on the link chain it was written for (on the
/// converged rods, the default, no chorda ruptures:
/// [`the_cascade_does_not_happen_on_the_converged_valve`]).
fn cascade_on_links(dir: &str) -> std::path::PathBuf {
    links_copy(&problems().join("cascade-disease.toml"), &scratch(dir))
}

/// problems/cascade-disease.toml on the link chain: at 150 mmHg with
/// disease-level strength one marginal chorda ruptures and its load breaks
/// the next one; the run goes on to the end of the period.
#[test]
fn rupture_cascade_on_a_problem() {
    let c = case::load(&cascade_on_links("cycle_cascade_links")).unwrap();
    let r = cycle::run(&c, Mode::Mechanical, &CycleSettings::default()).unwrap();
    assert_eq!(r.report.status, Status::Converged, "{:?}", r.report);
    assert!(r.events.len() >= 2, "{:?}", r.events);
    for w in r.events.windows(2) {
        assert!(w[1].t_s >= w[0].t_s);
    }
    for e in &r.events {
        // Located within the step: at F* (issue 12 asks for 1 %).
        assert!((e.force_n - e.critical_n).abs() <= 0.01 * e.critical_n, "{e:?}");
        let k = r.net.chordae.iter().position(|ch| ch.name == e.chorda).unwrap();
        assert!(r.net.chordae[k].ruptured);
        // From then on it carries nothing.
        assert!(r.steps.iter().filter(|s| s.t_s > e.t_s).all(|s| s.chorda_forces[k] == 0.0));
    }
    assert!((r.steps.last().unwrap().t_s - c.slice.period_s).abs() < 1e-12);
}

/// Regression (issue 12): a rupture used to be reported at the end of its
/// step, with the force there (`P-marg-1 ruptured at 0.4276 N (critical
/// 0.2808 N)`: the second chorda of the cascade, overloaded when its
/// neighbour gave way within the same step). Now the crossing is located
/// in time (and, for the cascade, in the give-way of the neighbour), so
/// each event is where F reaches F*.
#[test]
fn rupture_is_located_where_the_force_reaches_its_limit() {
    let case = cascade_on_links("cycle_located_links");
    let o = run(&["simulate", case.to_str().unwrap(), "--cycle", "--every", "1000", "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let events = v["events"].as_array().unwrap();
    assert!(events.len() >= 2, "{events:?}");
    for e in events {
        let (f, fc) = (e["force_n"].as_f64().unwrap(), e["critical_n"].as_f64().unwrap());
        assert!((f - fc).abs() <= 0.01 * fc, "{e}");
        // Not on the 1 ms grid: located inside the step.
        let t = e["t_s"].as_f64().unwrap();
        assert!((t * 1e3 - (t * 1e3).round()).abs() > 1e-6, "{e}");
    }
    assert!(events.iter().any(|e| e["chorda"] == "P-marg-1"));
}

#[test]
fn cycle_from_the_cli() {
    let dir = scratch("cycle_cli");
    let case = links_copy(&problems().join("cascade-disease.toml"), &dir);
    let o = run(&[
        "simulate",
        case.to_str().unwrap(),
        "--cycle",
        "--every",
        "100",
        "--json",
        "-",
        "--csv",
        dir.to_str().unwrap(),
        "--svg",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "converged");
    assert!(v["events"].as_array().unwrap().len() >= 2);
    assert!(v["summary"]["dissipated_mj"].as_f64().unwrap() > 0.0);
    assert!(v["frames"].as_array().unwrap().len() >= 10);
    let csv = std::fs::read_to_string(dir.join("cascade-disease-forces.csv")).unwrap();
    assert!(csv.starts_with("t_s,dp_mmhg,") && csv.lines().count() == 912);
    assert!(std::fs::read_to_string(dir.join("cascade-disease-forces.svg")).unwrap().contains("</svg>"));
    assert!(dir.join("cascade-disease-peak.svg").exists());
    // The echo case in the kinematic mode.
    let echo = problems().join("echo-healthy.toml");
    let o =
        run(&["simulate", echo.to_str().unwrap(), "--mode", "kinematic", "--cycle", "--json", "-", "--every", "70"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The claim of problems/cascade-disease.toml does not hold on the
/// converged rods (the default since issue 24): the same valve, pressure
/// and strengths carry the load with no chorda past its critical force
/// (largest F/F* about 0.84, at A-basal's side of the valve), so there is
/// no rupture and no cascade; the link chain's cascade came from its
/// discretisation error (its forces are 5-9 % off). The problem's
/// description says so.
#[test]
fn the_cascade_does_not_happen_on_the_converged_valve() {
    let c = case::load(&problems().join("cascade-disease.toml")).unwrap();
    let r = cycle::run(&c, Mode::Mechanical, &CycleSettings::default()).unwrap();
    assert_eq!(r.report.status, Status::Converged, "{:?}", r.report);
    assert!(r.events.is_empty(), "{:?}", r.events);
    let mut worst: f64 = 0.0;
    for s in &r.steps {
        for (f, ch) in s.chorda_forces.iter().zip(&r.net.chordae) {
            if ch.critical_n > 0.0 {
                worst = worst.max(f / ch.critical_n);
            }
        }
    }
    assert!(worst > 0.7 && worst < 0.95, "largest F/F* {worst}");
}

#[test]
fn circulation_model_drives_the_cycle() {
    // pressure.model = "korakianitis-shi" (issue 12): dp(t) of the orbit
    // drives the cycle, its peak is the orbit's (about 84 mmHg with the
    // published parameters at 0.91 s), never the default 110 mmHg.
    let dir = scratch("cycle_model");
    let text = std::fs::read_to_string(problems().join("intact.toml"))
        .unwrap()
        .replace("peak_mmhg = 110.0", "model = \"korakianitis-shi\"");
    let p = dir.join("ks.toml");
    std::fs::write(&p, text).unwrap();
    let out = dir.join("out.json");
    let o = run(&["simulate", p.to_str().unwrap(), "--cycle", "--every", "50", "--json", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let peak = v["frames"].as_array().unwrap().iter().map(|f| f["dp_mmhg"].as_f64().unwrap()).fold(0.0, f64::max);
    assert!(peak > 60.0 && peak < 100.0, "peak dp {peak}");
}

#[test]
fn motion_command_analyses_echo_frames() {
    let dir = scratch("motion");
    let frames = problems().join("frames/echo-healthy.csv");
    let o = run(&[
        "motion",
        frames.to_str().unwrap(),
        "--json",
        "-",
        "--csv",
        dir.to_str().unwrap(),
        "--svg",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["times_s"].as_array().unwrap().len(), 13);
    let nodes = v["nodes"].as_array().unwrap();
    assert_eq!(nodes.len(), 20);
    let al10 = nodes.iter().find(|n| n["point"] == "AL:10").unwrap();
    assert_eq!(al10["fit"]["status"], "fitted");
    assert!(al10["displacement_mm"][0].as_f64().unwrap().abs() < 1e-12);
    assert!(
        dir.join("displacement.csv").exists()
            && dir.join("relative.csv").exists()
            && dir.join("displacement.svg").exists()
    );
    // A malformed frames file names its row.
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t_s,point,x_mm,y_mm\n0.0,AL:0,-14,0\n0.0,AL:1,-12,-1\n0.07,AL:0,-14,0\n0.07,AL:1,nan,-1\n")
        .unwrap();
    let o = run(&["motion", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.csv:5"), "{err}");
}

/// A track that does not start at the case geometry: the chorda is at zero
/// stress in the t = 0 positions (the paper's assumption), not in the file's.
#[test]
fn chordae_are_at_zero_stress_at_t0_even_off_the_geometry() {
    let text =
        moving_pm_case("law = \"table1\"").replace("[[-3.0, -27.0], [-3.4, -28.6]", "[[-3.0, -28.0], [-3.4, -28.6]");
    let c = case_from(&text);
    let r = cycle::run(&c, Mode::Kinematic, &CycleSettings::default()).unwrap();
    assert_eq!(r.report.status, Status::Converged);
    assert!(r.steps[0].chorda_forces[0].abs() < 1e-12, "{}", r.steps[0].chorda_forces[0]);
    assert!(r.steps.iter().map(|s| s.chorda_forces[0]).fold(0.0, f64::max) > 0.1);
}

/// Regression: with the annulus moving while the pressure is zero, warm
/// starts left the unloaded leaflets behind their hinges and they drifted;
/// the onset of systole then failed. The predictor carries each leaflet
/// with its hinge, and the mechanical cycle of the echo case converges.
#[test]
fn mechanical_cycle_with_a_moving_annulus() {
    let c = case::load(&problems().join("echo-healthy.toml")).unwrap();
    let r = cycle::run(&c, Mode::Mechanical, &CycleSettings { dt_s: 1e-3, every: 100 }).unwrap();
    assert_eq!(r.report.status, Status::Converged, "{:?} at {:?}", r.report, r.failed_at_s);
    assert!(r.ignored_tracks.len() == 18);
    let peak = r.steps.iter().flat_map(|s| s.chorda_forces.iter()).cloned().fold(0.0, f64::max);
    assert!(peak > 0.3 && peak < 1.0, "{peak}");
}

/// A track named the way a surgeon names a point (`PL:edge`) prescribes
/// the node it maps to: the kinematic cycle is the one of the same track on
/// `PL:8`, and it differs from the cycle without the track.
#[test]
fn a_track_on_the_free_edge_moves_the_edge_node() {
    let base = std::fs::read_to_string(problems().join("intact.toml")).unwrap();
    let track = |name: &str| {
        format!(
            "{base}\n[motion.track.\"{name}\"]\nt_s = [0.0, 0.3, 0.6]\nxy_mm = [[5.1, -9.4], [5.6, -8.4], [5.1, -9.4]]\n"
        )
    };
    let settings = CycleSettings { dt_s: 2e-3, every: 10 };
    let run = |text: &str| {
        let c = case_from(text);
        let r = cycle::run(&c, Mode::Kinematic, &settings).unwrap();
        assert_eq!(r.report.status, Status::Converged);
        r.steps.iter().map(|s| s.chorda_forces.clone()).collect::<Vec<_>>()
    };
    let by_alias = run(&track("PL:edge"));
    assert_eq!(by_alias, run(&track("PL:8")));
    assert_ne!(by_alias, run(&base));
}

/// A cycle whose step fails for good gives up without repeating its work:
/// the reference valve on isogeometric leaflets (40/32 elements) with a
/// posterior leaflet point moved to x = 0 (a fuzzed case, seed 1214 case
/// 20150) has no equilibrium at 55 ms. Each split half of the failing step
/// that ends at 55 ms tried the path from rest again, 4 800 iterations
/// each: 43 788 iterations, 11 s. A path from rest that failed for a step
/// is not repeated for the halves that end at the same time.
#[test]
fn a_failing_cycle_step_does_not_repeat_its_path_from_rest() {
    let dir = scratch("cycle_fail");
    let text = std::fs::read_to_string(problems().join("intact-iga.toml")).unwrap();
    assert!(text.contains("[8.371, -0.843]"));
    let path = dir.join("spike.toml");
    std::fs::write(&path, text.replace("[8.371, -0.843]", "[0.0, -0.843]")).unwrap();
    let o = run(&["simulate", "--cycle", path.to_str().unwrap(), "--json", "-"]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // On the rods with a C0 knot at every station (issue 24) the spike
    // leaves the posterior leaflet flail at PL:3 instead of unsolvable:
    // either way the run fails, and it must give up quickly.
    assert!(v["status"] == "not_converged" || v["status"] == "flail", "{} {}", v["status"], v["detail"]);
    let it = v["iterations"].as_u64().unwrap();
    assert!(it < 25_000, "{it} Newton iterations before giving up");
}
