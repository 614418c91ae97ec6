//! Bounded work: what a case (or a file it names) may ask for, refused with
//! the field, the value and the limit before any work starts
//! (`docs/limits.md` gives each limit's reason).
//!
//! Every limit sits well above any real valve: the paper's slice has 10 + 8
//! links, about ten chordae with one or two branch points, a few pressure
//! samples and echo frames every 70 ms. Within the limits `check` answers in
//! well under a second and a static solve in a few seconds on a 2-core
//! machine (`docs/limits.md`, measured worst cases).
//!
//! Two kinds of check live here: the generic pass over the whole TOML tree
//! ([`scan_document`]: non-finite, subnormal and absurd numbers, huge
//! strings, very long arrays, in every table and sub-table, including
//! sections this module does not know), and the bounded read of an input
//! file ([`read_input`]).

use super::error::Issue;
pub use super::error::ReadError;
use super::spans::{FieldPath, SpanIndex};
use crate::Real;
use std::io::Read;
use std::path::Path;
use toml::de::{DeTable, DeValue};

/// Coordinates and lengths must lie within +/- this many mm.
pub const COORD_LIMIT_MM: Real = 200.0;

/// Largest case file, bytes (512 KiB; a real case is 2-10 kB, one with
/// echo tracks of 1000 samples about 30 kB). A file of this size checks in
/// about 0.4 s.
pub const MAX_CASE_BYTES: u64 = 512 << 10;
/// Largest echo-frames CSV, bytes (16 MiB; 13 frames of 30 points is 8 kB).
pub const MAX_FRAMES_BYTES: u64 = 16 << 20;
/// Largest layouts file of `compare`, bytes (16 MiB).
pub const MAX_LAYOUTS_BYTES: u64 = 16 << 20;

/// Points given per leaflet (`points_mm`), fitted by a B-spline: 2000.
pub const MAX_LEAFLET_POINTS: usize = 2000;
/// Links per leaflet (`links`): 24 (the paper uses 10 and 8). The static
/// solve factorises a dense Jacobian of 2 x (free nodes) rows: this limit
/// and [`MAX_INNER_NODES`] keep its worst case within seconds.
pub const MAX_LINKS: usize = 24;
/// Papillary tips: 8 (a valve has 2).
pub const MAX_PAPILLARY: usize = 8;
/// Chordae (`[[chorda]]` tables, neochordae included): 64 (a slice has
/// about 10).
pub const MAX_CHORDAE: usize = 64;
/// Segments of one chorda: 32 (a seagull chorda has 4).
pub const MAX_SEGMENTS_PER_CHORDA: usize = 32;
/// Inner (branch) nodes over all chordae: 16 (the reference valve has 2).
pub const MAX_INNER_NODES: usize = 16;
/// Pressure samples (`pressure.samples`): 10 000.
pub const MAX_PRESSURE_SAMPLES: usize = 10_000;
/// Explicit motion tracks (`[motion.track.*]`): 64.
pub const MAX_TRACKS: usize = 64;
/// Samples per motion track: 10 000.
pub const MAX_TRACK_SAMPLES: usize = 10_000;
/// Echo frames in a frames CSV: 10 000 (13 per period at 70 ms).
pub const MAX_ECHO_FRAMES: usize = 10_000;
/// Points per echo frame: 512.
pub const MAX_FRAME_POINTS: usize = 512;
/// Layouts a `[plan]` may enumerate: 10 000 (up to 4 neochordae on 12
/// candidate pairs is 794; a plan of 10 000 layouts takes minutes on 2
/// cores).
pub const MAX_LAYOUTS: u64 = 10_000;
/// Native segments a plan may cut (`plan.may_cut`): 12 (each doubles the
/// layouts).
pub const MAX_MAY_CUT: usize = 12;
/// Neochordae per layout (`plan.max_neochordae`, a layouts file): 8.
pub const MAX_NEOCHORDAE: usize = 8;
/// Layouts in a layouts file of `compare`: 20 000 (about 7 s at the
/// measured 2870 layouts/s).
pub const MAX_COMPARE_LAYOUTS: usize = 20_000;
/// Monte Carlo samples per plan (`[uncertainty] samples`): 100 000 (1000 is
/// the default; the 95 % interval of a probability is then below +/-0.3 %).
pub const MAX_MC_SAMPLES: u64 = 100_000;
/// Time steps of one `--cycle` (period / dt): 20 000 (0.91 s at 1 ms is
/// 910).
pub const MAX_CYCLE_STEPS: u64 = 20_000;
/// Frames kept by one `--cycle` (steps / every): 5 000.
pub const MAX_CYCLE_FRAMES: u64 = 5_000;
/// `--dt-ms` range, ms.
pub const DT_MS_RANGE: (Real, Real) = (1e-3, 100.0);
/// Worker threads (`--threads`): 256.
pub const MAX_THREADS: usize = 256;
/// Characters of a name (case, chorda, point, layout): 64.
pub const MAX_NAME_CHARS: usize = 64;
/// Characters of any other string (`description`, file names): 16 384.
pub const MAX_STRING_CHARS: usize = 16_384;
/// Elements of any array not named above: 10 000.
pub const MAX_ARRAY_LEN: usize = 10_000;
/// Nesting depth of tables and arrays: 16 (the format needs 4).
pub const MAX_DEPTH: usize = 16;
/// Magnitudes allowed for any number in a case file: 0, or within
/// [f64::MIN_POSITIVE, 1e12] in the field's unit. Subnormal values (1e-310
/// among them) have lost their precision and are typos in every field;
/// magnitudes above 1e12 are unit slips or typos in every field of the
/// format. Tiny normal values (a coordinate of -7e-16 from a script's
/// sine) pass: each field then has its own range, and every field that is
/// divided by has a positive minimum.
pub const ABSURD: (Real, Real) = (Real::MIN_POSITIVE, 1e12);

/// Reads a text input file of at most `limit` bytes. A FIFO or `/dev/stdin`
/// is read up to the limit (so `/dev/zero` is refused, not read forever);
/// folders and other non-files are refused.
pub fn read_input(path: &Path, what: &'static str, limit: u64) -> Result<String, ReadError> {
    let io = |error| ReadError::Io { path: path.to_path_buf(), what, error };
    let meta = std::fs::metadata(path).map_err(io)?;
    let ft = meta.file_type();
    if ft.is_dir() {
        return Err(ReadError::NotAFile { path: path.to_path_buf(), what, kind: "a folder" });
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_socket() {
            return Err(ReadError::NotAFile { path: path.to_path_buf(), what, kind: "a socket" });
        }
        if ft.is_block_device() {
            return Err(ReadError::NotAFile { path: path.to_path_buf(), what, kind: "a block device" });
        }
    }
    if ft.is_file() && meta.len() > limit {
        return Err(ReadError::TooLarge { path: path.to_path_buf(), what, limit });
    }
    let f = std::fs::File::open(path).map_err(io)?;
    let mut buf = Vec::with_capacity(if ft.is_file() { meta.len() as usize } else { 8192 });
    f.take(limit + 1).read_to_end(&mut buf).map_err(io)?;
    if buf.len() as u64 > limit {
        return Err(ReadError::TooLarge { path: path.to_path_buf(), what, limit });
    }
    String::from_utf8(buf).map_err(|e| ReadError::NotText {
        path: path.to_path_buf(),
        what,
        at: e.utf8_error().valid_up_to(),
    })
}

/// Keys whose arrays have their own limit (checked by the validation with a
/// field-specific message); the generic pass lets them through up to this.
fn array_limit(key: Option<&str>) -> usize {
    match key {
        Some("points_mm") => MAX_LEAFLET_POINTS,
        Some("samples") => MAX_PRESSURE_SAMPLES,
        Some("t_s") | Some("xy_mm") => MAX_TRACK_SAMPLES,
        // The [[layout]] tables of a compare file.
        Some("layout") => MAX_COMPARE_LAYOUTS,
        _ => MAX_ARRAY_LEN,
    }
}

/// Keys whose string values are names (short).
fn is_name_key(key: &str) -> bool {
    matches!(key, "name" | "anchor" | "attach")
}

/// The generic pass over a parsed document: every number finite and of a
/// sane magnitude ([`ABSURD`]), every string and array within its limit,
/// the nesting within [`MAX_DEPTH`]. Runs before the schema, so it covers
/// every table and sub-table, known or not.
pub fn scan_document(spans: &SpanIndex, out: &mut Vec<Issue>) {
    let Some(root) = spans.root() else { return };
    scan_table(spans, root, &FieldPath::root(), 0, out);
}

fn push(spans: &SpanIndex, out: &mut Vec<Issue>, path: &FieldPath, message: String) {
    // One issue per field is enough; a file full of nan should not print
    // ten thousand lines.
    if out.len() < 50 {
        out.push(Issue { path: spans.describe(path), line: spans.line_of(path), message });
    }
}

fn scan_table(spans: &SpanIndex, t: &DeTable, path: &FieldPath, depth: usize, out: &mut Vec<Issue>) {
    for (k, v) in t.iter() {
        let key: &str = k.get_ref();
        let p = path.key(key);
        if key.chars().count() > MAX_NAME_CHARS {
            push(
                spans,
                out,
                &p,
                format!("a key of {} characters: the limit is {MAX_NAME_CHARS} (docs/limits.md)", key.chars().count()),
            );
            continue;
        }
        scan_value(spans, v.get_ref(), &p, Some(key), depth + 1, out);
    }
}

fn scan_value(spans: &SpanIndex, v: &DeValue, path: &FieldPath, key: Option<&str>, depth: usize, out: &mut Vec<Issue>) {
    if depth > MAX_DEPTH {
        push(spans, out, path, format!("nested deeper than {MAX_DEPTH} levels (docs/limits.md)"));
        return;
    }
    match v {
        DeValue::Float(f) => {
            let text: &str = f.as_str();
            match text.parse::<Real>() {
                Ok(x) => {
                    if let Some(m) = absurd(x) {
                        push(spans, out, path, m);
                    }
                }
                Err(_) => {
                    // TOML spells nan and inf with an optional sign; they
                    // do not parse as Rust floats in every spelling.
                    push(spans, out, path, format!("`{text}` is not a finite number"));
                }
            }
        }
        DeValue::Integer(i) => {
            // Integers beyond i64 are refused by the schema; here the
            // magnitude of those used as floats.
            if let Ok(x) = i128::from_str_radix(i.as_str(), i.radix()).map(|v| v as Real)
                && x.abs() > ABSURD.1
                && !matches!(key, Some("seed"))
            {
                push(spans, out, path, format!("{x:e} is absurdly large: numbers stay within ±{:e}", ABSURD.1));
            }
        }
        DeValue::String(s) => {
            let n = s.chars().count();
            let limit = if key.is_some_and(is_name_key) { MAX_NAME_CHARS } else { MAX_STRING_CHARS };
            if n > limit {
                push(spans, out, path, format!("a string of {n} characters: the limit is {limit} (docs/limits.md)"));
            }
        }
        DeValue::Array(a) => {
            let limit = array_limit(key);
            if a.len() > limit {
                push(
                    spans,
                    out,
                    path,
                    format!("an array of {} elements: the limit is {limit} (docs/limits.md)", a.len()),
                );
                return;
            }
            for (i, el) in a.iter().enumerate() {
                scan_value(spans, el.get_ref(), &path.idx(i), key, depth + 1, out);
            }
        }
        DeValue::Table(t) => scan_table(spans, t, path, depth, out),
        _ => {}
    }
}

/// Why a number is absurd, if it is: non-finite, subnormal or otherwise
/// tiny, or huge.
pub fn absurd(x: Real) -> Option<String> {
    if !x.is_finite() {
        return Some(format!("{x} is not a finite number"));
    }
    let a = x.abs();
    if a != 0.0 && a < ABSURD.0 {
        return Some(format!(
            "{x:e} is a subnormal number (below {:e}): too small to mean anything; write 0 for zero",
            ABSURD.0
        ));
    }
    if a > ABSURD.1 {
        return Some(format!("{x:e} is absurdly large: numbers stay within ±{:e}", ABSURD.1));
    }
    None
}

/// The number of layouts a `[plan]` enumerates (`planner::layout`):
/// combinations of 0 to `max_neochordae` distinct (attach, anchor) pairs,
/// times every subset of `may_cut`. Saturates instead of overflowing.
pub fn layout_count(pairs: usize, max_neochordae: usize, may_cut: usize) -> u64 {
    let mut total: u64 = 0;
    let mut c: u128 = 1; // C(pairs, k)
    for k in 0..=max_neochordae.min(pairs) {
        if k > 0 {
            c = c * (pairs - k + 1) as u128 / k as u128;
        }
        total = total.saturating_add(c.min(u64::MAX as u128) as u64);
    }
    let cuts = if may_cut >= 63 { u64::MAX } else { 1u64 << may_cut };
    total.saturating_mul(cuts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_count_matches_the_enumeration() {
        // 6 attach x 2 anchors, up to 4 neochordae: 1 + 12 + 66 + 220 + 495.
        assert_eq!(layout_count(12, 4, 0), 794);
        assert_eq!(layout_count(12, 2, 1), 2 * 79);
        assert_eq!(layout_count(3, 8, 0), 8);
        assert_eq!(layout_count(0, 4, 0), 1);
        assert_eq!(layout_count(10_000, 8, 70), u64::MAX);
    }

    #[test]
    fn absurd_numbers() {
        assert!(absurd(1e-310).is_some());
        assert!(absurd(f64::NAN).is_some());
        assert!(absurd(f64::INFINITY).is_some());
        assert!(absurd(1e308).is_some());
        assert!(absurd(0.0).is_none());
        assert!(absurd(-0.0).is_none());
        assert!(absurd(110.0).is_none());
        assert!(absurd(1e-9).is_none());
        assert!(absurd(-7.3e-16).is_none());
    }

    #[test]
    fn scan_finds_nan_in_sub_tables() {
        let text = "format = 1\n[a.b]\nc = { d = [1.0, nan] }\ne = 1e-310\nf = \"x\"\ng = -7e-16\n";
        let spans = SpanIndex::new(text);
        let mut out = Vec::new();
        scan_document(&spans, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        assert_eq!(out[0].path, "a.b.c.d[1]");
        assert_eq!(out[0].line, Some(3));
        assert_eq!(out[1].path, "a.b.e");
    }
}
