//! Exports for engineers: the solved slice as VTK polydata, one dataset per
//! frame, for ParaView or any VTK reader.
//!
//! Points are every node of the network (leaflet nodes, papillary tips,
//! chordae branch points) at z = 0, in mm. Cells are lines: one per leaflet
//! link, then one per chorda segment, in network order. Cell data:
//!
//! - `force_n`: the axial force of a leaflet link, k_a (l - L0) (negative in
//!   compression), or the tension of a chorda segment (0 when slack, cut or
//!   ruptured), N;
//! - `utilisation`: the chorda's F/F* (its most loaded segment's force over
//!   its critical force); 0 on leaflet links, which have no F*;
//! - `kind`: 0 AL link, 1 PL link, 2 marginal, 3 basal, 4 strut, 5 neochord;
//! - `chorda`: the chorda's index in the case, -1 on leaflet links;
//! - `carries`: 1 when the cell can carry load, 0 for a ruptured chorda or a
//!   cut segment.
//!
//! One frame is a legacy ASCII file (`.vtk`, DATASET POLYDATA). A series
//! (a cycle) also gets each frame as XML polydata (`.vtp`, ASCII) and a
//! `.pvd` collection of those with their times, because ParaView's PVD
//! reader reads only the XML formats; and a `.vtk.series` file (ParaView's
//! JSON series of legacy files) with the same times. Non-finite numbers are
//! written as 0, so every reader parses every file.

use crate::Real;
use crate::case::ChordaKind;
use crate::mechanics::network::Network;
use crate::mechanics::results::Frame;
use std::fmt::Write;

/// One cell: its two point ids and its data.
struct Cell {
    a: usize,
    b: usize,
    force_n: Real,
    utilisation: Real,
    kind: i32,
    chorda: i32,
    carries: i32,
}

impl Cell {
    /// The value of cell array `name`, as written.
    fn field(&self, name: &str) -> String {
        match name {
            "force_n" => self.force_n.to_string(),
            "utilisation" => self.utilisation.to_string(),
            "kind" => self.kind.to_string(),
            "chorda" => self.chorda.to_string(),
            _ => self.carries.to_string(),
        }
    }
}

/// The cell arrays after `force_n`: name and VTK XML type.
const ARRAYS: [(&str, &str); 4] =
    [("utilisation", "Float64"), ("kind", "Int32"), ("chorda", "Int32"), ("carries", "Int32")];

fn fin(v: Real) -> Real {
    if v.is_finite() { v } else { 0.0 }
}

/// Points (x, y) of the frame, indexed by global node id, and the cells.
fn geometry(net: &Network, frame: &Frame) -> (Vec<[Real; 2]>, Vec<Cell>) {
    let n = net.names.len();
    let mut pts = vec![[0.0; 2]; n];
    for (g, p) in pts.iter_mut().enumerate() {
        let q = frame.points.get(g).map(|p| p.1).unwrap_or_else(|| net.ref_pos[g]);
        *p = [fin(q.x), fin(q.y)];
    }
    let mut cells = Vec::new();
    let side_of = |g: u32| if net.leaflet_nodes[0].contains(&g) { 0 } else { 1 };
    for lk in net.leaflets.axial_members() {
        let (a, b) = (lk.a as usize, lk.b as usize);
        let l = (pts[b][0] - pts[a][0]).hypot(pts[b][1] - pts[a][1]);
        cells.push(Cell {
            a,
            b,
            force_n: fin(lk.ka * (l - lk.rest)),
            utilisation: 0.0,
            kind: side_of(lk.a),
            chorda: -1,
            carries: 1,
        });
    }
    for (k, sg) in net.segments.iter().enumerate() {
        let ch = &net.chordae[sg.chorda];
        let cs = frame.chordae.get(sg.chorda);
        let kind = match ch.kind {
            ChordaKind::Marginal => 2,
            ChordaKind::Basal => 3,
            ChordaKind::Strut => 4,
            ChordaKind::Neochord => 5,
        };
        let ruptured = ch.ruptured || cs.is_some_and(|c| c.ruptured);
        let active = sg.active && frame.segments.get(k).is_none_or(|s| s.active);
        cells.push(Cell {
            a: sg.a as usize,
            b: sg.b as usize,
            force_n: fin(frame.segments.get(k).map(|s| s.force_n).unwrap_or(0.0)),
            utilisation: fin(cs.map(|c| c.utilisation).unwrap_or(0.0)),
            kind,
            chorda: sg.chorda as i32,
            carries: i32::from(active && !ruptured),
        });
    }
    (pts, cells)
}

/// The frame as a legacy ASCII VTK file (version 3.0, DATASET POLYDATA).
/// `title` goes on the header line (one line, at most 255 characters).
pub fn legacy(net: &Network, frame: &Frame, title: &str) -> String {
    let (pts, cells) = geometry(net, frame);
    let mut s = String::new();
    let head: String = title.chars().map(|c| if c.is_control() { ' ' } else { c }).take(200).collect::<String>();
    let _ = writeln!(s, "# vtk DataFile Version 3.0");
    let _ = writeln!(s, "{head} t = {} s", fin(frame.t_s));
    let _ = writeln!(s, "ASCII");
    let _ = writeln!(s, "DATASET POLYDATA");
    let _ = writeln!(s, "POINTS {} double", pts.len());
    for p in &pts {
        let _ = writeln!(s, "{} {} 0", p[0], p[1]);
    }
    let _ = writeln!(s, "LINES {} {}", cells.len(), 3 * cells.len());
    for c in &cells {
        let _ = writeln!(s, "2 {} {}", c.a, c.b);
    }
    // force_n as the active scalars; the other arrays as a FIELD, which
    // every legacy reader loads (a second SCALARS section is skipped by
    // readers unless told to read all scalars).
    let _ = writeln!(s, "CELL_DATA {}", cells.len());
    let _ = writeln!(s, "SCALARS force_n double 1\nLOOKUP_TABLE default");
    for c in &cells {
        let _ = writeln!(s, "{}", c.force_n);
    }
    let _ = writeln!(s, "FIELD FieldData {}", ARRAYS.len());
    for (name, ty) in ARRAYS {
        let _ = writeln!(s, "{name} 1 {} {}", cells.len(), if ty == "Int32" { "int" } else { "double" });
        for c in &cells {
            let _ = writeln!(s, "{}", c.field(name));
        }
    }
    s
}

/// The frame as VTK XML polydata (`.vtp`, ASCII), with the same points,
/// cells and cell data as [`legacy`].
pub fn vtp(net: &Network, frame: &Frame) -> String {
    let (pts, cells) = geometry(net, frame);
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(s, r#"<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">"#);
    let _ = writeln!(s, "<PolyData>");
    let _ = writeln!(
        s,
        r#"<Piece NumberOfPoints="{}" NumberOfVerts="0" NumberOfLines="{}" NumberOfStrips="0" NumberOfPolys="0">"#,
        pts.len(),
        cells.len()
    );
    let _ = writeln!(s, r#"<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">"#);
    for p in &pts {
        let _ = writeln!(s, "{} {} 0", p[0], p[1]);
    }
    let _ = writeln!(s, "</DataArray></Points>");
    let _ = writeln!(s, r#"<Lines><DataArray type="Int32" Name="connectivity" format="ascii">"#);
    for c in &cells {
        let _ = writeln!(s, "{} {}", c.a, c.b);
    }
    let _ = writeln!(s, r#"</DataArray><DataArray type="Int32" Name="offsets" format="ascii">"#);
    for k in 0..cells.len() {
        let _ = writeln!(s, "{}", 2 * (k + 1));
    }
    let _ = writeln!(s, "</DataArray></Lines>");
    let _ = writeln!(s, r#"<CellData Scalars="force_n">"#);
    for (name, ty) in std::iter::once(("force_n", "Float64")).chain(ARRAYS) {
        let _ = writeln!(s, r#"<DataArray type="{ty}" Name="{name}" format="ascii">"#);
        for c in &cells {
            let _ = writeln!(s, "{}", c.field(name));
        }
        let _ = writeln!(s, "</DataArray>");
    }
    let _ = writeln!(s, "</CellData>");
    let _ = writeln!(s, "</Piece>\n</PolyData>\n</VTKFile>");
    s
}

/// A ParaView collection (`.pvd`) of (time in s, file name) entries.
pub fn pvd(entries: &[(Real, String)]) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n");
    for (t, f) in entries {
        let _ = writeln!(s, r#"<DataSet timestep="{}" group="" part="0" file="{}"/>"#, fin(*t), xml_attr(f));
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

/// ParaView's JSON series of legacy files (`.vtk.series`).
pub fn series(entries: &[(Real, String)]) -> String {
    let files: Vec<serde_json::Value> =
        entries.iter().map(|(t, f)| serde_json::json!({ "name": f, "time": fin(*t) })).collect();
    let doc = serde_json::json!({ "file-series-version": "1.0", "files": files });
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}

fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The files of a series of frames: (file name, contents), the per-frame
/// `.vtk` and `.vtp` files named `{stem}-0000.vtk` …, then `{stem}.pvd` and
/// `{stem}.vtk.series`.
pub fn series_files(net: &Network, frames: &[Frame], stem: &str, title: &str) -> Vec<(String, String)> {
    let width = frames.len().saturating_sub(1).to_string().len().max(4);
    let mut out = Vec::new();
    let (mut vtps, mut vtks) = (Vec::new(), Vec::new());
    for (k, f) in frames.iter().enumerate() {
        let base = format!("{stem}-{k:0width$}");
        out.push((format!("{base}.vtk"), legacy(net, f, title)));
        out.push((format!("{base}.vtp"), vtp(net, f)));
        vtks.push((f.t_s, format!("{base}.vtk")));
        vtps.push((f.t_s, format!("{base}.vtp")));
    }
    out.push((format!("{stem}.pvd"), pvd(&vtps)));
    out.push((format!("{stem}.vtk.series"), series(&vtks)));
    out
}
