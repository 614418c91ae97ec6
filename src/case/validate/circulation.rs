//! `[circulation]` (overrides of the Korakianitis-Shi parameters),
//! `[[load_case]]`, and `pressure.model`: the orbit of the case's
//! circulation that drives the valve.

use super::ctx::Ctx;
use crate::case::model::*;
use crate::case::schema::*;
use crate::case::spans::FieldPath;
use crate::circulation::drive::{DRIVE_PERIOD_S, transmitral_dp};
use std::collections::HashSet;

/// `[circulation]`: overrides of the Korakianitis-Shi parameters, each
/// range-checked (model.md "Circulation").
pub(super) fn build_circulation(raw: &RawCase, case: &mut Case, ctx: &mut Ctx) {
    use crate::circulation::korakianitis_shi::{Valve, Vessel};
    let Some(rc) = &raw.circulation else {
        return;
    };
    let p = FieldPath::root().key("circulation");
    let k = &mut case.circulation;
    if let Some(v) = rc.total_volume_ml {
        ctx.range(&p.key("total_volume_ml"), v, 300.0, 5000.0, false, "ml");
        k.total_volume_ml = v;
    }
    let chambers =
        [("lv", &rc.lv, &mut k.lv), ("la", &rc.la, &mut k.la), ("rv", &rc.rv, &mut k.rv), ("ra", &rc.ra, &mut k.ra)];
    for (name, over, ch) in chambers {
        let Some(o) = over else { continue };
        let cp = p.key(name);
        if let Some(v) = o.e_min {
            ctx.range(&cp.key("e_min"), v, 0.0, 10.0, true, "mmHg/ml");
            ch.e_min = v;
        }
        if let Some(v) = o.e_max {
            ctx.range(&cp.key("e_max"), v, 0.0, 20.0, true, "mmHg/ml");
            ch.e_max = v;
        }
        if let Some(v) = o.v_ref {
            ctx.range(&cp.key("v_ref"), v, 0.0, 300.0, false, "ml");
            ch.v_ref = v;
        }
        if ch.e_max < ch.e_min {
            ctx.err(
                &cp,
                format!("e_max {} is below e_min {}: the end-systolic elastance is the larger one", ch.e_max, ch.e_min),
            );
        }
    }
    let valves: [(&str, &Option<RawValve>, &mut Valve); 4] = [
        ("mitral", &rc.mitral, &mut k.mitral),
        ("aortic", &rc.aortic, &mut k.aortic),
        ("tricuspid", &rc.tricuspid, &mut k.tricuspid),
        ("pulmonary", &rc.pulmonary, &mut k.pulmonary),
    ];
    for (name, over, va) in valves {
        let Some(o) = over else { continue };
        let vp = p.key(name);
        if let Some(v) = o.cq {
            ctx.range(&vp.key("cq"), v, 0.0, 5000.0, true, "ml/s/mmHg^0.5");
            va.cq = v;
        }
        if let Some(v) = o.rra {
            ctx.range(&vp.key("rra"), v, 0.0, 1.0, false, "(relative regurgitant area)");
            va.rra = v;
        }
    }
    let vessels: [(&str, &Option<RawVessel>, &mut Vessel, bool); 6] = [
        ("systemic_sinus", &rc.systemic_sinus, &mut k.systemic_sinus, true),
        ("systemic_artery", &rc.systemic_artery, &mut k.systemic_artery, true),
        ("systemic_vein", &rc.systemic_vein, &mut k.systemic_vein, false),
        ("pulmonary_sinus", &rc.pulmonary_sinus, &mut k.pulmonary_sinus, true),
        ("pulmonary_artery", &rc.pulmonary_artery, &mut k.pulmonary_artery, true),
        ("pulmonary_vein", &rc.pulmonary_vein, &mut k.pulmonary_vein, false),
    ];
    for (name, over, ve, has_l) in vessels {
        let Some(o) = over else { continue };
        let vp = p.key(name);
        if let Some(v) = o.r {
            ctx.range(&vp.key("r"), v, 0.0, 20.0, true, "mmHg·s/ml");
            ve.r = v;
        }
        if let Some(v) = o.c {
            ctx.range(&vp.key("c"), v, 0.0, 200.0, true, "ml/mmHg");
            ve.c = v;
        }
        if let Some(v) = o.l {
            if has_l {
                ctx.range(&vp.key("l"), v, 0.0, 0.1, true, "mmHg·s²/ml");
                ve.l = v;
            } else {
                ctx.err(&vp.key("l"), format!("`{name}` has no inertance in this model (the veins are R and C only)"));
            }
        }
    }
}

/// `[[load_case]]`: a name, and either a peak pressure or a scaled
/// circulation.
pub(super) fn build_load_cases(raw: &RawCase, case: &mut Case, ctx: &mut Ctx) {
    let mut names = HashSet::new();
    for (i, lc) in raw.load_case.iter().enumerate() {
        let p = FieldPath::root().key("load_case").idx(i);
        if lc.name.trim().is_empty() {
            ctx.err(&p.key("name"), "the load case name is empty");
        } else if !names.insert(lc.name.clone()) {
            ctx.err(&p.key("name"), format!("load case name `{}` is used twice", lc.name));
        }
        let scaled = lc.heart_rate_bpm.is_some() || lc.e_max_scale.is_some() || lc.systemic_r_scale.is_some();
        let kind = match (lc.peak_mmhg, scaled) {
            (Some(_), true) => {
                ctx.err(
                    &p.key("peak_mmhg"),
                    "give either peak_mmhg or a scaled circulation (heart_rate_bpm, e_max_scale, systemic_r_scale), not both",
                );
                continue;
            }
            (None, false) => {
                ctx.err(&p, "a load case needs peak_mmhg, or one of heart_rate_bpm, e_max_scale, systemic_r_scale");
                continue;
            }
            (Some(v), false) => {
                ctx.range(&p.key("peak_mmhg"), v, 0.0, 400.0, true, "mmHg");
                LoadKind::Peak { peak_mmhg: v }
            }
            (None, true) => {
                if let Some(v) = lc.heart_rate_bpm {
                    ctx.range(&p.key("heart_rate_bpm"), v, 30.0, 220.0, false, "beats/min");
                }
                let e = lc.e_max_scale.unwrap_or(1.0);
                ctx.range(&p.key("e_max_scale"), e, 0.1, 5.0, false, "");
                let r = lc.systemic_r_scale.unwrap_or(1.0);
                ctx.range(&p.key("systemic_r_scale"), r, 0.1, 5.0, false, "");
                LoadKind::Scaled { heart_rate_bpm: lc.heart_rate_bpm, e_max_scale: e, systemic_r_scale: r }
            }
        };
        case.load_cases.push(LoadCase { name: lc.name.clone(), kind });
    }
}

/// `pressure.model = "korakianitis-shi"`: the orbit of the case's
/// circulation at the slice's period gives dp(t)
/// ([`crate::circulation::drive`]), and `peak_mmhg` defaults to its peak.
/// Only on an otherwise valid case; an orbit that cannot drive the valve
/// is an input error. The Case keeps dp(t) (the mechanics' cycle and the
/// load cases read it), computed once so every command sees the same
/// pressure.
pub(super) fn resolve_pressure_model(raw: &RawCase, case: &mut Case, ctx: &mut Ctx) {
    case.pressure.peak_given = raw.pressure.as_ref().is_some_and(|p| p.peak_mmhg.is_some());
    if case.pressure.model != Some(PressureModelName::KorakianitisShi) || !ctx.issues.is_empty() {
        return;
    }
    let mp = FieldPath::root().key("pressure").key("model");
    let period = case.slice.period_s;
    let (lo, hi) = DRIVE_PERIOD_S;
    if !(lo..=hi).contains(&period) {
        ctx.err(
            &FieldPath::root().key("slice").key("period_s"),
            format!("{period} s is out of range for the circulation model: expected [{lo}, {hi}] s (30-240 beats/min)"),
        );
        return;
    }
    match transmitral_dp(&case.circulation, period) {
        Ok(d) if d.peak_mmhg.is_nan() || d.peak_mmhg > 400.0 => ctx.err(
            &mp,
            format!(
                "the circulation of this case ([circulation]) peaks at a transmitral pressure of {:.0} mmHg, beyond the plausible 400 mmHg",
                d.peak_mmhg
            ),
        ),
        Ok(d) => {
            if !case.pressure.peak_given {
                case.pressure.peak_mmhg = d.peak_mmhg;
            }
            case.pressure.circulation_dp = d.dp;
        }
        Err(e) => ctx.err(&mp, format!("the circulation of this case ([circulation]) cannot drive the valve: {e}")),
    }
}
