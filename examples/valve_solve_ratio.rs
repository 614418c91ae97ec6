//! The ratio of the bench `valve_peak_from_rest_intact` (benches/iga.rs),
//! measured so that a shared machine does not blur it: the peak solve from
//! rest of problems/intact.toml with the case's 10/8 links and with cubic
//! isogeometric rods on 20/16 and 40/32 elements, timed in interleaved
//! batches (the three alternate, 40 rounds), the fastest batch of each
//! kept. Other processes only ever slow a batch down, so the minima are the
//! machine's own times and their ratio the one the issue asks for
//! (docs/iga.md, "The valve's peak solve").
//!
//! `cargo run --release --example valve_solve_ratio`

use chordplan::case::{self, IgaMesh};
use chordplan::mechanics::discretisation::with_iga;
use chordplan::mechanics::mechanical;
use chordplan::mechanics::network::{Mode, Network, Workspace};
use std::time::Instant;

fn main() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/intact.toml");
    let case = case::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let dp = case.pressure.peak_mmhg * chordplan::MMHG_TO_N_PER_MM2;
    let variants = [
        ("links 10/8", case.clone(), 400),
        ("iga p=3, 20/16", with_iga(&case, IgaMesh { degree: 3, elements: [20, 16] }), 40),
        ("iga p=3, 40/32", with_iga(&case, IgaMesh { degree: 3, elements: [40, 32] }), 40),
    ];
    let nets: Vec<Network> = variants.iter().map(|(_, c, _)| Network::build(c, Mode::Mechanical)).collect();
    let mut wss: Vec<Workspace> = nets.iter().map(Workspace::new).collect();
    let mut best = [f64::INFINITY; 3];
    for _ in 0..40 {
        for (k, net) in nets.iter().enumerate() {
            let reps = variants[k].2;
            let mut x = net.ref_pos.clone();
            let t = Instant::now();
            for _ in 0..reps {
                x.copy_from_slice(&net.ref_pos);
                let r = mechanical::solve_from_rest(net, &mut x, dp, &mut wss[k]);
                assert!(r.status.is_converged(), "{}: {r:?}", variants[k].0);
            }
            best[k] = best[k].min(t.elapsed().as_secs_f64() * 1e6 / reps as f64);
        }
    }
    for (k, (name, _, _)) in variants.iter().enumerate() {
        println!("{name}: {:.1} µs, {:.2}x the link chain", best[k], best[k] / best[0]);
    }
}
