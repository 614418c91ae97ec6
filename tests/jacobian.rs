//! The analytic Jacobian of the network residual against central
//! differences, in both modes: chordae (Table 1 and linear), leaflet links,
//! bending, follower pressure and contact.

mod common;

use chordplan::Vec2;
use chordplan::case;
use chordplan::mechanics::kernels;
use chordplan::mechanics::leaflets::LinkChain;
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

/// The reference valve on the link chain (these are the chain's kernels;
/// the rods' are checked in tests/iga_leaflet.rs).
fn intact() -> case::Case {
    let text = std::fs::read_to_string(common::problems().join("intact.toml")).unwrap();
    common::case_from(&common::links_text(&text))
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
        let cn = net.leaflets.as_any().downcast_ref::<LinkChain>().unwrap().contact.as_ref().unwrap();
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

/// The active set of an equilibrium: which segments are taut and which
/// node-link pairs are in contact (finite differences across a change of
/// it measure a kink, not a derivative).
fn active_set(net: &Network, x: &[Vec2]) -> Vec<bool> {
    let mut v: Vec<bool> =
        net.segments.iter().map(|s| s.active && (x[s.b as usize] - x[s.a as usize]).norm() >= s.rest).collect();
    let c = net.leaflets.as_any().downcast_ref::<LinkChain>().unwrap().contact.as_ref().unwrap();
    for side in 0..2 {
        for &p in &c.chains[side][1..] {
            for w in c.chains[1 - side].windows(2) {
                v.push(
                    kernels::contact(x[p as usize], x[w[0] as usize], x[w[1] as usize], c.gap, c.kc, false).is_some(),
                );
            }
        }
    }
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, rng_seed: proptest::test_runner::RngSeed::Fixed(20261214), .. ProptestConfig::default() })]

    /// Implicit-function sensitivities of the equilibrium to a neochord's
    /// rest length (its stiffness E S / l0 moving with it) and to a native
    /// segment's rest length, against central differences of re-solved
    /// equilibria: positions, every segment force, prolapse and the
    /// continuous coaptation length.
    #[test]
    fn rest_length_sensitivities_match_central_differences(
        attach in 0usize..6,
        anchor in 0usize..2,
        length in 9.0..24.0f64,
        native in 0usize..3,
    ) {
        use chordplan::mechanics::mechanical;
        use chordplan::mechanics::sensitivity::{self, RestLength};
        // On the link chain: `active_set` reads the chain's contact.
        let text = std::fs::read_to_string(common::problems().join("regurgitation-pl.toml")).unwrap();
        let c = common::case_from(&common::links_text(&text));
        let mut net = Network::build(&c, Mode::Mechanical);
        let suture = chordplan::tissue::Suture::default();
        let attach_name = ["PL:8", "PL:7", "PL:6", "PL:5", "AL:10", "AL:9"][attach];
        let (a, b) = (net.papillary_nodes[anchor], net.node(attach_name).unwrap());
        let ci = net.add_neochord("N1".into(), a, b, length, suture.stiffness(length), suture.limit_n);
        let neo = net.chordae[ci].segments.start;
        // A native segment: the strut, a basal branch, the A-marg-1 chorda.
        let nat_chorda = ["A-strut", "A-basal", "A-marg-1"][native];
        let nat = net.chordae.iter().find(|ch| ch.name == nat_chorda).unwrap().segments.start + if native == 1 { 1 } else { 0 };
        let dp = c.pressure.peak_mmhg * chordplan::MMHG_TO_N_PER_MM2;
        let mut ws = Workspace::new(&net);
        let mut x = net.ref_pos.clone();
        let rep = mechanical::solve_from_rest(&net, &mut x, dp, &mut ws);
        prop_assume!(rep.status.is_converged());
        let params = [RestLength::Suture { segment: neo }, RestLength::Law { segment: nat }];
        let sens = sensitivity::rest_lengths(&net, &x, dp, &params, &mut ws).unwrap();
        let h = 1e-5;
        for (p, s) in params.iter().zip(&sens) {
            let k = p.segment();
            let l0 = net.segments[k].rest;
            let mut solve_at = |l: f64, net: &mut Network| {
                net.segments[k].rest = l;
                if let RestLength::Suture { .. } = p {
                    net.segments[k].law = chordplan::tissue::SegmentLaw::Linear { c: suture.stiffness(l) };
                }
                let mut y = x.clone();
                let r = mechanical::resolve_warm(net, &mut y, dp, &mut ws);
                (r.status.is_converged(), y)
            };
            let (okp, xp) = solve_at(l0 + h, &mut net);
            let (okm, xm) = solve_at(l0 - h, &mut net);
            net.segments[k].rest = l0;
            if let RestLength::Suture { .. } = p {
                net.segments[k].law = chordplan::tissue::SegmentLaw::Linear { c: suture.stiffness(l0) };
            }
            prop_assume!(okp && okm);
            prop_assume!(active_set(&net, &xp) == active_set(&net, &x) && active_set(&net, &xm) == active_set(&net, &x));
            // Same branch on both sides (a jump is not a derivative).
            let jump = xp.iter().zip(&xm).map(|(u, v)| (u - v).norm()).fold(0.0, f64::max);
            prop_assume!(jump < 1e-2);
            let dscale = s.dx.iter().map(|v| v.norm()).fold(1e-3, f64::max);
            for g in 0..x.len() {
                // Leaflet nodes only: an inner node held by one taut segment
                // (its siblings slack) swings on the geometric stiffness F/l
                // alone and its position is barely determined; its forces
                // are checked below.
                if !net.leaflet_nodes.iter().any(|l| l.contains(&(g as u32))) {
                    continue;
                }
                let fd = (xp[g] - xm[g]) / (2.0 * h);
                prop_assert!((fd - s.dx[g]).norm() < 1e-4 * dscale + 1e-6, "{p:?} node {}: fd {fd:?} ifd {:?}", net.names[g], s.dx[g]);
            }
            let mut fp = chordplan::mechanics::results::static_forces(&net, &xp);
            let mut fm = chordplan::mechanics::results::static_forces(&net, &xm);
            // The forces at l0 +/- h with the segment's own law at l0 +/- h.
            for (sign, f, y) in [(1.0, &mut fp, &xp), (-1.0, &mut fm, &xm)] {
                let l = l0 + sign * h;
                let seg = &net.segments[k];
                let e = (y[seg.b as usize] - y[seg.a as usize]).norm() - l;
                f[k] = match p {
                    RestLength::Suture { .. } => if e > 0.0 { suture.stiffness(l) * e } else { 0.0 },
                    RestLength::Law { .. } => seg.law.static_tension(e).0,
                };
            }
            let fscale = s.dforce.iter().map(|v| v.abs()).fold(1e-3, f64::max);
            for j in 0..net.segments.len() {
                let fd = (fp[j] - fm[j]) / (2.0 * h);
                prop_assert!((fd - s.dforce[j]).abs() < 1e-4 * fscale + 1e-7, "{p:?} segment {j}: fd {fd} ifd {}", s.dforce[j]);
            }
            let (_, pp) = chordplan::mechanics::results::closure(&net, &xp);
            let (_, pm) = chordplan::mechanics::results::closure(&net, &xm);
            let fd = (pp - pm) / (2.0 * h);
            prop_assert!((fd - s.dprolapse).abs() < 1e-4 * dscale + 1e-7, "{p:?} prolapse: fd {fd} ifd {}", s.dprolapse);
            let coapt = |y: &[Vec2]| chordplan::mechanics::results::closure(&net, y).0;
            let fd = (coapt(&xp) - coapt(&xm)) / (2.0 * h);
            let chain = sensitivity::directional(coapt, &x, &s.dx, 1e-6);
            prop_assert!((fd - chain).abs() < 1e-3 * dscale + 1e-6, "{p:?} coaptation: fd {fd} chain {chain}");
        }
    }
}
