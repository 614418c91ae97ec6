//! The Monte Carlo of a valve (model.md, "Uncertainty"): how likely a valve,
//! as it is or with a plan's neochordae, is to work when its inputs scatter
//! as Tables 1 and 2, the sewing and the echo say they do.
//!
//! - [`rng`]: random numbers keyed by (seed, sample index, name).
//! - [`sampling`]: what one sample draws and how it is applied to a network.
//! - [`stats`]: the Wilson interval and percentiles.
//!
//! [`run`] solves every sample warm-started from the nominal equilibrium, in
//! parallel (rayon), and estimates over all N samples: P(success) with its
//! Wilson 95 % interval, P(rupture) per chorda and of any chorda,
//! P(coaptation short), P(prolapse), P(flail), P(solve failed) (numerical
//! failures, on their own line, never read as a clinical verdict), and the
//! 5/50/95 % force percentiles of every chorda over the samples that
//! converged.

pub mod rng;
pub mod sampling;
pub mod stats;

pub use sampling::{Draws, NativeDraw, Nominal};

use crate::Real;
use crate::case::Case;
use crate::mechanics::network::{Mode, Network};
use crate::mechanics::{Perturbation, Simulator, Status};
use rayon::prelude::*;
use serde::Serialize;

/// What a sample must meet to succeed (besides converging without flail
/// and every chorda below its sampled F*): the closure targets of the
/// case's `[plan]` (or their defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criteria {
    /// Least coaptation length, mm.
    pub coaptation_min_mm: Real,
    /// Largest prolapse, mm.
    pub prolapse_max_mm: Real,
}

/// The valve a Monte Carlo samples: a simulator (with a layout's
/// neochordae and cuts applied) at its nominal parameters, in its nominal
/// equilibrium (every sample starts from it) at its nominal peak pressure.
#[derive(Clone, Copy)]
pub struct Subject<'a> {
    /// The valve.
    pub sim: &'a Simulator,
    /// The nominal values a sample changes.
    pub nominal: &'a Nominal,
}

/// One chorda's risk.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChordaRisk {
    /// Chorda name.
    pub name: String,
    /// Fraction of all samples in which it ruptures (converged, F >= F*).
    pub p_rupture: Real,
    /// 5th percentile of its force over the converged samples, N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_n_p05: Option<Real>,
    /// Median force, N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_n_p50: Option<Real>,
    /// 95th percentile, N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_n_p95: Option<Real>,
}

/// The chorda most likely to rupture.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AtRisk {
    /// Its name.
    pub chorda: String,
    /// Its P(rupture).
    pub p_rupture: Real,
    /// Its 95th-percentile utilisation F/F* over the samples (how close it
    /// comes to rupture when none ruptures).
    pub utilisation_p95: Real,
}

/// The `risk` object of case-format.md.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Risk {
    /// Samples drawn (N).
    pub samples: usize,
    /// Fraction of samples that succeed.
    pub p_success: Real,
    /// Wilson 95 % interval of `p_success`.
    pub p_success_ci95: [Real; 2],
    /// Fraction in which at least one chorda ruptures.
    pub p_rupture_any: Real,
    /// Fraction with coaptation below the minimum.
    pub p_coaptation_short: Real,
    /// Fraction with prolapse above the maximum.
    pub p_prolapse: Real,
    /// Fraction in which a leaflet part is flail (a clinical failure).
    pub p_flail: Real,
    /// Fraction whose solve failed numerically (not a clinical verdict).
    pub p_solve_failed: Real,
    /// The chorda with the highest P(rupture) (ties: the highest 95th
    /// percentile utilisation).
    pub most_at_risk: Option<AtRisk>,
    /// Every intact chorda, network order.
    pub chordae: Vec<ChordaRisk>,
}

/// The outcome of one sample (forces per network chorda).
#[derive(Clone, Debug)]
pub enum SampleOutcome {
    /// Converged, no flail.
    #[allow(missing_docs)]
    Converged { forces: Vec<Real>, ruptured: Vec<bool>, coaptation_mm: Real, prolapse_mm: Real },
    /// A leaflet part is flail.
    Flail,
    /// The solve failed numerically.
    Failed,
}

struct Worker {
    sim: Simulator,
    change: Perturbation,
    forces: Vec<Real>,
    critical: Vec<Real>,
}

/// Samples in one parallel job: small enough to spread over the threads,
/// large enough that cloning the network per job is negligible.
const CHUNK: usize = 32;

/// Runs the Monte Carlo of `subject` over every sample of `draws`. The
/// result depends only on the subject and the draws, not on the thread
/// count or the order the samples run in.
pub fn run(subject: &Subject, draws: &Draws, criteria: &Criteria, progress: bool) -> Risk {
    let outcomes = run_range(subject, draws, 0..draws.len(), progress);
    summarise(subject.sim.network(), &outcomes, criteria)
}

/// The outcomes of samples `range` of `draws` (in order), each solved warm
/// from the subject's nominal equilibrium.
pub fn run_range(
    subject: &Subject,
    draws: &Draws,
    range: std::ops::Range<usize>,
    progress: bool,
) -> Vec<SampleOutcome> {
    let pb = progress_bar(range.len(), progress);
    let outcomes: Vec<SampleOutcome> = range
        .into_par_iter()
        .with_min_len(CHUNK)
        .map_init(
            || Worker {
                sim: subject.sim.fork(),
                change: Perturbation::default(),
                forces: Vec::new(),
                critical: Vec::new(),
            },
            |w, i| {
                let o = sample(subject, draws, w, i);
                pb.inc(1);
                o
            },
        )
        .collect();
    pb.finish_and_clear();
    outcomes
}

fn progress_bar(n: usize, show: bool) -> indicatif::ProgressBar {
    if !show || n < 2000 {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::with_draw_target(Some(n as u64), indicatif::ProgressDrawTarget::stderr());
    if let Ok(style) = indicatif::ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} samples ({eta})") {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_prefix("risk");
    pb
}

fn sample(subject: &Subject, draws: &Draws, w: &mut Worker, i: usize) -> SampleOutcome {
    w.sim.set_positions(subject.sim.positions());
    subject.nominal.perturbation(subject.sim.network(), draws, i, &mut w.change, &mut w.critical);
    w.sim.apply(&w.change);
    w.sim.set_pressure(subject.sim.pressure() * draws.samples[i].pressure_factor);
    let rep = w.sim.solve_warm_changed();
    match rep.status {
        Status::Converged => {}
        Status::Flail { .. } => return SampleOutcome::Flail,
        _ => return SampleOutcome::Failed,
    }
    w.sim.segment_forces_into(&mut w.forces);
    let net = w.sim.network();
    let mut forces = Vec::with_capacity(net.chordae.len());
    let mut ruptured = Vec::with_capacity(net.chordae.len());
    for (c, ch) in net.chordae.iter().enumerate() {
        let f = ch.force(&w.forces);
        forces.push(f);
        ruptured.push(!ch.ruptured && f >= w.critical[c]);
    }
    let (coaptation_mm, prolapse_mm) = w.sim.closure();
    SampleOutcome::Converged { forces, ruptured, coaptation_mm, prolapse_mm }
}

/// The estimates over `outcomes` (model.md, "Uncertainty"): every fraction
/// over all of them, the force percentiles over the converged ones.
pub fn summarise(net: &Network, outcomes: &[SampleOutcome], criteria: &Criteria) -> Risk {
    let n = outcomes.len();
    let nc = net.chordae.len();
    let mut success = 0;
    let mut rupture_any = 0;
    let mut short = 0;
    let mut prolapse = 0;
    let mut flail = 0;
    let mut failed = 0;
    let mut rupt = vec![0usize; nc];
    let mut forces: Vec<Vec<Real>> = vec![Vec::with_capacity(n); nc];
    for o in outcomes {
        match o {
            SampleOutcome::Flail => flail += 1,
            SampleOutcome::Failed => failed += 1,
            SampleOutcome::Converged { forces: f, ruptured, coaptation_mm, prolapse_mm } => {
                let any = ruptured.iter().any(|r| *r);
                let is_short = *coaptation_mm < criteria.coaptation_min_mm;
                let is_prolapse = *prolapse_mm > criteria.prolapse_max_mm;
                rupture_any += any as usize;
                short += is_short as usize;
                prolapse += is_prolapse as usize;
                if !any && !is_short && !is_prolapse {
                    success += 1;
                }
                for c in 0..nc {
                    rupt[c] += ruptured[c] as usize;
                    forces[c].push(f[c]);
                }
            }
        }
    }
    let frac = |k: usize| if n == 0 { 0.0 } else { k as Real / n as Real };
    let mut chordae = Vec::new();
    let mut best: Option<(Real, Real, String)> = None;
    for (c, ch) in net.chordae.iter().enumerate() {
        if ch.ruptured {
            continue;
        }
        let mut v = std::mem::take(&mut forces[c]);
        v.sort_by(Real::total_cmp);
        let p = frac(rupt[c]);
        let p95 = stats::percentile(&v, 0.95);
        let u95 = p95.map(|f| f / ch.critical_n).unwrap_or(0.0);
        if best.as_ref().is_none_or(|(bp, bu, _)| p > *bp || (p == *bp && u95 > *bu)) {
            best = Some((p, u95, ch.name.clone()));
        }
        chordae.push(ChordaRisk {
            name: ch.name.clone(),
            p_rupture: p,
            force_n_p05: stats::percentile(&v, 0.05),
            force_n_p50: stats::percentile(&v, 0.5),
            force_n_p95: p95,
        });
    }
    let (lo, hi) = stats::wilson95(success, n);
    Risk {
        samples: n,
        p_success: frac(success),
        p_success_ci95: [lo, hi],
        p_rupture_any: frac(rupture_any),
        p_coaptation_short: frac(short),
        p_prolapse: frac(prolapse),
        p_flail: frac(flail),
        p_solve_failed: frac(failed),
        most_at_risk: best.map(|(p, u95, chorda)| AtRisk { chorda, p_rupture: p, utilisation_p95: u95 }),
        chordae,
    }
}

/// Why the Monte Carlo of a valve cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RiskError {
    /// The nominal valve does not solve: there is no equilibrium to start
    /// the samples from, and its status is the answer.
    #[error("the nominal valve does not solve ({0}); its risk cannot be estimated")]
    Nominal(String),
}

/// The risk of the valve of `case` as it is (no plan): its mechanical
/// equilibrium at peak pressure, sampled with `case.uncertainty`, judged by
/// the limits of its `[plan]` (or their defaults).
pub fn valve_risk(case: &Case, progress: bool) -> Result<Risk, RiskError> {
    let plan = case.plan.clone().unwrap_or_default();
    let mut sim = Simulator::build(case, Mode::Mechanical);
    let rep = sim.solve_from_rest();
    match rep.status {
        Status::Converged => {}
        // A flail valve has no equilibrium to start from: its samples
        // start from the reference geometry (most will be flail too).
        Status::Flail { .. } => {
            let rest = sim.network().ref_pos.clone();
            sim.set_positions(&rest);
        }
        _ => return Err(RiskError::Nominal(format!("{}: {}", rep.status.as_str(), rep.status.detail()))),
    }
    let net = sim.network();
    let neo = sampling::case_neochordae(net, case.chordae.len());
    let draws = Draws::caching(case, &case.uncertainty, plan.tissue_limits, neo.len());
    let nominal = Nominal::new(net, case.chordae.len(), &neo);
    let criteria = Criteria { coaptation_min_mm: plan.coaptation_min_mm, prolapse_max_mm: plan.prolapse_max_mm };
    Ok(run(&Subject { sim: &sim, nominal: &nominal }, &draws, &criteria, progress))
}
