//! The independent continuum reference of the isogeometric leaflets
//! (`chordplan::iga::elastica::leaflet`, docs/iga.md, "The leaflets against a continuum reference"): its own
//! consistency (halving the RK4 step, the rest shape without load) and its
//! agreement with chordplan's cubic rods where both converge fast (chordae
//! only at the free edges), and the cubic rate with oblique interior
//! chordae (the full tables: `cargo run --release --example
//! rod_interior_chordae`).

use chordplan::Vec2;
use chordplan::case::Side;
use chordplan::geometry::leaflet::stations_on_fit;
use chordplan::iga::elastica::leaflet::{
    LeafletRod, StudyCase, max_relative_difference, solve_case, stations_at_points, stations_equal_arc,
};
use chordplan::mechanics::{Mode, Simulator};

const STEPS: usize = 20_000;

#[test]
fn halving_the_rk4_step_changes_the_chordal_forces_by_less_than_1e_10() {
    for sc in [StudyCase::FreeEdge, StudyCase::SeveralInterior] {
        let case = sc.case(None).unwrap();
        let r = solve_case(&case, stations_equal_arc, STEPS).unwrap();
        let fine = r.resolve(2 * STEPS).unwrap();
        let d = max_relative_difference(&r.chorda_forces, &fine.chorda_forces);
        assert!(d < 1e-10, "{}: halving the step changes the forces by {d:e}", sc.name());
        for s in r.solutions.iter().chain(&fine.solutions) {
            assert!(s.residual < 1e-11, "{}: Newton residual {:e}", sc.name(), s.residual);
        }
        assert!(
            r.chorda_forces.iter().all(|&f| f > 0.05),
            "{}: a chorda is (nearly) slack: {:?}",
            sc.name(),
            r.chorda_forces
        );
    }
}

#[test]
fn without_load_the_reference_is_the_rest_shape() {
    // The curved leaflet: the rest curvature matters.
    let mut case = StudyCase::NormalOnCurved.case(None).unwrap();
    for side in Side::BOTH {
        let rod = LeafletRod::from_case(&case, side, stations_equal_arc).unwrap();
        let shot = rod.shoot(0.0, 0.0, Vec2::zeros(), STEPS);
        assert!(shot.edge_force.norm() < 1e-10 && shot.edge_moment.abs() < 1e-10, "{shot:?}");
        let nodes = stations_on_fit(&case.leaflet(side).points_mm, case.leaflet(side).links);
        for (k, (a, b)) in shot.stations.iter().zip(&nodes).enumerate() {
            assert!((a - b).norm() < 1e-9, "{} station {k}: {a:?} against the fit's {b:?}", side.as_str());
            let c = rod.curve.point_at_arc(rod.stations[k]);
            assert!((a - c).norm() < 1e-10, "{} station {k}: {a:?} against {c:?}", side.as_str());
        }
        // Every recorded point of the unloaded curve lies on the fitted one.
        let n = shot.curve.len();
        for (i, p) in shot.curve.iter().enumerate() {
            let guess = rod.curve.parameter_at(rod.curve.length() * i as f64 / (n - 1) as f64);
            let on = rod.curve.point(rod.curve.closest_parameter(*p, guess));
            assert!((on - p).norm() < 1e-10, "{p:?} is {:e} mm off the fitted curve", (on - p).norm());
        }
        // With exactly links + 1 points the alternative stations are the
        // points (here 4 points and 5 links: today's stations).
        assert_eq!(stations_at_points(case.leaflet(side), &rod.curve), rod.stations);
    }
    // The whole solve at zero pressure: the rest state, no force.
    case.pressure.peak_mmhg = 0.0;
    let r = solve_case(&case, stations_equal_arc, STEPS).unwrap();
    assert!(r.chorda_forces.iter().all(|f| f.abs() < 1e-9), "{:?}", r.chorda_forces);
    for s in &r.solutions {
        assert!(s.shot.hinge_rotation.abs() < 1e-12 && s.shot.hinge_force.norm() < 1e-9, "{:?}", s.shot);
    }
}

#[test]
fn cubic_rods_on_80_elements_agree_with_the_reference_with_free_edge_chordae() {
    let sc = StudyCase::FreeEdge;
    let r = solve_case(&sc.case(None).unwrap(), stations_equal_arc, STEPS).unwrap();
    // No contact in the reference: the leaflets must stay far apart.
    assert!(r.min_leaflet_distance > 5.0, "leaflets {:.2} mm apart", r.min_leaflet_distance);
    let case = sc.case(Some((3, 80))).unwrap();
    let forces = rod_forces(&case);
    let d = max_relative_difference(&forces, &r.chorda_forces);
    assert!(d < 1e-6, "cubic, 80 elements: {forces:?} against the reference {:?} ({d:e})", r.chorda_forces);
}

#[test]
fn a_chorda_stretched_at_rest_is_followed_from_the_stress_free_state() {
    // The free-edge valve with each chorda 3 % shorter than at rest: the
    // reference's continuation moves the rest lengths too; the cubic rods
    // on 80 elements agree as before.
    let shorten = |mut c: chordplan::case::Case| {
        for ch in c.chordae.iter_mut() {
            ch.segments[0].rest_mm *= 0.97;
        }
        c
    };
    let sc = StudyCase::FreeEdge;
    let r = solve_case(&shorten(sc.case(None).unwrap()), stations_equal_arc, STEPS).unwrap();
    let case = shorten(sc.case(Some((3, 80))).unwrap());
    let forces = rod_forces(&case);
    let d = max_relative_difference(&forces, &r.chorda_forces);
    assert!(d < 1e-6, "cubic, 80 elements: {forces:?} against the reference {:?} ({d:e})", r.chorda_forces);
}

/// The chordal forces of `case` solved from rest through the simulator.
fn rod_forces(case: &chordplan::case::Case) -> Vec<f64> {
    let mut sim = Simulator::build(case, Mode::Mechanical);
    let rep = sim.solve_from_rest();
    assert!(rep.status.is_converged(), "{}: {rep:?}", case.name);
    let f = sim.segment_forces();
    sim.network().chordae.iter().take(case.chordae.len()).map(|c| c.force(&f)).collect()
}

/// Chordal forces of `sc` on cubic rods of `e` elements per leaflet.
fn cubic_forces(sc: StudyCase, e: usize) -> Vec<f64> {
    rod_forces(&sc.case(Some((3, e))).unwrap())
}

#[test]
fn cubic_rods_converge_at_rate_3_or_better_with_oblique_interior_chordae() {
    // Issue 24's target: with chordae at interior stations pulling
    // obliquely (the stretch jumps there), cubic rods converge at rate >= 3
    // and are within 2e-4 of each chorda's own force at 20 elements (the C0
    // knot at every station with the tangent held continuous, docs/iga.md).
    for sc in [StudyCase::InteriorOblique, StudyCase::SeveralInterior] {
        let r = solve_case(&sc.case(None).unwrap(), stations_equal_arc, STEPS).unwrap();
        assert!(r.min_leaflet_distance > 5.0, "leaflets {:.2} mm apart", r.min_leaflet_distance);
        let errs: Vec<f64> =
            [10, 20, 40].iter().map(|&e| max_relative_difference(&cubic_forces(sc, e), &r.chorda_forces)).collect();
        assert!(errs[1] <= 2e-4, "{}: error at 20 elements {:e}", sc.name(), errs[1]);
        for w in errs.windows(2) {
            let rate = (w[0] / w[1]).log2();
            assert!(rate >= 3.0, "{}: rate {rate:.2} ({errs:?})", sc.name());
        }
    }
}
