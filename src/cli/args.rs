//! The command line as clap derive types: [`Cli`] and its [`Command`]s, the
//! shared Monte Carlo overrides ([`McArgs`]), `--mode` ([`ModeArg`]) and the
//! range parsers of the numeric options. `chordplan new`'s options are in
//! `new_case.rs`.

use super::new_case;
use super::output::Fail;
use anyhow::Result;
use chordplan::case::{Case, limits};
use clap::builder::RangedU64ValueParser;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Plans neochordae for mitral valve repair from a case file.
#[derive(Parser, Debug)]
#[command(name = "chordplan", version, about, long_about = None)]
pub struct Cli {
    /// Print no table and no warnings or progress: files and the exit code
    /// only (errors are still printed).
    #[arg(short, long, global = true)]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Command,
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

/// The commands.
#[derive(Subcommand, Debug)]
pub enum Command {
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
pub struct McArgs {
    /// Monte Carlo samples (overrides uncertainty.samples; 0 = off).
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    /// Seed of the Monte Carlo (overrides uncertainty.seed).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
}

impl McArgs {
    /// Applies the overrides to `c`, refusing a sample count above the limit.
    pub fn apply(&self, c: &mut Case) -> Result<()> {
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

/// `--mode`: the simulation mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// Hinges and papillary tips prescribed; leaflets loaded by the pressure.
    Mechanical,
    /// Leaflets and papillary tips prescribed; chordae inner nodes solved.
    Kinematic,
}
