//! Build and solve timings of a case on a few leaflet meshes: the build
//! time (first and second build of the same case), the best of 20 solves
//! from rest with its Newton iterations, and the best of 20 warm re-solves
//! from the equilibrium of two changes the planner makes: a Monte Carlo
//! sample (every chordal segment 10 % stiffer, the leaflets 5 % softer)
//! and a length step (every chordal rest length 0.05 mm longer).
//!
//! `cargo run --release --example solve_timing CASE [p:elementsAL/elementsPL ...]`
//! (`REPS=100` for the best of 100 instead of 20, on a busy machine).

use chordplan::case::{self, IgaMesh};
use chordplan::mechanics::discretisation::with_iga;
use chordplan::mechanics::mechanical;
use chordplan::mechanics::network::{Mode, Network, Workspace};
use chordplan::{Real, Vec2};
use std::time::Instant;

/// Repetitions per timing: `REPS`, default 20.
fn reps() -> usize {
    std::env::var("REPS").ok().and_then(|v| v.parse().ok()).unwrap_or(20)
}

/// The best of [`reps`] warm re-solves of `net` from `x0`, and the last report.
fn warm(net: &Network, x0: &[Vec2], dp: Real, ws: &mut Workspace) -> (f64, usize, Real) {
    let mut x = x0.to_vec();
    let mut best = f64::INFINITY;
    let mut last = (0, 0.0);
    for _ in 0..reps() {
        x.copy_from_slice(x0);
        let t = Instant::now();
        let r = mechanical::resolve_warm_changed(net, &mut x, dp, ws);
        best = best.min(t.elapsed().as_secs_f64() * 1e6);
        assert!(r.status.is_converged(), "warm re-solve: {:?}", r.status);
        last = (r.iterations, r.residual_n);
    }
    (best, last.0, last.1)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let c = case::load(std::path::Path::new(&args[0])).unwrap_or_else(|e| panic!("{e}"));
    let dp = c.pressure.peak_mmhg * chordplan::MMHG_TO_N_PER_MM2;
    let mut variants = vec![("links".to_string(), c.clone())];
    for m in &args[1..] {
        let (p, e) = m.split_once(':').expect("p:a/b");
        let (a, b) = e.split_once('/').expect("a/b");
        let mesh = IgaMesh { degree: p.parse().unwrap(), elements: [a.parse().unwrap(), b.parse().unwrap()] };
        variants.push((m.clone(), with_iga(&c, mesh)));
    }
    for (name, cv) in variants {
        let t = Instant::now();
        let net = Network::build(&cv, Mode::Mechanical);
        let build = t.elapsed().as_secs_f64() * 1e6;
        let t = Instant::now();
        let net2 = Network::build(&cv, Mode::Mechanical);
        let build2 = t.elapsed().as_secs_f64() * 1e6;
        assert_eq!(net2.ref_pos, net.ref_pos);
        let mut ws = Workspace::new(&net);
        let mut x = net.ref_pos.clone();
        let mut best = f64::INFINITY;
        let mut rep = None;
        for _ in 0..reps() {
            x.copy_from_slice(&net.ref_pos);
            let t = Instant::now();
            let r = mechanical::solve_from_rest(&net, &mut x, dp, &mut ws);
            best = best.min(t.elapsed().as_secs_f64() * 1e6);
            rep = Some(r);
        }
        let r = rep.unwrap();
        println!(
            "{name}: {} unknowns, build {build:.0} us (again {build2:.0} us), solve {best:.0} us, {} iterations, {}, residual {:.2e}",
            x.len() * 2,
            r.iterations,
            r.status.as_str(),
            r.residual_n
        );
        if !r.status.is_converged() {
            continue;
        }
        let mut sample = net.clone();
        for k in 0..sample.segments.len() {
            sample.set_scale(k, 1.1);
        }
        sample.leaflets.set_modulus_scale(0.95);
        let (t_mc, it_mc, res_mc) = warm(&sample, &x, dp, &mut ws);
        let mut longer = net.clone();
        for k in 0..longer.segments.len() {
            let rest = longer.segments[k].rest;
            longer.set_rest(k, rest + 0.05);
        }
        let (t_len, it_len, res_len) = warm(&longer, &x, dp, &mut ws);
        println!(
            "{name}:   warm sample {t_mc:.0} us, {it_mc} iterations, residual {res_mc:.2e}; \
             warm length {t_len:.0} us, {it_len} iterations, residual {res_len:.2e}"
        );
    }
}
