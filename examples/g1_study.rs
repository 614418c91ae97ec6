//! The isogeometric leaflets' convergence on the shipped valves with contact
//! (docs/iga.md): each valve at degrees 2-4 and 1, 2, 4, 8 elements per
//! link against quartic rods on 16 elements per link; per mesh the largest
//! chordal force error over the peak force, coaptation and prolapse errors,
//! Newton iterations and the solve time.
//!
//! `cargo run --release --example g1_study [CASE...]`

use chordplan::case::{self, IgaMesh};
use chordplan::mechanics::discretisation::{answer, with_iga};
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let mut files: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    if files.is_empty() {
        files = ["intact.toml", "regurgitation-pl.toml", "broken-marginal-pl.toml"]
            .iter()
            .map(|n| PathBuf::from("problems").join(n))
            .collect();
    }
    for f in files {
        let c = case::load(&f).unwrap_or_else(|e| panic!("{e}"));
        let links = [c.leaflets[0].links, c.leaflets[1].links];
        let r = answer(&with_iga(&c, IgaMesh { degree: 4, elements: [16 * links[0], 16 * links[1]] }));
        let Ok(r) = r else {
            println!("{}: reference failed: {:?}", f.display(), r.err());
            continue;
        };
        let peak = r.chorda_forces.iter().fold(0.0f64, |m, v| m.max(*v));
        println!(
            "{}: reference p=4 x16: peak {:.6} coapt {:.4} prolapse {:.4}",
            f.display(),
            peak,
            r.coaptation_mm,
            r.prolapse_mm
        );
        for p in [2, 3, 4] {
            for m in [1, 2, 4, 8] {
                let mesh = IgaMesh { degree: p, elements: [m * links[0], m * links[1]] };
                let t = Instant::now();
                match answer(&with_iga(&c, mesh)) {
                    Ok(a) => {
                        let dt = t.elapsed().as_secs_f64() * 1e3;
                        let err = a
                            .chorda_forces
                            .iter()
                            .zip(&r.chorda_forces)
                            .fold(0.0f64, |mx, (x, y)| mx.max((x - y).abs()));
                        println!(
                            "  p={p} x{m}: force err/peak {:.2e}  coapt {:+.4}  prol {:+.4}  {:.2} ms",
                            err / peak,
                            a.coaptation_mm - r.coaptation_mm,
                            a.prolapse_mm - r.prolapse_mm,
                            dt
                        );
                    }
                    Err(e) => println!("  p={p} x{m}: {e}"),
                }
            }
        }
    }
}
