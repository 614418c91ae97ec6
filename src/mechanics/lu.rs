//! In-place LU factorisation with partial pivoting of the Newton matrix,
//! skipping its structural zeros.
//!
//! The Jacobian of a valve (about 40 unknowns) is banded along each leaflet
//! chain once the free nodes are numbered along the chains (see
//! [`super::network::Network::build`]): links and bending couple a node to
//! its two neighbours on each side, a chorda's inner node to the few leaflet
//! nodes it holds, and contact couples the two free edges, which the
//! numbering puts next to each other. This factorisation is the dense
//! right-looking LU of LINPACK's `dgefa` on the column-major matrix, done
//! in place (no copy, no allocation), except that each elimination step
//! only touches the rows down to the last non-zero of its pivot column and
//! the columns whose entry in the pivot row is non-zero. On a banded matrix
//! that costs what a band LU costs, and when contact or a pivot swap widens
//! the profile it adapts by itself. Partial pivoting is kept: the matrix is
//! not symmetric (follower pressure, contact) and not definite away from an
//! equilibrium (compressed links, slack chordae).
//!
//! Measured on six Jacobians of the problems (40 x 40, about 400 non-zeros,
//! at rest and at equilibrium), factorisation and solve, same harness and
//! load, relative to this one (1.0): nalgebra's `clone().lu()` (what Newton
//! did) 2.5x, a dense row-major LU in place 1.8x, a LAPACK-style band LU
//! after reverse Cuthill-McKee (kl 9, ku 8) 1.3x, faer 0.24's dense LU 4x,
//! faer's sparse LU with its symbolic analysis reused 2.5-5x (10x with the
//! analysis, which contact changes). At this size the overheads of a
//! general sparse solver outweigh the fill it saves; faer (which builds
//! offline from crates.io) is not a dependency. A Schur complement of the
//! chordae's inner nodes removes only 2 of 20 nodes here and is subsumed:
//! the numbering puts them inside the band.

use crate::Real;

/// Factorises the column-major `n` x `n` matrix `a` in place: on success
/// `a` holds U (on and above the diagonal) and below it the multipliers of
/// each elimination step, with the row swaps applied to the columns to the
/// right only (LINPACK's `dgefa` layout: A = P_0 L_0 P_1 L_1 … U), `piv[k]`
/// the row swapped with row k at step k, `low[k]` the
/// last row of a non-zero in column k of L, `top[c]` the first row of a
/// non-zero in column c of U. Returns false when a pivot column is zero
/// (the matrix is singular).
///
/// On input `low[c]` and `high[r]` bound the profile of A: every non-zero
/// of column c lies at or above row `low[c]`, every non-zero of row r at or
/// left of column `high[r]` (n - 1 for both when nothing is known; see
/// [`Profile`]). The factorisation keeps both bounds up to date through the
/// fill and the row swaps, so each step touches only its profile.
pub fn factor(
    a: &mut [Real],
    n: usize,
    piv: &mut [usize],
    low: &mut [usize],
    high: &mut [usize],
    top: &mut [usize],
) -> bool {
    debug_assert!(a.len() == n * n && piv.len() >= n && low.len() >= n && top.len() >= n && high.len() >= n);
    for (c, t) in top.iter_mut().enumerate().take(n) {
        *t = c;
    }
    for k in 0..n {
        let col = &a[k * n..(k + 1) * n];
        let mut last = low[k].clamp(k, n - 1);
        while last > k && col[last] == 0.0 {
            last -= 1;
        }
        let mut p = k;
        let mut best = col[k].abs();
        for (i, v) in col.iter().enumerate().take(last + 1).skip(k + 1) {
            if v.abs() > best {
                best = v.abs();
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        piv[k] = p;
        low[k] = last;
        if p != k {
            // Swap rows k and p in the columns not yet eliminated only, as
            // LINPACK's dgefa does: the multipliers of earlier columns stay
            // where they were computed and the solve interleaves the swaps
            // with the elimination.
            let hi = high[k].max(high[p]).min(n - 1);
            for c in k..=hi {
                a.swap(c * n + k, c * n + p);
            }
            high.swap(k, p);
            // A column that reached row k now reaches row p.
            for l in &mut low[k + 1..=hi] {
                if *l >= k {
                    *l = (*l).max(p);
                }
            }
        }
        // Row k is final: its last non-zero bounds the columns to update,
        // and the rows below that it updates fill up to it.
        let hk = high[k].clamp(k, n - 1);
        for h in &mut high[k + 1..=last] {
            *h = (*h).max(hk);
        }
        let (left, right) = a.split_at_mut((k + 1) * n);
        let colk = &mut left[k * n..];
        let inv = 1.0 / colk[k];
        for v in &mut colk[k + 1..=last] {
            *v *= inv;
        }
        let mult = &colk[k + 1..=last];
        for (j, colc) in right.chunks_exact_mut(n).take(hk - k).enumerate() {
            let u = colc[k];
            if u == 0.0 {
                continue;
            }
            let c = k + 1 + j;
            if top[c] == c {
                top[c] = k;
            }
            if low[c] < last {
                low[c] = last;
            }
            for (x, l) in colc[k + 1..=last].iter_mut().zip(mult) {
                *x -= l * u;
            }
        }
    }
    true
}

/// Bounds of the non-zeros of a matrix being assembled from 2 x 2 blocks,
/// for [`factor`]: per column the last row, per row the last column.
#[derive(Clone, Debug, Default)]
pub struct Profile {
    /// Last row with a non-zero, per column.
    pub low: Vec<usize>,
    /// Last column with a non-zero, per row.
    pub high: Vec<usize>,
    /// First row with a non-zero, per column (set by the assembly; the
    /// factorisation does not keep it: see [`super::workspace::Workspace`]).
    pub first: Vec<usize>,
    /// Last block row per block column, while assembling.
    block_low: Vec<u32>,
    /// First block row per block column, while assembling.
    block_first: Vec<u32>,
    /// Last block column per block row, while assembling.
    block_high: Vec<u32>,
}

impl Profile {
    /// Bounds of a dense n x n matrix.
    pub fn dense(n: usize) -> Self {
        let last = n.saturating_sub(1);
        Self {
            low: vec![last; n],
            high: vec![last; n],
            first: vec![0; n],
            block_low: vec![0; n / 2],
            block_high: vec![0; n / 2],
            block_first: vec![0; n / 2],
        }
    }

    /// Starts a new assembly: each block row and column holds only its
    /// diagonal block.
    pub fn start(&mut self) {
        for (k, ((l, h), f)) in
            self.block_low.iter_mut().zip(self.block_high.iter_mut()).zip(self.block_first.iter_mut()).enumerate()
        {
            *l = k as u32;
            *h = k as u32;
            *f = k as u32;
        }
    }

    /// Records a non-zero block at block row `bi`, block column `bj`.
    #[inline(always)]
    pub fn block(&mut self, bi: u32, bj: u32) {
        let l = &mut self.block_low[bj as usize];
        *l = (*l).max(bi);
        let f = &mut self.block_first[bj as usize];
        *f = (*f).min(bi);
        let h = &mut self.block_high[bi as usize];
        *h = (*h).max(bj);
    }

    /// Ends the assembly: the scalar bounds from the block ones.
    pub fn finish(&mut self) {
        for (k, ((&l, &h), &f)) in self.block_low.iter().zip(&self.block_high).zip(&self.block_first).enumerate() {
            let (l, h, f) = (2 * l as usize + 1, 2 * h as usize + 1, 2 * f as usize);
            self.low[2 * k] = l;
            self.low[2 * k + 1] = l;
            self.high[2 * k] = h;
            self.high[2 * k + 1] = h;
            self.first[2 * k] = f;
            self.first[2 * k + 1] = f;
        }
    }
}

/// Solves A x = b with the factors of [`factor`]; `b` is overwritten by x.
pub fn solve(a: &[Real], n: usize, piv: &[usize], low: &[usize], top: &[usize], b: &mut [Real]) {
    // L y = P b: each swap, then the column of multipliers (dgesl).
    for k in 0..n {
        b.swap(k, piv[k]);
        let bk = b[k];
        if bk != 0.0 {
            let col = &a[k * n..(k + 1) * n];
            for i in k + 1..=low[k] {
                b[i] -= col[i] * bk;
            }
        }
    }
    // U x = y, column by column from the last.
    for k in (0..n).rev() {
        let col = &a[k * n..(k + 1) * n];
        b[k] /= col[k];
        let bk = b[k];
        if bk != 0.0 {
            for i in top[k]..k {
                b[i] -= col[i] * bk;
            }
        }
    }
}

/// Solves Aᵀ x = b with the factors of [`factor`]; `b` is overwritten by
/// x. Used for adjoint sensitivities.
pub fn solve_transposed(a: &[Real], n: usize, piv: &[usize], low: &[usize], top: &[usize], b: &mut [Real]) {
    // Uᵀ z = b: row k of Uᵀ is column k of U.
    for k in 0..n {
        let col = &a[k * n..(k + 1) * n];
        let mut s = b[k];
        for i in top[k]..k {
            s -= col[i] * b[i];
        }
        b[k] = s / col[k];
    }
    // The transposed elementary eliminations and swaps, last first.
    for k in (0..n).rev() {
        let col = &a[k * n..(k + 1) * n];
        let mut s = b[k];
        for i in k + 1..=low[k] {
            s -= col[i] * b[i];
        }
        b[k] = s;
        b.swap(k, piv[k]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn check(m: &DMatrix<Real>) {
        let n = m.nrows();
        let b = DVector::from_fn(n, |i, _| (i as Real * 0.7).sin() + 0.1);
        let want = m.clone().lu().solve(&b).unwrap();
        let want_t = m.transpose().lu().solve(&b).unwrap();
        let mut a = m.clone();
        let (mut piv, mut top) = (vec![0; n], vec![0; n]);
        let (mut low, mut high) = (vec![n - 1; n], vec![n - 1; n]);
        assert!(factor(a.as_mut_slice(), n, &mut piv, &mut low, &mut high, &mut top));
        let mut x = b.clone();
        solve(a.as_slice(), n, &piv, &low, &top, x.as_mut_slice());
        let mut y = b.clone();
        solve_transposed(a.as_slice(), n, &piv, &low, &top, y.as_mut_slice());
        let scale = want.amax().max(1.0);
        assert!((x - want).amax() < 1e-11 * scale);
        let tol = 1e-11 * want_t.amax().max(1.0);
        assert!((y - want_t).amax() < tol);
    }

    #[test]
    fn matches_nalgebra_on_dense_banded_and_permuted_matrices() {
        let n = 23;
        // Dense, needing pivots (small diagonal).
        let dense =
            DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 13) % 17) as Real - 8.0 + if i == j { 0.01 } else { 0.0 });
        check(&dense);
        // Banded, non-symmetric, with a zero diagonal entry (forces a swap
        // that widens the upper profile).
        let mut band = DMatrix::from_fn(n, n, |i, j| {
            let d = i as i64 - j as i64;
            if d.abs() <= 2 { 1.0 + 0.3 * d as Real + 0.05 * (i as Real) } else { 0.0 }
        });
        band[(5, 5)] = 0.0;
        check(&band);
        // Banded with an arrow (a coupling far from the diagonal).
        band[(0, n - 1)] = 2.5;
        band[(n - 1, 1)] = -1.5;
        check(&band);
    }

    #[test]
    fn singular_is_reported() {
        let n = 4;
        let mut a = DMatrix::from_fn(n, n, |i, j| if i == j && i != 2 { 1.0 } else { 0.0 });
        let (mut piv, mut top) = (vec![0; n], vec![0; n]);
        let (mut low, mut high) = (vec![n - 1; n], vec![n - 1; n]);
        assert!(!factor(a.as_mut_slice(), n, &mut piv, &mut low, &mut high, &mut top));
    }
}
