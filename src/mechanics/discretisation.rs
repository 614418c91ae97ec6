//! The discretisation error of a case's leaflets (issue 13): the same
//! valve with its leaflets discretised differently, every leaflet point
//! keeping its meaning, and the estimate `chordplan check` reports.
//!
//! **Refining a case.** A link chain of `links` links refines to `f links`
//! links resampled at equal arc length on the fitted leaflet (the cubic
//! B-spline through the points, [`crate::geometry::leaflet::fitted_curve`]),
//! and `AL:k` becomes `AL:f k`: the same station, the k-th of `links + 1`
//! points equally spaced in arc length. (A case whose points are exactly
//! its `links + 1` nodes uses them as given, a polygon inscribed in that
//! curve: the refined chain lies on the curve itself, so the difference
//! includes the polygon's geometric error, which is part of the link
//! chain's discretisation error.) An isogeometric case refines its
//! elements (h) or its degree (p) on the same fitted leaflet; its
//! stations do not move.
//!
//! **The estimate** ([`estimate`], [`estimate_from`]): the case is solved
//! at its own discretisation (h), refined once (h/2: twice the links, or
//! twice the elements) and, when that stays within the limits
//! ([`third_mesh_allowed`]), refined twice (h/4). Per quantity group (the
//! chorda forces as one vector in the max-norm, coaptation, prolapse),
//! with d1 = q_h - q_{h/2} and d2 = q_{h/2} - q_{h/4}:
//!
//! - three meshes: the observed order r = log2(|d1| / |d2|), clamped to
//!   [`ORDER_BAND`], and the error of the case's answer from the answer
//!   extrapolated from the two finest meshes, q* = q_{h/4} - d2/(2^r - 1):
//!   e_h = q_h - q* = d1 + d2 2^r/(2^r - 1);
//! - two meshes: Richardson's estimate with the model's assumed order r
//!   ([`LINK_ORDER`], [`IGA_ORDER`]), e_h = d1 2^r/(2^r - 1).
//!
//! A [`Verdict`] per group says how far this holds: `converged` (the
//! finest difference is at round-off, [`ROUND_OFF_REL`], and the error is
//! the difference itself, q_h - q_{h/4} or q_h - q_{h/2}), `asymptotic`
//! (the differences keep their sign and shrink by more than
//! [`ASYMPTOTIC_RATIO`], order within the band), `two_meshes`,
//! `pre_asymptotic` (they shrink, but slowly, faster than the band allows,
//! or, for the force vector, pointing apart) or `not_monotone` (they grow,
//! or a scalar's change sign: the error is then the larger of the two
//! assumed-order estimates, from d1 alone and from d1, d2). The estimate's
//! [`Reliability`] is its worst group's. The largest relative chorda-force
//! error (relative to the largest chorda force, so that a nearly slack
//! chorda does not dominate) summarises it.

use super::leaflets;
use super::mechanical;
use super::network::{Mode, Network, Workspace};
use super::results;
use crate::case::Case;
use crate::{MMHG_TO_N_PER_MM2, Real};

pub use super::leaflets::iga::{IGA_ORDER, with_iga};
pub use super::leaflets::link_chain::{LINK_ORDER, with_links};

/// The case's own discretisation refined once: twice the links, or twice
/// the elements at the same degree.
pub fn refined(case: &Case) -> Case {
    leaflets::refined(case)
}

/// The quantities compared between two discretisations.
#[derive(Clone, Debug, PartialEq)]
pub struct Answer {
    /// Force of every chorda (its largest segment force), N, case order.
    pub chorda_forces: Vec<Real>,
    /// Coaptation length, mm.
    pub coaptation_mm: Real,
    /// Prolapse, mm.
    pub prolapse_mm: Real,
}

/// Solves `case` at its peak pressure from rest (mechanical mode).
/// `Err` with the status line when the solve does not converge.
pub fn answer(case: &Case) -> Result<Answer, String> {
    let net = Network::build(case, Mode::Mechanical);
    let mut ws = Workspace::new(&net);
    let mut x = net.ref_pos.clone();
    let rep = mechanical::solve_from_rest(&net, &mut x, case.pressure.peak_mmhg * MMHG_TO_N_PER_MM2, &mut ws);
    if !rep.status.is_converged() {
        return Err(format!("{} ({})", rep.status.as_str(), rep.status.detail()));
    }
    let forces = results::static_forces(&net, &x);
    let chorda_forces = net.chordae.iter().take(case.chordae.len()).map(|c| c.force(&forces)).collect();
    let (coaptation_mm, prolapse_mm) = results::closure(&net, &x);
    Ok(Answer { chorda_forces, coaptation_mm, prolapse_mm })
}

/// The band the observed order is clamped to before Richardson's estimate
/// uses it, [0.5, 6]: below 0.5 the factor 2^r/(2^r - 1) passes 3.4 and
/// grows without bound as r goes to 0, so a barely shrinking difference
/// would give an arbitrarily large error; above 6 the factor is within
/// 1.6 % of 1 (the error is the difference itself), and no degree a case
/// may ask for (at most 6) converges faster on these non-smooth loads, so
/// a larger observed order is a coincidence of the three meshes.
pub const ORDER_BAND: [Real; 2] = [0.5, 6.0];

/// The smallest ratio |q_h - q_{h/2}| / |q_{h/2} - q_{h/4}| of a sequence
/// called asymptotic: 1.5, an observed order above log2 1.5 = 0.58.
pub const ASYMPTOTIC_RATIO: Real = 1.5;

/// Differences at most this fraction of a group's scale (the peak chorda
/// force, or the largest |coaptation| or |prolapse| over the meshes) are
/// round-off: 1e-10 (a converged solve's residual is about 1e-13 N).
pub const ROUND_OFF_REL: Real = 1e-10;

/// The three quantity groups of an estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Groups<T> {
    /// The chorda forces, one vector in the max-norm.
    pub forces: T,
    /// Coaptation.
    pub coaptation: T,
    /// Prolapse.
    pub prolapse: T,
}

impl<T> Groups<T> {
    /// The groups with their names, in order.
    pub fn named(&self) -> [(&'static str, &T); 3] {
        [("forces", &self.forces), ("coaptation", &self.coaptation), ("prolapse", &self.prolapse)]
    }
}

/// How far an estimate can be trusted (module docs, docs/iga.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The finest difference is at round-off: the refined answers are the
    /// converged one, and the error is the difference to them.
    Converged,
    /// Three meshes whose differences shrink consistently (same sign,
    /// ratio above [`ASYMPTOTIC_RATIO`], observed order within
    /// [`ORDER_BAND`]): Richardson's estimate with the observed order.
    Asymptotic,
    /// Two meshes only: Richardson's estimate with the assumed order.
    TwoMeshes,
    /// Three meshes whose differences shrink, but by a ratio of at most
    /// [`ASYMPTOTIC_RATIO`], at an order above the band, or (the force
    /// vector) pointing apart (d1 · d2 < 0): the estimate uses the clamped
    /// observed order and is rough.
    PreAsymptotic,
    /// Three meshes whose differences do not shrink (|d1| <= |d2|), or, for
    /// coaptation and prolapse, change sign (the answers oscillate): no
    /// order can be measured; the estimate uses the assumed order, the
    /// larger of d1 2^r/(2^r - 1) and d1 + d2 2^r/(2^r - 1), and is only
    /// a hint.
    NotMonotone,
}

impl Verdict {
    /// The name in the JSON and the text: `converged`, `asymptotic`,
    /// `two_meshes`, `pre_asymptotic` or `not_monotone`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Converged => "converged",
            Verdict::Asymptotic => "asymptotic",
            Verdict::TwoMeshes => "two_meshes",
            Verdict::PreAsymptotic => "pre_asymptotic",
            Verdict::NotMonotone => "not_monotone",
        }
    }

    /// Worse verdicts rank higher; an estimate is as reliable as its worst
    /// group.
    fn severity(self) -> u8 {
        match self {
            Verdict::Converged => 0,
            Verdict::Asymptotic => 1,
            Verdict::TwoMeshes => 2,
            Verdict::PreAsymptotic => 3,
            Verdict::NotMonotone => 4,
        }
    }
}

/// The reliability of an estimate: the worst group's verdict, why, and
/// each group's own verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct Reliability {
    /// The worst of the groups' verdicts.
    pub verdict: Verdict,
    /// A short reason, e.g. `forces shrink 2.1x (order 1.07); ...`.
    pub reason: String,
    /// Each group's verdict.
    pub groups: Groups<Verdict>,
}

/// A discretisation error estimate of a case's answer from two or three
/// meshes (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// The case's discretisation, e.g. `links 10/8` or `iga p=3, 10/8 elements`.
    pub coarse: String,
    /// The refined one.
    pub fine: String,
    /// The order r Richardson's estimate of the chorda forces used (the
    /// same as `order_used.forces`).
    pub order: Real,
    /// The case's answer.
    pub at_case: Answer,
    /// The refined answer.
    pub refined: Answer,
    /// The estimated error of the case's chorda forces, q_h - q*, N
    /// (module docs: Richardson with `order_used.forces`).
    pub force_error_n: Vec<Real>,
    /// The same for coaptation, mm.
    pub coaptation_error_mm: Real,
    /// The same for prolapse, mm.
    pub prolapse_error_mm: Real,
    /// The largest |force error| relative to the largest chorda force.
    pub max_rel_force_error: Real,
    /// The labels of every solved mesh, the case's first (h, h/2 and h/4
    /// when it was solved).
    pub meshes: Vec<String>,
    /// The twice-refined answer (h/4), when three meshes were solved.
    pub refined_twice: Option<Answer>,
    /// The order the model is assumed to converge at ([`order`]).
    pub assumed_order: Real,
    /// The order observed from three meshes, per group; `None` with two
    /// meshes, where the group is converged (its differences are
    /// round-off), or where it is not finite.
    pub observed_order: Groups<Option<Real>>,
    /// The order Richardson's estimate used, per group: the observed one
    /// clamped to [`ORDER_BAND`] when the differences shrink, else the
    /// assumed one.
    pub order_used: Groups<Real>,
    /// How far the estimate can be trusted.
    pub reliability: Reliability,
}

/// The label of a case's discretisation.
pub fn label(case: &Case) -> String {
    leaflets::discretisation(case).label
}

/// The convergence order r assumed for `case`'s model.
pub fn order(case: &Case) -> Real {
    leaflets::discretisation(case).order
}

/// One group's differences: between the case's and the refined answer,
/// and (three meshes) between the refined and the twice-refined one.
struct Diffs<'a> {
    d1: &'a [Real],
    d2: Option<&'a [Real]>,
    /// The group's scale: the peak force, or the largest |value|.
    scale: Real,
}

/// What the estimate of one group found.
struct GroupResult {
    error: Vec<Real>,
    observed: Option<Real>,
    used: Real,
    verdict: Verdict,
    why: String,
}

fn max_norm(v: &[Real]) -> Real {
    v.iter().fold(0.0, |m: Real, x| m.max(x.abs()))
}

/// Richardson's factor 2^r / (2^r - 1).
fn factor(r: Real) -> Real {
    let k = 2f64.powf(r);
    k / (k - 1.0)
}

fn group(name: &str, g: Diffs, assumed: Real) -> GroupResult {
    let tol = ROUND_OFF_REL * g.scale;
    let n1 = max_norm(g.d1);
    let Some(d2) = g.d2 else {
        // Two meshes: the assumed order, or round-off.
        if n1 <= tol {
            return GroupResult {
                error: g.d1.to_vec(),
                observed: None,
                used: assumed,
                verdict: Verdict::Converged,
                why: format!("{name} agree to round-off"),
            };
        }
        let f = factor(assumed);
        return GroupResult {
            error: g.d1.iter().map(|d| d * f).collect(),
            observed: None,
            used: assumed,
            verdict: Verdict::TwoMeshes,
            why: format!("{name} from one difference with the assumed order {assumed}"),
        };
    };
    let n2 = max_norm(d2);
    // Three meshes: q* is extrapolated from the finest pair,
    // q* = q_{h/4} - d2 / (2^r - 1), so q_h - q* = d1 + d2 2^r / (2^r - 1).
    let three = |r: Real| -> Vec<Real> {
        let f = factor(r);
        g.d1.iter().zip(d2).map(|(a, b)| a + b * f).collect()
    };
    let ratio = n1 / n2;
    let observed = Some(ratio.log2()).filter(|r| r.is_finite());
    if n2 <= tol {
        // The refined answers agree: the error is the difference to them.
        let why = if n1 <= tol {
            format!("{name} agree to round-off on all three meshes")
        } else {
            format!("{name} of the refined meshes agree to round-off")
        };
        return GroupResult {
            error: g.d1.iter().zip(d2).map(|(a, b)| a + b).collect(),
            observed: None,
            used: assumed,
            verdict: Verdict::Converged,
            why,
        };
    }
    // Opposite signs: a scalar oscillates (not monotone); a vector whose
    // differences point apart (cos < 0) is not in the asymptotic range yet.
    let dot: Real = g.d1.iter().zip(d2).map(|(a, b)| a * b).sum();
    let (e1, e2) = (g.d1.iter().map(|a| a * a).sum::<Real>().sqrt(), d2.iter().map(|b| b * b).sum::<Real>().sqrt());
    let cos = dot / (e1 * e2);
    let vector = g.d1.len() > 1;
    let diffs =
        if vector { format!("{n1:.1e} then {n2:.1e}") } else { format!("{:+.1e} then {:+.1e}", g.d1[0], d2[0]) };
    if ratio <= 1.0 || (dot < 0.0 && !vector) {
        // No order: the larger of the two assumed-order estimates.
        let f = factor(assumed);
        let own: Vec<Real> = g.d1.iter().map(|d| d * f).collect();
        let fin = three(assumed);
        let error = if max_norm(&fin) > max_norm(&own) { fin } else { own };
        let why = if ratio <= 1.0 {
            format!("{name} differences do not shrink ({diffs})")
        } else {
            format!("{name} differences change sign ({diffs})")
        };
        return GroupResult { error, observed, used: assumed, verdict: Verdict::NotMonotone, why };
    }
    let r = ratio.log2();
    let used = r.clamp(ORDER_BAND[0], ORDER_BAND[1]);
    let (verdict, why) = if dot < 0.0 {
        (
            Verdict::PreAsymptotic,
            format!("{name} differences shrink {ratio:.2}x ({diffs}) but point apart (cosine {cos:.2})"),
        )
    } else if r > ORDER_BAND[1] {
        (
            Verdict::PreAsymptotic,
            format!("{name} differences shrink {ratio:.0}x ({diffs}): order {r:.1}, above the band"),
        )
    } else if ratio > ASYMPTOTIC_RATIO {
        (Verdict::Asymptotic, format!("{name} differences shrink {ratio:.2}x ({diffs})"))
    } else {
        (Verdict::PreAsymptotic, format!("{name} differences shrink only {ratio:.2}x ({diffs})"))
    };
    GroupResult { error: three(used), observed, used, verdict, why }
}

/// The discretisation error estimate from the answers `meshes` (label and
/// answer) at h, h/2 and optionally h/4, each a refinement by 2 of the
/// one before, the case's first; `assumed_order` is the model's order,
/// used with two meshes (module docs). Per group (the chorda forces as one
/// vector in the max-norm, coaptation, prolapse) it observes the order
/// r = log2(|q_h - q_{h/2}| / |q_{h/2} - q_{h/4}|), clamps it to
/// [`ORDER_BAND`] and estimates the error of the case's answer,
/// q_h - q* = (q_h - q_{h/2}) + (q_{h/2} - q_{h/4}) 2^r / (2^r - 1); with two
/// meshes, (q_h - q_{h/2}) 2^r / (2^r - 1) with the assumed order. The
/// [`Reliability`] says which of these happened.
///
/// # Panics
/// Unless there are two or three meshes with the same number of chordae.
pub fn estimate_from(meshes: &[(String, Answer)], assumed_order: Real) -> Estimate {
    assert!((2..=3).contains(&meshes.len()), "an estimate needs two or three meshes, not {}", meshes.len());
    let n = meshes[0].1.chorda_forces.len();
    assert!(meshes.iter().all(|(_, a)| a.chorda_forces.len() == n), "the meshes' answers differ in their chordae");
    let answers: Vec<&Answer> = meshes.iter().map(|(_, a)| a).collect();
    let diff = |f: &dyn Fn(&Answer) -> Vec<Real>, i: usize| -> Vec<Real> {
        f(answers[i]).iter().zip(f(answers[i + 1])).map(|(a, b)| a - b).collect()
    };
    let scale =
        |f: &dyn Fn(&Answer) -> Vec<Real>| answers.iter().flat_map(|a| f(a)).fold(0.0, |m: Real, v| m.max(v.abs()));
    let forces = |a: &Answer| a.chorda_forces.clone();
    let coaptation = |a: &Answer| vec![a.coaptation_mm];
    let prolapse = |a: &Answer| vec![a.prolapse_mm];
    let run = |name: &str, f: &dyn Fn(&Answer) -> Vec<Real>| {
        let d1 = diff(f, 0);
        let d2 = (meshes.len() == 3).then(|| diff(f, 1));
        group(name, Diffs { d1: &d1, d2: d2.as_deref(), scale: scale(f) }, assumed_order)
    };
    let gf = run("forces", &forces);
    let gc = run("coaptation", &coaptation);
    let gp = run("prolapse", &prolapse);
    let peak = scale(&forces);
    let max_rel_force_error = if peak > 0.0 { max_norm(&gf.error) / peak } else { 0.0 };
    let groups = Groups { forces: &gf, coaptation: &gc, prolapse: &gp };
    let worst =
        groups.named().iter().map(|(_, g)| g.verdict).max_by_key(|v| v.severity()).unwrap_or(Verdict::Converged);
    let mut reason = groups
        .named()
        .iter()
        .filter(|(_, g)| g.verdict == worst)
        .map(|(_, g)| g.why.clone())
        .collect::<Vec<_>>()
        .join("; ");
    if worst == Verdict::TwoMeshes {
        reason = format!("two meshes: Richardson with the assumed order {assumed_order}");
    }
    let reliability = Reliability {
        verdict: worst,
        reason,
        groups: Groups { forces: gf.verdict, coaptation: gc.verdict, prolapse: gp.verdict },
    };
    Estimate {
        coarse: meshes[0].0.clone(),
        fine: meshes[1].0.clone(),
        order: gf.used,
        at_case: meshes[0].1.clone(),
        refined: meshes[1].1.clone(),
        coaptation_error_mm: gc.error[0],
        prolapse_error_mm: gp.error[0],
        max_rel_force_error,
        meshes: meshes.iter().map(|(l, _)| l.clone()).collect(),
        refined_twice: meshes.get(2).map(|(_, a)| a.clone()),
        assumed_order,
        observed_order: Groups { forces: gf.observed, coaptation: gc.observed, prolapse: gp.observed },
        order_used: Groups { forces: gf.used, coaptation: gc.used, prolapse: gp.used },
        reliability,
        force_error_n: gf.error,
    }
}

/// Whether the twice-refined mesh, the refinement of `fine` (the case's
/// refined mesh), is solved: when `fine` is itself within the case limits
/// (at most [`crate::case::limits::MAX_LINKS`] links per leaflet) and
/// refinable (its refinement within [`crate::case::IGA_MAX_ELEMENTS`]), so
/// that the largest solve of `check` is never larger than the refined
/// solve of the largest case and its time stays bounded (docs/limits.md;
/// a 64-link solve that stalls took 13 s).
pub fn third_mesh_allowed(fine: &Case) -> bool {
    fine.leaflets.iter().all(|l| l.links <= crate::case::limits::MAX_LINKS) && leaflets::discretisation(fine).refinable
}

/// The discretisation error estimate of `case` (module docs): solved at
/// its own discretisation, refined once and, when that stays within the
/// case limits and converges, refined twice; then [`estimate_from`] with
/// the model's assumed [`order`]. `Err` says which of the first two solves
/// failed (a flail valve, say), or that the refined mesh would be over the
/// limits.
pub fn estimate(case: &Case) -> Result<Estimate, String> {
    // The refined solve must stay within what a case may ask for, so that
    // `check` stays bounded (docs/limits.md): a 400-element rod is not.
    if !leaflets::discretisation(case).refinable {
        return Err(format!(
            "the refined mesh ({}) would be over the {}-element limit of a leaflet: the estimate needs at most {} elements",
            label(&refined(case)),
            crate::case::IGA_MAX_ELEMENTS,
            crate::case::IGA_MAX_ELEMENTS / 2
        ));
    }
    let fine_case = refined(case);
    let at_case = answer(case).map_err(|e| format!("at the case's discretisation ({}): {e}", label(case)))?;
    let refined_answer =
        answer(&fine_case).map_err(|e| format!("at the refined discretisation ({}): {e}", label(&fine_case)))?;
    let mut meshes = vec![(label(case), at_case), (label(&fine_case), refined_answer)];
    let finest = refined(&fine_case);
    let why_two = if !third_mesh_allowed(&fine_case) {
        Some(format!("the twice-refined mesh ({}) would be over the limits of the estimate", label(&finest)))
    } else {
        match answer(&finest) {
            Ok(a) => {
                meshes.push((label(&finest), a));
                None
            }
            Err(e) => Some(format!("the twice-refined solve ({}) failed: {e}", label(&finest))),
        }
    };
    let mut est = estimate_from(&meshes, order(case));
    if let Some(why) = why_two {
        est.reliability.reason = format!("{}; {why}", est.reliability.reason);
    }
    Ok(est)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// q_h = q* + C h^r per quantity, at h = 1, 1/2, 1/4 (the first
    /// `n` of them).
    fn synthetic(n: usize, star: &Answer, c: &Answer, r: Groups<Real>) -> Vec<(String, Answer)> {
        (0..n)
            .map(|i| {
                let h = 0.5f64.powi(i as i32);
                let a = Answer {
                    chorda_forces: star
                        .chorda_forces
                        .iter()
                        .zip(&c.chorda_forces)
                        .map(|(s, c)| s + c * h.powf(r.forces))
                        .collect(),
                    coaptation_mm: star.coaptation_mm + c.coaptation_mm * h.powf(r.coaptation),
                    prolapse_mm: star.prolapse_mm + c.prolapse_mm * h.powf(r.prolapse),
                };
                (format!("mesh {i}"), a)
            })
            .collect()
    }

    fn star() -> Answer {
        Answer { chorda_forces: vec![0.6, 0.35, 0.12, 0.03], coaptation_mm: 2.0, prolapse_mm: 0.4 }
    }

    fn offsets() -> Answer {
        Answer { chorda_forces: vec![0.05, -0.02, 0.03, 0.01], coaptation_mm: 1.5, prolapse_mm: -0.08 }
    }

    #[test]
    fn three_meshes_recover_the_order_and_the_error() {
        for r in [
            Groups { forces: 1.0, coaptation: 2.0, prolapse: 4.0 },
            Groups { forces: 3.0, coaptation: 0.8, prolapse: 1.5 },
        ] {
            let m = synthetic(3, &star(), &offsets(), r);
            let e = estimate_from(&m, 2.0);
            for (name, o) in e.observed_order.named() {
                let want = match name {
                    "forces" => r.forces,
                    "coaptation" => r.coaptation,
                    _ => r.prolapse,
                };
                assert!((o.unwrap() - want).abs() < 1e-12, "{name}: {o:?} vs {want}");
            }
            assert_eq!(e.order, e.order_used.forces);
            for ((_, u), (_, w)) in e.order_used.named().iter().zip(r.named()) {
                assert!((*u - w).abs() < 1e-12);
            }
            // The error of the case's answer is q_h - q* exactly.
            for (k, err) in e.force_error_n.iter().enumerate() {
                assert!((err - (m[0].1.chorda_forces[k] - star().chorda_forces[k])).abs() < 1e-12);
            }
            assert!((e.coaptation_error_mm - (m[0].1.coaptation_mm - 2.0)).abs() < 1e-12);
            assert!((e.prolapse_error_mm - (m[0].1.prolapse_mm - 0.4)).abs() < 1e-12);
            let peak = m.iter().flat_map(|(_, a)| a.chorda_forces.clone()).fold(0.0, Real::max);
            let true_rel = e
                .at_case
                .chorda_forces
                .iter()
                .zip(&star().chorda_forces)
                .fold(0.0, |m: Real, (a, b)| m.max((a - b).abs()))
                / peak;
            assert!((e.max_rel_force_error - true_rel).abs() < 1e-12);
            assert_eq!(e.reliability.verdict, Verdict::Asymptotic, "{}", e.reliability.reason);
            assert_eq!(e.meshes, ["mesh 0", "mesh 1", "mesh 2"]);
            assert_eq!(e.refined_twice.as_ref(), Some(&m[2].1));
            assert_eq!((e.coarse.as_str(), e.fine.as_str()), ("mesh 0", "mesh 1"));
        }
    }

    #[test]
    fn two_meshes_fall_back_to_the_assumed_order() {
        let r = Groups { forces: 1.0, coaptation: 1.0, prolapse: 1.0 };
        let m = synthetic(2, &star(), &offsets(), r);
        let e = estimate_from(&m, 2.0);
        assert_eq!(e.observed_order, Groups { forces: None, coaptation: None, prolapse: None });
        assert_eq!(e.order_used, Groups { forces: 2.0, coaptation: 2.0, prolapse: 2.0 });
        assert_eq!(e.order, 2.0);
        assert_eq!(e.reliability.verdict, Verdict::TwoMeshes);
        assert!(e.reliability.reason.contains("assumed order 2"), "{}", e.reliability.reason);
        assert!(e.refined_twice.is_none());
        // Richardson with r = 2: (q_h - q_{h/2}) 4/3.
        for k in 0..4 {
            let d = m[0].1.chorda_forces[k] - m[1].1.chorda_forces[k];
            assert!((e.force_error_n[k] - d * 4.0 / 3.0).abs() < 1e-15);
        }
        let d = m[0].1.coaptation_mm - m[1].1.coaptation_mm;
        assert!((e.coaptation_error_mm - d * 4.0 / 3.0).abs() < 1e-15);
        // With the assumed order right, the two-mesh estimate is exact too.
        let m2 = synthetic(2, &star(), &offsets(), Groups { forces: 2.0, coaptation: 2.0, prolapse: 2.0 });
        let e2 = estimate_from(&m2, 2.0);
        assert!((e2.coaptation_error_mm - 1.5).abs() < 1e-12);
    }

    #[test]
    fn sequences_that_do_not_converge_are_flagged() {
        let a = |f: Vec<Real>, c: Real, p: Real| Answer { chorda_forces: f, coaptation_mm: c, prolapse_mm: p };
        let label = |m: Vec<Answer>| m.into_iter().enumerate().map(|(i, a)| (format!("{i}"), a)).collect::<Vec<_>>();
        // Coaptation oscillates (4.5, 1.4, 1.7): not monotone, and the
        // error is at least the assumed-order estimate of the first pair.
        let m = label(vec![
            a(vec![0.6, 0.1], 4.5, 0.30),
            a(vec![0.62, 0.12], 1.4, 0.32),
            a(vec![0.625, 0.125], 1.7, 0.325),
        ]);
        let e = estimate_from(&m, 2.0);
        assert_eq!(e.reliability.groups.coaptation, Verdict::NotMonotone);
        assert_eq!(e.reliability.groups.forces, Verdict::Asymptotic);
        assert_eq!(e.reliability.verdict, Verdict::NotMonotone);
        assert!(e.reliability.reason.contains("coaptation differences change sign"), "{}", e.reliability.reason);
        assert!((e.coaptation_error_mm - 3.1 * 4.0 / 3.0).abs() < 1e-12);
        assert_eq!(e.order_used.coaptation, 2.0);
        // Growing differences: not monotone, the error includes the whole
        // difference to the finest answer.
        let m = label(vec![a(vec![0.6, 0.1], 2.0, 0.3), a(vec![0.61, 0.1], 2.1, 0.3), a(vec![0.65, 0.1], 2.5, 0.3)]);
        let e = estimate_from(&m, 2.0);
        assert_eq!(e.reliability.groups.forces, Verdict::NotMonotone);
        assert_eq!(e.reliability.groups.coaptation, Verdict::NotMonotone);
        assert!(e.reliability.reason.contains("do not shrink"), "{}", e.reliability.reason);
        assert!(e.coaptation_error_mm.abs() >= 0.5 - 1e-12, "{}", e.coaptation_error_mm);
        assert!(e.observed_order.forces.unwrap() < 0.0);
        // Prolapse identical on all three: converged, no error; an order
        // is not defined.
        assert_eq!(e.reliability.groups.prolapse, Verdict::Converged);
        assert_eq!(e.prolapse_error_mm, 0.0);
        assert_eq!(e.observed_order.prolapse, None);
        // Barely shrinking differences (ratio 1.2): pre-asymptotic, the
        // order clamped to the band's floor.
        let m = label(vec![a(vec![0.6], 2.0, 0.3), a(vec![0.612], 2.1, 0.3), a(vec![0.622], 2.2, 0.3)]);
        let e = estimate_from(&m, 2.0);
        assert_eq!(e.reliability.groups.forces, Verdict::PreAsymptotic);
        assert!((e.observed_order.forces.unwrap() - 1.2f64.log2()).abs() < 1e-9);
        assert_eq!(e.order_used.forces, ORDER_BAND[0]);
        // Equal differences (ratio 1): not monotone.
        assert_eq!(e.reliability.groups.coaptation, Verdict::NotMonotone);
        // Force vectors whose differences point apart: pre-asymptotic.
        let m =
            label(vec![a(vec![0.6, 0.1], 2.0, 0.3), a(vec![0.61, 0.09], 2.0, 0.3), a(vec![0.609, 0.092], 2.0, 0.3)]);
        let e = estimate_from(&m, 2.0);
        assert_eq!(e.reliability.groups.forces, Verdict::PreAsymptotic);
        assert!(e.reliability.reason.contains("point apart"), "{}", e.reliability.reason);
        // An order far above the band: pre-asymptotic, clamped to 6.
        let m = label(vec![a(vec![0.6], 2.0, 0.3), a(vec![0.7], 2.0, 0.3), a(vec![0.7001], 2.0, 0.3)]);
        let e = estimate_from(&m, 2.0);
        assert_eq!(e.reliability.groups.forces, Verdict::PreAsymptotic);
        assert_eq!(e.order_used.forces, ORDER_BAND[1]);
        assert!(e.reliability.reason.contains("above the band"), "{}", e.reliability.reason);
    }

    #[test]
    fn differences_at_round_off_are_converged() {
        let base = Answer { chorda_forces: vec![0.6, 0.2], coaptation_mm: 2.0, prolapse_mm: 0.4 };
        let nudge = |a: &Answer, d: Real| Answer {
            chorda_forces: a.chorda_forces.iter().map(|f| f + d).collect(),
            coaptation_mm: a.coaptation_mm - d,
            prolapse_mm: a.prolapse_mm + d,
        };
        let m = vec![
            ("h".to_string(), nudge(&base, 3e-13)),
            ("h/2".to_string(), nudge(&base, -2e-13)),
            ("h/4".to_string(), base.clone()),
        ];
        let e = estimate_from(&m, 2.0);
        assert_eq!(e.reliability.verdict, Verdict::Converged, "{}", e.reliability.reason);
        // The error is the difference itself, q_h - q_{h/4}.
        assert_eq!(e.force_error_n[0], m[0].1.chorda_forces[0] - m[2].1.chorda_forces[0]);
        assert_eq!(e.coaptation_error_mm, m[0].1.coaptation_mm - m[2].1.coaptation_mm);
        assert!((e.force_error_n[0] - 3e-13).abs() < 1e-15);
        // Two meshes at round-off: converged too, the error q_h - q_{h/2}.
        let e = estimate_from(&m[..2], 2.0);
        assert_eq!(e.reliability.verdict, Verdict::Converged);
        assert_eq!(e.force_error_n[1], m[0].1.chorda_forces[1] - m[1].1.chorda_forces[1]);
        // A sequence converged only at round-off on the refined meshes:
        // the case's error is the difference to them.
        let m =
            vec![("h".to_string(), nudge(&base, 0.01)), ("h/2".to_string(), base.clone()), ("h/4".to_string(), base)];
        let e = estimate_from(&m, 2.0);
        assert_eq!(e.reliability.verdict, Verdict::Converged);
        assert!((e.prolapse_error_mm - 0.01).abs() < 1e-15);
        assert_eq!(e.observed_order.forces, None);
    }

    #[test]
    #[should_panic(expected = "two or three meshes")]
    fn one_mesh_is_not_an_estimate() {
        estimate_from(&[("h".into(), star())], 2.0);
    }
}
