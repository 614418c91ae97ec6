//! The isogeometric Kirchhoff rod: analytic Jacobian against central
//! differences (proptest), objectivity, point-force distribution, arc
//! length, and the large-deflection cantilever against the independent
//! shooting solution of the elastica, with the h- and p-convergence rates.

use chordplan::Vec2;
use chordplan::iga::arclength::ArcLength;
use chordplan::iga::elastica::{Cantilever, shoot_cantilever, tip_load_elastica};
use chordplan::iga::rod::solve::{
    Constraint, DofMap, End, RodNewtonSettings, RodStatus, RodWorkspace, end_constraints, solve,
};
use chordplan::iga::rod::{PointForce, Rod, RodAssembly, RodLoads, RodOptions, RodSection};
use chordplan::iga::{Curve, KnotVector, Nurbs};
use proptest::prelude::*;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

fn seeded(cases: u32) -> ProptestConfig {
    ProptestConfig { cases, rng_seed: proptest::test_runner::RngSeed::Fixed(20261215), ..ProptestConfig::default() }
}

/// The leaflet-like strip of the convergence study: L = 10 mm, t = 0.5 mm,
/// w = 1 mm, E = 2 MPa (EA = 1 N, EI = 1/48 N mm²).
const L: f64 = 10.0;
fn section() -> RodSection {
    RodSection::leaflet(2.0, 0.5, 1.0)
}

/// A curved rational reference: a quarter circle of radius 4 refined to
/// degree `p` and `ne` elements.
fn arc_rod(p: usize, ne: usize) -> Rod {
    let k = KnotVector::new(2, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).unwrap();
    let c: Curve<2> = Nurbs::new(
        [k],
        vec![Vec2::new(4.0, 0.0), Vec2::new(4.0, 4.0), Vec2::new(0.0, 4.0)],
        vec![1.0, FRAC_1_SQRT_2, 1.0],
    )
    .unwrap();
    let c = c.elevate(0, p - 2).unwrap().refine_uniform(0, ne).unwrap();
    Rod::new(c, section(), RodOptions::default()).unwrap()
}

fn jacobian_error(rod: &Rod, x: &[Vec2], loads: &RodLoads) -> (f64, f64) {
    let mut ws = RodAssembly::new(rod);
    rod.assemble(x, loads, true, &mut ws);
    let jac = ws.jac.clone();
    let n = 2 * rod.n_ctrl();
    let h = 1e-6;
    let mut xp = x.to_vec();
    let mut worst: f64 = 0.0;
    for c in 0..n {
        let (i, d) = (c / 2, c % 2);
        xp[i][d] = x[i][d] + h;
        rod.assemble(&xp, loads, false, &mut ws);
        let rp = ws.r.clone();
        xp[i][d] = x[i][d] - h;
        rod.assemble(&xp, loads, false, &mut ws);
        let rm = ws.r.clone();
        xp[i][d] = x[i][d];
        for r in 0..n {
            worst = worst.max(((rp[r] - rm[r]) / (2.0 * h) - jac[(r, c)]).abs());
        }
    }
    (worst, jac.amax())
}

proptest! {
    #![proptest_config(seeded(40))]

    /// Stretching, bending, the follower load and its load stiffness, on a
    /// curved rational reference moved to a random configuration, at every
    /// degree a rod can have (each has its own monomorphised kernel).
    #[test]
    fn rod_jacobian_matches_central_differences(
        p in 2usize..=10,
        ne in 1usize..=4,
        d in proptest::collection::vec((-0.6..0.6f64, -0.6..0.6f64), 12),
        follower in -0.05..0.05f64,
        u in 0.0..1.0f64,
    ) {
        let rod = arc_rod(p, ne);
        let x: Vec<Vec2> = rod.reference().iter().enumerate().map(|(i, c)| c + Vec2::new(d[i % 12].0, d[i % 12].1)).collect();
        let loads = RodLoads { follower, points: vec![PointForce { u, force: Vec2::new(0.01, -0.02) }] };
        let (err, scale) = jacobian_error(&rod, &x, &loads);
        prop_assert!(err < 2e-6 * scale.max(1e-3), "err {} scale {}", err, scale);
    }

    /// A rigid motion of the reference carries no strain: zero residual and
    /// zero energy (the strain measures are objective).
    #[test]
    fn rigid_motions_are_stress_free(angle in -3.0..3.0f64, tx in -5.0..5.0f64, ty in -5.0..5.0f64, p in 2usize..=10) {
        let rod = arc_rod(p, 3);
        let (s, c) = angle.sin_cos();
        let x: Vec<Vec2> = rod.reference().iter().map(|q| Vec2::new(c * q.x - s * q.y + tx, s * q.x + c * q.y + ty)).collect();
        let mut ws = RodAssembly::new(&rod);
        let r = rod.assemble(&x, &RodLoads::default(), false, &mut ws);
        prop_assert!(r < 1e-13, "residual {}", r);
        prop_assert!(rod.strain_energy(&x) < 1e-26);
    }
}

#[test]
fn point_forces_keep_their_resultant_and_moment() {
    let rod = arc_rod(3, 5);
    let mut ws = RodAssembly::new(&rod);
    let f = Vec2::new(0.3, -1.2);
    for &u in &[0.0, 0.137, 0.4, 0.6, 1.0] {
        let loads = RodLoads { follower: 0.0, points: vec![PointForce { u, force: f }] };
        rod.assemble(rod.reference(), &loads, false, &mut ws);
        let mut sum = Vec2::zeros();
        let mut moment = 0.0;
        for (i, q) in rod.reference().iter().enumerate() {
            let fi = Vec2::new(ws.r[2 * i], ws.r[2 * i + 1]);
            sum += fi;
            moment += q.x * fi.y - q.y * fi.x;
        }
        let x = rod.position(rod.reference(), u);
        assert!((sum - f).norm() < 1e-14);
        // Virtual work is exact for rigid rotations because Σ R_i q_i = x(u).
        assert!((moment - (x.x * f.y - x.y * f.x)).abs() < 1e-13);
    }
}

#[test]
fn follower_load_resultant_on_an_arc() {
    // A quarter circle of radius 4 under q along the counter-clockwise
    // normal of the tangent: the normal points inward; the resultant is
    // q ∫ n ds = q (-4, -4) · ... exactly -q r (1, 1).
    let rod = arc_rod(4, 4);
    let mut ws = RodAssembly::new(&rod);
    let q = 0.7;
    rod.assemble(rod.reference(), &RodLoads { follower: q, points: vec![] }, false, &mut ws);
    let mut sum = Vec2::zeros();
    for i in 0..rod.n_ctrl() {
        sum += Vec2::new(ws.r[2 * i], ws.r[2 * i + 1]);
    }
    // Stress free, so the residual is the load alone.
    assert!((sum - Vec2::new(-q * 4.0, -q * 4.0)).norm() < 1e-9, "{sum:?}");
}

#[test]
fn arc_length_on_a_rational_arc() {
    let rod = arc_rod(2, 1);
    let a = ArcLength::new(rod.curve(), 4);
    assert!((a.total() - 2.0 * PI).abs() < 1e-12, "{}", a.total());
    let st = a.equal_stations(10);
    for (k, &u) in st.iter().enumerate() {
        let x = rod.position(rod.reference(), u);
        let ang = x.y.atan2(x.x);
        assert!((ang - PI / 2.0 * k as f64 / 10.0).abs() < 1e-12, "station {k}: {ang}");
        assert!((a.s_of_u(u) - 2.0 * PI * k as f64 / 10.0).abs() < 1e-12);
    }
}

/// Solves the clamped cantilever (clamp at the origin along +x) and returns
/// (tip, strain energy).
fn cantilever(p: usize, ne: usize, tip: Vec2, follower: f64) -> (Vec2, f64) {
    let rod = Rod::straight(Vec2::zeros(), Vec2::x(), L, p, ne, section()).unwrap();
    let dofs = DofMap::new(&end_constraints(&rod, End::Clamped, End::Free));
    let mut ws = RodWorkspace::new(&rod, &dofs);
    let mut x = rod.reference().to_vec();
    let loads = RodLoads { follower, points: vec![PointForce { u: 1.0, force: tip }] };
    let rep = solve(&rod, &dofs, &loads, &mut x, &RodNewtonSettings { tol_rel: 1e-12, ..Default::default() }, &mut ws);
    assert_eq!(rep.status, RodStatus::Converged, "p {p} ne {ne}: {rep:?}");
    assert!(rep.residual_n < 1e-9 * (tip.norm() + follower.abs() * L), "{rep:?}");
    (rod.position(&x, 1.0), rod.strain_energy(&x))
}

/// The shooting reference of the cantilever (8000 RK4 steps: ~1e-12 mm).
fn reference(tip: Vec2, follower: f64) -> chordplan::iga::elastica::ElasticaSolution {
    let s = section();
    let c = Cantilever { length: L, ea: s.ea, ei: s.ei, kappa0: 0.0, clamp_angle: 0.0, tip_force: tip, follower };
    shoot_cantilever(&c, 0.0, 5, 8000)
}

/// Observed rates log2(e_n / e_2n) over the meshes `ne`, tip and energy,
/// against the reference `r`.
fn rates(
    p: usize,
    ne: &[usize],
    tip: Vec2,
    follower: f64,
    r: &chordplan::iga::elastica::ElasticaSolution,
) -> Vec<(f64, f64)> {
    let r = *r;
    let errs: Vec<(f64, f64)> = ne
        .iter()
        .map(|&n| {
            let (x, u) = cantilever(p, n, tip, follower);
            ((x - r.tip).norm(), (u - r.energy).abs() / r.energy)
        })
        .collect();
    errs.windows(2).map(|w| ((w[0].0 / w[1].0).log2(), (w[0].1 / w[1].1).log2())).collect()
}

#[test]
fn the_shooting_reference_is_converged_and_extensible() {
    let s = section();
    let c = Cantilever {
        length: L,
        ea: s.ea,
        ei: s.ei,
        kappa0: 0.0,
        clamp_angle: 0.0,
        tip_force: Vec2::new(0.0, -5.0 * s.ei / (L * L)),
        follower: 0.0,
    };
    let a = shoot_cantilever(&c, 0.0, 5, 8000);
    let b = shoot_cantilever(&c, 0.0, 5, 16000);
    assert!((a.tip - b.tip).norm() < 1e-11, "RK4 converged: {:?} vs {:?}", a.tip, b.tip);
    // The inextensible closed form is within the stretch P/EA of it.
    let e = tip_load_elastica(5.0);
    let d = (a.tip - Vec2::new(e.x_over_l * L, -e.y_over_l * L)).norm();
    assert!(d > 1e-6 && d < 10.0 * c.tip_force.norm() / s.ea * L, "extensibility shows: {d}");
}

#[test]
fn cantilever_under_an_end_load_converges_at_rate_2p_minus_2() {
    // P L²/EI = 5: the tip turns by about 70°.
    let tip = Vec2::new(0.0, -5.0 * section().ei / (L * L));
    let reference = reference(tip, 0.0);
    for (p, ne) in [(2, vec![16, 32, 64]), (3, vec![16, 32, 64]), (4, vec![8, 16, 32])] {
        let r = rates(p, &ne, tip, 0.0, &reference);
        // At least the optimal 2(p - 1); odd p superconverges before it
        // settles (p = 3 shows 5-6 on these meshes, 4 from 128 elements).
        let want = 2.0 * (p as f64 - 1.0);
        let last = r.last().unwrap();
        assert!(last.0 > want - 0.5 && last.0 < want + 2.0, "p {p}: tip rates {r:?}, want {want}");
        assert!(last.1 > want - 0.5 && last.1 < want + 2.0, "p {p}: energy rates {r:?}, want {want}");
    }
    // And the answer itself: p = 3, 32 elements, within 1e-6 mm.
    let (x, _) = cantilever(3, 32, tip, 0.0);
    assert!((x - reference.tip).norm() < 1e-6, "{x:?} vs {:?}", reference.tip);
}

#[test]
fn cantilever_under_a_follower_load_converges_at_rate_2p_minus_2() {
    // q L³/EI = 3, the load normal to the current curve.
    let q = 3.0 * section().ei / (L * L * L);
    let reference = reference(Vec2::zeros(), q);
    for (p, ne) in [(2, vec![16, 32, 64]), (3, vec![16, 32, 64]), (4, vec![8, 16, 32])] {
        let r = rates(p, &ne, Vec2::zeros(), q, &reference);
        // At least the optimal 2(p - 1); odd p superconverges before it
        // settles (p = 3 shows 5-6 on these meshes, 4 from 128 elements).
        let want = 2.0 * (p as f64 - 1.0);
        let last = r.last().unwrap();
        assert!(last.0 > want - 0.5 && last.0 < want + 2.0, "p {p}: tip rates {r:?}, want {want}");
        assert!(last.1 > want - 0.5 && last.1 < want + 2.0, "p {p}: energy rates {r:?}, want {want}");
    }
}

#[test]
fn p_refinement_at_fixed_mesh_lowers_the_error() {
    let tip = Vec2::new(0.0, -5.0 * section().ei / (L * L));
    let r = reference(tip, 0.0);
    let e: Vec<f64> = (2..=5).map(|p| (cantilever(p, 8, tip, 0.0).0 - r.tip).norm()).collect();
    assert!(e.windows(2).all(|w| w[1] < 0.1 * w[0]), "8 elements, p = 2..5: {e:?}");
}

#[test]
fn a_simply_supported_rod_has_the_beam_deflection_and_free_ends() {
    // Hinged at the start, on a roller (sliding along x) at the end, a
    // small load P at mid-span: δ = P L³ / (48 EI), zero end moments.
    let s = section();
    let rod = Rod::straight(Vec2::zeros(), Vec2::x(), L, 3, 8, s).unwrap();
    let mut cons = end_constraints(&rod, End::Hinged, End::Free);
    cons[rod.n_ctrl() - 1] = Constraint::Slide(Vec2::x());
    let dofs = DofMap::new(&cons);
    let mut ws = RodWorkspace::new(&rod, &dofs);
    let mut x = rod.reference().to_vec();
    let p = 1e-3 * s.ei / (L * L);
    let loads = RodLoads { follower: 0.0, points: vec![PointForce { u: 0.5, force: Vec2::new(0.0, -p) }] };
    let rep = solve(&rod, &dofs, &loads, &mut x, &RodNewtonSettings::default(), &mut ws);
    assert_eq!(rep.status, RodStatus::Converged, "{rep:?}");
    let delta = -rod.position(&x, 0.5).y;
    let want = p * L.powi(3) / (48.0 * s.ei);
    assert!((delta - want).abs() < 1e-6 * want, "{delta} vs {want}");
    // The cubic spline holds the piecewise-cubic beam exactly: zero moment
    // at both ends, P L / 4 at mid-span (curvature × EI).
    for (u, m) in [(0.0, 0.0), (1.0, 0.0), (0.5, p * L / 4.0)] {
        let (_, dk) = rod.strains_at(&x, u);
        assert!((dk * s.ei - m).abs() < 1e-6 * p * L, "u {u}: moment {} vs {m}", dk * s.ei);
    }
}
