//! `[pressure]`, `[motion]` and `[expected]`: the small sections.

use super::ctx::{Ctx, MIN_DT_S};
use crate::case::limits;
use crate::case::model::*;
use crate::case::node_name::{self, resolve_global_point};
use crate::case::schema::*;
use crate::case::spans::FieldPath;
use std::path::{Path, PathBuf};

/// `[pressure]`: the peak, the periodic samples, the model's name.
pub(super) fn build_pressure(rp: &RawPressure, case: &mut Case, ctx: &mut Ctx) {
    let pr = FieldPath::root().key("pressure");
    if let Some(v) = rp.peak_mmhg {
        ctx.range(&pr.key("peak_mmhg"), v, 0.0, 400.0, false, "mmHg");
        case.pressure.peak_mmhg = v;
    }
    if let Some(s) = &rp.samples {
        let sp = pr.key("samples");
        if s.len() < 2 {
            ctx.err(&sp, "at least 2 samples [t_s, dp_mmHg] are required");
        }
        let mut last = -1.0;
        for (k, [t, dp]) in s.iter().enumerate() {
            let ep = sp.idx(k);
            if ctx.range(&ep.idx(0), *t, 0.0, case.slice.period_s, false, "s (0 to slice.period_s)")
                && *t < last + MIN_DT_S
            {
                ctx.err(
                    &ep.idx(0),
                    format!("sample times must increase strictly (by at least {MIN_DT_S} s): {t} after {last}"),
                );
            }
            ctx.range(&ep.idx(1), *dp, -400.0, 400.0, false, "mmHg");
            last = *t;
            case.pressure.samples.push((*t, *dp));
        }
    }
    if rp.model.is_some() && rp.samples.is_some() {
        ctx.err(&pr.key("model"), "give either pressure.samples or pressure.model, not both");
    }
    case.pressure.model = rp.model;
}

/// `[motion]`: the frames file (resolved against the case file's folder)
/// and the explicit tracks; `false` when the tracks are over their limit.
pub(super) fn build_motion(m: &RawMotion, file: &Path, case: &mut Case, ctx: &mut Ctx) -> bool {
    let mp = FieldPath::root().key("motion");
    if let Some(f) = &m.frames_csv {
        let base = file.parent().unwrap_or(Path::new("."));
        let full: PathBuf = base.join(f);
        if !full.is_file() {
            ctx.err(&mp.key("frames_csv"), format!("frames file `{}` does not exist", full.display()));
        }
        case.motion.frames_csv = Some(full);
    }
    if !ctx.count(&mp.key("track"), "tracks", m.track.len(), limits::MAX_TRACKS) {
        return false;
    }
    for (name, tr) in &m.track {
        let tp = mp.key("track").key(name);
        if resolve_global_point(case, name).is_none() {
            ctx.err(&tp, format!("track for `{name}`: no such point (a papillary tip or a leaflet node AL:k / PL:k)"));
            continue;
        }
        if tr.t_s.is_empty() {
            ctx.err(&tp.key("t_s"), "a track needs at least one sample");
        }
        if tr.t_s.len() != tr.xy_mm.len() {
            ctx.err(&tp.key("xy_mm"), format!("{} positions for {} times", tr.xy_mm.len(), tr.t_s.len()));
        }
        let mut last = -1.0;
        for (k, t) in tr.t_s.iter().enumerate() {
            let ok = t.is_finite() && *t >= 0.0 && *t < case.slice.period_s;
            if !ok {
                ctx.err(
                    &tp.key("t_s").idx(k),
                    format!("{t} is out of range: expected [0, {}) s (0 <= t < slice.period_s)", case.slice.period_s),
                );
            } else if *t < last + MIN_DT_S {
                ctx.err(
                    &tp.key("t_s").idx(k),
                    format!("track times must increase strictly (by at least {MIN_DT_S} s): {t} after {last}"),
                );
            }
            last = *t;
        }
        let mut xy = Vec::new();
        for (k, p) in tr.xy_mm.iter().enumerate() {
            if let Some(v) = ctx.point(&tp.key("xy_mm").idx(k), p) {
                xy.push(v);
            }
        }
        // A surgeon's name (`AL:edge`, `PL:edge-4mm`) tracks the node it
        // maps to, so the kinematics prescribe that node.
        let point = match node_name::resolve(&case.leaflets, name) {
            Some((side, node, Some(_))) => format!("{}:{node}", side.as_str()),
            _ => name.clone(),
        };
        case.motion.tracks.push(Track { point, t_s: tr.t_s.clone(), xy_mm: xy });
    }
    true
}

/// `[expected]`: the best known optimum of a regression.
pub(super) fn build_expected(e: &RawExpected, ctx: &mut Ctx) -> Expected {
    let ep = FieldPath::root().key("expected");
    let feasible = e.feasible.unwrap_or(true);
    let best_peak_n = match (feasible, e.best_peak_n) {
        (true, Some(b)) => {
            ctx.range(&ep.key("best_peak_n"), b, 1e-6, 1e4, false, "N");
            Some(b)
        }
        (true, None) => {
            ctx.err(
                &ep.key("best_peak_n"),
                "missing: the best known optimum (or `feasible = false` when no layout meets the limits)",
            );
            None
        }
        (false, Some(_)) => {
            ctx.err(&ep.key("best_peak_n"), "`feasible = false` says no layout meets the limits: it has no optimum");
            None
        }
        (false, None) => None,
    };
    let rel_tol = e.rel_tol.unwrap_or(0.01);
    ctx.range(&ep.key("rel_tol"), rel_tol, 1e-9, 1.0, false, "");
    Expected { best_peak_n, rel_tol }
}
