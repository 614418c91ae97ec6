//! The circulation (issue 12): the Korakianitis-Shi loop's published
//! figures, conservation, periodicity, dt convergence, regurgitation, the
//! Jacobian, load cases, the `circulation` command and its input errors.
//! Status first, then the numbers with explicit tolerances.

mod common;

use chordplan::case;
use chordplan::circulation::integrator::OdeSystem;
use chordplan::circulation::korakianitis_shi::{self as ks, Jacobian, KsSystem, State};
use chordplan::circulation::orbit::{self, KsPeriodMap, OrbitSettings};
use chordplan::circulation::{KsParams, OrbitStatus, load_case_peak_mmhg, load_case_peaks, periodic_orbit};
use common::{problems, run, scratch};
use proptest::prelude::*;

fn orbit_at(steps: usize) -> chordplan::circulation::KsOrbit {
    let s = OrbitSettings { steps_per_period: steps, ..Default::default() };
    let o = periodic_orbit(&KsParams::default(), 1.0, &s).unwrap();
    assert_eq!(o.report.status, OrbitStatus::Converged, "{:?}", o.report);
    o
}

/// The published parameter set at T = 1 s and 900 ml gives about SV 60 ml,
/// EF 0.60, aortic 90/61 mmHg, LA mean 8 mmHg and peak dp 81 mmHg (lower
/// than textbook rest values: that is the published set, not tuned here).
#[test]
fn published_parameters_give_the_published_figures() {
    let o = orbit_at(orbit::DEFAULT_STEPS);
    let m = &o.summary;
    let near = |name: &str, v: f64, want: f64, tol: f64| {
        assert!((v - want).abs() <= tol, "{name}: {v} vs {want} +/- {tol}");
    };
    near("stroke volume [ml]", m.stroke_volume_ml, 60.0, 1.0);
    near("ejection fraction", m.ejection_fraction, 0.60, 0.01);
    near("aortic systolic [mmHg]", m.p_ao_max_mmhg, 90.0, 1.0);
    near("aortic diastolic [mmHg]", m.p_ao_min_mmhg, 61.0, 1.0);
    near("LA mean [mmHg]", m.p_la_mean_mmhg, 8.0, 0.5);
    near("peak dp [mmHg]", m.dp_peak_mmhg, 81.0, 1.0);
    // A competent mitral valve: forward = stroke volume, CO = SV x HR.
    near("forward SV [ml]", m.forward_stroke_volume_ml, m.stroke_volume_ml, 0.1);
    near("cardiac output [l/min]", m.cardiac_output_l_min, m.forward_stroke_volume_ml * 60.0 / 1000.0, 1e-9);
    assert_eq!(m.mitral_regurgitant_ml, 0.0);
}

/// The loop is closed: the total volume (chambers + C p of the vessels)
/// is conserved to round-off over a period, on the orbit and from the cold
/// start (the stiffest transient).
#[test]
fn total_volume_is_conserved_to_round_off() {
    let p = KsParams::default();
    let o = orbit_at(orbit::DEFAULT_STEPS);
    assert!(o.volume_drift_ml.abs() < 1e-9, "drift {} ml", o.volume_drift_ml);
    assert!((p.total_volume(&o.x0) - 900.0).abs() < 1e-9);
    let mut map = KsPeriodMap::new(KsSystem::new(p, 1.0), 1000);
    let mut worst: f64 = 0.0;
    let y = map.integrate(&p.cold_start(), |_, _, y| worst = worst.max((p.total_volume(y) - 900.0).abs())).unwrap();
    assert!(worst < 1e-9, "largest drift {worst} ml");
    assert!((y - p.cold_start()).amax() > 1.0, "the cold start is not periodic");
}

/// The orbit repeats: x(T) = x(0) to the reported residual, which is below
/// the shooting's tolerance; the shooting needs far fewer periods than
/// integrating until the cycles repeat, and both find the same orbit.
#[test]
fn orbit_is_periodic_and_matches_plain_cycling() {
    let o = orbit_at(orbit::DEFAULT_STEPS);
    assert!(o.report.residual <= 1e-7, "residual {}", o.report.residual);
    let mut map = KsPeriodMap::new(KsSystem::new(KsParams::default(), 1.0), orbit::DEFAULT_STEPS);
    let y = map.integrate(&o.x0, |_, _, _| {}).unwrap();
    assert!((y - o.x0).amax() <= 1e-7);
    let c = orbit::orbit_by_cycling(&KsParams::default(), 1.0, &OrbitSettings::default(), 500).unwrap();
    assert_eq!(c.report.status, OrbitStatus::Converged);
    // The same orbit: states within what the two tolerances allow.
    assert!((c.x0 - o.x0).amax() < 1e-4, "{:?}", c.x0 - o.x0);
    assert!(o.report.periods < c.report.periods, "shooting {} vs cycling {}", o.report.periods, c.report.periods);
}

/// The time step is not the accuracy limit: halving it changes the figures
/// less and less (second order but for the valve switches), and the default
/// grid is within 0.05 % of a 4x finer one.
#[test]
fn figures_converge_in_dt() {
    let figs = |o: &chordplan::circulation::KsOrbit| {
        let m = o.summary;
        [m.stroke_volume_ml, m.p_ao_max_mmhg, m.p_ao_min_mmhg, m.p_la_mean_mmhg, m.dp_peak_mmhg, m.edv_ml]
    };
    let runs: Vec<[f64; 6]> = [250, 500, 1000, 4000].iter().map(|&n| figs(&orbit_at(n))).collect();
    let fine = runs[3];
    let err = |r: &[f64; 6]| r.iter().zip(&fine).map(|(a, b)| ((a - b) / b).abs()).fold(0.0, f64::max);
    let (e250, e500, e1000) = (err(&runs[0]), err(&runs[1]), err(&runs[2]));
    assert!(e500 < e250 && e1000 < e500, "errors {e250:e} {e500:e} {e1000:e}");
    assert!(e1000 < 5e-4, "default grid off by {e1000:e}");
    // Observed order from 250 -> 500 (against the finest): at least 1.5.
    assert!((e250 / e500).log2() > 1.5, "order {}", (e250 / e500).log2());
}

/// A leaking mitral valve (RRA > 0) raises the LA pressure and lowers the
/// forward stroke volume; blood flows back through the valve in systole.
#[test]
fn mitral_regurgitation_raises_la_pressure_and_lowers_forward_flow() {
    let base = orbit_at(orbit::DEFAULT_STEPS).summary;
    let mut p = KsParams::default();
    p.mitral.rra = 0.1;
    let o = periodic_orbit(&p, 1.0, &OrbitSettings::default()).unwrap();
    assert_eq!(o.report.status, OrbitStatus::Converged);
    let m = o.summary;
    assert!(m.p_la_mean_mmhg > base.p_la_mean_mmhg + 0.5, "LA {} vs {}", m.p_la_mean_mmhg, base.p_la_mean_mmhg);
    assert!(
        m.forward_stroke_volume_ml < base.forward_stroke_volume_ml - 2.0,
        "forward SV {} vs {}",
        m.forward_stroke_volume_ml,
        base.forward_stroke_volume_ml
    );
    assert!(m.mitral_regurgitant_ml > 2.0);
    // Total LV output = forward + regurgitant (what leaves the LV).
    assert!(m.stroke_volume_ml > m.forward_stroke_volume_ml);
    assert!(o.volume_drift_ml.abs() < 1e-9);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(20261213), .. ProptestConfig::default() })]
    /// The analytic Jacobian of the loop against central differences, at
    /// random states and times, with a leaking mitral valve (both branches
    /// of every valve law are visited).
    #[test]
    fn jacobian_matches_finite_differences(
        t in 0.0f64..1.0,
        v in proptest::collection::vec(0.0f64..1.0, ks::N),
    ) {
        let mut p = KsParams::default();
        p.mitral.rra = 0.2;
        let sys = KsSystem::new(p, 1.0);
        // Physiological ranges: volumes 0-150 ml, pressures 0-120 mmHg,
        // flows -100..500 ml/s; valve pressure differences away from 0,
        // where the orifice law's derivative is unbounded.
        let mut y = State::zeros();
        for i in 0..ks::N {
            y[i] = match i {
                ks::V_LV | ks::V_LA | ks::V_RV | ks::V_RA => 10.0 + 140.0 * v[i],
                ks::Q_SAS | ks::Q_SAT | ks::Q_PAS | ks::Q_PAT => -100.0 + 600.0 * v[i],
                _ => 120.0 * v[i],
            };
        }
        let o = sys.observe(t, &y);
        for dp in [o.p_la - o.p_lv, o.p_lv - y[ks::P_SAS], o.p_ra - o.p_rv, o.p_rv - y[ks::P_PAS]] {
            prop_assume!(dp.abs() > 0.5);
        }
        let mut j = Jacobian::zeros();
        sys.f_and_jacobian(t, &y, &mut j);
        let scale = j.amax();
        for k in 0..ks::N {
            let h = 1e-6 * (1.0 + y[k].abs());
            let mut yp = y;
            let mut ym = y;
            yp[k] += h;
            ym[k] -= h;
            let fd = (sys.f(t, &yp) - sys.f(t, &ym)) / (2.0 * h);
            for i in 0..ks::N {
                prop_assert!((fd[i] - j[(i, k)]).abs() <= 1e-6 * scale, "J[{i},{k}] = {} vs fd {}", j[(i, k)], fd[i]);
            }
        }
    }
}

/// Load cases: a given peak is returned as is; a scaled circulation gives
/// the ratio of its orbit's peak dp to the unscaled one's, times the rest
/// peak; deterministic to the last bit.
#[test]
fn load_case_peaks_follow_the_circulation() {
    let c = case::load(&problems().join("hypertensive-broken-marginal-pl.toml")).unwrap();
    assert_eq!(c.load_cases.len(), 1);
    let peaks = load_case_peaks(&c).unwrap();
    assert_eq!(peaks[0].source, "circulation");
    let hyp = peaks[0].peak_mmhg;
    assert!(hyp > 140.0 && hyp < 175.0, "hypertensive peak {hyp}");
    // The scaled orbit itself is hypertensive.
    let o = peaks[0].orbit.unwrap();
    assert!(o.p_ao_max_mmhg > 120.0 && o.p_ao_min_mmhg > 90.0, "{o:?}");
    assert_eq!(load_case_peak_mmhg(&c, &c.load_cases[0]).unwrap().to_bits(), hyp.to_bits());
    // The ratio applied to the rest peak: the unscaled orbit at 0.91 s.
    let base = periodic_orbit(&KsParams::default(), 0.91, &OrbitSettings::default()).unwrap().summary.dp_peak_mmhg;
    assert!((hyp - 110.0 * o.dp_peak_mmhg / base).abs() < 1e-9);
    // A given peak, and a faster heart rate.
    let text = std::fs::read_to_string(problems().join("intact.toml")).unwrap()
        + "\n[[load_case]]\nname = \"given\"\npeak_mmhg = 170.0\n\n[[load_case]]\nname = \"tachycardia\"\nheart_rate_bpm = 120\n";
    let c = common::case_from(&text);
    let peaks = load_case_peaks(&c).unwrap();
    assert_eq!((peaks[0].source, peaks[0].peak_mmhg), ("given", 170.0));
    assert!((peaks[1].orbit.unwrap().heart_rate_bpm - 120.0).abs() < 1e-9);
    assert!(peaks[1].peak_mmhg.is_finite() && peaks[1].peak_mmhg > 0.0);
}

/// problems/hypertensive-broken-marginal-pl.toml: planned without its load
/// case, some of the top plans hold at rest and fail at the hypertensive
/// peak (`compare` on the case with its load case says so, naming it);
/// planned with it, every feasible plan holds in both. On the link chain:
/// the load-case logic is the subject, and on the converged rods no layout
/// of this valve meets the coaptation limit even at rest.
#[test]
fn a_plan_that_holds_at_rest_fails_in_the_hypertensive_load_case() {
    let dir = scratch("circ_hypertensive");
    let path = common::links_copy(&problems().join("hypertensive-broken-marginal-pl.toml"), &dir);
    let text = std::fs::read_to_string(&path).unwrap();
    let i = text.find("[[load_case]]").unwrap();
    let j = text[i + 5..].find("\n[").map(|k| k + i + 5).unwrap_or(text.len());
    let rest_only = dir.join("rest.toml");
    std::fs::write(&rest_only, format!("{}{}", &text[..i], &text[j..])).unwrap();
    let plan = |case: &std::path::Path| -> serde_json::Value {
        let o = run(&["plan", case.to_str().unwrap(), "--json", "-", "--samples", "0", "--top", "6"]);
        serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stderr)))
    };
    let at_rest = plan(&rest_only);
    let plans: Vec<&serde_json::Value> =
        at_rest["plans"].as_array().unwrap().iter().filter(|p| p["feasible"] == true).take(4).collect();
    assert!(plans.len() >= 2);
    let mut s = String::new();
    for (k, p) in plans.iter().enumerate() {
        let n = &p["neochordae"][0];
        s.push_str(&format!(
            "[[layout]]\nname = \"p{k}\"\nneochordae = [{{ anchor = {}, attach = {}, length_mm = {:?} }}]\n",
            n["anchor"],
            n["attach"],
            n["length_mm"].as_f64().unwrap()
        ));
    }
    let layouts = dir.join("layouts.toml");
    std::fs::write(&layouts, s).unwrap();
    let o = run(&["compare", path.to_str().unwrap(), layouts.to_str().unwrap(), "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let failing = v["layouts"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| {
            l["feasible"] == false
                && l["load_cases"][0]["feasible"] == false
                && l["violations"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .all(|x| x.as_str().unwrap().contains("load case `hypertensive`"))
        })
        .count();
    assert!(failing >= 1, "{v}");
    let full = plan(&path);
    let feasible: Vec<&serde_json::Value> =
        full["plans"].as_array().unwrap().iter().filter(|p| p["feasible"] == true).collect();
    assert!(!feasible.is_empty());
    for p in feasible {
        assert_eq!(p["load_cases"][0]["name"], "hypertensive");
        assert_eq!(p["load_cases"][0]["feasible"], true, "{p}");
        assert!(p["load_cases"][0]["peak_mmhg"].as_f64().unwrap() > 140.0);
    }
    // With the Monte Carlo (at rest only), no plan that fails the load case
    // ranks above one that holds in it.
    let o = run(&["plan", path.to_str().unwrap(), "--json", "-", "--samples", "200", "--top", "10"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let order: Vec<bool> = v["plans"].as_array().unwrap().iter().map(|p| p["feasible"] == true).collect();
    assert!(order.contains(&false) && order.contains(&true), "{order:?}");
    assert!(order.windows(2).all(|w| w[0] || !w[1]), "an infeasible plan above a feasible one: {order:?}");
}

#[test]
fn circulation_command_writes_json_csv_and_a_wiggers_diagram() {
    let dir = scratch("circ_cli");
    let svg = dir.join("w.svg");
    let o = run(&["circulation", "--json", "-", "--csv", dir.to_str().unwrap(), "--svg", svg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["model"], "korakianitis-shi");
    assert_eq!(v["period_s"], 1.0);
    assert_eq!(v["orbit"]["status"], "converged");
    assert_eq!(v["orbit"]["method"], "newton-shooting");
    assert!(v["orbit"]["iterations"].as_u64().unwrap() >= 1);
    assert!(v["orbit"]["residual"].as_f64().unwrap() <= 1e-7);
    let s = &v["summary"];
    for k in [
        "stroke_volume_ml",
        "forward_stroke_volume_ml",
        "ejection_fraction",
        "cardiac_output_l_min",
        "p_lv_max_mmhg",
        "p_ao_max_mmhg",
        "p_ao_min_mmhg",
        "p_la_mean_mmhg",
        "dp_peak_mmhg",
    ] {
        assert!(s[k].as_f64().is_some_and(f64::is_finite), "{k}");
    }
    assert!((s["stroke_volume_ml"].as_f64().unwrap() - 60.0).abs() < 1.0);
    let n = v["t_s"].as_array().unwrap().len();
    assert!(n > 100);
    for k in ["p_lv", "p_la", "p_ao", "v_lv", "v_la", "q_mitral", "q_aortic", "dp"] {
        assert_eq!(v["series"][k].as_array().unwrap().len(), n, "{k}");
    }
    // dp = p_LV - p_LA sample by sample.
    let at = |k: &str, i: usize| v["series"][k][i].as_f64().unwrap();
    assert!((0..n).step_by(97).all(|i| (at("dp", i) - (at("p_lv", i) - at("p_la", i))).abs() < 1e-9));
    let csv = std::fs::read_to_string(dir.join("published-circulation.csv")).unwrap();
    assert!(csv.starts_with("t_s,p_lv_mmhg,") && csv.lines().count() == n + 1);
    let pic = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "aortic pressure",
        "LV pressure",
        "LA pressure",
        "LV volume",
        "mitral flow",
        "aortic flow",
        "[mmHg]",
        "[ml/s]",
        "AO",
        "AC",
    ] {
        assert!(pic.contains(label), "{label}");
    }
    // The text summary on a case: its period.
    let o = run(&["circulation", problems().join("circulation-intact.toml").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("period 0.910 s") && text.contains("stroke volume") && text.contains("ejection fraction"),
        "{text}"
    );
}

#[test]
fn sweep_reports_every_point() {
    let o = run(&["circulation", "--sweep", "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["model"], "virag-lulic");
    assert!(v["q_l"].as_str().unwrap().starts_with("0"));
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 81);
    assert_eq!(v["converged"], 81);
    for p in pts {
        let (ta, te) = (p["t_acc_ms"].as_f64().unwrap(), p["t_ej_ms"].as_f64().unwrap());
        assert!(ta > 0.0 && ta < te && te < 800.0, "{p}");
        assert!(p["v_max_m_s"].as_f64().unwrap() > 0.0);
        assert!(p["residual"].as_f64().unwrap() <= 1e-7);
    }
    // Stiffer arteries (higher E_sa) eject less at the same LV: SV falls.
    let sv = |e_sa: f64| {
        pts.iter()
            .find(|p| p["e_es"] == 1.7 && p["eta_sa"] == 0.293 && p["r_sc"] == 1.429 && p["e_sa"] == e_sa)
            .unwrap()["stroke_volume_ml"]
            .as_f64()
            .unwrap()
    };
    assert!(sv(0.55) < sv(0.45) && sv(0.45) < sv(0.35));
}

/// The case's circulation drives `simulate`: the static solve at the
/// orbit's peak, not the default 110 mmHg.
#[test]
fn circulation_case_sets_the_peak_pressure() {
    let c = case::load(&problems().join("circulation-intact.toml")).unwrap();
    let o = periodic_orbit(&c.circulation, 0.91, &OrbitSettings::default()).unwrap();
    assert!((c.pressure.peak_mmhg - o.summary.dp_peak_mmhg).abs() < 1e-12);
    assert!(c.pressure.peak_mmhg > 75.0 && c.pressure.peak_mmhg < 95.0);
    let out = run(&["simulate", problems().join("circulation-intact.toml").to_str().unwrap(), "--json", "-"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["frames"][0]["dp_mmhg"].as_f64().unwrap() - c.pressure.peak_mmhg).abs() < 1e-9);
}

/// Bad `[circulation]` and `[[load_case]]` input: exit 2, the file, the
/// field and the line named, the range stated; nothing written.
#[test]
fn bad_circulation_input_is_named_with_its_line() {
    let dir = scratch("circ_errors");
    let base = std::fs::read_to_string(problems().join("intact.toml")).unwrap();
    // (extra text, field named in the error, the key on the line named)
    let cases: [(&str, &str, &str); 7] = [
        ("[circulation]\nlv = { e_max = -2.5 }\n", "circulation.lv.e_max", "e_max"),
        ("[circulation]\nlv = { emax = 2.5 }\n", "emax", "emax"),
        ("[circulation]\nsystemic_vein = { l = 0.001 }\n", "circulation.systemic_vein.l", "l ="),
        ("[circulation]\nmitral = { rra = 1.5 }\n", "circulation.mitral.rra", "rra"),
        ("[circulation]\ntotal_volume_ml = nan\n", "circulation.total_volume_ml", "total_volume_ml"),
        (
            "[[load_case]]\nname = \"x\"\npeak_mmhg = 150.0\nheart_rate_bpm = 120\n",
            "load_case[0] (x).peak_mmhg",
            "peak_mmhg",
        ),
        ("[[load_case]]\nname = \"x\"\nheart_rate_bpm = 400\n", "load_case[0] (x).heart_rate_bpm", "heart_rate_bpm"),
    ];
    for (k, (extra, field, key)) in cases.iter().enumerate() {
        let text = format!("{base}\n{extra}");
        let line =
            text.lines().count() - extra.lines().count() + 1 + extra.lines().position(|l| l.contains(key)).unwrap();
        let p = dir.join(format!("bad{k}.toml"));
        std::fs::write(&p, &text).unwrap();
        let out = dir.join(format!("out{k}.json"));
        let o = run(&["circulation", p.to_str().unwrap(), "--json", out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra}: {err}");
        assert!(err.contains(field), "{extra}: {err}");
        assert!(err.contains(&format!("bad{k}.toml:")), "{extra}: {err}");
        assert!(err.contains(&format!(":{line}:")), "line {line}? {err}");
        assert!(!out.exists());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, rng_seed: proptest::test_runner::RngSeed::Fixed(20261213), .. ProptestConfig::default() })]
    /// Any in-range `[circulation]` (including pathological ones: a very
    /// stiff or very weak LV, a wide-open regurgitant mitral valve, a large
    /// resistance) either gives an orbit that conserves its volume or a
    /// clear error naming pressure.model; nothing panics.
    #[test]
    fn any_valid_circulation_gives_an_orbit_or_a_clear_error(
        e_max in 0.2f64..20.0,
        rra in 0.0f64..1.0,
        r in 0.05f64..20.0,
        volume in 300.0f64..5000.0,
        period in 0.25f64..2.0,
    ) {
        let text = std::fs::read_to_string(problems().join("intact.toml"))
            .unwrap()
            .replace("peak_mmhg = 110.0", "model = \"korakianitis-shi\"")
            .replace("period_s = 0.91", &format!("period_s = {period}"))
            + &format!("\n[circulation]\ntotal_volume_ml = {volume}\nlv = {{ e_max = {e_max} }}\nmitral = {{ rra = {rra} }}\nsystemic_artery = {{ r = {r} }}\n");
        let r = std::panic::catch_unwind(|| match case::parse(&text, std::path::Path::new("fuzz.toml")) {
            Ok(c) => {
                assert!(c.pressure.peak_mmhg.is_finite() && c.pressure.circulation_dp.len() > 2);
                let o = periodic_orbit(&c.circulation, period, &OrbitSettings::default()).unwrap();
                assert!(o.volume_drift_ml.abs() < 1e-8 * volume, "drift {}", o.volume_drift_ml);
            }
            Err(e) => assert!(e.to_string().contains("pressure.model"), "{e}"),
        });
        prop_assert!(r.is_ok(), "panic on:\n{}", text);
    }
}
