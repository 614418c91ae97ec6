//! `chordplan circulation`: the periodic orbit of the circulation (JSON,
//! CSV, the Wiggers diagram, the summary) and the Virag-Lulic sweep.

use super::output::{Fail, emit, make_dir, note, quiet, say, write_file};
use anyhow::Result;
use chordplan::case::Case;
use chordplan::report::text::orbit::orbit_caption;
use std::path::Path;
use std::process::ExitCode;

/// `chordplan circulation`: the periodic orbit of the case's (or the
/// published) circulation: JSON, CSV, the Wiggers diagram and the summary;
/// no orbit is exit 1.
pub fn run_circulation(
    c: Option<&Case>,
    out: Option<&Path>,
    csv: Option<&Path>,
    svg: Option<&Path>,
    to_stdout: bool,
) -> Result<ExitCode> {
    use chordplan::circulation::{CirculationError, OrbitSettings, periodic_orbit};
    use chordplan::report::{circulation as rc, wiggers};
    let params = c.map(|c| c.circulation).unwrap_or_default();
    let period = c.map(|c| c.slice.period_s).unwrap_or(1.0);
    let name = c.map(|c| c.name.as_str());
    let source = c.map(|c| format!("case {}", c.name)).unwrap_or_else(|| "the published parameters".into());
    if !(0.25..=2.0).contains(&period) {
        return Err(Fail::Invalid("case", format!(
            "slice.period_s = {period} s is out of range for the circulation: expected [0.25, 2] s (30-240 beats/min)"
        ))
        .into());
    }
    let settings = OrbitSettings::default();
    let steps = settings.steps_per_period;
    let o = match periodic_orbit(&params, period, &settings) {
        Ok(o) => o,
        Err(e) => {
            let report = match &e {
                CirculationError::NoOrbit(r) => Some(r),
                _ => None,
            };
            let doc = rc::failed_json(name, &params, period, report, e.to_string(), steps);
            if let Some(p) = out {
                emit(p, &doc)?;
            }
            note(&format!("error: the circulation of {source}: {e}"));
            return Ok(ExitCode::from(1));
        }
    };
    if let Some(p) = out {
        emit(p, &rc::orbit_json(name, &o, steps))?;
    }
    let stem = name.unwrap_or("published");
    if let Some(dir) = csv {
        make_dir(dir)?;
        let p = dir.join(format!("{stem}-circulation.csv"));
        write_file(&p, rc::orbit_csv(&o).as_bytes())?;
    }
    if let Some(p) = svg {
        let title = format!("Wiggers diagram: {source} (Korakianitis-Shi)");
        let caption = orbit_caption(&o.summary);
        write_file(p, wiggers::wiggers_svg(&title, &caption, &o.t_s, &o.series).as_bytes())?;
    }
    if !to_stdout && !quiet() {
        say(&rc::orbit_text(&source, &o))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// `chordplan circulation --sweep`: the Virag-Lulic sweep, its JSON, CSV
/// and table; a point that does not converge is exit 1.
pub fn run_sweep(out: Option<&Path>, csv: Option<&Path>, to_stdout: bool) -> Result<ExitCode> {
    use chordplan::circulation::virag_lulic::{SweepLevels, VlParams, sweep};
    use chordplan::report::circulation as rc;
    let base = VlParams::default();
    let levels = SweepLevels::default();
    let start = std::time::Instant::now();
    let res = sweep(&base, &levels);
    let doc = rc::sweep_json(&base, &levels, &res, start.elapsed().as_secs_f64());
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    if let Some(dir) = csv {
        make_dir(dir)?;
        let p = dir.join("virag-lulic-sweep.csv");
        write_file(&p, rc::sweep_csv(&doc).as_bytes())?;
    }
    if !to_stdout && !quiet() {
        say(&rc::sweep_text(&doc))?;
    }
    Ok(if doc.converged == doc.points.len() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
