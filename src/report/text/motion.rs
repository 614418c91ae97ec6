//! The outputs of `chordplan motion` as text: the per-node table it prints
//! and the two CSV tables it writes (displacement curves, relative tracks).

use crate::analysis::{ExpFit, MotionAnalysis};
use std::fmt::Write;
use std::path::Path;

/// The readable table of a motion analysis of the frames file `path`: a
/// header line, then per node its largest displacement and its fit
/// y = b exp(a x) (or why there is none).
pub fn motion_text(path: &Path, a: &MotionAnalysis) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{}: {} frames, {} leaflet nodes", path.display(), a.times_s.len(), a.nodes.len());
    let _ = writeln!(
        s,
        "{:<8} {:>10} {:>12} {:>12} {:>8} {:>10}",
        "node", "max d [mm]", "a [1/mm]", "b [mm]", "R2", "rms [mm]"
    );
    for n in &a.nodes {
        let dmax = n.displacement_mm.iter().cloned().fold(0.0, f64::max);
        match &n.fit {
            ExpFit::Fitted { a, b, r2, rms_mm } => {
                let _ =
                    writeln!(s, "{:<8} {:>10.3} {:>12.5} {:>12.5} {:>8.4} {:>10.4}", n.point, dmax, a, b, r2, rms_mm);
            }
            ExpFit::NotFitted { reason } => {
                let _ = writeln!(s, "{:<8} {:>10.3}  no fit: {reason}", n.point, dmax);
            }
        }
    }
    s
}

/// The CSV tables of a motion analysis, one row per frame: the displacement
/// curves (`t_s` and one column per node) and the relative tracks (`t_s`
/// and an x and a y column per node); a value a node lacks is left empty.
/// Returned as (displacement.csv, relative.csv).
pub fn motion_csv(a: &MotionAnalysis) -> (String, String) {
    let mut d = String::from("t_s");
    let mut r = String::from("t_s");
    for n in &a.nodes {
        let _ = write!(d, ",{}", n.point);
        let _ = write!(r, ",{0}_x_mm,{0}_y_mm", n.point);
    }
    d.push('\n');
    r.push('\n');
    for (k, t) in a.times_s.iter().enumerate() {
        let _ = write!(d, "{t}");
        let _ = write!(r, "{t}");
        for n in &a.nodes {
            match n.displacement_mm.get(k) {
                Some(v) => {
                    let _ = write!(d, ",{v}");
                }
                None => d.push(','),
            }
            match n.relative_mm.get(k) {
                Some(v) => {
                    let _ = write!(r, ",{},{}", v.x, v.y);
                }
                None => r.push_str(",,"),
            }
        }
        d.push('\n');
        r.push('\n');
    }
    (d, r)
}
