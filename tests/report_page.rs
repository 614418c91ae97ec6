//! `chordplan report` in a real headless browser (Debian's chromium; `.ci/run`
//! installs it when missing, and this test fails rather than skip without
//! it): the page is self-contained, loads without console errors, shows the
//! plan table and the pictures, and a screenshot is taken.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

fn chromium() -> PathBuf {
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if let Ok(out) = Command::new("sh").args(["-c", &format!("command -v {name}")]).output()
            && out.status.success()
        {
            return PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
        }
    }
    panic!("no chromium on PATH: install it (`apt-get update && apt-get install -y chromium`; .ci/run does)");
}

/// Runs headless chromium on `page` with `extra` arguments; returns
/// (stdout, stderr).
fn browse(page: &Path, profile: &Path, extra: &[&str]) -> (String, String) {
    let url = format!("file://{}", page.display());
    let mut args = vec![
        "120".to_string(),
        chromium().display().to_string(),
        "--headless".into(),
        "--no-sandbox".into(),
        "--disable-gpu".into(),
        "--disable-background-networking".into(),
        "--disable-component-update".into(),
        "--disable-sync".into(),
        "--no-first-run".into(),
        "--enable-logging=stderr".into(),
        // Console messages go to the log as INFO:CONSOLE lines.
        "--log-level=0".into(),
        format!("--user-data-dir={}", profile.display()),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    args.push(url);
    let out = Command::new("timeout").args(&args).output().expect("run chromium");
    assert!(out.status.success(), "chromium failed: {}", String::from_utf8_lossy(&out.stderr));
    (String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Console messages and failed loads in chromium's log.
fn page_errors(log: &str) -> Vec<&str> {
    log.lines()
        .filter(|l| {
            l.contains("CONSOLE") || l.contains("Uncaught") || l.contains("Failed to load") || l.contains("net::ERR")
        })
        .collect()
}

#[test]
fn report_page_in_a_headless_browser() {
    let dir = scratch("report-page");
    let page = dir.join("report.html");
    let valve = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/broken-marginal-al.toml");
    // The page needs qualifying plans and is checked for the links' caveat:
    // on the converged rods no layout of this valve meets the limits.
    let case = links_copy(&valve, &dir);
    let r = run(&["report", case.to_str().unwrap(), "-o", page.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let html = std::fs::read_to_string(&page).unwrap();

    // On the default converged rods the page is written (exit 1 while no
    // plan qualifies) and carries no discretisation caveat.
    let rods = dir.join("rods.html");
    let r = run(&["report", valve.to_str().unwrap(), "-o", rods.to_str().unwrap()]);
    assert!(matches!(r.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&r.stderr));
    let rods = std::fs::read_to_string(&rods).unwrap();
    assert!(rods.contains("id=\"plan-table\"") && !rods.contains("class=\"caveat\""));

    // The console check can fail: a page that logs an error is caught.
    let bad = dir.join("bad.html");
    std::fs::write(&bad, "<html><body><script>console.error('boom')</script></body></html>").unwrap();
    let (_, log) = browse(&bad, &dir.join("profile-bad"), &["--dump-dom"]);
    assert!(page_errors(&log).iter().any(|l| l.contains("boom")), "console messages not seen: {log}");

    // Self-contained: no script, stylesheet link, image source or URL to
    // fetch (the SVG namespace is a name, not a request).
    for bad in ["<script", "<link", " src=", "@import", "https://"] {
        assert!(!html.contains(bad), "page contains {bad}");
    }
    assert_eq!(html.matches("url(").count(), html.matches("url(#").count(), "only in-page url(#id) references");
    assert!(html.replace("http://www.w3.org/2000/svg", "").find("http://").is_none(), "a URL in the page");

    // The DOM as the browser built it.
    let (dom, log) = browse(&page, &dir.join("profile-dom"), &["--dump-dom"]);
    assert!(page_errors(&log).is_empty(), "console errors: {:?}", page_errors(&log));
    assert!(dom.contains("id=\"plan-table\""), "no plan table in the DOM");
    let rows = dom.matches("<tr class=\"plan").count();
    assert!(rows >= 2, "{rows} plan rows");
    assert!(dom.contains("PMP&gt;AL:") || dom.contains("PMP>AL:"), "the best layout in the table");
    // Pictures: without repair, the best plans, the margin forces, the cycle.
    let svgs = dom.matches("<svg").count();
    assert!(svgs >= 5, "{svgs} pictures");
    for section in ["id=\"case\"", "id=\"pictures\"", "id=\"margin\"", "id=\"cycle\""] {
        assert!(dom.contains(section), "no {section}");
    }
    assert!(!dom.contains("no picture"), "a picture is missing");
    // The paper's 10/8 links overstate coaptation on this valve: the page
    // says so before the plans.
    let caveat = dom.find("class=\"caveat\"").expect("no caveat on a 10/8-link valve");
    assert!(caveat < dom.find("id=\"plan-table\"").unwrap() && dom[caveat..].contains("coaptation error"));

    // A screenshot, kept under the target dir for a look.
    let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report-page.png");
    let _ = std::fs::remove_file(&shot);
    let (_, log) = browse(
        &page,
        &dir.join("profile-shot"),
        &[&format!("--screenshot={}", shot.display()), "--window-size=1280,3200", "--hide-scrollbars"],
    );
    assert!(page_errors(&log).is_empty(), "console errors: {:?}", page_errors(&log));
    let png = std::fs::read(&shot).expect("screenshot written");
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 20_000, "{} bytes", png.len());
}

#[test]
fn report_refuses_stdout_and_bad_cases() {
    let case = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/intact.toml");
    let r = run(&["report", case.to_str().unwrap(), "-o", "-"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--out FILE.html"));
}
