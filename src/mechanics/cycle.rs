//! One cardiac cycle in time (issue: the cardiac cycle): the prescribed
//! points follow their periodic tracks, the pressure follows its waveform,
//! the chordae are viscoelastic (five-element law, Table 1), and a chorda
//! whose force passes its critical force ruptures and carries nothing from
//! then on while the simulation goes on, so that a cascade is visible (the
//! paper stopped at the first rupture).
//!
//! Each step is solved quasi-statically by Newton, warm-started from the
//! previous step, then if need be by the static path from rest to the
//! step's pressure and by short careful steps; a step that still fails is
//! split in halves (up to 6 times), and the halves that end where a path
//! from rest already failed do not try it again.
//! At t = 0 the chordae are at zero stress (the paper's assumption) with
//! their arms relaxed.

use super::mechanical;
use super::network::{FIXED, Mode, Network, ViscoStep, Workspace, visco_params};
use super::newton::{self, NewtonReport, NewtonSettings, NewtonStatus};
use super::results::{self, Frame};
use super::{SolveReport, Status};
use crate::case::Case;
use crate::circulation::{Waveform, WaveformError};
use crate::geometry::track::{Track2, TrackError};
use crate::tissue::five_element::{self, ArmState};
use crate::{MMHG_TO_N_PER_MM2, Real, Vec2};

/// Settings of a cycle run.
#[derive(Clone, Copy, Debug)]
pub struct CycleSettings {
    /// Time step, s. Default 1 ms.
    pub dt_s: Real,
    /// Keep every n-th step as a frame (the last step is always kept).
    /// Default 1.
    pub every: usize,
}

impl Default for CycleSettings {
    fn default() -> Self {
        Self { dt_s: 1e-3, every: 1 }
    }
}

/// A rupture during the cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct RuptureEvent {
    /// Time at which the force reached F*, s: located within the step to
    /// [`RUPTURE_TOL`] of F* (the end of the step only when the chorda was
    /// past F* at the step's start already).
    pub t_s: Real,
    /// The chorda.
    pub chorda: String,
    /// Its force then, N (F* within [`RUPTURE_TOL`]).
    pub force_n: Real,
    /// Its critical force, N.
    pub critical_n: Real,
}

/// Energy of one cycle, mJ (N·mm).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Work of the pressure on the leaflets (trapezoid over the steps of
    /// force · displacement at every leaflet node).
    pub work_pressure_mj: Real,
    /// Energy dissipated in the chordae's dashpots (integral of F_i²/eta_i).
    pub dissipated_mj: Real,
}

/// One time step's numbers, kept for every step (CSV, curves, summary).
#[derive(Clone, Debug)]
pub struct StepRecord {
    /// Time, s.
    pub t_s: Real,
    /// Pressure, mmHg.
    pub dp_mmhg: Real,
    /// Force of every chorda (its largest segment force), N.
    pub chorda_forces: Vec<Real>,
    /// Coaptation, mm.
    pub coaptation_mm: Real,
    /// Prolapse, mm.
    pub prolapse_mm: Real,
}

/// The outcome of a cycle.
#[derive(Clone, Debug)]
pub struct CycleResult {
    /// The network at the end (ruptured chordae marked).
    pub net: Network,
    /// Status of the run; for a failure, the report of the failing step.
    pub report: SolveReport,
    /// Time at which the run failed, if it did.
    pub failed_at_s: Option<Real>,
    /// Frames kept (`every`), each a converged state.
    pub frames: Vec<Frame>,
    /// Every step's numbers.
    pub steps: Vec<StepRecord>,
    /// Ruptures in time order.
    pub events: Vec<RuptureEvent>,
    /// Energy over the simulated time.
    pub energy: Energy,
    /// The state at the step of the largest chorda force (for pictures).
    pub peak_frame: Option<Frame>,
    /// Tracks given but not used in this mode (e.g. free leaflet nodes in
    /// the mechanical mode).
    pub ignored_tracks: Vec<String>,
}

/// Input problems of a cycle (exit code 2 at the CLI).
#[derive(Debug, thiserror::Error)]
pub enum CycleError {
    /// The pressure waveform cannot be built.
    #[error(transparent)]
    Waveform(#[from] WaveformError),
    /// A track cannot be built.
    #[error("motion track of `{point}`: {source}")]
    Track {
        /// The point.
        point: String,
        /// Why.
        source: TrackError,
    },
    /// The frames file is invalid.
    #[error(transparent)]
    Frames(#[from] crate::case::frames::FramesError),
    /// Settings out of range.
    #[error("{0}")]
    Settings(String),
}

/// The prescribed motion: a track per global node that has one.
pub struct Motion {
    tracks: Vec<(u32, Track2)>,
    ignored: Vec<String>,
}

impl Motion {
    /// Tracks of `case` for the points prescribed in `net`'s mode. Explicit
    /// `[motion.track.*]` tables win over the frames file.
    pub fn of(case: &Case, net: &Network) -> Result<Self, CycleError> {
        let period = case.slice.period_s;
        let mut tracks: Vec<(u32, Track2)> = Vec::new();
        let mut ignored = Vec::new();
        let mut add =
            |name: &str, tr: Result<Track2, TrackError>, tracks: &mut Vec<(u32, Track2)>| -> Result<(), CycleError> {
                let Some(g) = net.node(name) else {
                    ignored.push(name.to_string());
                    return Ok(());
                };
                if net.dof[g as usize] != FIXED || net.is_derived(g) {
                    ignored.push(name.to_string());
                    return Ok(());
                }
                let tr = tr.map_err(|source| CycleError::Track { point: name.to_string(), source })?;
                if !tracks.iter().any(|(h, _)| *h == g) {
                    tracks.push((g, tr));
                }
                Ok(())
            };
        for t in &case.motion.tracks {
            add(&t.point, Track2::new(&t.t_s, &t.xy_mm, period), &mut tracks)?;
        }
        if let Some(path) = &case.motion.frames_csv {
            let frames = crate::case::frames::read_frames(path, None)?;
            for p in frames.points.clone() {
                if let Some(tr) = frames.track(&p, period) {
                    add(&p, tr, &mut tracks)?;
                }
            }
        }
        Ok(Self { tracks, ignored })
    }

    /// Writes the prescribed positions at time t into `x`.
    pub fn apply(&self, t: Real, x: &mut [Vec2]) {
        for (g, tr) in &self.tracks {
            x[*g as usize] = tr.eval(t);
        }
    }

    /// Whether any point moves.
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }
}

/// Pressure forces on every leaflet node at `x` (N), as the mechanical
/// assembly applies them: dp w l along each link's atrial normal, half to
/// each end. Used for the work of the pressure in both modes.
fn pressure_forces(net: &Network, x: &[Vec2], dp: Real, out: &mut Vec<(u32, Vec2)>) {
    out.clear();
    net.leaflets.pressure_forces(x, dp, out);
}

/// A rupture is located when the crossing chorda's force is within this
/// fraction of F* (the issue asks for 1 %).
pub const RUPTURE_TOL: Real = 0.002;

/// The largest force of each chorda from segment forces, N (0 for a
/// ruptured one).
fn chorda_forces(net: &Network, seg_forces: &[Real]) -> Vec<Real> {
    net.chordae.iter().map(|ch| if ch.ruptured { 0.0 } else { ch.force(seg_forces) }).collect()
}

/// max over intact chordae of F/F* - 1: positive when one is past F*.
fn overload(net: &Network, forces: &[Real]) -> Real {
    overload_except(net, forces, &[]).0
}

/// As [`overload`], leaving out the chordae `skip`; also the chorda where
/// the maximum is.
fn overload_except(net: &Network, forces: &[Real], skip: &[usize]) -> (Real, Option<usize>) {
    let mut best = (-1.0, None);
    for (ci, (ch, f)) in net.chordae.iter().zip(forces).enumerate() {
        if ch.ruptured || ch.critical_n <= 0.0 || skip.contains(&ci) {
            continue;
        }
        let g = f / ch.critical_n - 1.0;
        if g > best.0 {
            best = (g, Some(ci));
        }
    }
    best
}

struct Runner {
    net: Network,
    ws: Workspace,
    motion: Motion,
    wave: Waveform,
    x: Vec<Vec2>,
    state: Vec<ArmState>,
    energy: Energy,
    pf0: Vec<(u32, Vec2)>,
    pf1: Vec<(u32, Vec2)>,
    iterations: usize,
    residual: Real,
    /// Positions, arm states and energy at the start of the last step.
    prestep: (Vec<Vec2>, Vec<ArmState>, Energy),
    /// Chordae that reached F* while others gave way (the fade of the last
    /// [`Runner::give_way`]), with their force there, N.
    crossed: Vec<(usize, Real)>,
    /// The end time of the last step whose path from rest failed
    /// ([`Runner::advance`]): its split halves that end there do not try it
    /// again.
    rest_failed_at: Option<Real>,
}

impl Runner {
    fn dp(&self, t: Real) -> Real {
        match self.net.mode {
            Mode::Mechanical => self.wave.at(t) * MMHG_TO_N_PER_MM2,
            Mode::Kinematic => 0.0,
        }
    }

    /// Advances from t0 to t1, splitting the step on failure.
    fn advance(&mut self, t0: Real, t1: Real, depth: u32) -> Result<(), SolveReport> {
        let x0 = self.x.clone();
        self.motion.apply(t1, &mut self.x);
        self.net.sync(&mut self.x);
        if self.net.mode == Mode::Mechanical {
            self.predict(&x0);
        }
        self.net.visco = Some(ViscoStep { h: t1 - t0, state: self.state.clone() });
        let dp1 = self.dp(t1);
        let start = self.x.clone();
        let mut rep = newton::solve(&self.net, &mut self.x, dp1, &NewtonSettings::default(), &mut self.ws);
        self.iterations += rep.iterations;
        if rep.status != NewtonStatus::Converged && self.net.mode == Mode::Mechanical && self.rest_failed_at != Some(t1)
        {
            // The static path from rest to this step's pressure: at the
            // onset of systole the previous state is the one at zero
            // pressure, where a leaflet whose chordae are slack hangs on a
            // zero-stiffness mode, and Newton crawls from it under the first
            // small pressures; the load continuation from the (moved)
            // reference geometry does not. Once it has failed for a step,
            // the halves of that step that end at the same time (the same
            // pressure and motion: the same path, its viscoelastic step
            // aside) do not repeat it: a fuzzed valve on 40/32 isogeometric
            // elements spent 7 such paths of 4 800 iterations each, 9 of
            // its 11 s, before its step failed.
            self.rest_at_step(&start);
            let r = mechanical::solve_from_rest(&self.net, &mut self.x, dp1, &mut self.ws);
            self.iterations += r.iterations;
            if r.status.is_converged() {
                rep = NewtonReport {
                    status: NewtonStatus::Converged,
                    iterations: r.iterations,
                    residual_n: r.residual_n,
                };
            } else {
                self.rest_failed_at = Some(t1);
                self.x.copy_from_slice(&start);
            }
        }
        if rep.status != NewtonStatus::Converged {
            // Careful retry: short monotone steps, for states near the kinks
            // of contact and slack chordae where full steps cycle.
            self.x.copy_from_slice(&start);
            let careful =
                NewtonSettings { max_step_mm: 0.05, max_nonmonotone: 0, max_iter: 400, ..NewtonSettings::default() };
            rep = newton::solve(&self.net, &mut self.x, dp1, &careful, &mut self.ws);
            self.iterations += rep.iterations;
        }
        if rep.status != NewtonStatus::Converged {
            self.x = x0;
            if depth < 6 {
                let tm = 0.5 * (t0 + t1);
                self.advance(t0, tm, depth + 1)?;
                return self.advance(tm, t1, depth + 1);
            }
            let status = match rep.status {
                NewtonStatus::NonFinite(g) => Status::NonFinite { node: self.net.names[g as usize].clone() },
                other => {
                    if let Some(node) = mechanical::unheld_leaflet(&self.net)
                        .or_else(|| mechanical::flail_by_step(&self.net, self.ws.dq.as_slice()))
                        .filter(|_| self.net.mode == Mode::Mechanical)
                    {
                        Status::Flail { node }
                    } else {
                        Status::NotConverged { reason: format!("step {t0:.4}-{t1:.4} s: newton {other:?}") }
                    }
                }
            };
            return Err(SolveReport {
                status,
                iterations: self.iterations,
                residual_n: rep.residual_n,
                method: "cycle",
            });
        }
        self.residual = rep.residual_n;
        self.prestep = (x0.clone(), self.state.clone(), self.energy);
        self.commit(t0, t1, &x0);
        Ok(())
    }

    /// Commits a converged step: arm states, dissipation, pressure work.
    fn commit(&mut self, t0: Real, t1: Real, x0: &[Vec2]) {
        let h = t1 - t0;
        for (k, s) in self.net.segments.iter().enumerate() {
            let Some(p) = visco_params(&s.law) else {
                continue;
            };
            let e = (self.x[s.b as usize] - self.x[s.a as usize]).norm() - s.rest;
            if s.active {
                let r = five_element::step(&p, &self.state[k], e, h);
                self.energy.dissipated_mj += r.dissipated;
                self.state[k] = ArmState { e0: e.max(0.0), f1: r.f1, f2: r.f2 };
            } else {
                self.state[k] = ArmState::default();
            }
        }
        let dp0 = self.wave.at(t0) * MMHG_TO_N_PER_MM2;
        let dp1r = self.wave.at(t1) * MMHG_TO_N_PER_MM2;
        let mut pf0 = std::mem::take(&mut self.pf0);
        let mut pf1 = std::mem::take(&mut self.pf1);
        pressure_forces(&self.net, x0, dp0, &mut pf0);
        pressure_forces(&self.net, &self.x, dp1r, &mut pf1);
        for ((g, f0), (_, f1)) in pf0.iter().zip(&pf1) {
            let d = self.x[*g as usize] - x0[*g as usize];
            self.energy.work_pressure_mj += 0.5 * (f0 + f1).dot(&d);
        }
        self.pf0 = pf0;
        self.pf1 = pf1;
    }

    /// Lets the chordae `broke` give way at t1: the step t0 -> t1 is redone
    /// from its start state while their force fades from 1 to 0 (adaptive
    /// steps in the fade), then they are marked ruptured.
    fn give_way(&mut self, t0: Real, t1: Real, mask: Vec<bool>, broke: &[usize]) -> Result<(), SolveReport> {
        let dp1 = self.dp(t1);
        let prestep = self.prestep.clone();
        self.state = prestep.1.clone();
        self.energy = prestep.2;
        self.net.visco = Some(ViscoStep { h: t1 - t0, state: self.state.clone() });
        self.net.fade = Some(super::network::Fade { mask, s: 1.0 });
        let mut good = self.x.clone();
        let mut s_done: Real = 1.0;
        let mut ds: Real = 1.0;
        let settings = NewtonSettings::default();
        while s_done > 0.0 {
            let target = (s_done - ds).max(0.0);
            if let Some(f) = self.net.fade.as_mut() {
                f.s = target;
            }
            self.x.copy_from_slice(&good);
            let rep = newton::solve(&self.net, &mut self.x, dp1, &settings, &mut self.ws);
            self.iterations += rep.iterations;
            if rep.status == NewtonStatus::Converged {
                // A neighbour pushed past F* as the load moves onto it: find
                // the fade level where it reaches F* (bisection), and note
                // its force there; it gives way next, at the same time.
                let skip: Vec<usize> = broke.iter().copied().chain(self.crossed.iter().map(|c| c.0)).collect();
                let forces = chorda_forces(&self.net, &results::static_forces(&self.net, &self.x));
                if let (g, Some(ci)) = overload_except(&self.net, &forces, &skip)
                    && g > RUPTURE_TOL
                {
                    let over = self.x.clone();
                    let f_cross = self.fade_crossing(ci, target, s_done, &good, dp1, &settings).unwrap_or(forces[ci]);
                    self.crossed.push((ci, f_cross));
                    self.x.copy_from_slice(&over);
                    if let Some(f) = self.net.fade.as_mut() {
                        f.s = target;
                    }
                }
                good.copy_from_slice(&self.x);
                s_done = target;
                ds = (ds * 2.0).min(1.0);
            } else {
                ds *= 0.5;
                if ds < 1.0 / 4096.0 {
                    self.net.fade = None;
                    for &ci in broke {
                        let cut: Vec<bool> =
                            self.net.chordae[ci].segments.clone().map(|k| !self.net.segments[k].active).collect();
                        self.net.set_ruptured(ci, true, &cut);
                    }
                    let status =
                        match mechanical::unheld_leaflet(&self.net).filter(|_| self.net.mode == Mode::Mechanical) {
                            Some(node) => Status::Flail { node },
                            None => Status::NotConverged {
                                reason: format!(
                                    "rupture at {t1:.4} s: no equilibrium found as the chorda gave way (newton {:?})",
                                    rep.status
                                ),
                            },
                        };
                    return Err(SolveReport {
                        status,
                        iterations: self.iterations,
                        residual_n: rep.residual_n,
                        method: "cycle",
                    });
                }
            }
        }
        self.net.fade = None;
        for &ci in broke {
            let cut: Vec<bool> = self.net.chordae[ci].segments.clone().map(|k| !self.net.segments[k].active).collect();
            self.net.set_ruptured(ci, true, &cut);
        }
        if self.net.mode == Mode::Mechanical
            && let Some(node) = mechanical::unheld_leaflet(&self.net)
        {
            return Err(SolveReport {
                status: Status::Flail { node },
                iterations: self.iterations,
                residual_n: Real::NAN,
                method: "cycle",
            });
        }
        // Redo the commit of the step with the new state at t1.
        let x0 = prestep.0;
        self.commit(t0, t1, &x0);
        Ok(())
    }

    /// The force of chorda `ci` where it reaches F* as the fade goes from
    /// `s_under` (state `x_under`, below F*) to `s_over` (past F*):
    /// bisection on the fade level, to [`RUPTURE_TOL`].
    fn fade_crossing(
        &mut self,
        ci: usize,
        s_over: Real,
        s_under: Real,
        x_under: &[Vec2],
        dp: Real,
        settings: &NewtonSettings,
    ) -> Option<Real> {
        let (mut lo, mut hi) = (s_over, s_under);
        let mut warm = x_under.to_vec();
        let crit = self.net.chordae[ci].critical_n;
        let mut last = None;
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if let Some(f) = self.net.fade.as_mut() {
                f.s = mid;
            }
            self.x.copy_from_slice(&warm);
            let rep = newton::solve(&self.net, &mut self.x, dp, settings, &mut self.ws);
            self.iterations += rep.iterations;
            if rep.status != NewtonStatus::Converged {
                return last;
            }
            let f = chorda_forces(&self.net, &results::static_forces(&self.net, &self.x))[ci];
            let g = f / crit - 1.0;
            last = Some(f);
            if g.abs() <= RUPTURE_TOL || hi - lo < 1e-9 {
                return last;
            }
            if g > 0.0 {
                lo = mid;
            } else {
                hi = mid;
                warm.copy_from_slice(&self.x);
            }
        }
        last
    }

    /// Locates the time in (t_start, t1] where the first chorda reaches F*:
    /// regula falsi (Illinois) on g(s) = max F/F* - 1 over the step
    /// fraction s, each trial re-solving the step from its start state.
    /// On return the runner's state is at the located time, solved with
    /// every chorda intact; g there is within [-RUPTURE_TOL, RUPTURE_TOL]
    /// unless the bracket shrank below 1e-9 s (then at its upper end, past
    /// F*). `g_lo` is g at t_start (negative), `g_hi` at t1 (positive).
    fn locate(&mut self, t_start: Real, t1: Real, g_lo: Real, g_hi: Real) -> Result<Real, SolveReport> {
        if g_lo.is_nan() || g_lo >= 0.0 || t1 - t_start <= 1e-9 {
            // Over F* already at the step's start: nothing to locate.
            return Ok(t1);
        }
        let start = self.prestep.clone();
        let (mut a, mut ga, mut b, mut gb) = (0.0, g_lo, 1.0, g_hi);
        let mut side = 0i8;
        let h = t1 - t_start;
        let mut at_b = true;
        for _ in 0..40 {
            if (b - a) * h < 1e-9 {
                break;
            }
            let s = (a - ga * (b - a) / (gb - ga)).clamp(a + 1e-3 * (b - a), b - 1e-3 * (b - a));
            self.x = start.0.clone();
            self.state = start.1.clone();
            self.energy = start.2;
            self.advance(t_start, t_start + s * h, 0)?;
            let g = overload(&self.net, &chorda_forces(&self.net, &results::static_forces(&self.net, &self.x)));
            if g.abs() <= RUPTURE_TOL {
                return Ok(t_start + s * h);
            }
            if g > 0.0 {
                (b, gb) = (s, g);
                if side == 1 {
                    ga *= 0.5;
                }
                side = 1;
                at_b = true;
            } else {
                (a, ga) = (s, g);
                if side == -1 {
                    gb *= 0.5;
                }
                side = -1;
                at_b = false;
            }
        }
        if !at_b {
            self.x = start.0.clone();
            self.state = start.1.clone();
            self.energy = start.2;
            self.advance(t_start, t_start + b * h, 0)?;
        }
        Ok(t_start + b * h)
    }

    /// Predictor for the free nodes of a step: each leaflet moves with its
    /// hinge and the inner nodes with the mean of the papillary tips. The
    /// rigid motion of a leaflet about its free hinge costs nothing, so a
    /// warm start that leaves the free nodes behind lets an unloaded leaflet
    /// drift (with the pressure at zero and the hinges moving, the onset of
    /// systole then failed).
    fn predict(&mut self, x0: &[Vec2]) {
        let net = &self.net;
        let mut pm = Vec2::zeros();
        for &g in &net.papillary_nodes {
            pm += self.x[g as usize] - x0[g as usize];
        }
        if !net.papillary_nodes.is_empty() {
            pm /= net.papillary_nodes.len() as Real;
        }
        for &g in &net.free_nodes {
            self.x[g as usize] = x0[g as usize] + pm;
        }
        for side in 0..2 {
            let nodes = net.leaflet_chain(side);
            let shift = self.x[nodes[0] as usize] - x0[nodes[0] as usize];
            for &g in &nodes[1..] {
                self.x[g as usize] = x0[g as usize] + shift;
            }
        }
        net.sync(&mut self.x);
    }

    /// The reference geometry carried to this step: every leaflet node
    /// moved with its hinge, every inner node with the mean of the
    /// papillary tips (`start` holds the prescribed positions of the step).
    fn rest_at_step(&mut self, start: &[Vec2]) {
        let net = &self.net;
        let mut pm = Vec2::zeros();
        for &g in &net.papillary_nodes {
            pm += start[g as usize] - net.ref_pos[g as usize];
        }
        if !net.papillary_nodes.is_empty() {
            pm /= net.papillary_nodes.len() as Real;
        }
        self.x.copy_from_slice(start);
        for &g in &net.free_nodes {
            self.x[g as usize] = net.ref_pos[g as usize] + pm;
        }
        for side in 0..2 {
            let nodes = net.leaflet_chain(side);
            let shift = start[nodes[0] as usize] - net.ref_pos[nodes[0] as usize];
            for &g in &nodes[1..] {
                self.x[g as usize] = net.ref_pos[g as usize] + shift;
            }
        }
        net.sync(&mut self.x);
    }

    fn frame(&self, t: Real) -> Frame {
        let forces = results::static_forces(&self.net, &self.x);
        results::frame(&self.net, &self.x, &forces, t, self.wave.at(t), self.residual)
    }
}

/// Simulates one period of `case` in `mode` from t = 0.
pub fn run(case: &Case, mode: Mode, settings: &CycleSettings) -> Result<CycleResult, CycleError> {
    if !(settings.dt_s > 0.0 && settings.dt_s <= case.slice.period_s / 4.0) {
        return Err(CycleError::Settings(format!(
            "time step {} ms is out of range: expected (0, {}] ms (a quarter of the period)",
            settings.dt_s * 1e3,
            case.slice.period_s * 250.0
        )));
    }
    if settings.every == 0 {
        return Err(CycleError::Settings("--every must be at least 1".into()));
    }
    let wave = Waveform::of(case)?;
    let net = Network::build(case, mode);
    let motion = Motion::of(case, &net)?;
    let ignored_tracks = motion.ignored.clone();
    let ws = Workspace::new(&net);
    let nseg = net.segments.len();
    let mut r = Runner {
        x: net.ref_pos.clone(),
        net,
        ws,
        motion,
        wave,
        state: vec![ArmState::default(); nseg],
        energy: Energy::default(),
        pf0: Vec::new(),
        pf1: Vec::new(),
        iterations: 0,
        residual: 0.0,
        prestep: (Vec::new(), Vec::new(), Energy::default()),
        crossed: Vec::new(),
        rest_failed_at: None,
    };
    let period = case.slice.period_s;
    let nsteps = (period / settings.dt_s).round().max(1.0) as usize;
    let dt = period / nsteps as Real;
    let mut frames = Vec::new();
    let mut steps = Vec::new();
    let mut events = Vec::new();
    let mut peak: (Real, Option<Frame>) = (-1.0, None);

    // t = 0: zero stress; the static balance at the t = 0 positions and
    // pressure (instantaneous law). Tracks that do not start at the case
    // geometry: a segment whose rest length comes from the geometry is at
    // zero stress in the t = 0 positions instead (the paper's assumption).
    r.motion.apply(0.0, &mut r.x);
    r.net.sync(&mut r.x);
    if r.x.iter().zip(&r.net.ref_pos).any(|(a, b)| (a - b).norm() > 1e-9) {
        let x0 = r.x.clone();
        for s in r.net.segments.iter_mut().filter(|s| !s.rest_given) {
            s.rest = (x0[s.b as usize] - x0[s.a as usize]).norm();
        }
    }
    if mode == Mode::Mechanical {
        if let Some(node) = mechanical::unheld_leaflet(&r.net) {
            return Ok(failed(r, Status::Flail { node }, 0.0, frames, steps, events, ignored_tracks));
        }
        let dp0 = r.dp(0.0);
        let rep = mechanical::solve_from_rest(&r.net, &mut r.x, dp0, &mut r.ws);
        if !rep.status.is_converged() {
            let st = rep.status.clone();
            return Ok(failed(r, st, 0.0, frames, steps, events, ignored_tracks));
        }
        r.residual = rep.residual_n;
    } else {
        let rep = super::kinematic::solve(&r.net, &mut r.x, false, &mut r.ws);
        if !rep.status.is_converged() {
            let st = rep.status.clone();
            return Ok(failed(r, st, 0.0, frames, steps, events, ignored_tracks));
        }
        r.residual = rep.residual_n;
    }
    let record = |r: &Runner, t: Real, steps: &mut Vec<StepRecord>, peak: &mut (Real, Option<Frame>)| -> Frame {
        let f = r.frame(t);
        let cf: Vec<Real> = f.chordae.iter().map(|c| c.force_n).collect();
        let m = cf.iter().cloned().fold(0.0, Real::max);
        steps.push(StepRecord {
            t_s: t,
            dp_mmhg: f.dp_mmhg,
            chorda_forces: cf,
            coaptation_mm: f.coaptation_mm,
            prolapse_mm: f.prolapse_mm,
        });
        if m > peak.0 {
            *peak = (m, Some(f.clone()));
        }
        f
    };
    frames.push(record(&r, 0.0, &mut steps, &mut peak));
    for n in 0..nsteps {
        let (t0, t1) = (n as Real * dt, (n + 1) as Real * dt);
        if let Err(rep) = r.advance(t0, t1, 0) {
            let st = rep.status.clone();
            let mut res = failed(r, st, t1, frames, steps, events, ignored_tracks);
            res.report.residual_n = rep.residual_n;
            return Ok(res);
        }
        // Ruptures within the step: when a chorda's force passes F* by the
        // end of the step, the crossing is located (regula falsi on the
        // step fraction, re-solving the step from its start) so the event's
        // time and force are where F reaches F*; the chordae at F* there
        // give way (their force faded from 1 to 0, a homotopy from the state
        // with them to the state without), and the rest of the step is
        // solved without them. A cascade within one step is found the same
        // way.
        let mut t_start = t0;
        let mut t_cur = t1;
        let mut g_start = steps.last().map(|s: &StepRecord| overload(&r.net, &s.chorda_forces)).unwrap_or(-1.0);
        // Whether the state at t_cur is the one just after a rupture there.
        let mut after_rupture = false;
        r.crossed.clear();
        loop {
            let forces = chorda_forces(&r.net, &results::static_forces(&r.net, &r.x));
            let g = overload(&r.net, &forces);
            if g <= 0.0 {
                if t_cur < t1 {
                    if let Err(rep) = r.advance(t_cur, t1, 0) {
                        let st = rep.status.clone();
                        let mut res = failed(r, st, t1, frames, steps, events, ignored_tracks);
                        res.report.residual_n = rep.residual_n;
                        return Ok(res);
                    }
                    (t_start, t_cur, g_start, after_rupture) = (t_cur, t1, g, false);
                    r.crossed.clear();
                    continue;
                }
                break;
            }
            let located = if after_rupture {
                t_cur
            } else {
                match r.locate(t_start, t_cur, g_start, g) {
                    Ok(t) => t,
                    Err(rep) => {
                        let st = rep.status.clone();
                        let mut res = failed(r, st, t1, frames, steps, events, ignored_tracks);
                        res.report.residual_n = rep.residual_n;
                        return Ok(res);
                    }
                }
            };
            let forces = chorda_forces(&r.net, &results::static_forces(&r.net, &r.x));
            let mut mask = vec![false; r.net.segments.len()];
            let mut broke = Vec::new();
            for (ci, &f) in forces.iter().enumerate() {
                let ch = &r.net.chordae[ci];
                if ch.ruptured || f < ch.critical_n * (1.0 - RUPTURE_TOL) {
                    continue;
                }
                // A chorda overloaded as a neighbour gave way reached F*
                // during that give-way: its force there is the event's.
                let at = r.crossed.iter().find(|c| c.0 == ci).map(|c| c.1).unwrap_or(f);
                events.push(RuptureEvent {
                    t_s: located,
                    chorda: ch.name.clone(),
                    force_n: at,
                    critical_n: ch.critical_n,
                });
                for k in ch.segments.clone() {
                    mask[k] = r.net.segments[k].active;
                }
                broke.push(ci);
            }
            if broke.is_empty() {
                break;
            }
            r.crossed.clear();
            if let Err(rep) = r.give_way(t_start, located, mask, &broke) {
                let st = rep.status.clone();
                let mut res = failed(r, st, located, frames, steps, events, ignored_tracks);
                res.report.residual_n = rep.residual_n;
                return Ok(res);
            }
            t_cur = located;
            after_rupture = true;
        }
        let f = record(&r, t1, &mut steps, &mut peak);
        if (n + 1) % settings.every == 0 || n + 1 == nsteps {
            frames.push(f);
        }
    }
    let report = SolveReport::converged(r.iterations, r.residual, "cycle");
    Ok(CycleResult {
        net: r.net,
        report,
        failed_at_s: None,
        frames,
        steps,
        events,
        energy: r.energy,
        peak_frame: peak.1,
        ignored_tracks,
    })
}

fn failed(
    r: Runner,
    status: Status,
    t: Real,
    frames: Vec<Frame>,
    steps: Vec<StepRecord>,
    events: Vec<RuptureEvent>,
    ignored_tracks: Vec<String>,
) -> CycleResult {
    CycleResult {
        report: SolveReport { status, iterations: r.iterations, residual_n: r.residual, method: "cycle" },
        net: r.net,
        failed_at_s: Some(t),
        frames,
        steps,
        events,
        energy: r.energy,
        peak_frame: None,
        ignored_tracks,
    }
}
