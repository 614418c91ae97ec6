//! Command-line conventions and outputs, from outside (issues 10 and 11):
//! exit codes and headings, `-`, a closed stdout, outputs checked before
//! any work, devices and FIFOs never replaced, no temporary file left by a
//! kill, identical bytes at 1 and 2 threads, completions, man page.

mod common;

use common::*;
use std::path::Path;
use std::process::{Command, Stdio};

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A valve whose posterior leaflet no chorda holds: the mechanical solve
/// ends as a flail (a negative result, exit 1).
fn flail_case(dir: &Path) -> std::path::PathBuf {
    let text = format!(
        "{VALVE}[[chorda]]\nname = \"A\"\nkind = \"marginal\"\nsegments = [[\"PMA\", \"AL:10\"]]\ncross_section_mm2 = 0.4\n"
    );
    let p = dir.join("flail.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn exit_codes_and_headings_tell_the_four_failures_apart() {
    let dir = scratch("outputs_codes");
    let intact = problems().join("intact.toml");
    let intact = intact.to_str().unwrap();
    // 3: an input file that cannot be read (missing, a folder).
    for input in ["/nonexistent/case.toml", dir.to_str().unwrap()] {
        let o = run(&["check", input]);
        assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
        assert!(stderr(&o).starts_with("error: cannot read input\n"), "{}", stderr(&o));
    }
    // 4: an output that cannot be written (missing folder), before any work.
    let o = run(&["simulate", intact, "--json", "/nonexistent/dir/out.json"]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("error: cannot write output\n"), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "work was done before the output was refused");
    // 2: invalid content (a layouts file), with its own heading.
    let bad = dir.join("bad-layouts.toml");
    std::fs::write(
        &bad,
        "[[layout]]\nname = \"x\"\nneochordae = [{ anchor = \"PMX\", attach = \"PL:8\", length_mm = 19.5 }]\n",
    )
    .unwrap();
    let o = run(&["compare", intact, bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("error: invalid layouts file\n"), "{}", stderr(&o));
    // 1: a negative result, the JSON still written with its status and no
    // number that was not computed.
    let flail = flail_case(&dir);
    let out = dir.join("flail.json");
    let o = run(&["simulate", flail.to_str().unwrap(), "--json", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "flail");
    assert!(v["frames"].as_array().unwrap().is_empty());
    assert!(v["summary"].is_null());
    assert!(v.get("residual_n").is_none_or(|r| r.is_f64()), "residual must be a number or absent: {v}");
}

#[test]
fn a_closed_stdout_ends_quietly() {
    let case = problems().join("regurgitation-pl.toml");
    let dir = scratch("outputs_pipe");
    let lay = dir.join("layouts.toml");
    std::fs::write(
        &lay,
        "[[layout]]\nname = \"one\"\nneochordae = [{ anchor = \"PMP\", attach = \"PL:8\", length_mm = 19.5 }]\n",
    )
    .unwrap();
    for args in [
        vec!["compare", case.to_str().unwrap(), lay.to_str().unwrap()],
        vec!["check", case.to_str().unwrap(), "--json", "-"],
        vec!["completions", "bash"],
    ] {
        let mut child = Command::new(bin()).args(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        // `| head -0`: the reader goes away before anything is written.
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked") && !stderr(&o).contains("Broken pipe"), "{}", stderr(&o));
    }
}

#[test]
fn dash_is_handled_or_refused_for_every_output() {
    let dir = scratch("outputs_dash");
    let intact = problems().join("intact.toml");
    let intact = intact.to_str().unwrap();
    // A single file output on stdout: that and nothing else.
    let o = run(&["simulate", intact, "--svg", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.trim_start().starts_with("<svg") || text.starts_with("<?xml"), "{}", &text[..text.len().min(200)]);
    assert!(!text.contains("peak ") || text.trim_end().ends_with("</svg>"), "a table after the SVG");
    // Two outputs on stdout: refused.
    let o = run(&["simulate", intact, "--svg", "-", "--json", "-"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    // A folder output cannot be stdout, and no folder named `-` appears.
    let o = Command::new(bin()).args(["simulate", intact, "--cycle", "--svg", "-"]).current_dir(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!dir.join("-").exists());
    let o = Command::new(bin()).args(["simulate", intact, "--cycle", "--csv", "-"]).current_dir(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.join("-").exists());
    // An output that is an input is refused.
    let copy = dir.join("case.toml");
    std::fs::copy(problems().join("intact.toml"), &copy).unwrap();
    let before = std::fs::read(&copy).unwrap();
    let o = run(&["check", copy.to_str().unwrap(), "--json", copy.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(&copy).unwrap(), before);
}

#[test]
fn bounds_on_the_command_line() {
    let intact = problems().join("intact.toml");
    let intact = intact.to_str().unwrap();
    let plan = problems().join("regurgitation-pl.toml");
    let t0 = std::time::Instant::now();
    for args in [
        vec!["plan", plan.to_str().unwrap(), "--top", "0"],
        vec!["plan", plan.to_str().unwrap(), "--threads", "100000"],
        vec!["plan", plan.to_str().unwrap(), "--threads", "0"],
        vec!["simulate", intact, "--cycle", "--dt-ms", "1e-6"],
        vec!["simulate", intact, "--cycle", "--dt-ms", "nan"],
        vec!["simulate", intact, "--cycle", "--dt-ms", "0.01"],
        vec!["simulate", intact, "--cycle", "--every", "0"],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    assert!(t0.elapsed().as_secs_f64() < 5.0, "refusals must come before any work");
    let o = run(&["--version"]);
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("chordplan "));
    // --quiet: files and the exit code only.
    let o = run(&["check", intact, "--quiet"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(o.stdout.is_empty() && o.stderr.is_empty());
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_written_to_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let intact = problems().join("intact.toml");
    let intact = intact.to_str().unwrap();
    let o = run(&["check", intact, "--json", "/dev/null"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    // A FIFO with no reader is refused at once instead of hanging.
    let dir = scratch("outputs_fifo");
    let fifo = dir.join("pipe");
    let made = Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
    if !made {
        return;
    }
    let t0 = std::time::Instant::now();
    let o = run(&["check", intact, "--json", fifo.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(t0.elapsed().as_secs_f64() < 5.0);
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    // With a reader, it gets the JSON.
    let f2 = fifo.clone();
    let reader = std::thread::spawn(move || std::fs::read_to_string(&f2).unwrap());
    std::thread::sleep(std::time::Duration::from_millis(200));
    let o = run(&["check", intact, "--json", fifo.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let got = reader.join().unwrap();
    let v: serde_json::Value = serde_json::from_str(&got).unwrap();
    assert_eq!(v["status"], "valid");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[cfg(unix)]
#[test]
fn a_kill_leaves_no_temporary_file_and_no_half_file() {
    let dir = scratch("outputs_kill");
    let case = problems().join("cascade-disease.toml");
    let out = dir.join("cycle.json");
    let mut kills = 0;
    for k in 0..30u64 {
        let mut child = Command::new(bin())
            .args(["simulate", case.to_str().unwrap(), "--cycle", "--json", out.to_str().unwrap(), "--quiet"])
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(5 + (k * 7) % 60));
        if child.kill().is_ok() {
            kills += 1;
        }
        let _ = child.wait();
        let names: Vec<String> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        assert!(names.iter().all(|n| n == "cycle.json"), "left behind: {names:?}");
        if out.exists() {
            let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
            assert!(v["status"].is_string(), "a half-written file");
        }
    }
    assert!(kills > 0);
}

/// A JSON document with its timing fields removed.
fn without_timing(bytes: &[u8]) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.remove("elapsed_s");
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v: serde_json::Value = serde_json::from_slice(bytes).expect("JSON");
    strip(&mut v);
    v
}

#[test]
fn identical_bytes_at_one_and_two_threads_and_on_repeat() {
    let dir = scratch("outputs_determinism");
    // A smaller plan than the problem's (one neochord) keeps the test fast.
    let text = std::fs::read_to_string(problems().join("regurgitation-pl.toml")).unwrap();
    let text = text.replace("max_neochordae = 2", "max_neochordae = 1");
    let case = dir.join("plan.toml");
    std::fs::write(&case, &text).unwrap();
    let case = case.to_str().unwrap();
    let lay = dir.join("layouts.toml");
    std::fs::write(
        &lay,
        "[[layout]]\nname = \"a\"\nneochordae = [{ anchor = \"PMP\", attach = \"PL:8\", length_mm = 19.5 }]\n\
         [[layout]]\nname = \"b\"\nneochordae = [{ anchor = \"PMP\", attach = \"PL:7\", length_mm = 18.0 }]\n\
         [[layout]]\nname = \"c\"\nneochordae = [{ anchor = \"PMA\", attach = \"AL:10\", length_mm = 16.0 }]\n",
    )
    .unwrap();
    let lay = lay.to_str().unwrap();
    let cycle_case = problems().join("cascade-disease.toml");
    let runs: Vec<(&str, Vec<&str>)> = vec![
        ("plan", vec!["plan", case, "--json", "-", "--threads"]),
        ("compare", vec!["compare", case, lay, "--json", "-", "--threads"]),
        ("cycle", vec!["simulate", cycle_case.to_str().unwrap(), "--cycle", "--every", "10", "--json", "-"]),
    ];
    for (what, args) in runs {
        let mut docs = Vec::new();
        for threads in ["1", "2", "2"] {
            let mut a = args.clone();
            if a.last() == Some(&"--threads") {
                a.push(threads);
            }
            let o = run(&a);
            assert!(matches!(o.status.code(), Some(0 | 1)), "{what}: {}", stderr(&o));
            docs.push(without_timing(&o.stdout));
        }
        assert_eq!(docs[0], docs[1], "{what}: 1 and 2 threads differ");
        assert_eq!(docs[1], docs[2], "{what}: two runs differ");
    }
}

#[test]
fn completions_and_man_page_come_from_the_clap_definitions() {
    let o = run(&["completions", "bash"]);
    assert_eq!(o.status.code(), Some(0));
    let s = String::from_utf8_lossy(&o.stdout);
    for sub in ["check", "simulate", "plan", "compare", "bench", "motion"] {
        assert!(s.contains(sub), "bash completion lacks {sub}");
    }
    assert!(s.contains("--dt-ms") && s.contains("--quiet"));
    let o = run(&["man"]);
    assert_eq!(o.status.code(), Some(0));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.starts_with(".ie") || s.contains(".TH chordplan"), "{}", &s[..s.len().min(200)]);
    for sub in ["check", "simulate", "plan", "compare"] {
        assert!(s.contains(sub), "man page lacks {sub}");
    }
    let dir = scratch("outputs_man");
    let o = run(&["man", "--dir", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(dir.join("chordplan.1").exists() && dir.join("chordplan-simulate.1").exists());
}

/// The README's promise for every command: exit 1 still writes the JSON,
/// with its status and no number it did not compute. Here for `plan` when
/// the valve without neochordae does not solve (soft leaflets stall the
/// pressure continuation; should the solver learn to solve this valve, the
/// premise is gone and the test says so by skipping the plan check).
#[test]
fn plan_writes_its_json_when_the_base_valve_does_not_solve() {
    let dir = scratch("outputs_plan_base");
    let text = std::fs::read_to_string(problems().join("regurgitation-pl.toml")).unwrap();
    let case = dir.join("soft.toml");
    std::fs::write(&case, text.replace("modulus_mpa = 6.0", "modulus_mpa = 0.1")).unwrap();
    let case = case.to_str().unwrap();
    let sim = run(&["simulate", case, "--json", "-"]);
    let v: serde_json::Value = serde_json::from_slice(&sim.stdout).unwrap();
    if v["status"] != "not_converged" {
        eprintln!("premise gone: the soft valve now solves ({})", v["status"]);
        return;
    }
    assert_eq!(sim.status.code(), Some(1));
    let out = dir.join("plan.json");
    let o = run(&["plan", case, "--json", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "not_converged");
    assert!(v["detail"].as_str().unwrap().contains("does not solve"));
    assert!(v["plans"].as_array().unwrap().is_empty());
}

/// `report` takes the Monte Carlo options of `plan`: the page states the
/// sample count and seed it was made with.
#[test]
fn report_takes_the_monte_carlo_options() {
    let dir = scratch("report_mc");
    let page = dir.join("s.html");
    // The options are the subject, and the page's exit 0 needs a plan that
    // qualifies: on the converged rods no layout of this valve meets the limits.
    let case = links_copy(&problems().join("seagull-plan.toml"), &dir);
    let o = run(&["report", case.to_str().unwrap(), "--samples", "50", "--seed", "9", "-o", page.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("50 samples (seed 9)"), "the page does not name its Monte Carlo");
    let bad = run(&["report", case.to_str().unwrap(), "--samples", "100001", "-o", page.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
}
