//! A mutation fuzzer over the `problems/` corpus (issue 10).
//!
//! ```text
//! cargo run --release --example fuzz -- --cases N --seconds S [--seed K]
//!     [--workers W] [--out DIR] [--bin PATH] [--subprocess-every M]
//!     [--plan-every P] [--cycle-every C] [--mem-mb MB]
//! ```
//!
//! Each case is one corpus file with 1 to 4 mutations, structured ones on
//! the TOML tree (parsed with the `toml` crate, values, arrays, tables and
//! keys changed, re-serialised) and byte-level ones (bit flips, deleted,
//! duplicated or repeated lines, numbers replaced by 0, -1, 1e308, nan,
//! inf, 1e-310, huge strings, very long arrays, unicode). Case `i` of seed
//! `K` is always the same file, so any finding can be regenerated.
//!
//! Every case runs in-process (validation, both static solves, and on a
//! fraction a cycle and a plan), in worker processes so that a hang, an
//! abort or an allocation failure is caught and attributed to its case:
//! the parent gives each case 10 s, and workers run under an address-space
//! limit (`prlimit`, when installed) and report each case's peak RSS. Every
//! M-th case also runs the `chordplan` binary (`check`, `simulate`, and on
//! fractions `simulate --cycle` and `plan`) and checks from outside: exit
//! codes 0/1/2/3/4 only (never 101 or a signal), 10 s, no output file
//! written or touched on an error, on success a JSON whose every number is
//! finite and no `NaN`/`inf` in the table, on exit 1 a JSON with a failure
//! status and no forces. Failing inputs are saved into DIR (default
//! `fuzz-failures/`) with their reason.

#![allow(clippy::too_many_lines)]

use chordplan::case::{self, Case};
use chordplan::mechanics::network::Mode;
use chordplan::mechanics::{cycle, simulate};
use chordplan::report::{finite, json};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Largest generated text, bytes.
const MAX_TEXT_BYTES: usize = 4 << 20;

/// Wall-time limit of one case, s.
pub const CASE_SECONDS: f64 = 10.0;

/// splitmix64: small, seedable, good enough to pick mutations.
#[derive(Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator for case `i` of seed `seed`.
    pub fn for_case(seed: u64, i: u64) -> Self {
        let mut r = Rng(seed ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        r.bits();
        r
    }
    /// The next 64 random bits.
    pub fn bits(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// A number in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.bits() % n.max(1) as u64) as usize
    }
    /// True with probability 1/n.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }
}

/// Special numbers as TOML text.
const SPECIAL: [&str; 16] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "1e-310",
    "-0.0",
    "1e12",
    "9223372036854775807",
    "1e-12",
    "0.5",
    "1e6",
    "3",
    "-200.0001",
];

/// Unicode snippets (combining marks, right-to-left override, emoji, CJK).
const UNICODE: [&str; 6] = ["Å̊", "\u{202e}lro", "漢字", "🙂🙂", "\u{0}", "Ω≈ç√∫"];

/// The corpus: (file name, text), from `dir`.
pub fn corpus(dir: &Path) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .filter_map(|p| {
                    Some((p.file_name()?.to_string_lossy().into_owned(), std::fs::read_to_string(&p).ok()?))
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// All paths to values of a TOML tree (keys and indices).
fn value_paths(v: &toml::Value, here: &mut Vec<PathStep>, out: &mut Vec<Vec<PathStep>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                here.push(PathStep::Key(k.clone()));
                out.push(here.clone());
                value_paths(x, here, out);
                here.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                here.push(PathStep::Index(i));
                out.push(here.clone());
                value_paths(x, here, out);
                here.pop();
            }
        }
        _ => {}
    }
}

#[derive(Clone, Debug)]
enum PathStep {
    Key(String),
    Index(usize),
}

fn get_mut<'a>(v: &'a mut toml::Value, path: &[PathStep]) -> Option<&'a mut toml::Value> {
    let mut cur = v;
    for s in path {
        cur = match (s, cur) {
            (PathStep::Key(k), toml::Value::Table(t)) => t.get_mut(k)?,
            (PathStep::Index(i), toml::Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn special_value(r: &mut Rng) -> toml::Value {
    match r.below(12) {
        0 => toml::Value::Float(f64::NAN),
        1 => toml::Value::Float(f64::INFINITY),
        2 => toml::Value::Float(-f64::INFINITY),
        3 => toml::Value::Float(1e-310),
        4 => toml::Value::Float(1e308),
        5 => toml::Value::Integer(0),
        6 => toml::Value::Integer(-1),
        7 => toml::Value::Integer(i64::MAX),
        8 => toml::Value::Float(1e-12),
        9 => toml::Value::String("x".repeat(1 + r.below(200_000))),
        10 => toml::Value::String(UNICODE[r.below(UNICODE.len())].to_string()),
        _ => toml::Value::Boolean(r.one_in(2)),
    }
}

/// One structured mutation of the tree; false when it did not apply.
fn mutate_tree(root: &mut toml::Value, r: &mut Rng) -> bool {
    let mut paths = Vec::new();
    value_paths(root, &mut Vec::new(), &mut paths);
    if paths.is_empty() {
        return false;
    }
    let path = paths[r.below(paths.len())].clone();
    let op = r.below(12);
    // Operations on the parent (delete, rename, duplicate).
    if op <= 2 {
        let (last, parent_path) = match path.split_last() {
            Some(x) => x,
            None => return false,
        };
        let Some(parent) = get_mut(root, parent_path) else { return false };
        match (op, last, parent) {
            (0, PathStep::Key(k), toml::Value::Table(t)) => {
                t.remove(k);
            }
            (0, PathStep::Index(i), toml::Value::Array(a)) => {
                a.remove(*i);
            }
            (1, PathStep::Key(k), toml::Value::Table(t)) => {
                if let Some(v) = t.remove(k) {
                    let mut nk: Vec<char> = k.chars().collect();
                    if nk.len() > 1 && r.one_in(2) {
                        let j = r.below(nk.len() - 1);
                        nk.swap(j, j + 1);
                    } else {
                        nk.push(['s', '_', 'x', 'é'][r.below(4)]);
                    }
                    t.insert(nk.into_iter().collect(), v);
                }
            }
            (_, PathStep::Index(i), toml::Value::Array(a)) => {
                // Very long arrays: the element repeated up to 50 000 times.
                let n = if r.one_in(12) { 1 + r.below(20_000) } else { 1 + r.below(3) };
                let el = a[*i].clone();
                let n = n.min(MAX_TEXT_BYTES / el.to_string().len().max(1));
                for _ in 0..n {
                    a.insert(*i, el.clone());
                }
            }
            (_, PathStep::Key(_), toml::Value::Table(t)) => {
                t.insert(format!("extra{}", r.below(3)), special_value(r));
            }
            _ => return false,
        }
        return true;
    }
    let Some(v) = get_mut(root, &path) else { return false };
    match op {
        3..=5 => *v = special_value(r),
        6 => {
            // Scale a number (unit slips and typos).
            let f = [10.0, 0.1, 1000.0, -1.0, 1e-3, 1e6][r.below(6)];
            match v {
                toml::Value::Float(x) => *x *= f,
                toml::Value::Integer(x) => *x = x.saturating_mul(f as i64),
                _ => return false,
            }
        }
        7 => {
            // Change the type.
            let new = match &*v {
                toml::Value::Float(x) => toml::Value::String(x.to_string()),
                toml::Value::Integer(x) => toml::Value::Float(*x as f64 + 0.5),
                toml::Value::String(s) => toml::Value::Array(vec![toml::Value::String(s.clone())]),
                toml::Value::Array(a) => a.first().cloned().unwrap_or(toml::Value::Integer(1)),
                toml::Value::Table(_) => toml::Value::Array(Vec::new()),
                other => other.clone(),
            };
            *v = new;
        }
        8 => {
            // Empty a container.
            match v {
                toml::Value::Array(a) => a.clear(),
                toml::Value::Table(t) => t.clear(),
                _ => return false,
            }
        }
        9 => {
            // Copy another value here.
            let other = paths[r.below(paths.len())].clone();
            let mut copy = root.clone();
            let Some(src) = get_mut(&mut copy, &other).cloned() else { return false };
            if let Some(dst) = get_mut(root, &path) {
                *dst = src;
            }
        }
        10 => {
            // Change a name: another point, a typo, unicode.
            match v {
                toml::Value::String(s) => {
                    *s = match r.below(5) {
                        0 => s.replace("AL:", "PL:"),
                        1 => s.replace("PMA", "PMP"),
                        2 => format!("{s}{}", UNICODE[r.below(UNICODE.len())]),
                        3 => format!("AL:{}", r.below(60)),
                        _ => String::new(),
                    }
                }
                _ => return false,
            }
        }
        _ => {
            // Nudge a number slightly (geometry that barely holds).
            match v {
                toml::Value::Float(x) => *x += (r.below(2001) as f64 - 1000.0) * 1e-3,
                toml::Value::Integer(x) => *x += r.below(5) as i64 - 2,
                _ => return false,
            }
        }
    }
    true
}

/// One byte- or line-level mutation of the text.
fn mutate_text(text: &str, r: &mut Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        return text.to_string();
    }
    let i = r.below(lines.len());
    match r.below(10) {
        0 => {
            lines.remove(i);
        }
        1 => {
            let l = lines[i].clone();
            let n = if r.one_in(8) { 1 + r.below(5000) } else { 1 };
            let n = n.min(MAX_TEXT_BYTES / (l.len() + 1)).max(1);
            for _ in 0..n {
                lines.insert(i, l.clone());
            }
        }
        2 | 3 => {
            // Replace a number token by a special one.
            let l = lines[i].clone();
            let starts: Vec<usize> = l
                .char_indices()
                .filter(|(k, c)| c.is_ascii_digit() && (*k == 0 || !l.as_bytes()[k - 1].is_ascii_alphanumeric()))
                .map(|(k, _)| k)
                .collect();
            if !starts.is_empty() {
                let s = starts[r.below(starts.len())];
                let e = l[s..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                    .map_or(l.len(), |e| s + e);
                lines[i] = format!("{}{}{}", &l[..s], SPECIAL[r.below(SPECIAL.len())], &l[e..]);
            }
        }
        4 => {
            let j = r.below(lines.len());
            lines.swap(i, j);
        }
        5 => {
            // Flip a bit of one byte (kept as text where possible).
            let mut b = lines[i].clone().into_bytes();
            if !b.is_empty() {
                let k = r.below(b.len());
                b[k] ^= 1 << r.below(7);
                lines[i] = String::from_utf8_lossy(&b).into_owned();
            }
        }
        6 => {
            // A huge string.
            let n = 1 + r.below(2_000_000);
            lines.insert(i, format!("description = \"{}\"", "y".repeat(n)));
        }
        7 => {
            // Unicode in the middle of a line.
            let l = &lines[i];
            let cut = l.char_indices().nth(r.below(l.chars().count() + 1)).map_or(l.len(), |(k, _)| k);
            lines[i] = format!("{}{}{}", &l[..cut], UNICODE[r.below(UNICODE.len())], &l[cut..]);
        }
        8 => {
            // A very long array of numbers.
            let n = 1 + r.below(100_000);
            let arr = vec!["1.0"; n].join(", ");
            let key = ["points_mm", "samples", "t_s", "cut", "rest_mm"][r.below(5)];
            lines.insert(i, format!("{key} = [{arr}]"));
        }
        _ => {
            lines.truncate(i.max(1));
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out
}

/// Case `i` of seed `seed`: (corpus file, mutated text).
pub fn make_case(corpus: &[(String, String)], seed: u64, i: u64) -> (String, String) {
    let mut r = Rng::for_case(seed, i);
    let (name, text) = &corpus[r.below(corpus.len())];
    let mut text = text.clone();
    let ops = 1 + r.below(4);
    for _ in 0..ops {
        // Large texts (a huge string or array is in) only get byte-level
        // mutations: re-parsing megabytes would make the fuzzer, not the
        // program, the slow part.
        if r.one_in(2)
            && text.len() < 64 << 10
            && let Ok(t) = toml::from_str::<toml::Table>(&text)
        {
            let mut v = toml::Value::Table(t);
            if mutate_tree(&mut v, &mut r)
                && let toml::Value::Table(t) = v
                && let Ok(s) = toml::to_string(&t)
            {
                text = s;
                cap(&mut text);
                continue;
            }
        }
        text = mutate_text(&text, &mut r);
        // Repeated growth (lines repeated thousands of times, twice) must
        // not make the generator the thing that runs out of memory: 4 MiB
        // is four times the largest input chordplan reads.
        cap(&mut text);
    }
    (name.clone(), text)
}

/// Cuts a text to [`MAX_TEXT_BYTES`].
fn cap(text: &mut String) {
    if text.len() > MAX_TEXT_BYTES {
        let mut cut = MAX_TEXT_BYTES;
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        text.truncate(cut);
    }
}

/// What a case found, if anything: a short reason.
pub type Finding = Option<String>;

/// Which extra work a case gets.
#[derive(Clone, Copy, Debug, Default)]
pub struct Extra {
    /// Run a cycle in-process.
    pub cycle: bool,
    /// Run a plan in-process (one thread).
    pub plan: bool,
}

/// The in-process checks of one case text. `dir` resolves relative file
/// names (the corpus folder).
pub fn check_in_process(text: &str, dir: &Path, extra: Extra) -> Finding {
    let path = dir.join("fuzz-case.toml");
    let t0 = Instant::now();
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| -> Finding {
        let c: Case = match case::parse_with_warnings(text, &path) {
            Ok((c, _)) => c,
            Err(e) => {
                // An error must name its file and be non-empty.
                let s = e.to_string();
                if s.is_empty() || !s.contains("fuzz-case.toml") {
                    return Some(format!("error without file name: {s}"));
                }
                return None;
            }
        };
        if let Some(f) = finite::first_non_finite(&json::check_json(&c)) {
            return Some(format!("non-finite check value (valid case): {f}"));
        }
        for mode in [Mode::Kinematic, Mode::Mechanical] {
            let o = simulate::static_solve(&c, mode);
            let doc = json::simulate_json(&c, &o.net, &o.report, &o.frames, o.summary.as_ref());
            if o.report.status.is_converged() {
                if o.frames.is_empty() {
                    return Some(format!("{} converged without a frame", mode.as_str()));
                }
                if let Some(f) = finite::first_non_finite(&doc) {
                    // Guarded by the CLI (reported as not_converged, exit
                    // 1), but a solver that converges to a non-finite
                    // number is a finding for the mechanics.
                    return Some(format!("guarded: {} converged with a non-finite value: {f}", mode.as_str()));
                }
            } else if !doc.frames.is_empty() || doc.summary.is_some() {
                return Some(format!("{} failed but reports forces", mode.as_str()));
            }
        }
        if extra.cycle {
            let settings = cycle::CycleSettings::default();
            if let Ok(res) = cycle::run(&c, Mode::Mechanical, &settings) {
                let doc = json::cycle_json(&c, &res, settings.dt_s, settings.every);
                if res.report.status.is_converged()
                    && let Some(f) = finite::first_non_finite(&doc)
                {
                    return Some(format!("guarded: cycle converged with a non-finite value: {f}"));
                }
            }
        }
        if extra.plan {
            // compare: a few layouts from the case's [plan] (or its tips and
            // free edges), one with no neochord.
            use chordplan::planner::compare::{self, NamedLayout};
            use chordplan::planner::{Layout, NeoSpec};
            let mut layouts = vec![NamedLayout { name: "none".into(), layout: Layout::default() }];
            let attach: Vec<(chordplan::case::Side, usize)> = match &c.plan {
                Some(p) => p.attach.clone(),
                None => chordplan::case::Side::BOTH.iter().map(|&s| (s, c.leaflet(s).links)).collect(),
            };
            for (k, a) in attach.iter().take(3).enumerate() {
                let neo = NeoSpec { anchor: k % c.papillary.len(), attach: *a, length_mm: 15.0 + 3.0 * k as f64 };
                layouts
                    .push(NamedLayout { name: format!("l{k}"), layout: Layout { neos: vec![neo], cuts: Vec::new() } });
            }
            if let Ok((res, elapsed)) = compare::compare(&c, &layouts, false, false)
                && let Some(f) = finite::first_non_finite(&json::compare_json(&c, &res, elapsed))
            {
                return Some(format!("guarded: compare with a non-finite value: {f}"));
            }
        }
        if extra.plan && c.plan.is_some() {
            let settings = chordplan::planner::PlanSettings { threads: Some(1), ..Default::default() };
            // A short Monte Carlo: the fuzzer checks numbers, not estimates.
            let mut c = c.clone();
            c.uncertainty.samples = c.uncertainty.samples.min(50);
            if let Ok(res) = chordplan::planner::plan(&c, &settings) {
                let doc = json::plan_doc(&c, &res);
                if let Some(f) = finite::first_non_finite(&doc) {
                    return Some(format!("guarded: plan with a non-finite value: {f}"));
                }
            }
        }
        None
    }));
    let dt = t0.elapsed().as_secs_f64();
    match r {
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Some(format!("panic: {msg}"))
        }
        Ok(f) if f.is_some() => f,
        Ok(_) if dt > CASE_SECONDS => Some(format!("slow: {dt:.1} s in-process")),
        Ok(_) => None,
    }
}

/// Runs the binary with a time limit; (exit code or None for a signal,
/// stdout, stderr, seconds).
fn run_bin(bin: &Path, args: &[&str], cwd: &Path, mem_mb: u64) -> (Option<i32>, Vec<u8>, String, f64) {
    let prlimit = Path::new("/usr/bin/prlimit");
    let mut cmd = if mem_mb > 0 && prlimit.exists() {
        let mut c = Command::new(prlimit);
        c.arg(format!("--as={}", mem_mb << 20)).arg("--").arg(bin);
        c
    } else {
        Command::new(bin)
    };
    let t0 = Instant::now();
    let child =
        cmd.args(args).current_dir(cwd).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn();
    let Ok(mut child) = child else { return (Some(-1), Vec::new(), "cannot spawn".into(), 0.0) };
    // Read the pipes on threads so a chatty child cannot block.
    let mut so = child.stdout.take();
    let mut se = child.stderr.take();
    let ho = std::thread::spawn(move || {
        let mut b = Vec::new();
        if let Some(s) = so.as_mut() {
            let _ = std::io::Read::read_to_end(s, &mut b);
        }
        b
    });
    let he = std::thread::spawn(move || {
        let mut b = Vec::new();
        if let Some(s) = se.as_mut() {
            let _ = std::io::Read::read_to_end(s, &mut b);
        }
        String::from_utf8_lossy(&b).into_owned()
    });
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) if t0.elapsed().as_secs_f64() > CASE_SECONDS => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(2)),
            Err(_) => break None,
        }
    };
    let dt = t0.elapsed().as_secs_f64();
    let out = ho.join().unwrap_or_default();
    let err = he.join().unwrap_or_default();
    match status {
        Some(s) => (s.code(), out, err, dt),
        None => (None, out, format!("killed after {dt:.1} s\n{err}"), dt),
    }
}

/// Every number of a JSON value (serde_json cannot hold non-finite ones;
/// a `null` where a number belongs shows as a null in a numeric field).
fn nulls_in(v: &serde_json::Value, here: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Null => out.push(here.to_string()),
        serde_json::Value::Array(a) => {
            a.iter().enumerate().for_each(|(i, x)| nulls_in(x, &format!("{here}[{i}]"), out))
        }
        serde_json::Value::Object(m) => m.iter().for_each(|(k, x)| nulls_in(x, &format!("{here}.{k}"), out)),
        _ => {}
    }
}

/// Fields that may be null by the format (a failed layout of compare, an
/// infeasible plan's window, a failed run's summary, an order `check`
/// could not observe, a missing discretisation estimate).
fn null_allowed(path: &str) -> bool {
    path.ends_with("length_window_mm")
        || path.contains(".layouts[")
        || path == ".summary"
        || path.starts_with(".discretisation.observed_order.")
        || path == ".accuracy.estimate"
}

/// The checks from outside of one case text, in `work` (a scratch folder
/// with a `frames` link to the corpus's).
pub fn check_subprocess(bin: &Path, text: &str, work: &Path, which: u64, mem_mb: u64) -> Finding {
    let case = work.join("case.toml");
    if std::fs::write(&case, text).is_err() {
        return None;
    }
    let mut cmds: Vec<Vec<String>> = vec![
        vec!["check".into(), "case.toml".into()],
        vec![
            "simulate".into(),
            "case.toml".into(),
            "--mode".into(),
            if which.is_multiple_of(2) { "mechanical" } else { "kinematic" }.into(),
        ],
    ];
    if which.is_multiple_of(5) {
        cmds.push(vec!["simulate".into(), "case.toml".into(), "--cycle".into()]);
    }
    if which.is_multiple_of(7) && text.contains("[plan]") {
        cmds.push(vec!["plan".into(), "case.toml".into(), "--threads".into(), "1".into()]);
    }
    for mut args in cmds {
        let out = work.join("out.json");
        let _ = std::fs::write(&out, "KEEP");
        args.push("--json".into());
        args.push("out.json".into());
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, stdout, stderr, dt) = run_bin(bin, &argv, work, mem_mb);
        let what = args[..args.len() - 2].join(" ");
        let Some(code) = code else {
            let first = stderr.lines().next().unwrap_or("").to_string();
            if dt > CASE_SECONDS {
                return Some(format!("timeout: `{what}` over {CASE_SECONDS} s"));
            }
            return Some(format!("signal: `{what}` ({first})"));
        };
        if dt > CASE_SECONDS {
            return Some(format!("slow: `{what}` took {dt:.1} s"));
        }
        if stderr.contains("panicked") || stderr.contains("memory allocation") {
            return Some(format!(
                "panic: `{what}`: {}",
                stderr.lines().find(|l| l.contains("panicked") || l.contains("memory")).unwrap_or("")
            ));
        }
        let written = std::fs::read_to_string(&out).unwrap_or_default();
        let leftovers: Vec<String> = std::fs::read_dir(work)
            .map(|rd| rd.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect())
            .unwrap_or_default();
        if let Some(l) = leftovers.iter().find(|n| n.contains(".tmp-")) {
            return Some(format!("temporary file left: `{what}`: {l}"));
        }
        match code {
            0 | 1 => {
                if written == "KEEP" {
                    return Some(format!("exit {code} without writing the JSON: `{what}`"));
                }
                let v: serde_json::Value = match serde_json::from_str(&written) {
                    Ok(v) => v,
                    Err(e) => return Some(format!("exit {code} with unparsable JSON: `{what}`: {e}")),
                };
                let mut nulls = Vec::new();
                nulls_in(&v, "", &mut nulls);
                if code == 0 {
                    if let Some(n) = nulls.iter().find(|n| !null_allowed(n)) {
                        return Some(format!("null with exit 0: `{what}`: {n}"));
                    }
                    let table = String::from_utf8_lossy(&stdout);
                    if table
                        .split(|c: char| c.is_whitespace() || c == ',')
                        .any(|t| t == "NaN" || t == "inf" || t == "-inf")
                    {
                        return Some(format!("NaN or inf in the table with exit 0: `{what}`"));
                    }
                    if args[0] == "simulate" && v["status"] != "converged" {
                        return Some(format!("exit 0 with status {}: `{what}`", v["status"]));
                    }
                } else if args[0] == "simulate" {
                    if v["status"] == "converged" && v["summary"].is_object() {
                        return Some(format!("exit 1 with a converged summary: `{what}`"));
                    }
                    if !args.contains(&"--cycle".to_string()) && v["frames"].as_array().is_some_and(|f| !f.is_empty()) {
                        return Some(format!("exit 1 with frames: `{what}`"));
                    }
                }
            }
            2..=4 => {
                if written != "KEEP" {
                    return Some(format!("exit {code} but the output was touched: `{what}`"));
                }
                if !stderr.starts_with("error: ") {
                    return Some(format!("exit {code} without an error heading: `{what}`"));
                }
                if leftovers.iter().any(|n| n != "case.toml" && n != "out.json" && n != "frames") {
                    return Some(format!("exit {code} left a file: `{what}`: {leftovers:?}"));
                }
            }
            c => return Some(format!("exit code {c}: `{what}`: {}", stderr.lines().next().unwrap_or(""))),
        }
    }
    None
}

/// Settings of a campaign.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Cases to run (0: until `seconds`).
    pub cases: u64,
    /// Wall-time budget, s (0: until `cases`).
    pub seconds: f64,
    /// Seed.
    pub seed: u64,
    /// Worker processes.
    pub workers: usize,
    /// Where failing inputs go.
    pub out: PathBuf,
    /// The chordplan binary.
    pub bin: PathBuf,
    /// Every M-th case also runs the binary.
    pub subprocess_every: u64,
    /// Every P-th case also plans in-process.
    pub plan_every: u64,
    /// Every C-th case also runs a cycle in-process.
    pub cycle_every: u64,
    /// Address-space limit of workers and subprocesses, MiB (0: none).
    pub mem_mb: u64,
    /// Peak RSS per case above which a case is a finding, MiB.
    pub rss_mb: u64,
    /// The corpus folder.
    pub corpus: PathBuf,
}

fn parse_args() -> (Settings, Option<usize>) {
    let exe = std::env::current_exe().unwrap_or_default();
    // target/release/examples/fuzz -> target/release/chordplan
    let bin = exe.parent().and_then(|p| p.parent()).map(|p| p.join("chordplan")).unwrap_or_default();
    let mut s = Settings {
        cases: 1000,
        seconds: 0.0,
        seed: 1,
        workers: 2,
        out: PathBuf::from("fuzz-failures"),
        bin,
        subprocess_every: 25,
        plan_every: 500,
        cycle_every: 50,
        mem_mb: 4096,
        rss_mb: 1024,
        corpus: PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/problems")),
    };
    let mut worker = None;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        let v = args.get(i + 1).cloned().unwrap_or_default();
        let num = || v.parse::<f64>().unwrap_or(0.0);
        match args[i].as_str() {
            "--cases" => s.cases = num() as u64,
            "--seconds" => s.seconds = num(),
            "--seed" => s.seed = num() as u64,
            "--workers" => s.workers = (num() as usize).max(1),
            "--out" => s.out = PathBuf::from(&v),
            "--bin" => s.bin = PathBuf::from(&v),
            "--subprocess-every" => s.subprocess_every = num() as u64,
            "--plan-every" => s.plan_every = num() as u64,
            "--cycle-every" => s.cycle_every = num() as u64,
            "--mem-mb" => s.mem_mb = num() as u64,
            "--rss-mb" => s.rss_mb = num() as u64,
            "--corpus" => s.corpus = PathBuf::from(&v),
            "--worker" => worker = Some(num() as usize),
            "--dump" => {
                let c = corpus(&s.corpus);
                let (from, text) = make_case(&c, s.seed, num() as u64);
                eprintln!("from problems/{from}");
                print!("{text}");
                std::process::exit(0);
            }
            "--help" | "-h" => {
                println!("{}", include_str!("fuzz.rs").lines().take(8).collect::<Vec<_>>().join("\n"));
                std::process::exit(0);
            }
            other => {
                eprintln!("unknown argument {other}");
                std::process::exit(2);
            }
        }
        i += 2;
    }
    (s, worker)
}

/// Peak RSS of this process since the last reset, MiB (Linux).
fn peak_rss_mb() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|k| k.parse::<u64>().ok())
        .map_or(0, |kb| kb >> 10)
}

fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// The scratch folder of a worker (with `frames` linking to the corpus's).
fn work_dir(s: &Settings, id: usize) -> PathBuf {
    let d = std::env::temp_dir().join(format!("chordplan-fuzz-{}-{id}", std::process::id()));
    let _ = std::fs::create_dir_all(&d);
    #[cfg(unix)]
    {
        let _ = std::os::unix::fs::symlink(s.corpus.join("frames"), d.join("frames"));
    }
    d
}

/// Runs one case fully (in-process and, when its turn, from outside).
pub fn run_case(s: &Settings, corpus: &[(String, String)], i: u64, work: &Path) -> Finding {
    let (_, text) = make_case(corpus, s.seed, i);
    let extra = Extra {
        cycle: s.cycle_every > 0 && i.is_multiple_of(s.cycle_every),
        plan: s.plan_every > 0 && i.is_multiple_of(s.plan_every),
    };
    reset_peak_rss();
    if let Some(f) = check_in_process(&text, &s.corpus, extra) {
        return Some(f);
    }
    let rss = peak_rss_mb();
    if s.rss_mb > 0 && rss > s.rss_mb {
        return Some(format!("memory: peak RSS {rss} MiB"));
    }
    if s.subprocess_every > 0 && i.is_multiple_of(s.subprocess_every) {
        return check_subprocess(&s.bin, &text, work, i / s.subprocess_every, s.mem_mb);
    }
    None
}

/// Worker: reads case indices from stdin, answers `ok I` or `fail I REASON`.
fn worker_main(s: &Settings, id: usize) {
    let corpus = corpus(&s.corpus);
    let work = work_dir(s, id);
    // Panics are findings, reported by the parent: no message on stderr.
    std::panic::set_hook(Box::new(|_| {}));
    let stdin = std::io::stdin();
    let mut out = std::io::stdout();
    for line in stdin.lock().lines() {
        let Ok(line) = line else { break };
        let Ok(i) = line.trim().parse::<u64>() else { continue };
        let f = run_case(s, &corpus, i, &work);
        let msg = match f {
            None => format!("ok {i}\n"),
            Some(r) => format!("fail {i} {}\n", r.replace('\n', " ")),
        };
        if out.write_all(msg.as_bytes()).and_then(|_| out.flush()).is_err() {
            break;
        }
    }
    let _ = std::fs::remove_dir_all(&work);
}

/// A running worker process.
struct Worker {
    child: std::process::Child,
    tx: std::process::ChildStdin,
    rx: mpsc::Receiver<String>,
}

fn spawn_worker(s: &Settings, id: usize) -> Option<Worker> {
    let exe = std::env::current_exe().ok()?;
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    args.extend(["--worker".into(), id.to_string()]);
    let prlimit = Path::new("/usr/bin/prlimit");
    let mut cmd = if s.mem_mb > 0 && prlimit.exists() {
        let mut c = Command::new(prlimit);
        c.arg(format!("--as={}", s.mem_mb << 20)).arg("--").arg(exe);
        c
    } else {
        Command::new(exe)
    };
    let mut child = cmd.args(&args).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::null()).spawn().ok()?;
    let tx = child.stdin.take()?;
    let so = child.stdout.take()?;
    let (stx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for l in BufReader::new(so).lines() {
            let Ok(l) = l else { break };
            if stx.send(l).is_err() {
                break;
            }
        }
    });
    Some(Worker { child, tx, rx })
}

/// Saves a failing input with its reason.
fn save(s: &Settings, corpus: &[(String, String)], i: u64, reason: &str) {
    let _ = std::fs::create_dir_all(&s.out);
    let (from, text) = make_case(corpus, s.seed, i);
    let slug: String = reason.chars().take(40).map(|c| if c.is_ascii_alphanumeric() { c } else { '-' }).collect();
    let base = s.out.join(format!("seed{}-case{i}-{slug}", s.seed));
    let _ = std::fs::write(base.with_extension("toml"), &text);
    let _ = std::fs::write(
        base.with_extension("txt"),
        format!("case {i} of seed {} (from problems/{from})\nreason: {reason}\n", s.seed),
    );
}

/// Counts of a campaign.
#[derive(Debug, Default, Clone)]
pub struct Tally {
    /// Cases run.
    pub cases: u64,
    /// Findings (any reason).
    pub failures: u64,
    /// Findings by reason class (the text before the first `:`).
    pub by_class: std::collections::BTreeMap<String, u64>,
}

fn main() {
    let (s, worker) = parse_args();
    if let Some(id) = worker {
        worker_main(&s, id);
        return;
    }
    let corpus = corpus(&s.corpus);
    if corpus.is_empty() {
        eprintln!("no corpus in {}", s.corpus.display());
        std::process::exit(2);
    }
    if !s.bin.exists() {
        eprintln!("no chordplan binary at {} (cargo build --release first, or --bin)", s.bin.display());
        std::process::exit(2);
    }
    let t0 = Instant::now();
    let (tx, rx) = mpsc::channel::<(u64, Option<String>)>();
    let next = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
    let mut handles = Vec::new();
    for id in 0..s.workers {
        let (s, tx, next) = (s.clone(), tx.clone(), next.clone());
        handles.push(std::thread::spawn(move || {
            let mut w = spawn_worker(&s, id);
            loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let done_cases = s.cases > 0 && i >= s.cases;
                let done_time = s.seconds > 0.0 && t0.elapsed().as_secs_f64() > s.seconds;
                if done_cases || done_time {
                    break;
                }
                let Some(wk) = w.as_mut() else { break };
                if writeln!(wk.tx, "{i}").and_then(|_| wk.tx.flush()).is_err() {
                    let _ = tx.send((i, Some("worker died before the case".into())));
                    w = spawn_worker(&s, id);
                    continue;
                }
                // Allow the subprocess checks their own 10 s each.
                let budget = Duration::from_secs_f64(CASE_SECONDS * 6.0 + 5.0);
                match wk.rx.recv_timeout(budget) {
                    Ok(line) => {
                        let f =
                            line.strip_prefix("fail ").and_then(|r| r.split_once(' ')).map(|(_, why)| why.to_string());
                        let _ = tx.send((i, f));
                    }
                    Err(e) => {
                        let _ = wk.child.kill();
                        let st = wk.child.wait().ok();
                        let why = match e {
                            mpsc::RecvTimeoutError::Timeout => {
                                format!("timeout: in-process case over {:.0} s", budget.as_secs_f64())
                            }
                            mpsc::RecvTimeoutError::Disconnected => {
                                #[cfg(unix)]
                                let sig = st.and_then(|s| std::os::unix::process::ExitStatusExt::signal(&s));
                                #[cfg(not(unix))]
                                let sig: Option<i32> = None;
                                format!("crash: worker died (signal {sig:?}; an abort is usually a failed allocation)")
                            }
                        };
                        let _ = tx.send((i, Some(why)));
                        w = spawn_worker(&s, id);
                    }
                }
            }
            if let Some(mut wk) = w {
                drop(wk.tx);
                let _ = wk.child.wait();
            }
        }));
    }
    drop(tx);
    let mut tally = Tally::default();
    let mut last = Instant::now();
    for (i, f) in rx {
        tally.cases += 1;
        if let Some(why) = f {
            tally.failures += 1;
            let class = why.split(':').next().unwrap_or("").to_string();
            *tally.by_class.entry(class).or_default() += 1;
            save(&s, &corpus, i, &why);
            eprintln!("case {i}: {why}");
        }
        if last.elapsed().as_secs() >= 30 {
            last = Instant::now();
            eprintln!(
                "{} cases, {} findings, {:.0} s ({:.0} cases/s)",
                tally.cases,
                tally.failures,
                t0.elapsed().as_secs_f64(),
                tally.cases as f64 / t0.elapsed().as_secs_f64()
            );
        }
    }
    for h in handles {
        let _ = h.join();
    }
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "fuzz: seed {}, {} cases in {:.1} s ({:.0} cases/s), {} findings {:?}; inputs saved in {}",
        s.seed,
        tally.cases,
        dt,
        tally.cases as f64 / dt.max(1e-9),
        tally.failures,
        tally.by_class,
        s.out.display()
    );
    if tally.failures > 0 {
        std::process::exit(1);
    }
}
