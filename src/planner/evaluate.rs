//! The inner model of the planner: the mechanical solve at peak systolic
//! pressure of the case with a layout's neochordae and cuts, read off as
//! objectives, limits and violations. The model knows nothing of the
//! optimiser: [`Evaluator::eval`] maps lengths to [`Metrics`].

use super::layout::{Layout, cut_name};
use crate::case::{Case, ChordaKind, Objective, Plan};
use crate::mechanics::network::{Mode, Network};
use crate::mechanics::results::Summary;
use crate::mechanics::{Simulator, Status, mechanical, results};
use crate::montecarlo::{self, Criteria, Draws, Nominal, Risk, Subject};
use crate::tissue::{Suture, critical_force_under};
use crate::{MMHG_TO_N_PER_MM2, Real, Vec2};

/// Numbers of one evaluated layout at given lengths.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// Status of the solve.
    pub status: Status,
    /// Residual of the solve, N.
    pub residual_n: Real,
    /// The valve's numbers, the one record the simulator, the planner and
    /// the outputs share: the largest chorda force (native or neo) and the
    /// chorda that carries it, the largest F/F* (F* from `tissue_limits`;
    /// the suture limit for neochordae), the cv of the loaded chordae's
    /// forces, coaptation and prolapse (NaN when the solve failed).
    pub summary: Summary,
    /// Every constraint met and the solve converged.
    pub feasible: bool,
    /// What is violated, in words.
    pub violations: Vec<String>,
    /// Sum of relative violations (0 when feasible).
    pub violation: Real,
    /// Forces of the layout's neochordae (layout order), N.
    pub neo_forces_n: Vec<Real>,
    /// The constraint values g (feasible when every g <= 0): per chorda
    /// F / allowed - 1, then (coaptation_min - coaptation) / max(1 mm,
    /// coaptation_min), then (prolapse - prolapse_max) / 2 mm. Empty when the
    /// solve failed.
    pub constraints: Vec<Real>,
    /// Its numbers at each load case (empty without load cases).
    pub load_cases: Vec<LoadResult>,
}

impl Metrics {
    /// The value of `objective` (lower is better); `pareto` ranks by peak.
    pub fn objective(&self, plan: &Plan) -> Real {
        match plan.objective {
            Objective::Peak | Objective::Pareto => self.summary.peak_force_n,
            Objective::Utilisation => self.summary.max_utilisation,
            Objective::Uniform => self.summary.cv,
            Objective::Weighted => plan.weights.0 * self.summary.peak_force_n + plan.weights.1 * self.summary.cv,
        }
    }

    /// The objective with a penalty for violations, for the optimiser:
    /// infeasible points are worse than any feasible one nearby.
    pub fn penalised(&self, plan: &Plan) -> Real {
        if !self.status.is_converged() {
            return 1e6;
        }
        self.objective(plan) + 100.0 * self.violation
    }

    fn failed(status: Status, residual_n: Real) -> Self {
        let why = format!("solve {}: {}", status.as_str(), status.detail());
        Metrics {
            status,
            residual_n,
            summary: Summary {
                peak_force_n: Real::NAN,
                peak_chorda: String::new(),
                max_utilisation: Real::NAN,
                cv: Real::NAN,
                coaptation_mm: Real::NAN,
                prolapse_mm: Real::NAN,
            },
            feasible: false,
            violations: vec![why],
            violation: 1e3,
            neo_forces_n: Vec::new(),
            constraints: Vec::new(),
            load_cases: Vec::new(),
        }
    }
}

/// A case with one layout, ready to be solved at many lengths. Holds its
/// own network and workspace and warm-starts each solve from the last.
#[derive(Clone)]
pub struct Evaluator {
    /// The repaired valve: its network, workspace, state and base path.
    sim: Simulator,
    start: Vec<Vec2>,
    neo_segments: Vec<usize>,
    suture: Suture,
    /// Allowed force per chorda (F*/safety factor), N.
    allowed: Vec<Real>,
    /// F* per chorda for the utilisation, N.
    critical: Vec<Real>,
    plan: Plan,
    /// Solves done.
    pub solves: usize,
    /// Solve every evaluation from rest (the reported numbers) instead of
    /// warm-starting from the last one (the optimiser's inner loop).
    pub canonical: bool,
    /// Chordae of the case (the network's first chordae); the layout's
    /// neochordae follow them.
    n_native: usize,
    /// Load cases checked besides rest: (name, peak mmHg).
    loads: Vec<(String, Real)>,
    /// The outcomes of the last Monte Carlo: (lengths, settings with the
    /// sample count zeroed, outcomes in sample order).
    mc_cache: Option<(Vec<Real>, crate::case::Uncertainty, Vec<montecarlo::SampleOutcome>)>,
}

/// The first-order model of a layout at an equilibrium
/// ([`Evaluator::linearise`]): values and gradients with respect to the
/// neochord lengths (per mm).
#[derive(Clone, Debug)]
pub struct Linearisation {
    /// Every chorda's force (its largest segment's), N.
    pub chorda_force: Vec<Real>,
    /// Its gradient, N/mm, one entry per neochord.
    pub chorda_grad: Vec<Vec<Real>>,
    /// Allowed force per chorda (F*/safety factor), N.
    pub allowed: Vec<Real>,
    /// F* per chorda (the suture limit for neochordae), N.
    pub critical: Vec<Real>,
    /// Coaptation length, mm.
    pub coaptation_mm: Real,
    /// Its gradient, mm/mm.
    pub coaptation_grad: Vec<Real>,
    /// Prolapse, mm.
    pub prolapse_mm: Real,
    /// Its gradient, mm/mm.
    pub prolapse_grad: Vec<Real>,
}

/// A plan's numbers at one load case (its peak pressure, nominal lengths).
#[derive(Clone, Debug, PartialEq)]
pub struct LoadResult {
    /// The load case's name.
    pub name: String,
    /// Its peak transmitral pressure, mmHg.
    pub peak_mmhg: Real,
    /// Every limit met there.
    pub feasible: bool,
    /// The solve converged (the numbers below are meaningless otherwise).
    pub converged: bool,
    /// Its numbers ([`Metrics::summary`] at this load case).
    pub summary: Summary,
}

/// The offsets from the nominal lengths at which [`Evaluator::eval_robust`]
/// checks a tolerance band ±`tol` of `k` neochordae: a grid over the whole
/// box (the nominal point excluded). One neochord: 9 points, every tol/4
/// (0.25 mm for the default 1 mm). Two: 5 x 5. Three or four: 3 per axis
/// (27 or 81 points). More: the corners and the axis ends.
pub fn band_offsets(k: usize, tol: Real) -> Vec<Vec<Real>> {
    let per_axis: usize = match k {
        0 => return Vec::new(),
        1 => 9,
        2 => 5,
        3 | 4 => 3,
        _ => {
            let mut out = Vec::new();
            for mask in 0..(1usize << k) {
                out.push((0..k).map(|i| if mask >> i & 1 == 1 { tol } else { -tol }).collect());
            }
            for i in 0..k {
                for s in [-tol, tol] {
                    let mut v = vec![0.0; k];
                    v[i] = s;
                    out.push(v);
                }
            }
            return out;
        }
    };
    let levels: Vec<Real> = (0..per_axis).map(|j| -tol + 2.0 * tol * j as Real / (per_axis - 1) as Real).collect();
    let mut out = Vec::new();
    let mut idx = vec![0usize; k];
    loop {
        let v: Vec<Real> = idx.iter().map(|&j| levels[j]).collect();
        if v.iter().any(|d| *d != 0.0) {
            out.push(v);
        }
        let mut j = 0;
        loop {
            if j == k {
                return out;
            }
            idx[j] += 1;
            if idx[j] < per_axis {
                break;
            }
            idx[j] = 0;
            j += 1;
        }
    }
}

/// The load cases of a case as (name, peak mmHg), every one computed once
/// (a scaled circulation's orbit takes tens of ms). An error says why a
/// load case has no pressure (an input error).
pub fn load_cases(case: &Case) -> Result<Vec<(String, Real)>, String> {
    if case.load_cases.is_empty() {
        return Ok(Vec::new());
    }
    crate::circulation::load_case_peaks(case)
        .map(|v| v.into_iter().map(|p| (p.name, p.peak_mmhg)).collect())
        .map_err(|e| e.to_string())
}

/// The plan settings of a case (its `[plan]`, or the defaults).
pub fn plan_of(case: &Case) -> Plan {
    case.plan.clone().unwrap_or_default()
}

/// The base network of a case for planning and its solution at peak
/// pressure (the warm start of every layout).
///
/// When the valve without repair is flail (a leaflet part that no chorda
/// holds has no equilibrium under the follower load), the warm start is the
/// equilibrium of the rest of the valve with that leaflet held where the
/// case draws it ([`mechanical::WarmBase`]): the layouts' neochordae then
/// only have to hold it near there, instead of every layout solving from
/// rest.
pub fn base(case: &Case) -> Simulator {
    let mut sim = Simulator::build(case, Mode::Mechanical);
    sim.solve_warm_base();
    sim
}

/// The base valve's recorded path from rest at peak pressure: the reported
/// (canonical) solves of every layout resume it
/// ([`mechanical::solve_from_base`]), bit for bit the solve from rest, at a
/// fraction of its cost. Recorded once per case.
pub fn base_path(base: &Simulator) -> std::sync::Arc<mechanical::BasePath> {
    base.record_base_path()
}

impl Evaluator {
    /// The evaluator of `layout` on `case` (base network and solution from
    /// [`base`]). Neochordae are added as chordae named N1, N2, … (or
    /// plan-N1 … when the case uses those names).
    pub fn new(case: &Case, base: &Simulator, layout: &Layout) -> Self {
        let plan = plan_of(case);
        let sim = base.repaired(&layout.repair(case));
        let net = sim.network();
        let neo_segments = net.chordae[case.chordae.len()..].iter().map(|c| c.segments.start).collect();
        let sf = plan.safety_factor;
        let mut critical = Vec::new();
        for (i, ch) in net.chordae.iter().enumerate() {
            let f = if ch.kind == ChordaKind::Neochord {
                ch.critical_n
            } else {
                let c = &case.chordae[i];
                critical_force_under(c.cross_section_mm2, c.tissue, plan.tissue_limits)
            };
            critical.push(f);
        }
        let allowed = critical.iter().map(|f| f / sf).collect();
        // Nodes added by the layout: none (neochordae join existing nodes).
        Evaluator {
            start: sim.positions().to_vec(),
            sim,
            neo_segments,
            suture: plan.suture,
            allowed,
            critical,
            plan,
            solves: 0,
            canonical: false,
            n_native: case.chordae.len(),
            loads: Vec::new(),
            mc_cache: None,
        }
    }

    /// Solves with the neochordae at `lengths` (mm, one per neochord) and
    /// reads off the metrics.
    pub fn eval(&mut self, lengths: &[Real]) -> Metrics {
        self.set_lengths(lengths);
        self.solves += 1;
        let rep = if self.canonical {
            // From rest, by load continuation: one fixed path, so `plan`,
            // `compare` and a re-run report the same equilibrium (with
            // contact and follower pressure a valve can have more than one,
            // and a chain of warm starts could walk onto another branch).
            self.sim.solve_from_rest()
        } else {
            // The optimiser's inner loop: warm start from the last solve.
            self.sim.solve_warm()
        };
        if !rep.status.is_converged() {
            self.sim.set_positions(&self.start);
            return Metrics::failed(rep.status, rep.residual_n);
        }
        self.metrics(rep.residual_n)
    }

    fn set_lengths(&mut self, lengths: &[Real]) {
        for (k, &l) in lengths.iter().enumerate() {
            let seg = self.neo_segments[k];
            self.sim.set_neochord_length(seg, l, self.suture.stiffness(l));
        }
    }

    /// The Monte Carlo of the layout at `lengths` (model.md, "Uncertainty"):
    /// the nominal equilibrium is solved from rest (the reported branch),
    /// then every sample of `draws` is solved warm from it. `None` when the
    /// nominal solve fails (there is nothing to warm-start from: the plan
    /// is already reported as failed).
    pub fn risk(&mut self, lengths: &[Real], draws: &Draws, progress: bool) -> Option<Risk> {
        self.risk_staged(lengths, draws, &[draws.len()], |_| false, progress)
    }

    /// [`Evaluator::risk`] in stages: the samples up to each of `stages`
    /// (increasing sample counts; the last is the total), stopping after a
    /// stage when `stop` says the estimate so far is enough (e.g. its
    /// Wilson interval already lies below `min_success`). The stages are
    /// fixed, so the result does not depend on the thread count.
    pub fn risk_staged(
        &mut self,
        lengths: &[Real],
        draws: &Draws,
        stages: &[usize],
        stop: impl Fn(&Risk) -> bool,
        progress: bool,
    ) -> Option<Risk> {
        let canonical = self.canonical;
        self.canonical = true;
        let m = self.eval(lengths);
        self.canonical = canonical;
        if !m.status.is_converged() {
            return None;
        }
        let mut neo = montecarlo::sampling::case_neochordae(self.sim.network(), self.n_native);
        neo.extend(self.neo_segments.iter().copied().zip(lengths.iter().copied()));
        let nominal = Nominal::new(self.sim.network(), self.n_native, &neo);
        let criteria =
            Criteria { coaptation_min_mm: self.plan.coaptation_min_mm, prolapse_max_mm: self.plan.prolapse_max_mm };
        let subject = Subject { sim: &self.sim, nominal: &nominal };
        // The samples already run at these lengths with the same draws (a
        // screening run is a prefix of the full one): reused, not re-solved.
        let mut key = draws.settings.clone();
        key.samples = 0;
        let mut outcomes = match self.mc_cache.take() {
            Some((l, k, o)) if l == lengths && k == key => o,
            _ => Vec::new(),
        };
        outcomes.truncate(draws.len());
        let mut risk = None;
        for &end in stages {
            let end = end.min(draws.len());
            if end > outcomes.len() {
                let from = outcomes.len();
                outcomes.extend(montecarlo::run_range(&subject, draws, from..end, progress));
                self.solves += end - from;
            }
            // A stage the cache already covers is judged on exactly its own
            // samples, as if it had been run.
            let r = montecarlo::summarise(self.sim.network(), &outcomes[..end], &criteria);
            let done = stop(&r);
            risk = Some(r);
            if done {
                break;
            }
        }
        let risk = risk.or_else(|| Some(montecarlo::summarise(self.sim.network(), &outcomes, &criteria)));
        self.mc_cache = Some((lengths.to_vec(), key, outcomes));
        risk
    }

    /// The first-order model of the layout at the last solved state (which
    /// must be an equilibrium at rest): every chorda's force and its
    /// gradient with respect to the neochord lengths, and the coaptation and
    /// prolapse with theirs, from the implicit-function theorem on the
    /// equilibrium Jacobian ([`crate::mechanics::sensitivity`]; one
    /// back-substitution per neochord, no extra solve). `None` when the
    /// sensitivities cannot be taken (not an equilibrium, singular).
    pub fn linearise(&mut self) -> Option<Linearisation> {
        use crate::mechanics::sensitivity::{self, RestLength};
        let params: Vec<RestLength> = self.neo_segments.iter().map(|&k| RestLength::Suture { segment: k }).collect();
        let sens = self.sim.sensitivities(&params).ok()?;
        let forces = self.sim.segment_forces();
        let k = params.len();
        let net = self.sim.network();
        let x = self.sim.positions();
        let mut chorda_force = Vec::with_capacity(net.chordae.len());
        let mut chorda_grad = Vec::with_capacity(net.chordae.len());
        for ch in &net.chordae {
            let (mut f, mut arg) = (0.0, None);
            for j in ch.segments.clone() {
                if forces[j] > f {
                    f = forces[j];
                    arg = Some(j);
                }
            }
            chorda_force.push(f);
            chorda_grad.push(match arg {
                Some(j) => sens.iter().map(|s| s.dforce[j]).collect(),
                None => vec![0.0; k],
            });
        }
        let (coapt, prolapse) = self.sim.closure();
        let coapt_of = |y: &[Vec2]| results::closure(net, y).0;
        let coapt_grad = sens.iter().map(|s| sensitivity::directional(coapt_of, x, &s.dx, 1e-6)).collect();
        let prolapse_grad = sens.iter().map(|s| s.dprolapse).collect();
        Some(Linearisation {
            chorda_force,
            chorda_grad,
            allowed: self.allowed.clone(),
            critical: self.critical.clone(),
            coaptation_mm: coapt,
            coaptation_grad: coapt_grad,
            prolapse_mm: prolapse,
            prolapse_grad,
        })
    }

    /// The forces, N, that each cut segment of the layout would carry at the
    /// last solved state if it were not cut (0 when it would be slack): a
    /// cut of a segment that would be slack changes no force.
    pub fn cut_forces(&self, layout: &Layout) -> Vec<Real> {
        layout
            .cuts
            .iter()
            .map(|c| {
                let (net, x) = (self.sim.network(), self.sim.positions());
                let k = net.chordae[c.chorda].segments.start + c.segment;
                let s = &net.segments[k];
                let l = (x[s.b as usize] - x[s.a as usize]).norm();
                s.law.static_tension(l - s.rest).0
            })
            .collect()
    }

    fn metrics(&self, residual_n: Real) -> Metrics {
        let forces = self.sim.segment_forces();
        let net = self.sim.network();
        let mut peak = (0.0, 0usize);
        let mut umax: Real = 0.0;
        let mut chorda_forces = Vec::with_capacity(net.chordae.len());
        let mut violations = Vec::new();
        let mut violation = 0.0;
        let mut constraints = Vec::with_capacity(net.chordae.len() + 2);
        for (i, ch) in net.chordae.iter().enumerate() {
            let f = ch.force(&forces);
            chorda_forces.push(f);
            if f > peak.0 {
                peak = (f, i);
            }
            umax = umax.max(f / self.critical[i]);
            let g = f / self.allowed[i] - 1.0;
            constraints.push(g);
            if g > 0.0 {
                violation += g;
                violations.push(format!("{} at {:.4} N above its limit {:.4} N", ch.name, f, self.allowed[i]));
            }
        }
        let (coapt, prolapse) = self.sim.closure();
        let gc = (self.plan.coaptation_min_mm - coapt) / self.plan.coaptation_min_mm.max(1.0);
        constraints.push(gc);
        if gc > 0.0 {
            violation += gc;
            violations.push(format!("coaptation {:.2} mm below {:.2} mm", coapt, self.plan.coaptation_min_mm));
        }
        let gp = (prolapse - self.plan.prolapse_max_mm) / 2.0;
        constraints.push(gp);
        if gp > 0.0 {
            violation += gp;
            violations.push(format!("prolapse {:.2} mm above {:.2} mm", prolapse, self.plan.prolapse_max_mm));
        }
        let neo_forces_n = self.neo_segments.iter().map(|&k| forces[k]).collect();
        Metrics {
            status: Status::Converged,
            residual_n,
            summary: Summary {
                peak_force_n: peak.0,
                peak_chorda: net.chordae[peak.1].name.clone(),
                max_utilisation: umax,
                cv: results::cv(chorda_forces.into_iter()),
                coaptation_mm: coapt,
                prolapse_mm: prolapse,
            },
            feasible: violations.is_empty(),
            violations,
            violation,
            neo_forces_n,
            constraints,
            load_cases: Vec::new(),
        }
    }

    /// The metrics over the band `lengths ± tol` (model.md: a plan must
    /// stay feasible for every length within the tolerance): the nominal
    /// point and the points of [`band_offsets`], a grid over the whole box,
    /// not only its corners. Feasible only if every point is; the numbers
    /// are the worst over the band (largest peak, utilisation, cv and
    /// prolapse, smallest coaptation), so that `compare` and `plan` report
    /// the same worst case. The state is left at the nominal lengths.
    ///
    /// With load cases ([`Evaluator::set_load_cases`]), the nominal lengths
    /// are also solved at each load case's peak pressure: a plan is
    /// feasible only if it holds in every one, its violations name the load
    /// case, and [`Metrics::load_cases`] gives each one's numbers (the other
    /// numbers stay those at rest).
    pub fn eval_robust(&mut self, lengths: &[Real], tol: Real) -> Metrics {
        let mut m = self.eval_band(lengths, tol);
        if self.loads.is_empty() || !m.status.is_converged() {
            return m;
        }
        let nominal_x = self.sim.positions().to_vec();
        let rest_dp = self.sim.pressure();
        let loads = self.loads.clone();
        for (name, mmhg) in loads {
            self.sim.set_pressure(mmhg * MMHG_TO_N_PER_MM2);
            let c = self.eval(lengths);
            self.sim.set_pressure(rest_dp);
            if !c.feasible {
                m.feasible = false;
                m.violation += c.violation.min(1e3);
                for v in &c.violations {
                    m.violations.push(format!("at load case `{name}` ({mmhg:.0} mmHg): {v}"));
                }
            }
            m.constraints.extend(c.constraints.iter().copied());
            m.load_cases.push(LoadResult {
                name,
                peak_mmhg: mmhg,
                feasible: c.feasible,
                converged: c.status.is_converged(),
                summary: c.summary,
            });
            self.sim.set_positions(&nominal_x);
        }
        self.set_lengths(lengths);
        self.sim.set_positions(&nominal_x);
        m
    }

    /// The base valve's recorded path ([`base_path`]): canonical solves
    /// resume it instead of solving from rest (the same numbers).
    pub fn set_base_path(&mut self, path: std::sync::Arc<mechanical::BasePath>) {
        self.sim.set_base_path(path);
    }

    /// The load cases every evaluation also checks: (name, peak transmitral
    /// pressure in mmHg), from `circulation::load_case_peaks`.
    pub fn set_load_cases(&mut self, loads: &[(String, Real)]) {
        self.loads = loads.to_vec();
    }

    /// [`Evaluator::eval_robust`] at rest only: the nominal point and the
    /// length-tolerance band.
    fn eval_band(&mut self, lengths: &[Real], tol: Real) -> Metrics {
        let mut m = self.eval(lengths);
        if tol <= 0.0 || lengths.is_empty() || !m.status.is_converged() {
            return m;
        }
        let nominal_x = self.sim.positions().to_vec();
        let mut l = lengths.to_vec();
        let mut bad = false;
        for off in band_offsets(lengths.len(), tol) {
            for i in 0..l.len() {
                l[i] = lengths[i] + off[i];
            }
            let c = self.eval(&l);
            if !c.feasible {
                bad = true;
                m.violation += c.violation.min(1e3);
            }
            if c.status.is_converged() {
                let (w, b) = (&mut m.summary, &c.summary);
                w.peak_force_n = w.peak_force_n.max(b.peak_force_n);
                w.max_utilisation = w.max_utilisation.max(b.max_utilisation);
                w.cv = w.cv.max(b.cv);
                w.coaptation_mm = w.coaptation_mm.min(b.coaptation_mm);
                w.prolapse_mm = w.prolapse_mm.max(b.prolapse_mm);
                for (a, b) in m.neo_forces_n.iter_mut().zip(&c.neo_forces_n) {
                    *a = a.max(*b);
                }
                for (a, b) in m.constraints.iter_mut().zip(&c.constraints) {
                    *a = a.max(*b);
                }
            }
        }
        if bad {
            m.feasible = false;
            m.violations.push(format!("not feasible over the length tolerance +/-{tol} mm"));
        }
        // Leave the state at the nominal lengths (their equilibrium).
        self.set_lengths(lengths);
        self.sim.set_positions(&nominal_x);
        m
    }

    /// The reference-geometry distance from each neochord's anchor to its
    /// attachment, mm (a natural starting length).
    pub fn span_lengths(&self) -> Vec<Real> {
        self.neo_segments
            .iter()
            .map(|&k| {
                let net = self.sim.network();
                let s = &net.segments[k];
                (net.ref_pos[s.b as usize] - net.ref_pos[s.a as usize]).norm()
            })
            .collect()
    }

    /// Forces of the layout's neochordae at the last solve, N.
    pub fn neo_forces(&self) -> Vec<Real> {
        self.neo_segments.iter().map(|&k| self.sim.segment_force(k)).collect()
    }

    /// The plan settings in use.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The network with the layout applied (for pictures).
    pub fn network(&self) -> &Network {
        self.sim.network()
    }

    /// Positions of the last solve.
    pub fn positions(&self) -> &[Vec2] {
        self.sim.positions()
    }

    /// Returns to an earlier solve: the neochordae at `lengths` and the
    /// positions `x` that were their equilibrium ([`Evaluator::positions`]
    /// right after it), so that the next warm start begins there without
    /// solving again.
    pub fn restore(&mut self, lengths: &[Real], x: &[Vec2]) {
        self.set_lengths(lengths);
        self.sim.set_positions(x);
    }

    /// Names of the cuts of a layout.
    pub fn cut_names(case: &Case, layout: &Layout) -> Vec<String> {
        layout.cuts.iter().map(|c| cut_name(case, c)).collect()
    }
}
