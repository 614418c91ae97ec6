//! Kinematic mode (paper section 4): inner nodes of chordae trees solved with
//! leaflets and papillary tips prescribed.

mod common;

use chordplan::Vec2;
use chordplan::case::Case;
use chordplan::mechanics::network::{Mode, Network, Workspace};
use chordplan::mechanics::{Status, convex, kinematic, results};
use common::*;
use proptest::prelude::*;

fn solve(case: &Case) -> (Network, Vec<Vec2>, chordplan::mechanics::SolveReport) {
    let net = Network::build(case, Mode::Kinematic);
    let mut ws = Workspace::new(&net);
    let mut x = net.ref_pos.clone();
    let rep = kinematic::solve(&net, &mut x, false, &mut ws);
    (net, x, rep)
}

/// A symmetric three-ended chorda with a closed-form answer: ends at
/// (-3, 0) and (3, 0), tip at (0, -20), linear springs c = 2 (trunk) and 1
/// (branches), branch rest 4 mm. With the inner node at (0, -4) each branch
/// is 5 mm long (F = 1 N, vertical share 0.8) and the trunk must carry
/// 1.6 N: 16 mm long, so its rest length is 16 - 1.6/2 = 15.2 mm.
#[test]
fn symmetric_three_ended_chorda() {
    let text = r#"
format = 1
name = "sym"
[leaflet.AL]
points_mm = [[-3.0, 0.0], [3.0, 0.0]]
links = 1
[leaflet.PL]
points_mm = [[15.0, 5.0], [10.0, 5.0]]
links = 1
[papillary]
PM = [0.0, -20.0]
[[chorda]]
name = "Y"
kind = "basal"
inner_mm = { b = [0.7, -9.0] }
segments = [["PM", "b"], ["b", "AL:0"], ["b", "AL:1"]]
cross_section_mm2 = 1.0
law = "linear"
stiffness_n_per_mm = [2.0, 1.0, 1.0]
rest_mm = [15.2, 4.0, 4.0]
"#;
    let case = case_from(text);
    let (net, x, rep) = solve(&case);
    assert_eq!(rep.status, Status::Converged, "{rep:?}");
    assert!(rep.residual_n < 1e-10);
    let b = x[net.node("Y/b").unwrap() as usize];
    assert!((b - Vec2::new(0.0, -4.0)).norm() < 1e-10, "b = {b:?}");
    let f = results::static_forces(&net, &x);
    assert!((f[0] - 1.6).abs() < 1e-10 && (f[1] - 1.0).abs() < 1e-10 && (f[2] - 1.0).abs() < 1e-10, "{f:?}");
}

/// With zero rest lengths the linear springs are taut everywhere and the
/// equilibrium is the linear system of (4.7): the guess is the answer.
#[test]
fn linear_guess_is_exact_for_zero_rest_lengths() {
    let text = format!(
        "{VALVE}{}",
        r#"
[[chorda]]
name = "T"
kind = "basal"
inner_mm = { a = [-5.0, -15.0], b = [-2.0, -10.0] }
segments = [["PMA", "a"], ["a", "b"], ["b", "AL:3"], ["b", "AL:5"], ["a", "AL:2"]]
cross_section_mm2 = 1.0
law = "linear"
stiffness_n_per_mm = [3.0, 1.0, 0.5, 2.0, 1.5]
"#
    );
    let case = case_from(&text);
    let mut net = Network::build(&case, Mode::Kinematic);
    for s in &mut net.segments {
        s.rest = 0.0;
    }
    let mut x = net.ref_pos.clone();
    kinematic::linear_guess(&net, &mut x);
    let mut ws = Workspace::new(&net);
    let r = net.assemble(&x, 0.0, false, &mut ws);
    assert!(r < 1e-12, "residual of the linear guess {r}");
}

/// A branch whose rest length exceeds its span is slack and carries exactly
/// zero; the others balance alone.
#[test]
fn slack_branch_carries_exactly_zero() {
    let text = format!(
        "{VALVE}{}",
        r#"
[[chorda]]
name = "Y"
kind = "basal"
inner_mm = { b = [-4.0, -12.0] }
segments = [["PMA", "b"], ["b", "AL:3"], ["b", "AL:6"]]
cross_section_mm2 = 1.0
law = "linear"
stiffness_n_per_mm = 1.5
rest_mm = [10.0, 7.0, 40.0]
"#
    );
    let case = case_from(&text);
    let (net, x, rep) = solve(&case);
    assert_eq!(rep.status, Status::Converged, "{rep:?}");
    let f = results::static_forces(&net, &x);
    assert_eq!(f[2], 0.0);
    // Trunk and the taut branch are collinear through b and equal.
    assert!(f[0] > 0.1 && (f[0] - f[1]).abs() < 1e-9, "{f:?}");
}

/// A slack trunk leaves the inner node with no stiffness at all (Newton's
/// Jacobian is singular there): every force is zero and the solve says so.
#[test]
fn all_slack_chorda_is_zero_and_converged() {
    let text = format!(
        "{VALVE}{}",
        r#"
[[chorda]]
name = "Y"
kind = "basal"
inner_mm = { b = [-4.0, -12.0] }
segments = [["PMA", "b"], ["b", "AL:3"], ["b", "AL:6"]]
cross_section_mm2 = 1.0
law = "linear"
stiffness_n_per_mm = 1.5
rest_mm = [30.0, 30.0, 30.0]
"#
    );
    let case = case_from(&text);
    let (net, x, rep) = solve(&case);
    assert_eq!(rep.status, Status::Converged, "{rep:?}");
    assert!(results::static_forces(&net, &x).iter().all(|f| *f == 0.0));
}

/// Single chordae at known stretches give the Table 1 forces (integral of
/// the instantaneous tangent E_p + E_1 + E_2) and the Table 2 critical forces.
#[test]
fn single_chorda_at_known_stretch_matches_table1() {
    for (dl, expected) in
        [(0.5, 0.755), (1.0, 1.51), (2.0, 1.51 + 0.5 * (1.51 + 2.56)), (7.0, 31.1 - 0.5 * 7.58 + 7.58 * 1.5)]
    {
        let text = format!(
            r#"{VALVE}
[[chorda]]
name = "M"
kind = "marginal"
segments = [["PMA", "AL:10"]]
cross_section_mm2 = 0.4
tissue = "disease"
"#
        );
        let case0 = case_from(&text);
        let l = (case0.leaflet(chordplan::case::Side::AL).nodes[10] - case0.papillary[0].pos).norm();
        let text = text.replace("tissue = \"disease\"", &format!("tissue = \"disease\"\nrest_mm = [{}]", l - dl));
        let case = case_from(&text);
        let (net, x, rep) = solve(&case);
        assert_eq!(rep.status, Status::Converged);
        let f = results::static_forces(&net, &x)[0];
        let exact = chordplan::tissue::table1::integrate(&chordplan::tissue::table1::INSTANTANEOUS, dl).0;
        if dl <= 2.0 {
            assert!((exact - expected).abs() < 1e-12);
        }
        assert!((f - exact).abs() < 1e-9, "dl {dl}: {f} vs {exact}");
        assert!((case.chordae[0].critical_n - 18.0 * 0.039 * 0.4).abs() < 1e-12);
    }
}

/// Builds a random chordae tree as a case: `parents[k]` is the parent of
/// inner node k (None: the papillary tip), `leaves[k]` the leaflet nodes it
/// holds, `rest_scale` the rest length as a fraction of the reference length.
fn random_tree_case(
    pos: &[(f64, f64)],
    parents: &[Option<usize>],
    leaves: &[Vec<usize>],
    c: &[f64],
    rest_scale: &[f64],
) -> String {
    let mut inner = Vec::new();
    let mut segs = Vec::new();
    for (k, p) in pos.iter().enumerate() {
        inner.push(format!("n{k} = [{}, {}]", p.0, p.1));
        match parents[k] {
            None => segs.push(("PMA".to_string(), format!("n{k}"))),
            Some(q) => segs.push((format!("n{q}"), format!("n{k}"))),
        }
        for l in &leaves[k] {
            segs.push((format!("n{k}"), format!("AL:{l}")));
        }
    }
    let n = segs.len();
    let seg_s: Vec<String> = segs.iter().map(|(a, b)| format!("[\"{a}\", \"{b}\"]")).collect();
    let cs: Vec<String> = (0..n).map(|k| format!("{}", c[k % c.len()])).collect();
    let case = format!(
        "{VALVE}\n[[chorda]]\nname = \"T\"\nkind = \"basal\"\ninner_mm = {{ {} }}\nsegments = [{}]\ncross_section_mm2 = 1.0\nlaw = \"linear\"\nstiffness_n_per_mm = [{}]\n",
        inner.join(", "),
        seg_s.join(", "),
        cs.join(", ")
    );
    let base = case_from(&case);
    let rest: Vec<String> = base.chordae[0]
        .segments
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let l = (base.point_pos(0, s.from) - base.point_pos(0, s.to)).norm();
            format!("{}", l * rest_scale[k % rest_scale.len()])
        })
        .collect();
    format!("{case}rest_mm = [{}]\n", rest.join(", "))
}

fn tree_strategy() -> impl Strategy<Value = String> {
    (1usize..5)
        .prop_flat_map(|m| {
            (
                proptest::collection::vec((-12.0..6.0f64, -22.0..-6.0f64), m),
                proptest::collection::vec(0usize..100, m),
                proptest::collection::vec(proptest::collection::vec(1usize..11, 1..3), m),
                proptest::collection::vec(0.3..4.0f64, 1..8),
                proptest::collection::vec(0.6..1.05f64, 1..8),
            )
        })
        .prop_map(|(pos, par, leaves, c, rs)| {
            let parents: Vec<Option<usize>> =
                (0..pos.len()).map(|k| if k == 0 || par[k] % 3 == 0 { None } else { Some(par[k] % k) }).collect();
            // Disjoint leaflet ends per inner node (a shared end would close
            // a cycle through the leaflet node); one or two each.
            let leaves: Vec<Vec<usize>> = leaves
                .iter()
                .enumerate()
                .map(|(k, v)| if v.len() > 1 { vec![1 + 2 * k, 2 + 2 * k] } else { vec![1 + 2 * k] })
                .collect();
            random_tree_case(&pos, &parents, &leaves, &c, &rs)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(20261213), .. ProptestConfig::default() })]

    /// Newton and the second-order-cone program agree on random trees.
    #[test]
    fn newton_agrees_with_clarabel(text in tree_strategy()) {
        let case = case_from(&text);
        let (net, x, rep) = solve(&case);
        prop_assume!(rep.status == Status::Converged && rep.method == "newton");
        let fx = results::static_forces(&net, &x);
        // clarabel alone: its interior-point answer (relative gap 1e-10).
        let mut y = net.ref_pos.clone();
        let c = convex::solve(&net, &mut y, true).expect("convex form applies");
        prop_assert!(matches!(c.status, clarabel::solver::SolverStatus::Solved | clarabel::solver::SolverStatus::AlmostSolved), "{:?}", c.status);
        let fy = results::static_forces(&net, &y);
        for (a, b) in fx.iter().zip(&fy) {
            prop_assert!((a - b).abs() < 1e-5, "raw clarabel forces {:?} vs newton {:?}", fy, fx);
        }
        // clarabel's point polished (its slack set and basin): 1e-8.
        let mut z = net.ref_pos.clone();
        let mut ws = Workspace::new(&net);
        let pol = kinematic::convex_then_polish(&net, &mut z, &mut ws).expect("convex form applies");
        prop_assert_eq!(&pol.status, &Status::Converged);
        let fz = results::static_forces(&net, &z);
        for (a, b) in fx.iter().zip(&fz) {
            prop_assert!((a - b).abs() < 1e-8, "forces {:?} vs {:?}", fx, fz);
        }
        // With every segment taut the inner nodes are unique too.
        if fx.iter().all(|f| *f > 1e-3) {
            for &g in &net.free_nodes {
                let g = g as usize;
                prop_assert!((x[g] - z[g]).norm() < 1e-6, "node {}: {:?} vs {:?}", net.names[g], x[g], z[g]);
            }
        }
    }
}
