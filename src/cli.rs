//! Command-line interface: clap derive types and dispatch.
//!
//! Exit codes: 0 success; 1 a solve did not converge (or a run failed);
//! 2 invalid input (the case file, a file it names, or the command line).

use anyhow::{Context, Result};
use chordplan::case::{self, Case, CaseError};
use chordplan::mechanics::Mode;
use chordplan::mechanics::simulate::{self, Outcome};
use chordplan::report::{self, json, table};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
    },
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
            let doc = json::check_json(&c);
            match out {
                Some(p) => emit(&p, &doc)?,
                None => print!("{}", check_text(&c)),
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Simulate {
            case,
            mode,
            json: out,
        } => {
            let c = load(&case)?;
            let mode = match mode {
                ModeArg::Kinematic => Mode::Kinematic,
                ModeArg::Mechanical => Mode::Mechanical,
            };
            let o = simulate::static_solve(&c, mode);
            report_outcome(&c, &o, out.as_deref())
        }
    }
}

fn report_outcome(c: &Case, o: &Outcome, out: Option<&Path>) -> Result<ExitCode> {
    let doc = json::simulate_json(c, &o.net, &o.report, &o.frames, o.summary.as_ref());
    if let Some(p) = out {
        emit(p, &doc)?;
    }
    if !o.report.status.is_converged() {
        eprintln!(
            "error: {}",
            json::failure_line(c, &o.report.status, o.report.residual_n)
        );
        return Ok(ExitCode::from(1));
    }
    if out.is_none_or(|p| p.as_os_str() != "-")
        && let (Some(f), Some(s)) = (o.frames.first(), o.summary.as_ref())
    {
        print!(
            "{}",
            table::simulate_table(&c.name, o.net.mode.as_str(), &o.report, f, s)
        );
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
    let _ = writeln!(
        s,
        "  papillary tips: {}",
        c.papillary
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        s,
        "  {:<16} {:<9} {:>6} {:>9} {:>12}  state",
        "chorda", "kind", "segs", "S [mm²]", "critical [N]"
    );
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
