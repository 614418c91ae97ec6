//! The user documentation against the code, from outside: every key the case
//! schema accepts is in a `docs/case-format.md` table and every key there is
//! accepted (the schema's own "expected one of" lists, drawn out by an
//! unknown key in each table); every TOML example there passes `check` (or
//! `compare`, for a layouts file); every error message it shows is the one
//! the binary prints; every JSON field a command writes is in a
//! `docs/outputs.md` table, every documented field is written by some run,
//! and every field documented as "always" present is present.

mod common;

use common::*;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Output;

/// The bogus key injected into each table.
const BOGUS: &str = "zz_undocumented";

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn doc(name: &str) -> String {
    std::fs::read_to_string(repo().join("docs").join(name)).unwrap_or_else(|e| panic!("docs/{name}: {e}"))
}

fn problem(name: &str) -> String {
    std::fs::read_to_string(repo().join("problems").join(name)).unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Runs the binary in `dir`.
fn run_in(dir: &Path, args: &[&str]) -> Output {
    std::process::Command::new(bin()).current_dir(dir).args(args).output().expect("run chordplan")
}

/// The words in backticks of a string, in order.
fn backticked(s: &str) -> Vec<String> {
    s.split('`').skip(1).step_by(2).map(str::to_string).collect()
}

/// The rows (cells, header and separator skipped) of every table that
/// follows a `<!-- KIND: ID -->` marker, by ID.
fn marked_tables(doc: &str, kind: &str) -> BTreeMap<String, Vec<Vec<String>>> {
    let lines: Vec<&str> = doc.lines().collect();
    let mut out = BTreeMap::new();
    let open = format!("<!-- {kind}: ");
    for (i, l) in lines.iter().enumerate() {
        let Some(id) = l.trim().strip_prefix(&open).and_then(|r| r.strip_suffix("-->")) else { continue };
        let mut rows = Vec::new();
        let mut j = i + 1;
        while j < lines.len() && !lines[j].starts_with('|') {
            j += 1;
        }
        for row in lines[j..].iter().take_while(|r| r.starts_with('|')).skip(2) {
            let cells: Vec<String> = row.trim().trim_matches('|').split('|').map(|c| c.trim().to_string()).collect();
            rows.push(cells);
        }
        assert!(!rows.is_empty(), "the table after `{l}` is empty");
        assert!(out.insert(id.trim().to_string(), rows).is_none(), "two tables marked `{l}`");
    }
    out
}

/// (table id, file text) pairs.
type Injections = Vec<(&'static str, String)>;

/// Where an unknown key goes to test one table of the case format, as
/// (table id, case text) or, for a layouts file, (table id, layouts text).
fn injections() -> (Injections, Injections) {
    let base = problem("regurgitation-pl.toml");
    let after = |header: &str, line: &str| {
        assert!(base.contains(header), "{header}");
        base.replacen(header, &format!("{header}{line}\n"), 1)
    };
    let bogus = format!("{BOGUS} = 1");
    let append = |t: &str| format!("{base}\n{t}\n");
    let cases = vec![
        ("root", format!("{bogus}\n{base}")),
        ("slice", after("[slice]\n", &bogus)),
        ("leaflet", after("[leaflet.AL]\n", &bogus)),
        ("chorda", after("[[chorda]]\n", &bogus)),
        (
            "chorda.five_element",
            append(&format!(
                "[[chorda]]\nname = \"zz\"\nkind = \"basal\"\nsegments = [[\"PMA\", \"AL:5\"]]\ncross_section_mm2 = 1.0\nlaw = \"five_element\"\nfive_element = {{ {bogus} }}"
            )),
        ),
        (
            "chorda.suture",
            append(&format!(
                "[[chorda]]\nname = \"zz\"\nkind = \"neochord\"\nsegments = [[\"PMP\", \"PL:8\"]]\nlength_mm = 16.0\nsuture = {{ {bogus} }}"
            )),
        ),
        ("pressure", after("[pressure]\n", &bogus)),
        ("circulation", append(&format!("[circulation]\n{bogus}"))),
        ("circulation.chamber", append(&format!("[circulation]\nlv = {{ {bogus} }}"))),
        ("circulation.valve", append(&format!("[circulation]\nmitral = {{ {bogus} }}"))),
        ("circulation.vessel", append(&format!("[circulation]\nsystemic_artery = {{ {bogus} }}"))),
        ("load_case", append(&format!("[[load_case]]\n{bogus}"))),
        ("motion", append(&format!("[motion]\n{bogus}"))),
        ("motion.track", append(&format!("[motion.track.PMA]\n{bogus}"))),
        ("plan", after("[plan]\n", &bogus)),
        ("plan.weights", after("[plan]\n", &format!("weights = {{ {bogus} }}"))),
        ("plan.suture", base.replacen("suture = { diameter_mm", &format!("suture = {{ {bogus}, diameter_mm"), 1)),
        ("uncertainty", append(&format!("[uncertainty]\n{bogus}"))),
        ("expected", after("[expected]\n", &bogus)),
    ];
    let layouts = vec![
        ("layouts.layout", format!("[[layout]]\nname = \"a\"\n{bogus}\n")),
        ("layouts.neochord", format!("[[layout]]\nname = \"a\"\nneochordae = [{{ {bogus} }}]\n")),
    ];
    (cases, layouts)
}

/// The fields the schema lists for the unknown key in `stderr`.
fn expected_fields(id: &str, stderr: &str) -> BTreeSet<String> {
    let marker = format!("unknown field `{BOGUS}`");
    let at = stderr.find(&marker).unwrap_or_else(|| panic!("{id}: no unknown-field error for {BOGUS}:\n{stderr}"));
    let line = stderr[at + marker.len()..].lines().next().unwrap_or("");
    let line = line.split("; did you mean").next().unwrap();
    let fields: BTreeSet<String> = backticked(line).into_iter().collect();
    assert!(!fields.is_empty(), "{id}: no field list in {line:?}");
    fields
}

#[test]
fn every_key_the_schema_accepts_is_documented_and_no_other() {
    let reference = doc("case-format.md");
    let tables = marked_tables(&reference, "keys");
    // A leaflet model key is documented with the model, in iga.md.
    let iga = doc("iga.md");
    let (cases, layouts) = injections();
    let ids: BTreeSet<&str> = cases.iter().chain(&layouts).map(|(id, _)| *id).collect();
    let documented_ids: BTreeSet<&str> = tables.keys().map(String::as_str).collect();
    assert_eq!(ids, documented_ids, "docs/case-format.md's key tables and the tables this test checks differ");
    let dir = scratch("docs_keys");
    let layouts_case = repo().join("problems/regurgitation-pl.toml");
    let mut problems = Vec::new();
    for (id, body, is_layouts) in
        cases.iter().map(|(i, t)| (*i, t, false)).chain(layouts.iter().map(|(i, t)| (*i, t, true)))
    {
        let o = if is_layouts {
            std::fs::write(dir.join("layouts.toml"), body).unwrap();
            run_in(&dir, &["compare", layouts_case.to_str().unwrap(), "layouts.toml"])
        } else {
            std::fs::write(dir.join("case.toml"), body).unwrap();
            run_in(&dir, &["check", "case.toml"])
        };
        assert_eq!(o.status.code(), Some(2), "{id}: an unknown key must be refused");
        let accepted = expected_fields(id, &text(&o.stderr));
        let listed: BTreeSet<String> = tables[id].iter().flat_map(|r| backticked(&r[0])).collect();
        for k in accepted.difference(&listed) {
            if !(id == "leaflet" && iga.contains(&format!("`{k}"))) {
                problems
                    .push(format!("[{id}] `{k}` is accepted by the schema but not in its docs/case-format.md table"));
            }
        }
        for k in listed.difference(&accepted) {
            problems.push(format!("[{id}] `{k}` is in docs/case-format.md but the schema does not accept it"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The TOML blocks of a Markdown text.
fn toml_blocks(doc: &str) -> Vec<String> {
    doc.split("```toml\n").skip(1).map(|b| b.split("```").next().unwrap().to_string()).collect()
}

#[test]
fn every_example_of_the_case_format_passes_check() {
    let blocks = toml_blocks(&doc("case-format.md"));
    assert!(blocks.len() >= 5, "docs/case-format.md has {} TOML blocks", blocks.len());
    let intact = problem("intact.toml");
    let dir = scratch("docs_examples");
    let regurgitation = repo().join("problems/regurgitation-pl.toml");
    let mut complete = 0;
    for (i, b) in blocks.iter().enumerate() {
        let first = b.lines().next().unwrap_or("");
        let o = if first.starts_with("format = 1") {
            complete += 1;
            std::fs::write(dir.join("case.toml"), b).unwrap();
            run_in(&dir, &["check", "case.toml"])
        } else if first.starts_with("# appended to problems/intact.toml") {
            std::fs::write(dir.join("case.toml"), format!("{intact}\n{b}")).unwrap();
            run_in(&dir, &["check", "case.toml"])
        } else if first.starts_with("# layouts file") {
            std::fs::write(dir.join("layouts.toml"), b).unwrap();
            run_in(&dir, &["compare", regurgitation.to_str().unwrap(), "layouts.toml"])
        } else {
            panic!(
                "TOML block {i} of docs/case-format.md starts with {first:?}: start it with `format = 1`, \
                 `# appended to problems/intact.toml` or `# layouts file` so that it is checked"
            );
        };
        assert_eq!(o.status.code(), Some(0), "TOML block {i} ({first}):\n{b}\n{}", text(&o.stderr));
    }
    assert!(complete >= 1, "docs/case-format.md has no complete example");
}

#[test]
fn the_error_messages_shown_are_the_real_ones() {
    let reference = doc("case-format.md");
    let base = problem("regurgitation-pl.toml");
    let mutations: [(&str, &str); 14] = [
        (
            "thickness_mm = 1.0\nmodulus_mpa = 6.0\n\n[leaflet.PL]",
            "thicknes_mm = 1.0\nmodulus_mpa = 6.0\n\n[leaflet.PL]",
        ),
        ("[pressure]", "[tissue]\nstate = \"disease\"\n\n[pressure]"),
        ("kind = \"strut\"", "kind = \"struts\""),
        ("links = 10", "links = \"ten\""),
        ("[papillary]\nPMA = [-4.0, -26.0]\nPMP = [8.0, -26.0]\n", ""),
        ("peak_mmhg = 110.0", "peak_mmhg = 500.0"),
        ("peak_mmhg = 110.0", "peak_mmhg = 14.7"),
        ("PMA = [-4.0, -26.0]", "PMA = [-4.0, nan]"),
        ("segments = [[\"PMA\", \"AL:10\"]]", "segments = [[\"PMA\", \"AL:12\"]]"),
        ("segments = [[\"PMA\", \"AL:10\"]]\ncross_section_mm2 = 0.4\n", "segments = [[\"PMA\", \"AL:10\"]]\n"),
        (
            "segments = [[\"PMP\", \"c\"], [\"c\", \"PL:2\"], [\"c\", \"PL:4\"]]",
            "segments = [[\"PMP\", \"c\"], [\"c\", \"PL:2\"], [\"c\", \"PL:4\"], [\"PL:2\", \"PMP\"]]",
        ),
        ("attach = [\"PL:5\"", "attach = [\"PL:0\""),
        ("attach = [\"PL:5\"", "attach = [\"PL:edge-30mm\""),
        ("anchor = [\"PMA\", \"PMP\"]", "anchor = [\"PMA\", \"PNP\"]"),
    ];
    let dir = scratch("docs_errors");
    for (from, to) in mutations {
        assert!(base.contains(from), "problems/regurgitation-pl.toml no longer contains {from:?}");
        std::fs::write(dir.join("case.toml"), base.replacen(from, to, 1)).unwrap();
        let o = run_in(&dir, &["check", "case.toml"]);
        assert_eq!(o.status.code(), Some(2), "{to:?} must be refused");
        let err = text(&o.stderr);
        assert!(err.starts_with("error: invalid case\n"), "{err}");
        for line in err.lines().skip(1) {
            assert!(reference.contains(line), "docs/case-format.md does not show the real message:\n{line}");
        }
    }
    std::fs::write(dir.join("case.toml"), base.replacen("peak_mmhg = 110.0", "peak_mmhg = 210.0", 1)).unwrap();
    let o = run_in(&dir, &["check", "case.toml"]);
    assert_eq!(o.status.code(), Some(0));
    let warning = text(&o.stderr);
    let line = warning.lines().next().expect("a warning");
    assert!(reference.contains(line), "docs/case-format.md does not show the real warning:\n{line}");
}

/// One documented field.
struct Field {
    presence: String,
    /// The table that documents the value's fields (a risk or frame object).
    sub: Option<&'static str>,
}

/// The documented fields of each `<!-- fields: ID -->` table, by path.
fn field_specs() -> BTreeMap<String, BTreeMap<String, Field>> {
    let mut out = BTreeMap::new();
    for (id, rows) in marked_tables(&doc("outputs.md"), "fields") {
        let mut fields = BTreeMap::new();
        for r in rows {
            assert!(r.len() >= 5, "fields: {id}: a row with {} cells: {r:?}", r.len());
            let sub = if r[1].contains("risk object") {
                Some("risk")
            } else if r[1].contains("frame object") {
                Some("frame")
            } else {
                None
            };
            let paths = backticked(&r[0]);
            assert!(!paths.is_empty(), "fields: {id}: a row without a field: {r:?}");
            for p in paths {
                fields.insert(p, Field { presence: r[3].clone(), sub });
            }
        }
        out.insert(id, fields);
    }
    out
}

/// Walks a real document against its table, recording the paths seen and
/// the problems found.
struct Walk<'a> {
    specs: &'a BTreeMap<String, BTreeMap<String, Field>>,
    seen: BTreeSet<(String, String)>,
    problems: BTreeSet<String>,
}

impl Walk<'_> {
    fn walk(&mut self, table: &str, prefix: &str, v: &Value, origin: &str) {
        let spec = &self.specs[table];
        match v {
            Value::Array(a) => {
                for el in a {
                    self.walk(table, &format!("{prefix}[]"), el, origin);
                }
            }
            Value::Object(m) => {
                // Fields documented as always present where this object is.
                for (p, f) in spec {
                    let (parent, key) = match p.rsplit_once('.') {
                        Some((a, b)) => (a, b),
                        None => ("", p.as_str()),
                    };
                    if parent == prefix && key != "*" && key != "**" && f.presence == "always" && !m.contains_key(key) {
                        self.problems.insert(format!("{origin}: `{p}` is documented as always present but is missing"));
                    }
                }
                let wildcard = !prefix.is_empty() && spec.keys().any(|p| p.starts_with(&format!("{prefix}.*")));
                for (k, child) in m {
                    let key = if wildcard { "*" } else { k.as_str() };
                    let p = if prefix.is_empty() { key.to_string() } else { format!("{prefix}.{key}") };
                    if spec.contains_key(&format!("{p}.**")) {
                        self.seen.insert((table.to_string(), format!("{p}.**")));
                        continue;
                    }
                    let deeper =
                        spec.keys().any(|d| d.starts_with(&format!("{p}.")) || d.starts_with(&format!("{p}[]")));
                    match spec.get(&p) {
                        None if !deeper => {
                            self.problems
                                .insert(format!("{origin}: `{p}` is written but not documented (fields: {table})"));
                        }
                        None => {}
                        Some(f) => {
                            self.seen.insert((table.to_string(), p.clone()));
                            if let Some(sub) = f.sub {
                                match child {
                                    Value::Array(a) => a.iter().for_each(|el| self.walk(sub, "", el, origin)),
                                    other => self.walk(sub, "", other, origin),
                                }
                                continue;
                            }
                        }
                    }
                    self.walk(table, &p, child, origin);
                }
            }
            _ => {}
        }
    }
}

/// A JSON document from stdout, with the expected exit code.
fn json_of(dir: &Path, args: &[&str], code: i32) -> Value {
    let o = run_in(dir, args);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {}", text(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{args:?}: {e}"))
}

#[test]
fn every_json_field_is_documented_and_every_documented_field_is_written() {
    let specs = field_specs();
    let expected: BTreeSet<&str> =
        ["check", "simulate", "frame", "risk", "cycle", "plan", "compare", "bench", "circulation", "motion"].into();
    assert_eq!(specs.keys().map(String::as_str).collect::<BTreeSet<_>>(), expected);
    let root = repo();
    let dir = scratch("docs_json");
    let intact = problem("intact.toml");
    // A case with every law, a cut and distance-from-edge names.
    let laws = format!(
        "{intact}\n[[chorda]]\nname = \"lin\"\nkind = \"basal\"\nsegments = [[\"PMP\", \"PL:3\"]]\ncross_section_mm2 = 1.0\n\
         law = \"linear\"\nstiffness_n_per_mm = 1.5\n\n[[chorda]]\nname = \"five\"\nkind = \"strut\"\nsegments = [[\"PMA\", \"AL:5\"]]\n\
         cross_section_mm2 = 1.5\nlaw = \"five_element\"\nfive_element = {{ ep = 0.92, e1 = 0.31, e2 = 0.28, eta1 = 32.2, eta2 = 1.84 }}\n\
         cut = [0]\n\n[plan]\nattach = [\"PL:edge\", \"PL:edge-4mm\"]\nanchor = [\"PMP\"]\n"
    );
    std::fs::write(dir.join("laws.toml"), laws).unwrap();
    let flail = problem("regurgitation-pl.toml").replacen(
        "name = \"P-basal\"\n",
        "name = \"P-basal\"\nstate = \"ruptured\"\n",
        1,
    );
    std::fs::write(dir.join("flail.toml"), flail).unwrap();
    std::fs::write(
        dir.join("layouts.toml"),
        "[[layout]]\nname = \"as it is\"\n\n[[layout]]\nname = \"P2\"\nneochordae = [{ anchor = \"PMP\", attach = \"PL:7\", length_mm = 16.9 }]\n",
    )
    .unwrap();
    let bench_dir = dir.join("bench");
    std::fs::create_dir_all(&bench_dir).unwrap();
    // Planning and the cascade on the link chain too: on the converged rods
    // (the default) no layout of these valves meets the limits and no chorda
    // ruptures, so the fields of feasible plans, windows and rupture events
    // are written only on the chain (issue 24).
    std::fs::write(bench_dir.join("seagull-plan.toml"), links_text(&problem("seagull-plan.toml"))).unwrap();
    for name in ["hypertensive-broken-marginal-pl", "seagull-plan", "cascade-disease"] {
        std::fs::write(dir.join(format!("{name}-links.toml")), links_text(&problem(&format!("{name}.toml")))).unwrap();
    }
    let p = |name: &str| root.join("problems").join(name).to_string_lossy().into_owned();
    let (hyp, seagull) =
        ("hypertensive-broken-marginal-pl-links.toml".to_string(), "seagull-plan-links.toml".to_string());
    let frames = root.join("problems/frames/echo-healthy.csv").to_string_lossy().into_owned();
    let runs: Vec<(&str, Vec<String>, i32)> = vec![
        ("check", vec!["check".into(), p("regurgitation-pl.toml")], 0),
        ("check", vec!["check".into(), "laws.toml".into()], 0),
        ("check", vec!["check".into(), p("intact-iga.toml")], 0),
        ("check", vec!["check".into(), "flail.toml".into()], 0),
        ("simulate", vec!["simulate".into(), p("intact-iga.toml")], 0),
        ("simulate", vec!["simulate".into(), p("intact.toml")], 0),
        ("simulate", vec!["simulate".into(), p("intact.toml"), "--risk".into(), "--samples".into(), "20".into()], 0),
        ("simulate", vec!["simulate".into(), "flail.toml".into()], 1),
        (
            "cycle",
            vec![
                "simulate".into(),
                "cascade-disease-links.toml".into(),
                "--cycle".into(),
                "--every".into(),
                "200".into(),
            ],
            0,
        ),
        (
            "cycle",
            vec!["simulate".into(), p("cascade-disease.toml"), "--cycle".into(), "--every".into(), "200".into()],
            0,
        ),
        ("plan", vec!["plan".into(), hyp, "--samples".into(), "0".into()], 0),
        ("plan", vec!["plan".into(), p("seagull-plan.toml"), "--samples".into(), "20".into()], 1),
        ("plan", vec!["plan".into(), seagull, "--samples".into(), "20".into()], 0),
        (
            "compare",
            vec![
                "compare".into(),
                p("hypertensive-broken-marginal-pl.toml"),
                "layouts.toml".into(),
                "--risk".into(),
                "--samples".into(),
                "20".into(),
            ],
            0,
        ),
        ("bench", vec!["bench".into(), "bench".into()], 0),
        ("circulation", vec!["circulation".into(), p("circulation-intact.toml")], 0),
        ("circulation", vec!["circulation".into()], 0),
        ("motion", vec!["motion".into(), frames], 0),
    ];
    let mut w = Walk { specs: &specs, seen: BTreeSet::new(), problems: BTreeSet::new() };
    for (table, args, code) in &runs {
        let mut a: Vec<&str> = args.iter().map(String::as_str).collect();
        a.extend(["--json", "-"]);
        let v = json_of(&dir, &a, *code);
        w.walk(table, "", &v, &args.join(" "));
    }
    for (table, fields) in &specs {
        for (p, f) in fields {
            let optional_failure = f.presence.contains("fail");
            if !optional_failure && !w.seen.contains(&(table.clone(), p.clone())) {
                w.problems.insert(format!("`{p}` (fields: {table}) is documented but no run wrote it"));
            }
        }
    }
    assert!(
        w.problems.is_empty(),
        "docs/outputs.md and the real JSON differ:\n{}",
        w.problems.iter().cloned().collect::<Vec<_>>().join("\n")
    );
}

#[test]
fn the_docs_index_lists_every_page_and_no_page_points_into_shared() {
    let index = doc("README.md");
    let mut pages = Vec::new();
    for e in std::fs::read_dir(repo().join("docs")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".md") && name != "README.md" {
            assert!(index.contains(&format!("]({name})")), "docs/README.md does not link {name}");
            pages.push(name);
        }
    }
    pages.push("README.md".into());
    let mut texts: Vec<(String, String)> = pages.iter().map(|n| (format!("docs/{n}"), doc(n))).collect();
    texts.push(("README.md".into(), std::fs::read_to_string(repo().join("README.md")).unwrap()));
    for (name, t) in texts {
        for bad in ["shared/design", "shared/seeds", "../shared", "/work/shared"] {
            assert!(!t.contains(bad), "{name} points into `{bad}`: users only have the repository");
        }
        // Every relative link to a Markdown page resolves.
        for part in t.split("](").skip(1) {
            let target = part.split(')').next().unwrap().split('#').next().unwrap();
            if target.ends_with(".md") && !target.contains("://") {
                let base = if name == "README.md" { repo() } else { repo().join("docs") };
                assert!(base.join(target).is_file(), "{name} links {target}, which does not exist");
            }
        }
    }
}
