//! The convergence study of docs/iga.md ("The valve: convergence of the
//! leaflet models"): chordal forces, coaptation and prolapse of
//! problems/intact.toml and problems/regurgitation-pl.toml as the
//! isogeometric mesh is refined (h and p) and as the link count grows,
//! against a fine isogeometric reference; with `--plans`, the planner's best
//! plan of regurgitation-pl (Monte Carlo off, as `plan --samples 0`) for
//! each model, and the link chain's best plan re-solved on the reference.
//!
//! `cargo run --release --example iga_leaflet_convergence [-- --plans]`

use chordplan::case::{self, Case, IgaMesh};
use chordplan::mechanics::discretisation::{Answer, answer, label, with_iga, with_links};
use chordplan::planner::{self, PlanSettings};
use std::path::Path;
use std::time::Instant;

/// The reference: quartic rods on 160/128 elements.
const REFERENCE: IgaMesh = IgaMesh { degree: 4, elements: [160, 128] };

fn errors(a: &Answer, r: &Answer) -> (f64, f64) {
    let peak = r.chorda_forces.iter().fold(0.0f64, |m, v| m.max(*v));
    let abs = a.chorda_forces.iter().zip(&r.chorda_forces).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    // Relative error per chorda, over the chordae carrying 5 % of the peak.
    let rel = a
        .chorda_forces
        .iter()
        .zip(&r.chorda_forces)
        .filter(|(_, y)| **y > 0.05 * peak)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs() / y));
    (abs / peak, rel)
}

fn row(c: &Case, r: &Answer) {
    let t = Instant::now();
    match answer(c) {
        Ok(a) => {
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let (e, rel) = errors(&a, r);
            let peak = a.chorda_forces.iter().fold(0.0f64, |m, v| m.max(*v));
            println!(
                "| {} | {:.2e} | {:.2e} | {:.4} | {:.2} | {:.2} | {:.3} | {:.3} | {:.1} |",
                label(c),
                e,
                rel,
                peak,
                a.coaptation_mm,
                a.coaptation_mm - r.coaptation_mm,
                a.prolapse_mm,
                a.prolapse_mm - r.prolapse_mm,
                ms
            );
        }
        Err(e) => println!("| {} | {e} | | | | | | | |", label(c)),
    }
}

fn study(name: &str) {
    let c = case::load(&Path::new("problems").join(name)).unwrap_or_else(|e| panic!("{e}"));
    let r = answer(&with_iga(&c, REFERENCE)).expect("reference solve");
    println!("\n### {name}\n");
    println!(
        "Reference ({}): peak {:.4} N, coaptation {:.3} mm, prolapse {:.3} mm; forces {:?}\n",
        label(&with_iga(&c, REFERENCE)),
        r.chorda_forces.iter().fold(0.0f64, |m, v| m.max(*v)),
        r.coaptation_mm,
        r.prolapse_mm,
        r.chorda_forces.iter().map(|f| (f * 1e4).round() / 1e4).collect::<Vec<_>>()
    );
    println!(
        "| discretisation | max force error / peak | max rel. error (F > 5 % peak) | peak N | coaptation mm | error | prolapse mm | error | solve ms |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    row(&c, &r);
    for f in [2, 4, 8] {
        row(&with_links(&c, f), &r);
    }
    for p in [2, 3, 4] {
        for k in [1, 2, 4, 8] {
            row(&with_iga(&c, IgaMesh { degree: p, elements: [5 * k, 4 * k] }), &r);
        }
    }
}

fn plans(name: &str) {
    let c = case::load(&Path::new("problems").join(name)).unwrap_or_else(|e| panic!("{e}"));
    let mut c0 = c.clone();
    c0.uncertainty.samples = 0;
    let reference = with_iga(&c0, REFERENCE);
    println!("\n### Best plan of {name} (Monte Carlo off)\n");
    println!(
        "| discretisation | best plan | peak N | coaptation mm | qualifies | solves | s | on the reference: peak N | coaptation mm |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let settings = PlanSettings { threads: None, top: Some(1), cycle: false, progress: false };
    let cases = [
        with_links(&c0, 1),
        with_links(&c0, 2),
        with_iga(&c0, IgaMesh { degree: 3, elements: [10, 8] }),
        with_iga(&c0, IgaMesh { degree: 3, elements: [20, 16] }),
        with_iga(&c0, IgaMesh { degree: 3, elements: [40, 32] }),
    ];
    for pc in &cases {
        let t = Instant::now();
        let res = match planner::plan(pc, &settings) {
            Ok(r) => r,
            Err(e) => {
                println!("| {} | {e} | | | | | | | |", label(pc));
                continue;
            }
        };
        let s = t.elapsed().as_secs_f64();
        let Some(b) = res.plans.first() else {
            println!("| {} | no plan | | | | {} | {s:.1} | | |", label(pc), res.solves);
            continue;
        };
        // The same layout in the case's node names (AL:2k of twice the
        // links is AL:k), and on the reference model.
        let mut layout = b.layout.clone();
        let factor = pc.leaflets[0].links / c0.leaflets[0].links;
        for n in layout.neos.iter_mut() {
            n.attach.1 /= factor;
        }
        let on_ref = answer(&planner::search::apply_layout(&reference, &layout));
        let (rp, rc) = match &on_ref {
            Ok(a) => (
                format!("{:.4}", a.chorda_forces.iter().fold(0.0f64, |m, v| m.max(*v))),
                format!("{:.2}", a.coaptation_mm),
            ),
            Err(e) => (e.clone(), String::new()),
        };
        println!(
            "| {} | {} | {:.4} | {:.2} | {} | {} | {s:.1} | {rp} | {rc} |",
            label(pc),
            layout.describe(&c0),
            b.metrics.summary.peak_force_n,
            b.metrics.summary.coaptation_mm,
            if b.qualifies { "yes" } else { "no" },
            res.solves,
        );
    }
}

fn main() {
    study("intact.toml");
    study("regurgitation-pl.toml");
    if std::env::args().any(|a| a == "--plans") {
        plans("regurgitation-pl.toml");
    }
}
