//! The mechanical solve of the intact reference valve: from rest to peak
//! pressure (target <= 300 us), and a warm re-solve after changing one
//! neochord length by 0.5 mm (target <= 50 us).

use chordplan::case;
use chordplan::mechanics::mechanical;
use chordplan::mechanics::network::{Mode, Network, Workspace};
use chordplan::{MMHG_TO_N_PER_MM2, Vec2};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems");
    let case = case::load(&root.join("intact.toml")).unwrap();
    let net = Network::build(&case, Mode::Mechanical);
    let dp = case.pressure.peak_mmhg * MMHG_TO_N_PER_MM2;
    let mut ws = Workspace::new(&net);
    let mut x: Vec<Vec2> = net.ref_pos.clone();
    let rep = mechanical::solve_from_rest(&net, &mut x, dp, &mut ws);
    assert!(rep.status.is_converged(), "{rep:?}");
    c.bench_function("mechanical_peak_from_rest_intact", |b| {
        b.iter(|| {
            x.copy_from_slice(&net.ref_pos);
            let r = mechanical::solve_from_rest(black_box(&net), &mut x, dp, &mut ws);
            black_box(r.residual_n)
        })
    });

    // Warm re-solve: the four-neochordae repair, one neochord 0.5 mm longer.
    let case = case::load(&root.join("neochordae-four.toml")).unwrap();
    let mut net = Network::build(&case, Mode::Mechanical);
    let dp = case.pressure.peak_mmhg * MMHG_TO_N_PER_MM2;
    let mut ws = Workspace::new(&net);
    let mut base = net.ref_pos.clone();
    let rep = mechanical::solve_from_rest(&net, &mut base, dp, &mut ws);
    assert!(rep.status.is_converged(), "{rep:?}");
    let seg = net.chordae.iter().find(|ch| ch.kind == chordplan::case::ChordaKind::Neochord).unwrap().segments.start;
    let l0 = net.segments[seg].rest;
    let suture = chordplan::tissue::Suture::default();
    let mut flip = false;
    let mut y = base.clone();
    c.bench_function("mechanical_warm_resolve_neochord_plus_0_5mm", |b| {
        b.iter(|| {
            flip = !flip;
            let l = if flip { l0 + 0.5 } else { l0 };
            net.set_neochord_length(seg, l, suture.stiffness(l));
            y.copy_from_slice(&base);
            let r = mechanical::resolve_warm(black_box(&net), &mut y, dp, &mut ws);
            assert!(r.status.is_converged());
            black_box(r.residual_n)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
