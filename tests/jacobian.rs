//! The analytic Jacobian of the network residual against central
//! differences, in both modes: chordae (Table 1 and linear), leaflet links,
//! bending, follower pressure and contact.

mod common;

use chordplan::Vec2;
use chordplan::case;
use chordplan::mechanics::kernels;
use chordplan::mechanics::network::{Mode, Network, Workspace};
use proptest::prelude::*;

/// Largest |J - J_fd| relative to the largest |J| entry.
fn jacobian_error(net: &Network, x: &[Vec2], dp: f64) -> (f64, f64) {
    let mut ws = Workspace::new(net);
    net.assemble(x, dp, true, &mut ws);
    let jac = ws.jac.clone();
    let n = net.n_unknowns();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    let scale = jac.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut xp = x.to_vec();
    for (k, &g) in net.free_nodes.iter().enumerate() {
        for c in 0..2 {
            let g = g as usize;
            xp[g][c] = x[g][c] + h;
            net.assemble(&xp, dp, false, &mut ws);
            let rp = ws.r.clone();
            xp[g][c] = x[g][c] - h;
            net.assemble(&xp, dp, false, &mut ws);
            let rm = ws.r.clone();
            xp[g][c] = x[g][c];
            for i in 0..n {
                let fd = (rp[i] - rm[i]) / (2.0 * h);
                worst = worst.max((fd - jac[(i, 2 * k + c)]).abs());
            }
        }
    }
    (worst, scale)
}

fn intact() -> case::Case {
    case::load(&common::problems().join("intact.toml")).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, rng_seed: proptest::test_runner::RngSeed::Fixed(20261213), .. ProptestConfig::default() })]

    /// Mechanical mode, random displacements of every free node and a random
    /// pressure: links, bending, chordae and the follower load.
    #[test]
    fn mechanical_jacobian_matches_central_differences(
        d in proptest::collection::vec((-0.4..0.4f64, -0.4..0.4f64), 40),
        dp_mmhg in 0.0..150.0f64,
    ) {
        let c = intact();
        let net = Network::build(&c, Mode::Mechanical);
        let mut x = net.ref_pos.clone();
        for (k, &g) in net.free_nodes.iter().enumerate() {
            x[g as usize] += Vec2::new(d[k % d.len()].0, d[k % d.len()].1);
        }
        let (err, scale) = jacobian_error(&net, &x, dp_mmhg * chordplan::MMHG_TO_N_PER_MM2);
        prop_assert!(err < 1e-6 * scale.max(1.0), "err {err} scale {scale}");
    }

    /// Contact in the coaptation zone: the posterior free edge pushed into
    /// the anterior one, so that node-link pairs are inside the gap.
    #[test]
    fn contact_jacobian_matches_central_differences(
        push in 0.05..0.6f64,
        d in proptest::collection::vec((-0.15..0.15f64, -0.15..0.15f64), 40),
    ) {
        let c = intact();
        let net = Network::build(&c, Mode::Mechanical);
        let mut x = net.ref_pos.clone();
        for (k, &g) in net.free_nodes.iter().enumerate() {
            x[g as usize] += Vec2::new(d[k % d.len()].0, d[k % d.len()].1);
        }
        for k in 5..=8 {
            let g = net.node(&format!("PL:{k}")).unwrap() as usize;
            x[g].x -= push;
        }
        let cn = net.contact.as_ref().unwrap();
        let mut active = 0;
        for &p in &cn.chains[1][1..] {
            for w in cn.chains[0].windows(2) {
                if kernels::contact(x[p as usize], x[w[0] as usize], x[w[1] as usize], cn.gap, cn.kc, false).is_some() {
                    active += 1;
                }
            }
        }
        prop_assume!(active > 0);
        let (err, scale) = jacobian_error(&net, &x, 110.0 * chordplan::MMHG_TO_N_PER_MM2);
        prop_assert!(err < 1e-6 * scale.max(1.0), "err {err} scale {scale} ({active} contacts)");
    }

    /// One contact pair in isolation, any geometry inside the gap.
    #[test]
    fn contact_kernel_derivatives(
        p in (-1.0..3.0f64, -0.9..0.9f64),
        b in (1.5..3.0f64, -0.5..0.5f64),
    ) {
        let (pp, a, bb) = (Vec2::new(p.0, p.1), Vec2::new(0.0, 0.0), Vec2::new(b.0, b.1));
        let (gap, kc) = (1.0, 50.0);
        let Some((_, k)) = kernels::contact(pp, a, bb, gap, kc, true) else { return Ok(()) };
        let h = 1e-7;
        let pts = [pp, a, bb];
        for m in 0..3 {
            for c in 0..2 {
                let mut plus = pts;
                let mut minus = pts;
                plus[m][c] += h;
                minus[m][c] -= h;
                let (Some((fp, _)), Some((fm, _))) = (
                    kernels::contact(plus[0], plus[1], plus[2], gap, kc, false),
                    kernels::contact(minus[0], minus[1], minus[2], gap, kc, false),
                ) else { continue };
                for n in 0..3 {
                    let fd = (fp[n] - fm[n]) / (2.0 * h);
                    let an = Vec2::new(k[n][m][(0, c)], k[n][m][(1, c)]);
                    prop_assert!((fd - an).norm() < 1e-4 * kc, "n {n} m {m} c {c}: fd {fd:?} analytic {an:?}");
                }
            }
        }
    }

    /// Kinematic mode on the intact valve with the leaflets displaced so
    /// that the branched chordae are stretched (Table 1 law).
    #[test]
    fn kinematic_jacobian_matches_central_differences(
        d in proptest::collection::vec((-1.0..1.0f64, -1.0..1.0f64), 4),
    ) {
        let c = intact();
        let net = Network::build(&c, Mode::Kinematic);
        let mut x = net.ref_pos.clone();
        for (k, &g) in net.free_nodes.iter().enumerate() {
            x[g as usize] += Vec2::new(d[k % d.len()].0, d[k % d.len()].1 - 0.8);
        }
        let (err, scale) = jacobian_error(&net, &x, 0.0);
        prop_assert!(err < 1e-6 * scale.max(1.0), "err {err} scale {scale}");
    }
}
