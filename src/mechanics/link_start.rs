//! The link-chain start of an isogeometric solve from rest (issue 13,
//! "Performance"): the first continuation step of a valve with
//! isogeometric leaflets starts its Newton from the equilibrium of the
//! paper's link chain on the same stations instead of from rest.
//!
//! **Why.** From rest the rods' Newton at full pressure needs 11
//! iterations on the reference valve, the first ones capped at 0.5 mm and
//! several with backtracking line searches while the contact settles
//! (the fitted curves' free edges start inside the contact gap). The link
//! chain of the same valve has a sixth of the unknowns' cost per iteration
//! and lands within about 0.2 mm of the rods' equilibrium; from there the
//! rods converge in 7 full Newton steps. The link solve is part of the
//! isogeometric solve (its iterations are counted in the report).
//!
//! **The twin.** [`twin`] builds, from an isogeometric network alone (so
//! that every change made to it, neochordae added, segments cut, rest
//! lengths, laws, a sampled modulus, moved papillary tips, is carried
//! over), the link chain whose nodes are the stations `AL:k` in their
//! reference positions on the rods' reference curves: links of rest length
//! the station spacing with k_a = EA/L0, bending springs k_b = EI/Lm at the
//! interior stations (EA, EI of the rods, times the network's modulus
//! factor: the link chain's constants, model.md), node-to-link contact with
//! the rods' gap and k_c = 10 min k_a, and the network's chordae on the
//! same node indices. Its equilibrium is carried to the control points by
//! [`IgaLeaflets::start_from_stations`] (the stations' displacement,
//! interpolated linearly in arc length, added to each control point at its
//! Greville abscissa: Schoenberg's variation-diminishing quasi-interpolant).
//!
//! **What it changes.** Nothing of the problem: the rods' equilibrium is
//! solved to the same tolerance by the same Newton. Only its start moves;
//! when the twin does not converge, or the rods' Newton from its state
//! fails, the continuation takes its first step from rest exactly as
//! without it.

use super::iga_leaflet::IgaLeaflets;
use super::network::{Bend, Contact, FIXED, Link, Network};
use crate::{Real, Vec2};

/// The link chain on the stations of the isogeometric network `net` (see
/// the module documentation), or `None` when `net` has no isogeometric
/// leaflets, is in a cycle's viscoelastic step or a rupture's fade, or
/// holds a leaflet's control points in place (a leaflet prescribed by
/// [`super::mechanical::WarmBase`] has no station chain to solve).
pub fn twin(net: &Network) -> Option<Network> {
    let iga = net.iga.as_deref()?;
    if net.visco.is_some() || net.fade.is_some() {
        return None;
    }
    for side in 0..2 {
        if iga.ctrl[side][1..].iter().any(|&g| net.dof[g as usize] == FIXED) {
            return None;
        }
    }
    let mut free: Vec<bool> = net.dof.iter().map(|&d| d != FIXED).collect();
    for side in 0..2 {
        for &g in &iga.ctrl[side] {
            free[g as usize] = false;
        }
        for &g in &net.leaflet_nodes[side][1..] {
            free[g as usize] = true;
        }
    }
    let ref_pos = net.ref_pos.clone();
    let segments = net.segments.clone();
    let mut links = Vec::new();
    let mut bends = Vec::new();
    for side in 0..2 {
        let ids = &net.leaflet_nodes[side];
        let sec = iga.rods[side].section();
        let (ea, ei) = (sec.ea * iga.modulus_scale, sec.ei * iga.modulus_scale);
        let p: Vec<Vec2> = ids.iter().map(|&g| ref_pos[g as usize]).collect();
        let rests: Vec<Real> = p.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        for k in 0..rests.len() {
            links.push(Link {
                a: ids[k],
                b: ids[k + 1],
                rest: rests[k],
                ka: ea / rests[k],
                normal_sign: iga.normal_sign[side],
            });
        }
        for k in 1..rests.len() {
            bends.push(Bend {
                a: ids[k - 1],
                i: ids[k],
                b: ids[k + 1],
                kb: ei / (0.5 * (rests[k - 1] + rests[k])),
                phi0: crate::geometry::leaflet::turning_angle(p[k] - p[k - 1], p[k + 1] - p[k]),
            });
        }
    }
    let ka_min = links.iter().map(|l| l.ka).fold(Real::INFINITY, Real::min);
    let free_nodes = super::network::band_order(&free, &net.leaflet_nodes, &segments);
    let mut dof = vec![FIXED; net.names.len()];
    for (k, &g) in free_nodes.iter().enumerate() {
        dof[g as usize] = k as u32;
    }
    let mut twin = Network {
        mode: net.mode,
        names: net.names.clone(),
        ref_pos,
        dof,
        free_nodes,
        segments,
        chordae: net.chordae.clone(),
        links,
        bends,
        contact: Some(Contact { gap: iga.contact.gap, kc: 10.0 * ka_min, chains: net.leaflet_nodes.clone() }),
        width_mm: net.width_mm,
        leaflet_nodes: net.leaflet_nodes.clone(),
        papillary_nodes: net.papillary_nodes.clone(),
        thickness_mm: net.thickness_mm,
        visco: None,
        fade: None,
        iga: None,
    };
    // The stations' chain can start inside the contact gap (the fitted
    // curve rounds a leaflet's corner toward the other one: 0.71 mm
    // against the gap of 1 mm on the reference valve), which the solve
    // from rest would undo by a continuation of the gap costing the link
    // chain half again its iterations (15 against 10). The twin is only a
    // start: its gap is its clearance at rest instead.
    let clearance = super::mechanical::contact_clearance(&twin, &twin.ref_pos);
    if let Some(c) = twin.contact.as_mut() {
        c.gap = c.gap.min(clearance * (1.0 - 1e-6));
    }
    Some(twin)
}

/// The start of the isogeometric network `net` from the equilibrium `y` of
/// its [`twin`]: the chordae's inner nodes where the twin has them, the
/// control points moved with the stations ([`IgaLeaflets::start_from_stations`]),
/// the derived stations re-synced. `x` holds the reference geometry (or
/// any state whose prescribed nodes are the network's) on entry.
pub fn start(net: &Network, twin: &Network, y: &[Vec2], x: &mut [Vec2]) {
    let Some(iga) = net.iga.as_deref() else { return };
    for &g in &twin.free_nodes {
        if net.dof[g as usize] != FIXED {
            x[g as usize] = y[g as usize];
        }
    }
    iga.start_from_stations(&net.leaflet_nodes, &twin.ref_pos, &net.ref_pos, y, x);
    net.sync(x);
}

impl IgaLeaflets {
    /// Moves every free control point of both rods by the displacement of
    /// the stations `stations` from `ref_pos` to `y`, interpolated linearly
    /// in arc length at the control point's Greville abscissa (the
    /// variation-diminishing quasi-interpolant of a displacement field
    /// known at the stations), writing the control points into `x`.
    pub fn start_from_stations(
        &self,
        stations: &[Vec<u32>; 2],
        station_ref: &[Vec2],
        ref_pos: &[Vec2],
        y: &[Vec2],
        x: &mut [Vec2],
    ) {
        for side in 0..2 {
            let st = &stations[side];
            let links = st.len() - 1;
            let disp = |k: usize| y[st[k] as usize] - station_ref[st[k] as usize];
            let rod = &self.rods[side];
            let kv = &rod.curve().knots()[0];
            let p = kv.degree();
            let knots = kv.knots();
            for (i, &g) in self.ctrl[side].iter().enumerate().skip(1) {
                // ξ = k/links is the k-th station (the curve is
                // parameterised by the fraction of its arc length).
                let gr: Real = knots[i + 1..=i + p].iter().sum::<Real>() / p as Real;
                let s = (gr * links as Real).clamp(0.0, links as Real);
                let k = (s.floor() as usize).min(links - 1);
                let t = s - k as Real;
                x[g as usize] = ref_pos[g as usize] + disp(k) * (1.0 - t) + disp(k + 1) * t;
            }
        }
    }
}
