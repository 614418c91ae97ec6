//! Sensitivities of a converged equilibrium to the rest lengths of chorda
//! segments (issue 9, deliverable 2), by the implicit-function theorem:
//! with r(x, l) = 0 at the equilibrium, J dx/dl = -dr/dl, one
//! back-substitution with the factorised Jacobian J = dr/dx per parameter.
//!
//! From dx/dl follow, by the chain rule: the derivative of every segment
//! force, F_j = F_j(|x_b - x_a| - l0_j), plus the explicit dependence of
//! the segment whose rest length moves; of the prolapse (the highest
//! leaflet node above the hinge line); and of any geometric measure of the
//! positions, such as the continuous coaptation length, as the directional
//! derivative along dx/dl ([`directional`]).
//!
//! The equilibrium is only piecewise smooth (tension-only chordae, contact,
//! the max of the prolapse): the derivatives are those of the active set at
//! `x`, i.e. one-sided at a kink, which is what a length search uses.

use super::network::{FIXED, Network, Workspace};
use crate::tissue::SegmentLaw;
use crate::{Real, Vec2};

/// A parameter: the rest length of one segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RestLength {
    /// The rest length l0 of segment `segment` alone (its law unchanged).
    Law {
        /// Index in [`Network::segments`].
        segment: usize,
    },
    /// A suture (neochord): l0 and its stiffness c = E S / l0 move together
    /// (model.md, "Neochordae"), so dF/dl0 = -c - (c / l0) e = -c l / l0.
    /// The segment's law must be `Linear`.
    Suture {
        /// Index in [`Network::segments`].
        segment: usize,
    },
}

impl RestLength {
    /// The segment.
    pub fn segment(&self) -> usize {
        match *self {
            RestLength::Law { segment } | RestLength::Suture { segment } => segment,
        }
    }
}

/// The derivatives with respect to one rest length, per mm of it.
#[derive(Clone, Debug, PartialEq)]
pub struct LengthSensitivity {
    /// dx/dl of every node (zero for prescribed ones), mm/mm.
    pub dx: Vec<Vec2>,
    /// d(force)/dl of every segment (zero when inactive or slack), N/mm.
    pub dforce: Vec<Real>,
    /// d(prolapse)/dl, mm/mm.
    pub dprolapse: Real,
}

/// Why sensitivities could not be taken.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// The state is not an equilibrium (residual above the bound).
    #[error("the state is not converged: residual {0:.3e} N")]
    NotConverged(Real),
    /// The Jacobian at the equilibrium is singular.
    #[error("the Jacobian at the equilibrium is singular")]
    Singular,
    /// A parameter names no segment, or a suture whose law is not linear.
    #[error("segment {0} cannot be a rest-length parameter here")]
    BadSegment(usize),
}

/// Largest residual (N) at which a state counts as an equilibrium here.
pub const EQUILIBRIUM_N: Real = 1e-8;

/// d F / d l0 at fixed positions for a segment at elongation `e` and length
/// `l`, with `(f, k)` its force and tangent.
fn explicit(net: &Network, p: RestLength, e: Real, l: Real, f: Real, k: Real) -> Result<Real, SensitivityError> {
    let seg = p.segment();
    let s = &net.segments[seg];
    if f == 0.0 && k == 0.0 || e < 0.0 {
        return Ok(0.0);
    }
    match p {
        RestLength::Law { .. } => Ok(-k),
        RestLength::Suture { .. } => match s.law {
            SegmentLaw::Linear { c } => Ok(-c * s.scale * l / s.rest),
            _ => Err(SensitivityError::BadSegment(seg)),
        },
    }
}

/// Force and tangent of segment `k` at `x` (fade included), with its
/// unit vector a -> b, length and elongation.
fn state(net: &Network, k: usize, x: &[Vec2]) -> (Real, Real, Vec2, Real, Real) {
    let s = &net.segments[k];
    let d = x[s.b as usize] - x[s.a as usize];
    let l = d.norm();
    let e = l - s.rest;
    let (mut f, mut kt) = net.segment_law(k, e);
    if let Some(fd) = &net.fade
        && fd.mask[k]
    {
        f *= fd.s;
        kt *= fd.s;
    }
    if e < 0.0 {
        kt = 0.0;
    }
    (f, kt, d / l.max(1e-300), l, e)
}

/// The sensitivities of the equilibrium `x` of `net` at pressure `dp`
/// (N/mm²) to each rest length in `params`: one assembly and factorisation
/// of the exact Jacobian at `x`, then one solve per parameter. `ws` is
/// reused (its matrix is overwritten).
pub fn rest_lengths(
    net: &Network,
    x: &[Vec2],
    dp: Real,
    params: &[RestLength],
    ws: &mut Workspace,
) -> Result<Vec<LengthSensitivity>, SensitivityError> {
    for p in params {
        if p.segment() >= net.segments.len() {
            return Err(SensitivityError::BadSegment(p.segment()));
        }
    }
    ws.fit(net);
    ws.slack_band = false;
    let res = net.assemble(x, dp, true, ws);
    if res.is_nan() || res > EQUILIBRIUM_N {
        return Err(SensitivityError::NotConverged(res));
    }
    let n = net.n_unknowns();
    // Newton's matrix, regularised as Newton does it.
    if !ws.factor_regularised() {
        return Err(SensitivityError::Singular);
    }
    let nseg = net.segments.len();
    let seg_state: Vec<_> = (0..nseg).map(|k| state(net, k, x)).collect();
    let mut out = Vec::with_capacity(params.len());
    let mut rhs = vec![0.0; n];
    for &p in params {
        let k = p.segment();
        let (f, kt, u, l, e) = seg_state[k];
        let dfdl = if net.segments[k].active { explicit(net, p, e, l, f, kt)? } else { 0.0 };
        // dr/dl0: the segment pulls a toward b with F u, b toward a.
        rhs.iter_mut().for_each(|v| *v = 0.0);
        let s = &net.segments[k];
        for (node, sign) in [(s.a, 1.0), (s.b, -1.0)] {
            let d = net.dof[node as usize];
            if d != FIXED {
                rhs[2 * d as usize] -= sign * u.x * dfdl;
                rhs[2 * d as usize + 1] -= sign * u.y * dfdl;
            }
        }
        ws.solve_factored(&mut rhs);
        let mut dx = vec![Vec2::zeros(); x.len()];
        for (i, &g) in net.free_nodes.iter().enumerate() {
            dx[g as usize] = Vec2::new(rhs[2 * i], rhs[2 * i + 1]);
        }
        // The stations of isogeometric leaflets move with their control
        // points (linearly).
        net.sync(&mut dx);
        let dforce = (0..nseg)
            .map(|j| {
                let sj = &net.segments[j];
                if !sj.active {
                    return 0.0;
                }
                let (_, ktj, uj, _, _) = seg_state[j];
                let dl = uj.dot(&(dx[sj.b as usize] - dx[sj.a as usize]));
                ktj * dl + if j == k { dfdl } else { 0.0 }
            })
            .collect();
        let dprolapse = prolapse_direction(net, x, &dx);
        out.push(LengthSensitivity { dx, dforce, dprolapse });
    }
    Ok(out)
}

/// d(prolapse) along the node velocities `dx`: the velocity of the highest
/// leaflet node (hinges excluded) along the atrial normal of the hinge line
/// (as [`super::results::closure`] measures the prolapse).
fn prolapse_direction(net: &Network, x: &[Vec2], dx: &[Vec2]) -> Real {
    net.leaflets.prolapse_rate(x, dx)
}

pub use super::leaflets::directional;
