//! `chordplan motion`: the analysis of digitised echo frames and its
//! outputs (JSON, CSV, SVG, the table).

use super::output::{EXIT_NEGATIVE, Fail, Out, check_outputs, emit, make_dir, note, quiet, say, write_file};
use anyhow::Result;
use chordplan::report::text::motion::{motion_csv, motion_text};
use chordplan::report::{finite, json, svg};
use std::path::Path;
use std::process::ExitCode;

/// `chordplan motion`: reads and analyses the frames, writes the JSON, CSV
/// and SVG outputs and prints the table.
pub fn run_motion(
    path: &Path,
    outs: &[Option<Out>],
    out: Option<&Path>,
    csv: Option<&Path>,
    svg_dir: Option<&Path>,
) -> Result<ExitCode> {
    use chordplan::analysis::analyse;
    use chordplan::case::frames::FramesError;
    let frames = match chordplan::case::frames::read_frames(path, None) {
        Ok(f) => f,
        Err(e @ FramesError::Io { .. }) => return Err(Fail::Input(e.to_string()).into()),
        Err(e) => return Err(Fail::Invalid("frames file", e.to_string()).into()),
    };
    let to_stdout = check_outputs(outs, &[path])?;
    let a = analyse(&frames);
    #[derive(serde::Serialize)]
    struct Doc<'a> {
        frames: String,
        times_s: &'a [f64],
        nodes: &'a [chordplan::analysis::NodeMotion],
    }
    let doc = Doc { frames: path.display().to_string(), times_s: &a.times_s, nodes: &a.nodes };
    if let Some(field) = finite::first_non_finite(&doc) {
        let bad = json::NonFiniteJson {
            case: path.display().to_string(),
            status: "non_finite".into(),
            detail: format!("non-finite value at {field}"),
        };
        if let Some(p) = out {
            emit(p, &bad)?;
        }
        note(&format!("error: {}: non-finite value at {field}; nothing reported", path.display()));
        return Ok(ExitCode::from(EXIT_NEGATIVE));
    }
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    if let Some(dir) = csv {
        make_dir(dir)?;
        let (d, r) = motion_csv(&a);
        for (name, text) in [("displacement.csv", d), ("relative.csv", r)] {
            write_file(&dir.join(name), text.as_bytes())?;
        }
    }
    if let Some(dir) = svg_dir {
        make_dir(dir)?;
        let series: Vec<(String, Vec<f64>, Option<f64>)> =
            a.nodes.iter().map(|n| (n.point.clone(), n.displacement_mm.clone(), None)).collect();
        let title = format!("displacement curves d_n(t) of {}", path.display());
        let picture = svg::line_chart_svg(&title, "t [s]", "displacement [mm]", &a.times_s, &series);
        write_file(&dir.join("displacement.svg"), picture.as_bytes())?;
    }
    if !to_stdout && !quiet() {
        say(&motion_text(path, &a))?;
    }
    Ok(ExitCode::SUCCESS)
}
