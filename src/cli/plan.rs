//! The planning commands: `plan` (the ranked plans), `compare` (given
//! layouts side by side), `bench` (the regression record) and `report`
//! (the HTML page), each calling the planner and writing its outputs.

use super::output::{EXIT_NEGATIVE, Fail, Out, check_outputs, emit, note, quiet, say, write_file};
use anyhow::Result;
use chordplan::case::Case;
use chordplan::mechanics::Mode;
use chordplan::mechanics::simulate;
use chordplan::report::text::bench::bench_text;
use chordplan::report::{self, finite, json, svg, table};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `chordplan plan`: plans the case, writes the JSON and the best plan's
/// SVG and prints the table; no qualifying plan is exit 1.
pub fn run_plan(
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
    // The case as planned: the check at the plans may have refined it.
    let c = res.case.as_deref().unwrap_or(c);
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
    // The exception: a case that forces a fixed model (a converged case's
    // record already carries its estimate within the target).
    if !quiet()
        && c.accuracy.as_ref().is_none_or(|a| a.mode != "converged")
        && let Some(w) = table::discretisation_warning(c, &chordplan::mechanics::discretisation::estimate(c))
    {
        note(&w);
    }
    if !to_stdout && !quiet() {
        say(&table::plan_table(c, &res))?;
        if let Some(line) = table::accuracy_line(c) {
            say(&format!("{line}\n"))?;
        }
        if let Some(line) = table::plan_check_line(&res) {
            say(&format!("{line}\n"))?;
        }
    }
    let qualifies = res.plans.first().is_some_and(|p| p.qualifies);
    Ok(if qualifies { ExitCode::SUCCESS } else { ExitCode::from(EXIT_NEGATIVE) })
}

/// Runs `f` in a pool of `threads` workers (default: rayon's).
pub fn run_in_pool(threads: Option<usize>, f: impl FnOnce() -> Result<ExitCode> + Send) -> Result<ExitCode> {
    match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Fail::Usage(format!("cannot start {n} worker threads: {e}")))?
            .install(f),
        None => f(),
    }
}

/// `chordplan compare`: evaluates the layouts, writes the JSON and prints
/// the table.
pub fn run_compare(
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
        if let Some(line) = table::accuracy_line(c) {
            say(&format!("{line}\n"))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `chordplan bench`: plans every case with an `[expected]` table, writes
/// the JSON and prints the table; a regression or failure is exit 1.
pub fn run_bench(cases: &[Case], threads: Option<usize>, out: Option<&Path>, to_stdout: bool) -> Result<ExitCode> {
    use chordplan::planner::bench;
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
        say(&bench_text(&res))?;
    }
    let bad = bench::any_failing(&res);
    Ok(if bad { ExitCode::from(EXIT_NEGATIVE) } else { ExitCode::SUCCESS })
}

/// `chordplan report`: plans the case and writes the HTML page; no
/// qualifying plan is exit 1.
pub fn run_report(c: &Case, out: Option<PathBuf>, threads: Option<usize>, input: &Path) -> Result<ExitCode> {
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
