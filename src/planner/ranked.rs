//! What the planner's files share: one ranked plan ([`Ranked`]) and the
//! force below which a neochord carries nothing ([`MEANINGFUL_FORCE_N`]).
//! `search.rs` makes the plans, `rank.rs` orders them and `robust.rs` keeps
//! the tie band's neochordae above the force; both items live here so that
//! those three files import one another one way only (search -> rank ->
//! robust -> ranked). `search` re-exports them under their old paths.

use super::evaluate::Metrics;
use super::layout::Layout;
use crate::Real;
use crate::montecarlo::Risk;

/// A neochord (or a cut segment, were it not cut) that carries less than
/// this at a plan's lengths changes nothing a surgeon could measure: a
/// tenth of a primary chorda's 0.19 N baseline peak (Yajima et al., JTCVS
/// Open 2023), within the scatter of the neochord forces measured ex vivo
/// (0.39 ± 0.32 N, Jensen et al. 2014). The plan is then its sub-layout
/// without that neochord (or without that cut), which is enumerated and
/// evaluated on its own, so the plan is folded away rather than reported
/// with numbers that belong to another layout.
pub const MEANINGFUL_FORCE_N: Real = 0.02;

/// One ranked plan.
#[derive(Clone, Debug)]
pub struct Ranked {
    /// 1-based rank.
    pub rank: usize,
    /// The layout with its reported lengths (where to sew).
    pub layout: Layout,
    /// Its metrics at those lengths (solved from rest).
    pub metrics: Metrics,
    /// Objective value at those lengths (lower is better).
    pub objective: Real,
    /// The layout's nominal optimum of the objective (at the optimiser's
    /// lengths, before the robust choice within the tie band).
    pub optimum_objective: Real,
    /// Format 1 `length_window_mm`: one neochord, the lengths over which the
    /// plan stays feasible (with the length tolerance); several, the common
    /// margin [-m, +m] around the chosen lengths.
    pub window: Option<(Real, Real)>,
    /// `length_windows_mm`: per neochord, the lengths over which the plan
    /// stays nominally feasible with the others fixed (empty when
    /// infeasible or without neochordae).
    pub windows: Vec<(Real, Real)>,
    /// On the Pareto front of (peak, cv) (objective `pareto` only).
    pub pareto: bool,
    /// Index of the layout in enumeration order (the last tie-break).
    pub order: usize,
    /// Its Monte Carlo risk (`None` when `uncertainty.samples = 0` or the
    /// nominal solve failed).
    pub risk: Option<Risk>,
    /// Feasible at its nominal lengths and P(success) >= `min_success`.
    pub qualifies: bool,
    /// Its tie group (1 = the best), `None` when it does not qualify.
    pub tie_group: Option<usize>,
}
