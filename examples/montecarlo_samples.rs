//! The Monte Carlo samples of a valve on one thread, timed and counted:
//! Newton iterations per sample, solves that fell back on pseudo-time or a
//! solve from rest, and the time per sample (the fastest of `runs` runs, so
//! that other load on a shared machine only slows the runs it hits).
//!
//! ```text
//! cargo run --release --example montecarlo_samples [CASE.toml ...] [--samples N] [--runs K]
//! ```
//!
//! Without a case it samples `problems/intact.toml`, the valve of the
//! Monte Carlo bench (`benches/planner.rs`). Each sample is solved as the
//! Monte Carlo solves it: warm from the nominal equilibrium, with the
//! sample's tissue, papillary offsets and pressure
//! (`mechanical::resolve_warm_changed`). The draws are made once, before
//! the clock starts.

use chordplan::case;
use chordplan::mechanics::{
    Perturbation, Simulator, Status, mechanical,
    network::{Mode, Network, Workspace},
};
use chordplan::montecarlo::{Draws, Nominal, sampling};
use std::path::{Path, PathBuf};

fn main() {
    let mut cases = Vec::new();
    let (mut samples, mut runs) = (2000usize, 5usize);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut number = |name: &str| -> usize {
            match args.next().and_then(|v| v.parse().ok()) {
                Some(v) if v > 0 => v,
                _ => {
                    eprintln!("{name} needs a positive whole number");
                    std::process::exit(2);
                }
            }
        };
        match a.as_str() {
            "--samples" => samples = number("--samples"),
            "--runs" => runs = number("--runs"),
            _ => cases.push(PathBuf::from(a)),
        }
    }
    if cases.is_empty() {
        cases.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/intact.toml"));
    }
    for f in &cases {
        let c = match case::load(f) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
        let net = Network::build(&c, Mode::Mechanical);
        let mut ws = Workspace::new(&net);
        let mut x = net.ref_pos.clone();
        let dp = c.pressure.peak_mmhg * chordplan::MMHG_TO_N_PER_MM2;
        let nominal_solve = mechanical::solve_from_rest(&net, &mut x, dp, &mut ws);
        if !nominal_solve.status.is_converged() {
            eprintln!("{}: the nominal valve is {}, no warm start", f.display(), nominal_solve.status.as_str());
            std::process::exit(1);
        }
        let mut u = c.uncertainty.clone();
        u.samples = samples;
        let limits = c.plan.clone().unwrap_or_default().tissue_limits;
        let neo = sampling::case_neochordae(&net, c.chordae.len());
        let draws = Draws::caching(&c, &u, limits, neo.len());
        let nominal = Nominal::new(&net, c.chordae.len(), &neo);
        let mut sample = Simulator::new(net.clone(), dp);
        let (mut change, mut critical) = (Perturbation::default(), Vec::new());
        let mut best = f64::INFINITY;
        let (mut iterations, mut fallbacks, mut flail, mut failed) = (0, 0, 0, 0);
        for run in 0..runs {
            let t0 = std::time::Instant::now();
            for i in 0..samples {
                sample.set_positions(&x);
                nominal.perturbation(&net, &draws, i, &mut change, &mut critical);
                sample.apply(&change);
                sample.set_pressure(dp * draws.samples[i].pressure_factor);
                let r = sample.solve_warm_changed();
                if run == 0 {
                    iterations += r.iterations;
                    fallbacks += (r.method != "warm") as usize;
                    match r.status {
                        Status::Converged => {}
                        Status::Flail { .. } => flail += 1,
                        _ => failed += 1,
                    }
                }
            }
            best = best.min(t0.elapsed().as_secs_f64());
        }
        let n = samples as f64;
        println!(
            "{}: {samples} samples, {:.2} Newton iterations per sample, {fallbacks} fallbacks, {flail} flail, \
             {failed} failed; fastest of {runs} runs {:.1} µs per sample ({:.0} samples/s on one thread)",
            f.display(),
            iterations as f64 / n,
            best / n * 1e6,
            n / best
        );
    }
}
