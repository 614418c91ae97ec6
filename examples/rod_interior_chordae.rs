//! The rod study of docs/iga.md, "The leaflets against a continuum reference": chordal forces of the isogeometric
//! leaflets (degrees 2-4, 5 to 80 elements per leaflet) against the
//! independent continuum reference of the documented rod
//! ([`chordplan::iga::elastica::leaflet`]: the rod's ODE by shooting, RK4
//! on 20 000 steps per leaflet), on four contact-free valves with chordae
//! at the free edges and at interior stations.
//!
//! `cargo run --release --example rod_interior_chordae [-- --off-knots]`
//!
//! The cases have 5 links, so on 5, 10, 20, 40 and 80 elements every
//! station `AL:k` is a knot; `--off-knots` uses 6, 12, 24, 48 and 96
//! elements instead, where no interior station is.

use chordplan::Real;
use chordplan::case::Side;
use chordplan::iga::elastica::leaflet::{
    StationRule, StudyCase, ValveReference, max_relative_difference, solve_case, stations_equal_arc,
};
use chordplan::mechanics::{Mode, Simulator};
use std::time::Instant;

/// RK4 steps per leaflet of the reference (and twice that for the check).
const STEPS: usize = 20_000;
/// The stations of the reference: today's `AL:k` at the fraction k/links of
/// the fitted curve's arc length (swap for `stations_at_points`).
const STATIONS: StationRule = stations_equal_arc;
const DEGREES: [usize; 3] = [2, 3, 4];
/// Elements per leaflet: the stations on knots.
const ELEMENTS: [usize; 5] = [5, 10, 20, 40, 80];
/// Elements per leaflet with no interior station on a knot.
const ELEMENTS_OFF_KNOTS: [usize; 5] = [6, 12, 24, 48, 96];

/// The chordal forces of `sc` with isogeometric leaflets of degree `p` on
/// `e` elements each, solved from rest through the public simulator.
fn iga_forces(sc: StudyCase, p: usize, e: usize) -> Result<Vec<Real>, String> {
    let case = sc.case(Some((p, e)))?;
    let mut sim = Simulator::build(&case, Mode::Mechanical);
    let rep = sim.solve_from_rest();
    if !rep.status.is_converged() {
        return Err(format!("{} ({})", rep.status.as_str(), rep.status.detail()));
    }
    let f = sim.segment_forces();
    Ok(sim.network().chordae.iter().take(case.chordae.len()).map(|c| c.force(&f)).collect())
}

/// The reference's own checks: the rest shape without load (the stations
/// against the crate's own equal-arc resampling of the fitted curve) and
/// the change of the forces when the RK4 step is halved.
fn self_check(sc: StudyCase, r: &ValveReference) -> Result<Real, String> {
    let case = sc.case(None)?;
    let fine = r.resolve(2 * STEPS)?;
    let halving = max_relative_difference(&r.chorda_forces, &fine.chorda_forces);
    let mut rest_dev: Real = 0.0;
    let mut rest_res: Real = 0.0;
    for (rod, side) in r.rods.iter().zip(Side::BOTH) {
        let shot = rod.shoot(0.0, 0.0, chordplan::Vec2::zeros(), STEPS);
        let nodes =
            chordplan::geometry::leaflet::stations_on_fit(&case.leaflet(side).points_mm, rod.stations.len() - 1);
        rest_dev = shot.stations.iter().zip(&nodes).fold(rest_dev, |m, (a, b)| m.max((a - b).norm()));
        rest_res = rest_res.max(shot.edge_force.norm()).max(shot.edge_moment.abs());
    }
    println!(
        "reference: RK4 {STEPS} steps per leaflet, Newton residual {:.1e} (of |q| L); halving the step changes the \
         forces by {halving:.1e} (relative); no load: residual {rest_res:.1e}, stations {rest_dev:.1e} mm from the \
         fitted curve's; Newton iterations {} + {} in {} + {} load steps; leaflets at least {:.2} mm apart (contact \
         gap 1 mm)",
        r.solutions[0].residual.max(r.solutions[1].residual),
        r.solutions[0].newton_iterations,
        r.solutions[1].newton_iterations,
        r.solutions[0].load_steps,
        r.solutions[1].load_steps,
        r.min_leaflet_distance,
    );
    Ok(halving)
}

fn study(sc: StudyCase, elements: &[usize]) -> Result<(), String> {
    println!("\n### {}: {}\n", sc.name(), sc.description());
    let case = sc.case(None)?;
    let t = Instant::now();
    let r = solve_case(&case, STATIONS, STEPS)?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    assert!(r.min_leaflet_distance > 5.0, "the leaflets come within {:.2} mm: contact", r.min_leaflet_distance);
    let halving = self_check(sc, &r)?;
    assert!(halving < 1e-10, "step halving changes the reference by {halving:e}");
    println!("(reference solve {ms:.0} ms)\n");
    println!("| chorda | station | reference force N | angle to the leaflet ° | F·t/EA (jump of ε) |");
    println!("|---|---|---|---|---|");
    for (rod, sol) in r.rods.iter().zip(&r.solutions) {
        for (c, &f) in rod.chordae.iter().zip(&sol.shot.chorda_forces) {
            let (x, t) = (sol.shot.stations[c.station], sol.shot.tangents[c.station]);
            let d = (c.tip - x).normalize();
            println!(
                "| {} | {}:{} | {:.10} | {:.1} | {:.2e} |",
                case.chordae[c.chorda].name,
                rod.side.as_str(),
                c.station,
                f,
                d.dot(&t).clamp(-1.0, 1.0).acos().to_degrees(),
                f * d.dot(&t) / rod.ea
            );
        }
    }
    println!("\n| p | elements | max force error / own force | chorda | rate |");
    println!("|---|---|---|---|---|");
    for p in DEGREES {
        let mut prev: Option<Real> = None;
        for &e in elements {
            match iga_forces(sc, p, e) {
                Ok(f) => {
                    let (worst, which) = f
                        .iter()
                        .zip(&r.chorda_forces)
                        .enumerate()
                        .map(|(i, (a, b))| ((a - b).abs() / b.abs(), i))
                        .fold((0.0, 0), |m, v| if v.0 > m.0 { v } else { m });
                    let rate = prev.map_or("-".to_string(), |q| format!("{:.2}", (q / worst).log2()));
                    println!("| {p} | {e} | {worst:.3e} | {} | {rate} |", case.chordae[which].name);
                    prev = Some(worst);
                }
                Err(err) => {
                    println!("| {p} | {e} | {err} | | |");
                    prev = None;
                }
            }
        }
    }
    Ok(())
}

fn main() {
    let t = Instant::now();
    let off = std::env::args().any(|a| a == "--off-knots");
    let elements = if off { ELEMENTS_OFF_KNOTS } else { ELEMENTS };
    println!(
        "Elements per leaflet {elements:?}: {}.",
        if off { "no interior station on a knot" } else { "every station on a knot" }
    );
    for sc in StudyCase::ALL {
        if let Err(e) = study(sc, &elements) {
            panic!("{}: {e}", sc.name());
        }
    }
    println!("\n({:.1} s)", t.elapsed().as_secs_f64());
}
