//! Newton's workspace: the residual, the Jacobian and its LU factors (a
//! banded profile, [`super::lu`]), the step, the line search's trial
//! point, and the leaflet model's scratch. Reused across solves, never
//! serialised (model.md: state apart from scratch).

use super::leaflets::LeafletScratch;
use crate::{Real, Vec2};
use nalgebra::{DMatrix, DVector};

/// Scratch for assembly and Newton: reused across solves, never serialised.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// Residual, 2 per free node.
    pub r: DVector<Real>,
    /// Jacobian dr/dq (column-major); [`Workspace::factor`] overwrites it
    /// with its LU factors.
    pub jac: DMatrix<Real>,
    /// Newton step.
    pub dq: DVector<Real>,
    /// Positions at a trial point of the line search.
    pub trial: Vec<Vec2>,
    /// The start of a warm re-solve, kept for its fallbacks
    /// ([`super::mechanical::resolve_warm`]).
    pub saved: Vec<Vec2>,
    /// Use [`super::network::Network::segment_law_for_newton`] in the Jacobian (Newton sets
    /// it for its first iterations only, so that the final ones are exact
    /// and converge quadratically).
    pub slack_band: bool,
    /// Assemble the isogeometric contact's matrix without the rotation of
    /// its normal ([`super::curve_contact::pair`]; the residual is the
    /// same). Newton sets it for the first iterations of a solve from rest
    /// only ([`super::newton::NewtonSettings::early_contact`]).
    pub early_contact: bool,
    /// The largest |J_ii| of the last matrix [`Workspace::factor_regularised`]
    /// factorised, N/mm (the scale of the round-off floor of Newton's
    /// convergence test, [`super::newton::roundoff_floor`]).
    pub diag_scale: Real,
    /// Row swaps of the LU factors in `jac`.
    piv: Vec<usize>,
    /// Bounds of the non-zeros of `jac` (set by the assembly), then of its
    /// factors.
    prof: super::lu::Profile,
    /// First non-zero row of each column of U.
    top: Vec<usize>,
    /// Per column, a row above which `jac` is zero (whatever it holds: the
    /// last assembly, or factors of it): what [`Workspace::clear_jacobian`]
    /// clears from.
    clear_from: Vec<usize>,
    /// The leaflet model's scratch (assembly, crossing test).
    pub(super) leaflet: Box<dyn LeafletScratch>,
    /// A lower bound, at the positions of the last assembly, on the
    /// distance between the leaflets that the model's crossing test may use
    /// ([`super::leaflets::Leaflets::assemble`]; infinite when it offers
    /// none). A step that moves no node by more than half of it cannot make
    /// the leaflets cross, which then need not be tested.
    pub(super) clearance: Real,
}

impl Workspace {
    /// A workspace for `n` unknowns over the nodes at `ref_pos`, with the
    /// leaflet model's scratch `leaflet`.
    pub(super) fn sized(n: usize, ref_pos: &[Vec2], leaflet: Box<dyn LeafletScratch>) -> Self {
        Self {
            r: DVector::zeros(n),
            jac: DMatrix::zeros(n, n),
            dq: DVector::zeros(n),
            trial: ref_pos.to_vec(),
            saved: ref_pos.to_vec(),
            slack_band: false,
            early_contact: false,
            diag_scale: 0.0,
            piv: vec![0; n],
            prof: super::lu::Profile::dense(n),
            top: vec![0; n],
            clear_from: vec![0; n],
            leaflet,
            clearance: Real::INFINITY,
        }
    }

    /// Starts an assembly: zeroes the residual and, with `jacobian`, the
    /// matrix within the last profile, and starts a new profile. Returns
    /// the residual and the matrix with its profile (when assembled) and
    /// the model's scratch, borrowed apart.
    #[allow(clippy::type_complexity)]
    pub(super) fn begin_assembly(
        &mut self,
        jacobian: bool,
    ) -> (&mut [Real], Option<(&mut [Real], &mut super::lu::Profile)>, &mut dyn LeafletScratch) {
        self.r.as_mut_slice().fill(0.0);
        if jacobian {
            self.clear_jacobian();
            self.prof.start();
        }
        let jac = if jacobian { Some((self.jac.as_mut_slice(), &mut self.prof)) } else { None };
        (self.r.as_mut_slice(), jac, &mut *self.leaflet)
    }

    /// Ends an assembly begun with [`Workspace::begin_assembly`].
    pub(super) fn end_assembly(&mut self, jacobian: bool, clearance: Real) {
        if jacobian {
            self.prof.finish();
            self.clear_from.copy_from_slice(&self.prof.first);
        }
        self.clearance = clearance;
    }

    /// Factorises `jac` in place (LU with partial pivoting, see
    /// [`super::lu`]); false when it is singular. The matrix must come from
    /// [`super::network::Network::assemble`] (whose profile it uses), or be followed by
    /// [`Workspace::forget_profile`] when written by hand.
    pub fn factor(&mut self) -> bool {
        let n = self.r.len();
        let ok = super::lu::factor(
            self.jac.as_mut_slice(),
            n,
            &mut self.piv,
            &mut self.prof.low,
            &mut self.prof.high,
            &mut self.top,
        );
        // A row swap can move a non-zero above the assembled profile, but
        // only to a row at or below the first non-zero of U's column (a
        // swap at step k puts a non-zero at row k of the column, which step
        // k then records in `top`), successful or not.
        for (c, &t) in self.clear_from.iter_mut().zip(&self.top) {
            *c = (*c).min(t);
        }
        ok
    }

    /// Zeroes `jac`: in each column c only rows clear_from[c]..=low[c],
    /// since these bound every non-zero of the last assembly and of its
    /// factors (the rows outside are zero already): the band, where
    /// clearing all of the matrix was a tenth of an isogeometric solve's
    /// instructions and clearing above the band (rows 0..=low[c]) 7 % of
    /// its time (quartic 20/16 rods, 184 unknowns).
    fn clear_jacobian(&mut self) {
        let n = self.r.len();
        let a = self.jac.as_mut_slice();
        for (c, (&low, &from)) in self.prof.low.iter().zip(&self.clear_from).enumerate().take(n) {
            let hi = low.min(n - 1) + 1;
            a[c * n + from.min(hi)..c * n + hi].fill(0.0);
        }
    }

    /// [`Workspace::factor`] after the regularisation of the Newton matrix:
    /// rows without stiffness (a node whose segments are all slack, an
    /// inner node of a slack chorda) get a tiny diagonal, 1e-12 of the
    /// largest, so that their step is zero when their force is zero.
    pub fn factor_regularised(&mut self) -> bool {
        let n = self.r.len();
        let mut scale: Real = 0.0;
        for i in 0..n {
            scale = scale.max(self.jac[(i, i)].abs());
        }
        self.diag_scale = scale;
        let eps = 1e-12 * scale.max(1e-12);
        for i in 0..n {
            self.jac[(i, i)] -= eps;
        }
        self.factor()
    }

    /// Declares `jac` dense for the next [`Workspace::factor`].
    pub fn forget_profile(&mut self) {
        let n = self.r.len();
        self.prof.low.iter_mut().for_each(|v| *v = n.saturating_sub(1));
        self.prof.high.iter_mut().for_each(|v| *v = n.saturating_sub(1));
        self.clear_from.iter_mut().for_each(|v| *v = 0);
    }

    /// Solves J x = b in place with the factors of the last successful
    /// [`Workspace::factor`].
    pub fn solve_factored(&self, b: &mut [Real]) {
        let n = self.r.len();
        super::lu::solve(self.jac.as_slice(), n, &self.piv, &self.prof.low, &self.top, b);
    }

    /// Solves Jᵀ x = b in place with the factors of the last successful
    /// [`Workspace::factor`].
    pub fn solve_factored_transposed(&self, b: &mut [Real]) {
        let n = self.r.len();
        super::lu::solve_transposed(self.jac.as_slice(), n, &self.piv, &self.prof.low, &self.top, b);
    }
}
