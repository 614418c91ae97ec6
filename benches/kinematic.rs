//! One kinematic solve (paper section 4) of the intact reference valve: ten
//! chordae, two of them branched, with the leaflets lifted as at peak
//! systole so that every chorda is stretched. Target: <= 20 us per solve.

use chordplan::Vec2;
use chordplan::case;
use chordplan::mechanics::kinematic;
use chordplan::mechanics::network::{Mode, Network, Workspace};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let case = case::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/intact.toml")).unwrap();
    // Leaflet positions from the mechanical solve at peak pressure: the
    // kinematic mode's input is exactly such prescribed positions.
    let mech = chordplan::mechanics::simulate::static_solve(&case, Mode::Mechanical);
    assert!(mech.report.status.is_converged());
    let net = Network::build(&case, Mode::Kinematic);
    let mut x0: Vec<Vec2> = net.ref_pos.clone();
    for side in 0..2 {
        for &g in &net.leaflet_nodes[side] {
            x0[g as usize] = mech.x[g as usize];
        }
    }
    let mut ws = Workspace::new(&net);
    let mut x = x0.clone();
    let rep = kinematic::solve(&net, &mut x, false, &mut ws);
    assert!(rep.status.is_converged(), "{rep:?}");
    let forces = chordplan::mechanics::results::static_forces(&net, &x);
    assert!(forces.iter().filter(|f| **f > 0.0).count() >= 8, "{forces:?}");
    c.bench_function("kinematic_solve_intact_10_chordae", |b| {
        b.iter(|| {
            x.copy_from_slice(&x0);
            let r = kinematic::solve(black_box(&net), &mut x, false, &mut ws);
            black_box(r.residual_n)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
