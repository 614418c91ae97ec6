//! The paper's link chain (section 3, model.md "Discretisation of the
//! mechanical mode"): each leaflet a chain of axial links with rotational
//! springs at its interior nodes, loaded by the follower pressure, and
//! node-to-link penalty contact between the two chains. In the kinematic
//! mode the same chains are prescribed: no links, no contact, but the same
//! closure measures and pressure work.

use super::model::{
    AxialMember, COAPTATION_FACTOR, Discretisation, LeafletScratch, Leaflets, SolveHints, atrial_normal_sign,
    follower_force, own_scratch, own_scratch_mut, rederive_rest, remap_nodes,
};
use crate::case::{Case, LeafletModel, Side};
use crate::mechanics::assembly::{Asm, DerivedNodes, axial};
use crate::mechanics::{coaptation, crossing, kernels};
use crate::{Real, Vec2};
use nalgebra::Matrix2;
use std::any::Any;

/// A leaflet link: an axial spring in tension and compression.
#[derive(Clone, Copy, Debug)]
pub struct Link {
    /// Node nearer the hinge.
    pub a: u32,
    /// Node nearer the free edge.
    pub b: u32,
    /// Rest length L0, mm.
    pub rest: Real,
    /// k_a = E t w / L0, N/mm (as built).
    pub ka: Real,
    /// +1: normal toward the atrium is the tangent turned counter-clockwise;
    /// -1: clockwise.
    pub normal_sign: Real,
}

/// A rotational spring at an interior leaflet node.
#[derive(Clone, Copy, Debug)]
pub struct Bend {
    /// Previous node.
    pub a: u32,
    /// The joint.
    pub i: u32,
    /// Next node.
    pub b: u32,
    /// k_b = E w t³ / (12 Lm), N·mm/rad (as built).
    pub kb: Real,
    /// Turning angle in the reference geometry, rad.
    pub phi0: Real,
    /// (cos, sin) of `phi0`, for the fold test without an atan2 per joint.
    pub cs0: (Real, Real),
}

/// Contact between the two leaflets (penalty).
#[derive(Clone, Debug)]
pub struct Contact {
    /// Gap g = (t_AL + t_PL) / 2, mm.
    pub gap: Real,
    /// Penalty stiffness k_c, N/mm.
    pub kc: Real,
    /// Nodes of each leaflet, hinge first (AL, PL).
    pub chains: [Vec<u32>; 2],
}

/// The two leaflets as chains of links (empty and without contact when
/// prescribed).
#[derive(Clone, Debug)]
pub struct LinkChain {
    /// Nodes of each leaflet, hinge first (AL, PL).
    pub nodes: [Vec<u32>; 2],
    /// Leaflet links (mechanical mode only).
    pub links: Vec<Link>,
    /// Bending springs (mechanical mode only).
    pub bends: Vec<Bend>,
    /// Contact (mechanical mode only).
    pub contact: Option<Contact>,
    /// Slice width w, mm.
    pub width_mm: Real,
    /// The gap of the coaptation measure, (t_AL + t_PL) / 2, mm.
    pub closure_gap: Real,
    /// A factor on every k_a and k_b (1 as built): a sampled leaflet
    /// modulus factor (Monte Carlo).
    pub modulus_scale: Real,
}

/// The link chain's scratch: the contact's broad phase and the pair that
/// set the clearance.
#[derive(Clone, Debug)]
pub struct LinkScratch {
    /// The bounding box of each link of a leaflet chain grown by the
    /// contact reach (min x, min y, max x, max y).
    boxes: Vec<[Real; 4]>,
    /// The pair (node, link's ends) at the clearance of the last assembly
    /// (MAX when none is in contact): the line search cuts a step that
    /// drives it deep into the other leaflet back to where it enters the
    /// gap.
    clear_pair: [u32; 3],
    /// The clearance of the last assembly, mm.
    clearance: Real,
}

/// Convergence order of the link chain's chordal forces in the link
/// length (measured, docs/iga.md).
pub const LINK_ORDER: Real = 2.0;

/// `case` with `factor` times as many links per leaflet, on the fitted
/// leaflet, every leaflet point `AL:k` renamed `AL:(factor k)`, rest lengths
/// taken from the geometry re-derived. The leaflet model becomes the link
/// chain. `factor` 1 keeps the link chain of the case as it is.
pub fn with_links(case: &Case, factor: usize) -> Case {
    let mut c = case.clone();
    let f = factor.max(1);
    if f == 1 && case.leaflet_model == LeafletModel::Links {
        return c;
    }
    c.leaflet_model = LeafletModel::Links;
    for l in c.leaflets.iter_mut() {
        l.links *= f;
        l.stations = crate::geometry::leaflet::subdivide_fractions(&l.stations, f);
        l.nodes = crate::geometry::leaflet::points_at_fractions(&l.points_mm, &l.stations);
    }
    remap_nodes(&mut c, f);
    rederive_rest(&mut c);
    c
}

/// The link chain's discretisation of `case`.
pub(super) fn discretisation(case: &Case) -> Discretisation {
    let (a, p) = (case.leaflet(Side::AL).links, case.leaflet(Side::PL).links);
    Discretisation {
        model: "links",
        degree: None,
        elements: None,
        label: format!("links {a}/{p}"),
        description: "links (the paper's chain of links)".to_string(),
        order: LINK_ORDER,
        refinable: true,
    }
}

impl LinkChain {
    /// The leaflets of `case` on the nodes `leaflet_nodes`, prescribed (the
    /// kinematic mode): no links, bends or contact.
    pub fn prescribed(case: &Case, leaflet_nodes: &[Vec<u32>; 2]) -> Self {
        LinkChain {
            nodes: leaflet_nodes.clone(),
            links: Vec::new(),
            bends: Vec::new(),
            contact: None,
            width_mm: case.slice.width_mm,
            closure_gap: 0.5 * (case.leaflet(Side::AL).thickness_mm + case.leaflet(Side::PL).thickness_mm),
            modulus_scale: 1.0,
        }
    }

    /// The mechanical link chain of `case` on the nodes `leaflet_nodes`
    /// (eq. 3.1-3.4 of the paper): k_a = E t w / L0 per link, k_b = E w t³
    /// / (12 Lm) per interior node, contact gap g = (t_AL + t_PL)/2 and
    /// penalty k_c = 10 min k_a. Marks the leaflet nodes but the hinges
    /// free in `free`.
    pub fn mechanical(case: &Case, leaflet_nodes: &[Vec<u32>; 2], free: &mut [bool]) -> Self {
        let width = case.slice.width_mm;
        let mut links = Vec::new();
        let mut bends = Vec::new();
        let hinge_x = [case.leaflet(Side::AL).nodes[0].x, case.leaflet(Side::PL).nodes[0].x];
        for side in Side::BOTH {
            let l = case.leaflet(side);
            let ids = &leaflet_nodes[side as usize];
            for &g in &ids[1..] {
                free[g as usize] = true;
            }
            let normal_sign = atrial_normal_sign(hinge_x, side);
            let e = l.modulus_mpa;
            let t = l.thickness_mm;
            let rests: Vec<Real> = l.nodes.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
            for k in 0..l.links {
                links.push(Link {
                    a: ids[k],
                    b: ids[k + 1],
                    rest: rests[k],
                    ka: e * t * width / rests[k],
                    normal_sign,
                });
            }
            for k in 1..l.links {
                let lm = 0.5 * (rests[k - 1] + rests[k]);
                let phi0 =
                    crate::geometry::leaflet::turning_angle(l.nodes[k] - l.nodes[k - 1], l.nodes[k + 1] - l.nodes[k]);
                bends.push(Bend {
                    a: ids[k - 1],
                    i: ids[k],
                    b: ids[k + 1],
                    kb: e * width * t.powi(3) / (12.0 * lm),
                    phi0,
                    cs0: (phi0.cos(), phi0.sin()),
                });
            }
        }
        let ka_min = links.iter().map(|l| l.ka).fold(Real::INFINITY, Real::min);
        let contact = Some(Contact {
            gap: 0.5 * (case.leaflet(Side::AL).thickness_mm + case.leaflet(Side::PL).thickness_mm),
            kc: 10.0 * ka_min,
            chains: leaflet_nodes.clone(),
        });
        LinkChain { links, bends, contact, ..Self::prescribed(case, leaflet_nodes) }
    }

    /// The node-to-link penalty contact (eq. 3.5), both leaflets' nodes
    /// against the other's links; returns the clearance (the gap, or the
    /// least distance of a pair in contact) and notes its pair.
    fn contact_assemble(&self, c: &Contact, x: &[Vec2], asm: &mut Asm, s: &mut LinkScratch) -> Real {
        let reach = c.gap * (1.0 + 1e-9);
        let mut clearance = c.gap;
        let mut pair = [u32::MAX; 3];
        for side in 0..2 {
            let nodes = &c.chains[side];
            let other = &c.chains[1 - side];
            // Broad phase: a node farther than the gap from a link's
            // bounding box cannot touch it; the boxes of the other
            // chain's links, and the box of them all, once per side.
            s.boxes.clear();
            let mut all = [Real::INFINITY, Real::INFINITY, Real::NEG_INFINITY, Real::NEG_INFINITY];
            for w in other.windows(2) {
                let (xa, xb) = (x[w[0] as usize], x[w[1] as usize]);
                let bx =
                    [xa.x.min(xb.x) - reach, xa.y.min(xb.y) - reach, xa.x.max(xb.x) + reach, xa.y.max(xb.y) + reach];
                all = [all[0].min(bx[0]), all[1].min(bx[1]), all[2].max(bx[2]), all[3].max(bx[3])];
                s.boxes.push(bx);
            }
            for &p in &nodes[1..] {
                let p = p as usize;
                let xp = x[p];
                if xp.x < all[0] || xp.y < all[1] || xp.x > all[2] || xp.y > all[3] {
                    continue;
                }
                for (w, bx) in other.windows(2).zip(&s.boxes) {
                    if xp.x < bx[0] || xp.y < bx[1] || xp.x > bx[2] || xp.y > bx[3] {
                        continue;
                    }
                    let (a, b) = (w[0] as usize, w[1] as usize);
                    let (xa, xb) = (x[a], x[b]);
                    let Some((f, k)) = kernels::contact(xp, xa, xb, c.gap, c.kc, asm.has_jacobian()) else {
                        // Out of contact, or exactly on the link (d = 0,
                        // no normal): the latter leaves no clearance.
                        if kernels::point_segment_distance(xp, xa, xb) == 0.0 {
                            clearance = 0.0;
                            pair = [u32::MAX; 3];
                        }
                        continue;
                    };
                    // |f_p| = k_c (g - d).
                    let d = c.gap - f[0].norm() / c.kc;
                    if d < clearance {
                        clearance = d;
                        pair = [p as u32, a as u32, b as u32];
                    }
                    let ids = [p, a, b];
                    for n in 0..3 {
                        asm.force(ids[n], f[n]);
                        if asm.has_jacobian() {
                            for m in 0..3 {
                                asm.block(ids[n], ids[m], &k[n][m]);
                            }
                        }
                    }
                }
            }
        }
        s.clear_pair = pair;
        clearance
    }

    /// [`Leaflets::clearance`], returning as soon as a distance below
    /// `stop` is found.
    fn clearance_until(&self, x: &[Vec2], stop: Real) -> Real {
        let Some(c) = &self.contact else { return Real::INFINITY };
        let mut d = Real::INFINITY;
        for side in 0..2 {
            for &p in &c.chains[side][1..] {
                for w in c.chains[1 - side].windows(2) {
                    d = d.min(kernels::point_segment_distance(x[p as usize], x[w[0] as usize], x[w[1] as usize]));
                    if d < stop {
                        return d;
                    }
                }
            }
        }
        d
    }

    /// Whether a node's path over the step from `x0` to `x1` passes through
    /// a link of the other leaflet (tested against the link at both ends of
    /// the step), or two links come to intersect that did not: a leaflet
    /// may not slip round the other one's hinge (a fixed node, which no
    /// path test sees), as the annulus would stop it.
    fn crosses_on_step(&self, x0: &[Vec2], x1: &[Vec2]) -> bool {
        let Some(c) = &self.contact else { return false };
        if crossing::links_cross(&c.chains, x1) && !crossing::links_cross(&c.chains, x0) {
            return true;
        }
        for side in 0..2 {
            for &p in &c.chains[side][1..] {
                let p = p as usize;
                let (p0, p1) = (x0[p], x1[p]);
                if (p1 - p0).norm_squared() < 1e-24 {
                    continue;
                }
                let (lo, hi) = (p0.inf(&p1), p0.sup(&p1));
                for w in c.chains[1 - side].windows(2) {
                    let (a, b) = (w[0] as usize, w[1] as usize);
                    // Broad phase: the node's path and the link (at both ends
                    // of the step) must share a bounding box to intersect.
                    let (la, lb) =
                        (x0[a].inf(&x0[b]).inf(&x1[a]).inf(&x1[b]), x0[a].sup(&x0[b]).sup(&x1[a]).sup(&x1[b]));
                    if hi.x < la.x || lo.x > lb.x || hi.y < la.y || lo.y > lb.y {
                        continue;
                    }
                    if crossing::segments_intersect(p0, p1, x1[a], x1[b])
                        || crossing::segments_intersect(p0, p1, x0[a], x0[b])
                    {
                        return true;
                    }
                }
            }
        }
        false
    }
}

impl Leaflets for LinkChain {
    fn clone_box(&self) -> Box<dyn Leaflets> {
        Box::new(self.clone())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn new_scratch(&self) -> Box<dyn LeafletScratch> {
        Box::new(LinkScratch { boxes: Vec::new(), clear_pair: [u32::MAX; 3], clearance: Real::INFINITY })
    }

    fn owns(&self, scratch: &dyn LeafletScratch) -> bool {
        scratch.as_any().is::<LinkScratch>()
    }

    fn is_mechanical(&self) -> bool {
        !self.links.is_empty()
    }

    /// Chord steps: measured single-thread, Monte Carlo samples 6 % and
    /// the reference valve's solve from rest 5 % faster; `compare` of 8 000
    /// layouts 1.4x faster with the fast first attempt from rest.
    fn solve_hints(&self) -> SolveHints {
        SolveHints { chord_steps: true, early_contact: false }
    }

    fn derived(&self) -> Option<&DerivedNodes> {
        None
    }

    fn is_hidden(&self, _g: u32) -> bool {
        false
    }

    fn chain(&self, side: usize) -> &[u32] {
        &self.nodes[side]
    }

    /// AL from the hinge to the free edge, then PL from its free edge to
    /// its hinge: links and bending then couple unknowns at most two nodes
    /// apart.
    fn band_keys(&self, n_nodes: usize) -> Vec<Real> {
        let mut key = vec![Real::NAN; n_nodes];
        let n_al = self.nodes[0].len();
        for (k, &g) in self.nodes[0].iter().enumerate() {
            key[g as usize] = k as Real;
        }
        let n_pl = self.nodes[1].len();
        for (k, &g) in self.nodes[1].iter().enumerate() {
            key[g as usize] = (n_al + n_pl - k) as Real;
        }
        key
    }

    /// Links (eq. 3.1), bending (eq. 3.2-3.3), the follower pressure dp w
    /// l along each link's atrial normal, half to each end (eq. 3.4), and
    /// contact (eq. 3.5).
    fn assemble(&self, x: &[Vec2], dp: Real, asm: &mut Asm, scratch: &mut dyn LeafletScratch, _early: bool) -> Real {
        let scale = self.modulus_scale;
        for lk in &self.links {
            let (a, b) = (lk.a as usize, lk.b as usize);
            let d = x[b] - x[a];
            let l = d.norm();
            let ka = lk.ka * scale;
            axial(asm, a, b, d, l, ka * (l - lk.rest), ka);
        }
        for bd in &self.bends {
            let ids = [bd.a as usize, bd.i as usize, bd.b as usize];
            let kb = bd.kb * scale;
            if asm.has_jacobian() {
                let (f, k) = kernels::bending(x[ids[0]], x[ids[1]], x[ids[2]], kb, bd.phi0);
                let d = [asm.dof(ids[0]), asm.dof(ids[1]), asm.dof(ids[2])];
                for n in 0..3 {
                    asm.force(ids[n], f[n]);
                    for m in 0..3 {
                        asm.block_dof(d[n], d[m], &k[n][m]);
                    }
                }
            } else {
                let f = kernels::bending_force(x[ids[0]], x[ids[1]], x[ids[2]], kb, bd.phi0);
                for n in 0..3 {
                    asm.force(ids[n], f[n]);
                }
            }
        }
        if dp != 0.0 {
            let rot = Matrix2::new(0.0, -1.0, 1.0, 0.0);
            for lk in &self.links {
                let (a, b) = (lk.a as usize, lk.b as usize);
                let q = 0.5 * dp * self.width_mm * lk.normal_sign;
                let f = follower_force(x[b] - x[a], q);
                asm.force(a, f);
                asm.force(b, f);
                if asm.has_jacobian() {
                    let kq = rot * q;
                    let mkq = -kq;
                    let (da, db) = (asm.dof(a), asm.dof(b));
                    for dn in [da, db] {
                        asm.block_dof(dn, db, &kq);
                        asm.block_dof(dn, da, &mkq);
                    }
                }
            }
        }
        let s: &mut LinkScratch = own_scratch_mut(scratch);
        let clearance = match &self.contact {
            Some(c) => self.contact_assemble(c, x, asm, s),
            None => Real::INFINITY,
        };
        s.clearance = clearance;
        clearance
    }

    fn contact_gap(&self) -> Option<Real> {
        self.contact.as_ref().map(|c| c.gap)
    }

    fn set_contact_gap(&mut self, gap: Real) {
        if let Some(c) = self.contact.as_mut() {
            c.gap = gap;
        }
    }

    /// The node deepest in the other leaflet at the last assembly, its
    /// distance at `x` to the link interpolated along the step.
    fn contact_entry_cut(&self, x: &[Vec2], scratch: &dyn LeafletScratch) -> Option<Real> {
        let c = self.contact.as_ref()?;
        let s: &LinkScratch = own_scratch(scratch);
        if s.clear_pair[0] == u32::MAX || s.clearance >= c.gap {
            return None;
        }
        let [p, a, b] = s.clear_pair.map(|v| v as usize);
        let (gap, d0, d1) = (c.gap, kernels::point_segment_distance(x[p], x[a], x[b]), s.clearance);
        (d0 > gap && d1 < gap).then(|| ((d0 - gap) / (d0 - d1)).clamp(1.0 / 1024.0, 0.5))
    }

    fn clearance(&self, x: &[Vec2]) -> Real {
        self.clearance_until(x, Real::NEG_INFINITY)
    }

    fn closer_than(&self, x: &[Vec2], limit: Real) -> bool {
        self.clearance_until(x, limit) < limit
    }

    /// With `within` = (clearance, move): when the clearance at `x0`, and
    /// the distance of each hinge to the other leaflet, exceed twice the
    /// largest move, no node's path can reach a link, and no two links can
    /// come to intersect (their distance, attained at an end of one of
    /// them, changes by at most twice the largest move), so the test is
    /// skipped.
    fn crosses(&self, x0: &[Vec2], x1: &[Vec2], _s: &mut dyn LeafletScratch, within: Option<(Real, Real)>) -> bool {
        if let Some((clearance, moved)) = within {
            let margin = 2.0 * moved * (1.0 + 1e-9) + 1e-12;
            if let Some(c) = &self.contact
                && clearance > margin
                && (0..2).all(|side| {
                    let h = x0[c.chains[side][0] as usize];
                    c.chains[1 - side]
                        .windows(2)
                        .all(|w| kernels::point_segment_distance(h, x0[w[0] as usize], x0[w[1] as usize]) > margin)
                })
            {
                return false;
            }
        }
        self.crosses_on_step(x0, x1)
    }

    fn crossing(&self, x: &[Vec2], names: &[String]) -> Option<String> {
        let [al, pl] = &self.nodes;
        for a in al.windows(2) {
            for b in pl.windows(2) {
                let (p0, p1, q0, q1) = (x[a[0] as usize], x[a[1] as usize], x[b[0] as usize], x[b[1] as usize]);
                if crossing::segments_intersect(p0, p1, q0, q1) {
                    let n = |g: u32| names[g as usize].as_str();
                    return Some(format!("{}-{} / {}-{}", n(a[0]), n(a[1]), n(b[0]), n(b[1])));
                }
            }
        }
        None
    }

    fn folded_joint(&self, x: &[Vec2], limit: Real) -> Option<u32> {
        let mut worst: Option<(Real, u32)> = None;
        for b in &self.bends {
            let u = x[b.i as usize] - x[b.a as usize];
            let v = x[b.b as usize] - x[b.i as usize];
            let (c, d) = (u.x * v.y - u.y * v.x, u.dot(&v));
            // |phi - phi0| > pi/2 only where cos(phi - phi0) < 0, i.e.
            // d cos(phi0) + c sin(phi0) < 0 (times |u||v|): the angle itself
            // only for those (with a margin, so the test is the same as before).
            if d * b.cs0.0 + c * b.cs0.1 > 1e-9 * u.norm() * v.norm() {
                continue;
            }
            let phi = c.atan2(d);
            let mut d = (phi - b.phi0).abs();
            if d > std::f64::consts::PI {
                d = std::f64::consts::TAU - d;
            }
            if d > limit && worst.is_none_or(|(w, _)| d > w) {
                worst = Some((d, b.i));
            }
        }
        worst.map(|(_, g)| g)
    }

    fn distal_unknowns(&self, side: usize, from: usize) -> &[u32] {
        &self.nodes[side][from..]
    }

    /// The length along the AL polyline of the part within 1.05 g of the
    /// PL polyline, to sub-link precision ([`coaptation`]); the height of
    /// the highest leaflet node, hinges excluded.
    fn closure(&self, x: &[Vec2]) -> (Real, Real) {
        let gap = self.closure_gap;
        let al = &self.nodes[0];
        let pl = &self.nodes[1];
        let alp: Vec<Vec2> = al.iter().map(|&g| x[g as usize]).collect();
        let plp: Vec<Vec2> = pl.iter().map(|&g| x[g as usize]).collect();
        let mut scratch = Vec::new();
        let coapt = coaptation::coaptation_length(&alp, &plp, COAPTATION_FACTOR * gap, &mut scratch);
        let h0 = x[al[0] as usize];
        let h1 = x[pl[0] as usize];
        let t = h1 - h0;
        let mut n = Vec2::new(-t.y, t.x);
        if n.y < 0.0 {
            n = -n;
        }
        let n = n / n.norm().max(1e-300);
        let prolapse = al[1..]
            .iter()
            .chain(pl[1..].iter())
            .map(|&g| (x[g as usize] - h0).dot(&n))
            .fold(Real::NEG_INFINITY, Real::max);
        (coapt, prolapse)
    }

    /// The velocity of the highest leaflet node (hinges excluded) along the
    /// atrial normal of the hinge line.
    fn prolapse_rate(&self, x: &[Vec2], dx: &[Vec2]) -> Real {
        let (al, pl) = (&self.nodes[0], &self.nodes[1]);
        let h0 = x[al[0] as usize];
        let t = x[pl[0] as usize] - h0;
        let mut nrm = Vec2::new(-t.y, t.x);
        if nrm.y < 0.0 {
            nrm = -nrm;
        }
        let nrm = nrm / nrm.norm().max(1e-300);
        let mut best = (Real::NEG_INFINITY, 0u32);
        for &g in al[1..].iter().chain(pl[1..].iter()) {
            let h = (x[g as usize] - h0).dot(&nrm);
            if h > best.0 {
                best = (h, g);
            }
        }
        dx[best.1 as usize].dot(&nrm)
    }

    /// dp w l along each link's atrial normal, half to each end, the
    /// normal's sign from the hinges at `x`.
    fn pressure_forces(&self, x: &[Vec2], dp: Real, out: &mut Vec<(u32, Vec2)>) {
        let hx = [x[self.nodes[0][0] as usize].x, x[self.nodes[1][0] as usize].x];
        let w = self.width_mm;
        for side in Side::BOTH {
            let sign = atrial_normal_sign(hx, side);
            for wn in self.nodes[side as usize].windows(2) {
                let f = follower_force(x[wn[1] as usize] - x[wn[0] as usize], 0.5 * dp * w * sign);
                out.push((wn[0], f));
                out.push((wn[1], f));
            }
        }
    }

    fn control_polygons(&self, _x: &[Vec2]) -> Vec<(String, Vec<Vec2>)> {
        Vec::new()
    }

    fn axial_members(&self) -> Vec<AxialMember> {
        self.links.iter().map(|l| AxialMember { a: l.a, b: l.b, ka: l.ka, rest: l.rest }).collect()
    }

    fn set_modulus_scale(&mut self, scale: Real) {
        self.modulus_scale = scale;
    }
}
