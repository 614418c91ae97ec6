//! Command-line interface: clap derive types and dispatch, and the output
//! plumbing every command shares (exit codes, `-`, stdout closed, outputs
//! checked before any work). `docs/cli.md` is the user's reference.
//!
//! Exit codes: 0 success; 1 a negative result (a solve that did not
//! converge, no feasible plan, a bench regression; the JSON is still
//! written, with its status); 2 invalid input (a case, layouts or frames
//! file that is invalid or over a limit, or the command line); 3 an input
//! file that cannot be read; 4 an output that cannot be written.
//!
//! The files of the binary's module:
//!
//! - `mod.rs`: [`main`] (errors to exit codes) and the dispatch ([`run`]).
//! - `args.rs`: the clap derive types and the parsers of their options.
//! - `output.rs`: the plumbing every command shares: exit codes, `--quiet`,
//!   stdout and stderr, the output checks, writing files.
//! - `input.rs`: reading a case and a layouts file.
//! - `simulate.rs`: `simulate`, static and `--cycle`, and the VTK export.
//! - `plan.rs`: `plan`, `compare`, `bench` and `report`.
//! - `motion.rs`: `motion`.
//! - `circulation.rs`: `circulation` and its `--sweep`.
//! - `new_case.rs`: `new`, its options and its run.
//!
//! The text every command prints is rendered by the library
//! (`chordplan::report`); here it is only written.

use anyhow::{Context, Result};
use args::{Cli, Command, ModeArg};
use chordplan::case::CaseError;
use chordplan::mechanics::Mode;
use chordplan::report::text::check::check_text;
use chordplan::report::{finite, json, svg, table};
use circulation::{run_circulation, run_sweep};
use clap::{CommandFactory, Parser};
use input::{load, load_layouts, load_resolved};
use motion::run_motion;
use output::{
    EXIT_INPUT, EXIT_INVALID, EXIT_NEGATIVE, EXIT_OUTPUT, Fail, Out, QUIET, check_outputs, emit, make_dir, note, quiet,
    say, write_file,
};
use plan::{run_bench, run_compare, run_in_pool, run_plan, run_report};
use simulate::{CycleOutputs, ValveView, cycle_settings, report_outcome, run_cycle, write_vtk};
use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::Ordering;

mod args;
mod circulation;
mod input;
mod motion;
mod new_case;
mod output;
mod plan;
mod simulate;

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

/// Runs one command: checks its outputs, calls the library, writes.
fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Check { case, json: out } => {
            let c = load_resolved(&case)?;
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
            let mut c = if mode == ModeArg::Kinematic { load(&case)? } else { load_resolved(&case)? };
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
            let o = chordplan::mechanics::simulate::static_solve(&c, mode);
            if let Some(dir) = &vtk
                && o.report.status.is_converged()
            {
                write_vtk(dir, &c.name, &o.net, &o.frames, false)?;
            }
            let view = ValveView { opts: svg::ValveOptions { node_labels }, risk, to_stdout };
            report_outcome(&c, &o, out.as_deref(), svg.as_deref(), &view)
        }
        Command::Plan { case, json: out, svg, threads, top, cycle, mc } => {
            let mut c = load_resolved(&case)?;
            mc.apply(&mut c)?;
            let outs = [out.as_deref().map(|p| Out::File("--json", p)), svg.as_deref().map(|p| Out::File("--svg", p))];
            let to_stdout = check_outputs(&outs, &[&case])?;
            run_plan(&c, out.as_deref(), svg.as_deref(), threads, top, cycle, to_stdout)
        }
        Command::Compare { case, layouts, json: out, threads, risk, mc } => {
            let mut c = load_resolved(&case)?;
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
        Command::New(args) => new_case::run_new(&args),
        Command::Report { case, out, threads, mc } => {
            let mut c = load_resolved(&case)?;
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
