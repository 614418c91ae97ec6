//! Command-line interface: clap derive types and dispatch.
//!
//! Exit codes: 0 success; 1 a solve did not converge (or a run failed);
//! 2 invalid input (the case file, a file it names, or the command line).

use anyhow::{Context, Result};
use chordplan::case::{self, Case, CaseError};
use chordplan::mechanics::Mode;
use chordplan::mechanics::cycle::{self, CycleSettings};
use chordplan::mechanics::simulate::{self, Outcome};
use chordplan::report::{self, json, svg, table};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod new_case;

/// Plans neochordae for mitral valve repair from a case file.
#[derive(Parser, Debug)]
#[command(name = "chordplan", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Validate a case file and show it as the simulator sees it.
    Check {
        /// The case file (TOML).
        case: PathBuf,
        /// Write the resolved case as JSON to FILE (`-` for stdout).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Solve a case once: mechanical equilibrium at peak pressure, or the
    /// kinematic balance at the reference geometry.
    Simulate {
        /// The case file (TOML).
        case: PathBuf,
        /// Simulation mode.
        #[arg(long, value_enum, default_value_t = ModeArg::Mechanical)]
        mode: ModeArg,
        /// Write the result as JSON to FILE (`-` for stdout).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Draw the solved slice as SVG to FILE (with --cycle: a folder for
        /// the force-time curves and the valve at peak).
        #[arg(long, value_name = "FILE|DIR")]
        svg: Option<PathBuf>,
        /// Simulate one cardiac period with the viscoelastic laws, the
        /// motion tracks and the pressure waveform.
        #[arg(long)]
        cycle: bool,
        /// Time step of --cycle, ms.
        #[arg(long, value_name = "MS", default_value_t = 1.0, requires = "cycle")]
        dt_ms: f64,
        /// Keep every N-th step of --cycle as a frame.
        #[arg(long, value_name = "N", default_value_t = 1, requires = "cycle")]
        every: usize,
        /// With --cycle: write the forces over time as CSV into DIR.
        #[arg(long, value_name = "DIR", requires = "cycle")]
        csv: Option<PathBuf>,
        /// Also estimate the valve's risk by Monte Carlo over the spreads of
        /// Tables 1 and 2 and the papillary positions ([uncertainty]).
        #[arg(long, conflicts_with = "cycle")]
        risk: bool,
        #[command(flatten)]
        mc: McArgs,
        /// Write the solved slice as VTK polydata into DIR (with --cycle:
        /// one file per kept frame and a .pvd series), for ParaView.
        #[arg(long, value_name = "DIR")]
        vtk: Option<PathBuf>,
        /// Label every leaflet node (AL:0 ... PL:8) in the --svg picture.
        #[arg(long)]
        node_labels: bool,
    },
    /// Rank neochordae plans from the case's [plan] section.
    Plan {
        /// The case file (TOML) with a [plan] section.
        case: PathBuf,
        /// Write the plans as JSON to FILE (`-` for stdout).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Draw the best plan's valve as SVG to FILE.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// Worker threads (default: one per core).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Plans to report (default: plan.top).
        #[arg(long, value_name = "N")]
        top: Option<usize>,
        /// Re-check the top plans over a full viscoelastic cycle (a rupture
        /// makes a plan infeasible).
        #[arg(long)]
        cycle: bool,
        #[command(flatten)]
        mc: McArgs,
    },
    /// Evaluate given layouts side by side (in parallel, input order kept).
    Compare {
        /// The case file (TOML); its [plan] gives suture, safety factor and limits.
        case: PathBuf,
        /// The layouts file (TOML, [[layout]] tables).
        layouts: PathBuf,
        /// Write the comparison as JSON to FILE (`-` for stdout).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Worker threads (default: one per core).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Also estimate each layout's P(success) by Monte Carlo ([uncertainty]).
        #[arg(long)]
        risk: bool,
        #[command(flatten)]
        mc: McArgs,
    },
    /// Run `plan` on every case with an [expected] table and report PASS,
    /// IMPROVED, REGRESSED or FAILED (exit 1 on REGRESSED or FAILED).
    Bench {
        /// Folder of case files.
        #[arg(default_value = "problems")]
        dir: PathBuf,
        /// Write the results as JSON to FILE (`-` for stdout).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Worker threads (default: one per core).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
    },
    /// The periodic orbit of the circulation behind dp(t) (Korakianitis-Shi:
    /// SV, EF, CO, pressures), or with --sweep the thesis's 81-point
    /// Virag-Lulic study.
    Circulation {
        /// The case file (TOML); without it, the published parameters at a
        /// period of 1 s and 900 ml.
        case: Option<PathBuf>,
        /// Write the orbit (or the sweep) as JSON to FILE (`-` for stdout).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Write the series (or the sweep) as CSV into DIR.
        #[arg(long, value_name = "DIR")]
        csv: Option<PathBuf>,
        /// Draw a Wiggers diagram of one period as SVG to FILE.
        #[arg(long, value_name = "FILE", conflicts_with = "sweep")]
        svg: Option<PathBuf>,
        /// Run the Virag-Lulic 81-point sweep (in parallel) instead.
        #[arg(long, conflicts_with = "case")]
        sweep: bool,
    },
    /// Plan a case and write one self-contained HTML page: the case, the
    /// ranked plans, the best plans' pictures, the force along the margin
    /// before and after, and the best plan over one cycle.
    Report {
        /// The case file (TOML) with a [plan] section.
        case: PathBuf,
        /// The HTML file to write (default: CASE's name with .html, here).
        #[arg(long, short = 'o', value_name = "FILE.html")]
        out: Option<PathBuf>,
        /// Worker threads (default: one per core).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
    },
    /// Build a case file from the measurements of an echo report (defaults,
    /// with their sources, for what is not given).
    New(Box<new_case::NewArgs>),
    /// Analyse digitised echo frames (paper section 2): displacement curves,
    /// tracks relative to the hinge, and their fit y = b exp(a x).
    Motion {
        /// The frames file: columns t_s,point,x_mm,y_mm, one row per point
        /// per frame.
        frames: PathBuf,
        /// Write the analysis as JSON to FILE (`-` for stdout).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Write displacement curves and relative tracks as CSV into DIR.
        #[arg(long, value_name = "DIR")]
        csv: Option<PathBuf>,
        /// Draw the displacement curves as SVG into DIR.
        #[arg(long, value_name = "DIR")]
        svg: Option<PathBuf>,
    },
}

/// Overrides of the case's `[uncertainty]`.
#[derive(clap::Args, Debug, Clone, Copy)]
struct McArgs {
    /// Monte Carlo samples (overrides uncertainty.samples; 0 = off).
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    /// Seed of the Monte Carlo (overrides uncertainty.seed).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
}

impl McArgs {
    /// Applies the overrides to `c`, refusing a sample count above the limit.
    fn apply(&self, c: &mut Case) -> Result<()> {
        if let Some(n) = self.samples {
            let max = chordplan::case::validate::MAX_MC_SAMPLES as usize;
            if n > max {
                return Err(InvalidInput(format!("--samples {n} is above the limit of {max} samples")).into());
            }
            c.uncertainty.samples = n;
        }
        if let Some(s) = self.seed {
            c.uncertainty.seed = s;
        }
        Ok(())
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ModeArg {
    /// Hinges and papillary tips prescribed; leaflets loaded by the pressure.
    Mechanical,
    /// Leaflets and papillary tips prescribed; chordae inner nodes solved.
    Kinematic,
}

/// An error that makes the exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct InvalidInput(String);

/// Runs the CLI and maps errors to exit codes.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            if let Some(ce) = e.downcast_ref::<CaseError>() {
                eprintln!("error: invalid case\n{ce}");
                return ExitCode::from(2);
            }
            if e.downcast_ref::<InvalidInput>().is_some() {
                eprintln!("error: {e:#}");
                return ExitCode::from(2);
            }
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn load(path: &Path) -> Result<Case> {
    Ok(case::load(path)?)
}

fn emit(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let mut data = serde_json::to_vec_pretty(value).context("serialising JSON")?;
    data.push(b'\n');
    report::write_output(path, &data).with_context(|| format!("writing {}", path.display()))
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Check { case, json: out } => {
            let c = load(&case)?;
            let est = chordplan::mechanics::discretisation::estimate(&c);
            let mut doc = json::check_json(&c);
            doc.discretisation = Some(json::discretisation_json(&c, &est));
            match out {
                Some(p) => emit(&p, &doc)?,
                None => print!("{}{}", check_text(&c), table::discretisation_text(&c, &est)),
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Simulate { case, mode, json: out, svg, cycle, dt_ms, every, csv, risk, mc, vtk, node_labels } => {
            let mut c = load(&case)?;
            mc.apply(&mut c)?;
            let mode = match mode {
                ModeArg::Kinematic => Mode::Kinematic,
                ModeArg::Mechanical => Mode::Mechanical,
            };
            if cycle {
                let outputs = CycleOutputs {
                    json: out.as_deref(),
                    csv: csv.as_deref(),
                    svg: svg.as_deref(),
                    vtk: vtk.as_deref(),
                };
                return run_cycle(&c, mode, dt_ms, every, &outputs);
            }
            if risk && mode == Mode::Kinematic {
                return Err(InvalidInput(
                    "--risk needs the mechanical mode: the kinematic mode prescribes the leaflets, so the spreads of the tissue cannot move them".into(),
                )
                .into());
            }
            let o = simulate::static_solve(&c, mode);
            if let Some(dir) = &vtk
                && o.report.status.is_converged()
            {
                write_vtk(dir, &c.name, &o.net, &o.frames, false)?;
            }
            report_outcome(&c, &o, out.as_deref(), svg.as_deref(), svg::ValveOptions { node_labels }, risk)
        }
        Command::Plan { case, json: out, svg, threads, top, cycle, mc } => {
            let mut c = load(&case)?;
            mc.apply(&mut c)?;
            run_plan(&c, out.as_deref(), svg.as_deref(), threads, top, cycle)
        }
        Command::Compare { case, layouts, json: out, threads, risk, mc } => {
            let mut c = load(&case)?;
            mc.apply(&mut c)?;
            let l = chordplan::planner::compare::load_layouts(&layouts, &c)?;
            run_in_pool(threads, || run_compare(&c, &l, out.as_deref(), risk))
        }
        Command::Bench { dir, json: out, threads } => {
            let cases = chordplan::planner::bench::cases_in(&dir)?;
            run_bench(&cases, threads, out.as_deref())
        }
        Command::Circulation { case, json: out, csv, svg, sweep } => {
            if sweep {
                return run_sweep(out.as_deref(), csv.as_deref());
            }
            let c = case.as_deref().map(load).transpose()?;
            run_circulation(c.as_ref(), out.as_deref(), csv.as_deref(), svg.as_deref())
        }
        Command::New(args) => run_new(&args),
        Command::Report { case, out, threads } => {
            let c = load(&case)?;
            run_report(&c, out, threads)
        }
        Command::Motion { frames, json: out, csv, svg } => {
            run_motion(&frames, out.as_deref(), csv.as_deref(), svg.as_deref())
        }
    }
}

fn report_outcome(
    c: &Case,
    o: &Outcome,
    out: Option<&Path>,
    svg: Option<&Path>,
    opts: svg::ValveOptions,
    risk: bool,
) -> Result<ExitCode> {
    use std::io::IsTerminal;
    let mut doc = json::simulate_json(c, &o.net, &o.report, &o.frames, o.summary.as_ref());
    let mut risk_text = String::new();
    if risk && o.report.status.is_converged() && c.uncertainty.samples > 0 {
        match chordplan::montecarlo::valve_risk(c, std::io::stderr().is_terminal()) {
            Ok(r) => {
                risk_text = table::risk_table(&r, &c.uncertainty);
                doc.risk = Some(r);
            }
            Err(e) => eprintln!("warning: {e}"),
        }
    }
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    if let (Some(p), Some(f)) = (svg, o.frames.first()) {
        let title = format!("{} ({} mode)", c.name, o.net.mode.as_str());
        report::write_output(p, svg::valve_svg_with(&o.net, f, &title, &opts).as_bytes())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    if !o.report.status.is_converged() {
        eprintln!("error: {}", json::failure_line(c, &o.report.status, o.report.residual_n));
        return Ok(ExitCode::from(1));
    }
    if out.is_none_or(|p| p.as_os_str() != "-")
        && let (Some(f), Some(s)) = (o.frames.first(), o.summary.as_ref())
    {
        print!("{}", table::simulate_table(&c.name, o.net.mode.as_str(), &o.report, f, s));
        print!("{risk_text}");
    }
    Ok(ExitCode::SUCCESS)
}

fn check_text(c: &Case) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "{}: valid case `{}`", c.source.display(), c.name);
    for l in &c.leaflets {
        let rest: Vec<f64> = l.nodes.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let _ = writeln!(
            s,
            "  leaflet {}: {} links of {:.3} mm (from {} points), length {:.2} mm",
            l.side.as_str(),
            l.links,
            rest.iter().sum::<f64>() / rest.len() as f64,
            l.points_mm.len(),
            rest.iter().sum::<f64>()
        );
    }
    s.push_str(&table::node_table(c));
    let _ =
        writeln!(s, "  papillary tips: {}", c.papillary.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", "));
    let _ =
        writeln!(s, "  {:<16} {:<9} {:>6} {:>9} {:>12}  state", "chorda", "kind", "segs", "S [mm²]", "critical [N]");
    for ch in &c.chordae {
        let _ = writeln!(
            s,
            "  {:<16} {:<9} {:>6} {:>9.3} {:>12.4}  {}",
            ch.name,
            ch.kind.as_str(),
            ch.segments.len(),
            ch.cross_section_mm2,
            ch.critical_n,
            if ch.intact() { "intact" } else { "ruptured" }
        );
    }
    if c.plan.is_some() {
        let _ = writeln!(s, "  has a [plan] section");
    }
    s
}

/// Where `simulate --cycle` writes its outputs.
struct CycleOutputs<'a> {
    json: Option<&'a Path>,
    csv: Option<&'a Path>,
    svg: Option<&'a Path>,
    vtk: Option<&'a Path>,
}

fn run_cycle(c: &Case, mode: Mode, dt_ms: f64, every: usize, outputs: &CycleOutputs) -> Result<ExitCode> {
    let (out, csv, svg_dir) = (outputs.json, outputs.csv, outputs.svg);
    let settings = CycleSettings { dt_s: dt_ms * 1e-3, every };
    let res = match cycle::run(c, mode, &settings) {
        Ok(r) => r,
        Err(e) => return Err(InvalidInput(format!("{}: {e}", c.source.display())).into()),
    };
    if !res.ignored_tracks.is_empty() {
        eprintln!(
            "warning: {} track(s) not used in the {} mode, where those points are not prescribed: {}",
            res.ignored_tracks.len(),
            mode.as_str(),
            res.ignored_tracks.join(", ")
        );
    }
    let doc = json::cycle_json(c, &res, settings.dt_s, every);
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    let ok = res.report.status.is_converged();
    if ok {
        if let Some(dir) = outputs.vtk {
            write_vtk(dir, &c.name, &res.net, &res.frames, true)?;
        }
        if let Some(dir) = csv {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            let p = dir.join(format!("{}-forces.csv", c.name));
            report::write_output(&p, json::cycle_csv(&res).as_bytes())
                .with_context(|| format!("writing {}", p.display()))?;
        }
        if let Some(dir) = svg_dir {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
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
            let p = dir.join(format!("{}-forces.svg", c.name));
            let title = format!("{}: chorda forces over one cycle", c.name);
            let events: Vec<(f64, String)> = res.events.iter().map(|e| (e.t_s, e.chorda.clone())).collect();
            report::write_output(&p, svg::force_time_svg(&title, &t, &series, &events).as_bytes())
                .with_context(|| format!("writing {}", p.display()))?;
            if let Some(f) = &res.peak_frame {
                let p = dir.join(format!("{}-peak.svg", c.name));
                let title = format!("{} at peak force (t = {:.3} s)", c.name, f.t_s);
                report::write_output(&p, svg::valve_svg(&res.net, f, &title).as_bytes())
                    .with_context(|| format!("writing {}", p.display()))?;
            }
        }
    }
    if !ok {
        eprintln!(
            "error: {} (at t = {:.4} s)",
            json::failure_line(c, &res.report.status, res.report.residual_n),
            res.failed_at_s.unwrap_or(0.0)
        );
        return Ok(ExitCode::from(1));
    }
    if out.is_none_or(|p| p.as_os_str() != "-") {
        print!("{}", cycle_text(c, &doc));
    }
    Ok(ExitCode::SUCCESS)
}

fn cycle_text(c: &Case, doc: &json::CycleJson) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "case {}: {} cycle {} ({} steps of {:.3} ms, {} Newton iterations)",
        c.name,
        doc.mode,
        doc.status,
        (c.slice.period_s / doc.dt_s).round(),
        doc.dt_s * 1e3,
        doc.iterations
    );
    for e in &doc.events {
        let _ = writeln!(
            s,
            "  t = {:.3} s: {} ruptured at {:.4} N (critical {:.4} N)",
            e.t_s, e.chorda, e.force_n, e.critical_n
        );
    }
    if let Some(m) = &doc.summary {
        let _ = writeln!(
            s,
            "peak {:.4} N in {} at t = {:.3} s, max utilisation {:.4}, cv {:.4}, coaptation {:.2} mm, prolapse {:.2} mm",
            m.peak_force_n, m.peak_chorda, m.peak_t_s, m.max_utilisation, m.cv, m.coaptation_mm, m.prolapse_mm
        );
        let work = m.work_pressure_mj.map(|w| format!("pressure work {w:.4} mJ, ")).unwrap_or_default();
        let _ =
            writeln!(s, "energy: {work}dissipated in the chordae {:.4} mJ, {} rupture(s)", m.dissipated_mj, m.ruptures);
    }
    s
}

fn run_motion(path: &Path, out: Option<&Path>, csv: Option<&Path>, svg_dir: Option<&Path>) -> Result<ExitCode> {
    use chordplan::analysis::{ExpFit, analyse};
    use std::fmt::Write;
    let frames = chordplan::case::frames::read_frames(path, None).map_err(|e| InvalidInput(e.to_string()))?;
    let a = analyse(&frames);
    #[derive(serde::Serialize)]
    struct Doc<'a> {
        frames: String,
        times_s: &'a [f64],
        nodes: &'a [chordplan::analysis::NodeMotion],
    }
    let doc = Doc { frames: path.display().to_string(), times_s: &a.times_s, nodes: &a.nodes };
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    if let Some(dir) = csv {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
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
        for (name, text) in [("displacement.csv", d), ("relative.csv", r)] {
            let p = dir.join(name);
            report::write_output(&p, text.as_bytes()).with_context(|| format!("writing {}", p.display()))?;
        }
    }
    if let Some(dir) = svg_dir {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let series: Vec<(String, Vec<f64>, Option<f64>)> =
            a.nodes.iter().map(|n| (n.point.clone(), n.displacement_mm.clone(), None)).collect();
        let p = dir.join("displacement.svg");
        let title = format!("displacement curves d_n(t) of {}", path.display());
        report::write_output(
            &p,
            svg::line_chart_svg(&title, "t [s]", "displacement [mm]", &a.times_s, &series).as_bytes(),
        )
        .with_context(|| format!("writing {}", p.display()))?;
    }
    if out.is_none_or(|p| p.as_os_str() != "-") {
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
                    let _ = writeln!(
                        s,
                        "{:<8} {:>10.3} {:>12.5} {:>12.5} {:>8.4} {:>10.4}",
                        n.point, dmax, a, b, r2, rms_mm
                    );
                }
                ExpFit::NotFitted { reason } => {
                    let _ = writeln!(s, "{:<8} {:>10.3}  no fit: {reason}", n.point, dmax);
                }
            }
        }
        print!("{s}");
    }
    Ok(ExitCode::SUCCESS)
}

fn run_plan(
    c: &Case,
    out: Option<&Path>,
    svg_file: Option<&Path>,
    threads: Option<usize>,
    top: Option<usize>,
    cycle: bool,
) -> Result<ExitCode> {
    use chordplan::planner::{self, PlanSettings, search::PlanError};
    use std::io::IsTerminal;
    if threads == Some(0) {
        return Err(InvalidInput("--threads must be at least 1".into()).into());
    }
    let settings = PlanSettings { threads, top, cycle, progress: std::io::stderr().is_terminal() };
    let res = match planner::plan(c, &settings) {
        Ok(r) => r,
        Err(e @ (PlanError::NoPlan(_) | PlanError::LoadCase(..))) => return Err(InvalidInput(e.to_string()).into()),
        Err(e) => return Err(e.into()),
    };
    let doc = json::plan_doc(c, &res);
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    if let (Some(p), Some(best)) = (svg_file, res.plans.first()) {
        let pc = planner::search::apply_layout(c, &best.layout);
        let o = simulate::static_solve(&pc, Mode::Mechanical);
        if let Some(f) = o.frames.first() {
            let title = format!("{}: plan 1 ({})", c.name, best.layout.describe(c));
            report::write_output(p, svg::valve_svg(&o.net, f, &title).as_bytes())
                .with_context(|| format!("writing {}", p.display()))?;
        }
    }
    if out.is_none_or(|p| p.as_os_str() != "-") {
        print!("{}", table::plan_table(c, &res));
    }
    Ok(if res.plans.first().is_some_and(|p| p.qualifies) { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn run_in_pool(threads: Option<usize>, f: impl FnOnce() -> Result<ExitCode> + Send) -> Result<ExitCode> {
    match threads {
        Some(0) => Err(InvalidInput("--threads must be at least 1".into()).into()),
        Some(n) => {
            rayon::ThreadPoolBuilder::new().num_threads(n).build().context("starting worker threads")?.install(f)
        }
        None => f(),
    }
}

fn run_compare(
    c: &Case,
    layouts: &[chordplan::planner::compare::NamedLayout],
    out: Option<&Path>,
    risk: bool,
) -> Result<ExitCode> {
    use std::io::IsTerminal;
    let (res, elapsed) = chordplan::planner::compare::compare(c, layouts, risk, std::io::stderr().is_terminal())
        .map_err(|e| InvalidInput(e.to_string()))?;
    let doc = json::compare_json(c, &res, elapsed);
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    if out.is_none_or(|p| p.as_os_str() != "-") {
        print!("{}", table::compare_table(c, &res, elapsed, risk));
    }
    Ok(ExitCode::SUCCESS)
}

fn run_bench(cases: &[Case], threads: Option<usize>, out: Option<&Path>) -> Result<ExitCode> {
    use chordplan::planner::bench::{self, Verdict};
    use std::fmt::Write;
    if threads == Some(0) {
        return Err(InvalidInput("--threads must be at least 1".into()).into());
    }
    let res = bench::run(cases, threads);
    #[derive(serde::Serialize)]
    struct Doc<'a> {
        cases: &'a [bench::BenchCase],
    }
    if let Some(p) = out {
        emit(p, &Doc { cases: &res })?;
    }
    if out.is_none_or(|p| p.as_os_str() != "-") {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{:<24} {:>10} {:>10} {:>9} {:>8}  verdict",
            "case", "best [N]", "expected", "rel diff", "time [s]"
        );
        for r in &res {
            let _ = writeln!(
                s,
                "{:<24} {:>10} {:>10.4} {:>9} {:>8.2}  {}{}",
                r.case,
                r.best.map(|b| format!("{b:.4}")).unwrap_or_else(|| "-".into()),
                r.expected,
                r.rel_diff.map(|d| format!("{:+.2}%", 100.0 * d)).unwrap_or_else(|| "-".into()),
                r.elapsed_s,
                serde_json::to_value(r.verdict).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default(),
                r.detail.as_ref().map(|d| format!(" ({d})")).unwrap_or_default()
            );
        }
        if res.is_empty() {
            let _ = writeln!(s, "no case with an [expected] table");
        }
        print!("{s}");
    }
    let bad = res.iter().any(|r| matches!(r.verdict, Verdict::Regressed | Verdict::Failed));
    Ok(if bad { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

fn run_circulation(c: Option<&Case>, out: Option<&Path>, csv: Option<&Path>, svg: Option<&Path>) -> Result<ExitCode> {
    use chordplan::circulation::{CirculationError, OrbitSettings, periodic_orbit};
    use chordplan::report::{circulation as rc, wiggers};
    let params = c.map(|c| c.circulation).unwrap_or_default();
    let period = c.map(|c| c.slice.period_s).unwrap_or(1.0);
    let name = c.map(|c| c.name.as_str());
    let source = c.map(|c| format!("case {}", c.name)).unwrap_or_else(|| "the published parameters".into());
    if !(0.25..=2.0).contains(&period) {
        return Err(InvalidInput(format!(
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
            eprintln!("error: the circulation of {source}: {e}");
            return Ok(ExitCode::from(1));
        }
    };
    if let Some(p) = out {
        emit(p, &rc::orbit_json(name, &o, steps))?;
    }
    let stem = name.unwrap_or("published");
    if let Some(dir) = csv {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let p = dir.join(format!("{stem}-circulation.csv"));
        report::write_output(&p, rc::orbit_csv(&o).as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    if let Some(p) = svg {
        let m = &o.summary;
        let title = format!("Wiggers diagram: {source} (Korakianitis-Shi)");
        let caption = format!(
            "SV {:.1} ml, EF {:.2}, CO {:.2} l/min, aortic {:.0}/{:.0} mmHg, LA mean {:.1} mmHg, peak p_LV - p_LA {:.1} mmHg, {:.0} beats/min",
            m.stroke_volume_ml,
            m.ejection_fraction,
            m.cardiac_output_l_min,
            m.p_ao_max_mmhg,
            m.p_ao_min_mmhg,
            m.p_la_mean_mmhg,
            m.dp_peak_mmhg,
            m.heart_rate_bpm
        );
        report::write_output(p, wiggers::wiggers_svg(&title, &caption, &o.t_s, &o.series).as_bytes())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    if out.is_none_or(|p| p.as_os_str() != "-") {
        print!("{}", rc::orbit_text(&source, &o));
    }
    Ok(ExitCode::SUCCESS)
}

fn run_new(args: &new_case::NewArgs) -> Result<ExitCode> {
    let report = args.report();
    let built = chordplan::echo::build(&report).map_err(|e| InvalidInput(format!("chordplan new: {e}")))?;
    for w in &built.warnings {
        eprintln!("warning: {w}");
    }
    // The same valve with every chorda intact must close: say so when the
    // measurements give a slice that does not.
    let intact = chordplan::echo::EchoReport { ruptured: Vec::new(), elongated: Vec::new(), ..report };
    if let Ok(b) = chordplan::echo::build(&intact) {
        let o = simulate::static_solve(&b.case, Mode::Mechanical);
        match o.summary {
            Some(m) if m.coaptation_mm >= 4.0 && m.prolapse_mm < 2.0 => {}
            Some(m) => eprintln!(
                "warning: with every chorda intact this slice simulates to coaptation {:.2} mm and prolapse {:.2} mm: \
                 not competent (coaptation >= 4 mm, prolapse < 2 mm); check the measurements",
                m.coaptation_mm, m.prolapse_mm
            ),
            None => eprintln!(
                "warning: with every chorda intact this slice does not solve ({}): check the measurements",
                o.report.status.detail()
            ),
        }
    }
    match args.out.as_deref().filter(|p| p.as_os_str() != "-") {
        Some(p) => {
            report::write_output(p, built.text.as_bytes()).with_context(|| format!("writing {}", p.display()))?;
            let c = &built.closure;
            eprintln!(
                "wrote {}: tenting {:.2} mm, coaptation zones {:.2} mm (AL) and {:.2} mm (PL); next: chordplan check {0}",
                p.display(),
                c.tenting_mm,
                c.zone_mm[0],
                c.zone_mm[1]
            );
        }
        None => report::write_output(Path::new("-"), built.text.as_bytes()).context("writing the case to stdout")?,
    }
    Ok(ExitCode::SUCCESS)
}

fn run_sweep(out: Option<&Path>, csv: Option<&Path>) -> Result<ExitCode> {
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
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let p = dir.join("virag-lulic-sweep.csv");
        report::write_output(&p, rc::sweep_csv(&doc).as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    if out.is_none_or(|p| p.as_os_str() != "-") {
        print!("{}", rc::sweep_text(&doc));
    }
    Ok(if doc.converged == doc.points.len() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// Writes the frames as VTK into `dir` (one legacy file for a static
/// solve; a series with .vtp files and a .pvd for a cycle).
fn write_vtk(
    dir: &Path,
    name: &str,
    net: &chordplan::mechanics::Network,
    frames: &[chordplan::mechanics::results::Frame],
    series: bool,
) -> Result<()> {
    if dir.as_os_str() == "-" {
        return Err(InvalidInput("--vtk needs a folder, not `-`".into()).into());
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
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
        report::write_output(&p, text.as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}

fn run_report(c: &Case, out: Option<PathBuf>, threads: Option<usize>) -> Result<ExitCode> {
    use chordplan::planner::{self, PlanSettings, search::PlanError};
    use std::io::IsTerminal;
    if threads == Some(0) {
        return Err(InvalidInput("--threads must be at least 1".into()).into());
    }
    let path = out.unwrap_or_else(|| PathBuf::from(format!("{}.html", c.name)));
    if path.as_os_str() == "-" {
        return Err(InvalidInput("report writes a file: give --out FILE.html".into()).into());
    }
    let settings = PlanSettings { threads, top: None, cycle: false, progress: std::io::stderr().is_terminal() };
    let res = match planner::plan(c, &settings) {
        Ok(r) => r,
        Err(e @ PlanError::NoPlan(_)) => return Err(InvalidInput(e.to_string()).into()),
        Err(e) => return Err(e.into()),
    };
    let feasible = res.plans.first().is_some_and(|p| p.qualifies);
    let page = report::html::render(&report::html::gather(c, res));
    report::write_output(&path, page.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
    eprintln!("wrote {}", path.display());
    Ok(if feasible { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
