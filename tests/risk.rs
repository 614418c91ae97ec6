//! The Monte Carlo of a valve (model.md, "Uncertainty") from the outside:
//! the closed form of rupture with only F* sampled, the 1/sqrt(N) shrinking
//! of its error, identical bytes at any thread count, and the disease case.

mod common;

use chordplan::case;
use chordplan::tissue::{CrossSectionClass, TissueState};
use common::*;
use serde_json::Value;

fn json_of(args: &[&str]) -> (Option<i32>, Value) {
    let o = run(args);
    let v = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stderr)));
    (o.status.code(), v)
}

/// The standard normal CDF, Phi(x) = erfc(-x / sqrt 2) / 2, with erfc from
/// the Chebyshev fit of Numerical Recipes (relative error < 1.2e-7).
fn phi(x: f64) -> f64 {
    let z = (-x / std::f64::consts::SQRT_2).abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    let erfc = if -x / std::f64::consts::SQRT_2 >= 0.0 { r } else { 2.0 - r };
    0.5 * erfc
}

fn ln_params(m: f64, s: f64) -> (f64, f64) {
    let v = (1.0 + s * s / (m * m)).ln();
    (m.ln() - 0.5 * v, v)
}

/// The disease valve with only F* sampled (no Table 1, no papillary or
/// sewing error): the load is fixed, so P(rupture) of a chorda carrying F
/// is Phi((ln F - mean) / sd) with ln F* ~ N(mu_E + mu_dL + ln(S/100),
/// sigma_E² + sigma_dL²).
fn fstar_only_case(dir: &std::path::Path, extra: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(problems().join("intact-disease.toml")).unwrap();
    let text = format!(
        "{text}\n[uncertainty]\nsamples = 4000\ntable1 = false\ntable2 = true\npapillary_sd_mm = 0.0\nlength_sd_mm = 0.0\nlinear_cv = 0.0\n{extra}"
    );
    let p = dir.join("fstar.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn rupture_probabilities_match_the_closed_form() {
    let dir = scratch("risk_closed_form");
    let path = fstar_only_case(&dir, "");
    let (code, v) = json_of(&["simulate", path.to_str().unwrap(), "--risk", "--json", "-"]);
    assert_eq!(code, Some(0));
    let c = case::load(&path).unwrap();
    let forces: Vec<(String, f64)> = v["frames"][0]["chordae"]
        .as_array()
        .unwrap()
        .iter()
        .map(|ch| (ch["name"].as_str().unwrap().to_string(), ch["force_n"].as_f64().unwrap()))
        .collect();
    let risk = &v["risk"];
    assert_eq!(risk["samples"], 4000);
    let n = 4000.0;
    let mut nontrivial = 0;
    for ch in risk["chordae"].as_array().unwrap() {
        let name = ch["name"].as_str().unwrap();
        let f = forces.iter().find(|(k, _)| k == name).unwrap().1;
        let cd = c.chordae.iter().find(|x| x.name == name).unwrap();
        let class = CrossSectionClass::of(cd.cross_section_mm2);
        let (mu_e, v_e) =
            ln_params(class.modulus_mpa(TissueState::Disease), class.modulus_sd_mpa(TissueState::Disease));
        let (mu_l, v_l) = ln_params(class.elongation_pct(), class.elongation_sd_pct());
        let mean = mu_e + mu_l + (cd.cross_section_mm2 / 100.0).ln();
        let expect = if f > 0.0 { phi((f.ln() - mean) / (v_e + v_l).sqrt()) } else { 0.0 };
        let got = ch["p_rupture"].as_f64().unwrap();
        // Within 4 standard errors of a binomial proportion (plus a floor
        // for p near 0).
        let se = (expect * (1.0 - expect) / n).sqrt().max(1.0 / n);
        assert!((got - expect).abs() <= 4.0 * se, "{name}: MC {got} vs closed form {expect} (F = {f} N)");
        if expect > 0.02 {
            nontrivial += 1;
        }
    }
    assert!(nontrivial >= 3, "the test needs chordae with a real chance of rupture");
}

#[test]
fn monte_carlo_error_shrinks_as_one_over_root_n() {
    // The RMS error of P(rupture) of the most loaded marginal chorda against
    // the closed form, over 16 seeds, at N = 100 and N = 1600: the ratio is
    // sqrt(16) = 4 for an unbiased estimator.
    let dir = scratch("risk_sqrt_n");
    // The estimator's convergence is the subject; it needs 0.1 < p < 0.9,
    // and on the converged rods this chorda's P(rupture) is about 0.07.
    let path = links_copy(&fstar_only_case(&dir, ""), &dir);
    let mut c = case::load(&path).unwrap();
    let truth = {
        c.uncertainty.samples = 20000;
        c.uncertainty.seed = 999;
        let r = chordplan::montecarlo::valve_risk(&c, false).unwrap();
        r.chordae.iter().find(|k| k.name == "P-marg-3").unwrap().p_rupture
    };
    assert!(truth > 0.1 && truth < 0.9, "{truth}");
    let rms = |n: usize, c: &mut case::Case| {
        let mut s = 0.0;
        for seed in 0..16 {
            c.uncertainty.samples = n;
            c.uncertainty.seed = seed;
            let r = chordplan::montecarlo::valve_risk(c, false).unwrap();
            let p = r.chordae.iter().find(|k| k.name == "P-marg-3").unwrap().p_rupture;
            s += (p - truth).powi(2);
        }
        (s / 16.0).sqrt()
    };
    let e100 = rms(100, &mut c);
    let e1600 = rms(1600, &mut c);
    let ratio = e100 / e1600;
    assert!(ratio > 2.5 && ratio < 6.5, "RMS error {e100} at N=100, {e1600} at N=1600: ratio {ratio}");
}

#[test]
fn disease_has_a_much_higher_rupture_risk_than_intact() {
    let (_, a) = json_of(&["simulate", problems().join("intact.toml").to_str().unwrap(), "--risk", "--json", "-"]);
    let (_, b) =
        json_of(&["simulate", problems().join("intact-disease.toml").to_str().unwrap(), "--risk", "--json", "-"]);
    let pa = a["risk"]["p_rupture_any"].as_f64().unwrap();
    let pb = b["risk"]["p_rupture_any"].as_f64().unwrap();
    assert!(pa < 0.02 && pb > 0.3 && pb > 10.0 * pa.max(0.005), "intact {pa}, disease {pb}");
    // The intervals are honest: P(success) lies in its own interval.
    for v in [&a, &b] {
        let r = &v["risk"];
        let p = r["p_success"].as_f64().unwrap();
        let ci = r["p_success_ci95"].as_array().unwrap();
        assert!(ci[0].as_f64().unwrap() <= p && p <= ci[1].as_f64().unwrap());
        assert_eq!(r["p_solve_failed"], 0.0);
    }
    // The most at-risk chorda of the disease valve is a marginal one.
    let m = b["risk"]["most_at_risk"]["chorda"].as_str().unwrap();
    assert!(m.contains("marg"), "{m}");
}

#[test]
fn risk_is_identical_at_any_thread_count() {
    let case = problems().join("intact-disease.toml");
    let run_with = |t: &str| {
        let o = std::process::Command::new(bin())
            .args(["simulate", case.to_str().unwrap(), "--risk", "--samples", "500", "--json", "-"])
            .env("RAYON_NUM_THREADS", t)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0));
        o.stdout
    };
    assert_eq!(run_with("1"), run_with("2"));
    // Another seed gives other numbers.
    let o = run(&["simulate", case.to_str().unwrap(), "--risk", "--samples", "500", "--seed", "7", "--json", "-"]);
    assert_ne!(o.stdout, run_with("2"));
}

#[test]
fn risk_needs_the_mechanical_mode_and_a_sane_sample_count() {
    let case = problems().join("intact.toml");
    let o = run(&["simulate", case.to_str().unwrap(), "--risk", "--mode", "kinematic"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["simulate", case.to_str().unwrap(), "--risk", "--samples", "100000000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("limit"));
}
