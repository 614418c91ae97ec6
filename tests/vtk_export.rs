//! `simulate --vtk DIR` from outside: the legacy polydata of a static solve
//! and the series of a cycle (legacy files, XML polydata, a .pvd and a
//! .vtk.series) are well-formed: header, point and cell counts consistent,
//! every data array sized to the cells, every number finite, forces the
//! same as the JSON's.

mod common;
use common::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A problem on the link chain. The VTK files' leaflet cells are the
/// chain's links; on the converged rods (the default) the export has no
/// leaflet cells yet (the rods have no axial members) and writes every
/// control point and the hidden multiplier nodes as points: a known gap
/// (issue 24's closing note), so these tests pin the format on the chain.
fn problem(name: &str) -> String {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems").join(name);
    let dir = scratch(&format!("vtk-links-{name}"));
    links_copy(&src, &dir).to_str().unwrap().to_string()
}

/// A parsed legacy file: points, cells (2-point lines) and the cell arrays.
struct Legacy {
    points: Vec<[f64; 3]>,
    lines: Vec<[usize; 2]>,
    arrays: Vec<(String, Vec<f64>)>,
}

fn parse_legacy(text: &str) -> Legacy {
    let mut it = text.lines();
    assert_eq!(it.next(), Some("# vtk DataFile Version 3.0"));
    let title = it.next().unwrap();
    assert!(title.len() <= 256 && !title.is_empty());
    assert_eq!(it.next(), Some("ASCII"));
    assert_eq!(it.next(), Some("DATASET POLYDATA"));
    let num = |s: &str| -> f64 {
        let v: f64 = s.parse().unwrap_or_else(|_| panic!("not a number: {s}"));
        assert!(v.is_finite(), "non-finite {s}");
        v
    };
    let head: Vec<&str> = it.next().unwrap().split_whitespace().collect();
    assert_eq!((head[0], head[2]), ("POINTS", "double"));
    let n: usize = head[1].parse().unwrap();
    let points: Vec<[f64; 3]> = (0..n)
        .map(|_| {
            let v: Vec<f64> = it.next().unwrap().split_whitespace().map(num).collect();
            assert_eq!(v.len(), 3);
            [v[0], v[1], v[2]]
        })
        .collect();
    let head: Vec<&str> = it.next().unwrap().split_whitespace().collect();
    assert_eq!(head[0], "LINES");
    let m: usize = head[1].parse().unwrap();
    assert_eq!(head[2].parse::<usize>().unwrap(), 3 * m, "LINES size = cells x (1 + 2 ids)");
    let lines: Vec<[usize; 2]> = (0..m)
        .map(|_| {
            let v: Vec<usize> = it.next().unwrap().split_whitespace().map(|s| s.parse().unwrap()).collect();
            assert_eq!(v.len(), 3);
            assert_eq!(v[0], 2);
            assert!(v[1] < n && v[2] < n && v[1] != v[2], "point ids in range: {v:?}");
            [v[1], v[2]]
        })
        .collect();
    assert_eq!(it.next(), Some(format!("CELL_DATA {m}").as_str()));
    let mut arrays = Vec::new();
    assert_eq!(it.next(), Some("SCALARS force_n double 1"));
    assert_eq!(it.next(), Some("LOOKUP_TABLE default"));
    arrays.push(("force_n".to_string(), (0..m).map(|_| num(it.next().unwrap())).collect()));
    let field: Vec<&str> = it.next().unwrap().split_whitespace().collect();
    assert_eq!(field[..2], ["FIELD", "FieldData"]);
    for _ in 0..field[2].parse::<usize>().unwrap() {
        let h: Vec<&str> = it.next().unwrap().split_whitespace().collect();
        assert_eq!((h[1], h[2].parse::<usize>().unwrap()), ("1", m), "array {} sized to the cells", h[0]);
        arrays.push((h[0].to_string(), (0..m).map(|_| num(it.next().unwrap())).collect()));
    }
    assert!(it.all(|l| l.trim().is_empty()), "nothing after the data");
    Legacy { points, lines, arrays }
}

fn array<'a>(l: &'a Legacy, name: &str) -> &'a [f64] {
    &l.arrays.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no array {name}")).1
}

#[test]
fn static_solve_exports_one_polydata_file() {
    let dir = scratch("vtk-static");
    let case = problem("broken-marginal-pl.toml");
    let json = dir.join("sim.json");
    let r = run(&["simulate", &case, "--vtk", dir.to_str().unwrap(), "--json", json.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let l = parse_legacy(&std::fs::read_to_string(dir.join("broken-marginal-pl.vtk")).unwrap());
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let f = &v["frames"][0];
    let (npts, nseg) = (f["points"].as_object().unwrap().len(), f["segments"].as_array().unwrap().len());
    assert_eq!(l.points.len(), npts, "every node a point");
    // 10 + 8 leaflet links, then the chorda segments.
    assert_eq!(l.lines.len(), 18 + nseg);
    for name in ["force_n", "utilisation", "kind", "chorda", "carries"] {
        assert_eq!(array(&l, name).len(), l.lines.len());
    }
    // The chorda cells carry the JSON's segment forces, in order.
    let force = array(&l, "force_n");
    for (k, s) in f["segments"].as_array().unwrap().iter().enumerate() {
        let want = s["force_n"].as_f64().unwrap();
        assert!((force[18 + k] - want).abs() <= 1e-9 * want.abs().max(1.0), "segment {k}: {} vs {want}", force[18 + k]);
    }
    let (kind, carries) = (array(&l, "kind"), array(&l, "carries"));
    assert!(kind[..10].iter().all(|&k| k == 0.0) && kind[10..18].iter().all(|&k| k == 1.0));
    // P-marg-2 is ruptured: its cell carries nothing.
    let idx = f["segments"].as_array().unwrap().iter().position(|s| s["chorda"] == "P-marg-2").unwrap();
    assert_eq!((carries[18 + idx], force[18 + idx]), (0.0, 0.0));
    assert!(l.points.iter().all(|p| p[2] == 0.0));
}

#[test]
fn cycle_exports_a_series() {
    let dir = scratch("vtk-cycle");
    let case = problem("intact.toml");
    let r = run(&["simulate", &case, "--cycle", "--every", "91", "--vtk", dir.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let pvd = std::fs::read_to_string(dir.join("intact.pvd")).unwrap();
    let doc = roxmltree::Document::parse(&pvd).unwrap();
    let sets: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("DataSet")).collect();
    assert!(sets.len() >= 10, "{} frames", sets.len());
    let mut last = -1.0;
    for s in &sets {
        let t: f64 = s.attribute("timestep").unwrap().parse().unwrap();
        assert!(t.is_finite() && t > last, "times increase");
        last = t;
        let file = s.attribute("file").unwrap();
        check_vtp(&dir.join(file));
        let legacy = parse_legacy(&std::fs::read_to_string(dir.join(file.replace(".vtp", ".vtk"))).unwrap());
        assert_eq!(legacy.lines.len(), 18 + 14, "leaflet links and the 14 segments of the reference valve");
    }
    let series: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("intact.vtk.series")).unwrap()).unwrap();
    assert_eq!(series["files"].as_array().unwrap().len(), sets.len());
}

/// XML polydata: counts in the Piece match the arrays.
fn check_vtp(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let piece = doc.descendants().find(|n| n.has_tag_name("Piece")).unwrap();
    let n: usize = piece.attribute("NumberOfPoints").unwrap().parse().unwrap();
    let m: usize = piece.attribute("NumberOfLines").unwrap().parse().unwrap();
    let values = |node: roxmltree::Node| -> Vec<f64> {
        node.text().unwrap_or("").split_whitespace().map(|s| s.parse::<f64>().unwrap()).collect()
    };
    for a in doc.descendants().filter(|x| x.has_tag_name("DataArray")) {
        let v = values(a);
        assert!(v.iter().all(|x| x.is_finite()));
        let want = match a.attribute("Name") {
            None => 3 * n,
            Some("connectivity") => 2 * m,
            Some(_) => m,
        };
        assert_eq!(v.len(), want, "{:?} in {}", a.attribute("Name"), path.display());
        if a.attribute("Name") == Some("connectivity") {
            assert!(v.iter().all(|&i| (i as usize) < n));
        }
    }
}
