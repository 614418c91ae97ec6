//! Command-line interface: clap derive types and dispatch, and the output
//! plumbing every command shares (exit codes, `-`, stdout closed, outputs
//! checked before any work). `docs/cli.md` is the user's reference.
//!
//! Exit codes: 0 success; 1 a negative result (a solve that did not
//! converge, no feasible plan, a bench regression; the JSON is still
//! written, with its status); 2 invalid input (a case, layouts or frames
//! file that is invalid or over a limit, or the command line); 3 an input
//! file that cannot be read; 4 an output that cannot be written.

use anyhow::{Context, Result};
use chordplan::case::{self, Case, CaseError, LoadError, limits};
use chordplan::mechanics::Mode;
use chordplan::mechanics::cycle::{self, CycleSettings};
use chordplan::mechanics::simulate::{self, Outcome};
use chordplan::report::{self, finite, json, svg, table};
use clap::builder::RangedU64ValueParser;
use clap::{CommandFactory, Parser, Subcommand, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

mod new_case;

/// Plans neochordae for mitral valve repair from a case file.
#[derive(Parser, Debug)]
#[command(name = "chordplan", version, about, long_about = None)]
struct Cli {
    /// Print no table and no warnings or progress: files and the exit code
    /// only (errors are still printed).
    #[arg(short, long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

/// `--threads N`: 1 to [`limits::MAX_THREADS`].
fn threads_parser() -> RangedU64ValueParser<usize> {
    RangedU64ValueParser::<usize>::new().range(1..=limits::MAX_THREADS as u64)
}

/// `--top N`: 1 to 10 000 (as `plan.top`).
fn top_parser() -> RangedU64ValueParser<usize> {
    RangedU64ValueParser::<usize>::new().range(1..=10_000)
}

/// `--every N`: 1 to [`limits::MAX_CYCLE_STEPS`].
fn every_parser() -> RangedU64ValueParser<usize> {
    RangedU64ValueParser::<usize>::new().range(1..=limits::MAX_CYCLE_STEPS)
}

/// `--dt-ms MS`: a finite number within [`limits::DT_MS_RANGE`].
fn dt_ms_parser(s: &str) -> std::result::Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    let (lo, hi) = limits::DT_MS_RANGE;
    if !(v.is_finite() && (lo..=hi).contains(&v)) {
        return Err(format!("{s} ms is out of range: expected {lo} to {hi} ms (docs/limits.md)"));
    }
    Ok(v)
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
        /// Draw the solved slice as SVG to FILE (`-` for stdout); with
        /// --cycle: a folder for the force-time curves and the valve at peak.
        #[arg(long, value_name = "FILE|DIR")]
        svg: Option<PathBuf>,
        /// Simulate one cardiac period with the viscoelastic laws, the
        /// motion tracks and the pressure waveform.
        #[arg(long)]
        cycle: bool,
        /// Time step of --cycle, ms (0.001 to 100; at most 20 000 steps).
        #[arg(long, value_name = "MS", default_value_t = 1.0, requires = "cycle", value_parser = dt_ms_parser)]
        dt_ms: f64,
        /// Keep every N-th step of --cycle as a frame (at most 5 000 frames).
        #[arg(long, value_name = "N", default_value_t = 1, requires = "cycle", value_parser = every_parser())]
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
        /// Draw the best plan's valve as SVG to FILE (`-` for stdout).
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// Worker threads, 1 to 256 (default: one per core).
        #[arg(long, value_name = "N", value_parser = threads_parser())]
        threads: Option<usize>,
        /// Plans to report, 1 to 10 000 (default: plan.top).
        #[arg(long, value_name = "N", value_parser = top_parser())]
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
        /// Worker threads, 1 to 256 (default: one per core).
        #[arg(long, value_name = "N", value_parser = threads_parser())]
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
        /// Worker threads, 1 to 256 (default: one per core).
        #[arg(long, value_name = "N", value_parser = threads_parser())]
        threads: Option<usize>,
    },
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
        /// Worker threads, 1 to 256 (default: one per core).
        #[arg(long, value_name = "N", value_parser = threads_parser())]
        threads: Option<usize>,
        #[command(flatten)]
        mc: McArgs,
    },
    /// Build a case file from the measurements of an echo report (defaults,
    /// with their sources, for what is not given).
    New(Box<new_case::NewArgs>),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell)
    /// to stdout.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff) to stdout, or write one page per command
    /// into DIR.
    Man {
        /// Write chordplan.1 and chordplan-COMMAND.1 into DIR.
        #[arg(long, value_name = "DIR")]
        dir: Option<PathBuf>,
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
            let max = limits::MAX_MC_SAMPLES as usize;
            if n > max {
                return Err(
                    Fail::Usage(format!("--samples {n} is above the limit of {max} samples (docs/limits.md)")).into()
                );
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

/// Why a run stopped, with its exit code and heading.
#[derive(Debug, thiserror::Error)]
enum Fail {
    /// The command line asks for something impossible (exit 2).
    #[error("{0}")]
    Usage(String),
    /// An input file is invalid or over a limit (exit 2); `.0` names it
    /// ("case", "layouts file", …).
    #[error("{1}")]
    Invalid(&'static str, String),
    /// An input file cannot be read (exit 3).
    #[error("{0}")]
    Input(String),
    /// An output cannot be written (exit 4).
    #[error("{0}")]
    Output(String),
}

/// Exit code: a negative result.
const EXIT_NEGATIVE: u8 = 1;
/// Exit code: invalid input or command line.
const EXIT_INVALID: u8 = 2;
/// Exit code: an input file cannot be read.
const EXIT_INPUT: u8 = 3;
/// Exit code: an output cannot be written.
const EXIT_OUTPUT: u8 = 4;

/// `--quiet`.
static QUIET: AtomicBool = AtomicBool::new(false);

fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A line on stderr; a closed stderr is not an error.
fn note(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// Text for stdout. A closed stdout (`| head`) ends the output quietly; any
/// other failure (a full disk) is an output error.
fn say(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Fail::Output(format!("stdout: {e}")).into()),
    }
}

/// Runs the CLI and maps errors to exit codes.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    QUIET.store(cli.quiet, Ordering::Relaxed);
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            if let Some(f) = e.downcast_ref::<Fail>() {
                let (heading, code) = match f {
                    Fail::Usage(_) => ("invalid command line".to_string(), EXIT_INVALID),
                    Fail::Invalid(what, _) => (format!("invalid {what}"), EXIT_INVALID),
                    Fail::Input(_) => ("cannot read input".to_string(), EXIT_INPUT),
                    Fail::Output(_) => ("cannot write output".to_string(), EXIT_OUTPUT),
                };
                note(&format!("error: {heading}\n{f}"));
                return ExitCode::from(code);
            }
            if let Some(ce) = e.downcast_ref::<CaseError>() {
                note(&format!("error: invalid case\n{ce}"));
                return ExitCode::from(EXIT_INVALID);
            }
            note(&format!("error: {e:#}"));
            ExitCode::from(EXIT_NEGATIVE)
        }
    }
}

/// Loads a case: unreadable (3) apart from invalid (2); warnings on stderr.
fn load(path: &Path) -> Result<Case> {
    match case::load_with_warnings(path) {
        Ok((c, warnings)) => {
            if !quiet() {
                for w in case::warning_lines(path, &warnings) {
                    note(&w);
                }
            }
            Ok(c)
        }
        Err(LoadError::Unreadable(e)) => Err(Fail::Input(e.to_string()).into()),
        Err(LoadError::Invalid(e)) => Err(Fail::Invalid("case", e.to_string()).into()),
    }
}

/// One output of a command: a file (`-` is stdout) or a folder.
#[derive(Clone, Copy)]
enum Out<'a> {
    File(&'static str, &'a Path),
    Dir(&'static str, &'a Path),
}

/// The output checks done before any work: `-` only where a single file
/// goes, at most one output on stdout, no path twice, no input overwritten,
/// and every path writable. Returns whether stdout takes an output (then no
/// table is printed).
fn check_outputs(outs: &[Option<Out>], inputs: &[&Path]) -> Result<bool> {
    let outs: Vec<Out> = outs.iter().flatten().copied().collect();
    let mut on_stdout: Vec<&str> = Vec::new();
    for o in &outs {
        match *o {
            Out::File(flag, p) if report::is_stdout(p) => on_stdout.push(flag),
            Out::Dir(flag, p) if p.as_os_str() == "-" || report::is_stdout(p) => {
                return Err(Fail::Usage(format!(
                    "{flag} names a folder here (it gets several files): `-` (stdout) cannot take it"
                ))
                .into());
            }
            _ => {}
        }
    }
    if on_stdout.len() > 1 {
        return Err(Fail::Usage(format!(
            "{} both write to stdout: name a file for one of them",
            on_stdout.join(" and ")
        ))
        .into());
    }
    let canon = |p: &Path| std::fs::canonicalize(p).ok();
    let ins: Vec<PathBuf> = inputs.iter().filter_map(|p| canon(p)).collect();
    let mut seen: Vec<(PathBuf, &str, bool)> = Vec::new();
    for o in &outs {
        let (flag, p) = match *o {
            Out::File(f, p) | Out::Dir(f, p) => (f, p),
        };
        if report::is_stdout(p) {
            continue;
        }
        let key = canon(p).unwrap_or_else(|| p.to_path_buf());
        if ins.contains(&key) {
            return Err(Fail::Usage(format!(
                "{flag} {}: that is an input file; refusing to overwrite it",
                p.display()
            ))
            .into());
        }
        // Two folders may be the same (their files have different names);
        // a file may not be named twice, nor be one of the folders.
        let is_dir = matches!(o, Out::Dir(..));
        if let Some((_, other, _)) = seen.iter().find(|(k, _, d)| *k == key && !(*d && is_dir)) {
            return Err(Fail::Usage(format!("{other} and {flag} name the same path {}", p.display())).into());
        }
        seen.push((key, flag, is_dir));
        let r = match o {
            Out::File(..) => report::check_output_file(p),
            Out::Dir(..) => report::check_output_dir(p),
        };
        r.map_err(|e| Fail::Output(format!("{flag} {}: {e}", p.display())))?;
    }
    Ok(!on_stdout.is_empty())
}

/// Writes one output file; a closed stdout is not an error.
fn write_file(path: &Path, data: &[u8]) -> Result<()> {
    match report::write_output(path, data) {
        Ok(()) => Ok(()),
        Err(e) if report::is_stdout(path) && e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Fail::Output(format!("{}: {e}", path.display())).into()),
    }
}

/// Creates an output folder.
fn make_dir(dir: &Path) -> Result<()> {
    report::create_output_dir(dir).map_err(|e| Fail::Output(format!("{}: {e}", dir.display())).into())
}

/// Serialises a document (pretty JSON and a newline).
fn to_json(value: &impl serde::Serialize) -> Result<Vec<u8>> {
    let mut data = serde_json::to_vec_pretty(value).context("serialising JSON")?;
    data.push(b'\n');
    Ok(data)
}

fn emit(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    write_file(path, &to_json(value)?)
}

/// Whether a number appears in CSV text that is not finite (header aside).
fn csv_has_non_finite(text: &str) -> bool {
    text.lines().skip(1).flat_map(|l| l.split(',')).any(|t| t == "NaN" || t.ends_with("inf"))
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Check { case, json: out } => {
            let c = load(&case)?;
            let to_stdout = check_outputs(&[out.as_deref().map(|p| Out::File("--json", p))], &[&case])?;
            let est = chordplan::mechanics::discretisation::estimate(&c);
            let mut doc = json::check_json(&c);
            doc.discretisation = Some(json::discretisation_json(&c, &est));
            if let Some(field) = finite::first_non_finite(&doc) {
                return Err(Fail::Invalid(
                    "case",
                    format!("{}: a derived value is not finite: {field}", case.display()),
                )
                .into());
            }
            if let Some(p) = &out {
                emit(p, &doc)?;
            }
            if !to_stdout && !quiet() {
                say(&format!("{}{}", check_text(&c), table::discretisation_text(&c, &est)))?;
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
                let outs = [
                    out.as_deref().map(|p| Out::File("--json", p)),
                    csv.as_deref().map(|p| Out::Dir("--csv", p)),
                    svg.as_deref().map(|p| Out::Dir("--svg", p)),
                    vtk.as_deref().map(|p| Out::Dir("--vtk", p)),
                ];
                let to_stdout = check_outputs(&outs, &[&case])?;
                let settings = cycle_settings(&c, dt_ms, every)?;
                let outputs = CycleOutputs {
                    json: out.as_deref(),
                    csv: csv.as_deref(),
                    svg: svg.as_deref(),
                    vtk: vtk.as_deref(),
                };
                return run_cycle(&c, mode, &settings, &outputs, to_stdout);
            }
            if risk && mode == Mode::Kinematic {
                return Err(Fail::Usage(
                    "--risk needs the mechanical mode: the kinematic mode prescribes the leaflets, so the spreads of the tissue cannot move them".into(),
                )
                .into());
            }
            let outs = [
                out.as_deref().map(|p| Out::File("--json", p)),
                svg.as_deref().map(|p| Out::File("--svg", p)),
                vtk.as_deref().map(|p| Out::Dir("--vtk", p)),
            ];
            let to_stdout = check_outputs(&outs, &[&case])?;
            let o = simulate::static_solve(&c, mode);
            if let Some(dir) = &vtk
                && o.report.status.is_converged()
            {
                write_vtk(dir, &c.name, &o.net, &o.frames, false)?;
            }
            let view = ValveView { opts: svg::ValveOptions { node_labels }, risk, to_stdout };
            report_outcome(&c, &o, out.as_deref(), svg.as_deref(), &view)
        }
        Command::Plan { case, json: out, svg, threads, top, cycle, mc } => {
            let mut c = load(&case)?;
            mc.apply(&mut c)?;
            let outs = [out.as_deref().map(|p| Out::File("--json", p)), svg.as_deref().map(|p| Out::File("--svg", p))];
            let to_stdout = check_outputs(&outs, &[&case])?;
            run_plan(&c, out.as_deref(), svg.as_deref(), threads, top, cycle, to_stdout)
        }
        Command::Compare { case, layouts, json: out, threads, risk, mc } => {
            let mut c = load(&case)?;
            mc.apply(&mut c)?;
            let l = load_layouts(&layouts, &c)?;
            let to_stdout = check_outputs(&[out.as_deref().map(|p| Out::File("--json", p))], &[&case, &layouts])?;
            run_in_pool(threads, || run_compare(&c, &l, out.as_deref(), to_stdout, risk))
        }
        Command::Bench { dir, json: out, threads } => {
            if let Err(e) = std::fs::read_dir(&dir) {
                return Err(Fail::Input(format!("{}: cannot read the folder: {e}", dir.display())).into());
            }
            let cases = chordplan::planner::bench::cases_in(&dir).map_err(|e| Fail::Invalid("case", e.to_string()))?;
            let to_stdout = check_outputs(&[out.as_deref().map(|p| Out::File("--json", p))], &[])?;
            run_bench(&cases, threads, out.as_deref(), to_stdout)
        }
        Command::Motion { frames, json: out, csv, svg } => {
            let outs = [
                out.as_deref().map(|p| Out::File("--json", p)),
                csv.as_deref().map(|p| Out::Dir("--csv", p)),
                svg.as_deref().map(|p| Out::Dir("--svg", p)),
            ];
            run_motion(&frames, &outs, out.as_deref(), csv.as_deref(), svg.as_deref())
        }
        Command::Circulation { case, json: out, csv, svg, sweep } => {
            let outs = [
                out.as_deref().map(|p| Out::File("--json", p)),
                csv.as_deref().map(|p| Out::Dir("--csv", p)),
                svg.as_deref().map(|p| Out::File("--svg", p)),
            ];
            let inputs: Vec<&Path> = case.as_deref().into_iter().collect();
            let to_stdout = check_outputs(&outs, &inputs)?;
            if sweep {
                return run_sweep(out.as_deref(), csv.as_deref(), to_stdout);
            }
            let c = case.as_deref().map(load).transpose()?;
            run_circulation(c.as_ref(), out.as_deref(), csv.as_deref(), svg.as_deref(), to_stdout)
        }
        Command::New(args) => run_new(&args),
        Command::Report { case, out, threads, mc } => {
            let mut c = load(&case)?;
            mc.apply(&mut c)?;
            run_report(&c, out, threads, &case)
        }
        Command::Completions { shell } => {
            let mut buf = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "chordplan", &mut buf);
            write_file(Path::new("-"), &buf)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Man { dir } => {
            match dir {
                None => {
                    let mut buf = Vec::new();
                    clap_mangen::Man::new(Cli::command()).render(&mut buf).context("rendering the man page")?;
                    write_file(Path::new("-"), &buf)?;
                }
                Some(d) => {
                    check_outputs(&[Some(Out::Dir("--dir", &d))], &[])?;
                    make_dir(&d)?;
                    clap_mangen::generate_to(Cli::command(), &d)
                        .map_err(|e| Fail::Output(format!("{}: {e}", d.display())))?;
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The cycle settings, refused when the run would exceed the step or frame
/// limits (docs/limits.md) before any step is taken.
fn cycle_settings(c: &Case, dt_ms: f64, every: usize) -> Result<CycleSettings> {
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

/// Reads a layouts file of `compare`: unreadable (3) apart from invalid (2).
fn load_layouts(path: &Path, c: &Case) -> Result<Vec<chordplan::planner::compare::NamedLayout>> {
    let text = match limits::read_input(path, "layouts file", limits::MAX_LAYOUTS_BYTES) {
        Ok(t) => t,
        Err(e) if e.is_io() => return Err(Fail::Input(e.to_string()).into()),
        Err(e) => return Err(Fail::Invalid("layouts file", e.to_string()).into()),
    };
    case::scan_toml(&text, path).map_err(|e| Fail::Invalid("layouts file", e.to_string()))?;
    let l = chordplan::planner::compare::parse_layouts(&text, path, c)
        .map_err(|e| Fail::Invalid("layouts file", e.to_string()))?;
    if l.len() > limits::MAX_COMPARE_LAYOUTS {
        return Err(Fail::Invalid(
            "layouts file",
            format!(
                "{}: {} layouts: the limit is {} (docs/limits.md)",
                path.display(),
                l.len(),
                limits::MAX_COMPARE_LAYOUTS
            ),
        )
        .into());
    }
    if let Some((i, x)) = l.iter().enumerate().find(|(_, x)| x.layout.neos.len() > limits::MAX_NEOCHORDAE) {
        return Err(Fail::Invalid(
            "layouts file",
            format!(
                "{}: layout[{i}] ({}): {} neochordae: the limit is {} (docs/limits.md)",
                path.display(),
                x.name,
                x.layout.neos.len(),
                limits::MAX_NEOCHORDAE
            ),
        )
        .into());
    }
    Ok(l)
}

/// How `simulate` shows a static solve: picture options, the Monte Carlo,
/// and whether stdout takes an output.
struct ValveView {
    opts: svg::ValveOptions,
    risk: bool,
    to_stdout: bool,
}

fn report_outcome(c: &Case, o: &Outcome, out: Option<&Path>, svg: Option<&Path>, view: &ValveView) -> Result<ExitCode> {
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
        say(&risk_text)?;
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

fn run_cycle(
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
    }
    Ok(ExitCode::SUCCESS)
}

/// A number for a table, or `-` when undefined.
fn num(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        _ => "-".into(),
    }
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
            "peak {:.4} N in {} at t = {:.3} s, max utilisation {}, cv {}, coaptation {:.2} mm, prolapse {:.2} mm",
            m.peak_force_n,
            m.peak_chorda,
            m.peak_t_s,
            num(m.max_utilisation, 4),
            num(m.cv, 4),
            m.coaptation_mm,
            m.prolapse_mm
        );
        let work = m.work_pressure_mj.map(|w| format!("pressure work {w:.4} mJ, ")).unwrap_or_default();
        let _ =
            writeln!(s, "energy: {work}dissipated in the chordae {:.4} mJ, {} rupture(s)", m.dissipated_mj, m.ruptures);
    }
    s
}

fn run_motion(
    path: &Path,
    outs: &[Option<Out>],
    out: Option<&Path>,
    csv: Option<&Path>,
    svg_dir: Option<&Path>,
) -> Result<ExitCode> {
    use chordplan::analysis::{ExpFit, analyse};
    use chordplan::case::frames::FramesError;
    use std::fmt::Write;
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
        say(&s)?;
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
    to_stdout: bool,
) -> Result<ExitCode> {
    use chordplan::planner::{self, PlanSettings, search::PlanError};
    use std::io::IsTerminal;
    let progress = std::io::stderr().is_terminal() && !quiet();
    let settings = PlanSettings { threads, top, cycle, progress };
    let res = match planner::plan(c, &settings) {
        Ok(r) => r,
        Err(e @ (PlanError::NoPlan(_) | PlanError::LoadCase(..))) => {
            return Err(Fail::Invalid("case", e.to_string()).into());
        }
        Err(e @ PlanError::Base(..)) => {
            // The README's promise: the JSON is still written, with its
            // status and no numbers it did not compute.
            if let Some(p) = out {
                emit(p, &json::plan_failure_json(c, "not_converged", e.to_string()))?;
            }
            note(&format!("error: {e}"));
            return Ok(ExitCode::from(EXIT_NEGATIVE));
        }
        Err(e) => return Err(e.into()),
    };
    let doc = json::plan_doc(c, &res);
    if let Some(field) = finite::first_non_finite(&doc) {
        let why = format!("{}: non-finite value at {field}; no plan reported", c.source.display());
        if let Some(p) = out {
            emit(p, &json::plan_failure_json(c, "not_converged", why.clone()))?;
        }
        note(&format!("error: {why}"));
        return Ok(ExitCode::from(EXIT_NEGATIVE));
    }
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    if let (Some(p), Some(best)) = (svg_file, res.plans.first()) {
        let pc = planner::search::apply_layout(c, &best.layout);
        let o = simulate::static_solve(&pc, Mode::Mechanical);
        if let Some(f) = o.frames.first() {
            let title = format!("{}: plan 1 ({})", c.name, best.layout.describe(c));
            write_file(p, svg::valve_svg(&o.net, f, &title).as_bytes())?;
        }
    }
    if !quiet()
        && let Some(w) = table::discretisation_warning(c, &chordplan::mechanics::discretisation::estimate(c))
    {
        note(&w);
    }
    if !to_stdout && !quiet() {
        say(&table::plan_table(c, &res))?;
    }
    let qualifies = res.plans.first().is_some_and(|p| p.qualifies);
    Ok(if qualifies { ExitCode::SUCCESS } else { ExitCode::from(EXIT_NEGATIVE) })
}

fn run_in_pool(threads: Option<usize>, f: impl FnOnce() -> Result<ExitCode> + Send) -> Result<ExitCode> {
    match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Fail::Usage(format!("cannot start {n} worker threads: {e}")))?
            .install(f),
        None => f(),
    }
}

fn run_compare(
    c: &Case,
    layouts: &[chordplan::planner::compare::NamedLayout],
    out: Option<&Path>,
    to_stdout: bool,
    risk: bool,
) -> Result<ExitCode> {
    use std::io::IsTerminal;
    let (res, elapsed) =
        chordplan::planner::compare::compare(c, layouts, risk, std::io::stderr().is_terminal() && !quiet())
            .map_err(|e| Fail::Invalid("case", e.to_string()))?;
    let doc = json::compare_json(c, &res, elapsed);
    if let Some(field) = finite::first_non_finite(&doc) {
        let why = format!("{}: non-finite value at {field}; no comparison reported", c.source.display());
        if let Some(p) = out {
            emit(p, &json::plan_failure_json(c, "not_converged", why.clone()))?;
        }
        note(&format!("error: {why}"));
        return Ok(ExitCode::from(EXIT_NEGATIVE));
    }
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    if !to_stdout && !quiet() {
        say(&table::compare_table(c, &res, elapsed, risk))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn run_bench(cases: &[Case], threads: Option<usize>, out: Option<&Path>, to_stdout: bool) -> Result<ExitCode> {
    use chordplan::planner::bench::{self, Verdict};
    use std::fmt::Write;
    let res = bench::run(cases, threads);
    #[derive(serde::Serialize)]
    struct Doc<'a> {
        cases: &'a [bench::BenchCase],
    }
    if let Some(field) = finite::first_non_finite(&Doc { cases: &res }) {
        note(&format!("error: bench: non-finite value at {field}"));
        return Ok(ExitCode::from(EXIT_NEGATIVE));
    }
    if let Some(p) = out {
        emit(p, &Doc { cases: &res })?;
    }
    if !to_stdout && !quiet() {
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
        say(&s)?;
    }
    let bad = res.iter().any(|r| matches!(r.verdict, Verdict::Regressed | Verdict::Failed));
    Ok(if bad { ExitCode::from(EXIT_NEGATIVE) } else { ExitCode::SUCCESS })
}

fn run_circulation(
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
        write_file(p, wiggers::wiggers_svg(&title, &caption, &o.t_s, &o.series).as_bytes())?;
    }
    if !to_stdout && !quiet() {
        say(&rc::orbit_text(&source, &o))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn run_new(args: &new_case::NewArgs) -> Result<ExitCode> {
    let report = args.report();
    let built = chordplan::echo::build(&report).map_err(|e| Fail::Usage(format!("chordplan new: {e}")))?;
    for w in &built.warnings {
        if !quiet() {
            note(&format!("warning: {w}"));
        }
    }
    // The same valve with every chorda intact must close: say so when the
    // measurements give a slice that does not.
    let intact = chordplan::echo::EchoReport { ruptured: Vec::new(), elongated: Vec::new(), ..report };
    if let Ok(b) = chordplan::echo::build(&intact) {
        let o = simulate::static_solve(&b.case, Mode::Mechanical);
        match o.summary {
            Some(m) if m.coaptation_mm >= 4.0 && m.prolapse_mm < 2.0 => {}
            Some(m) => note(&format!(
                "warning: with every chorda intact this slice simulates to coaptation {:.2} mm and prolapse {:.2} mm: \
                 not competent (coaptation >= 4 mm, prolapse < 2 mm); check the measurements",
                m.coaptation_mm, m.prolapse_mm
            )),
            None => note(&format!(
                "warning: with every chorda intact this slice does not solve ({}): check the measurements",
                o.report.status.detail()
            )),
        }
    }
    match args.out.as_deref().filter(|p| p.as_os_str() != "-") {
        Some(p) => {
            check_outputs(&[Some(Out::File("--out", p))], &[])?;
            write_file(p, built.text.as_bytes())?;
            let c = &built.closure;
            note(&format!(
                "wrote {}: tenting {:.2} mm, coaptation zones {:.2} mm (AL) and {:.2} mm (PL); next: chordplan check {0}",
                p.display(),
                c.tenting_mm,
                c.zone_mm[0],
                c.zone_mm[1]
            ));
        }
        None => write_file(Path::new("-"), built.text.as_bytes())?,
    }
    Ok(ExitCode::SUCCESS)
}

fn run_sweep(out: Option<&Path>, csv: Option<&Path>, to_stdout: bool) -> Result<ExitCode> {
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

fn run_report(c: &Case, out: Option<PathBuf>, threads: Option<usize>, input: &Path) -> Result<ExitCode> {
    use chordplan::planner::{self, PlanSettings, search::PlanError};
    use std::io::IsTerminal;
    let path = out.unwrap_or_else(|| PathBuf::from(format!("{}.html", c.name)));
    if path.as_os_str() == "-" {
        return Err(Fail::Usage("report writes a file: give --out FILE.html".into()).into());
    }
    check_outputs(&[Some(Out::File("--out", &path))], &[input])?;
    let settings =
        PlanSettings { threads, top: None, cycle: false, progress: std::io::stderr().is_terminal() && !quiet() };
    let res = match planner::plan(c, &settings) {
        Ok(r) => r,
        Err(e @ (PlanError::NoPlan(_) | PlanError::LoadCase(..))) => {
            return Err(Fail::Invalid("case", e.to_string()).into());
        }
        Err(e) => return Err(e.into()),
    };
    let feasible = res.plans.first().is_some_and(|p| p.qualifies);
    let page = report::html::render(&report::html::gather(c, res));
    write_file(&path, page.as_bytes())?;
    if !quiet() {
        note(&format!("wrote {}", path.display()));
    }
    Ok(if feasible { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
