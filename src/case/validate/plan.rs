//! `[plan]` (the decision space of the planner and its constraints) and
//! `[uncertainty]` (the Monte Carlo of a valve).

use super::chordae::build_suture;
use super::ctx::Ctx;
use super::hints::closest;
use crate::Real;
use crate::case::limits;
use crate::case::model::*;
use crate::case::node_name;
use crate::case::schema::*;
use crate::case::settings::SettingError;
use crate::case::spans::FieldPath;

pub(super) fn build_plan(case: &Case, rp: &RawPlan, p: &FieldPath, ctx: &mut Ctx) -> Option<Plan> {
    let mut plan = Plan::default();
    if let Some(n) = rp.max_neochordae {
        if !(0..=limits::MAX_NEOCHORDAE as i64).contains(&n) {
            ctx.err(
                &p.key("max_neochordae"),
                format!("{n} is out of range: expected 0 to {} (docs/limits.md)", limits::MAX_NEOCHORDAE),
            );
        } else {
            plan.max_neochordae = n as usize;
        }
    }
    let ap = p.key("attach");
    if rp.attach.is_empty() {
        ctx.err(&ap, "at least one candidate attachment node is required");
    }
    for (k, a) in rp.attach.iter().enumerate() {
        match case.leaflet_node(a) {
            Some((side, node)) if node >= 1 && node <= case.leaflet(side).links => {
                if plan.attach.contains(&(side, node)) {
                    ctx.err(&ap.idx(k), format!("`{a}` is listed twice"));
                }
                plan.attach.push((side, node));
            }
            Some((_, 0)) => {
                ctx.err(
                    &ap.idx(k),
                    format!("`{a}` is the annulus hinge: a neochord is sewn to a leaflet node 1 or more"),
                );
            }
            Some((side, _)) => ctx.err(
                &ap.idx(k),
                format!("`{a}` does not exist: {} has nodes 1 to {}", side.as_str(), case.leaflet(side).links),
            ),
            None => ctx.err(
                &ap.idx(k),
                node_name::node_name_problem(case, a)
                    .unwrap_or_else(|| format!("`{a}` is not a leaflet node (AL:k, AL:edge or AL:edge-Xmm)")),
            ),
        }
    }
    let anp = p.key("anchor");
    if rp.anchor.is_empty() {
        ctx.err(&anp, "at least one candidate anchor (papillary tip) is required");
    }
    for (k, a) in rp.anchor.iter().enumerate() {
        match case.papillary_index(a) {
            Some(i) => {
                if plan.anchor.contains(&i) {
                    ctx.err(&anp.idx(k), format!("`{a}` is listed twice"));
                }
                plan.anchor.push(i);
            }
            None => {
                let near = closest(a, case.papillary.iter().map(|p| p.name.as_str()))
                    .map(|c| format!("; did you mean `{c}`?"))
                    .unwrap_or_default();
                ctx.err(&anp.idx(k), format!("`{a}` is not a papillary tip{near}"))
            }
        }
    }
    if let Some([lo, hi]) = rp.length_mm {
        plan.length_mm = (lo, hi);
    }
    plan.suture = build_suture(rp.suture.as_ref());
    // The settings' own problems (Plan::validate) are reported where the
    // file format has them: the lengths and the suture before `may_cut`,
    // the constraints and the size of the decision space before `top`.
    let before_may_cut = ctx.issues.len();
    if let Some(mc) = &rp.may_cut
        && ctx.count(&p.key("may_cut"), "segments that may be cut", mc.len(), limits::MAX_MAY_CUT)
    {
        for (k, s) in mc.iter().enumerate() {
            let ep = p.key("may_cut").idx(k);
            let parsed = s.rsplit_once('/').and_then(|(c, i)| {
                let ci = case.chordae.iter().position(|ch| ch.name == c)?;
                let si: usize = i.parse().ok()?;
                Some((ci, si))
            });
            match parsed {
                Some((ci, si)) if si < case.chordae[ci].segments.len() => {
                    if case.chordae[ci].kind == ChordaKind::Neochord {
                        ctx.err(&ep, format!("`{s}` is a neochord: only native segments can be cut"));
                    }
                    let r = SegmentRef { chorda: ci, segment: si };
                    if plan.may_cut.contains(&r) {
                        ctx.err(&ep, format!("`{s}` is listed twice"));
                    }
                    plan.may_cut.push(r);
                }
                Some((ci, si)) => ctx.err(
                    &ep,
                    format!(
                        "`{s}`: chorda `{}` has segments 0 to {}, not {si}",
                        case.chordae[ci].name,
                        case.chordae[ci].segments.len() - 1
                    ),
                ),
                None => ctx.err(&ep, format!("`{s}` is not CHORDA/segment-index of a chorda in this case")),
            }
        }
    }
    let before_top = ctx.issues.len();
    if let Some(v) = rp.safety_factor {
        plan.safety_factor = v;
    }
    if let Some(v) = rp.tissue_limits {
        plan.tissue_limits = v;
    }
    if let Some(v) = rp.coaptation_min_mm {
        plan.coaptation_min_mm = v;
    }
    if let Some(v) = rp.prolapse_max_mm {
        plan.prolapse_max_mm = v;
    }
    if let Some(v) = rp.length_tolerance_mm {
        plan.length_tolerance_mm = v;
    }
    if let Some(v) = rp.objective {
        plan.objective = v;
    }
    if let Some(w) = &rp.weights {
        plan.weights = (w.peak.unwrap_or(1.0), w.uniform.unwrap_or(0.5));
    }
    if let Some(t) = rp.top {
        if !(1..=10000).contains(&t) {
            ctx.err(&p.key("top"), format!("{t} is out of range: expected 1 to 10000"));
        } else {
            plan.top = t as usize;
        }
    }
    if let Some(v) = rp.min_success {
        plan.min_success = v;
    }
    if let Some(v) = rp.tie_rel {
        plan.tie_rel = v;
    }
    if let Err(problems) = plan.validate() {
        // 0: before `may_cut`, 1: before `top`, 2: after it.
        let group = |e: &SettingError| match e {
            SettingError::OutOfRange { field, .. } if field.starts_with("length_mm") => 0,
            SettingError::LengthBounds { .. } | SettingError::Suture(_) => 0,
            SettingError::OutOfRange { field: "min_success" | "tie_rel", .. } => 2,
            _ => 1,
        };
        // The latest position first, so that the earlier marks stay valid.
        for (g, at) in [(2, ctx.issues.len()), (1, before_top), (0, before_may_cut)] {
            let these: Vec<SettingError> = problems.iter().filter(|e| group(e) == g).cloned().collect();
            ctx.report_at(at, |ctx| ctx.settings(p, &these));
        }
    }
    Some(plan)
}

pub(super) fn build_uncertainty(u: &RawUncertainty, p: &FieldPath, ctx: &mut Ctx) -> Uncertainty {
    let mut out = Uncertainty::default();
    if let Some(n) = u.samples {
        let max = limits::MAX_MC_SAMPLES as i64;
        if !(0..=max).contains(&n) {
            ctx.err(
                &p.key("samples"),
                format!("{n} is out of range: expected 0 to {max} samples (the limit, docs/limits.md)"),
            );
        } else {
            out.samples = n as usize;
        }
    }
    if let Some(s) = u.seed {
        if s < 0 {
            ctx.err(&p.key("seed"), format!("{s} is out of range: expected a seed of 0 or more"));
        } else {
            out.seed = s as u64;
        }
    }
    if let Some(b) = u.table1 {
        out.table1 = b;
    }
    if let Some(b) = u.table2 {
        out.table2 = b;
    }
    let fields: [(Option<f64>, &mut Real); 5] = [
        (u.linear_cv, &mut out.linear_cv),
        (u.length_sd_mm, &mut out.length_sd_mm),
        (u.papillary_sd_mm, &mut out.papillary_sd_mm),
        (u.leaflet_cv, &mut out.leaflet_cv),
        (u.pressure_cv, &mut out.pressure_cv),
    ];
    for (v, slot) in fields {
        if let Some(v) = v {
            *slot = v;
        }
    }
    if let Err(problems) = out.validate() {
        ctx.settings(p, &problems);
    }
    out
}
