//! `chordplan simulate`: the static solve's outputs (JSON, SVG, the Monte
//! Carlo risk, the table), one cycle's outputs (`--cycle`: JSON, CSV, SVG,
//! the summary), the cycle settings checked against the limits, and the
//! VTK export of both.

use super::output::{EXIT_NEGATIVE, Fail, csv_has_non_finite, emit, make_dir, note, quiet, say, write_file};
use anyhow::Result;
use chordplan::case::{Case, limits};
use chordplan::mechanics::Mode;
use chordplan::mechanics::cycle::{self, CycleSettings};
use chordplan::mechanics::simulate::Outcome;
use chordplan::report::text::cycle::cycle_text;
use chordplan::report::{self, finite, json, svg, table};
use std::path::Path;
use std::process::ExitCode;

/// The cycle settings, refused when the run would exceed the step or frame
/// limits (docs/limits.md) before any step is taken.
pub fn cycle_settings(c: &Case, dt_ms: f64, every: usize) -> Result<CycleSettings> {
    let period = c.slice.period_s;
    let steps = (period / (dt_ms * 1e-3)).ceil();
    if steps > limits::MAX_CYCLE_STEPS as f64 {
        return Err(Fail::Usage(format!(
            "--dt-ms {dt_ms} gives {steps:.0} steps over the period {period} s: the limit is {} steps (docs/limits.md); use --dt-ms {:.3} or more",
            limits::MAX_CYCLE_STEPS,
            period * 1e3 / limits::MAX_CYCLE_STEPS as f64
        ))
        .into());
    }
    let frames = (steps / every as f64).ceil();
    if frames > limits::MAX_CYCLE_FRAMES as f64 {
        let need = (steps / limits::MAX_CYCLE_FRAMES as f64).ceil();
        return Err(Fail::Usage(format!(
            "--every {every} keeps {frames:.0} frames: the limit is {} (docs/limits.md); use --every {need:.0} or more",
            limits::MAX_CYCLE_FRAMES
        ))
        .into());
    }
    Ok(CycleSettings { dt_s: dt_ms * 1e-3, every })
}

/// How `simulate` shows a static solve: picture options, the Monte Carlo,
/// and whether stdout takes an output.
pub struct ValveView {
    /// How the --svg picture is drawn.
    pub opts: svg::ValveOptions,
    /// `--risk`: also the Monte Carlo.
    pub risk: bool,
    /// Whether stdout takes an output (then no table is printed).
    pub to_stdout: bool,
}

/// Writes a static solve's outputs (JSON, SVG, with `--risk` the Monte
/// Carlo) and prints its table; a failed or non-finite solve is exit 1.
pub fn report_outcome(
    c: &Case,
    o: &Outcome,
    out: Option<&Path>,
    svg: Option<&Path>,
    view: &ValveView,
) -> Result<ExitCode> {
    use std::io::IsTerminal;
    let to_stdout = view.to_stdout;
    let mut doc = json::simulate_json(c, &o.net, &o.report, &o.frames, o.summary.as_ref());
    let mut risk_text = String::new();
    if view.risk && o.report.status.is_converged() && c.uncertainty.samples > 0 {
        match chordplan::montecarlo::valve_risk(c, std::io::stderr().is_terminal() && !quiet()) {
            Ok(r) => {
                risk_text = table::risk_table(&r, &c.uncertainty);
                doc.risk = Some(r);
            }
            Err(e) => note(&format!("warning: {e}")),
        }
    }
    // The last guard: a number the solver did not compute honestly is a
    // failed solve, reported with its field, never written.
    let non_finite = finite::first_non_finite(&doc);
    if let Some(field) = &non_finite {
        doc.status = "not_converged".into();
        doc.detail = Some(format!("non-finite value at {field}"));
        doc.frames.clear();
        doc.summary = None;
    }
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    let ok = o.report.status.is_converged() && non_finite.is_none();
    if ok && let (Some(p), Some(f)) = (svg, o.frames.first()) {
        let title = format!("{} ({} mode)", c.name, o.net.mode.as_str());
        write_file(p, svg::valve_svg_with(&o.net, f, &title, &view.opts).as_bytes())?;
    }
    if let Some(field) = non_finite {
        note(&format!(
            "error: {}: not_converged (non-finite value at {field}); no forces reported",
            c.source.display()
        ));
        return Ok(ExitCode::from(EXIT_NEGATIVE));
    }
    if !o.report.status.is_converged() {
        note(&format!("error: {}", json::failure_line(c, &o.report.status, o.report.residual_n)));
        return Ok(ExitCode::from(EXIT_NEGATIVE));
    }
    if !to_stdout
        && !quiet()
        && let (Some(f), Some(s)) = (o.frames.first(), o.summary.as_ref())
    {
        say(&table::simulate_table(&c.name, o.net.mode.as_str(), &o.report, f, s))?;
        if let Some(line) = table::accuracy_line(c) {
            say(&format!("{line}\n"))?;
        }
        say(&risk_text)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Where `simulate --cycle` writes its outputs.
pub struct CycleOutputs<'a> {
    /// `--json FILE`.
    pub json: Option<&'a Path>,
    /// `--csv DIR`.
    pub csv: Option<&'a Path>,
    /// `--svg DIR`.
    pub svg: Option<&'a Path>,
    /// `--vtk DIR`.
    pub vtk: Option<&'a Path>,
}

/// Runs one cycle (`simulate --cycle`), writes its outputs (JSON, VTK,
/// CSV, SVG) and prints its summary; a failed or non-finite run is exit 1.
pub fn run_cycle(
    c: &Case,
    mode: Mode,
    settings: &CycleSettings,
    outputs: &CycleOutputs,
    to_stdout: bool,
) -> Result<ExitCode> {
    let (out, csv, svg_dir) = (outputs.json, outputs.csv, outputs.svg);
    let res = match cycle::run(c, mode, settings) {
        Ok(r) => r,
        Err(e) => return Err(Fail::Invalid("case", format!("{}: {e}", c.source.display())).into()),
    };
    if !res.ignored_tracks.is_empty() && !quiet() {
        note(&format!(
            "warning: {} track(s) not used in the {} mode, where those points are not prescribed: {}",
            res.ignored_tracks.len(),
            mode.as_str(),
            res.ignored_tracks.join(", ")
        ));
    }
    let mut doc = json::cycle_json(c, &res, settings.dt_s, settings.every);
    let csv_text = json::cycle_csv(&res);
    // The last guard (see report_outcome): the CSV holds every step, the
    // JSON the kept frames.
    let non_finite = finite::first_non_finite(&doc)
        .or_else(|| csv_has_non_finite(&csv_text).then(|| "the forces over time (CSV)".to_string()));
    if let Some(field) = &non_finite {
        doc.status = "not_converged".into();
        doc.detail = Some(format!("non-finite value at {field}"));
        doc.frames.clear();
        doc.events.clear();
        doc.summary = None;
    }
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    let ok = res.report.status.is_converged() && non_finite.is_none();
    if ok {
        if let Some(dir) = outputs.vtk {
            write_vtk(dir, &c.name, &res.net, &res.frames, true)?;
        }
        if let Some(dir) = csv {
            make_dir(dir)?;
            write_file(&dir.join(format!("{}-forces.csv", c.name)), csv_text.as_bytes())?;
        }
        if let Some(dir) = svg_dir {
            make_dir(dir)?;
            let t: Vec<f64> = res.steps.iter().map(|s| s.t_s).collect();
            let series: Vec<(String, Vec<f64>, Option<f64>)> = res
                .net
                .chordae
                .iter()
                .enumerate()
                .map(|(k, ch)| {
                    (ch.name.clone(), res.steps.iter().map(|s| s.chorda_forces[k]).collect(), Some(ch.critical_n))
                })
                .collect();
            let title = format!("{}: chorda forces over one cycle", c.name);
            let events: Vec<(f64, String)> = res.events.iter().map(|e| (e.t_s, e.chorda.clone())).collect();
            write_file(
                &dir.join(format!("{}-forces.svg", c.name)),
                svg::force_time_svg(&title, &t, &series, &events).as_bytes(),
            )?;
            if let Some(f) = &res.peak_frame {
                let title = format!("{} at peak force (t = {:.3} s)", c.name, f.t_s);
                write_file(&dir.join(format!("{}-peak.svg", c.name)), svg::valve_svg(&res.net, f, &title).as_bytes())?;
            }
        }
    }
    if let Some(field) = non_finite {
        note(&format!(
            "error: {}: not_converged (non-finite value at {field}); no forces reported",
            c.source.display()
        ));
        return Ok(ExitCode::from(EXIT_NEGATIVE));
    }
    if !ok {
        note(&format!(
            "error: {} (at t = {:.4} s)",
            json::failure_line(c, &res.report.status, res.report.residual_n),
            res.failed_at_s.unwrap_or(0.0)
        ));
        return Ok(ExitCode::from(EXIT_NEGATIVE));
    }
    if !to_stdout && !quiet() {
        say(&cycle_text(c, &doc))?;
        if let Some(line) = table::accuracy_line(c) {
            say(&format!("{line}\n"))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes the frames as VTK into `dir` (one legacy file for a static
/// solve; a series with .vtp files and a .pvd for a cycle).
pub fn write_vtk(
    dir: &Path,
    name: &str,
    net: &chordplan::mechanics::Network,
    frames: &[chordplan::mechanics::results::Frame],
    series: bool,
) -> Result<()> {
    if dir.as_os_str() == "-" {
        return Err(Fail::Usage("--vtk needs a folder, not `-`".into()).into());
    }
    make_dir(dir)?;
    let files = if series {
        report::vtk::series_files(net, frames, name, &format!("chordplan {name}"))
    } else {
        frames
            .first()
            .map(|f| vec![(format!("{name}.vtk"), report::vtk::legacy(net, f, &format!("chordplan {name}")))])
            .unwrap_or_default()
    };
    for (f, text) in files {
        let p = dir.join(f);
        write_file(&p, text.as_bytes())?;
    }
    Ok(())
}
