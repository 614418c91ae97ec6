//! Plausibility: dimensions and pressures a real valve can have. A value far
//! outside is an error that names the field, the value, the expected range
//! and the likely unit slip (cm for mm, kPa for mmHg); a borderline value
//! is one warning line. The ranges and their sources are in
//! `docs/limits.md` ("Plausible ranges").
//!
//! Published dimensions (`problems/intact.toml` cites them): annulus
//! antero-posterior diameter 30.8 +/- 4.4 mm, anterior leaflet 20-24 mm,
//! posterior 10-16 mm, papillary tips 26-27 mm below the annulus, peak
//! transmitral pressure 95-120 mmHg, neochordae sewn at 15-30 mm.

use super::ctx::Ctx;
use crate::Real;
use crate::case::model::{Case, Side};
use crate::case::schema::ChordaKind;
use crate::case::schema::RawCase;
use crate::case::spans::FieldPath;

/// An error range and a warning range of one quantity, in its unit.
#[derive(Clone, Copy, Debug)]
pub struct Plausible {
    /// Outside this: an error.
    pub error: (Real, Real),
    /// Outside this (and inside `error`): a warning.
    pub typical: (Real, Real),
}

/// Anterior leaflet length along its nodes, mm.
pub const AL_LENGTH_MM: Plausible = Plausible { error: (6.0, 60.0), typical: (15.0, 35.0) };
/// Posterior leaflet length along its nodes, mm.
pub const PL_LENGTH_MM: Plausible = Plausible { error: (4.0, 50.0), typical: (7.0, 25.0) };
/// Distance between the two hinges (annulus, antero-posterior), mm.
pub const ANNULUS_MM: Plausible = Plausible { error: (10.0, 80.0), typical: (20.0, 45.0) };
/// Distance of a papillary tip from the middle of the annulus, mm.
pub const PAPILLARY_MM: Plausible = Plausible { error: (8.0, 80.0), typical: (15.0, 40.0) };
/// Peak transmitral pressure, mmHg (0 is allowed with a warning: no load).
pub const PEAK_MMHG: Plausible = Plausible { error: (20.0, 300.0), typical: (60.0, 200.0) };
/// Neochord length (sewn, or a plan's bounds), mm.
pub const NEOCHORD_MM: Plausible = Plausible { error: (5.0, 80.0), typical: (10.0, 40.0) };

/// 1 mmHg in Pa.
const PA_PER_MMHG: Real = 133.322;
/// 1 kPa in mmHg.
const KPA_TO_MMHG: Real = 7.500_62;

/// A hint for a value below its range: the unit slip that would put it in.
fn slip_low(v: Real, p: &Plausible, unit: &str) -> String {
    if unit == "mm" && v * 10.0 >= p.error.0 && v * 10.0 <= p.error.1 {
        format!("; was it given in cm? ({v:.3} cm = {:.1} mm)", v * 10.0)
    } else if unit == "mmHg" && v * KPA_TO_MMHG >= p.error.0 && v * KPA_TO_MMHG <= p.error.1 {
        format!("; is it a kPa value? ({v} kPa = {:.0} mmHg)", v * KPA_TO_MMHG)
    } else {
        String::new()
    }
}

/// A hint for a value above its range.
fn slip_high(v: Real, p: &Plausible, unit: &str) -> String {
    if unit == "mm" && v / 10.0 >= p.error.0 && v / 10.0 <= p.error.1 {
        format!("; was it given in tenths of a mm? ({:.1} mm)", v / 10.0)
    } else if unit == "mmHg" && v / PA_PER_MMHG >= p.error.0 && v / PA_PER_MMHG <= p.error.1 {
        format!("; is it a Pa value? ({v} Pa = {:.0} mmHg)", v / PA_PER_MMHG)
    } else {
        String::new()
    }
}

/// Checks one quantity: an error outside `p.error`, a warning outside
/// `p.typical`.
fn check_one(ctx: &mut Ctx, path: &FieldPath, what: &str, v: Real, p: &Plausible, unit: &str) {
    let (lo, hi) = p.error;
    if v < lo {
        let hint = slip_low(v, p, unit);
        ctx.err(path, format!("{what} {v:.3} {unit} is implausibly small: expected {lo} to {hi} {unit}{hint}"));
    } else if v > hi {
        let hint = slip_high(v, p, unit);
        ctx.err(path, format!("{what} {v:.3} {unit} is implausibly large: expected {lo} to {hi} {unit}{hint}"));
    } else if v < p.typical.0 || v > p.typical.1 {
        ctx.warn(
            path,
            format!("{what} {v:.2} {unit} is unusual (typical {} to {} {unit}); check it", p.typical.0, p.typical.1),
        );
    }
}

/// The plausibility checks of a case that passed every range check.
pub(super) fn check(case: &Case, raw: &RawCase, ctx: &mut Ctx) {
    let root = FieldPath::root();
    for side in Side::BOTH {
        let l = case.leaflet(side);
        let len: Real = l.nodes.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let p = if side == Side::AL { &AL_LENGTH_MM } else { &PL_LENGTH_MM };
        let path = root.key("leaflet").key(side.as_str()).key("points_mm");
        check_one(ctx, &path, &format!("{} length", side.as_str()), len, p, "mm");
    }
    let h0 = case.leaflet(Side::AL).nodes[0];
    let h1 = case.leaflet(Side::PL).nodes[0];
    let annulus = (h1 - h0).norm();
    let apath = root.key("leaflet").key("PL").key("points_mm").idx(0);
    check_one(ctx, &apath, "annulus (hinge to hinge)", annulus, &ANNULUS_MM, "mm");
    let mid = (h0 + h1) * 0.5;
    for pm in &case.papillary {
        let d = (pm.pos - mid).norm();
        let path = root.key("papillary").key(&pm.name);
        check_one(ctx, &path, &format!("papillary tip {} to the annulus", pm.name), d, &PAPILLARY_MM, "mm");
    }
    if raw.pressure.as_ref().and_then(|p| p.peak_mmhg).is_some() {
        let path = root.key("pressure").key("peak_mmhg");
        let v = case.pressure.peak_mmhg;
        if v == 0.0 {
            ctx.warn(&path, "peak pressure 0 mmHg: the mechanical solve carries no load");
        } else {
            check_one(ctx, &path, "peak pressure", v, &PEAK_MMHG, "mmHg");
        }
    }
    if !case.pressure.samples.is_empty() {
        let peak = case.pressure.samples.iter().map(|s| s.1).fold(Real::NEG_INFINITY, Real::max);
        if peak > 0.0 {
            let path = root.key("pressure").key("samples");
            check_one(ctx, &path, "peak of the pressure samples", peak, &PEAK_MMHG, "mmHg");
        }
    }
    for (i, c) in case.chordae.iter().enumerate() {
        if c.kind == ChordaKind::Neochord
            && let Some(s) = c.segments.first()
        {
            let path = root.key("chorda").idx(i).key("length_mm");
            check_one(ctx, &path, "neochord length", s.rest_mm, &NEOCHORD_MM, "mm");
        }
    }
    if let Some(plan) = &case.plan
        && raw.plan.as_ref().is_some_and(|p| p.length_mm.is_some())
    {
        let (lo, hi) = plan.length_mm;
        let path = root.key("plan").key("length_mm");
        let p = &NEOCHORD_MM;
        if hi < p.error.0 {
            let hint = slip_low(hi, p, "mm");
            ctx.err(
                &path,
                format!(
                    "[{lo}, {hi}] mm: no neochord that short is sewn (expected lengths {} to {} mm){hint}",
                    p.error.0, p.error.1
                ),
            );
        } else if lo > p.error.1 {
            ctx.err(
                &path,
                format!("[{lo}, {hi}] mm: no neochord that long is sewn (expected {} to {} mm)", p.error.0, p.error.1),
            );
        } else if hi < p.typical.0 || lo > p.typical.1 {
            ctx.warn(
                &path,
                format!("[{lo}, {hi}] mm is unusual for neochordae (typical {} to {} mm)", p.typical.0, p.typical.1),
            );
        }
    }
}
