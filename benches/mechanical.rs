//! The mechanical solve (issue 9 targets on this 2-core machine): from rest
//! to peak pressure on the intact reference valve (<= 60 us), a warm
//! re-solve after changing one neochord length by 0.5 mm (<= 10 us), a
//! Monte Carlo sample (a warm re-solve from the nominal equilibrium after
//! changing laws, rest lengths and papillary tips in place), the
//! sensitivities of one equilibrium, the solve from rest resumed from the
//! base path, and the per-layout time of a valve that is flail before
//! repair next to the reference valve's.

use chordplan::case;
use chordplan::mechanics::mechanical::{self, BasePath, WarmBase};
use chordplan::mechanics::network::{Mode, Network, Workspace};
use chordplan::mechanics::sensitivity::{self, RestLength};
use chordplan::tissue::Suture;
use chordplan::{MMHG_TO_N_PER_MM2, Real, Vec2};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

fn load(name: &str) -> case::Case {
    case::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(name)).unwrap()
}

/// One layout as a length search would treat it: warm re-solves over
/// `lengths` from `start`, then the reported numbers at the last length
/// (the solve from rest, resumed from the base path).
fn layout(base: &Network, path: &BasePath, start: &[Vec2], attach: &str, lengths: &[Real], dp: Real) -> (usize, Real) {
    let suture = Suture::default();
    let mut net = base.clone();
    let ci = net.add_neochord("N1".into(), net.node("PMP").unwrap(), net.node(attach).unwrap(), 20.0, 1.0, 30.0);
    let seg = net.chordae[ci].segments.start;
    let mut ws = Workspace::new(&net);
    let mut x = start.to_vec();
    let mut fails = 0;
    for &l in lengths {
        net.set_neochord_length(seg, l, suture.stiffness(l));
        let r = mechanical::resolve_warm(&net, &mut x, dp, &mut ws);
        if !r.status.is_converged() {
            fails += 1;
            x.copy_from_slice(start);
        }
    }
    let mut y = net.ref_pos.clone();
    let r = mechanical::solve_from_base(&net, path, &mut y, dp, &mut ws);
    (fails, r.residual_n)
}

fn bench(c: &mut Criterion) {
    // Solve from rest of the reference valve: the converged rods (the mesh
    // `mechanics::accuracy::resolve` chooses) and the 10/8 link chain.
    let loaded = load("intact.toml");
    let dp = loaded.pressure.peak_mmhg * MMHG_TO_N_PER_MM2;
    for (model, case) in [
        ("converged", {
            let mut c = loaded.clone();
            c.leaflet_model = case::LeafletModel::Converged(case::AccuracyTarget::default());
            chordplan::mechanics::accuracy::resolve(&c).unwrap()
        }),
        ("links", chordplan::mechanics::discretisation::with_links(&loaded, 1)),
    ] {
        let net = Network::build(&case, Mode::Mechanical);
        let mut ws = Workspace::new(&net);
        let mut x: Vec<Vec2> = net.ref_pos.clone();
        let rep = mechanical::solve_from_rest(&net, &mut x, dp, &mut ws);
        assert!(rep.status.is_converged(), "{rep:?}");
        let name = if model == "links" {
            "mechanical_peak_from_rest_intact".to_string()
        } else {
            format!("mechanical_peak_from_rest_intact_{model}")
        };
        c.bench_function(&name, |b| {
            b.iter(|| {
                x.copy_from_slice(&net.ref_pos);
                let r = mechanical::solve_from_rest(black_box(&net), &mut x, dp, &mut ws);
                black_box(r.residual_n)
            })
        });
    }

    // Warm re-solve: the four-neochordae repair, one neochord 0.5 mm longer.
    let case = load("neochordae-four.toml");
    let mut net = Network::build(&case, Mode::Mechanical);
    let dp = case.pressure.peak_mmhg * MMHG_TO_N_PER_MM2;
    let mut ws = Workspace::new(&net);
    let mut base = net.ref_pos.clone();
    let rep = mechanical::solve_from_rest(&net, &mut base, dp, &mut ws);
    assert!(rep.status.is_converged(), "{rep:?}");
    let seg = net.chordae.iter().find(|ch| ch.kind == chordplan::case::ChordaKind::Neochord).unwrap().segments.start;
    let l0 = net.segments[seg].rest;
    let suture = Suture::default();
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
    net.set_neochord_length(seg, l0, suture.stiffness(l0));

    // A Monte Carlo sample: every native chorda's law scaled by a factor in
    // 0.7-1.3 (a stand-in for a Table 1 percentile), every neochord's sewn
    // length off by up to
    // 1.5 mm, each papillary tip moved by up to 1.5 mm; warm from the
    // nominal equilibrium. The samples cycle through 16 fixed draws.
    let nominal = net.clone();
    let draws: Vec<Vec<Real>> =
        (0..16).map(|k| (0..64).map(|j| ((k * 64 + j) as Real * 0.618_034).fract() * 2.0 - 1.0).collect()).collect();
    let mut sample = 0;
    let mut y = base.clone();
    c.bench_function("mechanical_monte_carlo_sample_warm", |b| {
        b.iter(|| {
            let d = &draws[sample % draws.len()];
            sample += 1;
            net.clone_from(&nominal);
            y.copy_from_slice(&base);
            let mut j = 0;
            for (ci, ch) in nominal.chordae.iter().enumerate() {
                for k in ch.segments.clone() {
                    if ch.kind == chordplan::case::ChordaKind::Neochord {
                        let l = nominal.segments[k].rest + 1.5 * d[j];
                        net.set_neochord_length(k, l, suture.stiffness(l));
                    } else {
                        net.set_scale(k, 1.0 + 0.3 * d[j]);
                    }
                    j += 1;
                }
                let _ = ci;
            }
            for (i, &g) in nominal.papillary_nodes.iter().enumerate() {
                let p = nominal.ref_pos[g as usize] + Vec2::new(1.5 * d[40 + 2 * i], 1.5 * d[41 + 2 * i]);
                net.move_prescribed(&mut y, g, p, false);
            }
            let r = mechanical::resolve_warm(black_box(&net), &mut y, dp, &mut ws);
            black_box(r.residual_n)
        })
    });
    net.clone_from(&nominal);

    // Sensitivities of the four-neochordae equilibrium to the four sewn
    // lengths: one factorisation, four solves.
    let params: Vec<RestLength> = net
        .chordae
        .iter()
        .filter(|ch| ch.kind == chordplan::case::ChordaKind::Neochord)
        .map(|ch| RestLength::Suture { segment: ch.segments.start })
        .collect();
    c.bench_function("mechanical_sensitivities_four_neochordae", |b| {
        b.iter(|| {
            let s = sensitivity::rest_lengths(black_box(&net), &base, dp, &params, &mut ws).unwrap();
            black_box(s[0].dforce[0])
        })
    });

    // The reported numbers of a layout on the flail-margin valve: a
    // neochord PMP -> PL:8 3 mm longer than its span at rest, from rest and
    // resumed from the base path (the same numbers, bit for bit).
    let case = load("regurgitation-pl.toml");
    let reg = Network::build(&case, Mode::Mechanical);
    let dp = case.pressure.peak_mmhg * MMHG_TO_N_PER_MM2;
    let mut ws = Workspace::new(&reg);
    let path = BasePath::record(&reg, dp, &mut ws);
    let mut net = reg.clone();
    let (pmp, pl8) = (net.node("PMP").unwrap(), net.node("PL:8").unwrap());
    let l = (net.ref_pos[pl8 as usize] - net.ref_pos[pmp as usize]).norm() + 3.0;
    net.add_neochord("N1".into(), pmp, pl8, l, suture.stiffness(l), 30.0);
    let mut ws = Workspace::new(&net);
    let mut x = net.ref_pos.clone();
    let mut g = c.benchmark_group("mechanical_reported_layout");
    g.bench_function("from_rest", |b| {
        b.iter(|| {
            x.copy_from_slice(&net.ref_pos);
            black_box(mechanical::solve_from_rest(&net, &mut x, dp, &mut ws).residual_n)
        })
    });
    g.bench_function("from_base", |b| {
        b.iter(|| black_box(mechanical::solve_from_base(&net, &path, &mut x, dp, &mut ws).residual_n))
    });
    g.finish();

    // Per layout: 10 warm re-solves over the span -4 .. +1 mm and the
    // reported numbers, on the intact valve (PMP -> PL:7) and on the valve
    // that is flail before repair (regurgitation-pl with its basal chorda
    // ruptured too: nothing holds PL; PMP -> PL:8), warm from WarmBase.
    let mut g = c.benchmark_group("mechanical_per_layout");
    g.sample_size(20);
    let flail_text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/regurgitation-pl.toml"))
            .unwrap()
            .replace("name = \"P-basal\"\n", "name = \"P-basal\"\nstate = \"ruptured\"\n");
    let flail = case::parse(&flail_text, Path::new("flail-start.toml")).unwrap();
    for (name, cs, attach) in [("reference_intact", load("intact.toml"), "PL:7"), ("flail_start", flail, "PL:8")] {
        let base = Network::build(&cs, Mode::Mechanical);
        let dp = cs.pressure.peak_mmhg * MMHG_TO_N_PER_MM2;
        let mut ws = Workspace::new(&base);
        let wb = WarmBase::of(&base, dp, &mut ws);
        let path = BasePath::record(&base, dp, &mut ws);
        let span = (base.ref_pos[base.node(attach).unwrap() as usize]
            - base.ref_pos[base.node("PMP").unwrap() as usize])
            .norm();
        let lengths: Vec<Real> = (0..10).map(|k| span - 4.0 + 5.0 * k as Real / 9.0).collect();
        let (fails, _) = layout(&base, &path, &wb.x, attach, &lengths, dp);
        assert_eq!(fails, 0, "{name}");
        g.bench_function(name, |b| b.iter(|| black_box(layout(&base, &path, &wb.x, attach, &lengths, dp))));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
