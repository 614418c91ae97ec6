//! Flail and crossing diagnostics of a state: a
//! leaflet that no chorda holds, a joint folded past 90 degrees, an
//! everted free edge, a stalled step that swings an unsupported distal
//! part, and leaflets that pass through each other. The geometry of each
//! test is the leaflet model's ([`super::leaflets::Leaflets`]).

use super::network::{FIXED, Network};
use crate::{Real, Vec2};

/// A joint that folds by more than this (rad) from its reference angle is
/// a flail leaflet part: the tip has everted with no chorda holding it.
pub const FLAIL_FOLD_RAD: Real = std::f64::consts::FRAC_PI_2;

/// Checks, before solving, that every leaflet is held: some intact chorda
/// connects a papillary tip, through active segments, to a node of that
/// leaflet other than its hinge. Returns the free-edge node of a leaflet
/// that no chorda holds (no static equilibrium under a follower load).
pub fn unheld_leaflet(net: &Network) -> Option<String> {
    let mut sets = crate::disjoint::DisjointSets::new(net.names.len());
    for s in net.segments.iter().filter(|s| s.active) {
        sets.union(s.a as usize, s.b as usize);
    }
    let pm_roots: Vec<usize> = net.papillary_nodes.iter().map(|&g| sets.find(g as usize)).collect();
    for side in 0..2 {
        let nodes = &net.leaflet_nodes[side];
        // A leaflet held in place (see Network::prescribe) needs no chorda.
        let prescribed = net.leaflet_chain(side)[1..].iter().all(|&g| net.dof[g as usize] == FIXED);
        let held = nodes[1..].iter().any(|&g| pm_roots.contains(&sets.find(g as usize)));
        if !held && !prescribed {
            return Some(net.names[*nodes.last().unwrap() as usize].clone());
        }
    }
    None
}

/// The joint folded most beyond [`FLAIL_FOLD_RAD`], if any.
pub fn folded_joint(net: &Network, x: &[Vec2]) -> Option<String> {
    net.leaflets.folded_joint(x, FLAIL_FOLD_RAD).map(|g| net.names[g as usize].clone())
}

/// The free edge of a leaflet whose last link has turned by more than 90
/// degrees from its reference direction, if any: the tip points back
/// toward the atrium, everted over the other leaflet or curled up (the echo
/// sign of a flail leaflet: its tip is directed toward the atrium).
///
/// The turn is unwrapped along the chain: the first link's rotation about
/// the hinge plus, joint by joint, the change of the turning angle, each
/// taken in (-pi, pi]. So a tip that curls a full turn (pointing down again)
/// still counts, and a turn shared by several joints, each below
/// [`FLAIL_FOLD_RAD`], is seen although [`folded_joint`] is not.
pub fn everted_edge(net: &Network, x: &[Vec2]) -> Option<String> {
    let wrap = |a: Real| {
        let t = a.rem_euclid(std::f64::consts::TAU);
        if t > std::f64::consts::PI { t - std::f64::consts::TAU } else { t }
    };
    let angle = |v: Vec2| v.y.atan2(v.x);
    for nodes in &net.leaflet_nodes {
        if nodes.len() < 2 {
            continue;
        }
        let dir = |k: usize, p: &[Vec2]| p[nodes[k + 1] as usize] - p[nodes[k] as usize];
        // Each link's direction angle once (the check runs after every
        // solve, and atan2 is most of its cost).
        let (mut a_now, mut a_was) = (angle(dir(0, x)), angle(dir(0, &net.ref_pos)));
        let mut turn = wrap(a_now - a_was);
        for k in 1..nodes.len() - 1 {
            let (b_now, b_was) = (angle(dir(k, x)), angle(dir(k, &net.ref_pos)));
            turn += wrap(wrap(b_now - a_now) - wrap(b_was - a_was));
            (a_now, a_was) = (b_now, b_was);
        }
        if turn.abs() > std::f64::consts::FRAC_PI_2 {
            return Some(net.names[*nodes.last().unwrap_or(&0) as usize].clone());
        }
    }
    None
}

/// The node of a flail leaflet part at `x`: a joint folded past
/// [`FLAIL_FOLD_RAD`], or an everted free edge ([`everted_edge`]).
pub fn flail_node(net: &Network, x: &[Vec2]) -> Option<String> {
    folded_joint(net, x).or_else(|| everted_edge(net, x))
}

/// Whether every chorda holding the leaflet of node `g`'s side is slack at
/// `x` (used to explain a failed continuation).
pub fn leaflet_all_slack(net: &Network, x: &[Vec2], side: usize) -> bool {
    let nodes = &net.leaflet_nodes[side];
    !net.segments.iter().any(|s| {
        s.active
            && (nodes.contains(&s.a) || nodes.contains(&s.b))
            && (x[s.b as usize] - x[s.a as usize]).norm() >= s.rest
    })
}

/// For each leaflet, the first node of its distal part that no chorda
/// holds: the nodes beyond the most distal one that an active chorda
/// connects to a papillary tip (`None` when the free edge is held, or when
/// nothing holds the leaflet at all, which [`unheld_leaflet`] reports).
pub fn unsupported_from(net: &Network) -> [Option<usize>; 2] {
    let mut sets = crate::disjoint::DisjointSets::new(net.names.len());
    for s in net.segments.iter().filter(|s| s.active) {
        sets.union(s.a as usize, s.b as usize);
    }
    let pm_roots: Vec<usize> = net.papillary_nodes.iter().map(|&g| sets.find(g as usize)).collect();
    let mut out = [None, None];
    for side in 0..2 {
        let nodes = &net.leaflet_nodes[side];
        let held = nodes.iter().rposition(|&g| pm_roots.contains(&sets.find(g as usize)));
        if let Some(h) = held
            && h > 0
            && h + 1 < nodes.len()
        {
            out[side] = Some(h + 1);
        }
    }
    out
}

/// A stalled solve whose last Newton step `dq` moves a node of a
/// leaflet's unsupported distal part (see [`unsupported_from`]) farther
/// than any other node: that part has no equilibrium under the follower
/// load (it swings or everts with nothing to stop it), so the solve is
/// reported as flail at the leaflet's free edge.
pub fn flail_by_step(net: &Network, dq: &[Real]) -> Option<String> {
    if dq.len() != net.n_unknowns() || dq.is_empty() {
        return None;
    }
    let mut big = (0.0, 0usize);
    for k in 0..dq.len() / 2 {
        let v = dq[2 * k].hypot(dq[2 * k + 1]);
        if v > big.0 {
            big = (v, k);
        }
    }
    if big.0.is_nan() || big.0 <= 0.0 {
        return None;
    }
    let g = net.free_nodes[big.1];
    let from = unsupported_from(net);
    for side in 0..2 {
        let nodes = &net.leaflet_nodes[side];
        let distal = from[side].is_some_and(|f| net.leaflets.distal_unknowns(side, f).contains(&g));
        if distal {
            return Some(net.names[*nodes.last().unwrap() as usize].clone());
        }
    }
    None
}

/// The first pair of links, one of each leaflet, that cross at `x`, named
/// `AL:i-AL:i+1 / PL:j-PL:j+1`. Contact keeps a node off the other
/// leaflet's links, but a leaflet can still slip round the other one's
/// hinge end (the annulus is not modelled as a wall): such a state balances
/// but is not a valve.
pub fn crossing_links(net: &Network, x: &[Vec2]) -> Option<String> {
    net.leaflets.crossing(x, &net.names)
}
