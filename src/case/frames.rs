//! Digitised echo frames (`motion.frames_csv`, docs/case-format.md):
//! the leaflet points and papillary tips clicked on each ultrasound frame,
//! one row per point per frame (the paper's section 2 digitises frames every
//! dt = 0.07 s over a period of 0.91 s).
//!
//! ```text
//! # comment lines and blank lines are ignored
//! t_s,point,x_mm,y_mm
//! 0.00,AL:0,-14.0,0.0
//! 0.00,PMA,-3.0,-27.0
//! 0.07,AL:0,-13.8,0.2
//! 0.07,PMA,-3.1,-26.8
//! ```
//!
//! The first frame fixes the point set (in first-appearance order); every
//! later frame must name exactly those points, once each. Rows of one frame
//! share the same `t_s` text value and are consecutive; frames come in
//! increasing time. Each error names the file and the 1-based line.

use crate::geometry::track::{Track2, TrackError};
use crate::{Real, Vec2};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// The header the file must start with (after comments and blank lines).
pub const FRAMES_HEADER: [&str; 4] = ["t_s", "point", "x_mm", "y_mm"];

/// Largest coordinate magnitude accepted, mm: the case format's range for
/// every length and coordinate (a slice of a heart is a few cm across).
pub const MAX_COORD_MM: Real = 200.0;

/// Digitised frames: for each frame time, the position of every point.
#[derive(Clone, Debug, PartialEq)]
pub struct Frames {
    /// Frame times, s, strictly increasing.
    pub times_s: Vec<Real>,
    /// Point names (`AL:3`, `PMA`, …) in their order in the first frame.
    pub points: Vec<String>,
    /// Positions, mm: `xy_mm[frame][point index]`, the point index into
    /// [`Frames::points`].
    pub xy_mm: Vec<Vec<Vec2>>,
}

/// What is wrong with one line of a frames file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FramesProblem {
    /// The file has no header line at all.
    #[error("empty file: expected the header `t_s,point,x_mm,y_mm`")]
    MissingHeader,
    /// The first line is not the expected header.
    #[error("bad header `{found}`: expected exactly the columns `t_s,point,x_mm,y_mm` in that order")]
    BadHeader {
        /// The header line as found (trimmed).
        found: String,
    },
    /// A data row with the wrong number of comma-separated fields.
    #[error("expected 4 columns (t_s,point,x_mm,y_mm), found {found}")]
    ColumnCount {
        /// Number of fields on the line.
        found: usize,
    },
    /// A field that does not parse as a number.
    #[error("column `{column}`: `{text}` is not a number")]
    NotANumber {
        /// Column name (`t_s`, `x_mm`, `y_mm`).
        column: &'static str,
        /// The field's text.
        text: String,
    },
    /// A number that is NaN or infinite.
    #[error("column `{column}`: `{text}` is not a finite number")]
    NonFinite {
        /// Column name.
        column: &'static str,
        /// The field's text.
        text: String,
    },
    /// An empty point name.
    #[error("column `point` is empty: every row must name its point")]
    EmptyPoint,
    /// A coordinate beyond +/- [`MAX_COORD_MM`].
    #[error("column `{column}`: {value} mm is outside the range -200…200 mm")]
    CoordinateRange {
        /// Column name (`x_mm` or `y_mm`).
        column: &'static str,
        /// The value, mm.
        value: Real,
    },
    /// A negative time.
    #[error("column `t_s`: {t_s} s is negative (frame times start at 0)")]
    NegativeTime {
        /// The time, s.
        t_s: Real,
    },
    /// A time at or beyond the cardiac period.
    #[error(
        "column `t_s`: {t_s} s is not below the period {period_s} s (frame times lie in [0, period); the frame at t = 0 closes the loop)"
    )]
    BeyondPeriod {
        /// The time, s.
        t_s: Real,
        /// The case's period, s.
        period_s: Real,
    },
    /// A row whose time is earlier than the current frame's.
    #[error(
        "frame out of order: t = {t_s} s comes after the frame at t = {previous_s} s (frames must be in increasing time, the rows of one frame together)"
    )]
    OutOfOrder {
        /// The row's time, s.
        t_s: Real,
        /// The previous frame's time, s.
        previous_s: Real,
    },
    /// A point given twice in one frame.
    #[error("point `{point}` appears twice in the frame at t = {t_s} s")]
    DuplicatePoint {
        /// The point's name.
        point: String,
        /// The frame's time, s.
        t_s: Real,
    },
    /// A point that is not in the first frame.
    #[error(
        "point `{point}` in the frame at t = {t_s} s is not in the first frame (t = {first_s} s), which fixes the point set"
    )]
    UnknownPoint {
        /// The point's name.
        point: String,
        /// The frame's time, s.
        t_s: Real,
        /// The first frame's time, s.
        first_s: Real,
    },
    /// Points of the first frame that a later frame lacks; reported at the
    /// first row of the next frame, or at the last line of the file.
    #[error(
        "{} the frame at t = {t_s} s lacks point{} {} (every frame must give every point of the first frame)",
        if *.at_end { "at end of file:" } else { "before this row:" },
        if .points.len() == 1 { "" } else { "s" },
        .points.iter().map(|p| format!("`{p}`")).collect::<Vec<_>>().join(", ")
    )]
    MissingPoints {
        /// The missing points, in the first frame's order.
        points: Vec<String>,
        /// The incomplete frame's time, s.
        t_s: Real,
        /// Whether it was found at the end of the file.
        at_end: bool,
    },
    /// A header but no data rows.
    #[error("no frames: the file has a header but no data rows")]
    NoFrames,
    /// Over a limit of `docs/limits.md` (frames, points per frame, size).
    #[error("{what}")]
    Limit {
        /// What exceeds which limit.
        what: String,
    },
}

/// An unreadable or invalid frames file. Displays as `path:LINE: message`
/// (or `path: message` when the file cannot be read).
#[derive(Debug, thiserror::Error)]
pub enum FramesError {
    /// The file could not be read.
    #[error("{}: cannot read the frames file: {error}", .path.display())]
    Io {
        /// The file as named.
        path: PathBuf,
        /// The I/O error (part of the message, not a separate source).
        error: std::io::Error,
    },
    /// A problem on one line.
    #[error("{}:{line}: {problem}", .path.display())]
    Line {
        /// The file as named.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        problem: FramesProblem,
    },
}

impl FramesError {
    /// The 1-based line of the problem, if it is on a line.
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::Io { .. } => None,
            Self::Line { line, .. } => Some(*line),
        }
    }

    /// The problem, if it is on a line.
    pub fn problem(&self) -> Option<&FramesProblem> {
        match self {
            Self::Io { .. } => None,
            Self::Line { problem, .. } => Some(problem),
        }
    }
}

/// Reads and validates a frames file. `period_s` (s), when given, bounds
/// the frame times to [0, period).
pub fn read_frames(path: &Path, period_s: Option<Real>) -> Result<Frames, FramesError> {
    use super::limits::{MAX_FRAMES_BYTES, ReadError, read_input};
    let text = match read_input(path, "frames file", MAX_FRAMES_BYTES) {
        Ok(t) => t,
        Err(ReadError::Io { error, .. }) => return Err(FramesError::Io { path: path.to_path_buf(), error }),
        Err(e @ ReadError::NotAFile { .. }) => {
            return Err(FramesError::Io { path: path.to_path_buf(), error: std::io::Error::other(e.to_string()) });
        }
        Err(e) => {
            return Err(FramesError::Line {
                path: path.to_path_buf(),
                line: 1,
                problem: FramesProblem::Limit { what: e.to_string() },
            });
        }
    };
    parse_frames(&text, path, period_s)
}

/// The frame being filled while reading.
struct OpenFrame {
    t_s: Real,
    xy: Vec<Option<Vec2>>,
}

impl OpenFrame {
    /// Names of the points the frame still lacks.
    fn missing(&self, points: &[String]) -> Vec<String> {
        self.xy.iter().zip(points).filter(|(p, _)| p.is_none()).map(|(_, n)| n.clone()).collect()
    }
}

/// Parses a number field, naming its column on failure.
fn number(text: &str, column: &'static str) -> Result<Real, FramesProblem> {
    let v: Real = text.parse().map_err(|_| FramesProblem::NotANumber { column, text: text.to_string() })?;
    if !v.is_finite() {
        return Err(FramesProblem::NonFinite { column, text: text.to_string() });
    }
    if let Some(why) = super::limits::absurd(v) {
        return Err(FramesProblem::Limit { what: format!("column `{column}`: {why}") });
    }
    Ok(v)
}

/// Parses and validates the text of a frames file; `path` is only used in
/// the errors. See [`read_frames`].
pub fn parse_frames(text: &str, path: &Path, period_s: Option<Real>) -> Result<Frames, FramesError> {
    let err = |line: usize, problem: FramesProblem| FramesError::Line { path: path.to_path_buf(), line, problem };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines =
        text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let last_line = text.lines().count().max(1);

    let Some((hline, header)) = lines.next() else {
        return Err(err(last_line, FramesProblem::MissingHeader));
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    if cols != FRAMES_HEADER {
        return Err(err(hline, FramesProblem::BadHeader { found: header.to_string() }));
    }

    let mut points: Vec<String> = Vec::new();
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut frames = Frames { times_s: Vec::new(), points: Vec::new(), xy_mm: Vec::new() };
    // The first frame is built in `first` (its point set grows); later
    // frames in `open` against the fixed set.
    let mut first: Option<(Real, Vec<Vec2>)> = None;
    let mut open: Option<OpenFrame> = None;

    for (ln, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != 4 {
            return Err(err(ln, FramesProblem::ColumnCount { found: fields.len() }));
        }
        let t = number(fields[0], "t_s").map_err(|p| err(ln, p))?;
        let name = fields[1];
        if name.is_empty() {
            return Err(err(ln, FramesProblem::EmptyPoint));
        }
        let mut xy = Vec2::zeros();
        for (k, column) in [(2, "x_mm"), (3, "y_mm")] {
            let v = number(fields[k], column).map_err(|p| err(ln, p))?;
            if v.abs() > MAX_COORD_MM {
                return Err(err(ln, FramesProblem::CoordinateRange { column, value: v }));
            }
            xy[k - 2] = v;
        }
        if t < 0.0 {
            return Err(err(ln, FramesProblem::NegativeTime { t_s: t }));
        }
        if let Some(p) = period_s
            && t >= p
        {
            return Err(err(ln, FramesProblem::BeyondPeriod { t_s: t, period_s: p }));
        }

        // The time of the frame being read, if any.
        let current = match (&first, &open) {
            (_, Some(o)) => Some(o.t_s),
            (Some((t0, _)), None) => Some(*t0),
            (None, None) => None,
        };
        if let Some(tc) = current {
            if t < tc {
                return Err(err(ln, FramesProblem::OutOfOrder { t_s: t, previous_s: tc }));
            }
            if t > tc && t < tc + 1e-6 {
                let what = format!("frame at t = {t} s is less than 1e-6 s after the frame at t = {tc} s");
                return Err(err(ln, FramesProblem::Limit { what }));
            }
            if t > tc {
                // A new frame starts: close the current one.
                if let Some(o) = open.take() {
                    let missing = o.missing(&points);
                    if !missing.is_empty() {
                        return Err(err(
                            ln,
                            FramesProblem::MissingPoints { points: missing, t_s: o.t_s, at_end: false },
                        ));
                    }
                    frames.times_s.push(o.t_s);
                    frames.xy_mm.push(o.xy.into_iter().flatten().collect());
                } else if let Some((t0, xy0)) = first.as_ref()
                    && frames.times_s.is_empty()
                {
                    frames.times_s.push(*t0);
                    frames.xy_mm.push(xy0.clone());
                }
                if frames.times_s.len() >= super::limits::MAX_ECHO_FRAMES {
                    let what =
                        format!("more than {} frames: the limit (docs/limits.md)", super::limits::MAX_ECHO_FRAMES);
                    return Err(err(ln, FramesProblem::Limit { what }));
                }
                open = Some(OpenFrame { t_s: t, xy: vec![None; points.len()] });
            }
        }

        match (&mut first, &mut open) {
            (None, _) => {
                if name.chars().count() > super::limits::MAX_NAME_CHARS {
                    let what = format!("a point name longer than {} characters", super::limits::MAX_NAME_CHARS);
                    return Err(err(ln, FramesProblem::Limit { what }));
                }
                points.push(name.to_string());
                index.insert(name.to_string(), 0);
                first = Some((t, vec![xy]));
            }
            (Some((t0, xy0)), None) => {
                if index.contains_key(name) {
                    return Err(err(ln, FramesProblem::DuplicatePoint { point: name.to_string(), t_s: *t0 }));
                }
                if points.len() >= super::limits::MAX_FRAME_POINTS {
                    let what = format!(
                        "more than {} points in a frame: the limit (docs/limits.md)",
                        super::limits::MAX_FRAME_POINTS
                    );
                    return Err(err(ln, FramesProblem::Limit { what }));
                }
                if name.chars().count() > super::limits::MAX_NAME_CHARS {
                    let what = format!("a point name longer than {} characters", super::limits::MAX_NAME_CHARS);
                    return Err(err(ln, FramesProblem::Limit { what }));
                }
                index.insert(name.to_string(), points.len());
                points.push(name.to_string());
                xy0.push(xy);
            }
            (Some((t0, _)), Some(o)) => {
                let Some(&k) = index.get(name) else {
                    return Err(err(
                        ln,
                        FramesProblem::UnknownPoint { point: name.to_string(), t_s: o.t_s, first_s: *t0 },
                    ));
                };
                if o.xy[k].is_some() {
                    return Err(err(ln, FramesProblem::DuplicatePoint { point: name.to_string(), t_s: o.t_s }));
                }
                o.xy[k] = Some(xy);
            }
        }
    }

    // End of file: close the last frame.
    match (first, open) {
        (None, _) => return Err(err(last_line, FramesProblem::NoFrames)),
        (Some((t0, xy0)), None) => {
            frames.times_s.push(t0);
            frames.xy_mm.push(xy0);
        }
        (Some(_), Some(o)) => {
            let missing = o.missing(&points);
            if !missing.is_empty() {
                return Err(err(last_line, FramesProblem::MissingPoints { points: missing, t_s: o.t_s, at_end: true }));
            }
            frames.times_s.push(o.t_s);
            frames.xy_mm.push(o.xy.into_iter().flatten().collect());
        }
    }
    frames.points = points;
    Ok(frames)
}

impl Frames {
    /// The index of a point in [`Frames::points`].
    pub fn point_index(&self, point: &str) -> Option<usize> {
        self.points.iter().position(|p| p == point)
    }

    /// The positions of one point over the frames, mm, one per frame.
    pub fn positions(&self, point: &str) -> Option<Vec<Vec2>> {
        let k = self.point_index(point)?;
        Some(self.xy_mm.iter().map(|f| f[k]).collect())
    }

    /// The periodic track (C2 periodic cubic spline, [`Track2`]) of one point
    /// through its digitised positions, with period `period_s` (s). `None`
    /// when the frames do not name the point. A last frame at t = period
    /// (within 1e-9 relative) is taken as the loop's closure and dropped;
    /// any other time at or beyond the period is a [`TrackError`].
    pub fn track(&self, point: &str, period_s: Real) -> Option<Result<Track2, TrackError>> {
        let xy = self.positions(point)?;
        let mut n = self.times_s.len();
        if n > 1 {
            let last = self.times_s[n - 1];
            if (last - period_s).abs() <= 1e-9 * period_s.abs().max(1.0) {
                n -= 1;
            }
        }
        Some(Track2::new(&self.times_s[..n], &xy[..n], period_s))
    }
}

impl fmt::Display for Frames {
    /// A one-line summary: number of frames, points and the time span.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (a, b) = match (self.times_s.first(), self.times_s.last()) {
            (Some(a), Some(b)) => (*a, *b),
            _ => (0.0, 0.0),
        };
        write!(f, "{} frames of {} points, t = {a}…{b} s", self.times_s.len(), self.points.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, period: Option<Real>) -> Result<Frames, FramesError> {
        parse_frames(text, Path::new("frames/case.csv"), period)
    }

    /// The error's line and its Display, which must start with `file:line:`.
    fn fails_at(text: &str, period: Option<Real>, line: usize, needle: &str) -> FramesProblem {
        let e = parse(text, period).expect_err("should fail");
        let msg = e.to_string();
        assert_eq!(e.line(), Some(line), "{msg}");
        assert!(msg.starts_with(&format!("frames/case.csv:{line}: ")), "{msg}");
        assert!(msg.contains(needle), "`{needle}` not in: {msg}");
        e.problem().unwrap().clone() // ok: test
    }

    const GOOD: &str = "\
# digitised by hand, dt = 0.07 s
t_s, point, x_mm, y_mm

0.00,AL:0,-14.0,0.0
0.00,AL:1,-10.0,-2.0
0.00 , PMA , -3.0 , -27.0
# next frame
0.07,AL:1,-9.8,-2.2
0.07,AL:0,-13.9,0.1
0.07,PMA,-3.1,-26.9
0.14,AL:0,-13.7,0.3
0.14,AL:1,-9.5,-2.5
0.14,PMA,-3.2,-26.7
";

    #[test]
    fn reads_a_good_file() {
        let f = parse(GOOD, Some(0.91)).unwrap(); // ok: test
        assert_eq!(f.points, ["AL:0", "AL:1", "PMA"]);
        assert_eq!(f.times_s, [0.0, 0.07, 0.14]);
        assert_eq!(f.xy_mm.len(), 3);
        // Rows of a frame may come in any order; the point index is fixed.
        assert_eq!(f.xy_mm[1][0], Vec2::new(-13.9, 0.1));
        assert_eq!(f.xy_mm[1][1], Vec2::new(-9.8, -2.2));
        assert_eq!(f.xy_mm[0][2], Vec2::new(-3.0, -27.0));
        assert_eq!(f.positions("PMA").unwrap()[2], Vec2::new(-3.2, -26.7)); // ok: test
        assert!(f.to_string().starts_with("3 frames of 3 points"));
    }

    #[test]
    fn reads_a_file_from_disk_and_reports_io_errors() {
        let dir = std::env::temp_dir().join(format!("chordplan-frames-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap(); // ok: test
        let p = dir.join("f.csv");
        std::fs::write(&p, GOOD).unwrap(); // ok: test
        let f = read_frames(&p, None).unwrap(); // ok: test
        assert_eq!(f.times_s.len(), 3);
        std::fs::remove_file(&p).unwrap(); // ok: test
        let e = read_frames(&p, None).unwrap_err();
        assert!(matches!(e, FramesError::Io { .. }));
        assert!(e.to_string().contains("cannot read"), "{e}");
        std::fs::remove_dir(&dir).ok();
    }

    #[test]
    fn single_frame_and_crlf() {
        let f = parse("t_s,point,x_mm,y_mm\r\n0.1,PMA,1,2\r\n0.1,AL:0,3,4\r\n", None).unwrap(); // ok: test
        assert_eq!(f.times_s, [0.1]);
        assert_eq!(f.points, ["PMA", "AL:0"]);
    }

    #[test]
    fn header_errors() {
        fails_at("", None, 1, "empty file");
        fails_at("# only a comment\n\n", None, 2, "empty file");
        fails_at("# c\nt,point,x_mm,y_mm\n0,A,1,1\n", None, 2, "bad header");
        fails_at("point,t_s,x_mm,y_mm\n", None, 1, "in that order");
        fails_at("t_s,point,x_mm,y_mm,z_mm\n", None, 1, "bad header");
        fails_at("t_s,point,x_mm,y_mm\n# nothing\n", None, 2, "no data rows");
    }

    #[test]
    fn column_and_number_errors() {
        let h = "t_s,point,x_mm,y_mm\n";
        let p = fails_at(&format!("{h}0,A,1\n"), None, 2, "found 3");
        assert_eq!(p, FramesProblem::ColumnCount { found: 3 });
        fails_at(&format!("{h}0,A,1,2,3\n"), None, 2, "expected 4 columns");
        fails_at(&format!("{h}0,A,1,2\nabc,A,1,2\n"), None, 3, "column `t_s`: `abc`");
        fails_at(&format!("{h}0,A,1,2\n0,B,1,y\n"), None, 3, "column `y_mm`");
        fails_at(&format!("{h}0,A,,2\n"), None, 2, "column `x_mm`: `` is not a number");
        fails_at(&format!("{h}0,A,NaN,2\n"), None, 2, "`x_mm`: `NaN` is not a finite");
        fails_at(&format!("{h}0,A,1,inf\n"), None, 2, "`y_mm`: `inf` is not a finite");
        fails_at(&format!("{h}0,,1,2\n"), None, 2, "`point` is empty");
    }

    #[test]
    fn range_errors() {
        let h = "t_s,point,x_mm,y_mm\n";
        fails_at(&format!("{h}0,A,1,2\n0,B,-200.5,2\n"), None, 3, "-200.5 mm is outside");
        fails_at(&format!("{h}0,A,1,250\n"), None, 2, "`y_mm`: 250 mm");
        // Exactly 200 mm is allowed.
        assert!(parse(&format!("{h}0,A,200,-200\n"), None).is_ok());
        fails_at(&format!("{h}-0.07,A,1,2\n"), None, 2, "negative");
        fails_at(&format!("{h}0,A,1,2\n0.91,A,1,2\n"), Some(0.91), 3, "not below the period 0.91");
        // Without a period any t >= 0 is fine.
        assert!(parse(&format!("{h}0,A,1,2\n0.91,A,1,2\n"), None).is_ok());
    }

    #[test]
    fn frame_order_errors() {
        let h = "t_s,point,x_mm,y_mm\n";
        let text = format!("{h}0,A,1,2\n0.14,A,1,2\n0.07,A,1,2\n");
        let p = fails_at(&text, None, 4, "out of order");
        assert_eq!(p, FramesProblem::OutOfOrder { t_s: 0.07, previous_s: 0.14 });
        // Going back to the first frame's time.
        fails_at(&format!("{h}0.07,A,1,2\n0.0,A,1,2\n"), None, 3, "t = 0.07 s");
    }

    #[test]
    fn duplicate_point_errors() {
        let h = "t_s,point,x_mm,y_mm\n";
        fails_at(&format!("{h}0,A,1,2\n0,A,1,2\n"), None, 3, "`A` appears twice in the frame at t = 0 s");
        fails_at(
            &format!("{h}0,A,1,2\n0,B,1,2\n0.07,B,1,2\n0.07,B,1,2\n"),
            None,
            5,
            "`B` appears twice in the frame at t = 0.07 s",
        );
    }

    #[test]
    fn missing_point_errors() {
        let h = "t_s,point,x_mm,y_mm\n";
        // Reported at the first row of the next frame.
        let text = format!("{h}0,A,1,2\n0,B,1,2\n0,C,1,2\n0.07,A,1,2\n0.14,A,1,2\n");
        let p = fails_at(&text, None, 6, "frame at t = 0.07 s lacks points `B`, `C`");
        assert!(matches!(p, FramesProblem::MissingPoints { at_end: false, .. }));
        // Reported at the end of the file (its last line, comments included).
        let text = format!("{h}0,A,1,2\n0,B,1,2\n0.07,B,1,2\n# end\n");
        let p = fails_at(&text, None, 5, "at end of file: the frame at t = 0.07 s lacks point `A`");
        assert!(matches!(p, FramesProblem::MissingPoints { at_end: true, .. }));
    }

    #[test]
    fn unknown_point_error() {
        let h = "t_s,point,x_mm,y_mm\n";
        let text = format!("{h}0,A,1,2\n0.07,A,1,2\n0.07,PMP,1,2\n");
        fails_at(&text, None, 4, "point `PMP` in the frame at t = 0.07 s is not in the first frame");
    }

    #[test]
    fn track_of_a_point() {
        // Frames of a point on a circle over a period of 0.91 s, with the
        // last frame repeating the first at t = period.
        let p = 0.91;
        let n = 13;
        let mut text = String::from("t_s,point,x_mm,y_mm\n");
        for k in 0..=n {
            let t = k as Real * 0.07;
            let w = 2.0 * std::f64::consts::PI * t / p;
            text += &format!("{t},E,{},{}\n", 3.0 * w.cos(), 3.0 * w.sin());
            text += &format!("{t},H,1.0,2.0\n");
        }
        let f = parse(&text, None).unwrap(); // ok: test
        assert_eq!(f.times_s.len(), 14);
        let tr = f.track("E", p).unwrap().unwrap(); // ok: test
        for k in 0..n {
            let t = k as Real * 0.07;
            assert!((tr.eval(t) - f.xy_mm[k][0]).norm() < 1e-12);
        }
        assert!((tr.eval(0.3).norm() - 3.0).abs() < 1e-2);
        let h = f.track("H", p).unwrap().unwrap(); // ok: test
        assert!((h.eval(0.5) - Vec2::new(1.0, 2.0)).norm() < 1e-12);
        assert!(f.track("nope", p).is_none());
        // A period shorter than the frames is a typed error, not a panic.
        assert!(matches!(f.track("E", 0.5), Some(Err(TrackError::TimeOutOfRange { .. }))));
    }
}
