//! Readable tables for the terminal.

use crate::mechanics::SolveReport;
use crate::mechanics::results::{Frame, Summary};
use std::fmt::Write;

/// The line that says at which leaflet discretisation a case's numbers
/// were computed and how far from converged they are (its
/// `mechanics::accuracy` record); None before the case was resolved.
pub fn accuracy_line(case: &crate::case::Case) -> Option<String> {
    let r = case.accuracy.as_ref()?;
    let est = match &r.estimate {
        Some(e) => format!(
            "estimated error {:.2} % of the peak force, coaptation {:.3} mm, prolapse {:.3} mm{}",
            100.0 * e.force_rel,
            e.coaptation_mm,
            e.prolapse_mm,
            if e.observed { format!(" (observed order {:.1})", e.order) } else { String::new() }
        ),
        None => format!("no estimate: {}", r.reason.as_deref().unwrap_or("-")),
    };
    let why = match (&r.estimate, &r.reason) {
        (Some(_), Some(w)) => format!("; {w}"),
        _ => String::new(),
    };
    Some(match (&r.target, r.mode) {
        (Some(t), "converged") => format!(
            "leaflets: {}, converged to chordal forces within {} % of the peak and lengths within {} mm ({}); {est}{why}",
            r.label,
            100.0 * t.force_rel,
            t.length_mm,
            r.status.replace('_', " ")
        ),
        _ => format!("leaflets: {} (fixed by the case); {est}", r.label),
    })
}

/// The line of a plan's check on the mesh refined once (converged rods).
pub fn plan_check_line(res: &crate::planner::PlanResult) -> Option<String> {
    let k = res.check.as_ref()?;
    Some(format!(
        "plans checked on {}: forces within {:.2} % of the peak, coaptation within {:.3} mm, prolapse within {:.3} mm ({})",
        k.refined,
        100.0 * k.force_rel,
        k.coaptation_mm,
        k.prolapse_mm,
        if k.met { "within the target" } else { "beyond the target: the finest mesh within the limits" }
    ))
}

/// The per-chorda table of one frame, with a header line.
pub fn simulate_table(case: &str, mode: &str, rep: &SolveReport, frame: &Frame, summary: &Summary) -> String {
    let mut s = String::new();
    // The kinematic balance has no pressure in it: no dp to show.
    let dp = if mode == "kinematic" { String::new() } else { format!(", dp {:.1} mmHg", frame.dp_mmhg) };
    let _ = writeln!(
        s,
        "case {case}: {mode} solve {} in {} iterations ({}), residual {:.2e} N{dp}",
        rep.status.as_str(),
        rep.iterations,
        rep.method,
        rep.residual_n,
    );
    let _ = writeln!(
        s,
        "{:<16} {:<9} {:>10} {:>12} {:>12}  state",
        "chorda", "kind", "force [N]", "critical [N]", "utilisation"
    );
    for c in &frame.chordae {
        let state = if c.ruptured {
            "ruptured"
        } else if c.utilisation >= 1.0 {
            "OVER CRITICAL"
        } else if c.force_n <= 1e-9 {
            "slack"
        } else {
            ""
        };
        // An undefined utilisation (F* not positive) is shown as `-`.
        let u =
            if c.utilisation.is_finite() && c.critical_n > 0.0 { format!("{:.4}", c.utilisation) } else { "-".into() };
        let _ = writeln!(
            s,
            "{:<16} {:<9} {:>10.4} {:>12.4} {:>12}  {}",
            c.name,
            c.kind.as_str(),
            c.force_n,
            c.critical_n,
            u,
            state
        );
    }
    if mode == "kinematic" && frame.chordae.iter().all(|c| c.ruptured || c.force_n <= 1e-9) {
        let _ = writeln!(
            s,
            "note: every chorda is slack because this kinematic solve is at the reference geometry, where each \
             chorda is at its rest length by construction (zero stress at t = 0) unless the case gives rest_mm: \
             prescribe motion (tracks or frames) and run --cycle, or use the mechanical mode (the default), \
             which loads the leaflets with the pressure"
        );
    }
    let opt = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |x| format!("{x:.4}"));
    // No chorda carries a force: name none.
    let peak = if summary.peak_force_n > 1e-9 {
        format!("peak {:.4} N in {}", summary.peak_force_n, summary.peak_chorda)
    } else {
        "no chorda loaded (peak 0 N)".to_string()
    };
    let _ = writeln!(
        s,
        "{peak}, max utilisation {}, cv {}, coaptation {:.2} mm, prolapse {:.2} mm",
        opt(super::json::defined(summary.max_utilisation)),
        opt(super::json::loaded_cv(summary.peak_force_n, summary.cv)),
        summary.coaptation_mm,
        summary.prolapse_mm
    );
    s
}

/// The risk block of a Monte Carlo (model.md, "Uncertainty"): what was
/// sampled, P(success) with its interval, the failure modes, and every
/// chorda's P(rupture) and force percentiles.
pub fn risk_table(risk: &crate::montecarlo::Risk, u: &crate::case::Uncertainty) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "risk: {}", uncertainty_line(u));
    let _ = writeln!(
        s,
        "P(success) {:.3} [{:.3}, {:.3}] over {} samples; P(rupture of any chorda) {:.3}, P(coaptation short) {:.3}, P(prolapse) {:.3}, P(flail) {:.3}",
        risk.p_success,
        risk.p_success_ci95[0],
        risk.p_success_ci95[1],
        risk.samples,
        risk.p_rupture_any,
        risk.p_coaptation_short,
        risk.p_prolapse,
        risk.p_flail
    );
    if risk.p_solve_failed > 0.0 {
        let _ = writeln!(
            s,
            "P(solve failed) {:.3}: numerical failures, counted as failures, not a clinical verdict",
            risk.p_solve_failed
        );
    }
    if let Some(m) = &risk.most_at_risk {
        let _ = writeln!(
            s,
            "most at risk: {} (P(rupture) {:.3}, 95th-percentile utilisation {:.3})",
            m.chorda, m.p_rupture, m.utilisation_p95
        );
    }
    let _ = writeln!(
        s,
        "{:<16} {:>10} {:>10} {:>10} {:>10}",
        "chorda", "P(rupture)", "F p05 [N]", "F p50 [N]", "F p95 [N]"
    );
    let f = |v: Option<f64>| v.map(|x| format!("{x:.4}")).unwrap_or_else(|| "-".into());
    for c in &risk.chordae {
        let _ = writeln!(
            s,
            "{:<16} {:>10.3} {:>10} {:>10} {:>10}",
            c.name,
            c.p_rupture,
            f(c.force_n_p05),
            f(c.force_n_p50),
            f(c.force_n_p95)
        );
    }
    s
}

/// One line naming what a Monte Carlo samples.
pub fn uncertainty_line(u: &crate::case::Uncertainty) -> String {
    let mut parts = Vec::new();
    if u.table1 {
        parts.push("Table 1 per chorda".to_string());
    }
    if u.table2 {
        parts.push("Table 2 F*".to_string());
    }
    parts.push(format!("linear CV {}", u.linear_cv));
    parts.push(format!("sewing SD {} mm", u.length_sd_mm));
    parts.push(format!("papillary SD {} mm", u.papillary_sd_mm));
    if u.leaflet_cv > 0.0 {
        parts.push(format!("leaflet CV {}", u.leaflet_cv));
    }
    if u.pressure_cv > 0.0 {
        parts.push(format!("pressure CV {}", u.pressure_cv));
    }
    format!("{} samples (seed {}): {}", u.samples, u.seed, parts.join(", "))
}

/// The settings line of a plan run: objective, limits, search range.
pub fn plan_settings_line(case: &crate::case::Case) -> String {
    use crate::case::{Objective, TissueLimits};
    let p = case.plan.clone().unwrap_or_default();
    let objective = match p.objective {
        Objective::Peak => "peak chordal force".to_string(),
        Objective::Utilisation => "peak utilisation F/F*".to_string(),
        Objective::Uniform => "load uniformity (cv of the chordae's forces)".to_string(),
        Objective::Weighted => format!("{} x peak + {} x cv", p.weights.0, p.weights.1),
        Objective::Pareto => "Pareto front of peak force and cv (ranked by peak)".to_string(),
    };
    let row = match p.tissue_limits {
        TissueLimits::AsCase => "each chorda's own Table 2 row",
        TissueLimits::Healthy => "Table 2 healthy",
        TissueLimits::Disease => "Table 2 disease",
    };
    let tol = if p.length_tolerance_mm > 0.0 {
        format!(", every length within +/-{} mm", p.length_tolerance_mm)
    } else {
        String::new()
    };
    format!(
        "objective: {objective}; limits: F <= F*/{} ({row}), suture <= {} N, coaptation >= {} mm, prolapse <= {} mm{tol}; lengths {}-{} mm",
        p.safety_factor, p.suture.limit_n, p.coaptation_min_mm, p.prolapse_max_mm, p.length_mm.0, p.length_mm.1
    )
}

/// The `P(success) [95% CI]` and `most at risk` cells of a table (`-`
/// without a Monte Carlo).
pub fn risk_cells(risk: Option<&crate::montecarlo::Risk>) -> (String, String) {
    match risk {
        Some(k) => (
            format!("{:.3} [{:.3}, {:.3}]", k.p_success, k.p_success_ci95[0], k.p_success_ci95[1]),
            k.most_at_risk.as_ref().map(at_risk_cell).unwrap_or_default(),
        ),
        None => ("-".to_string(), "-".to_string()),
    }
}

/// The most at-risk chorda as `NAME p 0.012` (its P(rupture)), or, when no
/// sample ruptures it, `NAME u95 0.31` (its 95th-percentile utilisation).
pub fn at_risk_cell(a: &crate::montecarlo::AtRisk) -> String {
    if a.p_rupture > 0.0 {
        format!("{} p {:.3}", a.chorda, a.p_rupture)
    } else {
        format!("{} u95 {:.2}", a.chorda, a.utilisation_p95)
    }
}

/// The most likely failure of a Monte Carlo, as `coapt 0.278` (coaptation
/// short), `rupture`, `prolapse`, `flail` or `solve` (numerical), with its
/// probability; `-` when nothing fails.
pub fn main_failure(r: &crate::montecarlo::Risk) -> String {
    let modes = [
        ("coapt", r.p_coaptation_short),
        ("rupture", r.p_rupture_any),
        ("prolapse", r.p_prolapse),
        ("flail", r.p_flail),
        ("solve", r.p_solve_failed),
    ];
    let (name, p) = modes.iter().fold(("", 0.0), |b, m| if m.1 > b.1 { *m } else { b });
    if p > 0.0 { format!("{name} {p:.3}") } else { "-".to_string() }
}

/// The worst load case of a metrics record, as `NAME u=0.42` (or
/// `NAME FAILS` when a limit is violated there); `-` without load cases.
pub fn worst_load(m: &crate::planner::Metrics) -> String {
    if let Some(l) = m.load_cases.iter().find(|l| !l.feasible) {
        return format!("{} ({:.0} mmHg) FAILS", l.name, l.peak_mmhg);
    }
    m.load_cases
        .iter()
        .max_by(|a, b| a.summary.max_utilisation.total_cmp(&b.summary.max_utilisation))
        .map(|l| format!("{} ({:.0} mmHg) u {:.3}", l.name, l.peak_mmhg, l.summary.max_utilisation))
        .unwrap_or_else(|| "-".to_string())
}

/// One length window as a surgeon reads it: `a..b`, or `>=a` when the
/// plan stays feasible up to the farthest length the window search visits
/// (the neochord may be sewn any longer: it goes slack and the rest of the
/// plan holds), `<=b` likewise at the short end, `any` for both.
/// `sep`, `ge` and `le` are the text's or the page's symbols.
pub fn window_cell(plan: &crate::case::Plan, (a, b): (f64, f64), sep: &str, ge: &str, le: &str) -> String {
    let (lo, hi) = crate::planner::robust::window_limits(plan);
    let open_lo = a <= lo + 1e-9;
    let open_hi = b >= hi - 1e-9;
    match (open_lo, open_hi) {
        (true, true) => "any".to_string(),
        (false, true) => format!("{ge}{a:.1}"),
        (true, false) => format!("{le}{b:.1}"),
        (false, false) => format!("{a:.1}{sep}{b:.1}"),
    }
}

/// The ranked plans as a table that reads by itself: a header naming the
/// objective, the limits and the uncertainty; one line per plan with its
/// tie group, numbers, the neochordae's own forces, the per-neochord length
/// windows, P(success) with its 95 % interval and the most at-risk chorda.
pub fn plan_table(case: &crate::case::Case, res: &crate::planner::PlanResult) -> String {
    let p = case.plan.clone().unwrap_or_default();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "case {}: {} layouts ({} folded away: a neochord or cut that changes no force), {} solves in {:.2} s",
        case.name, res.layouts_evaluated, res.folded, res.solves, res.elapsed_s
    );
    let _ = writeln!(s, "{}", plan_settings_line(case));
    if case.uncertainty.samples > 0 {
        let gate = if p.min_success > 0.0 {
            format!("a plan qualifies when feasible and P(success) >= {}", p.min_success)
        } else {
            "P(success) reported, not required (min_success = 0)".to_string()
        };
        let _ = writeln!(
            s,
            "uncertainty: {}; {gate}; objectives within {} % are ties (grp)",
            uncertainty_line(&case.uncertainty),
            100.0 * p.tie_rel
        );
    } else {
        let _ = writeln!(
            s,
            "uncertainty: off (uncertainty.samples = 0): a plan qualifies when feasible; objectives within {} % are ties (grp)",
            100.0 * p.tie_rel
        );
    }
    let loads = res.plans.iter().any(|r| !r.metrics.load_cases.is_empty());
    if loads {
        let _ = writeln!(
            s,
            "load cases: every plan must also hold at {} (column `worst load`: the load case with the highest utilisation, or the one that fails)",
            res.plans[0]
                .metrics
                .load_cases
                .iter()
                .map(|l| format!("{} {:.0} mmHg", l.name, l.peak_mmhg))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let (nf, done) = res.feasible_candidates;
    if done < nf {
        let _ = writeln!(
            s,
            "{done} of {nf} feasible layouts finished (robust lengths, risk), in order of their nominal objective"
        );
    }
    if !res.plans.iter().any(|r| r.qualifies) {
        let best = res
            .plans
            .iter()
            .filter_map(|r| r.risk.as_ref().map(|k| (k.p_success, r.rank)))
            // Ties: the best-ranked (max_by alone keeps the last).
            .max_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
        match best {
            Some((ps, rank)) => {
                let _ = writeln!(
                    s,
                    "NO PLAN QUALIFIES: the best P(success) is {ps:.3} (rank {rank}), below min_success {}",
                    p.min_success
                );
            }
            None => {
                let _ = writeln!(s, "NO PLAN QUALIFIES: no layout meets the limits at its lengths");
            }
        }
    }
    let _ = write!(
        s,
        "{:>4} {:>3} {:<36} {:>8} {:<9} {:>6} {:>5} {:>5} {:>6} {:<13} {:<25} {:<21} {:<18}",
        "rank",
        "grp",
        "layout (anchor>node@length mm)",
        "peak [N]",
        "where",
        "max u",
        "cv",
        "coapt",
        "prolap",
        "neo F [N]",
        "windows [mm]",
        "P(success) [95% CI]",
        "most at risk"
    );
    let _ = write!(s, " {:<14}", "fails by");
    if loads {
        let _ = write!(s, " {:<30}", "worst load");
    }
    let _ = writeln!(s, " qualifies");
    for r in &res.plans {
        let m = &r.metrics;
        let ok = m.status.is_converged();
        let num = |v: f64, d: usize| if ok && v.is_finite() { format!("{v:.d$}") } else { "-".to_string() };
        let neo = if r.layout.neos.is_empty() {
            "-".to_string()
        } else {
            m.neo_forces_n.iter().map(|f| format!("{f:.3}")).collect::<Vec<_>>().join("/")
        };
        let windows = if r.windows.is_empty() {
            "-".to_string()
        } else {
            r.windows.iter().map(|w| window_cell(&p, *w, "..", ">=", "<=")).collect::<Vec<_>>().join(" ")
        };
        let (ps, risk) = risk_cells(r.risk.as_ref());
        let verdict = if r.qualifies {
            "yes".to_string()
        } else if !m.feasible {
            format!("no: {}", m.violations.join("; "))
        } else {
            format!("no: P(success) below {}", p.min_success)
        };
        let _ = write!(
            s,
            "{:>4} {:>3} {:<36} {:>8} {:<9} {:>6} {:>5} {:>5} {:>6} {:<13} {:<25} {:<21} {:<18}",
            r.rank,
            r.tie_group.map(|g| g.to_string()).unwrap_or_else(|| "-".into()),
            r.layout.describe(case),
            num(m.summary.peak_force_n, 4),
            if ok { m.summary.peak_chorda.as_str() } else { "-" },
            num(m.summary.max_utilisation, 3),
            num(m.summary.cv, 3),
            num(m.summary.coaptation_mm, 2),
            num(m.summary.prolapse_mm, 2),
            neo,
            windows,
            ps,
            risk,
        );
        let _ = write!(s, " {:<14}", r.risk.as_ref().map(main_failure).unwrap_or_else(|| "-".into()));
        if loads {
            let _ = write!(s, " {:<30}", worst_load(m));
        }
        let _ = writeln!(s, " {verdict}");
    }
    s
}

/// The `compare` table: one line per layout in input order (with `risk`,
/// P(success) and the most at-risk chorda too).
pub fn compare_table(
    case: &crate::case::Case,
    res: &[crate::planner::compare::Compared],
    elapsed_s: f64,
    risk: bool,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "case {}: {} layouts in {:.3} s", case.name, res.len(), elapsed_s);
    let _ = writeln!(s, "{}", plan_settings_line(case));
    if risk {
        let _ = writeln!(s, "uncertainty: {}", uncertainty_line(&case.uncertainty));
    }
    let _ = write!(
        s,
        "{:<28} {:<14} {:>9} {:<10} {:>7} {:>6} {:>7} {:>7}",
        "layout", "status", "peak [N]", "where", "max u", "cv", "coapt", "prolap"
    );
    if risk {
        let _ = write!(s, " {:<21} {:<18}", "P(success) [95% CI]", "most at risk");
    }
    let _ = writeln!(s, "  feasible");
    for r in res {
        let m = &r.metrics;
        let ok = m.status.is_converged();
        let num = |v: f64, d: usize| if ok && v.is_finite() { format!("{v:.d$}") } else { "-".to_string() };
        let _ = write!(
            s,
            "{:<28} {:<14} {:>9} {:<10} {:>7} {:>6} {:>7} {:>7}",
            r.name,
            m.status.as_str(),
            num(m.summary.peak_force_n, 4),
            if ok { m.summary.peak_chorda.as_str() } else { "-" },
            num(m.summary.max_utilisation, 4),
            num(m.summary.cv, 3),
            num(m.summary.coaptation_mm, 2),
            num(m.summary.prolapse_mm, 2),
        );
        if risk {
            let (ps, at) = risk_cells(r.risk.as_ref());
            let _ = write!(s, " {ps:<21} {at:<18}");
        }
        let _ = writeln!(
            s,
            "  {}",
            if m.feasible { "yes".to_string() } else { format!("no: {}", m.violations.join("; ")) }
        );
    }
    s
}

/// The leaflet nodes of a case as `check` lists them: name, reference
/// position (mm), distance from the free edge along the leaflet (mm), and
/// how the edge names (`AL:edge`, `AL:edge-Xmm`) used in the file were
/// mapped to nodes.
pub fn node_table(case: &crate::case::Case) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "  leaflet nodes (x, y in mm, y toward the atrium; `from edge` along the leaflet; \
         AL:edge-Xmm names the node nearest X mm from the free edge):"
    );
    let _ = writeln!(s, "    {:<7} {:>8} {:>8} {:>10}", "node", "x", "y", "from edge");
    for l in &case.leaflets {
        let d = l.distance_from_edge_mm();
        for (k, p) in l.nodes.iter().enumerate() {
            let role = if k == 0 {
                "  hinge"
            } else if k == l.nodes.len() - 1 {
                "  free edge"
            } else {
                ""
            };
            let name = format!("{}:{k}", l.side.as_str());
            let _ = writeln!(s, "    {name:<7} {:>8.2} {:>8.2} {:>10.2}{role}", p.x, p.y, d[k]);
        }
    }
    for a in &case.node_aliases {
        let _ = writeln!(s, "  name {}", a.describe());
    }
    s
}

/// The warning `plan` prints when the leaflets' own discretisation error
/// is larger than what a plan's margins are judged against: `check`'s
/// estimate ([`crate::mechanics::discretisation::estimate`]) of the valve
/// as it is, when its coaptation error exceeds 0.5 mm or its force error 5 %
/// of the peak force. `None` when the discretisation is fine enough or the
/// estimate is not available.
pub fn discretisation_warning(
    case: &crate::case::Case,
    est: &Result<crate::mechanics::discretisation::Estimate, String>,
) -> Option<String> {
    let e = est.as_ref().ok()?;
    if e.coaptation_error_mm.abs() <= 0.5 && e.max_rel_force_error <= 0.05 {
        return None;
    }
    let p = case.plan.clone().unwrap_or_default();
    Some(format!(
        "warning: the leaflets' discretisation ({}) is coarse for this valve: against {} the valve as it is has an \
         estimated coaptation error of {:+.2} mm and chordal force errors up to {:.1} % of the peak force, while the \
         plans are judged against coaptation >= {} mm; plan on the converged rods (the default: remove leaflet.model, docs/iga.md) \
         before trusting a coaptation margin (`chordplan check` shows the estimate, whose reliability is {})",
        e.coarse,
        e.meshes[1..].join(" and "),
        e.coaptation_error_mm,
        100.0 * e.max_rel_force_error,
        p.coaptation_min_mm,
        e.reliability.verdict.as_str()
    ))
}

/// The `check` lines of the leaflet model and of the discretisation error
/// estimate (issue 13, docs/iga.md).
pub fn discretisation_text(
    case: &crate::case::Case,
    est: &Result<crate::mechanics::discretisation::Estimate, String>,
) -> String {
    use crate::mechanics::discretisation as d;
    let mut s = String::new();
    let _ = writeln!(s, "  leaflet model: {}", crate::mechanics::leaflets::discretisation(case).description);
    match est {
        Err(why) => {
            let _ = writeln!(
                s,
                "  discretisation error: not available ({} against {}): {why}",
                d::label(case),
                d::label(&d::refined(case))
            );
        }
        Ok(e) => {
            let _ = writeln!(
                s,
                "  discretisation error at peak pressure ({} against {}, Richardson with order {}): largest chorda force error {:.2} % of the peak force",
                e.coarse,
                e.meshes[1..].join(" and "),
                order_text(e.order),
                100.0 * e.max_rel_force_error
            );
            let _ = writeln!(s, "    {}", reliability_line(e));
            let twice = e.refined_twice.as_ref();
            let _ = write!(s, "    {:<16} {:>10} {:>12}", "chorda", "force [N]", "refined [N]");
            if twice.is_some() {
                let _ = write!(s, " {:>12}", "twice [N]");
            }
            let _ = writeln!(s, " {:>10}", "error [N]");
            for (k, c) in case.chordae.iter().enumerate() {
                let _ = write!(
                    s,
                    "    {:<16} {:>10.4} {:>12.4}",
                    c.name, e.at_case.chorda_forces[k], e.refined.chorda_forces[k]
                );
                if let Some(t) = twice {
                    let _ = write!(s, " {:>12.4}", t.chorda_forces[k]);
                }
                let _ = writeln!(s, " {:>+10.4}", e.force_error_n[k]);
            }
            let with_twice = |v: Option<crate::Real>| v.map(|v| format!(", {v:.2}")).unwrap_or_default();
            let _ = writeln!(
                s,
                "    coaptation {:.2} mm (refined {:.2}{}, error {:+.2}), prolapse {:.2} mm (refined {:.2}{}, error {:+.2})",
                e.at_case.coaptation_mm,
                e.refined.coaptation_mm,
                with_twice(twice.map(|t| t.coaptation_mm)),
                e.coaptation_error_mm,
                e.at_case.prolapse_mm,
                e.refined.prolapse_mm,
                with_twice(twice.map(|t| t.prolapse_mm)),
                e.prolapse_error_mm
            );
        }
    }
    s
}

/// An order for the terminal: `2`, `1.07`.
fn order_text(r: crate::Real) -> String {
    if r == r.round() { format!("{r}") } else { format!("{r:.2}") }
}

/// The one line of `check` on the estimate's orders and reliability, e.g.
/// `observed order: forces 1.07, coaptation 2.10, prolapse 1.95 (assumed 2);
/// reliability asymptotic: forces differences shrink 2.10x (...)`.
pub fn reliability_line(e: &crate::mechanics::discretisation::Estimate) -> String {
    let observed = if e.refined_twice.is_none() {
        format!("observed order: none from two meshes (assumed {})", order_text(e.assumed_order))
    } else {
        let o = e.observed_order.named().map(|(name, r)| match r {
            Some(r) => format!("{name} {r:.2}"),
            None => format!("{name} -"),
        });
        format!("observed order: {} (assumed {})", o.join(", "), order_text(e.assumed_order))
    };
    format!("{observed}; reliability {}: {}", e.reliability.verdict.as_str(), e.reliability.reason)
}
