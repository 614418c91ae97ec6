//! Isogeometric kernels: the trivariate stiffness (thesis eqs. 13-16) per
//! quadrature point and per element, set beside the thesis's Matlab timing
//! (3.57 s per quadrature point for its hemispherical test shell, 1.65 s
//! for its simulated aortic valve), the Kirchhoff rod's assembly and
//! solve, and the peak solve of the reference valve (problems/intact.toml)
//! with isogeometric leaflets beside the link chain's (issue 13: at a mesh
//! fine enough for 1 % forces, target at most 5x the link chain).

use chordplan::Vec2;
use chordplan::iga::elasticity::{Elastic, Material};
use chordplan::iga::rod::solve::{DofMap, End, RodNewtonSettings, RodWorkspace, end_constraints, solve};
use chordplan::iga::rod::{PointForce, Rod, RodAssembly, RodLoads, RodSection};
use chordplan::iga::shapes;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn stiffness(c: &mut Criterion) {
    let mat = Material { young: 2.0, poisson: 0.3 };
    // The thesis's valve leaflet: 2 elements, p = (2, 1, 1), 12 functions
    // and 3 × 2 × 2 Gauss points per element.
    let leaflet = shapes::thesis_leaflet(6.5, 7.5, 10.0, 0.428).unwrap();
    // A fully quadratic volume: 27 functions, 27 Gauss points per element.
    let quad = shapes::quarter_annulus(1.0, 2.0, 0.5).unwrap().elevate(1, 1).unwrap().elevate(2, 1).unwrap();
    for (name, vol) in [("thesis_leaflet_p211", &leaflet), ("annulus_p222", &quad)] {
        let el = Elastic::new(vol, mat);
        let nl = vol.n_local();
        let mut ws = el.workspace();
        let mut ke = vec![0.0; 9 * nl * nl];
        let mut idx = vec![0; nl];
        c.bench_function(&format!("iga_stiffness_point_{name}"), |b| {
            b.iter(|| {
                el.point_stiffness(black_box([0.3, 0.6, 0.4]), 0.1, &mut ws, &mut ke);
                black_box(ke[0])
            })
        });
        c.bench_function(&format!("iga_stiffness_element_{name}"), |b| {
            b.iter(|| {
                el.element_stiffness(black_box(0), &mut ws, &mut ke, &mut idx);
                black_box(ke[0])
            })
        });
        c.bench_function(&format!("iga_stiffness_global_{name}"), |b| b.iter(|| black_box(el.stiffness())));
    }
}

fn rod(c: &mut Criterion) {
    let sec = RodSection::leaflet(2.0, 0.5, 1.0);
    let rod = Rod::straight(Vec2::zeros(), Vec2::x(), 10.0, 3, 32, sec).unwrap();
    let x: Vec<Vec2> = rod.reference().iter().enumerate().map(|(i, p)| p + Vec2::new(0.0, 0.01 * i as f64)).collect();
    let loads = RodLoads { follower: 1e-4, points: vec![PointForce { u: 1.0, force: Vec2::new(0.0, -1e-3) }] };
    let mut asm = RodAssembly::new(&rod);
    c.bench_function("iga_rod_assemble_jacobian_p3_32el", |b| {
        b.iter(|| black_box(rod.assemble(black_box(&x), &loads, true, &mut asm)))
    });
    let rod = Rod::straight(Vec2::zeros(), Vec2::x(), 10.0, 3, 16, sec).unwrap();
    let dofs = DofMap::new(&end_constraints(&rod, End::Clamped, End::Free));
    let mut ws = RodWorkspace::new(&rod, &dofs);
    let tip =
        RodLoads { follower: 0.0, points: vec![PointForce { u: 1.0, force: Vec2::new(0.0, -5.0 * sec.ei / 100.0) }] };
    let mut q = rod.reference().to_vec();
    c.bench_function("iga_rod_cantilever_from_rest_p3_16el", |b| {
        b.iter(|| {
            q.copy_from_slice(rod.reference());
            let r = solve(&rod, &dofs, &tip, &mut q, &RodNewtonSettings::default(), &mut ws);
            assert!(matches!(r.status, chordplan::iga::rod::solve::RodStatus::Converged));
            black_box(r.iterations)
        })
    });
}

/// The peak solve from rest of the reference valve: the link chain of the
/// case (10/8 links, 9 % force error), the link chain refined to 40/32
/// (under 1 % of the peak force), and cubic isogeometric leaflets on
/// 20/16 (under 1 % of the peak force) and 40/32 elements (every chorda
/// carrying 5 % of the peak within 1 %), docs/iga.md.
fn valve(c: &mut Criterion) {
    use chordplan::case::{self, IgaMesh};
    use chordplan::mechanics::discretisation::{with_iga, with_links};
    use chordplan::mechanics::mechanical;
    use chordplan::mechanics::network::{Mode, Network, Workspace};
    let case = case::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/intact.toml")).unwrap();
    let dp = case.pressure.peak_mmhg * chordplan::MMHG_TO_N_PER_MM2;
    let mut g = c.benchmark_group("valve_peak_from_rest_intact");
    let variants = [
        ("links_10_8", case.clone()),
        ("links_40_32", with_links(&case, 4)),
        ("iga_p3_20_16", with_iga(&case, IgaMesh { degree: 3, elements: [20, 16] })),
        ("iga_p3_40_32", with_iga(&case, IgaMesh { degree: 3, elements: [40, 32] })),
    ];
    for (name, cv) in variants {
        let net = Network::build(&cv, Mode::Mechanical);
        let mut ws = Workspace::new(&net);
        let mut x = net.ref_pos.clone();
        let rep = mechanical::solve_from_rest(&net, &mut x, dp, &mut ws);
        assert!(rep.status.is_converged(), "{name}: {rep:?}");
        g.bench_function(name, |b| {
            b.iter(|| {
                x.copy_from_slice(&net.ref_pos);
                let r = mechanical::solve_from_rest(black_box(&net), &mut x, dp, &mut ws);
                black_box(r.residual_n)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, stiffness, rod, valve);
criterion_main!(benches);
