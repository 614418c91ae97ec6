//! The assembly of residual and Jacobian by node, in 2 x 2 blocks, shared
//! by the chordae ([`super::network::Network::assemble`]) and every
//! leaflet model ([`super::leaflets`]): the free-node numbering
//! ([`FIXED`]), nodes derived from others ([`DerivedNodes`], the interior
//! stations of isogeometric leaflets), the axial member, and the largest
//! force imbalance.

use super::kernels;
use crate::{Real, Vec2};
use nalgebra::{DVector, Matrix2};
use std::sync::Arc;

/// Sentinel of a prescribed node in [`super::network::Network::dof`].
pub const FIXED: u32 = u32::MAX;

/// Sentinel of a node that is not derived.
const NOT_DERIVED: u32 = u32::MAX;

/// A node whose position is a fixed combination of other nodes (control
/// points): an interior station x(ξ_k) = Σ R_i(ξ_k) q_i of an isogeometric
/// leaflet.
#[derive(Clone, Debug)]
pub struct Derived {
    /// The node.
    pub node: u32,
    /// (control point node, R_i(ξ_k)).
    pub masters: Vec<(u32, Real)>,
}

/// The derived nodes of a network, and for each node whether it is one: a
/// force F on a derived node acts on its masters as R_i F, and its Jacobian
/// blocks expand to them (the work-conjugate distribution).
#[derive(Clone, Debug, Default)]
pub struct DerivedNodes {
    /// Every derived node.
    pub list: Arc<Vec<Derived>>,
    /// Per global node: its index in `list`, or NOT_DERIVED.
    of: Arc<Vec<u32>>,
}

impl DerivedNodes {
    /// The derived nodes `list` of a network of `n_nodes` nodes.
    pub fn new(list: Vec<Derived>, n_nodes: usize) -> Self {
        let mut of = vec![NOT_DERIVED; n_nodes];
        for (k, d) in list.iter().enumerate() {
            of[d.node as usize] = k as u32;
        }
        Self { list: Arc::new(list), of: Arc::new(of) }
    }

    /// The derived node record of node `g`, if it is one.
    #[inline]
    pub fn get(&self, g: usize) -> Option<&Derived> {
        match self.of.get(g) {
            Some(&k) if k != NOT_DERIVED => Some(&self.list[k as usize]),
            _ => None,
        }
    }

    /// Writes the position of every derived node from its masters.
    pub fn sync(&self, x: &mut [Vec2]) {
        for d in self.list.iter() {
            let mut p = Vec2::zeros();
            for &(m, w) in &d.masters {
                p += x[m as usize] * w;
            }
            x[d.node as usize] = p;
        }
    }
}

/// Largest Euclidean norm of a 2-block of `r`.
pub fn max_node_norm(r: &DVector<Real>) -> Real {
    let mut m: Real = 0.0;
    for k in 0..r.len() / 2 {
        let v = (r[2 * k] * r[2 * k] + r[2 * k + 1] * r[2 * k + 1]).sqrt();
        if v > m || v.is_nan() {
            m = if v.is_nan() { Real::NAN } else { v };
            if v.is_nan() {
                return m;
            }
        }
    }
    m
}

/// The assembly of residual and Jacobian by node (2 x 2 blocks), for the
/// network's elements and the leaflet models.
pub struct Asm<'a> {
    dof: &'a [u32],
    r: &'a mut [Real],
    /// Column-major n x n, and the bounds of its non-zeros.
    jac: Option<(&'a mut [Real], &'a mut super::lu::Profile)>,
    n: usize,
    /// The derived nodes (interior stations of isogeometric leaflets), which
    /// pass their forces and blocks on to their masters.
    derived: Option<&'a DerivedNodes>,
}

impl<'a> Asm<'a> {
    /// An assembly into the residual `r` (2 per free node, numbered by
    /// `dof`) and, when given, the column-major matrix `jac` with the
    /// profile of its non-zeros.
    pub(super) fn new(
        dof: &'a [u32],
        r: &'a mut [Real],
        jac: Option<(&'a mut [Real], &'a mut super::lu::Profile)>,
        derived: Option<&'a DerivedNodes>,
    ) -> Self {
        let n = r.len();
        Self { dof, r, jac, n, derived }
    }

    /// The block index of node `g`'s unknowns, or [`FIXED`].
    #[inline(always)]
    pub fn dof(&self, g: usize) -> u32 {
        self.dof[g]
    }

    /// Whether node `g` is derived (its forces go to its masters).
    #[inline]
    pub fn is_derived(&self, g: usize) -> bool {
        self.derived.is_some_and(|d| d.get(g).is_some())
    }

    /// Whether the Jacobian is being assembled.
    #[inline]
    pub fn has_jacobian(&self) -> bool {
        self.jac.is_some()
    }

    /// Adds the force `f` on node `n` (a derived node: R_i f on each of
    /// its control points).
    #[inline(always)]
    pub fn force(&mut self, n: usize, f: Vec2) {
        if let Some(dn) = self.derived
            && let Some(d) = dn.get(n)
        {
            for &(m, w) in &d.masters {
                self.force_node(m as usize, f * w);
            }
            return;
        }
        self.force_node(n, f);
    }

    /// Adds the force `f` on a node that is not derived (a control point).
    #[inline]
    pub fn force_ctrl(&mut self, n: u32, f: Vec2) {
        self.force_node(n as usize, f);
    }

    /// Adds the blocks of an element coupling the nodes `nodes` (none of
    /// them derived): block (i, j) = `k(i, j)` = d(force on nodes\[i\]) /
    /// d(x of nodes\[j\]). The same sums, in the same order, as
    /// adding each block by itself, with the dof lookups and the
    /// profile updated once per node instead of once per block.
    #[inline]
    pub fn element_ctrl(&mut self, nodes: &[u32], k: impl Fn(usize, usize) -> [Real; 4]) {
        let Some((jac, prof)) = self.jac.as_mut() else { return };
        let ld = self.n;
        let mut d = [FIXED; 4 * crate::case::IGA_MAX_DEGREE + 4];
        let d = &mut d[..nodes.len()];
        let mut dmax = 0;
        let mut dmin = FIXED;
        for (di, &g) in d.iter_mut().zip(nodes) {
            *di = self.dof[g as usize];
            if *di != FIXED {
                dmax = dmax.max(*di);
                dmin = dmin.min(*di);
            }
        }
        if dmin == FIXED {
            return;
        }
        // Every pair of the element's free nodes is a block: the profile's
        // bounds are the largest and the smallest of them.
        for &di in d.iter().filter(|&&di| di != FIXED) {
            prof.block(di, dmax);
            prof.block(dmax, di);
            prof.block(dmin, di);
        }
        for (i, &dn) in d.iter().enumerate() {
            if dn == FIXED {
                continue;
            }
            for (j, &dm) in d.iter().enumerate() {
                if dm == FIXED {
                    continue;
                }
                let m = k(i, j);
                let col0 = 2 * dm as usize * ld + 2 * dn as usize;
                let c = &mut jac[col0..col0 + ld + 2];
                c[0] += m[0];
                c[1] += m[1];
                c[ld] += m[2];
                c[ld + 1] += m[3];
            }
        }
    }

    #[inline(always)]
    fn force_node(&mut self, n: usize, f: Vec2) {
        let d = self.dof[n];
        if d != FIXED {
            let i = 2 * d as usize;
            self.r[i] += f.x;
            self.r[i + 1] += f.y;
        }
    }

    /// Adds d(force on n)/d(x_m); a derived n or m expands to its control
    /// points (R_i R_j k, or R_i k).
    #[inline]
    pub fn block(&mut self, n: usize, m: usize, k: &Matrix2<Real>) {
        if let Some(dn) = self.derived {
            let (a, b) = (dn.get(n), dn.get(m));
            if a.is_some() || b.is_some() {
                let (one_n, one_m) = ([(n as u32, 1.0)], [(m as u32, 1.0)]);
                let ma = a.map_or(&one_n[..], |d| &d.masters[..]);
                let mb = b.map_or(&one_m[..], |d| &d.masters[..]);
                for &(i, wi) in ma {
                    for &(j, wj) in mb {
                        let (di, dj) = (self.dof[i as usize], self.dof[j as usize]);
                        self.block_dof(di, dj, &(k * (wi * wj)));
                    }
                }
                return;
            }
        }
        let (dn, dm) = (self.dof[n], self.dof[m]);
        self.block_dof(dn, dm, k);
    }

    /// [`Asm::block`] by block row and column (either may be [`FIXED`]).
    #[inline(always)]
    pub fn block_dof(&mut self, dn: u32, dm: u32, k: &Matrix2<Real>) {
        if dn == FIXED || dm == FIXED {
            return;
        }
        let ld = self.n;
        if let Some((j, prof)) = self.jac.as_mut() {
            prof.block(dn, dm);
            let col0 = 2 * dm as usize * ld + 2 * dn as usize;
            let c = &mut j[col0..col0 + ld + 2];
            c[0] += k[(0, 0)];
            c[1] += k[(1, 0)];
            c[ld] += k[(0, 1)];
            c[ld + 1] += k[(1, 1)];
        }
    }

    /// The four blocks of a two-node element whose forces are (f, -f) with
    /// d f / d x_b = k (an axial member): d f_a/d x_a = -k, and so on.
    #[inline(always)]
    pub fn pair(&mut self, a: usize, b: usize, k: &Matrix2<Real>) {
        if let Some(dn) = self.derived
            && (dn.get(a).is_some() || dn.get(b).is_some())
        {
            // The four blocks expanded to the control points at once:
            // (i, j) = ±k R_i R_j, + across the member, - within an end.
            const W: usize = 2 * (crate::case::IGA_MAX_DEGREE + 1);
            let (mut nodes, mut wts, mut end) = ([0u32; W], [0.0; W], [false; W]);
            let mut m = 0;
            for (g, is_b) in [(a, false), (b, true)] {
                let one = [(g as u32, 1.0)];
                let masters = dn.get(g).map_or(&one[..], |d| &d.masters[..]);
                for &(c, w) in masters {
                    (nodes[m], wts[m], end[m]) = (c, w, is_b);
                    m += 1;
                }
            }
            self.element_ctrl(&nodes[..m], |i, j| {
                let v = k * (wts[i] * wts[j]);
                let s = if end[i] == end[j] { -1.0 } else { 1.0 };
                [s * v[(0, 0)], s * v[(1, 0)], s * v[(0, 1)], s * v[(1, 1)]]
            });
            return;
        }
        let (da, db) = (self.dof[a], self.dof[b]);
        let mk = -k;
        self.block_dof(da, db, k);
        self.block_dof(da, da, &mk);
        self.block_dof(db, da, k);
        self.block_dof(db, db, &mk);
    }
}

/// An axial member a-b with tension `f` and tangent `k` = dF/dl.
#[inline(always)]
pub fn axial(asm: &mut Asm, a: usize, b: usize, d: Vec2, l: Real, f: Real, k: Real) {
    let u = d / l;
    let fu = u * f;
    asm.force(a, fu);
    asm.force(b, -fu);
    if asm.jac.is_some() {
        let kk = kernels::axial_stiffness(u, l, f, k);
        asm.pair(a, b, &kk);
    }
}
