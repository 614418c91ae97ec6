//! The front door to the simulator: a [`Simulator`] owns one valve's
//! network, its Newton workspace, its current state and the base path its
//! solves from rest resume. The planner, the Monte Carlo, the report and
//! the command line go through it: they change the valve only with its
//! methods (a [`Repair`], neochord lengths, a sample's [`Perturbation`]),
//! solve it (from rest, warm), and read its results and sensitivities.

use super::mechanical::{self, BasePath, WarmBase};
use super::network::{Mode, Network, Workspace};
use super::results::{self, Frame};
use super::sensitivity::{self, LengthSensitivity, RestLength, SensitivityError};
use super::{SolveReport, kinematic};
use crate::case::{Case, Side};
use crate::tissue::{SegmentLaw, Suture};
use crate::{MMHG_TO_N_PER_MM2, Real, Vec2};
use std::sync::Arc;

/// What one Monte Carlo sample changes in a valve, as absolute values
/// ([`Simulator::apply`]): every segment's law and rest length, every
/// papillary tip's position, and the leaflet modulus factor. The sampler
/// fills it from its draws; the simulator knows nothing of them.
#[derive(Clone, Debug, Default)]
pub struct Perturbation {
    /// Per network segment: its law.
    pub laws: Vec<SegmentLaw>,
    /// Per network segment: its rest length, mm.
    pub rests: Vec<Real>,
    /// Per papillary tip: its position in the state, mm (the reference
    /// geometry is unchanged).
    pub papillary: Vec<Vec2>,
    /// The factor on the leaflets' modulus (1 as built).
    pub leaflet_factor: Real,
}

/// A repair of a valve: native segments cut and neochordae added (what a
/// planner's layout makes of a case).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Repair {
    /// The segments cut: (chorda, segment within it), case order.
    pub cuts: Vec<(usize, usize)>,
    /// The neochordae added, in order.
    pub neochordae: Vec<RepairNeochord>,
}

/// One neochord of a [`Repair`].
#[derive(Clone, Debug, PartialEq)]
pub struct RepairNeochord {
    /// Its chorda name (N1, …).
    pub name: String,
    /// The papillary tip it is anchored on (index into the case's tips).
    pub tip: usize,
    /// The leaflet node it is sewn to.
    pub attach: (Side, usize),
    /// Its sewn length, mm.
    pub length_mm: Real,
    /// Its stiffness c = E S / l0, N/mm.
    pub stiffness: Real,
    /// The suture (its limit is the neochord's F*).
    pub suture: Suture,
}

/// One valve ready to be solved many times (see the module doc).
#[derive(Clone, Debug)]
pub struct Simulator {
    net: Network,
    ws: Workspace,
    x: Vec<Vec2>,
    dp: Real,
    base: Option<Arc<BasePath>>,
}

impl Simulator {
    /// The valve of `case` in `mode` at its reference geometry, loaded by
    /// the case's peak pressure (mechanical mode) or none (kinematic).
    pub fn build(case: &Case, mode: Mode) -> Self {
        let dp = match mode {
            Mode::Mechanical => case.pressure.peak_mmhg * MMHG_TO_N_PER_MM2,
            Mode::Kinematic => 0.0,
        };
        Self::new(Network::build(case, mode), dp)
    }

    /// The valve `net` at its reference geometry at pressure `dp` (N/mm²).
    pub fn new(net: Network, dp: Real) -> Self {
        let ws = Workspace::new(&net);
        let x = net.ref_pos.clone();
        Self { net, ws, x, dp, base: None }
    }

    /// The same valve in the same state with a fresh workspace and no base
    /// path (a worker's copy).
    pub fn fork(&self) -> Self {
        Self::new(self.net.clone(), self.dp).with_positions(&self.x)
    }

    /// `self` with the state `x`.
    pub fn with_positions(mut self, x: &[Vec2]) -> Self {
        self.x.copy_from_slice(x);
        self
    }

    /// The valve with `repair` made on it: the segments it cuts stop
    /// carrying load, and its neochordae (papillary tip to leaflet node)
    /// join the network as chordae after this valve's. The state, pressure
    /// and base path are kept (the neochordae join existing nodes).
    pub fn repaired(&self, repair: &Repair) -> Self {
        let mut net = self.net.clone();
        for &(chorda, segment) in &repair.cuts {
            let k = net.chordae[chorda].segments.start + segment;
            net.segments[k].active = false;
        }
        for n in &repair.neochordae {
            let anchor = net.papillary_nodes[n.tip];
            let attach = net.leaflet_nodes[n.attach.0 as usize][n.attach.1];
            net.add_neochord(n.name.clone(), anchor, attach, n.length_mm, n.stiffness, n.suture.limit_n);
        }
        let ws = Workspace::new(&net);
        Self { net, ws, x: self.x.clone(), dp: self.dp, base: self.base.clone() }
    }

    /// The network (read only: change it with the methods below).
    pub fn network(&self) -> &Network {
        &self.net
    }

    /// The current state: every node's position, mm (an equilibrium after a
    /// converged solve).
    pub fn positions(&self) -> &[Vec2] {
        &self.x
    }

    /// Sets the state (e.g. back to an earlier equilibrium, for the next
    /// warm start); derived nodes follow.
    pub fn set_positions(&mut self, x: &[Vec2]) {
        self.x.copy_from_slice(x);
    }

    /// The transmitral pressure the solves load the valve with, N/mm².
    pub fn pressure(&self) -> Real {
        self.dp
    }

    /// Sets the transmitral pressure, N/mm².
    pub fn set_pressure(&mut self, dp: Real) {
        self.dp = dp;
    }

    /// Records this valve's path from rest at its pressure ([`BasePath`]):
    /// the solves from rest of repaired copies resume it, bit for bit the
    /// solve from rest at a fraction of its cost.
    pub fn record_base_path(&self) -> Arc<BasePath> {
        Arc::new(BasePath::record(&self.net, self.dp, &mut Workspace::new(&self.net)))
    }

    /// Solves from rest by resuming `path` from now on.
    pub fn set_base_path(&mut self, path: Arc<BasePath>) {
        self.base = Some(path);
    }

    /// Solves the valve from rest and leaves the state at the warm start of
    /// its repairs ([`WarmBase`]): its equilibrium, or, when it is flail,
    /// the equilibrium of the rest with the flail leaflet held where the
    /// case draws it.
    pub fn solve_warm_base(&mut self) -> SolveReport {
        let wb = WarmBase::of(&self.net, self.dp, &mut self.ws);
        self.x = wb.x;
        wb.report
    }

    /// Sets the rest length and stiffness of the neochord `segment` (a
    /// suture: c = E S / l0 follows its length).
    pub fn set_neochord_length(&mut self, segment: usize, length_mm: Real, stiffness: Real) {
        self.net.set_neochord_length(segment, length_mm, stiffness);
    }

    /// Applies a sample's values ([`Perturbation`]) in place: the next warm
    /// solve starts from the current state.
    pub fn apply(&mut self, p: &Perturbation) {
        for (k, (&law, &rest)) in p.laws.iter().zip(&p.rests).enumerate() {
            self.net.set_law(k, law);
            self.net.set_rest(k, rest);
        }
        for (k, &g) in self.net.papillary_nodes.iter().enumerate() {
            if let Some(&pos) = p.papillary.get(k) {
                self.x[g as usize] = pos;
            }
        }
        self.net.leaflets.set_modulus_scale(p.leaflet_factor);
    }

    /// Solves from rest (the reported, canonical answer: one fixed path),
    /// resuming the base path when one is set.
    pub fn solve_from_rest(&mut self) -> SolveReport {
        self.x.copy_from_slice(&self.net.ref_pos);
        match &self.base {
            Some(b) => mechanical::solve_from_base(&self.net, b, &mut self.x, self.dp, &mut self.ws),
            None => mechanical::solve_from_rest(&self.net, &mut self.x, self.dp, &mut self.ws),
        }
    }

    /// Solves once in the network's mode from the reference geometry: the
    /// kinematic balance (section 4 of the paper) or the mechanical
    /// equilibrium from rest.
    pub fn solve(&mut self) -> SolveReport {
        match self.net.mode {
            Mode::Kinematic => {
                self.x.copy_from_slice(&self.net.ref_pos);
                kinematic::solve(&self.net, &mut self.x, false, &mut self.ws)
            }
            Mode::Mechanical => self.solve_from_rest(),
        }
    }

    /// Solves warm from the current state (the optimiser's inner loop); an
    /// unchanged valve in balance costs one residual.
    pub fn solve_warm(&mut self) -> SolveReport {
        mechanical::resolve_warm(&self.net, &mut self.x, self.dp, &mut self.ws)
    }

    /// [`Simulator::solve_warm`] for a valve known to have changed (a
    /// sample): no balance test first.
    pub fn solve_warm_changed(&mut self) -> SolveReport {
        mechanical::resolve_warm_changed(&self.net, &mut self.x, self.dp, &mut self.ws)
    }

    /// Every segment's tension at the current state, N.
    pub fn segment_forces(&self) -> Vec<Real> {
        results::static_forces(&self.net, &self.x)
    }

    /// [`Simulator::segment_forces`] into `out` (no allocation once sized).
    pub fn segment_forces_into(&self, out: &mut Vec<Real>) {
        out.clear();
        out.extend((0..self.net.segments.len()).map(|k| results::segment_force(&self.net, k, &self.x)));
    }

    /// Segment `k`'s tension at the current state, N.
    pub fn segment_force(&self, k: usize) -> Real {
        results::segment_force(&self.net, k, &self.x)
    }

    /// Coaptation length and prolapse at the current state, mm.
    pub fn closure(&self) -> (Real, Real) {
        results::closure(&self.net, &self.x)
    }

    /// The frame of the current state at time `t_s` and pressure `dp_mmhg`
    /// with its solve's residual.
    pub fn frame(&self, t_s: Real, dp_mmhg: Real, residual_n: Real) -> Frame {
        let forces = self.segment_forces();
        results::frame(&self.net, &self.x, &forces, t_s, dp_mmhg, residual_n)
    }

    /// The sensitivities of the equilibrium in the current state to the
    /// rest lengths `params` ([`sensitivity::rest_lengths`]).
    pub fn sensitivities(&mut self, params: &[RestLength]) -> Result<Vec<LengthSensitivity>, SensitivityError> {
        sensitivity::rest_lengths(&self.net, &self.x, self.dp, params, &mut self.ws)
    }

    /// The network and the state, given up (for an outcome).
    pub fn into_parts(self) -> (Network, Vec<Vec2>) {
        (self.net, self.x)
    }
}
