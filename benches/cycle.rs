//! One cardiac cycle of the intact reference valve in the mechanical mode at
//! dt = 1 ms (910 steps of Newton with the viscoelastic Table 1 law).
//! Target: <= 100 ms.

use chordplan::case;
use chordplan::mechanics::cycle::{self, CycleSettings};
use chordplan::mechanics::network::Mode;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let case = case::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/intact.toml")).unwrap();
    let settings = CycleSettings { dt_s: 1e-3, every: 1000 };
    let r = cycle::run(&case, Mode::Mechanical, &settings).unwrap();
    assert!(r.report.status.is_converged());
    let mut g = c.benchmark_group("cycle");
    g.sample_size(20);
    g.bench_function("mechanical_cycle_intact_dt_1ms", |b| {
        b.iter(|| {
            let r = cycle::run(black_box(&case), Mode::Mechanical, &settings).unwrap();
            black_box(r.energy.dissipated_mj)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
