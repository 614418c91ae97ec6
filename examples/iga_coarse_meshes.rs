//! Whether a mesh coarser than cubic rods on 20/16 elements still puts the
//! chordal forces of the reference valves within 1 % of the peak force
//! (docs/iga.md, "Coarser meshes do not make 1 %"): the max force error
//! over the peak force against the quartic 160/128 reference of the
//! convergence study, for problems/intact.toml and regurgitation-pl.toml.
//!
//! `cargo run --release --example iga_coarse_meshes`

use chordplan::case::{self, IgaMesh};
use chordplan::mechanics::discretisation::{answer, with_iga};
use std::path::Path;

fn main() {
    let meshes = [
        (3, [12, 10]),
        (3, [15, 12]),
        (3, [16, 13]),
        (3, [18, 14]),
        (3, [20, 16]),
        (4, [12, 10]),
        (4, [15, 12]),
        (4, [16, 13]),
        (5, [10, 8]),
        (5, [15, 12]),
    ];
    for name in ["intact.toml", "regurgitation-pl.toml"] {
        let c = case::load(&Path::new("problems").join(name)).unwrap_or_else(|e| panic!("{e}"));
        let r = answer(&with_iga(&c, IgaMesh { degree: 4, elements: [160, 128] })).expect("reference solve");
        let peak = r.chorda_forces.iter().fold(0.0f64, |m, v| m.max(*v));
        for (p, e) in meshes {
            match answer(&with_iga(&c, IgaMesh { degree: p, elements: e })) {
                Ok(a) => {
                    let err =
                        a.chorda_forces.iter().zip(&r.chorda_forces).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
                    println!("{name}: p = {p}, {}/{} elements: {:.2} %", e[0], e[1], 100.0 * err / peak);
                }
                Err(err) => println!("{name}: p = {p}, {}/{} elements: {err}", e[0], e[1]),
            }
        }
    }
}
