//! The `plan` document: the settings used, the counts of the search, and
//! the ranked plans with their neochordae, numbers, windows and risk.

use super::common::{defined, loaded_cv};
use super::load_cases::{LoadCaseJson, load_cases_json};
use crate::Real;
use crate::case::Case;
use serde::Serialize;

/// A neochord of a plan.
#[derive(Serialize)]
pub struct NeoJson {
    /// Papillary tip.
    pub anchor: String,
    /// Leaflet node.
    pub attach: String,
    /// Length, mm: where to sew it.
    pub length_mm: Real,
    /// Extension: its force at the plan's lengths, N (absent when the
    /// solve failed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_n: Option<Real>,
}

/// One plan.
#[derive(Serialize)]
pub struct PlanJson {
    /// 1-based rank.
    pub rank: usize,
    /// Every limit met.
    pub feasible: bool,
    /// Neochordae.
    pub neochordae: Vec<NeoJson>,
    /// Cut segments.
    pub cut: Vec<String>,
    /// Largest chorda force, N; absent when the plan's solve did not
    /// converge (e.g. flail).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_force_n: Option<Real>,
    /// The chorda carrying it.
    pub peak_chorda: String,
    /// Largest F / F*; absent when undefined.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_utilisation: Option<Real>,
    /// Coefficient of variation of the loaded chordae's peak forces; absent
    /// when no chorda carries load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cv: Option<Real>,
    /// Coaptation length, mm; absent when the solve did not converge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coaptation_mm: Option<Real>,
    /// Prolapse above the hinge line, mm; absent when the solve did not
    /// converge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prolapse_mm: Option<Real>,
    /// One neochord: [lo, hi] of its length; several: [-m, +m], the common
    /// margin around the chosen lengths; null when infeasible.
    pub length_window_mm: Option<[Real; 2]>,
    /// Extension: the objective's value; absent when the solve did not
    /// converge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objective_value: Option<Real>,
    /// Extension: on the Pareto front (objective = "pareto").
    pub pareto: bool,
    /// Extension: what an infeasible plan violates.
    pub violations: Vec<String>,
    /// Extension: solver status of the plan's evaluation.
    pub status: String,
    /// Format 1 extension: per neochord (layout order) the lengths over
    /// which the plan stays nominally feasible with the others fixed.
    pub length_windows_mm: Vec<[Real; 2]>,
    /// Format 1 extension: feasible at its nominal lengths and
    /// P(success) >= min_success.
    pub qualifies: bool,
    /// Format 1 extension: its tie group (1 = best); absent when it does not
    /// qualify.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tie_group: Option<usize>,
    /// Extension: the layout's nominal optimum of the objective (the
    /// reported lengths are within `tie_rel` of it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimum_objective_value: Option<Real>,
    /// Format 1 extension: the Monte Carlo risk (absent when
    /// `uncertainty.samples = 0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub risk: Option<crate::montecarlo::Risk>,
    /// Format 1 extension: its numbers at each `[[load_case]]` (absent
    /// without load cases).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub load_cases: Vec<LoadCaseJson>,
}

/// The `plan` document.
#[derive(Serialize)]
pub struct PlanDocJson {
    /// Extension: the leaflet discretisation the numbers were computed at
    /// and its estimated error (absent when not resolved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<super::common::AccuracyJson>,
    /// Case name.
    pub case: String,
    /// Extension: the objective ranked by.
    pub objective: String,
    /// Layouts evaluated.
    pub layouts_evaluated: usize,
    /// Extension: mechanical solves done.
    pub solves: usize,
    /// Wall time, s.
    pub elapsed_s: Real,
    /// Format 1 extension: the settings the plan used.
    pub settings: SettingsJson,
    /// Extension: layouts folded away (a neochord or a cut that changes no
    /// force measurably; their sub-layouts stand for them).
    pub folded: usize,
    /// Extension: the best nominal objective of any feasible layout.
    pub best_objective_value: Option<Real>,
    /// Extension: nominally feasible layouts after folding.
    pub feasible_layouts: usize,
    /// Extension: how many of them were finished (robust lengths, risk,
    /// windows), in order of nominal objective.
    pub finished_layouts: usize,
    /// Ranked plans.
    pub plans: Vec<PlanJson>,
}

/// The settings of a plan run (case-format.md, `settings`).
#[derive(Serialize)]
pub struct SettingsJson {
    /// The objective ranked by.
    pub objective: String,
    /// Every chorda keeps F <= F* / safety_factor.
    pub safety_factor: Real,
    /// The Table 2 row bounding the native chordae.
    pub tissue_limits: String,
    /// Least coaptation, mm.
    pub coaptation_min_mm: Real,
    /// Largest prolapse, mm.
    pub prolapse_max_mm: Real,
    /// Length tolerance, mm.
    pub length_tolerance_mm: Real,
    /// Least P(success) to qualify.
    pub min_success: Real,
    /// Relative width of a tie group.
    pub tie_rel: Real,
    /// Search range of the lengths, mm.
    pub length_mm: [Real; 2],
    /// The Monte Carlo settings, every field as used.
    pub uncertainty: crate::case::Uncertainty,
}

fn name_of(v: impl Serialize) -> String {
    serde_json::to_value(v).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// The settings document of a plan run on `case`.
pub fn settings_json(case: &Case) -> SettingsJson {
    let p = case.plan.clone().unwrap_or_default();
    SettingsJson {
        objective: name_of(p.objective),
        safety_factor: p.safety_factor,
        tissue_limits: name_of(p.tissue_limits),
        coaptation_min_mm: p.coaptation_min_mm,
        prolapse_max_mm: p.prolapse_max_mm,
        length_tolerance_mm: p.length_tolerance_mm,
        min_success: p.min_success,
        tie_rel: p.tie_rel,
        length_mm: [p.length_mm.0, p.length_mm.1],
        uncertainty: case.uncertainty.clone(),
    }
}

/// A plan as JSON.
pub fn plan_json(case: &Case, r: &crate::planner::Ranked) -> PlanJson {
    let m = &r.metrics;
    // A plan whose solve did not converge (a flail valve as it is) has no
    // numbers: they are omitted, as in `compare`.
    let ok = m.status.is_converged();
    let num = |v: Real| (ok && v.is_finite()).then_some(v);
    PlanJson {
        rank: r.rank,
        feasible: m.feasible,
        neochordae: r
            .layout
            .neos
            .iter()
            .enumerate()
            .map(|(k, n)| NeoJson {
                anchor: case.papillary[n.anchor].name.clone(),
                attach: format!("{}:{}", n.attach.0.as_str(), n.attach.1),
                length_mm: n.length_mm,
                force_n: m.neo_forces_n.get(k).copied(),
            })
            .collect(),
        cut: r.layout.cuts.iter().map(|c| crate::planner::layout::cut_name(case, c)).collect(),
        peak_force_n: num(m.summary.peak_force_n),
        peak_chorda: if ok { m.summary.peak_chorda.clone() } else { String::new() },
        max_utilisation: num(m.summary.max_utilisation).and_then(defined),
        cv: num(m.summary.cv).and_then(|_| loaded_cv(m.summary.peak_force_n, m.summary.cv)),
        coaptation_mm: num(m.summary.coaptation_mm),
        prolapse_mm: num(m.summary.prolapse_mm),
        length_window_mm: r.window.map(|(a, b)| [a, b]),
        objective_value: num(r.objective),
        pareto: r.pareto,
        violations: m.violations.clone(),
        status: m.status.as_str().to_string(),
        length_windows_mm: r.windows.iter().map(|(a, b)| [*a, *b]).collect(),
        qualifies: r.qualifies,
        tie_group: r.tie_group,
        optimum_objective_value: num(r.optimum_objective),
        risk: r.risk.clone(),
        load_cases: load_cases_json(m),
    }
}

/// The whole `plan` document.
pub fn plan_doc(case: &Case, res: &crate::planner::PlanResult) -> PlanDocJson {
    let objective = case.plan.as_ref().map(|p| p.objective).unwrap_or_default();
    PlanDocJson {
        accuracy: super::common::accuracy_json(res.case.as_deref().unwrap_or(case)).map(|mut a| {
            a.plans_checked = res.check.as_ref().map(|k| super::common::PlanCheckJson {
                refined: k.refined.clone(),
                force_rel: k.force_rel,
                coaptation_mm: k.coaptation_mm,
                prolapse_mm: k.prolapse_mm,
                met: k.met,
            });
            a
        }),
        case: case.name.clone(),
        objective: serde_json::to_value(objective)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default(),
        layouts_evaluated: res.layouts_evaluated,
        solves: res.solves,
        elapsed_s: res.elapsed_s,
        settings: settings_json(case),
        folded: res.folded,
        best_objective_value: res.best_objective,
        feasible_layouts: res.feasible_candidates.0,
        finished_layouts: res.feasible_candidates.1,
        plans: res.plans.iter().map(|r| plan_json(case, r)).collect(),
    }
}
