//! Build and solve-from-rest timings of a case on a few leaflet meshes:
//! Newton iterations, the build time and the best of 20 solves.
//!
//! `cargo run --release --example solve_timing CASE [p:elementsAL/elementsPL ...]`

use chordplan::case::{self, IgaMesh};
use chordplan::mechanics::discretisation::with_iga;
use chordplan::mechanics::mechanical;
use chordplan::mechanics::network::{Mode, Network, Workspace};
use std::time::Instant;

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
        let mut ws = Workspace::new(&net);
        let mut x = net.ref_pos.clone();
        let mut best = f64::INFINITY;
        let mut rep = None;
        for _ in 0..20 {
            x.copy_from_slice(&net.ref_pos);
            let t = Instant::now();
            let r = mechanical::solve_from_rest(&net, &mut x, dp, &mut ws);
            best = best.min(t.elapsed().as_secs_f64() * 1e6);
            rep = Some(r);
        }
        let r = rep.unwrap();
        println!(
            "{name}: {} unknowns, build {build:.0} us, solve {best:.0} us, {} iterations, {}, residual {:.2e}",
            x.len() * 2,
            r.iterations,
            r.status.as_str(),
            r.residual_n
        );
    }
}
