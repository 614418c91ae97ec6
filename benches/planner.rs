//! The planner's throughput (criterion, the 2-core machine), each bench on
//! the converged rods (`converged`: `leaflet.model = "converged"` resolved by
//! `mechanics::accuracy::resolve`) and on the paper's 10/8 link chain
//! (`links`) in the same run. Targets (issue 24, on the converged rods):
//! - `compare`: at least 5,000 layouts per second on the reference valve;
//! - Monte Carlo: at least 20,000 warm-started samples per second on the
//!   reference valve;
//! - `plan` on the regurgitation problem with up to 2 neochordae and the
//!   default 1000 samples: at most 2x the link chain's time and under 4 s.

use chordplan::case::{self, Side};
use chordplan::montecarlo;
use chordplan::planner::compare::{NamedLayout, compare};
use chordplan::planner::{Layout, NeoSpec, PlanSettings, plan};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

/// The case as the CLI solves it (converged), and on the link chain.
fn both(path: &Path) -> [(&'static str, case::Case); 2] {
    let c = case::load(path).unwrap();
    let links = chordplan::mechanics::discretisation::with_links(&c, 1);
    let mut conv = c.clone();
    conv.leaflet_model = case::LeafletModel::Converged(case::AccuracyTarget::default());
    let conv = chordplan::mechanics::accuracy::resolve(&conv).unwrap();
    [("converged", conv), ("links", links)]
}

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems");
    // compare: 400 layouts of one or two neochordae on the intact valve.
    let intact_both = both(&root.join("intact.toml"));
    let mut layouts = Vec::new();
    let nodes = [(Side::AL, 8), (Side::AL, 9), (Side::AL, 10), (Side::PL, 6), (Side::PL, 7), (Side::PL, 8)];
    for i in 0..400 {
        let (s, k) = nodes[i % nodes.len()];
        let mut neos = vec![NeoSpec { anchor: (i / 6) % 2, attach: (s, k), length_mm: 14.0 + (i % 37) as f64 * 0.2 }];
        if i % 2 == 1 {
            let (s2, k2) = nodes[(i + 3) % nodes.len()];
            neos.push(NeoSpec { anchor: 1 - (i / 6) % 2, attach: (s2, k2), length_mm: 16.0 + (i % 23) as f64 * 0.25 });
        }
        layouts.push(NamedLayout { name: format!("L{i}"), layout: Layout { neos, cuts: Vec::new() } });
    }
    let mut g = c.benchmark_group("compare");
    g.sample_size(10);
    g.throughput(Throughput::Elements(layouts.len() as u64));
    for (model, intact) in &intact_both {
        g.bench_function(format!("reference_valve_400_layouts_{model}"), |b| {
            b.iter(|| black_box(compare(intact, &layouts, false, false).unwrap().0.len()))
        });
    }
    g.finish();

    // Monte Carlo: warm-started samples of the reference valve.
    let mut g = c.benchmark_group("montecarlo");
    g.sample_size(10);
    g.throughput(Throughput::Elements(2000));
    for (model, intact) in &intact_both {
        let mut mc = intact.clone();
        mc.uncertainty.samples = 2000;
        g.bench_function(format!("reference_valve_2000_samples_{model}"), |b| {
            b.iter(|| black_box(montecarlo::valve_risk(&mc, false).unwrap().p_success))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    for (model, reg) in both(&root.join("regurgitation-pl.toml")) {
        g.bench_function(format!("regurgitation_up_to_2_neochordae_1000_samples_{model}"), |b| {
            b.iter(|| black_box(plan(&reg, &PlanSettings::default()).unwrap().plans.len()))
        });
        let mut nominal = reg.clone();
        nominal.uncertainty.samples = 0;
        g.bench_function(format!("regurgitation_up_to_2_neochordae_nominal_{model}"), |b| {
            b.iter(|| black_box(plan(&nominal, &PlanSettings::default()).unwrap().plans.len()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
