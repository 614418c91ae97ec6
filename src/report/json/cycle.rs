//! The `simulate --cycle` document (frames, rupture events, the summary
//! over every step with energy) and its CSV of chorda forces over time.

use super::common::{defined, loaded_cv};
use super::frame::{FrameJson, frame_json};
use crate::Real;
use crate::case::Case;
use serde::Serialize;

/// A rupture event in the cycle JSON.
#[derive(Serialize)]
pub struct EventJson {
    /// Time, s.
    pub t_s: Real,
    /// Chorda name.
    pub chorda: String,
    /// Tension, N.
    pub force_n: Real,
    /// Critical force F* (Table 2, or the suture limit), N.
    pub critical_n: Real,
}

/// The summary of a cycle: the static summary's fields plus energy.
#[derive(Serialize)]
pub struct CycleSummaryJson {
    /// Largest chorda force, N.
    pub peak_force_n: Real,
    /// The chorda carrying it.
    pub peak_chorda: String,
    /// Extension: time of the peak force, s.
    pub peak_t_s: Real,
    /// Largest F / F*; absent when undefined.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_utilisation: Option<Real>,
    /// Coefficient of variation of the loaded chordae's peak forces; absent
    /// when no chorda carries load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cv: Option<Real>,
    /// Coaptation length, mm.
    pub coaptation_mm: Real,
    /// Prolapse above the hinge line, mm.
    pub prolapse_mm: Real,
    /// Extension: work of the pressure on the leaflets over the cycle, mJ.
    /// Absent in the kinematic mode, where the leaflets follow their tracks
    /// and the pressure is no load of the balance: its work means nothing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub work_pressure_mj: Option<Real>,
    /// Extension: energy dissipated in the chordae's dashpots, mJ.
    pub dissipated_mj: Real,
    /// Extension: number of rupture events.
    pub ruptures: usize,
}

/// The `simulate --cycle` document.
#[derive(Serialize)]
pub struct CycleJson {
    /// Extension: the leaflet discretisation the numbers were computed at
    /// and its estimated error (absent when not resolved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<super::common::AccuracyJson>,
    /// Case name.
    pub case: String,
    /// mechanical or kinematic.
    pub mode: String,
    /// converged, flail, not_converged or invalid.
    pub status: String,
    /// Extension: why the run failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
    /// Extension: the node a failure names.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub node: Option<String>,
    /// Extension: time of the step that failed, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failed_at_s: Option<Real>,
    /// Largest force imbalance at a free node, N; absent when not computed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual_n: Option<Real>,
    /// Solver iterations.
    pub iterations: usize,
    /// Solver path.
    pub method: String,
    /// Time step, s.
    pub dt_s: Real,
    /// Every n-th step kept.
    pub every: usize,
    /// Converged frames only (a failed run keeps those before its failure).
    pub frames: Vec<FrameJson>,
    /// Rupture events.
    pub events: Vec<EventJson>,
    /// Summary (null unless converged).
    pub summary: Option<CycleSummaryJson>,
    /// Extension: tracks not used in this mode.
    pub ignored_tracks: Vec<String>,
}

/// Summary of a cycle from every step (not only the kept frames).
pub fn cycle_summary(res: &crate::mechanics::cycle::CycleResult) -> Option<CycleSummaryJson> {
    let names: Vec<&str> = res.net.chordae.iter().map(|c| c.name.as_str()).collect();
    let crit: Vec<Real> = res.net.chordae.iter().map(|c| c.critical_n).collect();
    let mut peaks = vec![0.0; names.len()];
    let mut best = (-1.0, 0usize, 0.0, 0.0);
    let mut umax: Real = 0.0;
    let mut prolapse = Real::NEG_INFINITY;
    for s in &res.steps {
        for (k, f) in s.chorda_forces.iter().enumerate() {
            peaks[k] = Real::max(peaks[k], *f);
            umax = umax.max(f / crit[k]);
            if *f > best.0 {
                best = (*f, k, s.t_s, s.coaptation_mm);
            }
        }
        prolapse = prolapse.max(s.prolapse_mm);
    }
    if res.steps.is_empty() || names.is_empty() {
        return None;
    }
    Some(CycleSummaryJson {
        peak_force_n: best.0.max(0.0),
        peak_chorda: names[best.1].to_string(),
        peak_t_s: best.2,
        max_utilisation: defined(umax),
        cv: loaded_cv(best.0, crate::mechanics::results::cv(peaks.into_iter())),
        coaptation_mm: best.3,
        prolapse_mm: prolapse,
        work_pressure_mj: (res.net.mode == crate::mechanics::Mode::Mechanical).then_some(res.energy.work_pressure_mj),
        dissipated_mj: res.energy.dissipated_mj,
        ruptures: res.events.len(),
    })
}

/// The whole cycle document.
pub fn cycle_json(case: &Case, res: &crate::mechanics::cycle::CycleResult, dt_s: Real, every: usize) -> CycleJson {
    let ok = res.report.status.is_converged();
    CycleJson {
        accuracy: super::common::accuracy_json(case),
        case: case.name.clone(),
        mode: res.net.mode.as_str().to_string(),
        status: res.report.status.as_str().to_string(),
        detail: (!ok).then(|| res.report.status.detail()),
        node: res.report.status.node().map(str::to_string),
        failed_at_s: res.failed_at_s,
        residual_n: defined(res.report.residual_n),
        iterations: res.report.iterations,
        method: res.report.method.to_string(),
        dt_s,
        every,
        frames: res.frames.iter().map(|f| frame_json(&res.net, f)).collect(),
        events: res
            .events
            .iter()
            .map(|e| EventJson { t_s: e.t_s, chorda: e.chorda.clone(), force_n: e.force_n, critical_n: e.critical_n })
            .collect(),
        summary: if ok { cycle_summary(res) } else { None },
        ignored_tracks: res.ignored_tracks.clone(),
    }
}

/// CSV of chorda forces over time: `t_s,dp_mmhg,<chorda>...` (N).
pub fn cycle_csv(res: &crate::mechanics::cycle::CycleResult) -> String {
    let mut s = String::from("t_s,dp_mmhg,coaptation_mm,prolapse_mm");
    for c in &res.net.chordae {
        s.push(',');
        s.push_str(&c.name);
    }
    s.push('\n');
    for st in &res.steps {
        s.push_str(&format!("{},{},{},{}", st.t_s, st.dp_mmhg, st.coaptation_mm, st.prolapse_mm));
        for f in &st.chorda_forces {
            s.push_str(&format!(",{f}"));
        }
        s.push('\n');
    }
    s
}
