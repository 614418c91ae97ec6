//! Repeated network builds of a case on cubic rods (for profiling).
use chordplan::case::{self, IgaMesh};
use chordplan::mechanics::discretisation::with_iga;
use chordplan::mechanics::network::{Mode, Network};
fn main() {
    let c = case::load(std::path::Path::new("problems/intact.toml")).unwrap();
    let cv = with_iga(&c, IgaMesh { degree: 3, elements: [20, 16] });
    let t = std::time::Instant::now();
    for _ in 0..50 {
        std::hint::black_box(Network::build(&cv, Mode::Mechanical));
    }
    println!("{:.0} us a build", t.elapsed().as_secs_f64() * 1e6 / 50.0);
}
